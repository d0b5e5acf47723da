//! Closed-form predictions the simulated results are checked against.

/// Inverse-variance (MMSE, eqs 8-9) prediction of the fused noise level from each sensor's:
/// `(sum_i s_i^-2)^(-1/2)`. Works for ARW (deg/sqrt(s)) and per-sample std (deg/s) alike.
///
pub fn inverse_variance(levels: &[f64]) -> f64 {
    levels.iter().map(|s| s.powi(-2)).sum::<f64>().powf(-0.5)
}

/// Gain of the N-point moving average (the K = 1 UFIR filter) at frequency `f_hz`, sample rate
/// `fs_hz`: `|sin(pi f N / fs) / (N sin(pi f / fs))|`.
pub fn moving_average_gain(n: usize, f_hz: f64, fs_hz: f64) -> f64 {
    let x = std::f64::consts::PI * f_hz / fs_hz;
    ((n as f64 * x).sin() / (n as f64 * x.sin())).abs()
}

/// Group delay of the N-point moving average, s: `(N - 1) / (2 fs)`.
pub fn moving_average_delay_s(n: usize, fs_hz: f64) -> f64 {
    (n as f64 - 1.0) / (2.0 * fs_hz)
}

/// The factor by which an N-point moving average lowers the Allan deviation of white noise at
/// `tau = m / fs`: `sqrt(sum c_k^2 / sum d_k^2)` with `d` the Allan kernel (`-1/m` on m samples,
/// then `+1/m` on m samples) and `c = h * d`, `h` the averaging taps `1/N`. (The Allan variance of
/// a linear filter's output of white noise is `sigma^2 / 2 sum c_k^2`.)
pub fn moving_average_allan_factor(n: usize, m: usize) -> f64 {
    let d: Vec<f64> = (0..2 * m)
        .map(|k| if k < m { -1.0 } else { 1.0 } / m as f64)
        .collect();
    let mut c = vec![0.0; 2 * m + n - 1];
    for (k, dk) in d.iter().enumerate() {
        for j in 0..n {
            c[k + j] += dk / n as f64;
        }
    }
    let sc: f64 = c.iter().map(|v| v * v).sum();
    let sd: f64 = d.iter().map(|v| v * v).sum();
    (sc / sd).sqrt()
}

/// A least-squares fit `y = a sin(w t) + b cos(w t) + c`, returned as amplitude `sqrt(a^2 + b^2)`
/// and phase `atan2(b, a)` (so `y = A sin(w t + phi) + c`).
pub fn fit_sine(t_s: &[f64], y: &[f64], f_hz: f64) -> (f64, f64) {
    let w = std::f64::consts::TAU * f_hz;
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (t, v) in t_s.iter().zip(y) {
        let row = [(w * t).sin(), (w * t).cos(), 1.0];
        for i in 0..3 {
            r[i] += row[i] * v;
            for j in 0..3 {
                m[i][j] += row[i] * row[j];
            }
        }
    }
    // the normal equations (well conditioned for a sampled sine) by the core's inverse
    let x = mimu_core::linalg::inverse(&m)
        .map_or([f64::NAN; 3], |inv| mimu_core::linalg::mul_vec(&inv, &r));
    ((x[0] * x[0] + x[1] * x[1]).sqrt(), x[1].atan2(x[0]))
}

/// Sample mean and standard deviation (n - 1).
/// (The core's Welford accumulator; the std of one value is 0.)
pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    let mut w = mimu_core::calib::Welford::<f64>::new();
    for &x in xs {
        w.push(x);
    }
    (w.mean().unwrap_or(f64::NAN), w.std().unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_gain_matches_design_notes() {
        // DESIGN.md: fs = 200 Hz, 0.5 Hz: N = 15 -> 0.99770, N = 30 -> 0.99078.
        assert!((moving_average_gain(15, 0.5, 200.0) - 0.99770).abs() < 5e-6);
        assert!((moving_average_gain(30, 0.5, 200.0) - 0.99078).abs() < 5e-6);
        assert!((moving_average_delay_s(30, 200.0) - 0.0725).abs() < 1e-12);
    }

    #[test]
    fn allan_factor_of_the_moving_average() {
        assert!((moving_average_allan_factor(1, 200) - 1.0).abs() < 1e-12);
        // N = 2, m = 1 by hand: y_k = (w_k + w_{k-1}) / 2, (y_1 - y_0) = (w_1 - w_-1) / 2,
        // so the Allan variance is 1/4 of the unfiltered one.
        assert!((moving_average_allan_factor(2, 1) - 0.5).abs() < 1e-15);
        // Brute force against a long filtered white sequence would be slow; check the limit:
        // for m >> N the factor tends to 1 - N/(6m) roughly; N = 30, m = 200 -> about 0.97.
        let f = moving_average_allan_factor(30, 200);
        assert!(f > 0.95 && f < 0.99, "{f}");
        assert!(moving_average_allan_factor(30, 2000) > f);
    }

    #[test]
    fn sine_fit_recovers_amplitude_and_phase() {
        let t: Vec<f64> = (0..4000).map(|k| k as f64 / 200.0).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 45.0 * (std::f64::consts::PI * t - 0.3).sin() + 1.5)
            .collect();
        let (a, p) = fit_sine(&t, &y, 0.5);
        assert!((a - 45.0).abs() < 1e-9 && (p + 0.3).abs() < 1e-12);
        assert!((inverse_variance(&[1.0; 4]) - 0.5).abs() < 1e-15);
    }
}
