//! The calibration file: per IMU and axis the bias and the angle random walk the fuser uses, the
//! rotation from the sensor frame to the body frame, and what `mimu calibrate` measured on the
//! static log: the bias's standard error and every IEEE 952 noise term with its interval.
//!
//! The minimal file, all a hand-written calibration needs:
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
//! For the accelerometers (`mimu fuse` fuses them beside the rate when the log has them), each
//! `[[imu]]` may also carry
//!
//! ```toml
//! position = [0.012, -0.150, -0.011]   # m, body frame: the lever arm r_i (Kalibr T_i_b's translation)
//! vrw = [0.0091, 0.0091, 0.0091]       # m/s/sqrt(s) = m/s^2/sqrt(Hz), accelerometer white noise
//! accel_bias = [0.0, 0.0, 0.0]         # m/s^2, sensor frame (zero if absent)
//! ```
//!
//! and the file an `accel_method` saying where `vrw` came from. All three are optional, so older
//! files load (`mimu fuse` then says what it assumes).
//!
//! The fuser's measurement noise variance of IMU `i` per sample is `R_i = (arw_i * sqrt(rate_hz))^2`
//! (white rate noise of density ARW sampled at `rate_hz`), which the MMSE layer (eqs 8-10) weights by
//! `R_i^-1`. Everything else is optional when reading, so files without it (older ones, hand-written
//! ones) load: `rrw`, `std`, `samples`, `name`, `bias_std_error` per IMU, `arw_method`, `source`,
//! and the `[imu.noise]` tables.
//!
//! `mimu calibrate` writes them all. An excerpt of the file it writes for the single-IMU session
//! of `tests/data/single-imu-calibration-session` (six static poses; the command is in
//! `crates/mimu-cli/tests/calibrate.rs`):
//!
//! ```toml
//! [[imu]]
//! index = 0
//! bias = [-0.5996686296674439, -0.3698431346630691, 0.05877393546710922]
//! bias_std_error = [0.001159714396676696, 0.001153203940346148, 0.0009342690807296084]
//! arw = [0.006443911728611357, 0.005308032130939845, 0.0053849209340450736]
//! std = [0.05766489485883161, 0.04678834072704703, 0.04602039670193974]
//! samples = 3428
//! name = "example_ferraris_session.csv"
//!
//! # noise terms of the static data: per axis the value, its interval [low, high] at the
//! # confidence level, the tau [s] it is best determined at; or why it is absent.
//! [imu.noise]
//! method = "weighted_fit"
//! confidence = 0.683
//! segment_s = 7.236328125
//!
//! [imu.noise.arw]
//! unit = "deg/sqrt(s)"
//! x = { value = 0.006203492878214527, low = 0.00600306021833878, high = 0.006425428389396957, tau_s = 0.009765625 }
//! y = { value = 0.004818358982536649, low = 0.0046818278964878375, high = 0.004967568027641648, tau_s = 0.009765625 }
//! z = { value = 0.004549225436775075, low = 0.004417634925509827, high = 0.004693313944026409, tau_s = 0.009765625 }
//!
//! [imu.noise.bias_instability]
//! unit = "deg/s"
//! x = { reason = "not visible: the weighted fit puts the bias instability coefficient at zero" }
//! y = { value = 0.005900461043654674, low = 0.004243278517560692, high = 0.019624850288474556, tau_s = 0.9765625 }
//! z = { value = 0.005792933520200004, low = 0.004691735968592259, high = 0.008386093585179642, tau_s = 1.54296875 }
//!
//! [imu.noise.rrw]
//! unit = "deg/s/sqrt(s)"
//! x = { reason = "not visible: the weighted fit puts the rate random walk coefficient at zero" }
//! ```
//!
//! - `bias_std_error` \[gyro_unit\]: the standard error of `bias` for correlated noise (not
//!   `std / sqrt(n)`: the Allan deviation at tau = the static segment's length, see
//!   `mimu::calibrate::bias_std_error`); `arw_method` says how it was obtained.
//! - `[imu.noise]`: the noise terms of that IMU from the Allan analysis of its static data:
//!   `method` (the fit, e.g. mimu-allan's `weighted_fit`), `confidence` (of every interval, 0.683
//!   = 1 sigma) and `segment_s` (the length of the static stretch the Allan curve comes from).
//! - `[imu.noise.TERM]` for TERM in `arw` (N), `bias_instability` (B), `rrw` (K), `quantization`
//!   (Q), `rate_ramp` (R): `unit` (for `deg/s` data `deg/sqrt(s)`, `deg/s`, `deg/s/sqrt(s)`, `deg`,
//!   `deg/s^2`: the continuous IEEE 952 values), then one inline table per axis `x`, `y`, `z`:
//!   either `value` with its interval `low <= value <= high` and `tau_s` (where the term is best
//!   determined), or, when the data cannot support the term on that axis, only `reason`. A value is
//!   never a placeholder (no NaN, no zero standing for "absent").
//!
//! [`Calibration::check`] validates all of it: finite numbers, `low <= value <= high`, a reason
//! exactly where a value is absent.
use std::path::Path;

use mimu_core::frame::Rotation;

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
    /// Gyro bias per axis \[gyro_unit\], subtracted from every sample.
    pub bias: [f64; 3],
    /// Standard error of `bias` per axis \[gyro_unit\], if known (for correlated noise, not
    /// `std / sqrt(samples)`; the calibration's `arw_method` says how it was obtained).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_std_error: Option<[f64; 3]>,
    /// Angle random walk per axis \[gyro_unit * sqrt(s)\]: the fuser's weights.
    pub arw: [f64; 3],
    /// Rotation sensor -> body (`w_body = rotation * w_sensor`); identity if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<[[f64; 3]; 3]>,
    /// Rate random walk per axis \[gyro_unit / sqrt(s)\], if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rrw: Option<[f64; 3]>,
    /// Sample standard deviation per axis of the static log \[gyro_unit\], if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std: Option<[f64; 3]>,
    /// Number of static samples the values come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// A name for the IMU (file, topic, Kalibr name).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Position of the IMU relative to the body origin O \[m, body frame\], if known (from the
    /// translation of Kalibr's `T_i_b`, or the board layout): the lever arm r_i of the
    /// accelerometer fusion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Accelerometer velocity random walk per sensor axis \[m/s/sqrt(s)\] (= m/s^2/sqrt(Hz),
    /// the white specific-force noise density), if known: the accelerometer fusion's weights,
    /// `R_i = vrw^2 rate_hz` per sample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vrw: Option<[f64; 3]>,
    /// Accelerometer bias per sensor axis \[m/s^2\], subtracted before rotation; zero if absent
    /// (`mimu calibrate` does not estimate it: at rest one pose cannot tell it from gravity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_bias: Option<[f64; 3]>,
    /// The noise terms of the static data with their intervals, if measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<ImuNoise>,
}

/// The IEEE 952 noise terms of one IMU from the Allan analysis of its static data (the
/// `[imu.noise]` table; see the module documentation for the layout).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuNoise {
    /// How the terms were obtained (e.g. `weighted_fit`, mimu-allan's fit of the whole model).
    pub method: String,
    /// Confidence level of every `[low, high]` interval (0.683: 1 sigma).
    pub confidence: f64,
    /// Length \[s\] of the static stretch the Allan curve was computed on.
    pub segment_s: f64,
    /// Angle random walk N \[gyro_unit * sqrt(s)\] (continuous, Allan slope -1/2).
    pub arw: NoiseTerm,
    /// Bias instability B \[gyro_unit\] (the flat floor of the Allan deviation is 0.664 B).
    pub bias_instability: NoiseTerm,
    /// Rate random walk K \[gyro_unit / sqrt(s)\] (Allan slope +1/2).
    pub rrw: NoiseTerm,
    /// Quantization noise Q \[gyro_unit * s\] (Allan slope -1).
    pub quantization: NoiseTerm,
    /// Rate ramp R \[gyro_unit / s\] (Allan slope +1).
    pub rate_ramp: NoiseTerm,
}

impl ImuNoise {
    /// The terms with their names as in the file.
    pub fn terms(&self) -> [(&'static str, &NoiseTerm); 5] {
        [
            ("arw", &self.arw),
            ("bias_instability", &self.bias_instability),
            ("rrw", &self.rrw),
            ("quantization", &self.quantization),
            ("rate_ramp", &self.rate_ramp),
        ]
    }
}

/// One noise term of one IMU, per axis.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseTerm {
    /// Unit of every value and bound (e.g. `deg/sqrt(s)`).
    pub unit: String,
    /// The x axis.
    pub x: AxisTerm,
    /// The y axis.
    pub y: AxisTerm,
    /// The z axis.
    pub z: AxisTerm,
}

impl NoiseTerm {
    /// The axes x, y, z.
    pub fn axes(&self) -> [&AxisTerm; 3] {
        [&self.x, &self.y, &self.z]
    }

    /// The values per axis, `None` where the data cannot support the term.
    pub fn values(&self) -> [Option<f64>; 3] {
        self.axes().map(|a| a.value)
    }
}

/// One axis of a noise term: the value with its interval, or why there is none.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisTerm {
    /// The value, absent when the data cannot support the term.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Lower bound of the interval (with `value`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    /// Upper bound of the interval (with `value`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    /// The tau \[s\] at which the term is best determined (with `value`), if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_s: Option<f64>,
    /// Why the value is absent (only without `value`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl AxisTerm {
    /// A value with its interval `[low, high]`, determined at `tau_s`.
    pub fn estimate(value: f64, low: f64, high: f64, tau_s: Option<f64>) -> AxisTerm {
        AxisTerm {
            value: Some(value),
            low: Some(low),
            high: Some(high),
            tau_s,
            reason: None,
        }
    }

    /// No value, and why.
    pub fn absent(reason: impl Into<String>) -> AxisTerm {
        AxisTerm {
            reason: Some(reason.into()),
            ..AxisTerm::default()
        }
    }

    /// Checks: a finite, non-negative value with finite bounds `low <= value <= high` and a
    /// positive `tau_s`, and no reason; or no numbers and a non-empty reason.
    fn check(&self) -> std::result::Result<(), String> {
        match (self.value, self.low, self.high) {
            (Some(v), Some(lo), Some(hi)) => {
                if self.reason.is_some() {
                    return Err("has both a value and a reason".into());
                }
                if ![v, lo, hi].iter().all(|x| x.is_finite()) || lo < 0.0 {
                    return Err(format!(
                        "value {v} [{lo}, {hi}] must be finite and non-negative"
                    ));
                }
                if !(lo <= v && v <= hi) {
                    return Err(format!("needs low <= value <= high, found {lo}, {v}, {hi}"));
                }
                if self.tau_s.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
                    return Err(format!("tau_s {:?} must be positive", self.tau_s));
                }
                Ok(())
            }
            (None, None, None) => match &self.reason {
                _ if self.tau_s.is_some() => Err("has tau_s but no value".into()),
                Some(r) if !r.trim().is_empty() => Ok(()),
                _ => Err("has no value and no reason".into()),
            },
            _ => Err("needs value, low and high together".into()),
        }
    }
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
    /// Sample rate of the static log \[Hz\].
    pub rate_hz: f64,
    /// Unit of `bias` (and of `arw` times 1/sqrt(s)).
    pub gyro_unit: GyroUnit,
    /// How the noise values were obtained: the ARW (e.g. Allan deviation at tau = 1 s, or the
    /// sample std), the RRW and the bias's standard error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arw_method: Option<String>,
    /// The log the calibration was computed from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// How the accelerometer noise `vrw` was obtained (and where the positions come from).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_method: Option<String>,
    /// One entry per IMU (never empty in a valid file; skipped when empty so that
    /// [`Calibration::to_toml`] can write the top-level values on their own).
    #[serde(skip_serializing_if = "Vec::is_empty")]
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

    /// Checks the values: positive rate and ARW, indices 0..n, rotations orthonormal, finite
    /// non-negative RRW, std and bias standard error, and every noise term (see [`AxisTerm`]).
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
                Rotation::with_tolerance(r, 1e-3).map_err(|e| {
                    Reason::Invalid(format!(
                        "imu {}: rotation is not a proper rotation: {e}",
                        c.index
                    ))
                })?;
            }
            for (what, v) in [("position", c.position), ("accel_bias", c.accel_bias)] {
                if let Some(v) = v.filter(|v| v.iter().any(|x| !x.is_finite())) {
                    return Err(Reason::Invalid(format!(
                        "imu {}: {what} {v:?} must be finite",
                        c.index
                    )));
                }
            }
            if let Some(v) = c
                .vrw
                .filter(|v| v.iter().any(|x| !(x.is_finite() && *x > 0.0)))
            {
                return Err(Reason::Invalid(format!(
                    "imu {}: vrw {v:?} m/s/sqrt(s) must be positive",
                    c.index
                )));
            }
            for (what, v) in [
                ("rrw", c.rrw),
                ("std", c.std),
                ("bias_std_error", c.bias_std_error),
            ] {
                if let Some(v) = v.filter(|v| v.iter().any(|x| !(x.is_finite() && *x >= 0.0))) {
                    return Err(Reason::Invalid(format!(
                        "imu {}: {what} {v:?} must be finite and non-negative",
                        c.index
                    )));
                }
            }
            if let Some(n) = &c.noise {
                check_noise(n)
                    .map_err(|e| Reason::Invalid(format!("imu {}: noise{e}", c.index)))?;
            }
        }
        Ok(())
    }

    /// The file's text: a comment stating the units, the top-level values, then per IMU its
    /// values and its `[imu.noise]` tables with one inline table per axis (the layout of the
    /// module documentation). Every value is written by `toml`'s serializer.
    pub fn to_toml(&self) -> std::result::Result<String, Reason> {
        let ser = |e: toml::ser::Error| Reason::Invalid(e.to_string());
        let unit = self.gyro_unit;
        let angle = unit.angle_unit();
        let mut out = format!(
            "# mimu calibration. Units: rate_hz [Hz]; bias, bias_std_error and std [{unit}]; arw \
             [{unit}*sqrt(s)] = [{angle}/sqrt(s)]; rrw [{unit}/sqrt(s)];\n# rotation: sensor -> body \
             (w_body = rotation * w_sensor); position [m, body frame]; vrw [m/s/sqrt(s)]; \
             accel_bias [m/s^2, sensor frame].\n"
        );
        let head = Calibration {
            rate_hz: self.rate_hz,
            gyro_unit: self.gyro_unit,
            arw_method: self.arw_method.clone(),
            source: self.source.clone(),
            accel_method: self.accel_method.clone(),
            imu: Vec::new(),
        };
        out += &toml::to_string(&head).map_err(ser)?;
        for imu in &self.imu {
            out += "\n[[imu]]\n";
            let plain = ImuCalibration {
                noise: None,
                ..imu.clone()
            };
            out += &toml::to_string(&plain).map_err(ser)?;
            if let Some(n) = &imu.noise {
                out += &noise_toml(n).map_err(ser)?;
            }
        }
        Ok(out)
    }

    /// Writes the file ([`Calibration::to_toml`]).
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = self
            .to_toml()
            .map_err(|r| Error::content(path, Location::File, r))?;
        std::fs::write(path, text).map_err(|e| Error::io(path, e))
    }
}

/// One TOML value (an inline table for a struct), by `toml`'s serializer.
fn toml_value<T: serde::Serialize>(v: &T) -> std::result::Result<String, toml::ser::Error> {
    let mut s = String::new();
    v.serialize(toml::ser::ValueSerializer::new(&mut s))?;
    Ok(s)
}

/// The `[imu.noise]` tables of the IMU just opened by `[[imu]]`.
fn noise_toml(n: &ImuNoise) -> std::result::Result<String, toml::ser::Error> {
    let mut out = format!(
        "\n# noise terms of the static data: per axis the value, its interval [low, high] at the\n\
         # confidence level, the tau [s] it is best determined at; or why it is absent.\n\
         [imu.noise]\nmethod = {}\nconfidence = {}\nsegment_s = {}\n",
        toml_value(&n.method)?,
        toml_value(&n.confidence)?,
        toml_value(&n.segment_s)?
    );
    for (name, t) in n.terms() {
        out += &format!("\n[imu.noise.{name}]\nunit = {}\n", toml_value(&t.unit)?);
        for (axis, a) in ["x", "y", "z"].iter().zip(t.axes()) {
            out += &format!("{axis} = {}\n", toml_value(a)?);
        }
    }
    Ok(out)
}

/// Checks every term and axis of `n`; the error starts with the place (`.arw.z: ...`).
fn check_noise(n: &ImuNoise) -> std::result::Result<(), String> {
    if !(n.confidence > 0.0 && n.confidence < 1.0) {
        return Err(format!(".confidence = {} must be in (0, 1)", n.confidence));
    }
    if !(n.segment_s.is_finite() && n.segment_s > 0.0) {
        return Err(format!(".segment_s = {} s must be positive", n.segment_s));
    }
    for (name, t) in n.terms() {
        if t.unit.trim().is_empty() {
            return Err(format!(".{name}: no unit"));
        }
        for (axis, a) in ["x", "y", "z"].iter().zip(t.axes()) {
            a.check().map_err(|e| format!(".{name}.{axis}: {e}"))?;
        }
    }
    Ok(())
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

    /// What `mimu calibrate` wrote before the bias standard error and the noise tables.
    const OLD_WRITER: &str = r#"# mimu calibration. Units: rate_hz [Hz]; bias and std [rad/s]; arw [rad/s*sqrt(s)] = [rad/sqrt(s)]; rrw [rad/s/sqrt(s)];
# rotation: sensor -> body (w_body = rotation * w_sensor).
rate_hz = 104.0
gyro_unit = "rad/s"
arw_method = "overlapping Allan deviation (mimu-allan) at tau = 1 s (eq 25); rrw at tau = 3 s (eq 26) not available: static data shorter than about 36 s"
source = "talbot_ugv_run1_imu1.csv (208 static samples in 1 segment(s))"

[[imu]]
index = 1
bias = [0.0012, -0.0031, 0.0007]
arw = [0.0011, 0.0012, 0.0010]
rotation = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
std = [0.011, 0.012, 0.010]
samples = 208
name = "talbot_ugv_run1_imu2.csv (Kalibr imu2)"

[[imu]]
index = 0
bias = [0.0021, -0.0013, 0.0004]
arw = [0.0013, 0.0011, 0.0012]
std = [0.013, 0.011, 0.012]
samples = 208
"#;

    fn axis(v: f64) -> AxisTerm {
        AxisTerm::estimate(v, 0.9 * v, 1.1 * v, Some(0.5))
    }

    /// A calibration with every field set, absent axes, awkward strings and numbers.
    fn full() -> Calibration {
        let term = |unit: &str, v: f64| NoiseTerm {
            unit: unit.into(),
            x: axis(v),
            y: AxisTerm::estimate(v / 3.0, v / 7.0, v * 1e3, None),
            z: AxisTerm::absent("no \"flat\" floor: the log is too short (tau <= 1.8 s)"),
        };
        let imu = |index: usize| ImuCalibration {
            index,
            bias: [0.1 + index as f64, -0.2, 1e-17],
            arw: [0.0108, 0.0107, 0.1 + 0.2],
            rotation: (index == 1).then_some([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
            rrw: Some([1e-4, 2e-4, 3e-4]),
            std: Some([0.15, 0.16, 0.17]),
            samples: Some(120_000),
            name: Some(format!("imu{index} 'a' \"b\"")),
            bias_std_error: Some([2.1e-3, 1.9e-3, 2.0e-3 / 3.0]),
            position: (index != 2).then_some([0.012, -0.15 + 0.1 * index as f64, -1e-17]),
            vrw: Some([0.0090815, 6.4347e-3, 1.0 / 3.0]),
            accel_bias: (index == 0).then_some([0.05, -0.4, 1e-300]),
            noise: Some(ImuNoise {
                method: "weighted_fit".into(),
                confidence: 0.683,
                segment_s: 600.005,
                arw: term("deg/sqrt(s)", 0.0108),
                bias_instability: term("deg/s", 2.7e-3),
                rrw: term("deg/s/sqrt(s)", 1.23456789e-5),
                quantization: NoiseTerm {
                    unit: "deg".into(),
                    x: AxisTerm::absent("a"),
                    y: AxisTerm::absent("b"),
                    z: AxisTerm::absent("c"),
                },
                rate_ramp: term("deg/s^2", 7e-9),
            }),
        };
        Calibration {
            rate_hz: 200.0,
            gyro_unit: GyroUnit::DegPerS,
            arw_method: Some("overlapping Allan deviation at tau = 1 s".into()),
            source: Some("calib-static.csv (120000 static samples in 1 segment(s))".into()),
            accel_method: Some("Kalibr accelerometer_noise_density as the VRW".into()),
            imu: vec![imu(0), imu(1), imu(2)],
        }
    }

    #[test]
    fn round_trips_every_term_interval_and_reason_exactly() {
        let c = full();
        c.check().unwrap();
        let path =
            std::env::temp_dir().join(format!("mimu-calib-full-{}.toml", std::process::id()));
        c.write(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let back = Calibration::read(&path).unwrap();
        std::fs::remove_file(&path).ok();
        assert_eq!(back, c, "{text}");
        // one line per axis, no placeholders for the absent ones
        assert!(
            text.contains(
                "\n[imu.noise.arw]\nunit = \"deg/sqrt(s)\"\nx = { value = 0.0108, low = "
            ),
            "{text}"
        );
        assert!(text.contains("z = { reason = "), "{text}");
        assert!(!text.to_lowercase().contains("nan"), "{text}");
        // the plain serde form is a valid file too
        let plain = toml::to_string(&c).unwrap();
        assert_eq!(Calibration::parse(&plain, Path::new("p.toml")).unwrap(), c);
    }

    #[test]
    fn position_vrw_and_accel_bias_round_trip_and_are_optional() {
        let text = CONTRACT.to_string()
            + "position = [0.012, -0.15, -0.011]\nvrw = [0.009, 0.009, 0.0091]\n\
               accel_bias = [0.05, -0.4, 0.0]\n";
        let c = Calibration::parse(&text, Path::new("c.toml")).unwrap();
        assert_eq!(c.imu[0].position, Some([0.012, -0.15, -0.011]));
        assert_eq!(c.imu[0].vrw, Some([0.009, 0.009, 0.0091]));
        assert_eq!(c.imu[0].accel_bias, Some([0.05, -0.4, 0.0]));
        let written = c.to_toml().unwrap();
        assert!(
            written.contains("position = [0.012, -0.15, -0.011]")
                && written.contains("position [m, body frame]"),
            "{written}"
        );
        assert_eq!(
            Calibration::parse(&written, Path::new("w.toml")).unwrap(),
            c
        );
        // without them (older files): None, and nothing written
        let c = Calibration::parse(CONTRACT, Path::new("c.toml")).unwrap();
        assert_eq!(
            (c.imu[0].position, c.imu[0].vrw, c.imu[0].accel_bias),
            (None, None, None)
        );
        assert!(!c.to_toml().unwrap().contains("\nposition"));
        // bad values are refused, naming the field
        for (field, bad) in [
            ("position", "position = [0.1, nan, 0.0]"),
            ("vrw", "vrw = [0.009, 0.0, 0.009]"),
            ("accel_bias", "accel_bias = [inf, 0.0, 0.0]"),
        ] {
            let e = Calibration::parse(&format!("{CONTRACT}{bad}\n"), Path::new("b.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("imu 0: {field}")), "{e}");
        }
        let e = Calibration::parse(
            &format!("{CONTRACT}position = [0.1, 0.2]\n"),
            Path::new("b.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("b.toml:line 9"), "{e}");
    }

    #[test]
    fn files_without_the_new_fields_still_load() {
        let c = Calibration::parse(OLD_WRITER, Path::new("old.toml")).unwrap();
        assert_eq!(c.imu.len(), 2);
        assert_eq!(c.imu[0].index, 0);
        assert_eq!(c.imu[1].rotation_or_identity()[0][1], -1.0);
        assert!(
            c.imu
                .iter()
                .all(|i| i.noise.is_none() && i.bias_std_error.is_none())
        );
        let c = Calibration::parse(CONTRACT, Path::new("c.toml")).unwrap();
        assert_eq!(c.imu[0].noise, None);
    }

    #[test]
    fn check_rejects_bad_noise_terms_naming_the_place() {
        type Break = fn(&mut ImuNoise);
        let cases: [(Break, &str); 7] = [
            (
                |n| n.arw.y.low = Some(1.0),
                "noise.arw.y: needs low <= value <= high",
            ),
            (
                |n| n.rrw.x.reason = Some("why".into()),
                "noise.rrw.x: has both a value and a reason",
            ),
            (
                |n| n.rrw.z.reason = None,
                "noise.rrw.z: has no value and no reason",
            ),
            (
                |n| n.rate_ramp.z.reason = Some(" ".into()),
                "noise.rate_ramp.z: has no value and no reason",
            ),
            (
                |n| n.arw.x.high = None,
                "noise.arw.x: needs value, low and high together",
            ),
            (
                |n| n.bias_instability.x.value = Some(f64::NAN),
                "noise.bias_instability.x: value NaN",
            ),
            (
                |n| n.confidence = 1.0,
                "noise.confidence = 1 must be in (0, 1)",
            ),
        ];
        for (break_it, want) in cases {
            let mut c = full();
            break_it(c.imu[2].noise.as_mut().unwrap());
            let err = c.check().unwrap_err().to_string();
            assert!(
                err.contains(&format!("imu 2: {want}")),
                "{err} (want {want})"
            );
        }
        let mut c = full();
        c.imu[0].bias_std_error = Some([0.1, -1e-3, 0.1]);
        assert!(
            c.check()
                .unwrap_err()
                .to_string()
                .contains("bias_std_error")
        );
        // NaN is a TOML float; a file that writes one is refused on reading
        let text = full()
            .to_toml()
            .unwrap()
            .replacen("value = 0.0108", "value = nan", 1);
        let err = Calibration::parse(&text, Path::new("n.toml")).unwrap_err();
        assert!(err.to_string().contains("noise.arw.x"), "{err}");
        // and so is a misspelt key in a noise table
        let text = full()
            .to_toml()
            .unwrap()
            .replacen("tau_s = 0.5", "tau = 0.5", 1);
        assert!(Calibration::parse(&text, Path::new("n.toml")).is_err());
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
