//! The board's fixed-point chain against the f64 reference chain on the self-test scenario:
//! within the bound proven in `mimu_core::chain::CountsChain`'s docs, and within 1e-4 deg/s.
use mimu_core::calib::SensorCalib;
use mimu_core::chain::FusionChain;
use mimu_core::frame::Rotation;
use mimu_selftest::generate::{SEED, scenario};
use mimu_selftest::{
    CAPACITY, FILTER, GYRO_LSB_PER_DPS, SENSORS, calibration, chain, frame_from_bursts, gyro_counts,
};

/// The f64 chain on `q / 16.4`, the calibration widened to f64.
fn reference() -> FusionChain<f64, SENSORS, CAPACITY> {
    let cal: Vec<SensorCalib<f64>> = calibration()
        .iter()
        .map(|c| SensorCalib {
            bias_dps: c.bias_dps.map(f64::from),
            variance_dps2: c.variance_dps2.map(f64::from),
            rotation: Rotation::new(c.rotation.matrix().map(|r| r.map(f64::from))).unwrap(),
        })
        .collect();
    FusionChain::new(&cal, FILTER).unwrap()
}

#[test]
fn fixed_point_chain_is_within_its_bound_of_the_f64_chain() {
    let (bursts, missing) = scenario(SEED);
    let mut fixed = chain().unwrap();
    let mut f64_chain = reference();
    let f = fixed.frac_bits();
    assert_eq!(f, 36);
    let q_step = 2f64.powi(-(f as i32) - 1);
    let u = 2f64.powi(-24);
    let (mut worst_fused, mut worst_rate) = (0.0f64, 0.0f64);
    // per frame, the coefficient-rounding term of the bound, for the window mean
    let mut terms = Vec::new();
    for (k, (b, &m)) in bursts.iter().zip(&missing).enumerate() {
        let frame = frame_from_bursts(b, m, k as u32, 0);
        let (counts, valid) = gyro_counts(&frame.sensors);
        let out = fixed.process_counts(&counts, &valid).unwrap();
        let rates: Vec<[f64; 3]> = counts
            .iter()
            .map(|q| q.map(|x| x as f64 / GYRO_LSB_PER_DPS))
            .collect();
        let r = f64_chain.process_frame(&rates, &valid).unwrap();
        // every mounting is axis-aligned: one count per sensor enters each body axis
        let sum_q: f64 = counts
            .iter()
            .map(|q| q.iter().map(|&x| (x as f64).abs()).fold(0.0, f64::max))
            .sum();
        let all_valid = m == 0;
        terms.push(if all_valid {
            q_step * (sum_q + 1.0)
        } else {
            // the f32 general path: relative rounding of a handful of f32 operations
            8.0 * u * 60.0
        });
        for a in 0..3 {
            let z = r.fused.rate[a];
            let e = (out.fused.rate[a] as f64 - z).abs();
            worst_fused = worst_fused.max(e);
            if all_valid {
                let bound = q_step * (sum_q + 1.0) + u * z.abs() + 1e-12;
                assert!(
                    e <= bound,
                    "frame {k} axis {a}: fused error {e} > bound {bound}"
                );
            }
            let n = (k + 1).min(FILTER.horizon);
            let window = &terms[k + 1 - n..];
            let mean = r.rate_dps[a];
            let bound = window.iter().sum::<f64>() / n as f64 + 3.5 * u * mean.abs() + 1e-12;
            let e = (out.rate_dps[a] as f64 - mean).abs();
            worst_rate = worst_rate.max(e);
            assert!(
                e <= bound,
                "frame {k} axis {a}: filtered error {e} > bound {bound}"
            );
        }
    }
    println!("max |fixed - f64|: fused {worst_fused:e}, filtered {worst_rate:e} deg/s");
    assert!(worst_fused < 1e-4 && worst_rate < 1e-4);
}

#[test]
fn a_frame_with_a_missing_sensor_takes_the_f32_path_and_the_window_continues() {
    // all-valid frames, then sensor 0 missing: the fused rate is the f32 fuser's, the filtered
    // rate the mean over both kinds of frames
    let mut c = chain().unwrap();
    let cal = calibration();
    let q: [[i16; 3]; SENSORS] = core::array::from_fn(|i| {
        cal[i]
            .bias_dps
            .map(|b| (b as f64 * GYRO_LSB_PER_DPS) as i16)
    });
    let all = [[true; 3]; SENSORS];
    let mut gone = all;
    gone[0] = [false; 3];
    let a = c.process_counts(&q, &all).unwrap();
    let b = c.process_counts(&q, &gone).unwrap();
    assert_eq!(a.fused.used, [4; 3]);
    assert_eq!(b.fused.used, [3; 3]);
    let rates: Vec<[f32; 3]> = q
        .iter()
        .map(|q| q.map(|x| x as f32 * mimu_selftest::GYRO_DPS_PER_LSB))
        .collect();
    assert_eq!(b.fused, c.general().fuse(&rates, &gone).unwrap());
    let mean = (a.fused.rate[2] as f64 + b.fused.rate[2] as f64) / 2.0;
    assert!((b.rate_dps[2] as f64 - mean).abs() < 1e-6);
}
