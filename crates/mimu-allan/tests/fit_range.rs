//! The weighted fit's range on exact curves: behind a first-order low-pass filter (white noise
//! through `1 / (1 + s T)`, whose Allan variance is known in closed form) it leaves out the short
//! taus where the curve bends below the white-noise line, says why, reads N and the attenuation
//! `A = 3 N^2 T / 2`; on a curve the model cannot describe it says so and widens the intervals.
use mimu_allan::analysis::Point;
use mimu_allan::fit::{TermUnits, weighted_fit};
use mimu_allan::noise_id::NoiseIdMethod;

const N: f64 = 0.01;
const T_S: f64 = 0.005;

/// Allan variance of white rate noise of PSD N^2 through a first-order low-pass of time
/// constant T: `N^2 / tau [1 - T / (2 tau) (3 - 4 e^(-tau/T) + e^(-2 tau/T))]`.
fn filtered_white(tau: f64) -> f64 {
    let r = tau / T_S;
    N * N / tau * (1.0 - (3.0 - 4.0 * (-r).exp() + (-2.0 * r).exp()) / (2.0 * r))
}

/// 20 taus per decade from 5 ms to 1000 s, edf of a 2 h white-noise log.
fn curve(avar: impl Fn(f64) -> f64) -> Vec<Point> {
    (0..=106)
        .map(|j| {
            let t = 0.005 * 10f64.powf(j as f64 / 20.0);
            let d = avar(t).sqrt();
            Point {
                m: (t * 200.0).round() as u64,
                tau_s: t,
                dev: d,
                n: (1_440_000.0 - 2.0 * t * 200.0) as u64,
                ci_low: 0.99 * d,
                ci_high: 1.01 * d,
                alpha: 0,
                edf: 0.7 * 7200.0 / t,
                noise_id: NoiseIdMethod::Lag1Acf,
            }
        })
        .collect()
}

#[test]
fn short_taus_behind_a_filter_are_left_out_with_the_reason() {
    let units = TermUnits::for_rate_unit("deg/s");
    let f = weighted_fit(&curve(filtered_white), 0.683, &units);
    let n = f.arw.value.unwrap();
    assert!((n / N - 1.0).abs() < 0.005, "ARW {n}");
    assert!(f.arw.ci_low.unwrap() <= N && N <= f.arw.ci_high.unwrap());
    let r = f.fit_range.as_ref().unwrap();
    assert!(r.tau_min_s > 0.005 && r.tau_min_s < 0.2, "{r:?}");
    assert!(!r.left_out.is_empty());
    assert!(r.left_out.iter().all(|l| l.tau_s < r.tau_min_s));
    assert!(
        r.left_out[0].reason.contains("short end"),
        "{:?}",
        r.left_out[0]
    );
    assert_eq!(r.points_used + r.left_out.len(), 107);
    let a = r.filter_attenuation.unwrap();
    assert!((a / (1.5 * N * N * T_S) - 1.0).abs() < 0.2, "A {a}");
    assert!(f.quantization.value.is_none());
    assert!(
        f.quantization
            .reason
            .as_deref()
            .unwrap()
            .contains("below the white-noise line")
    );
    // the ideal curve: nothing left out, and the same N
    let ideal = weighted_fit(&curve(|t| N * N / t), 0.683, &units);
    let ri = ideal.fit_range.unwrap();
    assert!(ri.left_out.is_empty() && ri.model_holds, "{ri:?}");
    assert!((ideal.arw.value.unwrap() / N - 1.0).abs() < 1e-6);
}

#[test]
fn a_curve_the_model_does_not_describe_is_flagged_and_widened() {
    let units = TermUnits::for_rate_unit("deg/s");
    let good = weighted_fit(&curve(|t| N * N / t), 0.683, &units);
    // a 10 % ripple in the Allan variance over the white-noise region
    let bumpy = weighted_fit(
        &curve(|t| N * N / t * (1.0 + 0.1 * (3.0 * t.ln()).sin())),
        0.683,
        &units,
    );
    let r = bumpy.fit_range.as_ref().unwrap();
    assert!(!r.model_holds && r.reduced_chi2 > 4.0, "{r:?}");
    assert!(
        r.notes.iter().any(|n| n.contains("widened")),
        "{:?}",
        r.notes
    );
    let width = |t: &mimu_allan::fit::Term| t.ci_high.unwrap() - t.ci_low.unwrap();
    assert!(width(&bumpy.arw) > 3.0 * width(&good.arw));
}
