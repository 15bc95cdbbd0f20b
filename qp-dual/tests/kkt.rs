//! Property tests: random strictly convex problems (condition numbers to 1e6, 1 to 40
//! variables, equalities, two-sided rows and bounds) built around a feasible point must solve
//! to a KKT point no worse than that point, on every SIMD dispatch level (each forced through
//! `Settings::simd`; a level the CPU lacks falls back to the best one below it).
#![cfg(feature = "alloc")]

mod common;

use common::{check_kkt, objective, objective_gap_bound, random_problem, Rng, Shape, LEVELS};
use proptest::prelude::*;
use qp_dual::{DynSolver, SimdLevel};

fn shape() -> impl Strategy<Value = (u64, Shape)> {
    (
        any::<u64>(),
        1usize..=40,
        0.0f64..=1.0,
        0usize..=80,
        any::<bool>(),
        0.0f64..=6.0,
    )
        .prop_map(|(seed, n, eq_frac, mi, bounds, log_cond)| {
            let me = ((n as f64) * eq_frac * 0.8) as usize;
            (
                seed,
                Shape {
                    n,
                    me,
                    mi,
                    bounds,
                    cond: 10f64.powf(log_cond),
                },
            )
        })
}

fn level() -> impl Strategy<Value = SimdLevel> {
    proptest::sample::select(LEVELS.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400)))]

    #[test]
    fn random_feasible_problems_satisfy_kkt(
        (seed, s) in shape(),
        simd in level(),
        normal in any::<bool>(),
    ) {
        let mut rng = Rng(seed);
        let (owned, x0) = random_problem(&mut rng, s);
        let prob = owned.as_problem();
        let mut solver = DynSolver::new(s.n, s.me, s.mi);
        solver.settings.simd = simd;
        solver.settings.normal_equations = normal;
        let sol = solver.solve(&prob);
        let sol = match sol {
            Ok(sol) => sol,
            Err(e) => return Err(TestCaseError::fail(format!("{s:?} {simd:?} normal {normal}: {e}"))),
        };
        // Stationarity is relative to the data; cond 1e6 costs about 6 digits.
        let tol = 1e-7;
        if let Err(msg) = check_kkt(&prob, &sol, tol) {
            return Err(TestCaseError::fail(format!("{s:?} {simd:?} normal {normal}: {msg}")));
        }
        let f_opt = objective(&prob, sol.x);
        let f0 = objective(&prob, &x0);
        // No worse than x0 beyond what convexity allows this KKT point (its complementarity
        // gap), plus rounding of the objective itself.
        let gap = objective_gap_bound(&prob, &sol, &x0);
        prop_assert!(f_opt <= f0 + gap + 1e-9 * (1.0 + f0.abs()), "objective {} worse than feasible point's {} by more than the gap bound {:e}", f_opt, f0, gap);
        prop_assert!((f_opt - sol.objective).abs() <= 1e-9 * (1.0 + f_opt.abs()));
    }

    /// Equalities alone (the normal equations' own ground: the solve ends on them): KKT
    /// holds, and `x` agrees with the QR's.
    #[test]
    fn equality_problems_by_the_normal_equations_satisfy_kkt_and_match_the_qr(
        (seed, s) in shape(),
        simd in level(),
    ) {
        let s = Shape { me: s.me.max(1).min(s.n), mi: 0, bounds: false, ..s };
        let mut rng = Rng(seed);
        let (owned, _) = random_problem(&mut rng, s);
        let prob = owned.as_problem();
        let mut solver = DynSolver::new(s.n, s.me, 0);
        solver.settings.simd = simd;
        let x_normal = {
            let sol = solver.solve(&prob).map_err(|e| TestCaseError::fail(format!("{s:?} {simd:?}: {e}")))?;
            check_kkt(&prob, &sol, 1e-7).map_err(|m| TestCaseError::fail(format!("{s:?} {simd:?}: {m}")))?;
            sol.x.to_vec()
        };
        solver.settings.normal_equations = false;
        let sol = solver.solve(&prob).map_err(|e| TestCaseError::fail(format!("{s:?} {simd:?} QR: {e}")))?;
        let scale = sol.x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, (a, b)) in x_normal.iter().zip(sol.x).enumerate() {
            prop_assert!((a - b).abs() <= 1e-6 * scale, "{:?} {:?}: x[{}] {} by the normal equations, {} by the QR", s, simd, i, a, b);
        }
    }
}

/// The generator must make rows active (otherwise the property test would prove little).
#[test]
fn generated_problems_have_active_inequalities() {
    let mut total_ineq_active = 0;
    let mut total_iters = 0;
    for seed in 0..200u64 {
        let mut rng = Rng(seed);
        let s = Shape {
            n: 12,
            me: 4,
            mi: 16,
            bounds: true,
            cond: 1e3,
        };
        let (owned, _) = random_problem(&mut rng, s);
        let mut solver = DynSolver::new(12, 4, 16);
        let sol = solver.solve(&owned.as_problem()).unwrap();
        total_ineq_active += sol.active_set.iter().filter(|c| !c.is_equality()).count();
        total_iters += sol.iterations;
    }
    eprintln!(
        "mean active inequalities {}, mean iterations {}",
        total_ineq_active as f64 / 200.0,
        total_iters as f64 / 200.0
    );
    assert!(
        total_ineq_active >= 2 * 200,
        "too few active rows: {total_ineq_active}"
    );
}

/// D17, a case the property test drew: 21 equalities and 14 inequalities active at a vertex
/// whose multipliers reach 1.4e8. The `x += t z` updates had drifted 1e-13 off the active
/// rows, which moved `x` by 1e-8 and left a dependent row violated by 7.6e-8, three times
/// its tolerance; every dual step was negative, the certificate (rightly) did not verify, and
/// the AVX2 level answered Inaccurate on a feasible problem. The solver now puts `x` back on
/// its active rows before it calls such a row infeasible.
#[test]
fn drift_off_an_ill_conditioned_vertex_is_corrected_not_called_infeasible() {
    let s = Shape {
        n: 35,
        me: 21,
        mi: 68,
        bounds: false,
        cond: 586.0899875077733,
    };
    let (owned, x0) = random_problem(&mut Rng(3175371509130192141), s);
    let prob = owned.as_problem();
    for simd in LEVELS {
        let mut solver = DynSolver::new(s.n, s.me, s.mi);
        solver.settings.simd = simd;
        let sol = solver
            .solve(&prob)
            .unwrap_or_else(|e| panic!("{simd:?}: {e}"));
        check_kkt(&prob, &sol, 1e-7).unwrap_or_else(|e| panic!("{simd:?}: {e}"));
        let (f, f0) = (objective(&prob, sol.x), objective(&prob, &x0));
        let gap = objective_gap_bound(&prob, &sol, &x0);
        assert!(
            f <= f0 + gap + 1e-9 * (1.0 + f0.abs()),
            "{simd:?}: objective {f} above x0's {f0} by more than the gap bound {gap:e}"
        );
    }
}
