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
//! - [`DynSolver`] (feature `alloc`) allocates one workspace for maximum sizes up front and
//!   then solves any problem that fits without allocating.
//!
//! Both run the same algorithm ([`active_set`](crate) module docs describe it). A solve
//! returns a [`Solution`] (x, multipliers in OSQP's sign convention, active set, objective,
//! iterations) or a [`SolveError`] that says why not: infeasible (with the row at fault and a
//! Farkas certificate), iteration cap, `P` not positive definite (which pivot), invalid input
//! (which array and entry), or a failed final KKT check.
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
#![forbid(unsafe_code)]

mod active_set;
mod factor;
mod fixed;
mod linalg;
mod problem;
mod status;

#[cfg(feature = "alloc")]
mod dynamic;
#[cfg(any(feature = "nalgebra", feature = "faer"))]
mod interop;
#[cfg(feature = "cli")]
pub mod json;
#[cfg(feature = "alloc")]
mod owned;

pub use fixed::{FixedProblem, FixedSolver};
pub use problem::{Problem, INFINITY_BOUND, SYMMETRY_TOLERANCE};
pub use status::{
    Constraint, Field, InitialActiveSet, InputError, InputErrorKind, Settings, Solution,
    SolveError, WarmStart,
};

#[cfg(feature = "alloc")]
pub use dynamic::DynSolver;
#[cfg(feature = "alloc")]
pub use owned::DenseProblem;
