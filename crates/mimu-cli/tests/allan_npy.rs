//! `mimu allan` on NumPy `.npy` arrays written by numpy itself (`tests/data/npy`, with its
//! PROVENANCE): every layout (2-D C and Fortran order, 1-D float32, big-endian int16) gives
//! exactly the deviations and noise terms of the same numbers as CSV text, `--columns` picks
//! by index, and a NaN or a missing `--rate` is an error that says where and why.
mod common;

use common::{data_dir, mimu, ok, stderr, tmp};
use serde_json::Value;

/// `mimu allan INPUT ARGS --json` as JSON.
fn allan_json(input: &std::path::Path, args: &[&str], name: &str) -> Value {
    let out = tmp("npy").join(format!("{name}.json"));
    let o = mimu(
        &[
            &["allan", input.to_str().unwrap()][..],
            args,
            &[
                "--dev",
                "oadev,mdev",
                "--unit",
                "deg/s",
                "--json",
                out.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    ok(&o);
    serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
}

/// The per-channel results that must agree (everything but the channel's name).
fn results(doc: &Value) -> Vec<Value> {
    doc["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let mut c = c.clone();
            c.as_object_mut().unwrap().remove("name");
            c
        })
        .collect()
}

#[test]
fn every_npy_layout_matches_its_csv_exactly() {
    let d = data_dir("npy");
    let csv = results(&allan_json(&d.join("gyro.csv"), &[], "csv"));
    assert_eq!(csv.len(), 3);
    for npy in ["gyro_c_f8.npy", "gyro_fortran_f8.npy"] {
        let got = results(&allan_json(&d.join(npy), &["--rate", "100"], npy));
        assert!(got == csv, "{npy}: results differ from the CSV's");
    }
    let f4_csv = results(&allan_json(&d.join("gyro_x_f4.csv"), &[], "f4csv"));
    let f4 = results(&allan_json(
        &d.join("gyro_x_f4.npy"),
        &["--rate", "100"],
        "f4",
    ));
    assert!(f4 == f4_csv, "gyro_x_f4.npy: results differ from the CSV's");
    let counts_csv = results(&allan_json(&d.join("gyro_counts.csv"), &[], "i2csv"));
    let counts = allan_json(&d.join("gyro_counts_be_i2.npy"), &["--rate", "100"], "i2");
    assert!(
        results(&counts) == counts_csv,
        "int16 counts: results differ"
    );
    // --columns by index, in the order given
    let picked = allan_json(
        &d.join("gyro_c_f8.npy"),
        &["--rate", "100", "--columns", "2,0"],
        "picked",
    );
    let names: Vec<&str> = picked["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["2", "0"]);
    assert!(results(&picked) == vec![csv[2].clone(), csv[0].clone()]);
}

#[test]
fn a_nan_or_no_rate_is_an_error_naming_the_place() {
    let d = data_dir("npy");
    let o = mimu(&[
        "allan",
        d.join("gyro_nan.npy").to_str().unwrap(),
        "--rate",
        "100",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("gyro_nan.npy:byte "), "{e}");
    assert!(
        e.contains("sample 1234, column 1: NaN is not finite"),
        "{e}"
    );
    let o = mimu(&["allan", d.join("gyro_c_f8.npy").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no time stamps: give its sample rate with --rate"));
    let o = mimu(&[
        "allan",
        d.join("gyro_c_f8.npy").to_str().unwrap(),
        "--rate",
        "100",
        "--columns",
        "3",
    ]);
    assert!(
        stderr(&o).contains("no channel '3' (there are: 0, 1, 2)"),
        "{}",
        stderr(&o)
    );
}
