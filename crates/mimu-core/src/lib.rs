//! mimu-core: the `no_std` estimation core of mimu.
//!
//! Everything here runs unchanged on a host and on a Cortex-M3 (`thumbv7m-none-eabi`,
//! `--no-default-features`). Numbers are generic over [`Real`] (`f32` and `f64`); fixed sizes
//! are const generics, and nothing on a per-sample path allocates.
//!
//! The pipeline of the paper (Multi-MEMS IMU with an iterative UFIR filter) is
//!
//! ```text
//! raw rate y_i (deg/s)  -> minus bias b_i (calib)  -> rotate into body frame (frame)
//!                       -> layer 1: MMSE fuser, eqs 8-10 (fuse)
//!                       -> layer 2: iterative UFIR filter, eqs 18-21, per axis (ufir)
//! ```
//!
//! and [`chain::FusionChain`] runs it per frame.
//!
//! Modules:
//! - [`units`]: gyro noise terms and their unit conversions (Allan, IEEE 952, Kalibr).
//! - [`calib`]: streaming bias estimation (Welford) and the measurement variance R_i from ARW.
//! - [`frame`]: a validated sensor-to-body rotation.
//! - [`fuse`]: the MMSE fuser, per-axis diagonal and full joint (GLS) covariances.
//! - [`ufir`]: the UFIR filter: general K-state models, iterative and batch forms, the noise
//!   power gain, polynomial fixed-tap and O(1) moving-average paths, p-shift.
//! - [`chain`]: the full per-frame pipeline.
//! - [`kalman`]: the gyro-array Kalman filter baseline (Bayard & Ploen; Chang et al.).
//! - [`horizon`]: choosing the UFIR horizon N (frequency response, lag, noise, three rules).
//! - [`process`]: the one processing trait the blocks share.
//! - [`linalg`]: the small fixed-size matrix helpers the above need, and the one Cholesky.
//! - [`rng`]: counter-based SplitMix64 + Box-Muller random numbers (the simulator's and the
//!   self-test's), bit-identical on every platform.
//!
//! Features: `alloc` adds heap-backed variants (runtime-sized buffers, the batch reference form);
//! `std` (default) implies `alloc`.
#![cfg_attr(not(any(test, feature = "std")), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod accel;
pub mod calib;
pub mod chain;
pub mod fault;
pub mod frame;
pub mod fuse;
pub mod horizon;
pub mod kalman;
pub mod linalg;
pub mod process;
pub mod real;
pub mod rng;
pub mod ufir;
pub mod units;

pub use process::Process;
pub use real::Real;
