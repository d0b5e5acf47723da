//! A closed stdout (`mimu info LOG | head -1`) ends quietly: exit 0, no panic. Each command's
//! output is made longer than a pipe buffer (64 KiB), so that it is still writing when the
//! reader goes away; commands with a short output get a pipe closed before they start. A closed
//! stderr (`mimu calibrate LOG -o c.toml 2>&1 | head -1`) drops the messages: the command ends
//! as it would with stderr open, its outputs written.
mod common;
use common::{imu_args, robot_data, robot_imus, simulate_and_calibrate, stderr, tmp};

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Runs mimu with stdout to a pipe, reads one line (`| head -1`), closes the pipe and waits:
/// exit 0, nothing on stderr about a panic or a broken pipe.
#[track_caller]
fn head_one(args: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(!first.is_empty(), "{args:?}: no output line");
    // the reader (and the pipe) are dropped here
    quiet(args, child);
}

/// Runs mimu with stdout to a pipe whose reading end is closed before mimu starts, so that its
/// first write already fails.
#[track_caller]
fn closed_at_once(args: &[&str]) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    quiet(args, child);
}

#[track_caller]
fn quiet(args: &[&str], child: std::process::Child) {
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert!(o.status.success(), "{args:?}: {:?}: {err}", o.status);
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(!err.contains("Broken pipe"), "{args:?}: {err}");
}

/// A 60 s simulated static log (`s.csv`, 1.4 MB) and its calibration.
fn log(dir: &Path) -> (PathBuf, PathBuf) {
    let sim = simulate_and_calibrate(dir, &["--duration", "60", "--seed", "5"], &["--to-s", "20"]);
    (sim.log, sim.calib)
}

#[test]
fn info_allan_filter_convert_fuse_and_compare_end_quietly_on_a_closed_pipe() {
    let d = tmp("pipe");
    let (s, c) = log(&d);
    let (s, c) = (s.to_str().unwrap(), c.to_str().unwrap());
    // info: 3000 sections of 5 lines each, about 1 MB
    let sections: Vec<String> = (0..3000)
        .map(|k| format!(r#""s{k}": {{"start": {}, "end": {}}}"#, k * 4, k * 4 + 4))
        .collect();
    let json = d.join("sections.json");
    std::fs::write(&json, format!("{{{}}}", sections.join(", "))).unwrap();
    head_one(&["info", s, "--sections", json.to_str().unwrap()]);
    closed_at_once(&["info", s]);
    // allan: every m of the first 4000 samples of 12 channels, 12 x 2000 lines
    let short = d.join("short.csv");
    let text = std::fs::read_to_string(s).unwrap();
    let head: Vec<&str> = text.lines().take(4010).collect();
    std::fs::write(&short, head.join("\n") + "\n").unwrap();
    head_one(&["allan", short.to_str().unwrap(), "--taus", "all"]);
    closed_at_once(&["allan", s]);
    // filter: a 3 MB plain CSV to stdout
    let plain = d.join("plain.csv");
    let mut csv = String::from("t,a,b,c\n");
    for k in 0..100_000 {
        csv += &format!("{},{},{},{}\n", k as f64 * 0.005, k % 7, k % 11, k % 13);
    }
    std::fs::write(&plain, csv).unwrap();
    head_one(&["filter", plain.to_str().unwrap()]);
    // convert and fuse to stdout
    head_one(&["convert", s, "-o", "-"]);
    head_one(&["fuse", s, "--calib", c, "-o", "-"]);
    // compare: a short table, so the pipe is closed before it is written
    closed_at_once(&["compare", s, "--calib", c, "--cpu-repeats", "1"]);
    closed_at_once(&[
        "compare",
        s,
        "--calib",
        c,
        "--cpu-repeats",
        "1",
        "--json",
        "-",
    ]);
    closed_at_once(&["simulate", "--preset", "paper", "--dump-config"]);
}

/// Runs mimu with stderr to a pipe whose reading end is closed before mimu starts (stdout to
/// the null device), so that every message fails: it must end with `code`, as with stderr open,
/// not 101 (a panic).
#[track_caller]
fn stderr_closed(args: &[&str], code: i32) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let status = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(writer)
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(code), "{args:?}: {status:?}");
}

/// `mimu ARGS 2>&1 | head -1`: stdout and stderr into one pipe, one line read, the pipe closed;
/// exit 0.
#[track_caller]
fn merged_head_one(args: &[&str]) {
    let (reader, writer) = std::io::pipe().unwrap();
    // the Command, and with it this process's copies of the writing end, goes at the `;`
    let mut child = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args(args)
        .stdout(writer.try_clone().unwrap())
        .stderr(writer)
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(reader).read_line(&mut first).unwrap();
    assert!(!first.is_empty(), "{args:?}: no output line");
    let status = child.wait().unwrap();
    assert!(status.success(), "{args:?}: {status:?}");
}

#[test]
fn a_closed_stderr_drops_the_messages_and_nothing_else() {
    let d = tmp("stderr");
    // the 5-IMU robot array with its Kalibr chain: calibrate prints a screenful
    let data = robot_data();
    let chain = data.join("kalibr_imu_chain_000-imu.yaml");
    let calib = d.join("robot.toml");
    let mut args = vec!["calibrate".to_string()];
    args.extend(imu_args(&robot_imus(&data, "talbot_ugv_run1")));
    for a in [
        "--to-s",
        "2.0",
        "--kalibr-chain",
        chain.to_str().unwrap(),
        "-o",
    ] {
        args.push(a.to_string());
    }
    args.push(calib.display().to_string());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    stderr_closed(&args, 0);
    assert!(calib.is_file(), "no calibration written");
    std::fs::remove_file(&calib).unwrap();
    merged_head_one(&args);
    assert!(calib.is_file(), "no calibration written");
    // every command that says something on stderr, on a short simulated log
    let s = d.join("s.csv");
    let (s, c) = (s.to_str().unwrap(), d.join("c.toml"));
    let c = c.to_str().unwrap();
    let (f, x) = (d.join("f.csv"), d.join("x.csv"));
    let (f, x) = (f.to_str().unwrap(), x.to_str().unwrap());
    stderr_closed(
        &["simulate", "--preset", "paper", "--duration", "10", "-o", s],
        0,
    );
    stderr_closed(&["calibrate", s, "-o", c], 0);
    stderr_closed(&["fuse", s, "--calib", c, "-o", f, "--horizon", "auto"], 0);
    assert!(std::fs::read_to_string(f).unwrap().lines().count() > 2000);
    stderr_closed(&["compare", s, "--calib", c, "--cpu-repeats", "1"], 0);
    stderr_closed(&["convert", s, "-o", x], 0);
    stderr_closed(&["info", s], 0);
    stderr_closed(&["allan", s, "--taus", "octave"], 0);
    // a failure keeps its exit status, with nowhere to say why
    stderr_closed(&["fuse", "missing.csv", "--calib", c, "-o", f], 2);
}
