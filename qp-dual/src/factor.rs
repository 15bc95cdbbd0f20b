//! The factors: Cholesky of `P`, `J = L^-T`, and the Givens rotations that keep
//! `J' N = [R; 0]` true as rows `N` of the active set are added and dropped.
//!
//! Storage: `J` is column-major (column `i` at `j[i*n..(i+1)*n]`) because every operation on
//! it works on whole columns: `d = J' n_p` takes one dot product per column, and a rotation
//! mixes two columns. `R` is column-major too (column `k` uses rows `0..=k`).

use crate::linalg::{axpy, dot, hypot, sqrt, Dim};

/// Cholesky `P + shift I = U'U` (reading the upper triangle of the row-major `p`) into the
/// row-major upper triangle of `u`, **with the diagonal stored as its reciprocals** `1/U_ii`
/// (the solves then multiply instead of dividing on their dependency chain); below the
/// diagonal `u` holds scratch.
///
/// Fails with `(pivot, value)` when a pivot is not positive relative to the largest diagonal.
pub(crate) fn cholesky(
    dim: impl Dim,
    p: &[f64],
    shift: f64,
    u: &mut [f64],
    pivot_tolerance: f64,
) -> Result<(), (usize, f64)> {
    let n = dim.get();
    let p = &p[..n * n];
    let max_diag = max_diagonal(dim, p);
    let tol = pivot_tolerance * max_diag;
    // Right-looking: every update is a contiguous row operation on the upper triangle; the
    // part below the diagonal keeps P's entries and is never read.
    let u = &mut u[..n * n];
    u.copy_from_slice(p);
    for k in 0..n {
        let (top, rest) = u.split_at_mut((k + 1) * n);
        let row_k = &mut top[k * n..k * n + n];
        let pivot = row_k[k] + shift;
        // `!(pivot > tol)` also catches NaN.
        if !(pivot > tol) || max_diag == 0.0 {
            return Err((k, pivot));
        }
        let d = sqrt(pivot);
        let inv = 1.0 / d;
        for v in &mut row_k[k + 1..] {
            *v *= inv;
        }
        row_k[k] = inv;
        let row_k = &*row_k;
        for (i, row_i) in rest.chunks_exact_mut(n).enumerate() {
            let i = k + 1 + i;
            let f = row_k[i];
            if f != 0.0 {
                axpy(-f, &row_k[i..], &mut row_i[i..]);
            }
        }
    }
    Ok(())
}

/// `J0 = U^-1` stored column-major, i.e. the rows of `X = L^-1` (`L = U'`) row-major:
/// `X[i] = (e_i - sum_{m<i} U[m][i] X[m]) / U[i][i]`. `J0 J0' = P^-1`.
pub(crate) fn invert_factor(dim: impl Dim, u: &[f64], j0: &mut [f64]) {
    let n = dim.get();
    let j0 = &mut j0[..n * n];
    for i in 0..n {
        let (done, rest) = j0.split_at_mut(i * n);
        let xi = &mut rest[..n];
        xi.fill(0.0);
        // X is lower triangular: row m is zero past m.
        for m in 0..i {
            let f = u[m * n + i];
            if f != 0.0 {
                axpy(-f, &done[m * n..m * n + m + 1], &mut xi[..m + 1]);
            }
        }
        let inv = u[i * n + i];
        for v in &mut xi[..i] {
            *v *= inv;
        }
        xi[i] = inv;
    }
}

/// `v <- U^-T v` (forward substitution with `L = U'`, by rows of `U`). `J0' a` for a row `a`.
pub(crate) fn forward_solve(dim: impl Dim, u: &[f64], v: &mut [f64]) {
    let n = dim.get();
    for m in 0..n {
        let row = &u[m * n..m * n + n];
        let vm = v[m] * row[m];
        v[m] = vm;
        if vm != 0.0 {
            axpy(-vm, &row[m + 1..], &mut v[m + 1..n]);
        }
    }
}

/// `v <- U^-1 v` (back substitution by rows of `U`). `J0 v`.
pub(crate) fn backward_solve(dim: impl Dim, u: &[f64], v: &mut [f64]) {
    let n = dim.get();
    for i in (0..n).rev() {
        let row = &u[i * n..i * n + n];
        let s = v[i] - dot(&row[i + 1..], &v[i + 1..n]);
        v[i] = s * row[i];
    }
}

/// `max_i |P_ii|`: the scale of `P` for pivot and proximal tolerances.
pub(crate) fn max_diagonal(dim: impl Dim, p: &[f64]) -> f64 {
    let n = dim.get();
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
#[inline(always)]
pub(crate) fn rotate_columns(dim: impl Dim, m: &mut [f64], i: usize, k: usize, c: f64, s: f64) {
    let n = dim.get();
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
pub(crate) fn rotate_into_first(dim: impl Dim, d: &mut [f64], j: &mut [f64], q: usize) {
    let n = dim.get();
    for i in (q + 1..n).rev() {
        let b = d[i];
        if b == 0.0 {
            continue;
        }
        let a = d[i - 1];
        let (c, s, h) = givens(a, b);
        d[i - 1] = h;
        d[i] = 0.0;
        rotate_columns(dim, j, i - 1, i, c, s);
    }
}

/// Householder reflector `H = I - tau v v'` (with `v[0] = 1`) mapping `x` to
/// `(beta, 0, ..., 0)`, `|beta| = norm = |x|`: `x[0]` becomes `beta`, `x[1..]` becomes
/// `v[1..]`. Returns `tau`. The sign of `beta` is opposite to `x[0]` (no cancellation).
pub(crate) fn make_reflector(x: &mut [f64], norm: f64) -> f64 {
    let alpha = x[0];
    let beta = if alpha >= 0.0 { -norm } else { norm };
    let tau = (beta - alpha) / beta;
    let scale = 1.0 / (alpha - beta);
    for v in &mut x[1..] {
        *v *= scale;
    }
    x[0] = beta;
    tau
}

/// Applies reflector `k` (vector below the diagonal of `col_k`, i.e. `v = (1, col_k[k+1..])`
/// acting on rows `k..n`) to `y`.
#[inline]
pub(crate) fn apply_reflector(col_k: &[f64], tau: f64, k: usize, y: &mut [f64]) {
    let n = col_k.len();
    let v = &col_k[k + 1..n];
    let (head, tail) = y[k..n].split_at_mut(1);
    let s = tau * (head[0] + dot(v, tail));
    head[0] -= s;
    axpy(-s, v, tail);
}

/// Removes column `l` of the `q x q` upper-triangular `R` and restores it to triangular form
/// with rotations of adjacent rows, applying each to the matching columns of `J`.
pub(crate) fn drop_column(dim: impl Dim, r: &mut [f64], j: &mut [f64], q: usize, l: usize) {
    let n = dim.get();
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
        rotate_columns(dim, j, k, k + 1, c, s);
    }
}

/// Solves `R v = w` in place for the leading `q x q` block of the column-major `R`.
pub(crate) fn back_substitute(dim: impl Dim, r: &[f64], q: usize, v: &mut [f64]) {
    let n = dim.get();
    for k in (0..q).rev() {
        let vk = v[k] / r[k * n + k];
        v[k] = vk;
        if vk != 0.0 {
            axpy(-vk, &r[k * n..k * n + k], &mut v[..k]);
        }
    }
}
