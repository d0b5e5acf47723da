//! The firmware self-test scenario, and the one frame-to-fusion path the board runs.
//!
//! The board reads 14-byte bursts from four MPU9150s, parses them
//! ([`mpu9150::RawMeasurement::from_be_bytes`]) into a [`mimu_log::Frame`], takes the raw gyro
//! counts and their validity ([`gyro_counts`]) and runs [`mimu_core::chain::CountsChain`]
//! (bias removal, rotation, MMSE fuser, UFIR K = 1, N = 30; the LSB scale folded into the
//! all-valid map, in fixed point; f32 for a frame with a missing sensor). [`process_burst`] is
//! that path; the firmware calls it
//! on frames embedded in flash and the host ([`generate`], feature `std`) calls the very same
//! function to compute the values the firmware must match bit for bit.
//!
//! # Examples
//! ```
//! use mimu_selftest::{chain, process_burst};
//! let mut c = chain().unwrap();
//! // Four sensors at rest reading exactly their biases (0.5, -0.3, 0.2 deg/s etc.) fuse to 0.
//! let mut bursts = [[0u8; 14]; 4];
//! let cal = mimu_selftest::calibration();
//! for (b, s) in bursts.iter_mut().zip(&cal) {
//!     for a in 0..3 {
//!         let lsb = (s.bias_dps[a] as f64 * mimu_selftest::GYRO_LSB_PER_DPS) as i16;
//!         b[8 + 2 * a..10 + 2 * a].copy_from_slice(&lsb.to_be_bytes());
//!     }
//! }
//! let (_frame, out) = process_burst(&mut c, &bursts, 0, 0, 0).unwrap();
//! assert!(out.rate_dps.iter().all(|r| r.abs() < 0.05));
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]

use mimu_core::calib::SensorCalib;
use mimu_core::chain::{ChainError, ChainOutput, CountsChain};
use mimu_core::frame::Rotation;
use mimu_core::ufir::PolyConfig;
use mimu_log::{Frame, SensorSample, Status};
use mpu9150::RawMeasurement;

pub mod board;
pub mod fault;
#[cfg(feature = "std")]
pub mod generate;
pub mod stream;
#[cfg(feature = "std")]
pub mod verify;

/// Sensors on the board.
pub const SENSORS: usize = 4;
/// Frames in the self-test (1 s at 200 Hz).
pub const FRAMES: usize = 200;
/// Gyro sensitivity at +-2000 deg/s (the paper's range), LSB per deg/s.
pub const GYRO_LSB_PER_DPS: f64 = 16.4;
/// Its reciprocal in f32, deg/s per LSB: the board multiplies by it (a soft-float division
/// costs several times a multiplication on a Cortex-M3).
pub const GYRO_DPS_PER_LSB: f32 = (1.0 / GYRO_LSB_PER_DPS) as f32;
/// White noise of each simulated gyro axis in the self-test scenarios, deg/s per sample.
pub const NOISE_DPS: f32 = 0.3;
/// The UFIR horizon (the paper's N_opt).
pub const HORIZON: usize = 30;
/// Filter capacity of the chain (>= [`HORIZON`]).
pub const CAPACITY: usize = 32;

/// The fusion chain the board runs.
pub type BoardChain = CountsChain<SENSORS, CAPACITY>;

/// The four sensors' calibration: biases (deg/s), per-sample variances ((deg/s)^2, from
/// ARW values of the order of the paper's Table 4 at 200 Hz: var = ARW^2 fs) and mounting
/// rotations (a planar array: 0, 90, 180 and 270 degrees about z).
pub fn calibration() -> [SensorCalib<f32>; SENSORS] {
    let rz = |c: f32, s: f32| [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let rot = [rz(1.0, 0.0), rz(0.0, 1.0), rz(-1.0, 0.0), rz(0.0, -1.0)];
    let bias = [
        [0.5, -0.3, 0.2],
        [-1.1, 0.4, 0.0],
        [0.25, 0.75, -0.6],
        [0.0, -0.2, 1.3],
    ];
    let arw = [0.0055f32, 0.0048, 0.0052, 0.0050]; // deg/sqrt(s)
    core::array::from_fn(|i| SensorCalib {
        bias_dps: bias[i],
        variance_dps2: [arw[i] * arw[i] * 200.0; 3],
        // The matrices are exact permutations with signs, so construction cannot fail.
        rotation: Rotation::new(rot[i]).unwrap_or(Rotation::identity()),
    })
}

/// The board's layer 2: K = 1, N = [`HORIZON`].
pub const FILTER: PolyConfig = PolyConfig {
    order: 1,
    horizon: HORIZON,
    shift: 0,
};

/// The board's chain: [`calibration`], [`FILTER`], [`GYRO_LSB_PER_DPS`].
pub fn chain() -> Result<BoardChain, ChainError> {
    board_chain(&calibration())
}

/// The board's chain for a calibration `cal` ([`FILTER`], [`GYRO_LSB_PER_DPS`]).
pub fn board_chain(cal: &[SensorCalib<f32>]) -> Result<BoardChain, ChainError> {
    CountsChain::new(cal, FILTER, GYRO_LSB_PER_DPS)
}

/// Whether a sample's gyro can be used: not MISSING and no BIT_ERROR (STALE data are valid).
pub fn usable(s: &SensorSample) -> bool {
    !s.status.contains(Status::MISSING) && !s.status.contains(Status::BIT_ERROR)
}

/// The raw gyro counts (LSB) and their validity ([`usable`], per sensor).
pub fn gyro_counts(
    sensors: &[SensorSample; SENSORS],
) -> ([[i16; 3]; SENSORS], [[bool; 3]; SENSORS]) {
    (
        core::array::from_fn(|i| sensors[i].gyro),
        core::array::from_fn(|i| [usable(&sensors[i]); 3]),
    )
}

/// Gyro rates in deg/s (`raw * (1 / 16.4)`, [`GYRO_DPS_PER_LSB`]) and their validity: a sensor that is MISSING or had a
/// BIT_ERROR gives no valid axis; STALE data are still valid.
pub fn rates_dps(sensors: &[SensorSample; SENSORS]) -> ([[f32; 3]; SENSORS], [[bool; 3]; SENSORS]) {
    let mut rates = [[0.0f32; 3]; SENSORS];
    let mut valid = [[false; 3]; SENSORS];
    for i in 0..SENSORS {
        let s = &sensors[i];
        let ok = usable(s);
        for a in 0..3 {
            rates[i][a] = s.gyro[a] as f32 * GYRO_DPS_PER_LSB;
            valid[i][a] = ok;
        }
    }
    (rates, valid)
}

/// Builds a frame from the four 14-byte bursts (bit `i` of `missing`: sensor `i` did not
/// answer).
pub fn frame_from_bursts(
    bursts: &[[u8; 14]; SENSORS],
    missing: u8,
    sequence: u32,
    timestamp_us: u64,
) -> Frame<SENSORS> {
    let sensors = core::array::from_fn(|i| {
        if missing >> i & 1 != 0 {
            return SensorSample {
                status: Status::MISSING,
                ..SensorSample::default()
            };
        }
        let m = RawMeasurement::from_be_bytes(&bursts[i]);
        SensorSample {
            gyro: m.gyro,
            accel: m.accel,
            temperature: m.temperature,
            status: Status::OK,
        }
    });
    Frame {
        sequence,
        timestamp_us,
        sensors,
    }
}

/// The board's per-frame path: bursts -> frame -> deg/s -> fusion chain.
pub fn process_burst(
    chain: &mut BoardChain,
    bursts: &[[u8; 14]; SENSORS],
    missing: u8,
    sequence: u32,
    timestamp_us: u64,
) -> Result<(Frame<SENSORS>, ChainOutput<f32>), ChainError> {
    let frame = frame_from_bursts(bursts, missing, sequence, timestamp_us);
    let out = process_frame(chain, &frame)?;
    Ok((frame, out))
}

/// The fusion part of the per-frame path: the chain on the frame's raw gyro counts.
pub fn process_frame(
    chain: &mut BoardChain,
    frame: &Frame<SENSORS>,
) -> Result<ChainOutput<f32>, ChainError> {
    let (counts, valid) = gyro_counts(&frame.sensors);
    chain.process_counts(&counts, &valid)
}
