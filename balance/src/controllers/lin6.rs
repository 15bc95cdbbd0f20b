//! Small dense kernels on 6-row matrices for the structured formulations: Gaussian
//! elimination with partial pivoting, Cholesky and its triangular solves, `A^T B`.
//!
//! nalgebra's decompositions are general (and clone their input); these work in place on
//! column-major arrays with constant trip counts, which the structured controllers call a
//! dozen times per step.

use nalgebra::{ArrayStorage, Matrix6, SMatrix, Vector6};

/// `A B` (fully unrolled: nalgebra's generic product goes through its gemm loop).
#[inline]
pub(crate) fn mul6(a: &Matrix6<f64>, b: &Matrix6<f64>) -> Matrix6<f64> {
    let (a, b) = (a.as_slice(), b.as_slice());
    let mut out = [[0.0f64; 6]; 6];
    for (j, col) in out.iter_mut().enumerate() {
        for k in 0..6 {
            let s = b[6 * j + k];
            for i in 0..6 {
                col[i] += a[6 * k + i] * s;
            }
        }
    }
    Matrix6::from_data(ArrayStorage(out))
}

/// `A^T B`.
#[inline]
pub(crate) fn tmul6(a: &Matrix6<f64>, b: &Matrix6<f64>) -> Matrix6<f64> {
    let (a, b) = (a.as_slice(), b.as_slice());
    let mut out = [[0.0f64; 6]; 6];
    for (j, col) in out.iter_mut().enumerate() {
        for (i, o) in col.iter_mut().enumerate() {
            let mut s = 0.0;
            for k in 0..6 {
                s += a[6 * i + k] * b[6 * j + k];
            }
            *o = s;
        }
    }
    Matrix6::from_data(ArrayStorage(out))
}

/// `A^T A` (symmetric: the lower triangle computed, then mirrored).
#[inline]
pub(crate) fn ata6(a: &Matrix6<f64>) -> Matrix6<f64> {
    let a = a.as_slice();
    let mut out = [[0.0f64; 6]; 6];
    for j in 0..6 {
        for i in j..6 {
            let mut s = 0.0;
            for k in 0..6 {
                s += a[6 * i + k] * a[6 * j + k];
            }
            out[j][i] = s;
            out[i][j] = s;
        }
    }
    Matrix6::from_data(ArrayStorage(out))
}

/// `A x`.
#[inline]
pub(crate) fn mulv6(a: &Matrix6<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let a = a.as_slice();
    let mut out = [0.0f64; 6];
    for k in 0..6 {
        let s = x[k];
        for i in 0..6 {
            out[i] += a[6 * k + i] * s;
        }
    }
    Vector6::from_data(ArrayStorage([out]))
}

/// `A^T x`.
#[inline]
pub(crate) fn tmulv6(a: &Matrix6<f64>, x: &Vector6<f64>) -> Vector6<f64> {
    let a = a.as_slice();
    let mut out = [0.0f64; 6];
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for k in 0..6 {
            s += a[6 * i + k] * x[k];
        }
        *o = s;
    }
    Vector6::from_data(ArrayStorage([out]))
}

/// Solves `A X = B` by Gaussian elimination with partial pivoting. `None` if a pivot is
/// zero or not finite.
pub(crate) fn solve6<const R: usize>(
    a: &Matrix6<f64>,
    b: &SMatrix<f64, 6, R>,
) -> Option<SMatrix<f64, 6, R>> {
    // Rows of [A | B], row-major.
    let mut m = [[0.0f64; 6]; 6];
    let mut r = [[0.0f64; R]; 6];
    let (a, bs) = (a.as_slice(), b.as_slice());
    for i in 0..6 {
        for j in 0..6 {
            m[i][j] = a[6 * j + i];
        }
        for j in 0..R {
            r[i][j] = bs[6 * j + i];
        }
    }
    for p in 0..6 {
        let mut best = p;
        for i in p + 1..6 {
            if m[i][p].abs() > m[best][p].abs() {
                best = i;
            }
        }
        m.swap(p, best);
        r.swap(p, best);
        let d = m[p][p];
        if !(d.abs() > 0.0) || !d.is_finite() {
            return None;
        }
        let inv = 1.0 / d;
        let (top, bottom) = m.split_at_mut(p + 1);
        let (rtop, rbottom) = r.split_at_mut(p + 1);
        let (mp, rp) = (&top[p], &rtop[p]);
        for (mi, ri) in bottom.iter_mut().zip(rbottom.iter_mut()) {
            let f = mi[p] * inv;
            // All six columns (constant trip count, unrolled): those left of `p` are not
            // read again, and column `p` only by nothing below.
            for j in 0..6 {
                mi[j] -= f * mp[j];
            }
            for j in 0..R {
                ri[j] -= f * rp[j];
            }
        }
    }
    // Back substitution with constant trip counts: the strictly upper part of U (zeros
    // elsewhere) against x, whose entries not yet computed are still zero.
    let mut inv = [0.0f64; 6];
    for i in 0..6 {
        inv[i] = 1.0 / m[i][i];
        for k in 0..=i {
            m[i][k] = 0.0;
        }
    }
    let mut x = SMatrix::<f64, 6, R>::zeros();
    let xs = x.as_mut_slice();
    for j in 0..R {
        let col = &mut xs[6 * j..6 * j + 6];
        for i in (0..6).rev() {
            let mut s = r[i][j];
            for k in 0..6 {
                s -= m[i][k] * col[k];
            }
            col[i] = s * inv[i];
        }
    }
    Some(x)
}

/// The lower Cholesky factor `L` of a symmetric positive definite `M = L L^T` (its lower
/// triangle is read). `None` if `M` is not positive definite.
pub(crate) fn cholesky6(m: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    let mut l = *m;
    let s = l.as_mut_slice(); // (i, j) at 6 j + i
    for k in 0..6 {
        let mut d = s[6 * k + k];
        for p in 0..k {
            d -= s[6 * p + k] * s[6 * p + k];
        }
        if !(d > 0.0) {
            return None;
        }
        let d = d.sqrt();
        s[6 * k + k] = d;
        let inv = 1.0 / d;
        for i in k + 1..6 {
            let mut v = s[6 * k + i];
            for p in 0..k {
                v -= s[6 * p + i] * s[6 * p + k];
            }
            s[6 * k + i] = v * inv;
        }
        for i in 0..k {
            s[6 * k + i] = 0.0;
        }
    }
    Some(l)
}

/// `1 / L_ii` (six independent divisions, off the substitutions' dependency chains).
#[inline]
fn inverse_diagonal(ls: &[f64]) -> [f64; 6] {
    let mut inv = [0.0; 6];
    for (i, v) in inv.iter_mut().enumerate() {
        *v = 1.0 / ls[7 * i];
    }
    inv
}

/// `L^-1 B` for a lower-triangular `L`.
pub(crate) fn forward6<const R: usize>(
    l: &Matrix6<f64>,
    b: &SMatrix<f64, 6, R>,
) -> SMatrix<f64, 6, R> {
    let mut x = *b;
    let (ls, xs) = (l.as_slice(), x.as_mut_slice());
    let inv = inverse_diagonal(ls);
    for j in 0..R {
        let col = &mut xs[6 * j..6 * j + 6];
        for i in 0..6 {
            let mut s = col[i];
            for k in 0..i {
                s -= ls[6 * k + i] * col[k];
            }
            col[i] = s * inv[i];
        }
    }
    x
}

/// `L^-T B` for a lower-triangular `L`.
pub(crate) fn backward6<const R: usize>(
    l: &Matrix6<f64>,
    b: &SMatrix<f64, 6, R>,
) -> SMatrix<f64, 6, R> {
    let mut x = *b;
    let (ls, xs) = (l.as_slice(), x.as_mut_slice());
    let inv = inverse_diagonal(ls);
    for j in 0..R {
        let col = &mut xs[6 * j..6 * j + 6];
        for i in (0..6).rev() {
            let mut s = col[i];
            for k in i + 1..6 {
                s -= ls[6 * i + k] * col[k];
            }
            col[i] = s * inv[i];
        }
    }
    x
}

/// `M^-1 b` from the Cholesky factor `L` of `M`.
pub(crate) fn chol_solve6<const R: usize>(
    l: &Matrix6<f64>,
    b: &SMatrix<f64, 6, R>,
) -> SMatrix<f64, 6, R> {
    backward6(l, &forward6(l, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6x2, Vector6};

    fn test_matrix() -> Matrix6<f64> {
        Matrix6::from_fn(|i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 0.5 } else { 0.0 }
        })
    }

    #[test]
    fn products_match_nalgebra() {
        let a = test_matrix();
        let b = a.map(|x| x * 0.3 + 1.0);
        let v = Vector6::from_fn(|i, _| i as f64 - 2.0);
        assert!((mul6(&a, &b) - a * b).amax() < 1e-12);
        assert!((tmul6(&a, &b) - a.transpose() * b).amax() < 1e-12);
        assert!((ata6(&a) - a.transpose() * a).amax() < 1e-12);
        assert!((mulv6(&a, &v) - a * v).amax() < 1e-12);
        assert!((tmulv6(&a, &v) - a.transpose() * v).amax() < 1e-12);
    }

    #[test]
    fn elimination_solves_and_pivots() {
        let a = test_matrix();
        let b = Matrix6x2::from_fn(|i, j| (i + 2 * j) as f64 - 3.0);
        let x = solve6(&a, &b).unwrap();
        assert!((a * x - b).amax() < 1e-10);
        // A zero leading entry needs the pivot.
        let mut p = Matrix6::identity();
        p.swap_rows(0, 1);
        let x = solve6(&p, &b).unwrap();
        assert!((p * x - b).amax() < 1e-15);
        assert!(solve6(&Matrix6::zeros(), &b).is_none());
    }

    #[test]
    fn cholesky_and_triangular_solves() {
        let a = test_matrix();
        let m = a * a.transpose() + Matrix6::identity();
        let l = cholesky6(&m).unwrap();
        assert!((l * l.transpose() - m).amax() < 1e-10);
        let b = Vector6::from_fn(|i, _| i as f64 - 2.5);
        assert!((m * chol_solve6(&l, &b) - b).amax() < 1e-10);
        assert!((l * forward6(&l, &b) - b).amax() < 1e-12);
        assert!((l.transpose() * backward6(&l, &b) - b).amax() < 1e-12);
        assert!(cholesky6(&(-m)).is_none());
    }
}
