//! Correlation of overlapping Allan variance estimates at different taus.
//!
//! A curve of 20 taus per decade reads the same data at every tau: neighbouring points are
//! nearly the same estimate, and a fit that weighs them as independent is far too sure of
//! itself. This module computes how much they share, from the noise spectrum, so that the fit
//! ([`crate::fit::weighted_fit`]) can give its coefficients the variance they have.
//!
//! For rate samples `y` at `tau0`, the overlapping Allan variance at `tau = m tau0` is
//! `s_m = (1/2) <z_m(k)^2>` (mean over `k`), with `z_m(k)` the difference of the means of the
//! next and the previous `m` samples: a filter of `y` with
//!
//! ```text
//! |H_m(u)|^2 = 4 G_m(u),   G_m(u) = sin^4(pi m u) / (m sin(pi u))^2,   u = f tau0 in [0, 1/2].
//! ```
//!
//! For Gaussian noise, `cov(a^2, b^2) = 2 cov(a, b)^2` (Isserlis), so over a record of `K`
//! terms, long against both taus, `cov(s_m, s_n) = (1 / (2 K)) sum_L R_mn(L)^2` with `R_mn` the
//! cross-covariance of `z_m` and `z_n`, and by Parseval
//! `sum_L R_mn(L)^2 = int S(u)^2 |H_m(u)|^2 |H_n(u)|^2 du` (the phases of `H_m`, `H_n` drop out
//! of the modulus). So the correlation of the two estimates is
//!
//! ```text
//! rho_mn = I_mn / sqrt(I_mm I_nn),   I_mn = int_0^{1/2} S(u)^2 G_m(u) G_n(u) du,
//! ```
//!
//! with `S(u)` the (two-sided, per unit of `u`) spectrum of the rate samples. It depends on the
//! noise: for white rate noise, the Allan variances an octave apart correlate by 0.53, ten times
//! apart by 0.047 (falling as `(tau_1 / tau_2)^(3/2)` at large ratios, since `G_n` averages to
//! `3 / (8 (n sin(pi u))^2)` over the band of `G_m`) and at the next point of a 20-per-decade
//! grid by 0.98; flicker rate noise 0.69 an octave apart; a rate random walk far more (0.89 an
//! octave apart, 0.44 ten times apart); white phase about 0.5 at any ratio. [`PowerLawSpectrum`] sums the IEEE 952 terms; white phase
//! (quantization), white rate and the rate random walk in their exact discrete forms.
//!
//! The integral is taken by Simpson's rule in three bands (for `m <= n`): `[0, K/n]` exactly
//! with [`POINTS_PER_PERIOD`] points per period `1/n` of `G_n`; `[K/n, K/m]` exactly in `G_m`
//! with `G_n` replaced by its mean over its period `3 / (8 (n sin(pi u))^2)` (when `n >= 4 m`;
//! for closer taus the first band reaches to `K/m`, since `sin^4(x) sin^4(r x)` has a mean other
//! than `(3/8)^2` for `r` = 1 and 2); beyond `K/m` both factors by their means (`35/128` for
//! `sin^8` when `m = n`), on a logarithmic grid. `K` = [`PERIODS_RESOLVED`].
use std::f64::consts::{LN_2, PI};

/// Periods of the oscillating factor integrated point by point before it is replaced by its mean.
pub const PERIODS_RESOLVED: f64 = 8.0;

/// Simpson points per period `1/n` of `sin^4(pi n u)` (whose shortest harmonic is `1/(4n)` in
/// the product of two of them: 8 points on it).
pub const POINTS_PER_PERIOD: f64 = 16.0;

/// Ratio of averaging factors from which the faster factor is replaced by its mean.
const AVERAGED_FROM_RATIO: f64 = 4.0;

/// A power-law spectrum of rate samples at `tau0_s`, as the IEEE 952 terms give it through their
/// Allan variance coefficients `sigma^2(tau) = c0 / tau^2 + c1 / tau + c2 + c3 tau` (quantization
/// `c0 = 3 Q^2`, ARW `c1 = N^2`, bias instability `c2 = (2 ln 2 / pi) B^2`, RRW `c3 = K^2 / 3`).
/// Two-sided, per unit of `u = f tau0`:
///
/// ```text
/// S(u) = (c0 / 3) 4 sin^2(pi u) / tau0^2      white phase of variance Q^2 (differenced)
///      + c1 / tau0                            white rate of variance N^2 / tau0
///      + c2 / (4 ln 2 |u|)                    flicker rate, one-sided B^2 / (pi f)
///      + 3 c3 tau0 / (4 sin^2(pi u))          rate random walk of steps K^2 tau0
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawSpectrum {
    /// `c0` \[U^2 s^2\].
    pub white_phase: f64,
    /// `c1` \[U^2 s\].
    pub white_rate: f64,
    /// `c2` \[U^2\].
    pub flicker_rate: f64,
    /// `c3` \[U^2 / s\].
    pub rate_walk: f64,
    /// The sample interval \[s\].
    pub tau0_s: f64,
}

impl PowerLawSpectrum {
    /// `S(u)` (see the type) at `u` in `(0, 1/2]`; `s_pi_u = sin(pi u)`.
    fn at(&self, u: f64, s_pi_u: f64) -> f64 {
        let s2 = s_pi_u * s_pi_u;
        let t = self.tau0_s;
        self.white_phase * 4.0 * s2 / (3.0 * t * t)
            + self.white_rate / t
            + self.flicker_rate / (4.0 * LN_2 * u)
            + 3.0 * self.rate_walk * t / (4.0 * s2)
    }
}

/// `I_mn = int_0^{1/2} S(u)^2 G_m(u) G_n(u) du` (module docs) for averaging factors `m`, `n`.
pub fn overlap_integral(s: &PowerLawSpectrum, m: u64, n: u64) -> f64 {
    Overlaps::new(s).integral(m, n)
}

/// `M_m = int_0^{1/2} S(u) G_m(u) du`, a quarter of the expected Allan variance at `m` under `s`.
pub fn mean_integral(s: &PowerLawSpectrum, m: u64) -> f64 {
    Overlaps::new(s).mean(m)
}

/// The cumulative integral `int_u^{1/2} f` on a logarithmic grid of `u` (the bands beyond
/// `K/m`, where the oscillating factors are replaced by their means and `f` is smooth).
struct Tail {
    /// `ln u` of the nodes, from `ln 1e-7` to `ln 1/2`, evenly spaced.
    ln_u: Vec<f64>,
    /// `int_{u_j}^{1/2} f` at the nodes.
    cum: Vec<f64>,
}

/// Nodes of the tail grids per factor e of `u` (Simpson on each interval with its midpoint).
const TAIL_NODES_PER_E: f64 = 8.0;

impl Tail {
    fn new(f: &impl Fn(f64) -> f64) -> Tail {
        let (lo, hi) = (1e-7f64.ln(), 0.5f64.ln());
        let k = (((hi - lo) * TAIL_NODES_PER_E).ceil() as usize).max(2);
        let h = (hi - lo) / k as f64;
        let ln_u: Vec<f64> = (0..=k).map(|j| lo + j as f64 * h).collect();
        let mut cum = vec![0.0; k + 1];
        for j in (0..k).rev() {
            cum[j] = cum[j + 1] + Self::panel(f, ln_u[j], ln_u[j + 1]);
        }
        Tail { ln_u, cum }
    }

    /// Simpson on `[t, top]` in `t = ln u` (`du = u dt`).
    fn panel(f: &impl Fn(f64) -> f64, t: f64, top: f64) -> f64 {
        let g = |t: f64| {
            let u = t.exp();
            u * f(u)
        };
        (top - t) / 6.0 * (g(t) + 4.0 * g(0.5 * (t + top)) + g(top))
    }

    /// `int_u^{1/2} f`: the node at or above `u`, plus a panel from `u` to it.
    fn from(&self, f: &impl Fn(f64) -> f64, u: f64) -> f64 {
        let t = u.ln();
        let h = self.ln_u[1] - self.ln_u[0];
        let j = (((t - self.ln_u[0]) / h).ceil().max(0.0) as usize).min(self.ln_u.len() - 1);
        let top = self.ln_u[j];
        self.cum[j] + if top > t { Self::panel(f, t, top) } else { 0.0 }
    }
}

/// The integrals of one spectrum, with the band beyond `K/m` kept as cumulative integrals
/// shared by every tau and pair: `mean / (m n)^2 int_u^{1/2} S^2 / sin^4(pi u) du` for `I_mn`,
/// `(3/8) / m^2 int_u^{1/2} S / sin^2(pi u) du` for `M_m`.
struct Overlaps<'a> {
    s: &'a PowerLawSpectrum,
    squared: Tail,
    single: Tail,
}

impl<'a> Overlaps<'a> {
    fn new(s: &'a PowerLawSpectrum) -> Self {
        Overlaps {
            s,
            squared: Tail::new(&|u| Self::over_sin4(s, u)),
            single: Tail::new(&|u| Self::over_sin2(s, u)),
        }
    }

    fn over_sin4(s: &PowerLawSpectrum, u: f64) -> f64 {
        let sp = (PI * u).sin();
        let v = s.at(u, sp);
        v * v / (sp * sp * sp * sp)
    }

    fn over_sin2(s: &PowerLawSpectrum, u: f64) -> f64 {
        let sp = (PI * u).sin();
        s.at(u, sp) / (sp * sp)
    }

    /// `M_m`.
    fn mean(&self, m: u64) -> f64 {
        let m = m.max(1) as f64;
        let u_b = (PERIODS_RESOLVED / m).min(0.5);
        let s = self.s;
        let f = |u: f64, sp: f64, a: f64, _b: f64| s.at(u, sp) * a * a * a * a / (m * m * sp * sp);
        let mut total = simpson_sines(&f, 0.0, u_b, u_b * POINTS_PER_PERIOD * m, m, m);
        if u_b < 0.5 {
            total += 0.375 / (m * m) * self.single.from(&|u| Self::over_sin2(s, u), u_b);
        }
        total
    }

    /// `I_mn`.
    fn integral(&self, m: u64, n: u64) -> f64 {
        let (m, n) = (m.min(n).max(1) as f64, m.max(n).max(1) as f64);
        let u_b = (PERIODS_RESOLVED / m).min(0.5);
        let s = self.s;
        let exact = |u: f64, sp: f64, a: f64, b: f64| {
            let v = s.at(u, sp);
            let d = sp * sp;
            v * v * (a * a * a * a / (m * m * d)) * (b * b * b * b / (n * n * d))
        };
        let mut total;
        if n < AVERAGED_FROM_RATIO * m {
            total = simpson_sines(&exact, 0.0, u_b, u_b * POINTS_PER_PERIOD * n, m, n);
        } else {
            let u_a = (PERIODS_RESOLVED / n).min(u_b);
            total = simpson_sines(&exact, 0.0, u_a, u_a * POINTS_PER_PERIOD * n, m, n);
            let half = |u: f64, sp: f64, a: f64, _b: f64| {
                let v = s.at(u, sp);
                let d = sp * sp;
                v * v * (a * a * a * a / (m * m * d)) * (0.375 / (n * n * d))
            };
            if u_b > u_a {
                total += simpson_sines(&half, u_a, u_b, (u_b - u_a) * POINTS_PER_PERIOD * m, m, n);
            }
        }
        if u_b < 0.5 {
            // both factors by their means
            let mean = if m == n { 35.0 / 128.0 } else { 0.375 * 0.375 };
            total += mean / (m * m * n * n) * self.squared.from(&|u| Self::over_sin4(s, u), u_b);
        }
        total
    }
}

/// Correlation `rho_mn` of the overlapping Allan variances at averaging factors `m` and `n`
/// under spectrum `s` (module docs).
///
/// # Examples
/// ```
/// use mimu_allan::covariance::{PowerLawSpectrum, avar_correlation};
/// let white = PowerLawSpectrum { white_phase: 0.0, white_rate: 1e-4, flicker_rate: 0.0,
///     rate_walk: 0.0, tau0_s: 0.01 };
/// assert!((avar_correlation(&white, 10, 10) - 1.0).abs() < 1e-12);
/// let octave = avar_correlation(&white, 100, 200);
/// assert!((octave - 0.53).abs() < 0.01, "{octave}");
/// ```
pub fn avar_correlation(s: &PowerLawSpectrum, m: u64, n: u64) -> f64 {
    let o = Overlaps::new(s);
    let d = (o.integral(m, m) * o.integral(n, n)).sqrt();
    if d > 0.0 { o.integral(m, n) / d } else { 0.0 }
}

/// Share of the long-record variance left with `terms` overlapping terms at `m`:
/// `sum_L (1 - |L| / K) R(L)^2 / sum_L R(L)^2 = 1 - m / (2 K)` for white rate noise (its
/// `R_mm(L) / R_mm(0)` is `1 - 3|x|/2` for `|x| = |L|/m <= 1`, `-(1 - |x|/2)` up to 2, whose
/// `int |x| r^2 / int r^2 = 1/2`), taken for every noise; at least a tenth.
fn finite_record(m: u64, terms: u64) -> f64 {
    (1.0 - m as f64 / (2.0 * terms.max(1) as f64)).max(0.1)
}

/// Equivalent degrees of freedom of the overlapping Allan variance at `m` with `terms` terms
/// under spectrum `s`: `edf = 2 E[s]^2 / var(s) = 2 K M_m^2 / (I_mm (1 - m / (2K)))`
/// (module docs; `E[s] = 4 M_m`, `var(s) = 16 I_mm (1 - m / (2K)) / K`).
///
/// For white rate noise this is `2K/3` at `m = 1` exactly (`z_k = y_k+1 - y_k`: `var(z^2) = 8`,
/// `cov(z_k^2, z_k+1^2) = 2`), where Greenhall's approximation ([`crate::edf()`]) reads 17 %
/// higher, and it agrees with Greenhall's to 0.1 % from `m` = 100 to `m = K / 10`.
///
/// # Examples
/// ```
/// use mimu_allan::covariance::{PowerLawSpectrum, long_record_edf};
/// let white = PowerLawSpectrum { white_phase: 0.0, white_rate: 1.0, flicker_rate: 0.0,
///     rate_walk: 0.0, tau0_s: 1.0 };
/// let e = long_record_edf(&white, 1, 999_999);
/// assert!((e / (2.0 * 999_999.0 / 3.0) - 1.0).abs() < 1e-3, "{e}");
/// ```
pub fn long_record_edf(s: &PowerLawSpectrum, m: u64, terms: u64) -> f64 {
    let o = Overlaps::new(s);
    let mm = o.mean(m);
    2.0 * terms as f64 * mm * mm / (o.integral(m, m) * finite_record(m, terms))
}

/// The relative covariance `cov(s_i, s_j) / (E[s_i] E[s_j])` of the overlapping Allan variances
/// at averaging factors `ms[i]` with `terms[i]` terms each, under spectrum `s`:
/// `I_ij / (M_i M_j max(K_i, K_j))`, times `sqrt(f_i f_j)` for the finite record
/// (`f = 1 - m / (2K)`, [`long_record_edf`]).
pub fn relative_covariance(s: &PowerLawSpectrum, ms: &[u64], terms: &[u64]) -> Vec<Vec<f64>> {
    let o = Overlaps::new(s);
    let k = ms.len();
    let mean: Vec<f64> = ms.iter().map(|&m| o.mean(m)).collect();
    let f: Vec<f64> = (0..k).map(|i| finite_record(ms[i], terms[i])).collect();
    let mut r = vec![vec![0.0; k]; k];
    for i in 0..k {
        for j in i..k {
            let d = mean[i] * mean[j] * terms[i].max(terms[j]).max(1) as f64;
            let v = if d > 0.0 {
                o.integral(ms[i], ms[j]) / d * (f[i] * f[j]).sqrt()
            } else {
                0.0
            };
            r[i][j] = v;
            r[j][i] = v;
        }
    }
    r
}

/// Simpson's rule over `[a, b]` with about `intervals` intervals (made even, at least 2) of
/// `f(u, sin(pi u), sin(pi m u), sin(pi n u))`, the sines stepped by rotation; at `u = 0` the
/// integrand is taken a millionth of a step inside (its limit there).
fn simpson_sines(
    f: &impl Fn(f64, f64, f64, f64) -> f64,
    a: f64,
    b: f64,
    intervals: f64,
    m: f64,
    n: f64,
) -> f64 {
    let mut k = (intervals.ceil() as usize).max(2);
    k += k % 2;
    let h = (b - a) / k as f64;
    let direct = |u: f64| f(u, (PI * u).sin(), (PI * m * u).sin(), (PI * n * u).sin());
    // (sin, cos) of pi u, pi m u, pi n u, rotated by (pi h, pi m h, pi n h) each step
    let first = if a == 0.0 {
        direct(1e-6 * h)
    } else {
        direct(a)
    };
    let start = if a == 0.0 { h } else { a };
    let mut rot = [PI, PI * m, PI * n].map(|w| (w * start).sin_cos());
    let step = [PI * h, PI * m * h, PI * n * h].map(f64::sin_cos);
    let mut sum = first;
    let i0 = usize::from(a == 0.0);
    if i0 == 0 {
        // rot is at u = a, already counted
        rot = advance(rot, step);
    }
    for i in 1..=k {
        let u = a + i as f64 * h;
        let v = f(u, rot[0].0, rot[1].0, rot[2].0);
        sum += if i == k {
            v
        } else if i % 2 == 1 {
            4.0 * v
        } else {
            2.0 * v
        };
        rot = advance(rot, step);
    }
    sum * h / 3.0
}

/// One rotation step of each (sin, cos) pair.
#[inline]
fn advance(rot: [(f64, f64); 3], step: [(f64, f64); 3]) -> [(f64, f64); 3] {
    std::array::from_fn(|j| {
        let ((s, c), (ds, dc)) = (rot[j], step[j]);
        (s * dc + c * ds, c * dc - s * ds)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sum_L R(L)^2` of two kernels acting on unit white noise (their cross-correlation).
    fn kernel_overlap(a: &[f64], b: &[f64]) -> f64 {
        let mut total = 0.0;
        for lag in -(a.len() as i64)..=(b.len() as i64) {
            let r: f64 = (0..a.len() as i64)
                .filter_map(|i| {
                    let j = i + lag;
                    (j >= 0 && (j as usize) < b.len()).then(|| a[i as usize] * b[j as usize])
                })
                .sum();
            total += r * r;
        }
        total
    }

    /// `z_m` as a kernel on the rate samples: `(1/m) (+1 x m, -1 x m)` (sign is irrelevant).
    fn rate_kernel(m: usize) -> Vec<f64> {
        (0..2 * m)
            .map(|i| if i < m { 1.0 } else { -1.0 } / m as f64)
            .collect()
    }

    /// `z_m` as a kernel on the steps of a random walk: the tail sums of [`rate_kernel`].
    fn walk_kernel(m: usize) -> Vec<f64> {
        let k = rate_kernel(m);
        (0..k.len()).map(|j| k[j..].iter().sum()).collect()
    }

    /// Parseval: `sum_L R_mn(L)^2 = 2 int_0^{1/2} S^2 |H_m|^2 |H_n|^2 du = 32 I_mn`.
    #[test]
    fn the_integral_is_the_sum_of_squared_cross_covariances() {
        let white = PowerLawSpectrum {
            white_phase: 0.0,
            white_rate: 1.0,
            flicker_rate: 0.0,
            rate_walk: 0.0,
            tau0_s: 1.0,
        };
        // steps of variance 1: 3 c3 tau0 = 1
        let walk = PowerLawSpectrum {
            white_rate: 0.0,
            rate_walk: 1.0 / 3.0,
            ..white
        };
        for (m, n) in [
            (1, 1),
            (3, 7),
            (5, 5),
            (4, 40),
            (20, 33),
            (30, 60),
            (7, 300),
        ] {
            let w = kernel_overlap(&rate_kernel(m), &rate_kernel(n));
            let i = 32.0 * overlap_integral(&white, m as u64, n as u64);
            assert!((i / w - 1.0).abs() < 2e-3, "white m {m} n {n}: {i} vs {w}");
            let w = kernel_overlap(&walk_kernel(m), &walk_kernel(n));
            let i = 32.0 * overlap_integral(&walk, m as u64, n as u64);
            assert!((i / w - 1.0).abs() < 2e-3, "walk m {m} n {n}: {i} vs {w}");
        }
    }

    /// The long-record edf against Greenhall's (Stable32's) where that is exact, long taus of a
    /// 2 h record at 200 Hz; and at m = 1 of white noise the exact `2K/3`.
    #[test]
    fn the_long_record_edf_is_greenhalls_at_long_taus() {
        use crate::{Deviation, edf};
        let base = PowerLawSpectrum {
            white_phase: 0.0,
            white_rate: 0.0,
            flicker_rate: 0.0,
            rate_walk: 0.0,
            tau0_s: 0.005,
        };
        let np = 1_440_001u64;
        for (alpha, s) in [
            (
                0,
                PowerLawSpectrum {
                    white_rate: 1.0,
                    ..base
                },
            ),
            (
                -1,
                PowerLawSpectrum {
                    flicker_rate: 1.0,
                    ..base
                },
            ),
            (
                -2,
                PowerLawSpectrum {
                    rate_walk: 1.0,
                    ..base
                },
            ),
        ] {
            for m in [100u64, 1000, 10_000, 100_000] {
                let ours = long_record_edf(&s, m, np - 2 * m);
                let greenhall = edf(Deviation::Oadev, alpha, m, np);
                assert!(
                    (ours / greenhall - 1.0).abs() < 0.015,
                    "alpha {alpha} m {m}: {ours} vs {greenhall}"
                );
            }
        }
        let white = PowerLawSpectrum {
            white_rate: 1.0,
            ..base
        };
        let k = np - 2;
        assert!((long_record_edf(&white, 1, k) / (2.0 * k as f64 / 3.0) - 1.0).abs() < 1e-6);
    }
}
