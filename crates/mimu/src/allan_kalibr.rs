//! Kalibr `imu.yaml` noise models from `mimu allan`'s fits: one file per IMU, or Kalibr's chain
//! layout (`imu0:`, `imu1:`, ... in one file), to be written all or none ([`crate::paths::Staged`]).
//!
//! The channels are grouped into IMUs by name: `imu0.gx`, `imu0_ax` and `/imu/data_gz` belong to
//! the IMU before the axis suffix (`gx gy gz ax ay az`); a bare `gx` to `imu0`. Per IMU and
//! sensor kind (gyroscope by a rate unit, accelerometer by m/s^2 or g):
//!
//! - `*_noise_density` = the largest fitted white-noise term over the axes, `N` (ARW or VRW, the
//!   OADEV at tau = 1 s, eq 25), in rad/s/sqrt(Hz) or m/s^2/sqrt(Hz) (Kalibr's continuous-time
//!   density equals N in rad/sqrt(s));
//! - `*_random_walk` = the largest random-walk term `K` (eq 26: `sigma(tau) = K sqrt(tau / 3)`),
//!   from the weighted fit; where it has none, the paper's +1/2 slope line; where neither sees a
//!   +1/2 slope, the upper bound the curve sets, `K <= min_tau ci_high(tau) sqrt(3 / tau)`
//!   (random walk only adds to the Allan variance). The file says which, per channel, in a
//!   comment;
//! - a channel with no white-noise term is left out and named in a comment; an IMU whose
//!   gyroscope channels all lack one is an error (Kalibr needs it); an IMU with no
//!   accelerometer channel gets no accelerometer entries, and the file says so.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mimu_allan::fit::Term;

use crate::allan_channels::imu_of;
use crate::allan_report::{ChannelResult, Kind, kind_of};
use crate::error::{Result, fail};

/// Where the models go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KalibrLayout {
    /// One `imu.yaml` per IMU: the path itself for one IMU, `STEM-NAME.EXT` beside it for several.
    Files,
    /// One file in Kalibr's chain layout, `imu0:`, `imu1:`, ... (no `T_i_b`: the noise only).
    Chain,
}

/// One sensor kind of one IMU: per channel `(name, N, K, where K comes from)` in Kalibr's units,
/// and the channels left out with the reason.
#[derive(Debug, Default)]
struct Sensor {
    used: Vec<(String, f64, f64, String)>,
    left_out: Vec<String>,
}

/// The channels of one IMU.
#[derive(Debug)]
struct Imu {
    name: String,
    /// The rate its first channel was analysed at \[Hz\] (its `update_rate`).
    rate_hz: f64,
    /// Channels analysed at another rate, with theirs.
    other_rates: Vec<(String, f64)>,
    gyro: Sensor,
    accel: Sensor,
}

/// The random walk `K` of a channel in its unit, and where it comes from.
fn random_walk(r: &ChannelResult) -> Option<(f64, String)> {
    let valued = |t: &Option<&Term>| t.and_then(|t| t.value.filter(|v| v.is_finite() && *v > 0.0));
    if let Some(k) = valued(&r.fit.as_ref().map(|f| &f.rrw)) {
        return Some((k, "weighted fit".into()));
    }
    if let Some(k) = valued(&r.slope.as_ref().map(|f| &f.rrw)) {
        return Some((k, "the +1/2 slope line (the weighted fit has none)".into()));
    }
    let curve = r.analysis.curve(mimu_allan::Deviation::Oadev)?;
    let (k, tau) = curve
        .points
        .iter()
        .filter(|p| p.n >= 2 && p.ci_high.is_finite() && p.ci_high > 0.0)
        .map(|p| (p.ci_high * (3.0 / p.tau_s).sqrt(), p.tau_s))
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    Some((
        k,
        format!(
            "an upper bound: no +1/2 slope visible, the curve's upper {:.1} % bound at tau = {tau:.3} s allows no more",
            100.0 * crate::allan::Options::default().confidence
        ),
    ))
}

/// The channels grouped into IMUs, in order of first appearance.
fn group(results: &[ChannelResult]) -> Vec<Imu> {
    let mut imus: Vec<Imu> = Vec::new();
    for r in results {
        let (kind, k) = match kind_of(&r.unit) {
            Kind::Gyro(k) => (0, k),
            Kind::Accel(k) => (1, k),
            Kind::Other => continue,
        };
        let name = imu_of(&r.name);
        let rate_hz = r.analysis.rate_hz;
        let at = match imus.iter().position(|i| i.name == name) {
            Some(at) => {
                let imu = &mut imus[at];
                if (rate_hz - imu.rate_hz).abs() > 1e-9 * imu.rate_hz.abs() {
                    imu.other_rates.push((r.name.clone(), rate_hz));
                }
                at
            }
            None => {
                imus.push(Imu {
                    name,
                    rate_hz,
                    other_rates: Vec::new(),
                    gyro: Sensor::default(),
                    accel: Sensor::default(),
                });
                imus.len() - 1
            }
        };
        let sensor = if kind == 0 {
            &mut imus[at].gyro
        } else {
            &mut imus[at].accel
        };
        let n = r
            .fit
            .as_ref()
            .and_then(|f| f.arw.value)
            .filter(|v| v.is_finite() && *v > 0.0);
        match (n, random_walk(r)) {
            (Some(n), Some((kk, from))) => sensor.used.push((r.name.clone(), n * k, kk * k, from)),
            (None, _) => sensor.left_out.push(format!(
                "{}: no white-noise term ({})",
                r.name,
                r.fit
                    .as_ref()
                    .and_then(|f| f.arw.reason.clone())
                    .unwrap_or_else(|| "no OADEV fit".into())
            )),
            (Some(_), None) => sensor.left_out.push(format!(
                "{}: no OADEV curve to bound the random walk",
                r.name
            )),
        }
    }
    imus
}

/// The yaml lines of one IMU (indented by `indent`), with its comments.
fn imu_text(imu: &Imu, index: usize, indent: &str) -> Result<String> {
    let mut y = String::new();
    if imu.gyro.used.is_empty() {
        fail!(
            "--kalibr: IMU {}: no gyroscope channel with a white-noise term ({}); a Kalibr model needs a static log",
            imu.name,
            if imu.gyro.left_out.is_empty() {
                "no gyroscope channel".to_string()
            } else {
                imu.gyro.left_out.join("; ")
            }
        );
    }
    for (kind, s, u_n, u_k) in [
        ("gyroscope", &imu.gyro, "rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)"),
        (
            "accelerometer",
            &imu.accel,
            "m/s^2/sqrt(Hz)",
            "m/s^3/sqrt(Hz)",
        ),
    ] {
        for (name, n, k, from) in &s.used {
            let _ = writeln!(
                y,
                "{indent}#   {name}: {kind}_noise_density {n:.6e} {u_n}, {kind}_random_walk {k:.6e} {u_k} ({from})"
            );
        }
        for why in &s.left_out {
            let _ = writeln!(y, "{indent}#   left out, {why}");
        }
        if s.used.is_empty() {
            let _ = writeln!(
                y,
                "{indent}# no {kind} channel with a noise term in the log: {kind}_noise_density and {kind}_random_walk left out (Kalibr needs them)"
            );
            continue;
        }
        let largest = |pick: fn(&(String, f64, f64, String)) -> f64| {
            s.used
                .iter()
                .max_by(|a, b| pick(a).total_cmp(&pick(b)))
                .map(|e| (pick(e), e))
        };
        if let (Some((n, from_n)), Some((k, from_k))) = (largest(|e| e.1), largest(|e| e.2)) {
            let _ = writeln!(
                y,
                "{indent}{kind}_noise_density: {n:.6e}  # {u_n}, of {}",
                from_n.0
            );
            let _ = writeln!(
                y,
                "{indent}{kind}_random_walk: {k:.6e}  # {u_k}, of {}: {}",
                from_k.0, from_k.3
            );
        }
    }
    let topic = if imu.name.starts_with('/') {
        imu.name.clone()
    } else {
        format!("/imu{index}")
    };
    let _ = writeln!(y, "{indent}rostopic: {topic}");
    for (name, rate_hz) in &imu.other_rates {
        let _ = writeln!(
            y,
            "{indent}# {name} was analysed at {rate_hz} Hz, not the update_rate below"
        );
    }
    let _ = writeln!(y, "{indent}update_rate: {}  # Hz", imu.rate_hz);
    Ok(y)
}

/// The files to write: `(path, text)` for `layout` at `path`, the header naming `input`; each
/// IMU's `update_rate` is the rate its channels were analysed at. Nothing is written; an IMU
/// that cannot be modelled is an error for the whole set.
pub fn kalibr_files(
    results: &[ChannelResult],
    input: &Path,
    path: &Path,
    layout: KalibrLayout,
) -> Result<Vec<(PathBuf, String)>> {
    let imus = group(results);
    if imus.is_empty() {
        fail!(
            "--kalibr needs gyro (deg/s, rad/s) or accelerometer (m/s^2, g) channels from rate data with oadev"
        );
    }
    let header = format!(
        "# Kalibr IMU noise model, written by `mimu allan` from {}\n\
         # Continuous-time values (Kalibr's convention), the largest over the axes;\n\
         # the discrete per-sample sigmas are density*sqrt(rate) and random_walk/sqrt(rate).\n\
         # Kalibr recommends inflating these for real, non-static data.\n",
        input.display()
    );
    match layout {
        KalibrLayout::Chain => {
            let mut y = header;
            for (i, imu) in imus.iter().enumerate() {
                let _ = writeln!(y, "imu{i}:\n  # channels of {}", imu.name);
                y += &imu_text(imu, i, "  ")?;
            }
            Ok(vec![(path.to_path_buf(), y)])
        }
        KalibrLayout::Files if imus.len() == 1 => {
            let y = header + &imu_text(&imus[0], 0, "")?;
            Ok(vec![(path.to_path_buf(), y)])
        }
        KalibrLayout::Files => imus
            .iter()
            .enumerate()
            .map(|(i, imu)| {
                let y = format!("{header}# channels of {}\n", imu.name) + &imu_text(imu, i, "")?;
                Ok((per_imu_path(path, &imu.name), y))
            })
            .collect(),
    }
}

/// `dir/STEM-NAME.EXT` for IMU `name` beside `path` (`/` and spaces in the name become `_`).
///
/// # Examples
/// ```
/// use std::path::Path;
/// let p = mimu::allan_kalibr::per_imu_path(Path::new("out/imu.yaml"), "/imu/data");
/// assert_eq!(p, Path::new("out/imu-imu_data.yaml"));
/// ```
pub fn per_imu_path(path: &Path, name: &str) -> PathBuf {
    let clean: String = name
        .trim_start_matches('/')
        .chars()
        .map(|c| {
            if c == '/' || c.is_whitespace() {
                '_'
            } else {
                c
            }
        })
        .collect();
    let stem = path
        .file_stem()
        .map_or("imu".into(), |s| s.to_string_lossy().into_owned());
    let name = match path.extension() {
        Some(e) => format!("{stem}-{clean}.{}", e.to_string_lossy()),
        None => format!("{stem}-{clean}"),
    };
    path.with_file_name(name)
}
