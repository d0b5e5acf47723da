//! The fusion pipeline, built once from a calibration and run frame by frame: bias removal and
//! rotation into the body frame, layer 1 (the MMSE fuser, eqs 8-10, or its fault-tolerant form),
//! layer 2 (the iterative UFIR filter, eqs 18-21, through `mimu_core::chain::FusionChain`, the
//! code the MCU runs), or the gyro-array Kalman filter, or one IMU.
//!
//! # Examples
//! ```
//! use mimu::pipeline::{Method, Pipeline, PipelineConfig};
//! use mimu_core::ufir::PolyConfig;
//! use mimu_io::{Calibration, Frame, GyroUnit, ImuCalibration};
//! let imu = |index| ImuCalibration {
//!     index, bias: [0.5, 0.0, 0.0], arw: [0.01; 3], ..Default::default()
//! };
//! let calib = Calibration { rate_hz: 200.0, gyro_unit: GyroUnit::DegPerS,
//!     arw_method: None, source: None, accel_method: None, imu: vec![imu(0), imu(1)] };
//! let config = PipelineConfig {
//!     method: Method::MmseUfir,
//!     filter: PolyConfig { order: 1, horizon: 4, shift: 0 },
//!     kalman: Default::default(),
//!     fault_tolerant: false,
//!     log_rate_hz: Some(200.0),
//!     stamp_error_s: 0.0,
//!     fault_margins: mimu_core::fault::MEAN_MARGINS,
//! };
//! let mut p = Pipeline::new(&calib, 2, GyroUnit::DegPerS, &config).unwrap();
//! let mut frame = Frame { t_ns: 0, gyro: vec![[10.5, 1.0, 2.0]; 2], accel: vec![], valid: vec![true; 2] };
//! let mut last = None;
//! for k in 0..10 {
//!     frame.t_ns = k * 5_000_000;
//!     last = p.step(&frame).unwrap().or(last);
//! }
//! let (t_ns, rate) = last.unwrap();
//! assert_eq!(t_ns, 45_000_000);
//! assert!((rate[0] - 10.0).abs() < 1e-12 && (rate[2] - 2.0).abs() < 1e-12);
//! ```
use mimu_core::calib::SensorCalib;
use mimu_core::chain::FusionChain;
use mimu_core::fault::FaultEvent;
use mimu_core::fuse::DiagonalFuser;
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, Frame, FrameReader, GyroUnit};

use crate::calib_check::{RATE_TOLERANCE, rates_agree};
use crate::error::{Error, Result, fail};
use crate::fault_stage::{FaultStage, FaultSummary};
use crate::methods::{self, Kalman, KalmanTuning, MAX_HORIZON, MAX_IMUS};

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
    /// The gyro-array Kalman filter (state \[omega, b_1..b_n\], `mimu_core::kalman`).
    Kalman,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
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
}

/// What the pipeline does (kept apart from its state).
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineConfig {
    /// The method.
    pub method: Method,
    /// The UFIR filter of layer 2 (order K, horizon N, shift p).
    pub filter: PolyConfig,
    /// The Kalman baseline's tuning beyond the calibration.
    pub kalman: KalmanTuning,
    /// Detect faulty IMUs online and leave them out (`mimu_core::fault`).
    pub fault_tolerant: bool,
    /// The log's sample rate \[Hz\] (nominal or measured from its stamps): it sets the time
    /// constants of the Kalman filter, the fault detector and the smoothing shift, and the
    /// per-sample noise `R_i = (ARW_i sqrt(fs))^2`. It must be within
    /// [`crate::calib_check::RATE_TOLERANCE`] of the calibration's `rate_hz`; `None` takes the
    /// calibration's rate.
    pub log_rate_hz: Option<f64>,
    /// The time-alignment error of the readings \[s\] for the fault detector
    /// ([`mimu_core::fault::FaultConfig::stamp_error_s`]): 0 when the IMUs share stamps; `mimu
    /// fuse` gives 0.6 grid periods when their readings were interpolated onto a common grid.
    pub stamp_error_s: f64,
    /// The fault detector's mean-test margins for the windows W, W/2 and W/4
    /// ([`mimu_core::fault::FaultConfig::mean_margins`]; default
    /// [`mimu_core::fault::MEAN_MARGINS`]).
    pub fault_margins: [f64; 3],
}

/// The pipeline's output over a whole log ([`Pipeline::run`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Fused {
    /// The time each row estimates \[ns\] (the frame's stamp, shifted by p / fs for UFIR p != 0).
    pub t_ns: Vec<i64>,
    /// The fused body rate per row, the log's gyro unit.
    pub rate: Vec<[f64; 3]>,
    /// Frames read (rows are fewer while the filter fills and where no IMU is usable).
    pub frames: u64,
    /// Fault events, in order (fault-tolerant pipelines).
    pub events: Vec<FaultEvent>,
}

/// The pipeline's state.
pub struct Pipeline {
    config: PipelineConfig,
    sensors: Vec<SensorCalib<f64>>,
    chain: Option<Box<FusionChain<f64, MAX_IMUS, MAX_HORIZON>>>,
    fuser: DiagonalFuser<f64, MAX_IMUS>,
    kalman: Option<Kalman>,
    fault: Option<FaultStage>,
    t_shift_ns: i64,
    /// The first frame's stamp: no row estimates a time before it.
    first_ns: Option<i64>,
    valid: Vec<[bool; 3]>,
    body: Vec<[f64; 3]>,
}

impl Pipeline {
    /// Builds the pipeline for a log of `imu_count` IMUs in `unit` from `calib` (converted to
    /// `unit`); the log's rate (`config.log_rate_hz`, else the calibration's) sets the filters'
    /// time constants. A log rate more than 1 % from the calibration's is an error naming both.
    pub fn new(
        calib: &Calibration,
        imu_count: usize,
        unit: GyroUnit,
        config: &PipelineConfig,
    ) -> Result<Self> {
        let mut calib = calib.clone();
        if let Some(log_hz) = config.log_rate_hz {
            let c = calib.rate_hz;
            if !rates_agree(c, log_hz) {
                fail!(
                    "the calibration is for {c} Hz but the log is at {log_hz} Hz: more than {} % apart; calibrate from a log at the same rate",
                    RATE_TOLERANCE * 100.0
                );
            }
            calib.rate_hz = log_hz;
        }
        let calib = &calib;
        methods::check_imu_count(calib, std::path::Path::new("calibration"), imu_count)?;
        let sensors = methods::sensors(calib, std::path::Path::new("calibration"), unit)?;
        let (f, n) = (config.filter, imu_count);
        if let Method::Imu(i) = config.method
            && i >= n
        {
            fail!("method imu:{i}: the log has IMUs 0..{}", n - 1);
        }
        let kalman = match config.method {
            Method::Kalman => Some(methods::kalman(
                calib,
                unit,
                calib.rate_hz,
                f.horizon,
                &config.kalman,
            )?),
            _ => None,
        };
        let chain = match config.method {
            Method::MmseUfir => Some(Box::new(FusionChain::new(&sensors, f).map_err(|e| {
                Error::invalid(format!(
                    "--order {} --horizon {} --shift {}: {e}",
                    f.order, f.horizon, f.shift
                ))
            })?)),
            _ => None,
        };
        let variances: Vec<[f64; 3]> = match config.method {
            Method::Mean => vec![[1.0; 3]; n],
            _ => sensors.iter().map(|s| s.variance_dps2).collect(),
        };
        let fuser = DiagonalFuser::new(&variances).map_err(|e| Error::invalid(e.to_string()))?;
        let fault = match config.fault_tolerant {
            true => Some(FaultStage::new(config, &sensors, calib.rate_hz, unit)?),
            false => None,
        };
        let t_shift_ns = match config.method {
            Method::MmseUfir => (f64::from(f.shift) * 1e9 / calib.rate_hz).round() as i64,
            _ => 0,
        };
        Ok(Pipeline {
            config: config.clone(),
            sensors,
            chain,
            fuser,
            kalman,
            fault,
            t_shift_ns,
            first_ns: None,
            valid: vec![[true; 3]; n],
            body: vec![[0.0; 3]; n],
        })
    }

    /// One frame in, the fused body rate (log unit) and the time it estimates out; `None` when
    /// the frame has no usable IMU, or (smoothing UFIR, p < 0) while the time it estimates is
    /// before the log's first frame. Until its horizon is full, the UFIR estimates from the
    /// samples it has (growing memory, `mimu_core::ufir`).
    ///
    /// The stamp is the same with or without the fault-tolerant layer 1: the mmse-ufir output of
    /// frame n is the estimate `x_{n+p}` of layer 2 (eqs 18-21 with shift p), so its row is
    /// stamped `t_n + p / fs` (rounded to the ns), and rows with `t_n + p / fs < t_0` are
    /// dropped; every other method estimates the frame's own time `t_n`.
    pub fn step(&mut self, frame: &Frame) -> Result<Option<(i64, [f64; 3])>> {
        let first_ns = *self.first_ns.get_or_insert(frame.t_ns);
        let rate = self.rate(frame)?;
        Ok(rate
            .map(|r| (frame.t_ns + self.t_shift_ns, r))
            .filter(|(t_ns, _)| *t_ns >= first_ns))
    }

    /// The fused (and, mmse-ufir, filtered) body rate of `frame`, before it is stamped: the
    /// fault-tolerant stage when there is one, else the method's layers.
    fn rate(&mut self, frame: &Frame) -> Result<Option<[f64; 3]>> {
        let n = self.sensors.len();
        for i in 0..n {
            self.valid[i] = [frame.valid[i]; 3];
        }
        if let Some(ft) = self.fault.as_mut() {
            return ft.process(&frame.gyro, &self.valid, &self.sensors);
        }
        Ok(match self.config.method {
            Method::MmseUfir => {
                let chain = self.chain.as_mut().ok_or_else(|| Error::invalid("chain"))?;
                let o = chain
                    .process_frame(&frame.gyro, &self.valid)
                    .map_err(|e| Error::invalid(e.to_string()))?;
                o.filtered.iter().all(|&f| f).then_some(o.rate_dps)
            }
            Method::Mmse | Method::Mean => {
                self.correct(&frame.gyro);
                let f = self
                    .fuser
                    .fuse(&self.body, &self.valid)
                    .map_err(|e| Error::invalid(e.to_string()))?;
                f.all_valid().then_some(f.rate)
            }
            Method::Imu(i) => frame.valid[i].then(|| self.sensors[i].correct(frame.gyro[i])),
            Method::Kalman => {
                self.correct(&frame.gyro);
                let k = self
                    .kalman
                    .as_mut()
                    .ok_or_else(|| Error::invalid("kalman"))?;
                let r = k.update(&self.body, &self.valid)?;
                frame.valid.iter().any(|&v| v).then_some(r)
            }
        })
    }

    /// Runs every frame of `reader` through [`Pipeline::step`] and collects the rows (and the
    /// fault events): the loop of `mimu fuse`, in memory.
    pub fn run(&mut self, reader: &mut dyn FrameReader) -> Result<Fused> {
        let mut frame = Frame::for_meta(reader.meta());
        let mut out = Fused::default();
        while reader.next_frame(&mut frame)? {
            out.frames += 1;
            if let Some((t_ns, rate)) = self.step(&frame)? {
                out.t_ns.push(t_ns);
                out.rate.push(rate);
            }
            if self.fault.is_some() {
                out.events.extend(self.take_events());
            }
        }
        Ok(out)
    }

    fn correct(&mut self, raw: &[[f64; 3]]) {
        for (b, (s, y)) in self.body.iter_mut().zip(self.sensors.iter().zip(raw)) {
            *b = s.correct(*y);
        }
    }

    /// The sample a row of frame k estimates is `k + row_offset_samples()`: the UFIR shift p
    /// for method mmse-ufir (with or without the fault-tolerant layer 1, as the stamps of
    /// [`Pipeline::step`]), else 0. `mimu fuse` puts the accelerometers of that sample beside
    /// the row. The fault events and [`Pipeline::fault_trace`] describe layer 1, which runs
    /// before the filter: their sample is frame k's own.
    pub fn row_offset_samples(&self) -> i64 {
        match self.config.method {
            Method::MmseUfir => i64::from(self.config.filter.shift),
            _ => 0,
        }
    }

    /// Fault events since the last call (fault-tolerant pipelines).
    pub fn take_events(&mut self) -> Vec<FaultEvent> {
        self.fault
            .as_mut()
            .map(FaultStage::take_events)
            .unwrap_or_default()
    }

    /// The fault detector's view of every IMU axis after the last frame, with that frame's
    /// sample index (fault-tolerant pipelines, [`FaultStage::trace`]).
    pub fn fault_trace(&self) -> Option<(u64, Vec<mimu_core::fault::ChannelTrace>)> {
        self.fault.as_ref().and_then(FaultStage::trace)
    }

    /// The fault stage's summary (fault-tolerant pipelines).
    pub fn fault_summary(&self) -> Option<FaultSummary> {
        self.fault.as_ref().map(FaultStage::summary)
    }

    /// What the pipeline does, for messages.
    pub fn describe(&self) -> String {
        let f = self.config.filter;
        match self.config.method {
            Method::MmseUfir => format!(
                "mmse-ufir (K = {}, N = {} samples, p = {})",
                f.order, f.horizon, f.shift
            ),
            Method::Kalman => format!(
                "kalman (random-walk rate matched to N = {} unless set)",
                f.horizon
            ),
            Method::Mmse => "mmse".into(),
            Method::Mean => "mean".into(),
            Method::Imu(i) => format!("imu:{i}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two IMUs, ARW 0.01 and 0.02 deg/sqrt(s) on every axis, zero bias; the second rotated
    /// by +90 deg about z when `rotated`.
    fn calibration(rotated: bool) -> Calibration {
        let rotation = if rotated {
            "rotation = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]"
        } else {
            ""
        };
        let text = format!(
            "rate_hz = 200.0\ngyro_unit = \"deg/s\"\n\
             [[imu]]\nindex = 0\nbias = [0.0, 0.0, 0.0]\narw = [0.01, 0.01, 0.01]\n\
             [[imu]]\nindex = 1\nbias = [0.0, 0.0, 0.0]\narw = [0.02, 0.02, 0.02]\n{rotation}\n"
        );
        Calibration::parse(&text, std::path::Path::new("test.toml")).unwrap()
    }

    fn config(method: Method) -> PipelineConfig {
        PipelineConfig {
            method,
            filter: PolyConfig {
                order: 1,
                horizon: 8,
                shift: 0,
            },
            kalman: KalmanTuning::default(),
            fault_tolerant: false,
            log_rate_hz: None,
            stamp_error_s: 0.0,
            fault_margins: mimu_core::fault::MEAN_MARGINS,
        }
    }

    fn frame(a: [f64; 3], b: [f64; 3], valid: [bool; 2]) -> Frame {
        Frame {
            t_ns: 0,
            gyro: vec![a, b],
            accel: vec![],
            valid: valid.to_vec(),
        }
    }

    #[test]
    fn mmse_weights_by_inverse_variance() {
        let mut p = Pipeline::new(
            &calibration(false),
            2,
            GyroUnit::DegPerS,
            &config(Method::Mmse),
        )
        .unwrap();
        // eq 10: weights 1/0.01^2 : 1/0.02^2 = 4 : 1, so (4 * 1 + 1 * 2) / 5 = 1.2
        let (_, r) = p
            .step(&frame([1.0; 3], [2.0; 3], [true, true]))
            .unwrap()
            .unwrap();
        for v in r {
            assert!((v - 1.2).abs() < 1e-12, "{r:?}");
        }
        // the mean weighs them equally
        let mut m = Pipeline::new(
            &calibration(false),
            2,
            GyroUnit::DegPerS,
            &config(Method::Mean),
        )
        .unwrap();
        let (_, r) = m
            .step(&frame([1.0; 3], [2.0; 3], [true, true]))
            .unwrap()
            .unwrap();
        assert!((r[0] - 1.5).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn an_invalid_imu_is_left_out_and_rotations_apply() {
        let mut p = Pipeline::new(
            &calibration(true),
            2,
            GyroUnit::DegPerS,
            &config(Method::Mmse),
        )
        .unwrap();
        // only IMU 1, rotated: its sensor x is the body's y
        let (_, r) = p
            .step(&frame([9.0; 3], [3.0, 0.0, 0.0], [false, true]))
            .unwrap()
            .unwrap();
        assert!(r[0].abs() < 1e-12 && (r[1] - 3.0).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn ufir_k1_passes_a_constant_from_the_first_frame_and_shifts_stamps() {
        let mut cfg = config(Method::MmseUfir);
        cfg.filter.shift = -4;
        let mut p = Pipeline::new(&calibration(false), 2, GyroUnit::DegPerS, &cfg).unwrap();
        let mut outputs = Vec::new();
        for k in 0..20 {
            let mut f = frame([5.0, -1.0, 0.5], [5.0, -1.0, 0.5], [true, true]);
            f.t_ns = k * 5_000_000;
            if let Some(o) = p.step(&f).unwrap() {
                outputs.push((k, o));
            }
        }
        // growing memory until the horizon of 8 frames is full; p = -4: each output estimates
        // the rate 4 samples (20 ms) earlier, so the first 4 frames give none (before the log)
        assert_eq!(outputs.len(), 16);
        assert_eq!(outputs[0].1.0, 0);
        for (k, (t_ns, r)) in outputs {
            assert_eq!(t_ns, k * 5_000_000 - 20_000_000);
            assert!(
                (r[0] - 5.0).abs() < 1e-9 && (r[1] + 1.0).abs() < 1e-9,
                "{r:?}"
            );
        }
        assert!(p.describe().contains("N = 8"), "{}", p.describe());
    }

    #[test]
    fn the_fault_tolerant_layer_stamps_a_shifted_output_as_the_plain_one() {
        // a ramp in x: a row's value tells the time it estimates (x = 100 t for K = 2)
        let rows = |fault_tolerant: bool| {
            let mut cfg = config(Method::MmseUfir);
            cfg.filter = PolyConfig {
                order: 2,
                horizon: 8,
                shift: -3,
            };
            cfg.fault_tolerant = fault_tolerant;
            let mut p = Pipeline::new(&calibration(false), 2, GyroUnit::DegPerS, &cfg).unwrap();
            let mut out = Vec::new();
            for k in 0..40 {
                let t = k as f64 * 0.005;
                let mut f = frame([100.0 * t, 0.0, 0.0], [100.0 * t, 0.0, 0.0], [true, true]);
                f.t_ns = k * 5_000_000;
                if let Some(o) = p.step(&f).unwrap() {
                    out.push(o);
                }
            }
            (out, p.row_offset_samples())
        };
        let (plain, plain_offset) = rows(false);
        let (ft, ft_offset) = rows(true);
        assert_eq!((plain_offset, ft_offset), (-3, -3));
        assert_eq!(plain.len(), 37);
        assert_eq!(
            ft.iter().map(|r| r.0).collect::<Vec<_>>(),
            plain.iter().map(|r| r.0).collect::<Vec<_>>()
        );
        for (t_ns, r) in ft.iter().skip(8) {
            assert!(
                (r[0] - 100.0 * *t_ns as f64 * 1e-9).abs() < 1e-9,
                "{t_ns}: {r:?}"
            );
        }
    }

    #[test]
    fn the_log_rate_sets_the_shift_and_must_match_the_calibration() {
        let mut cfg = config(Method::MmseUfir);
        cfg.filter.shift = -4;
        // 201 Hz is within 1 % of the calibration's 200 Hz: the shift is 4 samples at 201 Hz
        cfg.log_rate_hz = Some(201.0);
        let mut p = Pipeline::new(&calibration(false), 2, GyroUnit::DegPerS, &cfg).unwrap();
        // the first frame's estimate is for a time before the log: no row
        assert!(
            p.step(&frame([1.0; 3], [1.0; 3], [true, true]))
                .unwrap()
                .is_none()
        );
        let mut later = frame([1.0; 3], [1.0; 3], [true, true]);
        later.t_ns = 1_000_000_000;
        let (t_ns, _) = p.step(&later).unwrap().unwrap();
        assert_eq!(t_ns, 1_000_000_000 - (4e9_f64 / 201.0).round() as i64);
        cfg.log_rate_hz = Some(100.0);
        let e = Pipeline::new(&calibration(false), 2, GyroUnit::DegPerS, &cfg)
            .err()
            .expect("100 Hz log, 200 Hz calibration");
        let e = e.to_string();
        assert!(e.contains("200 Hz") && e.contains("100 Hz"), "{e}");
    }

    #[test]
    fn an_imu_method_past_the_array_is_refused() {
        let e = Pipeline::new(
            &calibration(false),
            2,
            GyroUnit::DegPerS,
            &config(Method::Imu(2)),
        )
        .err()
        .expect("imu:2 of 2 IMUs");
        assert!(e.to_string().contains("imu:2"), "{e}");
        assert_eq!("imu:1".parse::<Method>(), Ok(Method::Imu(1)));
        assert!("fancy".parse::<Method>().is_err());
    }
}
