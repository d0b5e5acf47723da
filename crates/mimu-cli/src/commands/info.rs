//! `mimu info`: what is in a log. IMUs, channels, units, rate (nominal and measured), duration,
//! gaps and jitter, saturated or stuck samples, per-channel mean and std; with `--sections` the
//! duration, mean rate and integrated angle of each section (bias-corrected with `--calib`).
//! One streaming pass, flat memory.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use mimu::calibrate::Section;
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

/// Runs `mimu info`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut reader = args.log.open()?;
    let meta = reader.meta().clone();
    let n = meta.imu_count;
    let unit = meta.gyro_unit;
    let clip = saturation::clip_level(
        args.full_scale_dps,
        args.lsb_per_dps,
        meta.format,
        args.log.log.as_deref(),
    )?;
    let full_scale = clip.threshold(unit);
    let bias: Vec<[f64; 3]> = match &args.calib {
        Some(path) => {
            let c = Calibration::read(path)?;
            let rate = calib_check::log_rate(&args.log, meta.nominal_rate_hz)?;
            calib_check::check(&c, path, &args.log.display(), rate, unit)?;
            if c.imu.len() != n {
                return Err(mimu_io::Error::content(
                    path,
                    mimu_io::Location::File,
                    mimu_io::Reason::ImuCountMismatch {
                        log: n,
                        calibration: c.imu.len(),
                    },
                )
                .into());
            }
            let f = c.gyro_unit.factor_to(unit);
            c.imu
                .iter()
                .map(|i| [i.bias[0] * f, i.bias[1] * f, i.bias[2] * f])
                .collect()
        }
        None => vec![[0.0; 3]; n],
    };
    let sections = match &args.sections {
        Some(path) => sections(path, &args.section_names)?
            .into_iter()
            .map(|(name, start, end)| Section { name, start, end })
            .collect(),
        None => Vec::new(),
    };
    let options = InfoOptions {
        saturation_threshold: full_scale,
        stuck_s: args.stuck_s,
        sections,
        bias,
    };
    let bar = progress(reader.as_ref(), "info");
    let summary = summarize(reader.as_mut(), &options, &mut |b| bar.set_position(b));
    bar.finish_and_clear();
    let Summary {
        frames,
        duration_s: duration,
        dt,
        dt_min,
        dt_max,
        dts_over,
        imus,
        sections,
    } = summary.with_context(|| args.log.display())?;
    let nominal_period = meta.nominal_rate_hz.map(|r| 1.0 / r);
    // io errors (a closed pipe) are returned, not panicked on as println! does
    let mut out = std::io::stdout().lock();
    writeln!(out, "log: {}", args.log.display())?;
    writeln!(out, "format: {}", meta.format)?;
    if let Some(t) = &meta.time_note {
        writeln!(out, "time: {t}")?;
    }
    for note in &meta.notes {
        writeln!(out, "note: {note}")?;
    }
    let stats = reader.stats();
    for s in &stats.streams {
        print_stream(&mut out, s)?;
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
            dt_min * 1e3,
            dt.mean().unwrap_or(0.0) * 1e3,
            dt_max * 1e3,
            dt.std().unwrap_or(0.0) * 1e3
        )?;
        if nominal_period.is_some() {
            writeln!(
                out,
                "gaps: {dts_over} intervals longer than 1.5 nominal periods"
            )?;
        }
    }
    for (i, s) in imus.iter().enumerate() {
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
    let angle = unit.angle_unit();
    for sec in &sections {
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
        for i in 0..n {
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
    report_stats(&reader.stats());
    Ok(ExitCode::SUCCESS)
}
