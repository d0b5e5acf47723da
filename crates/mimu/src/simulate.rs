//! A seeded simulation of a gyro array (`mimu-sim`) written as a mimu array CSV or a mimu binary
//! log (`docs/log-format.md`, raw MPU9150 ADC counts), with the true body rate in a CSV beside
//! it. The same seed gives the same bytes, whatever the number of threads.
//!
//! # Examples
//! ```
//! use mimu::simulate::{Format, SimulateRequest, config, simulate};
//! let dir = std::env::temp_dir().join(format!("mimu-sim-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let req = SimulateRequest {
//!     config: config(None, Some("paper"), None).unwrap(),
//!     profile: "sine:1:20".parse().unwrap(),
//!     duration_s: 2.0,
//!     seed: 7,
//!     output: dir.join("sim.log"),
//!     format: Format::Log,
//!     truth: dir.join("sim.truth.csv"),
//!     decimals: 6,
//!     threads: 2,
//!     note: "doc example".into(),
//! };
//! let done = simulate(&req, &mut |_, _| {}).unwrap();
//! assert_eq!((done.frames, done.imus, done.saturated), (400, 4, 0));
//! ```
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use mimu_sim::output::{ArrayCsvWriter, TruthCsvWriter};
use mimu_sim::{ArrayConfig, ArraySimulator, Block, ProfileSpec};

use crate::error::{Error, Result, fail};

/// Output format of a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// mimu array CSV (`t,imu0.gx,...`, deg/s).
    Csv,
    /// mimu binary log (`docs/log-format.md`), raw ADC counts.
    Log,
}

impl Format {
    /// `.csv` gives the CSV, anything else the binary log.
    pub fn from_extension(path: &Path) -> Format {
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
        {
            Format::Csv
        } else {
            Format::Log
        }
    }
}

/// The array configuration from a TOML file or a preset (default: the paper's board, with its
/// 42 Hz DLPF: [`ArrayConfig::paper_board`]), with a sample rate \[Hz\] applied over it.
pub fn config(
    path: Option<&Path>,
    preset: Option<&str>,
    rate_hz: Option<f64>,
) -> Result<ArrayConfig> {
    let mut cfg = match (path, preset) {
        (Some(path), _) => ArrayConfig::from_toml_file(path)?,
        (None, Some(name)) => ArrayConfig::preset(name)?,
        (None, None) => ArrayConfig::paper_board(),
    };
    if let Some(r) = rate_hz {
        cfg.rate_hz = r;
        cfg.validate()
            .map_err(|e| Error::from(e).context("--rate"))?;
    }
    Ok(cfg)
}

/// `cfg` with the MPU9150 DLPF `spec` applied to every sensor: `off` (no filter stage) or a
/// bandwidth in Hz of the DLPF_CFG table (188, 98, 42, 20, 10, 5; [`mimu_sim::lowpass`]).
///
/// # Examples
/// ```
/// let cfg = mimu::simulate::config(None, Some("paper"), None).unwrap();
/// let f = mimu::simulate::with_dlpf(cfg.clone(), "20").unwrap().filter.unwrap();
/// assert_eq!(f.low_pass, mimu_sim::lowpass::LowPass::Mpu9150Dlpf { dlpf_cfg: 4 });
/// assert!(mimu::simulate::with_dlpf(cfg.clone(), "off").unwrap().filter.is_none());
/// assert!(mimu::simulate::with_dlpf(cfg, "50").is_err());
/// ```
pub fn with_dlpf(mut cfg: ArrayConfig, spec: &str) -> Result<ArrayConfig> {
    let spec = spec.trim();
    cfg.filter = if spec.eq_ignore_ascii_case("off") {
        None
    } else {
        let hz: f64 = spec.trim_end_matches("Hz").trim().parse().map_err(|_| {
            Error::invalid(format!(
                "--dlpf `{spec}`: not `off` or a bandwidth in Hz (188, 98, 42, 20, 10, 5)"
            ))
        })?;
        let low_pass = mimu_sim::lowpass::LowPass::dlpf_for_cutoff(hz)
            .map_err(|e| Error::from(e).context("--dlpf"))?;
        Some(mimu_sim::lowpass::FilterStage {
            internal_rate_hz: mimu_sim::lowpass::DLPF_INTERNAL_RATE_HZ,
            low_pass,
        })
    };
    cfg.validate()
        .map_err(|e| Error::from(e).context("--dlpf"))?;
    Ok(cfg)
}

/// The sensors' filter stage in a few words: `off`, `42 Hz` (an MPU9150 DLPF bandwidth), or
/// the filter's parameters.
pub fn filter_label(cfg: &ArrayConfig) -> String {
    use mimu_sim::lowpass::{DLPF_CUTOFF_HZ, LowPass};
    match cfg.filter.map(|f| (f.low_pass, f.internal_rate_hz)) {
        Some((LowPass::Mpu9150Dlpf { dlpf_cfg }, _)) if (1..=6).contains(&dlpf_cfg) => {
            format!("{} Hz", DLPF_CUTOFF_HZ[usize::from(dlpf_cfg) - 1])
        }
        Some((LowPass::Butterworth { order, cutoff_hz }, f)) => {
            format!("butterworth order {order} at {cutoff_hz} Hz from {f} Hz")
        }
        Some((LowPass::MovingAverage { length }, f)) => {
            format!("moving average of {length} at {f} Hz")
        }
        Some((other, _)) => format!("{other:?}"),
        None => "off".into(),
    }
}

/// The MPU9150 `DLPF_CFG` of the sensors' filter stage for the binary log's header, 0xFF when
/// there is none or it is not the MPU9150's.
fn dlpf_cfg(cfg: &ArrayConfig) -> u8 {
    match cfg.filter.map(|f| f.low_pass) {
        Some(mimu_sim::lowpass::LowPass::Mpu9150Dlpf { dlpf_cfg }) => dlpf_cfg,
        _ => 0xFF,
    }
}

/// `LOG.truth.csv` beside `LOG` (the log's extension replaced).
pub fn default_truth_path(log: &Path) -> PathBuf {
    let stem = log
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sim".into());
    log.with_file_name(format!("{stem}.truth.csv"))
}

/// What to simulate and where to write it.
pub struct SimulateRequest {
    /// The array.
    pub config: ArrayConfig,
    /// The motion.
    pub profile: ProfileSpec,
    /// Duration \[s\].
    pub duration_s: f64,
    /// Seed of the random numbers.
    pub seed: u64,
    /// The log.
    pub output: PathBuf,
    /// Its format.
    pub format: Format,
    /// The truth CSV (`t,gx,gy,gz`, deg/s, body frame).
    pub truth: PathBuf,
    /// Decimals of the rates in CSV output.
    pub decimals: usize,
    /// Threads (the output does not depend on them).
    pub threads: usize,
    /// A comment written into both files (how they were made).
    pub note: String,
}

/// What a simulation wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Simulated {
    /// Frames written.
    pub frames: u64,
    /// IMUs per frame.
    pub imus: usize,
    /// Sensor samples clipped at the digitizer's range.
    pub saturated: u64,
}

fn create(path: &Path) -> Result<File> {
    File::create(path).map_err(|e| mimu_io::Error::io(path, e).into())
}

fn io_at(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| mimu_io::Error::io(path, e).into()
}

/// Runs the simulation; `progress` gets the frames written so far and the total after every
/// block.
pub fn simulate(req: &SimulateRequest, progress: &mut dyn FnMut(u64, u64)) -> Result<Simulated> {
    let mut sim = ArraySimulator::new(&req.config, &req.profile, req.duration_s, req.seed)?;
    let n = sim.imu_count();
    let total = sim.frame_count();
    let truth_io = io_at(&req.truth);
    let mut truth =
        TruthCsvWriter::new(create(&req.truth)?, &[&req.note], req.decimals).map_err(&truth_io)?;
    let frames = match req.format {
        Format::Csv => {
            let out_io = io_at(&req.output);
            let mut w = ArrayCsvWriter::new(create(&req.output)?, n, &[&req.note], req.decimals)
                .map_err(&out_io)?;
            let mut block = Block::default();
            let mut frames = 0u64;
            while sim.fill_block(&mut block, 8192, req.threads)? > 0 {
                w.write_block(&block).map_err(&out_io)?;
                truth.write_block(&block).map_err(&truth_io)?;
                frames += block.len() as u64;
                progress(frames, total);
            }
            w.finish().map_err(&out_io)?;
            frames
        }
        Format::Log => write_binary_log(req, &mut sim, &mut truth, &mut |f| progress(f, total))?,
    };
    truth.finish().map_err(&truth_io)?;
    Ok(Simulated {
        frames,
        imus: n,
        saturated: (0..n).map(|i| sim.saturated_samples(i)).sum(),
    })
}

/// A std writer as a `mimu_log` sink.
struct IoSink<W: Write>(std::io::BufWriter<W>);

impl<W: Write> mimu_log::Sink for IoSink<W> {
    type Error = std::io::Error;
    fn write_all(&mut self, bytes: &[u8]) -> std::result::Result<(), std::io::Error> {
        self.0.write_all(bytes)
    }
}

/// The binary log's header, or why the array does not fit it.
fn log_header(cfg: &ArrayConfig, n: usize) -> Result<mimu_log::Header> {
    let d = cfg.digitizer;
    let fs_dps = d.range_dps as u16;
    let lsb = mimu_log::gyro_lsb_per_dps(fs_dps).map(f64::from);
    if f64::from(fs_dps) != d.range_dps
        || lsb.is_none_or(|l| (l - d.lsb_per_dps).abs() > 1e-4)
        || d.adc_bits != 16
    {
        fail!(
            "the binary log stores MPU9150 ADC counts: the digitizer must be 250/500/1000/2000 deg/s at \
             131/65.5/32.8/16.4 LSB per deg/s with 16 bits (got {} deg/s, {} LSB per deg/s, {} bits); use a .csv output",
            d.range_dps,
            d.lsb_per_dps,
            d.adc_bits
        );
    }
    let rate_mhz = (cfg.rate_hz * 1000.0).round();
    if rate_mhz < 1.0 || rate_mhz > f64::from(u32::MAX) {
        fail!("rate {} Hz does not fit the log header", cfg.rate_hz);
    }
    if n > mimu_log::MAX_SENSORS {
        fail!(
            "the binary log holds at most {} sensors, the array has {n}",
            mimu_log::MAX_SENSORS
        );
    }
    // the simulator models the gyros only: the accelerometer fields are zeros, and say so
    let mut header = mimu_log::Header::new(
        n as u8,
        rate_mhz as u32,
        fs_dps,
        4,
        dlpf_cfg(cfg),
        b"mimu-sim",
    );
    header.flags |= mimu_log::FLAG_NO_ACCEL;
    Ok(header)
}

fn write_binary_log(
    req: &SimulateRequest,
    sim: &mut ArraySimulator,
    truth: &mut TruthCsvWriter<File>,
    progress: &mut dyn FnMut(u64),
) -> Result<u64> {
    let (cfg, output) = (&req.config, req.output.as_path());
    let n = sim.imu_count();
    let header = log_header(cfg, n)?;
    let note = format!("{}; accelerometers not simulated (zero)", req.note);
    let ext = [mimu_log::Extension {
        kind: mimu_log::EXTENSION_NOTE,
        payload: note.as_bytes(),
    }];
    let sink = IoSink(std::io::BufWriter::with_capacity(1 << 16, create(output)?));
    let mut w = mimu_log::LogWriter::new(sink, &header, &ext)
        .map_err(|e| Error::invalid(format!("{}: {e:?}", output.display())))?;
    let mut block = Block::default();
    let mut samples = vec![mimu_log::SensorSample::default(); n];
    let mut frames = 0u64;
    let lsb_per_dps = cfg.digitizer.lsb_per_dps;
    while sim.fill_block(&mut block, 8192, req.threads)? > 0 {
        for f in 0..block.len() {
            for (i, s) in samples.iter_mut().enumerate() {
                // The digitiser already quantized to these counts; this only recovers the integer.
                s.gyro = block.gyro(f, i).map(|v| (v * lsb_per_dps).round() as i16);
            }
            let index = block.first_index + f as u64;
            let t_us = (index as f64 * 1e6 / cfg.rate_hz).round() as u64;
            w.write_record(index as u32, t_us, &samples)
                .map_err(|e| Error::invalid(format!("writing {}: {e:?}", output.display())))?;
        }
        truth.write_block(&block).map_err(io_at(&req.truth))?;
        frames += block.len() as u64;
        progress(frames);
    }
    let IoSink(mut buf) = w.into_inner();
    buf.flush().map_err(io_at(output))?;
    Ok(frames)
}
