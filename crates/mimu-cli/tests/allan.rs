//! `mimu allan`: the command contract (JSON shape, units, files written) and its error
//! behaviour (file and line for bad cells, dropped taus with the reason, a rate that contradicts
//! the `t` column, constant signals giving 0).
mod common;
use common::{McapTopic, ok, simulate_paper, stderr, tmp, write_imu_mcap};

use std::path::PathBuf;
use std::process::Output;

fn mimu(args: &[&str]) -> Output {
    common::mimu(&[&["allan"], args].concat())
}

/// White noise from a small LCG, deg/s.
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2
        })
        .collect()
}

fn write_csv(path: &PathBuf, rate_hz: f64, cols: &[(&str, Vec<f64>)]) {
    let mut s = String::from("t");
    for (name, _) in cols {
        s += &format!(",{name}");
    }
    s.push('\n');
    for i in 0..cols[0].1.len() {
        s += &format!("{}", i as f64 / rate_hz);
        for (_, v) in cols {
            s += &format!(",{}", v[i]);
        }
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn json_shape_units_plot_and_kalibr() {
    let d = tmp("shape");
    let csv = d.join("log.csv");
    write_csv(
        &csv,
        100.0,
        &[
            ("gx[deg/s]", noise(20_000, 1)),
            ("gy[deg/s]", noise(20_000, 2)),
        ],
    );
    let json = d.join("out.json");
    let svg = d.join("allan.svg");
    let png = d.join("allan.png");
    let yaml = d.join("imu.yaml");
    let o = mimu(&[
        csv.to_str().unwrap(),
        "--dev",
        "oadev,mdev,totdev",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    ok(&o);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("deg/sqrt(s)") && table.contains("oadev [deg/s]"),
        "{table}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let ch = &v["channels"][0];
    assert_eq!(ch["name"], "gx");
    assert_eq!(ch["unit"], "deg/s");
    assert_eq!(ch["rate_hz"], 100.0);
    assert_eq!(ch["samples"], 20_000);
    let p = &ch["deviations"]["oadev"][0];
    for key in ["m", "tau_s", "dev", "n", "ci_low", "ci_high", "alpha"] {
        assert!(!p[key].is_null(), "point lacks {key}: {p}");
    }
    assert_eq!(p["m"], 1);
    assert_eq!(p["n"], 20_001 - 2);
    assert!(ch["deviations"]["mdev"].is_array() && ch["deviations"]["totdev"].is_array());
    let arw = &ch["noise"]["arw"];
    assert_eq!(arw["unit"], "deg/sqrt(s)");
    // uniform white noise of sigma 0.2/sqrt(12) deg/s at 100 Hz: ARW = sigma / 10
    let want = 0.2 / 12f64.sqrt() / 10.0;
    let got = arw["value"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 0.03, "ARW {got} vs {want}");
    assert!(arw["ci_low"].as_f64().unwrap() < got && got < arw["ci_high"].as_f64().unwrap());
    // 200 s of white noise: no rate random walk to see
    let rrw = &ch["noise"]["rrw"];
    assert!(rrw["value"].is_null() && rrw["reason"].is_string(), "{rrw}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // no RRW visible: Kalibr's random walk is the upper bound the curve sets, and says so
    let o = mimu(&[csv.to_str().unwrap(), "--kalibr", yaml.to_str().unwrap()]);
    ok(&o);
    let y = std::fs::read_to_string(&yaml).unwrap();
    let line = y
        .lines()
        .find(|l| l.starts_with("gyroscope_random_walk:"))
        .unwrap();
    assert!(line.contains("an upper bound"), "{y}");
    // white noise only: the bound is sqrt(3) N / tau at the longest tau (about 1/4 of 200 s),
    // with its confidence margin: below N / 10 in rad/s^2/sqrt(Hz)
    let k: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    let n_rad = want * std::f64::consts::PI / 180.0;
    assert!(k > 0.0 && k < n_rad / 10.0, "{k} vs N {n_rad}");
    std::fs::remove_file(&yaml).unwrap();
    let o = mimu(&[csv.to_str().unwrap(), "--plot", png.to_str().unwrap()]);
    ok(&o);
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
}

#[test]
fn kalibr_yaml_in_kalibr_units() {
    let d = tmp("kalibr");
    // white + strong random walk so that both terms are visible
    let n = 200_000;
    let w = noise(n, 3);
    let steps = noise(n, 4);
    let mut b = 0.0;
    let gx: Vec<f64> = w
        .iter()
        .zip(&steps)
        .map(|(w, s)| {
            b += s * 0.05;
            w + b
        })
        .collect();
    let csv = d.join("log.csv");
    write_csv(&csv, 100.0, &[("gx[deg/s]", gx)]);
    let yaml = d.join("imu.yaml");
    let o = mimu(&[csv.to_str().unwrap(), "--kalibr", yaml.to_str().unwrap()]);
    ok(&o);
    let y = std::fs::read_to_string(&yaml).unwrap();
    let value = |key: &str| -> f64 {
        let line = y
            .lines()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("{key} in {y}"));
        line.split(':')
            .nth(1)
            .unwrap()
            .split('#')
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    let nd = value("gyroscope_noise_density");
    let want = 0.2 / 12f64.sqrt() / 10.0 * std::f64::consts::PI / 180.0; // rad/s/sqrt(Hz)
    assert!((nd / want - 1.0).abs() < 0.05, "{nd} vs {want}");
    assert!(value("gyroscope_random_walk") > 0.0);
    assert!(
        y.contains("rad/s/sqrt(Hz)")
            && y.contains("rad/s^2/sqrt(Hz)")
            && y.contains("update_rate: 100")
    );
}

#[test]
fn bad_cells_name_file_and_line() {
    let d = tmp("bad");
    for (text, what) in [
        ("1.0\n2.0\nabc\n4.0\n", "`abc` is not a number"),
        ("1.0\nNaN\n3.0\n", "not a finite number"),
        ("1.0\n2.0\n3.0\ninf\n", "not a finite number"),
    ] {
        let f = d.join("plain.txt");
        std::fs::write(&f, text).unwrap();
        let o = mimu(&[f.to_str().unwrap(), "--rate", "10"]);
        assert!(!o.status.success());
        let e = stderr(&o);
        let line = text
            .lines()
            .position(|l| l.parse::<f64>().map_or(true, |v| !v.is_finite()))
            .unwrap()
            + 1;
        assert!(
            e.contains(&format!("plain.txt:line {line}")) && e.contains(what),
            "{e}"
        );
    }
    let f = d.join("plain.txt");
    std::fs::write(&f, "1\n2\n3\n").unwrap();
    let e = stderr(&mimu(&[f.to_str().unwrap()]));
    assert!(e.contains("needs --rate"), "{e}");
    // an error not tied to a line names the file alone, with no line 0
    assert!(e.contains("plain.txt: plain text needs --rate"), "{e}");
    let c = d.join("no_t.csv");
    std::fs::write(&c, "n,gx\n0,1.5\n1,1.25\n").unwrap();
    let e = stderr(&mimu(&[c.to_str().unwrap()]));
    assert!(
        e.contains("no_t.csv: no time column: give --rate HZ"),
        "{e}"
    );
}

#[test]
fn too_short_log_says_which_taus_and_why() {
    let d = tmp("short");
    let f = d.join("short.txt");
    let text: String = noise(100, 5).iter().map(|v| format!("{v}\n")).collect();
    std::fs::write(&f, text).unwrap();
    let o = mimu(&[f.to_str().unwrap(), "--rate", "10", "--taus", "0.1,1,40"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("tau 40 s") && e.contains("log too short") && e.contains("the log has 101"),
        "{e}"
    );
    assert!(!e.contains("tau 1 s"), "{e}");
}

#[test]
fn rate_contradicting_t_column_is_an_error() {
    let d = tmp("rate");
    let csv = d.join("log.csv");
    write_csv(&csv, 100.0, &[("gx", noise(1000, 6))]);
    let o = mimu(&[csv.to_str().unwrap(), "--rate", "200"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("log.csv:") && e.contains("contradicts"), "{e}");
    // the t column alone gives the rate
    let o = mimu(&[csv.to_str().unwrap(), "--json", "-"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["channels"][0]["rate_hz"].as_f64().unwrap() - 100.0).abs() < 1e-9);
}

#[test]
fn constant_signal_gives_zero_not_nan() {
    let d = tmp("const");
    let f = d.join("const.txt");
    std::fs::write(&f, "0.25\n".repeat(500)).unwrap();
    let o = mimu(&[
        f.to_str().unwrap(),
        "--data",
        "freq",
        "--rate",
        "1",
        "--dev",
        "oadev,adev,hdev,totdev",
        "--json",
        "-",
    ]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for dev in ["oadev", "adev", "hdev", "totdev"] {
        for p in v["channels"][0]["deviations"][dev].as_array().unwrap() {
            assert_eq!(p["dev"].as_f64(), Some(0.0), "{dev}: {p}");
            assert_eq!(p["ci_high"].as_f64(), Some(0.0), "{dev}: {p}");
        }
    }
}

/// A CSV without units or a `t` column, like the imucal calibration session: a sample counter,
/// three gyro and three accelerometer columns.
fn unitless_imu_csv(path: &PathBuf, n: usize) {
    let cols: Vec<Vec<f64>> = (0..6).map(|k| noise(n, 10 + k as u64)).collect();
    let mut s = String::from("n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n");
    for i in 0..n {
        s += &i.to_string();
        for c in &cols {
            s += &format!(",{}", c[i]);
        }
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn columns_pick_and_order_channels_and_a_sample_counter_is_not_analysed() {
    let d = tmp("columns");
    let csv = d.join("session.csv");
    unitless_imu_csv(&csv, 5_000);
    let f = csv.to_str().unwrap();
    // default: every column but the counter, with a note naming it
    let o = mimu(&[f, "--rate", "100", "--json", "-"]);
    ok(&o);
    let e = stderr(&o);
    assert!(
        e.contains("column 'n_samples' counts samples (0, 1, 2, ...)") && e.contains("--columns"),
        "{e}"
    );
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = doc["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z"]
    );
    // --columns: those, in that order; a counter asked for by name is analysed
    let o = mimu(&[
        f,
        "--rate",
        "100",
        "--columns",
        "gyr_z,gyr_x",
        "--json",
        "-",
    ]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = doc["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 2);
    assert_eq!(ch[0]["name"], "gyr_z");
    assert_eq!(ch[1]["name"], "gyr_x");
    assert!(!stderr(&o).contains("counts samples"));
    // an unknown column: the header line and the columns there are
    let o = mimu(&[f, "--rate", "100", "--columns", "gyr_x,gyr_q"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("session.csv:line 1: no column 'gyr_q'")
            && e.contains("n_samples, gyr_x, gyr_y, gyr_z, acc_x, acc_y, acc_z"),
        "{e}"
    );
    // unselected columns are not parsed: a bad cell there does not stop the run
    let text = std::fs::read_to_string(&csv)
        .unwrap()
        .replacen("\n1,", "\n1,oops", 1);
    let bad = d.join("bad_other.csv");
    std::fs::write(&bad, text).unwrap();
    ok(&mimu(&[
        bad.to_str().unwrap(),
        "--rate",
        "100",
        "--columns",
        "acc_x",
    ]));
    let o = mimu(&[bad.to_str().unwrap(), "--rate", "100", "--columns", "gyr_x"]);
    assert!(
        stderr(&o).contains("bad_other.csv:line 3: column 2 (`gyr_x`)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn units_by_column_name_reach_every_channel() {
    let d = tmp("unitmap");
    let csv = d.join("session.csv");
    unitless_imu_csv(&csv, 5_000);
    let f = csv.to_str().unwrap();
    let o = mimu(&[
        f,
        "--rate",
        "100",
        "--unit",
        "gyr_*=deg/s,acc_*=m/s^2",
        "--json",
        "-",
    ]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for c in doc["channels"].as_array().unwrap() {
        let want = if c["name"].as_str().unwrap().starts_with("acc") {
            "m/s^2"
        } else {
            "deg/s"
        };
        assert_eq!(c["unit"], want, "{}", c["name"]);
    }
    // a pattern that matches nothing is an error, not ignored
    let o = mimu(&[f, "--rate", "100", "--unit", "gyro_*=deg/s"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("no channel matches 'gyro_*'"),
        "{}",
        stderr(&o)
    );
    // a header unit that --unit contradicts
    let h = d.join("headed.csv");
    write_csv(&h, 100.0, &[("gx[rad/s]", noise(2_000, 9))]);
    let o = mimu(&[h.to_str().unwrap(), "--unit", "gx=deg/s"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("column 'gx' is in rad/s by its header, but --unit says deg/s"),
        "{}",
        stderr(&o)
    );
    // not NAME=UNIT
    let o = mimu(&[f, "--rate", "100", "--unit", "gyr_x=,acc_x=g"]);
    assert!(!o.status.success() && stderr(&o).contains("is not NAME=UNIT"));
}

/// OADEV at m = 1 of rate samples, directly: sqrt(sum (y[i+1] - y[i])^2 / (2 (N - 1))).
fn oadev_m1(y: &[f64]) -> f64 {
    (y.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (2.0 * (y.len() - 1) as f64)).sqrt()
}

/// A ROS-style per-IMU CSV (t in ns, rad/s, m/s^2) at about 100 Hz with jittered stamps; rows
/// `gap_after` (if any) is followed by a 0.1 s gap.
fn ros_csv(path: &PathBuf, n: usize, gap_after: Option<usize>) -> Vec<f64> {
    let gx = noise(n, 21);
    let jitter = noise(n, 22);
    let mut s = String::from("t,gx,gy,gz,ax,ay,az\n");
    let mut t: i64 = 1_713_722_594_469_036_102;
    for i in 0..n {
        s += &format!("{t},{},0.5,-0.25,0.1,0.2,9.8\n", gx[i]);
        // 10 ms +- 1 ms of jitter
        t += 10_000_000 + (jitter[i] * 1e7) as i64;
        if Some(i) == gap_after {
            t += 100_000_000;
        }
    }
    std::fs::write(path, s).unwrap();
    gx
}

#[test]
fn stamped_ros_csv_is_read_sample_by_sample_and_gaps_are_named() {
    let d = tmp("ros");
    let f = d.join("imu1.csv");
    let n = 6_000;
    let gx = ros_csv(&f, n, None);
    let o = mimu(&[f.to_str().unwrap(), "--taus", "0.01,0.1", "--json", "-"]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &doc["channels"][0];
    assert_eq!(ch["name"], "gx");
    assert_eq!(ch["unit"], "rad/s");
    assert_eq!(doc["channels"][3]["unit"], "m/s^2");
    // every sample, none interpolated: OADEV at m = 1 is that of the rows themselves
    assert_eq!(ch["samples"], n);
    assert!((ch["rate_hz"].as_f64().unwrap() - 100.0).abs() < 0.1);
    let p = &ch["deviations"]["oadev"][0];
    assert_eq!(p["m"], 1);
    let want = oadev_m1(&gx);
    let got = p["dev"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    // a gap: an error naming it, or the longest stretch with a note
    let g = d.join("gap.csv");
    ros_csv(&g, n, Some(3_999));
    let o = mimu(&[g.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("1 gap(s)") && e.contains("after sample 4000") && e.contains("--on-gap longest"),
        "{e}"
    );
    let o = mimu(&[g.to_str().unwrap(), "--on-gap", "longest", "--json", "-"]);
    ok(&o);
    assert!(
        stderr(&o).contains("samples 1..4000 (4000 samples"),
        "{}",
        stderr(&o)
    );
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["channels"][0]["samples"], 4_000);
    // --rate must agree with the stamps
    let o = mimu(&[f.to_str().unwrap(), "--rate", "200"]);
    assert!(
        stderr(&o).contains("contradicts the time stamps"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_gap_in_a_seconds_t_column_is_an_error_without_rate_too() {
    let d = tmp("tgap");
    let f = d.join("log.csv");
    let mut s = String::from("t,gx\n");
    for i in 0..500 {
        let t = if i < 300 {
            i as f64 * 0.01
        } else {
            i as f64 * 0.01 + 0.05
        };
        s += &format!("{t},{}\n", (i % 7) as f64 * 0.1);
    }
    std::fs::write(&f, s).unwrap();
    let o = mimu(&[f.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    // row 300 is line 302
    assert!(
        e.contains("log.csv:line 302: a gap") && e.contains("gap(s)"),
        "{e}"
    );
}

#[test]
fn mcap_topics_are_analysed_each_at_its_own_rate_without_resampling() {
    let d = tmp("mcap");
    let f = d.join("imus.mcap");
    let gyro = |n: usize, seed: u64| -> Vec<[f64; 3]> {
        let (a, b, c) = (noise(n, seed), noise(n, seed + 1), noise(n, seed + 2));
        (0..n).map(|k| [a[k], b[k], c[k]]).collect()
    };
    let a = gyro(3_000, 31);
    write_imu_mcap(
        &f,
        &[
            McapTopic {
                topic: "/imu_a",
                first_ns: 5_000_000_000,
                period_ns: 10_000_000,
                gyro: a.clone(),
            },
            McapTopic {
                topic: "/imu_b",
                first_ns: 5_002_000_000,
                period_ns: 5_000_000,
                gyro: gyro(5_000, 41),
            },
        ],
    );
    let o = mimu(&[f.to_str().unwrap(), "--taus", "0.01,0.1", "--json", "-"]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = doc["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 12);
    assert_eq!(ch[0]["name"], "imu_a_gx");
    assert_eq!(ch[6]["name"], "imu_b_gx");
    assert_eq!(ch[0]["unit"], "rad/s");
    assert_eq!(ch[0]["samples"], 3_000);
    assert_eq!(ch[6]["samples"], 5_000);
    assert!((ch[0]["rate_hz"].as_f64().unwrap() - 100.0).abs() < 1e-6);
    assert!((ch[6]["rate_hz"].as_f64().unwrap() - 200.0).abs() < 1e-6);
    // imu_a's gx as written: OADEV at m = 1 from the messages themselves
    let gx: Vec<f64> = a.iter().map(|g| g[0]).collect();
    let want = oadev_m1(&gx);
    let got = ch[0]["deviations"]["oadev"][0]["dev"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    // --columns picks across topics
    let o = mimu(&[
        f.to_str().unwrap(),
        "--columns",
        "imu_b_gz,imu_a_gx",
        "--json",
        "-",
    ]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["channels"][0]["name"], "imu_b_gz");
    assert_eq!(doc["channels"][1]["name"], "imu_a_gx");
}

#[test]
fn taus_all_on_a_long_log_says_what_it_costs_before_it_starts() {
    use std::io::BufRead as _;
    let d = tmp("all");
    let f = d.join("long.txt");
    let text: String = noise(700_000, 51)
        .iter()
        .map(|v| format!("{v}\n"))
        .collect();
    std::fs::write(&f, text).unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "allan",
            f.to_str().unwrap(),
            "--rate",
            "100",
            "--taus",
            "all",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        line.contains("--taus all on 700001 sample(s)") && line.contains("per-decade:K"),
        "{line}"
    );
}

#[test]
fn euroc_imu_csv_is_a_stamped_stream() {
    let d = tmp("euroc");
    let f = d.join("data.csv");
    let g = noise(2_000, 61);
    let mut s = String::from(
        "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n",
    );
    for (k, v) in g.iter().enumerate() {
        s += &format!(
            "{},{v},0.1,0.2,9.8,0.0,0.1\n",
            1_403_636_579_758_555_392u64 + k as u64 * 5_000_000
        );
    }
    std::fs::write(&f, s).unwrap();
    let o = mimu(&[f.to_str().unwrap(), "--taus", "0.005", "--json", "-"]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &doc["channels"][0];
    // the file's own names, its units from the header
    assert_eq!(ch["name"], "w_RS_S_x");
    assert_eq!(ch["unit"], "rad/s");
    assert_eq!(ch["samples"], 2_000);
    assert!((ch["rate_hz"].as_f64().unwrap() - 200.0).abs() < 1e-6);
    assert_eq!(doc["channels"][3]["unit"], "m/s^2");
}

/// The acceptance line: a log too short for a requested term (10 samples of the paper's
/// array: 42 Hz DLPF at 200 Hz, whose deviation rises from m = 1 to 2 and read as a +1/2 slope,
/// an RRW of about 2 deg/s/sqrt(s) with the interval of one point, the truth 3.6e-5) gives the
/// deviations with a note, and no noise term from either method; 100 samples give both methods
/// their run.
#[test]
fn a_log_too_short_for_the_terms_gives_the_deviations_and_a_note() {
    let d = tmp("too-short");
    let sim = |name: &str, seconds: &str| {
        let args = ["--duration", seconds, "--rate", "200", "--seed", "1"];
        simulate_paper(&d, name, &args)
    };
    let ten = sim("ten.csv", "0.05");
    let ten = ten.to_str().unwrap();
    let o = mimu(&[ten, "--columns", "imu0.gx"]);
    ok(&o);
    let table = String::from_utf8_lossy(&o.stdout);
    // the deviations: m = 1 and 2
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.trim_start().starts_with(['1', '2']) && l.contains("e-"))
        .collect();
    assert_eq!(rows.len(), 2, "{table}");
    assert!(table.contains("noise terms: none"), "{table}");
    assert!(
        table.contains("note (fit): the log is too short for the weighted fit: 2 tau(s)")
            && table.contains("note (slope): the log is too short for the slope lines: 2 tau(s)"),
        "{table}"
    );
    for label in [
        "ARW N",
        "bias instability B",
        "RRW K",
        "quantization Q",
        "ARW =",
    ] {
        assert!(!table.contains(label), "{label}: {table}");
    }

    let o = mimu(&[ten, "--columns", "imu0.gx", "--json", "-"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &v["channels"][0];
    let oadev = ch["deviations"]["oadev"].as_array().unwrap();
    assert_eq!(oadev.len(), 2);
    assert!(oadev.iter().all(|p| p["dev"].as_f64().unwrap() > 0.0));
    for method in ["noise", "noise_slope_lines"] {
        let n = &ch[method];
        let note = n["note"]
            .as_str()
            .unwrap_or_else(|| panic!("{method}: {n}"));
        assert!(note.contains("too short"), "{method}: {note}");
        for term in [
            "arw",
            "bias_instability",
            "rrw",
            "quantization",
            "rate_ramp",
        ] {
            let t = &n[term];
            assert!(
                t["value"].is_null() && t["ci_low"].is_null() && t["ci_high"].is_null(),
                "{method} {term}: {t}"
            );
            assert_eq!(t["reason"].as_str(), Some(note), "{method} {term}");
        }
    }
    assert!(ch["discrete"]["white_noise_sigma"]["value"].is_null());

    // 100 samples, 18 taus: both methods run; the fit reads the white noise, not the walk
    let hundred = sim("hundred.csv", "0.5");
    let o = mimu(&[
        hundred.to_str().unwrap(),
        "--columns",
        "imu0.gx",
        "--json",
        "-",
    ]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &v["channels"][0];
    assert_eq!(ch["deviations"]["oadev"].as_array().unwrap().len(), 18);
    for method in ["noise", "noise_slope_lines"] {
        assert!(ch[method].get("note").is_none(), "{method}: {}", ch[method]);
    }
    let fit = &ch["noise"];
    assert!(
        fit["fit_range"]["points_used"].as_u64().unwrap() >= 7,
        "{fit}"
    );
    let arw = &fit["arw"];
    let (n, lo, hi) = (
        arw["value"].as_f64().unwrap(),
        arw["ci_low"].as_f64().unwrap(),
        arw["ci_high"].as_f64().unwrap(),
    );
    assert!(lo <= n && n <= hi && (0.005..0.02).contains(&n), "{arw}");
    assert!(fit["rrw"]["value"].is_null() && fit["rrw"]["reason"].is_string());
    let o = mimu(&[hundred.to_str().unwrap(), "--columns", "imu0.gx"]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        !table.contains("noise terms: none") && !table.contains("note ("),
        "{table}"
    );
    assert!(table.contains("ARW N"), "{table}");
}
