//! `mimu filter`: the command contract of issue 2.
mod common;
use common::{mimu, ok};

use std::path::PathBuf;

fn temp_csv(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mimu-filter-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    path
}

fn parse(out: &[u8]) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = String::from_utf8(out.to_vec()).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// A deterministic wiggly signal (a sum of incommensurate sines) with a time column.
fn signal_csv(rows: usize) -> (String, Vec<[f64; 3]>) {
    let mut body = String::from("t,gx,gy\n");
    let mut data = Vec::new();
    for i in 0..rows {
        let t = i as f64 * 0.005;
        let gx = (i as f64 * 0.37).sin() + 0.2 * (i as f64 * 1.91).cos();
        let gy = 5.0 - 0.25 * i as f64 + (i as f64 * 2.3).sin();
        body.push_str(&format!("{t},{gx},{gy}\n"));
        data.push([t, gx, gy]);
    }
    (body, data)
}

#[test]
fn k1_is_the_moving_average_with_growing_start_and_t_passes_through() {
    let (body, data) = signal_csv(200);
    let input = temp_csv("k1.csv", &body);
    let out = mimu(&[
        "filter",
        "--order",
        "1",
        "--horizon",
        "30",
        input.to_str().unwrap(),
    ]);
    ok(&out);
    let (header, rows) = parse(&out.stdout);
    assert_eq!(header, ["t", "gx", "gy"]);
    assert_eq!(rows.len(), data.len());
    for (n, row) in rows.iter().enumerate() {
        assert_eq!(row[0], data[n][0], "t must be copied through");
        let from = (n + 1).saturating_sub(30);
        for c in 1..3 {
            let mean: f64 =
                data[from..=n].iter().map(|d| d[c]).sum::<f64>() / (n + 1 - from) as f64;
            assert!((row[c] - mean).abs() < 1e-12, "row {n} col {c}");
        }
    }
}

#[test]
fn ramp_model_passes_a_ramp_exactly_and_repeats_the_first_measurement() {
    let mut body = String::from("t,a\n");
    for i in 0..50 {
        body.push_str(&format!("{},{}\n", i, 2.5 * i as f64 - 7.0));
    }
    let input = temp_csv("ramp.csv", &body);
    for shift in ["0", "-3", "2"] {
        let out = mimu(&[
            "filter",
            "-k",
            "2",
            "-n",
            "10",
            "--shift",
            shift,
            input.to_str().unwrap(),
        ]);
        ok(&out);
        let (_, rows) = parse(&out.stdout);
        assert_eq!(rows.len(), 50);
        for (n, row) in rows.iter().enumerate() {
            let want = 2.5 * n as f64 - 7.0;
            assert!(
                (row[1] - want).abs() < 1e-9,
                "shift {shift} row {n}: {}",
                row[1]
            );
        }
    }
}

#[test]
fn output_file_and_smoothing_keep_the_row_count() {
    let (body, data) = signal_csv(97);
    let input = temp_csv("smooth.csv", &body);
    let output = input.with_file_name("smooth-out.csv");
    let out = mimu(&[
        "filter",
        "--order",
        "3",
        "--horizon",
        "21",
        "--shift",
        "-10",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
    ]);
    ok(&out);
    let (_, rows) = parse(&std::fs::read(&output).unwrap());
    assert_eq!(rows.len(), data.len());
    for (row, d) in rows.iter().zip(&data) {
        assert_eq!(row[0], d[0]);
    }
    // N = 21, P = -10, K = 3 is the centred quadratic Savitzky-Golay smoother, whose taps have
    // the closed form c_j = (3(3m^2 + 3m - 1) - 15 j^2) / ((2m-1)(2m+1)(2m+3)), m = 10.
    let m = 10.0f64;
    let tap = |j: f64| {
        (3.0 * (3.0 * m * m + 3.0 * m - 1.0) - 15.0 * j * j)
            / ((2.0 * m - 1.0) * (2.0 * m + 1.0) * (2.0 * m + 3.0))
    };
    for n in 10..data.len() - 10 {
        for c in 1..3 {
            let want: f64 = (-10i64..=10)
                .map(|j| tap(j as f64) * data[(n as i64 + j) as usize][c])
                .sum();
            assert!((rows[n][c] - want).abs() < 1e-9, "row {n} col {c}");
        }
    }
}

fn assert_fails(args: &[&str], needles: &[&str]) {
    let out = mimu(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

#[test]
fn bad_input_names_file_line_and_column() {
    let bad = temp_csv("bad.csv", "t,gx,gy\n0,1,2\n0.1,1,abc\n");
    let p = bad.to_str().unwrap();
    assert_fails(
        &["filter", p],
        &["bad.csv", "line 3", "column 3", "gy", "not a number"],
    );

    let empty_cell = temp_csv("empty-cell.csv", "t,gx\n0,1\n0.1,\n");
    assert_fails(
        &["filter", empty_cell.to_str().unwrap()],
        &["empty-cell.csv", "line 3", "column 2", "empty cell"],
    );

    let nan = temp_csv("nan.csv", "gx\n1\nNaN\n");
    assert_fails(&["filter", nan.to_str().unwrap()], &["line 3", "finite"]);

    let headerless = temp_csv("noheader.csv", "0,1,2\n0.1,1,2\n");
    assert_fails(
        &["filter", headerless.to_str().unwrap()],
        &["noheader.csv", "line 1", "header row"],
    );

    let ragged = temp_csv("ragged.csv", "t,gx\n0,1\n0.1,1,5\n");
    assert_fails(
        &["filter", ragged.to_str().unwrap()],
        &["ragged.csv", "line 3", "3 columns, the header has 2"],
    );

    let header_only = temp_csv("header-only.csv", "t,gx\n");
    assert_fails(&["filter", header_only.to_str().unwrap()], &["no data"]);

    let empty = temp_csv("empty.csv", "");
    assert_fails(
        &["filter", empty.to_str().unwrap()],
        &["empty.csv", "the file is empty"],
    );

    assert_fails(
        &["filter", "/nonexistent/mimu/input.csv"],
        &["/nonexistent/mimu/input.csv", "No such file"],
    );

    let good = temp_csv("good.csv", "t,gx\n0,1\n");
    assert_fails(
        &[
            "filter",
            "--order",
            "2",
            "--horizon",
            "2",
            good.to_str().unwrap(),
        ],
        &["invalid filter", "horizon"],
    );
}
