//! What a QP is: problem data as borrowed slices, and the up-front validation.
//!
//! ```text
//! minimize    1/2 x'Px + q'x
//! subject to  A x = b              (me rows)
//!             l <= C x <= u        (mi rows; either side may be infinite)
//!             lb <= x <= ub        (optional; either side may be infinite)
//! ```
//!
//! Matrices are dense and row-major. A bound whose magnitude is [`INFINITY_BOUND`] or more
//! counts as absent (so `f64::INFINITY`, `-f64::INFINITY` and `±1e20` all mean "no bound").

use crate::scalar::{Real, Scalar};
use crate::status::{Field, InputError, InputErrorKind};

/// Bounds with magnitude at or above this value are treated as infinite (as in OSQP and
/// the qp-json format, `docs/qp-json.md`).
pub const INFINITY_BOUND: f64 = 1e20;

/// Tolerance of the symmetry check on `P`, relative to its largest entry `max |P_ij|`: the
/// one rule for the solvers and the qp-json reader (for `f32` data, `1e3 eps` if larger).
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// A QP as borrowed, row-major slices. The runtime-sized front-end takes this directly; the
/// fixed-size front-end builds one from its arrays.
///
/// `me = b.len()`, `mi = l.len()`; `lb` and `ub` are either empty (no bounds) or of length `n`.
///
/// ```
/// use qp_dual::Problem;
/// let p = [2.0, 0.0, 0.0, 2.0];
/// let q = [-2.0, -5.0];
/// let c = [1.0, 1.0];
/// let problem = Problem { n: 2, p: &p, q: &q, c: &c, l: &[f64::NEG_INFINITY], u: &[1.0], ..Problem::EMPTY };
/// assert_eq!(problem.mi(), 1);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a, T = f64> {
    /// Number of variables.
    pub n: usize,
    /// Hessian, `n * n`, row-major, symmetric positive (semi)definite.
    pub p: &'a [T],
    /// Linear cost, `n`.
    pub q: &'a [T],
    /// Equality matrix, `me * n`, row-major.
    pub a: &'a [T],
    /// Equality right-hand side, `me`.
    pub b: &'a [T],
    /// Inequality matrix, `mi * n`, row-major.
    pub c: &'a [T],
    /// Lower sides of the inequality rows, `mi` (`-inf` for none).
    pub l: &'a [T],
    /// Upper sides of the inequality rows, `mi` (`+inf` for none).
    pub u: &'a [T],
    /// Lower bounds on `x`: empty, or `n` (`-inf` for none).
    pub lb: &'a [T],
    /// Upper bounds on `x`: empty, or `n` (`+inf` for none).
    pub ub: &'a [T],
}

impl<T> Problem<'static, T> {
    /// A problem with no variables and no rows, to fill with struct-update syntax.
    pub const EMPTY: Problem<'static, T> = Problem {
        n: 0,
        p: &[],
        q: &[],
        a: &[],
        b: &[],
        c: &[],
        l: &[],
        u: &[],
        lb: &[],
        ub: &[],
    };
}

impl<T: Real> Problem<'_, T> {
    /// Number of equality rows.
    pub fn me(&self) -> usize {
        self.b.len()
    }

    /// Number of two-sided inequality rows.
    pub fn mi(&self) -> usize {
        self.l.len()
    }

    /// Whether the problem has bounds on `x`.
    pub fn has_bounds(&self) -> bool {
        !self.lb.is_empty()
    }

    /// Lower bound of variable `j` (`-inf` when the problem has no bounds).
    #[inline]
    pub(crate) fn lower_bound(&self, j: usize) -> T {
        if self.lb.is_empty() {
            T::NEG_INFINITY
        } else {
            self.lb[j]
        }
    }

    /// Upper bound of variable `j` (`+inf` when the problem has no bounds).
    #[inline]
    pub(crate) fn upper_bound(&self, j: usize) -> T {
        if self.ub.is_empty() {
            T::INFINITY
        } else {
            self.ub[j]
        }
    }

    /// Checks that every array has the length that `n`, `me = b.len()` and `mi = l.len()`
    /// call for (`lb` and `ub` both empty, or both of length `n`).
    pub fn check_lengths(&self) -> Result<(), InputError> {
        let n = self.n;
        let (me, mi) = (self.me(), self.mi());
        check_len(Field::P, self.p.len(), n * n)?;
        check_len(Field::Q, self.q.len(), n)?;
        check_len(Field::A, self.a.len(), me * n)?;
        check_len(Field::C, self.c.len(), mi * n)?;
        check_len(Field::U, self.u.len(), mi)?;
        if !(self.lb.is_empty() && self.ub.is_empty()) {
            check_len(Field::Lb, self.lb.len(), n)?;
            check_len(Field::Ub, self.ub.len(), n)?;
        }
        Ok(())
    }

    /// [`check_lengths`](Self::check_lengths), and the dimensions are exactly `n`, `me`,
    /// `mi` (what a fixed-size problem needs).
    pub fn check_dimensions(&self, n: usize, me: usize, mi: usize) -> Result<(), InputError> {
        check_len(Field::Q, self.n, n)?;
        check_len(Field::B, self.me(), me)?;
        check_len(Field::L, self.mi(), mi)?;
        self.check_lengths()
    }

    /// Checks lengths, finiteness, symmetry of `P` and the order of every pair of bounds.
    /// `check_hessian = false` skips `P` (a warm re-solve that reuses its factorization).
    // Inlined (with its passes), so that the solver's kernel `validate` compiles them for
    // the solve's instruction set (AVX2 took 2 to 2.6 % off the instructions of a solve).
    #[inline(always)]
    pub fn validate(&self, check_hessian: bool) -> Result<(), InputError> {
        let finite = [self.q, self.a, self.b, self.c].into_iter().all(all_finite);
        self.validate_with(check_hessian, hessian_fast_check, finite)
    }

    /// [`validate`](Self::validate) with `fast_check(n, P)` as the one-pass check of `P`
    /// (the kernels' own, a vector at a time): `true` only if `P` is finite and symmetric to
    /// the tolerance of [`check_symmetric`]; `false` sends it to the exact checks.
    /// `finite`: whether `q`, `A`, `b` and `C` were found finite (by the caller's pass over
    /// them, the kernels' own); if not, they are searched for the first entry that is not.
    #[inline(always)]
    pub(crate) fn validate_with(
        &self,
        check_hessian: bool,
        fast_check: impl FnOnce(usize, &[T]) -> bool,
        finite: bool,
    ) -> Result<(), InputError> {
        let n = self.n;
        self.check_lengths()?;
        if check_hessian && !fast_check(n, self.p) {
            check_finite(Field::P, self.p)?;
            check_symmetric(n, self.p)?;
        }
        if !finite {
            check_finite(Field::Q, self.q)?;
            check_finite(Field::A, self.a)?;
            check_finite(Field::B, self.b)?;
            check_finite(Field::C, self.c)?;
        }
        check_sides(Field::L, Field::U, self.l, self.u)?;
        check_sides(Field::Lb, Field::Ub, self.lb, self.ub)?;
        Ok(())
    }
}

/// The one length check: `field` has `got` entries where `expected` are needed.
pub(crate) fn check_len(field: Field, got: usize, expected: usize) -> Result<(), InputError> {
    if got == expected {
        Ok(())
    } else {
        Err(InputError::wrong_length(field, expected, got))
    }
}

/// `Ok` if every entry of `values` is finite, else the error naming the first that is not.
#[inline(always)]
fn check_finite<T: Real>(field: Field, values: &[T]) -> Result<(), InputError> {
    if all_finite(values) {
        return Ok(());
    }
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(InputError {
            field,
            index,
            kind: InputErrorKind::NotFinite,
        }),
    }
}

/// Whether every entry of `values` is finite, in one vectorisable pass.
#[inline(always)]
fn all_finite<T: Real>(values: &[T]) -> bool {
    // `v * 0` is NaN exactly for an infinity or a NaN.
    let mut acc = [T::ZERO; 4];
    let chunks = values.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k] * T::ZERO;
        }
    }
    for &v in tail {
        acc[0] += v * T::ZERO;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) == T::ZERO
}

/// Whether `P` is finite and symmetric to the tolerance of [`check_symmetric`], in one pass
/// that reads every entry once (4 x 4 blocks below the diagonal with their mirror images
/// above it, row by row, so that no load is strided). `false` means "not shown here": the
/// two exact checks then find and name the offending entry.
#[inline(always)]
pub(crate) fn hessian_fast_check<T: Real>(n: usize, p: &[T]) -> bool {
    // The largest entry and the sum of squared differences of mirrored entries: a NaN or
    // an infinity anywhere makes the sum NaN or infinite (the diagonal included, where
    // `a - a` is NaN for them), so the test below fails for it.
    let mut big = [T::ZERO; 4];
    let mut acc = [T::ZERO; 4];
    let mut pair = |a: T, b: T, k: usize| {
        let d = a - b;
        acc[k] += d * d;
        let m = if a.abs() > b.abs() { a.abs() } else { b.abs() };
        big[k] = if m > big[k] { m } else { big[k] };
    };
    if n == 0 {
        // (No rows to chunk; the exact checks pass an empty P.)
        return false;
    }
    // Every row and block taken by slicing and iterators: indexing at computed offsets
    // spent 40 of the 120 instructions a block on bounds checks.
    let p = &p[..n * n];
    let nb = n / 4 * 4;
    for i0 in (0..nb).step_by(4) {
        // Rows i0.. up to their diagonal block, by 4-column chunks (the blocks below the
        // diagonal), and the rows above, 4 at a time, from column i0 (their mirrors).
        let band = &p[i0 * n..(i0 + 4) * n];
        let lower: [_; 4] = core::array::from_fn(|r| band[r * n..][..i0 + 4].chunks_exact(4));
        let [l0, l1, l2, l3] = lower;
        let mirrors = p[..(i0 + 4) * n].chunks_exact(4 * n);
        for (rows4, ((a0, a1), (a2, a3))) in mirrors.zip(l0.zip(l1).zip(l2.zip(l3))) {
            let (u0, rest) = rows4.split_at(n);
            let (u1, rest) = rest.split_at(n);
            let (u2, u3) = rest.split_at(n);
            let upper = [
                &u0[i0..i0 + 4],
                &u1[i0..i0 + 4],
                &u2[i0..i0 + 4],
                &u3[i0..i0 + 4],
            ];
            for (r, low) in [a0, a1, a2, a3].into_iter().enumerate() {
                for c in 0..4 {
                    pair(low[c], upper[c][r], c);
                }
            }
        }
    }
    // The last n mod 4 rows against their columns.
    for (i, row) in p.chunks_exact(n).enumerate().skip(nb) {
        for (j, (&v, above)) in row[..=i].iter().zip(p.chunks_exact(n)).enumerate() {
            pair(v, above[i], j % 4);
        }
    }
    let scale = big[0].max(big[1]).max(big[2].max(big[3]));
    let sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    symmetric_enough(scale, sum)
}

/// The verdict of a one-pass check of `P`: `scale` its largest entry, `sum` the sum of
/// squared differences of mirrored entries (NaN or infinite for a NaN or an infinity).
#[inline(always)]
pub(crate) fn symmetric_enough<T: Real>(scale: T, sum: T) -> bool {
    let tol = symmetry_tolerance(scale);
    // Only while tol^2 neither underflows nor overflows: else the squares can hide a
    // difference (1e-300 squares to 0, 1e300 to inf = tol^2).
    let tol2 = tol * tol;
    scale.is_finite() && tol2.is_finite() && tol2 >= T::MIN_POSITIVE && sum <= tol2
}

/// The largest difference allowed between `P_ij` and `P_ji`, for a largest entry `scale`.
fn symmetry_tolerance<T: Real>(scale: T) -> T {
    T::from_f64(SYMMETRY_TOLERANCE).max(T::from_f64(1e3) * T::EPSILON) * scale
}

fn check_symmetric<T: Real>(n: usize, p: &[T]) -> Result<(), InputError> {
    // Relative to the largest entry; one branch-free pass, then a search only if something
    // is off. `p` is finite here, so a plain comparison is a max (four of them at a time:
    // one running max would wait on every comparison).
    let mut big = [T::ZERO; 4];
    let chunks = p.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            let a = c[k].abs();
            big[k] = if a > big[k] { a } else { big[k] };
        }
    }
    for &v in rest {
        big[0] = big[0].max(v.abs());
    }
    let scale = big[0].max(big[1]).max(big[2].max(big[3]));
    let tol = symmetry_tolerance(scale);
    // Fast path: the sum of squared differences bounds the largest one.
    // Four independent sums: one running sum would wait on every add's latency.
    let mut acc = [T::ZERO; 4];
    for i in 0..n {
        let row = &p[i * n..i * n + i];
        let mut j = 0;
        while j + 4 <= i {
            for k in 0..4 {
                let d = row[j + k] - p[(j + k) * n + i];
                acc[k] += d * d;
            }
            j += 4;
        }
        for j in j..i {
            let d = row[j] - p[j * n + i];
            acc[0] += d * d;
        }
    }
    let sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    // Only while tol^2 neither underflows nor overflows: else the squares can hide a
    // difference (1e-300 squares to 0, 1e300 to inf = tol^2).
    let tol2 = tol * tol;
    if tol2.is_finite() && tol2 >= T::MIN_POSITIVE && sum <= tol2 {
        return Ok(());
    }
    for i in 0..n {
        for j in 0..i {
            if (p[i * n + j] - p[j * n + i]).abs() > tol {
                return Err(InputError {
                    field: Field::P,
                    index: i * n + j,
                    kind: InputErrorKind::NotSymmetric,
                });
            }
        }
    }
    Ok(())
}

/// `lower[i] <= upper[i]`, no NaN, no `+inf` lower side, no `-inf` upper side.
#[inline(always)]
fn check_sides<T: Real>(
    lower_field: Field,
    upper_field: Field,
    lower: &[T],
    upper: &[T],
) -> Result<(), InputError> {
    // One branch-free pass first (a pair is fine exactly when all three comparisons hold,
    // each false for a NaN), then a search only if something is off: the search's five
    // tests a pair were 2 % of a 12-variable solve's instructions.
    let fine = |all: bool, (&lo, &hi): (&T, &T)| all & has_upper(lo) & has_lower(hi) & (lo <= hi);
    if lower.iter().zip(upper).fold(true, fine) {
        return Ok(());
    }
    for (i, (&lo, &hi)) in lower.iter().zip(upper).enumerate() {
        let err = |field, kind| {
            Err(InputError {
                field,
                index: i,
                kind,
            })
        };
        if lo.is_nan() {
            return err(lower_field, InputErrorKind::NotFinite);
        }
        if hi.is_nan() {
            return err(upper_field, InputErrorKind::NotFinite);
        }
        if !has_upper(lo) {
            return err(lower_field, InputErrorKind::InfiniteWrongSide);
        }
        if !has_lower(hi) {
            return err(upper_field, InputErrorKind::InfiniteWrongSide);
        }
        if lo > hi {
            return err(lower_field, InputErrorKind::LowerAboveUpper);
        }
    }
    Ok(())
}

/// Whether `v` is a finite lower side (above `-INFINITY_BOUND`).
#[inline]
pub(crate) fn has_lower<T: Scalar>(v: T) -> bool {
    v > -T::from_f64(INFINITY_BOUND)
}

/// Whether `v` is a finite upper side (below `INFINITY_BOUND`).
#[inline]
pub(crate) fn has_upper<T: Scalar>(v: T) -> bool {
    v < T::from_f64(INFINITY_BOUND)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// A symmetric `n x n` matrix with entries of both signs and several magnitudes.
    fn symmetric(n: usize) -> Vec<f64> {
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                let v = ((i * 7 + j * 3) % 11) as f64 - 5.0 + 0.25 * j as f64;
                p[i * n + j] = v;
                p[j * n + i] = v;
            }
        }
        p
    }

    /// The one-pass check agrees with the exact ones on every size around the 4 x 4
    /// blocks: a symmetric matrix passes, and one entry off by 1e-6 of the largest, a NaN
    /// or an infinity at any position fails.
    #[test]
    fn the_one_pass_hessian_check_sees_every_entry() {
        for n in 1..=13 {
            let p = symmetric(n);
            assert!(hessian_fast_check(n, &p), "n = {n}");
            assert!(check_symmetric(n, &p).is_ok());
            let big = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..n * n {
                let (i, j) = (k / n, k % n);
                for bad in [f64::NAN, f64::INFINITY, p[k] + 1e-6 * big] {
                    if i == j && bad.is_finite() {
                        continue; // a changed diagonal entry is still symmetric
                    }
                    let mut q = p.clone();
                    q[k] = bad;
                    assert!(
                        !hessian_fast_check(n, &q),
                        "n = {n}, entry ({i}, {j}) = {bad}"
                    );
                    let exact = check_finite(Field::P, &q).and_then(|_| check_symmetric(n, &q));
                    assert!(exact.is_err(), "n = {n}, entry ({i}, {j}) = {bad}");
                }
            }
        }
    }
}
