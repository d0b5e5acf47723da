//! `mimu info` counts saturation at the part's clip level, 32767 LSB: an MPU9150 at
//! +-2000 deg/s clips at 32767 / 16.4 = 1997.99 deg/s (below 99.9 % of 2000), in deg/s and in
//! rad/s logs, and in a binary log whose header states the full scale; a clean log reports 0.
mod common;
use common::{mimu, ok, simulate_paper, stderr, tmp};

use std::path::Path;

/// A 2 s, 200 Hz, 2-IMU array CSV: small rates, with imu0.gz clipped at +1997.99 deg/s for
/// samples 100..150 and imu1.gx at -1997.99 deg/s for 300..310 when `clipped`; in `unit`.
fn write_log(path: &Path, clipped: bool, unit: &str) {
    let f = if unit == "rad/s" {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    let mut s = format!("# gyro_unit={unit}\nt,imu0.gx,imu0.gy,imu0.gz,imu1.gx,imu1.gy,imu1.gz\n");
    for k in 0..400 {
        let small = 0.1 * ((k % 7) as f64 - 3.0);
        let z0 = if clipped && (100..150).contains(&k) {
            1997.99
        } else {
            1000.0 + small
        };
        let x1 = if clipped && (300..310).contains(&k) {
            -1997.99
        } else {
            -1990.0 + small
        };
        let row = [small, -small, z0, x1, small, 0.5];
        let cells: Vec<String> = row.iter().map(|v| format!("{}", v * f)).collect();
        s += &format!("{},{}\n", k as f64 * 0.005, cells.join(","));
    }
    std::fs::write(path, s).unwrap();
}

fn saturated_counts(log: &Path) -> Vec<u64> {
    let o = mimu(&["info", log.to_str().unwrap()]);
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    out.lines()
        .filter_map(|l| l.trim().strip_prefix("saturated: "))
        .map(|rest| rest.split(' ').next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_clipped_mpu9150_is_saturated_in_deg_and_rad_per_s_and_a_clean_log_is_not() {
    let d = tmp("csv");
    for unit in ["deg/s", "rad/s"] {
        let name = unit.replace('/', "_per_");
        let clipped = d.join(format!("clipped-{name}.csv"));
        write_log(&clipped, true, unit);
        assert_eq!(saturated_counts(&clipped), [50, 10], "{unit}");
        let clean = d.join(format!("clean-{name}.csv"));
        write_log(&clean, false, unit);
        // 1990 deg/s is fast but not clipped
        assert_eq!(saturated_counts(&clean), [0, 0], "{unit}");
    }
    // the report says where the level comes from
    let o = mimu(&["info", d.join("clipped-deg_per_s.csv").to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("clip level 1997.99 deg/s = 32767 LSB / 16.4 LSB/(deg/s)"),
        "{out}"
    );
    // another full-scale setting moves the clip level: at +-1000 deg/s both count everywhere
    // they exceed 32767 / 32.8 = 999.0 deg/s
    let o = mimu(&[
        "info",
        d.join("clipped-deg_per_s.csv").to_str().unwrap(),
        "--full-scale-dps",
        "1000",
    ]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("saturated: 400 samples"));
    let o = mimu(&[
        "info",
        d.join("clean-deg_per_s.csv").to_str().unwrap(),
        "--lsb-per-dps",
        "-1",
    ]);
    assert!(!o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_simulated_binary_log_clipped_at_its_header_full_scale_is_saturated() {
    let d = tmp("binary");
    let log = simulate_paper(
        &d,
        "fast.log",
        &["--profile", "rate:2500:z", "--duration", "1"],
    );
    let counts = saturated_counts(&log);
    assert_eq!(counts.len(), 4);
    assert!(counts.iter().all(|&c| c == 200), "{counts:?}");
    let rest = simulate_paper(&d, "rest.log", &["--duration", "1"]);
    assert_eq!(saturated_counts(&rest), [0, 0, 0, 0]);
}
