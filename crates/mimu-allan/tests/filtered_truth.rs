//! Acceptance (issue 13, part 1): noise terms of a gyro behind a low-pass filter. White rate
//! noise (ARW), flicker (bias instability) and a rate random walk are generated at 1 kHz by
//! mimu-sim, filtered by a 2nd-order Butterworth (the MPU9150's DLPF model) at 188, 42 and
//! 20 Hz and decimated to 200 Hz ([`mimu_sim::lowpass::FilteredChannel`]; the configured ARW is
//! the output's). On 10 seeds per cutoff the weighted fit gives the ARW within 2 % (every seed)
//! with the truth inside the 68.3 % interval in at least 7 of 10, and the bias instability
//! within 15 % (mean and median |error|). Run it in --release.
use mimu_allan::fit::{TermUnits, weighted_fit};
use mimu_allan::{Deviation, Options, Phase, analyze};
use mimu_sim::lowpass::{FilterStage, FilteredChannel, LowPass};
use mimu_sim::noise::{AxisNoiseParams, FlickerModel};

const ARW: f64 = 0.01;
const BIAS_INSTABILITY: f64 = 0.005;
const RRW: f64 = 3.0e-4;
const RATE_HZ: f64 = 200.0;
const SECONDS: f64 = 2.0 * 3600.0;
const SEEDS: u64 = 10;

fn stage(cutoff_hz: f64) -> FilterStage {
    FilterStage {
        internal_rate_hz: 1000.0,
        low_pass: LowPass::Butterworth {
            order: 2,
            cutoff_hz,
        },
    }
}

/// (ARW, its interval, bias instability, first tau used) of one seed.
fn one(cutoff_hz: f64, seed: u64) -> (f64, (f64, f64), f64, f64) {
    let p = AxisNoiseParams {
        bias_dps: 0.5,
        arw_deg_per_sqrt_s: ARW,
        bias_instability_dps: BIAS_INSTABILITY,
        rrw_deg_per_s_per_sqrt_s: RRW,
    };
    let flicker = FlickerModel {
        low_corner_hz: 1e-5,
        ..FlickerModel::default()
    };
    let mut ch = FilteredChannel::new(&p, &flicker, &stage(cutoff_hz), RATE_HZ, seed, 0).unwrap();
    let y: Vec<f64> = (0..(SECONDS * RATE_HZ) as usize)
        .map(|_| ch.next_dps())
        .collect();
    let phase = Phase::from_rate(y, RATE_HZ).unwrap();
    let a = analyze(&phase, &Options::default()).unwrap();
    let c = a.curve(Deviation::Oadev).unwrap();
    let f = weighted_fit(&c.points, 0.683, &TermUnits::for_rate_unit("deg/s"));
    let range = f.fit_range.as_ref().unwrap();
    (
        f.arw.value.unwrap_or(f64::NAN),
        (
            f.arw.ci_low.unwrap_or(f64::NAN),
            f.arw.ci_high.unwrap_or(f64::NAN),
        ),
        f.bias_instability.value.unwrap_or(f64::NAN),
        range.tau_min_s,
    )
}

fn check(cutoff_hz: f64) {
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(4) as u64;
    let next = std::sync::atomic::AtomicU64::new(1);
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let seed = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if seed > SEEDS {
                        break;
                    }
                    let r = one(cutoff_hz, seed);
                    results.lock().unwrap().push((seed, r));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    let mut failures = Vec::new();
    let mut inside = 0;
    let mut bi_err = Vec::new();
    for (seed, (arw, (lo, hi), bi, tau_min)) in &results {
        let e = arw / ARW - 1.0;
        eprintln!(
            "{cutoff_hz} Hz seed {seed}: ARW {arw:.5} ({:+.2} %) in [{lo:.5}, {hi:.5}], BI {bi:.5} ({:+.1} %), fit from tau = {tau_min:.4} s",
            e * 100.0,
            (bi / BIAS_INSTABILITY - 1.0) * 100.0
        );
        if e.is_nan() || e.abs() >= 0.02 {
            failures.push(format!("seed {seed}: ARW off by {:.2} %", e * 100.0));
        }
        if *lo <= ARW && ARW <= *hi {
            inside += 1;
        }
        bi_err.push(bi / BIAS_INSTABILITY - 1.0);
    }
    let mean = bi_err.iter().sum::<f64>() / bi_err.len() as f64;
    let mut abs: Vec<f64> = bi_err.iter().map(|e| e.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let median = abs[abs.len() / 2];
    eprintln!(
        "{cutoff_hz} Hz: ARW truth inside the interval in {inside}/{SEEDS}; bias instability mean error {:+.1} %, median |error| {:.1} %",
        mean * 100.0,
        median * 100.0
    );
    if inside < 7 {
        failures.push(format!(
            "ARW truth inside the interval in only {inside} of {SEEDS} seeds"
        ));
    }
    if mean.is_nan() || mean.abs() >= 0.15 || median >= 0.15 {
        failures.push(format!(
            "bias instability mean error {:.1} %, median |error| {:.1} %",
            mean * 100.0,
            median * 100.0
        ));
    }
    assert!(
        failures.is_empty(),
        "{cutoff_hz} Hz: {}",
        failures.join("; ")
    );
}

#[test]
fn arw_behind_a_188_hz_filter() {
    check(188.0);
}

#[test]
fn arw_behind_a_42_hz_filter() {
    check(42.0);
}

#[test]
fn arw_behind_a_20_hz_filter() {
    check(20.0);
}
