//! Whether the UFIR horizon N suits the log it filters, from the log's own motion (the residual
//! rule of [`crate::horizon`], `mimu_core::horizon::residual_rule`), for the filter of the
//! order K and shift p the log is fused with.
//!
//! On the fused rate of the log (fused as the calibration says), per body axis `a` with white
//! noise variance `sigma_v,a^2` (from the calibration's ARW), the filter's output `x_n` is the
//! estimate of time n + p, and the residual rule estimates its mean square error as
//!
//! ```text
//! V^2(N, p) = mean_n (y_{n+p} - x_n)^2
//! MSE(N, p) = V^2(N, p) - sigma_v^2 + 2 sigma_v^2 h_{-p}   (h_{-p} = NPG(N, p) for p <= 0, 0 for p > 0)
//! ```
//!
//! summed over the axes (`mimu_core::horizon::residual_mse` derives it). Of it
//! `sigma_v^2 NPG(N, p)` (`NPG = sum_j h_j^2` of the shifted taps) is the noise the filter
//! passes, the rest `MSE - sigma_v^2 NPG` the error of its lag on this motion; the noise it
//! removes is `sigma_v^2 (1 - NPG(N, p))`. The lag error exceeds the noise removed exactly when
//! `MSE(N, p) > sigma_v^2`: the filtered rate is then worse than layer 1 alone. The shift moves
//! the lag: for K = 1 a linear trend is estimated with the bias `-a ((N-1)/2 + p)`, none for the
//! centred moving average `p = -(N-1)/2`. `--horizon auto` takes the N of the smallest
//! `MSE(N, p)` over the horizons the filter accepts for p (`N >= max(K + 1, 1 - p)`,
//! `mimu_core::horizon::shortest_horizon`).
//!
//! The figures are in (deg/s)^2; [`HorizonCheck::in_unit2`] gives them in the log's unit.
use std::path::Path;

use mimu_core::horizon::{npg, residual_rule, shortest_horizon};
use mimu_core::ufir::PolyConfig;
use mimu_io::GyroUnit;

use crate::error::{Error, Result, fail};
use crate::horizon_noise::{from_calib, fuse_series};
use crate::methods::Loaded;

/// The horizon N of the filter of shift p against the log's own motion.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizonCheck {
    /// The horizon checked (none for `auto`).
    pub horizon: Option<usize>,
    /// The shift p the filter runs with \[samples\].
    pub shift: i32,
    /// The NPG `sum_j h_j^2` of the checked filter (order K, N, p).
    pub npg: Option<f64>,
    /// Its summed MSE estimate `MSE(N, p)` \[(deg/s)^2\].
    pub mse_dps2: Option<f64>,
    /// The fused white noise, summed over the axes, `sum_a sigma_v,a^2` \[(deg/s)^2\].
    pub noise_dps2: f64,
    /// The residual rule's N over `max(K + 1, 1 - p) ..= max_horizon` and its MSE
    /// \[(deg/s)^2\].
    pub best: (usize, f64),
    /// The log's gyro unit, for [`HorizonCheck::in_unit2`].
    pub unit: GyroUnit,
}

impl HorizonCheck {
    /// Whether the lag error at the checked horizon exceeds the noise it removes.
    pub fn lag_exceeds_noise(&self) -> bool {
        self.mse_dps2.is_some_and(|m| m > self.noise_dps2)
    }

    /// The error of the checked filter's lag on the motion, `MSE(N, p) - sigma_v^2 NPG(N, p)`
    /// summed over the axes \[(deg/s)^2\].
    pub fn lag_error_dps2(&self) -> Option<f64> {
        Some(self.mse_dps2? - self.noise_dps2 * self.npg?)
    }

    /// The white noise the checked filter removes, `sigma_v^2 (1 - NPG(N, p))` summed over the
    /// axes \[(deg/s)^2\] (negative when it amplifies the noise: p > 0 predicts).
    pub fn noise_removed_dps2(&self) -> Option<f64> {
        Some(self.noise_dps2 * (1.0 - self.npg?))
    }

    /// A figure of the check in (deg/s)^2, in the square of the log's unit.
    pub fn in_unit2(&self, dps2: f64) -> f64 {
        dps2 * GyroUnit::DegPerS.factor_to(self.unit).powi(2)
    }
}

/// Checks `horizon` (or, `None`, only finds the best one up to `max_horizon`) for the UFIR of
/// `order` and `shift` on `log`, its noise from the calibration at `calib` read at `rate_hz`.
/// The search runs over the horizons the filter accepts for `shift`, up to `max_horizon` (or,
/// if longer, `horizon` or the shortest accepted). `None` if the log is too short for the
/// longest horizon. A `horizon` the filter refuses for `order` and `shift` is an error naming
/// the options.
pub fn check_horizon(
    log: &Loaded,
    calib: &Path,
    rate_hz: f64,
    order: usize,
    shift: i32,
    horizon: Option<usize>,
    max_horizon: usize,
) -> Result<Option<HorizonCheck>> {
    let shortest = shortest_horizon(order, shift);
    let options = |n: usize| PolyConfig {
        order,
        horizon: n,
        shift,
    };
    let given = horizon.map(|n| (n, options(n)));
    for (n, cfg) in given.iter().copied().chain([(shortest, options(shortest))]) {
        cfg.validate(usize::MAX).map_err(|e| {
            Error::invalid(format!(
                "--order {order} --horizon {n} --shift {shift}: {e}"
            ))
        })?;
    }
    let noise = from_calib(calib, rate_hz)?;
    if noise.fuse.bias.len() != log.imu_count {
        fail!(
            "{}: {} IMUs, but the log has {}",
            calib.display(),
            noise.fuse.bias.len(),
            log.imu_count
        );
    }
    let fused = fuse_series(log, &noise.fuse);
    let ch: Vec<(&[f64], f64)> = (0..3).map(|a| (&fused[a][..], noise.sigma_v2[a])).collect();
    let rule = |h: &[usize]| {
        residual_rule(&ch, order, shift, h).map_err(|e| Error::invalid(e.to_string()))
    };
    let longest = max_horizon.max(horizon.unwrap_or(0)).max(shortest);
    let horizons: Vec<usize> = (shortest..=longest).collect();
    let Some(best) = rule(&horizons)? else {
        return Ok(None);
    };
    let (mse, gain) = match given {
        Some((n, cfg)) => (
            rule(&[n])?.map(|r| r.1),
            Some(npg(&cfg).map_err(|e| Error::invalid(e.to_string()))?),
        ),
        None => (None, None),
    };
    Ok(Some(HorizonCheck {
        horizon,
        shift,
        npg: gain,
        mse_dps2: mse,
        noise_dps2: noise.sigma_v2.iter().sum(),
        best,
        unit: log.unit,
    }))
}
