//! The array simulator: digitisation, geometry, skew, correlation, profiles, determinism.
mod common;

use common::{correlation, mean_std, rel};
use mimu_sim::config::{ArrayConfig, ImuConfig};
use mimu_sim::digitize::Digitizer;
use mimu_sim::geometry::{mat_vec, sensor_matrix};
use mimu_sim::output::{ArrayCsvWriter, TruthCsvWriter};
use mimu_sim::{ArraySimulator, Block, ProfileSpec};

fn quiet_array(n: usize) -> ArrayConfig {
    ArrayConfig {
        rate_hz: 200.0,
        digitizer: Digitizer::ideal(),
        flicker: Default::default(),
        filter: None,
        correlation: None,
        imu: vec![ImuConfig::default(); n],
    }
}

/// Times, truth, and per-sensor outputs of a whole run.
type Run = (Vec<f64>, Vec<[f64; 3]>, Vec<Vec<[f64; 3]>>);

fn collect(sim: &mut ArraySimulator) -> Run {
    let mut t = Vec::new();
    let mut truth = Vec::new();
    let mut gyro = vec![Vec::new(); sim.imu_count()];
    for f in sim.by_ref() {
        let f = f.unwrap();
        t.push(f.t_s);
        truth.push(f.truth_dps);
        for (i, g) in f.gyro_dps.iter().enumerate() {
            gyro[i].push(*g);
        }
    }
    (t, truth, gyro)
}

#[test]
fn quantization_shows_as_lsb_steps() {
    let mut cfg = ArrayConfig::paper();
    let lsb = 1.0 / 16.4;
    let mut sim = ArraySimulator::new(&cfg, &"sine:0.5:45".parse().unwrap(), 5.0, 3).unwrap();
    let (_, _, gyro) = collect(&mut sim);
    let mut steps = std::collections::BTreeSet::new();
    for g in &gyro[0] {
        for v in g {
            let c = v / lsb;
            assert!(
                (c - c.round()).abs() < 1e-9,
                "{v} is not a multiple of the LSB"
            );
            steps.insert(c.round() as i64);
        }
    }
    assert!(steps.len() > 100);
    // Without noise, a slow constant rate is one LSB level: the nearest count.
    cfg.imu = vec![ImuConfig::default()];
    let mut sim = ArraySimulator::new(&cfg, &"rate:0.1:x".parse().unwrap(), 1.0, 3).unwrap();
    let (_, _, gyro) = collect(&mut sim);
    assert!(gyro[0].iter().all(|g| g[0] == 2.0 * lsb && g[1] == 0.0));
    // Quantization error is at most half an LSB and is what the ideal digitiser lacks.
    let d = Digitizer::mpu9150_2000dps();
    for k in 0..1000 {
        let y = -30.0 + 0.0613 * k as f64;
        assert!((d.apply(y).0 - y).abs() <= 0.5 * lsb + 1e-12);
    }
}

#[test]
fn saturation_clamps_at_the_range() {
    let cfg = ArrayConfig::paper();
    let mut sim = ArraySimulator::new(&cfg, &"rate:2500".parse().unwrap(), 1.0, 1).unwrap();
    let (_, _, gyro) = collect(&mut sim);
    for g in &gyro {
        assert!(
            g.iter().all(|v| v[2] == 32767.0 / 16.4),
            "z must sit at the top code"
        );
        assert!(g.iter().all(|v| v[0].abs() < 5.0), "x is not saturated");
    }
    assert_eq!(sim.saturated_samples(0), 200);
    // A sine that peaks at 2100 deg/s saturates only near its peaks.
    let mut sim = ArraySimulator::new(&cfg, &"sine:1:2100:y".parse().unwrap(), 1.0, 1).unwrap();
    let (_, _, gyro) = collect(&mut sim);
    let top = gyro[1].iter().filter(|v| v[1] >= 1997.9).count();
    let bottom = gyro[1].iter().filter(|v| v[1] <= -1997.9).count();
    // |sin| > 2000/2100 for 2 * (0.5 - asin(0.952)/pi) of the time: 19.6 % -> ~ 20 samples each side.
    assert!(
        (15..=25).contains(&top) && (15..=25).contains(&bottom),
        "{top} {bottom}"
    );
    assert_eq!(sim.saturated_samples(1) as usize, top + bottom);
    assert!(
        gyro[1]
            .iter()
            .all(|v| v[1] <= 32767.0 / 16.4 && v[1] >= -2000.0)
    );
}

#[test]
fn mounting_scale_and_misalignment_map_the_body_rate() {
    let mut cfg = quiet_array(2);
    cfg.imu[1] = ImuConfig {
        rotation_rpy_deg: Some([10.0, -20.0, 90.0]),
        scale_factor: [0.01, -0.02, 0.005],
        misalignment_rad: [1e-3, -2e-3, 0.5e-3, 3e-3, -1e-3, 2e-3],
        ..ImuConfig::default()
    };
    let w = [30.0, -45.0, 60.0];
    let p = ProfileSpec::ConstantRate { rate_dps: w };
    let mut sim = ArraySimulator::new(&cfg, &p, 0.1, 0).unwrap();
    let f = sim.next_frame().unwrap().unwrap();
    assert_eq!(f.gyro_dps[0], w);
    let m = sensor_matrix(
        &cfg.imu[1].rotation_sensor_to_body(),
        cfg.imu[1].scale_factor,
        cfg.imu[1].misalignment_rad,
    );
    let want = mat_vec(&m, w);
    for a in 0..3 {
        assert!((f.gyro_dps[1][a] - want[a]).abs() < 1e-12);
    }
    // The norm changes only by the scale and misalignment (about 2 % at most here).
    let n0 = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    let n1 = f.gyro_dps[1].iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(rel(n1, n0).abs() < 0.03 && rel(n1, n0).abs() > 1e-4);
    // Pure rotation keeps the norm exactly and rotates: body z seen by a sensor yawed 90 deg stays z.
    cfg.imu[1] = ImuConfig {
        rotation_rpy_deg: Some([0.0, 0.0, 90.0]),
        ..ImuConfig::default()
    };
    let mut sim = ArraySimulator::new(&cfg, &p, 0.1, 0).unwrap();
    let g = sim.next_frame().unwrap().unwrap().gyro_dps[1];
    assert!(
        (g[0] - w[1]).abs() < 1e-12 && (g[1] + w[0]).abs() < 1e-12 && (g[2] - w[2]).abs() < 1e-12
    );
}

#[test]
fn sampling_skew_delays_each_sensor() {
    let mut cfg = quiet_array(3);
    cfg.imu[1].skew_s = 0.12e-3;
    cfg.imu[2].skew_s = -2e-3;
    let (f_hz, a_dps) = (2.0, 100.0);
    let mut sim = ArraySimulator::new(
        &cfg,
        &format!("sine:{f_hz}:{a_dps}").parse().unwrap(),
        2.0,
        0,
    )
    .unwrap();
    let (t, truth, gyro) = collect(&mut sim);
    for k in 0..t.len() {
        let at = |s: f64| a_dps * (std::f64::consts::TAU * f_hz * (t[k] + s)).sin();
        assert!((truth[k][2] - at(0.0)).abs() < 1e-9);
        assert!((gyro[0][k][2] - at(0.0)).abs() < 1e-9);
        assert!((gyro[1][k][2] - at(0.12e-3)).abs() < 1e-9);
        assert!((gyro[2][k][2] - at(-2e-3)).abs() < 1e-9);
    }
}

#[test]
fn correlation_matrix_is_recovered() {
    let rho = vec![
        vec![1.0, 0.5, 0.2, 0.0],
        vec![0.5, 1.0, 0.3, -0.2],
        vec![0.2, 0.3, 1.0, 0.1],
        vec![0.0, -0.2, 0.1, 1.0],
    ];
    let mut cfg = ArrayConfig::paper();
    cfg.digitizer = Digitizer::ideal();
    cfg.correlation = Some(rho.clone());
    for imu in &mut cfg.imu {
        imu.rrw_deg_per_s_per_sqrt_s = [0.0; 3];
    }
    let mut sim = ArraySimulator::new(&cfg, &ProfileSpec::Static, 1000.0, 21).unwrap();
    let (_, _, gyro) = collect(&mut sim);
    for a in 0..3 {
        let cols: Vec<Vec<f64>> = gyro
            .iter()
            .map(|g| g.iter().map(|v| v[a]).collect())
            .collect();
        for i in 0..4 {
            // Each sensor keeps its own ARW whatever the correlation.
            let (_, std) = mean_std(&cols[i]);
            let want = cfg.imu[i].arw_deg_per_sqrt_s[a] * 200f64.sqrt();
            assert!(
                rel(std, want).abs() < 0.01,
                "axis {a} imu {i}: {std} vs {want}"
            );
            for j in 0..i {
                let r = correlation(&cols[i], &cols[j]);
                // Standard error of r with 2e5 samples is below 0.0023.
                assert!(
                    (r - rho[i][j]).abs() < 0.01,
                    "axis {a} ({i},{j}): {r} vs {}",
                    rho[i][j]
                );
            }
        }
    }
    // Axes stay independent of each other.
    let x: Vec<f64> = gyro[0].iter().map(|v| v[0]).collect();
    let y: Vec<f64> = gyro[0].iter().map(|v| v[1]).collect();
    assert!(correlation(&x, &y).abs() < 0.01);
}

#[test]
fn a_bad_correlation_matrix_is_refused() {
    let mut cfg = quiet_array(2);
    cfg.correlation = Some(vec![vec![1.0, 1.2], vec![1.2, 1.0]]);
    let e = ArraySimulator::new(&cfg, &ProfileSpec::Static, 1.0, 0).unwrap_err();
    assert!(e.to_string().contains("positive definite"), "{e}");
    cfg.correlation = Some(vec![vec![1.0, 0.2], vec![0.3, 1.0]]);
    assert!(ArraySimulator::new(&cfg, &ProfileSpec::Static, 1.0, 0).is_err());
    cfg.correlation = Some(vec![vec![1.0]]);
    assert!(ArraySimulator::new(&cfg, &ProfileSpec::Static, 1.0, 0).is_err());
}

fn csv_bytes(seed: u64, threads: Option<usize>, block: usize) -> (Vec<u8>, Vec<u8>) {
    let mut cfg = ArrayConfig::paper();
    for imu in &mut cfg.imu {
        imu.bias_instability_dps = [0.002, 0.001, 0.003];
    }
    cfg.correlation = Some(vec![
        vec![1.0, 0.1, 0.0, 0.0],
        vec![0.1, 1.0, 0.0, 0.0],
        vec![0.0, 0.0, 1.0, 0.2],
        vec![0.0, 0.0, 0.2, 1.0],
    ]);
    let profile: ProfileSpec = "seq:static@1,rate:90@1,sine:0.5:45@2".parse().unwrap();
    let mut sim = ArraySimulator::new(&cfg, &profile, 5.0, seed).unwrap();
    let mut w = ArrayCsvWriter::new(Vec::new(), 4, &["test"], 6).unwrap();
    let mut tw = TruthCsvWriter::new(Vec::new(), &[], 6).unwrap();
    match threads {
        None => {
            while let Some(f) = sim.next_frame() {
                let f = f.unwrap();
                w.write_frame(&f).unwrap();
                tw.write_row(f.t_s, f.truth_dps).unwrap();
            }
        }
        Some(th) => {
            let mut b = Block::default();
            while sim.fill_block(&mut b, block, th).unwrap() > 0 {
                w.write_block(&b).unwrap();
                tw.write_block(&b).unwrap();
            }
        }
    }
    (w.finish().unwrap(), tw.finish().unwrap())
}

#[test]
fn same_seed_same_bytes_on_any_thread_count() {
    let reference = csv_bytes(42, None, 0);
    for (threads, block) in [(1, 1000), (2, 333), (3, 64), (4, 1), (8, 4096)] {
        assert!(
            csv_bytes(42, Some(threads), block) == reference,
            "{threads} threads, blocks of {block}"
        );
    }
    assert!(csv_bytes(43, None, 0).0 != reference.0);
    assert_eq!(
        csv_bytes(43, None, 0).1,
        reference.1,
        "the truth does not depend on the seed"
    );
    let text = String::from_utf8(reference.0).unwrap();
    assert_eq!(text.lines().count(), 3 + 1000);
    assert!(!text.contains("-0.000000,") && !text.contains("NaN"));
}

#[test]
fn profiles_give_the_right_truth() {
    let cfg = quiet_array(1);
    let p: ProfileSpec = "seq:static@1,rate:-90:x@2,sine:0.5:45:y@2".parse().unwrap();
    let mut sim = ArraySimulator::new(&cfg, &p, 6.0, 0).unwrap();
    let (t, truth, gyro) = collect(&mut sim);
    assert_eq!(t.len(), 1200);
    for k in 0..t.len() {
        let want = if t[k] < 1.0 {
            [0.0; 3]
        } else if t[k] < 3.0 {
            [-90.0, 0.0, 0.0]
        } else {
            [0.0, 45.0 * (std::f64::consts::PI * (t[k] - 3.0)).sin(), 0.0]
        };
        for a in 0..3 {
            assert!(
                (truth[k][a] - want[a]).abs() < 1e-9,
                "t {}: {:?} vs {want:?}",
                t[k],
                truth[k]
            );
            assert_eq!(gyro[0][k][a], truth[k][a]);
        }
    }
    for bad in [
        "rate",
        "rate:abc",
        "sine:1",
        "spin:3",
        "seq:static",
        "seq:static@-1",
        "rate:1:w",
        "truth:",
    ] {
        assert!(bad.parse::<ProfileSpec>().is_err(), "{bad} must be refused");
    }
}

#[test]
fn a_truth_file_is_streamed_and_interpolated() {
    let dir = std::env::temp_dir().join(format!("mimu-sim-truth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("truth.csv");
    // 10 Hz truth, a ramp on z and a constant on x.
    let mut text = String::from("# a comment\nt,gx,gy,gz\n");
    for k in 0..=100 {
        let t = k as f64 * 0.1;
        text.push_str(&format!("{t},5,0,{}\n", 10.0 * t));
    }
    std::fs::write(&path, text).unwrap();
    let mut cfg = quiet_array(2);
    cfg.imu[1].skew_s = 0.002;
    let p = ProfileSpec::TruthFile { path: path.clone() };
    let mut sim = ArraySimulator::new(&cfg, &p, 9.0, 0).unwrap();
    let (t, truth, gyro) = collect(&mut sim);
    for k in 0..t.len() {
        assert!((truth[k][2] - 10.0 * t[k]).abs() < 1e-9 && truth[k][0] == 5.0);
        assert!((gyro[1][k][2] - 10.0 * (t[k] + 0.002)).abs() < 1e-9);
    }
    // Bad files name the line.
    for (body, line, what) in [
        ("t,gx,gy,gz\n0,1,2,3\n0.1,1,x,3\n", 3, "not a finite number"),
        ("t,gx,gy,gz\n0,1,2,3\n0,1,2,3\n", 3, "does not increase"),
        ("t,gx,gy,gz\n0,1,2\n", 2, "columns"),
        ("time,a,b,c\n0,1,2,3\n", 1, "header"),
        ("t,gx,gy,gz\n", 1, "no data"),
    ] {
        std::fs::write(&path, body).unwrap();
        let e = ArraySimulator::new(&cfg, &p, 1.0, 0)
            .and_then(|mut s| s.try_for_each(|f| f.map(|_| ())).map(|_| s))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("truth.csv:{line}:")) && e.contains(what),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn toml_configuration_round_trips_and_errors_name_the_line() {
    let paper = ArrayConfig::paper();
    let text = paper.to_toml_string();
    assert_eq!(
        ArrayConfig::from_toml_str(&text, "paper.toml").unwrap(),
        paper
    );
    let e = ArrayConfig::from_toml_str(
        "rate_hz = 200.0\n[[imu]]\narw_deg_per_sqrt_s = [0.01, \"a\", 0.01]\n",
        "a.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("a.toml:") && e.contains("line 3"), "{e}");
    let e = ArrayConfig::from_toml_str(
        "rate_hz = 200.0\n[[imu]]\narw_deg_per_sqrt_s = [-0.01, 0, 0]\n",
        "b.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("imu[0].axis[0].arw_deg_per_sqrt_s"), "{e}");
    let e = ArrayConfig::from_toml_str(
        "rate_hz = 200.0\n[[imu]]\nrotation = [[1,0,0],[0,1,0],[0,0,2]]\n",
        "c.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("orthonormal"), "{e}");
    assert!(ArrayConfig::from_toml_str("rate_hz = 200.0\nimu = []\n", "d.toml").is_err());
    assert!(
        ArrayConfig::from_toml_str("rate_hz = 200.0\n[[imu]]\nunknown_key = 1\n", "e.toml")
            .is_err()
    );
}

#[test]
fn the_paper_preset_is_table_1() {
    let p = ArrayConfig::paper();
    assert_eq!(p.rate_hz, 200.0);
    assert_eq!(p.digitizer, Digitizer::mpu9150_2000dps());
    assert_eq!(p.imu[2].arw_deg_per_sqrt_s, [0.0106, 0.0111, 0.0100]);
    assert_eq!(
        p.imu[3].rrw_deg_per_s_per_sqrt_s,
        [4.9936e-5, 7.1984e-5, 1.7139e-5]
    );
    // A static run recovers each sensor's bias and white-noise level.
    let mut sim = ArraySimulator::new(&p, &ProfileSpec::Static, 600.0, 5).unwrap();
    let (_, _, gyro) = collect(&mut sim);
    for (i, g) in gyro.iter().enumerate() {
        for a in 0..3 {
            let col: Vec<f64> = g.iter().map(|v| v[a]).collect();
            let (mean, std) = mean_std(&col);
            assert!(
                (mean - p.imu[i].bias_dps[a]).abs() < 0.02,
                "imu {i} axis {a} bias {mean}"
            );
            // Quantization adds LSB^2/12 to the variance.
            let want = (p.imu[i].arw_deg_per_sqrt_s[a].powi(2) * 200.0
                + (1.0f64 / 16.4).powi(2) / 12.0)
                .sqrt();
            assert!(
                rel(std, want).abs() < 0.01,
                "imu {i} axis {a} std {std} vs {want}"
            );
        }
    }
}
