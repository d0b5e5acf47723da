//! `mimu simulate`: a seeded simulation of a gyro array, written as a mimu array CSV or a mimu
//! binary log, with the true body rate in a CSV beside it. Thin over `mimu::simulate`.
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::bail;
use mimu::simulate::{
    Format, SimulateRequest, config, default_truth_path, filter_label, simulate, with_dlpf,
};
use mimu_sim::ProfileSpec;

use super::paths::{Named, check_outputs, some};
use crate::cli::whole;
use crate::messages::message;

/// Output format of `mimu simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// mimu array CSV (`t,imu0.gx,...`, deg/s).
    Csv,
    /// mimu binary log (`docs/log-format.md`), raw ADC counts.
    Log,
}

/// Arguments of `mimu simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Array configuration (TOML; see `mimu simulate --preset paper --dump-config`).
    #[arg(long, conflicts_with = "preset")]
    pub config: Option<PathBuf>,
    /// A built-in array: `paper` (four MPU9150s, Table 1 ARW and RRW, 200 Hz, +-2000 deg/s).
    #[arg(long)]
    pub preset: Option<String>,
    /// Motion: static | rate:DPS[:AXIS] | sine:HZ:AMP[:AXIS] | seq:SPEC@S,SPEC@S,... | truth:PATH.
    #[arg(long, default_value = "static")]
    pub profile: String,
    /// Duration, s.
    #[arg(long, required_unless_present = "dump_config")]
    pub duration: Option<f64>,
    /// Sample rate, Hz (overrides the configuration's `rate_hz`).
    #[arg(long)]
    pub rate: Option<f64>,
    /// The sensors' MPU9150 digital low-pass filter: `off` or its bandwidth in Hz (188, 98, 42,
    /// 20, 10, 5 = DLPF_CFG 1..6, at 1 kHz before decimation). The `paper` preset uses 42.
    #[arg(long)]
    pub dlpf: Option<String>,
    /// Seed of the random numbers: the same seed gives the same bytes.
    #[arg(long, default_value_t = 0, value_parser = whole(0u64.., ""))]
    pub seed: u64,
    /// Output log; `.csv` gives the array CSV, anything else the binary log (see --format).
    #[arg(short = 'o', long, required_unless_present = "dump_config")]
    pub output: Option<PathBuf>,
    /// Output format (default: from the extension of -o).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Truth CSV (`t,gx,gy,gz`, deg/s, body frame); default: beside the log, `NAME.truth.csv`.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Decimals of the rates in CSV output (6 = 1e-6 deg/s).
    #[arg(long, default_value_t = 6, value_parser = whole(0..=usize::from(u16::MAX), ""))]
    pub decimals: usize,
    /// Threads (the output does not depend on it); default: all cores.
    #[arg(long, value_parser = whole(0usize.., ""))]
    pub threads: Option<usize>,
    /// Print the effective array configuration as TOML and exit.
    #[arg(long)]
    pub dump_config: bool,
}

fn progress() -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(0);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "simulating {bar:40} {pos}/{len} frames ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(pb)
}

/// Runs `mimu simulate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut cfg = config(args.config.as_deref(), args.preset.as_deref(), args.rate)?;
    if let Some(d) = &args.dlpf {
        cfg = with_dlpf(cfg, d)?;
    }
    if args.dump_config {
        std::io::stdout()
            .lock()
            .write_all(cfg.to_toml_string().as_bytes())?;
        return Ok(ExitCode::SUCCESS);
    }
    let (Some(duration_s), Some(output)) = (args.duration, args.output.as_ref()) else {
        bail!("--duration and -o are required");
    };
    let profile: ProfileSpec = args.profile.parse()?;
    let format = match args.format {
        Some(FormatArg::Csv) => Format::Csv,
        Some(FormatArg::Log) => Format::Log,
        None => Format::from_extension(output),
    };
    let truth = args
        .truth
        .clone()
        .unwrap_or_else(|| default_truth_path(output));
    let profile_input = args.profile.strip_prefix("truth:").map(Path::new);
    let inputs: Vec<Named> = [
        some("--config", &args.config),
        profile_input.map(|p| Named::new("--profile truth:", p)),
    ]
    .into_iter()
    .flatten()
    .collect();
    check_outputs(
        &inputs,
        &[Named::new("-o", output), Named::new("--truth", &truth)],
    )?;
    let origin = match (&args.config, &args.preset) {
        (Some(p), _) => format!("config={}", p.display()),
        (None, Some(p)) => format!("preset={p}"),
        (None, None) => "preset=paper".into(),
    };
    let note = format!(
        "mimu simulate {origin} profile={} duration_s={duration_s} rate_hz={} seed={} dlpf={}",
        args.profile,
        cfg.rate_hz,
        args.seed,
        filter_label(&cfg)
    );
    let (rate_hz, range_dps) = (cfg.rate_hz, cfg.digitizer.range_dps);
    let req = SimulateRequest {
        config: cfg,
        profile,
        duration_s,
        seed: args.seed,
        output: output.clone(),
        format,
        truth,
        decimals: args.decimals,
        threads: args
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1),
        note,
    };
    let pb = progress();
    let done = simulate(&req, &mut |frames, total| {
        if let Some(pb) = &pb {
            pb.set_length(total);
            pb.set_position(frames);
        }
    })?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    message!(
        "wrote {} ({} frames x {} IMUs, {:.3} s at {rate_hz} Hz, gyro in deg/s) and truth {}",
        output.display(),
        done.frames,
        done.imus,
        done.frames as f64 / rate_hz,
        req.truth.display()
    );
    if done.saturated > 0 {
        message!(
            "warning: {} sensor samples saturated at +-{range_dps} deg/s",
            done.saturated
        );
    }
    Ok(ExitCode::SUCCESS)
}
