//! Planted optima: choose x*, the active rows and their multipliers, derive q and the sides,
//! and check that x* and the multipliers come back (they are unique when the active rows are
//! independent and the multipliers nonzero).
#![cfg(feature = "alloc")]

mod common;

use common::{check_kkt, plant, Planted, Rng};
use qp_dual::{DynSolver, FixedProblem, FixedSolver};

fn assert_recovered(
    pl: &Planted,
    x: &[f64],
    y_eq: &[f64],
    y_ineq: &[f64],
    y_bounds: &[f64],
    tol: f64,
    what: &str,
) {
    let close = |got: &[f64], want: &[f64], name: &str| {
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= tol * (1.0 + w.abs()),
                "{what}: {name}[{k}] = {g}, planted {w}"
            );
        }
    };
    close(x, &pl.x, "x");
    close(y_eq, &pl.y_eq, "y_eq");
    close(y_ineq, &pl.y_ineq, "y_ineq");
    close(y_bounds, &pl.y_bounds, "y_bounds");
}

#[test]
fn planted_optima_runtime_sized() {
    let mut rng = Rng(2024);
    for trial in 0..300 {
        let n = 2 + rng.below(30);
        let me = rng.below(n / 2 + 1);
        let active = rng.below(n - me + 1);
        let bounds_active = rng.below(n - me - active + 1);
        let mi = active + rng.below(2 * n);
        let cond = 10f64.powf(rng.range(0.0, 4.0));
        let pl = plant(&mut rng, n, me, mi, active, bounds_active, cond);
        let mut s = DynSolver::new(n, me, mi);
        let sol = s
            .solve(&pl.owned.as_problem())
            .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
        check_kkt(&pl.owned.as_problem(), &sol, 1e-8).unwrap();
        assert_eq!(
            sol.active_set.len(),
            me + active + bounds_active,
            "trial {trial}"
        );
        assert_recovered(
            &pl,
            sol.x,
            sol.y_eq,
            sol.y_ineq,
            sol.y_bounds,
            1e-6,
            &format!("trial {trial}"),
        );
    }
}

/// The paper's wrench-distribution shape (12 variables, 6 equalities, 8 rows) on the
/// fixed-size solver, which must agree with the runtime-sized one to the last bits.
#[test]
fn planted_optima_fixed_size_12_6_8() {
    let mut rng = Rng(77);
    for trial in 0..100 {
        let active = rng.below(5);
        let bounds_active = rng.below(12 - 6 - active + 1);
        let pl = plant(&mut rng, 12, 6, 8, active, bounds_active, 1e3);
        let o = &pl.owned;
        let qp = FixedProblem::<12, 6, 8>::from_problem(&o.as_problem()).unwrap();
        let mut fixed = FixedSolver::<12, 6, 8>::new();
        let sol = fixed.solve(&qp).unwrap();
        assert_recovered(
            &pl,
            sol.x,
            sol.y_eq,
            sol.y_ineq,
            sol.y_bounds,
            1e-7,
            &format!("trial {trial}"),
        );
        let mut dynamic = DynSolver::new(12, 6, 8);
        let dsol = dynamic.solve(&o.as_problem()).unwrap();
        assert_eq!(sol.x, dsol.x, "one algorithm: identical results");
        assert_eq!(sol.iterations, dsol.iterations);
    }
}
