//! The filter stage: the Butterworth's response is the bilinear-transformed analog one, the
//! moving average is a mean, the output's ARW is the configured one behind any filter (the
//! aliasing gain is accounted for), and a filtered array gives the same frames on any number of
//! threads and frame by frame.
mod common;

use common::{oadev, rel};
use mimu_sim::config::ArrayConfig;
use mimu_sim::digitize::Digitizer;
use mimu_sim::lowpass::{FilterStage, LowPass};
use mimu_sim::{ArraySimulator, Block, ImuConfig, ProfileSpec};

fn stage(low_pass: LowPass) -> FilterStage {
    FilterStage {
        internal_rate_hz: 1000.0,
        low_pass,
    }
}

#[test]
fn butterworth_response_is_the_prewarped_analog_one() {
    for order in 1..=5 {
        for cutoff_hz in [5.0, 42.0, 188.0, 400.0] {
            let f = stage(LowPass::Butterworth { order, cutoff_hz })
                .filter()
                .unwrap();
            let k = (std::f64::consts::PI * cutoff_hz / 1000.0).tan();
            for hz in [0.0, 1.0, 20.0, cutoff_hz, 150.0, 333.0, 499.0] {
                let r = (std::f64::consts::PI * hz / 1000.0).tan() / k;
                let want = 1.0 / (1.0 + r.powi(2 * order as i32)).sqrt();
                let got = f.gain_at(hz / 1000.0);
                assert!(
                    (got - want).abs() < 1e-9,
                    "order {order} fc {cutoff_hz} at {hz}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn filtering_a_sine_matches_the_gain_and_a_constant_passes() {
    let mut f = stage(LowPass::Butterworth {
        order: 3,
        cutoff_hz: 42.0,
    })
    .filter()
    .unwrap();
    let hz = 60.0;
    let (mut peak, n) = (0.0f64, 20_000);
    for i in 0..n {
        let y = f.step((std::f64::consts::TAU * hz * i as f64 / 1000.0).sin());
        if i > n / 2 {
            peak = peak.max(y.abs());
        }
    }
    assert!(rel(peak, f.gain_at(hz / 1000.0)).abs() < 2e-3, "{peak}");
    f.reset_to(-3.0);
    for _ in 0..10 {
        assert!((f.step(-3.0) + 3.0).abs() < 1e-12);
    }
}

#[test]
fn moving_average_is_the_mean_of_the_window() {
    let mut f = stage(LowPass::MovingAverage { length: 4 })
        .filter()
        .unwrap();
    let x = [4.0, 8.0, 0.0, 4.0, 12.0, -4.0];
    let y: Vec<f64> = x.iter().map(|&v| f.step(v)).collect();
    assert_eq!(y, [1.0, 3.0, 3.0, 4.0, 6.0, 3.0]);
    // zeros at every alias of a decimation by its length: no aliasing gain
    let g = stage(LowPass::MovingAverage { length: 5 })
        .white_gain(200.0)
        .unwrap();
    assert!((g - 1.0).abs() < 1e-12, "{g}");
}

#[test]
fn bad_filter_settings_are_refused_by_name() {
    let bad = [
        (stage(LowPass::Mpu9150Dlpf { dlpf_cfg: 7 }), "dlpf_cfg"),
        (stage(LowPass::Mpu9150Dlpf { dlpf_cfg: 0 }), "dlpf_cfg"),
        (
            stage(LowPass::Butterworth {
                order: 0,
                cutoff_hz: 42.0,
            }),
            "order",
        ),
        (
            stage(LowPass::Butterworth {
                order: 2,
                cutoff_hz: 600.0,
            }),
            "cutoff_hz",
        ),
        (stage(LowPass::MovingAverage { length: 0 }), "length"),
    ];
    for (s, name) in bad {
        let e = s.filter().unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    let e = stage(LowPass::MovingAverage { length: 3 })
        .decimation(300.0)
        .unwrap_err();
    assert!(e.to_string().contains("internal_rate_hz"), "{e}");
}

fn one_sensor(filter: Option<FilterStage>) -> ArrayConfig {
    ArrayConfig {
        rate_hz: 200.0,
        digitizer: Digitizer::ideal(),
        flicker: Default::default(),
        filter,
        correlation: None,
        imu: vec![ImuConfig {
            arw_deg_per_sqrt_s: [0.01; 3],
            bias_dps: [0.3, -0.2, 0.1],
            ..ImuConfig::default()
        }],
    }
}

#[test]
fn output_arw_is_the_configured_one_behind_every_dlpf() {
    // 1 h at 200 Hz: sigma(tau = 1 s) = N to about 1.5 % (3 axes pooled)
    for cfg in [1u8, 3, 5] {
        let c = one_sensor(Some(FilterStage::mpu9150(cfg)));
        let mut sim =
            ArraySimulator::new(&c, &ProfileSpec::Static, 3600.0, 40 + u64::from(cfg)).unwrap();
        let mut y = [Vec::new(), Vec::new(), Vec::new()];
        let mut block = Block::default();
        while sim.fill_block(&mut block, 4096, 1).unwrap() > 0 {
            for f in 0..block.len() {
                for a in 0..3 {
                    y[a].push(block.gyro(f, 0)[a]);
                }
            }
        }
        let var: f64 = y
            .iter()
            .map(|s| oadev(s, 1.0 / 200.0, 200).powi(2))
            .sum::<f64>()
            / 3.0;
        let g = FilterStage::mpu9150(cfg).white_gain(200.0).unwrap();
        assert!(
            rel(var.sqrt(), 0.01).abs() < 0.03,
            "DLPF_CFG {cfg} (g = {g}): {}",
            var.sqrt()
        );
        let mean = y[0].iter().sum::<f64>() / y[0].len() as f64;
        assert!((mean - 0.3).abs() < 0.01, "{mean}");
    }
    // the 188 Hz band reaches past the 100 Hz Nyquist frequency: without the gain it would
    // read 36 % high
    let g = FilterStage::mpu9150(1).white_gain(200.0).unwrap();
    assert!(g > 1.3 && g < 1.4, "{g}");
}

#[test]
fn filtered_array_is_the_same_on_any_thread_count_and_frame_by_frame() {
    let mut c = ArrayConfig::paper_board();
    c.imu.truncate(3);
    let profile: ProfileSpec = "sine:2:30".parse().unwrap();
    let run = |threads: usize| {
        let mut sim = ArraySimulator::new(&c, &profile, 3.0, 9).unwrap();
        let mut out = Vec::new();
        let mut block = Block::default();
        while sim.fill_block(&mut block, 97, threads).unwrap() > 0 {
            out.extend_from_slice(&block.gyro_dps);
        }
        out
    };
    let one = run(1);
    assert_eq!(one, run(3));
    let frames: Vec<[f64; 3]> = ArraySimulator::new(&c, &profile, 3.0, 9)
        .unwrap()
        .flat_map(|f| f.unwrap().gyro_dps)
        .collect();
    assert_eq!(one, frames);
    // the 42 Hz DLPF delays a 2 Hz sine by about its group delay (5.4 ms), so the error
    // against the truth is mostly that lag: 30 * 2 pi * 2 * 0.0054 ~ 2 deg/s at most (plus
    // noise and quantization)
    let mut sim = ArraySimulator::new(&c, &profile, 3.0, 9).unwrap();
    let mut worst = 0.0f64;
    while let Some(f) = sim.next_frame() {
        let f = f.unwrap();
        if f.index > 20 {
            // z axis (the sine's), less sensor 0's constant z bias of 0.27 deg/s
            worst = worst.max((f.gyro_dps[0][2] - 0.27 - f.truth_dps[2]).abs());
        }
    }
    assert!(worst > 1.0 && worst < 3.0, "{worst}");
}

#[test]
fn filter_stage_round_trips_through_toml() {
    let c = ArrayConfig::paper_board();
    let text = c.to_toml_string();
    assert!(text.contains("mpu9150_dlpf"), "{text}");
    assert_eq!(ArrayConfig::from_toml_str(&text, "x.toml").unwrap(), c);
    let bad = text.replace("internal_rate_hz = 1000.0", "internal_rate_hz = 1010.0");
    let e = ArrayConfig::from_toml_str(&bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("whole multiple"),
        "{e}"
    );
}
