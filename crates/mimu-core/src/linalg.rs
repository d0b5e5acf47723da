//! Small fixed-size matrix helpers (row-major `[[T; C]; R]`), enough for K-state UFIR models
//! and the joint fuser. No allocation.
use crate::real::Real;

/// A K x K matrix, row-major.
pub type Mat<T, const K: usize> = [[T; K]; K];

/// The K x K identity.
///
/// # Examples
/// ```
/// let i: [[f64; 2]; 2] = mimu_core::linalg::identity();
/// assert_eq!(i, [[1.0, 0.0], [0.0, 1.0]]);
/// ```
pub fn identity<T: Real, const K: usize>() -> Mat<T, K> {
    let mut m = [[T::zero(); K]; K];
    for i in 0..K {
        m[i][i] = T::one();
    }
    m
}

/// Matrix product a * b.
///
/// # Examples
/// ```
/// let a = [[1.0f64, 2.0], [3.0, 4.0]];
/// assert_eq!(mimu_core::linalg::mul(&a, &a), [[7.0, 10.0], [15.0, 22.0]]);
/// ```
pub fn mul<T: Real, const K: usize>(a: &Mat<T, K>, b: &Mat<T, K>) -> Mat<T, K> {
    let mut c = [[T::zero(); K]; K];
    for i in 0..K {
        for j in 0..K {
            let mut s = T::zero();
            for k in 0..K {
                s = s + a[i][k] * b[k][j];
            }
            c[i][j] = s;
        }
    }
    c
}

/// Transpose.
///
/// # Examples
/// ```
/// assert_eq!(mimu_core::linalg::transpose(&[[1.0f64, 2.0], [3.0, 4.0]]), [[1.0, 3.0], [2.0, 4.0]]);
/// ```
pub fn transpose<T: Real, const K: usize>(a: &Mat<T, K>) -> Mat<T, K> {
    let mut t = [[T::zero(); K]; K];
    for i in 0..K {
        for j in 0..K {
            t[j][i] = a[i][j];
        }
    }
    t
}

/// Matrix-vector product a * v.
///
/// # Examples
/// ```
/// assert_eq!(mimu_core::linalg::mul_vec(&[[1.0f64, 2.0], [3.0, 4.0]], &[1.0, 1.0]), [3.0, 7.0]);
/// ```
pub fn mul_vec<T: Real, const K: usize>(a: &Mat<T, K>, v: &[T; K]) -> [T; K] {
    let mut r = [T::zero(); K];
    for i in 0..K {
        let mut s = T::zero();
        for k in 0..K {
            s = s + a[i][k] * v[k];
        }
        r[i] = s;
    }
    r
}

/// Row vector times matrix: v^T a.
///
/// # Examples
/// ```
/// assert_eq!(mimu_core::linalg::vec_mul(&[1.0f64, 1.0], &[[1.0, 2.0], [3.0, 4.0]]), [4.0, 6.0]);
/// ```
pub fn vec_mul<T: Real, const K: usize>(v: &[T; K], a: &Mat<T, K>) -> [T; K] {
    let mut r = [T::zero(); K];
    for j in 0..K {
        let mut s = T::zero();
        for k in 0..K {
            s = s + v[k] * a[k][j];
        }
        r[j] = s;
    }
    r
}

/// Dot product.
///
/// # Examples
/// ```
/// assert_eq!(mimu_core::linalg::dot(&[1.0f64, 2.0], &[3.0, 4.0]), 11.0);
/// ```
pub fn dot<T: Real, const K: usize>(a: &[T; K], b: &[T; K]) -> T {
    let mut s = T::zero();
    for k in 0..K {
        s = s + a[k] * b[k];
    }
    s
}

/// a^p for p >= 0 (square and multiply).
///
/// # Examples
/// ```
/// let f = [[1.0f64, 1.0], [0.0, 1.0]];
/// assert_eq!(mimu_core::linalg::pow(&f, 5), [[1.0, 5.0], [0.0, 1.0]]);
/// ```
pub fn pow<T: Real, const K: usize>(a: &Mat<T, K>, mut p: u32) -> Mat<T, K> {
    let mut result = identity();
    let mut base = *a;
    while p > 0 {
        if p & 1 == 1 {
            result = mul(&result, &base);
        }
        base = mul(&base, &base);
        p >>= 1;
    }
    result
}

/// Inverse by Gauss-Jordan elimination with partial pivoting; `None` if a pivot is zero or
/// not finite (singular).
///
/// # Examples
/// ```
/// let a = [[4.0f64, 7.0], [2.0, 6.0]];
/// let i = mimu_core::linalg::inverse(&a).unwrap();
/// let p = mimu_core::linalg::mul(&a, &i);
/// assert!((p[0][0] - 1.0).abs() < 1e-15 && p[0][1].abs() < 1e-15);
/// assert!(mimu_core::linalg::inverse(&[[1.0f64, 2.0], [2.0, 4.0]]).is_none());
/// ```
pub fn inverse<T: Real, const K: usize>(a: &Mat<T, K>) -> Option<Mat<T, K>> {
    let mut m = *a;
    let mut inv = identity::<T, K>();
    let scale = a
        .iter()
        .flat_map(|r| r.iter())
        .fold(T::zero(), |s, &x| s.max(x.abs()));
    let tiny = scale * T::epsilon() * crate::real::count::<T>(K);
    for col in 0..K {
        let mut piv = col;
        for r in col + 1..K {
            if m[r][col].abs() > m[piv][col].abs() {
                piv = r;
            }
        }
        let p = m[piv][col];
        if !p.is_finite() || p.abs() <= tiny || p == T::zero() {
            return None;
        }
        m.swap(col, piv);
        inv.swap(col, piv);
        let pinv = T::one() / p;
        for j in 0..K {
            m[col][j] = m[col][j] * pinv;
            inv[col][j] = inv[col][j] * pinv;
        }
        for r in 0..K {
            if r != col {
                let f = m[r][col];
                if f != T::zero() {
                    for j in 0..K {
                        m[r][j] = m[r][j] - f * m[col][j];
                        inv[r][j] = inv[r][j] - f * inv[col][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// Why [`cholesky_rows`] could not factor a matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CholeskyError<T> {
    /// `n` exceeds the row stride, or the buffer holds fewer than `n` rows.
    Shape,
    /// The matrix is not positive definite: pivot `pivot` (0-based) came out as `value`
    /// (`<= 0` or not finite).
    NotPositiveDefinite {
        /// The first failing pivot.
        pivot: usize,
        /// Its value, `a_jj - sum_k<j l_jk^2`.
        value: T,
    },
}

/// In-place Cholesky factorisation `A = L L^T` of the leading `n x n` block of a row-major
/// matrix in `a` with rows `stride` apart (symmetric, only the lower triangle is read); the lower
/// triangle becomes L:
///
/// `l_jj = sqrt(a_jj - sum_{k<j} l_jk^2)`,  `l_ij = (a_ij - sum_{k<j} l_ik l_jk) / l_jj` for i > j.
///
/// The one Cholesky of the workspace: [`cholesky_in_place`] runs it on fixed-size matrices, the
/// simulator on its runtime-sized correlation matrix.
///
/// # Examples
/// ```
/// use mimu_core::linalg::{CholeskyError, cholesky_rows};
/// let mut a = [4.0f64, 2.0, 2.0, 5.0];
/// assert_eq!(cholesky_rows(&mut a, 2, 2), Ok(()));
/// assert_eq!((a[0], a[2], a[3]), (2.0, 1.0, 2.0));
/// let mut b = [1.0f64, 2.0, 2.0, 1.0];
/// assert_eq!(
///     cholesky_rows(&mut b, 2, 2),
///     Err(CholeskyError::NotPositiveDefinite { pivot: 1, value: -3.0 })
/// );
/// ```
pub fn cholesky_rows<T: Real>(
    a: &mut [T],
    stride: usize,
    n: usize,
) -> Result<(), CholeskyError<T>> {
    if n > stride || (n > 0 && a.len() < (n - 1) * stride + n) {
        return Err(CholeskyError::Shape);
    }
    for j in 0..n {
        let mut d = a[j * stride + j];
        for k in 0..j {
            d = d - a[j * stride + k] * a[j * stride + k];
        }
        if d <= T::zero() || !d.is_finite() {
            return Err(CholeskyError::NotPositiveDefinite { pivot: j, value: d });
        }
        let l = d.sqrt();
        a[j * stride + j] = l;
        for i in j + 1..n {
            let mut s = a[i * stride + j];
            for k in 0..j {
                s = s - a[i * stride + k] * a[j * stride + k];
            }
            a[i * stride + j] = s / l;
        }
    }
    Ok(())
}

/// In-place Cholesky factorisation A = L L^T of the leading `n x n` block of `a` (symmetric,
/// only the lower triangle is read); the lower triangle of `a` becomes L ([`cholesky_rows`]).
/// Returns `false` if the block is not positive definite (or not finite).
///
/// # Examples
/// ```
/// let mut a = [[4.0f64, 2.0], [2.0, 5.0]];
/// assert!(mimu_core::linalg::cholesky_in_place(&mut a, 2));
/// assert_eq!((a[0][0], a[1][0], a[1][1]), (2.0, 1.0, 2.0));
/// ```
pub fn cholesky_in_place<T: Real, const S: usize>(a: &mut [[T; S]; S], n: usize) -> bool {
    cholesky_rows(a.as_flattened_mut(), S, n).is_ok()
}

/// Solves L L^T x = b in place (`b` becomes x) with L the lower triangle of the leading
/// `n x n` block of `l`, as left by [`cholesky_in_place`].
///
/// # Examples
/// ```
/// let mut a = [[4.0f64, 2.0], [2.0, 5.0]];
/// assert!(mimu_core::linalg::cholesky_in_place(&mut a, 2));
/// let mut b = [6.0, 7.0];
/// mimu_core::linalg::cholesky_solve(&a, 2, &mut b);
/// assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15);
/// ```
pub fn cholesky_solve<T: Real, const S: usize>(l: &[[T; S]; S], n: usize, b: &mut [T]) {
    let n = n.min(S).min(b.len());
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s = s - l[i][k] * b[k];
        }
        b[i] = s / l[i][i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s = s - l[k][i] * b[k];
        }
        b[i] = s / l[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_a_3x3_times_itself_is_identity() {
        let a = [[2.0f64, -1.0, 0.5], [0.3, 4.0, 1.0], [-0.7, 0.2, 3.0]];
        let p = mul(&a, &inverse(&a).unwrap());
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p[i][j] - want).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn cholesky_rejects_indefinite_and_solves_spd() {
        let mut bad = [[1.0f64, 2.0], [2.0, 1.0]];
        assert!(!cholesky_in_place(&mut bad, 2));
        let a = [[4.0f64, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let mut l = a;
        assert!(cholesky_in_place(&mut l, 3));
        let mut x = [1.0, 2.0, 3.0];
        cholesky_solve(&l, 3, &mut x);
        let b = mul_vec(&a, &x);
        for (got, want) in b.iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-14);
        }
        // a leading block of a larger buffer
        let mut big = [[0.0f64; 4]; 4];
        big[0][0] = 9.0;
        assert!(cholesky_in_place(&mut big, 1));
        assert_eq!(big[0][0], 3.0);
        assert!(!cholesky_in_place(&mut big, 5));
    }

    #[test]
    fn cholesky_rows_factors_a_runtime_sized_matrix_and_names_the_failing_pivot() {
        // A = L L^T for a known L (5 x 5, row stride 6: a block of a wider buffer)
        let l: [[f64; 5]; 5] = [
            [2.0, 0.0, 0.0, 0.0, 0.0],
            [0.5, 1.5, 0.0, 0.0, 0.0],
            [-0.3, 0.2, 1.1, 0.0, 0.0],
            [0.1, -0.4, 0.6, 0.9, 0.0],
            [0.7, 0.3, -0.2, 0.5, 1.3],
        ];
        let mut a = [0.0f64; 6 * 5];
        for i in 0..5 {
            for j in 0..5 {
                a[i * 6 + j] = (0..5).map(|k| l[i][k] * l[j][k]).sum();
            }
        }
        cholesky_rows(&mut a, 6, 5).unwrap();
        for i in 0..5 {
            for j in 0..=i {
                assert!((a[i * 6 + j] - l[i][j]).abs() < 1e-14, "({i}, {j})");
            }
        }
        // the same as the fixed-size form, bit for bit
        let mut fixed = [[0.0f64; 5]; 5];
        for i in 0..5 {
            for j in 0..5 {
                fixed[i][j] = (0..5).map(|k| l[i][k] * l[j][k]).sum();
            }
        }
        assert!(cholesky_in_place(&mut fixed, 5));
        for i in 0..5 {
            for j in 0..=i {
                assert_eq!(fixed[i][j].to_bits(), a[i * 6 + j].to_bits());
            }
        }
        // f32, as on the MCU
        let mut b = [9.0f32, 3.0, 3.0, 5.0];
        assert_eq!(cholesky_rows(&mut b, 2, 2), Ok(()));
        assert_eq!((b[0], b[2], b[3]), (3.0, 1.0, 2.0));
        // a correlation of 1.2 between two unit variances is not a covariance
        let mut c = [1.0f64, 1.2, 1.2, 1.0];
        match cholesky_rows(&mut c, 2, 2) {
            Err(CholeskyError::NotPositiveDefinite { pivot: 1, value }) => {
                assert!((value + 0.44).abs() < 1e-12)
            }
            other => panic!("{other:?}"),
        }
        let mut nan = [f64::NAN];
        assert!(matches!(
            cholesky_rows(&mut nan, 1, 1),
            Err(CholeskyError::NotPositiveDefinite { pivot: 0, .. })
        ));
        assert_eq!(
            cholesky_rows(&mut [1.0f64; 3], 2, 2),
            Err(CholeskyError::Shape)
        );
        assert_eq!(
            cholesky_rows(&mut [1.0f64; 4], 1, 2),
            Err(CholeskyError::Shape)
        );
        assert_eq!(cholesky_rows::<f64>(&mut [], 3, 0), Ok(()));
    }

    #[test]
    fn pow_matches_repeated_multiplication() {
        let f = [[1.0f64, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
        let mut r = identity::<f64, 3>();
        for p in 0..12u32 {
            assert_eq!(pow(&f, p), r);
            r = mul(&r, &f);
        }
    }
}
