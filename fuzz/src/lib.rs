//! Support for the fuzz targets: bytes to problems ([`gen`]), independent checks of what a
//! solve claims ([`check`]), and the drivers the targets call.

// As in the main workspace: index loops mirror the formulas, and `!(a <= b)` deliberately
// means "not at most, or NaN".
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod check;
pub mod gen;

use check::{check_agree, check_outcome, kind, Answer, Precision};
use gen::{Bytes, Case};
use qp_dual::{
    DenseProblem, DynSolver, FixedProblem, FixedSolver, InitialActiveSet, Problem, Real, Settings,
    SolveError, WarmStart,
};

/// Inputs that hit a defect already reported and not yet fixed (README.md, "Defects
/// found"): the targets skip them so that a run looks for new ones. Empty: D1 (`me > n`
/// panicked) was the one entry, fixed in b6084e3. `QP_FUZZ_ALL=1` turns skipping off.
pub fn known_defect(_prob: &Problem) -> Option<&'static str> {
    if std::env::var_os("QP_FUZZ_ALL").is_some() {
        return None;
    }
    None
}

/// Whether a failed check is a known open defect (skipped unless `QP_FUZZ_ALL` is set).
/// Empty: D2, D3, D5 and D6 (messages tagged with the `check` prefixes) were fixed in
/// b6084e3. To skip a class while it is open, match its prefix here, for instance
/// `message.starts_with(check::CAP_EXCEEDED)`.
pub fn known_failure(_prob: &Problem, _message: &str) -> bool {
    if std::env::var_os("QP_FUZZ_ALL").is_some() {
        return false;
    }
    false
}

/// Panics (so libFuzzer keeps the input) with the problem as qp-json when a check fails.
pub fn fail(prob: &Problem, what: &str, message: &str) {
    if known_failure(prob, message) {
        return;
    }
    let json = qp_dual::json::problem_to_json(prob, Some("fuzz"));
    panic!("{what}: {message}\nproblem: {json}");
}

/// Solves `prob` with a `DynSolver` (cold, then warm from `warm` and from the previous
/// active set with the factorization reused) and checks each outcome against `checked`, the
/// same data in f64 (for an f32 solve, its data widened; for f64, `prob` itself); returns
/// the cold outcome and x (in f64).
pub fn solve_dyn_checked<T: Real>(
    solver: &mut DynSolver<T>,
    prob: &Problem<T>,
    checked: &Problem,
    warm: &[qp_dual::Constraint],
) -> (Result<(), SolveError>, Vec<f64>) {
    let settings = solver.settings;
    if known_defect(checked).is_some() {
        return (Err(SolveError::MaxIterations { iterations: 0 }), Vec::new());
    }
    let cold = solver.solve(prob).map(|_| ());
    let answer = Answer::of(&solver.solution());
    if let Err(m) = check_outcome(checked, &[], &cold, &answer, &settings) {
        fail(checked, "DynSolver cold", &m);
    }
    if !warm.is_empty() {
        let ws = WarmStart {
            reuse_factorization: false,
            active_set: InitialActiveSet::Given(warm),
        };
        let r = solver.solve_warm(prob, &ws).map(|_| ());
        let a = Answer::of(&solver.solution());
        if let Err(m) = check_outcome(checked, warm, &r, &a, &settings) {
            fail(checked, &format!("DynSolver warm from {warm:?}"), &m);
        }
    }
    // Re-solve warm from the last active set, reusing the factorization when there is one.
    if cold.is_ok() {
        let ws = WarmStart {
            reuse_factorization: true,
            active_set: InitialActiveSet::Previous,
        };
        let r = solver.solve_warm(prob, &ws).map(|_| ());
        let a = Answer::of(&solver.solution());
        if let Err(m) = check_outcome(checked, &[], &r, &a, &settings) {
            fail(
                checked,
                "DynSolver warm (previous, factorization reused)",
                &m,
            );
        }
    }
    (cold, answer.x)
}

/// The data of `problem` rounded to `T`, and that rounded data widened back to f64 (what the
/// checks compare against).
fn rounded<T: Real>(problem: &DenseProblem) -> (DenseProblem<T>, DenseProblem) {
    let single: DenseProblem<T> = problem.cast();
    let widened = single.cast();
    (single, widened)
}

/// The solve_fixed (`T = f64`) and solve_fixed_f32 targets' body for one shape: the case's
/// data rounded to `T`, solved cold and warm by `FixedSolver` and by `DynSolver`, each
/// outcome checked, the two front-ends compared.
pub fn fixed_case<const N: usize, const ME: usize, const MI: usize, T: Real>(b: &mut Bytes) {
    let Case { problem, warm } = gen::problem(b, N, ME, MI, true);
    let (data, widened) = rounded::<T>(&problem);
    let checked = widened.as_problem();
    if known_defect(&checked).is_some() {
        return;
    }
    // Data that cannot be put in the arrays (it never happens: the generator makes the
    // lengths) would be a generator bug.
    let qp = FixedProblem::<N, ME, MI, T>::from_problem(&data.as_problem())
        .expect("the generator makes arrays of the shape's lengths");

    let mut fixed = FixedSolver::<N, ME, MI, T>::new();
    let settings: Settings<T> = fixed.settings;
    let r_fixed = fixed.solve(&qp).map(|_| ());
    let answer = Answer::of(&fixed.solution());
    if let Err(m) = check_outcome(&checked, &[], &r_fixed, &answer, &settings) {
        fail(&checked, "FixedSolver cold", &m);
    }
    if !warm.is_empty() {
        let ws = WarmStart {
            reuse_factorization: true,
            active_set: InitialActiveSet::Given(&warm),
        };
        let r = fixed.solve_warm(&qp, &ws).map(|_| ());
        let a = Answer::of(&fixed.solution());
        if let Err(m) = check_outcome(&checked, &warm, &r, &a, &settings) {
            fail(&checked, &format!("FixedSolver warm from {warm:?}"), &m);
        }
    }

    // The same data through the runtime-sized front-end (a workspace with room to spare).
    let mut dynamic = DynSolver::<T>::with_capacity(N + 1, ME + 1, MI + 1);
    let (r_dyn, x_dyn) = solve_dyn_checked(&mut dynamic, &data.as_problem(), &checked, &[]);
    if let Err(m) = check_agree(&r_fixed, &answer.x, &r_dyn, &x_dyn, Precision::of::<T>()) {
        fail(&checked, "FixedSolver vs DynSolver", &m);
    }
    let _ = kind(&r_fixed);
}
