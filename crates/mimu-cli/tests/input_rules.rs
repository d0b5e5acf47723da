//! The input layer seen from the commands: `mimu info` says how time was read, `mimu compare
//! --truth` finds the truth's gyro columns by name and aligns its time base, `mimu filter` reads
//! mimu's own array CSV, and an MCAP whose IMUs share epoch stamps round-trips through
//! `mimu convert` with every message and exact values.
mod common;
use common::{McapTopic, calibrate, data_dir, mimu, ok, robot_data, stderr, tmp, write_imu_mcap};

use std::path::PathBuf;

fn csv(name: &str) -> PathBuf {
    let p = data_dir("csv").join(name);
    assert!(p.is_file(), "{}: missing", p.display());
    p
}

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn info_says_how_the_time_column_was_read() {
    for (file, says) in [
        (
            "seconds_from_zero.csv",
            "time: column `t` in s (from the values: a value with a fraction (0.01) means seconds)",
        ),
        (
            "euroc_data.csv",
            "time: column `#timestamp` in ns (as the header states)",
        ),
        (
            "rostopic_echo_p.csv",
            "time: column `field.header.stamp` in ns (from the column name",
        ),
        ("ros2_export.csv", "(a split ROS stamp)"),
        (
            "units_row.csv",
            "time: column `timestamp` in ms (as the header states)",
        ),
    ] {
        let o = mimu(&["info", csv(file).to_str().unwrap()]);
        ok(&o);
        let out = stdout(&o);
        assert!(out.contains(says), "{file}: {out}");
        assert!(out.contains("frames: 3"), "{file}: {out}");
    }
    let o = mimu(&["info", csv("ambiguous_integer_time.csv").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("ambiguous_integer_time.csv:line 2: time column `t`"),
        "{}",
        stderr(&o)
    );
    let o = mimu(&[
        "info",
        csv("ambiguous_integer_time.csv").to_str().unwrap(),
        "--time-unit",
        "s",
    ]);
    ok(&o);
    assert!(
        stdout(&o).contains("rate: measured 1.000 Hz"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn info_reports_the_file_not_a_grid() {
    let f = robot_data().join("talbot_ugv_run1_imu1.csv");
    let o = mimu(&["info", f.to_str().unwrap()]);
    ok(&o);
    let out = stdout(&o);
    assert!(out.contains("frames: 7412"), "{out}");
    assert!(out.contains("max 101.000 ms"), "{out}");
    assert!(
        out.contains("input talbot_ugv_run1_imu1.csv: 7412 messages"),
        "{out}"
    );
}

#[test]
fn the_authors_virtual_imu_is_a_truth_by_column_names_and_seconds_from_the_start() {
    let d = robot_data();
    let dir = tmp("truth");
    let imu1 = d.join("talbot_ugv_run1_imu1.csv");
    let calib = dir.join("imu1.toml");
    ok(&calibrate(&imu1, &calib, &["--to-s", "2"]));
    let truth = d.join("talbot_ugv_run1_imuv.csv");
    let o = mimu(&[
        "compare",
        imu1.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
        "--json",
        "-",
    ]);
    ok(&o);
    let e = stderr(&o);
    assert!(e.contains("truth columns `wx`, `wy`, `wz` in rad/s"), "{e}");
    assert!(e.contains("seconds from the start"), "{e}");
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = doc["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["method"] == "imu:0")
        .unwrap();
    // imuv is the fusion of five IMUs in imu1's frame on imu1's stamps: imu1 itself is within
    // about 1 deg/s of it, at zero lag (the accelerations taken as rates would be ~500 deg/s
    // off, a misaligned time base tens of ms of lag)
    for a in 0..3 {
        let rms = m["rms_error_dps"][a].as_f64().unwrap();
        assert!(rms < 2.0, "axis {a}: {rms} deg/s");
    }
    assert!(m["lag_ms"].as_f64().unwrap().abs() < 1.0, "{m}");

    // a truth with no gyro columns, and one on another day, are refused
    let accel_only = dir.join("accel_only.csv");
    std::fs::write(&accel_only, "t,ax,ay,az\n0.0,1,2,3\n1.0,1,2,3\n").unwrap();
    let far = dir.join("far.csv");
    std::fs::write(&far, "t,wx,wy,wz\n1000.0,1,2,3\n1001.0,1,2,3\n").unwrap();
    for (t, says) in [
        (&accel_only, "no gyro columns"),
        (&far, "does not overlap the log"),
    ] {
        let o = mimu(&[
            "compare",
            imu1.to_str().unwrap(),
            "--calib",
            calib.to_str().unwrap(),
            "--truth",
            t.to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
}

#[test]
fn filter_reads_the_array_csv_with_its_comment_lines() {
    let o = mimu(&[
        "filter",
        "--order",
        "1",
        "--horizon",
        "2",
        csv("array_with_comments.csv").to_str().unwrap(),
    ]);
    ok(&o);
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "# gyro_unit=deg/s", "{out}");
    assert_eq!(
        lines[2],
        "t,imu0.gx,imu0.gy,imu0.gz,imu1.gx,imu1.gy,imu1.gz"
    );
    // K = 1, N = 2: the mean of the last two samples (the first row is the first sample)
    assert_eq!(lines[3], "0,1.5,-2.25,0.125,-1.5,2.25,-0.125");
    assert_eq!(lines[4], "0.01,1.625,-2.125,0.1875,-1.625,2.125,-0.1875");
    assert_eq!(lines.len(), 6);
}

#[test]
fn an_mcap_with_shared_epoch_stamps_round_trips_through_convert_exactly() {
    let dir = tmp("mcap-shared");
    let path = dir.join("array.mcap");
    // two IMUs on the same stamps from 1.7e9 s (Unix time), 200 Hz, 4000 messages each, with
    // values that need all 17 digits
    let value = |i: usize, k: usize| {
        let x = ((k * 7919 + i * 104_729) % 10_007) as f64;
        [x * 1e-4 + 1.0 / 3.0, -x * 3e-5 - 0.1, (x * 0.001).sin()]
    };
    let topics: Vec<McapTopic> = (0..2)
        .map(|i| McapTopic {
            topic: ["/imu_a", "/imu_b"][i],
            first_ns: 1_700_000_000_000_000_000,
            period_ns: 5_000_000,
            gyro: (0..4000).map(|k| value(i, k)).collect(),
        })
        .collect();
    write_imu_mcap(&path, &topics);
    let info = mimu(&["info", path.to_str().unwrap()]);
    ok(&info);
    let text = stdout(&info);
    assert!(text.contains("rate: nominal 200.000 Hz"), "{text}");
    // from integer stamps: 3999 intervals of exactly 5 ms (epoch seconds as f64 said 199.9999975)
    assert!(
        text.contains("input /imu_a: 4000 messages over 19.995 s (200.000000 Hz mean)"),
        "{text}"
    );
    assert!(text.contains("share stamps"), "{text}");
    let out = dir.join("array.csv");
    let o = mimu(&[
        "convert",
        path.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    ok(&o);
    assert!(!stderr(&o).contains("resampled"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4000);
    for (k, r) in rows.iter().enumerate() {
        let ns = 1_700_000_000_000_000_000i64 + k as i64 * 5_000_000;
        assert_eq!(r[0], mimu_io::table::time::format_ns_as_s(ns));
        for i in 0..2 {
            for a in 0..3 {
                let v: f64 = r[1 + i * 6 + a].parse().unwrap();
                assert_eq!(
                    v.to_bits(),
                    value(i, k)[a].to_bits(),
                    "row {k} imu {i} axis {a}"
                );
            }
        }
    }
    // and the CSV reads back to the same frames, stamps exact
    let mut back = mimu_io::open_log(&[out], &mimu_io::ReadOptions::default()).unwrap();
    let mut f = mimu_io::Frame::for_meta(back.meta());
    let mut k = 0i64;
    while back.next_frame(&mut f).unwrap() {
        assert_eq!(f.t_ns, 1_700_000_000_000_000_000 + k * 5_000_000);
        k += 1;
    }
    assert_eq!(k, 4000);
}

#[test]
fn calibrate_on_a_window_reads_the_rate_from_the_frames_inside_it() {
    // 30 s at exactly 200 Hz, no stated rate: the rate comes from the stamps read; the frame
    // at the window's end is not one of them (it once made 200 Hz read 200.1 Hz on 10 s)
    let dir = tmp("window-rate");
    let log = dir.join("still.csv");
    let mut text = String::from("t,gx,gy,gz\n");
    let mut state = 7u64;
    for k in 0..6000u64 {
        let mut cell = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
        };
        text += &format!(
            "{},{:.6},{:.6},{:.6}\n",
            k as f64 * 0.005,
            cell(),
            cell(),
            cell()
        );
    }
    std::fs::write(&log, text).unwrap();
    for to_s in ["10", "29.5"] {
        let calib = dir.join(format!("calib-{to_s}.toml"));
        ok(&calibrate(&log, &calib, &["--to-s", to_s]));
        let toml = std::fs::read_to_string(&calib).unwrap();
        let rate: f64 = toml
            .lines()
            .find_map(|l| l.strip_prefix("rate_hz = "))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("no rate_hz in {toml}"));
        assert!((rate - 200.0).abs() < 1e-9, "--to-s {to_s}: rate {rate} Hz");
    }
}
