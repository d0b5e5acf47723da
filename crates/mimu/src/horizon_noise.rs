//! The noise statistics `mimu horizon` chooses N from: per body axis the fused rate's
//! per-sample variance and random-walk step, from a calibration (ARW and RRW of each IMU,
//! rotated and inverse-variance fused, eqs 8-10) or measured on a static log (the Allan deviation
//! of the fused rate: the weighted fit's ARW, over the taus where the model holds, and the
//! +1/2 slope line's RRW, eqs 25-26).
use std::path::Path;

use mimu_allan::fit::{self, TermUnits};
use mimu_allan::{Options, Phase, analyze};
use mimu_core::calib::Welford;
use mimu_io::{Calibration, GyroUnit, ReadOptions};

use crate::error::{Error, Result, fail};
use crate::methods::{Loaded, body_axis, sensors};

/// Noise statistics per body axis, deg/s units.
pub struct Noise {
    /// Per-sample variance of the fused rate at --rate, (deg/s)^2.
    pub sigma_v2: [f64; 3],
    /// Per-step variance of the fused rate random walk, (deg/s)^2; `None` if unknown.
    pub sigma_w2: Option<[f64; 3]>,
    /// Fused ARW, deg/sqrt(s).
    pub arw: [f64; 3],
    /// Fused RRW, deg/s/sqrt(s).
    pub rrw: Option<[f64; 3]>,
    /// Where they come from.
    pub source: String,
    /// Per IMU: bias (deg/s, sensor frame) and inverse-variance weights per body axis, and the
    /// rotations, to fuse --data.
    pub fuse: FuseWith,
}

/// How to fuse a log as the noise statistics assume.
pub struct FuseWith {
    /// Per IMU bias \[deg/s, sensor frame\].
    pub bias: Vec<[f64; 3]>,
    /// Per IMU inverse-variance weight per body axis.
    pub weight: Vec<[f64; 3]>,
    /// Per IMU rotation sensor -> body.
    pub rotation: Vec<[[f64; 3]; 3]>,
}

/// The fused noise from a calibration (ARW and RRW per IMU, rotated, inverse-variance fused).
pub fn from_calib(path: &Path, rate_hz: f64) -> Result<Noise> {
    let calib = Calibration::read(path)?;
    let to_deg = calib.gyro_unit.factor_to(GyroUnit::DegPerS);
    let n = calib.imu.len();
    let mut arw = [0.0; 3];
    let mut rrw = Some([0.0; 3]);
    let rrw_all: Option<Vec<[f64; 3]>> = calib.imu.iter().map(|c| c.rrw).collect();
    let mut weight = vec![[0.0; 3]; n];
    for a in 0..3 {
        let arw_i: Vec<f64> = calib
            .imu
            .iter()
            .map(|c| body_axis(&c.rotation_or_identity(), c.arw.map(|v| v * to_deg), a))
            .collect();
        let inv: f64 = arw_i.iter().map(|v| v.powi(-2)).sum();
        arw[a] = inv.powf(-0.5);
        for i in 0..n {
            weight[i][a] = arw_i[i].powi(-2) / inv;
        }
        if let (Some(r), Some(k_all)) = (rrw.as_mut(), &rrw_all) {
            let s: f64 = calib
                .imu
                .iter()
                .zip(k_all)
                .enumerate()
                .map(|(i, (c, k))| {
                    let k = body_axis(&c.rotation_or_identity(), k.map(|v| v * to_deg), a);
                    (weight[i][a] * k).powi(2)
                })
                .sum();
            r[a] = s.sqrt();
        }
    }
    if rrw_all.is_none() {
        rrw = None;
    }
    if rrw.is_some_and(|r| r.iter().all(|v| *v == 0.0)) {
        rrw = None;
    }
    let sensors = sensors(&calib, path, GyroUnit::DegPerS)?;
    Ok(Noise {
        sigma_v2: arw.map(|a| a * a * rate_hz),
        sigma_w2: rrw.map(|r| r.map(|k| k * k / rate_hz)),
        arw,
        rrw,
        source: format!("calibration {}", path.display()),
        fuse: FuseWith {
            bias: sensors.iter().map(|s| s.bias_dps).collect(),
            weight,
            rotation: sensors.iter().map(|s| *s.rotation.matrix()).collect(),
        },
    })
}

/// Reads a whole log into memory.
pub fn load(path: &Path) -> Result<Loaded> {
    let mut r = mimu_io::open_log(&[path.to_path_buf()], &ReadOptions::default())?;
    Loaded::read(r.as_mut()).map_err(|e| e.in_file(path.display()))
}

/// The fused noise measured on a static log (the Allan deviation of the fused rate).
pub fn from_static(path: &Path, rate_hz: f64) -> Result<Noise> {
    let log = load(path)?;
    let to_deg = log.unit.factor_to(GyroUnit::DegPerS);
    let n = log.imu_count;
    // per IMU and axis, mean and variance by the core's Welford accumulator
    let mut acc = vec![[Welford::<f64>::new(); 3]; n];
    for (g, v) in log.gyro.iter().zip(&log.valid) {
        for i in 0..n {
            if v[i] {
                for a in 0..3 {
                    acc[i][a].push(g[i][a] * to_deg);
                }
            }
        }
    }
    let mut bias = vec![[0.0; 3]; n];
    let mut weight = vec![[0.0; 3]; n];
    for a in 0..3 {
        let mut inv = 0.0;
        for i in 0..n {
            let (Some(m), Some(var)) = (acc[i][a].mean(), acc[i][a].variance()) else {
                fail!("{}: IMU {i} has fewer than 2 valid samples", path.display());
            };
            bias[i][a] = m;
            let var = var.max(f64::MIN_POSITIVE);
            weight[i][a] = 1.0 / var;
            inv += 1.0 / var;
        }
        for w in weight.iter_mut() {
            w[a] /= inv;
        }
    }
    let fuse = FuseWith {
        bias,
        weight,
        rotation: vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]; n],
    };
    let fused = fuse_series(&log, &fuse);
    let log_rate = log.rate_hz();
    let units = TermUnits::for_rate_unit("deg/s");
    let (mut arw, mut rrw) = ([0.0; 3], Some([0.0; 3]));
    for a in 0..3 {
        let phase = Phase::from_rate(fused[a].clone(), log_rate)
            .map_err(|e| Error::invalid(format!("{}: {e}", path.display())))?;
        let an = analyze(&phase, &Options::default())
            .map_err(|e| Error::invalid(format!("{}: {e}", path.display())))?;
        let terms = fit::slope_lines(&an.curves[0].points, &units);
        // the ARW of the weighted fit, over the taus where the model holds (a sensor's
        // low-pass filter bends the short taus the -1/2 line would be read from)
        let fitted =
            fit::weighted_fit(&an.curves[0].points, Options::default().confidence, &units).arw;
        arw[a] = fitted.value.or(terms.arw.value).ok_or_else(|| {
            Error::invalid(format!(
                "{}: no -1/2 slope in the Allan deviation of the fused axis {a}",
                path.display()
            ))
        })?;
        match (terms.rrw.value, rrw.as_mut()) {
            (Some(k), Some(r)) => r[a] = k,
            _ => rrw = None,
        }
    }
    Ok(Noise {
        sigma_v2: arw.map(|a| a * a * rate_hz),
        sigma_w2: rrw.map(|r| r.map(|k| k * k / rate_hz)),
        arw,
        rrw,
        source: format!(
            "static log {} (Allan deviation of the fused rate: ARW from the weighted fit, RRW from the +1/2 slope line)",
            path.display()
        ),
        fuse,
    })
}

/// The fused body rate per axis (deg/s) of the frames where every IMU is valid.
pub fn fuse_series(log: &Loaded, f: &FuseWith) -> [Vec<f64>; 3] {
    let to_deg = log.unit.factor_to(GyroUnit::DegPerS);
    let mut out: [Vec<f64>; 3] = Default::default();
    for (g, v) in log.gyro.iter().zip(&log.valid) {
        if !v.iter().all(|&x| x) {
            continue;
        }
        for a in 0..3 {
            let mut z = 0.0;
            for i in 0..log.imu_count {
                let r = &f.rotation[i];
                let body: f64 = (0..3)
                    .map(|k| r[a][k] * (g[i][k] * to_deg - f.bias[i][k]))
                    .sum();
                z += f.weight[i][a] * body;
            }
            out[a].push(z);
        }
    }
    out
}
