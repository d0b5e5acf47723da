//! ROS bags as ROS users have them: the bags of `tests/data/bags` (written by the `rosbags`
//! reference writer, see its PROVENANCE.md) read message for message against `expected.csv`
//! (exact ns stamps, bit-equal f64), topic selection and its errors, split ROS 2 bags written
//! here with rusqlite, and damaged bags (an error naming the file, never a panic).
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mimu_io::per_imu::{ImuSample, SampleStream};
use mimu_io::{Format, Frame, ReadOptions, detect, mcap_imu, open_log, ros1_bag, ros2_bag};

fn data() -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/bags");
    assert!(
        d.is_dir(),
        "{}: the repository's test bags are missing",
        d.display()
    );
    d
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mimu-io-bags-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// topic -> samples, from `expected.csv`.
fn expected() -> BTreeMap<String, Vec<ImuSample>> {
    let text = std::fs::read_to_string(data().join("expected.csv")).expect("expected.csv");
    let mut out: BTreeMap<String, Vec<ImuSample>> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 8, "{line}");
        let v: Vec<f64> = cells[2..].iter().map(|c| c.parse().unwrap()).collect();
        out.entry(cells[0].to_string())
            .or_default()
            .push(ImuSample {
                t_ns: cells[1].parse().unwrap(),
                gyro: [v[0], v[1], v[2]],
                accel: [v[3], v[4], v[5]],
            });
    }
    assert_eq!(out.len(), 2);
    assert!(out.values().all(|v| v.len() == 300));
    out
}

fn read_all(mut s: Box<dyn SampleStream>) -> mimu_io::Result<Vec<ImuSample>> {
    let mut v = Vec::new();
    while let Some(x) = s.next_sample()? {
        v.push(x);
    }
    Ok(v)
}

fn bits(s: &ImuSample) -> (i64, [u64; 6]) {
    let f = [s.gyro, s.accel].concat();
    (s.t_ns, std::array::from_fn(|k| f[k].to_bits()))
}

fn assert_same(topic: &str, got: &[ImuSample], want: &[ImuSample], what: &str) {
    assert_eq!(got.len(), want.len(), "{what} {topic}: message count");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(
            bits(g),
            bits(w),
            "{what} {topic} message {}: {g:?} != {w:?}",
            k + 1
        );
    }
}

/// The five reference bags: path, format, ROS 1 type names or not.
fn bags() -> Vec<(PathBuf, Format, bool)> {
    let d = data();
    vec![
        (d.join("ros2_sqlite3"), Format::Ros2Bag, false),
        (d.join("ros2_mcap"), Format::Ros2Bag, false),
        (d.join("ros1.bag"), Format::Ros1Bag, true),
        (d.join("ros1_bz2.bag"), Format::Ros1Bag, true),
        (d.join("ros1_lz4.bag"), Format::Ros1Bag, true),
    ]
}

fn open_topics(
    path: &Path,
    format: Format,
    wanted: &[String],
) -> mimu_io::Result<Vec<Box<dyn SampleStream>>> {
    match format {
        Format::Ros2Bag => ros2_bag::open_topics(path, wanted),
        Format::Ros1Bag => ros1_bag::open_topics(path, wanted),
        Format::Mcap => mcap_imu::open_topics(path, wanted),
        other => panic!("{other}"),
    }
}

#[test]
fn every_message_of_every_reference_bag_is_read_exactly() {
    let want = expected();
    for (path, format, _) in bags() {
        assert_eq!(detect(&path).unwrap(), format, "{}", path.display());
        let streams = open_topics(&path, format, &[]).unwrap();
        let names: Vec<String> = streams.iter().map(|s| s.name().to_string()).collect();
        assert_eq!(names, ["/imu0", "/imu1"], "{}", path.display());
        for s in streams {
            let topic = s.name().to_string();
            let got = read_all(s).unwrap();
            assert_same(&topic, &got, &want[&topic], &path.display().to_string());
        }
    }
}

#[test]
fn a_zero_header_stamp_takes_the_record_time() {
    // message 10 of /imu1 has a zero header stamp: expected.csv holds its record time, which is
    // not on the 5 ms grid of the other stamps
    let want = expected();
    let m = &want["/imu1"];
    let (prev, zero, next) = (m[9].t_ns, m[10].t_ns, m[11].t_ns);
    assert!(zero > prev && zero < next);
    assert!((zero - prev - 5_000_000).abs() > 40_000, "{prev} {zero}");
}

#[test]
fn a_bag_is_also_its_metadata_yaml_or_its_storage_file() {
    let want = expected();
    let d = data();
    for (path, format) in [
        (d.join("ros2_sqlite3/metadata.yaml"), Format::Ros2Bag),
        (d.join("ros2_sqlite3/ros2_sqlite3.db3"), Format::Ros2Bag),
        (d.join("ros2_mcap/metadata.yaml"), Format::Ros2Bag),
        (d.join("ros2_mcap/ros2_mcap.mcap"), Format::Mcap),
    ] {
        assert_eq!(detect(&path).unwrap(), format, "{}", path.display());
        let streams = open_topics(&path, format, &["/imu1".into()]).unwrap();
        assert_eq!(streams.len(), 1);
        assert_eq!(streams[0].name(), "/imu1");
        let got = read_all(streams.into_iter().next().unwrap()).unwrap();
        assert_same("/imu1", &got, &want["/imu1"], &path.display().to_string());
    }
    // the storage file of an mcap bag given to the bag reader itself
    let mcap = d.join("ros2_mcap/ros2_mcap.mcap");
    let streams = ros2_bag::open_topics(&mcap, &[]).unwrap();
    assert_eq!(streams.len(), 2);
    for s in streams {
        let topic = s.name().to_string();
        let got = read_all(s).unwrap();
        assert_same(&topic, &got, &want[&topic], "ros2_mcap.mcap as a bag");
    }
}

#[test]
fn topics_are_chosen_and_a_missing_one_lists_the_topics_with_their_types() {
    for (path, format, ros1) in bags() {
        let streams = open_topics(&path, format, &["/imu1".into(), "/imu0".into()]).unwrap();
        let names: Vec<&str> = streams.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["/imu1", "/imu0"]);
        let e = open_topics(&path, format, &["/imu7".into()])
            .err()
            .unwrap()
            .to_string();
        let (imu, string) = if ros1 {
            ("sensor_msgs/Imu", "std_msgs/String")
        } else {
            ("sensor_msgs/msg/Imu", "std_msgs/msg/String")
        };
        assert!(e.starts_with(&path.display().to_string()), "{e}");
        assert!(e.contains("no topic `/imu7`"), "{e}");
        assert!(
            e.contains(&format!("/imu0 ({imu}), /imu1 ({imu}), /status ({string})")),
            "{e}"
        );
        let e = open_topics(&path, format, &["/status".into()])
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains(&format!("`/status` is a {string}, not a sensor_msgs/Imu")),
            "{e}"
        );
    }
}

#[test]
fn open_log_puts_the_topics_of_a_bag_on_one_grid() {
    for (path, format, _) in bags() {
        let mut log = open_log(std::slice::from_ref(&path), &ReadOptions::default()).unwrap();
        assert_eq!(log.meta().format, format);
        assert_eq!(log.meta().imu_names, ["/imu0", "/imu1"]);
        let mut frame = Frame::for_meta(log.meta());
        let mut n = 0;
        while log.next_frame(&mut frame).unwrap() {
            n += 1;
        }
        assert!(n > 290, "{}: {n} frames", path.display());
        let options = ReadOptions {
            topics: vec!["/imu1".into()],
            ..Default::default()
        };
        let log = open_log(std::slice::from_ref(&path), &options).unwrap();
        assert_eq!(log.meta().imu_names, ["/imu1"]);
    }
    let csv = scratch("csv").join("a.csv");
    std::fs::write(&csv, "t,gx,gy,gz\n1,0,0,0\n2,0,0,0\n").unwrap();
    let options = ReadOptions {
        topics: vec!["/imu1".into()],
        ..Default::default()
    };
    let e = open_log(&[csv], &options).err().unwrap().to_string();
    assert!(e.contains("topics are chosen in a ROS log"), "{e}");
}

#[test]
fn a_directory_that_is_not_a_bag_is_one_clear_error() {
    let dir = scratch("not-a-bag");
    let e = detect(&dir).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: a directory, not a log (no metadata.yaml: not a ROS 2 bag)",
            dir.display()
        )
    );
}

#[test]
fn an_os_error_is_printed_once() {
    let missing = scratch("io").join("missing.bag");
    let e = detect(&missing).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with(&missing.display().to_string()), "{text}");
    assert_eq!(text.matches("os error").count(), 1, "{text}");
    // no source either: a chain printer (anyhow `{:#}`) must not repeat it
    assert!(std::error::Error::source(&e).is_none());
}

// ---- ROS 2 bags written here with rusqlite --------------------------------------------------

fn create_db3(path: &Path, topics: &[(i64, &str, &str)], messages: &[(i64, i64, Vec<u8>)]) {
    let db = rusqlite::Connection::open(path).unwrap();
    db.execute_batch(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, \
         serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
         CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, \
         timestamp INTEGER NOT NULL, data BLOB NOT NULL);
         CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
    )
    .unwrap();
    for (id, name, ty) in topics {
        db.execute(
            "INSERT INTO topics VALUES (?1, ?2, ?3, 'cdr', '')",
            rusqlite::params![id, name, ty],
        )
        .unwrap();
    }
    for (topic_id, timestamp, data) in messages {
        db.execute(
            "INSERT INTO messages (topic_id, timestamp, data) VALUES (?1, ?2, ?3)",
            rusqlite::params![topic_id, timestamp, data],
        )
        .unwrap();
    }
}

fn cdr(t_ns: i64, gyro_x: f64) -> Vec<u8> {
    mcap_imu::encode_imu(
        (t_ns / 1_000_000_000) as i32,
        (t_ns % 1_000_000_000) as u32,
        "imu",
        [gyro_x, 0.5, -0.25],
        [0.0, 0.0, 9.81],
    )
}

fn metadata(dir: &Path, files: &[&str]) {
    let list: String = files.iter().map(|f| format!("  - {f}\n")).collect();
    std::fs::write(
        dir.join("metadata.yaml"),
        format!(
            "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  \
             relative_file_paths:\n{list}  duration:\n    nanoseconds: 0\n  compression_format: \"\"\n  compression_mode: \"\"\n"
        ),
    )
    .unwrap();
}

#[test]
fn a_split_sqlite_bag_is_read_file_after_file_in_timestamp_order() {
    let dir = scratch("split");
    let t0 = 1_700_000_000_000_000_000i64;
    let period = 5_000_000;
    let mut first = Vec::new();
    // 600 messages (several SQL batches), inserted out of time order; the table row order is
    // not the time order
    for k in (0..600).rev() {
        first.push((1, t0 + k * period + 1000, cdr(t0 + k * period, k as f64)));
        if k % 100 == 0 {
            first.push((2, t0 + k * period, b"not an imu".to_vec()));
        }
    }
    // message 3 of the second file has a zero stamp: its time is the timestamp column
    let mut second = Vec::new();
    for k in 600..610i64 {
        let stamp = if k == 602 { 0 } else { t0 + k * period };
        second.push((7, t0 + k * period + 123, cdr(stamp, k as f64)));
    }
    create_db3(
        &dir.join("b_0.db3"),
        &[
            (1, "/imu", "sensor_msgs/msg/Imu"),
            (2, "/log", "rcl_interfaces/msg/Log"),
        ],
        &first,
    );
    // in the second file the topic has another id
    create_db3(
        &dir.join("b_1.db3"),
        &[(7, "/imu", "sensor_msgs/msg/Imu")],
        &second,
    );
    metadata(&dir, &["b_0.db3", "b_1.db3"]);
    assert_eq!(detect(&dir).unwrap(), Format::Ros2Bag);
    let bag = ros2_bag::Ros2Bag::open(&dir).unwrap();
    assert_eq!(bag.files().len(), 2);
    let streams = bag.open_topics(&[]).unwrap();
    assert_eq!(streams.len(), 1);
    let got = read_all(streams.into_iter().next().unwrap()).unwrap();
    assert_eq!(got.len(), 610);
    for (k, s) in got.iter().enumerate() {
        let k = k as i64;
        let t = if k == 602 {
            t0 + k * period + 123
        } else {
            t0 + k * period
        };
        assert_eq!(s.t_ns, t, "message {k}");
        assert_eq!(s.gyro, [k as f64, 0.5, -0.25]);
        assert_eq!(s.accel, [0.0, 0.0, 9.81]);
    }
}

#[test]
fn a_stamp_that_does_not_increase_names_the_file_topic_and_message() {
    let dir = scratch("backwards");
    let t0 = 1_700_000_000_000_000_000i64;
    let stamps = [
        t0,
        t0 + 5_000_000,
        t0 + 10_000_000,
        t0 + 7_000_000,
        t0 + 20_000_000,
    ];
    let messages: Vec<_> = stamps
        .iter()
        .enumerate()
        .map(|(k, &t)| (1, t0 + k as i64 * 5_000_000, cdr(t, 0.0)))
        .collect();
    let db3 = dir.join("x.db3");
    create_db3(&db3, &[(1, "/imu_a", "sensor_msgs/msg/Imu")], &messages);
    let s = ros2_bag::open_topics(&db3, &[]).unwrap().pop().unwrap();
    let e = read_all(s).unwrap_err().to_string();
    assert!(e.starts_with(&db3.display().to_string()), "{e}");
    assert!(e.contains("/imu_a message 4"), "{e}");
    assert!(e.contains("1700000000.007000000"), "{e}");
}

#[test]
fn a_bag_without_an_imu_topic_lists_what_it_has() {
    let dir = scratch("no-imu");
    let db3 = dir.join("n.db3");
    create_db3(
        &db3,
        &[(1, "/chatter", "std_msgs/msg/String")],
        &[(1, 5, b"x".to_vec())],
    );
    let e = ros2_bag::open_topics(&db3, &[]).err().unwrap().to_string();
    assert!(
        e.contains("no sensor_msgs/Imu topic; the topics are: /chatter (std_msgs/msg/String)"),
        "{e}"
    );
}

#[test]
fn a_metadata_yaml_that_lists_a_missing_file_says_so() {
    let dir = scratch("missing-file");
    metadata(&dir, &["gone_0.db3"]);
    let e = ros2_bag::Ros2Bag::open(&dir).unwrap_err().to_string();
    assert!(e.contains("metadata.yaml"), "{e}");
    assert!(e.contains("gone_0.db3"), "{e}");
}

// ---- damaged bags -----------------------------------------------------------------------------

/// Every topic read to the end; the first error, if any.
fn read_bag(path: &Path, format: Format) -> mimu_io::Result<usize> {
    let mut n = 0;
    for s in open_topics(path, format, &[])? {
        n += read_all(s)?.len();
    }
    Ok(n)
}

#[test]
fn a_truncated_db3_is_an_error_naming_the_file() {
    let dir = scratch("trunc-db3");
    let bytes = std::fs::read(data().join("ros2_sqlite3/ros2_sqlite3.db3")).unwrap();
    for cut in [100, 4096, bytes.len() / 2, bytes.len() - 4096] {
        let db3 = dir.join(format!("cut{cut}.db3"));
        std::fs::write(&db3, &bytes[..cut]).unwrap();
        let e = read_bag(&db3, Format::Ros2Bag).unwrap_err().to_string();
        assert!(e.starts_with(&db3.display().to_string()), "cut {cut}: {e}");
        assert!(e.contains("SQLite"), "cut {cut}: {e}");
    }
    // not a database at all, named .db3
    let fake = dir.join("fake.db3");
    std::fs::write(&fake, vec![7u8; 8192]).unwrap();
    let e = read_bag(&fake, Format::Ros2Bag).unwrap_err().to_string();
    assert!(e.starts_with(&fake.display().to_string()), "{e}");
}

#[test]
fn a_truncated_mcap_in_a_bag_directory_is_an_error_naming_the_file() {
    let dir = scratch("trunc-mcap");
    let src = data().join("ros2_mcap");
    std::fs::copy(src.join("metadata.yaml"), dir.join("metadata.yaml")).unwrap();
    let bytes = std::fs::read(src.join("ros2_mcap.mcap")).unwrap();
    let mcap = dir.join("ros2_mcap.mcap");
    std::fs::write(&mcap, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let e = read_bag(&dir, Format::Ros2Bag).unwrap_err().to_string();
    assert!(e.starts_with(&mcap.display().to_string()), "{e}");
}

#[test]
fn a_truncated_or_damaged_ros1_bag_is_an_error_naming_the_file_never_a_panic() {
    let dir = scratch("trunc-bag");
    for name in ["ros1.bag", "ros1_bz2.bag", "ros1_lz4.bag"] {
        let bytes = std::fs::read(data().join(name)).unwrap();
        let path = dir.join(name);
        // every cut short of the full file: the index section or the chunks are incomplete
        let step = bytes.len() / 97;
        for cut in (0..bytes.len()).step_by(step).chain([bytes.len() - 1]) {
            std::fs::write(&path, &bytes[..cut]).unwrap();
            match read_bag(&path, Format::Ros1Bag) {
                Err(e) => {
                    let e = e.to_string();
                    assert!(
                        e.starts_with(&path.display().to_string()),
                        "{name} cut {cut}: {e}"
                    );
                }
                // cut exactly at the index section: a bag that was never indexed, complete
                Ok(n) => assert_eq!(n, 600, "{name} cut at {cut}: messages lost silently"),
            }
        }
        // damaged bytes in the chunks: an error or fewer messages, never a panic
        for k in 0..60 {
            let mut damaged = bytes.clone();
            let at = 4200 + k * (bytes.len() - 8000) / 60;
            damaged[at] ^= 0x5a;
            damaged[at + 1] = damaged[at + 1].wrapping_add(77);
            std::fs::write(&path, &damaged).unwrap();
            if let Err(e) = read_bag(&path, Format::Ros1Bag) {
                assert!(
                    e.to_string().starts_with(&path.display().to_string()),
                    "{e}"
                );
            }
        }
    }
}

// ---- ROS 1 bags written here ------------------------------------------------------------------

fn record(out: &mut Vec<u8>, fields: &[(&str, &[u8])], data: &[u8]) {
    let mut header = Vec::new();
    for (name, value) in fields {
        header.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
        header.extend_from_slice(name.as_bytes());
        header.push(b'=');
        header.extend_from_slice(value);
    }
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

/// A ROS 1 bag that was never indexed (index_pos 0, as a recorder that was stopped leaves it):
/// one uncompressed chunk with the connection and the messages of `/imu` at `stamps_ns`.
fn unindexed_bag(stamps_ns: &[i64]) -> Vec<u8> {
    let mut chunk = Vec::new();
    let mut conn_header = Vec::new();
    for (k, v) in [
        ("topic", "/imu"),
        ("type", "sensor_msgs/Imu"),
        ("md5sum", "x"),
    ] {
        conn_header.extend_from_slice(&((k.len() + 1 + v.len()) as u32).to_le_bytes());
        conn_header.extend_from_slice(format!("{k}={v}").as_bytes());
    }
    record(
        &mut chunk,
        &[
            ("op", &[7]),
            ("conn", &0u32.to_le_bytes()),
            ("topic", b"/imu"),
        ],
        &conn_header,
    );
    for (k, &t) in stamps_ns.iter().enumerate() {
        let (sec, nsec) = ((t / 1_000_000_000) as u32, (t % 1_000_000_000) as u32);
        let time = (u64::from(nsec) << 32) | u64::from(sec);
        let data = ros1_bag::encode_ros1_imu(
            k as u32,
            sec,
            nsec,
            "imu",
            [k as f64, 0.0, 0.0],
            [0.0, 0.0, 9.8],
        );
        record(
            &mut chunk,
            &[
                ("op", &[2]),
                ("conn", &0u32.to_le_bytes()),
                ("time", &time.to_le_bytes()),
            ],
            &data,
        );
    }
    let mut bag = ros1_bag::MAGIC.to_vec();
    record(
        &mut bag,
        &[
            ("op", &[3]),
            ("index_pos", &0u64.to_le_bytes()),
            ("conn_count", &1u32.to_le_bytes()),
            ("chunk_count", &1u32.to_le_bytes()),
        ],
        &[b' '; 16],
    );
    record(
        &mut bag,
        &[
            ("op", &[5]),
            ("compression", b"none"),
            ("size", &(chunk.len() as u32).to_le_bytes()),
        ],
        &chunk,
    );
    bag
}

#[test]
fn an_unindexed_ros1_bag_is_read_from_its_chunks() {
    let dir = scratch("unindexed");
    let path = dir.join("u.bag");
    let t0 = 1_700_000_000_999_999_990i64;
    std::fs::write(&path, unindexed_bag(&[t0, t0 + 5, t0 + 5_000_010])).unwrap();
    assert_eq!(detect(&path).unwrap(), Format::Ros1Bag);
    let got = read_all(ros1_bag::open_topics(&path, &[]).unwrap().pop().unwrap()).unwrap();
    let t: Vec<i64> = got.iter().map(|s| s.t_ns).collect();
    assert_eq!(t, [t0, t0 + 5, t0 + 5_000_010]);
    assert_eq!(got[2].gyro, [2.0, 0.0, 0.0]);

    std::fs::write(&path, unindexed_bag(&[t0, t0 + 5, t0 + 5])).unwrap();
    let e = read_all(ros1_bag::open_topics(&path, &[]).unwrap().pop().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with(&format!("{}:byte ", path.display())), "{e}");
    assert!(e.contains("/imu message 3"), "{e}");
}
