//! `mimu info`: what is in a log. IMUs, channels, units, rate (nominal and measured), duration,
//! gaps and jitter, saturated or stuck samples, per-channel mean and std; with `--sections` the
//! duration, mean rate and integrated angle of each section (bias-corrected with `--calib`).
//! One streaming pass, flat memory.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use mimu::info::{InfoOptions, Summary, summarize};
use mimu_io::Calibration;

use super::calib_check;
use super::log_input::{LogArgs, progress, report_stats, sections};
use mimu::saturation;

/// Arguments of `mimu info`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Gyro full-scale setting, deg/s [default: the binary log's header, else 2000]. A sample
    /// counts as saturated when a gyro axis is within half an LSB of the clip level, 32767 LSB:
    /// 32767 / 16.4 = 1997.99 deg/s for an MPU9150 at +-2000 deg/s (a log in rad/s is
    /// compared in rad/s).
    #[arg(long)]
    pub full_scale_dps: Option<f64>,
    /// Gyro sensitivity, LSB per deg/s [default: the MPU9150's for the full scale: 131, 65.5,
    /// 32.8 or 16.4 at 250, 500, 1000 or 2000 deg/s; else 32768 / full scale].
    #[arg(long)]
    pub lsb_per_dps: Option<f64>,
    /// A run of identical 3-axis gyro readings at least this long counts as stuck, s.
    #[arg(long, default_value_t = 1.0)]
    pub stuck_s: f64,
    /// Sections as JSON `{"name": {"start": i, "end": j}}` (sample indices, imucal style).
    #[arg(long)]
    pub sections: Option<PathBuf>,
    /// Which sections to report (comma separated); default all.
    #[arg(long = "section", value_delimiter = ',')]
    pub section_names: Vec<String>,
    /// Calibration whose biases are removed before integrating the sections.
    #[arg(long)]
    pub calib: Option<PathBuf>,
}

/// One input stream as the file has it: messages, span, intervals, gaps.
fn print_stream(
    out: &mut impl Write,
    s: &mimu_io::stream_stats::StreamStats,
) -> std::io::Result<()> {
    let ms = |v: Option<i64>| v.map_or("-".to_string(), |d| format!("{:.3}", d as f64 * 1e-6));
    let span = match (s.first_ns, s.last_ns) {
        (Some(a), Some(b)) => (b - a) as f64 * 1e-9,
        _ => 0.0,
    };
    writeln!(
        out,
        "input {}: {} messages over {span:.3} s ({}), intervals min {} / median {} / max {} ms, {} gap(s) over {} median intervals",
        s.name,
        s.messages,
        s.mean_rate_hz()
            .map_or("rate -".to_string(), |r| format!("{r:.6} Hz mean")),
        ms(s.min_interval_ns),
        ms(s.median_interval_ns),
        ms(s.max_interval_ns),
        s.gaps,
        mimu_io::stream_stats::GAP_MEDIANS
    )
}

/// The calibration's biases in the log's unit (zeros without `--calib`), checked against the log.
fn biases(args: &Args, meta: &mimu_io::LogMeta) -> anyhow::Result<Vec<[f64; 3]>> {
    let n = meta.imu_count;
    let Some(path) = &args.calib else {
        return Ok(vec![[0.0; 3]; n]);
    };
    let c = Calibration::read(path)?;
    let rate = calib_check::log_rate(&args.log, meta.nominal_rate_hz)?;
    calib_check::check(&c, path, &args.log.display(), rate, meta.gyro_unit)?;
    mimu::methods::check_imu_count(&c, path, n)?;
    let f = c.gyro_unit.factor_to(meta.gyro_unit);
    Ok(c.imu
        .iter()
        .map(|i| [i.bias[0] * f, i.bias[1] * f, i.bias[2] * f])
        .collect())
}

/// Runs `mimu info`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut reader = args.log.open()?;
    let meta = reader.meta().clone();
    let clip = saturation::clip_level(
        args.full_scale_dps,
        args.lsb_per_dps,
        meta.format,
        args.log.log.as_deref(),
    )?;
    let sections = match &args.sections {
        Some(path) => sections(path, &args.section_names)?,
        None => Vec::new(),
    };
    let options = InfoOptions {
        saturation_threshold: clip.threshold(meta.gyro_unit),
        stuck_s: args.stuck_s,
        sections,
        bias: biases(&args, &meta)?,
    };
    let bar = progress(reader.as_ref(), "info");
    let summary = summarize(reader.as_mut(), &options, &mut |b| bar.set_position(b));
    bar.finish_and_clear();
    let summary = summary.map_err(|e| e.in_file(args.log.display()))?;
    // io errors (a closed pipe) are returned, not panicked on as println! does
    let mut out = std::io::stdout().lock();
    print_log(&mut out, &args, &meta, &reader.stats(), &summary)?;
    print_imus(&mut out, &args, &meta, &summary, &clip)?;
    print_sections(&mut out, &args, &meta, &summary)?;
    report_stats(&reader.stats());
    Ok(ExitCode::SUCCESS)
}

/// The log as a whole: format, time base, streams, IMUs, channels, rate and intervals.
fn print_log(
    out: &mut impl Write,
    args: &Args,
    meta: &mimu_io::LogMeta,
    stats: &mimu_io::ReadStats,
    summary: &Summary,
) -> std::io::Result<()> {
    let (n, unit) = (meta.imu_count, meta.gyro_unit);
    let (frames, duration) = (summary.frames, summary.duration_s);
    writeln!(out, "log: {}", args.log.display())?;
    writeln!(out, "format: {}", meta.format)?;
    if let Some(t) = &meta.time_note {
        writeln!(out, "time: {t}")?;
    }
    for note in &meta.notes {
        writeln!(out, "note: {note}")?;
    }
    for s in &stats.streams {
        print_stream(out, s)?;
    }
    if let Some(spread) = stats.max_stamp_spread_ns {
        writeln!(
            out,
            "stamps: the IMUs of one frame differ by at most {:.6} ms",
            spread as f64 * 1e-6
        )?;
    }
    writeln!(out, "IMUs: {n} ({})", meta.imu_names.join(", "))?;
    writeln!(
        out,
        "channels: gyro x/y/z [{unit}]{}",
        meta.accel_unit
            .map(|u| format!(", accel x/y/z [{u}]"))
            .unwrap_or_default()
    )?;
    writeln!(out, "frames: {frames}")?;
    writeln!(out, "duration: {duration:.3} s")?;
    match meta.nominal_rate_hz {
        Some(r) => writeln!(out, "rate: nominal {r:.3} Hz")?,
        None => writeln!(out, "rate: nominal not stated")?,
    }
    if frames > 1 {
        writeln!(
            out,
            "rate: measured {:.3} Hz",
            (frames - 1) as f64 / duration
        )?;
        writeln!(
            out,
            "sample interval: min {:.3} ms, mean {:.3} ms, max {:.3} ms, jitter (std) {:.3} ms",
            summary.dt_min * 1e3,
            summary.dt.mean().unwrap_or(0.0) * 1e3,
            summary.dt_max * 1e3,
            summary.dt.std().unwrap_or(0.0) * 1e3
        )?;
        if meta.nominal_rate_hz.is_some() {
            writeln!(
                out,
                "gaps: {} intervals longer than 1.5 nominal periods",
                summary.dts_over
            )?;
        }
    }
    Ok(())
}

/// Per IMU: mean and std of every channel, saturated, stuck and invalid samples.
fn print_imus(
    out: &mut impl Write,
    args: &Args,
    meta: &mimu_io::LogMeta,
    summary: &Summary,
    clip: &saturation::ClipLevel,
) -> std::io::Result<()> {
    let unit = meta.gyro_unit;
    for (i, s) in summary.imus.iter().enumerate() {
        writeln!(out, "imu{i} ({}):", meta.imu_names[i])?;
        for (a, name) in ["gx", "gy", "gz"].iter().enumerate() {
            writeln!(
                out,
                "  {name}: mean {:+.6} {unit}, std {:.6} {unit}",
                s.gyro[a].mean().unwrap_or(f64::NAN),
                s.gyro[a].std().unwrap_or(f64::NAN)
            )?;
        }
        if let Some(u) = meta.accel_unit {
            for (a, name) in ["ax", "ay", "az"].iter().enumerate() {
                writeln!(
                    out,
                    "  {name}: mean {:+.6} {u}, std {:.6} {u}",
                    s.accel[a].mean().unwrap_or(f64::NAN),
                    s.accel[a].std().unwrap_or(f64::NAN)
                )?;
            }
        }
        writeln!(
            out,
            "  saturated: {} samples (a gyro axis within half an LSB of the clip level {:.2} deg/s = 32767 LSB / {} LSB/(deg/s), full scale +-{} deg/s, {}); stuck: {} runs of >= {} s, longest {} samples; invalid: {} samples",
            s.saturated,
            clip.clip_dps(),
            clip.lsb_per_dps,
            clip.full_scale_dps,
            clip.source,
            s.stuck_runs,
            args.stuck_s,
            s.longest_run,
            s.invalid
        )?;
    }
    Ok(())
}

/// Per section: its span, mean rate and integrated angle of each IMU.
fn print_sections(
    out: &mut impl Write,
    args: &Args,
    meta: &mimu_io::LogMeta,
    summary: &Summary,
) -> std::io::Result<()> {
    let unit = meta.gyro_unit;
    let angle = unit.angle_unit();
    for sec in &summary.sections {
        if sec.count == 0 {
            writeln!(
                out,
                "section {}: no samples in {}..{}",
                sec.name, sec.start, sec.end
            )?;
            continue;
        }
        writeln!(
            out,
            "section {} (samples {}..{}, {:.3} s){}:",
            sec.name,
            sec.start,
            sec.end,
            sec.t_last - sec.t_first,
            if args.calib.is_some() {
                ", bias-corrected"
            } else {
                ""
            }
        )?;
        for i in 0..meta.imu_count {
            let m = |a: usize| sec.sum[i][a] / sec.count as f64;
            writeln!(
                out,
                "  imu{i}: mean rate [{:+.4}, {:+.4}, {:+.4}] {unit}, integrated angle [{:+.2}, {:+.2}, {:+.2}] {angle}",
                m(0),
                m(1),
                m(2),
                sec.angle[i][0],
                sec.angle[i][1],
                sec.angle[i][2]
            )?;
        }
    }
    Ok(())
}
