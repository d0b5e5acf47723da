//! Deterministic sensor errors and the mounting rotation, as 3x3 matrices.
//!
//! A sensor mounted with rotation `R` (sensor frame -> body frame, the convention of mimu's
//! calibration file) sees the body rate `omega_b` as `omega_s = R^T omega_b`. Its scale-factor
//! errors `s` and axis misalignments `m` (small angles, rad) then give
//!
//! ```text
//! y = (I + diag(s)) (I + M) R^T omega_b,   M = [[0, m_xy, m_xz], [m_yx, 0, m_yz], [m_zx, m_zy, 0]]
//! ```
//!
//! where `m_xy` is the part of the body-aligned sensor-y rate that leaks into the sensor's x axis.
//!
//! # Examples
//! ```
//! use mimu_sim::geometry::{rotation_from_rpy_deg, mat_vec, transpose};
//! // A sensor turned 90 deg about z: body x appears on sensor -y.
//! let r = rotation_from_rpy_deg([0.0, 0.0, 90.0]);
//! let w_s = mat_vec(&transpose(&r), [1.0, 0.0, 0.0]);
//! assert!((w_s[1] + 1.0).abs() < 1e-12 && w_s[0].abs() < 1e-12);
//! ```
use mimu_core::linalg::{CholeskyError, cholesky_rows};

use crate::error::SimError;

/// A 3x3 matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

/// The identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `a * b`.
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// `a^T`.
pub fn transpose(a: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

/// `a * v`.
#[inline]
pub fn mat_vec(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

/// The rotation (sensor -> body) from roll, pitch, yaw in degrees, `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rotation_from_rpy_deg(rpy_deg: [f64; 3]) -> Mat3 {
    let [r, p, y] = rpy_deg.map(f64::to_radians);
    let (sr, cr) = libm::sincos(r);
    let (sp, cp) = libm::sincos(p);
    let (sy, cy) = libm::sincos(y);
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    mat_mul(&rz, &mat_mul(&ry, &rx))
}

/// Checks that `r` is a proper rotation (orthonormal to 1e-6, determinant +1), by
/// [`mimu_core::frame::Rotation::with_tolerance`].
pub fn validate_rotation(r: &Mat3, what: &str) -> Result<(), SimError> {
    mimu_core::frame::Rotation::with_tolerance(*r, 1e-6)
        .map(|_| ())
        .map_err(|e| SimError::param(what, format!("is not a proper rotation: {e}")))
}

/// The misalignment matrix `M` from `[m_xy, m_xz, m_yx, m_yz, m_zx, m_zy]` (rad).
pub fn misalignment_matrix(m_rad: [f64; 6]) -> Mat3 {
    let [xy, xz, yx, yz, zx, zy] = m_rad;
    [[0.0, xy, xz], [yx, 0.0, yz], [zx, zy, 0.0]]
}

/// The complete deterministic map from body rate to sensor output before noise:
/// `(I + diag(s)) (I + M) R^T`.
pub fn sensor_matrix(
    rotation_sensor_to_body: &Mat3,
    scale_factor: [f64; 3],
    misalignment_rad: [f64; 6],
) -> Mat3 {
    let mut im = misalignment_matrix(misalignment_rad);
    for i in 0..3 {
        im[i][i] += 1.0;
    }
    let mut s = IDENTITY;
    for i in 0..3 {
        s[i][i] += scale_factor[i];
    }
    mat_mul(&s, &mat_mul(&im, &transpose(rotation_sensor_to_body)))
}

/// The lower Cholesky factor `L` of a symmetric positive-definite matrix `c` (`c = L L^T`, upper
/// triangle zero), by [`mimu_core::linalg::cholesky_rows`], or an error naming the first pivot
/// that is not positive.
pub fn cholesky(c: &[Vec<f64>], what: &str) -> Result<Vec<Vec<f64>>, SimError> {
    let n = c.len();
    for i in 0..n {
        if c[i].len() != n {
            return Err(SimError::param(
                what,
                format!("row {i} has {} entries, expected {n}", c[i].len()),
            ));
        }
        for j in 0..n {
            if !c[i][j].is_finite() || (c[i][j] - c[j][i]).abs() > 1e-12 {
                return Err(SimError::param(
                    what,
                    format!("is not symmetric at ({i}, {j})"),
                ));
            }
        }
    }
    let mut l: Vec<f64> = c.iter().flatten().copied().collect();
    match cholesky_rows(&mut l, n, n) {
        Ok(()) => Ok((0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if j <= i { l[i * n + j] } else { 0.0 })
                    .collect()
            })
            .collect()),
        Err(CholeskyError::NotPositiveDefinite { pivot, value }) => Err(SimError::param(
            what,
            format!("is not positive definite (pivot {pivot} is {value})"),
        )),
        Err(CholeskyError::Shape) => Err(SimError::param(what, "is not square")),
    }
}
