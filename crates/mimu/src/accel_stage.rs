//! The accelerometers of a log fused beside the rate (`mimu fuse`, `mimu compare`): each
//! IMU's specific force moved to the body origin O by its lever arm, then the inverse-variance
//! fusion per axis. The maths is `mimu_core::accel` ([`AccelArrayFuser`]); this module feeds it
//! from a calibration and a log, with the angular acceleration centred on the sample.
//!
//! Per frame k (units: m/s^2, rad/s, rad/s^2, m; body frame):
//!
//! ```text
//! f^_i   = R_i (y_i - b_i)                                    (rotated, bias removed)
//! f_O,i  = f^_i - (domega/dt x r_i + omega x (omega x r_i))   (tangential + centripetal)
//! f_O    = R_t sum_i R_i^-1 f_O,i,   R_t = (sum_i R_i^-1)^-1, R_i = vrw_i^2 fs   (eqs 8-9)
//! ```
//!
//! The sign follows `mimu_core::accel`: a sensor at r_i on a body rotating at omega measures
//! `f_i = f_O + omega x (omega x r_i) + domega/dt x r_i`, so the terms are subtracted.
//!
//! - `omega`: the layer-1 fusion (MMSE, eqs 8-10, weights from the calibration's ARW) of the
//!   bias-corrected, rotated gyros of the same frame, unfiltered: no UFIR lag. Method `mean`
//!   weighs IMUs (gyros and accelerometers) equally, `imu:I` uses IMU I alone; the others use
//!   the inverse-variance weights. The fault-tolerant layer's exclusions do not apply here.
//! - `domega/dt`: the slope of the ramp (K = 2) UFIR fit over `N` samples of that omega
//!   ([`RampDerivative`], odd N >= 3, default 3), read at the window's centre: the estimate for
//!   sample k uses samples k - (N-1)/2 .. k + (N-1)/2, so it has no lag, and the accelerometer
//!   output of sample k is ready (N-1)/2 frames later (N = 3 is the central difference
//!   `fs (omega_{k+1} - omega_{k-1}) / 2`). At the log's start the window holds the samples
//!   so far from 0; its last (N-1)/2 samples take the slope of the last window. White rate
//!   noise of std sigma gives `sigma fs sqrt(12 / (N (N^2 - 1)))` rad/s^2 (sigma fs / sqrt(2)
//!   at N = 3). On the real robot logs the lag matters: the causal slope (lag (N-1)/2 samples)
//!   leaves a larger spread between the IMUs than no compensation at all (their vibration's
//!   angular acceleration is large and fast).
//! - `r_i`: the calibration's `position` (m, body frame); an IMU without one gets r_i = 0 and a
//!   note naming it (the fused value is then the weighted centroid's specific force for those).
//! - `R_i`: `vrw^2 fs` per sensor axis, rotated into the body frame as
//!   `R_body,a = sum_k R[a][k]^2 R_sensor,k` (independent axes). Without `vrw` in the
//!   calibration every IMU weighs the same (a note says so).
//! - `b_i`: the calibration's `accel_bias` (m/s^2, sensor frame), zero if absent.
//!
//! The log's accelerometer unit (m/s^2 or g) is converted to m/s^2 (g = 9.80665 m/s^2).
use std::collections::VecDeque;

use mimu_core::accel::{AccelArrayFuser, AccelSensor, RampDerivative};
use mimu_core::calib::{SensorCalib, sample_variance_from_arw};
use mimu_core::frame::Rotation;
use mimu_core::fuse::DiagonalFuser;
use mimu_io::{Calibration, Frame, FrameReader, GyroUnit, LogMeta};

use crate::error::{Error, Result, fail};
use crate::methods::{self, MAX_IMUS};
use crate::pipeline::Method;

/// The default N of the angular-acceleration slope (the central difference).
pub const DEFAULT_DERIVATIVE_HORIZON: usize = 3;

/// The longest N of the angular-acceleration slope.
pub const MAX_DERIVATIVE_HORIZON: usize = 255;

/// What the accelerometer stage does (kept apart from its state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AccelConfig {
    /// How the IMUs are combined (weights and which IMUs, as the rate's method).
    pub method: Method,
    /// N of the centred ramp slope that gives domega/dt (odd, 3..=255).
    pub derivative_horizon: usize,
    /// Compensate the lever arms (`false`: the rotated readings fused as they are).
    pub compensate: bool,
}

/// One frame waiting for its centred derivative.
struct Pending {
    accel: Vec<[f64; 3]>,
    valid: Vec<[bool; 3]>,
    omega_dps: [f64; 3],
}

/// Per IMU, the spread of its specific force about the fused one.
#[derive(Debug, Clone, Default, PartialEq)]
struct SpreadSum {
    sq: Vec<f64>,
    sq_axis: Vec<[f64; 3]>,
    count: Vec<u64>,
}

/// The accelerometer stage's state.
pub struct AccelStage {
    config: AccelConfig,
    imus: Vec<usize>,
    gyro: Vec<SensorCalib<f64>>,
    gyro_fuser: DiagonalFuser<f64, MAX_IMUS>,
    fuser: AccelArrayFuser<f64, MAX_IMUS, 2>,
    deriv: [RampDerivative<f64, MAX_DERIVATIVE_HORIZON>; 3],
    to_dps: f64,
    to_m_s2: f64,
    pending: VecDeque<Pending>,
    /// Samples pushed so far.
    pushed: u64,
    /// Samples fused so far.
    fused: u64,
    last_slope: [f64; 3],
    body_g: Vec<[f64; 3]>,
    valid_g: Vec<[bool; 3]>,
    spread: Option<SpreadSum>,
    notes: Vec<String>,
}

/// One fused accelerometer sample: the sample index (frame number from 0) and the specific
/// force at O, body frame, m/s^2 (NaN on an axis no IMU measured).
pub type AccelSample = (u64, [f64; 3]);

impl AccelStage {
    /// The stage for a log described by `meta` (it must have accelerometers) at `rate_hz` (the
    /// log's rate: the slope's time base and `R_i = vrw^2 rate_hz`) with `calib`.
    pub fn new(
        calib: &Calibration,
        meta: &LogMeta,
        rate_hz: f64,
        config: AccelConfig,
    ) -> Result<Self> {
        let Some(unit) = meta.accel_unit else {
            fail!("the log has no accelerometers");
        };
        let n = meta.imu_count;
        let name = std::path::Path::new("calibration");
        methods::check_imu_count(calib, name, n)?;
        let h = config.derivative_horizon;
        if !(3..=MAX_DERIVATIVE_HORIZON).contains(&h) || h.is_multiple_of(2) {
            fail!(
                "--accel-derivative-horizon {h}: the centred slope needs an odd N in 3..={MAX_DERIVATIVE_HORIZON}"
            );
        }
        let imus: Vec<usize> = match config.method {
            Method::Imu(i) if i < n => vec![i],
            Method::Imu(i) => fail!("method imu:{i}: the log has IMUs 0..{}", n - 1),
            _ => (0..n).collect(),
        };
        let equal = matches!(config.method, Method::Mean);
        let gyro_all = methods::sensors(calib, name, GyroUnit::DegPerS)?;
        let gyro: Vec<SensorCalib<f64>> = imus.iter().map(|&i| gyro_all[i]).collect();
        let gvar: Vec<[f64; 3]> = gyro
            .iter()
            .map(|s| if equal { [1.0; 3] } else { s.variance_dps2 })
            .collect();
        let gyro_fuser = DiagonalFuser::new(&gvar).map_err(|e| Error::invalid(e.to_string()))?;
        let mut notes = Vec::new();
        let no_position: Vec<String> = imus
            .iter()
            .filter(|&&i| calib.imu[i].position.is_none())
            .map(|&i| imu_name(meta, i))
            .collect();
        if config.compensate && !no_position.is_empty() {
            notes.push(format!(
                "no position in the calibration for {}: lever arm 0 (their specific force is \
                 fused where they sit, not moved to the body origin); give `position = [x, y, z]` \
                 (m, body frame) or calibrate with --kalibr-chain",
                no_position.join(", ")
            ));
        }
        let no_vrw: Vec<String> = imus
            .iter()
            .filter(|&&i| calib.imu[i].vrw.is_none())
            .map(|&i| imu_name(meta, i))
            .collect();
        let equal_accel = equal || !no_vrw.is_empty();
        if !equal && !no_vrw.is_empty() {
            notes.push(format!(
                "no accelerometer noise (vrw) in the calibration for {}: every accelerometer \
                 weighs the same; recalibrate to weigh them by their noise",
                no_vrw.join(", ")
            ));
        }
        let mut sensors = Vec::with_capacity(imus.len());
        for &i in &imus {
            let c = &calib.imu[i];
            let rotation = Rotation::new(c.rotation_or_identity())
                .map_err(|e| Error::invalid(format!("calibration: imu {i}: {e}")))?;
            let variance = match (equal_accel, c.vrw) {
                (false, Some(vrw)) => body_variance(&c.rotation_or_identity(), vrw, rate_hz),
                _ => [1.0; 3],
            };
            sensors.push(AccelSensor {
                position_m: if config.compensate {
                    c.position.unwrap_or([0.0; 3])
                } else {
                    [0.0; 3]
                },
                rotation,
                bias_m_s2: c.accel_bias.unwrap_or([0.0; 3]),
                variance_m2_s4: variance,
            });
        }
        let fuser = AccelArrayFuser::new(&sensors, 2, rate_hz, config.compensate)
            .map_err(|e| Error::invalid(format!("calibration: accelerometers: {e}")))?;
        let d = RampDerivative::new(h, rate_hz)
            .map_err(|e| Error::invalid(format!("--accel-derivative-horizon {h}: {e}")))?;
        let k = imus.len();
        Ok(AccelStage {
            config,
            imus,
            gyro,
            gyro_fuser,
            fuser,
            deriv: [d.clone(), d.clone(), d],
            to_dps: meta.gyro_unit.factor_to(GyroUnit::DegPerS),
            to_m_s2: unit.to_m_s2(),
            pending: VecDeque::with_capacity(h / 2 + 1),
            pushed: 0,
            fused: 0,
            last_slope: [0.0; 3],
            body_g: vec![[0.0; 3]; k],
            valid_g: vec![[false; 3]; k],
            spread: None,
            notes,
        })
    }

    /// Also sum the spread of each IMU about the fused value ([`AccelStage::spread`]).
    pub fn with_spread(mut self) -> Self {
        let k = self.imus.len();
        self.spread = Some(SpreadSum {
            sq: vec![0.0; k],
            sq_axis: vec![[0.0; 3]; k],
            count: vec![0; k],
        });
        self
    }

    /// What the stage assumed that the user should know (IMUs without a position or noise).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Frames of delay between a frame and its accelerometer output: (N - 1) / 2.
    pub fn delay_samples(&self) -> usize {
        self.config.derivative_horizon / 2
    }

    /// One frame in; out, the fused sample of the frame [`AccelStage::delay_samples`] earlier,
    /// once there is one.
    pub fn push(&mut self, frame: &Frame) -> Result<Option<AccelSample>> {
        for (j, &i) in self.imus.iter().enumerate() {
            let v = frame.valid[i];
            let g = frame.gyro[i].map(|x| x * self.to_dps);
            self.body_g[j] = self.gyro[j].correct(g);
            self.valid_g[j] = [v && g.iter().all(|x| x.is_finite()); 3];
        }
        let omega = self
            .gyro_fuser
            .fuse(&self.body_g, &self.valid_g)
            .map_err(|e| Error::invalid(e.to_string()))?
            .rate;
        let d2r = std::f64::consts::PI / 180.0;
        for (a, d) in self.deriv.iter_mut().enumerate() {
            let x = omega[a] * d2r;
            self.last_slope[a] = d.push(if x.is_finite() { x } else { 0.0 });
        }
        self.pending.push_back(Pending {
            accel: self
                .imus
                .iter()
                .map(|&i| {
                    frame
                        .accel
                        .get(i)
                        .map_or([f64::NAN; 3], |a| a.map(|x| x * self.to_m_s2))
                })
                .collect(),
            valid: self.imus.iter().map(|&i| [frame.valid[i]; 3]).collect(),
            omega_dps: omega,
        });
        self.pushed += 1;
        if self.pending.len() > self.delay_samples() {
            return self.fuse_next().map(Some);
        }
        Ok(None)
    }

    /// The samples still waiting at the end of the log (the last (N - 1) / 2), with the slope
    /// of the last window.
    pub fn finish(&mut self) -> Result<Vec<AccelSample>> {
        let mut out = Vec::with_capacity(self.pending.len());
        while !self.pending.is_empty() {
            out.push(self.fuse_next()?);
        }
        Ok(out)
    }

    fn fuse_next(&mut self) -> Result<AccelSample> {
        let p = self
            .pending
            .pop_front()
            .ok_or_else(|| Error::invalid("accelerometer stage: nothing pending"))?;
        let f = self
            .fuser
            .process_frame_with(&p.accel, &p.valid, p.omega_dps, self.last_slope)
            .map_err(|e| Error::invalid(e.to_string()))?;
        let mut out = f.specific_force_m_s2;
        for (a, v) in out.iter_mut().enumerate() {
            if f.used[a] == 0 {
                *v = f64::NAN;
            }
        }
        if let Some(s) = self.spread.as_mut() {
            for j in 0..self.imus.len() {
                let (c, ok) = (self.fuser.compensated(j), self.fuser.compensated_valid(j));
                if ok.iter().all(|&v| v) && out.iter().all(|x| x.is_finite()) {
                    let d = [0, 1, 2].map(|a| c[a] - out[a]);
                    s.sq[j] += d.iter().map(|x| x * x).sum::<f64>();
                    for a in 0..3 {
                        s.sq_axis[j][a] += d[a] * d[a];
                    }
                    s.count[j] += 1;
                }
            }
        }
        let sample = self.fused;
        self.fused += 1;
        Ok((sample, out))
    }

    /// The spread summed so far ([`AccelStage::with_spread`]): per IMU of the stage.
    pub fn spread(&self) -> Option<Vec<ImuSpread>> {
        let s = self.spread.as_ref()?;
        Some(
            self.imus
                .iter()
                .enumerate()
                .map(|(j, &imu)| {
                    let n = s.count[j] as f64;
                    ImuSpread {
                        imu,
                        rms_m_s2: (s.sq[j] / n).sqrt(),
                        rms_axis_m_s2: s.sq_axis[j].map(|v| (v / n).sqrt()),
                        samples: s.count[j],
                    }
                })
                .collect(),
        )
    }
}

/// The name of IMU `i` in messages: `imuI (name)`.
fn imu_name(meta: &LogMeta, i: usize) -> String {
    match meta.imu_names.get(i) {
        Some(n) if n != &format!("imu{i}") => format!("imu{i} ({n})"),
        _ => format!("imu{i}"),
    }
}

/// The per-sample variance per body axis of a sensor with white noise density `vrw` per sensor
/// axis (m/s/sqrt(s)) at `rate_hz`: `R_body,a = sum_k R[a][k]^2 vrw_k^2 fs` ((m/s^2)^2).
///
/// # Examples
/// ```
/// // sensor y is body x: body x takes the sensor y noise
/// let r = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
/// let v = mimu::accel_stage::body_variance(&r, [0.01, 0.02, 0.03], 100.0);
/// assert!((v[0] - 0.04).abs() < 1e-15 && (v[1] - 0.01).abs() < 1e-15);
/// ```
pub fn body_variance(rotation: &[[f64; 3]; 3], vrw: [f64; 3], rate_hz: f64) -> [f64; 3] {
    let sensor = vrw.map(|v| sample_variance_from_arw(v, rate_hz));
    [0, 1, 2].map(|a| (0..3).map(|k| rotation[a][k].powi(2) * sensor[k]).sum())
}

/// The spread of one IMU's specific force about the fused one.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImuSpread {
    /// The IMU (index in the log).
    pub imu: usize,
    /// RMS over time of `|f_i - f|` (the vector norm), m/s^2.
    pub rms_m_s2: f64,
    /// RMS over time per body axis, m/s^2.
    pub rms_axis_m_s2: [f64; 3],
    /// Samples summed (every axis of the IMU and of the fused value valid).
    pub samples: u64,
}

/// The spread between the IMUs' specific forces before and after lever-arm compensation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Each IMU about the fusion of the rotated, bias-corrected readings (no lever arm).
    pub before: Vec<ImuSpread>,
    /// Each IMU moved to O about the fusion of the compensated readings.
    pub after: Vec<ImuSpread>,
    /// The N of the centred slope.
    pub derivative_horizon: usize,
    /// What the stage assumed (IMUs without a position or noise).
    pub notes: Vec<String>,
}

impl Spread {
    /// The mean over the IMUs of their RMS spread: (before, after), m/s^2.
    pub fn mean_m_s2(&self) -> (f64, f64) {
        let m = |v: &[ImuSpread]| v.iter().map(|s| s.rms_m_s2).sum::<f64>() / v.len() as f64;
        (m(&self.before), m(&self.after))
    }
}

/// The spread of every IMU's specific force about the fused one over the whole log of
/// `reader`, without and with the lever-arm compensation (methods as `config.method`;
/// `config.compensate` is ignored).
pub fn spread(
    reader: &mut dyn FrameReader,
    calib: &Calibration,
    rate_hz: f64,
    config: AccelConfig,
) -> Result<Spread> {
    let meta = reader.meta().clone();
    let mk = |compensate| {
        AccelStage::new(
            calib,
            &meta,
            rate_hz,
            AccelConfig {
                compensate,
                ..config
            },
        )
        .map(AccelStage::with_spread)
    };
    let (mut raw, mut comp) = (mk(false)?, mk(true)?);
    let mut frame = Frame::for_meta(&meta);
    while reader.next_frame(&mut frame)? {
        raw.push(&frame)?;
        comp.push(&frame)?;
    }
    raw.finish()?;
    comp.finish()?;
    Ok(Spread {
        before: raw.spread().unwrap_or_default(),
        after: comp.spread().unwrap_or_default(),
        derivative_horizon: config.derivative_horizon,
        notes: comp.notes().to_vec(),
    })
}

/// Puts each row of the rate beside the fused accelerometer sample of the same sample index
/// (the rows come out in the order they went in, once their accelerometer sample is there).
#[derive(Debug, Default)]
pub struct RowJoin {
    rows: VecDeque<(i64, i64, [f64; 3])>,
    accel: VecDeque<AccelSample>,
}

/// A row of `mimu fuse` with its accelerometers: the stamp \[ns\], the rate (log unit) and the
/// specific force (m/s^2).
pub type JoinedRow = (i64, [f64; 3], [f64; 3]);

impl RowJoin {
    /// A row of the rate for sample `sample` (frame index plus the row's offset) at `t_ns`.
    pub fn push_row(&mut self, sample: i64, t_ns: i64, rate: [f64; 3]) {
        self.rows.push_back((sample, t_ns, rate));
    }

    /// A fused accelerometer sample.
    pub fn push_accel(&mut self, s: AccelSample) {
        self.accel.push_back(s);
    }

    /// The rows whose accelerometer sample is there (or can no longer come: NaN).
    pub fn ready(&mut self, out: &mut Vec<JoinedRow>) {
        while let Some(&(sample, t_ns, rate)) = self.rows.front() {
            while self.accel.front().is_some_and(|a| (a.0 as i64) < sample) {
                self.accel.pop_front();
            }
            match self.accel.front() {
                Some(&(s, f)) if s as i64 == sample => out.push((t_ns, rate, f)),
                Some(_) => out.push((t_ns, rate, [f64::NAN; 3])),
                None => break,
            }
            self.rows.pop_front();
        }
    }

    /// Forgets the accelerometer samples before `sample` when no row waits: the next row
    /// cannot be for them (call with the sample the next frame's row would estimate).
    pub fn forget_before(&mut self, sample: i64) {
        if self.rows.is_empty() {
            while self.accel.front().is_some_and(|a| (a.0 as i64) < sample) {
                self.accel.pop_front();
            }
        }
    }

    /// Every row left, NaN where no accelerometer sample came (call after the last
    /// [`RowJoin::push_accel`]).
    pub fn finish(&mut self, out: &mut Vec<JoinedRow>) {
        self.ready(out);
        out.extend(self.rows.drain(..).map(|(_, t, r)| (t, r, [f64::NAN; 3])));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimu_io::{AccelUnit, Format};

    fn meta(n: usize) -> LogMeta {
        LogMeta {
            format: Format::Memory,
            imu_count: n,
            gyro_unit: GyroUnit::DegPerS,
            accel_unit: Some(AccelUnit::MPerS2),
            nominal_rate_hz: Some(100.0),
            imu_names: (0..n).map(|i| format!("imu{i}")).collect(),
            time_note: None,
            interpolated: false,
            notes: Vec::new(),
        }
    }

    fn calib(positions: &[Option<[f64; 3]>]) -> Calibration {
        let mut text = "rate_hz = 100.0\ngyro_unit = \"deg/s\"\n".to_string();
        for (i, p) in positions.iter().enumerate() {
            text += &format!(
                "[[imu]]\nindex = {i}\nbias = [0.0, 0.0, 0.0]\narw = [0.01, 0.01, 0.01]\n\
                 vrw = [0.01, 0.01, 0.01]\n"
            );
            if let Some(p) = p {
                text += &format!("position = [{}, {}, {}]\n", p[0], p[1], p[2]);
            }
        }
        Calibration::parse(&text, std::path::Path::new("t.toml")).unwrap()
    }

    /// A body turning about z with omega = 2 t rad/s (domega/dt = 2 rad/s^2), the sensors at
    /// +-0.1 m on x: with the centred slope each is moved to O exactly, and the output is one
    /// frame late (N = 3).
    #[test]
    fn the_centred_slope_compensates_an_accelerating_turn_exactly() {
        let r = 0.1;
        let c = calib(&[Some([r, 0.0, 0.0]), Some([-r, 0.0, 0.0])]);
        let config = AccelConfig {
            method: Method::Mmse,
            derivative_horizon: 3,
            compensate: true,
        };
        let mut st = AccelStage::new(&c, &meta(2), 100.0, config)
            .unwrap()
            .with_spread();
        assert!(st.notes().is_empty(), "{:?}", st.notes());
        let mut out = Vec::new();
        for k in 0..50 {
            let t = k as f64 / 100.0;
            let w = 2.0 * t;
            // f_i = f_O + w x (w x r) + dw/dt x r: centripetal -w^2 r x, tangential 2 r y
            let f = |x: f64| [-w * w * x, 2.0 * x, 9.81];
            let frame = Frame {
                t_ns: k * 10_000_000,
                gyro: vec![[0.0, 0.0, w.to_degrees()]; 2],
                accel: vec![f(r), f(-r)],
                valid: vec![true; 2],
            };
            if let Some(s) = st.push(&frame).unwrap() {
                assert_eq!(s.0 as i64, k - 1);
                out.push(s);
            }
        }
        out.extend(st.finish().unwrap());
        assert_eq!(out.len(), 50);
        for (k, f) in &out {
            assert!(f[0].abs() < 1e-9 && f[1].abs() < 1e-9, "{k}: {f:?}");
            assert!((f[2] - 9.81).abs() < 1e-12);
        }
        let s = st.spread().unwrap();
        // the ramp is exact everywhere (the start's shorter window and the end's last window
        // too): each sensor agrees with O
        assert!(
            s.iter().all(|x| x.rms_m_s2 < 1e-9 && x.samples == 50),
            "{s:?}"
        );
    }

    #[test]
    fn missing_positions_are_named_and_bad_horizons_refused() {
        let c = calib(&[Some([0.1, 0.0, 0.0]), None]);
        let config = AccelConfig {
            method: Method::Mmse,
            derivative_horizon: 3,
            compensate: true,
        };
        let st = AccelStage::new(&c, &meta(2), 100.0, config).unwrap();
        assert_eq!(st.notes().len(), 1);
        assert!(st.notes()[0].contains("imu1") && !st.notes()[0].contains("imu0"));
        for h in [2, 4, 1] {
            let e = AccelStage::new(
                &c,
                &meta(2),
                100.0,
                AccelConfig {
                    derivative_horizon: h,
                    ..config
                },
            )
            .err()
            .unwrap();
            assert!(e.to_string().contains("odd N"), "{e}");
        }
        let mut m = meta(2);
        m.accel_unit = None;
        assert!(AccelStage::new(&c, &m, 100.0, config).is_err());
    }

    #[test]
    fn rows_wait_for_their_accelerometer_sample() {
        let mut j = RowJoin::default();
        let mut out = Vec::new();
        j.push_row(0, 0, [1.0; 3]);
        j.ready(&mut out);
        assert!(out.is_empty());
        j.push_accel((0, [9.0; 3]));
        j.push_row(2, 20, [2.0; 3]);
        j.ready(&mut out);
        assert_eq!(out, vec![(0, [1.0; 3], [9.0; 3])]);
        j.push_accel((1, [8.0; 3]));
        j.push_accel((2, [7.0; 3]));
        j.push_accel((3, [6.0; 3]));
        j.ready(&mut out);
        // no row waits: what is before the next row's sample goes
        j.forget_before(4);
        assert!(j.accel.is_empty());
        j.push_row(5, 50, [3.0; 3]);
        j.finish(&mut out);
        assert_eq!(out[1], (20, [2.0; 3], [7.0; 3]));
        assert!(out[2].2[0].is_nan() && out.len() == 3);
    }
}
