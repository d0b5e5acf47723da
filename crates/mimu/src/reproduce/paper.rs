//! The paper's published numbers (Rasoulzadeh and Shahri), as printed, for side-by-side comparison.
//!
//! Table 1 (ARW and RRW of the 24 h static test) is the simulator's preset,
//! [`mimu_sim::config::PAPER_TABLE1_ARW_DEG_PER_SQRT_S`].

/// Turntable rates of Tables 2-3, deg/s.
pub const TURNTABLE_RATES_DPS: [f64; 6] = [12.0, 24.0, 42.0, 60.0, 90.0, 150.0];

/// Table 2: std (deg/s) of Gz1..Gz4 at each turntable rate.
pub const TABLE2_SENSOR_STD_DPS: [[f64; 4]; 6] = [
    [0.1152, 0.0929, 0.0936, 0.0924],
    [0.1243, 0.0884, 0.0883, 0.0874],
    [0.3516, 0.1352, 0.1160, 0.1151],
    [0.3745, 0.1263, 0.1314, 0.1391],
    [0.5602, 0.1587, 0.1654, 0.7089],
    [0.6389, 0.1923, 0.1850, 0.1885],
];

/// Horizons of Table 3.
pub const TABLE3_HORIZONS: [usize; 7] = [10, 15, 20, 25, 30, 35, 40];

/// Table 3: std (deg/s) of the combined rate for N = 10, 15, ..., 40 at each rate. The 42 deg/s
/// row is garbled in the available text of the paper (it repeats entries of the 24 deg/s row and
/// is not monotonic in N), so it is `None`.
pub const TABLE3_FUSED_STD_DPS: [Option<[f64; 7]>; 6] = [
    Some([0.0394, 0.0256, 0.0224, 0.0216, 0.0206, 0.0175, 0.0167]),
    Some([0.0403, 0.0367, 0.0329, 0.0299, 0.0272, 0.0249, 0.0232]),
    None,
    Some([0.0860, 0.0694, 0.0557, 0.0472, 0.0442, 0.0431, 0.0408]),
    Some([0.1255, 0.0958, 0.0834, 0.0779, 0.0694, 0.0613, 0.0569]),
    Some([0.1176, 0.1006, 0.0821, 0.0728, 0.0603, 0.0500, 0.0420]),
];

/// Table 3: sigma_m, the mean of the four sensors' std, deg/s.
pub const TABLE3_SIGMA_M_DPS: [f64; 6] = [0.0985, 0.0971, 0.1794, 0.1928, 0.3476, 0.3011];

/// Table 4: ARW (deg/sqrt(s)) of each sensor in the 2 h static run, per axis x, y, z. Gy4 is
/// printed as 0.053, a typo for 0.0053 (its improvement 2.3 x 0.0023 = 0.0053).
pub const TABLE4_SENSOR_ARW: [[f64; 4]; 3] = [
    [0.0044, 0.0049, 0.0057, 0.0055],
    [0.0048, 0.0045, 0.0054, 0.0053],
    [0.0053, 0.0045, 0.0044, 0.0046],
];

/// Table 4: improvement factors single sensor / fused, per axis.
pub const TABLE4_IMPROVEMENT: [[f64; 4]; 3] = [
    [1.83, 2.04, 2.37, 2.29],
    [2.08, 1.95, 2.37, 2.3],
    [2.4, 2.04, 2.0, 2.09],
];

/// Table 4: ARW of the fused ("UFIR") output, deg/sqrt(s), x, y, z.
pub const TABLE4_FUSED_ARW: [f64; 3] = [0.0024, 0.0023, 0.0022];

/// Table 5: the sensor subsets (1-based, as in the paper).
pub const TABLE5_SUBSETS: [&[usize]; 5] =
    [&[1, 2], &[1, 2, 3], &[1, 3, 4], &[2, 3, 4], &[1, 2, 3, 4]];

/// Table 5: fused ARW (deg/sqrt(s)) of each subset, x, y, z.
pub const TABLE5_ARW: [[f64; 3]; 5] = [
    [0.0033, 0.0032, 0.0034],
    [0.0029, 0.0028, 0.0027],
    [0.0030, 0.0029, 0.0027],
    [0.0030, 0.0029, 0.0026],
    [0.0024, 0.0023, 0.0022],
];

/// Fig 5 / section IV.B: amplitude attenuation (%) of a 0.5 Hz, 45 deg/s sine for N = 15, 20,
/// 25, 30 (the text also gives 44.58 deg/s at N = 30, i.e. 0.93 %).
pub const FIG5_ATTENUATION_PCT: [(usize, f64); 4] = [(15, 0.2), (20, 0.5), (25, 0.7), (30, 0.95)];

/// Fig 5 horizons the issue asks for.
pub const FIG5_HORIZONS: [usize; 6] = [15, 20, 25, 30, 35, 40];

/// The paper's attenuation at horizon `n`, if it gives one.
pub fn fig5_paper_pct(n: usize) -> Option<f64> {
    FIG5_ATTENUATION_PCT
        .iter()
        .find(|(h, _)| *h == n)
        .map(|(_, p)| *p)
}
