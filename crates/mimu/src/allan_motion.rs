//! Whether the IMUs `mimu allan` analyses were at rest.
//!
//! An Allan deviation describes a sensor's noise only when the input is the noise: a log that
//! moves adds the motion's own variance at every tau its changes span, and the fitted terms
//! then look plausible and are wrong (a driving robot's gyroscope reads an "RRW" a hundred
//! times the sensor's). The channels are grouped into IMUs by name
//! ([`crate::allan_channels::imu_of`]); every IMU with all three gyroscope axes (deg/s or
//! rad/s), and its three accelerometer axes where the log has them, goes through the
//! moving-variance test of [`crate::static_detect`] (windows of 1 s, variance at most 3 times
//! the white noise of every axis). A window that fails it is motion (or a shock); more than 1 %
//! of them (and 2) make the IMU moving, and the report names how many and the stretches at rest, so the user can record again or calibrate with
//! `mimu calibrate`, which keeps only the stretches at rest. Phase data and channels that are
//! not an IMU's (a clock's frequency, a single column) are not tested.
//!
//! # Examples
//! ```
//! use mimu::allan_motion::check;
//! use mimu_allan::DataKind;
//! use mimu_allan::input::Channel;
//! // 20 s at 100 Hz: white noise, then a 0.5 Hz turn about z from 10 s on
//! let mut x = 3u64;
//! let mut noise = || {
//!     x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
//! };
//! let channels: Vec<_> = ["gx", "gy", "gz"].iter().enumerate().map(|(a, name)| {
//!     let samples = (0..2000).map(|k| {
//!         let t = k as f64 / 100.0;
//!         let turn = if a == 2 && t >= 10.0 { (std::f64::consts::PI * t).sin() } else { 0.0 };
//!         turn + noise()
//!     }).collect();
//!     let ch = Channel { name: name.to_string(), unit: None, assumed_unit: None, samples };
//!     (ch, "rad/s".to_string(), 100.0)
//! }).collect();
//! let found = check(&channels, DataKind::Rate);
//! assert_eq!(found.len(), 1);
//! assert_eq!((found[0].windows, found[0].moving_windows()), (20, 10));
//! assert!(found[0].moving());
//! ```
use serde_json::{Value, json};

use mimu_allan::DataKind;

use crate::allan_channels::{UnitChannel, axis_of, imu_of};
use crate::allan_report::{Kind, kind_of};
use crate::static_detect::{StaticOptions, describe_s, detect_static, moves};

/// What the test found for one IMU.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuMotion {
    /// The IMU's name (the channel names before the axis).
    pub imu: String,
    /// Whether its accelerometer axes were tested too.
    pub with_accel: bool,
    /// Window length \[s\].
    pub window_s: f64,
    /// Windows tested.
    pub windows: usize,
    /// Windows at rest.
    pub static_windows: usize,
    /// The stretches at rest, `(start, end)` \[s\] from the IMU's first sample.
    pub at_rest_s: Vec<(f64, f64)>,
}

impl ImuMotion {
    /// Windows not at rest.
    pub fn moving_windows(&self) -> usize {
        self.windows - self.static_windows
    }

    /// Whether the IMU counts as moving ([`crate::static_detect::moves`]).
    pub fn moving(&self) -> bool {
        moves(self.moving_windows(), self.windows)
    }

    /// One sentence on a moving IMU for a user: what was found and what it means.
    pub fn sentence(&self) -> String {
        let rest = if self.at_rest_s.is_empty() {
            format!(
                "no stretch of {} s at rest",
                StaticOptions::default().min_segment_s
            )
        } else {
            format!("at rest: {}", describe_s(&self.at_rest_s))
        };
        format!(
            "IMU {} moves: {} of {} windows of {:.2} s are not at rest (their variance exceeds {} \
             times the white noise of a gyroscope{} axis; {rest}); its deviations and noise \
             terms describe the motion as well as the sensor's noise. Analyse a log recorded at \
             rest, or calibrate with `mimu calibrate`, which keeps only the stretches at rest",
            self.imu,
            self.moving_windows(),
            self.windows,
            self.window_s,
            StaticOptions::default().variance_ratio,
            if self.with_accel {
                " or accelerometer"
            } else {
                ""
            }
        )
    }
}

/// The three axes `x y z` of one sensor kind of one IMU, as samples `[x, y, z]`, if all three
/// are present with one length.
fn triple(channels: &[&UnitChannel]) -> Option<(Vec<[f64; 3]>, f64)> {
    let axis = |a: char| {
        channels
            .iter()
            .find(|(c, _, _)| axis_of(&c.name) == Some(a))
    };
    let (x, y, z) = (axis('x')?, axis('y')?, axis('z')?);
    let n = x.0.samples.len();
    if y.0.samples.len() != n || z.0.samples.len() != n || x.2 != y.2 || x.2 != z.2 {
        return None;
    }
    let rows = (0..n)
        .map(|k| [x.0.samples[k], y.0.samples[k], z.0.samples[k]])
        .collect();
    Some((rows, x.2))
}

/// Tests every IMU of `channels` (see the module documentation); IMUs too short for one
/// window, and every channel of phase data, are left out.
pub fn check(channels: &[UnitChannel], data: DataKind) -> Vec<ImuMotion> {
    if data != DataKind::Rate {
        return Vec::new();
    }
    let mut names: Vec<String> = Vec::new();
    for (c, unit, _) in channels {
        let name = imu_of(&c.name);
        if !matches!(kind_of(unit), Kind::Other) && !names.contains(&name) {
            names.push(name);
        }
    }
    let options = StaticOptions::default();
    let mut out = Vec::new();
    for name in names {
        let of = |want_gyro: bool| -> Vec<&UnitChannel> {
            channels
                .iter()
                .filter(|(c, unit, _)| {
                    imu_of(&c.name) == name
                        && match kind_of(unit) {
                            Kind::Gyro(_) => want_gyro,
                            Kind::Accel(_) => !want_gyro,
                            Kind::Other => false,
                        }
                })
                .collect()
        };
        let Some((gyro, rate_hz)) = triple(&of(true)) else {
            continue;
        };
        let accel = triple(&of(false)).filter(|(a, r)| a.len() == gyro.len() && *r == rate_hz);
        let mut sensors: Vec<&[[f64; 3]]> = vec![&gyro];
        if let Some((a, _)) = &accel {
            sensors.push(a);
        }
        let Ok(found) = detect_static(&sensors, rate_hz, None, &options) else {
            continue;
        };
        if found.windows() == 0 {
            continue;
        }
        out.push(ImuMotion {
            imu: name,
            with_accel: accel.is_some(),
            window_s: found.window as f64 / rate_hz,
            windows: found.windows(),
            static_windows: found.static_windows(),
            at_rest_s: found
                .segments
                .iter()
                .map(|s| (s.start as f64 / rate_hz, s.end as f64 / rate_hz))
                .collect(),
        });
    }
    out
}

/// The findings as the JSON document's `motion` array.
pub fn to_json(found: &[ImuMotion]) -> Value {
    Value::Array(
        found
            .iter()
            .map(|m| {
                json!({
                    "imu": m.imu,
                    "tested": if m.with_accel { "gyroscope and accelerometer" } else { "gyroscope" },
                    "window_s": m.window_s,
                    "windows": m.windows,
                    "windows_at_rest": m.static_windows,
                    "at_rest_s": m.at_rest_s.iter().map(|(a, b)| [*a, *b]).collect::<Vec<_>>(),
                    "moving": m.moving(),
                })
            })
            .collect(),
    )
}
