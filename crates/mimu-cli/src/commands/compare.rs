//! `mimu compare`: every fusion method on the same log, scored side by side.
//!
//! Methods: one IMU, the plain mean (Skog's arrays), layer 1 (MMSE, eqs 8-10), the paper's
//! layers 1 + 2 (K = 1 UFIR), the ramp UFIR (K = 2), the smoothing ramp UFIR (K = 2, p = -N/2,
//! delivered N/2 samples late) and the gyro-array Kalman filter, plain and with its biases
//! constrained to zero mean. Scores, per body axis and then
//! averaged over the three:
//! - ARW and bias instability from the Allan deviation (mimu-allan, the paper's slope lines) of
//!   the error against the truth, or of the output itself without a truth (static logs only);
//! - std at constant rate: of the error where the truth is constant from 1 s before to 1 s after
//!   (the smoothing filter looks ahead; without a
//!   truth: of the whole output, again a static-log figure);
//! - RMS tracking error against the truth (from 1 s on) and the lag that minimises it;
//! - CPU cost: the wall time of the method's loop over the log in memory, ns per frame (all IMUs,
//!   3 axes), measured on this machine in this run.
//!
//! Everything is scored in deg/s.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_allan::{Options, Phase, TermUnits, analyze, fit};
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, GyroUnit};
use serde::Serialize;

use super::calib_check::{self, LogRate};
use super::log_input::LogArgs;
use super::methods::{self, KalmanArgs, KalmanTuning, Loaded, Spec};
use super::paths::{Named, check_outputs, some};

/// Arguments of `mimu compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Calibration file (TOML) of the log's IMUs; its rate_hz must be within 1 % of the log's
    /// rate, a gyro_unit other than the log's is converted (with a note).
    #[arg(long)]
    pub calib: PathBuf,
    /// True body rate, body frame: a CSV with a time column and gyro columns found by name
    /// (`t,gx,gy,gz` from `mimu simulate`, `t,ax,ay,az,wx,wy,wz`, ...) in their stated units.
    /// Its times are the log's clock or seconds from the log's start (see `mimu_cli` docs).
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// N, the horizon of the UFIR methods (the Kalman filter's bandwidth is matched to it).
    #[arg(long, default_value_t = 30)]
    pub horizon: usize,
    /// Without a truth: the log is at rest until this many seconds after its first frame, so
    /// the Allan terms and the std at constant rate are scored there (true rate 0).
    #[arg(long, conflicts_with = "truth")]
    pub static_until_s: Option<f64>,
    /// Repetitions of each method's loop for the CPU figure (the fastest is kept).
    #[arg(long, default_value_t = 3)]
    pub cpu_repeats: usize,
    /// The single IMU shown as the baseline.
    #[arg(long, default_value_t = 0)]
    pub single: usize,
    #[command(flatten)]
    pub kalman: KalmanArgs,
    /// Write the scores as JSON to this file, `-` for stdout (then no table).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Scores of one method (per axis, and the mean over axes).
#[derive(Debug, Clone, Serialize)]
struct Score {
    method: String,
    /// ARW, deg/sqrt(s) (x, y, z).
    arw_deg_per_sqrt_s: [Option<f64>; 3],
    /// Bias instability, deg/h.
    bias_instability_deg_per_h: [Option<f64>; 3],
    /// Std at constant rate, deg/s.
    std_constant_dps: [Option<f64>; 3],
    /// RMS tracking error against the truth, deg/s.
    rms_error_dps: [Option<f64>; 3],
    /// Lag against the truth that minimises the RMS error, ms (on the axis with motion).
    lag_ms: Option<f64>,
    /// Delivery delay of the output (smoothing), ms.
    delay_ms: f64,
    /// Measured CPU time per frame, ns.
    cpu_ns_per_frame: f64,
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

fn std(x: &[f64]) -> Option<f64> {
    if x.len() < 2 {
        return None;
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    Some((x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

/// Scores one output. `est[k]` estimates time index `k + shift`.
fn score(
    spec: Spec,
    out: &methods::Output,
    truth: Option<&[[f64; 3]]>,
    static_frames: Option<usize>,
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
    if let Some(m) = static_frames {
        // at rest: skip the filters' start-up (their horizon, at most 1 s)
        let start = (spec_horizon(spec) as i64).min(settle) as usize;
        pairs.retain(|(i, _)| *i >= start && *i < m);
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

/// The mean over the axes that have a value (e.g. std at constant rate on the axes at rest).
fn spec_horizon(spec: Spec) -> usize {
    match spec {
        Spec::MmseUfir(c) => c.horizon,
        Spec::Kalman(_) => 100,
        _ => 0,
    }
}

fn mean3(v: &[Option<f64>; 3]) -> Option<f64> {
    let x: Vec<f64> = v.iter().flatten().copied().collect();
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

fn cell(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.prec$}"))
}

/// Runs `mimu compare`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut inputs = args.log.named();
    inputs.push(Named::new("--calib", &args.calib));
    inputs.extend(some("--truth", &args.truth));
    let outputs: Vec<Named> = some("--json", &args.json).into_iter().collect();
    check_outputs(&inputs, &outputs)?;
    let mut reader = args.log.open()?;
    let nominal_hz = reader.meta().nominal_rate_hz;
    let log = Loaded::read(reader.as_mut()).with_context(|| args.log.display())?;
    let calib = Calibration::read(&args.calib)?;
    methods::check_imu_count(&calib, &args.calib, log.imu_count)?;
    let rate_hz = log.rate_hz();
    let rate = match nominal_hz {
        Some(r) => LogRate::Nominal(r),
        None => LogRate::Measured(rate_hz),
    };
    calib_check::check(
        &calib,
        &args.calib,
        &args.log.display(),
        Some(rate),
        log.unit,
    )?;
    let sensors = methods::sensors(&calib, &args.calib, log.unit)?;
    let tuning = args.kalman.tuning();
    let kalman = methods::kalman(&calib, log.unit, rate_hz, args.horizon, &tuning)?;
    let kalman_zero_mean = methods::kalman(
        &calib,
        log.unit,
        rate_hz,
        args.horizon,
        &KalmanTuning {
            kalman_zero_mean_bias: true,
            ..tuning.clone()
        },
    )?;
    let truth = match &args.truth {
        Some(p) => Some(super::truth::read_truth(p, &log)?),
        None => None,
    };
    let to_deg = log.unit.factor_to(GyroUnit::DegPerS);
    let n = args.horizon;
    let specs = [
        Spec::Single(args.single),
        Spec::Mean,
        Spec::Mmse,
        Spec::MmseUfir(PolyConfig {
            order: 1,
            horizon: n,
            shift: 0,
        }),
        Spec::MmseUfir(PolyConfig {
            order: 2,
            horizon: n,
            shift: 0,
        }),
        Spec::MmseUfir(PolyConfig {
            order: 2,
            horizon: n,
            shift: -((n / 2) as i32),
        }),
        Spec::Kalman(false),
        Spec::Kalman(true),
    ];
    let static_frames = match args.static_until_s {
        Some(s) if s.is_finite() && s > 0.0 => {
            let t0 = log.t_s[0];
            Some(log.t_s.iter().take_while(|t| **t - t0 < s).count())
        }
        Some(s) => bail!("--static-until-s {s} s must be positive"),
        None => None,
    };
    let mut scores = Vec::new();
    for spec in specs {
        let kalman_args = if spec == Spec::Kalman(true) {
            &kalman_zero_mean
        } else {
            &kalman
        };
        let mut out =
            methods::run(spec, &log, &sensors, Some(kalman_args)).with_context(|| spec.name())?;
        for _ in 1..args.cpu_repeats.max(1) {
            let again = methods::run(spec, &log, &sensors, Some(kalman_args))?;
            out.ns_per_frame = out.ns_per_frame.min(again.ns_per_frame);
        }
        scores.push(score(
            spec,
            &out,
            truth.as_deref(),
            static_frames,
            to_deg,
            rate_hz,
        ));
    }
    let doc = serde_json::json!({
        "log": args.log.display(),
        "frames": log.t_s.len(),
        "imus": log.imu_count,
        "rate_hz": rate_hz,
        "truth": args.truth.as_ref().map(|p| p.display().to_string()),
        "allan_of": match (truth.is_some(), static_frames) {
            (true, _) => "error against the truth".to_string(),
            (false, Some(m)) => format!("output over the first {m} frames (at rest)"),
            (false, None) => "output (meaningful on a static log only)".to_string(),
        },
        "units": {
            "arw_deg_per_sqrt_s": "deg/sqrt(s)", "bias_instability_deg_per_h": "deg/h",
            "std_constant_dps": "deg/s", "rms_error_dps": "deg/s", "lag_ms": "ms",
            "delay_ms": "ms", "cpu_ns_per_frame": "ns per frame (measured wall time, this machine)"
        },
        "methods": scores,
    });
    let to_stdout = args.json.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if let Some(p) = &args.json
        && !to_stdout
    {
        std::fs::write(p, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| p.display().to_string())?;
    }
    let mut o = std::io::stdout().lock();
    let r = if to_stdout {
        writeln!(o, "{}", serde_json::to_string_pretty(&doc)?)
    } else {
        table(&mut o, &args, &log, rate_hz, truth.is_some(), &scores)
    };
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        r => {
            r?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn table(
    o: &mut impl Write,
    args: &Args,
    log: &Loaded,
    rate_hz: f64,
    has_truth: bool,
    scores: &[Score],
) -> std::io::Result<()> {
    writeln!(
        o,
        "{}: {} frames of {} IMUs at {rate_hz:.1} Hz; {}; figures are the mean over the axes x/y/z that have one",
        args.log.display(),
        log.t_s.len(),
        log.imu_count,
        match (has_truth, args.static_until_s) {
            (true, _) => "Allan and std of the error against the truth".to_string(),
            (false, Some(s)) =>
                format!("no truth: Allan and std of the output while at rest (first {s} s)"),
            (false, None) =>
                "no truth: Allan and std of the output itself (static logs only)".to_string(),
        }
    )?;
    writeln!(
        o,
        "{:<24} {:>12} {:>10} {:>11} {:>10} {:>9} {:>9} {:>9}",
        "method", "ARW", "bias inst.", "std const.", "RMS error", "lag", "delay", "CPU"
    )?;
    writeln!(
        o,
        "{:<24} {:>12} {:>10} {:>11} {:>10} {:>9} {:>9} {:>9}",
        "", "[deg/rt(s)]", "[deg/h]", "[deg/s]", "[deg/s]", "[ms]", "[ms]", "[ns/frm]"
    )?;
    for s in scores {
        writeln!(
            o,
            "{:<24} {:>12} {:>10} {:>11} {:>10} {:>9} {:>9.1} {:>9.0}",
            s.method,
            cell(mean3(&s.arw_deg_per_sqrt_s), 5),
            cell(mean3(&s.bias_instability_deg_per_h), 2),
            cell(mean3(&s.std_constant_dps), 4),
            cell(mean3(&s.rms_error_dps), 4),
            cell(s.lag_ms, 1),
            s.delay_ms,
            s.cpu_ns_per_frame
        )?;
    }
    writeln!(
        o,
        "CPU: measured wall time of each method's loop over the log in memory, ns per frame of {} IMUs x 3 axes (fastest of {})",
        log.imu_count,
        args.cpu_repeats.max(1)
    )
}
