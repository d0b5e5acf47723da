//! Helpers shared by the `mimu` CLI integration tests: running the binary, scratch directories
//! and checking the exit status. Each test binary uses a subset of them.
#![allow(dead_code, reason = "each test binary uses a subset of the helpers")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub mod sine;
pub mod svg;

/// Runs the `mimu` binary with `args` and collects its output.
pub fn mimu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .output()
        .expect("run mimu")
}

/// A fresh-or-reused scratch directory `mimu-<test binary>-<pid>-<name>` under the system temp dir.
pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "mimu-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The process's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that the process exited with success, showing its standard error if not.
#[track_caller]
pub fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Runs `mimu fuse <log> --calib <calib> <args...>`.
pub fn fuse(log: &Path, calib: &Path, args: &[&str]) -> Output {
    let head = [
        "fuse",
        log.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
    ];
    mimu(&[&head[..], args].concat())
}

/// `mimu simulate --preset paper ARGS -o DIR/NAME` (the paper's array: profile, duration,
/// seed, rate and the rest from `args`), checked; the log's path.
pub fn simulate_paper(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let log = dir.join(name);
    let head = ["simulate", "--preset", "paper"];
    let tail = ["-o", log.to_str().unwrap()];
    ok(&mimu(&[&head[..], args, &tail[..]].concat()));
    log
}

/// Runs `mimu calibrate LOG ARGS -o OUT` (not checked: some tests want its error).
pub fn calibrate(log: &Path, out: &Path, args: &[&str]) -> Output {
    let head = ["calibrate", log.to_str().unwrap()];
    let tail = ["-o", out.to_str().unwrap()];
    mimu(&[&head[..], args, &tail[..]].concat())
}

/// A simulated log of the paper's array and its calibration.
pub struct Calibrated {
    /// The log, `DIR/s.csv`.
    pub log: PathBuf,
    /// Its calibration (`mimu calibrate`, stretches at rest), `DIR/c.toml`.
    pub calib: PathBuf,
}

impl Calibrated {
    /// Runs `mimu fuse LOG --calib CALIB ARGS -o OUT` on the log, checked; `OUT`.
    pub fn fuse(&self, out: &Path, args: &[&str]) -> PathBuf {
        let tail = ["-o", out.to_str().unwrap()];
        ok(&fuse(&self.log, &self.calib, &[args, &tail[..]].concat()));
        out.to_path_buf()
    }
}

/// [`simulate_paper`] with `sim_args` to `DIR/s.csv`, then `mimu calibrate` of it with
/// `calib_args` to `DIR/c.toml`, both checked: the first two steps of simulate -> calibrate ->
/// fuse ([`Calibrated::fuse`]).
pub fn simulate_and_calibrate(dir: &Path, sim_args: &[&str], calib_args: &[&str]) -> Calibrated {
    let log = simulate_paper(dir, "s.csv", sim_args);
    let calib = dir.join("c.toml");
    ok(&calibrate(&log, &calib, calib_args));
    Calibrated { log, calib }
}

/// The repository's real data sets, `tests/data/` (each with its LICENSE and PROVENANCE).
pub fn data_dir(set: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(set);
    assert!(
        d.is_dir(),
        "{}: the repository's test data is missing",
        d.display()
    );
    d
}

/// The real 5-IMU robot logs, `tests/data/multi-imu-5-robot`.
pub fn robot_data() -> PathBuf {
    data_dir("multi-imu-5-robot")
}

/// The five IMU files of robot run `run` (e.g. `talbot_ugv_run1`).
pub fn robot_imus(data: &Path, run: &str) -> Vec<String> {
    (1..=5)
        .map(|i| data.join(format!("{run}_imu{i}.csv")).display().to_string())
        .collect()
}

/// `mimu calibrate` of the five IMUs of `talbot_ugv_run1` over its first 2 s (at rest), with
/// the rotations of its Kalibr chain, written to `calib`.
pub fn calibrate_robot(data: &Path, calib: &Path) -> Output {
    calibrate_robot_with(data, calib, &[])
}

/// `--imu FILE` for each of `files`, in order.
pub fn imu_args(files: &[String]) -> Vec<String> {
    files
        .iter()
        .flat_map(|f| ["--imu".to_string(), f.clone()])
        .collect()
}

/// Runs `mimu fuse --imu FILE.. --calib CALIB -o OUT EXTRA..` over the per-IMU files `imus`.
pub fn fuse_imus(imus: &[String], calib: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut a = vec!["fuse".to_string()];
    a.extend(imu_args(imus));
    a.extend(
        [
            "--calib",
            calib.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]
        .map(String::from),
    );
    a.extend(extra.iter().map(|s| s.to_string()));
    mimu(&a.iter().map(String::as_str).collect::<Vec<_>>())
}

/// [`calibrate_robot`] with `extra` arguments (e.g. `--kalibr-noise`).
pub fn calibrate_robot_with(data: &Path, calib: &Path, extra: &[&str]) -> Output {
    calibrate_robot_imus(data, &robot_imus(data, "talbot_ugv_run1"), calib, extra)
}

/// [`calibrate_robot_with`] of the IMU files `imus` of `talbot_ugv_run1` only (a subset of
/// the array).
pub fn calibrate_robot_imus(data: &Path, imus: &[String], calib: &Path, extra: &[&str]) -> Output {
    let chain = data
        .join("kalibr_imu_chain_000-imu.yaml")
        .display()
        .to_string();
    let mut args = vec!["calibrate".to_string()];
    args.extend(imu_args(imus));
    args.extend(
        [
            "--to-s",
            "2.0",
            "--kalibr-chain",
            &chain,
            "-o",
            calib.to_str().unwrap(),
        ]
        .map(String::from),
    );
    args.extend(extra.iter().map(|s| s.to_string()));
    mimu(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// One IMU topic of [`write_imu_mcap`]: topic name, first stamp and period [ns], and the gyro
/// value of each message (the accelerometer reads [0, 0, 9.81]).
pub struct McapTopic<'a> {
    pub topic: &'a str,
    pub first_ns: u64,
    pub period_ns: u64,
    pub gyro: Vec<[f64; 3]>,
}

/// Writes a ROS 2 MCAP with one `sensor_msgs/msg/Imu` topic per entry, messages interleaved in
/// time order as a recorder writes them.
pub fn write_imu_mcap(path: &Path, topics: &[McapTopic]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .create(file)
        .unwrap();
    let schema = w.add_schema("sensor_msgs/msg/Imu", "ros2msg", b"").unwrap();
    let ids: Vec<u16> = topics
        .iter()
        .map(|t| {
            w.add_channel(schema, t.topic, "cdr", &std::collections::BTreeMap::new())
                .unwrap()
        })
        .collect();
    let mut messages: Vec<(u64, usize, usize)> = topics
        .iter()
        .enumerate()
        .flat_map(|(i, t)| {
            (0..t.gyro.len()).map(move |k| (t.first_ns + k as u64 * t.period_ns, i, k))
        })
        .collect();
    messages.sort();
    for (ns, i, k) in messages {
        let data = mimu_io::mcap_imu::encode_imu(
            (ns / 1_000_000_000) as i32,
            (ns % 1_000_000_000) as u32,
            "imu",
            topics[i].gyro[k],
            [0.0, 0.0, 9.81],
        );
        let header = mcap::records::MessageHeader {
            channel_id: ids[i],
            sequence: k as u32,
            log_time: ns,
            publish_time: ns,
        };
        w.write_to_known_channel(&header, &data).unwrap();
    }
    w.finish().unwrap();
}
