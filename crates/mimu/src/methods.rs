//! The fusion methods over a calibration: the calibration turned into the core's per-sensor
//! corrections (bias, rotation, per-sample variance R_i = ARW^2 fs), the gyro-array Kalman
//! filter's tuning from it, and every method run over a log held in memory (for
//! [`crate::compare`], which scores them on the same data).
use std::path::Path;
use std::time::Instant;

use mimu_core::calib::{SensorCalib, sample_variance_from_arw};
use mimu_core::chain::FusionChain;
use mimu_core::frame::Rotation;
use mimu_core::fuse::DiagonalFuser;
use mimu_core::kalman::{ArrayKalman, KalmanConfig, OmegaModel};
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, Frame, FrameReader, GyroUnit, Reason};

use crate::error::{Error, Result, fail};

/// Most IMUs an array may have (OpenShoe boards carry up to 32).
pub const MAX_IMUS: usize = 32;
/// Longest UFIR horizon, samples.
pub const MAX_HORIZON: usize = 4096;

/// Tuning of the Kalman baseline beyond what the calibration gives (R from ARW, bias walk from
/// RRW, bias prior from the calibration's standard error).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KalmanTuning {
    /// Equal correlation rho between the IMUs' white noise, R_ij = rho N_i N_j fs.
    pub correlation: f64,
    /// density of the body-rate random walk, gyro unit/s/sqrt(s) (default: matched to
    /// --horizon, i.e. the noise power gain 1/N of the N-sample moving average).
    pub kalman_rate_walk: Option<f64>,
    /// model the body rate as first-order Markov with this correlation time, s.
    pub kalman_markov_tau_s: Option<f64>,
    /// stationary std of the Markov body rate, gyro unit.
    pub kalman_rate_std: Option<f64>,
    /// constrain the residual biases to sum to zero (their common mode is not
    /// observable; without this, part of every rate change can settle in it).
    pub kalman_zero_mean_bias: bool,
}

/// The calibration in the log's unit: per IMU bias, per-sample variance and rotation.
pub fn sensors(calib: &Calibration, path: &Path, unit: GyroUnit) -> Result<Vec<SensorCalib<f64>>> {
    let to_log = calib.gyro_unit.factor_to(unit);
    calib
        .imu
        .iter()
        .map(|c| {
            let rotation = Rotation::new(c.rotation_or_identity())
                .map_err(|e| Error::invalid(format!("{}: imu {}: {e}", path.display(), c.index)))?;
            let mut variance = [0.0; 3];
            let mut bias = [0.0; 3];
            for a in 0..3 {
                bias[a] = c.bias[a] * to_log;
                variance[a] = sample_variance_from_arw(c.arw[a] * to_log, calib.rate_hz);
            }
            Ok(SensorCalib {
                bias_dps: bias,
                variance_dps2: variance,
                rotation,
            })
        })
        .collect()
}

/// Checks that the calibration has one entry per IMU of the log.
pub fn check_imu_count(calib: &Calibration, path: &Path, imu_count: usize) -> Result<()> {
    if calib.imu.len() != imu_count {
        return Err(mimu_io::Error::content(
            path,
            mimu_io::Location::File,
            Reason::ImuCountMismatch {
                log: imu_count,
                calibration: calib.imu.len(),
            },
        )
        .into());
    }
    if imu_count > MAX_IMUS {
        fail!("{imu_count} IMUs; at most {MAX_IMUS} are supported");
    }
    Ok(())
}

/// A sensor-frame per-axis quantity `q` (a standard deviation or density) seen on body axis `a`
/// through the rotation: `sqrt(sum_k R_ak^2 q_k^2)` (independent sensor axes).
pub fn body_axis(rot: &[[f64; 3]; 3], q: [f64; 3], a: usize) -> f64 {
    (0..3)
        .map(|k| (rot[a][k] * q[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The Kalman baseline for the log's unit at `rate_hz` from the calibration: per body axis
/// `R_ij = rho_ij N_i N_j fs` (N_i the ARW rotated into the body axis), bias walk `K_i^2 / fs`
/// from the RRW (0 where the calibration has none), bias prior std = std / sqrt(samples) where
/// the calibration has both. The body rate is a random walk matched to `horizon` unless
/// `args` says otherwise.
pub fn kalman(
    calib: &Calibration,
    unit: GyroUnit,
    rate_hz: f64,
    horizon: usize,
    args: &KalmanTuning,
) -> Result<Kalman> {
    let n = calib.imu.len();
    Ok(if n <= 4 {
        Kalman::S4(Box::new(kalman_sized(calib, unit, rate_hz, horizon, args)?))
    } else if n <= 8 {
        Kalman::S8(Box::new(kalman_sized(calib, unit, rate_hz, horizon, args)?))
    } else {
        Kalman::S32(Box::new(kalman_sized(calib, unit, rate_hz, horizon, args)?))
    })
}

/// The Kalman baseline at the smallest capacity that holds the array (its cost per sample
/// grows with the capacity S, not only with the sensors in use).
#[derive(Debug, Clone)]
pub enum Kalman {
    /// Up to 4 IMUs.
    S4(Box<ArrayKalman<f64, 4>>),
    /// Up to 8 IMUs.
    S8(Box<ArrayKalman<f64, 8>>),
    /// Up to [`MAX_IMUS`].
    S32(Box<ArrayKalman<f64, MAX_IMUS>>),
}

impl Kalman {
    /// One frame of bias-corrected body rates.
    pub fn update(&mut self, rates: &[[f64; 3]], valid: &[[bool; 3]]) -> Result<[f64; 3]> {
        match self {
            Kalman::S4(k) => k.update(rates, valid),
            Kalman::S8(k) => k.update(rates, valid),
            Kalman::S32(k) => k.update(rates, valid),
        }
        .map_err(|e| Error::invalid(format!("Kalman: {e}")))
    }
}

fn kalman_sized<const S: usize>(
    calib: &Calibration,
    unit: GyroUnit,
    rate_hz: f64,
    horizon: usize,
    args: &KalmanTuning,
) -> Result<ArrayKalman<f64, S>> {
    let to_log = calib.gyro_unit.factor_to(unit);
    let n = calib.imu.len();
    let mut cfgs = Vec::with_capacity(3);
    for a in 0..3 {
        let mut arw = Vec::with_capacity(n);
        let mut rrw = Vec::with_capacity(n);
        let mut prior = [0.0; S];
        for (i, c) in calib.imu.iter().enumerate() {
            let rot = c.rotation_or_identity();
            arw.push(body_axis(&rot, c.arw.map(|v| v * to_log), a));
            rrw.push(
                c.rrw
                    .map_or(0.0, |r| body_axis(&rot, r.map(|v| v * to_log), a)),
            );
            if let (Some(s), Some(m)) = (c.std, c.samples)
                && m > 0
            {
                prior[i] = body_axis(&rot, s.map(|v| v * to_log), a) / (m as f64).sqrt();
            }
        }
        let placeholder = OmegaModel::RandomWalk {
            accel_density_dps2_per_sqrt_hz: 1.0,
        };
        let mut cfg = KalmanConfig::<f64, S>::new(rate_hz, &arw, &rrw, placeholder)
            .map_err(|e| Error::invalid(format!("Kalman axis {a}: {e}")))?;
        if args.correlation != 0.0 {
            cfg = cfg
                .with_equal_correlation(args.correlation)
                .map_err(|e| Error::invalid(format!("--correlation {}: {e}", args.correlation)))?;
        }
        cfg.initial_bias_std_dps = prior;
        cfg.zero_mean_bias = args.kalman_zero_mean_bias;
        cfg.omega = match (
            args.kalman_markov_tau_s,
            args.kalman_rate_std,
            args.kalman_rate_walk,
        ) {
            (Some(tau), Some(std), _) => OmegaModel::Markov {
                correlation_time_s: tau,
                std_dps: std,
            },
            (_, _, Some(q)) => OmegaModel::RandomWalk {
                accel_density_dps2_per_sqrt_hz: q,
            },
            _ => {
                let rt = cfg
                    .fused_variance()
                    .map_err(|e| Error::invalid(format!("Kalman axis {a}: {e}")))?;
                OmegaModel::matched_to_horizon(horizon, rt, rate_hz)
            }
        };
        cfg.validate()
            .map_err(|e| Error::invalid(format!("Kalman axis {a}: {e}")))?;
        cfgs.push(cfg);
    }
    let cfgs: [KalmanConfig<f64, S>; 3] = [cfgs[0], cfgs[1], cfgs[2]];
    ArrayKalman::new(cfgs).map_err(|e| Error::invalid(format!("Kalman: {e}")))
}

/// A log in memory: time, and per frame each IMU's raw rate (log unit, sensor frame) and
/// validity.
pub struct Loaded {
    /// The first frame's stamp \[ns\] (`t_s` counts from it).
    pub t0_ns: i64,
    /// The first stamp of the log's first input (file or topic) \[ns\]: where "seconds from the
    /// start" count from.
    pub input_start_ns: i64,
    /// Time of each frame, s.
    pub t_s: Vec<f64>,
    /// Raw rates, `[frame][imu]`.
    pub gyro: Vec<Vec<[f64; 3]>>,
    /// Validity, `[frame][imu]`.
    pub valid: Vec<Vec<bool>>,
    /// The log's gyro unit.
    pub unit: GyroUnit,
    /// IMUs per frame.
    pub imu_count: usize,
}

impl Loaded {
    /// Reads every frame of `reader`.
    pub fn read(reader: &mut dyn FrameReader) -> Result<Loaded> {
        let meta = reader.meta().clone();
        let mut frame = Frame::for_meta(&meta);
        let mut out = Loaded {
            t0_ns: 0,
            input_start_ns: 0,
            t_s: Vec::new(),
            gyro: Vec::new(),
            valid: Vec::new(),
            unit: meta.gyro_unit,
            imu_count: meta.imu_count,
        };
        while reader.next_frame(&mut frame)? {
            if out.t_s.is_empty() {
                out.t0_ns = frame.t_ns;
            }
            // from integer stamps: an epoch stamp as f64 seconds would lose 0.24 us
            out.t_s.push((frame.t_ns - out.t0_ns) as f64 * 1e-9);
            out.gyro.push(frame.gyro.clone());
            out.valid.push(frame.valid.clone());
        }
        out.input_start_ns = reader
            .stats()
            .streams
            .first()
            .and_then(|s| s.first_ns)
            .unwrap_or(out.t0_ns);
        if out.t_s.len() < 2 {
            fail!("the log has {} frames; need at least 2", out.t_s.len());
        }
        Ok(out)
    }

    /// The mean sample rate over the log, Hz (the median interval misreads stamps quantised
    /// to 1 ms, see `calib_check::mean_rate_hz`).
    pub fn rate_hz(&self) -> f64 {
        mean_rate_hz(&self.t_s).unwrap_or(f64::NAN)
    }
}

/// The mean rate of the times `t_s` (intervals over span), `None` with fewer than two times.
/// The mean, not the median interval: stamps quantised to 1 ms at 105 Hz alternate 9 and 10 ms
/// intervals, whose median says 111 Hz.
///
/// ```
/// let t: Vec<f64> = (0..2001).map(|k| (k as f64 * 1000.0 / 105.0).round() * 1e-3).collect();
/// assert!((mimu::methods::mean_rate_hz(&t).unwrap() - 105.0).abs() < 0.01);
/// assert_eq!(mimu::methods::mean_rate_hz(&[1.0]), None);
/// ```
pub fn mean_rate_hz(t_s: &[f64]) -> Option<f64> {
    let (first, last) = (t_s.first()?, t_s.last()?);
    (t_s.len() >= 2 && last > first).then(|| (t_s.len() - 1) as f64 / (last - first))
}

/// One fusion method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spec {
    /// One IMU, bias-corrected and rotated.
    Single(usize),
    /// The plain mean of the corrected IMUs.
    Mean,
    /// Layer 1 (MMSE, eqs 8-10).
    Mmse,
    /// Layers 1 and 2 (polynomial UFIR of order K, horizon N, shift p).
    MmseUfir(PolyConfig),
    /// The gyro-array Kalman filter (`true`: with the zero-mean bias constraint).
    Kalman(bool),
}

impl Spec {
    /// A short name for tables.
    pub fn name(&self) -> String {
        match self {
            Spec::Single(i) => format!("imu:{i}"),
            Spec::Mean => "mean".into(),
            Spec::Mmse => "mmse".into(),
            Spec::MmseUfir(c) if c.shift == 0 => {
                format!("mmse-ufir K={} N={}", c.order, c.horizon)
            }
            Spec::MmseUfir(c) => format!("mmse-ufir K={} N={} p={}", c.order, c.horizon, c.shift),
            Spec::Kalman(false) => "kalman".into(),
            Spec::Kalman(true) => "kalman zero-mean-bias".into(),
        }
    }

    /// The time offset of the output, samples: output row k estimates time k + shift.
    pub fn shift(&self) -> i32 {
        match self {
            Spec::MmseUfir(c) => c.shift,
            _ => 0,
        }
    }
}

/// A method's output over the whole log.
pub struct Output {
    /// Rate per frame (log unit, body frame); `None` where the method had no valid input.
    pub rate: Vec<Option<[f64; 3]>>,
    /// Wall time of the processing loop alone per frame, ns (measured on this machine).
    pub ns_per_frame: f64,
}

/// Runs `spec` over `log`.
pub fn run(
    spec: Spec,
    log: &Loaded,
    sensors: &[SensorCalib<f64>],
    kalman: Option<&Kalman>,
) -> Result<Output> {
    let n = log.imu_count;
    let frames = log.t_s.len();
    let mut rate = Vec::with_capacity(frames);
    let mut valid3 = vec![[true; 3]; n];
    let mut body = vec![[0.0; 3]; n];
    let variances: Vec<[f64; 3]> = match spec {
        Spec::Mean => vec![[1.0; 3]; n],
        _ => sensors.iter().map(|s| s.variance_dps2).collect(),
    };
    let fuser = DiagonalFuser::<f64, MAX_IMUS>::new(&variances)
        .map_err(|e| Error::invalid(format!("{e}")))?;
    let mut chain = match spec {
        Spec::MmseUfir(c) => Some(Box::new(
            FusionChain::<f64, MAX_IMUS, MAX_HORIZON>::new(sensors, c)
                .map_err(|e| Error::invalid(format!("K = {}, N = {}: {e}", c.order, c.horizon)))?,
        )),
        _ => None,
    };
    let mut kf = match spec {
        Spec::Kalman(_) => Some(
            kalman
                .ok_or_else(|| Error::invalid("the Kalman method needs its configuration"))?
                .clone(),
        ),
        _ => None,
    };
    if let Spec::Single(i) = spec
        && i >= n
    {
        fail!("imu:{i}: the log has IMUs 0..{}", n - 1);
    }
    let started = Instant::now();
    for k in 0..frames {
        for i in 0..n {
            valid3[i] = [log.valid[k][i]; 3];
        }
        let out = match spec {
            Spec::MmseUfir(_) => {
                let o = chain
                    .as_mut()
                    .ok_or_else(|| Error::invalid("chain"))?
                    .process_frame(&log.gyro[k], &valid3)
                    .map_err(|e| Error::invalid(format!("{e}")))?;
                o.filtered.iter().all(|&f| f).then_some(o.rate_dps)
            }
            Spec::Mmse | Spec::Mean => {
                for i in 0..n {
                    body[i] = sensors[i].correct(log.gyro[k][i]);
                }
                let f = fuser
                    .fuse(&body, &valid3)
                    .map_err(|e| Error::invalid(format!("{e}")))?;
                f.all_valid().then_some(f.rate)
            }
            Spec::Kalman(_) => {
                for i in 0..n {
                    body[i] = sensors[i].correct(log.gyro[k][i]);
                }
                let any = log.valid[k].iter().any(|&v| v);
                let r = kf
                    .as_mut()
                    .ok_or_else(|| Error::invalid("kalman"))?
                    .update(&body, &valid3)?;
                any.then_some(r)
            }
            Spec::Single(i) => log.valid[k][i].then(|| sensors[i].correct(log.gyro[k][i])),
        };
        rate.push(out);
    }
    let ns_per_frame = started.elapsed().as_secs_f64() * 1e9 / frames as f64;
    Ok(Output { rate, ns_per_frame })
}
