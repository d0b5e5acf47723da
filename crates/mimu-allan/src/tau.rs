//! Tau grids and the rounding of tau to an integer averaging factor m.
//!
//! A requested tau becomes `m = round(tau * rate_hz)` (half away from zero), and the tau reported
//! is `m / rate_hz`, the one actually used. Requests that round to the same m are kept once.
//! Automatic grids (octave, decade, per-decade) stop at Stable32's `m <= np / stop_ratio`
//! ([`Deviation::stop_ratio`]); `all` runs m = 1 ..= N/2. Every kept m gives at least two terms.
use crate::dev::Deviation;

/// Which averaging factors to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub enum TauGrid {
    /// m = 1, 2, 4, 8, ...
    Octave,
    /// m = 1, 2, 4, 10, 20, 40, 100, ... (Stable32's decade grid).
    Decade,
    /// m = 1, 2, 3, ..., N/2.
    All,
    /// K log-spaced points per decade, m = round(10^(j/K)), duplicates dropped.
    PerDecade(u32),
    /// Explicit taus in seconds.
    Explicit(Vec<f64>),
}

impl Default for TauGrid {
    /// The command's default: 20 log-spaced points per decade.
    fn default() -> Self {
        TauGrid::PerDecade(20)
    }
}

impl TauGrid {
    /// The grid as [`TauGrid::parse`] reads it (and `mimu allan --taus` takes it): `octave`,
    /// `decade`, `all`, `per-decade:K`, or the taus in seconds joined by commas.
    ///
    /// # Examples
    /// ```
    /// use mimu_allan::TauGrid;
    /// for g in ["octave", "per-decade:20", "0.01,0.5,10"] {
    ///     assert_eq!(TauGrid::parse(g).unwrap().name(), g);
    /// }
    /// ```
    pub fn name(&self) -> String {
        match self {
            TauGrid::Octave => "octave".into(),
            TauGrid::Decade => "decade".into(),
            TauGrid::All => "all".into(),
            TauGrid::PerDecade(k) => format!("per-decade:{k}"),
            TauGrid::Explicit(t) => t
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(","),
        }
    }

    /// Parses `octave`, `decade`, `all`, `per-decade:K` or a comma-separated list of taus in seconds.
    pub fn parse(s: &str) -> Option<TauGrid> {
        let s = s.trim();
        match s {
            "octave" => return Some(TauGrid::Octave),
            "decade" => return Some(TauGrid::Decade),
            "all" => return Some(TauGrid::All),
            _ => {}
        }
        if let Some(k) = s.strip_prefix("per-decade:") {
            return k
                .trim()
                .parse()
                .ok()
                .filter(|&k| k > 0)
                .map(TauGrid::PerDecade);
        }
        let taus: Option<Vec<f64>> = s.split(',').map(|t| t.trim().parse::<f64>().ok()).collect();
        taus.filter(|t| !t.is_empty() && t.iter().all(|v| v.is_finite() && *v > 0.0))
            .map(TauGrid::Explicit)
    }
}

/// A requested tau that was not computed, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DroppedTau {
    /// The tau asked for, in seconds.
    pub tau_s: f64,
    /// The averaging factor it rounds to.
    pub m: u64,
    /// The deviation it was dropped for.
    pub deviation: Deviation,
    /// Why.
    pub reason: String,
}

/// Resolves the grid into sorted, distinct averaging factors for `dev` over `np` phase points,
/// with the explicit taus that could not be used.
///
/// # Examples
/// ```
/// use mimu_allan::{TauGrid, Deviation, resolve_taus};
/// let (ms, dropped) = resolve_taus(&TauGrid::Octave, Deviation::Oadev, 1001, 1.0);
/// assert_eq!(ms, vec![1, 2, 4, 8, 16, 32, 64, 128]);
/// assert!(dropped.is_empty());
/// let (ms, dropped) = resolve_taus(&TauGrid::Explicit(vec![0.014, 0.01, 9.0]), Deviation::Oadev, 1001, 100.0);
/// assert_eq!(ms, vec![1]);              // 0.014 s and 0.01 s both give m = 1
/// assert_eq!(dropped[0].m, 900);        // 9 s needs 1802 points
/// ```
pub fn resolve_taus(
    grid: &TauGrid,
    dev: Deviation,
    np: u64,
    rate_hz: f64,
) -> (Vec<u64>, Vec<DroppedTau>) {
    let stop = (np / dev.stop_ratio()).max(1);
    let ok = |m: u64| dev.terms(np, m) >= 2;
    let mut dropped = Vec::new();
    let mut ms: Vec<u64> = match grid {
        TauGrid::Octave => (0..63)
            .map(|k| 1u64 << k)
            .take_while(|&m| m <= stop)
            .collect(),
        TauGrid::Decade => {
            let mut v = Vec::new();
            let mut p = 1u64;
            'outer: loop {
                for f in [1, 2, 4] {
                    let m = f * p;
                    if m > stop {
                        break 'outer;
                    }
                    v.push(m);
                }
                p *= 10;
            }
            v
        }
        TauGrid::All => (1..=(np.saturating_sub(1) / 2).max(1)).collect(),
        TauGrid::PerDecade(k) => {
            let mut v = Vec::new();
            for j in 0.. {
                let m = 10f64.powf(j as f64 / *k as f64).round() as u64;
                if m > stop {
                    break;
                }
                v.push(m);
            }
            v
        }
        TauGrid::Explicit(taus) => {
            let mut v = Vec::new();
            for &t in taus {
                let m = (t * rate_hz).round();
                if m < 1.0 {
                    dropped.push(DroppedTau {
                        tau_s: t,
                        m: 0,
                        deviation: dev,
                        reason: format!("shorter than one sample (tau0 = {} s)", 1.0 / rate_hz),
                    });
                    continue;
                }
                let m = m as u64;
                if !ok(m) {
                    let need = dev.min_points(m);
                    dropped.push(DroppedTau {
                        tau_s: t,
                        m,
                        deviation: dev,
                        reason: format!(
                            "log too short: {} at m = {m} needs at least {need} phase points for 2 terms, the log has {np}",
                            dev.name()
                        ),
                    });
                    continue;
                }
                v.push(m);
            }
            v
        }
    };
    ms.sort_unstable();
    ms.dedup();
    ms.retain(|&m| ok(m));
    (ms, dropped)
}
