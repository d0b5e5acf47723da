//! `mimu horizon`: what each UFIR horizon N costs and buys, and three ways to choose it, over
//! `mimu::horizon` (the rules) and `mimu::horizon_noise` (the noise statistics, from a
//! calibration or a static log). Everything is in deg/s.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu::horizon::{HorizonChoice, HorizonRequest, choose};

use super::paths::{Named, check_outputs, some};
use crate::cli::whole;
use mimu::horizon_noise::{from_calib, from_static};

/// Arguments of `mimu horizon`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Sample rate of the filter, Hz (`--rate-hz` is an alias, as in every command).
    #[arg(long = "rate", visible_alias = "rate-hz")]
    pub rate: f64,
    /// Calibration (TOML) giving the noise: ARW per IMU and axis, RRW if present.
    #[arg(long, conflicts_with = "static_log")]
    pub calib: Option<PathBuf>,
    /// A static log giving the noise instead: Allan deviation of its fused rate (`--static` is
    /// its former name).
    #[arg(long = "static-log", visible_alias = "static", value_name = "LOG")]
    pub static_log: Option<PathBuf>,
    /// Frequency F of the expected input sine, Hz.
    #[arg(long, requires = "amplitude")]
    pub freq: Option<f64>,
    /// Amplitude A of the expected input sine, deg/s.
    #[arg(long, requires = "freq")]
    pub amplitude: Option<f64>,
    /// The amplitude rule's bound on the attenuation at F, percent.
    #[arg(long, default_value_t = 1.0)]
    pub max_attenuation: f64,
    /// A log in motion for the data-driven residual rule (fused with the calibration's or the
    /// static log's biases and weights; `--data` is its former name).
    #[arg(long = "motion-log", visible_alias = "data", value_name = "LOG")]
    pub data: Option<PathBuf>,
    /// K, the number of states of the UFIR model (1 = random walk, 2 = ramp, 3).
    #[arg(long, default_value_t = 1, value_parser = whole(1..=3usize, ""))]
    pub order: usize,
    /// Shortest horizon in the table (default K + 1).
    #[arg(long, value_parser = whole(0usize.., "samples"))]
    pub min_horizon: Option<usize>,
    /// Longest horizon in the table, samples.
    #[arg(long, default_value_t = 200, value_parser = whole(2usize.., "samples"))]
    pub max_horizon: usize,
    /// Write the table and the choices as JSON to this file, `-` for stdout (then no table).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a figure in the style of the paper's Fig 5 (SVG or PNG by extension).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

fn fmt(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.prec$}"))
}

/// Runs `mimu horizon`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let inputs: Vec<Named> = [
        some("--calib", &args.calib),
        some("--static-log", &args.static_log),
        some("--motion-log", &args.data),
    ]
    .into_iter()
    .flatten()
    .collect();
    let outputs: Vec<Named> = [some("--json", &args.json), some("--plot", &args.plot)]
        .into_iter()
        .flatten()
        .collect();
    check_outputs(&inputs, &outputs)?;
    if !(args.rate.is_finite() && args.rate > 0.0) {
        bail!("--rate {} Hz must be positive", args.rate);
    }
    let noise = match (&args.calib, &args.static_log) {
        (Some(c), _) => Some(from_calib(c, args.rate)?),
        (None, Some(s)) => Some(from_static(s, args.rate)?),
        (None, None) => None,
    };
    let choice = choose(HorizonRequest {
        rate_hz: args.rate,
        order: args.order,
        min_horizon: args.min_horizon,
        max_horizon: args.max_horizon,
        freq_hz: args.freq,
        amplitude_dps: args.amplitude,
        max_attenuation_pct: args.max_attenuation,
        noise,
        data: args.data.clone(),
    })?;
    if let Some(p) = &args.plot {
        mimu::plot::horizon::write(p, &choice.figure())?;
    }
    let doc = choice.to_json();
    let to_stdout = args.json.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if let Some(p) = &args.json
        && !to_stdout
    {
        std::fs::write(p, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| p.display().to_string())?;
    }
    let mut out = std::io::stdout().lock();
    let r = if to_stdout {
        writeln!(out, "{}", serde_json::to_string_pretty(&doc)?)
    } else {
        print_table(&mut out, &choice)
    };
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        r => {
            r?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn print_table(out: &mut impl Write, choice: &HorizonChoice) -> std::io::Result<()> {
    let args = &choice.request;
    let (cands, chosen) = (&choice.candidates, choice.chosen);
    writeln!(
        out,
        "UFIR horizons, K = {} at {} Hz{}",
        args.order,
        args.rate_hz,
        match (args.freq_hz, args.amplitude_dps) {
            (Some(f), Some(a)) => format!(", input {a} deg/s at {f} Hz"),
            _ => String::new(),
        }
    )?;
    if let Some(n) = &args.noise {
        writeln!(
            out,
            "noise from {}: fused ARW {:.5} / {:.5} / {:.5} deg/sqrt(s) (x/y/z), fused RRW {}",
            n.source,
            n.arw[0],
            n.arw[1],
            n.arw[2],
            n.rrw.map_or("unknown".into(), |r| format!(
                "{:.3e} / {:.3e} / {:.3e} deg/s/sqrt(s)",
                r[0], r[1], r[2]
            ))
        )?;
    }
    writeln!(
        out,
        "{:>5} {:>12} {:>9} {:>16} {:>13} {:>13}",
        "N", "attenuation", "lag", "tracking error", "noise std", "RMS error"
    )?;
    writeln!(
        out,
        "{:>5} {:>12} {:>9} {:>16} {:>13} {:>13}",
        "", "[%]", "[ms]", "[deg/s ampl.]", "[deg/s]", "[deg/s]"
    )?;
    for c in cands.iter() {
        let mark: String = ["A", "S", "R"]
            .iter()
            .zip(chosen)
            .filter(|(_, n)| *n == Some(c.horizon))
            .map(|(m, _)| *m)
            .collect();
        writeln!(
            out,
            "{:>5} {:>12} {:>9.2} {:>16} {:>13} {:>13} {}",
            c.horizon,
            fmt(c.attenuation_pct, 4),
            c.lag_ms,
            fmt(c.tracking_error_dps, 4),
            fmt(c.noise_std_dps, 5),
            fmt(c.rms_error_dps, 5),
            mark
        )?;
    }
    for ((name, n), w) in ["amplitude rule (A)", "noise rule (S)", "residual rule (R)"]
        .iter()
        .zip(chosen)
        .zip(&choice.why)
    {
        writeln!(
            out,
            "{name}: {} - {w}",
            n.map_or("null".into(), |n| format!("N = {n}"))
        )?;
    }
    Ok(())
}
