//! Choosing the UFIR horizon N: what a horizon costs in amplitude, lag and tracking error, what
//! it buys in noise, and three rules that pick it (DESIGN.md, "Choosing the horizon N_opt").
//!
//! The full-horizon polynomial UFIR filter of order K and shift p is the FIR
//! `x_n = sum_{j<N} h_j y_{n-j}` with the least-squares taps of [`crate::ufir::polynomial_taps`].
//! At frequency f (sample rate fs, `w = 2 pi f / fs`):
//!
//! ```text
//! H(f)            = sum_j h_j e^{-i w j}                       (gain |H|, phase arg H <= 0)
//! attenuation     = 1 - |H(f)|                                  (paper Fig 5)
//! lag             = -arg H(f) / (2 pi f)                        (phase delay; f -> 0: sum_j j h_j / fs)
//! tracking error  = A |1 - H(f)|                                (amplitude of x_n - truth_n, sine A sin(2 pi f t))
//! output noise    = sqrt(NPG R_t),  NPG = sum_j h_j^2           (eq 17; R_t the fused variance, eq 8)
//! random walk     = sigma_w^2 sum_l c_l^2,  c_l = sum_{j>l} h_j (truth a random walk of step std sigma_w)
//! total RMS error = sqrt(tracking^2 / 2 + NPG R_t + sigma_w^2 sum_l c_l^2)
//! ```
//!
//! The rules:
//! - [`amplitude_rule`], the paper's: the largest N whose amplitude error |1 - |H|| at the
//!   expected input stays within a bound (1 %);
//! - [`noise_rule`]: the minimum of `MSE(N) = sigma_v^2 NPG(N) + sigma_w^2 sum_l c_l^2` from the
//!   noise terms, `sigma_v = ARW sqrt(fs)`, `sigma_w = RRW / sqrt(fs)`. For K = 1 this is
//!   `sigma_v^2/N + sigma_w^2 (N-1)(2N-1)/(6N)`, minimised near
//!   `N_opt = sqrt(3 sigma_v^2/sigma_w^2 + 1/2)` ([`noise_optimum_k1`]), i.e. `N_opt / fs =
//!   sqrt(3) ARW / RRW`, the tau at the minimum of the Allan variance `N^2/tau + K^2 tau/3`;
//! - [`residual_rule`], from data alone, for the filter of shift p: with
//!   `V^2(N, p) = mean (y_{n+p} - x_n)^2` (`x_n` the estimate of time n + p),
//!   `MSE(N, p) ~ V^2(N, p) - sigma_v^2 + 2 sigma_v^2 h_{-p}` (because
//!   `E[v_{n+p} x_n] = h_{-p} sigma_v^2`, and `h_{-p} = NPG(N, p)` for a least-squares fit
//!   evaluated at a sample of its window, -(N-1) <= p <= 0; `h_{-p} = 0` for p > 0, the
//!   predicted sample is not in the window). This corrects the published rule (argmin dV/dN),
//!   which works for K = 2 but fails for K = 1.
//!
//! Host-side planning arithmetic in f64 (no heap; the residual scan is O(1) per sample per N
//! through running sums).
// Without std, `powi`/`sqrt` come from num-traits on thumbv7m; on a host target core already
// has them, so the import is unused there.
#[cfg(not(any(test, feature = "std")))]
#[allow(unused_imports)]
use num_traits::Float;

use crate::ufir::taps::LsEval;
use crate::ufir::{PolyConfig, UfirError};

const TAU: f64 = core::f64::consts::TAU;

/// Frequency response of one filter at one frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// Gain |H(f)|.
    pub gain: f64,
    /// Phase arg H(f), rad (negative = lag).
    pub phase_rad: f64,
    /// Real part of H(f).
    pub re: f64,
    /// Imaginary part of H(f).
    pub im: f64,
}

impl Response {
    /// Attenuation 1 - |H|, percent.
    pub fn attenuation_pct(&self) -> f64 {
        100.0 * (1.0 - self.gain)
    }

    /// |1 - H(f)|: the tracking error amplitude per unit input amplitude.
    pub fn error_ratio(&self) -> f64 {
        ((1.0 - self.re).powi(2) + self.im * self.im).sqrt()
    }
}

fn eval(cfg: &PolyConfig) -> Result<LsEval<f64>, UfirError> {
    cfg.validate(usize::MAX)?;
    LsEval::<f64>::new(cfg.order, cfg.horizon, cfg.shift)
}

/// H(f) of the full-horizon filter `cfg` at `f_hz` for sample rate `fs_hz`.
///
/// # Examples
/// ```
/// use mimu_core::horizon::frequency_response;
/// use mimu_core::ufir::PolyConfig;
/// // DESIGN.md: the 30-point moving average passes 99.078 % of a 0.5 Hz sine at 200 Hz
/// let r = frequency_response(&PolyConfig::default(), 0.5, 200.0).unwrap();
/// assert!((r.gain - 0.99078).abs() < 5e-6);
/// assert!((r.attenuation_pct() - 0.922).abs() < 1e-3);
/// ```
pub fn frequency_response(cfg: &PolyConfig, f_hz: f64, fs_hz: f64) -> Result<Response, UfirError> {
    let e = eval(cfg)?;
    let w = TAU * f_hz / fs_hz;
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..cfg.horizon {
        let h = e.tap(j);
        let a = w * j as f64;
        re += h * a.cos();
        im -= h * a.sin();
    }
    Ok(Response {
        gain: (re * re + im * im).sqrt(),
        phase_rad: im.atan2(re),
        re,
        im,
    })
}

/// The lag of `cfg` at `f_hz`, s: the phase delay `-arg H / (2 pi f)`; at `f_hz = 0` its limit,
/// the group delay `sum_j j h_j / fs` (for K >= 2 at p = 0 it is 0: a ramp passes unchanged).
///
/// # Examples
/// ```
/// use mimu_core::horizon::lag_s;
/// use mimu_core::ufir::PolyConfig;
/// assert!((lag_s(&PolyConfig::default(), 0.5, 200.0).unwrap() - 0.0725).abs() < 1e-9);
/// let ramp = PolyConfig { order: 2, ..PolyConfig::default() };
/// assert!(lag_s(&ramp, 0.0, 200.0).unwrap().abs() < 1e-12);
/// ```
pub fn lag_s(cfg: &PolyConfig, f_hz: f64, fs_hz: f64) -> Result<f64, UfirError> {
    if f_hz > 0.0 {
        let r = frequency_response(cfg, f_hz, fs_hz)?;
        Ok(-r.phase_rad / (TAU * f_hz))
    } else {
        let e = eval(cfg)?;
        Ok((0..cfg.horizon).map(|j| j as f64 * e.tap(j)).sum::<f64>() / fs_hz)
    }
}

/// The noise power gain `sum_j h_j^2` of the full-horizon filter (eq 17).
pub fn npg(cfg: &PolyConfig) -> Result<f64, UfirError> {
    cfg.npg::<f64>()
}

/// `sum_l c_l^2` with `c_l = sum_{j>l} h_j`: the error variance per unit step variance when the
/// truth is a random walk (for K = 1: `(N-1)(2N-1)/(6N)`).
///
/// # Examples
/// ```
/// use mimu_core::horizon::random_walk_gain;
/// use mimu_core::ufir::PolyConfig;
/// let g = random_walk_gain(&PolyConfig::default()).unwrap();
/// assert!((g - 29.0 * 59.0 / 180.0).abs() < 1e-12);
/// ```
pub fn random_walk_gain(cfg: &PolyConfig) -> Result<f64, UfirError> {
    let e = eval(cfg)?;
    let mut c: f64 = (0..cfg.horizon).map(|j| e.tap(j)).sum();
    let mut s = 0.0;
    for l in 0..cfg.horizon {
        c -= e.tap(l);
        s += c * c;
    }
    Ok(s)
}

/// The expected input of a horizon analysis and the noise it sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scenario {
    /// Sample rate fs, Hz.
    pub rate_hz: f64,
    /// Frequency F of the expected sine input, Hz (`None`: no deterministic input).
    pub freq_hz: Option<f64>,
    /// Amplitude A of the expected sine, deg/s.
    pub amplitude_dps: f64,
    /// Per-sample variance of the fused rate R_t, (deg/s)^2 (`None`: unknown).
    pub fused_variance_dps2: Option<f64>,
    /// Per-step variance of the fused rate random walk sigma_w^2 = RRW^2 / fs, (deg/s)^2
    /// (`None` or 0: unknown or absent).
    pub walk_variance_dps2: Option<f64>,
}

/// One horizon's figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// N, samples.
    pub horizon: usize,
    /// Attenuation at F, percent (`None` without F).
    pub attenuation_pct: Option<f64>,
    /// Lag at F (or the group delay without F), ms.
    pub lag_ms: f64,
    /// Tracking error amplitude at F and A, deg/s (`None` without F).
    pub tracking_error_dps: Option<f64>,
    /// Output noise sqrt(NPG R_t), deg/s (`None` without R_t).
    pub noise_std_dps: Option<f64>,
    /// The noise power gain.
    pub npg: f64,
    /// `sum_l c_l^2` (random-walk error gain).
    pub walk_gain: f64,
    /// Predicted total RMS error, deg/s: the terms that are known
    /// (`None` if none is: neither F nor R_t).
    pub rms_error_dps: Option<f64>,
}

/// The figures of the filter `cfg` under `s`.
///
/// # Examples
/// ```
/// use mimu_core::horizon::{candidate, Scenario};
/// use mimu_core::ufir::PolyConfig;
/// let s = Scenario { rate_hz: 200.0, freq_hz: Some(0.5), amplitude_dps: 45.0,
///                    fused_variance_dps2: None, walk_variance_dps2: None };
/// let c = candidate(&PolyConfig::default(), &s).unwrap();
/// // DESIGN.md: N = 30 lags 72.5 ms, a 10.19 deg/s tracking error
/// assert!((c.lag_ms - 72.5).abs() < 1e-6);
/// assert!((c.tracking_error_dps.unwrap() - 10.19).abs() < 0.005);
/// ```
pub fn candidate(cfg: &PolyConfig, s: &Scenario) -> Result<Candidate, UfirError> {
    let g = npg(cfg)?;
    let walk_gain = random_walk_gain(cfg)?;
    let f = s.freq_hz.filter(|f| *f > 0.0);
    let resp = match f {
        Some(f) => Some(frequency_response(cfg, f, s.rate_hz)?),
        None => None,
    };
    let lag = lag_s(cfg, f.unwrap_or(0.0), s.rate_hz)?;
    let tracking = resp.map(|r| r.error_ratio() * s.amplitude_dps);
    let noise = s.fused_variance_dps2.map(|r| (g * r).sqrt());
    let walk = s.walk_variance_dps2.unwrap_or(0.0) * walk_gain;
    let rms = match (tracking, noise) {
        (None, None) => None,
        (t, n) => Some((t.map_or(0.0, |t| t * t / 2.0) + n.map_or(0.0, |n| n * n) + walk).sqrt()),
    };
    Ok(Candidate {
        horizon: cfg.horizon,
        attenuation_pct: resp.map(|r| r.attenuation_pct()),
        lag_ms: lag * 1e3,
        tracking_error_dps: tracking,
        noise_std_dps: noise,
        npg: g,
        walk_gain,
        rms_error_dps: rms,
    })
}

/// The paper's rule: scanning `candidates` in increasing N, the last N before the amplitude
/// error |attenuation| first exceeds `max_attenuation_pct` (so every shorter horizon also
/// passes). The magnitude counts because K >= 2 filters overshoot (gain above 1, negative
/// attenuation) below their cut-off. `None` when no
/// candidate has an attenuation (no F) or the first already fails.
///
/// # Examples
/// ```
/// use mimu_core::horizon::{amplitude_rule, candidate, Scenario};
/// use mimu_core::ufir::PolyConfig;
/// let s = Scenario { rate_hz: 200.0, freq_hz: Some(0.5), amplitude_dps: 45.0,
///                    fused_variance_dps2: None, walk_variance_dps2: None };
/// let c: Vec<_> = (2..=60).map(|n| candidate(&PolyConfig { horizon: n, ..PolyConfig::default() }, &s).unwrap()).collect();
/// assert_eq!(amplitude_rule(&c, 1.0), Some(31)); // N = 30 loses 0.92 %, N = 32 1.04 %
/// ```
pub fn amplitude_rule(candidates: &[Candidate], max_attenuation_pct: f64) -> Option<usize> {
    let mut best = None;
    for c in candidates {
        match c.attenuation_pct {
            Some(a) if a.abs() <= max_attenuation_pct => best = Some(c.horizon),
            _ => break,
        }
    }
    best
}

/// The noise-statistics rule: the N of `candidates` minimising
/// `sigma_v^2 NPG(N) + sigma_w^2 sum_l c_l^2`. `None` unless both variances are known and
/// positive (with no random walk the longest horizon always wins: nothing to balance).
pub fn noise_rule(candidates: &[Candidate], sigma_v2: f64, sigma_w2: f64) -> Option<usize> {
    if !(sigma_v2 > 0.0 && sigma_w2 > 0.0 && sigma_v2.is_finite() && sigma_w2.is_finite()) {
        return None;
    }
    candidates
        .iter()
        .map(|c| (c.horizon, sigma_v2 * c.npg + sigma_w2 * c.walk_gain))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(n, _)| n)
}

/// The closed-form K = 1 optimum `N_opt = sqrt(3 sigma_v^2 / sigma_w^2 + 1/2)` (samples).
///
/// # Examples
/// ```
/// let n = mimu_core::horizon::noise_optimum_k1(1.0, 3.0 / 900.0);
/// assert!((n - 900.5f64.sqrt()).abs() < 1e-12);
/// ```
pub fn noise_optimum_k1(sigma_v2: f64, sigma_w2: f64) -> f64 {
    (3.0 * sigma_v2 / sigma_w2 + 0.5).sqrt()
}

/// The tau (s) at the minimum of the Allan variance `ARW^2/tau + RRW^2 tau/3`:
/// `sqrt(3) ARW / RRW`.
///
/// # Examples
/// ```
/// let t = mimu_core::horizon::allan_minimum_tau_s(0.01, 1e-4);
/// assert!((t - 3f64.sqrt() * 100.0).abs() < 1e-9);
/// ```
pub fn allan_minimum_tau_s(arw_deg_per_sqrt_s: f64, rrw_dps_per_sqrt_s: f64) -> f64 {
    3f64.sqrt() * arw_deg_per_sqrt_s / rrw_dps_per_sqrt_s
}

/// Samples after which the running sums are recomputed exactly.
const RESYNC: usize = 4096;

/// The shortest horizon the filter of order K and shift p accepts ([`PolyConfig::validate`]):
/// `N > K` and `p >= -(N-1)`, i.e. `N >= max(K + 1, 1 - p)` (a smoothing shift needs
/// `N > |p|`).
///
/// # Examples
/// ```
/// use mimu_core::horizon::shortest_horizon;
/// assert_eq!(shortest_horizon(1, 0), 2);
/// assert_eq!(shortest_horizon(1, -15), 16);
/// assert_eq!(shortest_horizon(3, 5), 4);
/// ```
pub fn shortest_horizon(order: usize, shift: i32) -> usize {
    (order + 1).max(1 + shift.min(0).unsigned_abs() as usize)
}

/// The data-driven MSE estimate of the filter `cfg` (order K, horizon N, shift p) on
/// measurements `y` with white-noise variance `sigma_v2`.
///
/// With `y_n = s_n + v_n` (v white, variance `sigma_v^2`, independent of the motion s), the
/// filter's output `x_n = sum_{j<N} h_j y_{n-j}` estimates `s_{n+p}`; its error is
/// `e_n = x_n - s_{n+p}` and the residual against the measurement of that time is
/// `r_n = y_{n+p} - x_n = v_{n+p} - e_n`, so
///
/// ```text
/// V^2(N, p) = E r_n^2 = sigma_v^2 - 2 E[v_{n+p} e_n] + MSE(N, p)
/// E[v_{n+p} e_n] = h_{-p} sigma_v^2          (-(N-1) <= p <= 0: the tap on y_{n+p})
///                = 0                         (p > 0: y_{n+p} is not in the window)
/// MSE(N, p)      = V^2(N, p) - sigma_v^2 + 2 sigma_v^2 h_{-p}
/// ```
///
/// For a least-squares fit evaluated at one of its own samples (`u_p = u_j` at `j = -p`),
/// `h_{-p} = phi(u_p)^T A^-1 phi(u_p) = sum_j h_j^2 = NPG(N, p)`. Of the MSE,
/// `sigma_v^2 NPG(N, p)` is the noise the filter passes and the rest the error of its lag on
/// the motion. For K = 1 (`h_j = 1/N`) a linear trend `s_n = a n` is estimated with the bias
/// `-a ((N-1)/2 + p)`: none at the centred `p = -(N-1)/2`.
///
/// `V^2` is the mean over the window ends `n` from `first` (`>= N - 1`; pass the largest
/// candidate's N - 1 so every horizon is scored on the same samples) to the last with
/// `n + p` in `y`. Returns `None` if no sample is scored.
///
/// # Examples
/// ```
/// use mimu_core::horizon::residual_mse;
/// use mimu_core::ufir::PolyConfig;
/// // a noiseless ramp: the K = 2 filter has no residual, so the estimate is 2 sigma_v^2 NPG - sigma_v^2
/// let y: Vec<f64> = (0..200).map(|k| 0.5 * k as f64).collect();
/// let cfg = PolyConfig { order: 2, horizon: 10, shift: 0 };
/// let m = residual_mse(&y, &cfg, 0.0, 9).unwrap().unwrap();
/// assert!(m.abs() < 1e-18);
/// // the centred moving average (K = 1, N = 11, p = -5) has no lag on a ramp either
/// let centred = PolyConfig { order: 1, horizon: 11, shift: -5 };
/// assert!(residual_mse(&y, &centred, 0.0, 10).unwrap().unwrap() < 1e-18);
/// // while at p = 0 it lags (N-1)/2 = 5 samples: 2.5 units of the ramp
/// let lagging = PolyConfig { shift: 0, ..centred };
/// assert!((residual_mse(&y, &lagging, 0.0, 10).unwrap().unwrap() - 6.25).abs() < 1e-9);
/// ```
pub fn residual_mse(
    y: &[f64],
    cfg: &PolyConfig,
    sigma_v2: f64,
    first: usize,
) -> Result<Option<f64>, UfirError> {
    let e = eval(cfg)?;
    let n = cfg.horizon;
    let p = i64::from(cfg.shift);
    let first = first.max(n - 1);
    // the window ends whose target n + p is a sample of y (n + p >= 0 as p >= -(N-1))
    let ahead = p.max(0) as usize;
    if y.len() <= first + ahead {
        return Ok(None);
    }
    let ends = first..y.len() - ahead;
    // h_j = c0 + c1 j + c2 j^2 exactly (degree K - 1 in j)
    let (h0, h1, h2) = (e.tap(0), e.tap(1), if n > 2 { e.tap(2) } else { 0.0 });
    let (c0, c1, c2) = match cfg.order {
        1 => (h0, 0.0, 0.0),
        2 => (h0, h1 - h0, 0.0),
        _ => {
            let c2 = (h2 - 2.0 * h1 + h0) / 2.0;
            (h0, h1 - h0 - c2, c2)
        }
    };
    let nf = n as f64;
    let exact = |end: usize| {
        // sums over the window ending at `end` (inclusive), j = 0 newest
        let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
        for j in 0..n {
            let v = y[end - j];
            let jf = j as f64;
            s0 += v;
            s1 += jf * v;
            s2 += jf * jf * v;
        }
        (s0, s1, s2)
    };
    let (mut s0, mut s1, mut s2) = exact(first);
    let mut sum = 0.0;
    let mut count = 0usize;
    for end in ends {
        if end > first {
            if (end - first).is_multiple_of(RESYNC) {
                (s0, s1, s2) = exact(end);
            } else {
                let old = y[end - n];
                let new = y[end];
                let (o0, o1) = (s0, s1);
                s0 = o0 + new - old;
                s1 = o1 + o0 - nf * old;
                s2 = s2 + 2.0 * o1 + o0 - nf * nf * old;
            }
        }
        let x = c0 * s0 + c1 * s1 + c2 * s2;
        // the measurement of the time x estimates
        let r = y[(end as i64 + p) as usize] - x;
        sum += r * r;
        count += 1;
    }
    let v2 = sum / count as f64;
    // h_{-p}: the tap on y_{n+p} (= NPG(N, p) for -(N-1) <= p <= 0), none when predicting
    let h_target = if p <= 0 { e.tap((-p) as usize) } else { 0.0 };
    Ok(Some(v2 - sigma_v2 + 2.0 * sigma_v2 * h_target))
}

/// The residual rule: over `horizons` (increasing; each valid for `shift`, at least
/// [`shortest_horizon`]), the N minimising the summed [`residual_mse`] of the filter of order
/// `order` and shift `shift` over every channel in `channels` (e.g. the three fused axes, each
/// with its own sigma_v^2), all scored on the same samples. Returns the N and its MSE estimate;
/// `None` if the data are too short for the longest horizon.
pub fn residual_rule(
    channels: &[(&[f64], f64)],
    order: usize,
    shift: i32,
    horizons: &[usize],
) -> Result<Option<(usize, f64)>, UfirError> {
    let first = horizons
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .saturating_sub(1);
    let mut best: Option<(usize, f64)> = None;
    for &n in horizons {
        let cfg = PolyConfig {
            order,
            horizon: n,
            shift,
        };
        let mut total = 0.0;
        for (y, s2) in channels {
            match residual_mse(y, &cfg, *s2, first)? {
                Some(m) => total += m,
                None => return Ok(None),
            }
        }
        if best.is_none_or(|(_, b)| total < b) {
            best = Some((n, total));
        }
    }
    Ok(best)
}
