//! # qp-dual
//!
//! A dense *dual active-set* solver (Goldfarb and Idnani's method) for small strictly convex
//! quadratic programs:
//!
//! ```text
//! minimize    1/2 x'Px + q'x
//! subject to  A x = b,   l <= C x <= u,   lb <= x <= ub
//! ```
//!
//! with `P` symmetric positive definite; any side of `l, u, lb, ub` may be infinite.
//!
//! - [`FixedSolver`] is sized by const generics: no heap at all, `#![no_std]` without
//!   dependencies but `libm`.
//! - `DynSolver` (feature `alloc`) allocates one workspace for maximum sizes up front and
//!   then solves any problem that fits without allocating.
//!
//! Both run the same algorithm, written once over slices and over the scalar ([`Real`]:
//! `f64` by default, `f32` for single-precision FPUs), on buffers defined once for both, with
//! kernels chosen at run time for the CPU ([`SimdLevel`]). A solve returns a
//! [`Solution`] (x, multipliers in OSQP's sign convention, active set, objective,
//! iterations, and the [`Status`] that says what it holds) or a [`SolveError`] that says why
//! not: infeasible (with the row at fault and a Farkas certificate), unbounded (with a
//! direction of descent), an iteration cap, `P` not positive semidefinite (which pivot),
//! invalid input (which array and entry), or an answer that failed its final check (and
//! why). It never panics, and never calls an answer optimal that does not pass the KKT
//! check at the stated tolerances ([`Settings`]).
//!
//! ## The algorithm
//!
//! 1. Validate the data (NaN, infinities, `l > u`, symmetry of `P`, lengths), then factor
//!    `P = U'U` (Cholesky). A semidefinite `P` switches to a proximal outer loop
//!    ([`Settings::proximal`]); an indefinite one is [`SolveError::NotConvex`].
//! 2. Equalities first, as one Householder QR of `U^-T A'`: the factor `R` of the active rows.
//!    Dependent equalities are skipped and must hold (else infeasible, with the dependency as
//!    certificate); for equality-only problems this is the whole solve.
//! 3. Optional warm start: given rows are added, dependent ones skipped, and rows with negative
//!    multipliers dropped, so any start gives the cold answer.
//! 4. The Goldfarb-Idnani loop: the most violated row side (scaled by its norm, each tested
//!    against its own tolerance) enters; full and partial steps; a blocking row is dropped,
//!    `R` and `J` (`J J' = P^-1`, `J' N = [R; 0]`) kept up to date with Givens rotations. One
//!    notion of "dependent" serves both the step and the add, and every add and drop counts
//!    toward the iteration cap.
//! 5. Multipliers to the output convention, the objective, and a KKT check at the stated
//!    tolerances ([`Settings::eps_abs`], [`Settings::eps_rel`]); a failure is
//!    [`SolveError::Inaccurate`] with its [`Inaccuracy`], never "optimal".
//!
//! ```
//! use qp_dual::{FixedProblem, FixedSolver, SolveError, Constraint};
//! // minimize 1/2 |x|^2 - x0  s.t.  x0 + x1 >= 2,  x1 <= 0.25
//! let mut qp = FixedProblem::<2, 0, 1>::default();
//! qp.p = [[1.0, 0.0], [0.0, 1.0]];
//! qp.q = [-1.0, 0.0];
//! qp.c = [[1.0, 1.0]];
//! qp.l = [2.0];
//! qp.ub = [f64::INFINITY, 0.25];
//! let mut solver = FixedSolver::new();
//! let sol = solver.solve(&qp)?;
//! assert!((sol.x[0] - 1.75).abs() < 1e-12 && (sol.x[1] - 0.25).abs() < 1e-12);
//! assert_eq!(sol.active_set.len(), 2);
//!
//! // Make it infeasible: x1 <= 0.25 and x0 <= 1 cannot give x0 + x1 >= 2.
//! qp.ub = [1.0, 0.25];
//! let err = solver.solve(&qp).unwrap_err();
//! assert!(matches!(err, SolveError::Infeasible { .. }));
//! # Ok::<(), SolveError>(())
//! ```
#![no_std]
// `unsafe` only in `simd.rs` (x86 intrinsics), which allows it for itself.
#![deny(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;

/// The README's examples, run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

mod active_set;
mod fixed;
mod kernels;
mod problem;
mod scalar;
mod simd;
mod status;
mod workspace;

#[cfg(feature = "alloc")]
mod dynamic;
#[cfg(any(feature = "nalgebra", feature = "faer"))]
mod interop;
#[cfg(feature = "json")]
pub mod json;
#[cfg(feature = "alloc")]
mod owned;

pub use fixed::{FixedProblem, FixedSolver};
pub use problem::{Problem, INFINITY_BOUND, SYMMETRY_TOLERANCE};
pub use scalar::Real;
pub use simd::SimdLevel;
pub use status::{
    Constraint, Field, Inaccuracy, InitialActiveSet, InputError, InputErrorKind, Settings,
    Solution, SolveError, Status, WarmStart,
};

#[cfg(feature = "alloc")]
pub use dynamic::DynSolver;
#[cfg(feature = "alloc")]
pub use owned::DenseProblem;
