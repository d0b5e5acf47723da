//! The threaded multi-tau passes against the serial ones: random lengths, taus and thread
//! counts give the same sums and deviations to the bit (the brief asks 1e-12 relative; the
//! schedule keeps every tau's summation order, so equality is exact), and the serial sums
//! agree with a direct sum to 1e-11.
use mimu_allan::dev::{
    deviations_at, deviations_at_threads, overlapping_sums, overlapping_sums_threads,
};
use mimu_allan::{Deviation, Options, Phase, TauGrid, analyze, analyze_threads};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random-walk-plus-white phase of `n` points (the shape of a gyro's integrated rate).
fn phase(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut acc = 0.0;
    (0..n)
        .map(|_| {
            acc += rng.random::<f64>() - 0.5;
            acc + 0.1 * (rng.random::<f64>() - 0.5)
        })
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn threaded_sums_equal_serial_sums_to_the_bit(
        n in 1usize..700_000,
        seed in any::<u64>(),
        raw_ms in prop::collection::vec(1usize..400_000, 1..60),
        threads in 2usize..5,
        order in 2usize..4,
    ) {
        let x = phase(n, seed);
        let ms: Vec<usize> = raw_ms.iter().map(|&m| m % (n / 2 + 2) + 1).collect();
        let serial = overlapping_sums(&x, &ms, order);
        let par = overlapping_sums_threads(&x, &ms, order, threads);
        prop_assert_eq!(bits(&par), bits(&serial));
    }

    #[test]
    fn threaded_deviations_equal_serial_ones(
        n in 3usize..400_000,
        seed in any::<u64>(),
        raw_ms in prop::collection::vec(1u64..200_000, 1..40),
        threads in 2usize..4,
        d in 0usize..7,
    ) {
        let x = phase(n, seed);
        let ms: Vec<u64> = raw_ms.iter().map(|&m| m % (n as u64) + 1).collect();
        let dev = Deviation::ALL[d];
        let serial = deviations_at(&x, 0.01, dev, &ms);
        let par = deviations_at_threads(&x, 0.01, dev, &ms, threads);
        for (a, b) in par.iter().zip(&serial) {
            prop_assert_eq!(a.1, b.1);
            prop_assert!(a.0.to_bits() == b.0.to_bits() || (a.0.is_nan() && b.0.is_nan()));
        }
    }
}

#[test]
fn serial_sums_equal_direct_sums_on_a_long_log() {
    // 3 M points and taus in every schedule: swept in L1, swept from L2, column walks
    let x = phase(3_000_000, 7);
    let ms = [
        1, 2, 3, 5, 9, 17, 100, 1000, 1500, 4000, 30_000, 65_535, 65_536, 70_000, 700_000,
    ];
    for order in [2, 3] {
        let par = overlapping_sums_threads(&x, &ms, order, 2);
        for (k, &m) in ms.iter().enumerate() {
            let direct: f64 = (0..x.len() - order * m)
                .map(|i| {
                    let d = if order == 2 {
                        x[i + 2 * m] - 2.0 * x[i + m] + x[i]
                    } else {
                        x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i]
                    };
                    d * d
                })
                .sum();
            assert!(
                (par[k] - direct).abs() <= 1e-11 * direct,
                "order {order} m {m}: {} vs {direct}",
                par[k]
            );
        }
    }
}

#[test]
fn the_whole_analysis_is_the_same_on_any_thread_count() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let y: Vec<f64> = (0..2_000_000).map(|_| rng.random::<f64>() - 0.5).collect();
    let p = Phase::from_rate(y, 100.0).unwrap();
    let opts = Options {
        deviations: Deviation::ALL.to_vec(),
        taus: TauGrid::PerDecade(10),
        confidence: 0.683,
    };
    let one = analyze(&p, &opts).unwrap();
    for threads in [2, 3, 8] {
        assert_eq!(analyze_threads(&p, &opts, threads).unwrap(), one);
    }
}
