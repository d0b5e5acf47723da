//! mimu as a library: the procedures the `mimu` command runs, for programs and bindings.
//!
//! - [`accel_stage`]: the accelerometers fused beside the rate (lever arms from the calibration's
//!   positions, the centred angular acceleration), and their spread before and after.
//! - [`allan_channels`]: the channels `mimu allan` analyses, picked and with their units.
//! - [`allan_input`]: any log as named channels for the Allan analysis (stamped streams sample by
//!   sample, gaps found while reading, the rate from integer stamps).
//! - [`allan_report`]: the analysis of named channels and its JSON and table;
//!   [`allan_kalibr`]: its Kalibr `imu.yaml` per IMU (or in the chain layout).
//! - [`calib_check`]: a calibration checked against the log it is applied to (rate, unit).
//! - [`calibrate`]: bias and noise terms per IMU and axis from a static log, rotations from a
//!   Kalibr chain.
//! - [`methods`]: the calibration as per-sensor corrections, the Kalman baseline's tuning, and
//!   every fusion method over a log in memory.
//! - [`paths`]: no output of a run is one of its inputs (by file identity, not spelling).
//! - [`pipeline`]: bias, rotation, layer 1 (MMSE or fault-tolerant), layer 2 (UFIR), Kalman,
//!   built once from a calibration and run frame by frame ([`fault_stage`]: the fault layer).
//! - [`compare`]: every method scored on the same log (ARW, bias instability, std, RMS error,
//!   lag, CPU), against a [`truth`] read by column names with its time base aligned.
//! - [`filter_table`]: the UFIR filter over every column of a CSV, streamed.
//! - [`horizon`]: the table of UFIR horizons and the three rules that choose N;
//!   [`horizon_noise`]: the fused noise statistics they use; [`horizon_check`]: N against a
//!   log's own motion (`mimu fuse --horizon auto`).
//! - [`info`]: what a log holds, in one streaming pass (statistics, saturation, stuck runs,
//!   intervals, integrated sections).
//! - [`record`]: the board's live stream (serial, TCP, stdin) written as a mimu log.
//! - [`simulate`]: a seeded array simulation written as a log and its truth.
//! - [`static_detect`]: the stretches of a log at rest (moving variance against the white noise).
//! - [`saturation`]: the clip level of the part (32767 LSB at its full scale).
//! - [`reproduce`]: the paper's experiments, report and figures; [`plot`]: the figures (SVG or
//!   PNG with an embedded font: Allan deviations, time series, horizon curves).
//!
//! The numerics live in the sub-crates it re-exports: [`core`] (`no_std` estimation: MMSE
//! fuser eqs 8-10, iterative UFIR eqs 18-21, Kalman, fault detection), [`allan`] (Allan-family
//! deviations, eqs 23-26), [`io`] (every log format) and [`sim`] (the array simulator).
pub mod accel_stage;
pub mod allan_channels;
pub mod allan_input;
pub mod allan_kalibr;
pub mod allan_motion;
pub mod allan_report;
pub mod calib_check;
pub mod calibrate;
pub mod compare;
mod error;
pub mod fault_stage;
pub mod filter_table;
pub mod horizon;
pub mod horizon_check;
pub mod horizon_noise;
pub mod info;
pub mod methods;
pub mod paths;
pub mod pipeline;
pub mod plot;
pub mod record;
pub mod reproduce;
pub mod saturation;
pub mod simulate;
pub mod static_detect;
pub mod truth;

pub use error::{Error, Result};
pub use mimu_allan as allan;
pub use mimu_core as core;
pub use mimu_io as io;
pub use mimu_sim as sim;
