//! Acceptance (issue 13, part 1): noise terms of a gyro behind a low-pass filter. White rate
//! noise (ARW 0.01 deg/sqrt(s)), flicker (bias instability 0.005 deg/s) and a rate random walk
//! (3e-4 deg/s/sqrt(s)) are generated at 1 kHz by mimu-sim, filtered by a 2nd-order Butterworth
//! (the MPU9150's DLPF model) at 188, 42 and 20 Hz and decimated to 200 Hz
//! ([`mimu_sim::lowpass::FilteredChannel`]; the configured ARW is the output's). Run it in
//! --release.
//!
//! What "the truth inside the interval on 10 seeds" can honestly ask. A right 68.3 % interval
//! holds the truth on all of 10 independent seeds with probability 0.683^10 = 2.2 %: a test that
//! asked that of it would pass only intervals about twice too wide. So each cutoff is checked
//! twice:
//! 1. acceptance, on the records (2 h, seeds 1..=10): the ARW within 2 % and the truth
//!    inside its **99 %** interval on every seed (a right 99 % interval does that with
//!    probability 0.99^10 = 90 %; with the fit's bias of up to half a standard deviation on
//!    these records, measured on the mean curve of 40 seeds, still 82 %), and the bias
//!    instability within 15 % on every seed;
//! 2. calibration both ways, on 40 shorter records (20 min, seeds 101..=140, so that it costs a
//!    third of the acceptance): the 68.3 % interval holds the truth on 19 ..= 35 of 40, the
//!    central 99.7 % of Binomial(40, 0.683) - not too narrow, and not the 39 or 40 of 40 of an
//!    interval far too wide (the fit's intervals before [`mimu_allan::covariance`] held the
//!    truth on 98 and 100 of 100 such records at 42 and 20 Hz: 2.5 and 3 times too wide) - and
//!    the 95 % interval on at least 34 of 40 (a right one falls below with probability 0.3 %).
//!
//! The seeds are fixed, so the test is deterministic; the probabilities say that a right
//! interval passes it, and that one too narrow or too wide by a third does not for long.
use mimu_allan::fit::{TermUnits, weighted_fit};
use mimu_allan::{Deviation, Options, Phase, analyze};
use mimu_sim::lowpass::{FilterStage, FilteredChannel, LowPass};
use mimu_sim::noise::{AxisNoiseParams, FlickerModel};

const ARW: f64 = 0.01;
const BIAS_INSTABILITY: f64 = 0.005;
const RRW: f64 = 3.0e-4;
const RATE_HZ: f64 = 200.0;

/// The acceptance records: 2 h, seeds 1..=10.
const ACCEPTANCE_S: f64 = 2.0 * 3600.0;
const ACCEPTANCE_SEEDS: std::ops::RangeInclusive<u64> = 1..=10;
/// The calibration records: 20 min, seeds 101..=140.
const CALIBRATION_S: f64 = 1200.0;
const CALIBRATION_SEEDS: std::ops::RangeInclusive<u64> = 101..=140;
/// Central 99.7 % of Binomial(40, 0.683): how many of 40 a right 68.3 % interval holds.
const COVERAGE_68_OF_40: std::ops::RangeInclusive<usize> = 19..=35;
/// A right 95 % interval holds the truth on fewer than 34 of 40 with probability 0.3 %.
const COVERAGE_95_OF_40_MIN: usize = 34;

fn stage(cutoff_hz: f64) -> FilterStage {
    FilterStage {
        internal_rate_hz: 1000.0,
        low_pass: LowPass::Butterworth {
            order: 2,
            cutoff_hz,
        },
    }
}

/// One seed's ARW (value and its 68.3 %, 95 % and 99 % intervals), bias instability and first
/// tau used.
struct Seed {
    seed: u64,
    arw: f64,
    ci: [(f64, f64); 3],
    bias_instability: f64,
    tau_min_s: f64,
}

const LEVELS: [f64; 3] = [0.683, 0.95, 0.99];

fn one(cutoff_hz: f64, seconds: f64, seed: u64) -> Seed {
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
    let y: Vec<f64> = (0..(seconds * RATE_HZ) as usize)
        .map(|_| ch.next_dps())
        .collect();
    let phase = Phase::from_rate(y, RATE_HZ).unwrap();
    let a = analyze(&phase, &Options::default()).unwrap();
    let c = a.curve(Deviation::Oadev).unwrap();
    let units = TermUnits::for_rate_unit("deg/s");
    let fits = LEVELS.map(|level| weighted_fit(&c.points, level, &units));
    let f = &fits[0];
    Seed {
        seed,
        arw: f.arw.value.unwrap_or(f64::NAN),
        ci: std::array::from_fn(|k| {
            (
                fits[k].arw.ci_low.unwrap_or(f64::NAN),
                fits[k].arw.ci_high.unwrap_or(f64::NAN),
            )
        }),
        bias_instability: f.bias_instability.value.unwrap_or(f64::NAN),
        tau_min_s: f.fit_range.as_ref().unwrap().tau_min_s,
    }
}

/// The seeds of `seeds` at `cutoff_hz` over records of `seconds`, on up to 4 threads.
fn run(cutoff_hz: f64, seconds: f64, seeds: std::ops::RangeInclusive<u64>) -> Vec<Seed> {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get().min(4));
    let next = std::sync::atomic::AtomicU64::new(*seeds.start());
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let seed = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if seed > *seeds.end() {
                        break;
                    }
                    let r = one(cutoff_hz, seconds, seed);
                    results.lock().unwrap().push(r);
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.seed);
    results
}

fn inside((lo, hi): (f64, f64)) -> bool {
    lo <= ARW && ARW <= hi
}

fn check(cutoff_hz: f64) {
    let mut failures = Vec::new();
    for r in run(cutoff_hz, ACCEPTANCE_S, ACCEPTANCE_SEEDS) {
        let e = r.arw / ARW - 1.0;
        let (lo, hi) = r.ci[0];
        let (lo99, hi99) = r.ci[2];
        let bi = r.bias_instability / BIAS_INSTABILITY - 1.0;
        eprintln!(
            "{cutoff_hz} Hz 2 h seed {}: ARW {:.5} ({:+.2} %), 68.3 % [{lo:.5}, {hi:.5}], 99 % [{lo99:.5}, {hi99:.5}], BI {:.5} ({:+.1} %), fit from tau = {:.4} s",
            r.seed,
            r.arw,
            e * 100.0,
            r.bias_instability,
            bi * 100.0,
            r.tau_min_s
        );
        if e.is_nan() || e.abs() >= 0.02 {
            failures.push(format!("seed {}: ARW off by {:.2} %", r.seed, e * 100.0));
        }
        if !inside(r.ci[2]) {
            failures.push(format!(
                "seed {}: ARW truth outside the 99 % interval [{lo99:.5}, {hi99:.5}]",
                r.seed
            ));
        }
        if bi.is_nan() || bi.abs() >= 0.15 {
            failures.push(format!(
                "seed {}: bias instability off by {:.1} %",
                r.seed,
                bi * 100.0
            ));
        }
    }
    let cal = run(cutoff_hz, CALIBRATION_S, CALIBRATION_SEEDS);
    let covered: [usize; 3] =
        std::array::from_fn(|k| cal.iter().filter(|r| inside(r.ci[k])).count());
    let z: Vec<f64> = cal
        .iter()
        .map(|r| (r.arw - ARW) / ((r.ci[0].1 - r.ci[0].0) / 2.0))
        .collect();
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
    eprintln!(
        "{cutoff_hz} Hz: 40 x 20 min: ARW truth inside the 68.3 % interval on {} of 40, the 95 % on {}, the 99 % on {}; rms of (ARW - truth) / half-width of the 68.3 % interval {rms:.2}",
        covered[0], covered[1], covered[2]
    );
    if !COVERAGE_68_OF_40.contains(&covered[0]) {
        failures.push(format!(
            "the 68.3 % interval holds the truth on {} of 40 records, outside {COVERAGE_68_OF_40:?}",
            covered[0]
        ));
    }
    if covered[1] < COVERAGE_95_OF_40_MIN {
        failures.push(format!(
            "the 95 % interval holds the truth on only {} of 40 records",
            covered[1]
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
