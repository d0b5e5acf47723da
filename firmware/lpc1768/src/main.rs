//! mimu on the paper's board: an LPC1768 reads four MPU9150s in lock-step over bit-banged
//! I2C at 200 Hz, logs every frame to an SD card (mimu-log format, FAT through embedded-sdmmc)
//! and fuses the gyros (bias removal, rotation, MMSE fuser, UFIR K = 1, N = 30).
//!
//! Pin map (LPC1768 pin / mbed LPC1768 pin):
//!
//! | signal | pin |
//! |---|---|
//! | SDA of sensors 0..3 | P2.0, P2.1, P2.2, P2.3 (p26, p25, p24, p23) |
//! | SCL, shared | P2.4 (p22) |
//! | SD card SCK / MISO / MOSI / CS | P0.15 / P0.17 / P0.18 / P0.16 (p13, p12, p11, p14) |
//!
//! All MPU9150s keep AD0 low (address 0x68); each has its own SDA line.
#![no_std]
#![no_main]

mod clock;
mod delay;
mod i2c_port;
mod reg;
mod sd_spi;
mod ticker;
mod uart;

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m_rt::entry;
use embedded_sdmmc::{SdCard, TimeSource, Timestamp, VolumeManager};
use mimu_core::calib::SensorCalib;
use mimu_i2c_array::{Acquisition, LockStepI2c, Ticker, Timing};
use mimu_log::sd::SdLogFile;
use mimu_log::{EXTENSION_NOTE, Extension, Header, LogWriter};
use mimu_selftest::SENSORS;
use mimu_selftest::board::{BoardFusion, BootBias};
use mimu_selftest::stream::{FRAME_BYTES, HEADER_EVERY, frame_records};
use mpu9150::{Address, Config};

/// Frames averaged at power-on for the gyro biases (the board must be still): 2 s.
const BIAS_FRAMES: u32 = 400;
/// The log's directory entry is updated every second.
const FLUSH_EVERY: u32 = 200;
/// Stream the raw frame records on UART0 too (they are in the SD log already; with them the
/// UART is busy 1.8 ms per 5 ms frame instead of 0.9 ms).
const STREAM_RAW: bool = false;

/// The latest fused and filtered body rate, deg/s as f32 bits (x, y, z), for a debugger or a
/// later output task.
pub static RATE_DPS_BITS: [AtomicU32; 3] =
    [AtomicU32::new(0), AtomicU32::new(0), AtomicU32::new(0)];
/// Bit i: sensor i gave no valid sample during the bias window and is left out of the fusion
/// (set once, at the end of the window).
pub static LEFT_OUT: AtomicU32 = AtomicU32::new(0);
/// Frames logged; frames that could not be written.
pub static LOGGED: AtomicU32 = AtomicU32::new(0);
/// Frames the SD card refused.
pub static LOG_ERRORS: AtomicU32 = AtomicU32::new(0);

/// No real-time clock is used: files carry a fixed date.
struct FixedTime;

impl TimeSource for FixedTime {
    fn get_timestamp(&self) -> Timestamp {
        Timestamp {
            year_since_1970: 56,
            zero_indexed_month: 0,
            zero_indexed_day: 0,
            hours: 0,
            minutes: 0,
            seconds: 0,
        }
    }
}

/// The sensors' mounting and noise: all four mounted alike (identity rotations) with
/// per-sample variances from an ARW of 0.005 deg/sqrt(s) at 200 Hz. Replace with the values
/// `mimu calibrate` finds for the board.
fn board_calibration(_sensor: usize, bias_dps: [f32; 3]) -> SensorCalib<f32> {
    SensorCalib {
        bias_dps,
        variance_dps2: [0.005 * 0.005 * 200.0; 3],
        rotation: mimu_core::frame::Rotation::identity(),
    }
}

#[entry]
fn main() -> ! {
    clock::init_100mhz();
    let bus = i2c_port::Port2::new();
    let Ok(i2c) = LockStepI2c::new(bus, delay::CycleDelay, Timing::FAST_400KHZ) else {
        halt()
    };
    let Ok(mut acq) = Acquisition::<_, _, SENSORS>::new(i2c, Address::Ad0Low) else {
        halt()
    };
    let config = Config::default(); // 200 Hz, DLPF 188 Hz, +-2000 deg/s, +-4 g
    let init = match acq.init_all(config) {
        Ok(s) => s,
        Err(_) => halt(),
    };
    let mut note = *b"init status: ? ? ? ?";
    for (i, s) in init.iter().enumerate() {
        note[13 + 2 * i] = b'0' + s.0;
    }

    // SD card: FAT volume 0, next free MIMUnnnn.LOG. Without a card the board still fuses.
    let sd = SdCard::new(sd_spi::SdSpi::new(), delay::CycleDelay);
    let mgr: VolumeManager<_, _, 4, 4, 1> = VolumeManager::new_with_limits(sd, FixedTime, 5000);
    let header = Header::new(
        SENSORS as u8,
        200_000,
        config.gyro_scale.full_scale_dps(),
        config.accel_scale.full_scale_g(),
        config.dlpf.cfg(),
        b"lpc1768-mimu",
    );
    let ext = [Extension {
        kind: EXTENSION_NOTE,
        payload: &note,
    }];
    let mut log = match SdLogFile::create_next(&mgr) {
        Ok((file, _n)) => {
            // embedded-sdmmc 0.9's `device` must return a value of the time-source type.
            let _ = mgr.device(|card| {
                card.spi(|spi| spi.set_fast());
                FixedTime
            });
            LogWriter::new(file, &header, &ext).ok()
        }
        Err(_) => None,
    };

    let mut uart = uart::Uart0::new();
    let mut stream = Stream::new();
    let mut timer = ticker::FrameTimer::start(clock::CPU_HZ, 200);
    let mut bias = BootBias::new();
    let mut fusion: Option<BoardFusion> = None;
    let mut frames = 0u32;
    loop {
        let (seq, t_us) = timer.wait_tick();
        let Ok(frame) = acq.frame(seq, t_us) else {
            continue;
        };
        if let Some(w) = log.as_mut() {
            if w.write_frame(&frame).is_ok() {
                LOGGED.fetch_add(1, Ordering::Relaxed);
            } else {
                LOG_ERRORS.fetch_add(1, Ordering::Relaxed);
            }
            if frames % FLUSH_EVERY == FLUSH_EVERY - 1 && w.sink_mut().flush().is_err() {
                LOG_ERRORS.fetch_add(1, Ordering::Relaxed);
            }
        }
        frames = frames.wrapping_add(1);
        match fusion.as_mut() {
            None => {
                // Only each sensor's valid samples enter its bias (mimu_selftest::board).
                bias.push(&frame);
                if bias.frames() == BIAS_FRAMES {
                    let b = bias.bias_dps();
                    let gone = (0..SENSORS)
                        .filter(|&i| b[i].is_none())
                        .fold(0, |m, i| m | 1 << i);
                    LEFT_OUT.store(gone, Ordering::Relaxed);
                    // No sensor at all: the board keeps logging and never fuses.
                    fusion = BoardFusion::new(&b, board_calibration).ok();
                    stream.left_out(gone as u8);
                }
            }
            Some(f) => {
                if let Ok(out) = f.process(&frame) {
                    for (slot, r) in RATE_DPS_BITS.iter().zip(out.rate_dps) {
                        slot.store(r.to_bits(), Ordering::Relaxed);
                    }
                    stream.send(&mut uart, &frame, &out, f.used_mask());
                }
            }
        }
    }
}

/// The live output on UART0 (`mimu_selftest::stream`): the header every second, with a note
/// once the bias window has left sensors out, and every fused frame's records.
struct Stream {
    header: [u8; 128],
    header_len: usize,
    frames: u32,
    buf: [u8; FRAME_BYTES],
}

impl Stream {
    fn new() -> Self {
        let mut s = Stream {
            header: [0; 128],
            header_len: 0,
            frames: 0,
            buf: [0; FRAME_BYTES],
        };
        s.left_out(0);
        s
    }

    /// Sets the header's note: which sensors the bias window left out of the fusion.
    fn left_out(&mut self, mask: u8) {
        let mut note = *b"left out of the fusion (no valid sample in the bias window): - - - -";
        let n = note.len();
        for i in 0..SENSORS {
            if mask >> i & 1 != 0 {
                note[n - 7 + 2 * i] = b'0' + i as u8;
            }
        }
        let note = if mask == 0 { None } else { Some(&note[..]) };
        self.header_len =
            mimu_selftest::stream::header(&mut self.header, b"lpc1768-mimu", note).unwrap_or(0);
    }

    fn send(
        &mut self,
        uart: &mut uart::Uart0,
        frame: &mimu_log::Frame<SENSORS>,
        out: &mimu_core::chain::ChainOutput<f32>,
        in_fusion: u8,
    ) {
        if self.frames.is_multiple_of(HEADER_EVERY) {
            uart.send(&self.header[..self.header_len]);
        }
        self.frames = self.frames.wrapping_add(1);
        if let Ok(n) = frame_records(&mut self.buf, frame, out, in_fusion, STREAM_RAW) {
            uart.send(&self.buf[..n]);
        }
    }
}

fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    halt()
}
