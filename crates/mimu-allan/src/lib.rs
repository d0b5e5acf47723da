//! Allan-family deviations that match Stable32, with Greenhall confidence intervals and the
//! IEEE Std 952 noise terms (quantization, angle random walk, bias instability, rate random
//! walk, rate ramp), fast enough for day-long logs.
//!
//! The pipeline: samples -> [`Phase`] (rate integrated in place, DESIGN.md "Allan variance")
//! -> [`analyze`] (deviations of [`Deviation`] on a [`TauGrid`], each point with its term count
//! `n`, noise type alpha, edf and chi-squared bounds) -> [`fit::weighted_fit`] or
//! [`fit::slope_lines`] (noise terms with bounds). [`analyze_many`] runs channels in parallel.
//!
//! # Examples
//! ```
//! use mimu_allan::{analyze, fit, Deviation, Options, Phase, TauGrid};
//! // 10 minutes of 100 Hz white rate noise from a small LCG (uniform, sigma = 1/sqrt(12) deg/s)
//! let mut s = 7u64;
//! let y: Vec<f64> = (0..60_000).map(|_| {
//!     s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
//! }).collect();
//! let phase = Phase::from_rate(y, 100.0).unwrap();
//! let a = analyze(&phase, &Options::default()).unwrap();
//! let oadev = a.curve(Deviation::Oadev).unwrap();
//! let terms = fit::weighted_fit(&oadev.points, 0.683, &fit::TermUnits::for_rate_unit("deg/s"));
//! // ARW = sigma / sqrt(rate) = 0.2887 / 10 deg/sqrt(s)
//! let arw = terms.arw.value.unwrap();
//! assert!((arw / 0.028868 - 1.0).abs() < 0.02, "{arw}");
//! assert!(terms.arw.ci_low.unwrap() < arw && arw < terms.arw.ci_high.unwrap());
//! ```
pub mod analysis;
pub mod covariance;
pub mod dev;
pub mod edf;
mod error;
pub mod fit;
pub mod input;
pub mod noise_id;
pub mod phase;
pub mod tau;
pub mod threads;

pub use analysis::{
    Analysis, Curve, Options, Point, analyze, analyze_many, analyze_many_threads, analyze_threads,
};
pub use dev::{Deviation, deviation_at, deviations_at_threads};
pub use edf::{DEFAULT_CONFIDENCE, chi2_bounds, edf};
pub use error::AllanError;
pub use fit::{NoiseTerms, Term, TermUnits};
pub use phase::{DataKind, Phase};
pub use tau::{DroppedTau, TauGrid, resolve_taus};
