//! The test thresholds of the fault detector: the standard normal quantile and the chi-squared
//! quantile, in `f64`, computed once at configuration time (no tables, `no_std`).
//!
//! - [`normal_upper_quantile`]: `z` with `P(Z > z) = p`, Acklam's rational approximation
//!   (relative error below 1.2e-9) refined by one Halley step on `erfc`.
//! - [`chi2_upper_quantile`]: `q` with `P(chi2_k > q) = p`; exact for k = 1 (`z_{p/2}^2`) and
//!   k = 2 (`-2 ln p`), otherwise the Wilson-Hilferty cube-root approximation
//!   `q = k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3`, refined by Newton steps on the regularised
//!   incomplete gamma function so the tail probability is right to a few parts in 1e6.
use num_traits::Float;

/// `x` with `Phi(x) = p` for the standard normal, `0 < p < 1`, by Acklam's rational
/// approximation alone (relative error below 1.2e-9): a starting point for a refinement
/// ([`normal_upper_quantile`] adds a Halley step; mimu-allan's chi-squared quantile starts its
/// Newton iteration from it).
///
/// # Examples
/// ```
/// use mimu_core::fault::stats::normal_quantile_acklam;
/// assert!((normal_quantile_acklam(0.975) - 1.959963984540054).abs() < 1e-8);
/// assert!((normal_quantile_acklam(0.025) + 1.959963984540054).abs() < 1e-8);
/// ```
pub fn normal_quantile_acklam(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let plow = 0.02425;
    if p < plow {
        let q = Float::sqrt(-2.0 * Float::ln(p));
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - plow {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = Float::sqrt(-2.0 * Float::ln(1.0 - p));
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    }
}

/// `z` with `P(Z > z) = p` for the standard normal Z, `0 < p < 1` (NaN outside).
///
/// # Examples
/// ```
/// use mimu_core::fault::stats::normal_upper_quantile;
/// assert!((normal_upper_quantile(0.025) - 1.959963984540054).abs() < 1e-9);
/// assert!((normal_upper_quantile(1e-7) - 5.199337582187471).abs() < 1e-8);
/// assert!(normal_upper_quantile(0.5).abs() < 1e-12);
/// ```
pub fn normal_upper_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    let lower = p; // we want x with Phi(x) = p, then z = -x
    let x = normal_quantile_acklam(lower);
    // One Halley step: e = Phi(x) - p with Phi(x) = erfc(-x/sqrt 2)/2.
    let e = 0.5 * erfc(-x / core::f64::consts::SQRT_2) - lower;
    let u = e * Float::sqrt(2.0 * core::f64::consts::PI) * Float::exp(x * x / 2.0);
    let x = x - u / (1.0 + x * u / 2.0);
    -x
}

/// `q` with `P(chi2_k > q) = p` for `k >= 1` degrees of freedom, `0 < p < 1` (NaN outside).
///
/// # Examples
/// ```
/// use mimu_core::fault::stats::chi2_upper_quantile;
/// // tables: chi2_1(0.05) = 3.841459, chi2_10(0.01) = 23.209251; scipy: chi2_64(1e-7) = 141.0386
/// assert!((chi2_upper_quantile(1, 0.05) - 3.841458820694124).abs() < 1e-7);
/// assert!((chi2_upper_quantile(2, 0.01) - 9.210340371976182).abs() < 1e-9);
/// assert!((chi2_upper_quantile(10, 0.01) - 23.209251158954356).abs() < 1e-5);
/// let q = chi2_upper_quantile(64, 1e-7);
/// assert!((q - 141.0386).abs() < 1e-3, "{q}");
/// ```
pub fn chi2_upper_quantile(k: usize, p: f64) -> f64 {
    if k == 0 || !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    if k == 1 {
        let z = normal_upper_quantile(p / 2.0);
        return z * z;
    }
    if k == 2 {
        return -2.0 * Float::ln(p);
    }
    let kf = k as f64;
    let z = normal_upper_quantile(p);
    let h = 2.0 / (9.0 * kf);
    let mut q = kf * Float::powi(1.0 - h + z * Float::sqrt(h), 3);
    if q <= 0.0 {
        q = kf * 1e-3;
    }
    // Newton on ln Q(k/2, q/2) = ln p: d/dq Q = -f(q), the chi2 density.
    let a = kf / 2.0;
    let lg = ln_gamma(a);
    for _ in 0..20 {
        let tail = gamma_q(a, q / 2.0);
        if tail.is_nan() || tail <= 0.0 {
            break;
        }
        let ln_f = (a - 1.0) * Float::ln(q / 2.0) - q / 2.0 - lg - Float::ln(2.0);
        let step = (Float::ln(tail) - Float::ln(p)) * tail / Float::exp(ln_f);
        q += step;
        if q <= 0.0 {
            q = 1e-6;
        }
        if Float::abs(step) < 1e-10 * q {
            break;
        }
    }
    q
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, n = 9; relative error ~1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.5203681218851,
        -1259.1392167224028,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507343278686905,
        -0.13857109526572012,
        9.984_369_578_019_572e-6,
        1.5056327351493116e-7,
    ];
    if x < 0.5 {
        let pi = core::f64::consts::PI;
        return Float::ln(pi / Float::abs(Float::sin(pi * x))) - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut s = G[0];
    for (i, g) in G.iter().enumerate().skip(1) {
        s += g / (x + i as f64);
    }
    let t = x + 7.5;
    0.5 * Float::ln(2.0 * core::f64::consts::PI) + (x + 0.5) * Float::ln(t) - t + Float::ln(s)
}

/// The regularised upper incomplete gamma function Q(a, x) (series below a + 1, continued
/// fraction above; Numerical Recipes' `gammq`).
fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let lg = ln_gamma(a);
    if x < a + 1.0 {
        let mut sum = 1.0 / a;
        let mut del = sum;
        let mut ap = a;
        for _ in 0..1000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if Float::abs(del) < Float::abs(sum) * 1e-16 {
                break;
            }
        }
        1.0 - sum * Float::exp(-x + a * Float::ln(x) - lg)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if Float::abs(d) < tiny {
                d = tiny;
            }
            c = b + an / c;
            if Float::abs(c) < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if Float::abs(del - 1.0) < 1e-16 {
                break;
            }
        }
        Float::exp(-x + a * Float::ln(x) - lg) * h
    }
}

/// erfc(x) = Q(1/2, x^2) for x >= 0, 2 - erfc(-x) below.
fn erfc(x: f64) -> f64 {
    if x >= 0.0 {
        gamma_q(0.5, x * x)
    } else {
        2.0 - gamma_q(0.5, x * x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_quantile_hits_its_tail_probability() {
        for k in [3usize, 8, 32, 63, 64, 128] {
            for p in [0.5, 1e-2, 1e-4, 1e-7, 1e-9] {
                let q = chi2_upper_quantile(k, p);
                let tail = gamma_q(k as f64 / 2.0, q / 2.0);
                assert!((tail / p - 1.0).abs() < 1e-6, "k={k} p={p}: {tail}");
            }
        }
    }

    #[test]
    fn normal_quantile_roundtrip() {
        for p in [0.9, 0.5, 0.1, 1e-3, 1e-6, 1e-10] {
            let z = normal_upper_quantile(p);
            let back = 0.5 * erfc(z / core::f64::consts::SQRT_2);
            assert!((back / p - 1.0).abs() < 1e-9, "p={p}: {back}");
        }
        assert!(normal_upper_quantile(0.0).is_nan());
        assert!(chi2_upper_quantile(0, 0.1).is_nan());
    }
}
