//! No command overwrites what it reads: an output that is an input of the run (by any spelling:
//! `./x`, an absolute path, a symlink, a hard link) is refused with one line naming both, a
//! non-zero exit and every file left byte for byte as it was; two outputs that are one file
//! are refused too.
mod common;
use common::{mimu, ok, simulate_and_calibrate, stderr, tmp};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every file of `dir` and its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect()
}

/// Runs mimu in `dir` (so that relative spellings work) and asserts that it is refused with one
/// line naming `out` and `input`, and that no file of `dir` changed or appeared.
#[track_caller]
fn refused(dir: &Path, args: &[&str], out: &str, input: &str) {
    let before = snapshot(dir);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_mimu"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} was not refused: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {err}");
    assert!(
        lines[0].contains(out) && lines[0].contains(input),
        "{args:?}: the error does not name {out} and {input}: {err}"
    );
    assert!(
        lines[0].contains("same file"),
        "{args:?}: refused for another reason: {err}"
    );
    assert_eq!(snapshot(dir), before, "{args:?} changed a file");
}

/// A scratch directory with a short simulated log `s.csv` (+ `s.truth.csv`), its calibration
/// `c.toml`, a plain CSV `p.csv`, a symlink `link.csv` and a hard link `hard.csv` to `s.csv`.
fn setup(name: &str) -> PathBuf {
    let d = tmp(name);
    for f in ["link.csv", "hard.csv"] {
        std::fs::remove_file(d.join(f)).ok();
    }
    let s = simulate_and_calibrate(&d, &["--duration", "2", "--seed", "3"], &[]).log;
    std::fs::write(d.join("p.csv"), "t,a\n0,1\n1,2\n2,3\n").unwrap();
    std::fs::write(
        d.join("sections.json"),
        r#"{"rest": {"start": 0, "end": 300}}"#,
    )
    .unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink("s.csv", d.join("link.csv")).unwrap();
    std::fs::hard_link(&s, d.join("hard.csv")).unwrap();
    d
}

#[test]
fn fuse_convert_and_filter_refuse_to_overwrite_their_input_by_any_spelling() {
    let d = setup("spellings");
    let abs = d.join("s.csv").display().to_string();
    for out in ["s.csv", "./s.csv", abs.as_str(), "link.csv", "hard.csv"] {
        refused(
            &d,
            &["fuse", "s.csv", "--calib", "c.toml", "-o", out],
            out,
            "s.csv",
        );
        refused(&d, &["convert", "./s.csv", "-o", out], out, "./s.csv");
    }
    // the calibration is an input too
    refused(
        &d,
        &["fuse", "s.csv", "--calib", "c.toml", "-o", "./c.toml"],
        "./c.toml",
        "c.toml",
    );
    refused(
        &d,
        &["filter", "p.csv", "-o", "./p.csv"],
        "./p.csv",
        "p.csv",
    );
    // two outputs that are one file, neither created
    refused(
        &d,
        &[
            "fuse",
            "s.csv",
            "--calib",
            "c.toml",
            "--fault-tolerant",
            "-o",
            "new.csv",
            "--events",
            "./new.csv",
        ],
        "./new.csv",
        "new.csv",
    );
    assert!(!d.join("new.csv").exists());
    // the check does not refuse what is fine
    ok(&mimu(&[
        "fuse",
        d.join("s.csv").to_str().unwrap(),
        "--calib",
        d.join("c.toml").to_str().unwrap(),
        "-o",
        d.join("fused.csv").to_str().unwrap(),
    ]));
}

#[test]
fn per_imu_files_are_inputs_too() {
    let d = tmp("per-imu");
    let mut text = String::from("t,gx,gy,gz,ax,ay,az\n");
    for k in 0..50u64 {
        text += &format!(
            "{},0.01,0.02,0.03,0,0,9.81\n",
            1_000_000_000 + k * 5_000_000
        );
    }
    std::fs::write(d.join("a.csv"), &text).unwrap();
    std::fs::write(d.join("b.csv"), &text).unwrap();
    refused(
        &d,
        &[
            "convert", "--imu", "a.csv", "--imu", "b.csv", "-o", "./b.csv",
        ],
        "./b.csv",
        "b.csv",
    );
}

#[test]
fn calibrate_allan_plot_compare_horizon_and_simulate_refuse_their_inputs() {
    let d = setup("commands");
    let chain = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/multi-imu-5-robot/kalibr_imu_chain_000-imu.yaml");
    std::fs::copy(chain, d.join("chain.yaml")).unwrap();
    refused(
        &d,
        &["calibrate", "s.csv", "-o", "link.csv"],
        "link.csv",
        "s.csv",
    );
    refused(
        &d,
        &[
            "calibrate",
            "s.csv",
            "--kalibr-chain",
            "chain.yaml",
            "-o",
            "./chain.yaml",
        ],
        "./chain.yaml",
        "chain.yaml",
    );
    refused(
        &d,
        &[
            "calibrate",
            "s.csv",
            "--sections",
            "sections.json",
            "-o",
            "./sections.json",
        ],
        "./sections.json",
        "sections.json",
    );
    for opt in ["--json", "--plot", "--kalibr"] {
        refused(
            &d,
            &["allan", "s.csv", opt, "hard.csv"],
            "hard.csv",
            "s.csv",
        );
    }
    refused(
        &d,
        &["allan", "s.csv", "--json", "a.out", "--kalibr", "./a.out"],
        "./a.out",
        "a.out",
    );
    refused(
        &d,
        &["plot", "s.csv", "--calib", "c.toml", "-o", "./c.toml"],
        "./c.toml",
        "c.toml",
    );
    refused(
        &d,
        &["plot", "s.csv", "--fused", "p.csv", "-o", "./p.csv"],
        "./p.csv",
        "p.csv",
    );
    refused(
        &d,
        &[
            "compare",
            "s.csv",
            "--calib",
            "c.toml",
            "--truth",
            "s.truth.csv",
            "--json",
            "./s.truth.csv",
        ],
        "./s.truth.csv",
        "s.truth.csv",
    );
    refused(
        &d,
        &[
            "compare", "s.csv", "--calib", "c.toml", "--json", "link.csv",
        ],
        "link.csv",
        "s.csv",
    );
    refused(
        &d,
        &[
            "horizon", "--rate", "200", "--calib", "c.toml", "--json", "./c.toml",
        ],
        "./c.toml",
        "c.toml",
    );
    refused(
        &d,
        &[
            "horizon", "--rate", "200", "--static", "s.csv", "--plot", "hard.csv",
        ],
        "hard.csv",
        "s.csv",
    );
    refused(
        &d,
        &[
            "simulate",
            "--preset",
            "paper",
            "--duration",
            "1",
            "--profile",
            "truth:s.truth.csv",
            "-o",
            "./s.truth.csv",
        ],
        "./s.truth.csv",
        "s.truth.csv",
    );
    refused(
        &d,
        &[
            "simulate",
            "--preset",
            "paper",
            "--duration",
            "1",
            "-o",
            "n.csv",
            "--truth",
            "./n.csv",
        ],
        "./n.csv",
        "n.csv",
    );
}
