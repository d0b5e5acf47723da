//! One test per rule of the table reader, each on a small file in `tests/data/csv` (see its
//! PROVENANCE): every file holds the same three samples, so each must read to exactly them.
use std::path::PathBuf;

use mimu_io::{Frame, GyroUnit, ReadOptions, open_log};

const GYRO: [[f64; 3]; 3] = [[1.5, -2.25, 0.125], [1.75, -2.0, 0.25], [2.0, -1.75, 0.375]];
const ACCEL: [[f64; 3]; 3] = [[0.5, -0.25, 9.75], [0.75, -0.5, 9.5], [1.0, -0.75, 9.25]];

fn data(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/csv")
        .join(name);
    assert!(
        p.is_file(),
        "{}: the repository's test data is missing",
        p.display()
    );
    p
}

struct Read {
    t_ns: Vec<i64>,
    gyro: Vec<[f64; 3]>,
    accel: Vec<[f64; 3]>,
    unit: GyroUnit,
    time_note: String,
    notes: Vec<String>,
}

fn read(name: &str) -> Read {
    read_with(name, &ReadOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn read_with(name: &str, options: &ReadOptions) -> mimu_io::Result<Read> {
    let mut r = open_log(&[data(name)], options)?;
    let meta = r.meta().clone();
    let mut f = Frame::for_meta(&meta);
    let mut out = Read {
        t_ns: vec![],
        gyro: vec![],
        accel: vec![],
        unit: meta.gyro_unit,
        time_note: meta.time_note.clone().unwrap_or_default(),
        notes: meta.notes.clone(),
    };
    while r.next_frame(&mut f)? {
        out.t_ns.push(f.t_ns);
        out.gyro.push(f.gyro[0]);
        if let Some(a) = f.accel.first() {
            out.accel.push(*a);
        }
    }
    Ok(out)
}

fn assert_samples(r: &Read, t0_ns: i64, unit: GyroUnit) {
    assert_eq!(
        r.t_ns,
        vec![t0_ns, t0_ns + 10_000_000, t0_ns + 20_000_000],
        "stamps"
    );
    assert_eq!(r.unit, unit);
    assert_eq!(r.gyro, GYRO.to_vec());
}

fn error(name: &str) -> String {
    match read_with(name, &ReadOptions::default()) {
        Ok(_) => panic!("{name} was read, it must be refused"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_seconds_column_starting_at_integer_zero_is_seconds() {
    let r = read("seconds_from_zero.csv");
    assert_samples(&r, 0, GyroUnit::RadPerS);
    assert!(
        r.time_note.contains("in s") && r.time_note.contains("fraction"),
        "{}",
        r.time_note
    );
    assert!(
        r.notes.iter().any(|n| n.contains("rad/s assumed")),
        "{:?}",
        r.notes
    );
}

#[test]
fn a_bom_and_crlf_line_ends_are_accepted() {
    let r = read("bom_crlf.csv");
    assert_samples(&r, 0, GyroUnit::DegPerS);
    assert!(r.notes.is_empty(), "{:?}", r.notes);
}

#[test]
fn semicolons_with_decimal_commas() {
    assert_samples(&read("semicolon_decimal_comma.csv"), 0, GyroUnit::RadPerS);
}

#[test]
fn tabs_and_whitespace_separate_cells() {
    assert_samples(&read("tab.tsv"), 0, GyroUnit::RadPerS);
    assert_samples(&read("whitespace.txt"), 0, GyroUnit::RadPerS);
}

#[test]
fn quoted_cells_and_a_unit_in_parentheses() {
    assert_samples(&read("quoted.csv"), 0, GyroUnit::DegPerS);
}

#[test]
fn rostopic_echo_p_uses_the_header_stamp_in_ns() {
    let r = read("rostopic_echo_p.csv");
    assert_samples(&r, 1_700_000_000_000_000_000, GyroUnit::RadPerS);
    assert_eq!(r.accel, ACCEL.to_vec());
    assert!(
        r.time_note.contains("field.header.stamp"),
        "{}",
        r.time_note
    );
}

#[test]
fn a_ros2_export_joins_the_split_stamp() {
    let r = read("ros2_export.csv");
    assert_samples(&r, 1_700_000_000_000_000_005, GyroUnit::RadPerS);
    assert_eq!(r.accel, ACCEL.to_vec());
}

#[test]
fn euroc_imu_data() {
    let r = read("euroc_data.csv");
    assert_samples(&r, 1_403_636_579_758_555_392, GyroUnit::RadPerS);
    assert_eq!(r.accel, ACCEL.to_vec());
    assert!(
        r.time_note.contains("as the header states"),
        "{}",
        r.time_note
    );
}

#[test]
fn unit_suffixes_and_g_are_converted() {
    let r = read("unit_suffix.csv");
    assert_samples(&r, 0, GyroUnit::DegPerS);
    let g = 9.80665;
    for (got, want) in r.accel.iter().zip(ACCEL) {
        for k in 0..3 {
            assert_eq!(got[k], want[k] * g);
        }
    }
}

#[test]
fn a_units_row_gives_ms_stamps_and_rad_per_s() {
    let r = read("units_row.csv");
    assert_samples(&r, 0, GyroUnit::RadPerS);
    assert!(r.notes.is_empty(), "{:?}", r.notes);
}

#[test]
fn an_accelerometer_labelled_deg_per_s_is_refused() {
    let e = error("accel_in_deg_per_s.csv");
    assert!(
        e.contains("ax") && e.contains("deg/s, not one for a specific force"),
        "{e}"
    );
}

#[test]
fn whole_number_times_without_a_unit_are_refused_until_one_is_given() {
    let e = error("ambiguous_integer_time.csv");
    assert!(
        e.contains("could be s, ms or ns") && e.contains("--time-unit"),
        "{e}"
    );
    let r = read_with(
        "ambiguous_integer_time.csv",
        &ReadOptions {
            time_unit: Some(mimu_io::table::units::TimeUnit::S),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.t_ns, vec![0, 1_000_000_000, 2_000_000_000]);
}

#[test]
fn a_fraction_in_a_nanosecond_column_is_an_error_on_its_line() {
    let e = error("ns_then_fraction.csv");
    assert!(
        e.contains(":line 4:") && e.contains("has a fraction"),
        "{e}"
    );
}

#[test]
fn the_array_csv_with_comments_among_the_rows() {
    let mut r = open_log(&[data("array_with_comments.csv")], &ReadOptions::default()).unwrap();
    assert_eq!(r.meta().imu_count, 2);
    assert_eq!(r.meta().nominal_rate_hz, Some(100.0));
    let mut f = Frame::for_meta(r.meta());
    let mut k = 0;
    while r.next_frame(&mut f).unwrap() {
        assert_eq!(f.gyro[0], GYRO[k]);
        assert_eq!(f.gyro[1], GYRO[k].map(|v| -v));
        k += 1;
    }
    assert_eq!(k, 3);
}
