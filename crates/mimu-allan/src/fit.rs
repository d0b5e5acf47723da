//! IEEE Std 952 / 1431 noise terms from an Allan deviation curve.
//!
//! Model (DESIGN.md "Allan variance and noise terms"):
//! `sigma^2(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2`
//! with Q quantization, N angle random walk (ARW), B bias instability, K rate random walk (RRW)
//! and R rate ramp. For rate data in U/s: Q in U, N in U/sqrt(s), B in U/s, K in U/s/sqrt(s),
//! R in U/s^2. These are the continuous (PSD) values; [`discrete`] converts.
//!
//! Two methods:
//! - [`slope_lines`], the paper's reading (eqs 25, 26): the line of slope -1/2 through the point
//!   whose local log-log slope is nearest -1/2, read at tau = 1 s (= N); the +1/2 line read at
//!   tau = 3 s (= K); B = the flat minimum / 0.664; Q from the -1 line at tau = sqrt(3), R from
//!   the +1 line at tau = sqrt(2). A line is only drawn when some local slope is within 0.25 of
//!   it. Bounds are the chi-squared bounds of the point the line goes through.
//! - [`weighted_fit`]: non-negative weighted least squares of the whole model on sigma^2, weights
//!   `edf / (2 model^2)` (the chi-squared variance of each point, iterated with the model), by
//!   Lawson-Hanson NNLS.
//!
//! The weighted fit's intervals. For its weights and its set of non-zero terms, the fit is linear
//! in the Allan variances `a` of the points: `c = M a` (with a held filter attenuation, below, `M`
//! includes the first fit that measured it). So `cov(c) = M Sigma M^T`, and a term's interval is
//! the chi-squared interval with `e = 2 c_k^2 / var(c_k)` degrees of freedom (`var(c_k) / c_k^2 =
//! 2 / e` is the relative variance of a chi-squared variance estimate with `e` degrees of
//! freedom). `Sigma` is the covariance of the Allan variances under the fitted spectrum
//! ([`crate::covariance`]): neighbouring taus of a 20-per-decade curve are nearly the same
//! estimate (white rate noise: 0.53 an octave apart, 0.98 at the next grid point; a rate random
//! walk: 0.89 an octave apart), so a fit that counted them as independent would be several times
//! too sure; and each point's own variance comes from the same spectrum (at `m` = 1 .. 20
//! Greenhall's edf, which is exact for long taus, reads up to 17 % high). A curve the model does
//! not describe widens the intervals: the residuals' chi-squared (each in units of its point's
//! chi-squared standard deviation) is compared with what it is if the model holds,
//! `E[chi2] = tr(R Sigma R^T)` for the residuals `r = R a` (not the count of points less terms:
//! correlated errors leave smooth residuals that the model partly absorbs), and every interval
//! is widened by `sqrt(chi2 / E[chi2])` when that exceeds 1 (over all points, or over the taus
//! where the term is at least half of the model if that is larger). On simulated gyros with
//! known terms (`tests/filtered_truth.rs`) the 68.3 % interval of the ARW holds the truth at close
//! to its nominal rate, and the 99 % interval on every seed.
//!
//! Sensors behind a low-pass filter ([`weighted_fit`]). Nearly every MEMS gyro filters before it
//! reports (the MPU9150's DLPF, the ADIS16405's Bartlett window). For white rate noise of PSD
//! `N^2` through a filter `H` of unit DC gain, `sigma^2(tau) = 4 int S(f) sin^4(pi f tau) /
//! (pi f tau)^2 df` loses, for `tau` well above the filter's time constant, about
//! `(3 N^2 / (4 pi^2 tau^2)) int (1 - |H(f)|^2) / f^2 df`: a *negative* `tau^-2` term
//! `-A / tau^2`. The curve bends below the white-noise line toward short taus (its local slope
//! is flatter than -1/2 there, and rises below the filter's time constant), while the level at
//! `tau` of 0.5 .. 3 s is unchanged. With quantization's `+3 Q^2 / tau^2` allowed only
//! non-negative, a fit over every tau lowers N to follow that bend (-17 % for a 42 Hz
//! Butterworth at 200 Hz). So the weighted fit
//! 1. fits the extended model `sigma^2 = (3 Q^2 - A) / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 +
//!    K^2 tau / 3 + R^2 tau^2 / 2` (A and Q both >= 0, at most one of them non-zero);
//! 2. fits only where the model holds, from the data: it scans the start `tau_j` from the
//!    shortest tau and takes the first where the first octave of the curve, `[tau_j, 2 tau_j]`,
//!    is within [`SHORT_END_CHI2`] (mean squared residual in units of each point's chi-squared
//!    standard deviation) of the model fitted from `tau_j` on; the attenuation `A` of that fit
//!    is measured there, where it shows, and held (with quantization's column off: A is the
//!    net `tau^-2` coefficient), and the fit starts at the first tau where `A / tau^2` is at
//!    most [`MAX_ATTENUATION_SHARE`] of the model (the first term of an expansion in
//!    `1 / (tau f_c)` holds only as a small correction; left free over the longer taus, A
//!    trades with N and drifts); at most half the points are left out;
//! 3. reports ([`FitRange`]) the taus used, the taus left out with the reason (how far the
//!    curve is from the model there), A, the chi-squared over its expectation, and whether the
//!    model describes the curve; a misfit widens every interval by the Birge ratio as above.
//!
//! A log too short for the terms. Both methods give no term rather than one the data cannot
//! support; the deviations stand, each term is absent with the reason, and
//! [`NoiseTerms::note`] says it once for the method.
//! - The weighted fit has five free coefficients: the net `tau^-2` coefficient (Q, or a filter's
//!   A: at most one is non-zero), N, B, K and R. With as many taus as coefficients the model
//!   passes through every point, the residuals are zero whatever the noise, and nothing tests
//!   the model; the misfit chi-squared that widens the intervals and decides
//!   [`FitRange::model_holds`] needs degrees of freedom left over, and with one it is a single
//!   squared residual (relative standard deviation `sqrt(2)`: where the model holds it reads
//!   anywhere from 0.001 to 5, 95 % of the time), which tells neither a misfit nor a fit. So
//!   the fit range holds at least [`MIN_FIT_TAUS`] = 5 + 2 taus with `n >= 2` terms and a
//!   finite edf: a curve with fewer gets no term (a 10-sample log at the default 20 taus per
//!   decade has two taus, `m` = 1 and 2), and so does a curve whose short end, left out where a
//!   filter bends it (above), leaves fewer (a coarse grid on a log of seconds: 20 s at 200 Hz on
//!   the octave grid has 10 taus, and behind a 5 Hz filter the first 5 bend away). The short
//!   end is not cut shorter to keep 7: a fit that reaches into the bend reads N low (by half, on
//!   that log). This is a necessary condition, not a sufficient one: neighbouring taus of a
//!   dense grid are nearly the same estimate, and a fit that runs still gives a term only where
//!   it carries a tenth of the Allan variance and its coefficient has at least one degree of
//!   freedom (its interval from the covariance above).
//! - The slope lines read a term where the curve's local log-log slope matches the term's. A
//!   region of a slope is two local slopes, three taus ([`MIN_SLOPE_TAUS`]; the flat minimum of
//!   B needs a tau on each side, the same three): on a curve of two taus the one local slope
//!   would be handed to whichever term it is within 0.25 of, with the chi-squared interval of
//!   one point, which is the interval of the deviation there and not of a term whose slope
//!   nothing confirms (a 10-sample log of a 42 Hz filtered gyro rises from `m` = 1 to 2, and
//!   read an RRW of 2.3 deg/s/sqrt(s), the truth 3.6e-5). The minimum is on the curve, not on
//!   each term's region: on a longer curve the reading still takes the one segment whose slope
//!   is nearest the term's (the paper's reading, which the Table 1 reproduction compares with
//!   the paper), so a slope-line term may rest on a single segment, from the noisy long end of
//!   the curve or a filter's rise at its short end (0.5 s of that gyro reads an RRW of 0.1 to
//!   2 deg/s/sqrt(s) on most seeds). The weighted fit's terms and intervals account for the
//!   scatter of the whole curve.
use serde::Serialize;

use crate::analysis::Point;
use crate::covariance::{PowerLawSpectrum, relative_covariance};
use crate::edf::chi2_bounds;

/// sqrt(2 ln 2 / pi) = 0.6643: the flat Allan deviation of bias instability B is 0.664 B.
pub const BIAS_FACTOR: f64 = 0.664_282_064_346_570_1;

/// One noise term.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Term {
    /// The value, `None` when the data cannot support the term.
    pub value: Option<f64>,
    /// Unit of value and bounds.
    pub unit: String,
    /// Lower confidence bound.
    pub ci_low: Option<f64>,
    /// Upper confidence bound.
    pub ci_high: Option<f64>,
    /// The tau (s) the value was read at (slope lines) or best determined at (fit).
    pub tau_s: Option<f64>,
    /// Why the value is missing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl Term {
    fn missing(unit: &str, reason: String) -> Term {
        Term {
            value: None,
            unit: unit.to_string(),
            ci_low: None,
            ci_high: None,
            tau_s: None,
            reason: Some(reason),
        }
    }
}

/// The fewest taus (each with `n >= 2` terms and a finite edf) in the weighted fit's range: its
/// five free coefficients and two degrees of freedom left to test the model (module docs, "a
/// log too short").
pub const MIN_FIT_TAUS: usize = 7;

/// The fewest taus (each with `n >= 2` terms) on a curve for the slope lines: a region of a
/// slope is two local slopes (module docs, "a log too short").
pub const MIN_SLOPE_TAUS: usize = 3;

/// The five IEEE 952 terms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoiseTerms {
    /// Which method produced them: `"slope_lines"` or `"weighted_fit"`.
    pub method: &'static str,
    /// Angle random walk N (continuous), U/sqrt(s).
    pub arw: Term,
    /// Bias instability B, U/s.
    pub bias_instability: Term,
    /// Rate random walk K (continuous), U/s/sqrt(s).
    pub rrw: Term,
    /// Quantization Q, U.
    pub quantization: Term,
    /// Rate ramp R, U/s^2.
    pub rate_ramp: Term,
    /// The taus the fit used and left out, and how well the model describes them
    /// ([`weighted_fit`]; `None` for the slope lines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit_range: Option<FitRange>,
    /// Why the method gave no term at all, when one reason covers the five (a log too short for
    /// it: [`MIN_FIT_TAUS`], [`MIN_SLOPE_TAUS`]); each term carries the same reason.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// A tau the fit left out, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeftOut {
    /// The tau \[s\].
    pub tau_s: f64,
    /// Why.
    pub reason: String,
}

/// [`FitRange::reduced_chi2`] above which [`FitRange::model_holds`] is false: the curve departs
/// from the model by more than twice its own scatter (rms).
pub const MISFIT_CHI2: f64 = 4.0;

/// Where the weighted fit holds: the taus it used, the ones it left out and why, and the misfit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitRange {
    /// Shortest tau used \[s\].
    pub tau_min_s: f64,
    /// Longest tau used \[s\].
    pub tau_max_s: f64,
    /// Number of taus used.
    pub points_used: usize,
    /// The taus left out, shortest first.
    pub left_out: Vec<LeftOut>,
    /// chi^2 of the fit over the taus used (each residual in units of its point's chi-squared
    /// standard deviation) divided by its expectation if the model holds, `E[chi^2]` under the
    /// correlated errors of the points (module docs); the intervals are widened by its square
    /// root when it exceeds 1.
    pub reduced_chi2: f64,
    /// Mean squared normalised residual of the first octave of taus used ([`SHORT_END_CHI2`]).
    pub short_end_chi2: f64,
    /// The filter's attenuation `A` of the fit, `sigma^2 = ... - A / tau^2` \[U^2 s^2\]
    /// (`None` when the tau^-2 coefficient is not negative).
    pub filter_attenuation: Option<f64>,
    /// Whether the model describes the taus used within their scatter (`reduced_chi2` at most
    /// [`MISFIT_CHI2`] and the short end within [`SHORT_END_CHI2`]).
    pub model_holds: bool,
    /// What the reader should know (widened intervals, a short end never described).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl FitRange {
    fn new(
        all: &[Point],
        p: &[Point],
        start: usize,
        head_chi2: f64,
        sol: &Solution,
        reduced: f64,
    ) -> FitRange {
        let mut left_out: Vec<LeftOut> = all
            .iter()
            .filter(|q| !p.iter().any(|u| u.m == q.m))
            .map(|q| LeftOut {
                tau_s: q.tau_s,
                reason: if q.dev > 0.0 && q.dev.is_finite() && q.n >= 2 {
                    "no finite degrees of freedom".into()
                } else {
                    format!("deviation {} from {} terms: not usable", q.dev, q.n)
                },
            })
            .collect();
        for q in &p[..start] {
            let r = q.dev * q.dev / sol.at(q.tau_s) - 1.0;
            left_out.push(LeftOut {
                tau_s: q.tau_s,
                reason: format!(
                    "short end: the Allan variance is {:+.1} % off the model of the longer taus \
                     (below: a low-pass filter's band edge; above: noise faster than the model)",
                    r * 100.0
                ),
            });
        }
        left_out.sort_by(|a, b| a.tau_s.total_cmp(&b.tau_s));
        let used = &p[start..];
        let model_holds = reduced <= MISFIT_CHI2 && head_chi2 <= SHORT_END_CHI2;
        let mut notes = Vec::new();
        if reduced > 1.0 {
            notes.push(format!(
                "the curve departs from the model by more than its scatter (chi2/E[chi2] = \
                 {reduced:.2}): every interval is widened by sqrt(chi2/E[chi2]) = {:.2}",
                reduced.sqrt()
            ));
        }
        if head_chi2 > SHORT_END_CHI2 {
            notes.push(format!(
                "the model does not describe the short end at any start within the first half \
                 of the taus (first octave chi2 = {head_chi2:.1}); fitted from the best start"
            ));
        }
        FitRange {
            tau_min_s: used[0].tau_s,
            tau_max_s: used[used.len() - 1].tau_s,
            points_used: used.len(),
            left_out,
            reduced_chi2: reduced,
            short_end_chi2: head_chi2,
            filter_attenuation: (sol.c[5] > 0.0).then_some(sol.c[5]),
            model_holds,
            notes,
        }
    }
}

/// Unit names of the terms for rate data in `rate_unit` (`"deg/s"` -> `deg/sqrt(s)` ...).
///
/// # Examples
/// ```
/// let u = mimu_allan::fit::TermUnits::for_rate_unit("deg/s");
/// assert_eq!(u.arw, "deg/sqrt(s)");
/// assert_eq!(u.rrw, "deg/s/sqrt(s)");
/// assert_eq!(u.rate_ramp, "deg/s^2");
/// let a = mimu_allan::fit::TermUnits::for_rate_unit("m/s^2");
/// assert_eq!((a.arw.as_str(), a.rrw.as_str()), ("m/s/sqrt(s)", "m/s^2/sqrt(s)"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TermUnits {
    /// Q.
    pub quantization: String,
    /// N.
    pub arw: String,
    /// B.
    pub bias_instability: String,
    /// K.
    pub rrw: String,
    /// R.
    pub rate_ramp: String,
}

impl TermUnits {
    /// Units for rate data in `rate_unit`.
    pub fn for_rate_unit(rate_unit: &str) -> TermUnits {
        let r = rate_unit.trim();
        // accelerometers: m/s^2 integrates to m/s (velocity random walk in m/s/sqrt(s))
        if let Some(v) = r.strip_suffix("/s^2").or_else(|| r.strip_suffix("/s2")) {
            return TermUnits {
                quantization: format!("{v}/s"),
                arw: format!("{v}/s/sqrt(s)"),
                bias_instability: r.to_string(),
                rrw: format!("{r}/sqrt(s)"),
                rate_ramp: format!("{v}/s^3"),
            };
        }
        let per_s = r.strip_suffix("/s");
        let angle = match per_s {
            Some(a) => a.to_string(),
            None if r.is_empty() => "s".to_string(),
            None => format!("{r}*s"),
        };
        TermUnits {
            quantization: angle.clone(),
            arw: format!("{angle}/sqrt(s)"),
            bias_instability: if r.is_empty() {
                "1".into()
            } else {
                r.to_string()
            },
            rrw: if r.is_empty() {
                "1/sqrt(s)".into()
            } else {
                format!("{r}/sqrt(s)")
            },
            rate_ramp: match per_s {
                Some(a) => format!("{a}/s^2"),
                None if r.is_empty() => "1/s".into(),
                None => format!("{r}/s"),
            },
        }
    }
}

/// Per-sample (discrete) values at `rate_hz` of the white-noise and bias-walk terms:
/// `sigma_white = N sqrt(rate)` (rate units per sample) and `sigma_walk = K / sqrt(rate)`
/// (rate units per sample step).
///
/// # Examples
/// ```
/// let (w, b) = mimu_allan::fit::discrete(0.01, 1e-4, 100.0);
/// assert!((w - 0.1).abs() < 1e-15 && (b - 1e-5).abs() < 1e-18);
/// ```
pub fn discrete(arw: f64, rrw: f64, rate_hz: f64) -> (f64, f64) {
    (arw * rate_hz.sqrt(), rrw / rate_hz.sqrt())
}

const SLOPES: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
/// Coefficient of each term^2 in the Allan variance, for powers tau^-2 .. tau^2.
const COEF: [f64; 5] = [
    3.0,
    1.0,
    2.0 * std::f64::consts::LN_2 / std::f64::consts::PI,
    1.0 / 3.0,
    0.5,
];
const NAMES: [&str; 5] = [
    "quantization",
    "angle random walk",
    "bias instability",
    "rate random walk",
    "rate ramp",
];

fn usable(points: &[Point]) -> Vec<Point> {
    points
        .iter()
        .copied()
        .filter(|p| p.dev > 0.0 && p.dev.is_finite() && p.n >= 2)
        .collect()
}

fn assemble(method: &'static str, units: &TermUnits, t: [Term; 5]) -> NoiseTerms {
    let [q, n, b, k, r] = t;
    let _ = units;
    NoiseTerms {
        method,
        quantization: q,
        arw: n,
        bias_instability: b,
        rrw: k,
        rate_ramp: r,
        fit_range: None,
        note: None,
    }
}

/// Every term absent for one reason, which is also the method's note.
fn none_for(method: &'static str, units: &TermUnits, why: String) -> NoiseTerms {
    let ul = unit_list(units);
    let mut out = assemble(
        method,
        units,
        std::array::from_fn(|k| Term::missing(ul[k], why.clone())),
    );
    out.note = Some(why);
    out
}

fn unit_list(u: &TermUnits) -> [&str; 5] {
    [
        &u.quantization,
        &u.arw,
        &u.bias_instability,
        &u.rrw,
        &u.rate_ramp,
    ]
}

/// The paper's slope-line reading of an (overlapping) Allan deviation curve.
///
/// # Examples
/// ```
/// use mimu_allan::{analysis::Point, noise_id::NoiseIdMethod, fit::{slope_lines, TermUnits}};
/// // an exact white-rate-noise curve, N = 0.01: sigma = N / sqrt(tau)
/// let pts: Vec<Point> = [0.1, 1.0, 10.0, 100.0].iter().map(|&t: &f64| Point {
///     m: (t * 10.0) as u64, tau_s: t, dev: 0.01 / t.sqrt(), n: 1000, ci_low: 0.0099 / t.sqrt(),
///     ci_high: 0.0101 / t.sqrt(), alpha: 0, edf: 500.0, noise_id: NoiseIdMethod::Lag1Acf }).collect();
/// let terms = slope_lines(&pts, &TermUnits::for_rate_unit("deg/s"));
/// assert!((terms.arw.value.unwrap() - 0.01).abs() < 1e-12);
/// assert!(terms.rrw.value.is_none());  // no +1/2 slope in the curve
/// ```
pub fn slope_lines(points: &[Point], units: &TermUnits) -> NoiseTerms {
    let p = usable(points);
    let ul = unit_list(units);
    let read_at = [3f64.sqrt(), 1.0, f64::NAN, 3.0, 2f64.sqrt()];
    if p.len() < MIN_SLOPE_TAUS {
        return none_for(
            "slope_lines",
            units,
            format!(
                "the log is too short for the slope lines: {} tau(s) on the curve with n >= 2 \
                 terms, a slope region needs at least {MIN_SLOPE_TAUS} (two local slopes that \
                 agree; one local slope would name whichever term it is near, with the interval \
                 of one point)",
                p.len()
            ),
        );
    }
    let mut out: Vec<Term> = Vec::with_capacity(5);
    for k in 0..5 {
        if k == 2 {
            out.push(flat_minimum(&p, ul[k]));
            continue;
        }
        let target = SLOPES[k];
        let mut best: Option<(usize, f64)> = None;
        for i in 0..p.len() - 1 {
            let s = (p[i + 1].dev / p[i].dev).ln() / (p[i + 1].tau_s / p[i].tau_s).ln();
            let e = (s - target).abs();
            if best.is_none_or(|b| e < b.1) {
                best = Some((i, e));
            }
        }
        let (i, e) = best.unwrap_or((0, f64::INFINITY));
        if e > 0.25 {
            out.push(Term::missing(
                ul[k],
                format!(
                    "no {} region: the local slope is never within 0.25 of {target:+} (closest at tau = {:.4} s)",
                    NAMES[k], p[i].tau_s
                ),
            ));
            continue;
        }
        // line through (tau_i, sigma_i) with the target slope, read at read_at[k];
        // the term is sigma(read) / sqrt(COEF) * read^(-p) with tau-power p = 2 * slope
        let t = p[i].tau_s;
        let scale =
            |s: f64| s * (read_at[k] / t).powf(target) * read_at[k].powf(-target) / COEF[k].sqrt();
        out.push(Term {
            value: Some(scale(p[i].dev)),
            unit: ul[k].to_string(),
            ci_low: Some(scale(p[i].ci_low)),
            ci_high: Some(scale(p[i].ci_high)),
            tau_s: Some(t),
            reason: None,
        });
    }
    let arr: [Term; 5] = out.try_into().unwrap_or_else(|_| unreachable_terms(units));
    assemble("slope_lines", units, arr)
}

fn unreachable_terms(units: &TermUnits) -> [Term; 5] {
    let ul = unit_list(units);
    std::array::from_fn(|k| Term::missing(ul[k], "internal: term list incomplete".into()))
}

fn flat_minimum(p: &[Point], unit: &str) -> Term {
    let (i, _) = p
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.dev.total_cmp(&b.1.dev))
        .unwrap_or((0, &p[0]));
    if i + 1 == p.len() {
        return Term::missing(
            unit,
            "the deviation still falls at the longest tau: the log is too short to show the flat floor".into(),
        );
    }
    if i == 0 {
        return Term::missing(
            unit,
            "the deviation only rises: no flat floor in the tau range".into(),
        );
    }
    Term {
        value: Some(p[i].dev / BIAS_FACTOR),
        unit: unit.to_string(),
        ci_low: Some(p[i].ci_low / BIAS_FACTOR),
        ci_high: Some(p[i].ci_high / BIAS_FACTOR),
        tau_s: Some(p[i].tau_s),
        reason: None,
    }
}

/// Non-negative weighted least-squares fit of the IEEE 952 model to an Allan deviation curve.
///
/// # Examples
/// ```
/// use mimu_allan::{analysis::Point, noise_id::NoiseIdMethod, fit::{weighted_fit, TermUnits}};
/// // exact curve with N = 0.01 and K = 1e-4
/// let pts: Vec<Point> = (0..40).map(|j| {
///     let t = 10f64.powf(-2.0 + j as f64 * 0.15);
///     let d = (1e-4 / t + 1e-8 * t / 3.0).sqrt();
///     Point { m: j + 1, tau_s: t, dev: d, n: 1000, ci_low: 0.99 * d, ci_high: 1.01 * d,
///             alpha: 0, edf: 1000.0, noise_id: NoiseIdMethod::Lag1Acf }
/// }).collect();
/// let f = weighted_fit(&pts, 0.683, &TermUnits::for_rate_unit("deg/s"));
/// assert!((f.arw.value.unwrap() / 0.01 - 1.0).abs() < 1e-6);
/// assert!((f.rrw.value.unwrap() / 1e-4 - 1.0).abs() < 1e-6);
/// assert!(f.quantization.value.is_none());
/// ```
pub fn weighted_fit(points: &[Point], confidence: f64, units: &TermUnits) -> NoiseTerms {
    let p: Vec<Point> = usable(points)
        .into_iter()
        .filter(|q| q.edf.is_finite() && q.edf > 0.0)
        .collect();
    let ul = unit_list(units);
    if p.len() < MIN_FIT_TAUS {
        return none_for(
            "weighted_fit",
            units,
            format!(
                "the log is too short for the weighted fit: {} tau(s) on the curve with n >= 2 \
                 terms and a finite edf, the fit needs at least {MIN_FIT_TAUS} (five free \
                 coefficients and two degrees of freedom to test the model; a longer log, or a \
                 denser tau grid)",
                p.len()
            ),
        );
    }
    let ShortEnd {
        start,
        head_chi2,
        held,
    } = short_end(&p);
    let used = &p[start..];
    if used.len() < MIN_FIT_TAUS {
        return none_for(
            "weighted_fit",
            units,
            format!(
                "the log is too short for the weighted fit: of the {} taus on the curve with \
                 n >= 2 terms and a finite edf, {} are where the model describes the curve \
                 (from tau = {:.4} s on; the shorter ones bend away from it), the fit needs at \
                 least {MIN_FIT_TAUS} (five free coefficients and two degrees of freedom to test \
                 the model; a longer log, or a denser tau grid)",
                p.len(),
                used.len(),
                used[0].tau_s
            ),
        );
    }
    let sol = solve(used, held.as_ref().map(|h| h.1.c[5]));
    let chi2 = sol.chi2();
    let unc = uncertainty(&p, start, held.as_ref(), &sol);
    // what chi2 is if the model holds (without the covariances: the count of points less terms)
    let expected = unc.as_ref().map_or_else(
        || {
            let active = sol.c.iter().filter(|v| **v > 0.0).count();
            used.len().saturating_sub(active).max(1) as f64
        },
        |u| u.expected_chi2.max(f64::MIN_POSITIVE),
    );
    // lack of fit (Birge ratio): when the curve departs from the model by more than its own
    // scatter, every term's interval is widened by sqrt(chi2 / E[chi2])
    let birge = (chi2 / expected).max(1.0);
    let terms: [Term; 5] =
        std::array::from_fn(|k| term(used, &sol, unc.as_ref(), k, birge, confidence, ul[k]));
    let mut out = assemble("weighted_fit", units, terms);
    out.fit_range = Some(FitRange::new(
        points,
        &p,
        start,
        head_chi2,
        &sol,
        chi2 / expected,
    ));
    out
}

/// Columns of the extended model: tau^-2 .. tau^2, then the filter's attenuation `-tau^-2`.
const POWERS: [f64; 6] = [-2.0, -1.0, 0.0, 1.0, 2.0, -2.0];
const SIGNS: [f64; 6] = [1.0, 1.0, 1.0, 1.0, 1.0, -1.0];

/// The fit of the extended model to some points.
struct Solution {
    /// Coefficients of [`POWERS`] (all >= 0; the net tau^-2 coefficient is `c[0] - c[5]`).
    c: [f64; 6],
    avar: Vec<f64>,
    model: Vec<f64>,
    sd: Vec<f64>,
}

impl Solution {
    /// The model's Allan variance at `tau_s`.
    fn at(&self, tau_s: f64) -> f64 {
        (0..6).map(|k| self.part(k, tau_s)).sum()
    }

    fn part(&self, k: usize, tau_s: f64) -> f64 {
        SIGNS[k] * self.c[k] * tau_s.powf(POWERS[k])
    }

    /// Normalised residual of point `i`.
    fn residual(&self, i: usize) -> f64 {
        (self.avar[i] - self.model[i]) / self.sd[i]
    }

    fn chi2(&self) -> f64 {
        (0..self.avar.len()).map(|i| self.residual(i).powi(2)).sum()
    }
}

/// How sure the fit is of its coefficients (module docs, "intervals"): their covariance under
/// the correlated errors of the Allan variances ([`crate::covariance`]), and what the residuals
/// show if the model holds ([`uncertainty`]).
struct Uncertainty {
    /// Covariance `M Sigma M^T` of the coefficients of [`POWERS`] (zero for inactive ones).
    cov: [[f64; 6]; 6],
    /// Expected chi-squared of the normalised residuals, `tr(R Sigma R^T)`.
    expected_chi2: f64,
    /// Expected squared normalised residual of each point used, `(R Sigma R^T)_ii`.
    expected_r2: Vec<f64>,
}

/// A dense row-major matrix.
type Matrix = Vec<Vec<f64>>;

/// The weighted least-squares map of `sol`'s fit over `p` on the active `cols`: `L` (`cols` x
/// points) with `c = L a` for the Allan variances `a` at its weights, and the raw design `X`
/// (points x `cols`, `model = X c`); `None` when the normal matrix is singular.
fn linear_map(p: &[Point], sol: &Solution, cols: &[usize]) -> Option<(Matrix, Matrix)> {
    let (n, k) = (p.len(), cols.len());
    let x: Vec<Vec<f64>> = p
        .iter()
        .map(|q| {
            cols.iter()
                .map(|&j| SIGNS[j] * q.tau_s.powf(POWERS[j]))
                .collect()
        })
        .collect();
    let w: Vec<f64> = sol.sd.iter().map(|s| 1.0 / (s * s)).collect();
    let mut b = vec![vec![0.0; k]; k];
    for (row, wi) in x.iter().zip(&w) {
        for r in 0..k {
            for c in 0..k {
                b[r][c] += wi * row[r] * row[c];
            }
        }
    }
    let b_inv = invert(b)?;
    let l = (0..k)
        .map(|r| {
            (0..n)
                .map(|i| w[i] * (0..k).map(|c| b_inv[r][c] * x[i][c]).sum::<f64>())
                .collect()
        })
        .collect();
    Some((l, x))
}

/// How sure the fit `sol` over `p[start..]` is of its coefficients ([`Uncertainty`]), `held`
/// the fit from `p[j0..]` whose attenuation it holds. For fixed weights both fits are linear in
/// the Allan variances `a` of `p[j0..]`: `A = l1 a` from the first, then
/// `c = L2 (a2 + A h)` (`h = 1 / tau^2`, `a2` the points used), so `c = M a` and
/// `cov(c) = M Sigma M^T`, with `Sigma_ij = E_i E_j V_ij`: `E_i` the model's Allan variance at
/// point `i`, `V` the relative covariance of the overlapping Allan variances under the fitted
/// spectrum ([`crate::covariance::relative_covariance`]; each point's own variance from the same
/// spectrum, not from its Greenhall edf, which reads up to 17 % high at `m` = 1 .. 20). The residuals `r = a2 + A h - X2 c` (in units of `sd_i`) are `R a`
/// too, with `E[r r^T] = R Sigma R^T`. `None` when a normal matrix is singular.
fn uncertainty(
    p: &[Point],
    start: usize,
    held: Option<&(usize, Solution)>,
    sol: &Solution,
) -> Option<Uncertainty> {
    let from = held.map_or(start, |h| h.0);
    let all = &p[from..];
    let used = &p[start..];
    let (n1, n2, off) = (all.len(), used.len(), start - from);
    // the held A as a row on a
    let mut l1 = vec![0.0; n1];
    if let Some((_, first)) = held {
        let cols: Vec<usize> = (0..6).filter(|&j| first.c[j] > 0.0).collect();
        let (l, _) = linear_map(all, first, &cols)?;
        let at = cols.iter().position(|&j| j == 5)?;
        l1.clone_from(&l[at]);
    }
    let cols: Vec<usize> = (0..5)
        .filter(|&j| sol.c[j] > 0.0)
        .chain((held.is_none() && sol.c[5] > 0.0).then_some(5))
        .collect();
    let k = cols.len();
    if k == 0 {
        return None;
    }
    let (l2, x2) = linear_map(used, sol, &cols)?;
    let h: Vec<f64> = used.iter().map(|q| 1.0 / (q.tau_s * q.tau_s)).collect();
    // M = [0 | L2] + (L2 h) l1
    let g: Vec<f64> = (0..k)
        .map(|r| (0..n2).map(|i| l2[r][i] * h[i]).sum())
        .collect();
    let mc: Vec<Vec<f64>> = (0..k)
        .map(|r| {
            (0..n1)
                .map(|j| {
                    let direct = if j >= off { l2[r][j - off] } else { 0.0 };
                    direct + g[r] * l1[j]
                })
                .collect()
        })
        .collect();
    // R = diag(1/sd2) ([0 | I] + h l1 - X2 M)
    let mr: Vec<Vec<f64>> = (0..n2)
        .map(|i| {
            (0..n1)
                .map(|j| {
                    let own = f64::from(u8::from(j == off + i));
                    let fit: f64 = (0..k).map(|c| x2[i][c] * mc[c][j]).sum();
                    (own + h[i] * l1[j] - fit) / sol.sd[i]
                })
                .collect()
        })
        .collect();
    // Sigma over p[from..]: the relative covariance under the fitted spectrum, at the model
    // of the fit that covers each point
    let level: Vec<f64> = (0..n1)
        .map(|j| match held {
            Some((_, first)) if j < off => first.model[j],
            _ => sol.model[j.saturating_sub(off).min(n2 - 1)],
        })
        .collect();
    let tau0_s = all[0].tau_s / all[0].m.max(1) as f64;
    let spectrum = PowerLawSpectrum {
        white_phase: sol.c[0],
        white_rate: sol.c[1],
        flicker_rate: sol.c[2],
        rate_walk: sol.c[3],
        tau0_s,
    };
    let ms: Vec<u64> = all.iter().map(|q| q.m).collect();
    let terms: Vec<u64> = all.iter().map(|q| q.n).collect();
    let rel = relative_covariance(&spectrum, &ms, &terms);
    let sigma: Vec<Vec<f64>> = (0..n1)
        .map(|i| (0..n1).map(|j| rel[i][j] * level[i] * level[j]).collect())
        .collect();
    let sandwich = |a: &[Vec<f64>]| {
        let at: Vec<Vec<f64>> = (0..n1)
            .map(|j| a.iter().map(|row| row[j]).collect())
            .collect();
        matmul(&matmul(a, &sigma), &at)
    };
    let v = sandwich(&mc);
    let mut cov = [[0.0; 6]; 6];
    for (a, &ja) in cols.iter().enumerate() {
        for (c, &jc) in cols.iter().enumerate() {
            cov[ja][jc] = v[a][c];
        }
    }
    let resid = sandwich(&mr);
    let expected_r2: Vec<f64> = (0..n2).map(|i| resid[i][i].max(0.0)).collect();
    Some(Uncertainty {
        cov,
        expected_chi2: expected_r2.iter().sum(),
        expected_r2,
    })
}

/// `a b` of dense row-major matrices.
fn matmul(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let (n, k, m) = (a.len(), b.len(), b.first().map_or(0, Vec::len));
    let mut out = vec![vec![0.0; m]; n];
    for i in 0..n {
        for t in 0..k {
            let v = a[i][t];
            if v != 0.0 {
                for j in 0..m {
                    out[i][j] += v * b[t][j];
                }
            }
        }
    }
    out
}

/// The inverse of a symmetric positive matrix of at most [`POWERS`]`.len()` rows: rows and
/// columns scaled to a unit diagonal, then [`mimu_core::linalg::inverse`] (padded with the
/// identity); `None` if it is singular.
fn invert(a: Vec<Vec<f64>>) -> Option<Vec<Vec<f64>>> {
    const K: usize = POWERS.len();
    let n = a.len();
    if n > K {
        return None;
    }
    let d: Vec<f64> = (0..n).map(|r| a[r][r].sqrt()).collect();
    if d.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return None;
    }
    let mut m = mimu_core::linalg::identity::<f64, K>();
    for r in 0..n {
        for c in 0..n {
            m[r][c] = a[r][c] / (d[r] * d[c]);
        }
    }
    let inv = mimu_core::linalg::inverse(&m)?;
    Some(
        (0..n)
            .map(|r| (0..n).map(|c| inv[r][c] / (d[r] * d[c])).collect())
            .collect(),
    )
}

/// Non-negative weighted least squares of the extended model on `p`, weights iterated with the
/// model (the chi-squared variance `2 model^2 / edf` of each point); with `attenuation` the
/// filter's `A` is held at that value.
fn solve(p: &[Point], attenuation: Option<f64>) -> Solution {
    let fixed_a = attenuation.unwrap_or(0.0);
    // a held A is the net tau^-2 coefficient: quantization's column is off with it
    let use_col = |k: usize| attenuation.is_none() || (1..5).contains(&k);
    let avar: Vec<f64> = p.iter().map(|q| q.dev * q.dev).collect();
    let mut sd: Vec<f64> = p
        .iter()
        .zip(&avar)
        .map(|(q, a)| a * (2.0 / q.edf).sqrt())
        .collect();
    let model_of = |c: &[f64; 6]| -> Vec<f64> {
        p.iter()
            .map(|q| {
                (0..6)
                    .map(|k| SIGNS[k] * c[k] * q.tau_s.powf(POWERS[k]))
                    .sum()
            })
            .collect()
    };
    let mut c = [0.0f64; 6];
    for _ in 0..6 {
        let rows: Vec<[f64; 6]> = p
            .iter()
            .zip(&sd)
            .map(|(q, s)| {
                std::array::from_fn(|k| {
                    if use_col(k) {
                        SIGNS[k] * q.tau_s.powf(POWERS[k]) / s
                    } else {
                        0.0
                    }
                })
            })
            .collect();
        let b: Vec<f64> = p
            .iter()
            .zip(avar.iter().zip(&sd))
            .map(|(q, (a, s))| (a + fixed_a / (q.tau_s * q.tau_s)) / s)
            .collect();
        c = nnls(&rows, &b);
        if attenuation.is_some() {
            c[5] = fixed_a;
        }
        for ((s, q), (mo, a)) in sd.iter_mut().zip(p).zip(model_of(&c).iter().zip(&avar)) {
            let base = if *mo > 0.0 { *mo } else { *a };
            *s = base * (2.0 / q.edf).sqrt();
        }
    }
    let model = model_of(&c);
    Solution { c, avar, model, sd }
}

/// Mean squared normalised residual above which the short end of the curve counts as not
/// described by the model (a 3 sigma departure, on average, of its first octave).
pub const SHORT_END_CHI2: f64 = 9.0;

/// Largest share of the model the filter's attenuation `A / tau^2` may have at the shortest
/// tau of the fit: `-A / tau^2` is the first term of the attenuation's expansion in
/// `1 / (tau f_c)`, which only describes the curve where it is a small correction.
pub const MAX_ATTENUATION_SHARE: f64 = 0.1;

/// The short end of the fit, from the data: the first point `j0` from which the model
/// describes the curve, i.e. the mean squared residual of the first octave `[tau_j0, 2 tau_j0]`
/// (at least 3 points) of the model fitted from `tau_j0` on is within [`SHORT_END_CHI2`]
/// (scanning `j = 0, 1, ..`, at most half the points; else the best `j`). If that fit has a
/// filter attenuation `A`, it is measured there, where it shows, and held; the fit then starts
/// at the first `tau >= tau_j0` where `A / tau^2` is at most [`MAX_ATTENUATION_SHARE`] of the
/// model (`-A / tau^2` is the first term of an expansion in `1 / (tau f_c)`). Returns the
/// start, the first octave's mean squared residual at `j0`, and the held `A`.
fn short_end(p: &[Point]) -> ShortEnd {
    let limit = p.len() / 2;
    let mut best: Option<(usize, f64, Solution)> = None;
    for j in 0..=limit {
        let sol = solve(&p[j..], None);
        let head = p[j..]
            .iter()
            .take_while(|q| q.tau_s <= 2.0 * p[j].tau_s * (1.0 + 1e-9))
            .count()
            .max(3)
            .min(p.len() - j);
        let score = (0..head).map(|i| sol.residual(i).powi(2)).sum::<f64>() / head as f64;
        let done = score <= SHORT_END_CHI2;
        if best.as_ref().is_none_or(|b| score < b.1) || done {
            best = Some((j, score, sol));
        }
        if done {
            break;
        }
    }
    let Some((j0, score, sol)) = best else {
        return ShortEnd {
            start: 0,
            head_chi2: f64::INFINITY,
            held: None,
        };
    };
    if sol.c[5] <= 0.0 {
        return ShortEnd {
            start: j0,
            head_chi2: score,
            held: None,
        };
    }
    let a = sol.c[5];
    let start = (j0..=limit.max(j0))
        .find(|&j| a / (p[j].tau_s * p[j].tau_s) <= MAX_ATTENUATION_SHARE * sol.at(p[j].tau_s))
        .unwrap_or(limit.max(j0));
    ShortEnd {
        start,
        head_chi2: score,
        held: Some((j0, sol)),
    }
}

/// Where the fit starts ([`short_end`]).
struct ShortEnd {
    /// First point of the fit.
    start: usize,
    /// Mean squared normalised residual of the first octave at the first point described.
    head_chi2: f64,
    /// With a filter's attenuation: the first point described, `j0 <= start`, and the fit from
    /// there whose `A` is held.
    held: Option<(usize, Solution)>,
}

/// Term `k` (0 = Q .. 4 = R) of a solution, with its interval.
fn term(
    p: &[Point],
    sol: &Solution,
    unc: Option<&Uncertainty>,
    k: usize,
    birge: f64,
    confidence: f64,
    unit: &str,
) -> Term {
    let c = &sol.c;
    if c[k] <= 0.0 {
        let reason = if k == 0 && c[5] > 0.0 {
            "not visible: the curve falls below the white-noise line at the short taus (a low-pass \
             filter's attenuation, the negative tau^-2 term of the fit)"
                .to_string()
        } else {
            format!(
                "not visible: the weighted fit puts the {} coefficient at zero",
                NAMES[k]
            )
        };
        return Term::missing(unit, reason);
    }
    // each term's share of the model: its part over the sum of the parts' magnitudes
    let share = |i: usize| {
        let total: f64 = (0..6).map(|j| sol.part(j, p[i].tau_s).abs()).sum();
        sol.part(k, p[i].tau_s) / total
    };
    let mut best = (0usize, 0.0f64, 0.0f64);
    for (i, q) in p.iter().enumerate() {
        let f = share(i);
        let e = q.edf * f * f;
        if e > best.1 {
            best = (i, e, f);
        }
    }
    let (i, e_single, share_best) = best;
    // degrees of freedom of the coefficient from its variance under the correlated errors
    // (without it, from the point where it is best determined alone)
    let e = match unc {
        Some(u) if u.cov[k][k] > 0.0 => 2.0 * c[k] * c[k] / u.cov[k][k],
        _ => e_single,
    };
    // the lack of fit over the taus this term dominates (share >= 1/2), against its expectation
    let (mut local, mut expected, mut count) = (0.0, 0.0, 0usize);
    for j in (0..p.len()).filter(|&j| share(j) >= 0.5) {
        local += sol.residual(j).powi(2);
        expected += unc.map_or(1.0, |u| u.expected_r2[j]);
        count += 1;
    }
    let local = if count >= 3 && expected > 0.0 {
        (local / expected).max(1.0)
    } else {
        1.0
    };
    let e = e / birge.max(local);
    if share_best < 0.1 || e < 1.0 {
        return Term::missing(
            unit,
            format!(
                "not supported: the {} term is at most {:.0} % of the Allan variance at any tau",
                NAMES[k],
                share_best * 100.0
            ),
        );
    }
    let value = (c[k] / COEF[k]).sqrt();
    let (lo, hi) = chi2_bounds(value, e, confidence);
    Term {
        value: Some(value),
        unit: unit.to_string(),
        ci_low: Some(lo),
        ci_high: Some(hi),
        tau_s: Some(p[i].tau_s),
        reason: None,
    }
}

/// Lawson-Hanson non-negative least squares for `C` unknowns, columns scaled to unit norm.
fn nnls<const C: usize>(rows: &[[f64; C]], b: &[f64]) -> [f64; C] {
    let mut norm = [0.0f64; C];
    for r in rows {
        for k in 0..C {
            norm[k] += r[k] * r[k];
        }
    }
    let norm: [f64; C] = std::array::from_fn(|k| if norm[k] > 0.0 { norm[k].sqrt() } else { 1.0 });
    let a: Vec<[f64; C]> = rows
        .iter()
        .map(|r| std::array::from_fn(|k| r[k] / norm[k]))
        .collect();
    let grad = |x: &[f64; C]| -> [f64; C] {
        let mut w = [0.0; C];
        for (r, bi) in a.iter().zip(b) {
            let res = bi - (0..C).map(|k| r[k] * x[k]).sum::<f64>();
            for k in 0..C {
                w[k] += r[k] * res;
            }
        }
        w
    };
    let mut x = [0.0f64; C];
    let mut passive = [false; C];
    let scale_b = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let tol = 1e-12 * scale_b;
    for _outer in 0..30 {
        let w = grad(&x);
        let cand = (0..C)
            .filter(|&k| !passive[k])
            .max_by(|&i, &j| w[i].total_cmp(&w[j]));
        let Some(t) = cand else { break };
        if w[t] <= tol {
            break;
        }
        passive[t] = true;
        for _inner in 0..30 {
            let z = ls_subset(&a, b, &passive);
            if (0..C).all(|k| !passive[k] || z[k] > 0.0) {
                x = z;
                break;
            }
            let mut alpha = 1.0f64;
            for k in 0..C {
                if passive[k] && z[k] <= 0.0 {
                    let den = x[k] - z[k];
                    if den > 0.0 {
                        alpha = alpha.min(x[k] / den);
                    }
                }
            }
            for k in 0..C {
                x[k] += alpha * (z[k] - x[k]);
                if passive[k] && x[k] <= 1e-300 {
                    passive[k] = false;
                    x[k] = 0.0;
                }
            }
        }
    }
    std::array::from_fn(|k| x[k] / norm[k])
}

/// Least squares on the passive columns by modified Gram-Schmidt.
fn ls_subset<const C: usize>(a: &[[f64; C]], b: &[f64], passive: &[bool; C]) -> [f64; C] {
    let cols: Vec<usize> = (0..C).filter(|&k| passive[k]).collect();
    let nr = a.len();
    let mut q: Vec<Vec<f64>> = cols
        .iter()
        .map(|&k| a.iter().map(|r| r[k]).collect())
        .collect();
    let nc = cols.len();
    let mut r = vec![vec![0.0; nc]; nc];
    for j in 0..nc {
        for i in 0..j {
            let d: f64 = (0..nr).map(|t| q[i][t] * q[j][t]).sum();
            r[i][j] = d;
            for t in 0..nr {
                q[j][t] -= d * q[i][t];
            }
        }
        let nn = q[j].iter().map(|v| v * v).sum::<f64>().sqrt();
        r[j][j] = nn;
        if nn > 0.0 {
            for t in 0..nr {
                q[j][t] /= nn;
            }
        }
    }
    let qb: Vec<f64> = (0..nc)
        .map(|i| (0..nr).map(|t| q[i][t] * b[t]).sum())
        .collect();
    let mut z = vec![0.0; nc];
    for i in (0..nc).rev() {
        let mut v = qb[i];
        for j in i + 1..nc {
            v -= r[i][j] * z[j];
        }
        z[i] = if r[i][i].abs() > 1e-14 {
            v / r[i][i]
        } else {
            0.0
        };
    }
    let mut out = [0.0; C];
    for (i, &k) in cols.iter().enumerate() {
        out[k] = z[i];
    }
    out
}
