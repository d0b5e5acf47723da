//! `mimu allan --kalibr`: one imu.yaml per IMU of a multi-IMU log (or Kalibr's chain layout),
//! the random walk from the slope line or its upper bound where the fit has none, the channels
//! and sensors left out named, and no output left behind when one of them cannot be written.
mod common;
use common::{mimu, ok, simulate_paper, stderr, tmp};

use std::path::Path;

/// The paper preset's Table 1 ARW, deg/sqrt(s).
use mimu_sim::config::PAPER_TABLE1_ARW_DEG_PER_SQRT_S as TABLE1;

fn value(y: &str, key: &str) -> f64 {
    let line = y
        .lines()
        .map(str::trim_start)
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("{key} in {y}"));
    line[key.len()..]
        .trim_start_matches(':')
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

fn simulate(dir: &Path) -> std::path::PathBuf {
    simulate_paper(dir, "static.csv", &["--duration", "120", "--seed", "11"])
}

#[test]
fn one_file_per_imu_with_its_own_noise() {
    let dir = tmp("files");
    let log = simulate(&dir);
    let yaml = dir.join("imu.yaml");
    let o = mimu(&[
        "allan",
        log.to_str().unwrap(),
        "--kalibr",
        yaml.to_str().unwrap(),
    ]);
    ok(&o);
    assert!(!yaml.exists(), "several IMUs: no merged file");
    for (i, arws) in TABLE1.iter().enumerate() {
        let arw = arws.iter().copied().fold(0.0, f64::max);
        let p = dir.join(format!("imu-imu{i}.yaml"));
        assert!(stderr(&o).contains(p.to_str().unwrap()));
        let y = std::fs::read_to_string(&p).unwrap();
        assert!(
            y.contains(&format!("rostopic: /imu{i}\n")) && y.contains("update_rate: 200"),
            "{y}"
        );
        let n = value(&y, "gyroscope_noise_density");
        let want = arw.to_radians();
        eprintln!("FIGURES kalibr imu{i} gyroscope_noise_density {n:.4e} vs Table 1 {want:.4e}");
        assert!((n / want - 1.0).abs() < 0.12, "imu{i}: {n} vs {want}");
        assert!(value(&y, "gyroscope_random_walk") > 0.0);
        // each axis says where its random walk comes from, and the missing accelerometer is named
        assert_eq!(y.matches(&format!("#   imu{i}.g")).count(), 3, "{y}");
        assert!(y.contains("no accelerometer channel"), "{y}");
        assert!(!y.contains("accelerometer_noise_density:"));
    }
    let chain = dir.join("chain.yaml");
    let o = mimu(&[
        "allan",
        log.to_str().unwrap(),
        "--kalibr",
        chain.to_str().unwrap(),
        "--kalibr-layout",
        "chain",
    ]);
    ok(&o);
    let y = std::fs::read_to_string(&chain).unwrap();
    for i in 0..4 {
        assert!(y.contains(&format!("\nimu{i}:\n")), "{y}");
    }
    assert_eq!(y.matches("  gyroscope_noise_density:").count(), 4);
}

/// `t` and white noise on `imu0.gx..az` (gyro deg/s, accel m/s^2) and `imu1.gx..gz`, 100 Hz.
fn gyro_and_accel_csv(path: &Path) {
    let mut s = 5u64;
    let mut u = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut text = String::from("t");
    for c in ["gx", "gy", "gz"] {
        text += &format!(",imu0.{c}[deg/s]");
    }
    for c in ["ax", "ay", "az"] {
        text += &format!(",imu0.{c}[m/s^2]");
    }
    for c in ["gx", "gy", "gz"] {
        text += &format!(",imu1.{c}[deg/s]");
    }
    text.push('\n');
    for k in 0..20_000 {
        text += &format!("{:.2}", k as f64 / 100.0);
        for c in 0..9 {
            let scale = if (3..6).contains(&c) { 0.02 } else { 0.2 };
            text += &format!(",{:.6}", scale * u());
        }
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn accelerometers_where_present_and_all_or_nothing() {
    let dir = tmp("accel");
    let csv = dir.join("log.csv");
    gyro_and_accel_csv(&csv);
    let yaml = dir.join("imu.yaml");
    // imu-imu1.yaml cannot be created (a directory is in its place): neither file is left
    let blocked = dir.join("imu-imu1.yaml");
    std::fs::create_dir_all(&blocked).unwrap();
    let o = mimu(&[
        "allan",
        csv.to_str().unwrap(),
        "--kalibr",
        yaml.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("imu-imu1.yaml"), "{}", stderr(&o));
    assert!(!dir.join("imu-imu0.yaml").exists());
    std::fs::remove_dir(&blocked).unwrap();
    ok(&mimu(&[
        "allan",
        csv.to_str().unwrap(),
        "--kalibr",
        yaml.to_str().unwrap(),
    ]));
    let y0 = std::fs::read_to_string(dir.join("imu-imu0.yaml")).unwrap();
    // uniform noise of width 0.02 m/s^2 at 100 Hz: N = 0.02 / sqrt(12) / 10
    let na = value(&y0, "accelerometer_noise_density");
    assert!(
        (na / (0.02 / 12f64.sqrt() / 10.0) - 1.0).abs() < 0.1,
        "{na}"
    );
    assert!(value(&y0, "accelerometer_random_walk") > 0.0);
    let y1 = std::fs::read_to_string(dir.join("imu-imu1.yaml")).unwrap();
    assert!(
        y1.contains("no accelerometer channel") && y1.contains("rostopic: /imu1"),
        "{y1}"
    );
}
