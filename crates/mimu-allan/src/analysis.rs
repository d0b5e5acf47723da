//! One channel's analysis: deviations on a tau grid with noise type, edf and confidence bounds.
use serde::Serialize;

use crate::AllanError;
use crate::dev::{Deviation, deviations_at_threads};
use crate::edf::{DEFAULT_CONFIDENCE, chi2_bounds, edf};
use crate::noise_id::{Identifier, NoiseIdMethod};
use crate::phase::Phase;
use crate::tau::{TauGrid, resolve_taus};

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Deviations, in output order.
    pub deviations: Vec<Deviation>,
    /// The tau grid.
    pub taus: TauGrid,
    /// Confidence level of the bounds (Stable32's default 0.683).
    pub confidence: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            deviations: vec![Deviation::Oadev],
            taus: TauGrid::default(),
            confidence: DEFAULT_CONFIDENCE,
        }
    }
}

/// One deviation at one tau.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// Averaging factor, tau = m tau0.
    pub m: u64,
    /// tau in seconds (m / rate).
    pub tau_s: f64,
    /// The deviation (unit of the rate data; TDEV in the phase unit).
    pub dev: f64,
    /// Number of terms in the sum (Stable32's "#").
    pub n: u64,
    /// Lower confidence bound.
    pub ci_low: f64,
    /// Upper confidence bound.
    pub ci_high: f64,
    /// Identified power-law noise exponent alpha of S_y(f) ~ f^alpha, the same for every
    /// deviation kind at this tau ([`crate::noise_id::Identifier`]); the edf takes it clamped to
    /// the kind's range (alpha >= -2 for the Allan kinds, >= -4 for the Hadamard kinds).
    pub alpha: i32,
    /// Equivalent degrees of freedom used for the bounds.
    pub edf: f64,
    /// How alpha was identified.
    pub noise_id: NoiseIdMethod,
}

/// All points of one deviation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// Which deviation.
    pub deviation: Deviation,
    /// Points in increasing tau.
    pub points: Vec<Point>,
}

/// The result for one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Number of phase points (samples + 1 for rate input).
    pub phase_points: u64,
    /// One curve per requested deviation.
    pub curves: Vec<Curve>,
}

impl Curve {
    /// The deviation at `tau_s` on the power law through the long end of the curve: the line
    /// `ln sigma = a + mu ln(tau / tau_L)` fitted by least squares weighted by each point's edf
    /// to the points with `tau >= tau_L / 10` (the last decade; `tau_L` the longest tau),
    /// its slope `mu` clamped to `[mu_min, mu_max]`; so `sigma(tau) = e^a (tau / tau_L)^mu`.
    /// Beyond `tau_L` this extrapolates the curve with the slope its longest taus show (-1/2 for
    /// white rate noise, 0 for a flicker floor, +1/2 for rate random walk). `None` without two
    /// usable points.
    ///
    /// # Examples
    /// ```
    /// use mimu_allan::{analysis::{Curve, Point}, noise_id::NoiseIdMethod, Deviation};
    /// // an exact white-noise curve: sigma = 0.01 / sqrt(tau), up to tau = 25 s
    /// let points = (0..30).map(|j| {
    ///     let t = 25.0 * 10f64.powf(-0.1 * j as f64);
    ///     Point { m: j + 1, tau_s: t, dev: 0.01 / t.sqrt(), n: 100, ci_low: 0.0, ci_high: 1.0,
    ///             alpha: 0, edf: 10.0 + j as f64, noise_id: NoiseIdMethod::Lag1Acf }
    /// }).rev().collect();
    /// let curve = Curve { deviation: Deviation::Totdev, points };
    /// let at_100 = curve.power_law_at(100.0, -0.5, 0.5).unwrap();
    /// assert!((at_100 / 0.001 - 1.0).abs() < 1e-12);
    /// // a flat-floor assumption instead: the value at the longest tau
    /// let flat = curve.power_law_at(100.0, 0.0, 0.5).unwrap();
    /// assert!(flat > 0.001);
    /// ```
    pub fn power_law_at(&self, tau_s: f64, mu_min: f64, mu_max: f64) -> Option<f64> {
        let usable = |p: &&Point| p.dev > 0.0 && p.dev.is_finite() && p.edf > 0.0;
        let tau_l = self
            .points
            .iter()
            .filter(usable)
            .map(|p| p.tau_s)
            .fold(0.0, f64::max);
        let (mut w, mut x, mut y, mut xx, mut xy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut count = 0;
        for p in self
            .points
            .iter()
            .filter(usable)
            .filter(|p| p.tau_s >= tau_l / 10.0)
        {
            let (lx, ly) = ((p.tau_s / tau_l).ln(), p.dev.ln());
            w += p.edf;
            x += p.edf * lx;
            y += p.edf * ly;
            xx += p.edf * lx * lx;
            xy += p.edf * lx * ly;
            count += 1;
        }
        let det = w * xx - x * x;
        if count < 2 || det.is_nan() || det <= 0.0 {
            return None;
        }
        let mu = ((w * xy - x * y) / det).clamp(mu_min, mu_max);
        let a = (y - mu * x) / w;
        Some((a + mu * (tau_s / tau_l).ln()).exp())
    }
}

impl Analysis {
    /// The curve of one deviation, if computed.
    pub fn curve(&self, d: Deviation) -> Option<&Curve> {
        self.curves.iter().find(|c| c.deviation == d)
    }
}

/// Computes every requested deviation of `phase` on the grid, with noise identification,
/// Greenhall edf and chi-squared bounds per point, on one thread ([`analyze_threads`] for
/// more). Memory use is the input plus the result: each tau is one pass over the phase array.
///
/// Fails when an explicit tau cannot be computed (naming each and why), when no tau fits in
/// the log, or when the confidence is not in (0, 1).
///
/// # Examples
/// ```
/// use mimu_allan::{analyze, Options, Phase, TauGrid, Deviation};
/// let y: Vec<f64> = (0..2000).map(|i| ((i * 7919) % 211) as f64 / 211.0 - 0.5).collect();
/// let phase = Phase::from_rate(y, 100.0).unwrap();
/// let opts = Options { deviations: vec![Deviation::Oadev], taus: TauGrid::Octave, confidence: 0.683 };
/// let a = analyze(&phase, &opts).unwrap();
/// let p = a.curves[0].points[0];
/// assert_eq!((p.m, p.n), (1, 1999));
/// assert!(p.ci_low < p.dev && p.dev < p.ci_high);
/// ```
pub fn analyze(phase: &Phase, opts: &Options) -> Result<Analysis, AllanError> {
    analyze_threads(phase, opts, 1)
}

/// [`analyze`] with the deviations' sums spread over up to `threads` threads
/// ([`deviations_at_threads`]): the same result to the bit. Noise identification runs beside
/// the sums on a thread of its own (its taus in order: each tau's noise type may carry over to
/// the next); edf and bounds follow on the calling thread.
///
/// # Examples
/// ```
/// use mimu_allan::{analyze, analysis::analyze_threads, Options, Phase};
/// let y: Vec<f64> = (0..20_000).map(|i| ((i * 7919) % 211) as f64 / 211.0 - 0.5).collect();
/// let phase = Phase::from_rate(y, 100.0).unwrap();
/// let opts = Options::default();
/// assert_eq!(analyze_threads(&phase, &opts, 2).unwrap(), analyze(&phase, &opts).unwrap());
/// ```
pub fn analyze_threads(
    phase: &Phase,
    opts: &Options,
    threads: usize,
) -> Result<Analysis, AllanError> {
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return Err(AllanError::BadConfidence(opts.confidence));
    }
    let x = phase.samples();
    let np = x.len() as u64;
    let mut curves = Vec::with_capacity(opts.deviations.len());
    let mut dropped = Vec::new();
    // one identification per tau for every kind, with the differences the most demanding needs
    let dmax = opts
        .deviations
        .iter()
        .map(|d| d.differences())
        .max()
        .unwrap_or(2);
    let mut resolved = Vec::with_capacity(opts.deviations.len());
    for &d in &opts.deviations {
        let (ms, drop) = resolve_taus(&opts.taus, d, np, phase.rate_hz());
        dropped.extend(drop);
        resolved.push((d, ms));
    }
    // the noise types (a sequence over the taus: each may lean on the octave below) are found
    // on a thread of their own while the sums run on the others: the same calls in the same
    // order as one after the other, hence the same result
    let (ids, sums) = std::thread::scope(|scope| {
        let ids = scope.spawn(|| {
            let mut ids = Identifier::new(x, dmax);
            resolved
                .iter()
                .map(|(_, ms)| ms.iter().map(|&m| ids.at(m)).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        });
        let sums: Vec<_> = resolved
            .iter()
            .map(|(d, ms)| deviations_at_threads(x, phase.tau0_s(), *d, ms, threads))
            .collect();
        let ids = ids
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (ids, sums)
    });
    for (((d, ms), values), ids) in resolved.into_iter().zip(sums).zip(ids) {
        let mut points = Vec::with_capacity(ms.len());
        for ((m, (dev, n)), (alpha, method)) in ms.into_iter().zip(values).zip(ids) {
            // edf clamps alpha to the kind's range (alpha >= 2 - 2d)
            let e = edf(d, alpha, m, np);
            let (lo, hi) = chi2_bounds(dev, e, opts.confidence);
            points.push(Point {
                m,
                tau_s: m as f64 / phase.rate_hz(),
                dev,
                n,
                ci_low: lo,
                ci_high: hi,
                alpha,
                edf: e,
                noise_id: method,
            });
        }
        curves.push(Curve {
            deviation: d,
            points,
        });
    }
    if !dropped.is_empty() {
        return Err(AllanError::TausDropped { dropped });
    }
    if curves.iter().all(|c| c.points.is_empty()) {
        let needed = opts
            .deviations
            .iter()
            .map(|d| d.min_points(1))
            .min()
            .unwrap_or(4);
        return Err(AllanError::TooShort { points: np, needed });
    }
    Ok(Analysis {
        rate_hz: phase.rate_hz(),
        phase_points: np,
        curves,
    })
}

/// Analyses several channels in parallel on [`crate::threads::default_threads`] threads.
pub fn analyze_many(phases: &[Phase], opts: &Options) -> Vec<Result<Analysis, AllanError>> {
    analyze_many_threads(phases, opts, crate::threads::default_threads())
}

/// Analyses several channels on up to `threads` threads: one worker per channel up to
/// `threads` (each channel once), and each worker's channel on `threads / workers` threads
/// ([`analyze_threads`]), so that one channel alone gets them all.
pub fn analyze_many_threads(
    phases: &[Phase],
    opts: &Options,
    threads: usize,
) -> Vec<Result<Analysis, AllanError>> {
    let workers = threads.min(phases.len()).max(1);
    let inner = (threads / workers).max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut out: Vec<Option<Result<Analysis, AllanError>>> =
        (0..phases.len()).map(|_| None).collect();
    let slots: Vec<std::sync::Mutex<Option<Result<Analysis, AllanError>>>> = (0..phases.len())
        .map(|_| std::sync::Mutex::new(None))
        .collect();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= phases.len() {
                        break;
                    }
                    let r = analyze_threads(&phases[i], opts, inner);
                    if let Ok(mut slot) = slots[i].lock() {
                        *slot = Some(r);
                    }
                }
            });
        }
    });
    for (o, s) in out.iter_mut().zip(slots) {
        *o = s.into_inner().ok().flatten();
    }
    out.into_iter()
        .map(|r| {
            r.unwrap_or(Err(AllanError::TooShort {
                points: 0,
                needed: 0,
            }))
        })
        .collect()
}
