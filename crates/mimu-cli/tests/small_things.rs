//! Smaller things a user meets: `mimu fuse --shift` stamps (none before the log, fixed
//! decimals), a 10-sample log in `mimu allan` (deviations, no noise terms), `--rate` in every
//! command (with `--rate-hz` kept as an alias), negative numbers taken as values, a malformed
//! whole number refused with its option, value and range, a bad number in a log named with its
//! file once.
mod common;
use common::{calibrate, mimu, ok, simulate_and_calibrate, simulate_paper, stderr, tmp};

#[test]
fn smoothed_stamps_start_at_the_log_and_have_fixed_decimals() {
    let dir = tmp("shift");
    let sim = simulate_and_calibrate(&dir, &["--duration", "20", "--seed", "7"], &[]);
    let out = sim.fuse(&dir.join("fused.csv"), &["--shift", "-14"]);
    let text = std::fs::read_to_string(&out).unwrap();
    let stamps: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').next().unwrap())
        .collect();
    // 4000 frames, the first 14 estimates fall before the log's first stamp (0 s): left out
    assert_eq!(stamps.len(), 4000 - 14);
    assert_eq!(stamps[0], "0.000000000");
    assert_eq!(stamps[1], "0.005000000");
    for s in &stamps {
        let (_, frac) = s.split_once('.').unwrap();
        assert_eq!(frac.len(), 9, "{s}");
        assert!(!s.starts_with('-'), "{s}");
    }
}

#[test]
fn a_ten_sample_log_gives_deviations_and_no_noise_terms() {
    let dir = tmp("ten");
    let f = dir.join("ten.txt");
    let text: String = (0..10)
        .map(|k| {
            format!(
                "{}\n",
                [0.1, -0.2, 0.05, 0.3, -0.1][k % 5] + k as f64 * 1e-3
            )
        })
        .collect();
    std::fs::write(&f, text).unwrap();
    let o = mimu(&["allan", f.to_str().unwrap(), "--rate", "10", "--json", "-"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &v["channels"][0];
    assert!(!ch["deviations"]["oadev"].as_array().unwrap().is_empty());
    for term in [
        "arw",
        "bias_instability",
        "rrw",
        "quantization",
        "rate_ramp",
    ] {
        let t = &ch["noise"][term];
        assert!(t["value"].is_null() && t["ci_low"].is_null(), "{term}: {t}");
        assert!(t["reason"].as_str().unwrap().contains("too short"), "{t}");
    }
}

#[test]
fn rate_is_spelled_the_same_everywhere_and_negative_values_parse() {
    let dir = tmp("rate");
    let log = simulate_paper(&dir, "s.csv", &["--duration", "4", "--rate", "100"]);
    for cmd in [
        "info",
        "calibrate",
        "fuse",
        "compare",
        "plot",
        "convert",
        "allan",
        "horizon",
    ] {
        let o = mimu(&[cmd, "--help"]);
        let help = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(help.contains("--rate "), "{cmd} has no --rate");
        assert!(
            help.contains("[alias: --rate-hz]"),
            "{cmd}: no --rate-hz alias"
        );
    }
    // one meaning per option name: a log given as `--static-log` / `--motion-log` (horizon),
    // section names as `--static-sections` (calibrate), an output folder as `-o/--output`
    // (reproduce); the former names stay as aliases
    for (cmd, new, old) in [
        ("horizon", "--static-log <LOG>", "[alias: --static]"),
        ("horizon", "--motion-log <LOG>", "[alias: --data]"),
        ("calibrate", "--static-sections <", "[alias: --static]"),
        ("reproduce", "-o, --output <", "[alias: --out]"),
    ] {
        let o = mimu(&[cmd, "--help"]);
        let help = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            help.contains(new) && help.contains(old),
            "{cmd}: {new} / {old}"
        );
    }
    // the old spelling still works
    let calib = dir.join("c.toml");
    ok(&calibrate(&log, &calib, &["--rate-hz", "100"]));
    // a negative number reaches the command, which names what is wrong
    let o = calibrate(&log, &calib, &["--rate", "-100"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--rate -100 Hz must be positive"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn fuse_says_when_the_horizon_lags_the_motion_and_auto_uses_the_residual_rule() {
    let dir = tmp("horizon");
    let sim = |name: &str, profile: &str| {
        let args = ["--profile", profile, "--duration", "30", "--seed", "9"];
        simulate_paper(&dir, &format!("{name}.csv"), &args)
    };
    let rest = sim("rest", "static");
    let calib = dir.join("c.toml");
    ok(&calibrate(&rest, &calib, &[]));
    let out = dir.join("f.csv");
    let fuse = |log: &std::path::Path, extra: &[&str]| {
        let head = [
            "fuse",
            log.to_str().unwrap(),
            "--calib",
            calib.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        let o = mimu(&[&head[..], extra].concat());
        ok(&o);
        stderr(&o)
    };
    // at rest N = 30 removes noise and lags nothing: no note
    assert!(!fuse(&rest, &[]).contains("lag error"));
    // a 2 Hz sine of 90 deg/s: N = 30 (0.15 s) lags it by far more than the noise it removes
    let sine = sim("sine", "sine:2:90");
    let e = fuse(&sine, &[]);
    assert!(
        e.contains("lag error on this log's own motion exceeds")
            && e.contains("residual rule picks N = "),
        "{e}"
    );
    let picked: usize = e
        .split("residual rule picks N = ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(picked < 30, "{picked}");
    let e = fuse(&sine, &["--horizon", "auto"]);
    assert!(e.contains(&format!("--horizon auto: N = {picked} ")), "{e}");
    assert!(e.contains(&format!("N = {picked} samples")), "{e}");
    // other methods take a number only
    let o = mimu(&[
        "fuse",
        sine.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--method",
        "mmse",
        "--horizon",
        "auto",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("mmse-ufir"));
}

#[test]
fn a_malformed_whole_number_names_the_option_the_value_and_the_range() {
    // every whole-number option of every command (`mimu CMD --help`), as "ARGS: the message
    // after `must be a whole number`"; refused while parsing, before any file is looked at
    let cases = [
        "fuse LOG --calib C -o O --order -1: from 1 to 3",
        "fuse LOG --calib C -o O --order 4: from 1 to 3",
        "fuse LOG --calib C -o O --horizon -3: of samples, 0 or more, or `auto`",
        "fuse LOG --calib C -o O --shift x: of samples from -2147483648 to 2147483647",
        "fuse LOG --calib C -o O --accel-derivative-horizon -1: of samples from 3 to 255",
        "compare LOG --calib C --horizon -3: of samples from 3 to 4096",
        "compare LOG --calib C --horizon 2: of samples from 3 to 4096",
        "compare LOG --calib C --single -1: , 0 or more",
        "compare LOG --calib C --cpu-repeats 1.5: , 0 or more",
        "compare LOG --calib C --accel-derivative-horizon x: of samples from 3 to 255",
        "filter IN --order 0: from 1 to 3",
        "filter IN --horizon -30: of samples, 2 or more",
        "filter IN --shift -2.5: of samples from -2147483648 to 2147483647",
        "horizon --rate 200 --order -1: from 1 to 3",
        "horizon --rate 200 --min-horizon -1: of samples, 0 or more",
        "horizon --rate 200 --max-horizon 1: of samples, 2 or more",
        "simulate --seed -1: , 0 or more",
        "simulate --decimals 70000: from 0 to 65535",
        "simulate --threads -2: , 0 or more",
        "reproduce --seed x: , 0 or more",
        "reproduce --threads -1: , 0 or more",
        "record - -o O --baud -9600: of bits per second, 0 or more",
        "record - -o O --frames -1: of frames, 0 or more",
    ];
    for case in cases {
        let (line, range) = case.split_once(": ").unwrap();
        let args: Vec<&str> = line.split(' ').collect();
        let (option, value) = (args[args.len() - 2], args[args.len() - 1]);
        let o = mimu(&args);
        assert_eq!(o.status.code(), Some(2), "{line}");
        let e = stderr(&o);
        let sep = if range.starts_with(',') { "" } else { " " };
        let says = format!(
            "error: invalid value '{value}' for '{option} <{}>': must be a whole number{sep}{range}\n",
            option[2..].to_uppercase().replace('-', "_")
        );
        assert!(e.starts_with(&says), "{line}: {e}");
    }
    // negative numbers are still values: a float, a shift, a zoom start
    let dir = tmp("whole");
    let log = simulate_paper(&dir, "s.csv", &["--duration", "4", "--rate", "100"]);
    let l = log.to_str().unwrap();
    let svg = dir.join("z.svg");
    ok(&mimu(&[
        "plot",
        l,
        "--zoom",
        "-1:2",
        "-o",
        svg.to_str().unwrap(),
    ]));
    let filtered = dir.join("f.csv");
    ok(&mimu(&[
        "filter",
        l,
        "--shift",
        "-5",
        "-o",
        filtered.to_str().unwrap(),
    ]));
    let o = calibrate(&log, &dir.join("c.toml"), &["--from-s", "-0.5"]);
    assert!(stderr(&o).contains("--from-s -0.5 s must be a time of 0 s or more"));
}

#[test]
fn an_unreadable_number_names_its_file_once() {
    let dir = tmp("bad-number");
    let sim = simulate_and_calibrate(&dir, &["--duration", "20", "--seed", "2"], &[]);
    // the last line of the log gets `abc` (read last: the rate is measured on the lines before)
    let text = std::fs::read_to_string(&sim.log).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let last = lines.len() - 1;
    let (t, rest) = lines[last].split_once(',').unwrap();
    let rest = rest.split_once(',').unwrap().1;
    lines[last] = format!("{t},abc,{rest}");
    let bad = dir.join("sms_bad.csv");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let (b, c) = (bad.to_str().unwrap(), sim.calib.to_str().unwrap());
    let out = dir.join("o.csv");
    let o = out.to_str().unwrap();
    for args in [
        &["fuse", b, "--calib", c, "-o", o][..],
        &["fuse", b, "--calib", c, "-o", o, "--horizon", "auto"],
        &["fuse", b, "--calib", c, "-o", o, "--method", "mean"],
        &["compare", b, "--calib", c, "--cpu-repeats", "1"],
        &["info", b],
        &["horizon", "--rate", "200", "--static", b],
        &["horizon", "--rate", "200", "--calib", c, "--data", b],
    ] {
        let r = mimu(args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let e = stderr(&r);
        let says = format!(
            "error: {b}:line {}: column 2 (`imu0.gx`): `abc` is not a number",
            last + 1
        );
        assert!(e.contains(&says), "{args:?}: {e}");
        assert!(!e.contains("sms_bad.csv: "), "{args:?}: {e}");
    }
    // an error that does not name the file still gets it in front
    let one = dir.join("one.csv");
    std::fs::write(&one, lines[..4].join("\n") + "\n").unwrap();
    let r = mimu(&[
        "compare",
        one.to_str().unwrap(),
        "--calib",
        c,
        "--time-unit",
        "s",
    ]);
    assert!(
        stderr(&r).contains(&format!("{}: the log has 1 frames", one.display())),
        "{}",
        stderr(&r)
    );
}
