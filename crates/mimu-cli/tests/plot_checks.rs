//! What `mimu plot` and `mimu allan --plot` refuse: a fused CSV of another log (no time
//! overlap), a zoom outside the log, a missing output folder (one line each); and the IMUs'
//! names in the time plot's legend come from the log.
mod common;
use common::{mimu, ok, simulate_and_calibrate, stderr, tmp};

#[test]
fn plot_errors_are_one_line_each() {
    let dir = tmp("errors");
    let sim = simulate_and_calibrate(&dir, &["--duration", "5"], &[]);
    let (log, fused) = (&sim.log, sim.fuse(&dir.join("f.csv"), &[]));
    let png = dir.join("p.png");
    ok(&mimu(&[
        "plot",
        log.to_str().unwrap(),
        "--fused",
        fused.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]));
    // the fused output of a log 1000 s later
    let text = std::fs::read_to_string(&fused).unwrap();
    let shifted: String = text
        .lines()
        .map(|l| match l.split_once(',') {
            Some((t, rest)) if t.parse::<f64>().is_ok() => {
                format!("{:.9},{rest}\n", t.parse::<f64>().unwrap() + 1000.0)
            }
            _ => format!("{l}\n"),
        })
        .collect();
    let other = dir.join("other.csv");
    std::fs::write(&other, shifted).unwrap();
    let cases: [(Vec<&str>, &str); 4] = [
        (
            vec!["--fused", other.to_str().unwrap()],
            "do not overlap the log",
        ),
        (vec!["--zoom", "7:1"], "outside the log"),
        (vec!["--zoom", "-3:1"], "outside the log"),
        (vec![], "does not exist"),
    ];
    for (k, (extra, want)) in cases.iter().enumerate() {
        let out = if k == 3 {
            dir.join("no-such-folder").join("p.png")
        } else {
            png.clone()
        };
        let mut args = vec!["plot", log.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend(extra.iter().copied());
        let o = mimu(&args);
        assert!(!o.status.success(), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains(want) && e.trim().lines().count() == 1,
            "{args:?}: {e}"
        );
    }
    let o = mimu(&[
        "allan",
        log.to_str().unwrap(),
        "--plot",
        dir.join("nope").join("a.png").to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("does not exist"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_legend_names_the_imus_by_their_files() {
    let dir = tmp("names");
    let data = common::robot_data();
    let imus = common::robot_imus(&data, "talbot_ugv_run1");
    let svg = dir.join("t.svg");
    let mut args = vec!["plot".to_string()];
    args.extend(common::imu_args(&imus));
    args.extend(["-o".into(), svg.display().to_string()]);
    ok(&mimu(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    let s = std::fs::read_to_string(&svg).unwrap();
    for i in 1..=5 {
        assert!(
            s.contains(&format!("talbot_ugv_run1_imu{i}")),
            "imu{i} not named"
        );
    }
    assert!(
        !s.contains(">-0<") && !s.contains(">-0.0<") && !s.contains(">-0.00<"),
        "a -0 tick"
    );
}
