//! The lock-step master: every sensor sees the same SCL edges, so all of them are addressed,
//! and shift out their data, in the same clock cycles.
//!
//! Each bit: SDA lanes are set while SCL is low, SCL is released (and waited for while a target
//! stretches it), SDA is sampled at the start and at the end of the high phase, SCL is driven low
//! again. The two samples catch a line that changes while SCL is high (a glitch, or a START or
//! STOP the master did not send); while the master transmits, the samples are also compared with
//! what it drove (a lane pulled low while it released SDA for a 1). Such lanes are flagged
//! `bit_error`. A lane that does not acknowledge its address is flagged `missing`; from then on
//! the master leaves its SDA released, and the other lanes carry on.
//!
//! Bus clear. A target that lost track of a transaction (the master reset in the middle of a
//! read, a glitch it took for clock edges) can hold its SDA low, and a held line blocks START
//! and STOP on that lane. Before every transaction the master samples the SDA lanes with both
//! lines released; if any reads low it runs the I2C specification's bus clear (UM10204 rev. 7,
//! section 3.1.16): nine SCL pulses with SDA released, so the target shifts out what it was
//! sending and sees a NACK, then a STOP. Then it samples again and goes on with the transaction
//! (the retry) on the lanes that are free; a lane still held low is reported `missing` for this
//! transaction, and the clear is tried again at the next one.
//!
//! What the bus cannot see: a data bit that a sensor sends wrong but holds steady through the
//! whole high phase is a valid bit as far as I2C goes (the protocol has no check sum). Such
//! errors are caught only above the bus, by plausibility; the log's CRC protects the data
//! from the moment the frame is built.

use embedded_hal::delay::DelayNs;

use crate::bus::OpenDrainBus;

/// Timing of the master.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timing {
    /// Half an SCL period in ns: 1250 for 400 kHz, 5000 for 100 kHz.
    pub half_period_ns: u32,
    /// Poll step while waiting for a stretched SCL, ns.
    pub stretch_poll_ns: u32,
    /// Give up waiting for SCL after this long, ns.
    pub stretch_timeout_ns: u32,
    /// SDA samples per SCL high phase (>= 2), evenly spread from its start to its end. Any
    /// change of SDA lasting longer than `half_period_ns / (samples_per_high - 1)` while SCL
    /// is high is caught.
    pub samples_per_high: u32,
}

impl Timing {
    /// Fast mode, 400 kHz, clock stretching up to 1 ms.
    pub const FAST_400KHZ: Timing = Timing {
        half_period_ns: 1250,
        stretch_poll_ns: 250,
        stretch_timeout_ns: 1_000_000,
        samples_per_high: 4,
    };
    /// Standard mode, 100 kHz.
    pub const STANDARD_100KHZ: Timing = Timing {
        half_period_ns: 5000,
        stretch_poll_ns: 500,
        stretch_timeout_ns: 1_000_000,
        samples_per_high: 4,
    };

    /// The SCL clock rate in Hz.
    pub fn clock_hz(&self) -> f64 {
        1e9 / (2.0 * self.half_period_ns as f64)
    }
    /// One bit period in microseconds.
    pub fn bit_period_us(&self) -> f64 {
        2.0 * self.half_period_ns as f64 / 1000.0
    }
}

/// A failure of the whole bus (not of one sensor).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<E> {
    /// A pin failed.
    Pin(E),
    /// SCL stayed low longer than the stretch timeout (a target hangs the shared clock).
    StretchTimeout,
    /// A buffer's length does not match the number of lanes.
    LaneCount,
}

/// What happened on each lane during one transaction (bit `i` = lane `i`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Report {
    /// Lanes in the transaction.
    pub lanes: u32,
    /// Lanes that did not acknowledge (address, register or data byte).
    pub missing: u32,
    /// Lanes where a bit was not what it had to be.
    pub bit_error: u32,
    /// Lanes found holding SDA low on an idle bus before the transaction (a bus clear was run;
    /// those still held afterwards are also in `missing`).
    pub held_low: u32,
}

impl Report {
    /// Lanes that answered and showed no error.
    pub fn ok(&self) -> u32 {
        self.lanes & !self.missing & !self.bit_error
    }
}

/// The lock-step bit-banged I2C master.
#[derive(Debug)]
pub struct LockStepI2c<B, D> {
    bus: B,
    delay: D,
    timing: Timing,
    all: u32,
}

impl<B: OpenDrainBus, D: DelayNs> LockStepI2c<B, D> {
    /// Takes the lines and a delay; leaves both lines released (bus idle).
    pub fn new(mut bus: B, delay: D, timing: Timing) -> Result<Self, Error<B::Error>> {
        let n = bus.lanes();
        let all = if n >= 32 { u32::MAX } else { (1u32 << n) - 1 };
        bus.sda_write(0).map_err(Error::Pin)?;
        bus.scl_release().map_err(Error::Pin)?;
        Ok(Self {
            bus,
            delay,
            timing,
            all,
        })
    }

    /// Gives the lines and the delay back.
    pub fn destroy(self) -> (B, D) {
        (self.bus, self.delay)
    }

    /// Number of lanes.
    pub fn lanes(&self) -> usize {
        self.bus.lanes()
    }

    /// The mask of all lanes.
    pub fn all_lanes(&self) -> u32 {
        self.all
    }

    /// The timing in use.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    fn half(&mut self) {
        self.delay.delay_ns(self.timing.half_period_ns);
    }

    /// Releases SCL and waits until it is high (clock stretching).
    fn scl_high(&mut self) -> Result<(), Error<B::Error>> {
        self.bus.scl_release().map_err(Error::Pin)?;
        let mut waited = 0u32;
        while !self.bus.scl_is_high().map_err(Error::Pin)? {
            if waited >= self.timing.stretch_timeout_ns {
                return Err(Error::StretchTimeout);
            }
            self.delay.delay_ns(self.timing.stretch_poll_ns);
            waited = waited.saturating_add(self.timing.stretch_poll_ns);
        }
        Ok(())
    }

    /// One clock pulse with SDA lanes `low` driven low (the rest released). Returns the SDA
    /// sample at the start of the high phase and the lanes that changed during it.
    fn clock(&mut self, low: u32) -> Result<(u32, u32), Error<B::Error>> {
        self.bus.sda_write(low).map_err(Error::Pin)?;
        self.half();
        self.scl_high()?;
        let first = self.bus.sda_read().map_err(Error::Pin)?;
        let k = self.timing.samples_per_high.max(2) - 1;
        let step = self.timing.half_period_ns / k;
        let mut changed = 0;
        for _ in 0..k {
            self.delay.delay_ns(step);
            changed |= self.bus.sda_read().map_err(Error::Pin)? ^ first;
        }
        self.bus.scl_low().map_err(Error::Pin)?;
        Ok((first, changed))
    }

    /// START (or repeated START): SDA falls on all `lanes` while SCL is high.
    fn start(&mut self, lanes: u32) -> Result<(), Error<B::Error>> {
        self.bus.sda_write(0).map_err(Error::Pin)?;
        self.half();
        self.scl_high()?;
        self.half();
        self.bus.sda_write(lanes).map_err(Error::Pin)?;
        self.half();
        self.bus.scl_low().map_err(Error::Pin)?;
        Ok(())
    }

    /// Lanes of `lanes` whose SDA reads low although the master releases it (SCL released).
    fn held(&mut self, lanes: u32) -> Result<u32, Error<B::Error>> {
        self.bus.sda_write(0).map_err(Error::Pin)?;
        self.scl_high()?;
        Ok(!self.bus.sda_read().map_err(Error::Pin)? & lanes)
    }

    /// Before a transaction on `lanes`: if a lane is held low, the bus clear (nine SCL pulses
    /// with SDA released, then STOP; see the module docs) and a second look. Records the held
    /// lanes in `r.held_low`, those still held in `r.missing`; returns the lanes free to use.
    fn clear_if_held(&mut self, lanes: u32, r: &mut Report) -> Result<u32, Error<B::Error>> {
        let held = self.held(lanes)?;
        if held == 0 {
            return Ok(lanes);
        }
        r.held_low |= held;
        for _ in 0..9 {
            self.half();
            self.bus.scl_low().map_err(Error::Pin)?;
            self.half();
            self.scl_high()?;
        }
        self.half();
        self.bus.scl_low().map_err(Error::Pin)?;
        self.stop()?;
        let still = self.held(lanes)?;
        r.missing |= still;
        Ok(lanes & !still)
    }

    /// STOP on every lane (also those dropped), so no target is left mid-transaction.
    fn stop(&mut self) -> Result<(), Error<B::Error>> {
        self.bus.sda_write(self.all).map_err(Error::Pin)?;
        self.half();
        self.scl_high()?;
        self.half();
        self.bus.sda_write(0).map_err(Error::Pin)?;
        self.half();
        Ok(())
    }

    /// Sends `byte` on `lanes` and reads the ACK. Returns (acknowledged lanes, bit errors).
    fn write_byte(&mut self, byte: u8, lanes: u32) -> Result<(u32, u32), Error<B::Error>> {
        let mut err = 0;
        for k in (0..8).rev() {
            let one = byte >> k & 1 != 0;
            let low = if one { 0 } else { lanes };
            let (a, b) = self.clock(low)?;
            // Driven low must read low; released must read high; and stay so.
            let expect = if one { lanes } else { 0 };
            err |= ((a ^ expect) | b) & lanes;
        }
        let (a, b) = self.clock(0)?;
        err |= b & lanes;
        Ok((!a & lanes, err))
    }

    /// Writes `byte` on the `active` lanes, adds the lanes that did not ACK to `r.missing` and
    /// those whose bits did not read back to `r.bit_error`; returns the lanes still active.
    fn write_tracked(
        &mut self,
        byte: u8,
        active: u32,
        r: &mut Report,
    ) -> Result<u32, Error<B::Error>> {
        let (ack, err) = self.write_byte(byte, active)?;
        r.missing |= active & !ack;
        r.bit_error |= err;
        Ok(active & ack & !err)
    }

    /// Reads one byte from every lane in `lanes` and ACKs it (or NACKs if `last`). Fills
    /// `samples[k]` with the SDA levels of bit `7 - k`; returns unstable lanes.
    fn read_byte(
        &mut self,
        lanes: u32,
        last: bool,
        samples: &mut [u32; 8],
    ) -> Result<u32, Error<B::Error>> {
        let mut err = 0;
        for s in samples.iter_mut() {
            let (a, b) = self.clock(0)?;
            err |= b & lanes;
            *s = a;
        }
        let ack = if last { 0 } else { lanes };
        let (a, b) = self.clock(ack)?;
        err |= (a | b) & ack;
        Ok(err)
    }

    /// Writes `bytes` after the address on every lane in `lanes` (the same bytes to all):
    /// START, address + W, bytes, STOP.
    pub fn write_all(
        &mut self,
        address: u8,
        bytes: &[u8],
        lanes: u32,
    ) -> Result<Report, Error<B::Error>> {
        let lanes = lanes & self.all;
        let mut r = Report {
            lanes,
            ..Report::default()
        };
        let mut active = self.clear_if_held(lanes, &mut r)?;
        self.start(active)?;
        for &b in core::iter::once(&(address << 1)).chain(bytes) {
            if active == 0 {
                break;
            }
            active = self.write_tracked(b, active, &mut r)?;
        }
        self.stop()?;
        Ok(r)
    }

    /// Reads `L` consecutive registers from `register` of every lane in lock-step:
    /// START, address + W, register, repeated START, address + R, L bytes (ACK, last NACK),
    /// STOP. `out[i]` receives lane `i`'s bytes (zeros for a missing lane).
    pub fn read_all<const L: usize>(
        &mut self,
        address: u8,
        register: u8,
        out: &mut [[u8; L]],
    ) -> Result<Report, Error<B::Error>> {
        if out.len() != self.lanes() {
            return Err(Error::LaneCount);
        }
        let lanes = self.all;
        let mut r = Report {
            lanes,
            ..Report::default()
        };
        let mut active = self.clear_if_held(lanes, &mut r)?;
        self.start(active)?;
        for b in [address << 1, register] {
            active = self.write_tracked(b, active, &mut r)?;
        }
        self.start(active)?;
        active = self.write_tracked(address << 1 | 1, active, &mut r)?;
        let mut samples = [0u32; 8];
        for k in 0..L {
            r.bit_error |= self.read_byte(active, k + 1 == L, &mut samples)?;
            for (i, lane) in out.iter_mut().enumerate() {
                lane[k] = if active >> i & 1 != 0 {
                    lane_byte(&samples, i)
                } else {
                    0
                };
            }
        }
        self.stop()?;
        Ok(r)
    }

    /// A one-lane view that implements embedded-hal's `I2c`, so a single-sensor driver (the
    /// `mpu9150` crate) can talk to lane `lane`. The other lanes see the clock but no START.
    pub fn lane(&mut self, lane: usize) -> crate::lane::Lane<'_, B, D> {
        crate::lane::Lane::new(self, lane)
    }

    /// Runs embedded-hal I2C operations on the lanes in `mask` (used by [`crate::lane::Lane`]):
    /// reads take lane `read_lane`'s bytes.
    pub(crate) fn transaction_on(
        &mut self,
        address: u8,
        operations: &mut [embedded_hal::i2c::Operation<'_>],
        read_lane: usize,
    ) -> Result<Report, Error<B::Error>> {
        use embedded_hal::i2c::Operation;
        let lanes = 1u32 << read_lane & self.all;
        let mut r = Report {
            lanes,
            ..Report::default()
        };
        let mut active = self.clear_if_held(lanes, &mut r)?;
        let mut previous_read: Option<bool> = None;
        for o in 0..operations.len() {
            // Adjacent operations of one kind are one transfer: no START between them, and
            // a read's last byte is NACKed only if no read follows.
            let next_is_read = matches!(operations.get(o + 1), Some(Operation::Read(_)));
            let op = &mut operations[o];
            let is_read = matches!(op, Operation::Read(_));
            // A START before the first operation and whenever the direction changes.
            if previous_read != Some(is_read) {
                self.start(active)?;
                active = self.write_tracked(address << 1 | is_read as u8, active, &mut r)?;
            }
            previous_read = Some(is_read);
            match op {
                Operation::Write(bytes) => {
                    for &b in bytes.iter() {
                        if active == 0 {
                            break;
                        }
                        active = self.write_tracked(b, active, &mut r)?;
                    }
                }
                Operation::Read(buf) => {
                    let len = buf.len();
                    let mut samples = [0u32; 8];
                    for (k, byte) in buf.iter_mut().enumerate() {
                        let last = k + 1 == len && !next_is_read;
                        r.bit_error |= self.read_byte(active, last, &mut samples)?;
                        *byte = if active != 0 {
                            lane_byte(&samples, read_lane)
                        } else {
                            0
                        };
                    }
                }
            }
        }
        self.stop()?;
        Ok(r)
    }
}

/// Lane `i`'s byte from the eight SDA samples (MSB first).
pub fn lane_byte(samples: &[u32; 8], i: usize) -> u8 {
    let mut b = 0u8;
    for s in samples {
        b = b << 1 | (s >> i & 1) as u8;
    }
    b
}
