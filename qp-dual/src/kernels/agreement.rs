//! Every kernel on every instruction set this CPU has, in both precisions, against plain
//! scalar arithmetic in f64 (the reference) or against an identity it must satisfy
//! (`U'U = P`, `QR = B`, rotations preserving a product). This is the test of the
//! `unsafe` intrinsics in `simd.rs`: a wrong mask, load or lane order shows up here as a
//! wrong number, at every length from 1 to past two vectors of the widest ISA.

extern crate std;
use super::*;
use std::format;
use std::string::String;
use std::vec;
use std::vec::Vec;

/// Lengths that cover: shorter than a vector, exact multiples of 2, 4, 8 and 16 lanes, and
/// every remainder of the widest (16 f32 lanes under AVX-512); above 40, the triangular
/// solves' and reflectors' general loops for v too long for registers (AVX2, portable).
const LENGTHS: &[usize] = &[
    1, 2, 3, 4, 5, 7, 8, 9, 12, 15, 16, 17, 23, 24, 26, 31, 32, 33, 38, 40, 41, 45,
];

struct Rng(u64);

impl Rng {
    /// Uniform in [-1, 1).
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn vec<T: Real>(&mut self, len: usize) -> Vec<T> {
        (0..len).map(|_| T::from_f64(self.next())).collect()
    }
}

fn isas() -> Vec<Kernels> {
    Isa::available().map(|isa| Kernels { isa }).collect()
}

fn f64s<T: Real>(x: &[T]) -> Vec<f64> {
    x.iter().map(|v| v.to_f64()).collect()
}

/// A relative tolerance of `factor` roundings of `T` over sums of `len` terms.
fn tol<T: Real>(len: usize, factor: f64) -> f64 {
    factor * (len as f64 + 4.0) * T::EPSILON.to_f64()
}

fn close(what: &str, got: f64, want: f64, scale: f64, tol: f64) -> Result<(), String> {
    if (got - want).abs() <= tol * scale.max(f64::MIN_POSITIVE) || got == want {
        Ok(())
    } else {
        Err(format!(
            "{what}: got {got:e}, want {want:e} (scale {scale:e}, tol {tol:e})"
        ))
    }
}

fn close_all(what: &str, got: &[f64], want: &[f64], scale: f64, tol: f64) -> Result<(), String> {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        close(&format!("{what}[{i}]"), *g, *w, scale, tol)?;
    }
    Ok(())
}

/// Runs `check` for every ISA and every length, panicking with the first failure named by
/// ISA, precision and length.
fn for_all(name: &str, precision: &str, check: fn(Kernels, usize, &mut Rng) -> Result<(), String>) {
    for k in isas() {
        for &n in LENGTHS {
            let mut rng = Rng(n as u64 * 7919 + 1);
            if let Err(e) = check(k, n, &mut rng) {
                panic!("{name} on {:?} in {precision}, n = {n}: {e}", k.isa);
            }
        }
    }
}

/// The checks are written once, generic over the precision; these two functions pick the
/// instance (a `fn` pointer cannot be generic).
macro_rules! both {
    ($name:ident, $body:ident) => {
        #[test]
        fn $name() {
            for_each_precision(stringify!($name), $body::<f64>, $body::<f32>);
        }
    };
}

type Check = fn(Kernels, usize, &mut Rng) -> Result<(), String>;

fn for_each_precision(name: &str, f64_check: Check, f32_check: Check) {
    for_all(name, "f64", f64_check);
    for_all(name, "f32", f32_check);
}

fn vector_ops<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let x: Vec<T> = rng.vec(n);
    let y: Vec<T> = rng.vec(n);
    let (xf, yf) = (f64s(&x), f64s(&y));
    let abs_dot: f64 = xf.iter().zip(&yf).map(|(a, b)| (a * b).abs()).sum();
    let want: f64 = xf.iter().zip(&yf).map(|(a, b)| a * b).sum();
    close(
        "dot",
        k.dot(&x, &y).to_f64(),
        want,
        abs_dot,
        tol::<T>(n, 2.0),
    )?;

    let norm: f64 = xf.iter().map(|a| a * a).sum::<f64>().sqrt();
    close("norm2", k.norm2(&x).to_f64(), norm, norm, tol::<T>(n, 2.0))?;
    // Scaled far beyond the range of a plain sum of squares.
    // Subnormal entries too (1e-310 in f64, 1e-40 in f32): 1 / max|x| overflows there.
    for scale in [1e200, 1e-200, 1e30, 1e-30, 1e-310, 1e-40] {
        let s = T::from_f64(scale);
        if s == T::ZERO || !s.is_finite() {
            continue; // beyond the range of T
        }
        let xs: Vec<T> = x.iter().map(|&v| v * s).collect();
        let want = scale
            * f64s(&xs)
                .iter()
                .map(|a| (a / scale).powi(2))
                .sum::<f64>()
                .sqrt();
        close(
            &format!("norm2 scaled {scale:e}"),
            k.norm2(&xs).to_f64(),
            want,
            want,
            tol::<T>(n, 4.0),
        )?;
    }

    let alpha = T::from_f64(rng.next());
    let mut z = y.clone();
    k.axpy(alpha, &x, &mut z);
    for i in 0..n {
        let want = yf[i] + alpha.to_f64() * xf[i];
        close("axpy", z[i].to_f64(), want, 2.0, tol::<T>(1, 2.0))?;
    }

    let max = xf.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    close("max_abs", k.max_abs(&x).to_f64(), max, max, 0.0)?;
    if !k.all_finite(&x) {
        return Err("all_finite: false on finite data".into());
    }
    for bad in [T::INFINITY, T::NEG_INFINITY, T::from_f64(f64::NAN)] {
        for pos in [0, n / 2, n - 1] {
            let mut w = x.clone();
            w[pos] = bad;
            if k.all_finite(&w) {
                return Err(format!("all_finite: true with {bad:?} at {pos}"));
            }
        }
    }
    if k.max_abs::<T>(&[]) != T::ZERO {
        return Err("max_abs of nothing is not 0".into());
    }
    Ok(())
}
both!(dot_norm_axpy_max_finite, vector_ops);

fn products<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let rows = n / 2 + 3;
    let m: Vec<T> = rng.vec(rows * n);
    let x: Vec<T> = rng.vec(n);
    let y: Vec<T> = rng.vec(rows);
    let (mf, xf, yf) = (f64s(&m), f64s(&x), f64s(&y));
    let t = tol::<T>(n, 2.0);

    let mut out = vec![T::ZERO; rows];
    k.row_norms(&m, n, rows, &mut out);
    for i in 0..rows {
        let want = mf[i * n..i * n + n]
            .iter()
            .map(|a| a * a)
            .sum::<f64>()
            .sqrt();
        close("row_norms", out[i].to_f64(), want, want, t)?;
    }
    // Rows whose squares overflow or underflow take the scaled norm, in registers and not.
    let (big, tiny) = if T::EPSILON.to_f64() < 1e-10 {
        (1e200, 1e-200)
    } else {
        (1e30, 1e-30)
    };
    let mut scaled = m.clone();
    for (i, f) in [(0, big), (rows - 1, tiny)] {
        for v in &mut scaled[i * n..i * n + n] {
            *v *= T::from_f64(f);
        }
    }
    k.row_norms(&scaled, n, rows, &mut out);
    for (i, f) in [(0, big), (rows - 1, tiny)] {
        let want = mf[i * n..i * n + n]
            .iter()
            .map(|a| a * a)
            .sum::<f64>()
            .sqrt();
        close("scaled row_norms", out[i].to_f64() / f, want, want, t)?;
    }

    k.gemv(&m, n, rows, &x, &mut out);
    for i in 0..rows {
        let row = &mf[i * n..i * n + n];
        let want: f64 = row.iter().zip(&xf).map(|(a, b)| a * b).sum();
        let want_abs: f64 = row.iter().zip(&xf).map(|(a, b)| (a * b).abs()).sum();
        close("gemv", out[i].to_f64(), want, want_abs, t)?;
    }

    // Column-major m with stride n, `rows` columns; `out` overwritten (its old NaNs gone)
    // and nothing written past its n entries.
    let mut out = vec![T::from_f64(f64::NAN); n + 3];
    k.combine_columns(&m, n, &y, &mut out);
    if !out[n..].iter().all(|v| v.is_nan()) {
        return Err(format!("combine_columns wrote past {n} entries"));
    }
    let mut none = vec![T::from_f64(f64::NAN); n];
    k.combine_columns(&m, n, &[], &mut none);
    if !none.iter().all(|&v| v == T::ZERO) {
        return Err("combine_columns of no columns is not zero".into());
    }
    for i in 0..n {
        let terms: Vec<f64> = (0..rows).map(|c| yf[c] * mf[c * n + i]).collect();
        let want: f64 = terms.iter().sum();
        let scale: f64 = terms.iter().map(|v| v.abs()).sum();
        close("combine_columns", out[i].to_f64(), want, scale, t)?;
    }
    let _ = yf;
    Ok(())
}
both!(row_norms_and_matrix_vector_products, products);

/// The final check's sums against f64 sums of the same terms: the objective, the maxima of
/// the residual and of its absolute terms, with and without `x` and the rows, multipliers
/// with exact zeros (skipped rows) among them; an infinite multiplier makes the sums
/// infinite, and the flags say so.
fn dual_residuals<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    dual_residuals_of::<T>(k, n, rng)?;
    // Past the sums in registers on every instruction set (16 f32 lanes, 7 vectors).
    if n == LENGTHS[LENGTHS.len() - 1] {
        dual_residuals_of::<T>(k, 4 * n, rng)?;
    }
    Ok(())
}

fn dual_residuals_of<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let (me, mi) = (n / 2 + 1, n / 3 + 2);
    let mut p: Vec<T> = rng.vec(n * n);
    for i in 0..n {
        for j in 0..i {
            p[i * n + j] = p[j * n + i];
        }
    }
    let (q, a, c, x): (Vec<T>, Vec<T>, Vec<T>, Vec<T>) =
        (rng.vec(n), rng.vec(me * n), rng.vec(mi * n), rng.vec(n));
    let (mut y_eq, mut y_ineq, y_bounds): (Vec<T>, Vec<T>, Vec<T>) =
        (rng.vec(me), rng.vec(mi), rng.vec(n));
    y_eq[0] = T::ZERO;
    y_ineq[mi - 1] = T::ZERO;
    let prob = Problem {
        n,
        p: &p,
        q: &q,
        a: &a,
        b: &[],
        c: &c,
        l: &[],
        u: &[],
        lb: &[],
        ub: &[],
    };
    // Reference sums in f64 of the rows of `m` weighted by `w`.
    let add = |res: &mut [f64], abs: &mut [f64], m: &[T], w: &[T]| {
        for (row, &wk) in m.chunks_exact(n).zip(w) {
            for j in 0..n {
                let term = wk.to_f64() * row[j].to_f64();
                res[j] += term;
                abs[j] += term.abs();
            }
        }
    };
    let reference = |with_x: bool, y_eq: &[T], y_ineq: &[T], bounds: bool| {
        let (mut res, mut abs, mut objective) = (vec![0.0; n], vec![0.0; n], 0.0);
        if with_x {
            add(&mut res, &mut abs, &p, &x);
            for j in 0..n {
                objective += x[j].to_f64() * (0.5 * res[j] + q[j].to_f64());
                res[j] += q[j].to_f64();
                abs[j] += q[j].to_f64().abs();
            }
        }
        add(&mut res, &mut abs, &a, y_eq);
        add(&mut res, &mut abs, &c, y_ineq);
        if bounds {
            for j in 0..n {
                res[j] += y_bounds[j].to_f64();
                abs[j] += y_bounds[j].to_f64().abs();
            }
        }
        let max = |v: &[f64]| v.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        (objective, max(&res), max(&abs))
    };
    let t = tol::<T>(n + me + mi, 4.0);
    let (mut res, mut abs) = (vec![T::ZERO; n], vec![T::ZERO; n]);
    for (with_x, bounds) in [(true, true), (true, false), (false, true)] {
        let x_in = with_x.then_some(&x[..]);
        let b_in = bounds.then_some(&y_bounds[..]);
        let got = k.dual_residual(&prob, x_in, &y_eq, &y_ineq, b_in, true, &mut res, &mut abs);
        let (objective, residual, scale) = reference(with_x, &y_eq, &y_ineq, bounds);
        let what = |w: &str| format!("{w} (x {with_x}, bounds {bounds})");
        close(
            &what("objective"),
            got.objective.to_f64(),
            objective,
            scale * (n as f64),
            t,
        )?;
        close(&what("residual"), got.residual.to_f64(), residual, scale, t)?;
        close(&what("scale"), got.scale.to_f64(), scale, scale, t)?;
        if !(got.residual_finite && got.scale_finite) {
            return Err(what("finite sums called not finite"));
        }
    }
    // The objective alone: the rest left at zero.
    let mut with_x = |y_eq: &[T], rows: bool| {
        k.dual_residual(
            &prob,
            Some(&x),
            y_eq,
            &y_ineq,
            None,
            rows,
            &mut res,
            &mut abs,
        )
    };
    let got = with_x(&y_eq, false);
    let (objective, _, scale) = reference(true, &[], &[], false);
    let t_objective = scale * (n as f64);
    close(
        "objective alone",
        got.objective.to_f64(),
        objective,
        t_objective,
        t,
    )?;
    if got.residual != T::ZERO || got.scale != T::ZERO || !got.residual_finite {
        return Err(format!("without rows: {got:?}"));
    }
    // An infinite multiplier: both sums infinite (or NaN) where its row is nonzero.
    y_eq[me - 1] = T::INFINITY;
    let got = with_x(&y_eq, true);
    if got.residual_finite || got.scale_finite {
        return Err(format!("an infinite multiplier: {got:?}"));
    }
    Ok(())
}
both!(dual_residual_is_the_sums_of_the_final_check, dual_residuals);

/// Rows of no entries (a problem with no variables) have products 0, whatever the number of
/// rows: the four-row blocks must not skip any.
#[test]
fn products_of_empty_rows_are_zero() {
    for k in isas() {
        for rows in 0..10 {
            let mut out = vec![f64::NAN; rows];
            k.gemv(&[], 0, rows, &[], &mut out);
            assert!(out.iter().all(|&v| v == 0.0), "gemv, {rows} rows: {out:?}");
        }
    }
}

/// A random symmetric positive definite `n x n` (row-major) with condition about 1e2,
/// with an exact zero block when `n > 6` (the structure the kernels skip).
fn spd<T: Real>(n: usize, rng: &mut Rng) -> Vec<T> {
    let m: Vec<f64> = (0..n * n).map(|_| rng.next()).collect();
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            p[i * n + j] = (0..n).map(|k| m[i * n + k] * m[j * n + k]).sum::<f64>() / n as f64;
        }
        p[i * n + i] += 0.05;
    }
    if n > 6 {
        let h = n / 2;
        for i in 0..h {
            for j in h..n {
                p[i * n + j] = 0.0;
                p[j * n + i] = 0.0;
            }
        }
    }
    p.into_iter().map(T::from_f64).collect()
}

/// `U` as a dense f64 upper triangle from the kernels' storage (reciprocal diagonal).
fn upper<T: Real>(u: &[T], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        out[i * n + i] = 1.0 / u[i * n + i].to_f64();
        for j in i + 1..n {
            out[i * n + j] = u[i * n + j].to_f64();
        }
    }
    out
}

fn cholesky_and_solves<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let p: Vec<T> = spd(n, rng);
    let shift = T::from_f64(0.01);
    let mut u = vec![T::ZERO; n * n];
    k.cholesky(&p, n, shift, &mut u, T::from_f64(1e-12))
        .map_err(|(i, v)| format!("cholesky failed at pivot {i} ({v:?})"))?;
    let uf = upper(&u, n);
    let pmax = f64s(&p).iter().fold(0.0f64, |m, v| m.max(v.abs())) + 0.01;
    let t = tol::<T>(n, 8.0);
    for i in 0..n {
        for j in 0..n {
            let want = p[i * n + j].to_f64() + if i == j { shift.to_f64() } else { 0.0 };
            let got: f64 = (0..n).map(|l| uf[l * n + i] * uf[l * n + j]).sum();
            close(&format!("(U'U)[{i},{j}]"), got, want, pmax, t)?;
            // L = U' is stored in the strict lower triangle too.
            if j < i {
                close(
                    &format!("L[{i},{j}]"),
                    u[i * n + j].to_f64(),
                    uf[j * n + i],
                    1.0,
                    0.0,
                )?;
            }
        }
    }
    // A non-positive-definite matrix is refused at the right pivot.
    let mut bad = p.clone();
    let last = n - 1;
    bad[last * n + last] = T::from_f64(-1.0);
    match k.cholesky(&bad, n, T::ZERO, &mut u, T::from_f64(1e-12)) {
        Err((i, v)) if i == last && v.to_f64() < 0.0 => {}
        other => {
            return Err(format!(
                "cholesky of a matrix whose last pivot is negative gave {other:?}"
            ))
        }
    }
    // So is one whose first pivot of a pair (even index) or second (odd) is zero.
    for at in [0, 1, n / 2].into_iter().filter(|&at| at < n) {
        let mut bad = p.clone();
        for j in 0..n {
            bad[at * n + j] = T::ZERO;
            bad[j * n + at] = T::ZERO;
        }
        match k.cholesky(&bad, n, T::ZERO, &mut u, T::from_f64(1e-12)) {
            Err((i, _)) if i == at => {}
            other => return Err(format!("cholesky with row {at} zero gave {other:?}")),
        }
    }
    k.cholesky(&p, n, shift, &mut u, T::from_f64(1e-12))
        .unwrap();

    // forward: v <- U^-T v, so U' v_out = v_in; leading zeros skipped.
    let start = n / 3;
    let mut rhs: Vec<T> = rng.vec(n);
    for v in &mut rhs[..start] {
        *v = T::ZERO;
    }
    let mut v = rhs.clone();
    k.forward_solve(&u, n, &mut v, start);
    let vf = f64s(&v);
    let norm_v = vf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let unorm = uf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..n {
        let got: f64 = (0..n).map(|l| uf[l * n + i] * vf[l]).sum();
        close(
            "U' (U^-T v)",
            got,
            rhs[i].to_f64(),
            unorm * norm_v * n as f64 + 1.0,
            t,
        )?;
    }
    let mut v = rhs.clone();
    k.backward_solve(&u, n, &mut v);
    let vf = f64s(&v);
    let norm_v = vf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..n {
        let got: f64 = (0..n).map(|l| uf[i * n + l] * vf[l]).sum();
        close(
            "U (U^-1 v)",
            got,
            rhs[i].to_f64(),
            unorm * norm_v * n as f64 + 1.0,
            t,
        )?;
    }
    Ok(())
}
both!(
    cholesky_reconstructs_and_triangular_solves_invert,
    cholesky_and_solves
);

/// A block-diagonal `P` of blocks of 5, 1, 2, 3, 5, ... rows (odd and even sizes, so pairs
/// and single rows, and rows whose first nonzero is past a pair's start): the factor
/// reconstructs `P` and keeps the zero blocks exactly zero; and of failing pivots in
/// different blocks, the one named is the first in order.
fn cholesky_of_blocks<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let mut starts = vec![0];
    for size in [5, 1, 2, 3].into_iter().cycle() {
        let at = *starts.last().unwrap();
        if at >= n {
            break;
        }
        starts.push((at + size).min(n));
    }
    let block_of = |i: usize| starts.iter().rposition(|&s| s <= i).unwrap();
    let dense: Vec<T> = spd(n, rng);
    let p: Vec<T> = (0..n * n)
        .map(|e| {
            let (i, j) = (e / n, e % n);
            if block_of(i) == block_of(j) {
                dense[e]
            } else {
                T::ZERO
            }
        })
        .collect();
    let mut u = vec![T::ZERO; n * n];
    k.cholesky(&p, n, T::ZERO, &mut u, T::from_f64(1e-12))
        .map_err(|(i, v)| format!("cholesky failed at pivot {i} ({v:?})"))?;
    let uf = upper(&u, n);
    let pmax = f64s(&p).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let t = tol::<T>(n, 8.0);
    for i in 0..n {
        for j in 0..n {
            let got: f64 = (0..n).map(|l| uf[l * n + i] * uf[l * n + j]).sum();
            close(
                &format!("(U'U)[{i},{j}]"),
                got,
                p[i * n + j].to_f64(),
                pmax,
                t,
            )?;
            if block_of(i) != block_of(j) && u[i * n + j] != T::ZERO {
                return Err(format!(
                    "U/L[{i},{j}] outside the blocks is {:?}",
                    u[i * n + j]
                ));
            }
        }
    }
    // A negative pivot at the end of the first block, and at the start of every later one.
    if starts.len() < 3 {
        return Ok(());
    }
    let first = starts[1] - 1;
    let mut bad = p.clone();
    for &at in core::iter::once(&first).chain(&starts[1..starts.len() - 1]) {
        bad[at * n + at] = T::from_f64(-1.0);
    }
    match k.cholesky(&bad, n, T::ZERO, &mut u, T::from_f64(1e-12)) {
        Err((i, v)) if i == first && v.to_f64() < 0.0 => Ok(()),
        other => Err(format!(
            "negative pivots at {first} and {:?}: {other:?}",
            &starts[1..starts.len() - 1]
        )),
    }
}
both!(cholesky_of_block_diagonal_matrices, cholesky_of_blocks);

fn qr_and_reflectors<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let p: Vec<T> = spd(n, rng);
    let mut u = vec![T::ZERO; n * n];
    k.cholesky(&p, n, T::ZERO, &mut u, T::from_f64(1e-12))
        .unwrap();
    // More rows than variables for n <= 5 (the batched path for me > n), and one row a
    // copy of another (dependent: refused).
    let me = if n <= 5 { n + 2 } else { (3 * n) / 4 };
    let mut a: Vec<T> = rng.vec(me * n);
    if me >= 3 {
        let (first, rest) = a.split_at_mut(n);
        rest[n..2 * n].copy_from_slice(first);
    }
    let (mut r, mut scratch) = (vec![T::ZERO; n * n], vec![T::ZERO; n * n]);
    let (mut tau, mut norms, mut tails) = (vec![T::ZERO; n], vec![T::ZERO; n], vec![T::ZERO; n]);
    let mut accepted = vec![false; me];
    let dependency = T::from_f64(T::DEFAULT_DEPENDENCY.max(1e3 * T::EPSILON.to_f64()));
    let q = k.equality_qr(
        &u,
        n,
        &a,
        &mut r,
        &mut tau,
        &mut accepted,
        dependency,
        &mut scratch,
        &mut norms,
        &mut tails,
    );
    if q != accepted.iter().filter(|&&b| b).count() || q > n {
        return Err(format!("q = {q} against {accepted:?}"));
    }
    if me >= 3 && accepted[2] {
        return Err("the copy of row 0 was accepted".into());
    }
    if q < me.min(n) - usize::from(me >= 3) {
        return Err(format!("only {q} of {me} rows accepted (n = {n})"));
    }
    let uf = upper(&u, n);
    let t = tol::<T>(n, 64.0);
    // The reflectors as whole rows `(0, .., 0, 1, w_k)`, as the solver keeps them.
    let mut y = vec![T::ZERO; q * n];
    for (c, row) in y.chunks_exact_mut(n).enumerate() {
        row[c] = T::ONE;
        row[c + 1..].copy_from_slice(&r[c * n + c + 1..c * n + n]);
    }
    let r_rows = y;
    // Column c of R, taken back through Q, is U^-T a_row for the c-th accepted row.
    for (c, row) in (0..me).filter(|&i| accepted[i]).enumerate() {
        let mut col = vec![T::ZERO; n];
        col[..=c].copy_from_slice(&r[c * n..c * n + c + 1]);
        k.apply_reflectors_back(&r_rows, n, &tau, q, &mut col);
        let b = f64s(&col);
        // U' b = a_row.
        let scale = a[row * n..row * n + n]
            .iter()
            .fold(1.0f64, |m, v| m.max(v.to_f64().abs()));
        for i in 0..n {
            let got: f64 = (0..n).map(|l| uf[l * n + i] * b[l]).sum();
            close(
                &format!("U' Q R[:, {c}] against row {row}"),
                got,
                a[row * n + i].to_f64(),
                scale * 10.0,
                t,
            )?;
        }
    }
    // Q' then Q is the identity; Q' preserves the norm.
    let x: Vec<T> = rng.vec(n);
    let mut y = x.clone();
    k.apply_reflectors(&r_rows, n, &tau, q, &mut y);
    let (nx, ny) = (k.norm2(&x).to_f64(), k.norm2(&y).to_f64());
    close("|Q'x|", ny, nx, nx, t)?;
    k.apply_reflectors_back(&r_rows, n, &tau, q, &mut y);
    close_all("Q Q' x", &f64s(&y), &f64s(&x), nx, t)?;
    Ok(())
}
both!(equality_qr_factors_u_inverse_transpose_a, qr_and_reflectors);

fn normal_equations<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let p: Vec<T> = spd(n, rng);
    let mut u = vec![T::ZERO; n * n];
    k.cholesky(&p, n, T::ZERO, &mut u, T::from_f64(1e-12))
        .unwrap();
    // 1 to n rows, kept well apart (3 added to each row's own entry).
    let me = (3 * n).div_ceil(4);
    let mut a: Vec<T> = rng.vec(me * n);
    for c in 0..me {
        a[c * n + c] += T::from_f64(3.0);
    }
    let (b, q): (Vec<T>, Vec<T>) = (rng.vec(me), rng.vec(n));
    let tolerance = T::EPSILON.sqrt();
    let (mut scratch, mut gram) = (vec![T::ZERO; n * n], vec![T::ZERO; n * n]);
    let (mut lambda, mut x) = (vec![T::ZERO; n], vec![T::ZERO; n]);
    let (mut tmp, mut diag) = (vec![T::ZERO; n], vec![T::ZERO; n]);
    let mut run = |a: &[T], scratch: &mut [T], lambda: &mut [T], x: &mut [T]| {
        k.equality_normal(
            &u, n, a, &b, &q, tolerance, scratch, &mut gram, lambda, x, &mut tmp, &mut diag,
        )
    };
    if !run(&a, &mut scratch, &mut lambda, &mut x) {
        return Err(format!("declined {me} rows kept apart"));
    }
    let t = tol::<T>(n, 1e3);
    let (xf, lf) = (f64s(&x), f64s(&lambda[..me]));
    // A x = b.
    for c in 0..me {
        let row = f64s(&a[c * n..c * n + n]);
        let got: f64 = row.iter().zip(&xf).map(|(r, x)| r * x).sum();
        let scale: f64 = row.iter().zip(&xf).map(|(r, x)| (r * x).abs()).sum();
        close(
            &format!("row {c} of A x"),
            got,
            b[c].to_f64(),
            scale + 1.0,
            t,
        )?;
    }
    // P x + q = A' lambda.
    for i in 0..n {
        let px: f64 = (0..n).map(|j| p[i * n + j].to_f64() * xf[j]).sum();
        let al: f64 = (0..me).map(|c| a[c * n + i].to_f64() * lf[c]).sum();
        let scale: f64 = (0..n)
            .map(|j| (p[i * n + j].to_f64() * xf[j]).abs())
            .sum::<f64>()
            + (0..me)
                .map(|c| (a[c * n + i].to_f64() * lf[c]).abs())
                .sum::<f64>()
            + 1.0;
        close(
            &format!("(P x + q - A' lambda)[{i}]"),
            px + q[i].to_f64(),
            al,
            scale,
            t,
        )?;
    }
    // The B left in the scratch, as columns: column c is U^-T a_c.
    columns_are_b(k, &u, n, &a, &mut scratch, t)?;
    // A copied row is refused.
    if me >= 2 {
        let mut copied = a.clone();
        copied.copy_within(0..n, (me - 1) * n);
        if run(&copied, &mut scratch, &mut lambda, &mut x) {
            return Err(format!("accepted a copied row (me = {me})"));
        }
    }
    // The factor left in `gram` (in registers up to 6 or 8 rows, else by the general
    // Cholesky): U'U = S = B'B with B's columns U^-T a_c (U above the diagonal, which holds
    // reciprocals), and L = U' below it, entry for entry (the range space takes R from it).
    assert!(run(&a, &mut scratch, &mut lambda, &mut x));
    let columns: Vec<Vec<f64>> = (0..me)
        .map(|c| {
            let mut v = a[c * n..c * n + n].to_vec();
            k.forward_solve(&u, n, &mut v, 0);
            f64s(&v)
        })
        .collect();
    let factor = |r: usize, c: usize| {
        let v = gram[r * me + c].to_f64();
        if r == c {
            1.0 / v
        } else {
            v
        }
    };
    for i in 0..me {
        for j in i..me {
            let s_ij: f64 = columns[i].iter().zip(&columns[j]).map(|(x, y)| x * y).sum();
            let norms = (columns[i].iter().map(|x| x * x).sum::<f64>()
                * columns[j].iter().map(|x| x * x).sum::<f64>())
            .sqrt();
            let utu: f64 = (0..=i).map(|k| factor(k, i) * factor(k, j)).sum();
            close(&format!("(U'U)[{i}][{j}] of B'B"), utu, s_ij, norms, t)?;
            if j > i && gram[j * me + i] != gram[i * me + j] {
                return Err(format!("L[{j}][{i}] is not U[{i}][{j}] (me = {me})"));
            }
        }
    }
    Ok(())
}
both!(equality_normal_solves_on_the_equalities, normal_equations);

fn columns_of_b<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    // Every number of rows (the transpose's square part and the rows below it of every
    // size, padded or not), on the B the normal equations leave.
    let p: Vec<T> = spd(n, rng);
    let mut u = vec![T::ZERO; n * n];
    k.cholesky(&p, n, T::ZERO, &mut u, T::from_f64(1e-12))
        .unwrap();
    let (mut scratch, mut gram) = (vec![T::ZERO; n * n], vec![T::ZERO; n * n]);
    let (mut lambda, mut x) = (vec![T::ZERO; n], vec![T::ZERO; n]);
    let (mut tmp, mut diag) = (vec![T::ZERO; n], vec![T::ZERO; n]);
    for me in 1..=n {
        // Rows far apart (n added to each row's own entry), for f32 with me = n too.
        let mut a: Vec<T> = rng.vec(me * n);
        for c in 0..me {
            a[c * n + c] += T::from_f64(n as f64);
        }
        let (b, q): (Vec<T>, Vec<T>) = (rng.vec(me), rng.vec(n));
        let tolerance = T::EPSILON.sqrt();
        if !k.equality_normal(
            &u,
            n,
            &a,
            &b,
            &q,
            tolerance,
            &mut scratch,
            &mut gram,
            &mut lambda,
            &mut x,
            &mut tmp,
            &mut diag,
        ) {
            return Err(format!("declined {me} rows kept apart"));
        }
        columns_are_b(k, &u, n, &a, &mut scratch, tol::<T>(n, 1e3))
            .map_err(|e| format!("me = {me}: {e}"))?;
    }
    Ok(())
}

/// After [`Kernels::equality_normal`] on the rows `a` (`me = a.len() / n`): `b_to_columns`
/// leaves column `c` of `B`, `U^-T a_c`, as row `c` of the scratch (stride `n`).
fn columns_are_b<T: Real>(
    k: Kernels,
    u: &[T],
    n: usize,
    a: &[T],
    scratch: &mut [T],
    t: f64,
) -> Result<(), String> {
    let me = a.len() / n;
    k.b_to_columns(n, me, scratch);
    for c in 0..me {
        let mut m = a[c * n..c * n + n].to_vec();
        k.forward_solve(u, n, &mut m, 0);
        let scale = m.iter().fold(1.0f64, |s, v| s.max(v.to_f64().abs()));
        close_all(
            &format!("column {c} of B"),
            &f64s(&scratch[c * n..c * n + n]),
            &f64s(&m),
            scale,
            t,
        )?;
    }
    Ok(())
}
both!(b_to_columns_gives_each_column_of_b, columns_of_b);

/// `rows_to_basis` makes the columns of `Q` in `M = Q R` from those of `M` (rows of stride
/// `n`): each `m_k` is `sum_{i<=k} R_ik q_i` again.
fn basis_of_rows<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    for q in [0, 1, n / 2, n] {
        let m: Vec<T> = rng.vec(n * n);
        let mut r: Vec<T> = rng.vec(n * n); // column-major, upper triangular
        for c in 0..n {
            r[c * n + c] = T::from_f64(1.0 + rng.next().abs());
        }
        let mut rows = m.clone();
        k.rows_to_basis(&r, n, q, &mut rows);
        let t = tol::<T>(n, 64.0);
        for c in 0..q {
            let got: Vec<f64> = (0..n)
                .map(|l| {
                    (0..=c)
                        .map(|i| r[c * n + i].to_f64() * rows[i * n + l].to_f64())
                        .sum()
                })
                .collect();
            close_all(
                &format!("q = {q}: column {c} of Q R"),
                &got,
                &f64s(&m[c * n..c * n + n]),
                n as f64,
                t,
            )?;
        }
        if rows[q * n..] != m[q * n..] {
            return Err(format!("q = {q}: rows past q written"));
        }
    }
    Ok(())
}
both!(rows_to_basis_makes_q_of_m_is_q_r, basis_of_rows);

/// The range step in one dispatch against its parts called one by one on the same ISA (`d`
/// the product with the rows, `v` their combination by `d` taken off `m_p`, `z` the
/// backward solve of `v`): the
/// same operations in the same order, so the same bits. And `u_space_normal` solves
/// `U' m = n` for a row normal of either sign and for a bound's `e_start`.
fn range_steps<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    let p: Vec<T> = spd(n, rng);
    let mut u = vec![T::ZERO; n * n];
    k.cholesky(&p, n, T::ZERO, &mut u, T::from_f64(1e-12))
        .map_err(|(i, v)| format!("cholesky failed at pivot {i} ({v:?})"))?;
    let uf = upper(&u, n);
    let row: Vec<T> = rng.vec(n);
    let rows: Vec<T> = rng.vec(n * n);
    let mut r: Vec<T> = rng.vec(n * n); // column-major, upper triangular
    for c in 0..n {
        for i in c + 1..n {
            r[c * n + i] = T::ZERO;
        }
        r[c * n + c] = T::from_f64(1.0 + rng.next().abs());
    }
    let reciprocals: Vec<T> = (0..n).map(|c| T::ONE / r[c * n + c]).collect();
    let start = n / 3;
    let normals = [
        (Some(&row[..]), T::ONE, 0),
        (Some(&row[..]), -T::ONE, 0),
        (None, -T::ONE, start),
    ];
    for (normal, sign, start) in normals {
        let mut want_m = vec![T::ZERO; n];
        if let Some(row) = normal {
            for (m, &a) in want_m.iter_mut().zip(row) {
                *m = sign * a;
            }
        } else {
            want_m[start] = sign;
        }
        let n_p = f64s(&want_m);
        k.forward_solve(&u, n, &mut want_m, start);
        let mut m = vec![T::ONE; n];
        k.u_space_normal(&u, n, normal, sign, start, &mut m);
        if m != want_m {
            return Err(format!(
                "u_space_normal (start {start}) is not the forward solve"
            ));
        }
        let mf = f64s(&m);
        let scale = mf.iter().fold(1.0f64, |a, v| a.max(v.abs())) * n as f64;
        for i in 0..n {
            let got: f64 = (0..n).map(|l| uf[l * n + i] * mf[l]).sum();
            close("U' m", got, n_p[i], scale, tol::<T>(n, 8.0))?;
        }
        for (q, basis) in [0, n / 2, n - 1, n]
            .into_iter()
            .flat_map(|q| [(q, false), (q, true)])
        {
            for inv in [None, Some(&reciprocals[..q])] {
                let rows = &rows[..q * n];
                let (mut m_p, mut d, mut step, mut z) = (
                    vec![T::ONE; n],
                    vec![T::ONE; n],
                    vec![T::ONE; n],
                    vec![T::ONE; n],
                );
                let norms = k.range_step(
                    &u, n, normal, sign, start, basis, rows, q, &r, inv, &mut m_p, &mut d,
                    &mut step, &mut z,
                );
                // The parts: with M, R^-T after the products and v from the dual step; with
                // Q, no R^-T, v from d, and m_p's row left holding v.
                let mut w_m = vec![T::ONE; n];
                k.u_space_normal(&u, n, normal, sign, start, &mut w_m);
                let m_norm = k.norm2(&w_m);
                let mut w_d = vec![T::ONE; n];
                k.gemv(rows, n, q, &w_m, &mut w_d);
                if !basis {
                    k.forward_substitute(&r, n, q, inv, &mut w_d);
                }
                let mut w_step = vec![T::ONE; n];
                w_step[..q].copy_from_slice(&w_d[..q]);
                k.back_substitute(&r, n, q, inv, &mut w_step);
                let mut w_v = vec![T::ONE; n];
                let mut v_norm = T::ZERO;
                let mut w_row = w_m.clone();
                if q < n {
                    let coefficients = if basis { &w_d[..q] } else { &w_step[..q] };
                    k.combine_columns(rows, n, coefficients, &mut w_v);
                    for (t, &m) in w_v.iter_mut().zip(&w_m) {
                        *t = m - *t;
                    }
                    if basis {
                        w_row.copy_from_slice(&w_v);
                    }
                    v_norm = k.norm2(&w_v);
                    k.backward_solve(&u, n, &mut w_v);
                }
                let what = format!(
                    "range_step, q = {q}, start {start}, basis {basis}, inv {}",
                    inv.is_some()
                );
                if m_p != w_row || d[..q] != w_d[..q] || step[..q] != w_step[..q] {
                    return Err(format!("{what}: m_p (v), d or the dual step differs"));
                }
                if (q < n && z != w_v) || norms != (m_norm, v_norm) {
                    return Err(format!("{what}: z or the norms differ"));
                }
                if d[q..].iter().any(|&x| x != T::ONE) {
                    return Err(format!("{what}: d written past its q entries"));
                }
            }
        }
    }
    Ok(())
}
both!(range_step_is_its_parts_in_one_dispatch, range_steps);

fn rotations<T: Real>(k: Kernels, n: usize, rng: &mut Rng) -> Result<(), String> {
    // rotate_into_first keeps J d and zeroes d after `first`.
    let first = n / 3;
    let d0: Vec<T> = rng.vec(n);
    let j0: Vec<T> = rng.vec(n * n);
    let (mut d, mut j) = (d0.clone(), j0.clone());
    k.rotate_into_first(&mut d, &mut j, first);
    let t = tol::<T>(n, 16.0);
    let jd = |j: &[T], d: &[T]| -> Vec<f64> {
        (0..n)
            .map(|i| (0..n).map(|c| j[c * n + i].to_f64() * d[c].to_f64()).sum())
            .collect()
    };
    close_all("J d", &jd(&j, &d), &jd(&j0, &d0), n as f64, t)?;
    if d[first + 1..].iter().any(|&v| v != T::ZERO) {
        return Err("d not zero after first".into());
    }
    let tail_norm = k.norm2(&d0[first..]).to_f64();
    close(
        "|d[first]|",
        d[first].to_f64().abs(),
        tail_norm,
        tail_norm,
        t,
    )?;

    // drop_column keeps J R (without column k) and leaves R upper triangular.
    if n < 2 {
        return Ok(());
    }
    let q = n;
    let kcol = n / 2;
    let mut r: Vec<T> = rng.vec(n * n); // column-major, column c: r[c*n..][..=c]
    for c in 0..q {
        for i in c + 1..n {
            r[c * n + i] = T::ZERO;
        }
        r[c * n + c] = T::from_f64(1.0 + rng.next().abs());
    }
    let r0 = r.clone();
    let mut j = j0.clone();
    k.drop_column(&mut r, n, q, kcol, &mut j, n, 0);
    let cols_old: Vec<usize> = (0..q).filter(|&c| c != kcol).collect();
    for (new_c, &old_c) in cols_old.iter().enumerate() {
        for i in 0..n {
            let want: f64 = (0..=old_c)
                .map(|l| j0[l * n + i].to_f64() * r0[old_c * n + l].to_f64())
                .sum();
            let got: f64 = (0..=new_c)
                .map(|l| j[l * n + i].to_f64() * r[new_c * n + l].to_f64())
                .sum();
            close(
                &format!("(J R)[{i}, {new_c}]"),
                got,
                want,
                4.0 * n as f64,
                t,
            )?;
        }
        if new_c + 1 < n && r[new_c * n + new_c + 1] != T::ZERO {
            return Err(format!("R not upper triangular below column {new_c}"));
        }
    }
    // back_substitute solves R v = b on the leading block, dividing by the diagonal or
    // multiplying by the reciprocals it is given.
    let qb = q - 1;
    let b: Vec<T> = rng.vec(n);
    let reciprocals: Vec<T> = (0..qb).map(|c| T::ONE / r[c * n + c]).collect();
    for inv in [None, Some(&reciprocals[..])] {
        let mut v = b.clone();
        k.back_substitute(&r, n, qb, inv, &mut v);
        for i in 0..qb {
            let got: f64 = (i..qb).map(|c| r[c * n + i].to_f64() * v[c].to_f64()).sum();
            let vmax = v[..qb].iter().fold(1.0f64, |m, x| m.max(x.to_f64().abs()));
            close("R (R^-1 b)", got, b[i].to_f64(), vmax * 4.0 * n as f64, t)?;
        }
        // forward_substitute solves R' v = b on the leading block.
        let mut v = b.clone();
        k.forward_substitute(&r, n, qb, inv, &mut v);
        for c in 0..qb {
            let got: f64 = (0..=c).map(|i| r[c * n + i].to_f64() * v[i].to_f64()).sum();
            let vmax = v[..qb].iter().fold(1.0f64, |m, x| m.max(x.to_f64().abs()));
            close("R' (R^-T b)", got, b[c].to_f64(), vmax * 4.0 * n as f64, t)?;
        }
        if v[qb..] != b[qb..] {
            return Err("forward_substitute wrote past its block".into());
        }
    }
    Ok(())
}
both!(
    rotations_preserve_products_and_back_substitution_inverts,
    rotations
);

#[test]
fn hypot_and_reflector_are_robust() {
    use imp::{hypot, make_reflector};
    assert_eq!(hypot(0.0f64, 0.0), 0.0);
    assert_eq!(hypot(3.0f64, -4.0), 5.0);
    assert!((hypot(3e200f64, 4e200) / 5e200 - 1.0).abs() < 1e-15);
    assert!((hypot(3e-200f64, 4e-200) / 5e-200 - 1.0).abs() < 1e-15);
    assert!((hypot(3e30f32, 4e30) / 5e30 - 1.0).abs() < 1e-6);
    for sign in [1.0f64, -1.0] {
        let x0 = [sign * 3.0, 1.0, -2.0, 0.5];
        let norm = x0.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut x = x0;
        let tau = make_reflector(&mut x, norm);
        // H x0 = (beta, 0, ...), with w = (1, x[1..]).
        let w = [1.0, x[1], x[2], x[3]];
        let wx: f64 = w.iter().zip(&x0).map(|(a, b)| a * b).sum();
        let hx: Vec<f64> = (0..4).map(|i| x0[i] - tau * w[i] * wx).collect();
        assert!((hx[0] - x[0]).abs() < 1e-14 && (x[0].abs() - norm).abs() < 1e-14);
        assert!(
            x[0] * sign < 0.0,
            "beta's sign opposes x[0] (no cancellation)"
        );
        assert!(hx[1..].iter().all(|v| v.abs() < 1e-14), "{hx:?}");
    }
}

#[test]
fn every_isa_this_cpu_has_is_tested() {
    let names: Vec<String> = isas().iter().map(|k| format!("{:?}", k.isa)).collect();
    std::println!("kernels tested on: {names:?}");
    assert!(names[0].starts_with("Portable"));
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        assert!(names.iter().any(|n| n.starts_with("Avx2")), "{names:?}");
    }
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    if std::is_x86_feature_detected!("avx512f") {
        assert!(names.iter().any(|n| n.starts_with("Avx512")), "{names:?}");
    }
}

/// `Auto` keeps AVX2 (or what is below it) for rows of up to three 512-bit vectors and
/// takes what it would take for the largest problems beyond; an explicit level is kept at
/// every size. On a CPU without AVX-512 (or with its clock penalty) both are the same.
#[test]
fn auto_takes_avx512_only_for_rows_longer_than_three_of_its_vectors() {
    let (auto, avx2) = (SimdLevel::Auto, SimdLevel::Avx2);
    let largest = Isa::select(auto);
    for (n, size) in [(1, 8), (12, 8), (24, 8), (12, 4), (48, 4)] {
        assert_eq!(
            Isa::select_for(auto, n * size),
            Isa::select(avx2),
            "n {n}, {size} bytes"
        );
    }
    for (n, size) in [(25, 8), (38, 8), (49, 4)] {
        assert_eq!(
            Isa::select_for(auto, n * size),
            largest,
            "n {n}, {size} bytes"
        );
    }
    for level in [SimdLevel::Portable, avx2, SimdLevel::Avx512] {
        assert_eq!(Isa::select_for(level, 8), Isa::select(level), "{level:?}");
    }
    assert_eq!(Kernels::for_problem::<f64>(auto, 12).isa, Isa::select(avx2));
    assert_eq!(Kernels::for_problem::<f32>(auto, 49).isa, largest);
}

/// The validation of `P` on every instruction set (the vector one-pass check where vectors
/// have four lanes, then the exact checks): a symmetric `P` passes at every size around
/// the 4 x 4 blocks, and one entry off by ten times the tolerance, a NaN or an infinity at
/// any position is refused, naming `P`.
fn hessian_checks<T: Real>(k: Kernels, n: usize, _: &mut Rng) -> Result<(), String> {
    if n > 13 && n != 38 {
        return Ok(());
    }
    let mut p = vec![T::ZERO; n * n];
    for i in 0..n {
        for j in 0..=i {
            let v = T::from_f64(((i * 7 + j * 3) % 11) as f64 - 5.0 + 0.25 * j as f64);
            p[i * n + j] = v;
            p[j * n + i] = v;
        }
    }
    let q = vec![T::ZERO; n];
    let prob = |p: &[T]| -> Result<(), InputError> {
        let prob = Problem {
            n,
            p,
            q: &q,
            ..Problem::EMPTY
        };
        k.validate(&prob, true)
    };
    prob(&p).map_err(|e| format!("symmetric P refused: {e:?}"))?;
    let big = p.iter().fold(0.0f64, |m, v| m.max(v.to_f64().abs()));
    let tol = crate::SYMMETRY_TOLERANCE.max(1e3 * T::EPSILON.to_f64()) * big;
    for at in 0..n * n {
        let (i, j) = (at / n, at % n);
        let off = T::from_f64(p[at].to_f64() + 10.0 * tol);
        for bad in [T::from_f64(f64::NAN), T::INFINITY, off] {
            if i == j && bad.is_finite() {
                continue; // a changed diagonal entry is still symmetric
            }
            let mut q = p.clone();
            q[at] = bad;
            match prob(&q) {
                Err(e) if e.field == crate::status::Field::P => {}
                other => return Err(format!("P[{i},{j}] = {bad:?}: {other:?}")),
            }
        }
    }
    Ok(())
}
both!(the_check_of_p_sees_every_entry, hessian_checks);
