//! The accelerometer stage of `mimu fuse` ([`mimu::accel_stage`]) on seeded simulation: the
//! paper's gyro array and four accelerometers of unequal noise on a 6 cm x 4 cm board
//! (mimu-sim, lever arms and gravity on a rotating body), calibrated with the true values.
//! After the lever-arm compensation the fused specific force at O has the noise the
//! inverse-variance fusion predicts, per body axis `sigma_f = 1 / sqrt(sum_i 1 / sigma_i^2)`,
//! `sigma_i = VRW_i sqrt(fs)`; without the compensation it does not (the motion's lever-arm
//! terms at the sensors' weighted centroid remain).
//!
//! `cargo test -p mimu --release --test accel_fuse_sim -- --nocapture` prints the figures.
use mimu::accel_stage::{AccelConfig, AccelStage};
use mimu::pipeline::Method;
use mimu_io::{AccelUnit, Calibration, Format, Frame, GyroUnit, ImuCalibration, LogMeta};
use mimu_sim::accel::{AccelArraySimulator, AccelSensorConfig};
use mimu_sim::{ArrayConfig, ArraySimulator, ProfileSpec};

const RATE_HZ: f64 = 200.0;
const POSITIONS_M: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [0.06, 0.0, 0.0],
    [0.06, 0.04, 0.0],
    [0.0, 0.04, 0.002],
];
/// VRW per sensor and axis, as multiples of the MPU9150's 400 ug/sqrt(Hz).
const VRW_SCALE: [[f64; 3]; 4] = [
    [1.0, 1.0, 1.2],
    [1.5, 2.0, 1.5],
    [2.0, 1.2, 3.0],
    [3.0, 3.0, 1.0],
];

/// Tolerance on measured / predicted std, per axis and seed: the sample std of 12 000 white
/// samples scatters by 1 / sqrt(2 * 12 000) = 0.65 % (1 sigma); the fused gyro's noise reaches
/// the output through the lever-arm terms (the angular acceleration's central difference, at
/// the weighted centroid's few cm from O) and adds about 1 % in quadrature.
const TOLERANCE: f64 = 0.03;

struct Run {
    /// Measured std of the fused error per body axis, m/s^2 (compensated, raw).
    std_comp: [f64; 3],
    std_raw: [f64; 3],
    /// Predicted 1 / sqrt(sum 1 / sigma_i^2) per body axis, m/s^2.
    predicted: [f64; 3],
    /// One sensor's (the quietest on x) predicted std, m/s^2.
    single: [f64; 3],
}

fn std_of(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

fn run(seed: u64, duration_s: f64) -> Run {
    let spec: ProfileSpec = "sine:0.37:120".parse().unwrap();
    let mut gcfg = ArrayConfig::paper();
    for imu in &mut gcfg.imu {
        imu.skew_s = 0.0;
    }
    let acfg: Vec<AccelSensorConfig> = POSITIONS_M
        .iter()
        .zip(VRW_SCALE)
        .map(|(&p, k)| {
            let mut c = AccelSensorConfig::mpu9150(p);
            c.vrw_m_per_s_per_sqrt_s = [0, 1, 2].map(|a| c.vrw_m_per_s_per_sqrt_s[a] * k[a]);
            c.lsb_m_s2 = 0.0;
            c
        })
        .collect();
    let imu: Vec<ImuCalibration> = (0..4)
        .map(|i| ImuCalibration {
            index: i,
            bias: gcfg.imu[i].bias_dps,
            arw: gcfg.imu[i].arw_deg_per_sqrt_s,
            position: Some(POSITIONS_M[i]),
            vrw: Some(acfg[i].vrw_m_per_s_per_sqrt_s),
            ..Default::default()
        })
        .collect();
    let calib = Calibration {
        rate_hz: RATE_HZ,
        gyro_unit: GyroUnit::DegPerS,
        arw_method: None,
        source: None,
        accel_method: None,
        imu,
    };
    calib.check().unwrap();
    let meta = LogMeta {
        format: Format::Memory,
        imu_count: 4,
        gyro_unit: GyroUnit::DegPerS,
        accel_unit: Some(AccelUnit::MPerS2),
        nominal_rate_hz: Some(RATE_HZ),
        imu_names: (0..4).map(|i| format!("imu{i}")).collect(),
        time_note: None,
        interpolated: false,
        notes: Vec::new(),
    };
    let stage = |compensate| {
        let config = AccelConfig {
            method: Method::Mmse,
            derivative_horizon: 3,
            compensate,
        };
        AccelStage::new(&calib, &meta, RATE_HZ, config).unwrap()
    };
    let (mut comp, mut raw) = (stage(true), stage(false));
    let gyro = ArraySimulator::new(&gcfg, &spec, duration_s, seed).unwrap();
    let acc = AccelArraySimulator::new(&acfg, &spec, RATE_HZ, duration_s, seed + 1000).unwrap();
    let mut truth = Vec::new();
    let (mut out_comp, mut out_raw) = (Vec::new(), Vec::new());
    for (k, (g, a)) in gyro.zip(acc).enumerate() {
        let (g, a) = (g.unwrap(), a.unwrap());
        truth.push(a.truth_ref_m_s2);
        let frame = Frame {
            t_ns: (k as f64 * 1e9 / RATE_HZ).round() as i64,
            gyro: g.gyro_dps.clone(),
            accel: a.accel_m_s2.clone(),
            valid: vec![true; 4],
        };
        out_comp.extend(comp.push(&frame).unwrap());
        out_raw.extend(raw.push(&frame).unwrap());
    }
    out_comp.extend(comp.finish().unwrap());
    out_raw.extend(raw.finish().unwrap());
    assert_eq!(out_comp.len(), truth.len());
    let err = |out: &[(u64, [f64; 3])], a: usize| -> Vec<f64> {
        out.iter()
            .map(|(k, f)| f[a] - truth[*k as usize][a])
            .collect()
    };
    let sigma = |i: usize, a: usize| acfg[i].vrw_m_per_s_per_sqrt_s[a] * RATE_HZ.sqrt();
    Run {
        std_comp: [0, 1, 2].map(|a| std_of(&err(&out_comp, a))),
        std_raw: [0, 1, 2].map(|a| std_of(&err(&out_raw, a))),
        predicted: [0, 1, 2]
            .map(|a| 1.0 / (0..4).map(|i| sigma(i, a).powi(-2)).sum::<f64>().sqrt()),
        single: [0, 1, 2].map(|a| sigma(0, a)),
    }
}

#[test]
fn the_fused_accelerometer_noise_follows_the_inverse_variance_prediction() {
    let mut worst: f64 = 0.0;
    for seed in 0..4 {
        let r = run(seed, 60.0);
        let ratio = [0, 1, 2].map(|a| r.std_comp[a] / r.predicted[a]);
        eprintln!(
            "FIGURES seed {seed}: fused std x/y/z {:.5?} m/s^2, predicted 1/sqrt(sum 1/sigma_i^2) \
             {:.5?} (ratio {:.4?}); one sensor {:.5?}; without compensation {:.5?}",
            r.std_comp, r.predicted, ratio, r.single, r.std_raw
        );
        for a in 0..3 {
            assert!(
                (ratio[a] - 1.0).abs() < TOLERANCE,
                "seed {seed} axis {a}: {} vs {}",
                r.std_comp[a],
                r.predicted[a]
            );
            worst = worst.max((ratio[a] - 1.0).abs());
            // the fusion beats its best sensor, and the motion left uncompensated is visible
            assert!(r.std_comp[a] < 0.9 * r.single[a]);
        }
        // the tangential term of the turn about z is on body y
        assert!(r.std_raw[1] > 2.0 * r.std_comp[1], "{:?}", r.std_raw);
    }
    eprintln!("FIGURES worst |measured / predicted - 1| over 4 seeds x 3 axes: {worst:.4}");
}
