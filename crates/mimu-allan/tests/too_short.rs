//! Acceptance: "a log too short for a requested term (10 samples) gives the deviations with a
//! note, no noise terms with intervals it cannot support". The gyro is the paper's imu0 x axis
//! (ARW 0.0108 deg/sqrt(s), RRW 3.57e-5 deg/s/sqrt(s)) behind the MPU9150's 42 Hz DLPF at
//! 200 Hz (mimu-sim): its Allan deviation rises from m = 1 to m = 2, which a 10-sample log's
//! two taus showed as a +1/2 slope, and the slope lines read an RRW four to five decades above
//! the truth, with the chi-squared interval of one point. The rules (the module docs of
//! `mimu_allan::fit`, "a log too short"): the weighted fit needs [`MIN_FIT_TAUS`] taus in its
//! fit range, the slope lines [`MIN_SLOPE_TAUS`] on the curve. Run it in --release.
use mimu_allan::analysis::Point;
use mimu_allan::fit::{
    MIN_FIT_TAUS, MIN_SLOPE_TAUS, NoiseTerms, Term, TermUnits, slope_lines, weighted_fit,
};
use mimu_allan::noise_id::NoiseIdMethod;
use mimu_allan::{Deviation, Options, Phase, analyze};
use mimu_sim::lowpass::{FilterStage, FilteredChannel, LowPass};
use mimu_sim::noise::{AxisNoiseParams, FlickerModel};

const RATE_HZ: f64 = 200.0;
const ARW: f64 = 0.0108;
const RRW: f64 = 3.5716e-5;

/// `samples` of the filtered gyro from `seed`, deg/s.
fn gyro(samples: usize, seed: u64) -> Vec<f64> {
    let p = AxisNoiseParams {
        bias_dps: 0.42,
        arw_deg_per_sqrt_s: ARW,
        bias_instability_dps: 0.0,
        rrw_deg_per_s_per_sqrt_s: RRW,
    };
    let stage = FilterStage {
        internal_rate_hz: 1000.0,
        low_pass: LowPass::Mpu9150Dlpf { dlpf_cfg: 3 },
    };
    let mut ch =
        FilteredChannel::new(&p, &FlickerModel::default(), &stage, RATE_HZ, seed, 0).unwrap();
    (0..samples).map(|_| ch.next_dps()).collect()
}

/// The OADEV points of `y` on the default grid (20 per decade).
fn oadev(y: Vec<f64>) -> Vec<Point> {
    let a = analyze(&Phase::from_rate(y, RATE_HZ).unwrap(), &Options::default()).unwrap();
    a.curve(Deviation::Oadev).unwrap().points.clone()
}

fn terms(n: &NoiseTerms) -> [(&'static str, &Term); 5] {
    [
        ("arw", &n.arw),
        ("bias_instability", &n.bias_instability),
        ("rrw", &n.rrw),
        ("quantization", &n.quantization),
        ("rate_ramp", &n.rate_ramp),
    ]
}

/// No term of `n`, each with the method's note as its reason, which says the log is too short.
fn assert_none_too_short(n: &NoiseTerms, what: &str) {
    let note = n
        .note
        .as_deref()
        .unwrap_or_else(|| panic!("{what}: no note"));
    assert!(note.contains("too short"), "{what}: {note}");
    for (name, t) in terms(n) {
        assert!(
            t.value.is_none() && t.ci_low.is_none() && t.ci_high.is_none(),
            "{what} {name}: {t:?}"
        );
        assert_eq!(t.reason.as_deref(), Some(note), "{what} {name}");
    }
}

/// Every term `n` gives sits inside its interval, at a tau of the curve.
fn assert_given_terms_consistent(n: &NoiseTerms, points: &[Point], what: &str) {
    let (lo, hi) = (points[0].tau_s, points[points.len() - 1].tau_s);
    for (name, t) in terms(n) {
        if let Some(v) = t.value {
            let (l, h) = (t.ci_low.unwrap(), t.ci_high.unwrap());
            assert!(l > 0.0 && l <= v && v <= h, "{what} {name}: {t:?}");
            let tau = t.tau_s.unwrap();
            assert!((lo..=hi).contains(&tau), "{what} {name}: {t:?}");
            assert!(t.reason.is_none(), "{what} {name}: {t:?}");
        } else {
            assert!(t.reason.is_some(), "{what} {name}: {t:?}");
        }
    }
}

#[test]
fn ten_samples_give_the_deviations_and_no_noise_terms() {
    let units = TermUnits::for_rate_unit("deg/s");
    for seed in 1..=20 {
        let p = oadev(gyro(10, seed));
        // the deviations stand: m = 1 and 2, each with its interval
        assert_eq!(
            p.iter().map(|q| q.m).collect::<Vec<_>>(),
            [1, 2],
            "seed {seed}"
        );
        assert!(
            p.iter()
                .all(|q| q.dev > 0.0 && q.ci_low < q.dev && q.dev < q.ci_high),
            "seed {seed}: {p:?}"
        );
        let fit = weighted_fit(&p, 0.683, &units);
        assert_none_too_short(&fit, &format!("seed {seed} fit"));
        assert!(fit.fit_range.is_none(), "seed {seed}");
        assert!(fit.note.as_deref().unwrap().contains("2 tau(s)"), "{fit:?}");
        let slope = slope_lines(&p, &units);
        assert_none_too_short(&slope, &format!("seed {seed} slope lines"));
        assert!(slope.note.as_deref().unwrap().contains("2 tau(s)"));
    }
}

/// 100 samples (0.5 s, 18 taus): enough for both methods to run. The fit reads the white noise
/// on most seeds (on the others its ARW lacks a degree of freedom: absent, with the reason), and
/// never a rate random walk or a ramp, which half a second cannot show. What the slope lines
/// read from such a curve is not checked here beyond its form: they take the one segment whose
/// slope is nearest a term's, and the filter's rise from m = 1 to 2 reads as an RRW on most
/// seeds, on short logs and long ones alike (module docs).
#[test]
fn a_hundred_samples_give_what_half_a_second_supports() {
    let units = TermUnits::for_rate_unit("deg/s");
    let mut arw_read = 0;
    for seed in 1..=10 {
        let p = oadev(gyro(100, seed));
        assert_eq!(p.len(), 18, "seed {seed}: m = 1 ..= 25");
        let fit = weighted_fit(&p, 0.683, &units);
        let what = format!("seed {seed} fit");
        assert!(fit.note.is_none(), "{what}: {:?}", fit.note);
        let range = fit.fit_range.as_ref().unwrap();
        assert!(range.points_used >= MIN_FIT_TAUS, "{what}: {range:?}");
        assert_given_terms_consistent(&fit, &p, &what);
        if let Some(n) = fit.arw.value {
            arw_read += 1;
            assert!((0.5 * ARW..2.0 * ARW).contains(&n), "{what}: ARW {n}");
        }
        // K^2 tau / 3 is 1e-7 of the white noise's N^2 / tau at tau = 0.125 s
        for t in [&fit.rrw, &fit.rate_ramp] {
            assert!(t.value.is_none() && t.reason.is_some(), "{what}: {t:?}");
        }
        let slope = slope_lines(&p, &units);
        assert!(slope.note.is_none(), "seed {seed}: {:?}", slope.note);
        assert_given_terms_consistent(&slope, &p, &format!("seed {seed} slope lines"));
    }
    assert!(
        arw_read >= 6,
        "the fit read the ARW on {arw_read} of 10 seeds"
    );
}

/// An exact white-noise curve, N = 0.01, of `k` taus an octave apart from 10 ms.
fn exact_white(k: usize) -> Vec<Point> {
    (0..k)
        .map(|j| {
            let t = 0.01 * 2f64.powi(j as i32);
            let d = 0.01 / t.sqrt();
            Point {
                m: 1 << j,
                tau_s: t,
                dev: d,
                n: 10_000,
                ci_low: 0.99 * d,
                ci_high: 1.01 * d,
                alpha: 0,
                edf: 5000.0,
                noise_id: NoiseIdMethod::Lag1Acf,
            }
        })
        .collect()
}

#[test]
fn the_minimum_counts_are_the_boundary() {
    let units = TermUnits::for_rate_unit("deg/s");
    let below = weighted_fit(&exact_white(MIN_FIT_TAUS - 1), 0.683, &units);
    assert_none_too_short(&below, "fit below");
    assert!(below.note.as_deref().unwrap().contains("at least 7"));
    let at = weighted_fit(&exact_white(MIN_FIT_TAUS), 0.683, &units);
    assert!(at.note.is_none(), "{at:?}");
    assert_eq!(at.fit_range.as_ref().unwrap().points_used, MIN_FIT_TAUS);
    assert!((at.arw.value.unwrap() / 0.01 - 1.0).abs() < 1e-9, "{at:?}");

    let below = slope_lines(&exact_white(MIN_SLOPE_TAUS - 1), &units);
    assert_none_too_short(&below, "slope lines below");
    assert!(below.note.as_deref().unwrap().contains("at least 3"));
    let at = slope_lines(&exact_white(MIN_SLOPE_TAUS), &units);
    assert!(at.note.is_none(), "{at:?}");
    assert!((at.arw.value.unwrap() / 0.01 - 1.0).abs() < 1e-12, "{at:?}");

    // taus of one term (a log of 2 samples per m) do not count: not usable
    let mut thin = exact_white(MIN_FIT_TAUS);
    thin[MIN_FIT_TAUS - 1].n = 1;
    assert_none_too_short(&weighted_fit(&thin, 0.683, &units), "fit with n = 1");
}

/// Allan variance of white rate noise (N = 0.01) through a first-order low-pass of time
/// constant `t_s`.
fn filtered_white(tau: f64, t_s: f64) -> f64 {
    let r = tau / t_s;
    1e-4 / tau * (1.0 - (3.0 - 4.0 * (-r).exp() + (-2.0 * r).exp()) / (2.0 * r))
}

#[test]
fn a_short_end_left_out_may_leave_the_fit_too_few_taus() {
    let units = TermUnits::for_rate_unit("deg/s");
    // ten octaves from 5 ms, filters from well below the first tau to past the middle
    let (mut refused, mut fitted) = (0, 0);
    for t_s in [0.0005, 0.002, 0.005, 0.02, 0.05] {
        let p: Vec<Point> = (0..10)
            .map(|j| {
                let t = 0.005 * 2f64.powi(j);
                let d = filtered_white(t, t_s).sqrt();
                Point {
                    m: 1 << j,
                    tau_s: t,
                    dev: d,
                    n: 100_000,
                    ci_low: 0.99 * d,
                    ci_high: 1.01 * d,
                    alpha: 0,
                    edf: 20_000.0 / 2f64.powi(j),
                    noise_id: NoiseIdMethod::Lag1Acf,
                }
            })
            .collect();
        let f = weighted_fit(&p, 0.683, &units);
        match &f.fit_range {
            Some(r) => {
                fitted += 1;
                assert!(r.points_used >= MIN_FIT_TAUS, "T {t_s}: {r:?}");
                assert!(f.note.is_none());
            }
            None => {
                refused += 1;
                assert_none_too_short(&f, &format!("T {t_s}"));
                let note = f.note.unwrap();
                assert!(
                    note.contains("where the model describes the curve"),
                    "{note}"
                );
            }
        }
    }
    assert!(
        refused > 0 && fitted > 0,
        "refused {refused}, fitted {fitted}"
    );
}
