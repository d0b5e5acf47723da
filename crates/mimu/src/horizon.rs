//! Choosing the UFIR horizon N (`mimu_core::horizon`, DESIGN.md "Choosing the horizon N_opt"):
//! what each N costs and buys, and three rules.
//!
//! - The amplitude rule: the largest N whose attenuation of an input sine of frequency F stays
//!   within a bound (every shorter N does too).
//! - The noise rule: the minimum over N of `sigma_v^2 NPG(N) + sigma_w^2 sum c_l^2`, the white
//!   noise the filter passes plus the random walk it lags behind (`sigma_v = ARW sqrt(fs)`,
//!   `sigma_w = RRW / sqrt(fs)`); for K = 1 also its closed form
//!   `sqrt(3 sigma_v^2 / sigma_w^2 + 1/2)` and the Allan minimum `tau = sqrt(3) ARW / RRW`.
//! - The residual rule (data-driven): the minimum over N of `V^2(N) - sigma_v^2 + 2 sigma_v^2
//!   NPG(N)` on the fused rate of a dynamic log.
//!
//! Noise statistics come from a calibration or a static log ([`crate::horizon_noise`]); the
//! figures are per axis and combined as the RMS over the three axes, in deg/s.
//!
//! # Examples
//! ```
//! use mimu::horizon::{HorizonRequest, choose};
//! let req = HorizonRequest {
//!     rate_hz: 200.0, order: 1, min_horizon: None, max_horizon: 50,
//!     freq_hz: Some(1.0), amplitude_dps: Some(10.0), max_attenuation_pct: 1.0,
//!     noise: None, data: None,
//! };
//! let choice = choose(req).unwrap();
//! let n = choice.chosen[0].unwrap(); // the amplitude rule's N
//! assert!(choice.candidates[n - 2].attenuation_pct.unwrap().abs() <= 1.0);
//! assert!(choice.chosen[1].is_none()); // no noise given: the noise rule does not apply
//! ```
use std::path::PathBuf;

use mimu_core::horizon::{
    Candidate, Scenario, allan_minimum_tau_s, amplitude_rule, candidate, noise_optimum_k1,
    noise_rule, residual_rule,
};
use mimu_core::ufir::PolyConfig;
use serde_json::{Value, json};

use crate::error::{Error, Result, fail};
use crate::horizon_noise::{Noise, fuse_series, load};
use crate::plot::horizon::HorizonFigure;

/// What to choose N for.
pub struct HorizonRequest {
    /// Sample rate of the filter \[Hz\].
    pub rate_hz: f64,
    /// K, the number of states (1 = random walk, 2 = ramp, 3).
    pub order: usize,
    /// Shortest horizon in the table (default and minimum K + 1).
    pub min_horizon: Option<usize>,
    /// Longest horizon in the table \[samples\].
    pub max_horizon: usize,
    /// Frequency F of the expected input sine \[Hz\].
    pub freq_hz: Option<f64>,
    /// Amplitude A of the expected input sine \[deg/s\].
    pub amplitude_dps: Option<f64>,
    /// The amplitude rule's bound on the attenuation at F \[%\].
    pub max_attenuation_pct: f64,
    /// The fused noise statistics (from a calibration or a static log).
    pub noise: Option<Noise>,
    /// A dynamic log for the residual rule.
    pub data: Option<PathBuf>,
}

/// The rules' names, in the order of [`HorizonChoice::chosen`].
pub const RULES: [&str; 3] = ["amplitude rule", "noise rule", "residual rule"];

/// The table of horizons and the rules' choices.
pub struct HorizonChoice {
    /// The request.
    pub request: HorizonRequest,
    /// One row per horizon, from the shortest.
    pub candidates: Vec<Candidate>,
    /// N chosen by the amplitude, noise and residual rules (`None`: not applicable).
    pub chosen: [Option<usize>; 3],
    /// Why each rule chose what it did, or why it does not apply.
    pub why: [String; 3],
    /// The K = 1 closed form of the noise rule.
    pub closed_form_k1: Option<f64>,
    /// The tau of the Allan minimum per axis \[s\].
    pub allan_minimum_tau_s: Option<Vec<f64>>,
    /// The residual rule's summed MSE estimate \[(deg/s)^2\].
    pub residual_mse: Option<f64>,
}

fn check(req: &HorizonRequest) -> Result<usize> {
    if !(req.rate_hz.is_finite() && req.rate_hz > 0.0) {
        fail!("--rate {} Hz must be positive", req.rate_hz);
    }
    if !(1..=3).contains(&req.order) {
        fail!("--order {} must be 1, 2 or 3", req.order);
    }
    let min_n = req.min_horizon.unwrap_or(req.order + 1).max(req.order + 1);
    if req.max_horizon < min_n {
        fail!(
            "--max-horizon {} is below the shortest horizon {min_n}",
            req.max_horizon
        );
    }
    if let Some(f) = req.freq_hz
        && !(f.is_finite() && f > 0.0 && f < req.rate_hz / 2.0)
    {
        fail!("--freq {f} Hz must be in (0, rate/2)");
    }
    Ok(min_n)
}

/// The residual rule on the fused rate of `req.data`: (N, summed MSE estimate).
fn residual(req: &HorizonRequest, horizons: &[usize]) -> Result<Option<(usize, f64)>> {
    let (path, nz) = match (&req.data, &req.noise) {
        (Some(p), Some(nz)) => (p, nz),
        (Some(_), None) => fail!("--motion-log needs --calib or --static-log for sigma_v^2 (R_t)"),
        _ => return Ok(None),
    };
    let log = load(path)?;
    if nz.fuse.bias.len() != log.imu_count {
        fail!(
            "{}: {} IMUs, but the noise source has {}",
            path.display(),
            log.imu_count,
            nz.fuse.bias.len()
        );
    }
    let fused = fuse_series(&log, &nz.fuse);
    let ch: Vec<(&[f64], f64)> = (0..3).map(|a| (&fused[a][..], nz.sigma_v2[a])).collect();
    residual_rule(&ch, req.order, 0, horizons).map_err(|e| Error::invalid(e.to_string()))
}

/// Tabulates every horizon and applies the three rules.
pub fn choose(req: HorizonRequest) -> Result<HorizonChoice> {
    let min_n = check(&req)?;
    let mean3 = |v: [f64; 3]| v.iter().sum::<f64>() / 3.0;
    let noise = req.noise.as_ref();
    let scenario = Scenario {
        rate_hz: req.rate_hz,
        freq_hz: req.freq_hz,
        amplitude_dps: req.amplitude_dps.unwrap_or(0.0),
        fused_variance_dps2: noise.map(|n| mean3(n.sigma_v2)),
        walk_variance_dps2: noise.and_then(|n| n.sigma_w2.map(mean3)),
    };
    let horizons: Vec<usize> = (min_n..=req.max_horizon).collect();
    let candidates: Vec<Candidate> = horizons
        .iter()
        .map(|&n| {
            let config = PolyConfig {
                order: req.order,
                horizon: n,
                shift: 0,
            };
            candidate(&config, &scenario)
        })
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| Error::invalid(e.to_string()))?;
    let amp = amplitude_rule(&candidates, req.max_attenuation_pct);
    let walk = scenario
        .fused_variance_dps2
        .zip(scenario.walk_variance_dps2);
    let noise_n = walk.and_then(|(v, w)| noise_rule(&candidates, v, w));
    let closed_form_k1 = walk
        .filter(|_| req.order == 1)
        .map(|(v, w)| noise_optimum_k1(v, w));
    let allan_tau = noise.and_then(|n| {
        n.rrw.map(|r| {
            (0..3)
                .map(|a| allan_minimum_tau_s(n.arw[a], r[a]))
                .collect()
        })
    });
    let res = residual(&req, &horizons)?;
    let mut choice = HorizonChoice {
        request: req,
        candidates,
        chosen: [amp, noise_n, res.map(|r| r.0)],
        why: Default::default(),
        closed_form_k1,
        allan_minimum_tau_s: allan_tau,
        residual_mse: res.map(|r| r.1),
    };
    choice.why = choice.explain();
    Ok(choice)
}

impl HorizonChoice {
    /// Why each rule chose what it did.
    fn explain(&self) -> [String; 3] {
        let req = &self.request;
        let have_noise = req.noise.is_some();
        let why_amp = match (req.freq_hz, self.chosen[0]) {
            (None, _) => "not applicable: needs --freq and --amplitude".to_string(),
            (Some(f), Some(_)) => format!(
                "largest N whose amplitude error |attenuation| at {f} Hz stays within {} % (every shorter one does too)",
                req.max_attenuation_pct
            ),
            (Some(_), None) => format!(
                "no horizon keeps the attenuation within {} %",
                req.max_attenuation_pct
            ),
        };
        let why_noise = match (have_noise, self.chosen[1]) {
            (false, _) => "not applicable: needs --calib or --static-log".to_string(),
            (true, None) => "not applicable: no rate random walk (RRW) known, so nothing balances the white noise and the longest horizon always wins".to_string(),
            (true, Some(n)) => format!(
                "minimum of sigma_v^2 NPG(N) + sigma_w^2 sum c_l^2 (sigma_v = ARW sqrt(fs), sigma_w = RRW / sqrt(fs)){}{}",
                if n == req.max_horizon { " at the table's edge (raise --max-horizon)" } else { "" },
                match (self.closed_form_k1, &self.allan_minimum_tau_s) {
                    (Some(c), Some(t)) => format!(
                        "; K = 1 closed form sqrt(3 sigma_v^2/sigma_w^2 + 1/2) = {c:.1}, the Allan minimum tau = sqrt(3) ARW/RRW = {:.3} / {:.3} / {:.3} s (x/y/z)",
                        t[0], t[1], t[2]
                    ),
                    _ => String::new(),
                }
            ),
        };
        let why_res = match (&req.data, self.residual_mse) {
            (None, _) => "not applicable: needs --motion-log".to_string(),
            (Some(p), Some(m)) => format!(
                "minimum over N of V^2(N) - sigma_v^2 + 2 sigma_v^2 NPG(N) on the fused {} (summed MSE estimate {m:.4e} (deg/s)^2 over x/y/z)",
                p.display()
            ),
            (Some(_), None) => format!(
                "not applicable: --motion-log is shorter than N = {}",
                req.max_horizon
            ),
        };
        [why_amp, why_noise, why_res]
    }

    /// The table, the choices, their explanations and the noise statistics as JSON.
    pub fn to_json(&self) -> Value {
        let opt = |v: Option<f64>| v.map_or(Value::Null, |x| json!(x));
        let req = &self.request;
        let candidates: Vec<Value> = self
            .candidates
            .iter()
            .map(|c| {
                json!({
                    "horizon": c.horizon,
                    "attenuation_pct": opt(c.attenuation_pct),
                    "lag_ms": c.lag_ms,
                    "tracking_error": opt(c.tracking_error_dps),
                    "noise_std": opt(c.noise_std_dps),
                    "rms_error": opt(c.rms_error_dps),
                    "npg": c.npg,
                })
            })
            .collect();
        json!({
            "rate_hz": req.rate_hz,
            "order": req.order,
            "freq_hz": opt(req.freq_hz),
            "amplitude_dps": opt(req.amplitude_dps),
            "max_attenuation_pct": req.max_attenuation_pct,
            "units": {
                "attenuation_pct": "%", "lag_ms": "ms", "tracking_error": "deg/s (amplitude)",
                "noise_std": "deg/s (RMS over axes)", "rms_error": "deg/s (RMS over axes)"
            },
            "noise": req.noise.as_ref().map(|n| json!({
                "source": n.source,
                "fused_arw_deg_per_sqrt_s": n.arw,
                "fused_rrw_dps_per_sqrt_s": n.rrw,
                "sigma_v2_dps2": n.sigma_v2,
                "sigma_w2_dps2": n.sigma_w2,
            })),
            "candidates": candidates,
            "chosen": {
                "amplitude_rule": self.chosen[0],
                "noise_rule": self.chosen[1],
                "residual_rule": self.chosen[2],
            },
            "explanation": {
                "amplitude_rule": self.why[0],
                "noise_rule": self.why[1],
                "residual_rule": self.why[2],
            },
            "noise_rule_closed_form_k1": opt(self.closed_form_k1),
            "allan_minimum_tau_s": self.allan_minimum_tau_s,
        })
    }

    /// The figure in the style of the paper's Fig 5.
    pub fn figure(&self) -> HorizonFigure {
        HorizonFigure {
            rate_hz: self.request.rate_hz,
            order: self.request.order,
            freq_hz: self.request.freq_hz,
            amplitude_dps: self.request.amplitude_dps.unwrap_or(0.0),
            candidates: self.candidates.clone(),
            chosen: [
                (RULES[0], self.chosen[0]),
                (RULES[1], self.chosen[1]),
                (RULES[2], self.chosen[2]),
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request() -> HorizonRequest {
        HorizonRequest {
            rate_hz: 200.0,
            order: 1,
            min_horizon: None,
            max_horizon: 400,
            freq_hz: None,
            amplitude_dps: None,
            max_attenuation_pct: 1.0,
            noise: None,
            data: None,
        }
    }

    #[test]
    fn noise_rule_agrees_with_the_k1_closed_form() {
        let noise = Noise {
            sigma_v2: [4e-3; 3],
            sigma_w2: Some([1e-7; 3]),
            arw: [0.0045; 3],
            rrw: Some([4.5e-5; 3]),
            source: "test".into(),
            fuse: crate::horizon_noise::FuseWith {
                bias: vec![],
                weight: vec![],
                rotation: vec![],
            },
        };
        let req = HorizonRequest {
            noise: Some(noise),
            ..request()
        };
        let c = choose(req).unwrap();
        let n = c.chosen[1].unwrap() as f64;
        let closed = c.closed_form_k1.unwrap();
        // sqrt(3 * 4e-3 / 1e-7 + 0.5) = 346.4
        assert!((closed - 346.4).abs() < 0.1, "{closed}");
        assert!(
            (n - closed).abs() <= 1.0,
            "table minimum {n} vs closed form {closed}"
        );
        assert!(c.why[1].contains("closed form"), "{}", c.why[1]);
        let doc = c.to_json();
        assert_eq!(doc["chosen"]["noise_rule"], json!(n as usize));
        assert_eq!(doc["candidates"].as_array().unwrap().len(), 399);
    }

    #[test]
    fn bad_requests_are_refused() {
        for (req, what) in [
            (
                HorizonRequest {
                    order: 4,
                    ..request()
                },
                "--order 4",
            ),
            (
                HorizonRequest {
                    max_horizon: 1,
                    ..request()
                },
                "--max-horizon 1",
            ),
            (
                HorizonRequest {
                    freq_hz: Some(150.0),
                    ..request()
                },
                "--freq 150",
            ),
            (
                HorizonRequest {
                    rate_hz: -1.0,
                    ..request()
                },
                "--rate -1",
            ),
            (
                HorizonRequest {
                    data: Some("x.csv".into()),
                    ..request()
                },
                "--motion-log needs",
            ),
        ] {
            let e = choose(req).err().expect(what).to_string();
            assert!(e.contains(what), "{e}");
        }
    }
}
