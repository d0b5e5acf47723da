//! `mimu record` on TCP, on a serial device (a pseudo-terminal pair), on stdin, and stopped by
//! Ctrl-C (SIGINT): the log holds every complete record and every command reads it.
mod common;
use common::*;

use std::io::{Read, Write};
use std::net::TcpListener;
use std::process::{Command, Stdio};
use std::time::Duration;

use serialport::SerialPort;

use mimu_log::{Header, LogWriter, OutputRecord, SensorSample, encode_record, read_file};

/// A board stream of `frames` frames from sequence `first`: header (again every 200 frames),
/// then per frame a frame record and an output record.
fn stream(first: u32, frames: u32) -> Vec<u8> {
    let h = Header::new(4, 200_000, 2000, 4, 1, b"record-test");
    let header = LogWriter::new(Vec::new(), &h, &[]).unwrap().into_inner();
    let mut s = header.clone();
    for k in first..first + frames {
        if k > first && k % 200 == 0 {
            s.extend_from_slice(&header);
        }
        let mut sensors = [SensorSample::default(); 4];
        sensors[0].gyro = [k as i16, 3, -4];
        let mut b = [0u8; 84];
        encode_record(&mut b, k, 5_000 * k as u64, &sensors).unwrap();
        s.extend_from_slice(&b);
        let o = OutputRecord {
            sequence: k,
            timestamp_us: 5_000 * k as u64,
            fused_dps: [k as f32, 0.5, -0.5],
            rate_dps: [k as f32 - 1.0, 0.25, 0.0],
            sensors_used: if k % 50 == 0 { 0b0111 } else { 0b1111 },
            filtered: 0b111,
        };
        o.encode(&mut b, 4).unwrap();
        s.extend_from_slice(&b);
    }
    s
}

fn summary(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[test]
fn tcp_records_the_asked_frames_and_the_log_reads_back() {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = l.local_addr().unwrap().port();
    let server = std::thread::spawn(move || {
        let (mut c, _) = l.accept().unwrap();
        // a mid-stream start: the first bytes are the tail of a record
        let s = stream(0, 1000);
        let _ = c.write_all(&s[100..]);
    });
    let log = tmp("tcp").join("tcp.mimulog");
    let src = format!("tcp:127.0.0.1:{port}");
    let o = mimu(&[
        "record",
        &src,
        "-o",
        log.to_str().unwrap(),
        "--frames",
        "500",
    ]);
    ok(&o);
    server.join().unwrap();
    assert_eq!(summary(&o), "recorded 500 frames, 0 CRC errors");
    let back = read_file(&log).unwrap();
    assert_eq!(back.outputs.len(), 500);
    assert!(back.damaged.is_empty() && back.sequence_breaks.is_empty());
    // resynchronised on the next record: the start fell inside frame 0's frame record, so its
    // output record is the first one kept, and frame 1's is the first frame record
    assert_eq!(back.outputs[0].sequence, 0);
    assert_eq!(back.records[0].sequence, 1);
    assert_eq!(back.outputs[499].fused_dps[0], 499.0);
    let info = mimu(&["info", log.to_str().unwrap()]);
    ok(&info);
    assert!(String::from_utf8_lossy(&info.stdout).contains("frames: 499"));
}

#[test]
fn a_serial_device_name_works_on_a_pseudo_terminal_pair() {
    let (mut master, slave) = serialport::TTYPort::pair().unwrap();
    let name = slave.name().unwrap();
    let log = tmp("pty").join("pty.mimulog");
    let child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "record",
            &name,
            "--baud",
            "921600",
            "-o",
            log.to_str().unwrap(),
        ])
        .args(["--frames", "300"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // let the recorder open (and set raw mode on) the device first
    std::thread::sleep(Duration::from_millis(500));
    let mut s = stream(0, 400);
    // a damaged record: a bit flipped in frame 100's output record
    let at = 64 + 100 * 168 + 84 + 20;
    s[at] ^= 1;
    for c in s.chunks(997) {
        master.write_all(c).unwrap();
    }
    master.flush().unwrap();
    let o = child.wait_with_output().unwrap();
    ok(&o);
    assert_eq!(summary(&o), "recorded 300 frames, 1 CRC errors");
    let back = read_file(&log).unwrap();
    assert_eq!(back.outputs.len(), 300);
    assert!(back.outputs.iter().all(|r| r.sequence != 100));
    drop(slave);
}

#[test]
fn stdin_and_a_stream_that_ends_before_the_limit() {
    let log = tmp("stdin").join("stdin.mimulog");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "record",
            "-",
            "-o",
            log.to_str().unwrap(),
            "--duration",
            "60",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut s = stream(0, 250);
    s.truncate(s.len() - 30); // the last output record is cut off
    child.stdin.take().unwrap().write_all(&s).unwrap();
    let o = child.wait_with_output().unwrap();
    ok(&o);
    assert_eq!(summary(&o), "recorded 249 frames, 0 CRC errors");
    let back = read_file(&log).unwrap();
    assert_eq!((back.records.len(), back.outputs.len()), (250, 249));
    assert!(back.damaged.is_empty());
}

#[test]
fn no_header_is_a_clear_error() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(["record", "-", "-o"])
        .arg(tmp("nohdr").join("x.mimulog"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let s = stream(0, 50);
    child.stdin.take().unwrap().write_all(&s[64..]).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("stdin: no mimu log header received") && e.contains("100 records"),
        "{e}"
    );
}

#[test]
fn ctrl_c_keeps_every_complete_record() {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = l.local_addr().unwrap().port();
    let server = std::thread::spawn(move || {
        let (mut c, _) = l.accept().unwrap();
        let s = stream(0, 100_000);
        // slowly, in pieces that cut records, until the recorder goes away
        for piece in s.chunks(1000) {
            if c.write_all(piece).is_err() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let mut rest = Vec::new();
        let _ = c.read_to_end(&mut rest);
    });
    let log = tmp("sigint").join("sigint.mimulog");
    let child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(["record", &format!("tcp:127.0.0.1:{port}"), "-o"])
        .arg(&log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    ok(&o);
    server.join().unwrap();
    let back = read_file(&log).unwrap();
    let n = back.outputs.len();
    assert!(n > 0, "no frame in 1.5 s");
    assert_eq!(summary(&o), format!("recorded {n} frames, 0 CRC errors"));
    // whole records only: no damaged or truncated tail, the frames in order
    assert!(back.damaged.is_empty(), "{:?}", back.damaged);
    assert!(
        back.outputs
            .iter()
            .enumerate()
            .all(|(k, r)| r.sequence == k as u32)
    );
    assert!(back.records.len() == n || back.records.len() == n + 1);
}
