//! Support for the fuzz targets: bytes to problems ([`gen`]), independent checks of what a
//! solve claims ([`check`]), and the drivers the targets call.

// As in the main workspace: index loops mirror the formulas, and `!(a <= b)` deliberately
// means "not at most, or NaN".
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod check;
pub mod gen;

use check::{check_agree, check_outcome, kind};
use gen::{Bytes, Case};
use qp_dual::{
    DynSolver, FixedProblem, FixedSolver, InitialActiveSet, Problem, Settings, SolveError,
    WarmStart,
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

/// Solves `case` with a `DynSolver` (cold, then warm from the case's list and from the
/// previous active set with the factorization reused) and checks each outcome; returns the
/// cold outcome and x.
pub fn solve_dyn_checked(
    solver: &mut DynSolver,
    prob: &Problem,
    warm: &[qp_dual::Constraint],
) -> (Result<(), SolveError>, Vec<f64>) {
    let settings = solver.settings;
    if known_defect(prob).is_some() {
        return (Err(SolveError::MaxIterations { iterations: 0 }), Vec::new());
    }
    let cold = solver.solve(prob).map(|_| ());
    if let Err(m) = check_outcome(prob, &[], &cold, &solver.solution(), &settings) {
        fail(prob, "DynSolver cold", &m);
    }
    let x_cold = solver.solution().x.to_vec();
    if !warm.is_empty() {
        let ws = WarmStart {
            reuse_factorization: false,
            active_set: InitialActiveSet::Given(warm),
        };
        let r = solver.solve_warm(prob, &ws).map(|_| ());
        if let Err(m) = check_outcome(prob, warm, &r, &solver.solution(), &settings) {
            fail(prob, &format!("DynSolver warm from {warm:?}"), &m);
        }
    }
    // Re-solve warm from the last active set, reusing the factorization when there is one.
    if cold.is_ok() {
        let ws = WarmStart {
            reuse_factorization: true,
            active_set: InitialActiveSet::Previous,
        };
        let r = solver.solve_warm(prob, &ws).map(|_| ());
        if let Err(m) = check_outcome(prob, &[], &r, &solver.solution(), &settings) {
            fail(prob, "DynSolver warm (previous, factorization reused)", &m);
        }
    }
    (cold, x_cold)
}

/// The solve_fixed target's body for one shape.
pub fn fixed_case<const N: usize, const ME: usize, const MI: usize>(b: &mut Bytes) {
    let Case { problem, warm } = gen::problem(b, N, ME, MI, true);
    let mut qp = FixedProblem::<N, ME, MI>::default();
    for i in 0..N {
        qp.p[i].copy_from_slice(&problem.p[i * N..(i + 1) * N]);
    }
    qp.q.copy_from_slice(&problem.q);
    for i in 0..ME {
        qp.a[i].copy_from_slice(&problem.a[i * N..(i + 1) * N]);
    }
    qp.b.copy_from_slice(&problem.b);
    for i in 0..MI {
        qp.c[i].copy_from_slice(&problem.c[i * N..(i + 1) * N]);
    }
    qp.l.copy_from_slice(&problem.l);
    qp.u.copy_from_slice(&problem.u);
    qp.lb.copy_from_slice(&problem.lb);
    qp.ub.copy_from_slice(&problem.ub);
    let view = qp.as_problem();
    if known_defect(&view).is_some() {
        return;
    }

    let mut fixed = FixedSolver::<N, ME, MI>::new();
    let settings: Settings = fixed.settings;
    let r_fixed = fixed.solve(&qp).map(|_| ());
    if let Err(m) = check_outcome(&view, &[], &r_fixed, &fixed.solution(), &settings) {
        fail(&view, "FixedSolver cold", &m);
    }
    let x_fixed = fixed.solution().x.to_vec();
    if !warm.is_empty() {
        let ws = WarmStart {
            reuse_factorization: true,
            active_set: InitialActiveSet::Given(&warm),
        };
        let r = fixed.solve_warm(&qp, &ws).map(|_| ());
        if let Err(m) = check_outcome(&view, &warm, &r, &fixed.solution(), &settings) {
            fail(&view, &format!("FixedSolver warm from {warm:?}"), &m);
        }
    }

    // The same data through the runtime-sized front-end (a workspace with room to spare).
    let mut dynamic = DynSolver::new(N + 1, ME + 1, MI + 1);
    let (r_dyn, x_dyn) = solve_dyn_checked(&mut dynamic, &view, &[]);
    if let Err(m) = check_agree(&r_fixed, &x_fixed, &r_dyn, &x_dyn) {
        fail(&view, "FixedSolver vs DynSolver", &m);
    }
    let _ = kind(&r_fixed);
}
