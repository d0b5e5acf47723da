//! The full per-frame pipeline, used by the MCU firmware and by the host `mimu fuse`.
//!
//! Per frame, in this order:
//!
//! 1. per sensor i, bias removal in the sensor frame: `y_i - b_i` ([`SensorCalib::bias_dps`]);
//! 2. rotation into the body frame: `R_i (y_i - b_i)` ([`SensorCalib::rotation`]); a body axis
//!    of sensor i is valid only if every sensor axis it draws on (nonzero entry of the row of
//!    R_i) is valid and finite;
//! 3. layer 1, MMSE fusion over the valid sensors per axis (eqs 8-10), diagonal or joint;
//! 4. layer 2, one polynomial UFIR filter per axis (default K = 1, N = 30: the paper's).
//!
//! An axis with no valid sensor in a frame does not push into its filter; the output holds the
//! previous filtered value on that axis and [`ChainOutput::filtered`] is `false` there.
//!
//! Fast path. Steps 1-3 are linear, so when every sensor axis of a frame is valid they collapse
//! into one precomputed map per body axis a,
//!
//! ```text
//! z_a = sum_i sum_k c_aik y_ik - d_a,   c_aik = w_ia R_i[a][k],   d_a = sum_i sum_k c_aik b_ik,
//! ```
//!
//! where `w_ia` are the fuser's weights for the all-valid frame (found once, at construction, by
//! fusing unit inputs: inverse-variance weights for the diagonal fuser, the GLS weights
//! `(1^T R^-1 1)^-1 1^T R^-1` for the joint one) and R_t is the all-valid fused covariance.
//! Zero coefficients (an axis-aligned mounting, even upside down) are skipped. This is what
//! keeps the chain cheap on an FPU-less Cortex-M3, where every f32 operation is a library call.
//! A frame with a masked sensor, or whose fast result is not finite (a non-finite reading),
//! takes the general path above; the two agree to rounding.
//!
//! [`CountsChain`] is the same chain from raw int16 counts, with the LSB scale folded into the
//! map and the all-valid path in fixed point (the firmware's per-frame path).
use core::fmt;

mod counts;
pub use counts::CountsChain;

use crate::calib::SensorCalib;
use crate::fuse::{DiagonalFuser, FuseError, Fused, JointFuser, SensorFrame};
use crate::process::Process;
use crate::real::Real;
use crate::ufir::{PolyConfig, PolyUfir, UfirError};

/// The fuser of a chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChainFuser<T, const S: usize> {
    /// Per-axis inverse variance (uncorrelated sensors).
    Diagonal(DiagonalFuser<T, S>),
    /// Joint covariance, GLS (correlated sensors).
    Joint(JointFuser<T, S>),
}

impl<T: Real, const S: usize> ChainFuser<T, S> {
    fn n_sensors(&self) -> usize {
        match self {
            Self::Diagonal(f) => f.n_sensors(),
            Self::Joint(f) => f.n_sensors(),
        }
    }

    fn fuse(&self, rates: &[[T; 3]], valid: &[[bool; 3]]) -> Result<Fused<T>, FuseError> {
        match self {
            Self::Diagonal(f) => f.fuse(rates, valid),
            Self::Joint(f) => f.fuse(rates, valid),
        }
    }
}

/// Why a chain could not be built or run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainError {
    /// A fuser configuration or call error.
    Fuse(FuseError),
    /// A filter configuration error.
    Ufir(UfirError),
    /// The fixed-point chain ([`CountsChain`]) runs layer 2 as the moving average only (K = 1).
    FixedPointOrder {
        /// The order asked for.
        order: usize,
    },
    /// The fixed-point chain cannot represent this calibration and scale (a non-positive or
    /// non-finite LSB scale, or coefficients too large for i32 even with 0 fractional bits).
    FixedPointRange,
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fuse(e) => write!(f, "fuser: {e}"),
            Self::Ufir(e) => write!(f, "filter: {e}"),
            Self::FixedPointOrder { order } => write!(
                f,
                "the fixed-point chain filters with K = 1 (the moving average), not K = {order}"
            ),
            Self::FixedPointRange => write!(
                f,
                "the fixed-point chain cannot represent this calibration and LSB scale"
            ),
        }
    }
}

impl core::error::Error for ChainError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Fuse(e) => Some(e),
            Self::Ufir(e) => Some(e),
            Self::FixedPointOrder { .. } | Self::FixedPointRange => None,
        }
    }
}

impl From<FuseError> for ChainError {
    fn from(e: FuseError) -> Self {
        Self::Fuse(e)
    }
}

impl From<UfirError> for ChainError {
    fn from(e: UfirError) -> Self {
        Self::Ufir(e)
    }
}

/// One output frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainOutput<T> {
    /// The filtered body rate per axis (deg/s): layer 2's output.
    pub rate_dps: [T; 3],
    /// Layer 1's output for this frame (fused rate, R_t, sensors used per axis).
    pub fused: Fused<T>,
    /// `false` on an axis that had no valid sensor in this frame (its rate is held).
    pub filtered: [bool; 3],
}

/// Bias removal -> rotation -> MMSE fusion -> per-axis UFIR, for up to `S` sensors and a
/// filter capacity of `CAP` samples; no heap, f32 or f64.
///
/// # Examples
/// ```
/// use mimu_core::calib::SensorCalib;
/// use mimu_core::chain::FusionChain;
/// use mimu_core::frame::Rotation;
/// use mimu_core::ufir::PolyConfig;
/// let up = SensorCalib { bias_dps: [0.5f32, 0.0, 0.0], variance_dps2: [0.02; 3], rotation: Rotation::identity() };
/// let flipped = SensorCalib {
///     bias_dps: [0.0, 0.0, -0.3],
///     variance_dps2: [0.02; 3],
///     rotation: Rotation::new([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]).unwrap(),
/// };
/// let mut chain = FusionChain::<f32, 4, 32>::new(&[up, flipped], PolyConfig::default()).unwrap();
/// let mut out = None;
/// for _ in 0..40 {
///     // body rate (10, 0, 0) and (0, 0, 10) seen by an upright and an upside-down sensor
///     out = Some(chain.process_frame(&[[10.5, 0.0, 10.0], [10.0, 0.0, -10.3]], &[[true; 3]; 2]).unwrap());
/// }
/// let out = out.unwrap();
/// assert!((out.rate_dps[0] - 10.0).abs() < 1e-4 && (out.rate_dps[2] - 10.0).abs() < 1e-4);
/// assert_eq!(out.fused.used, [2, 2, 2]);
/// assert!((out.fused.variance[0] - 0.01).abs() < 1e-7);
/// ```
#[derive(Clone, Debug)]
pub struct FusionChain<T, const S: usize, const CAP: usize> {
    calib: [SensorCalib<T>; S],
    fuser: ChainFuser<T, S>,
    filters: [PolyUfir<T, CAP>; 3],
    last: [T; 3],
    fast: AllValidMap<T, S>,
}

/// Steps 1-3 of the chain for a frame in which every sensor axis is valid: one linear map per
/// body axis (see the module docs).
#[derive(Clone, Copy, Debug)]
struct AllValidMap<T, const S: usize> {
    /// `c[a][i][k] = w_ia R_i[a][k]`.
    coef: [[[T; 3]; S]; 3],
    /// `coef != 0`, decided once so the per-frame loop compares no floats.
    nonzero: [[[bool; 3]; S]; 3],
    /// `d_a = sum_ik c[a][i][k] b_ik`.
    offset: [T; 3],
    /// R_t of the all-valid frame.
    variance: [T; 3],
}

impl<T: Real, const S: usize> AllValidMap<T, S> {
    fn new(calib: &[SensorCalib<T>], fuser: &ChainFuser<T, S>) -> Result<Self, FuseError> {
        let n = calib.len();
        let all = [[true; 3]; S];
        let mut unit = [[T::zero(); 3]; S];
        let mut map = Self {
            coef: [[[T::zero(); 3]; S]; 3],
            nonzero: [[[false; 3]; S]; 3],
            offset: [T::zero(); 3],
            variance: fuser.fuse(&unit[..n], &all[..n])?.variance,
        };
        for i in 0..n {
            unit[i] = [T::one(); 3];
            let w = fuser.fuse(&unit[..n], &all[..n])?.rate;
            unit[i] = [T::zero(); 3];
            let m = calib[i].rotation.matrix();
            for a in 0..3 {
                for k in 0..3 {
                    let c = w[a] * m[a][k];
                    map.coef[a][i][k] = c;
                    map.nonzero[a][i][k] = c != T::zero();
                    map.offset[a] = map.offset[a] + c * calib[i].bias_dps[k];
                }
            }
        }
        Ok(map)
    }

    /// The fused rate of an all-valid frame; `None` if it is not finite.
    #[inline]
    fn fuse(&self, raw_dps: &[[T; 3]]) -> Option<[T; 3]> {
        let mut z = [T::zero(); 3];
        for a in 0..3 {
            let mut s = -self.offset[a];
            for (i, y) in raw_dps.iter().enumerate() {
                for k in 0..3 {
                    if self.nonzero[a][i][k] {
                        s = s + self.coef[a][i][k] * y[k];
                    }
                }
            }
            if !s.is_finite() {
                return None;
            }
            z[a] = s;
        }
        Some(z)
    }
}

impl<T: Real, const S: usize, const CAP: usize> FusionChain<T, S, CAP> {
    /// A chain with the diagonal (inverse-variance) fuser from each sensor's `variance_dps2`.
    /// 1 <= `sensors.len()` <= S.
    pub fn new(sensors: &[SensorCalib<T>], filter: PolyConfig) -> Result<Self, ChainError> {
        let mut var = [[T::one(); 3]; S];
        if sensors.len() > S {
            return Err(FuseError::TooManySensors {
                n_sensors: sensors.len(),
                capacity: S,
            }
            .into());
        }
        for (v, s) in var.iter_mut().zip(sensors) {
            *v = s.variance_dps2;
        }
        let fuser = DiagonalFuser::new(&var[..sensors.len()])?;
        Self::with_fuser(sensors, ChainFuser::Diagonal(fuser), filter)
    }

    /// A chain with a given fuser (e.g. [`ChainFuser::Joint`] for correlated sensors); the
    /// sensors' `variance_dps2` are then unused. The fuser's sensor count must equal
    /// `sensors.len()`.
    pub fn with_fuser(
        sensors: &[SensorCalib<T>],
        fuser: ChainFuser<T, S>,
        filter: PolyConfig,
    ) -> Result<Self, ChainError> {
        let n = sensors.len();
        crate::fuse::check_sensor_count(n, S)?;
        crate::fuse::check_len("fuser sensors", n, fuser.n_sensors())?;
        let f = PolyUfir::<T, CAP>::new(filter)?;
        let mut calib = [SensorCalib {
            bias_dps: [T::zero(); 3],
            variance_dps2: [T::one(); 3],
            rotation: crate::frame::Rotation::identity(),
        }; S];
        calib[..n].copy_from_slice(sensors);
        let fast = AllValidMap::new(&calib[..n], &fuser)?;
        Ok(Self {
            calib,
            fuser,
            filters: [f.clone(), f.clone(), f],
            last: [T::zero(); 3],
            fast,
        })
    }

    /// The number of sensors.
    pub fn n_sensors(&self) -> usize {
        self.fuser.n_sensors()
    }

    /// The filter configuration.
    pub fn filter_config(&self) -> &PolyConfig {
        self.filters[0].config()
    }

    /// Forgets the filters' history.
    pub fn reset(&mut self) {
        for f in &mut self.filters {
            f.reset();
        }
        self.last = [T::zero(); 3];
    }

    /// Runs one frame: `raw_dps[i]` is sensor i's raw rate (deg/s, sensor frame) and
    /// `valid[i]` its validity per sensor axis. Both have [`Self::n_sensors`] entries.
    pub fn process_frame(
        &mut self,
        raw_dps: &[[T; 3]],
        valid: &[[bool; 3]],
    ) -> Result<ChainOutput<T>, ChainError> {
        let fused = self.fuse(raw_dps, valid)?;
        let mut filtered = [false; 3];
        for a in 0..3 {
            if fused.used[a] > 0 {
                self.last[a] = self.filters[a].push(fused.rate[a]);
                filtered[a] = true;
            }
        }
        Ok(ChainOutput {
            rate_dps: self.last,
            fused,
            filtered,
        })
    }

    /// Steps 1-3 alone (layer 1, no filtering): the all-valid map when every sensor axis is
    /// valid and the result finite, the general path otherwise. Same arguments as
    /// [`Self::process_frame`].
    pub fn fuse(&self, raw_dps: &[[T; 3]], valid: &[[bool; 3]]) -> Result<Fused<T>, ChainError> {
        let n = self.n_sensors();
        crate::fuse::check_len("rates", n, raw_dps.len())?;
        crate::fuse::check_len("valid", n, valid.len())?;
        let all_valid = valid.iter().all(|v| v[0] && v[1] && v[2]);
        match all_valid.then(|| self.fast.fuse(raw_dps)).flatten() {
            Some(rate) => Ok(Fused {
                rate,
                variance: self.fast.variance,
                used: [n; 3],
            }),
            None => self.fuse_general(raw_dps, valid),
        }
    }

    /// Steps 1-3 one by one, with the validity mask (lengths checked by the caller).
    fn fuse_general(
        &self,
        raw_dps: &[[T; 3]],
        valid: &[[bool; 3]],
    ) -> Result<Fused<T>, ChainError> {
        let n = self.n_sensors();
        let mut body = [[T::zero(); 3]; S];
        let mut body_valid = [[false; 3]; S];
        for i in 0..n {
            let c = &self.calib[i];
            body[i] = c.correct(raw_dps[i]);
            let m = c.rotation.matrix();
            for a in 0..3 {
                body_valid[i][a] = (0..3)
                    .all(|k| m[a][k] == T::zero() || (valid[i][k] && raw_dps[i][k].is_finite()));
            }
        }
        Ok(self.fuser.fuse(&body[..n], &body_valid[..n])?)
    }
}

impl<'a, T: Real, const S: usize, const CAP: usize>
    Process<SensorFrame<'a, T>, Result<ChainOutput<T>, ChainError>> for FusionChain<T, S, CAP>
{
    fn process(&mut self, x: SensorFrame<'a, T>) -> Result<ChainOutput<T>, ChainError> {
        self.process_frame(x.rates, x.valid)
    }
}
