//! The few dense kernels the solver needs, written so the compiler can vectorise them:
//! `dot` keeps four independent partial sums (a single running sum would serialise on the
//! floating-point add latency).

/// The number of variables: a compile-time constant ([`Const`], fixed-size solver) or a
/// runtime value ([`Runtime`]). The algorithm is written once over this; monomorphised for
/// `Const<N>`, its loops get fixed trip counts the compiler unrolls and vectorises.
pub(crate) trait Dim: Copy {
    fn get(self) -> usize;
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Const<const N: usize>;

impl<const N: usize> Dim for Const<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

#[cfg(feature = "alloc")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Runtime(pub usize);

#[cfg(feature = "alloc")]
impl Dim for Runtime {
    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }
}

#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// Whether every entry is finite, in one vectorisable pass: `v * 0` is NaN exactly for an
/// infinity or a NaN.
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let c = v.chunks_exact(4);
    let r = c.remainder();
    for x in c {
        for k in 0..4 {
            acc[k] += x[k] * 0.0;
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for x in r {
        s += x * 0.0;
    }
    s == 0.0
}

/// `y += alpha x`
#[inline]
pub(crate) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

#[inline]
pub(crate) fn sqrt(v: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        extern crate std;
        v.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(v)
    }
}

/// `sqrt(a^2 + b^2)` without overflow or harmful underflow: the larger magnitude is factored
/// out, so only a ratio <= 1 is squared.
#[inline]
pub(crate) fn hypot(a: f64, b: f64) -> f64 {
    let (a, b) = (a.abs(), b.abs());
    let (big, small) = if a >= b { (a, b) } else { (b, a) };
    if big == 0.0 {
        return 0.0;
    }
    let r = small / big;
    big * sqrt(1.0 + r * r)
}

/// Euclidean norm.
#[inline]
pub(crate) fn norm2(v: &[f64]) -> f64 {
    // Fast path: the plain sum of squares, unless it overflowed or may have lost digits to
    // underflow.
    let s = dot(v, v);
    if s.is_finite() && (s > 1e-280 || s == 0.0) {
        return sqrt(s);
    }
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    // Scale only when squaring could overflow or underflow.
    if !(1e-150..=1e150).contains(&big) {
        let inv = 1.0 / big;
        let s: f64 = v.iter().map(|x| (x * inv) * (x * inv)).sum();
        big * sqrt(s)
    } else {
        sqrt(dot(v, v))
    }
}
