//! Fault-tolerant fusion: online detection, isolation and exclusion of faulty sensors, with
//! adaptive measurement variances. `no_std`, no heap, bounded memory (const generics).
//!
//! The fuser of [`crate::fuse`] trusts every sensor it is given. Real arrays lose sensors: an
//! output sticks, hits the rail, jumps, gets noisy, drifts away, or stops answering on the bus.
//! [`FaultTolerantFuser`] wraps the MMSE fuser (eqs 8-9, per axis) with a detector that leaves
//! such a sensor out and reports every decision as a [`FaultEvent`].
//!
//! # The disagreement model of a real array in motion
//!
//! Simulated white noise is not what real arrays show in motion. Measured on the 5-IMU robot
//! logs (`tests/data/multi-imu-5-robot`, readings interpolated onto a common grid from
//! unaligned stamps at 104 Hz): the healthy sensors' leave-one-out residuals are 0.0004 rad/s
//! at rest but 0.003-0.09 rad/s in motion, against a calibrated 0.005 rad/s per sample. Their
//! rms grows with the angular acceleration (about `1.1 ms |d omega/dt|` on the walking run),
//! hardly with the rate; on the driving run, 40 Hz vibration near the Nyquist frequency makes
//! one sensor, sampled at another phase, differ by up to 0.09 rad/s; and each sensor keeps a
//! relative scale and misalignment of up to a few percent after the chain's rotation. The
//! detector models each of these, none of them as a tolerance growing with the rate (which
//! would hide a bias step on a turning array):
//!
//! 1. A learned relative model per sensor i: `y_i - z~_-i ~ Theta_i z~_-i`, Theta_i a 3x3
//!    matrix (relative scale and misalignment), z~_-i the raw leave-one-out consensus on all
//!    three axes (the uncorrected readings of the others, weights below). Recursive least
//!    squares with one 3x3 covariance P_i for the three axes (they share the regressor
//!    phi = z~_-i) and noise v = the mean predicted residual variance of the three axes:
//!
//!    ```text
//!    K = P phi / (v + phi^T P phi)       Theta_a <- Theta_a + K^T (y_a - z~_a - Theta_a phi)
//!    P <- (P - K phi^T P) / lambda,      P_0 = sigma_theta^2 I,   P_bb <= sigma_theta^2
//!    ```
//!
//!    (`sigma_theta` = [`FaultConfig::relative_prior`], `lambda = 1 - 1/(T rate)` with T =
//!    [`FaultConfig::relative_memory_s`]; v from the mean test's variances V' below, without the
//!    zero-mean stamp term, so the model follows a sensor's scale error within seconds; a
//!    variance above the prior's is scaled back, row and column, which keeps P positive
//!    definite and stops wind-up without excitation). Only the consensus axes above 10
//!    residual standard deviations enter phi (the others are set to 0): noise in a regressor
//!    would bias its coefficient toward -1 (errors in variables; under 1 % at that level). The
//!    model learns only in frames where no included sensor alarms and no residual exceeds 5
//!    sigma, so a fault cannot teach the detector to accept it. The tests
//!    and the fusion use the corrected readings `y^_i = y_i - Theta_i z~_-i`; since the
//!    relative coefficients of the sensors sum to about zero, the fused rate is about that of
//!    the raw readings.
//! 2. A common disagreement variance E_a per axis from the robust spread of the corrected
//!    readings of the m included sensors, which a single faulty sensor hardly moves:
//!
//!    ```text
//!    s_k^2 = (1.4826 MAD_k)^2 c_m,     S_a <- S_a + g (s_k^2 - S_a)  (g = 1/8)
//!    E_a = max(0, S_a - 2 mean_i R_i)
//!    ```
//!
//!    (c_m makes `(1.4826 MAD)^2` of m normal values unbiased; the median of 3 or more is
//!    robust to one outlier; the floor of twice the sensors' variance keeps E at 0 on white
//!    noise, where S fluctuates by about 40 %.)
//! 3. A time-alignment term `(tau |d omega/dt|)^2`, tau = [`FaultConfig::stamp_error_s`] (0
//!    for sensors sampled together, as on the firmware; half the grid period for readings
//!    interpolated from unaligned stamps), with `|d omega/dt|` the norm over the three axes of
//!    the change of the fused rate (a preliminary fusion of this frame's corrected readings
//!    minus the last output, times the rate): vibration on one axis shifts the interpolation
//!    error of every axis.
//!
//! Each sensor's per-sample variance at sample k is then
//!
//! ```text
//! V_i,k = R_i + X_a,k,      X_a,k = E_a,k + tau^2 |d omega/dt|_k^2
//! ```
//!
//! with R_i its own adapted variance (below); X is kept per slot of the window, so the
//! windows recomputed after an exclusion use the values of their time. V_i is the variance of
//! a single sample: the variance test and the fusion weights use it. It is pessimistic for a
//! mean over many samples: the stamp term and vibration are zero-mean and change sign within
//! tens of milliseconds (measured on the driving run: the normalised residuals have a std of
//! 0.14-0.40, not 1), while a sensor's own relative error (an unlearnt scale in a turn, a mount
//! that flexes) persists. The mean test therefore has its own model of the variance of a
//! window mean (below).
//!
//! # Detection (per sensor i, body axis a, sample k)
//!
//! Leave-one-out residual of the corrected readings against the fusion of the *other* included
//! sensors, with its predicted variance (inverse-variance weights w_j = 1/V_j, eqs 8-9 over
//! j != i):
//!
//! ```text
//! z_-i = sum_{j != i} w_j y^_j / sum_{j != i} w_j      V_-i = 1 / sum_{j != i} w_j
//! r_i  = y^_i - z_-i,   q_i = 1 / sqrt(V_i + V_-i),   u_i = r_i q_i  ~ N(0, 1)
//! ```
//!
//! The variance test over the last W samples (n of them with a residual):
//!
//! ```text
//! T_var  =  sum u^2               ~ chi2(n)   a variance jump: noise burst (any large fault)
//! ```
//!
//! The mean test, over three windows L = W, W/2 and W/4 (a shorter one reaches a step's full
//! size sooner, a longer one averages more disagreement away), with the per-sample variance
//! without the stamp term and with a share beta of E_a, `V'_i = R_i + beta E_a`,
//! `q'_i = 1 / sqrt(V'_i + V'_-i)`:
//!
//! ```text
//! m_i,L = sum r q'^2 / sum q'^2            the weighted mean residual of the window
//! T_mean,L = m_i,L^2 / (1 / sum q'^2 + k_L max(c E_w,L, O_i,L))  ~ chi2(1)
//! ```
//!
//! beta ([`FaultConfig::mean_common_share`], 0.35) because E_a is mostly vibration, which
//! averages out within a window: counted whole, as before, it made the white standard error of
//! W/4 on the driving run 0.011 rad/s, a fifth of the 0.05 rad/s step. c
//! ([`FaultConfig::window_common_weight`], 0.35) because E_w, the spread of the sensors'
//! window means, grows during a fault (the faulty sensor pulls the others' leave-one-out means
//! unequally, through their relative models) while O_i, learnt slowly, does not.
//!
//! - E_w,L, the common disagreement of window means: the squared robust spread of the
//!   included sensors' window means (`(1.4826 MAD)^2 c_m`, at least 3 sensors), smoothed with
//!   gain 1/8 per frame, minus twice their mean `1 / sum q'^2` (never below 0). With 5 or more
//!   window means, sensor i's E_w leaves its own mean out (the spread of the others'): a faulty
//!   sensor's mean would widen the allowance it is tested against. (With fewer, as on a
//!   4-sensor board, the MAD of 3 values is too unsteady, and all of them count.) On the robot
//!   logs this took the 0.05 rad/s step cases within 0.3 s from 58 to 60 of 60 (held-out onsets:
//!   63 to 65 of 66);
//! - O_i,L, the sensor's own disagreement of window means: `m_i,L^2 - 1 / sum q'^2` smoothed
//!   over 10 s (gain g = 1 / (10 s rate)) while the sensor does not alarm, each value
//!   winsorised at the readmission quantile c (chi2(1) at [`FaultConfig::readmit_probability`],
//!   6.63) of the window's variance *without* the margin, `1 / sum q'^2 + O_i,L`. O_i,L thus
//!   grows by at most the factor `1 + g (c - 1)` per frame, 76 % per second, so that a fault
//!   building up below the threshold is learnt slowly. (Winsorising at c times the margined
//!   variance, as before, let O_i grow by 6 % per frame: a drift of 0.01 rad/s per s on the
//!   driving run was learnt until it reached 0.10 rad/s; now it is excluded at 0.013 rad/s.)
//! - k_L, the margin for window means heavier-tailed than normal
//!   ([`FaultConfig::mean_margins`]): by default 6 for W, 17 for W/2 and 18 for W/4, at or
//!   above the smallest values at which both healthy robot runs, all ten of their 4-IMU subsets
//!   and the 126 step cases of the robot tests exclude no healthy IMU (5, 17 and 16; 4, 16 and 14
//!   exclude one: the driving run's mounts flex, imu4 and imu5 depart by up to 0.03 rad/s for
//!   50 ms at 31.6-31.8 and 51 s; `bench/fault/run.sh` measures any set). At the robot logs'
//!   100 Hz, W/4 is 0.16 s.
//!
//! What limits a step's detection on the robot logs is this variance model, not the data
//! (measured with [`FaultTolerantFuser::trace`], `mimu fuse --fault-trace`,
//! `bench/fault/trace.py`): a healthy IMU's residual after the relative model, integrated over
//! any window of 4 to 128 samples, turns at most 4 mrad for imu3 (3.3-10.8 mrad for the
//! others), which a 0.05 rad/s step outgrows in 0.08-0.16 s; but 0.3 s after the slowest
//! onsets the windows W/2 and W/4 alarm only at 1.4-3.1 times the step, through the white
//! standard error (with E_a) on the driving run and k_L E_w on the walking run, as they were
//! counted before beta and c (56 of 60 step onsets excluded within 0.3 s, the slowest after
//! 0.47 s). With beta = c = 0.35: 58 within 0.3 s, the slowest after 0.336 s; with each
//! sensor's own mean left out of its E_w and the margins above: 60, the slowest after 0.291 s
//! (65 of 66 at the held-out onsets, the slowest after 0.321 s).
//!
//! An alarm is raised when a statistic of an included sensor exceeds its upper quantile at the
//! per-sample false-alarm probability `p_fa` ([`FaultConfig::false_alarm_probability`]; each
//! mean window at `p_fa / 3`). A faulty sensor pulls every leave-one-out residual of the others
//! by `d w_i / sum w`. When the worst alarming sensor's mean test raised the alarm (a bias), it
//! is the one excluded: its normalised window mean is the largest. Otherwise (a variance jump)
//! the sensor to exclude is chosen by solution separation: per axis and sample at most one, the
//! one whose removal leaves the most consistent set over the window,
//!
//! ```text
//! argmin_i  C(A \ i),   C(A) = sum_k sum_{j in A} (y_j - z_A)^2 / R_j  /  sum_k (|A_k| - 1)
//! ```
//!
//! and never so that fewer than [`FaultConfig::min_included`] sensors remain; the residual
//! windows are then recomputed without it. At that floor a swap is tried instead: an included
//! sensor for a statistically excluded one, if that at least halves C (with two sensors failing
//! at once the first choice can be a healthy one; it is swapped back and reported as
//! `transient`). Isolating f simultaneous faults in general needs 2f + 1 sensors.
//! A frame in which no included sensor of an axis has a reading is fused over the sensors that
//! are excluded only statistically (with their adapted variances) rather than left empty.
//! Hysteresis: an excluded sensor is readmitted only after both statistics stayed below their
//! quantiles at [`FaultConfig::readmit_probability`] for [`FaultConfig::readmit_samples`]
//! consecutive samples and its raw checks pass.
//!
//! Raw checks, which need no comparison and exclude at once (always allowed):
//! - *dead*: the validity mask false (no data, no ACK) or a non-finite value for
//!   [`FaultConfig::dead_samples`] consecutive samples (a single missing sample is just masked);
//! - *saturation*: `|y| >= saturation_dps` ([`FaultConfig::saturation_dps`]); that sample is
//!   masked at once;
//! - *stuck*: [`FaultConfig::stuck_samples`] consecutive bit-identical values (zero variance)
//!   while some other sensor's output moves (identical readings everywhere are a quiet truth)
//!   and the fused output moved by more than the calibrated std `sqrt(R_cal)` during the run
//!   (a sensor at rest whose noise is below its quantizer step reads one code for seconds). With
//!   white noise of std sigma and a quantizer step q, two successive samples are equal with
//!   probability about `q / (2 sqrt(pi) sigma)` (0.11 for the MPU9150 at 0.15 deg/s), so a run of
//!   20 happens by chance with probability ~1e-18 per sample.
//!
//! # Classification
//!
//! A statistical exclusion is classified [`FaultConfig::classify_samples`] samples after it (at
//! least W; the event is emitted then, carrying the sample at which the sensor was excluded).
//! Both lines are weighted least-squares lines `r = c + b t` through the raw residuals:
//! - *burst* if the weighted residual variance `v` about the line through the last W residuals
//!   (all after the exclusion, recomputed against the final inclusion set; weights q^2, the
//!   full V) exceeds its chi2(W-2)/(W-2) quantile at `p = 1e-3` (variance jump);
//! - else, from the line through all n residuals since the exclusion (weights q'^2, with its
//!   own measured scatter `v'` about the line, so the significance does not rest on V'):
//!   *ramp* if the slope is significant (`|b| / se(b) > z_{0.5e-3}`) and grows the mean
//!   residual (`b mean > 0`);
//! - else *step* if the weighted mean is significant (`|mean| sqrt(sum q'^2 / v') > z_{0.5e-3}`);
//! - else *transient* (the inconsistency vanished).
//!
//! (Weighting matters: a step normalised by the per-sample V, which swings with the angular
//! acceleration, scatters like a burst.)
//!
//! A raw condition present at that time (dead, saturation, stuck) takes precedence.
//!
//! # Adaptive variance
//!
//! The calibrated R_i (from the ARW, [`crate::calib::sample_variance_from_arw`]) may be wrong, or
//! a sensor may be worse than its siblings (Table 2 of the paper: Gz1's std is three times the
//! others' at 42 deg/s). Each block of W residuals gives `R^_i = var(r_i) - mean(V_-i + X_a)` (the
//! variance about the block mean, so a bias does not inflate it); the effective variance follows
//! in the log domain with a bounded step,
//!
//! ```text
//! ln R_i <- ln R_i + g clamp(ln(R^_i / R_i) + 1/(W-1), -ln 4, ln 4),   R_i in [R_cal rho_min, R_cal rho_max]
//! ```
//!
//! (`g` = [`FaultConfig::adapt_gain`], the `1/(W-1)` removes the bias of `E ln chi2/n`), so an
//! unequal sensor is down-weighted within a few seconds, while a single contaminated block moves
//! R by at most `4^g` (15 % at g = 0.1). The weights of eqs 8-9 and the tests use the adapted R.
//!
//! # Examples
//! ```
//! use mimu_core::fault::{FaultConfig, FaultKind, FaultTolerantFuser};
//! let cfg = FaultConfig::new(200.0);
//! let mut ft = FaultTolerantFuser::<f64, 4, 64>::new(&[[0.01; 3]; 4], cfg).unwrap();
//! let mut seed = 1u64;
//! let mut noise = || { // a small LCG, uniform with std 0.1
//!     seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3464
//! };
//! let mut events = Vec::new();
//! for k in 0..1000 {
//!     let mut y = [[0.0; 3]; 4];
//!     for s in &mut y { for v in s.iter_mut() { *v = 5.0 + noise(); } }
//!     if k >= 500 { y[2][0] += 3.0; } // sensor 2, x: a step bias jump at k = 500
//!     let f = ft.process_frame(&y, &[[true; 3]; 4]).unwrap();
//!     events.extend(ft.events());
//!     if k > 600 { assert_eq!(f.used[0], 3); assert!((f.rate[0] - 5.0).abs() < 0.3); }
//! }
//! assert_eq!(events.len(), 1);
//! let e = events[0];
//! assert_eq!((e.sensor, e.axis, e.kind), (2, 0, FaultKind::Step));
//! assert!(e.sample >= 500 && e.sample < 510);
//! ```
use core::fmt;

pub mod fuser;
pub mod stats;

pub use fuser::{ChannelStatus, ChannelTrace, FaultTolerantFuser, WindowTrace};

/// What went wrong with a sensor axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// No data (validity mask false, no ACK) or non-finite values.
    Dead,
    /// The output at the range limit.
    Saturation,
    /// The output frozen (zero variance).
    Stuck,
    /// A step bias jump (significant mean residual, no trend).
    Step,
    /// A noise burst (variance jump).
    Burst,
    /// A drift ramp (growing mean residual).
    Ramp,
    /// A statistical alarm whose cause had vanished by classification time.
    Transient,
}

impl FaultKind {
    /// A short lower-case name (`dead`, `saturation`, `stuck`, `step`, `burst`, `ramp`,
    /// `transient`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Dead => "dead",
            Self::Saturation => "saturation",
            Self::Stuck => "stuck",
            Self::Step => "step",
            Self::Burst => "burst",
            Self::Ramp => "ramp",
            Self::Transient => "transient",
        }
    }
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What the detector did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultAction {
    /// The sensor axis was left out of the fusion.
    Excluded,
    /// The sensor axis was taken back in.
    Readmitted,
}

impl fmt::Display for FaultAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Excluded => "excluded",
            Self::Readmitted => "readmitted",
        })
    }
}

/// One decision of the detector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultEvent {
    /// Sensor index (as given to the fuser).
    pub sensor: usize,
    /// Body axis (0 = x, 1 = y, 2 = z).
    pub axis: usize,
    /// Sample index (from 0, counting every frame given) at which the action took effect.
    pub sample: u64,
    /// Sample index at which the event was reported (later than `sample` for a classified
    /// statistical exclusion, by [`FaultConfig::classify_samples`]).
    pub reported_sample: u64,
    /// Excluded or readmitted.
    pub action: FaultAction,
    /// The fault (for a readmission: the fault it had been excluded for).
    pub kind: FaultKind,
    /// The effective variance R_i at the event ((deg/s)^2 for deg/s input).
    pub variance: f64,
}

impl FaultEvent {
    /// The time of `sample` in seconds at `rate_hz`.
    pub fn time_s(&self, rate_hz: f64) -> f64 {
        self.sample as f64 / rate_hz
    }
}

/// The default margins of the mean test on the disagreement of window means
/// ([`FaultConfig::mean_margins`]), `k_L` for the windows W, W/2 and W/4: real window means
/// are heavier-tailed than normal. Measured on the robot logs with `bench/fault/run.sh`
/// (both healthy runs, their ten 4-IMU subsets, and the 60 step onsets of the robot tests,
/// where no healthy IMU may be excluded), with [`MEAN_COMMON_SHARE`] and
/// [`WINDOW_COMMON_WEIGHT`] and each sensor's own window mean left out of its E_w: W needs 5
/// (4 excludes imu5 at 31.7 s in a subset), W/2 17 (16 excludes imu4 at 51.0 s in a held-out
/// step case, 15 in a tuning one), W/4 16 (14 excludes imu5 at 31.6 s in step cases). The
/// steps bound W/2 from above: at 6/17/18 all 60 tuning onsets are excluded within 0.3 s (the
/// worst after 0.291 s), at 6/18/18 59 (0.301 s), at 6/20/18 59 (0.330 s). W/2 has no room:
/// on another array, raise it for fewer false exclusions or lower it for faster steps
/// (`mimu fuse --fault-margins`). (6/12/18 before E_w left the own mean out, 6/18/16 before
/// beta and c.)
pub const MEAN_MARGINS: [f64; 3] = [6.0, 17.0, 18.0];

/// The default share beta of the per-sample common disagreement E_a in the mean test's
/// variance ([`FaultConfig::mean_common_share`]) and the default weight c of the common
/// disagreement of window means E_w ([`FaultConfig::window_common_weight`]). Measured on the
/// robot logs with `bench/fault/run.sh` (the same cases as [`MEAN_MARGINS`]), at the margins
/// 6/18/16 of that time: with both at 1 (the model before) 56 of the 60 step onsets are
/// excluded within 0.3 s, the worst after 0.467 s; at 0.35 and 0.35, 58, the worst after
/// 0.317 s, and still no healthy IMU. c = 0.3 excludes one (imu5 at 31.6 s in a step case);
/// beta = 0 lets E_w, then the only term for the common disagreement, follow the fault (55 of
/// 60, the worst after 0.625 s).
pub const MEAN_COMMON_SHARE: f64 = 0.35;

/// See [`MEAN_COMMON_SHARE`].
pub const WINDOW_COMMON_WEIGHT: f64 = 0.35;

/// Whether `k` can be a mean-test margin ([`FaultConfig::mean_margins`]): finite and at least 0.
pub fn valid_margin(k: f64) -> bool {
    k.is_finite() && k >= 0.0
}

/// Detector settings. Build with [`FaultConfig::new`] and change fields as needed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultConfig {
    /// Sample rate, Hz (used for the defaults and event times only).
    pub rate_hz: f64,
    /// Saturation level, in the input's unit (deg/s): `|y| >= saturation_dps` is saturated.
    /// Default 1980 deg/s: 99 % of the MPU9150's +-2000 deg/s range, whose largest code reads
    /// 32767 / 16.4 = 1997.99 deg/s. `f64::INFINITY` disables the check.
    pub saturation_dps: f64,
    /// Per-sample, per-test probability of a false exclusion of a healthy sensor axis (default
    /// 1e-7).
    pub false_alarm_probability: f64,
    /// Tail probability of the readmission thresholds (default 1e-2: readmitted once the
    /// statistics look ordinary).
    pub readmit_probability: f64,
    /// Consecutive clean samples needed for readmission (default: 1 s).
    pub readmit_samples: u32,
    /// Consecutive bit-identical values that make a sensor axis stuck (default 20).
    pub stuck_samples: u32,
    /// Consecutive missing values that make a sensor axis dead (default: 0.2 s, at least 4;
    /// shorter dropouts, common in real logs with stamp gaps, are only masked).
    pub dead_samples: u32,
    /// Samples after a statistical exclusion before it is classified (default: 0.5 s; the
    /// detector uses at least its window W).
    pub classify_samples: u32,
    /// Log-domain gain g of the variance adaptation per block of W samples (default 0.1; 0
    /// keeps the calibrated variances).
    pub adapt_gain: f64,
    /// Lowest adapted variance as a multiple of the calibrated one (default 0.25).
    pub adapt_min_ratio: f64,
    /// Highest adapted variance as a multiple of the calibrated one (default 1e4).
    pub adapt_max_ratio: f64,
    /// Statistical exclusions never leave fewer included sensors on an axis (default 2).
    pub min_included: usize,
    /// Time-alignment error tau of the readings, s (default 0: the sensors are sampled
    /// together). Readings interpolated onto a common grid from unaligned stamps differ by
    /// about `tau |d omega / dt|`; the CLI sets half the grid period for such logs.
    pub stamp_error_s: f64,
    /// Prior standard deviation of each coefficient of the learned relative model (relative
    /// scale and misalignment against the others; default 0.03; 0 turns the model off).
    pub relative_prior: f64,
    /// Memory of the relative model, s (default 300: forgetting factor `1 - 1/(300 rate)`).
    pub relative_memory_s: f64,
    /// The mean test's margins `k_L` on the disagreement of window means for the windows W,
    /// W/2 and W/4 (default [`MEAN_MARGINS`], measured on the robot logs: an array that
    /// disagrees more in motion may need larger ones, at the cost of slower step and drift
    /// detection).
    pub mean_margins: [f64; 3],
    /// The share of the per-sample common disagreement E_a in the mean test's per-sample
    /// variance, `V'_i = R_i + beta E_a` (0..=1, default [`MEAN_COMMON_SHARE`]): E_a is mostly
    /// vibration, which averages out within a window.
    pub mean_common_share: f64,
    /// The weight of the common disagreement of window means E_w against the sensor's own
    /// O_i under the margin, `k_L max(c E_w, O_i)` (0..=1, default [`WINDOW_COMMON_WEIGHT`]).
    pub window_common_weight: f64,
}

impl FaultConfig {
    /// The defaults for a sample rate of `rate_hz`.
    pub fn new(rate_hz: f64) -> Self {
        let per_s = |s: f64| {
            let n = num_traits::Float::round(s * rate_hz);
            if n.is_finite() && n >= 1.0 {
                n.min(u32::MAX as f64) as u32
            } else {
                1
            }
        };
        Self {
            rate_hz,
            saturation_dps: 1980.0,
            false_alarm_probability: 1e-7,
            readmit_probability: 1e-2,
            readmit_samples: per_s(1.0),
            stuck_samples: 20,
            dead_samples: per_s(0.2).max(4),
            classify_samples: per_s(0.5).max(8),
            adapt_gain: 0.1,
            adapt_min_ratio: 0.25,
            adapt_max_ratio: 1e4,
            min_included: 2,
            stamp_error_s: 0.0,
            relative_prior: 0.03,
            relative_memory_s: 300.0,
            mean_margins: MEAN_MARGINS,
            mean_common_share: MEAN_COMMON_SHARE,
            window_common_weight: WINDOW_COMMON_WEIGHT,
        }
    }

    /// Checks every field's range.
    ///
    /// ```
    /// use mimu_core::fault::{FaultConfig, FaultError};
    /// let mut cfg = FaultConfig::new(100.0);
    /// assert!(cfg.validate().is_ok());
    /// cfg.mean_common_share = 1.5;
    /// assert_eq!(cfg.validate(), Err(FaultError::InvalidConfig { field: "mean_common_share" }));
    /// cfg.mean_common_share = 0.0;
    /// cfg.window_common_weight = f64::NAN;
    /// assert_eq!(cfg.validate(), Err(FaultError::InvalidConfig { field: "window_common_weight" }));
    /// cfg.window_common_weight = 1.0;
    /// cfg.mean_margins[1] = -1.0;
    /// assert_eq!(cfg.validate(), Err(FaultError::InvalidConfig { field: "mean_margins" }));
    /// ```
    pub fn validate(&self) -> Result<(), FaultError> {
        let bad = |field: &'static str| Err(FaultError::InvalidConfig { field });
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return bad("rate_hz");
        }
        if self.saturation_dps.is_nan() || self.saturation_dps <= 0.0 {
            return bad("saturation_dps");
        }
        if !(self.false_alarm_probability > 0.0 && self.false_alarm_probability < 0.5) {
            return bad("false_alarm_probability");
        }
        if !(self.readmit_probability >= self.false_alarm_probability
            && self.readmit_probability < 1.0)
        {
            return bad("readmit_probability");
        }
        if self.stuck_samples < 2 {
            return bad("stuck_samples");
        }
        if self.dead_samples < 1 {
            return bad("dead_samples");
        }
        if self.classify_samples < 8 {
            return bad("classify_samples");
        }
        if !(self.adapt_gain >= 0.0 && self.adapt_gain <= 1.0) {
            return bad("adapt_gain");
        }
        if !(self.adapt_min_ratio > 0.0 && self.adapt_min_ratio <= 1.0) {
            return bad("adapt_min_ratio");
        }
        if !(self.adapt_max_ratio >= 1.0 && self.adapt_max_ratio.is_finite()) {
            return bad("adapt_max_ratio");
        }
        if self.min_included < 1 {
            return bad("min_included");
        }
        if !(self.stamp_error_s >= 0.0 && self.stamp_error_s.is_finite()) {
            return bad("stamp_error_s");
        }
        if !(self.relative_prior >= 0.0 && self.relative_prior <= 1.0) {
            return bad("relative_prior");
        }
        if !(self.relative_memory_s > 0.0 && self.relative_memory_s.is_finite()) {
            return bad("relative_memory_s");
        }
        if !self.mean_margins.into_iter().all(valid_margin) {
            return bad("mean_margins");
        }
        if !(0.0..=1.0).contains(&self.mean_common_share) {
            return bad("mean_common_share");
        }
        if !(0.0..=1.0).contains(&self.window_common_weight) {
            return bad("window_common_weight");
        }
        Ok(())
    }
}

/// Why a fault-tolerant fuser could not be built or run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultError {
    /// A configuration field out of range.
    InvalidConfig {
        /// The field.
        field: &'static str,
    },
    /// The window W is too short for the tests (W >= 16 needed).
    WindowTooShort {
        /// The window.
        window: usize,
    },
    /// The fuser configuration (sensor count, variances).
    Fuse(crate::fuse::FuseError),
}

impl fmt::Display for FaultError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidConfig { field } => write!(f, "fault detector: `{field}` out of range"),
            Self::WindowTooShort { window } => {
                write!(
                    f,
                    "fault detector: window W = {window} samples is shorter than 16"
                )
            }
            Self::Fuse(e) => write!(f, "fault detector: {e}"),
        }
    }
}

impl core::error::Error for FaultError {}

impl From<crate::fuse::FuseError> for FaultError {
    fn from(e: crate::fuse::FuseError) -> Self {
        Self::Fuse(e)
    }
}
