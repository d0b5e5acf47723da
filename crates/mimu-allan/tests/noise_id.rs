//! Noise identification on seeded power-law noise of every type the Allan statistics handle
//! (alpha = 2 white PM, 1 flicker PM, 0 white FM, -1 flicker FM, -2 random-walk FM), down to
//! 100 points at the longest tau: the identified alpha must be the generated one at 95 % of
//! the taus or more, for every type, and one identification serves every deviation kind.
//!
//! The noise is made in the phase domain with the fractional-difference filter of Kasdin and
//! Walter (1992): white noise through `(1 - z^-1)^-d`, `d = (2 - alpha) / 2`, whose impulse
//! response is `h_0 = 1`, `h_k = h_{k-1} (k - 1 + d) / k`; integer d are running sums, d = 1/2
//! (flicker) a direct convolution.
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
