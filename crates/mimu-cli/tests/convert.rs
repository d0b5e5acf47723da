//! `mimu convert` from every binary and per-IMU format to the array CSV: values, resampling
//! counts, damaged and truncated binary logs (exit 0 with the offset of the damaged tail).
mod common;
use common::{McapTopic, mimu, ok, tmp, write_imu_mcap};

use std::path::Path;
use std::process::Output;

use mimu_io::openshoe::encode_packet;

/// Runs `mimu convert <log> -o <out>`.
fn convert(log: &Path, out: &Path) -> Output {
    mimu(&[
        "convert",
        log.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ])
}

fn rows(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().to_string();
    (
        header,
        lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect(),
    )
}

fn openshoe_bytes(packets: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    for k in 0..packets {
        let raw: Vec<[i16; 6]> = (0..4)
            .map(|i| [0, 0, 2048, 164 * i as i16, -(k as i16), 16])
            .collect();
        // 200 Hz in 64 MHz ticks, starting near the u32 wrap to test unwrapping.
        let ticks = (u32::MAX - 1_000_000).wrapping_add(k * 320_000);
        bytes.extend_from_slice(&encode_packet(k as u16, ticks, &raw));
    }
    bytes
}

#[test]
fn converts_openshoe_packets_with_scales_and_unwrapped_time() {
    let dir = tmp("openshoe");
    let log = dir.join("array.bin");
    std::fs::write(&log, openshoe_bytes(10)).unwrap();
    let out = dir.join("out.csv");
    let o = convert(&log, &out);
    ok(&o);
    let (header, r) = rows(&out);
    assert!(
        header.starts_with("t,imu0.gx,imu0.gy,imu0.gz,imu0.ax,imu0.ay,imu0.az,imu1.gx"),
        "{header}"
    );
    assert_eq!(r.len(), 10);
    let t: Vec<f64> = r.iter().map(|x| x[0].parse().unwrap()).collect();
    for w in t.windows(2) {
        assert!((w[1] - w[0] - 0.005).abs() < 1e-9, "{t:?}");
    }
    // imu1.gx = 164 LSB = 10 deg/s; imu0.az = 2048 LSB = 1 g.
    assert_eq!(r[3][7].parse::<f64>().unwrap(), 10.0);
    assert_eq!(r[3][6].parse::<f64>().unwrap(), 1.0);
}

#[test]
fn resynchronises_after_a_bad_checksum_and_keeps_a_truncated_tail_out_with_exit_0() {
    let dir = tmp("damaged");
    let mut bytes = openshoe_bytes(10);
    bytes[58 * 3 + 20] ^= 0x40; // packet 3: bad checksum
    bytes.truncate(bytes.len() - 7); // packet 9 cut short
    let log = dir.join("damaged.bin");
    std::fs::write(&log, &bytes).unwrap();
    let out = dir.join("out.csv");
    let o = convert(&log, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(rows(&out).1.len(), 8, "{err}");
    assert!(err.contains("58 bytes skipped"), "{err}");
    assert!(err.contains(&format!("byte offset {}", 58 * 9)), "{err}");
}

#[test]
fn converts_the_firmware_log_and_warns_about_its_truncated_tail() {
    use mimu_log::{Header, LogWriter, SensorSample};
    let dir = tmp("mimulog");
    let header = Header::new(2, 200_000, 2000, 16, 1, b"t");
    let mut w = LogWriter::new(Vec::new(), &header, &[]).unwrap();
    for seq in 0..100u32 {
        let mut s = [SensorSample::default(); 2];
        s[1].gyro = [164, 0, -164];
        w.write_record(seq, 5_000 * u64::from(seq), &s).unwrap();
    }
    let mut bytes = w.into_inner();
    bytes.truncate(bytes.len() - 5);
    let log = dir.join("log.bin");
    std::fs::write(&log, &bytes).unwrap();
    let out = dir.join("out.csv");
    let o = convert(&log, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let (_, r) = rows(&out);
    assert_eq!(r.len(), 99);
    assert_eq!(r[5][7], "10");
    assert!(err.contains("truncated tail from byte offset"), "{err}");
}

#[test]
fn converts_a_ros2_mcap_with_one_imu_topic_per_sensor() {
    let dir = tmp("mcap");
    let path = dir.join("imus.mcap");
    // 200 messages each; /imu_b 3 ms behind /imu_a; stamps from 100 s
    let topic = |name, offset_ns: u64, value| McapTopic {
        topic: name,
        first_ns: 100_000_000_000 + offset_ns,
        period_ns: 10_000_000,
        gyro: (0..200).map(|k| [value, k as f64, 0.0]).collect(),
    };
    write_imu_mcap(
        &path,
        &[topic("/imu_a", 0, 1.0), topic("/imu_b", 3_000_000, 2.0)],
    );
    let out = dir.join("out.csv");
    let o = convert(&path, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let (header, r) = rows(&out);
    assert!(header.starts_with("t,imu0.gx"), "{header}");
    // 100 Hz grid from 100.003 s (the later first stamp) to 101.99 s (the earlier last).
    assert_eq!(r.len(), 199, "{err}");
    assert_eq!(r[0][1], "1");
    assert_eq!(r[0][7], "2");
    // imu0.gy is k at k * 10 ms: interpolated at 3 ms past each sample, exact for the ramp.
    let gy: f64 = r[10][2].parse().unwrap();
    assert!((gy - 10.3).abs() < 1e-9, "{gy}");
    assert!(err.contains("resampled"), "{err}");
}

#[test]
fn puts_per_imu_ros_csvs_on_a_grid_and_leaves_long_gaps_empty() {
    let dir = tmp("ros");
    let mut a = String::from("t,gx,gy,gz,ax,ay,az\n");
    let mut b = a.clone();
    for k in 0..100i64 {
        a.push_str(&format!(
            "{},{},0,0,0,0,9.8\n",
            1_000_000_000 + k * 10_000_000,
            k
        ));
        if !(40..50).contains(&k) {
            b.push_str(&format!(
                "{},{},0,0,0,0,9.8\n",
                1_000_000_000 + k * 10_000_000 + 4_000_000,
                -k
            ));
        }
    }
    let (fa, fb) = (dir.join("a.csv"), dir.join("b.csv"));
    std::fs::write(&fa, a).unwrap();
    std::fs::write(&fb, b).unwrap();
    let out = dir.join("out.csv");
    let o = mimu(&[
        "convert",
        "--imu",
        fa.to_str().unwrap(),
        "--imu",
        fb.to_str().unwrap(),
        "--rate-hz",
        "100",
        "--max-gap-ms",
        "25",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let (_, r) = rows(&out);
    let empty = r.iter().filter(|row| row[7].is_empty()).count();
    // b misses 39.4 ms .. 50.4 ms (110 ms): grid points 40.4 .. 49.4 have no sample within 25 ms.
    assert_eq!(empty, 10, "{err}");
    assert!(err.contains("10 invalid"), "{err}");
}
