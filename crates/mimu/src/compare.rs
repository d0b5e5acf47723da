//! Every fusion method scored on the same log, per body axis (all in deg/s):
//! - ARW and bias instability from the Allan deviation (mimu-allan, the paper's slope lines) of
//!   the error against the truth, or of the output itself without a truth (static logs only);
//! - std at constant rate: of the error where the truth is constant from 1 s before to 1 s
//!   after (the smoothing filter looks ahead); without a truth, of the output over the frames
//!   at rest, none without them;
//! - RMS tracking error against the truth (from 1 s on) and the lag that minimises it;
//! - CPU cost: the wall time of the method's loop over the log in memory, ns per frame.
use mimu_allan::{Options, Phase, TermUnits, analyze, fit};
use mimu_core::calib::Welford;
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, GyroUnit};

use crate::error::Result;
use crate::methods::{self, KalmanTuning, Loaded, Output, Spec};

/// The methods `mimu compare` scores: one IMU (`single`), the mean, MMSE, MMSE + UFIR K = 1,
/// K = 2 and K = 2 smoothing (p = -N/2), and the Kalman filter plain and zero-mean-bias.
pub fn standard_specs(single: usize, horizon: usize) -> Vec<Spec> {
    let ufir = |order, shift| {
        Spec::MmseUfir(PolyConfig {
            order,
            horizon,
            shift,
        })
    };
    vec![
        Spec::Single(single),
        Spec::Mean,
        Spec::Mmse,
        ufir(1, 0),
        ufir(2, 0),
        ufir(2, -((horizon / 2) as i32)),
        Spec::Kalman(false),
        Spec::Kalman(true),
    ]
}

/// What to score against.
pub struct CompareOptions<'a> {
    /// The methods.
    pub specs: Vec<Spec>,
    /// The true body rate at each frame \[deg/s\] (see [`crate::truth::read_truth`]).
    pub truth: Option<&'a [[f64; 3]]>,
    /// Without a truth: the frames at rest (true rate 0) the Allan terms and the std are
    /// scored over. Without a truth and without them those columns are `None`: the output of
    /// a moving log has no noise figure of its own.
    pub static_frames: Option<std::ops::Range<usize>>,
    /// The Kalman baseline's tuning (and its horizon: the UFIR methods' N).
    pub kalman: KalmanTuning,
    /// The horizon the Kalman filter's bandwidth is matched to.
    pub horizon: usize,
    /// Repetitions of each loop for the CPU figure (the fastest is kept).
    pub cpu_repeats: usize,
}

/// Scores every method of `options` on `log` with `calib`.
pub fn compare(log: &Loaded, calib: &Calibration, options: &CompareOptions) -> Result<Vec<Score>> {
    let name = std::path::Path::new("calibration");
    methods::check_imu_count(calib, name, log.imu_count)?;
    let rate_hz = log.rate_hz();
    let sensors = methods::sensors(calib, name, log.unit)?;
    let tuning = |zero_mean| KalmanTuning {
        kalman_zero_mean_bias: zero_mean || options.kalman.kalman_zero_mean_bias,
        ..options.kalman.clone()
    };
    let kalman = methods::kalman(calib, log.unit, rate_hz, options.horizon, &tuning(false))?;
    let kalman_zero = methods::kalman(calib, log.unit, rate_hz, options.horizon, &tuning(true))?;
    let to_deg = log.unit.factor_to(GyroUnit::DegPerS);
    let mut scores = Vec::new();
    for &spec in &options.specs {
        let k = if spec == Spec::Kalman(true) {
            &kalman_zero
        } else {
            &kalman
        };
        let mut out =
            methods::run(spec, log, &sensors, Some(k)).map_err(|e| e.context(spec.name()))?;
        for _ in 1..options.cpu_repeats.max(1) {
            let again = methods::run(spec, log, &sensors, Some(k))?;
            out.ns_per_frame = out.ns_per_frame.min(again.ns_per_frame);
        }
        scores.push(score(
            spec,
            &out,
            options.truth,
            options.static_frames.clone(),
            to_deg,
            rate_hz,
        ));
    }
    Ok(scores)
}

/// Scores of one method (per axis, and the mean over axes).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Score {
    /// The method's name (`mmse`, `mmse-ufir K=1 N=30`, ...).
    pub method: String,
    /// ARW, deg/sqrt(s) (x, y, z).
    pub arw_deg_per_sqrt_s: [Option<f64>; 3],
    /// Bias instability, deg/h.
    pub bias_instability_deg_per_h: [Option<f64>; 3],
    /// Std at constant rate, deg/s.
    pub std_constant_dps: [Option<f64>; 3],
    /// RMS tracking error against the truth, deg/s.
    pub rms_error_dps: [Option<f64>; 3],
    /// Lag against the truth that minimises the RMS error, ms (on the axis with motion).
    pub lag_ms: Option<f64>,
    /// Delivery delay of the output (smoothing), ms.
    pub delay_ms: f64,
    /// Measured CPU time per frame, ns.
    pub cpu_ns_per_frame: f64,
}

fn allan_terms(series: Vec<f64>, rate_hz: f64) -> (Option<f64>, Option<f64>) {
    if series.len() < 100 {
        return (None, None);
    }
    let Ok(phase) = Phase::from_rate(series, rate_hz) else {
        return (None, None);
    };
    let Ok(a) = analyze(&phase, &Options::default()) else {
        return (None, None);
    };
    let t = fit::slope_lines(&a.curves[0].points, &TermUnits::for_rate_unit("deg/s"));
    (t.arw.value, t.bias_instability.value.map(|b| b * 3600.0))
}

/// The sample standard deviation (the core's Welford accumulator), `None` below 2 values.
fn std(x: &[f64]) -> Option<f64> {
    let mut w = Welford::<f64>::new();
    for &v in x {
        w.push(v);
    }
    w.std()
}

/// Scores one output. `est[k]` estimates time index `k + shift`.
pub fn score(
    spec: Spec,
    out: &Output,
    truth: Option<&[[f64; 3]]>,
    static_frames: Option<std::ops::Range<usize>>,
    to_deg: f64,
    rate_hz: f64,
) -> Score {
    let shift = spec.shift() as i64;
    let n = out.rate.len() as i64;
    let settle = rate_hz.round() as i64;
    // (truth index, estimate) pairs, deg/s
    let mut pairs: Vec<(usize, [f64; 3])> = (0..n)
        .filter_map(|k| {
            let i = k + shift;
            (i >= 0 && i < n)
                .then(|| out.rate[k as usize].map(|r| (i as usize, r.map(|v| v * to_deg))))
                .flatten()
        })
        .collect();
    if let Some(m) = &static_frames {
        // at rest: skip the filters' start-up (their horizon, at most 1 s)
        let start = m.start + (spec_horizon(spec) as i64).min(settle) as usize;
        pairs.retain(|(i, _)| *i >= start && *i < m.end);
    }
    let mut s = Score {
        method: spec.name(),
        arw_deg_per_sqrt_s: [None; 3],
        bias_instability_deg_per_h: [None; 3],
        std_constant_dps: [None; 3],
        rms_error_dps: [None; 3],
        lag_ms: None,
        delay_ms: (-(shift as f64)).max(0.0) / rate_hz * 1e3,
        cpu_ns_per_frame: out.ns_per_frame,
    };
    for a in 0..3 {
        if truth.is_none() && static_frames.is_none() {
            break;
        }
        let series: Vec<f64> = match truth {
            Some(t) => pairs.iter().map(|(i, r)| r[a] - t[*i][a]).collect(),
            None => pairs.iter().map(|(_, r)| r[a]).collect(),
        };
        let (arw, bi) = allan_terms(series.clone(), rate_hz);
        s.arw_deg_per_sqrt_s[a] = arw;
        s.bias_instability_deg_per_h[a] = bi;
        match truth {
            Some(t) => {
                let constant: Vec<f64> = pairs
                    .iter()
                    .filter(|(i, _)| {
                        let (i, w) = (*i as i64, settle);
                        i >= w
                            && i + w < n
                            && (i - w..=i + w).all(|j| t[j as usize][a] == t[i as usize][a])
                    })
                    .map(|(i, r)| r[a] - t[*i][a])
                    .collect();
                s.std_constant_dps[a] = std(&constant);
                let e: Vec<f64> = pairs
                    .iter()
                    .filter(|(i, _)| *i as i64 >= settle)
                    .map(|(i, r)| r[a] - t[*i][a])
                    .collect();
                s.rms_error_dps[a] = (!e.is_empty())
                    .then(|| (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt());
            }
            None => s.std_constant_dps[a] = std(&series),
        }
    }
    // lag on the axis with the most motion in the truth
    if let Some(t) = truth {
        let motion: Vec<f64> = (0..3)
            .map(|a| std(&t.iter().map(|r| r[a]).collect::<Vec<_>>()).unwrap_or(0.0))
            .collect();
        let a = (0..3)
            .max_by(|&x, &y| motion[x].total_cmp(&motion[y]))
            .unwrap_or(0);
        if motion[a] > 1e-6 {
            let err = |lag: i64| -> Option<f64> {
                let (mut sum, mut cnt) = (0.0, 0usize);
                for (i, r) in &pairs {
                    let j = *i as i64 - lag;
                    if j >= settle && j < n {
                        sum += (r[a] - t[j as usize][a]).powi(2);
                        cnt += 1;
                    }
                }
                (cnt > 0).then(|| sum / cnt as f64)
            };
            let lags: Vec<(i64, f64)> =
                (-50..=200).filter_map(|l| err(l).map(|e| (l, e))).collect();
            if let Some(k) = (0..lags.len()).min_by(|&x, &y| lags[x].1.total_cmp(&lags[y].1)) {
                let mut lag = lags[k].0 as f64;
                if k > 0 && k + 1 < lags.len() {
                    let (y0, y1, y2) = (lags[k - 1].1, lags[k].1, lags[k + 1].1);
                    let d = y0 - 2.0 * y1 + y2;
                    if d > 0.0 {
                        lag += 0.5 * (y0 - y2) / d;
                    }
                }
                s.lag_ms = Some(lag / rate_hz * 1e3);
            }
        }
    }
    s
}

/// The start-up of a method, samples (skipped when scoring at rest).
fn spec_horizon(spec: Spec) -> usize {
    match spec {
        Spec::MmseUfir(c) => c.horizon,
        Spec::Kalman(_) => 100,
        _ => 0,
    }
}

/// The mean over the axes that have a value (e.g. std at constant rate on the axes at rest).
pub fn mean3(v: &[Option<f64>; 3]) -> Option<f64> {
    let x: Vec<f64> = v.iter().flatten().copied().collect();
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimu_sim::rng::NormalStream;

    const RATE_HZ: f64 = 200.0;

    /// 300 s: z is a 1 Hz sine of 20 deg/s, x and y at rest.
    fn truth() -> Vec<[f64; 3]> {
        (0..60_000)
            .map(|k| {
                let t = k as f64 / RATE_HZ;
                [0.0, 0.0, 20.0 * (std::f64::consts::TAU * t).sin()]
            })
            .collect()
    }

    #[test]
    fn a_delayed_noisy_estimate_scores_its_delay_and_noise() {
        let truth = truth();
        for seed in 0..4 {
            let mut rng = NormalStream::new(seed, 0);
            let sigma = 0.05;
            // the estimate lags the truth by 4 samples (20 ms) and has white noise on x
            let rate = (0..truth.len())
                .map(|k| {
                    let late = truth[k.saturating_sub(4)];
                    Some([sigma * rng.next_normal(), 0.0, late[2]])
                })
                .collect();
            let out = Output {
                rate,
                ns_per_frame: 1.0,
            };
            let s = score(Spec::Mmse, &out, Some(&truth), None, 1.0, RATE_HZ);
            let lag = s.lag_ms.unwrap();
            assert!((lag - 20.0).abs() < 0.5, "lag {lag} ms");
            let std_x = s.std_constant_dps[0].unwrap();
            assert!(
                (std_x / sigma - 1.0).abs() < 0.03,
                "seed {seed}: std {std_x}"
            );
            // white noise of std sigma at fs has ARW sigma / sqrt(fs)
            let arw = s.arw_deg_per_sqrt_s[0].unwrap();
            let want = sigma / RATE_HZ.sqrt();
            assert!(
                (arw / want - 1.0).abs() < 0.1,
                "seed {seed}: ARW {arw} vs {want}"
            );
            // y is exact: no error there
            assert!(s.rms_error_dps[1].unwrap() < 1e-12);
            assert_eq!(s.delay_ms, 0.0);
        }
    }

    #[test]
    fn smoothing_is_scored_at_the_time_it_estimates() {
        let truth = truth();
        // p = -10: output k estimates index k - 10 exactly
        let spec = Spec::MmseUfir(PolyConfig {
            order: 1,
            horizon: 20,
            shift: -10,
        });
        let rate = (0..truth.len())
            .map(|k| (k >= 10).then(|| truth[k - 10]))
            .collect();
        let out = Output {
            rate,
            ns_per_frame: 1.0,
        };
        let s = score(spec, &out, Some(&truth), None, 1.0, RATE_HZ);
        assert!(s.rms_error_dps[2].unwrap() < 1e-12, "{:?}", s.rms_error_dps);
        assert!(s.lag_ms.unwrap().abs() < 0.5);
        assert_eq!(s.delay_ms, 50.0);
        assert_eq!(mean3(&[Some(1.0), None, Some(3.0)]), Some(2.0));
    }
}
