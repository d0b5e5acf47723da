//! A Kalibr chain is matched to the log's IMUs by file name or topic, never by position: the
//! five robot IMUs converted to one array CSV (`imu0..imu4`, where the chain's imu0 is the
//! camera's IMU) are an error naming them, and work with `--kalibr-map`, giving the rotations
//! of the per-file run.
mod common;
use common::{calibrate_robot, imu_args, mimu, ok, robot_data, robot_imus, stderr, tmp};

use mimu_io::Calibration;

#[test]
fn an_array_csv_needs_a_kalibr_map_and_then_gets_the_per_file_rotations() {
    let data = robot_data();
    let d = tmp("array");
    let per_file = d.join("per-file.toml");
    ok(&calibrate_robot(&data, &per_file));
    let arr = d.join("arr.csv");
    let mut args = vec!["convert".to_string()];
    args.extend(imu_args(&robot_imus(&data, "talbot_ugv_run1")));
    args.extend(["-o".to_string(), arr.display().to_string()]);
    ok(&mimu(&args.iter().map(String::as_str).collect::<Vec<_>>()));
    let chain = data.join("kalibr_imu_chain_000-imu.yaml");
    let calib = d.join("arr.toml");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "calibrate",
            arr.to_str().unwrap(),
            "--to-s",
            "2.0",
            "--kalibr-chain",
            chain.to_str().unwrap(),
            "-o",
            calib.to_str().unwrap(),
        ];
        a.extend(extra);
        mimu(&a)
    };
    let o = run(&[]);
    let err = stderr(&o);
    assert!(!o.status.success(), "matched by position: {err}");
    assert!(
        err.contains("cannot match 5 of the log's IMUs") && err.contains("--kalibr-map"),
        "{err}"
    );
    for i in 0..5 {
        assert!(
            err.contains(&format!("imu{i}: the log names it only by its position")),
            "{err}"
        );
    }
    assert!(!calib.exists(), "a calibration was written");
    // a map that leaves an IMU out is refused too
    let o = run(&["--kalibr-map", "imu0=imu1,imu1=imu2"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("imu2, imu3, imu4"), "{}", stderr(&o));
    ok(&run(&[
        "--kalibr-map",
        "imu0=imu1,imu1=imu2,imu2=imu3,imu3=imu4,imu4=imu5",
    ]));
    let (a, b) = (
        Calibration::read(&calib).unwrap(),
        Calibration::read(&per_file).unwrap(),
    );
    assert_eq!(a.imu.len(), 5);
    for (x, y) in a.imu.iter().zip(&b.imu) {
        assert!(x.rotation.is_some());
        assert_eq!(x.rotation, y.rotation, "imu{}", x.index);
    }
    // the chain's imu1 is not the identity (imu0, the camera's, is): the map was applied
    assert_ne!(a.imu[0].rotation.unwrap()[1][1], 1.0);
}
