//! SIMD lanes for the kernels: a portable implementation (plain arrays the compiler
//! vectorizes for the target it builds for) and, on x86-64, AVX2 with FMA and AVX-512, each
//! selected at run time (feature `std`: CPU detection) or at compile time (without `std`:
//! `cfg(target_feature)`).
//!
//! This is the crate's only module with `unsafe`: the x86 intrinsics need the CPU features
//! they compile to, and their loads take raw pointers. Every block says why it is sound; the
//! kernels built on these lanes are tested against the portable ones (`kernels::tests`).
//!
//! A kernel is written once, generic over an instruction set `S` and a scalar `T:
//! Lanes<S>`, and marked `#[inline(always)]`; the dispatch in `kernels.rs` instantiates it
//! inside a `#[target_feature]` function for each instruction set, so that the intrinsics
//! inline into it.
#![allow(unsafe_code)]

/// What a kernel needs of a vector of `WIDTH` lanes of `Self` on instruction set `S`.
/// `S` is a zero-sized token; holding one proves the CPU can run its instructions.
pub trait Lanes<S: Copy>: Copy + Sized {
    /// The vector.
    type V: Copy;
    /// Lanes per vector.
    const WIDTH: usize;
    /// All zeros.
    fn vzero(s: S) -> Self::V;
    /// Every lane `v`.
    fn vsplat(s: S, v: Self) -> Self::V;
    /// The first `WIDTH` entries of `x` (panics if `x` is shorter).
    fn vload(s: S, x: &[Self]) -> Self::V;
    /// The first `min(x.len(), WIDTH)` entries of `x`, zeros after them.
    fn vload_part(s: S, x: &[Self]) -> Self::V;
    /// A mask of the first `min(len, WIDTH)` lanes, for repeated masked loads and stores.
    type M: Copy;
    /// The mask of the first `min(len, WIDTH)` lanes.
    fn vmask(s: S, len: usize) -> Self::M;
    /// The masked lanes from `x` (panics if `x` is shorter than the mask), zeros elsewhere.
    fn vload_mask(s: S, x: &[Self], m: Self::M) -> Self::V;
    /// Stores the masked lanes into `x` (panics if `x` is shorter than the mask).
    fn vstore_mask(s: S, x: &mut [Self], m: Self::M, v: Self::V);
    /// `NV` consecutive vectors from `x`, the last one masked by `m` unless `FULL`; one
    /// bounds check for all of them (panics if `x` is shorter than they need).
    fn vload_block<const NV: usize, const FULL: bool>(
        s: S,
        x: &[Self],
        m: Self::M,
    ) -> [Self::V; NV];
    /// Stores `NV` consecutive vectors into `x` as [`Lanes::vload_block`] loads them.
    fn vstore_block<const NV: usize, const FULL: bool>(
        s: S,
        x: &mut [Self],
        m: Self::M,
        v: &[Self::V; NV],
    );
    /// Stores all lanes into the first `WIDTH` entries of `x` (panics if `x` is shorter).
    fn vstore(s: S, x: &mut [Self], v: Self::V);
    /// Stores the first `min(x.len(), WIDTH)` lanes into `x`.
    fn vstore_part(s: S, x: &mut [Self], v: Self::V);
    /// `a + b`.
    fn vadd(s: S, a: Self::V, b: Self::V) -> Self::V;
    /// `a - b`.
    fn vsub(s: S, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b`.
    fn vmul(s: S, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b + c` (one rounding where the instruction set has FMA).
    fn vmul_add(s: S, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `c - a * b` (one rounding where the instruction set has FMA).
    fn vneg_mul_add(s: S, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `|a|`.
    fn vabs(s: S, a: Self::V) -> Self::V;
    /// Lane-wise maximum (NaN lanes may be dropped; callers check finiteness separately).
    fn vmax(s: S, a: Self::V, b: Self::V) -> Self::V;
    /// Every lane set to lane `lane` of `v` (`lane < WIDTH`).
    fn vbroadcast_lane(s: S, v: Self::V, lane: usize) -> Self::V;
    /// Lane 0.
    fn vfirst(s: S, v: Self::V) -> Self;
    /// The sum of the lanes.
    fn vsum(s: S, v: Self::V) -> Self;
    /// The largest lane.
    fn vmax_lane(s: S, v: Self::V) -> Self;
    /// The 4 x 4 transpose of four vectors of four lanes (lane `c` of `out[r]` is lane `r`
    /// of `v[c]`). Only for `WIDTH == 4`: kernels test `WIDTH` before they call it (a
    /// constant, so the other instruction sets never compile a call); panics otherwise.
    #[inline(always)]
    fn vtranspose4(s: S, v: [Self::V; 4]) -> [Self::V; 4] {
        let _ = (s, v);
        unreachable!("vtranspose4 needs vectors of four lanes")
    }
    /// The AVX2 token this instruction set's token implies (AVX-512's), for the kernels that
    /// exist only for four lanes, such as the check of `P` (`vtranspose4`); `None` for the
    /// others.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn avx2_within(s: S) -> Option<Avx2> {
        let _ = s;
        None
    }
}

/// The portable instruction set: arrays of four lanes in plain arithmetic.
#[derive(Clone, Copy, Debug)]
pub struct Portable;

macro_rules! portable {
    ($t:ty) => {
        impl Lanes<Portable> for $t {
            type V = [$t; 4];
            const WIDTH: usize = 4;
            #[inline(always)]
            fn vzero(_: Portable) -> Self::V {
                [0.0; 4]
            }
            #[inline(always)]
            fn vsplat(_: Portable, v: Self) -> Self::V {
                [v; 4]
            }
            #[inline(always)]
            fn vbroadcast_lane(_: Portable, v: Self::V, lane: usize) -> Self::V {
                [v[lane]; 4]
            }
            #[inline(always)]
            fn vfirst(_: Portable, v: Self::V) -> Self {
                v[0]
            }
            #[inline(always)]
            fn vload(_: Portable, x: &[Self]) -> Self::V {
                [x[0], x[1], x[2], x[3]]
            }
            #[inline(always)]
            fn vload_part(_: Portable, x: &[Self]) -> Self::V {
                let mut v = [0.0; 4];
                let k = x.len().min(4);
                v[..k].copy_from_slice(&x[..k]);
                v
            }
            type M = usize;
            #[inline(always)]
            fn vload_block<const NV: usize, const FULL: bool>(
                s: Portable,
                x: &[Self],
                m: usize,
            ) -> [Self::V; NV] {
                let mut v = [[0.0; 4]; NV];
                for (t, vt) in v.iter_mut().enumerate() {
                    *vt = if FULL || t + 1 < NV {
                        Self::vload(s, &x[4 * t..])
                    } else {
                        Self::vload_mask(s, &x[4 * t..], m)
                    };
                }
                v
            }
            #[inline(always)]
            fn vstore_block<const NV: usize, const FULL: bool>(
                s: Portable,
                x: &mut [Self],
                m: usize,
                v: &[Self::V; NV],
            ) {
                for (t, vt) in v.iter().enumerate() {
                    if FULL || t + 1 < NV {
                        Self::vstore(s, &mut x[4 * t..], *vt);
                    } else {
                        Self::vstore_mask(s, &mut x[4 * t..], m, *vt);
                    }
                }
            }
            #[inline(always)]
            fn vmask(_: Portable, len: usize) -> usize {
                len.min(4)
            }
            #[inline(always)]
            fn vload_mask(_: Portable, x: &[Self], m: usize) -> Self::V {
                let mut v = [0.0; 4];
                v[..m].copy_from_slice(&x[..m]);
                v
            }
            #[inline(always)]
            fn vstore_mask(_: Portable, x: &mut [Self], m: usize, v: Self::V) {
                x[..m].copy_from_slice(&v[..m]);
            }
            #[inline(always)]
            fn vstore(_: Portable, x: &mut [Self], v: Self::V) {
                x[..4].copy_from_slice(&v);
            }
            #[inline(always)]
            fn vstore_part(_: Portable, x: &mut [Self], v: Self::V) {
                let k = x.len().min(4);
                x[..k].copy_from_slice(&v[..k]);
            }
            #[inline(always)]
            fn vadd(_: Portable, a: Self::V, b: Self::V) -> Self::V {
                [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
            }
            #[inline(always)]
            fn vsub(_: Portable, a: Self::V, b: Self::V) -> Self::V {
                [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
            }
            #[inline(always)]
            fn vmul(_: Portable, a: Self::V, b: Self::V) -> Self::V {
                [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
            }
            #[inline(always)]
            fn vmul_add(_: Portable, a: Self::V, b: Self::V, c: Self::V) -> Self::V {
                [
                    a[0] * b[0] + c[0],
                    a[1] * b[1] + c[1],
                    a[2] * b[2] + c[2],
                    a[3] * b[3] + c[3],
                ]
            }
            #[inline(always)]
            fn vneg_mul_add(_: Portable, a: Self::V, b: Self::V, c: Self::V) -> Self::V {
                [
                    c[0] - a[0] * b[0],
                    c[1] - a[1] * b[1],
                    c[2] - a[2] * b[2],
                    c[3] - a[3] * b[3],
                ]
            }
            #[inline(always)]
            fn vabs(_: Portable, a: Self::V) -> Self::V {
                let f = |v: $t| if v < 0.0 { -v } else { v };
                [f(a[0]), f(a[1]), f(a[2]), f(a[3])]
            }
            #[inline(always)]
            fn vmax(_: Portable, a: Self::V, b: Self::V) -> Self::V {
                let f = |u: $t, v: $t| if v > u { v } else { u };
                [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
            }
            #[inline(always)]
            fn vsum(_: Portable, v: Self::V) -> Self {
                (v[0] + v[2]) + (v[1] + v[3])
            }
            #[inline(always)]
            fn vmax_lane(_: Portable, v: Self::V) -> Self {
                let f = |u: $t, v: $t| if v > u { v } else { u };
                f(f(v[0], v[2]), f(v[1], v[3]))
            }
            #[inline(always)]
            fn vtranspose4(_: Portable, v: [Self::V; 4]) -> [Self::V; 4] {
                core::array::from_fn(|r| [v[0][r], v[1][r], v[2][r], v[3][r]])
            }
        }
    };
}

portable!(f64);
portable!(f32);

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2, Avx512};

/// The lanes every scalar type has: the portable ones everywhere, and the x86 ones on
/// x86-64.
#[cfg(target_arch = "x86_64")]
pub trait AllLanes: Lanes<Portable> + Lanes<Avx2> + Lanes<Avx512> {}
#[cfg(target_arch = "x86_64")]
impl<T: Lanes<Portable> + Lanes<Avx2> + Lanes<Avx512>> AllLanes for T {}

/// The lanes every scalar type has: the portable ones.
#[cfg(not(target_arch = "x86_64"))]
pub trait AllLanes: Lanes<Portable> {}
#[cfg(not(target_arch = "x86_64"))]
impl<T: Lanes<Portable>> AllLanes for T {}

/// The instruction set the kernels run on, chosen once per solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Isa {
    Portable,
    /// Only constructed when the CPU has AVX2 and FMA ([`Isa::available`]).
    #[cfg(target_arch = "x86_64")]
    Avx2(Avx2),
    /// Only constructed when the CPU has AVX-512F ([`Isa::available`]).
    #[cfg(target_arch = "x86_64")]
    Avx512(Avx512),
}

/// Which SIMD kernels a solve uses ([`Settings::simd`](crate::Settings::simd)).
#[non_exhaustive]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SimdLevel {
    /// The fastest the CPU has for the problem's size (with `std`, detected at run time;
    /// without it, what the build's target features allow): AVX2 with FMA, else portable.
    /// AVX-512 only on CPUs that also have its later extensions (VBMI2: Ice Lake, Zen 4 and
    /// after), because on the first AVX-512 generation (Skylake-SP) its lower clock made
    /// these small kernels slower than AVX2 (measured: 6.1 against 4.2 us on a 12-variable
    /// QP); and only for problems whose rows of `n` entries take more than three 512-bit
    /// vectors (`n > 24` in `f64`, `n > 48` in `f32`), because below that AVX2 was the
    /// faster even on Zen 5 (measured in `f64`: 5 % on dense 12/6/10, up to 10 % for `n <=
    /// 24`; in `f32`: up to 25 %; the table is in `docs/benchmark-log.md`, "The stop of
    /// 795853e and 3c9d425").
    #[default]
    Auto,
    /// The portable kernels (plain arithmetic the compiler vectorizes for the build target).
    Portable,
    /// AVX2 with FMA (x86-64), or the portable kernels where the CPU lacks them.
    Avx2,
    /// AVX-512F (x86-64), or the best level below it that the CPU has.
    Avx512,
}

/// Under [`SimdLevel::Auto`], the longest row (in bytes) that AVX2 keeps: three 512-bit
/// vectors (24 `f64`, 48 `f32`). Measured on Zen 5 (`f64`, dense planted problems): AVX2 the
/// faster up to `n = 24` (12/6/10 by 5 %, 20/10/16 by 5 %, 20/0/18 by 10 %, 16/8/13 2 %
/// slower), even at 26 to 28, AVX-512 from 32 (6 % at 32/16/26, 34 % at 48/24/36); in `f32`
/// AVX2 the faster up to 48 (12/6/10 by 20 %).
pub(crate) const WIDE_ROW_BYTES: usize = 3 * 64;

impl Isa {
    /// The instruction set for `level`: the requested one if the CPU has it, else the best
    /// one below it. `Auto` as for the largest problems ([`Isa::select_for`]).
    pub(crate) fn select(level: SimdLevel) -> Isa {
        Isa::select_for(level, usize::MAX)
    }

    /// [`Isa::select`] for a problem whose rows (of `P`, `A`, `C`) take `row_bytes` bytes:
    /// `Auto` takes AVX-512 only for rows longer than [`WIDE_ROW_BYTES`].
    pub(crate) fn select_for(level: SimdLevel, row_bytes: usize) -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            let want_512 = match level {
                SimdLevel::Avx512 => true,
                SimdLevel::Auto => row_bytes > WIDE_ROW_BYTES && Avx512::without_clock_penalty(),
                _ => false,
            };
            let want_256 = want_512 || matches!(level, SimdLevel::Auto | SimdLevel::Avx2);
            if want_512 {
                if let Some(t) = Avx512::detect() {
                    return Isa::Avx512(t);
                }
            }
            if want_256 {
                if let Some(t) = Avx2::detect() {
                    return Isa::Avx2(t);
                }
            }
        }
        let _ = (level, row_bytes);
        Isa::Portable
    }

    /// Every instruction set this CPU can run (for tests that force each one).
    #[allow(dead_code)]
    pub(crate) fn available() -> impl Iterator<Item = Isa> {
        [SimdLevel::Portable, SimdLevel::Avx2, SimdLevel::Avx512]
            .into_iter()
            .map(Isa::select)
            .enumerate()
            .filter(|(k, isa)| *k == 0 || *isa != Isa::Portable)
            .map(|(_, isa)| isa)
    }
}

/// A kernel call: its arguments, and the code to run for any instruction set `S`.
/// [`dispatch`] runs it on the instruction set chosen for the solve.
pub(crate) trait Kernel {
    /// The scalar the kernel computes in.
    type Scalar: crate::scalar::Real;
    /// What it returns.
    type Output;
    /// The kernel's body; implementations are `#[inline(always)]`, so that in [`dispatch`]
    /// it is compiled with the instruction set's target features.
    fn run<S: Copy>(self, s: S) -> Self::Output
    where
        Self::Scalar: Lanes<S>;
}

/// Runs `kernel` on `isa`: directly for the portable lanes, and inside a function compiled
/// for the CPU features of the x86 instruction sets, into which the kernel and its lanes
/// inline.
#[inline(always)]
pub(crate) fn dispatch<K: Kernel>(isa: Isa, kernel: K) -> K::Output {
    match isa {
        Isa::Portable => {
            // Out of line in unoptimised builds: there every temporary of the inlined
            // kernels keeps its own stack slot, and the caller's frame took them all (800 KB
            // for the normal equations, on top of the SIMD function's own), enough to
            // overflow a 2 MB thread stack. Inlined when optimised (no cost to the call).
            #[cfg_attr(debug_assertions, inline(never))]
            #[cfg_attr(not(debug_assertions), inline(always))]
            fn portable<K: Kernel>(kernel: K) -> K::Output {
                kernel.run(Portable)
            }
            portable(kernel)
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2(token) => {
            #[target_feature(enable = "avx2,fma")]
            fn avx2<K: Kernel>(token: Avx2, kernel: K) -> K::Output {
                kernel.run(token)
            }
            // SAFETY: an `Avx2` token exists only when `Avx2::detect` found AVX2 and FMA on
            // this CPU, the features `avx2` is compiled for.
            unsafe { avx2(token, kernel) }
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512(token) => {
            #[target_feature(enable = "avx512f")]
            fn avx512<K: Kernel>(token: Avx512, kernel: K) -> K::Output {
                kernel.run(token)
            }
            // SAFETY: an `Avx512` token exists only when `Avx512::detect` found AVX-512F on
            // this CPU, the feature `avx512` is compiled for.
            unsafe { avx512(token, kernel) }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Lanes;
    use core::arch::x86_64::*;

    /// AVX2 with FMA: 4 `f64` or 8 `f32` lanes. The private field keeps it from being made
    /// anywhere but [`Avx2::detect`].
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub struct Avx2(());

    /// AVX-512F: 8 `f64` or 16 `f32` lanes, masked loads and stores for partial vectors.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub struct Avx512(());

    impl Avx2 {
        /// The token, if this CPU has AVX2 and FMA.
        pub fn detect() -> Option<Self> {
            #[cfg(feature = "std")]
            {
                extern crate std;
                if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                    return Some(Avx2(()));
                }
                None
            }
            #[cfg(not(feature = "std"))]
            {
                if cfg!(all(target_feature = "avx2", target_feature = "fma")) {
                    Some(Avx2(()))
                } else {
                    None
                }
            }
        }
    }

    impl Avx512 {
        /// The AVX2 token: the CPU has AVX2 and FMA, since [`Avx512::detect`] made this
        /// token only then.
        pub fn avx2(self) -> Avx2 {
            Avx2(())
        }

        /// Whether the CPU is of an AVX-512 generation whose 512-bit instructions do not
        /// lower its clock much (it has the later VBMI2 extension).
        pub fn without_clock_penalty() -> bool {
            #[cfg(feature = "std")]
            {
                extern crate std;
                std::is_x86_feature_detected!("avx512vbmi2")
            }
            #[cfg(not(feature = "std"))]
            {
                cfg!(target_feature = "avx512vbmi2")
            }
        }

        /// The token, if this CPU has AVX-512F (and AVX2 with FMA, which every such CPU has,
        /// asked too so that [`Avx512::avx2`] holds by construction).
        pub fn detect() -> Option<Self> {
            #[cfg(feature = "std")]
            {
                extern crate std;
                if std::is_x86_feature_detected!("avx512f") && Avx2::detect().is_some() {
                    return Some(Avx512(()));
                }
                None
            }
            #[cfg(not(feature = "std"))]
            {
                if cfg!(target_feature = "avx512f") && Avx2::detect().is_some() {
                    Some(Avx512(()))
                } else {
                    None
                }
            }
        }
    }

    // SAFETY (for every `unsafe` block in the two impls below): an `Avx2` value exists only
    // when `Avx2::detect` found AVX2 and FMA on this CPU, so the intrinsics, which need those
    // features, can run. Loads and stores of whole vectors read or write exactly `WIDTH`
    // entries of a slice first cut to `WIDTH` entries (`&x[..W]` panics if it is shorter);
    // masked ones touch only the lanes of the mask, which are below `x.len()`.

    /// Lanes below `len` set, for the masked loads and stores of 64-bit lanes.
    #[inline(always)]
    fn mask_pd(_: Avx2, len: usize) -> __m256i {
        let len = len.min(4) as i64;
        // SAFETY: see above.
        unsafe { _mm256_cmpgt_epi64(_mm256_set1_epi64x(len), _mm256_setr_epi64x(0, 1, 2, 3)) }
    }

    /// Lanes below `len` set, for 32-bit lanes.
    #[inline(always)]
    fn mask_ps(_: Avx2, len: usize) -> __m256i {
        let len = len.min(8) as i32;
        // SAFETY: see above.
        unsafe {
            _mm256_cmpgt_epi32(
                _mm256_set1_epi32(len),
                _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
            )
        }
    }

    impl Lanes<Avx2> for f64 {
        type V = __m256d;
        const WIDTH: usize = 4;
        type M = (__m256i, usize);
        #[inline(always)]
        fn vload_block<const NV: usize, const FULL: bool>(
            _: Avx2,
            x: &[Self],
            m: Self::M,
        ) -> [Self::V; NV] {
            let need = (NV - 1) * 4 + if FULL { 4 } else { m.1 };
            let x = &x[..need];
            let p = x.as_ptr();
            // SAFETY: see above; `x` has `need` entries: the full vectors read entries
            // `4 t..4 (t + 1)` for `t < NV - 1` (or `< NV` with FULL), below `need`, and the
            // masked one only the `m.1` lanes after `4 (NV - 1)`.
            unsafe {
                let mut v = [_mm256_loadu_pd(p); NV];
                for (t, vt) in v.iter_mut().enumerate() {
                    *vt = if FULL || t + 1 < NV {
                        _mm256_loadu_pd(p.add(4 * t))
                    } else {
                        _mm256_maskload_pd(p.add(4 * t), m.0)
                    };
                }
                v
            }
        }
        #[inline(always)]
        fn vstore_block<const NV: usize, const FULL: bool>(
            _: Avx2,
            x: &mut [Self],
            m: Self::M,
            v: &[Self::V; NV],
        ) {
            let need = (NV - 1) * 4 + if FULL { 4 } else { m.1 };
            let x = &mut x[..need];
            let p = x.as_mut_ptr();
            // SAFETY: as for `vload_block`: every lane written is below `need`.
            unsafe {
                for (t, vt) in v.iter().enumerate() {
                    if FULL || t + 1 < NV {
                        _mm256_storeu_pd(p.add(4 * t), *vt);
                    } else {
                        _mm256_maskstore_pd(p.add(4 * t), m.0, *vt);
                    }
                }
            }
        }
        #[inline(always)]
        fn vmask(s: Avx2, len: usize) -> (__m256i, usize) {
            (mask_pd(s, len), len.min(4))
        }
        #[inline(always)]
        fn vload_mask(_: Avx2, x: &[f64], m: (__m256i, usize)) -> __m256d {
            let x = &x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm256_maskload_pd(x.as_ptr(), m.0) }
        }
        #[inline(always)]
        fn vstore_mask(_: Avx2, x: &mut [f64], m: (__m256i, usize), v: __m256d) {
            let x = &mut x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm256_maskstore_pd(x.as_mut_ptr(), m.0, v) }
        }
        #[inline(always)]
        fn vzero(_: Avx2) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_setzero_pd() }
        }
        #[inline(always)]
        fn vsplat(_: Avx2, v: f64) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_set1_pd(v) }
        }
        #[inline(always)]
        fn vbroadcast_lane(_: Avx2, v: __m256d, lane: usize) -> __m256d {
            let l = 2 * (lane & 3) as i32;
            // SAFETY: see above; the permutation reads the two 32-bit halves of 64-bit lane
            // `lane` (the index's low three bits pick a 32-bit lane; no memory is touched).
            unsafe {
                let idx = _mm256_add_epi32(
                    _mm256_set1_epi32(l),
                    _mm256_setr_epi32(0, 1, 0, 1, 0, 1, 0, 1),
                );
                _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), idx))
            }
        }
        #[inline(always)]
        fn vfirst(_: Avx2, v: __m256d) -> f64 {
            // SAFETY: see above.
            unsafe { _mm256_cvtsd_f64(v) }
        }
        #[inline(always)]
        fn vload(_: Avx2, x: &[f64]) -> __m256d {
            let x = &x[..4];
            // SAFETY: see above; `x` has 4 entries.
            unsafe { _mm256_loadu_pd(x.as_ptr()) }
        }
        #[inline(always)]
        fn vload_part(s: Avx2, x: &[f64]) -> __m256d {
            let m = mask_pd(s, x.len());
            // SAFETY: see above; the mask covers `min(x.len(), 4)` lanes.
            unsafe { _mm256_maskload_pd(x.as_ptr(), m) }
        }
        #[inline(always)]
        fn vstore(_: Avx2, x: &mut [f64], v: __m256d) {
            let x = &mut x[..4];
            // SAFETY: see above; `x` has 4 entries.
            unsafe { _mm256_storeu_pd(x.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn vstore_part(s: Avx2, x: &mut [f64], v: __m256d) {
            let m = mask_pd(s, x.len());
            // SAFETY: see above; the mask covers `min(x.len(), 4)` lanes.
            unsafe { _mm256_maskstore_pd(x.as_mut_ptr(), m, v) }
        }
        #[inline(always)]
        fn vadd(_: Avx2, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn vsub(_: Avx2, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn vmul(_: Avx2, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn vmul_add(_: Avx2, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_fmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn vneg_mul_add(_: Avx2, a: __m256d, b: __m256d, c: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_fnmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn vabs(_: Avx2, a: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), a) }
        }
        #[inline(always)]
        fn vmax(_: Avx2, a: __m256d, b: __m256d) -> __m256d {
            // SAFETY: see above.
            unsafe { _mm256_max_pd(a, b) }
        }
        #[inline(always)]
        fn vsum(_: Avx2, v: __m256d) -> f64 {
            // SAFETY: see above.
            unsafe {
                let s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
                _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
            }
        }
        #[inline(always)]
        fn vmax_lane(_: Avx2, v: __m256d) -> f64 {
            // SAFETY: see above.
            unsafe {
                let s = _mm_max_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
                _mm_cvtsd_f64(_mm_max_sd(s, _mm_unpackhi_pd(s, s)))
            }
        }
        #[inline(always)]
        fn vtranspose4(_: Avx2, v: [__m256d; 4]) -> [__m256d; 4] {
            // SAFETY: see above.
            unsafe {
                // Pairs of rows interleaved, then the 128-bit halves exchanged.
                let a = _mm256_unpacklo_pd(v[0], v[1]); // v0[0] v1[0] v0[2] v1[2]
                let b = _mm256_unpackhi_pd(v[0], v[1]); // v0[1] v1[1] v0[3] v1[3]
                let c = _mm256_unpacklo_pd(v[2], v[3]);
                let d = _mm256_unpackhi_pd(v[2], v[3]);
                [
                    _mm256_permute2f128_pd(a, c, 0x20),
                    _mm256_permute2f128_pd(b, d, 0x20),
                    _mm256_permute2f128_pd(a, c, 0x31),
                    _mm256_permute2f128_pd(b, d, 0x31),
                ]
            }
        }
    }

    impl Lanes<Avx2> for f32 {
        type V = __m256;
        const WIDTH: usize = 8;
        type M = (__m256i, usize);
        #[inline(always)]
        fn vload_block<const NV: usize, const FULL: bool>(
            _: Avx2,
            x: &[Self],
            m: Self::M,
        ) -> [Self::V; NV] {
            let need = (NV - 1) * 8 + if FULL { 8 } else { m.1 };
            let x = &x[..need];
            let p = x.as_ptr();
            // SAFETY: see above; `x` has `need` entries: the full vectors read entries
            // `8 t..8 (t + 1)` for `t < NV - 1` (or `< NV` with FULL), below `need`, and the
            // masked one only the `m.1` lanes after `8 (NV - 1)`.
            unsafe {
                let mut v = [_mm256_loadu_ps(p); NV];
                for (t, vt) in v.iter_mut().enumerate() {
                    *vt = if FULL || t + 1 < NV {
                        _mm256_loadu_ps(p.add(8 * t))
                    } else {
                        _mm256_maskload_ps(p.add(8 * t), m.0)
                    };
                }
                v
            }
        }
        #[inline(always)]
        fn vstore_block<const NV: usize, const FULL: bool>(
            _: Avx2,
            x: &mut [Self],
            m: Self::M,
            v: &[Self::V; NV],
        ) {
            let need = (NV - 1) * 8 + if FULL { 8 } else { m.1 };
            let x = &mut x[..need];
            let p = x.as_mut_ptr();
            // SAFETY: as for `vload_block`: every lane written is below `need`.
            unsafe {
                for (t, vt) in v.iter().enumerate() {
                    if FULL || t + 1 < NV {
                        _mm256_storeu_ps(p.add(8 * t), *vt);
                    } else {
                        _mm256_maskstore_ps(p.add(8 * t), m.0, *vt);
                    }
                }
            }
        }
        #[inline(always)]
        fn vmask(s: Avx2, len: usize) -> (__m256i, usize) {
            (mask_ps(s, len), len.min(8))
        }
        #[inline(always)]
        fn vload_mask(_: Avx2, x: &[f32], m: (__m256i, usize)) -> __m256 {
            let x = &x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm256_maskload_ps(x.as_ptr(), m.0) }
        }
        #[inline(always)]
        fn vstore_mask(_: Avx2, x: &mut [f32], m: (__m256i, usize), v: __m256) {
            let x = &mut x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm256_maskstore_ps(x.as_mut_ptr(), m.0, v) }
        }
        #[inline(always)]
        fn vzero(_: Avx2) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_setzero_ps() }
        }
        #[inline(always)]
        fn vsplat(_: Avx2, v: f32) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_set1_ps(v) }
        }
        #[inline(always)]
        fn vbroadcast_lane(_: Avx2, v: __m256, lane: usize) -> __m256 {
            // SAFETY: see above; the index's low three bits pick the lane.
            unsafe { _mm256_permutevar8x32_ps(v, _mm256_set1_epi32((lane & 7) as i32)) }
        }
        #[inline(always)]
        fn vfirst(_: Avx2, v: __m256) -> f32 {
            // SAFETY: see above.
            unsafe { _mm256_cvtss_f32(v) }
        }
        #[inline(always)]
        fn vload(_: Avx2, x: &[f32]) -> __m256 {
            let x = &x[..8];
            // SAFETY: see above; `x` has 8 entries.
            unsafe { _mm256_loadu_ps(x.as_ptr()) }
        }
        #[inline(always)]
        fn vload_part(s: Avx2, x: &[f32]) -> __m256 {
            let m = mask_ps(s, x.len());
            // SAFETY: see above; the mask covers `min(x.len(), 8)` lanes.
            unsafe { _mm256_maskload_ps(x.as_ptr(), m) }
        }
        #[inline(always)]
        fn vstore(_: Avx2, x: &mut [f32], v: __m256) {
            let x = &mut x[..8];
            // SAFETY: see above; `x` has 8 entries.
            unsafe { _mm256_storeu_ps(x.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn vstore_part(s: Avx2, x: &mut [f32], v: __m256) {
            let m = mask_ps(s, x.len());
            // SAFETY: see above; the mask covers `min(x.len(), 8)` lanes.
            unsafe { _mm256_maskstore_ps(x.as_mut_ptr(), m, v) }
        }
        #[inline(always)]
        fn vadd(_: Avx2, a: __m256, b: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_add_ps(a, b) }
        }
        #[inline(always)]
        fn vsub(_: Avx2, a: __m256, b: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_sub_ps(a, b) }
        }
        #[inline(always)]
        fn vmul(_: Avx2, a: __m256, b: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_mul_ps(a, b) }
        }
        #[inline(always)]
        fn vmul_add(_: Avx2, a: __m256, b: __m256, c: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_fmadd_ps(a, b, c) }
        }
        #[inline(always)]
        fn vneg_mul_add(_: Avx2, a: __m256, b: __m256, c: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_fnmadd_ps(a, b, c) }
        }
        #[inline(always)]
        fn vabs(_: Avx2, a: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), a) }
        }
        #[inline(always)]
        fn vmax(_: Avx2, a: __m256, b: __m256) -> __m256 {
            // SAFETY: see above.
            unsafe { _mm256_max_ps(a, b) }
        }
        #[inline(always)]
        fn vsum(_: Avx2, v: __m256) -> f32 {
            // SAFETY: see above.
            unsafe {
                let s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
                let h = _mm_movehdup_ps(s);
                let s = _mm_add_ps(s, h);
                _mm_cvtss_f32(_mm_add_ss(s, _mm_movehl_ps(h, s)))
            }
        }
        #[inline(always)]
        fn vmax_lane(_: Avx2, v: __m256) -> f32 {
            // SAFETY: see above.
            unsafe {
                let s = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
                let h = _mm_movehdup_ps(s);
                let s = _mm_max_ps(s, h);
                _mm_cvtss_f32(_mm_max_ss(s, _mm_movehl_ps(h, s)))
            }
        }
    }

    // SAFETY (for every `unsafe` block in the two impls below): an `Avx512` value exists
    // only when `Avx512::detect` found AVX-512F on this CPU. Whole-vector loads and stores
    // touch exactly `WIDTH` entries of a slice first cut to that length; masked ones only the
    // lanes below `x.len()`.

    impl Lanes<Avx512> for f64 {
        type V = __m512d;
        const WIDTH: usize = 8;
        #[inline(always)]
        fn avx2_within(s: Avx512) -> Option<Avx2> {
            Some(s.avx2())
        }
        type M = (__mmask8, usize);
        #[inline(always)]
        fn vload_block<const NV: usize, const FULL: bool>(
            _: Avx512,
            x: &[Self],
            m: Self::M,
        ) -> [Self::V; NV] {
            let need = (NV - 1) * 8 + if FULL { 8 } else { m.1 };
            let x = &x[..need];
            let p = x.as_ptr();
            // SAFETY: see above; `x` has `need` entries: the full vectors read entries
            // `8 t..8 (t + 1)` for `t < NV - 1` (or `< NV` with FULL), below `need`, and the
            // masked one only the `m.1` lanes after `8 (NV - 1)`.
            unsafe {
                let mut v = [_mm512_loadu_pd(p); NV];
                for (t, vt) in v.iter_mut().enumerate() {
                    *vt = if FULL || t + 1 < NV {
                        _mm512_loadu_pd(p.add(8 * t))
                    } else {
                        _mm512_maskz_loadu_pd(m.0, p.add(8 * t))
                    };
                }
                v
            }
        }
        #[inline(always)]
        fn vstore_block<const NV: usize, const FULL: bool>(
            _: Avx512,
            x: &mut [Self],
            m: Self::M,
            v: &[Self::V; NV],
        ) {
            let need = (NV - 1) * 8 + if FULL { 8 } else { m.1 };
            let x = &mut x[..need];
            let p = x.as_mut_ptr();
            // SAFETY: as for `vload_block`: every lane written is below `need`.
            unsafe {
                for (t, vt) in v.iter().enumerate() {
                    if FULL || t + 1 < NV {
                        _mm512_storeu_pd(p.add(8 * t), *vt);
                    } else {
                        _mm512_mask_storeu_pd(p.add(8 * t), m.0, *vt);
                    }
                }
            }
        }
        #[inline(always)]
        fn vmask(_: Avx512, len: usize) -> (__mmask8, usize) {
            let len = len.min(8);
            (((1u32 << len) - 1) as __mmask8, len)
        }
        #[inline(always)]
        fn vload_mask(_: Avx512, x: &[f64], m: (__mmask8, usize)) -> __m512d {
            let x = &x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm512_maskz_loadu_pd(m.0, x.as_ptr()) }
        }
        #[inline(always)]
        fn vstore_mask(_: Avx512, x: &mut [f64], m: (__mmask8, usize), v: __m512d) {
            let x = &mut x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm512_mask_storeu_pd(x.as_mut_ptr(), m.0, v) }
        }
        #[inline(always)]
        fn vzero(_: Avx512) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_setzero_pd() }
        }
        #[inline(always)]
        fn vsplat(_: Avx512, v: f64) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_set1_pd(v) }
        }
        #[inline(always)]
        fn vbroadcast_lane(_: Avx512, v: __m512d, lane: usize) -> __m512d {
            // SAFETY: see above; the index's low three bits pick the lane.
            unsafe { _mm512_permutexvar_pd(_mm512_set1_epi64((lane & 7) as i64), v) }
        }
        #[inline(always)]
        fn vfirst(_: Avx512, v: __m512d) -> f64 {
            // SAFETY: see above.
            unsafe { _mm512_cvtsd_f64(v) }
        }
        #[inline(always)]
        fn vload(_: Avx512, x: &[f64]) -> __m512d {
            let x = &x[..8];
            // SAFETY: see above; `x` has 8 entries.
            unsafe { _mm512_loadu_pd(x.as_ptr()) }
        }
        #[inline(always)]
        fn vload_part(_: Avx512, x: &[f64]) -> __m512d {
            let m = ((1u32 << x.len().min(8)) - 1) as __mmask8;
            // SAFETY: see above; the mask covers `min(x.len(), 8)` lanes.
            unsafe { _mm512_maskz_loadu_pd(m, x.as_ptr()) }
        }
        #[inline(always)]
        fn vstore(_: Avx512, x: &mut [f64], v: __m512d) {
            let x = &mut x[..8];
            // SAFETY: see above; `x` has 8 entries.
            unsafe { _mm512_storeu_pd(x.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn vstore_part(_: Avx512, x: &mut [f64], v: __m512d) {
            let m = ((1u32 << x.len().min(8)) - 1) as __mmask8;
            // SAFETY: see above; the mask covers `min(x.len(), 8)` lanes.
            unsafe { _mm512_mask_storeu_pd(x.as_mut_ptr(), m, v) }
        }
        #[inline(always)]
        fn vadd(_: Avx512, a: __m512d, b: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_add_pd(a, b) }
        }
        #[inline(always)]
        fn vsub(_: Avx512, a: __m512d, b: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_sub_pd(a, b) }
        }
        #[inline(always)]
        fn vmul(_: Avx512, a: __m512d, b: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_mul_pd(a, b) }
        }
        #[inline(always)]
        fn vmul_add(_: Avx512, a: __m512d, b: __m512d, c: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_fmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn vneg_mul_add(_: Avx512, a: __m512d, b: __m512d, c: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_fnmadd_pd(a, b, c) }
        }
        #[inline(always)]
        fn vabs(_: Avx512, a: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_abs_pd(a) }
        }
        #[inline(always)]
        fn vmax(_: Avx512, a: __m512d, b: __m512d) -> __m512d {
            // SAFETY: see above.
            unsafe { _mm512_max_pd(a, b) }
        }
        #[inline(always)]
        fn vsum(_: Avx512, v: __m512d) -> f64 {
            // SAFETY: see above.
            unsafe { _mm512_reduce_add_pd(v) }
        }
        #[inline(always)]
        fn vmax_lane(_: Avx512, v: __m512d) -> f64 {
            // SAFETY: see above.
            unsafe { _mm512_reduce_max_pd(v) }
        }
    }

    impl Lanes<Avx512> for f32 {
        type V = __m512;
        const WIDTH: usize = 16;
        #[inline(always)]
        fn avx2_within(s: Avx512) -> Option<Avx2> {
            Some(s.avx2())
        }
        type M = (__mmask16, usize);
        #[inline(always)]
        fn vload_block<const NV: usize, const FULL: bool>(
            _: Avx512,
            x: &[Self],
            m: Self::M,
        ) -> [Self::V; NV] {
            let need = (NV - 1) * 16 + if FULL { 16 } else { m.1 };
            let x = &x[..need];
            let p = x.as_ptr();
            // SAFETY: see above; `x` has `need` entries: the full vectors read entries
            // `16 t..16 (t + 1)` for `t < NV - 1` (or `< NV` with FULL), below `need`, and the
            // masked one only the `m.1` lanes after `16 (NV - 1)`.
            unsafe {
                let mut v = [_mm512_loadu_ps(p); NV];
                for (t, vt) in v.iter_mut().enumerate() {
                    *vt = if FULL || t + 1 < NV {
                        _mm512_loadu_ps(p.add(16 * t))
                    } else {
                        _mm512_maskz_loadu_ps(m.0, p.add(16 * t))
                    };
                }
                v
            }
        }
        #[inline(always)]
        fn vstore_block<const NV: usize, const FULL: bool>(
            _: Avx512,
            x: &mut [Self],
            m: Self::M,
            v: &[Self::V; NV],
        ) {
            let need = (NV - 1) * 16 + if FULL { 16 } else { m.1 };
            let x = &mut x[..need];
            let p = x.as_mut_ptr();
            // SAFETY: as for `vload_block`: every lane written is below `need`.
            unsafe {
                for (t, vt) in v.iter().enumerate() {
                    if FULL || t + 1 < NV {
                        _mm512_storeu_ps(p.add(16 * t), *vt);
                    } else {
                        _mm512_mask_storeu_ps(p.add(16 * t), m.0, *vt);
                    }
                }
            }
        }
        #[inline(always)]
        fn vmask(_: Avx512, len: usize) -> (__mmask16, usize) {
            let len = len.min(16);
            (((1u32 << len) - 1) as __mmask16, len)
        }
        #[inline(always)]
        fn vload_mask(_: Avx512, x: &[f32], m: (__mmask16, usize)) -> __m512 {
            let x = &x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm512_maskz_loadu_ps(m.0, x.as_ptr()) }
        }
        #[inline(always)]
        fn vstore_mask(_: Avx512, x: &mut [f32], m: (__mmask16, usize), v: __m512) {
            let x = &mut x[..m.1];
            // SAFETY: see above; the mask covers `m.1 <= x.len()` lanes.
            unsafe { _mm512_mask_storeu_ps(x.as_mut_ptr(), m.0, v) }
        }
        #[inline(always)]
        fn vzero(_: Avx512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_setzero_ps() }
        }
        #[inline(always)]
        fn vsplat(_: Avx512, v: f32) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_set1_ps(v) }
        }
        #[inline(always)]
        fn vbroadcast_lane(_: Avx512, v: __m512, lane: usize) -> __m512 {
            // SAFETY: see above; the index's low four bits pick the lane.
            unsafe { _mm512_permutexvar_ps(_mm512_set1_epi32((lane & 15) as i32), v) }
        }
        #[inline(always)]
        fn vfirst(_: Avx512, v: __m512) -> f32 {
            // SAFETY: see above.
            unsafe { _mm512_cvtss_f32(v) }
        }
        #[inline(always)]
        fn vload(_: Avx512, x: &[f32]) -> __m512 {
            let x = &x[..16];
            // SAFETY: see above; `x` has 16 entries.
            unsafe { _mm512_loadu_ps(x.as_ptr()) }
        }
        #[inline(always)]
        fn vload_part(_: Avx512, x: &[f32]) -> __m512 {
            let m = ((1u32 << x.len().min(16)) - 1) as __mmask16;
            // SAFETY: see above; the mask covers `min(x.len(), 16)` lanes.
            unsafe { _mm512_maskz_loadu_ps(m, x.as_ptr()) }
        }
        #[inline(always)]
        fn vstore(_: Avx512, x: &mut [f32], v: __m512) {
            let x = &mut x[..16];
            // SAFETY: see above; `x` has 16 entries.
            unsafe { _mm512_storeu_ps(x.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn vstore_part(_: Avx512, x: &mut [f32], v: __m512) {
            let m = ((1u32 << x.len().min(16)) - 1) as __mmask16;
            // SAFETY: see above; the mask covers `min(x.len(), 16)` lanes.
            unsafe { _mm512_mask_storeu_ps(x.as_mut_ptr(), m, v) }
        }
        #[inline(always)]
        fn vadd(_: Avx512, a: __m512, b: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_add_ps(a, b) }
        }
        #[inline(always)]
        fn vsub(_: Avx512, a: __m512, b: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_sub_ps(a, b) }
        }
        #[inline(always)]
        fn vmul(_: Avx512, a: __m512, b: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_mul_ps(a, b) }
        }
        #[inline(always)]
        fn vmul_add(_: Avx512, a: __m512, b: __m512, c: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_fmadd_ps(a, b, c) }
        }
        #[inline(always)]
        fn vneg_mul_add(_: Avx512, a: __m512, b: __m512, c: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_fnmadd_ps(a, b, c) }
        }
        #[inline(always)]
        fn vabs(_: Avx512, a: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_abs_ps(a) }
        }
        #[inline(always)]
        fn vmax(_: Avx512, a: __m512, b: __m512) -> __m512 {
            // SAFETY: see above.
            unsafe { _mm512_max_ps(a, b) }
        }
        #[inline(always)]
        fn vsum(_: Avx512, v: __m512) -> f32 {
            // SAFETY: see above.
            unsafe { _mm512_reduce_add_ps(v) }
        }
        #[inline(always)]
        fn vmax_lane(_: Avx512, v: __m512) -> f32 {
            // SAFETY: see above.
            unsafe { _mm512_reduce_max_ps(v) }
        }
    }
}
