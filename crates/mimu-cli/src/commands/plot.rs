//! `mimu plot`: the rate of each sensor against the fused rate over time (the paper's Figs 6-7),
//! plus a zoom on a stretch of it. Two streaming passes over the log (span, then values).
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_core::calib::SensorCalib;
use mimu_io::{Calibration, Frame};

use super::calib_check;
use super::log_input::LogArgs;
use super::paths::{Named, check_outputs, some};
use crate::messages::message;
use mimu::plot::timeseries::TimeSeries;

/// Arguments of `mimu plot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Fused output of `mimu fuse` (`t,gx,gy,gz`) drawn over the sensors.
    #[arg(long)]
    pub fused: Option<PathBuf>,
    /// Calibration: the sensors are drawn bias-corrected and rotated into the body frame, like
    /// the fused rate (without it: raw, sensor frame).
    #[arg(long)]
    pub calib: Option<PathBuf>,
    /// Axis to draw: x, y or z.
    #[arg(long, default_value = "z")]
    pub axis: String,
    /// Zoom window START:LENGTH in s after the first sample (default: 2 s in the middle); a
    /// negative START is taken as a value (and must still overlap the log).
    #[arg(long, allow_hyphen_values = true)]
    pub zoom: Option<String>,
    /// Output figure, `.svg` or `.png`.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// `--zoom START:LENGTH` as (start, end) in s after the first sample.
fn parse_zoom(z: &str) -> anyhow::Result<(f64, f64)> {
    let (a, b) = z
        .split_once(':')
        .with_context(|| format!("--zoom {z}: use START:LENGTH in s"))?;
    let (a, b): (f64, f64) = (
        a.parse().with_context(|| format!("--zoom start `{a}`"))?,
        b.parse().with_context(|| format!("--zoom length `{b}`"))?,
    );
    if b.is_nan() || b <= 0.0 {
        bail!("--zoom length {b} s must be positive");
    }
    Ok((a, a + b))
}

/// Runs `mimu plot`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut inputs = args.log.named();
    inputs.extend(some("--fused", &args.fused));
    inputs.extend(some("--calib", &args.calib));
    check_outputs(&inputs, &[Named::new("-o", &args.output)])?;
    let axis = match args.axis.as_str() {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        other => bail!("--axis {other}: use x, y or z"),
    };
    mimu::plot::Format::of(&args.output)?;
    // Pass 1: the span.
    let mut reader = args.log.open()?;
    let meta = reader.meta().clone();
    let mut frame = Frame::for_meta(&meta);
    let (mut t_first, mut t_last) = (None, 0i64);
    while reader.next_frame(&mut frame)? {
        t_first.get_or_insert(frame.t_ns);
        t_last = frame.t_ns;
    }
    let t0_ns = t_first.context("the log has no frames")?;
    let span = (t_last - t0_ns) as f64 * 1e-9;
    let zoom = match &args.zoom {
        Some(z) => parse_zoom(z)?,
        None => {
            let len = span.min(2.0);
            (0.5 * (span - len), 0.5 * (span + len))
        }
    };
    mimu::plot::timeseries::check_zoom(zoom, span)?;
    let sensors: Option<Vec<SensorCalib<f64>>> = match &args.calib {
        Some(path) => {
            let c = Calibration::read(path)?;
            let rate = calib_check::log_rate(&args.log, meta.nominal_rate_hz)?;
            calib_check::check(&c, path, &args.log.display(), rate, meta.gyro_unit)?;
            mimu::methods::check_imu_count(&c, path, meta.imu_count)?;
            Some(mimu::methods::sensors(&c, path, meta.gyro_unit)?)
        }
        None => None,
    };
    let labels = meta
        .imu_names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if n.is_empty() || *n == format!("imu{i}") {
                format!("imu{i}")
            } else {
                n.clone()
            }
        })
        .collect();
    let mut ts = TimeSeries::new(labels, args.fused.is_some(), 0.0, span, zoom);
    // Pass 2: the values.
    let mut reader = args.log.open()?;
    while reader.next_frame(&mut frame)? {
        let t = (frame.t_ns - t0_ns) as f64 * 1e-9;
        for i in 0..meta.imu_count {
            if !frame.valid[i] {
                continue;
            }
            let v = match &sensors {
                Some(s) => s[i].correct(frame.gyro[i])[axis],
                None => frame.gyro[i][axis],
            };
            ts.push_sensor(i, t, v);
        }
    }
    if let Some(path) = &args.fused {
        ts.push_fused_csv(path, axis, t0_ns)?;
    }
    let name = ["x", "y", "z"][axis];
    let frame_name = if sensors.is_some() {
        "body frame, bias-corrected"
    } else {
        "sensor frame, raw"
    };
    // the file name, not the whole path, so the title fits the figure
    let log_label = args.log.display().to_string();
    let log_name = log_label.rsplit('/').next().unwrap_or(&log_label);
    let title = format!("{log_name}: rate about {name} ({frame_name}; bucket means, min-max bars)");
    let y_desc = format!("angular rate [{}]", meta.gyro_unit);
    ts.render(&args.output, &title, &y_desc)?;
    message!(
        "plotted {} IMUs{} over {span:.3} s, zoom {:.3} s to {:.3} s -> {}",
        meta.imu_count,
        if args.fused.is_some() {
            " and the fused rate"
        } else {
            ""
        },
        zoom.0,
        zoom.1,
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
