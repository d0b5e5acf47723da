//! `mimu fuse`: the arguments, the output CSV (`t,gx,gy,gz` in the input's gyro unit, body
//! frame, then `ax,ay,az` in m/s^2 when the log has accelerometers) and the report of
//! [`mimu::pipeline`] (bias removal, rotation, MMSE fuser eqs 8-10, iterative UFIR eqs 18-21,
//! through the chain the MCU runs) and [`mimu::accel_stage`] (the accelerometers moved to the
//! body origin by their lever arms, then fused).
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use mimu::accel_stage::{
    AccelConfig, AccelStage, DEFAULT_DERIVATIVE_HORIZON, MAX_DERIVATIVE_HORIZON, RowJoin,
};
use mimu::pipeline::{Method, Pipeline, PipelineConfig};
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, CsvWriter, Frame};

use super::calib_check;
use super::fuse_fault::{EventLog, TraceLog};
use super::log_input::{LogArgs, progress, report_stats};
use super::paths::{Named, check_outputs, some};
use crate::cli::whole;
use crate::messages::message;

/// The time-alignment error of readings interpolated onto a common grid from unaligned stamps,
/// in grid periods, for the fault detector (`FaultConfig::stamp_error_s`): half a period of
/// stamp offset plus the interpolation error under vibration near the Nyquist frequency. 0.6 is
/// the smallest tenth of a period at which the healthy 5-IMU robot runs log no exclusion
/// (measured: one at 0.5, imu4 x in 40 Hz vibration at 69 s of talbot_ugv_run1).
const STAMP_ERROR_PERIODS: f64 = 0.6;

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}

/// `--horizon`: a number of samples or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HorizonArg {
    /// This N.
    Samples(usize),
    /// The residual rule's N on the log.
    Auto,
}

/// A number of samples or `auto`. Any N goes here: the Kalman filter takes every N (0 as 1),
/// the UFIR checks N > K and its capacity against --order.
fn parse_horizon(s: &str) -> Result<HorizonArg, String> {
    match s.trim() {
        "auto" => Ok(HorizonArg::Auto),
        n => whole(0usize.., "samples")(n)
            .map(HorizonArg::Samples)
            .map_err(|e| format!("{e}, or `auto`")),
    }
}

/// The horizon to run: `--horizon` checked against (or, `auto`, chosen on) the log's own motion
/// for the mmse-ufir method, for the filter of `--order` and `--shift` (the lag error and the
/// noise of that filter, `mimu::horizon_check`); other methods take the number as it is. The
/// figures are printed in the log's gyro unit.
fn horizon(args: &Args, rate_hz: f64) -> anyhow::Result<usize> {
    let given = match args.horizon {
        HorizonArg::Samples(n) => Some(n),
        HorizonArg::Auto => None,
    };
    if args.method != Method::MmseUfir {
        return given.context("--horizon auto is for the mmse-ufir method");
    }
    let (order, shift) = (args.order, args.shift);
    let mut reader = args.log.open()?;
    let log =
        mimu::methods::Loaded::read(reader.as_mut()).map_err(|e| e.in_file(args.log.display()))?;
    // up to a second of samples, twice the given N, and the centred window 1 - 2p for p < 0
    let shortest = mimu_core::horizon::shortest_horizon(order, shift);
    let longest = (rate_hz.round() as usize)
        .max(2 * given.unwrap_or(0))
        .max(2 * shortest);
    let check = mimu::horizon_check::check_horizon(
        &log,
        &args.calib,
        rate_hz,
        order,
        shift,
        given,
        longest,
    )?;
    let Some(c) = check else {
        return match given {
            Some(n) => Ok(n),
            None => bail!(
                "--horizon auto: the log is too short for N = {longest} at p = {shift} \
                 ({longest} samples, and p more when predicting)"
            ),
        };
    };
    let unit = c.unit;
    let u = |dps2: f64| c.in_unit2(dps2);
    let Some(n) = given else {
        message!(
            "--horizon auto: N = {} (the residual rule on this log's motion at p = {shift} over \
             {shortest} <= N <= {longest}{}; estimated output MSE {:.3e} ({unit})^2 over x/y/z)",
            c.best.0,
            if c.best.0 == longest {
                ", at the edge: no motion here limits N"
            } else {
                ""
            },
            u(c.best.1)
        );
        return Ok(c.best.0);
    };
    if c.lag_exceeds_noise() {
        message!(
            "note: at N = {n}, p = {shift} the lag error on this log's own motion exceeds the \
             noise the filter removes ({:.3e} > {:.3e} ({unit})^2; estimated output MSE {:.3e} > \
             fused white noise {:.3e} ({unit})^2, x/y/z summed); the residual rule picks N = {} \
             for p = {shift} (MSE {:.3e} ({unit})^2); --horizon auto uses it",
            u(c.lag_error_dps2().unwrap_or(f64::NAN)),
            u(c.noise_removed_dps2().unwrap_or(f64::NAN)),
            u(c.mse_dps2.unwrap_or(f64::NAN)),
            u(c.noise_dps2),
            c.best.0,
            u(c.best.1)
        );
    }
    Ok(n)
}

/// Arguments of `mimu fuse`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Calibration file (TOML: rate_hz, gyro_unit, [[imu]] index, bias, arw, rotation; for the
    /// accelerometers position [m], vrw [m/s/sqrt(s)], accel_bias [m/s^2]). Its
    /// rate_hz must be within 1 % of the log's rate (nominal, or measured from the stamps); a
    /// gyro_unit other than the log's is converted, with a note.
    #[arg(long)]
    pub calib: PathBuf,
    /// mmse-ufir (the paper's two layers), mmse (layer 1 only), mean, kalman (the gyro-array
    /// Kalman filter, tuned from the calibration), or imu:I (one IMU).
    #[arg(long, default_value = "mmse-ufir", value_parser = parse_method)]
    pub method: Method,
    /// K, the number of states of the UFIR model (1 = the paper's random walk, 2 = ramp, 3).
    #[arg(long, default_value_t = 1, value_parser = whole(1..=3usize, ""))]
    pub order: usize,
    /// N, the UFIR horizon in samples (the paper's N_opt = 30), or `auto`: the N the residual
    /// rule picks on this log's own motion for the --order and --shift given, among the N the
    /// filter accepts for them (N > K, N > |p| when smoothing; `mimu::horizon_check`). With
    /// mmse-ufir, fuse says when the lag error of N with that shift on this log exceeds the
    /// noise it removes.
    #[arg(long, default_value = "30", value_parser = parse_horizon)]
    pub horizon: HorizonArg,
    /// p, the UFIR shift in samples: p < 0 smooths (output for time t + p / fs, written with
    /// that time stamp; with --order 2 nearly lag-free), p > 0 predicts.
    #[arg(
        long,
        default_value_t = 0,
        allow_hyphen_values = true,
        value_parser = whole(i32::MIN.., "samples")
    )]
    pub shift: i32,
    #[command(flatten)]
    pub kalman: super::methods::KalmanArgs,
    /// Output CSV (`t,gx,gy,gz`, input gyro unit, body frame; then `ax,ay,az`, the fused
    /// specific force at the body origin in m/s^2, when the log has accelerometers); `-` for
    /// stdout. The units are in the `# gyro_unit=` and `# accel_unit=` lines above the header.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Leave the accelerometers out (no `ax,ay,az` columns).
    #[arg(long)]
    pub no_accel: bool,
    /// N of the centred ramp slope of the fused rate that gives the angular acceleration of
    /// the lever-arm compensation (odd, >= 3; 3 = the central difference): the accelerometer
    /// columns of a row wait (N - 1) / 2 frames for it.
    #[arg(
        long,
        default_value_t = DEFAULT_DERIVATIVE_HORIZON,
        conflicts_with = "no_accel",
        value_parser = whole(3..=MAX_DERIVATIVE_HORIZON, "samples")
    )]
    pub accel_derivative_horizon: usize,
    /// Detect faulty IMUs online and leave them out (stuck, saturation, step, burst, ramp, dead;
    /// adaptive variances): mimu_core::fault. Events go to stderr and to --events.
    #[arg(long)]
    pub fault_tolerant: bool,
    /// With --fault-tolerant: CSV of the events `sample,t_s,imu,axis,action,kind,variance`.
    #[arg(long, requires = "fault_tolerant")]
    pub events: Option<PathBuf>,
    /// With --fault-tolerant: CSV of what the detector computed in every frame for every IMU
    /// axis (residual, variance test, each mean window's mean, standard error, disagreement
    /// terms and statistic over its threshold), to see why an IMU was or was not excluded.
    #[arg(long, requires = "fault_tolerant", value_name = "PATH")]
    pub fault_trace: Option<PathBuf>,
    /// With --fault-tolerant: the mean test's margins on the disagreement of window means for
    /// the windows W, W/2 and W/4 (default 6,17,18, measured on the 5-IMU robot logs; larger:
    /// fewer false exclusions on an array that disagrees more in motion, slower detection of
    /// steps and drifts). `bench/fault/run.sh` measures a set on the robot logs.
    #[arg(long, requires = "fault_tolerant", value_name = "W,W2,W4", value_parser = parse_margins)]
    pub fault_margins: Option<Margins>,
}

/// The three mean-test margins of `--fault-margins`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins(pub [f64; 3]);

fn parse_margins(s: &str) -> Result<Margins, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|_| format!("'{x}' is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [a, b, c] if v.iter().all(|&k| mimu_core::fault::valid_margin(k)) => Ok(Margins([a, b, c])),
        [_, _, _] => Err("margins must be finite and at least 0".into()),
        _ => Err(format!("three margins (W, W/2, W/4), got {}", v.len())),
    }
}

/// The accelerometer stage, when the log has accelerometers and `--no-accel` is not given (a
/// note says why there is none, and what the stage assumed).
fn accel_stage(
    args: &Args,
    calib: &Calibration,
    meta: &mimu_io::LogMeta,
    rate_hz: f64,
) -> anyhow::Result<Option<AccelStage>> {
    if args.no_accel {
        return Ok(None);
    }
    if !meta.has_accel() {
        message!("note: the log has no accelerometers: the output has the rate only (t,gx,gy,gz)");
        return Ok(None);
    }
    if args.shift > 0 && args.method == Method::MmseUfir {
        bail!(
            "--shift {} predicts the rate ahead of the accelerometers, which are not predicted: \
             add --no-accel",
            args.shift
        );
    }
    let stage = AccelStage::new(
        calib,
        meta,
        rate_hz,
        AccelConfig {
            method: args.method,
            derivative_horizon: args.accel_derivative_horizon,
            compensate: true,
        },
    )
    .with_context(|| args.calib.display().to_string())?;
    for note in stage.notes() {
        message!("note: {note}");
    }
    Ok(Some(stage))
}

/// Writes the joined rows (`t,gx,gy,gz,ax,ay,az`) and empties `rows`; returns how many.
fn write_joined(
    out: &mut CsvWriter,
    rows: &mut Vec<mimu::accel_stage::JoinedRow>,
) -> anyhow::Result<u64> {
    for (t_ns, rate, f) in rows.iter() {
        out.stamped_row(*t_ns, &[rate[0], rate[1], rate[2], f[0], f[1], f[2]])?;
    }
    let n = rows.len() as u64;
    rows.clear();
    Ok(n)
}

/// Runs `mimu fuse`: the pipeline is [`mimu::pipeline::Pipeline`].
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let mut inputs = args.log.named();
    inputs.push(Named::new("--calib", &args.calib));
    let outputs: Vec<Named> = [
        Some(Named::new("-o", &args.output)),
        some("--events", &args.events),
        some("--fault-trace", &args.fault_trace),
    ]
    .into_iter()
    .flatten()
    .collect();
    check_outputs(&inputs, &outputs)?;
    let mut reader = args.log.open()?;
    let meta = reader.meta().clone();
    let calib = Calibration::read(&args.calib)?;
    let rate = calib_check::log_rate(&args.log, meta.nominal_rate_hz)?;
    calib_check::check(
        &calib,
        &args.calib,
        &args.log.display(),
        rate,
        meta.gyro_unit,
    )?;
    // before the horizon check reads the log with this calibration
    mimu::methods::check_imu_count(&calib, &args.calib, meta.imu_count)?;
    // the log's own rate where it has stamps, else the calibration's
    let rate_hz = rate.map_or(calib.rate_hz, |r| r.hz());
    let config = PipelineConfig {
        method: args.method,
        filter: PolyConfig {
            order: args.order,
            horizon: horizon(&args, rate_hz)?,
            shift: args.shift,
        },
        kalman: args.kalman.tuning(),
        fault_tolerant: args.fault_tolerant,
        log_rate_hz: rate.map(|r| r.hz()),
        // readings interpolated onto a common grid from unaligned stamps (STAMP_ERROR_PERIODS)
        stamp_error_s: if meta.interpolated {
            STAMP_ERROR_PERIODS / rate_hz
        } else {
            0.0
        },
        fault_margins: args
            .fault_margins
            .map_or(mimu_core::fault::MEAN_MARGINS, |m| m.0),
    };
    let mut pipeline = Pipeline::new(&calib, meta.imu_count, meta.gyro_unit, &config)
        .with_context(|| args.calib.display().to_string())?;
    let mut accel = accel_stage(&args, &calib, &meta, rate_hz)?;
    let unit = meta.gyro_unit;
    let mut events = match args.fault_tolerant {
        true => Some(EventLog::create(args.events.as_deref(), rate_hz, unit)?),
        false => None,
    };
    let mut trace = match &args.fault_trace {
        Some(p) => Some(TraceLog::create(p, rate_hz, unit, config.fault_margins)?),
        None => None,
    };
    let mut out = CsvWriter::create(&args.output)?;
    // the unit travels with the numbers (every CSV reader of mimu takes it from here)
    out.line(&format!("# gyro_unit={unit}"))?;
    if accel.is_some() {
        out.line("# accel_unit=m/s^2")?;
        out.line("t,gx,gy,gz,ax,ay,az")?;
    } else {
        out.line("t,gx,gy,gz")?;
    }
    let bar = progress(reader.as_ref(), "fuse");
    let mut frame = Frame::for_meta(&meta);
    let (mut frames, mut rows) = (0u64, 0u64);
    let (mut join, mut joined) = (RowJoin::default(), Vec::new());
    let offset = pipeline.row_offset_samples();
    while reader.next_frame(&mut frame)? {
        frames += 1;
        if frames.is_multiple_of(65_536) {
            bar.set_position(reader.bytes_read());
        }
        let row = pipeline.step(&frame)?;
        match accel.as_mut() {
            None => {
                if let Some((t_ns, rate)) = row {
                    out.stamped_row(t_ns, &rate)?;
                    rows += 1;
                }
            }
            Some(a) => {
                if let Some((t_ns, rate)) = row {
                    join.push_row(frames as i64 - 1 + offset, t_ns, rate);
                }
                if let Some(s) = a.push(&frame)? {
                    join.push_accel(s);
                }
                join.ready(&mut joined);
                join.forget_before(frames as i64 + offset);
                rows += write_joined(&mut out, &mut joined)?;
            }
        }
        if let Some(log) = events.as_mut() {
            log.write(&pipeline.take_events())?;
        }
        if let Some(log) = trace.as_mut()
            && let Some((sample, rows)) = pipeline.fault_trace()
        {
            log.write(sample, &rows)?;
        }
    }
    if let Some(a) = accel.as_mut() {
        for s in a.finish()? {
            join.push_accel(s);
        }
        join.finish(&mut joined);
        rows += write_joined(&mut out, &mut joined)?;
    }
    out.finish()?;
    bar.finish_and_clear();
    report_stats(&reader.stats());
    if let (Some(log), Some(summary)) = (events, pipeline.fault_summary()) {
        log.finish(&summary)?;
    }
    if let Some(log) = trace {
        log.finish()?;
    }
    message!(
        "fused {frames} frames of {} IMUs with {}: {rows} rows [{unit}{}, body frame] to {}; \
         {} frames without a row (no valid IMU, or a smoothed time before the log's first \
         stamp); {:.3} s",
        meta.imu_count,
        pipeline.describe(),
        match &accel {
            Some(a) => format!(
                "; accelerometers in m/s^2 at the body origin, domega/dt by the centred ramp \
                 slope over N = {} samples",
                2 * a.delay_samples() + 1
            ),
            None => String::new(),
        },
        args.output.display(),
        frames - rows,
        started.elapsed().as_secs_f64()
    );
    if rows == 0 {
        bail!("no output row: no frame had a valid IMU on every axis");
    }
    Ok(ExitCode::SUCCESS)
}
