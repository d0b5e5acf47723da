//! mimu-sim: a seeded, streaming simulator of arrays of MEMS gyros.
//!
//! - [`noise`]: the stochastic errors of one channel (constant bias, ARW, bias instability, RRW)
//!   in the paper's units; usable alone, e.g. for known-truth tests of an Allan analysis.
//! - [`geometry`]: scale factor, misalignment and the mounting rotation into the body frame.
//! - [`lowpass`]: a sensor's internal low-pass filter (Butterworth, moving average, the MPU9150's
//!   DLPF) at a high internal rate before decimation.
//! - [`digitize`]: saturation at the range and quantization at the LSB (MPU9150: 1/16.4 deg/s).
//! - [`profile`]: motion profiles (static, turntable, sine, segments, truth file).
//! - [`config`]: the TOML array configuration and the paper's array as a preset.
//! - [`sim`]: the array simulator (sampling skew, correlated noise), frame by frame or in blocks
//!   on several threads with identical results.
//! - [`output`]: the mimu array CSV and the truth CSV.
//! - [`rng`]: counter-based random numbers, the reason every run is reproducible byte for byte.
//!
//! # Examples
//! ```
//! use mimu_sim::{ArrayConfig, ArraySimulator, Block, ProfileSpec};
//! let profile: ProfileSpec = "rate:90".parse().unwrap();
//! let mut sim = ArraySimulator::new(&ArrayConfig::paper(), &profile, 10.0, 1).unwrap();
//! let mut block = Block::default();
//! let mut sum = 0.0;
//! while sim.fill_block(&mut block, 512, 2).unwrap() > 0 {
//!     sum += (0..block.len()).map(|f| block.gyro(f, 1)[2]).sum::<f64>();
//! }
//! let mean = sum / 2000.0;
//! // 90 deg/s plus sensor 2's constant z bias of -0.52 deg/s.
//! assert!((mean - (90.0 - 0.52)).abs() < 0.05);
//! ```

pub mod accel;
pub mod config;
pub mod digitize;
pub mod error;
pub mod fault;
pub mod geometry;
pub mod lowpass;
pub mod noise;
pub mod output;
pub mod profile;
pub mod sim;

/// Counter-based random numbers, the reason every run is reproducible byte for byte (the
/// workspace's one generator, in `mimu-core`).
pub use mimu_core::rng;

pub use config::{ArrayConfig, ImuConfig};
pub use error::SimError;
pub use profile::ProfileSpec;
pub use sim::{ArraySimulator, Block, Frame};
