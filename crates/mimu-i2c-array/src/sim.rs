//! A host simulator: MPU9150 I2C targets on modelled open-drain lines, to test the lock-step
//! master without hardware.
//!
//! The [`World`] holds one SCL wire and one SDA wire per lane. Each wire is a wired-AND: it is
//! low if any driver pulls it low (the master, the lane's target, or an injected glitch) and
//! high otherwise (the pull-up). Time is simulated: [`SimDelay`] advances it, and every pin
//! operation costs `gpio_op_ns`. After every change the world settles: each target sees the
//! edges of its lines in order (START = SDA falls while SCL is high, STOP = SDA rises while SCL
//! is high, data sampled on SCL rising, changed after SCL falling) and reacts as an MPU9150
//! does: it acknowledges its address, takes a register pointer, auto-increments through writes
//! and reads, latches its data registers when addressed for reading, and may stretch the clock
//! after every acknowledge.

use std::cell::RefCell;
use std::convert::Infallible;
use std::rc::Rc;

use embedded_hal::delay::DelayNs;
use embedded_hal::digital::{ErrorType, InputPin, OutputPin};

use crate::bus::PinBus;

/// A data source of a target: the seven data words (accel x, y, z, temperature, gyro x, y, z)
/// at a simulated time in ns.
pub type DataSource = Box<dyn FnMut(u64) -> [i16; 7]>;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Idle,
    /// Receiving a byte from the master (address, register or data).
    Rx,
    /// Sending bytes to the master.
    Tx,
}

/// One simulated MPU9150 on its own SDA lane.
pub struct Target {
    /// False: the sensor never drives anything (unplugged, dead).
    pub present: bool,
    /// 7-bit address (0x68 or 0x69).
    pub address: u8,
    /// Register file.
    pub regs: [u8; 128],
    /// Clock stretch after each acknowledge, ns (0: none).
    pub stretch_ns: u64,
    /// Where the data registers come from at each read (None: `regs` as set).
    pub data: Option<DataSource>,
    /// Register writes received, in order (register, value).
    pub writes: Vec<(u8, u8)>,
    /// Simulated times (ns) at which the data registers were latched for a read.
    pub latched_at_ns: Vec<u64>,
    /// Simulated times (ns) of the SCL rising edges at which this target sampled or was sampled.
    pub edges_ns: Vec<u64>,
    phase: Phase,
    bit: u8,
    shift: u8,
    byte_no: u32,
    read: bool,
    pointer: u8,
    sda_low: bool,
    stretch_until: u64,
    master_acked: bool,
}

impl core::fmt::Debug for Target {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Target")
            .field("present", &self.present)
            .field("address", &self.address)
            .finish()
    }
}

impl Target {
    /// A present MPU9150 at `address`, after power-on: asleep (PWR_MGMT_1 = 0x40), WHO_AM_I = 0x68.
    pub fn mpu9150(address: u8) -> Self {
        let mut regs = [0u8; 128];
        regs[0x6B] = 0x40;
        regs[0x75] = 0x68;
        Target {
            present: true,
            address,
            regs,
            stretch_ns: 0,
            data: None,
            writes: Vec::new(),
            latched_at_ns: Vec::new(),
            edges_ns: Vec::new(),
            phase: Phase::Idle,
            bit: 0,
            shift: 0,
            byte_no: 0,
            read: false,
            pointer: 0,
            sda_low: false,
            stretch_until: 0,
            master_acked: false,
        }
    }

    /// Sets the seven data words (big-endian into 0x3B..0x48).
    pub fn set_data(&mut self, words: [i16; 7]) {
        for (k, w) in words.iter().enumerate() {
            self.regs[0x3B + 2 * k..0x3B + 2 * k + 2].copy_from_slice(&w.to_be_bytes());
        }
    }

    /// Puts the target where a master reset in the middle of a read leaves it: transmitting a
    /// byte (`byte`, its first bit on SDA now), so it holds SDA low whenever that bit is 0 until
    /// it has been clocked through the byte and a NACK.
    pub fn hang_mid_read(&mut self, byte: u8) {
        self.phase = Phase::Tx;
        self.shift = byte;
        self.bit = 0;
        self.sda_low = byte & 0x80 == 0;
        self.master_acked = false;
    }

    fn reg_byte(&mut self) -> u8 {
        let b = self.regs[(self.pointer & 0x7F) as usize];
        // The FIFO port does not increment.
        if self.pointer != 0x74 {
            self.pointer = self.pointer.wrapping_add(1);
        }
        b
    }

    fn on_start(&mut self) {
        self.phase = Phase::Rx;
        self.bit = 0;
        self.shift = 0;
        self.byte_no = 0;
        self.sda_low = false;
    }

    fn on_stop(&mut self) {
        self.phase = Phase::Idle;
        self.sda_low = false;
    }

    // Bits are counted on rising edges: bits 1..=8 are data, 9 is the acknowledge clock. The
    // falling edge after a START (bit 0) does nothing.
    fn on_rise(&mut self, sda: bool, now: u64) {
        match self.phase {
            Phase::Idle => {}
            Phase::Rx | Phase::Tx if self.bit < 8 => {
                if self.phase == Phase::Rx {
                    self.shift = self.shift << 1 | sda as u8;
                }
                self.edges_ns.push(now);
                self.bit += 1;
            }
            Phase::Rx | Phase::Tx => {
                if self.phase == Phase::Tx {
                    self.master_acked = !sda;
                }
                self.bit = 9;
            }
        }
    }

    fn on_fall(&mut self, now: u64) {
        match (self.phase, self.bit) {
            (Phase::Idle, _) | (_, 0) => {}
            (Phase::Rx, 8) => {
                let b = self.shift;
                let ack = if self.byte_no == 0 {
                    self.read = b & 1 != 0;
                    b >> 1 == self.address
                } else if self.byte_no == 1 && !self.read {
                    self.pointer = b;
                    true
                } else {
                    let r = self.pointer & 0x7F;
                    self.regs[r as usize] = b;
                    self.writes.push((r, b));
                    self.pointer = self.pointer.wrapping_add(1);
                    true
                };
                if ack {
                    self.sda_low = true;
                } else {
                    self.phase = Phase::Idle;
                }
            }
            (Phase::Rx, 9) => {
                // End of the acknowledge clock.
                self.sda_low = false;
                self.stretch_until = now + self.stretch_ns;
                let was_address = self.byte_no == 0;
                self.byte_no += 1;
                self.bit = 0;
                self.shift = 0;
                if was_address && self.read {
                    self.latch(now);
                    self.phase = Phase::Tx;
                    self.load_byte();
                }
            }
            (Phase::Rx, _) => {}
            (Phase::Tx, 8) => self.sda_low = false,
            (Phase::Tx, 9) => {
                if self.master_acked {
                    self.stretch_until = now + self.stretch_ns;
                    self.load_byte();
                } else {
                    self.phase = Phase::Idle;
                    self.sda_low = false;
                }
            }
            (Phase::Tx, b) => self.sda_low = self.shift >> (7 - b) & 1 == 0,
        }
    }

    fn load_byte(&mut self) {
        self.shift = self.reg_byte();
        self.bit = 0;
        self.sda_low = self.shift & 0x80 == 0;
    }

    fn latch(&mut self, now: u64) {
        self.latched_at_ns.push(now);
        if let Some(f) = self.data.as_mut() {
            let w = f(now);
            self.set_data(w);
        }
    }
}

/// A glitch: something pulls a lane's SDA low from `from_ns` to `to_ns`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Glitch {
    /// Lane.
    pub lane: usize,
    /// Start, ns.
    pub from_ns: u64,
    /// End, ns.
    pub to_ns: u64,
}

/// The simulated lines and targets.
#[derive(Debug)]
pub struct World {
    /// Simulated time, ns.
    pub now_ns: u64,
    /// Cost of one pin operation, ns.
    pub gpio_op_ns: u64,
    /// The targets, one per lane.
    pub targets: Vec<Target>,
    /// Injected glitches.
    pub glitches: Vec<Glitch>,
    /// Per lane, the times of the master's SDA pin writes (for the setup-skew measurement).
    pub sda_write_ns: Vec<Vec<u64>>,
    master_scl_low: bool,
    master_sda_low: Vec<bool>,
    scl: bool,
    sda: Vec<bool>,
}

/// A shared handle on the world.
pub type Sim = Rc<RefCell<World>>;

impl World {
    /// A world with these targets, lines idle (high).
    pub fn new(targets: Vec<Target>, gpio_op_ns: u64) -> Sim {
        let n = targets.len();
        // A target may start out holding SDA (`Target::hang_mid_read`): the lines start at
        // their levels, without an edge.
        let sda = targets.iter().map(|t| !(t.present && t.sda_low)).collect();
        Rc::new(RefCell::new(World {
            now_ns: 0,
            gpio_op_ns,
            targets,
            glitches: Vec::new(),
            sda_write_ns: vec![Vec::new(); n],
            master_scl_low: false,
            master_sda_low: vec![false; n],
            scl: true,
            sda,
        }))
    }

    fn scl_level(&self) -> bool {
        !self.master_scl_low && self.targets.iter().all(|t| t.stretch_until <= self.now_ns)
    }

    fn sda_level(&self, i: usize) -> bool {
        let glitch = self
            .glitches
            .iter()
            .any(|g| g.lane == i && g.from_ns <= self.now_ns && self.now_ns < g.to_ns);
        !(self.master_sda_low[i] || (self.targets[i].present && self.targets[i].sda_low) || glitch)
    }

    /// Propagates line changes to the targets until nothing changes.
    fn settle(&mut self) {
        for _ in 0..8 {
            let mut changed = false;
            let old_scl = self.scl;
            for i in 0..self.sda.len() {
                let new = self.sda_level(i);
                if new != self.sda[i] {
                    self.sda[i] = new;
                    changed = true;
                    if old_scl && self.targets[i].present {
                        if new {
                            self.targets[i].on_stop();
                        } else {
                            self.targets[i].on_start();
                        }
                    }
                }
            }
            let scl = self.scl_level();
            if scl != old_scl {
                self.scl = scl;
                changed = true;
                let now = self.now_ns;
                for (i, t) in self.targets.iter_mut().enumerate() {
                    if !t.present {
                        continue;
                    }
                    if scl {
                        t.on_rise(self.sda[i], now);
                    } else {
                        t.on_fall(now);
                    }
                }
            }
            if !changed {
                return;
            }
        }
    }

    /// Advances time by `dt_ns`, stopping at every glitch edge and stretch end on the way.
    pub fn advance(&mut self, dt_ns: u64) {
        let end = self.now_ns + dt_ns;
        loop {
            let next = self
                .glitches
                .iter()
                .flat_map(|g| [g.from_ns, g.to_ns])
                .chain(self.targets.iter().map(|t| t.stretch_until))
                .filter(|&t| t > self.now_ns && t <= end)
                .min();
            match next {
                Some(t) => {
                    self.now_ns = t;
                    self.settle();
                }
                None => break,
            }
        }
        self.now_ns = end;
        self.settle();
    }
}

/// Which line a [`SimPin`] drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// The shared clock.
    Scl,
    /// The SDA line of a lane.
    Sda(usize),
}

/// A master pin on a simulated line: an open-drain embedded-hal pin.
#[derive(Debug, Clone)]
pub struct SimPin {
    world: Sim,
    line: Line,
}

impl SimPin {
    /// The master's pin on `line`.
    pub fn new(world: &Sim, line: Line) -> Self {
        Self {
            world: world.clone(),
            line,
        }
    }

    fn drive(&mut self, low: bool) {
        let mut w = self.world.borrow_mut();
        let dt = w.gpio_op_ns;
        w.advance(dt);
        match self.line {
            Line::Scl => w.master_scl_low = low,
            Line::Sda(i) => {
                let t = w.now_ns;
                w.sda_write_ns[i].push(t);
                w.master_sda_low[i] = low;
            }
        }
        w.settle();
    }

    fn level(&mut self) -> bool {
        let mut w = self.world.borrow_mut();
        let dt = w.gpio_op_ns;
        w.advance(dt);
        match self.line {
            Line::Scl => w.scl,
            Line::Sda(i) => w.sda[i],
        }
    }
}

impl ErrorType for SimPin {
    type Error = Infallible;
}

impl OutputPin for SimPin {
    fn set_low(&mut self) -> Result<(), Infallible> {
        self.drive(true);
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Infallible> {
        self.drive(false);
        Ok(())
    }
}

impl InputPin for SimPin {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(self.level())
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        Ok(!self.level())
    }
}

/// A delay that advances simulated time.
#[derive(Debug, Clone)]
pub struct SimDelay {
    world: Sim,
}

impl SimDelay {
    /// A delay on `world`.
    pub fn new(world: &Sim) -> Self {
        Self {
            world: world.clone(),
        }
    }
}

impl DelayNs for SimDelay {
    fn delay_ns(&mut self, ns: u32) {
        self.world.borrow_mut().advance(ns as u64);
    }
}

/// The master's pins on every line of `world`, as a [`PinBus`] of `N` lanes.
pub fn pin_bus<const N: usize>(world: &Sim) -> PinBus<SimPin, SimPin, N> {
    PinBus::new(
        SimPin::new(world, Line::Scl),
        core::array::from_fn(|i| SimPin::new(world, Line::Sda(i))),
    )
}
