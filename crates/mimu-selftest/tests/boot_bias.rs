//! The boot-time bias uses only valid samples; a sensor silent during the whole window is left
//! out of the fusion.
use mimu_core::calib::SensorCalib;
use mimu_log::{Frame, SensorSample, Status};
use mimu_selftest::board::{BoardError, BoardFusion, BootBias};
use mimu_selftest::{GYRO_DPS_PER_LSB, SENSORS, calibration};

/// A still frame: sensor i reads `q[i]` unless bit i of `missing` is set (then zeros, MISSING).
fn frame(q: [[i16; 3]; SENSORS], missing: u8) -> Frame<SENSORS> {
    Frame {
        sequence: 0,
        timestamp_us: 0,
        sensors: core::array::from_fn(|i| {
            if missing >> i & 1 != 0 {
                SensorSample {
                    status: Status::MISSING,
                    ..SensorSample::default()
                }
            } else {
                SensorSample {
                    gyro: q[i],
                    ..SensorSample::default()
                }
            }
        }),
    }
}

const Q: [[i16; 3]; SENSORS] = [[8, -5, 3], [-18, 7, 0], [4, 12, -10], [0, -3, 21]];

fn cal(i: usize, b: [f32; 3]) -> SensorCalib<f32> {
    SensorCalib {
        bias_dps: b,
        ..calibration()[i]
    }
}

#[test]
fn missing_samples_do_not_pull_the_bias_towards_zero() {
    let mut b = BootBias::new();
    // sensor 1 misses every other frame, sensor 3 one frame in four
    for k in 0..400 {
        let missing = (if k % 2 == 0 { 0b0010 } else { 0 }) | (if k % 4 == 0 { 0b1000 } else { 0 });
        b.push(&frame(Q, missing));
    }
    assert_eq!(b.frames(), 400);
    assert_eq!([b.samples(0), b.samples(1), b.samples(3)], [400, 200, 300]);
    let bias = b.bias_dps();
    for i in 0..SENSORS {
        let got = bias[i].unwrap();
        for a in 0..3 {
            let want = Q[i][a] as f32 * GYRO_DPS_PER_LSB;
            assert!(
                (got[a] - want).abs() <= 1e-6 * (1.0 + want.abs()),
                "sensor {i} axis {a}"
            );
        }
    }
}

#[test]
fn a_sensor_silent_through_the_window_is_left_out() {
    let mut b = BootBias::new();
    for _ in 0..400 {
        b.push(&frame(Q, 0b0100));
    }
    let bias = b.bias_dps();
    assert!(bias[2].is_none());
    let mut f = BoardFusion::new(&bias, cal).unwrap();
    assert_eq!(f.used_mask(), 0b1011);
    // the still board fuses to zero on the three others, also when sensor 2 comes back
    for missing in [0b0100, 0] {
        let mut q = Q;
        q[2] = [5000, 5000, 5000];
        let out = f.process(&frame(q, missing)).unwrap();
        assert_eq!(out.fused.used, [3; 3]);
        assert!(
            out.fused.rate.iter().all(|r| r.abs() < 1e-5),
            "{:?}",
            out.fused.rate
        );
    }
    let none = [None; SENSORS];
    assert_eq!(
        BoardFusion::new(&none, cal).unwrap_err(),
        BoardError::NoSensor
    );
}
