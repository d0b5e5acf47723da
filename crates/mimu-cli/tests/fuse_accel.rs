//! The accelerometers from the command line: `mimu calibrate` keeps each IMU's position (from
//! the Kalibr chain) and accelerometer noise, `mimu fuse` writes the fused specific force beside
//! the rate (`--no-accel` leaves it out, a log without accelerometers gets a note), and
//! `mimu compare` reports the spread between the IMUs' specific forces before and after the
//! lever-arm compensation, on both real 5-IMU robot runs.
//!
//! `cargo test -p mimu-cli --release --test fuse_accel -- --nocapture` prints the figures.
mod common;
use common::{
    calibrate, calibrate_robot, fuse, fuse_imus, imu_args, mimu, ok, robot_data, robot_imus,
    simulate_paper, stderr, tmp,
};

use std::path::Path;

use serde_json::Value;

/// The `#` lines, the header and the rows of a CSV.
fn read_csv(path: &Path) -> (Vec<String>, String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let comments = text
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(str::to_string)
        .collect();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (comments, header, rows)
}

fn run_imu_args(run: &str) -> Vec<String> {
    imu_args(&robot_imus(&robot_data(), run))
}

fn run_fuse(run: &str, calib: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    fuse_imus(&robot_imus(&robot_data(), run), calib, out, extra)
}

#[test]
fn calibrate_keeps_the_chain_positions_and_the_accelerometer_noise() {
    let dir = tmp("calib");
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot(&robot_data(), &calib));
    let c = mimu_io::Calibration::read(&calib).unwrap();
    let chain =
        mimu_io::kalibr::KalibrChain::read(&robot_data().join("kalibr_imu_chain_000-imu.yaml"))
            .unwrap();
    for (i, imu) in c.imu.iter().enumerate() {
        let k = chain
            .imus
            .iter()
            .find(|k| k.name == format!("imu{}", i + 1))
            .unwrap();
        let want = mimu_core::accel::position_from_t_i_b(&k.t_i_b);
        assert_eq!(imu.position, Some(want), "imu{i}");
        // 2 s at rest: the sample std / sqrt(fs), a few mg/sqrt(Hz) for these parts
        let vrw = imu.vrw.unwrap();
        assert!(vrw.iter().all(|v| *v > 1e-4 && *v < 0.1), "imu{i}: {vrw:?}");
    }
    // the five IMUs sit on a bar along body y, from -0.15 m to +0.16 m
    assert!((c.imu[0].position.unwrap()[1] + 0.150).abs() < 0.005);
    assert!((c.imu[4].position.unwrap()[1] - 0.158).abs() < 0.005);
    let method = c.accel_method.as_deref().unwrap();
    assert!(
        method.contains("vrw") && method.contains("T_i_b"),
        "{method}"
    );
    let text = std::fs::read_to_string(&calib).unwrap();
    assert!(text.contains("position [m, body frame]"), "{text}");
    // the chain's noise density with --kalibr-noise
    let chain_calib = dir.join("chain.toml");
    let mut a = vec!["calibrate".to_string()];
    a.extend(run_imu_args("talbot_ugv_run1"));
    a.extend(
        [
            "--to-s",
            "2",
            "--kalibr-chain",
            robot_data()
                .join("kalibr_imu_chain_000-imu.yaml")
                .to_str()
                .unwrap(),
            "--kalibr-noise",
            "-o",
            chain_calib.to_str().unwrap(),
        ]
        .map(String::from),
    );
    ok(&mimu(&a.iter().map(String::as_str).collect::<Vec<_>>()));
    let c = mimu_io::Calibration::read(&chain_calib).unwrap();
    assert_eq!(c.imu[0].vrw, Some([0.0090815; 3]));
    assert!(
        c.accel_method
            .unwrap()
            .contains("accelerometer_noise_density")
    );
}

#[test]
fn fuse_writes_the_specific_force_beside_the_rate_on_both_robot_runs() {
    let dir = tmp("fuse");
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot(&robot_data(), &calib));
    for run in ["talbot_ugv_run1", "csl_wlk_run1"] {
        let with = dir.join(format!("{run}.csv"));
        let without = dir.join(format!("{run}-no-accel.csv"));
        let o = run_fuse(run, &calib, &with, &["--method", "mmse"]);
        ok(&o);
        assert!(!stderr(&o).contains("no position"), "{}", stderr(&o));
        ok(&run_fuse(
            run,
            &calib,
            &without,
            &["--method", "mmse", "--no-accel"],
        ));
        let (comments, header, rows) = read_csv(&with);
        assert_eq!(header, "t,gx,gy,gz,ax,ay,az");
        assert_eq!(comments, ["# gyro_unit=rad/s", "# accel_unit=m/s^2"]);
        let (comments0, header0, rows0) = read_csv(&without);
        assert_eq!(header0, "t,gx,gy,gz");
        assert_eq!(comments0, ["# gyro_unit=rad/s"]);
        // the same rows and rates, the accelerometers beside them
        assert_eq!(rows.len(), rows0.len());
        for (r, r0) in rows.iter().zip(&rows0) {
            assert_eq!(&r[..4], &r0[..], "{run}");
            assert!(r[4..].iter().all(|v| v.is_finite()), "{run}: {r:?}");
        }
        // gravity: the mean specific force is about 9.81 m/s^2 (on -y: the chain's body frame is
        // its camera IMU's)
        let mean: Vec<f64> = (4..7)
            .map(|c| rows.iter().map(|r| r[c]).sum::<f64>() / rows.len() as f64)
            .collect();
        let g = mean.iter().map(|v| v * v).sum::<f64>().sqrt();
        eprintln!("FIGURES {run}: mean fused specific force {mean:.4?} m/s^2, |mean| {g:.4}");
        assert!((g - 9.81).abs() < 0.3, "{run}: {mean:?}");
    }
}

#[test]
fn compare_reports_a_smaller_spread_after_compensation_on_both_robot_runs() {
    let dir = tmp("compare");
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot(&robot_data(), &calib));
    for run in ["talbot_ugv_run1", "csl_wlk_run1"] {
        let mut a = vec!["compare".to_string()];
        a.extend(run_imu_args(run));
        a.extend(["--calib", calib.to_str().unwrap(), "--cpu-repeats", "1"].map(String::from));
        let table = mimu(&a.iter().map(String::as_str).collect::<Vec<_>>());
        ok(&table);
        let t = String::from_utf8_lossy(&table.stdout);
        assert!(t.contains("before and after lever-arm compensation"), "{t}");
        a.extend(["--json", "-"].map(String::from));
        let o = mimu(&a.iter().map(String::as_str).collect::<Vec<_>>());
        ok(&o);
        let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
        let s = &doc["accel_spread"];
        assert_eq!(s["unit"], "m/s^2");
        let (before, after) = (
            s["mean_before_m_s2"].as_f64().unwrap(),
            s["mean_after_m_s2"].as_f64().unwrap(),
        );
        let per_imu = |k: &str| -> Vec<f64> {
            s[k].as_array()
                .unwrap()
                .iter()
                .map(|x| x["rms_m_s2"].as_f64().unwrap())
                .collect()
        };
        let (b, af) = (per_imu("before"), per_imu("after"));
        eprintln!(
            "FIGURES {run}: spread of each IMU about the fused specific force, RMS |f_i - f| \
             before {b:.4?} (mean {before:.4}) and after lever-arm compensation {af:.4?} \
             (mean {after:.4}) m/s^2"
        );
        assert_eq!(b.len(), 5);
        assert!(after < before, "{run}: {after} >= {before}");
        // the outer IMUs (at +-0.15 m) gain the most
        for i in [0, 4] {
            assert!(af[i] < b[i], "{run} imu{i}: {} >= {}", af[i], b[i]);
        }
    }
}

#[test]
fn missing_positions_are_a_note_naming_the_imus_and_no_accelerometers_a_note() {
    let dir = tmp("notes");
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot(&robot_data(), &calib));
    // drop imu1's and imu3's positions, as an older or hand-written file
    let text = std::fs::read_to_string(&calib).unwrap();
    let mut k = 0;
    let stripped: String = text
        .lines()
        .filter(|l| {
            if l.starts_with("position = ") {
                k += 1;
                return !(k == 2 || k == 4);
            }
            true
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let partial = dir.join("partial.toml");
    std::fs::write(&partial, stripped).unwrap();
    let out = dir.join("partial.csv");
    let o = run_fuse("csl_wlk_run1", &partial, &out, &[]);
    ok(&o);
    let e = stderr(&o);
    let note = e.lines().find(|l| l.contains("no position")).unwrap_or("");
    assert!(
        note.contains("imu1") && note.contains("imu3") && !note.contains("imu0"),
        "{e}"
    );
    assert_eq!(read_csv(&out).1, "t,gx,gy,gz,ax,ay,az");
    // a log without accelerometers: the rate only, and a note
    let log = dir.join("gyro-only.csv");
    let mut s = String::from("# gyro_unit=deg/s\n# rate_hz=100\nt,imu0.gx,imu0.gy,imu0.gz\n");
    for k in 0..300 {
        s += &format!("{},0.1,{},-0.2\n", k as f64 / 100.0, (k % 7) as f64 * 0.01);
    }
    std::fs::write(&log, s).unwrap();
    let c = dir.join("gyro-only.toml");
    std::fs::write(
        &c,
        "rate_hz = 100.0\ngyro_unit = \"deg/s\"\n[[imu]]\nindex = 0\nbias = [0.0, 0.0, 0.0]\narw = [0.01, 0.01, 0.01]\n",
    )
    .unwrap();
    let (comments, header, rows) = fuse_rate_only(&log, &c, &dir.join("gyro-only-fused.csv"));
    assert_eq!((comments.len(), header.as_str()), (1, "t,gx,gy,gz"));
    assert_eq!(rows.len(), 300);
    // predicting the rate with accelerometers is refused, with the way out; a bad derivative
    // horizon is an error naming the option
    for (args, want) in [
        (["--shift", "2"], "--no-accel"),
        (
            ["--accel-derivative-horizon", "4"],
            "--accel-derivative-horizon 4",
        ),
    ] {
        let o = run_fuse("csl_wlk_run1", &calib, &dir.join("e.csv"), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(want), "{}", stderr(&o));
    }
}

#[test]
fn a_simulated_binary_log_has_no_accelerometers_so_fuse_writes_the_rate_only() {
    // `mimu simulate` models gyros only: its binary log says so in the header
    // (FLAG_NO_ACCEL) rather than carrying zeros that would read as a fused force of 0 m/s^2
    let dir = tmp("sim-log");
    let log = simulate_paper(&dir, "sim.log", &["--duration", "4", "--seed", "3"]);
    let calib = dir.join("sim.toml");
    ok(&calibrate(&log, &calib, &["--whole-log"]));
    let (_, header, _) = fuse_rate_only(&log, &calib, &dir.join("sim-fused.csv"));
    assert_eq!(header, "t,gx,gy,gz");
}

/// `mimu fuse LOG --calib CALIB -o OUT` on a log without accelerometers: checked, with the note
/// that says so; the output read back.
fn fuse_rate_only(log: &Path, calib: &Path, out: &Path) -> (Vec<String>, String, Vec<Vec<f64>>) {
    let o = fuse(log, calib, &["-o", out.to_str().unwrap()]);
    ok(&o);
    assert!(
        stderr(&o).contains("note: the log has no accelerometers"),
        "{}",
        stderr(&o)
    );
    read_csv(out)
}
