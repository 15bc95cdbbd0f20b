//! The dense kernels of the solver, each written once over an instruction set `S` and a
//! scalar `T` ([`Lanes`]), and called through [`Kernels`], which runs it on the instruction
//! set chosen for the solve (portable, AVX2 + FMA, AVX-512; see `simd.rs`).
//!
//! The kernels are coarse (a whole factorization, a triangular solve, a product with a
//! matrix) so that one dispatch pays for `O(n^2)` work. Inside them:
//! - inner loops run over contiguous memory, a vector of lanes at a time, with the tail
//!   as one partial (masked) vector;
//! - independent rows or columns are processed two or four at a time, so that their sums
//!   proceed in parallel rather than waiting on one add chain (Rust never reassociates a
//!   floating-point sum, so one accumulator would serialise on the add latency);
//! - exact zeros are skipped where they are structural (a block-diagonal `P`, rows with
//!   leading zeros).
//!
//! Storage conventions: `P` and `U` (`P = U'U`) row-major with stride `n`, `U`'s diagonal
//! stored as its reciprocals and `L = U'` in the strict lower triangle (so that both the
//! rows of `U` and its columns are contiguous); `R` and the Householder vectors column-major with stride `n`
//! (column `k` holds `R[0..=k, k]`, and for the equality columns the reflector below the
//! diagonal); the reduced factor `J` column-major with stride `nr`.

use crate::problem::Problem;
use crate::scalar::{Real, Scalar};
use crate::simd::{dispatch, Isa, Kernel, Lanes, SimdLevel};
use crate::status::InputError;

/// The kernels bound to the instruction set of one solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Kernels {
    isa: Isa,
}

impl Kernels {
    /// The kernels for `level` and a problem of `n` variables in `T`: under
    /// [`SimdLevel::Auto`], AVX-512 only for rows longer than three of its vectors.
    pub(crate) fn for_problem<T>(level: SimdLevel, n: usize) -> Self {
        Kernels {
            isa: Isa::select_for(level, n.saturating_mul(core::mem::size_of::<T>())),
        }
    }
}

/// What [`Kernels::dual_residual`] returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DualResidual<T> {
    /// `x'(P x / 2 + q)` (0 without `x`).
    pub objective: T,
    /// `max |res_i|` and `max abs_i` (0 without `rows`).
    pub residual: T,
    pub scale: T,
    /// Whether every `res_i`, every `abs_i`, is finite (true without `rows`).
    pub residual_finite: bool,
    pub scale_finite: bool,
    /// Whether `x` and the multipliers are all finite (true without `x`).
    pub answer_finite: bool,
}

impl<T: Scalar> DualResidual<T> {
    /// The sums of no terms.
    fn nothing() -> Self {
        DualResidual {
            objective: T::ZERO,
            residual: T::ZERO,
            scale: T::ZERO,
            residual_finite: true,
            scale_finite: true,
            answer_finite: true,
        }
    }
}

/// Declares kernels: for each, an argument struct implementing [`Kernel`] (its `run` calls
/// the generic body in [`imp`]), and a method of [`Kernels`] that dispatches it.
macro_rules! kernels {
    ($(
        $(#[$doc:meta])*
        fn $name:ident<$lt:lifetime>($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty;
    )*) => {
        /// The argument structs of the kernels, one per kernel.
        #[allow(non_camel_case_types)]
        mod call {
            use super::*;
            $(
                // (The kernel's attributes on its struct too, so that a `cfg` removes both.)
                $(#[$doc])*
                pub(super) struct $name<$lt, T> {
                    $(pub(super) $arg: $ty,)*
                }

                $(#[$doc])*
                impl<$lt, T: Real> Kernel for $name<$lt, T> {
                    type Scalar = T;
                    type Output = $ret;
                    #[inline(always)]
                    #[allow(clippy::unused_unit)]
                    fn run<S: Copy>(self, s: S) -> $ret
                    where
                        T: Lanes<S>,
                    {
                        imp::$name::<S, T>(s, $(self.$arg),*)
                    }
                }
            )*
        }

        impl Kernels {
            $(
                $(#[$doc])*
                #[inline(always)]
                #[allow(clippy::too_many_arguments, clippy::unused_unit)]
                pub(crate) fn $name<$lt, T: Real>(self, $($arg: $ty),*) -> $ret {
                    dispatch(self.isa, call::$name { $($arg),* })
                }
            )*
        }
    };
}

kernels! {
    /// `x . y`.
    fn dot<'a>(x: &'a [T], y: &'a [T]) -> T;
    /// The Euclidean norm, without overflow or harmful underflow.
    fn norm2<'a>(x: &'a [T]) -> T;
    /// `y += alpha x`.
    fn axpy<'a>(alpha: T, x: &'a [T], y: &'a mut [T]) -> ();
    /// Whether every entry is finite. (The solver calls it inside other kernels; this
    /// entry point is for the agreement tests.)
    #[cfg(test)]
    fn all_finite<'a>(x: &'a [T]) -> bool;
    /// `max |x_i|` (0 for an empty slice).
    fn max_abs<'a>(x: &'a [T]) -> T;
    /// `out[i] = norm2(row i)` of the `rows x n` row-major `m`.
    fn row_norms<'a>(m: &'a [T], n: usize, rows: usize, out: &'a mut [T]) -> ();
    /// `out[i] = (row i) . x` for the `rows x n` row-major `m` (`n = x.len()`).
    fn gemv<'a>(m: &'a [T], n: usize, rows: usize, x: &'a [T], out: &'a mut [T]) -> ();
    /// The final check's dual residual `res = P x + q + A'y_eq + C'y_ineq + y_bounds`, with
    /// `abs` the same sum of its terms' absolute values, and the objective `x'(P x / 2 + q)`
    /// made from `P x` on the way; only the maxima leave the kernel ([`DualResidual`]), with
    /// whether `x` and the multipliers are finite.
    /// Without `x` (a certificate's check) `P x + q` is left out; without `rows`, all that
    /// follows it (the objective alone). Every product is a sum of weighted rows (`P` is
    /// symmetric, so `P x` is its rows weighted by `x`); a zero weight skips its row. `res`
    /// and `abs` (`n` each) hold the sums when they do not fit in registers.
    fn dual_residual<'a>(
        prob: &'a Problem<'a, T>,
        x: Option<&'a [T]>,
        y_eq: &'a [T],
        y_ineq: &'a [T],
        y_bounds: Option<&'a [T]>,
        rows: bool,
        res: &'a mut [T],
        abs: &'a mut [T],
    ) -> DualResidual<T>;
    /// `out[0..len] = sum_c v[c] (column c)` of the column-major `m` with stride `len`
    /// (`v.len()` columns).
    fn combine_columns<'a>(m: &'a [T], len: usize, v: &'a [T], out: &'a mut [T]) -> ();
    /// Cholesky `P + shift I = U'U` into `u` (see the module docs; `L = U'` is also stored,
    /// in the lower triangle); `Err((pivot, value))` when a pivot is not above
    /// `tolerance * max |P_ii|`.
    fn cholesky<'a>(
        p: &'a [T],
        n: usize,
        shift: T,
        u: &'a mut [T],
        tolerance: T,
    ) -> Result<(), (usize, T)>;
    /// [`Problem::validate`](crate::Problem::validate), compiled for the solve's
    /// instruction set (its passes over `P` and the rows are a tenth of a small solve).
    fn validate<'a>(prob: &'a Problem<'a, T>, check_hessian: bool) -> Result<(), InputError>;
    /// `v <- U^-T v`; `v[..start]` must be zero (it stays zero, and is skipped).
    fn forward_solve<'a>(u: &'a [T], n: usize, v: &'a mut [T], start: usize) -> ();
    /// `v <- U^-1 v`.
    fn backward_solve<'a>(u: &'a [T], n: usize, v: &'a mut [T]) -> ();
    /// The equality phase's factorization: `B = U^-T A'` and its Householder QR, row by row
    /// with the rows that depend on the ones before them (part outside their span below
    /// `dependency` of their length) skipped. Writes `R` and the reflectors into `r` and
    /// `tau`, marks each row of `a` in `accepted` (true: a column of `R`), and returns their
    /// number. `scratch` (`n * n`), `norms` and `tails` (`n` each) are workspace.
    fn equality_qr<'a>(
        u: &'a [T],
        n: usize,
        a: &'a [T],
        r: &'a mut [T],
        tau: &'a mut [T],
        accepted: &'a mut [bool],
        dependency: T,
        scratch: &'a mut [T],
        norms: &'a mut [T],
        tails: &'a mut [T],
    ) -> usize;
    /// The equality phase by the normal equations, for `1 <= me <= n` rows `a` (`me =
    /// b.len()`): `B = U^-T A'` into `scratch` (rows padded as [`Kernels::equality_qr`] lays
    /// them out; [`Kernels::b_to_columns`] takes it from there), `S = B'B` and its Cholesky factor into `gram` (stride
    /// `me`), then `lambda = S^-1 (b + B'g)` and `x = U^-1 (B lambda - g)` with `g = U^-T q`:
    /// the minimiser on the equalities and their multipliers (`Px + q = A'lambda`,
    /// `Ax = b`). Returns false, with `x` and `lambda` meaningless, when a pivot of `S`
    /// keeps no more than `tolerance` of its diagonal entry (a row nearly dependent on the
    /// rows before it, or entries near underflow). `tmp` and `diag` (`n` each) are
    /// workspace.
    fn equality_normal<'a>(
        u: &'a [T],
        n: usize,
        a: &'a [T],
        b: &'a [T],
        q: &'a [T],
        tolerance: T,
        scratch: &'a mut [T],
        gram: &'a mut [T],
        lambda: &'a mut [T],
        x: &'a mut [T],
        tmp: &'a mut [T],
        diag: &'a mut [T],
    ) -> bool;
    /// `v <- Q' v` for the first `count` reflectors (`H_{count-1} ... H_0 v`), the rows of
    /// `y` (stride `n`; row `k` is `(0, .., 0, 1, w_k)`: `Work::build_reflectors`).
    fn apply_reflectors<'a>(y: &'a [T], n: usize, tau: &'a [T], count: usize, v: &'a mut [T]) -> ();
    /// `v <- Q v` for the first `count` reflectors (`H_0 ... H_{count-1} v`).
    fn apply_reflectors_back<'a>(
        y: &'a [T],
        n: usize,
        tau: &'a [T],
        count: usize,
        v: &'a mut [T],
    ) -> ();
    /// Rotates `d[first..]` into `d[first]` (zeros after it) with Givens rotations, applying
    /// each to the same pair of columns of the column-major `j` (stride `d.len()`).
    fn rotate_into_first<'a>(d: &'a mut [T], j: &'a mut [T], first: usize) -> ();
    /// Removes column `k` of the `q x q` upper-triangular `R` (stride `n`) and restores it
    /// with rotations of adjacent rows, applying each to columns `k - offset` and
    /// `k + 1 - offset` of `j` (stride `nr`).
    fn drop_column<'a>(
        r: &'a mut [T],
        n: usize,
        q: usize,
        k: usize,
        j: &'a mut [T],
        nr: usize,
        offset: usize,
    ) -> ();
    /// `v[..q] <- R^-1 v[..q]` for the leading `q x q` block of `R` (stride `n`); with
    /// `inv`, the reciprocals of its diagonal, multiplied by instead of dividing by it.
    fn back_substitute<'a>(r: &'a [T], n: usize, q: usize, inv: Option<&'a [T]>, v: &'a mut [T]) -> ();
    /// `v[..q] <- R^-T v[..q]` for the leading `q x q` block of `R` (stride `n`); `inv` as
    /// for [`Kernels::back_substitute`].
    fn forward_substitute<'a>(r: &'a [T], n: usize, q: usize, inv: Option<&'a [T]>, v: &'a mut [T]) -> ();
    /// `m = U^-T n` into `m[..n]` for the normal `n = sign row`, or `sign e_start` without
    /// `row` (a bound: the forward solve then starts at `start`).
    fn u_space_normal<'a>(
        u: &'a [T],
        n: usize,
        row: Option<&'a [T]>,
        sign: T,
        start: usize,
        m: &'a mut [T],
    ) -> ();
    /// The range space's step direction for a new row in one dispatch (it was seven):
    /// [`Kernels::u_space_normal`] into `m_p`, then `d[..q] = R^-T M' m_p`,
    /// `dual_step[..q] = R^-1 d[..q]` (`inv` as for [`Kernels::back_substitute`]) and,
    /// while `q < n`, the part of `m_p` outside the active span, `v`, and the primal step
    /// direction `z = U^-1 v` into `z`. With `basis`, `rows` (stride `n`) are the `q`
    /// columns of `Q` in `M = Q R`: `d = Q' m_p`, `v = m_p - Q d`, and `v` is left in `m_p`
    /// as well. Without, they are the columns of `M`: `v = m_p - M dual_step`. Returns
    /// `(|m_p|, |v|)` (`|v| = 0` when `q >= n`).
    fn range_step<'a>(
        u: &'a [T],
        n: usize,
        row: Option<&'a [T]>,
        sign: T,
        start: usize,
        basis: bool,
        rows: &'a [T],
        q: usize,
        r: &'a [T],
        inv: Option<&'a [T]>,
        m_p: &'a mut [T],
        d: &'a mut [T],
        dual_step: &'a mut [T],
        z: &'a mut [T],
    ) -> (T, T);
    /// [`imp::rows_to_basis`]: `rows <- R^-T rows` (`q` rows of stride `n`; `R` column-major
    /// with stride `n`, its diagonal as values).
    fn rows_to_basis<'a>(r: &'a [T], n: usize, q: usize, rows: &'a mut [T]) -> ();
    /// After [`Kernels::equality_normal`] for `me` rows: `B = U^-T A'` in `scratch`, in its
    /// layout (`n` rows, padded or not), rewritten as its `me` columns, each contiguous
    /// (row `c` of `scratch` with stride `n` is column `c` of `B`).
    fn b_to_columns<'a>(n: usize, me: usize, scratch: &'a mut [T]) -> ();
}

/// The kernels' bodies, generic over the instruction set; each is `#[inline(always)]` so
/// that it compiles with the target features of the dispatch function it lands in.
#[allow(clippy::too_many_arguments)]
pub(crate) mod imp {
    use super::*;

    type V<S, T> = <T as Lanes<S>>::V;

    #[inline(always)]
    fn load<S: Copy, T: Lanes<S>>(s: S, x: &[T], i: usize) -> V<S, T> {
        T::vload(s, &x[i..])
    }

    /// `x . y` over `min(len)` entries, two vector accumulators.
    #[inline(always)]
    pub fn dot<S: Copy, T: Scalar + Lanes<S>>(s: S, x: &[T], y: &[T]) -> T {
        let n = x.len().min(y.len());
        let (x, y) = (&x[..n], &y[..n]);
        let w = T::WIDTH;
        let (mut a0, mut a1) = (T::vzero(s), T::vzero(s));
        let mut i = 0;
        while i + 2 * w <= n {
            a0 = T::vmul_add(s, load(s, x, i), load(s, y, i), a0);
            a1 = T::vmul_add(s, load(s, x, i + w), load(s, y, i + w), a1);
            i += 2 * w;
        }
        if i + w <= n {
            a0 = T::vmul_add(s, load(s, x, i), load(s, y, i), a0);
            i += w;
        }
        if i < n {
            a1 = T::vmul_add(s, T::vload_part(s, &x[i..]), T::vload_part(s, &y[i..]), a1);
        }
        T::vsum(s, T::vadd(s, a0, a1))
    }

    /// `y += alpha x`.
    #[inline(always)]
    pub fn axpy<S: Copy, T: Scalar + Lanes<S>>(s: S, alpha: T, x: &[T], y: &mut [T]) {
        let n = x.len().min(y.len());
        let (x, y) = (&x[..n], &mut y[..n]);
        let w = T::WIDTH;
        let av = T::vsplat(s, alpha);
        let mut i = 0;
        while i + w <= n {
            let v = T::vmul_add(s, av, load(s, x, i), load(s, y, i));
            T::vstore(s, &mut y[i..], v);
            i += w;
        }
        if i < n {
            let v = T::vmul_add(s, av, T::vload_part(s, &x[i..]), T::vload_part(s, &y[i..]));
            T::vstore_part(s, &mut y[i..], v);
        }
    }

    /// `y -= a x + b z` in one pass over `y`.
    #[inline(always)]
    fn sub2<S: Copy, T: Scalar + Lanes<S>>(s: S, a: T, x: &[T], b: T, z: &[T], y: &mut [T]) {
        let n = y.len().min(x.len()).min(z.len());
        let (x, z, y) = (&x[..n], &z[..n], &mut y[..n]);
        let w = T::WIDTH;
        let (av, bv) = (T::vsplat(s, a), T::vsplat(s, b));
        let mut i = 0;
        while i + w <= n {
            let v = T::vneg_mul_add(s, av, load(s, x, i), load(s, y, i));
            let v = T::vneg_mul_add(s, bv, load(s, z, i), v);
            T::vstore(s, &mut y[i..], v);
            i += w;
        }
        if i < n {
            let v = T::vneg_mul_add(s, av, T::vload_part(s, &x[i..]), T::vload_part(s, &y[i..]));
            let v = T::vneg_mul_add(s, bv, T::vload_part(s, &z[i..]), v);
            T::vstore_part(s, &mut y[i..], v);
        }
    }

    #[inline(always)]
    pub fn all_finite<S: Copy, T: Scalar + Lanes<S>>(s: S, x: &[T]) -> bool {
        // `v * 0` is NaN exactly for an infinity or a NaN; the sum of those is NaN. Four
        // vectors a pass into four sums, so that the adds do not wait on one another (one
        // sum was a chain of FMA latencies; the scalar pass over q, A, b and C it replaces
        // in the validation took 3 % of FO's instructions).
        let w = T::WIDTH;
        let zero = T::vzero(s);
        let mut acc = [T::vzero(s); 4];
        let mut blocks = x.chunks_exact(4 * w);
        for block in &mut blocks {
            for (k, a) in acc.iter_mut().enumerate() {
                *a = T::vmul_add(s, load(s, block, k * w), zero, *a);
            }
        }
        let rest = blocks.remainder();
        let mut i = 0;
        while i + w <= rest.len() {
            acc[0] = T::vmul_add(s, load(s, rest, i), zero, acc[0]);
            i += w;
        }
        if i < rest.len() {
            acc[1] = T::vmul_add(s, T::vload_part(s, &rest[i..]), zero, acc[1]);
        }
        let sum = T::vadd(s, T::vadd(s, acc[0], acc[1]), T::vadd(s, acc[2], acc[3]));
        T::vsum(s, sum) == T::ZERO
    }

    #[inline(always)]
    pub fn max_abs<S: Copy, T: Scalar + Lanes<S>>(s: S, x: &[T]) -> T {
        let w = T::WIDTH;
        let mut acc = T::vzero(s);
        let mut i = 0;
        while i + w <= x.len() {
            acc = T::vmax(s, acc, T::vabs(s, load(s, x, i)));
            i += w;
        }
        if i < x.len() {
            acc = T::vmax(s, acc, T::vabs(s, T::vload_part(s, &x[i..])));
        }
        T::vmax_lane(s, acc)
    }

    #[inline(always)]
    pub fn norm2<S: Copy, T: Scalar + Lanes<S>>(s: S, x: &[T]) -> T {
        // Fast path: the plain sum of squares, unless it overflowed or may have lost digits
        // to underflow (a zero sum included: the squares of tiny entries vanish); else scale
        // by the largest entry.
        let sum = dot(s, x, x);
        if sum.is_finite() && sum > T::MIN_POSITIVE / T::EPSILON {
            return sum.sqrt();
        }
        let big = max_abs(s, x);
        if big == T::ZERO || !big.is_finite() {
            // An infinity (or NaN) entry: the norm is that; max_abs may drop a NaN.
            return if x.iter().any(|v| v.is_nan()) {
                T::from_f64(f64::NAN)
            } else {
                big
            };
        }
        // Divide rather than multiply by `1 / big`: for a subnormal `big` that reciprocal
        // overflows (and the norm would come out infinite).
        let mut acc = T::ZERO;
        for &v in x {
            let t = v / big;
            acc += t * t;
        }
        big * acc.sqrt()
    }

    /// Calls `$f::<S, T, NV, ..>(args)` with `NV = $len.div_ceil(WIDTH)` as a constant and
    /// returns its result from the enclosing function, when `NV` is 1 to
    /// [`REGISTER_VECTORS`]; otherwise does nothing (the caller's general loop follows).
    macro_rules! in_registers {
        (@ $len:expr, $f:ident::<$S:ident, $T:ident> $args:tt; $($nv:literal)*) => {
            match $len.div_ceil(<$T as Lanes<$S>>::WIDTH) {
                $($nv => return $f::<$S, $T, $nv> $args,)*
                _ => {}
            }
        };
        // 1 to REGISTER_VECTORS.
        ($len:expr, $f:ident::<$S:ident, $T:ident> $args:tt) => {
            in_registers!(@ $len, $f::<$S, $T> $args; 1 2 3 4 5 6 7 8 9 10)
        };
    }

    #[inline(always)]
    pub fn row_norms<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &[T],
        n: usize,
        rows: usize,
        out: &mut [T],
    ) {
        // Four rows' sums of squares at a time; a row whose sum is not a normal number (near
        // the ends of the exponent range) is recomputed with scaling. The rows are split
        // off in chunks, not indexed (the index arithmetic and its checks were half of the
        // instructions on FO's 12-entry rows).
        let out = &mut out[..rows];
        if n == 0 {
            out.fill(T::ZERO);
            return;
        }
        in_registers!(n, row_norms_in_registers::<S, T>(s, m, n, rows, out));
        let mut quads = m[..rows * n].chunks_exact(4 * n);
        let mut outs = out.chunks_exact_mut(4);
        for (quad, o) in (&mut quads).zip(&mut outs) {
            let rows = four_rows(quad, n);
            let sums = squares4(s, rows);
            for k in 0..4 {
                o[k] = root_or_norm(s, sums[k], rows[k]);
            }
        }
        for (row, o) in quads.remainder().chunks_exact(n).zip(outs.into_remainder()) {
            *o = norm2(s, row);
        }
    }

    /// [`row_norms`] for rows of `NV` vectors at most (the last one masked): a row's sum of
    /// squares in one unrolled pass, in the order of [`squares4`], the rows one at a time
    /// (their sums are independent, so the out-of-order core overlaps them; the four-row
    /// loop spent more on its chunks, two integer divisions and spilled row slices than on
    /// the squares, and sent its last rows through `norm2`'s two accumulators).
    #[inline(always)]
    fn row_norms_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        m: &[T],
        n: usize,
        rows: usize,
        out: &mut [T],
    ) {
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        let mut rest = &m[..rows * n];
        for o in out.iter_mut() {
            let (row, tail) = rest.split_at(n);
            rest = tail;
            let mut acc = T::vzero(s);
            for t in 0..NV {
                let x = vector_of_block::<S, T, NV>(s, row, t, mask);
                acc = T::vmul_add(s, x, x, acc);
            }
            *o = root_or_norm(s, T::vsum(s, acc), row);
        }
    }

    /// The four rows of `n` entries of a chunk of `4 n`, split off rather than indexed.
    #[inline(always)]
    fn four_rows<T>(quad: &[T], n: usize) -> [&[T]; 4] {
        let (pair0, pair1) = quad.split_at(2 * n);
        let (r0, r1) = pair0.split_at(n);
        let (r2, r3) = pair1.split_at(n);
        [r0, r1, r2, r3]
    }

    /// [`four_rows`] of a mutable chunk.
    #[inline(always)]
    fn four_rows_mut<T>(quad: &mut [T], n: usize) -> [&mut [T]; 4] {
        let (pair0, pair1) = quad.split_at_mut(2 * n);
        let (r0, r1) = pair0.split_at_mut(n);
        let (r2, r3) = pair1.split_at_mut(n);
        [r0, r1, r2, r3]
    }

    /// The sums of squares of four rows, sharing one loop.
    #[inline(always)]
    fn squares4<S: Copy, T: Scalar + Lanes<S>>(s: S, rows: [&[T]; 4]) -> [T; 4] {
        let n = rows[0].len();
        let w = T::WIDTH;
        let mut acc = [T::vzero(s); 4];
        let mut j = 0;
        while j + w <= n {
            for r in 0..4 {
                let x = T::vload(s, &rows[r][j..]);
                acc[r] = T::vmul_add(s, x, x, acc[r]);
            }
            j += w;
        }
        if j < n {
            let mask = T::vmask(s, n - j);
            for r in 0..4 {
                let x = T::vload_mask(s, &rows[r][j..], mask);
                acc[r] = T::vmul_add(s, x, x, acc[r]);
            }
        }
        let mut out = [T::ZERO; 4];
        for r in 0..4 {
            out[r] = T::vsum(s, acc[r]);
        }
        out
    }

    /// `sqrt(sum)` when the sum of squares is far from the ends of the exponent range, else
    /// the scaled norm (which also tells a zero row from one whose squares underflowed).
    #[inline(always)]
    fn root_or_norm<S: Copy, T: Scalar + Lanes<S>>(s: S, sum: T, x: &[T]) -> T {
        if sum.is_finite() && sum > T::MIN_POSITIVE / T::EPSILON {
            sum.sqrt()
        } else {
            norm2(s, x)
        }
    }

    #[inline(always)]
    pub fn gemv<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &[T],
        n: usize,
        rows: usize,
        x: &[T],
        out: &mut [T],
    ) {
        let x = &x[..n];
        let out = &mut out[..rows];
        if n == 0 {
            out.fill(T::ZERO);
            return;
        }
        in_registers!(n, gemv_in_registers::<S, T>(s, m, n, rows, x, out));
        // Four rows at a time (each vector of `x` loaded once for them), then a pair.
        let mut quads = m[..rows * n].chunks_exact(4 * n);
        for (quad, o) in (&mut quads).zip(out.chunks_exact_mut(4)) {
            let r = [quad, &quad[n..], &quad[2 * n..], &quad[3 * n..]];
            o.copy_from_slice(&dots::<S, T, 4>(s, r, x));
        }
        let mut i = rows / 4 * 4;
        if i + 2 <= rows {
            let pair = [&m[i * n..], &m[(i + 1) * n..]];
            (out[i], out[i + 1]) = dots::<S, T, 2>(s, pair, x).into();
            i += 2;
        }
        // A last row alone goes through `dot`, whose two accumulators overlap its adds (in
        // the groups above the other rows do that); it also keeps its sum as before.
        if i < rows {
            out[i] = dot(s, &m[i * n..i * n + n], x);
        }
    }

    /// [`gemv`] with `x` held in `NV` vectors (the last one masked): the loop over a row's
    /// vectors unrolled, four rows at a time. The sums are the loop's, term for term (one
    /// accumulator a row, in order); a last row alone goes through `dot` as there.
    #[inline(always)]
    fn gemv_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        m: &[T],
        n: usize,
        rows: usize,
        x: &[T],
        out: &mut [T],
    ) {
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        let xv = T::vload_block::<NV, false>(s, x, mask);
        let mut quads = m[..rows * n].chunks_exact(4 * n);
        let mut outs = out.chunks_exact_mut(4);
        for (quad, o) in (&mut quads).zip(&mut outs) {
            let [r0, r1, r2, r3] = four_rows(quad, n);
            let mut acc = [T::vzero(s); 4];
            for (t, &xt) in xv.iter().enumerate() {
                acc[0] = T::vmul_add(s, vector_of_block::<S, T, NV>(s, r0, t, mask), xt, acc[0]);
                acc[1] = T::vmul_add(s, vector_of_block::<S, T, NV>(s, r1, t, mask), xt, acc[1]);
                acc[2] = T::vmul_add(s, vector_of_block::<S, T, NV>(s, r2, t, mask), xt, acc[2]);
                acc[3] = T::vmul_add(s, vector_of_block::<S, T, NV>(s, r3, t, mask), xt, acc[3]);
            }
            for k in 0..4 {
                o[k] = T::vsum(s, acc[k]);
            }
        }
        let rest = quads.remainder();
        let o = outs.into_remainder();
        match o.len() {
            0 => {}
            1 => o[0] = dot(s, &rest[..n], x),
            _ => {
                o[0] = row_dot::<S, T, NV>(s, &rest[..n], &xv, mask);
                o[1] = row_dot::<S, T, NV>(s, &rest[n..2 * n], &xv, mask);
                if o.len() == 3 {
                    o[2] = dot(s, &rest[2 * n..3 * n], x);
                }
            }
        }
    }

    /// One row's dot with `x` held in `NV` vectors, for [`gemv_in_registers`]. (A function,
    /// not a closure: closures do not inherit the caller's target features.)
    #[inline(always)]
    fn row_dot<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        row: &[T],
        xv: &[V<S, T>; NV],
        mask: T::M,
    ) -> T {
        let mut acc = T::vzero(s);
        for (t, &xt) in xv.iter().enumerate() {
            acc = T::vmul_add(s, vector_of_block::<S, T, NV>(s, row, t, mask), xt, acc);
        }
        T::vsum(s, acc)
    }

    #[inline(always)]
    pub fn dual_residual<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        prob: &Problem<T>,
        x: Option<&[T]>,
        y_eq: &[T],
        y_ineq: &[T],
        y_bounds: Option<&[T]>,
        rows: bool,
        res: &mut [T],
        abs: &mut [T],
    ) -> DualResidual<T> {
        let n = prob.n;
        let mut out = DualResidual::nothing();
        if n == 0 {
            return out;
        }
        // The sums in registers while they and a row's vector nearly fit (of AVX2's 16; at
        // seven vectors each a few spill, and that was still fewer instructions than the
        // sums in memory): one pass over the rows, none over `res` and `abs`. (The products
        // with P, A and C, the maxima and the checks were five kernels, a fifth of FO's
        // instructions with the rest of the check.) Longer sums in `res` and `abs`.
        in_registers!(@ n, dual_residual_in_registers::<S, T>(
            s, prob, x, y_eq, y_ineq, y_bounds, rows,
        ); 1 2 3 4 5 6 7);
        let (res, abs) = (&mut res[..n], &mut abs[..n]);
        match x {
            Some(x) => {
                let (x, q) = (&x[..n], &prob.q[..n]);
                // (Four rows' dot products at a time, each vector of `x` loaded once for
                // them, took fewer instructions here than weighted rows in memory.)
                gemv_abs(s, prob.p, n, n, x, res, abs);
                let half = T::from_f64(0.5);
                for i in 0..n {
                    out.objective += x[i] * (half * res[i] + q[i]);
                    res[i] += q[i];
                    abs[i] += q[i].abs();
                }
                out.answer_finite = answer_finite(s, x, y_eq, y_ineq, y_bounds);
            }
            None => {
                res.fill(T::ZERO);
                abs.fill(T::ZERO);
            }
        }
        if !rows {
            return out;
        }
        gemv_t_abs(s, prob.a, n, y_eq, res, abs);
        gemv_t_abs(s, prob.c, n, y_ineq, res, abs);
        if let Some(y) = y_bounds {
            for (j, &yj) in y[..n].iter().enumerate() {
                res[j] += yj;
                abs[j] += yj.abs();
            }
        }
        out.residual = max_abs(s, res);
        out.scale = max_abs(s, abs);
        out.residual_finite = all_finite(s, res);
        out.scale_finite = all_finite(s, abs);
        out
    }

    /// Whether `x` and the multipliers are all finite.
    #[inline(always)]
    fn answer_finite<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        x: &[T],
        y_eq: &[T],
        y_ineq: &[T],
        y_bounds: Option<&[T]>,
    ) -> bool {
        all_finite(s, x)
            && all_finite(s, y_eq)
            && all_finite(s, y_ineq)
            && y_bounds.is_none_or(|y| all_finite(s, y))
    }

    /// [`dual_residual`] with `res` and `abs` held in `NV` vectors each (their lanes past
    /// `n` stay zero: the rows' last vectors are masked).
    #[inline(always)]
    fn dual_residual_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        prob: &Problem<T>,
        x: Option<&[T]>,
        y_eq: &[T],
        y_ineq: &[T],
        y_bounds: Option<&[T]>,
        rows: bool,
    ) -> DualResidual<T> {
        let n = prob.n;
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        let zero = T::vzero(s);
        let (mut res, mut abs) = ([zero; NV], [zero; NV]);
        let mut out = DualResidual::nothing();
        if let Some(x) = x {
            add_weighted_rows::<S, T, NV>(s, prob.p, n, &x[..n], mask, &mut res, &mut abs);
            let xv = T::vload_block::<NV, false>(s, x, mask);
            let qv = T::vload_block::<NV, false>(s, prob.q, mask);
            let half = T::vsplat(s, T::from_f64(0.5));
            let mut objective = zero;
            for t in 0..NV {
                let term = T::vmul_add(s, half, res[t], qv[t]);
                objective = T::vmul_add(s, xv[t], term, objective);
                res[t] = T::vadd(s, res[t], qv[t]);
                abs[t] = T::vadd(s, abs[t], T::vabs(s, qv[t]));
            }
            out.objective = T::vsum(s, objective);
            out.answer_finite = answer_finite(s, x, y_eq, y_ineq, y_bounds);
        }
        if !rows {
            return out;
        }
        add_weighted_rows::<S, T, NV>(s, prob.a, n, y_eq, mask, &mut res, &mut abs);
        add_weighted_rows::<S, T, NV>(s, prob.c, n, y_ineq, mask, &mut res, &mut abs);
        if let Some(y) = y_bounds {
            let yv = T::vload_block::<NV, false>(s, y, mask);
            for t in 0..NV {
                res[t] = T::vadd(s, res[t], yv[t]);
                abs[t] = T::vadd(s, abs[t], T::vabs(s, yv[t]));
            }
        }
        // (`v * 0` is NaN exactly for an infinite or NaN lane, as in `all_finite`.)
        let (mut res_max, mut abs_max, mut res_nan, mut abs_nan) = (zero, zero, zero, zero);
        for t in 0..NV {
            res_max = T::vmax(s, res_max, T::vabs(s, res[t]));
            abs_max = T::vmax(s, abs_max, abs[t]);
            res_nan = T::vmul_add(s, res[t], zero, res_nan);
            abs_nan = T::vmul_add(s, abs[t], zero, abs_nan);
        }
        out.residual = T::vmax_lane(s, res_max);
        out.scale = T::vmax_lane(s, abs_max);
        out.residual_finite = T::vsum(s, res_nan) == T::ZERO;
        out.scale_finite = T::vsum(s, abs_nan) == T::ZERO;
        out
    }

    /// `res += w_k m_k` and `abs += |w_k| |m_k|` over the rows `m_k` of the row-major `m`
    /// (stride `n`) with `w_k != 0`, the sums in `NV` vectors.
    #[inline(always)]
    fn add_weighted_rows<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        m: &[T],
        n: usize,
        w: &[T],
        mask: T::M,
        res: &mut [V<S, T>; NV],
        abs: &mut [V<S, T>; NV],
    ) {
        for (row, &wk) in m[..w.len() * n].chunks_exact(n).zip(w) {
            if wk == T::ZERO {
                continue;
            }
            let (wv, wa) = (T::vsplat(s, wk), T::vsplat(s, wk.abs()));
            for t in 0..NV {
                let v = vector_of_block::<S, T, NV>(s, row, t, mask);
                res[t] = T::vmul_add(s, v, wv, res[t]);
                abs[t] = T::vmul_add(s, T::vabs(s, v), wa, abs[t]);
            }
        }
    }

    /// `out[i] = (row i) . x` and `out_abs[i] = sum_j |m_ij x_j|`.
    #[inline(always)]
    fn gemv_abs<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &[T],
        n: usize,
        rows: usize,
        x: &[T],
        out: &mut [T],
        out_abs: &mut [T],
    ) {
        let x = &x[..n];
        let (out, out_abs) = (&mut out[..rows], &mut out_abs[..rows]);
        if n == 0 {
            out.fill(T::ZERO);
            out_abs.fill(T::ZERO);
            return;
        }
        // Four rows at a time, so that each vector of `x` is loaded once for them.
        let mut quads = m[..rows * n].chunks_exact(4 * n);
        for (i, quad) in (&mut quads).enumerate() {
            let r = [quad, &quad[n..], &quad[2 * n..], &quad[3 * n..]];
            for (k, (a, b)) in dot_abs::<S, T, 4>(s, r, x).into_iter().enumerate() {
                (out[4 * i + k], out_abs[4 * i + k]) = (a, b);
            }
        }
        for i in rows / 4 * 4..rows {
            let [(a, b)] = dot_abs::<S, T, 1>(s, [&m[i * n..]], x);
            (out[i], out_abs[i]) = (a, b);
        }
    }

    /// `(r . x, sum_j |r_j x_j|)` for each of the `R` rows `r` (each at least `x.len()`
    /// long), in one pass over `x`.
    #[inline(always)]
    fn dot_abs<S: Copy, T: Scalar + Lanes<S>, const R: usize>(
        s: S,
        rows: [&[T]; R],
        x: &[T],
    ) -> [(T, T); R] {
        let n = x.len();
        let rows = cut(rows, n);
        let w = T::WIDTH;
        let mut sum = [T::vzero(s); R];
        let mut abs = [T::vzero(s); R];
        let mut add = |k: usize, t: V<S, T>| {
            sum[k] = T::vadd(s, sum[k], t);
            abs[k] = T::vadd(s, abs[k], T::vabs(s, t));
        };
        let mut j = 0;
        while j + w <= n {
            let xv = load(s, x, j);
            for (k, r) in rows.iter().enumerate() {
                add(k, T::vmul(s, load(s, r, j), xv));
            }
            j += w;
        }
        if j < n {
            let xv = T::vload_part(s, &x[j..]);
            for (k, r) in rows.iter().enumerate() {
                add(k, T::vmul(s, T::vload_part(s, &r[j..]), xv));
            }
        }
        let mut out = [(T::ZERO, T::ZERO); R];
        for k in 0..R {
            out[k] = (T::vsum(s, sum[k]), T::vsum(s, abs[k]));
        }
        out
    }

    /// `out += sum_k y_k (row k)` and `out_abs += sum_k |y_k (row k)|` (rows with `y_k = 0`
    /// skipped).
    #[inline(always)]
    fn gemv_t_abs<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &[T],
        n: usize,
        y: &[T],
        out: &mut [T],
        out_abs: &mut [T],
    ) {
        let (out, out_abs) = (&mut out[..n], &mut out_abs[..n]);
        // The rows with `y_k != 0`, four at a time: `out` and `out_abs` are loaded and stored
        // once for the four, whose terms are added in row order (the sums of one row at a
        // time).
        let mut group: [(T, &[T]); 4] = [(T::ZERO, &[]); 4];
        let mut g = 0;
        for (k, &yk) in y.iter().enumerate() {
            if yk == T::ZERO {
                continue;
            }
            group[g] = (yk, &m[k * n..k * n + n]);
            g += 1;
            if g == 4 {
                add_scaled_rows(s, group, out, out_abs);
                g = 0;
            }
        }
        match g {
            1 => add_scaled_rows(s, [group[0]], out, out_abs),
            2 => add_scaled_rows(s, [group[0], group[1]], out, out_abs),
            3 => add_scaled_rows(s, [group[0], group[1], group[2]], out, out_abs),
            _ => {}
        }
    }

    /// `out += y_k r_k` and `out_abs += |y_k r_k|` for the `R` pairs `(y_k, r_k)`, in order
    /// (each row at least `out.len()` long).
    #[inline(always)]
    fn add_scaled_rows<S: Copy, T: Scalar + Lanes<S>, const R: usize>(
        s: S,
        rows: [(T, &[T]); R],
        out: &mut [T],
        out_abs: &mut [T],
    ) {
        let n = out.len();
        let out_abs = &mut out_abs[..n];
        let mut cut_rows = [(T::vzero(s), &[][..]); R];
        for r in 0..R {
            cut_rows[r] = (T::vsplat(s, rows[r].0), &rows[r].1[..n]);
        }
        let rows = cut_rows;
        let w = T::WIDTH;
        let mut j = 0;
        while j + w <= n {
            let (mut o, mut a) = (load(s, out, j), load(s, out_abs, j));
            for (yv, r) in &rows {
                let t = T::vmul(s, *yv, load(s, r, j));
                o = T::vadd(s, o, t);
                a = T::vadd(s, a, T::vabs(s, t));
            }
            T::vstore(s, &mut out[j..], o);
            T::vstore(s, &mut out_abs[j..], a);
            j += w;
        }
        if j < n {
            let (mut o, mut a) = (T::vload_part(s, &out[j..]), T::vload_part(s, &out_abs[j..]));
            for (yv, r) in &rows {
                let t = T::vmul(s, *yv, T::vload_part(s, &r[j..]));
                o = T::vadd(s, o, t);
                a = T::vadd(s, a, T::vabs(s, t));
            }
            T::vstore_part(s, &mut out[j..], o);
            T::vstore_part(s, &mut out_abs[j..], a);
        }
    }

    /// Each of `rows` cut to its first `n` entries (so that the loops after it check no
    /// bound per vector). A loop, not `array::map` or `array::from_fn`: those were calls
    /// that did not inline, each a `vzeroupper` and the vector registers spilled around it.
    #[inline(always)]
    fn cut<T, const R: usize>(rows: [&[T]; R], n: usize) -> [&[T]; R] {
        let mut out = rows;
        for r in 0..R {
            out[r] = &rows[r][..n];
        }
        out
    }

    #[inline(always)]
    pub fn combine_columns<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &[T],
        len: usize,
        v: &[T],
        out: &mut [T],
    ) {
        in_registers!(len, combine_in_registers::<S, T>(s, m, len, v, out));
        let out = &mut out[..len];
        out.fill(T::ZERO);
        let mut c = 0;
        while c + 2 <= v.len() {
            let (a, b) = (v[c], v[c + 1]);
            let (ca, cb) = (&m[c * len..c * len + len], &m[(c + 1) * len..(c + 2) * len]);
            // out -= (-a) ca + (-b) cb
            sub2(s, -a, ca, -b, cb, out);
            c += 2;
        }
        if c < v.len() {
            axpy(s, v[c], &m[c * len..c * len + len], out);
        }
    }

    /// [`combine_columns`] with `out` held in `NV` vectors (the last one masked): a column
    /// is a splat and `NV` FMAs. The sums are the same, column by column in order, as the
    /// general loop's; that one loaded and stored `out` for every pair of columns (on
    /// dense 38/24/8, 14 instructions a vector and a fifth of the inequality phase).
    #[inline(always)]
    fn combine_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        m: &[T],
        len: usize,
        v: &[T],
        out: &mut [T],
    ) {
        let mask = T::vmask(s, len - (NV - 1) * T::WIDTH);
        let mut acc = [T::vzero(s); NV];
        for (col, &f) in m.chunks_exact(len).zip(v) {
            let f = T::vsplat(s, f);
            for (t, a) in acc.iter_mut().enumerate() {
                *a = T::vmul_add(s, f, vector_of_block::<S, T, NV>(s, col, t, mask), *a);
            }
        }
        T::vstore_block::<NV, false>(s, &mut out[..len], mask, &acc);
    }

    /// Most vectors a register-blocked loop keeps in registers. 8 ran 10 to 15 % fewer
    /// instructions on 26 to 38 variables (callgrind: 91k against 104k on the MO-QP, 270k
    /// against 298k on dense 38/24/8), but every kernel is inlined once per block width (and
    /// per instruction set and scalar), and with 8 widths a release build of the command
    /// line (both precisions) took 12 CPU minutes against 3, and an unoptimized AVX-512
    /// factorization overflowed a 2 MB thread stack. See the issue notes for the way out
    /// (an outlined function per width).
    const BLOCK: usize = 4;

    /// Most vectors the equality phase's loops keep in registers ([`blocks`]): a row of
    /// `B` of up to 24 f64 lanes (AVX2) in one block, so that each reflector passes over
    /// the rows once rather than twice. With 6 rather than [`BLOCK`], callgrind counted
    /// 75.7k instructions against 81.5k on the MO-QP (26/18/0) and 143k against 156k on the
    /// non-sequential QP (38/24/8), for two more widths of the equality kernels only (6 for
    /// every kernel saved 1.5-3k more, in the Cholesky, for a larger compile time).
    const QR_BLOCK: usize = 6;

    /// Most vectors of an equality-phase block: [`QR_BLOCK`] on padded rows (`full`), else
    /// [`BLOCK`] (the widths [`by_qr_width!`] compiles).
    const fn qr_block(full: bool) -> usize {
        if full {
            QR_BLOCK
        } else {
            BLOCK
        }
    }

    /// The number of vectors, at most [`BLOCK`], of a segment starting at `from` of a row of
    /// length `n`, and its length: the blocks register-blocked loops run over.
    #[inline(always)]
    fn block<S: Copy, T: Lanes<S>>(from: usize, n: usize) -> (usize, usize) {
        let w = T::WIDTH;
        let len = (n - from).min(BLOCK * w);
        (len.div_ceil(w), len)
    }

    /// Calls `$f::<S, T, NV, ..>(args)` with the block's number of vectors as a constant
    /// (1 to [`BLOCK`]).
    macro_rules! by_width {
        // The widths listed, in turn, then `$last` for any other.
        (@ $nv:expr, [] $last:ident,
         $f:ident::<$S:ident, $T:ident $(, $c:ident)*>($($arg:expr),* $(,)?)) => {
            $f::<$S, $T, $last $(, $c)*>($($arg),*)
        };
        (@ $nv:expr, [$w:literal $($ws:literal)*] $last:ident,
         $f:ident::<$S:ident, $T:ident $(, $c:ident)*>($($arg:expr),* $(,)?)) => {
            if $nv == $w {
                $f::<$S, $T, $w $(, $c)*>($($arg),*)
            } else {
                by_width!(@ $nv, [$($ws)*] $last, $f::<$S, $T $(, $c)*>($($arg),*))
            }
        };
        ($nv:expr, $($call:tt)*) => {
            by_width!(@ $nv, [1 2 3] BLOCK, $($call)*)
        };
    }

    /// [`by_width!`] for the equality phase's blocks: 1 to [`QR_BLOCK`] on padded rows
    /// (`FULL`), 1 to [`BLOCK`] otherwise (rare: the scratch had no room for padding; the
    /// branch on the constant `FULL` is resolved when the kernel is compiled, so each
    /// variant compiles only its own widths).
    macro_rules! by_qr_width {
        ($full:ident, $nv:expr, $($call:tt)*) => {
            if $full {
                by_width!(@ $nv, [1 2 3 4 5] QR_BLOCK, $($call)*)
            } else {
                by_width!(@ $nv, [1 2 3] BLOCK, $($call)*)
            }
        };
    }

    /// `acc[0..NV] <- the NV vectors of x`, the last one masked by `m` (which covers
    /// `x.len() - (NV - 1) WIDTH` lanes) unless `FULL` (then `x` holds `NV` whole vectors,
    /// a padded row, and no masked load is needed). The full vectors come from
    /// `chunks_exact`, so the loads carry no bounds checks.
    #[inline(always)]
    fn load_block<S: Copy, T: Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        x: &[T],
        m: T::M,
    ) -> [V<S, T>; NV] {
        T::vload_block::<NV, FULL>(s, x, m)
    }

    #[inline(always)]
    fn store_block<S: Copy, T: Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        x: &mut [T],
        m: T::M,
        acc: &[V<S, T>; NV],
    ) {
        T::vstore_block::<NV, FULL>(s, x, m, acc)
    }

    /// `acc -= f x` over a block.
    #[inline(always)]
    fn sub_block<S: Copy, T: Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        acc: &mut [V<S, T>; NV],
        f: T,
        x: &[T],
        m: T::M,
    ) {
        let fv = T::vsplat(s, f);
        let x = T::vload_block::<NV, FULL>(s, x, m);
        for (a, xv) in acc.iter_mut().zip(x) {
            *a = T::vneg_mul_add(s, fv, xv, *a);
        }
    }

    /// `acc -= sum_k f[k] x_k[block]` over the rows `x_k = rows[k * stride..]`, for `k` from
    /// the first nonzero `f[k]` on (the rows before it are outside the envelope of a
    /// block-diagonal `P`). For up to four vectors, two sets of accumulators take the rows
    /// in turn, so that consecutive rows' FMAs do not wait on each other.
    #[inline(always)]
    fn sub_rows<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        acc: &mut [V<S, T>; NV],
        f: &[T],
        rows: &[T],
        stride: usize,
        j0: usize,
        len: usize,
        mask: T::M,
    ) {
        let start = f.iter().position(|&v| v != T::ZERO).unwrap_or(f.len());
        // Row iterators over exactly the rows used and a block proved inside each row
        // once: the per-row slicing then needs no bounds checks (they were two thirds of
        // the loop's instructions).
        assert!(j0 + len <= stride && f.len() * stride <= rows.len());
        let f = &f[start..];
        let rows = &rows[start * stride..(start + f.len()) * stride];
        if NV <= 4 {
            let mut other = [T::vzero(s); NV];
            let mut pairs = rows.chunks_exact(2 * stride);
            let mut factors = f.chunks_exact(2);
            for (pair, fk) in (&mut pairs).zip(&mut factors) {
                let (r0, r1) = pair.split_at(stride);
                sub_block::<S, T, NV, FULL>(s, acc, fk[0], &r0[j0..j0 + len], mask);
                sub_block::<S, T, NV, FULL>(s, &mut other, fk[1], &r1[j0..j0 + len], mask);
            }
            if let [fk] = factors.remainder() {
                let r0 = pairs.remainder();
                sub_block::<S, T, NV, FULL>(s, acc, *fk, &r0[j0..j0 + len], mask);
            }
            for (a, o) in acc.iter_mut().zip(other) {
                *a = T::vadd(s, *a, o);
            }
        } else {
            for (row, &fk) in rows.chunks_exact(stride).zip(f) {
                sub_block::<S, T, NV, FULL>(s, acc, fk, &row[j0..j0 + len], mask);
            }
        }
    }

    /// Two rows at once: `acc0 -= sum_k f0[k] x_k`, `acc1 -= sum_k f1[k] x_k` over the same
    /// rows `x_k` (loaded once for both), from the first `k` where either factor is nonzero.
    #[inline(always)]
    fn sub_rows2<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        acc0: &mut [V<S, T>; NV],
        acc1: &mut [V<S, T>; NV],
        f0: &[T],
        f1: &[T],
        rows: &[T],
        stride: usize,
        j0: usize,
        len: usize,
        mask: T::M,
    ) {
        // The first nonzero of either in one pass (two scans were a tenth of the
        // instructions of FO's Cholesky).
        let count = f0.len().min(f1.len());
        let (f0, f1) = (&f0[..count], &f1[..count]);
        let start = f0
            .iter()
            .zip(f1)
            .position(|(&a, &b)| a != T::ZERO || b != T::ZERO)
            .unwrap_or(count);
        // The block proved inside a row once, and the rows taken off the front one at a
        // time: the loop then indexes nothing (on MO the checks were a sixth of its
        // instructions), and no `chunks_exact` divides by the stride.
        assert!(j0 + len <= stride);
        let mut rest = &rows[start * stride..];
        for (&a, &b) in f0[start..count].iter().zip(&f1[start..count]) {
            let (row, tail) = rest.split_at(stride);
            rest = tail;
            let x = load_block::<S, T, NV, FULL>(s, &row[j0..j0 + len], mask);
            let (a, b) = (T::vsplat(s, a), T::vsplat(s, b));
            for t in 0..NV {
                acc0[t] = T::vneg_mul_add(s, a, x[t], acc0[t]);
                acc1[t] = T::vneg_mul_add(s, b, x[t], acc1[t]);
            }
        }
    }

    /// What finishing rows `i` (and `i + 1`) of the Cholesky factor needs once their block
    /// holding the diagonal is done: each row's reciprocal pivot, and `l = U[i][i+1]` (row
    /// `i`'s contribution to row `i + 1`).
    #[derive(Clone, Copy)]
    struct Pivots<T> {
        inv0: T,
        l: T,
        inv1: T,
    }

    /// `1 / sqrt(pivot)`, or `None` when the pivot is not above `tol` (NaN included) or `P`
    /// has no nonzero diagonal. The square root and the reciprocal of the pivot are taken
    /// side by side and multiplied (`sqrt(p) / p`), not one after the other: the pivots are
    /// the factorization's serial chain, and this takes one division's latency off each.
    #[inline(always)]
    fn reciprocal_root<T: Scalar>(pivot: T, tol: T, max_diag: T) -> Option<T> {
        if !(pivot > tol) || max_diag == T::ZERO {
            return None;
        }
        Some(pivot.sqrt() * (T::ONE / pivot))
    }

    /// The block `j0..j0 + len` of row `r` to start from: `P`'s (`p`, when factoring out of
    /// place) or the one already in `row` (in place).
    #[inline(always)]
    fn start_block<S: Copy, T: Lanes<S>, const NV: usize>(
        s: S,
        p: Option<&[T]>,
        row: &[T],
        (r, n): (usize, usize),
        (j0, len): (usize, usize),
        m: T::M,
    ) -> [V<S, T>; NV] {
        let from = match p {
            Some(p) => &p[r * n..r * n + n],
            None => row,
        };
        load_block::<S, T, NV, false>(s, &from[j0..j0 + len], m)
    }

    /// `acc *= f`, vector by vector.
    #[inline(always)]
    fn scale_block<S: Copy, T: Lanes<S>, const NV: usize>(s: S, acc: &mut [V<S, T>; NV], f: T) {
        let f = T::vsplat(s, f);
        for a in acc.iter_mut() {
            *a = T::vmul(s, *a, f);
        }
    }

    /// One block of row `i` of the Cholesky factor: `U[i][j0..j0+len] = (P[i][..] -
    /// sum_k L[i][k] U[k][..]) / sqrt(pivot)`, accumulated in registers over all `k < i`
    /// with `L[i][k] != 0` (a block-diagonal `P` skips the other blocks' rows) and scaled
    /// there. The block holding the diagonal (`j0 == i`, the first) takes the pivot from its
    /// register and leaves its reciprocal in `inv`; the later ones use it.
    #[inline(always)]
    fn cholesky_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        p: Option<&[T]>,
        u: &mut [T],
        n: usize,
        (i, j0, len): (usize, usize, usize),
        (shift, tol, max_diag): (T, T, T),
        inv: &mut T,
    ) -> Result<(), (usize, T)> {
        let w = T::WIDTH;
        let m = T::vmask(s, len - (NV - 1) * w);
        let (above, rest) = u.split_at_mut(i * n);
        let row = &mut rest[..n];
        let mut acc = start_block::<S, T, NV>(s, p, row, (i, n), (j0, len), m);
        sub_rows::<S, T, NV, false>(s, &mut acc, &row[..i], above, n, j0, len, m);
        if j0 == i {
            let pivot = T::vfirst(s, acc[0]) + shift;
            *inv = reciprocal_root(pivot, tol, max_diag).ok_or((i, pivot))?;
        }
        scale_block::<S, T, NV>(s, &mut acc, *inv);
        store_block::<S, T, NV, false>(s, &mut row[j0..j0 + len], m, &acc);
        if j0 == i {
            row[i] = *inv;
        }
        Ok(())
    }

    /// Most vectors a row block may have for two rows' accumulators (and a loaded row) to
    /// fit in the 16 vector registers of AVX2.
    const PAIR: usize = 6;

    /// Rows `i` and `i + 1` of the Cholesky factor accumulated together over `k < i` (the
    /// segment of row `i`'s block, for both), then finished in registers: row `i` scaled by
    /// its pivot, its contribution taken off row `i + 1`, which is then scaled by its own.
    /// The block holding the diagonal (the first) finds the pivots (from the registers: a
    /// reload would wait on the stores just made) and leaves them in `piv`.
    #[inline(always)]
    fn cholesky_pair_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        p: Option<&[T]>,
        u: &mut [T],
        n: usize,
        (i, j0, len): (usize, usize, usize),
        (shift, tol, max_diag): (T, T, T),
        piv: &mut Pivots<T>,
    ) -> Result<(), (usize, T)> {
        let w = T::WIDTH;
        let m = T::vmask(s, len - (NV - 1) * w);
        let (above, rest) = u.split_at_mut(i * n);
        let (row0, rest) = rest.split_at_mut(n);
        let row1 = &mut rest[..n];
        let mut acc0 = start_block::<S, T, NV>(s, p, row0, (i, n), (j0, len), m);
        let mut acc1 = start_block::<S, T, NV>(s, p, row1, (i + 1, n), (j0, len), m);
        sub_rows2::<S, T, NV, false>(
            s,
            &mut acc0,
            &mut acc1,
            &row0[..i],
            &row1[..i],
            above,
            n,
            j0,
            len,
            m,
        );
        let lane = |v: V<S, T>, k: usize| T::vfirst(s, T::vbroadcast_lane(s, v, k));
        if j0 == i {
            let pivot = T::vfirst(s, acc0[0]) + shift;
            piv.inv0 = reciprocal_root(pivot, tol, max_diag).ok_or((i, pivot))?;
            let above = lane(acc0[0], 1);
            piv.l = above * piv.inv0;
            // `l^2` as `above^2 / pivot`: the division waits on the pivot alone, not on its
            // reciprocal root, and the next pivot's square root starts that much sooner
            // (the pivots are the factorization's serial chain).
            let pivot = lane(acc1[0], 1) - above / pivot * above + shift;
            piv.inv1 = reciprocal_root(pivot, tol, max_diag).ok_or((i + 1, pivot))?;
        }
        scale_block::<S, T, NV>(s, &mut acc0, piv.inv0);
        let l = T::vsplat(s, piv.l);
        for (a1, a0) in acc1.iter_mut().zip(acc0) {
            *a1 = T::vneg_mul_add(s, l, a0, *a1);
        }
        scale_block::<S, T, NV>(s, &mut acc1, piv.inv1);
        store_block::<S, T, NV, false>(s, &mut row0[j0..j0 + len], m, &acc0);
        store_block::<S, T, NV, false>(s, &mut row1[j0..j0 + len], m, &acc1);
        if j0 == i {
            row0[i] = piv.inv0;
            row1[i] = piv.l;
            row1[i + 1] = piv.inv1;
        }
        Ok(())
    }

    /// Rows `i..i + R` of `U` (finished, `R` 1 or 2) copied into columns `i..i + R` of
    /// `L`, below them: the rows below and the entries of the `R` rows zipped, so that no
    /// index is checked per entry (three instructions an entry, from six).
    #[inline(always)]
    fn copy_into_l<T: Scalar, const R: usize>(u: &mut [T], n: usize, i: usize) {
        assert!((1..=2).contains(&R) && i + R <= n);
        let (head, below) = u.split_at_mut((i + R) * n);
        let r0 = &head[i * n + i + R..(i + 1) * n];
        let r1 = &head[(i + R - 1) * n + i + R..(i + R) * n];
        for ((lower, &a), &b) in below.chunks_exact_mut(n).zip(r0).zip(r1) {
            lower[i] = a;
            if R == 2 {
                lower[i + 1] = b;
            }
        }
    }

    #[inline(always)]
    pub fn validate<S: Copy, T: Real + Lanes<S>>(
        s: S,
        prob: &Problem<T>,
        check_hessian: bool,
    ) -> Result<(), InputError> {
        // AVX-512's f64 vectors have eight lanes; the check of P has four-lane code only,
        // which runs on the AVX2 within it (the scalar check took 5 % of an FO solve's time).
        // The finiteness of q, A, b and C by `all_finite` (four sums a pass) here, where it
        // inlines: as a closure passed down it was a call to each intrinsic.
        let finite = all_finite(s, prob.q)
            && all_finite(s, prob.a)
            && all_finite(s, prob.b)
            && all_finite(s, prob.c);
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = <T as Lanes<S>>::avx2_within(s) {
            let symmetric = |n, p: &[T]| symmetric_fast(avx2, n, p);
            return prob.validate_with(check_hessian, symmetric, finite);
        }
        let symmetric = |n, p: &[T]| symmetric_fast(s, n, p);
        prob.validate_with(check_hessian, symmetric, finite)
    }

    /// [`problem::hessian_fast_check`](crate::problem::hessian_fast_check) a vector at a
    /// time where vectors have four lanes: each 4 x 4 block on and below the diagonal
    /// against the transpose of its mirror image, the last `n % 4` rows four entries at a
    /// time against their gathered column. On FO (12 variables) the scalar check took 0.8k
    /// of a solve's 16.8k instructions, and this one about 0.3k less.
    #[inline(always)]
    fn symmetric_fast<S: Copy, T: Real + Lanes<S>>(s: S, n: usize, p: &[T]) -> bool {
        if <T as Lanes<S>>::WIDTH != 4 || n < 4 || p.len() != n * n {
            return crate::problem::hessian_fast_check(n, p);
        }
        let block = |at: usize| -> [V<S, T>; 4] {
            let rows = &p[at..at + 3 * n + 4];
            core::array::from_fn(|r| T::vload(s, &rows[r * n..]))
        };
        // The sum of squared differences (two sums, so that consecutive FMAs do not wait
        // on each other) and the largest entry, four lanes at a time.
        let mut acc = [T::vzero(s); 2];
        let mut big = T::vzero(s);
        let mut pair = |a: V<S, T>, b: V<S, T>, k: usize| {
            let d = T::vsub(s, a, b);
            acc[k] = T::vmul_add(s, d, d, acc[k]);
            big = T::vmax(s, big, T::vmax(s, T::vabs(s, a), T::vabs(s, b)));
        };
        let whole = n / 4 * 4;
        for i0 in (0..whole).step_by(4) {
            for j0 in (0..=i0).step_by(4) {
                let low = block(i0 * n + j0);
                let up = T::vtranspose4(s, block(j0 * n + i0));
                for r in 0..4 {
                    pair(low[r], up[r], r % 2);
                }
            }
        }
        // The last `n % 4` rows: four entries at a time against their column (gathered),
        // the last few alone.
        let rows = p.chunks_exact(n);
        let mut tail = (T::ZERO, T::ZERO);
        for (i, row) in rows.clone().enumerate().skip(whole) {
            let mut column = [T::ZERO; 4];
            let mut above = rows.clone();
            for (k, c) in row[..whole].chunks_exact(4).enumerate() {
                for (v, r) in column.iter_mut().zip(&mut above) {
                    *v = r[i];
                }
                pair(T::vload(s, c), T::vload(s, &column), k % 2);
            }
            for (&a, r) in row[whole..=i].iter().zip(above) {
                let b = r[i];
                tail.0 += (a - b) * (a - b);
                tail.1 = tail.1.max(a.abs()).max(b.abs());
            }
        }
        let sum = T::vsum(s, T::vadd(s, acc[0], acc[1])) + tail.0;
        let scale = T::vmax_lane(s, big).max(tail.1);
        crate::problem::symmetric_enough(scale, sum)
    }

    #[inline(always)]
    pub fn cholesky<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        p: &[T],
        n: usize,
        shift: T,
        u: &mut [T],
        tolerance: T,
    ) -> Result<(), (usize, T)> {
        let p = &p[..n * n];
        let u = &mut u[..n * n];
        let mut max_diag = T::ZERO;
        for i in 0..n {
            max_diag = max_diag.max(p[i * n + i].abs());
        }
        let tol = tolerance * max_diag;
        // Each row block starts from `P`'s: no copy of `P` first.
        factor(s, Some(p), u, n, (shift, tol, max_diag))
    }

    /// The Cholesky factorization of the `n x n` matrix in `u` (its upper triangle read),
    /// in place; a pivot not above `tol` (or `max_diag == 0`) fails (see [`cholesky`]).
    #[inline(always)]
    fn cholesky_in_place<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        u: &mut [T],
        n: usize,
        shift: T,
        tol: T,
        max_diag: T,
    ) -> Result<(), (usize, T)> {
        factor(s, None, u, n, (shift, tol, max_diag))
    }

    /// The Cholesky factorization into `u` of `P` (`p`, or `u`'s own upper triangle when
    /// `None`), with the diagonal `shift`, pivot tolerance `tol` and largest diagonal entry
    /// `max_diag`: see [`cholesky`].
    #[inline(always)]
    fn factor<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        p: Option<&[T]>,
        u: &mut [T],
        n: usize,
        test: (T, T, T),
    ) -> Result<(), (usize, T)> {
        // Row by row (left-looking, "up-looking"): row i of U is P's row i minus the
        // contributions of the rows above it, accumulated in registers a block at a time
        // and scaled there by its pivot; its transpose goes into column i of L. Rows go in
        // pairs while the blocks are small enough for both rows' accumulators to stay in
        // registers: the rows above are then loaded once for the two.
        let mut i = 0;
        while i < n {
            let (nv, _) = block::<S, T>(i, n);
            if i + 1 < n && nv <= PAIR {
                let mut piv = Pivots {
                    inv0: T::ZERO,
                    l: T::ZERO,
                    inv1: T::ZERO,
                };
                let mut j0 = i;
                while j0 < n {
                    let (nv, len) = block::<S, T>(j0, n);
                    by_width!(
                        nv,
                        cholesky_pair_block::<S, T>(s, p, u, n, (i, j0, len), test, &mut piv)
                    )?;
                    j0 += len;
                }
                copy_into_l::<T, 2>(u, n, i);
                i += 2;
            } else {
                let mut inv = T::ZERO;
                let mut j0 = i;
                while j0 < n {
                    let (nv, len) = block::<S, T>(j0, n);
                    by_width!(
                        nv,
                        cholesky_block::<S, T>(s, p, u, n, (i, j0, len), test, &mut inv)
                    )?;
                    j0 += len;
                }
                copy_into_l::<T, 1>(u, n, i);
                i += 1;
            }
        }
        Ok(())
    }

    /// How a triangular solve divides by the diagonal: `Stored`, the diagonal entries are
    /// reciprocals (`U`'s); `Given`, their reciprocals are in that slice (`R`'s, made by the
    /// caller); `Divide`, by a division. On a solve's serial chain a multiplication is a
    /// third of a division's latency.
    #[derive(Clone, Copy)]
    enum Pivot<'a, T> {
        Stored,
        Given(&'a [T]),
        Divide,
    }

    impl<'a, T: Scalar> Pivot<'a, T> {
        #[inline(always)]
        fn of(inv: Option<&'a [T]>) -> Self {
            inv.map_or(Pivot::Divide, Pivot::Given)
        }

        /// The reciprocal of diagonal entry `k`, whose stored value is `diag`, if known.
        #[inline(always)]
        fn reciprocal(self, diag: T, k: usize) -> Option<T> {
            match self {
                Pivot::Stored => Some(diag),
                Pivot::Given(inv) => Some(inv[k]),
                Pivot::Divide => None,
            }
        }

        /// `t` over diagonal entry `k`, whose stored value is `diag`.
        #[inline(always)]
        fn over(self, t: T, diag: T, k: usize) -> T {
            match self.reciprocal(diag, k) {
                Some(inv) => t * inv,
                None => t / diag,
            }
        }
    }

    /// `[rows[r] . x for r]`, `R` independent sums sharing the loads of `x`.
    #[inline(always)]
    fn dots<S: Copy, T: Scalar + Lanes<S>, const R: usize>(
        s: S,
        rows: [&[T]; R],
        x: &[T],
    ) -> [T; R] {
        let n = x.len();
        let rows = cut(rows, n);
        let w = T::WIDTH;
        let mut acc = [T::vzero(s); R];
        let mut i = 0;
        while i + w <= n {
            let xv = T::vload(s, &x[i..]);
            for r in 0..R {
                acc[r] = T::vmul_add(s, T::vload(s, &rows[r][i..]), xv, acc[r]);
            }
            i += w;
        }
        if i < n {
            let m = T::vmask(s, n - i);
            let xv = T::vload_mask(s, &x[i..], m);
            for r in 0..R {
                acc[r] = T::vmul_add(s, T::vload_mask(s, &rows[r][i..], m), xv, acc[r]);
            }
        }
        let mut out = [T::ZERO; R];
        for r in 0..R {
            out[r] = T::vsum(s, acc[r]);
        }
        out
    }

    /// The partial dots of the `b <= 4` rows `first..first + b` of the row-major `m` (stride
    /// `n`), columns `from..to`, with `x[from..to]`.
    #[inline(always)]
    fn block_dots<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &[T],
        n: usize,
        first: usize,
        b: usize,
        from: usize,
        to: usize,
        x: &[T],
    ) -> [T; 4] {
        let row = |r: usize| &m[(first + r) * n + from..(first + r) * n + to];
        let x = &x[from..to];
        let mut out = [T::ZERO; 4];
        match b {
            1 => out[..1].copy_from_slice(&dots(s, [row(0)], x)),
            2 => out[..2].copy_from_slice(&dots(s, [row(0), row(1)], x)),
            3 => out[..3].copy_from_slice(&dots(s, [row(0), row(1), row(2)], x)),
            _ => out = dots(s, [row(0), row(1), row(2), row(3)], x),
        }
        out
    }

    /// Calls `$f::<S, T, NV, B>(args)` for each block `B` listed that is below `NV` (a
    /// constant block index keeps every vector of `x` in a register).
    macro_rules! each_block {
        ($f:ident::<$S:ident, $T:ident, $NV:ident> $args:tt; $($b:literal)*) => {
            $(if $b < $NV {
                $f::<$S, $T, $NV, $b> $args;
            })*
        };
    }

    /// [`forward_solve`] with `v` held in `NV` vectors (the last one masked), by columns of
    /// `L = U'`, which are the rows of `U` (contiguous): `x_j = v_j / U_jj`, then `v -=
    /// x_j U[j][..]` as whole vectors from `x_j`'s own on (the lanes it spoils are solved
    /// already and not read again). The dot form spent most of its instructions on partial
    /// vectors and on the sums of lanes of short rows.
    #[inline(always)]
    fn forward_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        u: &[T],
        n: usize,
        v: &mut [T],
        start: usize,
    ) {
        // (The blocks rely on it: only the last reaches past n.)
        debug_assert_eq!(n.div_ceil(T::WIDTH), NV);
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        let v = &mut v[..n];
        let u = &u[..n * n];
        let mut x = T::vload_block::<NV, false>(s, v, mask);
        each_block!(forward_block::<S, T, NV>(s, &mut x, u, n, v, start, mask); 0 1 2 3 4 5 6 7 8 9);
    }

    /// The columns `j` of block `B` (lanes of `x[B]`) of [`forward_in_registers`].
    #[inline(always)]
    fn forward_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const B: usize>(
        s: S,
        x: &mut [V<S, T>; NV],
        u: &[T],
        n: usize,
        v: &mut [T],
        start: usize,
        mask: T::M,
    ) {
        let w = T::WIDTH;
        let lo = B * w;
        // The block's rows split off in turn (an index a row was six instructions of bounds
        // check; chunks_exact divides for its remainder), and its lanes counted by a
        // constant (`w` is one), so that the loop unrolls and each lane's broadcast is one
        // shuffle, not an index vector made at run time.
        let mut rows = &u[lo * n..];
        for l in 0..w {
            let j = lo + l;
            // (Only the last block can reach past n: a test of constants for the others.)
            if B + 1 == NV && j >= n {
                break;
            }
            let Some((row, rest)) = rows.split_at_checked(n) else {
                break;
            };
            rows = rest;
            if j < start {
                continue;
            }
            // The row is scaled by the reciprocal, not the lane: the multiply is then off
            // the chain from one column to the next, which is a broadcast and an FMA.
            let lane = T::vbroadcast_lane(s, x[B], l);
            let inv = T::vsplat(s, row[j]);
            let xj = T::vfirst(s, T::vmul(s, lane, inv));
            v[j] = xj;
            if xj == T::ZERO {
                continue;
            }
            for (t, xt) in x.iter_mut().enumerate().skip(B) {
                let r = T::vmul(s, vector_of_block::<S, T, NV>(s, row, t, mask), inv);
                *xt = T::vneg_mul_add(s, lane, r, *xt);
            }
        }
    }

    /// Vector `t` of the `NV` that [`Lanes::vload_block::<NV, false>`] loads from `x`: whole,
    /// or masked by `mask` when it is the last.
    #[inline(always)]
    fn vector_of_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        x: &[T],
        t: usize,
        mask: T::M,
    ) -> V<S, T> {
        let x = &x[t * T::WIDTH..];
        if t + 1 < NV {
            T::vload(s, x)
        } else {
            T::vload_mask(s, x, mask)
        }
    }

    /// `v[..n] <- T^-1 v[..n]` for an upper-triangular `T` given by columns: column `j`
    /// is `cols[j * stride..][..=j]` (the diagonal last, used as [`Pivot`] says; `cols`
    /// continues for at least `n` entries after each column's start), with `v` held in `NV`
    /// vectors: the column sweep of [`forward_in_registers`] from the last column back.
    #[inline(always)]
    fn backward_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        cols: &[T],
        stride: usize,
        n: usize,
        v: &mut [T],
        pivot: Pivot<T>,
    ) {
        debug_assert_eq!(n.div_ceil(T::WIDTH), NV);
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        let v = &mut v[..n];
        let mut x = T::vload_block::<NV, false>(s, v, mask);
        each_block!(backward_block::<S, T, NV>(s, &mut x, cols, stride, n, v, pivot, mask); 9 8 7 6 5 4 3 2 1 0);
    }

    /// The columns `j` of block `B` (lanes of `x[B]`, last first) of
    /// [`backward_in_registers`].
    #[inline(always)]
    fn backward_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const B: usize>(
        s: S,
        x: &mut [V<S, T>; NV],
        cols: &[T],
        stride: usize,
        n: usize,
        v: &mut [T],
        pivot: Pivot<T>,
        mask: T::M,
    ) {
        let w = T::WIDTH;
        let lo = B * w;
        // (Lanes counted by a constant, as in forward_block.)
        for l in (0..w).rev() {
            let j = lo + l;
            if B + 1 == NV && j >= n {
                continue;
            }
            let col = &cols[j * stride..j * stride + n];
            let lane = T::vbroadcast_lane(s, x[B], l);
            // With a reciprocal, the column is scaled by it (off the chain from one column
            // to the next, as in forward_block).
            let (f, scale, xj) = match pivot.reciprocal(col[j], j) {
                Some(inv) => {
                    let inv = T::vsplat(s, inv);
                    (lane, Some(inv), T::vfirst(s, T::vmul(s, lane, inv)))
                }
                None => {
                    let xj = T::vfirst(s, lane) / col[j];
                    (T::vsplat(s, xj), None, xj)
                }
            };
            v[j] = xj;
            if xj == T::ZERO {
                continue;
            }
            for (t, xt) in x.iter_mut().enumerate().take(B + 1) {
                let c = vector_of_block::<S, T, NV>(s, col, t, mask);
                let c = match scale {
                    Some(inv) => T::vmul(s, c, inv),
                    None => c,
                };
                *xt = T::vneg_mul_add(s, f, c, *xt);
            }
        }
    }

    #[inline(always)]
    pub fn forward_solve<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        u: &[T],
        n: usize,
        v: &mut [T],
        start: usize,
    ) {
        in_registers!(n, forward_in_registers::<S, T>(s, u, n, v, start));
        // With L = U' (lower triangle of u), by blocks of four rows: their dots with the
        // solved part in one pass, then the 4 x 4 triangle.
        let v = &mut v[..n];
        let mut i0 = start;
        while i0 < n {
            let b = (n - i0).min(4);
            let part = block_dots(s, u, n, i0, b, start, i0, v);
            for r in 0..b {
                let i = i0 + r;
                let mut t = v[i] - part[r];
                for k in i0..i {
                    t -= u[i * n + k] * v[k];
                }
                v[i] = t * u[i * n + i];
            }
            i0 += b;
        }
    }

    #[inline(always)]
    pub fn backward_solve<S: Copy, T: Scalar + Lanes<S>>(s: S, u: &[T], n: usize, v: &mut [T]) {
        // Column j of U is row j of L = U' (the lower triangle), the diagonal last.
        in_registers!(
            n,
            backward_in_registers::<S, T>(s, u, n, n, v, Pivot::Stored)
        );
        // By blocks of four rows from the bottom: their dots with the solved tail in one
        // pass, then the 4 x 4 triangle.
        let v = &mut v[..n];
        let mut end = n;
        while end > 0 {
            let b = end.min(4);
            let i0 = end - b;
            let part = block_dots(s, u, n, i0, b, end, n, v);
            for r in (0..b).rev() {
                let i = i0 + r;
                let mut t = v[i] - part[r];
                for k in i + 1..end {
                    t -= u[i * n + k] * v[k];
                }
                v[i] = t * u[i * n + i];
            }
            end = i0;
        }
    }

    /// The blocks of the columns `from..m` of a row (each at most [`QR_BLOCK`] vectors with
    /// `FULL`, else [`BLOCK`]) and their lengths, for a row of `m` entries; with `FULL`, `m`
    /// is a multiple of the width (a padded row) and the blocks start at a multiple of it.
    #[inline(always)]
    fn blocks<S: Copy, T: Lanes<S>, const FULL: bool>(
        from: usize,
        m: usize,
    ) -> impl Iterator<Item = (usize, usize, usize)> {
        let w = T::WIDTH;
        let step = qr_block(FULL) * w;
        let mut j0 = if FULL { from / w * w } else { from };
        // Not `step_by`: it divides the range's length by the step when it is made.
        core::iter::from_fn(move || {
            if j0 >= m {
                return None;
            }
            let len = (m - j0).min(step);
            let block = (len.div_ceil(w), j0, len);
            j0 += step;
            Some(block)
        })
    }

    /// One block of row `i` of `B = L^-1 B` for the row-major `b` (stride `m`): the
    /// right-hand sides side by side, accumulated in registers over `k < i`.
    #[inline(always)]
    fn trsm_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        u: &[T],
        n: usize,
        b: &mut [T],
        m: usize,
        i: usize,
        j0: usize,
        len: usize,
    ) {
        let w = T::WIDTH;
        let mask = T::vmask(s, len - (NV - 1) * w);
        let (above, rest) = b.split_at_mut(i * m);
        let row = &mut rest[j0..j0 + len];
        let mut acc = load_block::<S, T, NV, FULL>(s, row, mask);
        sub_rows::<S, T, NV, FULL>(s, &mut acc, &u[i * n..i * n + i], above, m, j0, len, mask);
        let inv = T::vsplat(s, u[i * n + i]);
        for a in acc.iter_mut() {
            *a = T::vmul(s, *a, inv);
        }
        store_block::<S, T, NV, FULL>(s, row, mask, &acc);
    }

    /// Rows `i` and `i + 1` of `B = L^-1 B` (the whole row, one block) accumulated together
    /// over `k < i`, then row `i` finished and its contribution to row `i + 1` added.
    #[inline(always)]
    fn trsm_pair<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        u: &[T],
        n: usize,
        b: &mut [T],
        m: usize,
        i: usize,
    ) {
        let w = T::WIDTH;
        let mask = T::vmask(s, m - (NV - 1) * w);
        let (above, rest) = b.split_at_mut(i * m);
        let (row0, rest) = rest.split_at_mut(m);
        let row1 = &mut rest[..m];
        let mut acc0 = load_block::<S, T, NV, FULL>(s, row0, mask);
        let mut acc1 = load_block::<S, T, NV, FULL>(s, row1, mask);
        let (l0, l1) = (&u[i * n..i * n + i], &u[(i + 1) * n..(i + 1) * n + i]);
        sub_rows2::<S, T, NV, FULL>(s, &mut acc0, &mut acc1, l0, l1, above, m, 0, m, mask);
        let inv0 = T::vsplat(s, u[i * n + i]);
        let link = T::vsplat(s, u[(i + 1) * n + i]);
        let inv1 = T::vsplat(s, u[(i + 1) * n + i + 1]);
        for t in 0..NV {
            acc0[t] = T::vmul(s, acc0[t], inv0);
            acc1[t] = T::vmul(s, T::vneg_mul_add(s, link, acc0[t], acc1[t]), inv1);
        }
        store_block::<S, T, NV, FULL>(s, row0, mask, &acc0);
        store_block::<S, T, NV, FULL>(s, row1, mask, &acc1);
    }

    /// `out[0..NV] = sum_i v[i] B[first + i][block]` for the row-major `b` (stride `m`):
    /// accumulated in registers, two sets in turn so that consecutive rows do not wait on
    /// each other's adds.
    #[inline(always)]
    fn weighted_rows<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        b: &[T],
        m: usize,
        first: usize,
        v: &[T],
        j0: usize,
        len: usize,
        mask: T::M,
    ) -> [V<S, T>; NV] {
        // The block checked once, so that slicing each row needs no bounds check.
        assert!(j0 + len <= m);
        let mut even = [T::vzero(s); NV];
        let mut odd = [T::vzero(s); NV];
        let rows = b[first * m..(first + v.len()) * m].chunks_exact(m);
        let mut pairs = rows.zip(v);
        while let (Some((r0, &v0)), Some((r1, &v1))) = (pairs.next(), pairs.next()) {
            sub_block::<S, T, NV, FULL>(s, &mut even, -v0, &r0[j0..j0 + len], mask);
            sub_block::<S, T, NV, FULL>(s, &mut odd, -v1, &r1[j0..j0 + len], mask);
        }
        if v.len() % 2 == 1 {
            // (the loop above consumed the last row in its failed match)
            let k = first + v.len() - 1;
            let vk = v[v.len() - 1];
            sub_block::<S, T, NV, FULL>(s, &mut even, -vk, &b[k * m + j0..k * m + j0 + len], mask);
        }
        for (e, o) in even.iter_mut().zip(odd) {
            *e = T::vadd(s, *e, o);
        }
        even
    }

    /// Applies the reflector `H = I - tau v v'` (rows `first..first + v.len()`) to the columns
    /// `j0..j0 + len` of the row-major `b`: `w = v' B`, then `B -= tau v w'`. (The next
    /// column's length below the pivot is taken from its copy in `next`, not accumulated
    /// here: a running sum of squares over the rows was one serial FMA chain per vector,
    /// and it bounded the loop.)
    #[inline(always)]
    fn reflect_columns<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        b: &mut [T],
        m: usize,
        first: usize,
        v: &[T],
        tau: T,
        j0: usize,
        len: usize,
        next: Option<(usize, &mut [T])>,
    ) {
        let w = T::WIDTH;
        let mask = T::vmask(s, len - (NV - 1) * w);
        let mut wt = weighted_rows::<S, T, NV, FULL>(s, b, m, first, v, j0, len, mask);
        let tv = T::vsplat(s, tau);
        for a in wt.iter_mut() {
            *a = T::vmul(s, *a, tv);
        }
        // The next column to be pivoted on, if it is in this block, is also written out in
        // scalar (rows first..), computed from the values before the vector store: reading it
        // back from `b` right after the store would wait on the store.
        // (The lane taken from its vector in registers: stored through an array on the
        // stack, the array's zeroing was a call to `memset`, 60 instructions.)
        let mut t_next = T::ZERO;
        let next_lane = match next {
            Some((c, _)) if (j0..j0 + len).contains(&c) => {
                let k = c - j0;
                for (t, v) in wt.iter().enumerate() {
                    if t == k / w {
                        t_next = T::vfirst(s, T::vbroadcast_lane(s, *v, k % w));
                    }
                }
                Some(k)
            }
            _ => None,
        };
        assert!(j0 + len <= m);
        let rows = b[first * m..(first + v.len()) * m].chunks_exact_mut(m);
        // Two plain loops rather than one with the `next` test inside: the optional state
        // in the loop kept its iterators on the stack (40 instructions a row for 13 of work).
        match (next_lane, next) {
            (Some(lane), Some((_, out))) => {
                assert!(lane < len);
                let out = &mut out[first..first + v.len()];
                for ((row, &vk), o) in rows.zip(v).zip(out) {
                    let row = &mut row[j0..j0 + len];
                    *o = row[lane] - vk * t_next;
                    sub_scaled::<S, T, NV, FULL>(s, row, vk, &wt, mask);
                }
            }
            _ => {
                for (row, &vk) in rows.zip(v) {
                    sub_scaled::<S, T, NV, FULL>(s, &mut row[j0..j0 + len], vk, &wt, mask);
                }
            }
        }
    }

    /// `row -= f x` for a block `x` held in registers. (A function, not a closure: a closure
    /// is compiled without the caller's target features, and its intrinsics are not inlined.)
    #[inline(always)]
    fn sub_scaled<S: Copy, T: Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        row: &mut [T],
        f: T,
        x: &[V<S, T>; NV],
        mask: T::M,
    ) {
        let mut acc = load_block::<S, T, NV, FULL>(s, row, mask);
        let fv = T::vsplat(s, f);
        for (a, xv) in acc.iter_mut().zip(x) {
            *a = T::vneg_mul_add(s, fv, *xv, *a);
        }
        store_block::<S, T, NV, FULL>(s, row, mask, &acc);
    }

    /// `out[c] = sum_i B[i][c]^2` over rows `from..to` of the row-major `b` (stride `m`), all
    /// columns at once.
    #[inline(always)]
    fn column_squares<S: Copy, T: Scalar + Lanes<S>, const FULL: bool>(
        s: S,
        b: &[T],
        m: usize,
        from: usize,
        to: usize,
        out: &mut [T],
    ) {
        for (nv, j0, len) in blocks::<S, T, FULL>(0, m) {
            by_qr_width!(
                FULL,
                nv,
                column_squares_block::<S, T, FULL>(s, b, m, from, to, j0, len, out)
            );
        }
    }

    #[inline(always)]
    fn column_squares_block<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        b: &[T],
        m: usize,
        from: usize,
        to: usize,
        j0: usize,
        len: usize,
        out: &mut [T],
    ) {
        let w = T::WIDTH;
        let mask = T::vmask(s, len - (NV - 1) * w);
        assert!(j0 + len <= m);
        let mut squares = [T::vzero(s); NV];
        for row in b[from * m..to * m].chunks_exact(m) {
            let x = load_block::<S, T, NV, FULL>(s, &row[j0..j0 + len], mask);
            for (q, a) in squares.iter_mut().zip(x) {
                *q = T::vmul_add(s, a, a, *q);
            }
        }
        store_block::<S, T, NV, FULL>(s, &mut out[j0..j0 + len], mask, &squares);
    }

    /// `out[i] = B[i][c]`: one column of the row-major `b`, one entry at a time (a vector
    /// gather is slower for so short a column).
    #[inline(always)]
    fn gather_column<T: Scalar>(b: &[T], m: usize, c: usize, out: &mut [T]) {
        let mut at = c;
        for v in out.iter_mut() {
            *v = b[at];
            at += m;
        }
    }

    /// `sum_i B[i][c]^2` over rows `from..to` of column `c` of the row-major `b` (stride `m`).
    #[inline(always)]
    fn column_sum_squares<T: Scalar>(b: &[T], m: usize, c: usize, from: usize, to: usize) -> T {
        b[from * m..to * m]
            .chunks_exact(m)
            .fold(T::ZERO, |acc, row| acc + row[c] * row[c])
    }

    /// The square root of a sum of squares when it is a normal number; else the column's
    /// norm recomputed with scaling (entries near the ends of the exponent range).
    #[inline(always)]
    fn checked_root<T: Scalar>(
        squares: T,
        b: &[T],
        m: usize,
        c: usize,
        from: usize,
        to: usize,
    ) -> T {
        if squares.is_finite() && (squares > T::MIN_POSITIVE / T::EPSILON || squares == T::ZERO) {
            squares.sqrt()
        } else {
            column_norm(b, m, c, from, to)
        }
    }

    /// [`reflect_columns`] over all columns `from..m`, a block at a time (with `FULL`, from
    /// the multiple of the width below `from`: the columns before `from` are finished and
    /// never read again, and padded rows have room for whole vectors).
    #[inline(always)]
    fn reflect_all_columns<S: Copy, T: Scalar + Lanes<S>, const FULL: bool>(
        s: S,
        b: &mut [T],
        m: usize,
        first: usize,
        v: &[T],
        tau: T,
        from: usize,
        mut next: Option<(usize, &mut [T])>,
    ) {
        for (nv, j0, len) in blocks::<S, T, FULL>(from, m) {
            let here = next.as_mut().map(|(c, out)| (*c, &mut **out));
            by_qr_width!(
                FULL,
                nv,
                reflect_columns::<S, T, FULL>(s, b, m, first, v, tau, j0, len, here)
            );
        }
    }

    /// The 2-norm of rows `from..to` of column `c` of the row-major `b` (stride `m`), scaled
    /// so that it neither overflows nor underflows.
    #[inline(always)]
    fn column_norm<T: Scalar>(b: &[T], m: usize, c: usize, from: usize, to: usize) -> T {
        let column = || b[from * m..to * m].chunks_exact(m).map(|row| row[c]);
        let big = column().fold(T::ZERO, |big, v| big.max(v.abs()));
        if big == T::ZERO || !big.is_finite() {
            return big;
        }
        let inv = T::ONE / big;
        let scaled = column().fold(T::ZERO, |acc, v| acc + (v * inv) * (v * inv));
        big * scaled.sqrt()
    }

    #[inline(always)]
    pub fn equality_qr<S: Copy, T: Real + Lanes<S>>(
        s: S,
        u: &[T],
        n: usize,
        a: &[T],
        r: &mut [T],
        tau: &mut [T],
        accepted: &mut [bool],
        dependency: T,
        scratch: &mut [T],
        norms: &mut [T],
        tails: &mut [T],
    ) -> usize {
        let me = accepted.len();
        accepted.fill(false);
        let mut q = 0;
        let mut next = 0;
        // Batches of rows that fit in the free columns of R (one batch unless me > n and
        // rows were skipped).
        while next < me && q < n {
            let m = (me - next).min(n - q);
            // Rows of B padded to whole vectors where the scratch has room: no masked loads
            // or stores then.
            let padded = m.next_multiple_of(<T as Lanes<S>>::WIDTH);
            let rows = &a[next * n..(next + m) * n];
            q = if padded_fits(n, padded) {
                // The padded tails (one per column of B) after B in the scratch.
                let (b, padded_tails) = scratch.split_at_mut(n * padded);
                equality_batch::<S, T, true>(
                    s,
                    u,
                    n,
                    rows,
                    m,
                    padded,
                    r,
                    tau,
                    &mut accepted[next..next + m],
                    dependency,
                    b,
                    norms,
                    padded_tails,
                    q,
                )
            } else {
                equality_batch::<S, T, false>(
                    s,
                    u,
                    n,
                    rows,
                    m,
                    m,
                    r,
                    tau,
                    &mut accepted[next..next + m],
                    dependency,
                    scratch,
                    norms,
                    tails,
                    q,
                )
            };
            next += m;
        }
        q
    }

    /// The longest row of zeros [`transpose_into`] pads with in its transposes (on the
    /// stack; longer rows are padded by a masked store a row).
    const ZERO_ROW: usize = 64;

    /// `B = A'` for the row-major `m x n` matrix `a`, into the row-major `b` of stride
    /// `sb >= m` (its padding zeroed, except that `rhs`, when given and `m < sb`, goes into
    /// column `m`): four rows of `A` at a time ([`transpose_four`]). Where `B` is padded to
    /// whole vectors, the padding goes into the same transposes as rows of zeros (and
    /// `rhs`); a masked store a row of padding took 12 of them on FO (slow stores on AMD).
    /// Otherwise the last one to three rows go as four too: with the last repeated into the
    /// padding (zeroed afterwards), or where there is no room for that, as the last four
    /// rows (overlapping the four before). A loop over the last rows alone became a vector
    /// scatter where the compiler may use AVX-512, an instruction of tens of cycles on AMD's
    /// Zen 4.
    #[inline(always)]
    fn transpose_into<S: Copy, T: Real + Lanes<S>>(
        s: S,
        a: &[T],
        n: usize,
        m: usize,
        b: &mut [T],
        sb: usize,
        rhs: Option<&[T]>,
    ) {
        let b = &mut b[..n * sb];
        let row = |c: usize| &a[c * n..c * n + n];
        let mut c = 0;
        while c + 4 <= m {
            transpose_four(s, [row(c), row(c + 1), row(c + 2), row(c + 3)], b, sb, c);
            c += 4;
        }
        if m < sb && sb.is_multiple_of(4) && n <= ZERO_ROW {
            let zeros = [T::ZERO; ZERO_ROW];
            let (zero, rhs) = (&zeros[..n], rhs.map(|r| &r[..n]));
            let column = |k: usize| match k {
                k if k < m => row(k),
                k if k == m => rhs.unwrap_or(zero),
                _ => zero,
            };
            while c < sb {
                let rows = [column(c), column(c + 1), column(c + 2), column(c + 3)];
                transpose_four(s, rows, b, sb, c);
                c += 4;
            }
            return;
        }
        if c < m {
            if c + 4 <= sb {
                // The last row repeated into the padding, zeroed below.
                let last = m - 1;
                let rows = [c, (c + 1).min(last), (c + 2).min(last), (c + 3).min(last)];
                transpose_four(
                    s,
                    [row(rows[0]), row(rows[1]), row(rows[2]), row(rows[3])],
                    b,
                    sb,
                    c,
                );
            } else if m >= 4 {
                let c = m - 4;
                transpose_four(s, [row(c), row(c + 1), row(c + 2), row(c + 3)], b, sb, c);
            } else {
                // Fewer than four rows and no padding: a column at a time.
                for c in c..m {
                    for (brow, &v) in b.chunks_exact_mut(sb).zip(row(c)) {
                        brow[c] = v;
                    }
                }
            }
        }
        // The padding (fewer entries than a vector) by one masked store a row: `fill` was
        // a call to `memset` a row.
        if m < sb {
            assert!(sb - m <= <T as Lanes<S>>::WIDTH);
            for brow in b.chunks_exact_mut(sb) {
                T::vstore_part(s, &mut brow[m..], T::vzero(s));
            }
            if let Some(rhs) = rhs {
                for (brow, &v) in b.chunks_exact_mut(sb).zip(&rhs[..n]) {
                    brow[m] = v;
                }
            }
        }
    }

    /// The four rows `rows` of `n` entries into columns `c..c + 4` of the rows of `b`
    /// (stride `sb`, `c + 4 <= sb`): by 4 x 4 transposes in registers where vectors have
    /// four lanes (AVX-512's run on the AVX2 within it), the last `n % 4` columns (all of
    /// them for eight lanes) an entry at a time. The entry at a time for all of them, in a
    /// closure that did not inline, took 450 of FO's 13.8k instructions.
    #[inline(always)]
    fn transpose_four<S: Copy, T: Real + Lanes<S>>(
        s: S,
        rows: [&[T]; 4],
        b: &mut [T],
        sb: usize,
        c: usize,
    ) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = <T as Lanes<S>>::avx2_within(s) {
            return four_columns(avx2, rows, b, sb, c);
        }
        four_columns(s, rows, b, sb, c)
    }

    /// [`transpose_four`]'s copy of four rows of `n` entries on the instruction set `s`.
    #[inline(always)]
    fn four_columns<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        rows: [&[T]; 4],
        b: &mut [T],
        sb: usize,
        c: usize,
    ) {
        let n = rows[0].len();
        let rows = cut(rows, n);
        let whole = if T::WIDTH == 4 { n / 4 * 4 } else { 0 };
        let (mut blocks, rest) = b.split_at_mut(whole * sb);
        for j0 in (0..whole).step_by(4) {
            let (block, later) = core::mem::take(&mut blocks).split_at_mut(4 * sb);
            blocks = later;
            let v = [
                T::vload(s, &rows[0][j0..]),
                T::vload(s, &rows[1][j0..]),
                T::vload(s, &rows[2][j0..]),
                T::vload(s, &rows[3][j0..]),
            ];
            // Lane r of t[k] is entry j0 + k of row r: the four entries of row j0 + k of B.
            let t = T::vtranspose4(s, v);
            let [b0, b1, b2, b3] = four_rows_mut(block, sb);
            T::vstore(s, &mut b0[c..c + 4], t[0]);
            T::vstore(s, &mut b1[c..c + 4], t[1]);
            T::vstore(s, &mut b2[c..c + 4], t[2]);
            T::vstore(s, &mut b3[c..c + 4], t[3]);
        }
        let [r0, r1, r2, r3] = rows;
        let columns = r0[whole..].iter().zip(&r1[whole..]);
        let columns = columns.zip(r2[whole..].iter().zip(&r3[whole..]));
        for (brow, ((&v0, &v1), (&v2, &v3))) in rest.chunks_exact_mut(sb).zip(columns) {
            brow[c..c + 4].copy_from_slice(&[v0, v1, v2, v3]);
        }
    }

    /// Whether the scratch has room for `B`'s rows padded to `padded` entries and their
    /// padded tails. Decided from `n` alone, not from the scratch's length: a `DynSolver`'s
    /// workspace may be larger than `n * n`, and both front-ends must take the same way.
    #[inline(always)]
    fn padded_fits(n: usize, padded: usize) -> bool {
        (n + 1) * padded <= n * n
    }

    /// The stride of the `B` that [`equality_normal`] leaves (and [`b_to_columns`] reads),
    /// when its rows are padded to whole vectors: `me` rounded up, where it fits.
    #[inline(always)]
    fn padded_b<S: Copy, T: Lanes<S>>(n: usize, me: usize) -> Option<usize> {
        let padded = me.next_multiple_of(T::WIDTH);
        padded_fits(n, padded).then_some(padded)
    }

    /// `B = U^-T A'` for the `m` rows `a`, into the row-major `b` (`n` rows, stride `sb`);
    /// with `rhs` and `m < sb`, also `U^-T rhs` into column `m` (the padding's first).
    #[inline(always)]
    fn form_b<S: Copy, T: Real + Lanes<S>, const FULL: bool>(
        s: S,
        u: &[T],
        n: usize,
        a: &[T],
        m: usize,
        sb: usize,
        b: &mut [T],
        rhs: Option<&[T]>,
    ) {
        transpose_into(s, a, n, m, b, sb, rhs);
        // Rows in pairs (the rows above loaded once for two) while the row fits in registers.
        let nv_row = sb.div_ceil(<T as Lanes<S>>::WIDTH);
        let mut i = 0;
        while i < n {
            if i + 1 < n && nv_row <= PAIR.min(qr_block(FULL)) {
                by_qr_width!(FULL, nv_row, trsm_pair::<S, T, FULL>(s, u, n, b, sb, i));
                i += 2;
            } else {
                for (nv, j0, len) in blocks::<S, T, FULL>(0, sb) {
                    by_qr_width!(
                        FULL,
                        nv,
                        trsm_block::<S, T, FULL>(s, u, n, b, sb, i, j0, len)
                    );
                }
                i += 1;
            }
        }
    }

    /// One batch of `m` equality rows `a` (row-major, `m x n`) onto the `q` columns of R
    /// made so far; returns the new number of columns. `B = U^-T A'` is kept row-major with
    /// stride `sb >= m` (the batch's right-hand sides side by side), so that the triangular
    /// solve and the reflectors work on rows of B in registers, with no sums across lanes.
    #[inline(always)]
    fn equality_batch<S: Copy, T: Real + Lanes<S>, const FULL: bool>(
        s: S,
        u: &[T],
        n: usize,
        a: &[T],
        m: usize,
        sb: usize,
        r: &mut [T],
        tau: &mut [T],
        accepted: &mut [bool],
        dependency: T,
        scratch: &mut [T],
        norms: &mut [T],
        tails: &mut [T],
        mut q: usize,
    ) -> usize {
        let b = &mut scratch[..n * sb];
        form_b::<S, T, FULL>(s, u, n, a, m, sb, b, None);
        // The columns' lengths, for the dependency test; `tails` holds the sums of squares
        // of the rows from `q` on, until this batch's first reflector changes them.
        let tails = &mut tails[..sb];
        column_squares::<S, T, FULL>(s, b, sb, 0, n, tails);
        let lengths = &mut norms[..m];
        for c in 0..m {
            lengths[c] = checked_root(tails[c], b, sb, c, 0, n);
        }
        // The reflectors of earlier batches (vector (1, r[k+1..n]) of column k).
        if q > 0 {
            for k in 0..q {
                let col = &mut r[k * n..k * n + n];
                let head = col[k];
                col[k] = T::ONE;
                reflect_all_columns::<S, T, FULL>(s, b, sb, k, &col[k..n], tau[k], 0, None);
                col[k] = head;
            }
            column_squares::<S, T, FULL>(s, b, sb, q, n, tails);
        }
        // Right-looking Householder QR of the batch, skipping dependent columns; a column
        // that is kept becomes column q of R (R[0..q][q] above, beta at q, the reflector's
        // vector below), and its reflector goes onto the batch's later columns.
        let mut prepared: Option<usize> = None;
        let mut reflected = false;
        for c in 0..m {
            if q >= n {
                break;
            }
            // The column's length from the pivot row down: from its copy in column q of R
            // when the last reflector's pass wrote it there (contiguous), else from `b`.
            let squares = if prepared == Some(c) {
                let below = &r[q * n + q..q * n + n];
                dot(s, below, below)
            } else if reflected {
                column_sum_squares(b, sb, c, q, n)
            } else {
                tails[c]
            };
            let tail = checked_root(squares, b, sb, c, q, n);
            if !(tail > dependency * lengths[c]) {
                continue;
            }
            // Column c of B into column q of R: rows below q were written out by the last
            // reflector's pass when it was the next column (see `reflect_columns`).
            let (done, rest) = r.split_at_mut((q + 1) * n);
            let col = &mut done[q * n..];
            if prepared == Some(c) {
                gather_column(&b[..(q - 1) * sb], sb, c, &mut col[..q - 1]);
            } else {
                gather_column(b, sb, c, col);
            }
            tau[q] = make_reflector(&mut col[q..], tail);
            prepared = None;
            if c + 1 < m {
                let beta = col[q];
                col[q] = T::ONE;
                let next = if q + 1 < n {
                    prepared = Some(c + 1);
                    Some((c + 1, &mut rest[..n]))
                } else {
                    None
                };
                reflect_all_columns::<S, T, FULL>(s, b, sb, q, &col[q..n], tau[q], c + 1, next);
                col[q] = beta;
                reflected = true;
            }
            accepted[c] = true;
            q += 1;
        }
        q
    }

    /// `false` as an identifier, for [`by_width!`]'s constant arguments.
    const UNPADDED: bool = false;

    /// Whether [`gram_cholesky_in_registers`] takes `me` equalities on vectors of `w` lanes:
    /// `S`'s rows must fit in registers (at most 12 vectors of AVX2's 16).
    #[inline(always)]
    fn gram_in_registers(me: usize, w: usize) -> bool {
        me <= 4 || (me <= 6 && w == 4) || (me <= 8 && w >= 8)
    }

    /// Calls `$f::<S, T, ME, NV>(args)` for the `me` and width `w` that
    /// [`gram_in_registers`] accepts, `NV` the vectors a row of `me` entries takes.
    macro_rules! by_gram_rows {
        ($me:expr, $w:expr, $f:ident::<$S:ident, $T:ident>($($arg:expr),* $(,)?)) => {
            match ($me, $w >= 8) {
                (1, _) => $f::<$S, $T, 1, 1>($($arg),*),
                (2, _) => $f::<$S, $T, 2, 1>($($arg),*),
                (3, _) => $f::<$S, $T, 3, 1>($($arg),*),
                (4, _) => $f::<$S, $T, 4, 1>($($arg),*),
                (5, false) => $f::<$S, $T, 5, 2>($($arg),*),
                (6, false) => $f::<$S, $T, 6, 2>($($arg),*),
                (5, true) => $f::<$S, $T, 5, 1>($($arg),*),
                (6, true) => $f::<$S, $T, 6, 1>($($arg),*),
                (7, true) => $f::<$S, $T, 7, 1>($($arg),*),
                (8, true) => $f::<$S, $T, 8, 1>($($arg),*),
                _ => unreachable!("gram_in_registers declines"),
            }
        };
    }

    /// `S = B'B` for the `n` rows of `b` (stride `sb`, `ME` columns) and its Cholesky
    /// factor, all in registers: each row of `S` (both triangles) accumulated over the rows
    /// of `B` (an outer product a row), then factored right-looking (row `k` scaled by its
    /// pivot's reciprocal root, its multiples taken off the rows below). Leaves what
    /// [`cholesky_in_place`] leaves in `gram` (stride `ME`: `U` above, `L = U'` below, the
    /// diagonal as reciprocals) and `S`'s diagonal in `diag`; false when a pivot is not
    /// positive (NaN included), as that one fails. On FO's six equalities `gram_upper` and
    /// the general factorization took 1.47k of its 13.8k instructions.
    #[inline(always)]
    fn gram_cholesky_in_registers<
        S: Copy,
        T: Scalar + Lanes<S>,
        const ME: usize,
        const NV: usize,
    >(
        s: S,
        b: &[T],
        n: usize,
        sb: usize,
        gram: &mut [T],
        diag: &mut [T],
    ) -> bool {
        let w = T::WIDTH;
        let mask = T::vmask(s, ME - (NV - 1) * w);
        let mut rows = [[T::vzero(s); NV]; ME];
        let mut rest = &b[..n * sb];
        for _ in 0..n {
            let (row, tail) = rest.split_at(sb);
            rest = tail;
            let row = &row[..ME];
            let x = load_block::<S, T, NV, false>(s, row, mask);
            for (acc, &f) in rows.iter_mut().zip(row) {
                add_block::<S, T, NV>(s, acc, f, &x);
            }
        }
        let gram = &mut gram[..ME * ME];
        let diag = &mut diag[..ME];
        for k in 0..ME {
            diag[k] = T::vfirst(s, lane::<S, T, NV>(s, &rows[k], k));
        }
        let mut inv = [T::ZERO; ME];
        for k in 0..ME {
            let pivot = T::vfirst(s, lane::<S, T, NV>(s, &rows[k], k));
            let Some(r) = reciprocal_root(pivot, T::ZERO, T::ONE) else {
                return false;
            };
            inv[k] = r;
            scale_block::<S, T, NV>(s, &mut rows[k], r);
            let (done, below) = rows.split_at_mut(k + 1);
            let pivot_row = &done[k];
            for (i, row) in below.iter_mut().enumerate() {
                let f = lane::<S, T, NV>(s, pivot_row, k + 1 + i);
                for (a, p) in row.iter_mut().zip(pivot_row) {
                    *a = T::vneg_mul_add(s, f, *p, *a);
                }
            }
        }
        // Rows of U whole (the entries left of the diagonal are overwritten next), then
        // L = U' and the diagonal.
        for (k, row) in gram.chunks_exact_mut(ME).enumerate() {
            store_block::<S, T, NV, false>(s, row, mask, &rows[k]);
        }
        for k in 0..ME {
            gram[k * ME + k] = inv[k];
            for i in k + 1..ME {
                gram[i * ME + k] = T::vfirst(s, lane::<S, T, NV>(s, &rows[k], i));
            }
        }
        true
    }

    /// Every lane set to entry `j` of the `NV` vectors `v`. (A function: a closure would
    /// not inherit the kernel's target features.)
    #[inline(always)]
    fn lane<S: Copy, T: Lanes<S>, const NV: usize>(s: S, v: &[V<S, T>; NV], j: usize) -> V<S, T> {
        T::vbroadcast_lane(s, v[j / T::WIDTH], j % T::WIDTH)
    }

    #[inline(always)]
    pub fn equality_normal<S: Copy, T: Real + Lanes<S>>(
        s: S,
        u: &[T],
        n: usize,
        a: &[T],
        b: &[T],
        q: &[T],
        tolerance: T,
        scratch: &mut [T],
        gram: &mut [T],
        lambda: &mut [T],
        x: &mut [T],
        tmp: &mut [T],
        diag: &mut [T],
    ) -> bool {
        let me = b.len();
        if me == 0 || me > n {
            return false;
        }
        // The layout of `equality_qr`'s first batch (`padded_fits` gives `sb < n` when it
        // pads, so `lambda` has room for the padded row).
        let a = &a[..me * n];
        let sb = match padded_b::<S, T>(n, me) {
            Some(padded) => {
                // With room in the padding, `g = U^-T q` comes with B, as its column `me`.
                let q = Some(&q[..n]);
                form_b::<S, T, true>(s, u, n, a, me, padded, &mut scratch[..n * padded], q);
                padded
            }
            None => {
                form_b::<S, T, false>(s, u, n, a, me, me, &mut scratch[..n * me], None);
                me
            }
        };
        let g_formed = me < sb;
        if g_formed {
            // Out of the padding into x, which is zero again for B's later users.
            for (xi, row) in x[..n]
                .iter_mut()
                .zip(scratch[..n * sb].chunks_exact_mut(sb))
            {
                *xi = row[me];
                row[me] = T::ZERO;
            }
        }
        let bm = &scratch[..n * sb];
        let w = <T as Lanes<S>>::WIDTH;
        let factored = if gram_in_registers(me, w) {
            by_gram_rows!(
                me,
                w,
                gram_cholesky_in_registers::<S, T>(s, bm, n, sb, gram, diag)
            )
        } else {
            let gram = &mut gram[..me * me];
            gram_upper(s, bm, n, sb, me, gram);
            for c in 0..me {
                diag[c] = gram[c * me + c];
            }
            // Only non-positive (or NaN) pivots fail here; the relative test follows.
            cholesky_in_place(s, gram, me, T::ZERO, T::ZERO, T::ONE).is_ok()
        };
        factored
            && normal_solve(
                s, u, n, b, q, tolerance, bm, sb, gram, lambda, x, tmp, diag, g_formed,
            )
    }

    /// The upper triangle of `S = B'B` (`me x me`, stride `me`) for the row-major `b`
    /// (`n` rows, stride `sb`): an outer product per row of `B`, two rows of `S` a pass so
    /// that each block of a row of `B` is loaded once for both.
    #[inline(always)]
    fn gram_upper<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        b: &[T],
        n: usize,
        sb: usize,
        me: usize,
        gram: &mut [T],
    ) {
        let mut c = 0;
        while c < me {
            let two = c + 1 < me;
            // Rows of B where both columns are zero add nothing (leading zeros of `B` where
            // `A` has them, `U^-T` being lower triangular).
            let start = (0..n)
                .position(|i| b[i * sb + c] != T::ZERO || (two && b[i * sb + c + 1] != T::ZERO))
                .unwrap_or(n);
            let mut j0 = c;
            while j0 < me {
                let (nv, len) = block::<S, T>(j0, me);
                by_width!(
                    nv,
                    gram_rows::<S, T>(s, b, sb, start, n, c, two, j0, len, gram, me)
                );
                j0 += len;
            }
            c += 2;
        }
    }

    /// `acc += f x` over a block. (A function, not a closure: closures do not inherit the
    /// caller's target features.)
    #[inline(always)]
    fn add_block<S: Copy, T: Lanes<S>, const NV: usize>(
        s: S,
        acc: &mut [V<S, T>; NV],
        f: T,
        x: &[V<S, T>; NV],
    ) {
        let fv = T::vsplat(s, f);
        for (a, xv) in acc.iter_mut().zip(x) {
            *a = T::vmul_add(s, fv, *xv, *a);
        }
    }

    /// Rows `c` and (if `two`) `c + 1` of `S = B'B`, columns `j0..j0 + len`: `sum_i B[i][c]
    /// B[i][block]` over rows `from..n` of `B`. Up to two vectors, two sets of accumulators
    /// take the rows in turn (their FMAs would otherwise wait on each other).
    #[inline(always)]
    fn gram_rows<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        b: &[T],
        sb: usize,
        from: usize,
        n: usize,
        c: usize,
        two: bool,
        j0: usize,
        len: usize,
        gram: &mut [T],
        me: usize,
    ) {
        let w = T::WIDTH;
        let mask = T::vmask(s, len - (NV - 1) * w);
        // Without a second row, its accumulators repeat the first's and are not stored
        // (no branch in the loop).
        let c1 = if two { c + 1 } else { c };
        assert!(j0 + len <= sb && c1 < sb);
        let mut acc0 = [T::vzero(s); NV];
        let mut acc1 = [T::vzero(s); NV];
        let mut other0 = [T::vzero(s); NV];
        let mut other1 = [T::vzero(s); NV];
        let pick = |row: &[T]| (row[c], row[c1]);
        let rows = &b[from * sb..n * sb];
        if NV <= 2 {
            let mut pairs = rows.chunks_exact(2 * sb);
            for pair in &mut pairs {
                let (r0, r1) = pair.split_at(sb);
                let x0 = load_block::<S, T, NV, false>(s, &r0[j0..j0 + len], mask);
                let x1 = load_block::<S, T, NV, false>(s, &r1[j0..j0 + len], mask);
                let (f0, f1) = pick(r0);
                let (g0, g1) = pick(r1);
                add_block::<S, T, NV>(s, &mut acc0, f0, &x0);
                add_block::<S, T, NV>(s, &mut acc1, f1, &x0);
                add_block::<S, T, NV>(s, &mut other0, g0, &x1);
                add_block::<S, T, NV>(s, &mut other1, g1, &x1);
            }
            let last = pairs.remainder();
            if !last.is_empty() {
                let x0 = load_block::<S, T, NV, false>(s, &last[j0..j0 + len], mask);
                let (f0, f1) = pick(last);
                add_block::<S, T, NV>(s, &mut acc0, f0, &x0);
                add_block::<S, T, NV>(s, &mut acc1, f1, &x0);
            }
            for t in 0..NV {
                acc0[t] = T::vadd(s, acc0[t], other0[t]);
                acc1[t] = T::vadd(s, acc1[t], other1[t]);
            }
        } else {
            for row in rows.chunks_exact(sb) {
                let x = load_block::<S, T, NV, false>(s, &row[j0..j0 + len], mask);
                let (f0, f1) = pick(row);
                add_block::<S, T, NV>(s, &mut acc0, f0, &x);
                add_block::<S, T, NV>(s, &mut acc1, f1, &x);
            }
        }
        store_block::<S, T, NV, false>(s, &mut gram[c * me + j0..c * me + j0 + len], mask, &acc0);
        if two {
            let row1 = &mut gram[(c + 1) * me + j0..(c + 1) * me + j0 + len];
            store_block::<S, T, NV, false>(s, row1, mask, &acc1);
        }
    }

    /// `out[j0..j0 + len] = sum_i v[i] B[i][block]` over the rows of `b` (stride `m`).
    #[inline(always)]
    fn weighted_rows_into<S: Copy, T: Scalar + Lanes<S>, const NV: usize, const FULL: bool>(
        s: S,
        b: &[T],
        m: usize,
        v: &[T],
        j0: usize,
        len: usize,
        out: &mut [T],
    ) {
        let mask = T::vmask(s, len - (NV - 1) * T::WIDTH);
        let sums = weighted_rows::<S, T, NV, FULL>(s, b, m, 0, v, j0, len, mask);
        store_block::<S, T, NV, FULL>(s, &mut out[j0..j0 + len], mask, &sums);
    }

    /// The normal equations' pivot test and solves on the `B` and the Cholesky factor of
    /// `S = B'B` made by [`equality_normal`] (one copy, for either layout of `B`; `diag`
    /// holds `S`'s diagonal); `g_formed`: `x` holds `g = U^-T q` already.
    #[inline(always)]
    fn normal_solve<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        u: &[T],
        n: usize,
        b: &[T],
        q: &[T],
        tolerance: T,
        bm: &[T],
        sb: usize,
        gram: &mut [T],
        lambda: &mut [T],
        x: &mut [T],
        tmp: &mut [T],
        diag: &mut [T],
        g_formed: bool,
    ) -> bool {
        let me = b.len();
        let gram = &mut gram[..me * me];
        // The pivot of row c is its squared length outside the span of the rows before it;
        // it must keep more than `tolerance` of the whole (`1 / inv^2` is the pivot).
        for c in 0..me {
            let inv = gram[c * me + c];
            if !(tolerance * diag[c] * inv * inv < T::ONE) {
                return false;
            }
        }
        // g = U^-T q, in x (made with B when `g_formed`).
        if !g_formed {
            x[..n].copy_from_slice(&q[..n]);
            forward_solve(s, u, n, x, 0);
        }
        // lambda = S^-1 (b + B'g).
        let mut j0 = 0;
        while j0 < me {
            let (nv, len) = block::<S, T>(j0, me);
            by_width!(
                nv,
                weighted_rows_into::<S, T, UNPADDED>(s, bm, sb, &x[..n], j0, len, lambda)
            );
            j0 += len;
        }
        for (l, &bc) in lambda[..me].iter_mut().zip(b) {
            *l += bc;
        }
        forward_solve(s, gram, me, lambda, 0);
        backward_solve(s, gram, me, lambda);
        // x = U^-1 (B lambda - g), lambda's padding zero for the padded rows of B.
        lambda[me..sb].fill(T::ZERO);
        gemv(s, bm, sb, n, &lambda[..sb], tmp);
        for (t, &g) in tmp[..n].iter_mut().zip(&x[..n]) {
            *t -= g;
        }
        backward_solve(s, u, n, tmp);
        x[..n].copy_from_slice(&tmp[..n]);
        true
    }

    /// Householder reflector `H = I - tau w w'` (with `w[0] = 1`) mapping `x` to
    /// `(beta, 0, ..., 0)`, `|beta| = norm = |x|`: `x[0]` becomes `beta`, `x[1..]` becomes
    /// `w[1..]`. Returns `tau`. The sign of `beta` is opposite to `x[0]` (no cancellation).
    #[inline(always)]
    pub fn make_reflector<T: Scalar>(x: &mut [T], norm: T) -> T {
        let alpha = x[0];
        let beta = if alpha >= T::ZERO { -norm } else { norm };
        let tau = (beta - alpha) / beta;
        let scale = T::ONE / (alpha - beta);
        for v in &mut x[1..] {
            *v *= scale;
        }
        x[0] = beta;
        tau
    }

    /// Applies reflector `k` (`col`, whose entries after `k` are its vector `w`; the 1 at `k`
    /// is implied) to `y[k..n]`.
    #[inline(always)]
    fn reflect<S: Copy, T: Scalar + Lanes<S>>(s: S, col: &[T], tau: T, k: usize, y: &mut [T]) {
        let n = col.len();
        let w = &col[k + 1..n];
        let (head, tail) = y[k..n].split_at_mut(1);
        let t = tau * (head[0] + dot(s, w, tail));
        head[0] -= t;
        axpy(s, -t, w, tail);
    }

    /// The most vectors a whole `v` is held in by [`reflect_in_registers`].
    const REGISTER_VECTORS: usize = 10;

    /// `count` reflectors applied to `v` (forward, or in reverse order for `Q v`). The
    /// reflectors are the rows of `y` (stride `n`): row `k` is `(0, .., 0, 1, w_k)` with
    /// the 1 at `k`. When `v` fits in [`REGISTER_VECTORS`] vectors it is held in registers
    /// through all of them: one reflector after another through memory, each with a partial
    /// vector at its start and end, was a store-to-load round trip per reflector.
    #[inline(always)]
    fn apply_all_reflectors<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        y: &[T],
        n: usize,
        tau: &[T],
        count: usize,
        v: &mut [T],
        reverse: bool,
    ) {
        if count == 0 {
            return;
        }
        in_registers!(
            n,
            reflect_in_registers::<S, T>(s, y, n, tau, count, v, reverse)
        );
        for i in 0..count {
            let k = if reverse { count - 1 - i } else { i };
            reflect(s, &y[k * n..k * n + n], tau[k], k, v);
        }
    }

    /// [`apply_all_reflectors`] with `v` in `NV` vectors (its last one masked), each
    /// reflector applied over the whole length (its leading zeros included).
    #[inline(always)]
    fn reflect_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        y: &[T],
        n: usize,
        tau: &[T],
        count: usize,
        v: &mut [T],
        reverse: bool,
    ) {
        debug_assert!(NV <= REGISTER_VECTORS);
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        let mut x = T::vload_block::<NV, false>(s, &v[..n], mask);
        let y = &y[..count * n];
        for i in 0..count {
            let k = if reverse { count - 1 - i } else { i };
            let row = T::vload_block::<NV, false>(s, &y[k * n..k * n + n], mask);
            // Two chains for the dot product, so that the adds overlap.
            let (mut even, mut odd) = (T::vzero(s), T::vzero(s));
            for t in 0..NV {
                if t % 2 == 0 {
                    even = T::vmul_add(s, row[t], x[t], even);
                } else {
                    odd = T::vmul_add(s, row[t], x[t], odd);
                }
            }
            let f = T::vsplat(s, tau[k] * T::vsum(s, T::vadd(s, even, odd)));
            for t in 0..NV {
                x[t] = T::vneg_mul_add(s, f, row[t], x[t]);
            }
        }
        T::vstore_block::<NV, false>(s, &mut v[..n], mask, &x);
    }

    #[inline(always)]
    pub fn apply_reflectors<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        y: &[T],
        n: usize,
        tau: &[T],
        count: usize,
        v: &mut [T],
    ) {
        apply_all_reflectors(s, y, n, tau, count, v, false);
    }

    #[inline(always)]
    pub fn apply_reflectors_back<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        y: &[T],
        n: usize,
        tau: &[T],
        count: usize,
        v: &mut [T],
    ) {
        apply_all_reflectors(s, y, n, tau, count, v, true);
    }

    /// The rotation `[c s; -s c]` mapping `(a, b)` to `(h, 0)`, `h = hypot(a, b) >= 0`.
    #[inline(always)]
    pub fn givens<T: Scalar>(a: T, b: T) -> (T, T, T) {
        let h = hypot(a, b);
        (a / h, b / h, h)
    }

    /// `sqrt(a^2 + b^2)` without overflow or harmful underflow: the larger magnitude is
    /// factored out, so only a ratio <= 1 is squared.
    #[inline(always)]
    pub fn hypot<T: Scalar>(a: T, b: T) -> T {
        let (a, b) = (a.abs(), b.abs());
        let (big, small) = if a >= b { (a, b) } else { (b, a) };
        if big == T::ZERO {
            return T::ZERO;
        }
        let ratio = small / big;
        big * (T::ONE + ratio * ratio).sqrt()
    }

    /// Columns `i < k` of a column-major matrix with `len` rows:
    /// `(col_i, col_k) <- (c col_i + s col_k, c col_k - s col_i)`.
    #[inline(always)]
    fn rotate_columns<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        m: &mut [T],
        len: usize,
        i: usize,
        k: usize,
        c: T,
        sn: T,
    ) {
        let (left, right) = m.split_at_mut(k * len);
        let ci = &mut left[i * len..i * len + len];
        let ck = &mut right[..len];
        let w = T::WIDTH;
        let (cv, sv) = (T::vsplat(s, c), T::vsplat(s, sn));
        let mut j = 0;
        while j + w <= len {
            let (x, y) = (load(s, ci, j), load(s, ck, j));
            T::vstore(s, &mut ci[j..], T::vmul_add(s, cv, x, T::vmul(s, sv, y)));
            T::vstore(
                s,
                &mut ck[j..],
                T::vneg_mul_add(s, sv, x, T::vmul(s, cv, y)),
            );
            j += w;
        }
        if j < len {
            let (x, y) = (T::vload_part(s, &ci[j..]), T::vload_part(s, &ck[j..]));
            T::vstore_part(s, &mut ci[j..], T::vmul_add(s, cv, x, T::vmul(s, sv, y)));
            T::vstore_part(
                s,
                &mut ck[j..],
                T::vneg_mul_add(s, sv, x, T::vmul(s, cv, y)),
            );
        }
    }

    #[inline(always)]
    pub fn rotate_into_first<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        d: &mut [T],
        j: &mut [T],
        first: usize,
    ) {
        let len = d.len();
        for i in (first + 1..len).rev() {
            let b = d[i];
            if b == T::ZERO {
                continue;
            }
            let (c, sn, h) = givens(d[i - 1], b);
            d[i - 1] = h;
            d[i] = T::ZERO;
            rotate_columns(s, j, len, i - 1, i, c, sn);
        }
    }

    #[inline(always)]
    pub fn drop_column<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        r: &mut [T],
        n: usize,
        q: usize,
        k: usize,
        j: &mut [T],
        nr: usize,
        offset: usize,
    ) {
        // Shift columns k+1..q one to the left; column c (new index) then has a
        // subdiagonal entry at row c+1.
        for c in k..q - 1 {
            let (dst, src) = r.split_at_mut((c + 1) * n);
            dst[c * n..c * n + c + 2].copy_from_slice(&src[..c + 2]);
        }
        for c in k..q - 1 {
            let a = r[c * n + c];
            let b = r[c * n + c + 1];
            if b == T::ZERO {
                continue;
            }
            let (cs, sn, h) = givens(a, b);
            r[c * n + c] = h;
            r[c * n + c + 1] = T::ZERO;
            // Rows c and c+1 of the remaining columns c+1..q-1.
            for col in c + 1..q - 1 {
                let x = r[col * n + c];
                let y = r[col * n + c + 1];
                r[col * n + c] = cs * x + sn * y;
                r[col * n + c + 1] = cs * y - sn * x;
            }
            rotate_columns(s, j, nr, c - offset, c + 1 - offset, cs, sn);
        }
    }

    #[inline(always)]
    pub fn forward_substitute<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        r: &[T],
        n: usize,
        q: usize,
        inv: Option<&[T]>,
        v: &mut [T],
    ) {
        let pivot = Pivot::of(inv);
        // Four unknowns a step: their columns of R (contiguous) against the solved head in
        // one pass (four independent sums, each vector of the head loaded once), then the
        // 4 x 4 triangle among them. One dot a row made a serial chain of a dot, its
        // horizontal sum and a division per unknown.
        let v = &mut v[..q];
        let mut k0 = 0;
        while k0 + 4 <= q {
            let (head, rest) = v.split_at_mut(k0);
            let rest = &mut rest[..4];
            // Each column down to the diagonal in one slice (one bounds check, not two), its
            // head against the solved head, the rest in the triangle. (Written out: an
            // array::from_fn here is a call that does not inline.)
            let col = |j: usize| &r[(k0 + j) * n..(k0 + j) * n + k0 + j + 1];
            let cols = [col(0), col(1), col(2), col(3)];
            // (The first block has no head: the zero sums the dots of nothing give, without
            // their loop.)
            let sums = if k0 == 0 {
                [T::ZERO; 4]
            } else {
                dots::<S, T, 4>(s, cols, head)
            };
            for j in 0..4 {
                let tri = &cols[j][k0..];
                let mut t = rest[j] - sums[j];
                for i in 0..j {
                    t -= tri[i] * rest[i];
                }
                rest[j] = pivot.over(t, tri[j], k0 + j);
            }
            k0 += 4;
        }
        for k in k0..q {
            let t = v[k] - dot(s, &r[k * n..k * n + k], &v[..k]);
            v[k] = pivot.over(t, r[k * n + k], k);
        }
    }

    #[inline(always)]
    pub fn u_space_normal<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        u: &[T],
        n: usize,
        row: Option<&[T]>,
        sign: T,
        start: usize,
        m: &mut [T],
    ) {
        let m = &mut m[..n];
        match row {
            Some(row) => {
                for (v, &r) in m.iter_mut().zip(&row[..n]) {
                    *v = sign * r;
                }
            }
            None => {
                m.fill(T::ZERO);
                m[start] = sign;
            }
        }
        forward_solve(s, u, n, m, start);
    }

    #[inline(always)]
    pub fn range_step<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        u: &[T],
        n: usize,
        row: Option<&[T]>,
        sign: T,
        start: usize,
        basis: bool,
        rows: &[T],
        q: usize,
        r: &[T],
        inv: Option<&[T]>,
        m_p: &mut [T],
        d: &mut [T],
        dual_step: &mut [T],
        z: &mut [T],
    ) -> (T, T) {
        let m_p = &mut m_p[..n];
        u_space_normal(s, u, n, row, sign, start, m_p);
        let m_norm = norm2(s, m_p);
        // With Q, d = Q' m_p: independent sums. With M, d = R^-T M' m_p: the products,
        // then a serial chain of a dot and a horizontal sum an unknown.
        gemv(s, rows, n, q, m_p, d);
        if !basis {
            forward_substitute(s, r, n, q, inv, d);
        }
        dual_step[..q].copy_from_slice(&d[..q]);
        if q >= n {
            back_substitute(s, r, n, q, inv, dual_step);
            return (m_norm, T::ZERO);
        }
        // v = m_p - Q d needs d alone, so that it, its length and z = U^-1 v run beside
        // the back substitution for the dual step (through M, v = m_p - M dual_step
        // waits on it).
        let v = &mut z[..n];
        if !basis {
            back_substitute(s, r, n, q, inv, dual_step);
        }
        let coefficients = if basis { &d[..q] } else { &dual_step[..q] };
        combine_columns(s, rows, n, coefficients, v);
        for (t, m) in v.iter_mut().zip(m_p.iter_mut()) {
            *t = *m - *t;
            if basis {
                // m_p's row becomes v, Q's next column once scaled (`Work::add_constraint`).
                *m = *t;
            }
        }
        let v_norm = norm2(s, v);
        if basis {
            back_substitute(s, r, n, q, inv, dual_step);
        }
        // (A step always follows unless the row is dependent, when it is a few wasted
        // flops and the loop starts over by the QR.)
        backward_solve(s, u, n, v);
        (m_norm, v_norm)
    }

    /// `rows <- R^-T rows` for the `q` rows of `rows` (stride `n`) and the leading `q x q`
    /// block of `R` (stride `n`, its diagonal as values): with `M = Q R`, `M`'s columns
    /// (the rows) become those of `Q` (row `k` is `(m_k - sum_{i<k} R_ik q_i) / R_kk`).
    #[inline(always)]
    pub fn rows_to_basis<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        r: &[T],
        n: usize,
        q: usize,
        rows: &mut [T],
    ) {
        if n == 0 {
            return;
        }
        in_registers!(n, rows_to_basis_in_registers::<S, T>(s, r, n, q, rows));
        for k in 0..q {
            let (done, rest) = rows.split_at_mut(k * n);
            let row = &mut rest[..n];
            for (i, basis) in done.chunks_exact(n).enumerate() {
                let c = r[k * n + i];
                if c != T::ZERO {
                    axpy(s, -c, basis, row);
                }
            }
            let inv = T::ONE / r[k * n + k];
            for v in row.iter_mut() {
                *v *= inv;
            }
        }
    }

    /// [`rows_to_basis`] with a row of `NV` vectors (the last one masked) in registers: the
    /// rows before it taken off whole, two sets of sums in turn (consecutive terms do not
    /// wait on each other), then the scaling; one store a row.
    #[inline(always)]
    fn rows_to_basis_in_registers<S: Copy, T: Scalar + Lanes<S>, const NV: usize>(
        s: S,
        r: &[T],
        n: usize,
        q: usize,
        rows: &mut [T],
    ) {
        let mask = T::vmask(s, n - (NV - 1) * T::WIDTH);
        for k in 0..q {
            let (done, rest) = rows.split_at_mut(k * n);
            let row = &mut rest[..n];
            let mut acc = [
                load_block::<S, T, NV, false>(s, row, mask),
                [T::vzero(s); NV],
            ];
            for (i, basis) in done.chunks_exact(n).enumerate() {
                let c = T::vsplat(s, r[k * n + i]);
                let sums = &mut acc[i % 2];
                for (t, a) in sums.iter_mut().enumerate() {
                    *a = T::vneg_mul_add(s, c, vector_of_block::<S, T, NV>(s, basis, t, mask), *a);
                }
            }
            let inv = T::vsplat(s, T::ONE / r[k * n + k]);
            let mut out = acc[0];
            for (o, &b) in out.iter_mut().zip(&acc[1]) {
                *o = T::vmul(s, T::vadd(s, *o, b), inv);
            }
            store_block::<S, T, NV, false>(s, row, mask, &out);
        }
    }

    /// The most entries of a `B` that [`b_to_columns`] copies out onto the stack (1 KB in
    /// `f64`).
    const SMALL_B: usize = 128;

    #[inline(always)]
    pub fn b_to_columns<S: Copy, T: Scalar + Lanes<S>>(
        _s: S,
        n: usize,
        me: usize,
        scratch: &mut [T],
    ) {
        let sb = padded_b::<S, T>(n, me).unwrap_or(me);
        let m = &mut scratch[..n * n];
        assert!(me <= n);
        // A small B is copied out whole and its columns gathered back as rows: the moves in
        // place below were a memmove call a row and a swap an entry (3.7 % of the
        // instructions of dense 12/6/10, whose 12 x 6 B this takes).
        if n * sb <= SMALL_B {
            let mut copy = [T::ZERO; SMALL_B];
            let copy = &mut copy[..n * sb];
            copy.copy_from_slice(&m[..n * sb]);
            // Four columns at a time, then two, then one: each row of the copy is sliced
            // once for all of them (one at a time, the loop spent 8.5 instructions an
            // entry on its own counting).
            let (mut c, mut rest) = (0, &mut m[..me * n]);
            while me - c >= 4 {
                let (rows, tail) = rest.split_at_mut(4 * n);
                let (r0, rows) = rows.split_at_mut(n);
                let (r1, rows) = rows.split_at_mut(n);
                let (r2, r3) = rows.split_at_mut(n);
                let outs = r0.iter_mut().zip(r1).zip(r2.iter_mut().zip(r3));
                for (((v0, v1), (v2, v3)), from) in outs.zip(copy.chunks_exact(sb)) {
                    let f = &from[c..c + 4];
                    (*v0, *v1, *v2, *v3) = (f[0], f[1], f[2], f[3]);
                }
                (c, rest) = (c + 4, tail);
            }
            if me - c >= 2 {
                let (rows, tail) = rest.split_at_mut(2 * n);
                let (r0, r1) = rows.split_at_mut(n);
                for ((v0, v1), from) in r0.iter_mut().zip(r1).zip(copy.chunks_exact(sb)) {
                    let f = &from[c..c + 2];
                    (*v0, *v1) = (f[0], f[1]);
                }
                (c, rest) = (c + 2, tail);
            }
            if me > c {
                for (v, from) in rest.iter_mut().zip(copy.chunks_exact(sb)) {
                    *v = from[c];
                }
            }
            return;
        }
        // Rows to stride n, the last first (a row's new place is never below its old one,
        // nor inside a row not yet moved).
        if sb != n {
            for i in (1..n).rev() {
                m.copy_within(i * sb..i * sb + me, i * n);
            }
        }
        // Then the leading n x me block transposed across the diagonal of the n x n square:
        // row c's entries right of the diagonal trade places with column c's below it, the
        // rows below taken as whole rows (no index checked per entry: with `swap` at two
        // computed indices, half of the 12 instructions an entry were bounds checks).
        for c in 0..me {
            let (top, below) = m.split_at_mut((c + 1) * n);
            let right = &mut top[c * n + c + 1..];
            for (v, row) in right.iter_mut().zip(below.chunks_exact_mut(n)) {
                core::mem::swap(v, &mut row[c]);
            }
        }
    }

    #[inline(always)]
    pub fn back_substitute<S: Copy, T: Scalar + Lanes<S>>(
        s: S,
        r: &[T],
        n: usize,
        q: usize,
        inv: Option<&[T]>,
        v: &mut [T],
    ) {
        let pivot = Pivot::of(inv);
        in_registers!(q, backward_in_registers::<S, T>(s, r, n, q, v, pivot));
        for k in (0..q).rev() {
            let vk = pivot.over(v[k], r[k * n + k], k);
            v[k] = vk;
            if vk != T::ZERO {
                axpy(s, -vk, &r[k * n..k * n + k], &mut v[..k]);
            }
        }
    }
}

/// Kernel loops for profilers (`cargo test --release -p qp-dual --lib kernel_loop --
/// --ignored`, under callgrind): each runs one kernel many times on an MO-sized problem
/// (26 variables, 18 equalities). Not run by default; they assert nothing of speed.
#[cfg(test)]
#[allow(non_snake_case)]
mod profile {
    extern crate std;
    use super::*;
    use crate::simd::SimdLevel;
    use std::vec;
    use std::vec::Vec;

    const REPS: usize = 10_000;

    /// Sizes from `QP_N` and `QP_ME` (default 26 and 18, the MO-QP's).
    fn sizes() -> (usize, usize) {
        let get = |k: &str, d: usize| {
            std::env::var(k)
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(d)
        };
        (get("QP_N", 26), get("QP_ME", 18))
    }

    fn data() -> (Vec<f64>, Vec<f64>) {
        let (N, ME) = sizes();
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let m: Vec<f64> = (0..N * N).map(|_| rnd()).collect();
        let mut p = vec![0.0; N * N];
        for i in 0..N {
            for j in 0..N {
                p[i * N + j] = (0..N).map(|k| m[i * N + k] * m[j * N + k]).sum::<f64>();
            }
            p[i * N + i] += 1.0;
        }
        let a: Vec<f64> = (0..ME * N).map(|_| rnd()).collect();
        (p, a)
    }

    /// Prints the median time per call of `f` over batches (ad-hoc measurement only).
    fn report(name: &str, mut f: impl FnMut()) {
        let mut times: Vec<f64> = (0..21)
            .map(|_| {
                let start = std::time::Instant::now();
                for _ in 0..REPS / 20 {
                    f();
                }
                start.elapsed().as_nanos() as f64 / (REPS / 20) as f64
            })
            .collect();
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        std::println!(
            "{name}: {:.0} ns per call (median of 21 batches)",
            times[10]
        );
    }

    fn env_level() -> Kernels {
        let level = match std::env::var("QP_SIMD").as_deref() {
            Ok("portable") => SimdLevel::Portable,
            Ok("avx2") => SimdLevel::Avx2,
            _ => SimdLevel::Auto,
        };
        Kernels {
            isa: Isa::select(level),
        }
    }

    #[test]
    #[ignore]
    fn kernel_loop_cholesky() {
        let (N, _) = sizes();
        let (p, _) = data();
        let k = env_level();
        let mut u = vec![0.0; N * N];
        report("cholesky", || {
            k.cholesky(std::hint::black_box(&p), N, 0.0, &mut u, 1e-12)
                .unwrap();
        });
    }

    #[test]
    #[ignore]
    fn kernel_loop_equality_qr() {
        let (N, ME) = sizes();
        let (p, a) = data();
        let k = env_level();
        let mut u = vec![0.0; N * N];
        k.cholesky(&p, N, 0.0, &mut u, 1e-12).unwrap();
        let (mut r, mut scratch) = (vec![0.0; N * N], vec![0.0; N * N]);
        let (mut tau, mut norms, mut acc) = (vec![0.0; N], vec![0.0; N], vec![false; ME]);
        let mut tails = vec![0.0; N];
        report("equality_qr", || {
            let q = k.equality_qr(
                &u,
                N,
                std::hint::black_box(&a),
                &mut r,
                &mut tau,
                &mut acc,
                1e-10,
                &mut scratch,
                &mut norms,
                &mut tails,
            );
            assert_eq!(q, ME);
        });
    }

    #[test]
    #[ignore]
    fn kernel_loop_solves() {
        let (N, _) = sizes();
        let (p, a) = data();
        let k = env_level();
        let mut u = vec![0.0; N * N];
        k.cholesky(&p, N, 0.0, &mut u, 1e-12).unwrap();
        let mut v = vec![0.0; N];
        report("forward + backward solve", || {
            v.copy_from_slice(&a[..N]);
            k.forward_solve(&u, N, std::hint::black_box(&mut v), 0);
            k.backward_solve(&u, N, std::hint::black_box(&mut v));
        });
    }
}

#[cfg(test)]
mod agreement;
