//! Noise identification on seeded power-law noise of every type the Allan statistics handle
//! (alpha = 2 white PM, 1 flicker PM, 0 white FM, -1 flicker FM, -2 random-walk FM), down to
//! 100 points at the longest tau: the identified alpha must be the generated one at 95 % of
//! the taus or more, for every type, and one identification serves every deviation kind.
//!
//! The noise is made in the phase domain with the fractional-difference filter of Kasdin and
//! Walter (1992): white noise through `(1 - z^-1)^-d`, `d = (2 - alpha) / 2`, whose impulse
//! response is `h_0 = 1`, `h_k = h_{k-1} (k - 1 + d) / k`; integer d are running sums, d = 1/2
//! (flicker) a direct convolution.
//!
//! Also: white FM with few points left is not read as white PM (a 2000-sample rate log, where
//! the lag-1 rule alone called m = 56 and 63 white PM and the edf jumped from ~40 to ~1000),
//! and a real change of type along the curve (white FM into random-walk FM) is still found.
use mimu_allan::noise_id::NoiseIdMethod;
use mimu_allan::{Deviation, Options, Phase, TauGrid, analyze};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Phase samples with S_x(f) ~ f^(alpha - 2).
fn power_law_phase(alpha: i32, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
    // d = (2 - alpha) / 2 in halves: an optional flicker half-step, then whole running sums
    let halves = 2 - alpha;
    let mut x = if halves % 2 == 1 {
        let mut h = vec![1.0; n];
        for k in 1..n {
            h[k] = h[k - 1] * (k as f64 - 0.5) / k as f64;
        }
        (0..n)
            .map(|i| (0..=i).map(|k| h[k] * w[i - k]).sum())
            .collect()
    } else {
        w
    };
    for _ in 0..halves / 2 {
        let mut acc = 0.0;
        for v in x.iter_mut() {
            acc += *v;
            *v = acc;
        }
    }
    x
}

/// Octave taus up to 128: 100 points at the longest (n = 12800).
const M_MAX: usize = 128;
const POINTS_AT_LONGEST: usize = 100;
const SEEDS: u64 = 10;

#[test]
fn every_power_law_type_is_identified_at_95_percent_of_taus() {
    let n = M_MAX * POINTS_AT_LONGEST;
    let opts = Options {
        deviations: vec![Deviation::Oadev, Deviation::Mdev, Deviation::Hdev],
        taus: TauGrid::Octave,
        confidence: 0.683,
    };
    let mut worst = 1.0f64;
    for alpha in [2, 1, 0, -1, -2] {
        let (mut right, mut all) = (0usize, 0usize);
        for seed in 0..SEEDS {
            let x = power_law_phase(alpha, n, 1000 * seed + (alpha + 2) as u64);
            let phase = Phase::from_phase(x, 1.0).unwrap();
            let a = analyze(&phase, &opts).unwrap();
            let first = &a.curves[0].points;
            for c in &a.curves {
                // one identification per tau, shared by every deviation kind
                for p in &c.points {
                    if let Some(q) = first.iter().find(|q| q.m == p.m) {
                        assert_eq!(p.alpha, q.alpha, "alpha {alpha} seed {seed} m {}", p.m);
                    }
                }
            }
            for p in first.iter().filter(|p| p.m as usize <= M_MAX) {
                all += 1;
                right += usize::from(p.alpha == alpha);
                if p.alpha != alpha && std::env::var("SHOW").is_ok() {
                    eprintln!(
                        "  alpha {alpha} seed {seed} m {} got {} by {:?}",
                        p.m, p.alpha, p.noise_id
                    );
                }
            }
        }
        let share = right as f64 / all as f64;
        eprintln!(
            "alpha {alpha:+}: identified at {right} of {all} taus ({:.1} %)",
            100.0 * share
        );
        worst = worst.min(share);
    }
    assert!(worst >= 0.95, "worst share {worst:.3}");
}

fn normal(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

/// 2000 samples of white rate noise at 100 Hz on the default grid (20 taus per decade, up to
/// m = 500 with 4 averages): white FM at every tau, for 20 seeds, whichever method decided it,
/// and the edf never jumps between neighbouring taus as a misread white PM makes it do.
#[test]
fn white_fm_with_few_points_left_stays_white_fm() {
    let opts = Options {
        deviations: vec![Deviation::Oadev, Deviation::Mdev],
        ..Options::default()
    };
    let mut wrong = Vec::new();
    let mut methods = [0usize; 4];
    for seed in 0..20 {
        let y: Vec<f64> = normal(2000, 7000 + seed).iter().map(|v| 0.1 * v).collect();
        let a = analyze(&Phase::from_rate(y, 100.0).unwrap(), &opts).unwrap();
        for c in &a.curves {
            for (i, p) in c.points.iter().enumerate() {
                if c.deviation == Deviation::Oadev {
                    methods[p.noise_id as usize] += 1;
                }
                if p.alpha != 0 {
                    wrong.push((seed, c.deviation, p.m, p.n, p.alpha, p.noise_id));
                }
                if i > 0 {
                    let q = c.points[i - 1];
                    assert!(
                        p.edf < 1.5 * q.edf,
                        "seed {seed} {:?} m {}: edf {} after {} at m {}",
                        c.deviation,
                        p.m,
                        p.edf,
                        q.edf,
                        q.m
                    );
                }
            }
        }
    }
    eprintln!("OADEV points by method (lag1, B1, neighbour, carried): {methods:?}");
    assert!(wrong.is_empty(), "not white FM: {wrong:?}");
}

/// White FM crossing into random-walk FM at m = 64 (`sigma_A^2 = 1/m + m/3 (sqrt(3)/64)^2`),
/// 2^17 rate samples, 20 taus per decade, Allan and Hadamard kinds: white FM at every tau up to
/// m = 8, random-walk FM at every tau from m = 512, for 5 seeds.
#[test]
fn a_change_of_type_along_the_curve_is_found() {
    const N: usize = 1 << 17;
    const CROSSOVER: f64 = 64.0;
    let opts = Options {
        deviations: vec![Deviation::Oadev, Deviation::Ohdev],
        ..Options::default()
    };
    let step = 3f64.sqrt() / CROSSOVER;
    for seed in 0..5 {
        let w = normal(2 * N, 9000 + seed);
        let mut walk = 0.0;
        let y: Vec<f64> = (0..N)
            .map(|k| {
                walk += step * w[N + k];
                w[k] + walk
            })
            .collect();
        let a = analyze(&Phase::from_rate(y, 1.0).unwrap(), &opts).unwrap();
        let c = &a.curves[0];
        let shown: Vec<(u64, i32)> = c.points.iter().map(|p| (p.m, p.alpha)).collect();
        for p in &c.points {
            let m = p.m as f64;
            if m <= CROSSOVER / 8.0 {
                assert_eq!(p.alpha, 0, "seed {seed} m {}: {shown:?}", p.m);
            }
            if m >= CROSSOVER * 8.0 {
                assert_eq!(p.alpha, -2, "seed {seed} m {}: {shown:?}", p.m);
            }
        }
        // the Hadamard kind shares the identification
        for (p, q) in c.points.iter().zip(&a.curves[1].points) {
            assert_eq!((p.m, p.alpha), (q.m, q.alpha));
        }
    }
}

/// The method is part of the JSON a point serializes to.
#[test]
fn methods_serialize_in_snake_case() {
    let names: Vec<String> = [
        NoiseIdMethod::Lag1Acf,
        NoiseIdMethod::B1,
        NoiseIdMethod::Neighbour,
        NoiseIdMethod::Carried,
    ]
    .iter()
    .map(|m| {
        serde_json::to_value(m)
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    })
    .collect();
    assert_eq!(names, ["lag1_acf", "b1", "neighbour", "carried"]);
}
