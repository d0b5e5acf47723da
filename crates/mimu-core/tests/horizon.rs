//! Horizon selection: DESIGN.md's table (fs = 200 Hz, 0.5 Hz, 45 deg/s) and the three rules on
//! simulated data with a known optimum.
mod common;

use common::Rng;
use mimu_core::horizon::{
    Scenario, amplitude_rule, candidate, frequency_response, noise_optimum_k1, noise_rule,
    residual_mse, residual_rule, shortest_horizon,
};
use mimu_core::ufir::{PolyConfig, PolyUfirVec};

fn cfg(order: usize, horizon: usize) -> PolyConfig {
    PolyConfig {
        order,
        horizon,
        shift: 0,
    }
}

const SINE: Scenario = Scenario {
    rate_hz: 200.0,
    freq_hz: Some(0.5),
    amplitude_dps: 45.0,
    fused_variance_dps2: Some(1.0),
    walk_variance_dps2: None,
};

#[test]
fn design_table_of_the_moving_average() {
    // N, gain, group delay (ms), tracking error amplitude (deg/s), white-noise std ratio
    let table = [
        (15, 0.99770, 35.0, 4.94, 3.87),
        (20, 0.99590, 47.5, 6.70, 4.47),
        (25, 0.99360, 60.0, 8.45, 5.00),
        (30, 0.99078, 72.5, 10.19, 5.48),
    ];
    for (n, gain, delay_ms, err, ratio) in table {
        let c = candidate(&cfg(1, n), &SINE).unwrap();
        let g = frequency_response(&cfg(1, n), 0.5, 200.0).unwrap().gain;
        assert!((g - gain).abs() < 5e-6, "N = {n}: gain {g}");
        assert!((c.attenuation_pct.unwrap() - 100.0 * (1.0 - gain)).abs() < 5e-4);
        assert!(
            (c.lag_ms - delay_ms).abs() < 1e-6,
            "N = {n}: lag {}",
            c.lag_ms
        );
        assert!(
            (c.tracking_error_dps.unwrap() - err).abs() < 0.005,
            "N = {n}: {}",
            c.tracking_error_dps.unwrap()
        );
        assert!((1.0 / c.noise_std_dps.unwrap() - ratio).abs() < 0.005);
        // rms = sqrt(err^2 / 2 + NPG R_t)
        let rms = (err * err / 2.0 + 1.0 / n as f64).sqrt();
        assert!((c.rms_error_dps.unwrap() - rms).abs() < 0.005);
    }
    // the paper's N = 30 output at 45 deg/s: 44.58 deg/s
    let g30 = frequency_response(&cfg(1, 30), 0.5, 200.0).unwrap().gain;
    assert!((45.0 * g30 - 44.58).abs() < 0.01);
    // DESIGN.md: the ramp model at N = 30 cuts the error to about 0.75 deg/s at NPG 0.127
    let r = candidate(&cfg(2, 30), &SINE).unwrap();
    assert!((r.tracking_error_dps.unwrap() - 0.75).abs() < 0.01, "{r:?}");
    assert!((r.npg - 0.127).abs() < 5e-4);
    // ten times the amplitude loss: 10.19 deg/s of error against 0.41 deg/s of amplitude
    let ma = candidate(&cfg(1, 30), &SINE).unwrap();
    assert!(ma.tracking_error_dps.unwrap() > 10.0 * 45.0 * (1.0 - g30));
}

#[test]
fn amplitude_rule_is_the_largest_passing_horizon() {
    let c: Vec<_> = (2..=100)
        .map(|n| candidate(&cfg(1, n), &SINE).unwrap())
        .collect();
    let n = amplitude_rule(&c, 1.0).unwrap();
    assert!(c[n - 2].attenuation_pct.unwrap() <= 1.0);
    assert!(c[n - 1].attenuation_pct.unwrap() > 1.0);
    assert_eq!(amplitude_rule(&c, 1e-9), None);
    let none = Scenario {
        freq_hz: None,
        ..SINE
    };
    let c: Vec<_> = (2..=10)
        .map(|n| candidate(&cfg(1, n), &none).unwrap())
        .collect();
    assert_eq!(amplitude_rule(&c, 1.0), None);
    assert!(c.iter().all(|c| c.tracking_error_dps.is_none()));
}

/// A random-walk truth x (step std sigma_w) measured with white noise sigma_v.
fn walk(len: usize, sigma_v: f64, sigma_w: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let mut x = 0.0;
    let mut truth = Vec::with_capacity(len);
    let mut y = Vec::with_capacity(len);
    for _ in 0..len {
        x += sigma_w * rng.normal();
        truth.push(x);
        y.push(x + sigma_v * rng.normal());
    }
    (truth, y)
}

/// The empirical MSE of the filter against the truth, scored from sample `first` on.
fn true_mse(y: &[f64], truth: &[f64], c: PolyConfig, first: usize) -> f64 {
    let mut f = PolyUfirVec::<f64>::new(c).unwrap();
    let mut s = 0.0;
    for (k, (v, t)) in y.iter().zip(truth).enumerate() {
        let e = f.push(*v);
        if k >= first {
            s += (e - t).powi(2);
        }
    }
    s / (y.len() - first) as f64
}

#[test]
fn residual_rule_finds_the_true_optimum_within_one_sample() {
    // 1.6 M samples: the MSE minimum is flat (curvature 2 sigma_v^2 / N^3), so a shorter record
    // moves the empirical optimum by its own noise.
    let (sigma_v, len) = (1.0, 1_600_000);
    // K = 1: N_opt ~ sqrt(3 sv^2 / sw^2 + 1/2) = 30; K = 2 with sigma_w = 0.2: N_opt = 26
    for (order, sigma_w, range) in [(1, 0.0577, 8..=70), (2, 0.2, 8..=70)] {
        let (truth, y) = walk(len, sigma_v, sigma_w, 17 + order as u64);
        let horizons: Vec<usize> = range.collect();
        let first = *horizons.last().unwrap() - 1;
        let (n_res, mse) = residual_rule(&[(&y, sigma_v * sigma_v)], order, 0, &horizons)
            .unwrap()
            .unwrap();
        // the true optimum, searched around the pick (the direct filter is O(N) per sample)
        let (n_true, mse_true) = (n_res - 8..=n_res + 8)
            .map(|n| (n, true_mse(&y, &truth, cfg(order, n), first)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            n_true.abs_diff(n_res) < 8,
            "K = {order}: optimum at the edge"
        );
        assert!(
            n_res.abs_diff(n_true) <= 1,
            "K = {order}: residual rule {n_res}, true optimum {n_true}"
        );
        assert!((mse / mse_true - 1.0).abs() < 0.03, "{mse} vs {mse_true}");
        // the noise rule from the same statistics lands there too
        let cands: Vec<_> = horizons
            .iter()
            .map(|&n| candidate(&cfg(order, n), &SINE).unwrap())
            .collect();
        let n_noise = noise_rule(&cands, sigma_v * sigma_v, sigma_w * sigma_w).unwrap();
        assert!(
            n_noise.abs_diff(n_true) <= 2,
            "K = {order}: noise rule {n_noise}, true {n_true}"
        );
        if order == 1 {
            let closed = noise_optimum_k1(1.0, sigma_w * sigma_w);
            assert!(
                (closed - n_noise as f64).abs() <= 1.0,
                "{closed} vs {n_noise}"
            );
        }
    }
    assert_eq!(noise_rule(&[], 1.0, 0.0), None);
}

/// [`true_mse`] of the shifted filter: its output on the push of sample k estimates time
/// k + p, scored for the window ends k from `first` whose target k + p is in the data.
fn true_mse_shifted(y: &[f64], truth: &[f64], c: PolyConfig, first: usize) -> f64 {
    let mut f = PolyUfirVec::<f64>::new(c).unwrap();
    let p = i64::from(c.shift);
    let (mut s, mut count) = (0.0, 0usize);
    for (k, v) in y.iter().enumerate() {
        let e = f.push(*v);
        let target = k as i64 + p;
        if k >= first && (target as usize) < truth.len() {
            s += (e - truth[target as usize]).powi(2);
            count += 1;
        }
    }
    s / count as f64
}

#[test]
fn residual_rule_with_a_shift_finds_the_true_optimum_of_that_shift() {
    // The estimate of time n + p: the residual is taken against y_{n+p} and the noise it shares
    // with the estimate is h_{-p} sigma_v^2 (NPG for p <= 0, none for p > 0). A p = 0 scan
    // would pick another N (and, for p < 0, horizons the filter refuses).
    let (sigma_v, len) = (1.0, 1_600_000);
    for (order, shift, sigma_w) in [(1, -10i32, 0.0577), (1, 3, 0.0577), (2, -12, 0.2)] {
        let (truth, y) = walk(len, sigma_v, sigma_w, 31 + shift.unsigned_abs() as u64);
        let horizons: Vec<usize> = (shortest_horizon(order, shift)..=80).collect();
        let first = *horizons.last().unwrap() - 1;
        let (n_res, mse) = residual_rule(&[(&y, sigma_v * sigma_v)], order, shift, &horizons)
            .unwrap()
            .unwrap();
        let c = |n| PolyConfig {
            order,
            horizon: n,
            shift,
        };
        let lo = n_res.saturating_sub(8).max(horizons[0]);
        let (n_true, mse_true) = (lo..=n_res + 8)
            .map(|n| (n, true_mse_shifted(&y, &truth, c(n), first)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            n_res.abs_diff(n_true) <= 2,
            "K = {order} p = {shift}: residual rule {n_res}, true optimum {n_true}"
        );
        // the estimate is of the shifted filter's own error
        let at_pick = true_mse_shifted(&y, &truth, c(n_res), first);
        assert!(
            (mse / at_pick - 1.0).abs() < 0.04 && at_pick / mse_true < 1.01,
            "K = {order} p = {shift}: {mse} vs {at_pick} (best {mse_true})"
        );
        // the unshifted scan's optimum is not this shift's
        let (n_p0, _) = residual_rule(&[(&y, 1.0)], order, 0, &horizons)
            .unwrap()
            .unwrap();
        let unshifted = true_mse_shifted(&y, &truth, c(n_p0.max(horizons[0])), first);
        eprintln!(
            "K = {order} p = {shift}: rule N = {n_res} (MSE {mse:.4}, true {at_pick:.4}), true optimum N = {n_true} ({mse_true:.4}); p = 0 scan N = {n_p0} ({unshifted:.4})"
        );
    }
    assert!(
        residual_rule(&[(&[0.0; 100][..], 1.0)], 1, -15, &[10]).is_err(),
        "N = 10 cannot reach 15 samples back"
    );
}

#[test]
fn published_derivative_rule_fails_for_k1_but_the_corrected_one_does_not() {
    // argmin dV/dN (the published rule) against the corrected MSE estimate, K = 1.
    let (truth, y) = walk(200_000, 1.0, 0.0577, 5);
    let horizons: Vec<usize> = (4..=70).collect();
    let first = 69;
    let v2: Vec<f64> = horizons
        .iter()
        .map(|&n| residual_mse(&y, &cfg(1, n), 0.0, first).unwrap().unwrap())
        .collect();
    let d_argmin = (1..v2.len())
        .min_by(|&a, &b| (v2[a] - v2[a - 1]).total_cmp(&(v2[b] - v2[b - 1])))
        .map(|i| horizons[i])
        .unwrap();
    let n_true = horizons
        .iter()
        .map(|&n| (n, true_mse(&y, &truth, cfg(1, n), first)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
        .0;
    let (n_res, _) = residual_rule(&[(&y, 1.0)], 1, 0, &horizons)
        .unwrap()
        .unwrap();
    assert!(
        n_res.abs_diff(n_true) <= 3,
        "residual rule {n_res}, true {n_true}"
    );
    assert!(
        d_argmin.abs_diff(n_true) > 5,
        "derivative rule {d_argmin}, true {n_true}"
    );
}

#[test]
fn amplitude_rule_counts_overshoot_of_the_ramp_filter() {
    // K = 2 overshoots at 0.5 Hz (gain above 1): the bound is on |attenuation|
    let c: Vec<_> = (3..=80)
        .map(|n| candidate(&cfg(2, n), &SINE).unwrap())
        .collect();
    assert!(c.iter().any(|c| c.attenuation_pct.unwrap() < -1.0));
    let n = amplitude_rule(&c, 1.0).unwrap();
    let at = |n: usize| c[n - 3].attenuation_pct.unwrap();
    assert!(
        at(n).abs() <= 1.0 && at(n + 1).abs() > 1.0,
        "N = {n}: {}",
        at(n)
    );
}
