//! The floating-point types the solver runs in: `f64` (the default) and `f32`.
//!
//! [`Real`] is sealed: the algorithm is written once over it, and its SIMD kernels have an
//! implementation for each of the two types.

use core::fmt::{Debug, Display, LowerExp};
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A floating-point type qp-dual can solve in: `f64` or `f32`. Sealed: the SIMD kernels
/// have an implementation for each of the two.
///
/// The default tolerances of [`Settings`](crate::Settings) scale with the type's machine
/// epsilon (see [`Real::DEFAULT_EPS_REL`] and the other constants).
pub trait Real: sealed::Sealed + Scalar + crate::simd::AllLanes {
    /// Default [`Settings::eps_abs`](crate::Settings::eps_abs): `1e-12` for `f64`, `1e-7`
    /// for `f32`.
    const DEFAULT_EPS_ABS: f64;
    /// Default [`Settings::eps_rel`](crate::Settings::eps_rel): `1e-9` for `f64` (about
    /// `4.5e6 eps`), `1e-5` for `f32` (about `84 eps`).
    const DEFAULT_EPS_REL: f64;
    /// Default [`Settings::dependency_tolerance`](crate::Settings::dependency_tolerance):
    /// `1e-10` for `f64`, `1e-5` for `f32`.
    const DEFAULT_DEPENDENCY: f64;
    /// Default [`Settings::pivot_tolerance`](crate::Settings::pivot_tolerance): `1e-12` for
    /// `f64`, `1e-6` for `f32`.
    const DEFAULT_PIVOT: f64;
    /// Default [`Settings::proximal`](crate::Settings::proximal): `1e-6` for `f64`, `1e-3`
    /// for `f32`.
    const DEFAULT_PROXIMAL: f64;
    /// Default [`Settings::normal_equations`](crate::Settings::normal_equations): `true`
    /// for `f64`, `false` for `f32` (whose 24 bits cannot spare the squared condition
    /// number of the normal equations).
    const DEFAULT_NORMAL_EQUATIONS: bool;
}

/// The arithmetic the algorithm needs of its scalar (the part of [`Real`] that kernels,
/// generic over an instruction set as well, can use without naming every SIMD impl).
pub trait Scalar:
    Copy
    + Default
    + Debug
    + Display
    + LowerExp
    + PartialOrd
    + PartialEq
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Machine epsilon.
    const EPSILON: Self;
    /// The smallest positive normal number.
    const MIN_POSITIVE: Self;
    /// `+inf`.
    const INFINITY: Self;
    /// `-inf`.
    const NEG_INFINITY: Self;

    /// The nearest value of this type.
    fn from_f64(v: f64) -> Self;
    /// The value as an `f64` (exact).
    fn to_f64(self) -> f64;
    /// Square root (`libm` without `std`).
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Whether the value is neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// Whether the value is NaN.
    fn is_nan(self) -> bool;
    /// The larger of the two (the other one if one is NaN).
    fn max(self, other: Self) -> Self;
    /// The smaller of the two (the other one if one is NaN).
    fn min(self, other: Self) -> Self;
}

macro_rules! real {
    ($t:ident, $sqrt:ident, $eps_abs:expr, $eps_rel:expr, $dep:expr, $pivot:expr,
     $prox:expr, $normal:expr) => {
        impl Real for $t {
            const DEFAULT_EPS_ABS: f64 = $eps_abs;
            const DEFAULT_EPS_REL: f64 = $eps_rel;
            const DEFAULT_DEPENDENCY: f64 = $dep;
            const DEFAULT_PIVOT: f64 = $pivot;
            const DEFAULT_PROXIMAL: f64 = $prox;
            const DEFAULT_NORMAL_EQUATIONS: bool = $normal;
        }

        impl Scalar for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const EPSILON: Self = $t::EPSILON;
            const MIN_POSITIVE: Self = $t::MIN_POSITIVE;
            const INFINITY: Self = $t::INFINITY;
            const NEG_INFINITY: Self = $t::NEG_INFINITY;

            #[inline(always)]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                #[cfg(feature = "std")]
                {
                    extern crate std;
                    <$t>::sqrt(self)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$sqrt(self)
                }
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                <$t>::max(self, other)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                <$t>::min(self, other)
            }
        }
    };
}

real!(f64, sqrt, 1e-12, 1e-9, 1e-10, 1e-12, 1e-6, true);
real!(f32, sqrtf, 1e-7, 1e-5, 1e-5, 1e-6, 1e-3, false);
