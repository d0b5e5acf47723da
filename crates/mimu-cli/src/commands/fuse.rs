//! `mimu fuse`: bias removal, rotation into the body frame, the MMSE fuser (eqs 8-10) and the
//! iterative UFIR filter (eqs 18-21), through `mimu_core::chain::FusionChain` (the code the MCU
//! runs). Output CSV `t,gx,gy,gz` in the input's gyro unit, body frame.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use mimu_core::calib::{SensorCalib, sample_variance_from_arw};
use mimu_core::chain::FusionChain;
use mimu_core::frame::Rotation;
use mimu_core::fuse::DiagonalFuser;
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, CsvWriter, Frame, Reason};

use super::calib_check;
use super::log_input::{LogArgs, progress, report_stats};
use super::paths::{Named, check_outputs, some};

/// Most IMUs an array may have (OpenShoe boards carry up to 32).
pub const MAX_IMUS: usize = 32;
/// Longest UFIR horizon, samples.
pub const MAX_HORIZON: usize = 4096;

/// How the IMUs are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Layer 1 (MMSE, eqs 8-10) then layer 2 (iterative UFIR, K states, horizon N): the paper.
    MmseUfir,
    /// Layer 1 only.
    Mmse,
    /// The plain mean of the bias-corrected, rotated IMUs.
    Mean,
    /// One IMU, bias-corrected and rotated.
    Imu(usize),
    /// The gyro-array Kalman filter (state [omega, b_1..b_n], `mimu_core::kalman`).
    Kalman,
}

fn parse_method(s: &str) -> Result<Method, String> {
    match s {
        "mmse-ufir" => Ok(Method::MmseUfir),
        "mmse" => Ok(Method::Mmse),
        "mean" => Ok(Method::Mean),
        "kalman" => Ok(Method::Kalman),
        other => match other.strip_prefix("imu:").map(str::parse::<usize>) {
            Some(Ok(i)) => Ok(Method::Imu(i)),
            _ => Err(format!(
                "unknown method `{other}` (mmse-ufir, mmse, mean, kalman or imu:I)"
            )),
        },
    }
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

/// Runs `mimu fuse`.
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
    if calib.imu.len() != meta.imu_count {
        return Err(mimu_io::Error::content(
            &args.calib,
            mimu_io::Location::File,
            Reason::ImuCountMismatch {
                log: meta.imu_count,
                calibration: calib.imu.len(),
            },
        )
        .into());
    }
    let rate = calib_check::log_rate(&args.log, meta.nominal_rate_hz)?;
    calib_check::check(
        &calib,
        &args.calib,
        &args.log.display(),
        rate,
        meta.gyro_unit,
    )?;
    if meta.imu_count > MAX_IMUS {
        bail!("{} IMUs; at most {MAX_IMUS} are supported", meta.imu_count);
    }
    let n = meta.imu_count;
    let unit = meta.gyro_unit;
    let to_log = calib.gyro_unit.factor_to(unit);
    let mut sensors = Vec::with_capacity(n);
    for c in &calib.imu {
        let rotation = Rotation::new(c.rotation_or_identity())
            .map_err(|e| anyhow::anyhow!("{}: imu {}: {e}", args.calib.display(), c.index))?;
        let mut variance = [0.0; 3];
        let mut bias = [0.0; 3];
        for a in 0..3 {
            bias[a] = c.bias[a] * to_log;
            variance[a] = sample_variance_from_arw(c.arw[a] * to_log, calib.rate_hz);
        }
        sensors.push(SensorCalib {
            bias_dps: bias,
            variance_dps2: variance,
            rotation,
        });
    }
    if let Method::Imu(i) = args.method
        && i >= n
    {
        bail!("--method imu:{i}: the log has IMUs 0..{}", n - 1);
    }
    let filter = PolyConfig {
        order: args.order,
        horizon: args.horizon,
        shift: args.shift,
    };
    let mut kalman = match args.method {
        Method::Kalman => Some(super::methods::kalman(
            &calib,
            unit,
            calib.rate_hz,
            args.horizon,
            &args.kalman,
        )?),
        _ => None,
    };
    let t_shift_ns = if args.method == Method::MmseUfir {
        (f64::from(args.shift) * 1e9 / calib.rate_hz).round() as i64
    } else {
        0
    };
    let mut chain = match args.method {
        Method::MmseUfir => Some(
            FusionChain::<f64, MAX_IMUS, MAX_HORIZON>::new(&sensors, filter).map_err(|e| {
                anyhow::anyhow!("--order {} --horizon {}: {e}", args.order, args.horizon)
            })?,
        ),
        _ => None,
    };
    let variances: Vec<[f64; 3]> = match args.method {
        Method::Mean => vec![[1.0; 3]; n],
        _ => sensors.iter().map(|s| s.variance_dps2).collect(),
    };
    let fuser = DiagonalFuser::<f64, MAX_IMUS>::new(&variances)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.calib.display()))?;

    let mut ft = match args.fault_tolerant {
        true => Some(super::fuse_fault::FaultStage::new(
            args.method,
            filter,
            &sensors,
            calib.rate_hz,
            unit,
            args.events.clone(),
        )?),
        false => None,
    };
    let mut out = CsvWriter::create(&args.output)?;
    // the unit travels with the numbers (every CSV reader of mimu takes it from here)
    out.line(&format!("# gyro_unit={unit}"))?;
    out.line("t,gx,gy,gz")?;
    let bar = progress(reader.as_ref(), "fuse");
    let mut frame = Frame::for_meta(&meta);
    let mut valid = vec![[true; 3]; n];
    let mut body = vec![[0.0; 3]; n];
    let (mut frames, mut rows, mut held) = (0u64, 0u64, 0u64);
    while reader.next_frame(&mut frame)? {
        frames += 1;
        if frames.is_multiple_of(65_536) {
            bar.set_position(reader.bytes_read());
        }
        for i in 0..n {
            valid[i] = [frame.valid[i]; 3];
        }
        if let Some(ft) = ft.as_mut() {
            if let Some(rate) = ft.process(&frame.gyro, &valid, &sensors)? {
                out.stamped_row(frame.t_ns, &rate)?;
                rows += 1;
            } else {
                held += 1;
            }
            continue;
        }
        let rate = match args.method {
            Method::MmseUfir => {
                let chain = chain.as_mut().context("chain")?;
                let o = chain
                    .process_frame(&frame.gyro, &valid)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                if !o.filtered.iter().all(|&f| f) {
                    held += 1;
                    continue;
                }
                o.rate_dps
            }
            Method::Mmse | Method::Mean => {
                for i in 0..n {
                    body[i] = sensors[i].correct(frame.gyro[i]);
                }
                let f = fuser
                    .fuse(&body, &valid)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                if !f.all_valid() {
                    held += 1;
                    continue;
                }
                f.rate
            }
            Method::Imu(i) => {
                if !frame.valid[i] {
                    held += 1;
                    continue;
                }
                sensors[i].correct(frame.gyro[i])
            }
            Method::Kalman => {
                for i in 0..n {
                    body[i] = sensors[i].correct(frame.gyro[i]);
                }
                let r = kalman.as_mut().context("kalman")?.update(&body, &valid)?;
                if !frame.valid.iter().any(|&v| v) {
                    held += 1;
                    continue;
                }
                r
            }
        };
        out.stamped_row(frame.t_ns + t_shift_ns, &rate)?;
        rows += 1;
    }
    out.finish()?;
    bar.finish_and_clear();
    let stats = reader.stats();
    report_stats(&stats);
    if let Some(ft) = ft {
        ft.finish()?;
    }
    let method = match args.method {
        Method::MmseUfir => format!(
            "mmse-ufir (K = {}, N = {} samples, p = {})",
            args.order, args.horizon, args.shift
        ),
        Method::Kalman => format!(
            "kalman (random-walk rate matched to N = {} unless set)",
            args.horizon
        ),
        Method::Mmse => "mmse".into(),
        Method::Mean => "mean".into(),
        Method::Imu(i) => format!("imu:{i}"),
    };
    eprintln!(
        "fused {frames} frames of {n} IMUs with {method}: {rows} rows [{unit}, body frame] to {}; \
         {held} frames without a valid IMU left out; {:.3} s",
        args.output.display(),
        started.elapsed().as_secs_f64()
    );
    if rows == 0 {
        bail!("no output row: no frame had a valid IMU on every axis");
    }
    Ok(ExitCode::SUCCESS)
}
