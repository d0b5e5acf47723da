//! `mimu compare`: the arguments, table and JSON of [`mimu::compare`] (every fusion method on the
//! same log, scored side by side).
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
//! Everything is scored in deg/s. A log with accelerometers also gets the spread of the IMUs'
//! specific forces about their fusion, before and after the lever-arm compensation
//! ([`mimu::accel_stage::spread`]): per IMU the RMS over time of `|f_i - f|` in m/s^2.
use std::io::Write;
use std::ops::Range;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu::accel_stage::{AccelConfig, DEFAULT_DERIVATIVE_HORIZON, MAX_DERIVATIVE_HORIZON, Spread};
use mimu::compare::{CompareOptions, Score, compare, mean3, standard_specs};
use mimu::pipeline::Method;
use mimu::static_detect::{StaticOptions, detect_static};
use mimu::truth::read_truth;
use mimu_io::Calibration;

use super::calib_check::{self, LogRate};
use super::log_input::{LogArgs, check_window};
use super::methods::{self, KalmanArgs, Loaded, MAX_HORIZON};
use super::paths::{Named, check_outputs, some};
use crate::cli::whole;
use crate::messages::message;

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
    /// N, the horizon of the UFIR methods (the Kalman filter's bandwidth is matched to it;
    /// the ramp methods, K = 2, need N > 2).
    #[arg(long, default_value_t = 30, value_parser = whole(3..=MAX_HORIZON, "samples"))]
    pub horizon: usize,
    /// Without a truth: the log is at rest from this time on, s after its first frame (up to
    /// --to-s if given), so the Allan terms and the std at constant rate are scored there (true
    /// rate 0); the window is chosen as in `mimu calibrate`. Without --from-s and --to-s (and
    /// without --truth) they are scored over the longest stretch at rest the moving-variance
    /// test finds (`mimu::static_detect`, against the calibration's ARW), and left out ("-")
    /// if there is none.
    #[arg(long, conflicts_with = "truth")]
    pub from_s: Option<f64>,
    /// Without a truth: the log is at rest before this time, s after its first frame (from
    /// --from-s if given, else from the start; see --from-s). `--static-until-s`, its former
    /// name, is an alias.
    #[arg(long, visible_alias = "static-until-s", conflicts_with = "truth")]
    pub to_s: Option<f64>,
    /// Repetitions of each method's loop for the CPU figure (the fastest is kept).
    #[arg(long, default_value_t = 3, value_parser = whole(0usize.., ""))]
    pub cpu_repeats: usize,
    /// The single IMU shown as the baseline.
    #[arg(long, default_value_t = 0, value_parser = whole(0usize.., ""))]
    pub single: usize,
    #[command(flatten)]
    pub kalman: KalmanArgs,
    /// Write the scores as JSON to this file, `-` for stdout (then no table).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// N of the centred ramp slope giving the angular acceleration of the lever-arm
    /// compensation (odd, >= 3), as in `mimu fuse`.
    #[arg(
        long,
        default_value_t = DEFAULT_DERIVATIVE_HORIZON,
        value_parser = whole(3..=MAX_DERIVATIVE_HORIZON, "samples")
    )]
    pub accel_derivative_horizon: usize,
}

/// What the Allan and std columns are computed on.
enum Rest {
    /// The error against the truth.
    Truth,
    /// The output over frames the user said are at rest.
    Given(Range<usize>),
    /// The output over the longest stretch at rest found in the log.
    Found(Range<usize>),
    /// Nothing: the log has no stretch at rest.
    None,
}

impl Rest {
    fn describe(&self, log: &Loaded) -> String {
        let span = |r: &Range<usize>| {
            let t0 = log.t_s[0];
            let end = log
                .t_s
                .get(r.end)
                .copied()
                .unwrap_or(log.t_s[log.t_s.len() - 1]);
            format!("{:.2}-{:.2} s", log.t_s[r.start] - t0, end - t0)
        };
        match self {
            Rest::Truth => "error against the truth".into(),
            Rest::Given(r) => format!("output at rest (--from-s/--to-s): {}", span(r)),
            Rest::Found(r) => format!(
                "output over the longest stretch at rest (moving-variance test, mimu::static_detect): {}",
                span(r)
            ),
            Rest::None => {
                "no stretch at rest found (moving-variance test, mimu::static_detect): the ARW, \
                 bias instability and std columns need one or a truth (--truth, --from-s/--to-s)"
                    .into()
            }
        }
    }
}

/// The frames at rest: those from `from_s` to before `to_s` seconds after the first frame
/// when either is given, else the longest stretch found by the moving-variance test against
/// the calibration's white noise (`sigma^2 = ARW^2 rate`).
fn at_rest(
    log: &Loaded,
    calib: &Calibration,
    from_s: Option<f64>,
    to_s: Option<f64>,
) -> anyhow::Result<Rest> {
    let t0 = log.t_s[0];
    let span_s = log.t_s[log.t_s.len() - 1] - t0;
    if from_s.is_some() || to_s.is_some() {
        check_window(from_s, to_s)?;
        mimu::calibrate::window_in_log(from_s, to_s, span_s, log.rate_hz())?;
        // the first frame at or after a time (the stamps increase)
        let first_from = |s: f64| log.t_s.partition_point(|t| t - t0 < s);
        let frames = from_s.map_or(0, first_from)..to_s.map_or(log.t_s.len(), first_from);
        if frames.is_empty() {
            let end = to_s.map_or("its end".to_string(), |t| format!("before {t} s"));
            bail!(
                "--from-s/--to-s: no frame of the log lies from {} s to {end}",
                from_s.unwrap_or(0.0)
            );
        }
        return Ok(Rest::Given(frames));
    }
    let rate_hz = log.rate_hz();
    let to_log = calib.gyro_unit.factor_to(log.unit);
    let expected: Vec<f64> = calib
        .imu
        .iter()
        .flat_map(|c| c.arw.map(|n| (n * to_log).powi(2) * rate_hz))
        .collect();
    let series: Vec<Vec<[f64; 3]>> = (0..log.imu_count)
        .map(|i| {
            log.gyro
                .iter()
                .zip(&log.valid)
                .map(|(g, v)| if v[i] { g[i] } else { [f64::NAN; 3] })
                .collect()
        })
        .collect();
    let sensors: Vec<&[[f64; 3]]> = series.iter().map(Vec::as_slice).collect();
    let found = detect_static(
        &sensors,
        rate_hz,
        Some(&expected),
        &StaticOptions::default(),
    )?;
    Ok(found
        .segments
        .iter()
        .max_by_key(|g| g.len())
        .map_or(Rest::None, |g| Rest::Found(g.start..g.end)))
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
    let log = Loaded::read(reader.as_mut()).map_err(|e| e.in_file(args.log.display()))?;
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
    let truth = match &args.truth {
        Some(p) => {
            let t = read_truth(p, &log)?;
            for note in &t.notes {
                message!("note: {}: {note}", p.display());
            }
            Some(t.rate_dps)
        }
        None => None,
    };
    let rest = if truth.is_some() {
        Rest::Truth
    } else {
        at_rest(&log, &calib, args.from_s, args.to_s)?
    };
    let static_frames = match &rest {
        Rest::Given(r) | Rest::Found(r) => Some(r.clone()),
        Rest::Truth | Rest::None => None,
    };
    let options = CompareOptions {
        specs: standard_specs(args.single, args.horizon),
        truth: truth.as_deref(),
        static_frames,
        kalman: args.kalman.tuning(),
        horizon: args.horizon,
        cpu_repeats: args.cpu_repeats,
    };
    let scores =
        compare(&log, &calib, &options).with_context(|| args.calib.display().to_string())?;
    let spread = accel_spread(&args, &calib, rate_hz)?;
    let doc = serde_json::json!({
        "log": args.log.display(),
        "frames": log.t_s.len(),
        "imus": log.imu_count,
        "rate_hz": rate_hz,
        "truth": args.truth.as_ref().map(|p| p.display().to_string()),
        "allan_of": rest.describe(&log),
        "units": {
            "arw_deg_per_sqrt_s": "deg/sqrt(s)", "bias_instability_deg_per_h": "deg/h",
            "std_constant_dps": "deg/s", "rms_error_dps": "deg/s", "lag_ms": "ms",
            "delay_ms": "ms", "cpu_ns_per_frame": "ns per frame (measured wall time, this machine)"
        },
        "methods": scores,
        "accel_spread": spread.as_ref().map(|s| serde_json::json!({
            "what": "per IMU, the RMS over time of |f_i - f| (and per body axis): each IMU's \
                     specific force about the inverse-variance fusion, before (rotated readings) \
                     and after lever-arm compensation to the body origin",
            "unit": "m/s^2",
            "derivative_horizon": s.derivative_horizon,
            "mean_before_m_s2": s.mean_m_s2().0,
            "mean_after_m_s2": s.mean_m_s2().1,
            "before": s.before,
            "after": s.after,
            "notes": s.notes,
        })),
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
        table(&mut o, &args, &log, rate_hz, &rest, &scores)
            .and_then(|()| spread.as_ref().map_or(Ok(()), |s| spread_table(&mut o, s)))
    };
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        r => {
            r?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The accelerometers' spread before and after the lever-arm compensation, when the log has
/// accelerometers (read again, streamed).
fn accel_spread(args: &Args, calib: &Calibration, rate_hz: f64) -> anyhow::Result<Option<Spread>> {
    let mut reader = args.log.open()?;
    if !reader.meta().has_accel() {
        return Ok(None);
    }
    let config = AccelConfig {
        method: Method::Mmse,
        derivative_horizon: args.accel_derivative_horizon,
        compensate: true,
    };
    let s = mimu::accel_stage::spread(reader.as_mut(), calib, rate_hz, config)
        .map_err(|e| e.in_file(args.log.display()))?;
    for note in &s.notes {
        message!("note: {note}");
    }
    Ok(Some(s))
}

fn spread_table(o: &mut impl Write, s: &Spread) -> std::io::Result<()> {
    writeln!(
        o,
        "accelerometers: each IMU's specific force about the fused one, RMS over time of |f_i - f| [m/s^2], \
         before and after lever-arm compensation (domega/dt by the centred ramp slope over N = {}):",
        s.derivative_horizon
    )?;
    writeln!(o, "{:<8} {:>10} {:>10}", "imu", "before", "after")?;
    for (b, a) in s.before.iter().zip(&s.after) {
        writeln!(
            o,
            "{:<8} {:>10.4} {:>10.4}",
            format!("imu{}", b.imu),
            b.rms_m_s2,
            a.rms_m_s2
        )?;
    }
    let (b, a) = s.mean_m_s2();
    writeln!(o, "{:<8} {b:>10.4} {a:>10.4}", "mean")
}

fn table(
    o: &mut impl Write,
    args: &Args,
    log: &Loaded,
    rate_hz: f64,
    rest: &Rest,
    scores: &[Score],
) -> std::io::Result<()> {
    writeln!(
        o,
        "{}: {} frames of {} IMUs at {rate_hz:.1} Hz; {}; figures are the mean over the axes x/y/z that have one",
        args.log.display(),
        log.t_s.len(),
        log.imu_count,
        match rest {
            Rest::Truth => "Allan and std of the error against the truth".to_string(),
            Rest::None => format!("no truth: {}", rest.describe(log)),
            _ => format!("no truth: Allan and std of the {}", rest.describe(log)),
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
