//! Kalibr multi-IMU chain (`imu-chain` yaml): per IMU the transform `T_i_b` (IMU from body) and the
//! noise densities.
//!
//! `T_i_b` maps body coordinates to IMU coordinates: `w_imu = C_i_b w_body` with `C_i_b` its upper
//! left 3x3 block, so the rotation sensor -> body of the calibration file is `C_i_b^T`.
//! Kalibr's `gyroscope_noise_density` is the continuous-time white-noise density in
//! rad/s/sqrt(Hz) (= rad/sqrt(s), the ARW); `gyroscope_random_walk` is in rad/s^2/sqrt(Hz).
use std::path::Path;

use crate::error::{Error, Location, Reason, Result};
use crate::yaml;

/// One IMU of a Kalibr chain.
#[derive(Debug, Clone, PartialEq)]
pub struct KalibrImu {
    /// Its key in the file (`imu0`, `imu1`, ...).
    pub name: String,
    /// IMU-from-body transform (4x4, rows).
    pub t_i_b: [[f64; 4]; 4],
    /// ROS topic, if given.
    pub rostopic: Option<String>,
    /// White gyro noise density [rad/s/sqrt(Hz)].
    pub gyroscope_noise_density: Option<f64>,
    /// Gyro bias random walk [rad/s^2/sqrt(Hz)].
    pub gyroscope_random_walk: Option<f64>,
    /// White accelerometer noise density [m/s^2/sqrt(Hz)] (= VRW in m/s/sqrt(s)).
    pub accelerometer_noise_density: Option<f64>,
    /// Update rate \[Hz\].
    pub update_rate_hz: Option<f64>,
    /// Time offset to the reference IMU \[s\].
    pub time_offset_s: Option<f64>,
}

impl KalibrImu {
    /// The rotation sensor -> body, `C_i_b^T`.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::kalibr::KalibrImu;
    /// let imu = KalibrImu { name: "imu1".into(),
    ///     t_i_b: [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]],
    ///     rostopic: None, gyroscope_noise_density: None, gyroscope_random_walk: None,
    ///     accelerometer_noise_density: None,
    ///     update_rate_hz: None, time_offset_s: None };
    /// // C_i_b maps body x to IMU y; so sensor y is body x.
    /// let r = imu.rotation_sensor_to_body();
    /// assert_eq!(r[0], [0.0, 1.0, 0.0]);
    /// ```
    pub fn rotation_sensor_to_body(&self) -> [[f64; 3]; 3] {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = self.t_i_b[j][i];
            }
        }
        r
    }
}

/// A Kalibr chain: the IMUs in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct KalibrChain {
    /// The IMUs.
    pub imus: Vec<KalibrImu>,
}

impl KalibrChain {
    /// Reads a chain file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses chain text (`path` is for messages).
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let doc = yaml::parse(text)
            .map_err(|e| Error::content(path, Location::Line(e.line), Reason::Invalid(e.reason)))?;
        let bad = |reason: String| Error::content(path, Location::File, Reason::Invalid(reason));
        let yaml::Node::Map(entries) = doc else {
            return Err(bad("the chain is not a mapping of IMUs".into()));
        };
        let mut imus = Vec::new();
        for (name, node) in entries {
            let Some(t) = node.get("T_i_b") else {
                continue;
            };
            let m = t
                .as_matrix()
                .ok_or_else(|| bad(format!("{name}.T_i_b is not a matrix of numbers")))?;
            if m.len() != 4 || m.iter().any(|row| row.len() != 4) {
                return Err(bad(format!("{name}.T_i_b must be 4x4")));
            }
            let mut t_i_b = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    t_i_b[i][j] = m[i][j];
                }
            }
            let num = |key: &str| node.get(key).and_then(yaml::Node::as_f64);
            imus.push(KalibrImu {
                t_i_b,
                rostopic: node
                    .get("rostopic")
                    .and_then(yaml::Node::as_str)
                    .map(str::to_string),
                gyroscope_noise_density: num("gyroscope_noise_density"),
                gyroscope_random_walk: num("gyroscope_random_walk"),
                accelerometer_noise_density: num("accelerometer_noise_density"),
                update_rate_hz: num("update_rate"),
                time_offset_s: num("time_offset"),
                name,
            });
        }
        if imus.is_empty() {
            return Err(bad("no IMU with a T_i_b in the chain".into()));
        }
        Ok(KalibrChain { imus })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo_chain() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/multi-imu-5-robot/kalibr_imu_chain_000-imu.yaml")
    }

    #[test]
    fn reads_the_real_chain() {
        let path = repo_chain();
        let chain = KalibrChain::read(&path).unwrap();
        assert_eq!(chain.imus.len(), 6);
        let imu1 = &chain.imus[1];
        assert_eq!(imu1.name, "imu1");
        assert_eq!(imu1.rostopic.as_deref(), Some("/imu_chatter_B1"));
        assert_eq!(imu1.t_i_b[0][0], 0.9999954571804308);
        assert_eq!(imu1.t_i_b[2][1], -0.9964795725883446);
        assert_eq!(imu1.gyroscope_noise_density, Some(0.00045426));
        assert_eq!(imu1.accelerometer_noise_density, Some(0.0090815));
        assert_eq!(chain.imus[2].time_offset_s, Some(0.0008125000000000001));
        // The rotation is orthonormal.
        let r = imu1.rotation_sensor_to_body();
        for i in 0..3 {
            let norm: f64 = (0..3).map(|k| r[i][k] * r[i][k]).sum();
            assert!((norm - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn reports_a_bad_matrix() {
        let err = KalibrChain::parse("imu0:\n  T_i_b:\n  - [1.0, 0.0]\n", Path::new("c.yaml"))
            .unwrap_err();
        assert!(err.to_string().contains("4x4"), "{err}");
    }
}
