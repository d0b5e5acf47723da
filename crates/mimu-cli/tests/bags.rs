//! `mimu` on ROS bags as ROS users have them: the reference bags of `tests/data/bags` (ROS 2
//! directories with sqlite3 and mcap storage, ROS 1 bags uncompressed, bz2 and lz4), `--topic`,
//! and the errors for a directory that is not a bag and a topic that is not there.
mod common;

use std::path::PathBuf;

use common::{data_dir, mimu, ok, stderr, tmp};

fn bags() -> PathBuf {
    data_dir("bags")
}

/// (stamp ns, values) per topic from `expected.csv`.
fn expected(topic: &str) -> Vec<(i64, Vec<f64>)> {
    let text = std::fs::read_to_string(bags().join("expected.csv")).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| l.starts_with(&format!("{topic},")))
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[1].parse().unwrap(),
                c[2..].iter().map(|v| v.parse().unwrap()).collect(),
            )
        })
        .collect()
}

/// The data rows of a mimu array CSV: t [s] and the channels.
fn rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("t,"))
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect()
}

#[test]
fn info_reads_each_kind_of_bag_with_its_two_imu_topics() {
    let d = bags();
    for (bag, format) in [
        ("ros2_sqlite3", "ROS 2 bag"),
        ("ros2_mcap", "ROS 2 bag"),
        ("ros2_sqlite3/metadata.yaml", "ROS 2 bag"),
        ("ros1.bag", "ROS 1 bag"),
        ("ros1_bz2.bag", "ROS 1 bag"),
        ("ros1_lz4.bag", "ROS 1 bag"),
    ] {
        let o = mimu(&["info", d.join(bag).to_str().unwrap()]);
        ok(&o);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains(&format!("format: {format}")), "{bag}: {out}");
        assert!(out.contains("IMUs: 2 (/imu0, /imu1)"), "{bag}: {out}");
        assert!(out.contains("rate: measured 200.0"), "{bag}: {out}");
    }
}

#[test]
fn convert_gives_one_frame_per_message_of_a_topic_over_its_whole_span() {
    let dir = tmp("convert");
    let want = expected("/imu1");
    assert_eq!(want.len(), 300);
    for bag in [
        "ros2_sqlite3",
        "ros2_mcap",
        "ros1.bag",
        "ros1_bz2.bag",
        "ros1_lz4.bag",
    ] {
        let out = dir.join(format!("{}.csv", bag.replace('.', "_")));
        let o = mimu(&[
            "convert",
            bags().join(bag).to_str().unwrap(),
            "--topic",
            "/imu1",
            "-o",
            out.to_str().unwrap(),
        ]);
        ok(&o);
        let r = rows(&out);
        assert_eq!(r.len(), want.len(), "{bag}: a frame per message");
        assert!(r.iter().all(|row| row.len() == 7), "{bag}");
        // the grid starts at the first stamp, whose sample is taken as it is
        let t0 = want[0].0;
        assert!(
            (r[0][0] - t0 as f64 * 1e-9).abs() < 1e-6,
            "{bag}: {}",
            r[0][0]
        );
        assert_eq!(r[0][1..], want[0].1[..], "{bag}: the first message");
        let t_last = want[want.len() - 1].0 as f64 * 1e-9;
        assert!((r[r.len() - 1][0] - t_last).abs() < 1e-4, "{bag}");

        // both topics: one array of two IMUs over their common span
        let both = dir.join(format!("{}-both.csv", bag.replace('.', "_")));
        let o = mimu(&[
            "convert",
            bags().join(bag).to_str().unwrap(),
            "-o",
            both.to_str().unwrap(),
        ]);
        ok(&o);
        let r = rows(&both);
        assert!(
            r.len() >= 298 && r.len() <= 300,
            "{bag}: {} frames",
            r.len()
        );
        assert!(r.iter().all(|row| row.len() == 13), "{bag}");
    }
}

#[test]
fn allan_reads_the_chosen_topic_of_a_bag_sample_by_sample() {
    for bag in ["ros2_sqlite3", "ros2_mcap", "ros1.bag", "ros1_lz4.bag"] {
        let path = bags().join(bag);
        let o = mimu(&["allan", path.to_str().unwrap(), "--topic", "/imu1"]);
        ok(&o);
        let out = String::from_utf8_lossy(&o.stdout);
        // one stream: no topic prefix, every one of its 300 messages
        assert!(
            out.contains("channel gx [rad/s]: 300 samples at"),
            "{bag}: {out}"
        );
        assert!(
            out.contains("channel az [m/s^2]: 300 samples"),
            "{bag}: {out}"
        );
        assert!(!out.contains("imu0"), "{bag}: {out}");
        // every topic: prefixed channels
        let o = mimu(&["allan", path.to_str().unwrap(), "--topic", "/imu1,/imu0"]);
        ok(&o);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("channel imu1_gx [rad/s]: 300 samples"),
            "{bag}: {out}"
        );
        assert!(
            out.contains("channel imu0_gx [rad/s]: 300 samples"),
            "{bag}: {out}"
        );
        assert!(
            out.find("imu1_gx").unwrap() < out.find("imu0_gx").unwrap(),
            "{bag}: the order asked for"
        );
    }
}

#[test]
fn a_directory_that_is_not_a_bag_is_one_line_without_doubled_text() {
    let dir = tmp("not-a-bag");
    for args in [
        vec!["info", dir.to_str().unwrap()],
        vec!["allan", dir.to_str().unwrap()],
        vec!["convert", dir.to_str().unwrap(), "-o", "-"],
    ] {
        let o = mimu(&args);
        assert!(!o.status.success(), "{args:?}");
        let e = stderr(&o);
        assert_eq!(
            e.trim_end(),
            format!(
                "error: {}: a directory, not a log (no metadata.yaml: not a ROS 2 bag)",
                dir.display()
            ),
            "{args:?}"
        );
    }
    // an OS error is printed once, not also as its cause
    let missing = dir.join("missing.bag");
    let o = mimu(&["info", missing.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert_eq!(e.matches("os error").count(), 1, "{e}");
}

#[test]
fn a_topic_that_is_not_there_lists_the_topics_and_their_types() {
    for (bag, imu, string) in [
        ("ros2_sqlite3", "sensor_msgs/msg/Imu", "std_msgs/msg/String"),
        ("ros2_mcap", "sensor_msgs/msg/Imu", "std_msgs/msg/String"),
        ("ros1_bz2.bag", "sensor_msgs/Imu", "std_msgs/String"),
    ] {
        let path = bags().join(bag);
        for command in ["info", "allan"] {
            let o = mimu(&[command, path.to_str().unwrap(), "--topic", "/imu9"]);
            assert!(!o.status.success(), "{command} {bag}");
            let e = stderr(&o);
            assert!(e.contains("no topic `/imu9`"), "{command} {bag}: {e}");
            assert!(
                e.contains(&format!(
                    "the topics are: /imu0 ({imu}), /imu1 ({imu}), /status ({string})"
                )),
                "{command} {bag}: {e}"
            );
        }
    }
    // --topic on a log that has no topics
    let csv = tmp("topic-csv").join("a.csv");
    std::fs::write(&csv, "t,gx,gy,gz\n1,0,0,0\n2,0,0,0\n3,0,0,0\n").unwrap();
    let o = mimu(&["info", csv.to_str().unwrap(), "--topic", "/imu0"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("topics are chosen in a ROS log"),
        "{}",
        stderr(&o)
    );
}
