//! Whether the UFIR horizon N suits the log it filters, from the log's own motion (the residual
//! rule of [`crate::horizon`], `mimu_core::horizon::residual_rule`).
//!
//! On the fused rate of the log (fused as the calibration says), per body axis `a` with white
//! noise variance `sigma_v,a^2` (from the calibration's ARW), the residual rule estimates the
//! output's mean square error at N as `MSE(N) = V^2(N) - sigma_v^2 + 2 sigma_v^2 NPG(N)`, summed
//! over the axes. Of it `sigma_v^2 NPG(N)` is the noise the filter passes, the rest the error
//! of its lag on this motion; the noise it removes is `sigma_v^2 (1 - NPG(N))`. The lag error
//! exceeds the noise removed exactly when `MSE(N) > sigma_v^2`: the filtered rate is then worse
//! than layer 1 alone. `--horizon auto` takes the N of the smallest `MSE(N)`.
use std::path::Path;

use mimu_core::horizon::residual_rule;

use crate::error::{Error, Result, fail};
use crate::horizon_noise::{from_calib, fuse_series};
use crate::methods::Loaded;

/// The horizon N against the log's own motion.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizonCheck {
    /// The horizon checked (none for `auto`).
    pub horizon: Option<usize>,
    /// Its summed MSE estimate \[(deg/s)^2\].
    pub mse_dps2: Option<f64>,
    /// The fused white noise, summed over the axes, `sum_a sigma_v,a^2` \[(deg/s)^2\].
    pub noise_dps2: f64,
    /// The residual rule's N over `order + 1 ..= max_horizon` and its MSE.
    pub best: (usize, f64),
}

impl HorizonCheck {
    /// Whether the lag error at the checked horizon exceeds the noise it removes.
    pub fn lag_exceeds_noise(&self) -> bool {
        self.mse_dps2.is_some_and(|m| m > self.noise_dps2)
    }
}

/// Checks `horizon` (or, `None`, only finds the best one up to `max_horizon`) for the UFIR of
/// `order` on `log`, its noise from the calibration at `calib` read at `rate_hz`. `None` if
/// the log is shorter than `max_horizon` samples.
pub fn check_horizon(
    log: &Loaded,
    calib: &Path,
    rate_hz: f64,
    order: usize,
    horizon: Option<usize>,
    max_horizon: usize,
) -> Result<Option<HorizonCheck>> {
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
    let rule =
        |h: &[usize]| residual_rule(&ch, order, h).map_err(|e| Error::invalid(e.to_string()));
    let longest = max_horizon.max(horizon.unwrap_or(0)).max(order + 1);
    let horizons: Vec<usize> = (order + 1..=longest).collect();
    let Some(best) = rule(&horizons)? else {
        return Ok(None);
    };
    let mse = match horizon {
        Some(n) => rule(&[n])?.map(|r| r.1),
        None => None,
    };
    Ok(Some(HorizonCheck {
        horizon,
        mse_dps2: mse,
        noise_dps2: noise.sigma_v2.iter().sum(),
        best,
    }))
}
