//! The array configuration (TOML) and the paper's array as a preset.
//!
//! ```toml
//! rate_hz = 200.0
//! # optional: correlation of the white (ARW) noise between sensors, same for every axis
//! correlation = [[1.0, 0.3], [0.3, 1.0]]
//!
//! [digitizer]            # optional; default: MPU9150 at +-2000 deg/s
//! range_dps = 2000.0
//! lsb_per_dps = 16.4     # 0 = no quantization
//! adc_bits = 16
//!
//! [filter]               # optional; the sensor's low-pass filter before decimation (lowpass.rs)
//! internal_rate_hz = 1000.0                      # a whole multiple of rate_hz
//! low_pass = { kind = "mpu9150_dlpf", dlpf_cfg = 3 }   # or { kind = "butterworth", order = 2,
//!                                                # cutoff_hz = 42.0 }, { kind = "moving_average", length = 5 }
//!
//! [flicker]              # optional; how bias instability is generated (see noise::FlickerModel)
//! low_corner_hz = 1e-6
//! high_corner_hz = 10.0
//! processes_per_decade = 2
//!
//! [[imu]]
//! arw_deg_per_sqrt_s = [0.0108, 0.0107, 0.0126]
//! rrw_deg_per_s_per_sqrt_s = [3.5716e-5, 4.4562e-5, 1.3711e-4]
//! bias_instability_dps = [0.0, 0.0, 0.0]     # optional
//! bias_dps = [0.5, -0.3, 0.2]                # optional, constant bias
//! scale_factor = [0.0, 0.0, 0.0]             # optional, 0.01 = +1 %
//! misalignment_rad = [0, 0, 0, 0, 0, 0]      # optional, [xy, xz, yx, yz, zx, zy]
//! rotation_rpy_deg = [0.0, 0.0, 90.0]        # optional, sensor -> body; or `rotation = [[..],[..],[..]]`
//! skew_s = 0.0                               # optional, sampling delay of this sensor
//! ```
//!
//! # Examples
//! ```
//! use mimu_sim::config::ArrayConfig;
//! let p = ArrayConfig::paper();
//! assert_eq!(p.imu.len(), 4);
//! assert_eq!(p.imu[0].arw_deg_per_sqrt_s, [0.0108, 0.0107, 0.0126]);
//! let text = "rate_hz = 100.0\n[[imu]]\narw_deg_per_sqrt_s = [0.01, 0.01, 0.01]\n";
//! let c = ArrayConfig::from_toml_str(text, "inline.toml").unwrap();
//! assert_eq!(c.rate_hz, 100.0);
//! assert!(ArrayConfig::from_toml_str("rate_hz = -1.0\n[[imu]]\n", "bad.toml").is_err());
//! ```
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::digitize::Digitizer;
use crate::error::SimError;
use crate::geometry::{IDENTITY, Mat3, rotation_from_rpy_deg, validate_rotation};
use crate::lowpass::FilterStage;
use crate::noise::{AxisNoiseParams, FlickerModel};

/// The most sensors an array may have (the OpenShoe boards carry up to 32).
pub const MAX_IMUS: usize = 64;

/// One sensor of the array: per-axis noise and deterministic errors, mounting, timing.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuConfig {
    /// Constant bias per axis, deg/s.
    #[serde(default)]
    pub bias_dps: [f64; 3],
    /// Angle random walk per axis, deg/sqrt(s).
    #[serde(default)]
    pub arw_deg_per_sqrt_s: [f64; 3],
    /// Bias instability per axis, deg/s.
    #[serde(default)]
    pub bias_instability_dps: [f64; 3],
    /// Rate random walk per axis, deg/s/sqrt(s).
    #[serde(default)]
    pub rrw_deg_per_s_per_sqrt_s: [f64; 3],
    /// Scale-factor error per axis (dimensionless; 0.01 is +1 %).
    #[serde(default)]
    pub scale_factor: [f64; 3],
    /// Axis misalignments `[m_xy, m_xz, m_yx, m_yz, m_zx, m_zy]`, rad (see [`crate::geometry`]).
    #[serde(default)]
    pub misalignment_rad: [f64; 6],
    /// Mounting rotation, sensor frame -> body frame (row-major). Exclusive with `rotation_rpy_deg`.
    #[serde(default)]
    pub rotation: Option<Mat3>,
    /// Mounting rotation as roll, pitch, yaw in degrees, `R = Rz Ry Rx`, sensor -> body.
    #[serde(default)]
    pub rotation_rpy_deg: Option<[f64; 3]>,
    /// Sampling skew: this sensor samples at `t + skew_s`, s.
    #[serde(default)]
    pub skew_s: f64,
}

impl ImuConfig {
    /// The noise parameters of axis `axis` (0 = x, 1 = y, 2 = z).
    pub fn axis_noise(&self, axis: usize) -> AxisNoiseParams {
        AxisNoiseParams {
            bias_dps: self.bias_dps[axis],
            arw_deg_per_sqrt_s: self.arw_deg_per_sqrt_s[axis],
            bias_instability_dps: self.bias_instability_dps[axis],
            rrw_deg_per_s_per_sqrt_s: self.rrw_deg_per_s_per_sqrt_s[axis],
        }
    }

    /// The mounting rotation (sensor -> body), identity by default.
    pub fn rotation_sensor_to_body(&self) -> Mat3 {
        match (self.rotation, self.rotation_rpy_deg) {
            (Some(r), _) => r,
            (None, Some(rpy)) => rotation_from_rpy_deg(rpy),
            (None, None) => IDENTITY,
        }
    }
}

/// The whole array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArrayConfig {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Saturation and quantization, the same for every sensor.
    #[serde(default = "Digitizer::mpu9150_2000dps")]
    pub digitizer: Digitizer,
    /// How bias instability is generated.
    #[serde(default)]
    pub flicker: FlickerModel,
    /// The sensors' low-pass filter at a higher internal rate before decimation to `rate_hz`
    /// ([`crate::lowpass`]); `None` samples at `rate_hz` directly. The noise terms stay those of
    /// the output (the internal white noise is scaled by the filter's aliasing gain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter: Option<FilterStage>,
    /// Correlation matrix of the white (ARW) noise between sensors (n x n, symmetric positive
    /// definite, unit diagonal), applied on every axis; `None` means independent sensors.
    #[serde(default)]
    pub correlation: Option<Vec<Vec<f64>>>,
    /// The sensors.
    pub imu: Vec<ImuConfig>,
}

/// The paper's Table 1 (24 h static test): ARW, deg/sqrt(s), per sensor and axis.
pub const PAPER_TABLE1_ARW_DEG_PER_SQRT_S: [[f64; 3]; 4] = [
    [0.0108, 0.0107, 0.0126],
    [0.0095, 0.0094, 0.0087],
    [0.0106, 0.0111, 0.0100],
    [0.0103, 0.0103, 0.0108],
];

/// The paper's Table 1: RRW, deg/sqrt(s^3) = deg/s/sqrt(s), per sensor and axis.
pub const PAPER_TABLE1_RRW_DEG_PER_S_PER_SQRT_S: [[f64; 3]; 4] = [
    [3.5716e-5, 4.4562e-5, 1.3711e-4],
    [6.1214e-5, 3.2564e-5, 4.6276e-5],
    [1.0281e-5, 5.6559e-5, 4.2848e-5],
    [4.9936e-5, 7.1984e-5, 1.7139e-5],
];

/// The `DLPF_CFG` of [`ArrayConfig::paper_board`] (42 Hz; the paper does not state its own).
pub const PAPER_DLPF_CFG: u8 = 3;

impl ArrayConfig {
    /// The paper's array: four MPU9150s at 200 Hz and +-2000 deg/s (16.4 LSB per deg/s), with the
    /// per-sensor ARW and RRW of Table 1. The paper gives no biases, bias instability or mounting;
    /// the preset uses identity mountings, no bias instability, illustrative constant biases of a
    /// few tenths of a deg/s (well inside the MPU9150's +-20 deg/s zero-rate tolerance), and
    /// sampling skews of 0, 0.04, 0.08 and 0.12 ms (the paper's "< 0.12 ms" between sensors).
    /// The sensors sample at 200 Hz directly (no filter stage): the `paper` preset
    /// ([`ArrayConfig::paper_board`]) adds the board's DLPF.
    pub fn paper() -> Self {
        const BIAS_DPS: [[f64; 3]; 4] = [
            [0.42, -0.81, 0.27],
            [-0.35, 0.64, -0.52],
            [0.18, 0.33, 0.71],
            [-0.66, -0.24, 0.09],
        ];
        let imu = (0..4)
            .map(|i| ImuConfig {
                bias_dps: BIAS_DPS[i],
                arw_deg_per_sqrt_s: PAPER_TABLE1_ARW_DEG_PER_SQRT_S[i],
                rrw_deg_per_s_per_sqrt_s: PAPER_TABLE1_RRW_DEG_PER_S_PER_SQRT_S[i],
                skew_s: 0.04e-3 * i as f64,
                ..ImuConfig::default()
            })
            .collect();
        ArrayConfig {
            rate_hz: 200.0,
            digitizer: Digitizer::mpu9150_2000dps(),
            flicker: FlickerModel::default(),
            filter: None,
            correlation: None,
            imu,
        }
    }

    /// The paper's board: [`ArrayConfig::paper`] with the MPU9150's digital low-pass filter. The
    /// paper does not state its DLPF setting; this uses `DLPF_CFG = 3` (42 Hz at the 1 kHz
    /// internal rate, [`crate::lowpass`]), the widest setting whose band stays below the 100 Hz
    /// Nyquist frequency of the 200 Hz output (188 and 98 Hz alias into it).
    pub fn paper_board() -> Self {
        ArrayConfig {
            filter: Some(FilterStage::mpu9150(PAPER_DLPF_CFG)),
            ..Self::paper()
        }
    }

    /// A named preset (`paper`: [`ArrayConfig::paper_board`]).
    pub fn preset(name: &str) -> Result<Self, SimError> {
        match name {
            "paper" => Ok(Self::paper_board()),
            _ => Err(SimError::param(
                "preset",
                format!("unknown preset `{name}` (known: paper)"),
            )),
        }
    }

    /// Parses and validates a TOML configuration; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<Self, SimError> {
        let cfg: ArrayConfig = toml::from_str(text).map_err(|e| SimError::Config {
            path: origin.as_ref().to_path_buf(),
            reason: e.to_string(),
        })?;
        cfg.validate().map_err(|e| SimError::Config {
            path: origin.as_ref().to_path_buf(),
            reason: e.to_string(),
        })?;
        Ok(cfg)
    }

    /// Reads, parses and validates a TOML configuration file.
    pub fn from_toml_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: PathBuf::from(path),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// The configuration as TOML text.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.rate_hz > 0.0 && self.rate_hz.is_finite()) {
            return Err(SimError::param(
                "rate_hz",
                format!("{} is not a positive rate", self.rate_hz),
            ));
        }
        if self.imu.is_empty() || self.imu.len() > MAX_IMUS {
            return Err(SimError::param(
                "imu",
                format!("{} sensors; need 1..={MAX_IMUS}", self.imu.len()),
            ));
        }
        self.digitizer.validate()?;
        if let Some(f) = &self.filter {
            f.decimation(self.rate_hz)?;
            f.filter()?;
            if self
                .imu
                .iter()
                .any(|i| i.bias_instability_dps.iter().any(|b| *b > 0.0))
            {
                self.flicker.corners_hz(f.internal_rate_hz)?;
            }
        }
        for (i, imu) in self.imu.iter().enumerate() {
            for a in 0..3 {
                imu.axis_noise(a).validate(&format!("imu[{i}].axis[{a}]"))?;
                if imu.bias_instability_dps[a] > 0.0 {
                    self.flicker.corners_hz(self.rate_hz)?;
                }
            }
            if imu.rotation.is_some() && imu.rotation_rpy_deg.is_some() {
                return Err(SimError::param(
                    format!("imu[{i}]"),
                    "give either `rotation` or `rotation_rpy_deg`, not both",
                ));
            }
            validate_rotation(
                &imu.rotation_sensor_to_body(),
                &format!("imu[{i}].rotation"),
            )?;
            if !imu
                .scale_factor
                .iter()
                .chain(&imu.misalignment_rad)
                .all(|v| v.is_finite())
            {
                return Err(SimError::param(
                    format!("imu[{i}]"),
                    "scale_factor and misalignment_rad must be finite",
                ));
            }
            if !(imu.skew_s.is_finite() && imu.skew_s.abs() < 1.0) {
                return Err(SimError::param(
                    format!("imu[{i}].skew_s"),
                    format!("{} s is not within +-1 s", imu.skew_s),
                ));
            }
        }
        if let Some(c) = &self.correlation {
            if c.len() != self.imu.len() {
                return Err(SimError::param(
                    "correlation",
                    format!("{} rows for {} sensors", c.len(), self.imu.len()),
                ));
            }
            for (i, row) in c.iter().enumerate() {
                if row.get(i).is_none_or(|d| (d - 1.0).abs() > 1e-12) {
                    return Err(SimError::param(
                        "correlation",
                        format!("diagonal entry {i} is not 1"),
                    ));
                }
            }
            crate::geometry::cholesky(c, "correlation")?;
        }
        Ok(())
    }
}
