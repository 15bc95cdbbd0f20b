//! Bytes -> a problem with n <= 16, me <= 8, mi <= 16 -> `DynSolver` (cold; warm from a
//! list of rows; warm from the previous active set with the factorization reused): no panic,
//! the iteration cap holds, Optimal passes an independent KKT check, Infeasible carries a
//! valid certificate, invalid input is reported as such.
#![no_main]

use libfuzzer_sys::fuzz_target;
use qp_dual::DynSolver;
use qp_dual_fuzz::{gen, gen::Bytes, solve_dyn_checked};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let n = b.below(17);
    let me = b.below(9);
    let mi = b.below(17);
    let case = gen::problem(&mut b, n, me, mi, false);
    let prob = case.problem.as_problem();
    // Sometimes a workspace larger than the problem (the slices are then sub-views).
    let extra = usize::from(b.bool()) * 3;
    let mut solver = DynSolver::new(n + extra, me + extra, mi + extra);
    let _ = solve_dyn_checked(&mut solver, &prob, &prob, &case.warm);
});
