//! The calibration file: per IMU and axis the bias and the angle random walk, and the rotation
//! from the sensor frame to the body frame.
//!
//! ```toml
//! rate_hz = 200.0
//! gyro_unit = "deg/s"
//! [[imu]]
//! index = 0
//! bias = [0.1, -0.2, 0.05]          # gyro_unit
//! arw = [0.0108, 0.0107, 0.0126]    # gyro_unit * sqrt(s), i.e. deg/sqrt(s) for deg/s
//! rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]   # optional, sensor -> body
//! ```
//!
//! The fuser's measurement noise variance of IMU `i` per sample is `R_i = (arw_i * sqrt(rate_hz))^2`
//! (white rate noise of density ARW sampled at `rate_hz`), which the MMSE layer (eqs 8-10) weights by
//! `R_i^-1`. Extra fields (`rrw`, `std`, `samples`, `arw_method`, `source`) are written by
//! `mimu calibrate` and optional when reading; hand-written files with only the fields above work.
use std::path::Path;

use crate::error::{Error, Location, Reason, Result};
use crate::frame::GyroUnit;

/// Calibration of one IMU.
///
/// Every field but `index`, `bias` and `arw` is optional, so a literal can name the ones it needs
/// and take the rest from `..Default::default()` (the default itself is not a valid calibration:
/// its `arw` is 0).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuCalibration {
    /// Position of the IMU in the log (0-based).
    pub index: usize,
    /// Gyro bias per axis [gyro_unit], subtracted from every sample.
    pub bias: [f64; 3],
    /// Angle random walk per axis [gyro_unit * sqrt(s)].
    pub arw: [f64; 3],
    /// Rotation sensor -> body (`w_body = rotation * w_sensor`); identity if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<[[f64; 3]; 3]>,
    /// Rate random walk per axis [gyro_unit / sqrt(s)], if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rrw: Option<[f64; 3]>,
    /// Sample standard deviation per axis of the static log [gyro_unit], if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std: Option<[f64; 3]>,
    /// Number of static samples the values come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// A name for the IMU (file, topic, Kalibr name).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

impl ImuCalibration {
    /// The rotation sensor -> body, identity if none is given.
    pub fn rotation_or_identity(&self) -> [[f64; 3]; 3] {
        self.rotation
            .unwrap_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    }
}

/// A calibration file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Calibration {
    /// Sample rate of the static log [Hz].
    pub rate_hz: f64,
    /// Unit of `bias` (and of `arw` times 1/sqrt(s)).
    pub gyro_unit: GyroUnit,
    /// How the ARW was obtained (e.g. Allan deviation at tau = 1 s, or the sample std).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arw_method: Option<String>,
    /// The log the calibration was computed from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// One entry per IMU.
    pub imu: Vec<ImuCalibration>,
}

impl Calibration {
    /// Reads and checks a calibration file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses and checks calibration text (`path` is for messages).
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut calib: Calibration = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() as u64 + 1);
            Error::content(
                path,
                line.map(Location::Line).unwrap_or(Location::File),
                Reason::Invalid(e.message().to_string()),
            )
        })?;
        calib
            .check()
            .map_err(|r| Error::content(path, Location::File, r))?;
        calib.imu.sort_by_key(|c| c.index);
        Ok(calib)
    }

    /// Checks the values: positive rate and ARW, indices 0..n, rotations orthonormal.
    pub fn check(&self) -> std::result::Result<(), Reason> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(Reason::Invalid(format!(
                "rate_hz = {} Hz must be positive",
                self.rate_hz
            )));
        }
        if self.imu.is_empty() {
            return Err(Reason::Invalid("no [[imu]] entries".into()));
        }
        let mut seen = vec![false; self.imu.len()];
        for c in &self.imu {
            if c.index >= self.imu.len() || seen[c.index] {
                return Err(Reason::Invalid(format!(
                    "imu indices must be 0..{} without repeats (found {})",
                    self.imu.len(),
                    c.index
                )));
            }
            seen[c.index] = true;
            if c.bias.iter().any(|b| !b.is_finite()) {
                return Err(Reason::Invalid(format!("imu {}: bias not finite", c.index)));
            }
            if c.arw.iter().any(|a| !(a.is_finite() && *a > 0.0)) {
                return Err(Reason::Invalid(format!(
                    "imu {}: arw {:?} {}*sqrt(s) must be positive",
                    c.index, c.arw, self.gyro_unit
                )));
            }
            if let Some(r) = c.rotation {
                let err = orthonormality_error(&r);
                if err > 1e-3 || determinant(&r) < 0.0 {
                    return Err(Reason::Invalid(format!(
                        "imu {}: rotation is not a proper rotation (|R R^T - I| = {err:.2e}, det = {:.4})",
                        c.index,
                        determinant(&r)
                    )));
                }
            }
        }
        Ok(())
    }

    /// Writes the file, with comments stating the units.
    pub fn write(&self, path: &Path) -> Result<()> {
        let body = toml::to_string(self)
            .map_err(|e| Error::content(path, Location::File, Reason::Invalid(e.to_string())))?;
        let unit = self.gyro_unit;
        let angle = unit.angle_unit();
        let header = format!(
            "# mimu calibration. Units: rate_hz [Hz]; bias and std [{unit}]; arw [{unit}*sqrt(s)] = \
             [{angle}/sqrt(s)]; rrw [{unit}/sqrt(s)];\n# rotation: sensor -> body (w_body = rotation * w_sensor).\n"
        );
        std::fs::write(path, header + &body).map_err(|e| Error::io(path, e))
    }
}

fn orthonormality_error(r: &[[f64; 3]; 3]) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
            let target = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((dot - target).abs());
        }
    }
    worst
}

fn determinant(r: &[[f64; 3]; 3]) -> f64 {
    r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONTRACT: &str = r#"
rate_hz = 200.0
gyro_unit = "deg/s"
[[imu]]
index = 0
bias = [0.1, -0.2, 0.05]          # gyro_unit
arw = [0.0108, 0.0107, 0.0126]    # gyro_unit * sqrt(s), i.e. deg/sqrt(s) for deg/s
rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]   # optional, sensor -> body
"#;

    #[test]
    fn reads_the_contract_of_the_issue() {
        let c = Calibration::parse(CONTRACT, Path::new("c.toml")).unwrap();
        assert_eq!(c.rate_hz, 200.0);
        assert_eq!(c.gyro_unit, GyroUnit::DegPerS);
        assert_eq!(c.imu[0].bias, [0.1, -0.2, 0.05]);
        assert_eq!(c.imu[0].arw, [0.0108, 0.0107, 0.0126]);
        assert_eq!(c.imu[0].rotation_or_identity()[1][1], 1.0);
    }

    #[test]
    fn round_trips_through_write_and_keeps_extra_fields_optional() {
        let mut c = Calibration::parse(CONTRACT, Path::new("c.toml")).unwrap();
        c.imu[0].rrw = Some([1e-4, 2e-4, 3e-4]);
        c.arw_method = Some("sample std".into());
        let path = std::env::temp_dir().join(format!("mimu-calib-{}.toml", std::process::id()));
        c.write(&path).unwrap();
        let back = Calibration::read(&path).unwrap();
        std::fs::remove_file(&path).ok();
        assert_eq!(back, c);
        let no_rotation = CONTRACT.replace("rotation =", "# rotation =");
        let c = Calibration::parse(&no_rotation, Path::new("c.toml")).unwrap();
        assert_eq!(c.imu[0].rotation, None);
    }

    #[test]
    fn rejects_bad_values_with_the_file_and_line() {
        let bad = CONTRACT.replace("bias = [0.1, -0.2, 0.05]", "bias = [0.1, -0.2]");
        let err = Calibration::parse(&bad, Path::new("c.toml")).unwrap_err();
        assert!(err.to_string().starts_with("c.toml:line 6"), "{err}");
        let bad = CONTRACT.replace("0.0108", "-1.0");
        assert!(Calibration::parse(&bad, Path::new("c.toml")).is_err());
        let bad = CONTRACT.replace(
            "[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]",
            "[0.0, 1.0, 0.0], [0.0, 0.0, -1.0]",
        );
        let err = Calibration::parse(&bad, Path::new("c.toml")).unwrap_err();
        assert!(err.to_string().contains("not a proper rotation"), "{err}");
        let bad = CONTRACT.replace("gyro_unit = \"deg/s\"", "gyro_unit = \"rpm\"");
        assert!(Calibration::parse(&bad, Path::new("c.toml")).is_err());
    }
}
