//! `mimu allan --kalibr`: one imu.yaml per IMU of a multi-IMU log (or Kalibr's chain layout),
//! the random walk from the slope line or its upper bound where the fit has none, the channels
//! and sensors left out named, no output (yaml, --json or --plot) left behind when one of them
//! cannot be written, and each IMU's `update_rate` its own.
mod common;
use common::{data_dir, mimu, ok, simulate_paper, stderr, tmp};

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

/// Runs `mimu allan LOG ARGS` and asserts that it failed and that none of `outputs` exists.
#[track_caller]
fn refused_leaving_nothing(log: &Path, args: &[&str], outputs: &[std::path::PathBuf]) -> String {
    let o = mimu(&[&["allan", log.to_str().unwrap()][..], args].concat());
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} succeeded: {err}");
    for p in outputs {
        assert!(
            std::fs::symlink_metadata(p).is_err(),
            "{args:?}: {} was left: {err}",
            p.display()
        );
    }
    err
}

/// The entries of `dir`, names only.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn json_and_plot_are_not_left_when_a_kalibr_file_fails() {
    let dir = tmp("all-or-none");
    let log = simulate(&dir);
    let input = std::fs::read(&log).unwrap();
    let s = |p: &std::path::PathBuf| p.to_str().unwrap().to_string();

    // a directory in the place of the third IMU's yaml
    let k3 = dir.join("k3");
    std::fs::remove_dir_all(&k3).ok();
    std::fs::create_dir_all(k3.join("imu-imu2.yaml")).unwrap();
    let (json, plot) = (k3.join("a.json"), k3.join("p.svg"));
    let yamls: Vec<_> = [0, 1, 3]
        .iter()
        .map(|i| k3.join(format!("imu-imu{i}.yaml")))
        .collect();
    let err = refused_leaving_nothing(
        &log,
        &[
            "--kalibr",
            &s(&k3.join("imu.yaml")),
            "--json",
            &s(&json),
            "--plot",
            &s(&plot),
        ],
        &[&[json.clone(), plot.clone()][..], &yamls].concat(),
    );
    assert!(err.contains("imu-imu2.yaml"), "{err}");
    assert_eq!(names(&k3), ["imu-imu2.yaml"], "temporary files left");
    assert!(k3.join("imu-imu2.yaml").is_dir());

    // the Kalibr folder does not exist
    let missing = Path::new("/nonexist-mimu-test");
    assert!(!missing.exists());
    let j1 = dir.join("j1.json");
    let err = refused_leaving_nothing(
        &log,
        &["--kalibr", &s(&missing.join("x.yaml")), "--json", &s(&j1)],
        std::slice::from_ref(&j1),
    );
    assert!(err.contains("nonexist-mimu-test"), "{err}");

    #[cfg(unix)]
    {
        // the second IMU's yaml is a symlink to the input: refused, the input untouched
        let k7 = dir.join("k7");
        std::fs::remove_dir_all(&k7).ok();
        std::fs::create_dir_all(&k7).unwrap();
        std::os::unix::fs::symlink("../static.csv", k7.join("imu-imu1.yaml")).unwrap();
        let (json, plot) = (k7.join("a.json"), k7.join("p.svg"));
        let err = refused_leaving_nothing(
            &log,
            &[
                "--kalibr",
                &s(&k7.join("imu.yaml")),
                "--json",
                &s(&json),
                "--plot",
                &s(&plot),
            ],
            &[json, plot, k7.join("imu-imu0.yaml")],
        );
        assert!(err.contains("refusing to overwrite an input"), "{err}");
        assert_eq!(names(&k7), ["imu-imu1.yaml"]);
        assert_eq!(std::fs::read(&log).unwrap(), input, "the input changed");
    }

    // with nothing in the way all are written, and nothing else
    let k8 = dir.join("k8");
    std::fs::remove_dir_all(&k8).ok();
    std::fs::create_dir_all(&k8).unwrap();
    ok(&mimu(&[
        "allan",
        &s(&log),
        "--kalibr",
        &s(&k8.join("imu.yaml")),
        "--json",
        &s(&k8.join("a.json")),
        "--plot",
        &s(&k8.join("p.svg")),
    ]));
    let mut want = vec!["a.json".to_string(), "p.svg".into()];
    want.extend((0..4).map(|i| format!("imu-imu{i}.yaml")));
    want.sort();
    assert_eq!(names(&k8), want);
    assert!(
        std::fs::read_to_string(k8.join("p.svg"))
            .unwrap()
            .contains("<svg")
    );
}

/// `(n - 1) / (last - first)` of each topic's stamps in the bags' `expected.csv`.
fn expected_rates() -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(data_dir("bags").join("expected.csv")).unwrap();
    let mut stamps: Vec<(String, Vec<i64>)> = Vec::new();
    for line in text.lines().skip(1) {
        let mut f = line.split(',');
        let (topic, ns) = (f.next().unwrap(), f.next().unwrap().parse().unwrap());
        match stamps.iter_mut().find(|(t, _)| t == topic) {
            Some((_, v)) => v.push(ns),
            None => stamps.push((topic.to_string(), vec![ns])),
        }
    }
    stamps
        .into_iter()
        .map(|(t, v)| {
            let span = (v[v.len() - 1] - v[0]) as f64;
            (t, (v.len() - 1) as f64 * 1e9 / span)
        })
        .collect()
}

#[test]
fn each_imu_gets_the_rate_of_its_own_stamps() {
    let rates = expected_rates();
    assert_eq!(rates.len(), 2, "{rates:?}");
    // the two topics' rates differ by far more than the tolerance below
    assert!((rates[0].1 / rates[1].1 - 1.0).abs() > 1e-6, "{rates:?}");
    let bag = data_dir("bags").join("ros1.bag");
    let dir = tmp("bag-rates");
    let yaml = dir.join("imu.yaml");
    ok(&mimu(&[
        "allan",
        bag.to_str().unwrap(),
        "--kalibr",
        yaml.to_str().unwrap(),
    ]));
    for (topic, rate) in &rates {
        let p = dir.join(format!("imu-{}.yaml", topic.trim_start_matches('/')));
        let y = std::fs::read_to_string(&p).unwrap();
        assert!(y.contains(&format!("rostopic: {topic}\n")), "{y}");
        let got = value(&y, "update_rate");
        assert!((got / rate - 1.0).abs() < 1e-12, "{topic}: {got} vs {rate}");
    }
    let chain = dir.join("chain.yaml");
    ok(&mimu(&[
        "allan",
        bag.to_str().unwrap(),
        "--kalibr",
        chain.to_str().unwrap(),
        "--kalibr-layout",
        "chain",
    ]));
    let y = std::fs::read_to_string(&chain).unwrap();
    let got: Vec<f64> = y
        .lines()
        .filter(|l| l.trim_start().starts_with("update_rate"))
        .map(|l| value(l, "update_rate"))
        .collect();
    assert_eq!(got.len(), 2, "{y}");
    for (g, (topic, rate)) in got.iter().zip(&rates) {
        assert!((g / rate - 1.0).abs() < 1e-12, "{topic}: {g} vs {rate}");
    }
}
