//! The factors: Cholesky of `P`, `J = L^-T`, and the Givens rotations that keep
//! `J' N = [R; 0]` true as rows `N` of the active set are added and dropped.
//!
//! Storage: `J` is column-major (column `i` at `j[i*n..(i+1)*n]`) because every operation on
//! it works on whole columns: `d = J' n_p` takes one dot product per column, and a rotation
//! mixes two columns. `R` is column-major too (column `k` uses rows `0..=k`).

use crate::linalg::{axpy, dot, hypot, sqrt};

/// Cholesky `P + shift I = L L'` (reading the lower triangle of the row-major `p`), then
/// `L^-1` row-major into `j0` — which is `J = L^-T` column-major. `scratch` (n*n) receives `L`.
///
/// Fails with `(pivot, value)` when a pivot is not positive relative to the largest diagonal.
pub(crate) fn cholesky_inverse(
    n: usize,
    p: &[f64],
    shift: f64,
    scratch: &mut [f64],
    j0: &mut [f64],
    pivot_tolerance: f64,
) -> Result<(), (usize, f64)> {
    let l = &mut scratch[..n * n];
    let max_diag = max_diagonal(n, p);
    let tol = pivot_tolerance * max_diag;
    for i in 0..n {
        for k in 0..=i {
            let (done, row_i) = l.split_at_mut(i * n);
            let li = &row_i[..n];
            let s = if k == i {
                p[i * n + i] + shift - dot(&li[..i], &li[..i])
            } else {
                p[i * n + k] - dot(&li[..k], &done[k * n..k * n + k])
            };
            if k == i {
                // `!(s > tol)` also catches NaN.
                if !(s > tol) || max_diag == 0.0 {
                    return Err((i, s));
                }
                row_i[i] = sqrt(s);
            } else {
                row_i[k] = s / done[k * n + k];
            }
        }
    }
    // Rows of X = L^-1: X[i][k] = (delta_ik - sum_{m<i} L[i][m] X[m][k]) / L[i][i].
    let j0 = &mut j0[..n * n];
    for i in 0..n {
        let (done, rest) = j0.split_at_mut(i * n);
        let xi = &mut rest[..n];
        xi.fill(0.0);
        for m in 0..i {
            let lim = l[i * n + m];
            if lim != 0.0 {
                axpy(-lim, &done[m * n..m * n + m + 1], &mut xi[..m + 1]);
            }
        }
        let inv = 1.0 / l[i * n + i];
        for v in &mut xi[..i] {
            *v *= inv;
        }
        xi[i] = inv;
    }
    Ok(())
}

/// `max_i |P_ii|`: the scale of `P` for pivot and proximal tolerances.
pub(crate) fn max_diagonal(n: usize, p: &[f64]) -> f64 {
    (0..n).fold(0.0f64, |m, i| m.max(p[i * n + i].abs()))
}

/// The rotation `[c s; -s c]` that maps `(a, b)` to `(h, 0)`; `h = hypot(a, b) >= 0`.
#[inline]
pub(crate) fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    let h = hypot(a, b);
    (a / h, b / h, h)
}

/// Columns `i < k` of a column-major matrix with `n` rows:
/// `(col_i, col_k) <- (c col_i + s col_k, c col_k - s col_i)`.
#[inline]
pub(crate) fn rotate_columns(m: &mut [f64], n: usize, i: usize, k: usize, c: f64, s: f64) {
    let (left, right) = m.split_at_mut(k * n);
    let ci = &mut left[i * n..i * n + n];
    let ck = &mut right[..n];
    for (a, b) in ci.iter_mut().zip(ck.iter_mut()) {
        let (x, y) = (*a, *b);
        *a = c * x + s * y;
        *b = c * y - s * x;
    }
}

/// Rotates `d[q..n]` into `d[q]` (zeros below it), applying the same rotations to the
/// columns `q..n` of `J`. These columns span the null space of the active rows, so any
/// rotation among them leaves the state's meaning unchanged; afterwards the primal step
/// direction is `z = d[q] * J[:, q]`, and `d[0..=q]` is the column `R` gains if the row is
/// added. Exact zeros are skipped.
pub(crate) fn rotate_into_first(d: &mut [f64], j: &mut [f64], n: usize, q: usize) {
    for i in (q + 1..n).rev() {
        let b = d[i];
        if b == 0.0 {
            continue;
        }
        let a = d[i - 1];
        let (c, s, h) = givens(a, b);
        d[i - 1] = h;
        d[i] = 0.0;
        rotate_columns(j, n, i - 1, i, c, s);
    }
}

/// Removes column `l` of the `q x q` upper-triangular `R` and restores it to triangular form
/// with rotations of adjacent rows, applying each to the matching columns of `J`.
pub(crate) fn drop_column(r: &mut [f64], j: &mut [f64], n: usize, q: usize, l: usize) {
    // Shift columns l+1..q one to the left; column k (new index) then has a subdiagonal
    // entry at row k+1.
    for k in l..q - 1 {
        let (dst, src) = r.split_at_mut((k + 1) * n);
        dst[k * n..k * n + k + 2].copy_from_slice(&src[..k + 2]);
    }
    for k in l..q - 1 {
        let a = r[k * n + k];
        let b = r[k * n + k + 1];
        if b == 0.0 {
            continue;
        }
        let (c, s, h) = givens(a, b);
        r[k * n + k] = h;
        r[k * n + k + 1] = 0.0;
        // Rows k and k+1 of the remaining columns k+1..q-1.
        for col in k + 1..q - 1 {
            let x = r[col * n + k];
            let y = r[col * n + k + 1];
            r[col * n + k] = c * x + s * y;
            r[col * n + k + 1] = c * y - s * x;
        }
        rotate_columns(j, n, k, k + 1, c, s);
    }
}

/// Solves `R v = w` in place for the leading `q x q` block of the column-major `R`.
pub(crate) fn back_substitute(r: &[f64], n: usize, q: usize, v: &mut [f64]) {
    for k in (0..q).rev() {
        let vk = v[k] / r[k * n + k];
        v[k] = vk;
        if vk != 0.0 {
            axpy(-vk, &r[k * n..k * n + k], &mut v[..k]);
        }
    }
}
