//! `mimu simulate`: a seeded simulation of a gyro array, written as a mimu array CSV or a mimu
//! binary log, with the true body rate in a CSV beside it. Thin over `mimu-sim`.
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_sim::output::{ArrayCsvWriter, TruthCsvWriter};
use mimu_sim::{ArrayConfig, ArraySimulator, Block, ProfileSpec};

use super::paths::{Named, check_outputs, some};

/// Output format of `mimu simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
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
    /// Seed of the random numbers: the same seed gives the same bytes.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output log; `.csv` gives the array CSV, anything else the binary log (see --format).
    #[arg(short = 'o', long, required_unless_present = "dump_config")]
    pub output: Option<PathBuf>,
    /// Output format (default: from the extension of -o).
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Truth CSV (`t,gx,gy,gz`, deg/s, body frame); default: beside the log, `NAME.truth.csv`.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Decimals of the rates in CSV output (6 = 1e-6 deg/s).
    #[arg(long, default_value_t = 6)]
    pub decimals: usize,
    /// Threads (the output does not depend on it); default: all cores.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the effective array configuration as TOML and exit.
    #[arg(long)]
    pub dump_config: bool,
}

/// The array configuration chosen by `--config` / `--preset` (default: the paper's array), with
/// `--rate` applied.
pub fn load_config(
    config: Option<&Path>,
    preset: Option<&str>,
    rate_hz: Option<f64>,
) -> anyhow::Result<ArrayConfig> {
    let mut cfg = match (config, preset) {
        (Some(path), _) => ArrayConfig::from_toml_file(path)?,
        (None, Some(name)) => ArrayConfig::preset(name)?,
        (None, None) => ArrayConfig::paper(),
    };
    if let Some(r) = rate_hz {
        cfg.rate_hz = r;
        cfg.validate().context("--rate")?;
    }
    Ok(cfg)
}

/// `LOG.truth.csv` beside `LOG` (the log's extension replaced).
pub fn default_truth_path(log: &Path) -> PathBuf {
    let stem = log
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sim".into());
    log.with_file_name(format!("{stem}.truth.csv"))
}

fn progress(total: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(total);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "simulating {bar:40} {pos}/{len} frames ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(pb)
}

fn create(path: &Path) -> anyhow::Result<File> {
    File::create(path).with_context(|| format!("cannot create {}", path.display()))
}

/// Runs `mimu simulate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let cfg = load_config(args.config.as_deref(), args.preset.as_deref(), args.rate)?;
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
    let format = args.format.unwrap_or_else(|| {
        if output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        {
            Format::Csv
        } else {
            Format::Log
        }
    });
    let truth_path = args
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
        &[Named::new("-o", output), Named::new("--truth", &truth_path)],
    )?;
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let mut sim = ArraySimulator::new(&cfg, &profile, duration_s, args.seed)?;
    let n = sim.imu_count();
    let origin = match (&args.config, &args.preset) {
        (Some(p), _) => format!("config={}", p.display()),
        (None, Some(p)) => format!("preset={p}"),
        (None, None) => "preset=paper".into(),
    };
    let note = format!(
        "mimu simulate {origin} profile={} duration_s={duration_s} rate_hz={} seed={}",
        args.profile, cfg.rate_hz, args.seed
    );
    let mut truth = TruthCsvWriter::new(create(&truth_path)?, &[&note], args.decimals)?;
    let pb = progress(sim.frame_count());
    let mut block = Block::default();
    let mut frames = 0u64;
    match format {
        Format::Csv => {
            let mut w = ArrayCsvWriter::new(create(output)?, n, &[&note], args.decimals)?;
            while sim.fill_block(&mut block, 8192, threads)? > 0 {
                w.write_block(&block)
                    .with_context(|| format!("writing {}", output.display()))?;
                truth
                    .write_block(&block)
                    .with_context(|| format!("writing {}", truth_path.display()))?;
                frames += block.len() as u64;
                if let Some(pb) = &pb {
                    pb.set_position(frames);
                }
            }
            w.finish()
                .with_context(|| format!("writing {}", output.display()))?;
        }
        Format::Log => {
            frames = write_binary_log(
                &cfg,
                &mut sim,
                &mut truth,
                output,
                &note,
                threads,
                pb.as_ref(),
            )?;
        }
    }
    truth
        .finish()
        .with_context(|| format!("writing {}", truth_path.display()))?;
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let saturated: u64 = (0..n).map(|i| sim.saturated_samples(i)).sum();
    eprintln!(
        "wrote {} ({frames} frames x {n} IMUs, {:.1} s at {} Hz, gyro in deg/s) and truth {}",
        output.display(),
        frames as f64 / cfg.rate_hz,
        cfg.rate_hz,
        truth_path.display()
    );
    if saturated > 0 {
        eprintln!(
            "warning: {saturated} sensor samples saturated at +-{} deg/s",
            cfg.digitizer.range_dps
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A std writer as a `mimu_log` sink.
struct IoSink<W: Write>(std::io::BufWriter<W>);

impl<W: Write> mimu_log::Sink for IoSink<W> {
    type Error = std::io::Error;
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), std::io::Error> {
        self.0.write_all(bytes)
    }
}

fn write_binary_log(
    cfg: &ArrayConfig,
    sim: &mut ArraySimulator,
    truth: &mut TruthCsvWriter<File>,
    output: &Path,
    note: &str,
    threads: usize,
    pb: Option<&indicatif::ProgressBar>,
) -> anyhow::Result<u64> {
    let d = cfg.digitizer;
    let fs_dps = d.range_dps as u16;
    let lsb = mimu_log::gyro_lsb_per_dps(fs_dps).map(f64::from);
    if f64::from(fs_dps) != d.range_dps
        || lsb.is_none_or(|l| (l - d.lsb_per_dps).abs() > 1e-4)
        || d.adc_bits != 16
    {
        bail!(
            "the binary log stores MPU9150 ADC counts: the digitizer must be 250/500/1000/2000 deg/s at \
             131/65.5/32.8/16.4 LSB per deg/s with 16 bits (got {} deg/s, {} LSB per deg/s, {} bits); use a .csv output",
            d.range_dps,
            d.lsb_per_dps,
            d.adc_bits
        );
    }
    let rate_mhz = (cfg.rate_hz * 1000.0).round();
    if rate_mhz < 1.0 || rate_mhz > f64::from(u32::MAX) {
        bail!("rate {} Hz does not fit the log header", cfg.rate_hz);
    }
    let n = sim.imu_count();
    if n > mimu_log::MAX_SENSORS {
        bail!(
            "the binary log holds at most {} sensors, the array has {n}",
            mimu_log::MAX_SENSORS
        );
    }
    let header = mimu_log::Header::new(n as u8, rate_mhz as u32, fs_dps, 4, 0xFF, b"mimu-sim");
    let note = format!("{note}; accelerometers not simulated (zero)");
    let ext = [mimu_log::Extension {
        kind: mimu_log::EXTENSION_NOTE,
        payload: note.as_bytes(),
    }];
    let sink = IoSink(std::io::BufWriter::with_capacity(1 << 16, create(output)?));
    let mut w = mimu_log::LogWriter::new(sink, &header, &ext)
        .map_err(|e| anyhow::anyhow!("{}: {e:?}", output.display()))?;
    let mut block = Block::default();
    let mut samples = vec![mimu_log::SensorSample::default(); n];
    let mut frames = 0u64;
    while sim.fill_block(&mut block, 8192, threads)? > 0 {
        for f in 0..block.len() {
            for (i, s) in samples.iter_mut().enumerate() {
                // The digitiser already quantized to these counts; this only recovers the integer.
                s.gyro = block.gyro(f, i).map(|v| (v * d.lsb_per_dps).round() as i16);
            }
            let index = block.first_index + f as u64;
            let t_us = (index as f64 * 1e6 / cfg.rate_hz).round() as u64;
            w.write_record(index as u32, t_us, &samples)
                .map_err(|e| anyhow::anyhow!("writing {}: {e:?}", output.display()))?;
        }
        truth.write_block(&block)?;
        frames += block.len() as u64;
        if let Some(pb) = pb {
            pb.set_position(frames);
        }
    }
    let IoSink(mut buf) = w.into_inner();
    buf.flush()
        .with_context(|| format!("writing {}", output.display()))?;
    Ok(frames)
}
