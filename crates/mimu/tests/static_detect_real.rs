//! The moving-variance test on a real IMU: the calibration session of
//! `tests/data/single-imu-calibration-session` (six static poses and three full turns, sections
//! listed by its authors), gyroscope and accelerometer.
use std::path::Path;

use mimu::static_detect::{StaticOptions, detect_static};
use mimu_io::{Frame, ReadOptions, open_log};

const RATE_HZ: f64 = 102.4;

fn session() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/single-imu-calibration-session")
}

/// `(name, start, end)` sample ranges of the session's section list.
fn sections() -> Vec<(String, usize, usize)> {
    let text =
        std::fs::read_to_string(session().join("example_ferraris_session_list.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object()
        .unwrap()
        .iter()
        .map(|(k, r)| {
            (
                k.clone(),
                r["start"].as_u64().unwrap() as usize,
                r["end"].as_u64().unwrap() as usize,
            )
        })
        .collect()
}

#[test]
fn finds_the_static_poses_and_none_of_the_turns() {
    let log = session().join("example_ferraris_session.csv");
    let options = ReadOptions {
        rate_hz: Some(RATE_HZ),
        ..ReadOptions::default()
    };
    let mut reader = open_log(&[log], &options).unwrap();
    assert!(reader.meta().has_accel());
    let mut frame = Frame::for_meta(reader.meta());
    let (mut gyro, mut accel) = (Vec::new(), Vec::new());
    while reader.next_frame(&mut frame).unwrap() {
        gyro.push(frame.gyro[0]);
        accel.push(frame.accel[0]);
    }
    let found = detect_static(&[&gyro, &accel], RATE_HZ, None, &StaticOptions::default()).unwrap();
    let covered = |a: usize, b: usize| -> usize {
        found
            .segments
            .iter()
            .map(|g| b.min(g.end).saturating_sub(a.max(g.start)))
            .sum()
    };
    eprintln!("FIGURES ferraris at rest: {:?}", found.segments);
    for (name, a, b) in sections() {
        let share = covered(a, b) as f64 / (b - a) as f64;
        if name.ends_with("_rot") {
            assert_eq!(share, 0.0, "{name}: a turn taken as rest");
        } else {
            // the authors' hand-cut poses: at least 90 % of each is found at rest
            assert!(
                share >= 0.9,
                "{name}: only {share} of the pose found at rest"
            );
        }
    }
    // and the log is not taken as at rest as a whole: the moves between poses are left out
    assert!(
        found.static_samples() < gyro.len() * 3 / 4,
        "{}",
        found.static_samples()
    );
}
