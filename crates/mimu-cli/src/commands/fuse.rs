//! `mimu fuse`: the arguments, the output CSV (`t,gx,gy,gz` in the input's gyro unit, body
//! frame) and the report of [`mimu::pipeline`] (bias removal, rotation, MMSE fuser eqs 8-10,
//! iterative UFIR eqs 18-21, through the chain the MCU runs).
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use mimu::pipeline::{Method, Pipeline, PipelineConfig};
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, CsvWriter, Frame};

use super::calib_check;
use super::fuse_fault::EventLog;
use super::log_input::{LogArgs, progress, report_stats};
use super::paths::{Named, check_outputs, some};

fn parse_method(s: &str) -> Result<Method, String> {
    s.parse()
}

/// Arguments of `mimu fuse`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Calibration file (TOML: rate_hz, gyro_unit, [[imu]] index, bias, arw, rotation). Its
    /// rate_hz must be within 1 % of the log's rate (nominal, or measured from the stamps); a
    /// gyro_unit other than the log's is converted, with a note.
    #[arg(long)]
    pub calib: PathBuf,
    /// mmse-ufir (the paper's two layers), mmse (layer 1 only), mean, kalman (the gyro-array
    /// Kalman filter, tuned from the calibration), or imu:I (one IMU).
    #[arg(long, default_value = "mmse-ufir", value_parser = parse_method)]
    pub method: Method,
    /// K, the number of states of the UFIR model (1 = the paper's random walk, 2 = ramp, 3).
    #[arg(long, default_value_t = 1)]
    pub order: usize,
    /// N, the UFIR horizon in samples (the paper's N_opt = 30).
    #[arg(long, default_value_t = 30)]
    pub horizon: usize,
    /// p, the UFIR shift in samples: p < 0 smooths (output for time t + p / fs, written with
    /// that time stamp; with --order 2 nearly lag-free), p > 0 predicts.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub shift: i32,
    #[command(flatten)]
    pub kalman: super::methods::KalmanArgs,
    /// Output CSV (`t,gx,gy,gz`, input gyro unit, body frame); `-` for stdout.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Detect faulty IMUs online and leave them out (stuck, saturation, step, burst, ramp, dead;
    /// adaptive variances): mimu_core::fault. Events go to stderr and to --events.
    #[arg(long)]
    pub fault_tolerant: bool,
    /// With --fault-tolerant: CSV of the events `sample,t_s,imu,axis,action,kind,variance`.
    #[arg(long, requires = "fault_tolerant")]
    pub events: Option<PathBuf>,
}

/// Runs `mimu fuse`: the pipeline is [`mimu::pipeline::Pipeline`].
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let mut inputs = args.log.named();
    inputs.push(Named::new("--calib", &args.calib));
    let outputs: Vec<Named> = [
        Some(Named::new("-o", &args.output)),
        some("--events", &args.events),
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
    let config = PipelineConfig {
        method: args.method,
        filter: PolyConfig {
            order: args.order,
            horizon: args.horizon,
            shift: args.shift,
        },
        kalman: args.kalman.tuning(),
        fault_tolerant: args.fault_tolerant,
        log_rate_hz: rate.map(|r| r.hz()),
    };
    let mut pipeline = Pipeline::new(&calib, meta.imu_count, meta.gyro_unit, &config)
        .with_context(|| args.calib.display().to_string())?;
    let unit = meta.gyro_unit;
    let mut events = match args.fault_tolerant {
        true => Some(EventLog::create(
            args.events.as_deref(),
            rate.map_or(calib.rate_hz, |r| r.hz()),
            unit,
        )?),
        false => None,
    };
    let mut out = CsvWriter::create(&args.output)?;
    // the unit travels with the numbers (every CSV reader of mimu takes it from here)
    out.line(&format!("# gyro_unit={unit}"))?;
    out.line("t,gx,gy,gz")?;
    let bar = progress(reader.as_ref(), "fuse");
    let mut frame = Frame::for_meta(&meta);
    let (mut frames, mut rows) = (0u64, 0u64);
    while reader.next_frame(&mut frame)? {
        frames += 1;
        if frames.is_multiple_of(65_536) {
            bar.set_position(reader.bytes_read());
        }
        if let Some((t_ns, rate)) = pipeline.step(&frame)? {
            out.stamped_row(t_ns, &rate)?;
            rows += 1;
        }
        if let Some(log) = events.as_mut() {
            log.write(&pipeline.take_events())?;
        }
    }
    out.finish()?;
    bar.finish_and_clear();
    report_stats(&reader.stats());
    if let (Some(log), Some(summary)) = (events, pipeline.fault_summary()) {
        log.finish(&summary)?;
    }
    eprintln!(
        "fused {frames} frames of {} IMUs with {}: {rows} rows [{unit}, body frame] to {}; \
         {} frames without a row (no valid IMU, or a smoothed time before the log's first \
         stamp); {:.3} s",
        meta.imu_count,
        pipeline.describe(),
        args.output.display(),
        frames - rows,
        started.elapsed().as_secs_f64()
    );
    if rows == 0 {
        bail!("no output row: no frame had a valid IMU on every axis");
    }
    Ok(ExitCode::SUCCESS)
}
