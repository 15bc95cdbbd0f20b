//! Adversarial data with a stated expected status each (edge.rs has the first round: nearly
//! dependent row at 1e-12, duplicates, zero rows, a 1e-20 Hessian, every row active, more
//! active rows than variables, empty problems). Here: condition numbers to 1e10, data scaled
//! by 1e-8 and 1e8, nearly parallel rows at 1e-6, 1e-9 and 1e-12, exact duplicates in mixed
//! forms, zero rows in both parts with feasible and infeasible sides, and warm-start lists
//! with more rows than variables. Every Optimal is KKT-checked, every Infeasible
//! certificate-checked.
#![cfg(feature = "alloc")]

mod common;

use common::{check_certificate, check_kkt, random_problem, Owned, Rng, Shape};
use qp_dual::{
    Constraint, DynSolver, FixedProblem, FixedSolver, InitialActiveSet, SolveError, WarmStart,
};

const INF: f64 = f64::INFINITY;

fn eye(n: usize, s: f64) -> Vec<f64> {
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        p[i * n + i] = s;
    }
    p
}

fn solver_for(o: &Owned) -> DynSolver {
    DynSolver::new(o.n, o.b.len(), o.l.len())
}

/// Solves and asserts Optimal with KKT at `tol`; returns x and the multipliers.
fn optimal(o: &Owned, tol: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut s = solver_for(o);
    let sol = match s.solve(&o.as_problem()) {
        Ok(sol) => sol,
        Err(e) => panic!("expected optimal, got {e:?}"),
    };
    check_kkt(&o.as_problem(), &sol, tol).unwrap();
    (
        sol.x.to_vec(),
        sol.y_eq.to_vec(),
        sol.y_ineq.to_vec(),
        sol.y_bounds.to_vec(),
    )
}

/// Solves and asserts Infeasible (at `row` when given) with a valid certificate.
fn infeasible(o: &Owned, row: Option<Constraint>) {
    let mut s = solver_for(o);
    let r = s.solve(&o.as_problem()).map(|_| ());
    match (r, row) {
        (Err(SolveError::Infeasible { row: got }), Some(want)) => assert_eq!(got, want),
        (Err(SolveError::Infeasible { .. }), None) => {}
        (other, _) => panic!("expected infeasible, got {other:?}"),
    }
    check_certificate(&o.as_problem(), &s.solution()).unwrap();
}

fn close(a: &[f64], b: &[f64], rel: f64) -> bool {
    let scale = b.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= rel * scale)
}

// ---------------------------------------------------------------------------------------
// Conditioning
// ---------------------------------------------------------------------------------------

/// Random feasible problems (equalities, two-sided rows, bounds) with `cond(P)` from 1e2 to
/// 1e10. Expected: up to 1e6, Optimal with KKT at 1e-8 for every one; at 1e8 and 1e10,
/// Optimal (KKT at 1e-8) or `Inaccurate` (the final check caught the rounding) — never
/// another status, and most of them Optimal.
#[test]
fn condition_numbers_to_1e10() {
    for (k, &cond) in [1e2, 1e4, 1e6, 1e8, 1e10].iter().enumerate() {
        let mut inaccurate = 0;
        for seed in 0..20u64 {
            let mut rng = Rng(1000 * k as u64 + seed);
            let (o, _) = random_problem(
                &mut rng,
                Shape {
                    n: 8,
                    me: 2,
                    mi: 10,
                    bounds: true,
                    cond,
                },
            );
            let mut s = solver_for(&o);
            match s.solve(&o.as_problem()) {
                Ok(sol) => check_kkt(&o.as_problem(), &sol, 1e-8)
                    .unwrap_or_else(|e| panic!("cond {cond:e} seed {seed}: {e}")),
                Err(SolveError::Inaccurate { .. }) if cond > 1e6 => inaccurate += 1,
                Err(e) => panic!("cond {cond:e} seed {seed}: {e:?}"),
            }
        }
        eprintln!("cond {cond:e}: {inaccurate} of 20 inaccurate");
        assert!(
            inaccurate <= 10,
            "cond {cond:e}: {inaccurate} of 20 inaccurate"
        );
    }
}

/// `P = diag(1, 1e10)`, a row coupling both variables, and bounds: the answer is known in
/// closed form. Expected: Optimal, x to 1e-9.
#[test]
fn diagonal_hessian_with_condition_1e10() {
    // min 1/2 (x0^2 + 1e10 x1^2) - x0 - 1e10 x1  s.t.  x0 + x1 <= 1.
    // Unconstrained (1, 1); on the row, x0 = 1 - x1 and 1e10 (x1 - 1) = (x0 - 1) = -x1, so
    // x1 = 1e10 / (1e10 + 1), x0 = 1 / (1e10 + 1).
    let o = Owned {
        n: 2,
        p: vec![1.0, 0.0, 0.0, 1e10],
        q: vec![-1.0, -1e10],
        c: vec![1.0, 1.0],
        l: vec![-INF],
        u: vec![1.0],
        ..Owned::default()
    };
    let (x, _, y, _) = optimal(&o, 1e-9);
    let x1 = 1e10 / (1e10 + 1.0);
    assert!((x[1] - x1).abs() < 1e-12, "{x:?}");
    assert!((x[0] - (1.0 - x1)).abs() < 1e-9, "{x:?}");
    assert!(y[0] > 0.0);
}

// ---------------------------------------------------------------------------------------
// Scaling
// ---------------------------------------------------------------------------------------

fn base_problem(seed: u64) -> Owned {
    let mut rng = Rng(seed);
    random_problem(
        &mut rng,
        Shape {
            n: 6,
            me: 2,
            mi: 8,
            bounds: true,
            cond: 10.0,
        },
    )
    .0
}

/// Every array times `s`: the same x and the same multipliers (the KKT conditions are
/// homogeneous in the data). Expected: Optimal at both scales 1e-8 and 1e8, x to 1e-9.
#[test]
fn all_data_scaled_gives_the_same_answer() {
    for seed in 0..20u64 {
        let o = base_problem(seed);
        let (x, y_eq, y_in, y_b) = optimal(&o, 1e-9);
        for s in [1e-8, 1e8] {
            let mut t = o.clone();
            for v in
                t.p.iter_mut()
                    .chain(t.q.iter_mut())
                    .chain(t.a.iter_mut())
                    .chain(t.b.iter_mut())
                    .chain(t.c.iter_mut())
                    .chain(t.l.iter_mut())
                    .chain(t.u.iter_mut())
            {
                *v *= s;
            }
            // Bounds are on x itself: unchanged.
            let (xs, ye, yi, yb) = optimal(&t, 1e-9);
            assert!(close(&xs, &x, 1e-9), "seed {seed} s {s:e}: {xs:?} vs {x:?}");
            assert!(close(&ye, &y_eq, 1e-7), "seed {seed} s {s:e}");
            assert!(close(&yi, &y_in, 1e-7), "seed {seed} s {s:e}");
            // Bound multipliers are gradients of the objective: they scale with it.
            let yb_s: Vec<f64> = y_b.iter().map(|v| v * s).collect();
            assert!(close(&yb, &yb_s, 1e-7), "seed {seed} s {s:e}");
        }
    }
}

/// The objective times `s` (P, q): the same x, multipliers times `s`. Rows times `1/s`:
/// the same x, multipliers times `s` again (so that `A'y` is unchanged). Expected: Optimal.
#[test]
fn objective_and_rows_scaled_separately() {
    for seed in 20..40u64 {
        let o = base_problem(seed);
        let (x, y_eq, y_in, _) = optimal(&o, 1e-9);
        for s in [1e-8, 1e8] {
            let mut t = o.clone();
            t.p.iter_mut().chain(t.q.iter_mut()).for_each(|v| *v *= s);
            let (xs, ye, yi, _) = optimal(&t, 1e-9);
            assert!(close(&xs, &x, 1e-9), "seed {seed} objective x {s:e}");
            let want: Vec<f64> = y_eq.iter().map(|v| v * s).collect();
            assert!(close(&ye, &want, 1e-7), "seed {seed}");
            let want: Vec<f64> = y_in.iter().map(|v| v * s).collect();
            assert!(close(&yi, &want, 1e-7), "seed {seed}");

            let mut t = o.clone();
            t.a.iter_mut()
                .chain(t.b.iter_mut())
                .chain(t.c.iter_mut())
                .chain(t.l.iter_mut())
                .chain(t.u.iter_mut())
                .for_each(|v| *v /= s);
            let (xs, ye, yi, _) = optimal(&t, 1e-9);
            assert!(close(&xs, &x, 1e-9), "seed {seed} rows / {s:e}");
            let want: Vec<f64> = y_eq.iter().map(|v| v * s).collect();
            assert!(close(&ye, &want, 1e-7), "seed {seed}");
            let want: Vec<f64> = y_in.iter().map(|v| v * s).collect();
            assert!(close(&yi, &want, 1e-7), "seed {seed}");
        }
    }
}

/// Variables scaled, `x = s z`: `P_z = s^2 P`, `q_z = s q`, `A_z = s A`, `C_z = s C`,
/// bounds `/ s`. Expected: Optimal with `z = x / s`, to 1e-8 relative.
#[test]
fn variables_scaled_give_the_scaled_answer() {
    for seed in 40..60u64 {
        let o = base_problem(seed);
        let (x, ..) = optimal(&o, 1e-9);
        for s in [1e-8, 1e8] {
            let mut t = o.clone();
            t.p.iter_mut().for_each(|v| *v *= s * s);
            t.q.iter_mut()
                .chain(t.a.iter_mut())
                .chain(t.c.iter_mut())
                .for_each(|v| *v *= s);
            t.lb.iter_mut().chain(t.ub.iter_mut()).for_each(|v| *v /= s);
            let (z, ..) = optimal(&t, 1e-9);
            let xz: Vec<f64> = z.iter().map(|v| v * s).collect();
            assert!(close(&xz, &x, 1e-8), "seed {seed} s {s:e}: {xz:?} vs {x:?}");
        }
    }
}

/// A problem whose only feasible point is tiny next to the unconstrained minimum, at scale
/// 1e-8: `P = 1e-8 I`, `q = 1e-8 (1, 1)` (unconstrained minimum (-1, -1)), the row
/// `1e-8 (x0 + x1) = 2e-16` and bounds `lb = ub = (1e-8, 1e-8)`. `x = (1e-8, 1e-8)`
/// satisfies everything exactly. Expected: Optimal at x (to rounding: the step from the
/// unconstrained minimum (-1, -1) cancels). This was defect D2 (an `Infeasible` with a
/// rounding-level certificate), fixed by the rounding allowance of the primal tests.
#[test]
fn tiny_feasible_point_far_from_the_unconstrained_minimum() {
    let s = 1e-8;
    let o = Owned {
        n: 2,
        p: eye(2, s),
        q: vec![s, s],
        c: vec![s, s],
        l: vec![2.0 * s * s],
        u: vec![2.0 * s * s],
        lb: vec![s, s],
        ub: vec![s, s],
        ..Owned::default()
    };
    let (x, ..) = optimal(&o, 1e-9);
    // To the documented rounding allowance (1e3 eps |P^-1 q|, here |P^-1 q| = sqrt 2).
    for xi in &x {
        assert!((xi - s).abs() <= 1e3 * f64::EPSILON * 2f64.sqrt(), "{x:?}");
    }
}

/// The same at scale 1: Optimal.
#[test]
fn tiny_feasible_point_at_scale_one() {
    let o = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![1.0, 1.0],
        c: vec![1.0, 1.0],
        l: vec![2e-8],
        u: vec![2e-8],
        lb: vec![1e-8, 1e-8],
        ub: vec![1e-8, 1e-8],
        ..Owned::default()
    };
    let (x, ..) = optimal(&o, 1e-9);
    // Computed by cancellation from the unconstrained minimum (-1, -1): the bounds hold to
    // the documented rounding allowance (1e3 eps |P^-1 q|), not bit for bit.
    for xi in &x {
        assert!(
            (xi - 1e-8).abs() <= 1e3 * f64::EPSILON * 2f64.sqrt(),
            "{x:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// Nearly parallel rows
// ---------------------------------------------------------------------------------------

/// Rows `x0 >= 1` and `cos(a) x0 + sin(a) x1 >= cos(a)` both through the optimum (1, 0) of
/// `min 1/2 |x|^2 + 2 x0`: consistent. Expected: Optimal at (1, 0) for every angle, the
/// tilted row inactive or with a zero multiplier.
#[test]
fn nearly_parallel_consistent_rows() {
    for a in [1e-6f64, 1e-9, 1e-12] {
        let o = Owned {
            n: 2,
            p: eye(2, 1.0),
            q: vec![2.0, 0.0],
            c: vec![1.0, 0.0, a.cos(), a.sin()],
            l: vec![1.0, a.cos()],
            u: vec![INF, INF],
            ..Owned::default()
        };
        let (x, _, y, _) = optimal(&o, 1e-9);
        assert!(
            (x[0] - 1.0).abs() < 1e-9 && x[1].abs() < 1e-6,
            "a {a:e}: {x:?}"
        );
        assert!((y[0] + y[1] * a.cos() + 3.0).abs() < 1e-6, "a {a:e}: {y:?}");
        // The same rows as equalities: x = (1, 0) is their only common point.
        let e = Owned {
            a: o.c.clone(),
            b: o.l.clone(),
            c: vec![],
            l: vec![],
            u: vec![],
            ..o.clone()
        };
        let mut s = solver_for(&e);
        match s.solve(&e.as_problem()) {
            Ok(sol) => {
                check_kkt(&e.as_problem(), &sol, 1e-9).unwrap();
                assert!((sol.x[0] - 1.0).abs() < 1e-9, "a {a:e}: {:?}", sol.x);
            }
            Err(err) => panic!("a {a:e}: equalities: {err:?}"),
        }
    }
}

/// `x0 >= 1` and `cos(a) x0 + sin(a) x1 <= cos(a) - 0.5`: feasible only far out
/// (`x1 <= -0.5 / tan(a)`). At `a = 1e-6` the second row is independent to every tolerance:
/// expected Optimal with `x1 ~ -5e5`. At `a = 1e-9` and `1e-12` the rows are dependent in the
/// solver's metric (`dependency_tolerance` 1e-10 of the row's length, in `P^-1`'s metric;
/// the feasible points have `|x| > 5e8`): expected `Infeasible` with a certificate that checks,
/// or Optimal with KKT (both are honest); never a loop.
#[test]
fn nearly_parallel_inconsistent_rows() {
    for a in [1e-6f64, 1e-9, 1e-12] {
        let o = Owned {
            n: 2,
            p: eye(2, 1.0),
            q: vec![0.0, 0.0],
            c: vec![1.0, 0.0, a.cos(), a.sin()],
            l: vec![1.0, -INF],
            u: vec![INF, a.cos() - 0.5],
            ..Owned::default()
        };
        let mut s = solver_for(&o);
        let r = s.solve(&o.as_problem()).map(|sol| sol.x.to_vec());
        assert!(
            s.solution().iterations <= 10,
            "a {a:e}: {} iterations",
            s.solution().iterations
        );
        match r {
            Ok(x) => {
                check_kkt(&o.as_problem(), &s.solution(), 1e-8).unwrap();
                assert!(x[1] < -0.4 / a.tan(), "a {a:e}: {x:?}");
            }
            Err(SolveError::Infeasible { .. }) => {
                assert!(
                    a < 1e-6,
                    "a {a:e}: the rows are independent, expected optimal"
                );
                check_certificate(&o.as_problem(), &s.solution()).unwrap();
            }
            Err(e) => panic!("a {a:e}: {e:?}"),
        }
    }
}

/// Three rows fanned out by `a` around one direction, all through the same point, as lower
/// sides, with the optimum pushed into them: at most `n = 2` active, Optimal, KKT.
#[test]
fn fan_of_nearly_parallel_rows_through_one_point() {
    for a in [1e-6f64, 1e-9, 1e-12] {
        let mut c = Vec::new();
        let mut l = Vec::new();
        for k in -1..=1 {
            let t = k as f64 * a;
            c.extend_from_slice(&[t.cos(), t.sin()]);
            l.push(t.cos()); // through (1, 0)
        }
        let o = Owned {
            n: 2,
            p: eye(2, 1.0),
            q: vec![2.0, 0.5],
            c,
            l,
            u: vec![INF; 3],
            ..Owned::default()
        };
        let mut s = solver_for(&o);
        let sol = s
            .solve(&o.as_problem())
            .unwrap_or_else(|e| panic!("a {a:e}: {e:?}"));
        check_kkt(&o.as_problem(), &sol, 1e-8).unwrap();
        assert!(sol.active_set.len() <= 2);
    }
}

// ---------------------------------------------------------------------------------------
// Exact duplicates in mixed forms
// ---------------------------------------------------------------------------------------

/// The row `x0 + x1` as an equality `= 1`, as a two-sided row `1 <= . <= 1`, as a lower side
/// `2 (x0 + x1) >= 2`, as an upper side `-(x0 + x1) <= -1` ... all the same constraint, and
/// `x0` as a bound and as a row. Expected: Optimal at the projection, one of the copies
/// carrying the multiplier.
#[test]
fn exact_duplicates_in_mixed_forms_consistent() {
    let o = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![-3.0, 1.0],
        a: vec![1.0, 1.0],
        b: vec![1.0],
        c: vec![1.0, 1.0, 2.0, 2.0, -1.0, -1.0, 1.0, 0.0, -1.0, -1.0],
        l: vec![1.0, 2.0, -INF, -INF, -1.0],
        u: vec![1.0, INF, -1.0, 1.5, -1.0],
        lb: vec![-INF, -INF],
        ub: vec![1.5, INF],
    };
    // Unconstrained (3, -1); on x0 + x1 = 1 the projection is (2.5, -1.5); x0 <= 1.5 (bound and
    // row 3) then gives (1.5, -0.5).
    let (x, y_eq, y_in, y_b) = optimal(&o, 1e-9);
    assert!(
        (x[0] - 1.5).abs() < 1e-12 && (x[1] + 0.5).abs() < 1e-12,
        "{x:?}"
    );
    // The multipliers of the copies add up to the single row's.
    let on_row = y_eq[0] + y_in[0] + 2.0 * y_in[1] - y_in[2] - y_in[4];
    let on_x0 = y_in[3] + y_b[0];
    // Stationarity: x + q + on_row (1, 1) + on_x0 (1, 0) = 0.
    assert!((x[1] + 1.0 + on_row).abs() < 1e-12);
    assert!((x[0] - 3.0 + on_row + on_x0).abs() < 1e-12);
}

/// The same row with contradictory values in different forms. Expected: Infeasible with a
/// certificate, at the row that contradicts the equality.
#[test]
fn exact_duplicates_in_mixed_forms_contradictory() {
    // x0 + x1 = 1 (equality) and -(x0 + x1) <= -2 (upper side of a negated copy).
    let o = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![0.0, 0.0],
        a: vec![1.0, 1.0],
        b: vec![1.0],
        c: vec![-1.0, -1.0],
        l: vec![-INF],
        u: vec![-2.0],
        ..Owned::default()
    };
    infeasible(&o, Some(Constraint::IneqUpper(0)));
    // The equality twice with different right-hand sides, the second scaled by -2.
    let o = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![0.0, 0.0],
        a: vec![1.0, 1.0, -2.0, -2.0],
        b: vec![1.0, -3.0],
        ..Owned::default()
    };
    infeasible(&o, Some(Constraint::Equality(1)));
    // A bound and an identical row: x0 <= 1 as a bound, x0 >= 2 as a row.
    let o = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![0.0, 0.0],
        c: vec![1.0, 0.0],
        l: vec![2.0],
        u: vec![INF],
        lb: vec![-INF, -INF],
        ub: vec![1.0, INF],
        ..Owned::default()
    };
    infeasible(&o, None);
}

// ---------------------------------------------------------------------------------------
// Zero rows
// ---------------------------------------------------------------------------------------

/// Zero rows whose sides contain 0, in both parts, next to ordinary rows. Expected: Optimal,
/// the zero rows carry no multiplier.
#[test]
fn zero_rows_with_feasible_sides() {
    let o = Owned {
        n: 3,
        p: eye(3, 2.0),
        q: vec![-2.0, -4.0, 6.0],
        a: vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        b: vec![0.0, 1.0, 0.0],
        c: vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0],
        l: vec![0.0, -INF, -1.0, -INF],
        u: vec![0.0, 0.0, INF, 0.0],
        ..Owned::default()
    };
    let (x, y_eq, y_in, _) = optimal(&o, 1e-9);
    assert_eq!((y_eq[0], y_eq[2]), (0.0, 0.0));
    assert_eq!((y_in[0], y_in[1], y_in[2]), (0.0, 0.0, 0.0));
    assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-12);
}

/// Zero rows whose sides exclude 0 by more than the tolerance (`eps_abs + eps_rel |side|`).
/// Expected: Infeasible at that row, with a certificate (for an equality, oriented by the
/// sign of `b`). Sides that exclude 0 only within the tolerance are the next test's.
#[test]
fn zero_rows_with_infeasible_sides() {
    let z = |a: Vec<f64>, b: Vec<f64>, l: Vec<f64>, u: Vec<f64>| Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![1.0, -1.0],
        c: if l.is_empty() {
            vec![]
        } else {
            vec![0.0; 2 * l.len()]
        },
        a,
        b,
        l,
        u,
        ..Owned::default()
    };
    // Equality part: 0 = -1, and 0 = 1e-9 (small, but a thousand times the tolerance).
    infeasible(
        &z(vec![0.0; 2], vec![-1.0], vec![], vec![]),
        Some(Constraint::Equality(0)),
    );
    infeasible(
        &z(vec![0.0; 2], vec![1e-9], vec![], vec![]),
        Some(Constraint::Equality(0)),
    );
    // After a consistent equality.
    infeasible(
        &z(vec![1.0, 1.0, 0.0, 0.0], vec![1.0, 2.0], vec![], vec![]),
        Some(Constraint::Equality(1)),
    );
    // Inequality part: upper side below 0; two-sided row [1, 2].
    infeasible(
        &z(vec![], vec![], vec![-INF], vec![-1e-3]),
        Some(Constraint::IneqUpper(0)),
    );
    infeasible(
        &z(vec![], vec![], vec![1.0], vec![2.0]),
        Some(Constraint::IneqLower(0)),
    );
    // Both parts have a zero row; the equality one is fine, the inequality one is not.
    infeasible(
        &z(vec![0.0; 2], vec![0.0], vec![0.5], vec![INF]),
        Some(Constraint::IneqLower(0)),
    );
}

/// Zero rows with sides of rounding size, as in public MPC benchmark sets (`0 x <= -1e-17`),
/// and of any size within `eps_abs` (1e-12 by default), with `x` pushed against ordinary
/// rows. Expected: Optimal, the same `x` as without the zero rows, no multiplier on them:
/// every established solver takes them as satisfied. A side beyond `eps_abs` is infeasible
/// (the previous test); with `eps_abs` raised, it is satisfied again.
#[test]
fn zero_rows_with_sides_of_rounding_size_are_feasible() {
    let base = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![-2.0, -2.0],
        c: vec![1.0, 1.0],
        l: vec![-INF],
        u: vec![1.0],
        ..Owned::default()
    };
    let (x0, ..) = optimal(&base, 1e-12);
    for side in [-1e-17, 1e-300, -1e-300, -5e-13] {
        let mut o = base.clone();
        o.push_equality(&[0.0, 0.0], side);
        o.push_inequality(&[0.0, 0.0], -INF, side.min(0.0));
        o.push_inequality(&[0.0, 0.0], side.max(0.0), INF);
        let (x, y_eq, y_in, _) = optimal(&o, 1e-12);
        assert_eq!(x, x0, "side {side:e}");
        assert_eq!(
            (y_eq[0], y_in[1], y_in[2]),
            (0.0, 0.0, 0.0),
            "side {side:e}"
        );
    }
    // 1e-9 is infeasible at the default eps_abs (previous test), feasible at eps_abs = 1e-8.
    let mut o = base.clone();
    o.push_inequality(&[0.0, 0.0], -INF, -1e-9);
    let mut s = solver_for(&o);
    s.settings.eps_abs = 1e-8;
    let sol = s.solve(&o.as_problem()).expect("within eps_abs = 1e-8");
    assert_eq!(sol.x, &x0[..]);
}

// ---------------------------------------------------------------------------------------
// Warm starts asking for more active rows than variables
// ---------------------------------------------------------------------------------------

/// Six rows `c_k' x <= c_k' (1, 1)` and the equality `x0 = x1` through the optimum (1, 1)
/// of a 2-variable problem, the upper bounds there too; given as a warm-start list of 15
/// entries (every row twice, both bounds, the equality, a side that is absent). Expected:
/// the cold answer (Optimal at (1, 1), at most 2 active), in both front-ends, sized with no
/// slack, with no buffer overrun.
#[test]
fn warm_start_list_longer_than_n() {
    let o = through_one_point(1.0);
    let (x_cold, ..) = optimal(&o, 1e-9);
    assert!(close(&x_cold, &[1.0, 1.0], 1e-12), "{x_cold:?}");
    let mut list: Vec<Constraint> = (0..6).map(Constraint::IneqUpper).collect();
    list.extend((0..6).rev().map(Constraint::IneqUpper));
    list.extend([Constraint::BoundUpper(0), Constraint::BoundUpper(1)]);
    list.push(Constraint::Equality(0));
    list.push(Constraint::IneqLower(2)); // the side that is absent
    assert!(list.len() > 7 * o.n);
    let warm = WarmStart {
        reuse_factorization: false,
        active_set: InitialActiveSet::Given(&list),
    };
    let mut s = solver_for(&o);
    let sol = s.solve_warm(&o.as_problem(), &warm).unwrap();
    check_kkt(&o.as_problem(), &sol, 1e-9).unwrap();
    assert!(sol.active_set.len() <= 2, "{:?}", sol.active_set);
    assert!(close(sol.x, &x_cold, 1e-12));

    // The fixed-size front-end, sized with no slack.
    let mut qp = FixedProblem::<2, 1, 6>::default();
    qp.p = [[2.0, 0.0], [0.0, 2.0]];
    qp.q = [-10.0, -10.0];
    qp.a = [[1.0, -1.0]];
    for k in 0..6 {
        qp.c[k] = [o.c[2 * k], o.c[2 * k + 1]];
        qp.u[k] = o.u[k];
    }
    qp.lb = [-1.0, -1.0];
    qp.ub = [1.0, 1.0];
    let mut fs = FixedSolver::new();
    let sol = fs.solve_warm(&qp, &warm).unwrap();
    assert!(sol.active_set.len() <= 2);
    assert!(close(sol.x, &x_cold, 1e-12));
    // Warm again from the previous active set, reusing the factorization.
    let again = WarmStart {
        reuse_factorization: true,
        active_set: InitialActiveSet::Previous,
    };
    let sol = fs.solve_warm(&qp, &again).unwrap();
    assert!(close(sol.x, &x_cold, 1e-12));
}

/// `min |x - (5, 5)|^2` with `x0 = x1`, six rows `c_k' x <= c_k' (p, p)` and `x <= (p, p)`:
/// the optimum is (p, p).
fn through_one_point(p: f64) -> Owned {
    let mut c = Vec::new();
    let mut u = Vec::new();
    for k in 0..6 {
        let t = 0.3 + 0.25 * k as f64;
        c.extend_from_slice(&[t.cos(), t.sin()]);
        u.push((t.cos() + t.sin()) * p);
    }
    Owned {
        n: 2,
        p: eye(2, 2.0),
        q: vec![-10.0, -10.0],
        a: vec![1.0, -1.0],
        b: vec![0.0],
        c,
        l: vec![-INF; 6],
        u,
        lb: vec![-1.0, -1.0],
        ub: vec![p, p],
    }
}

/// The same with the optimum at the origin, every side 0. Expected: Optimal at (0, 0). Got
/// (defect D4 in fuzz/README.md): `Inaccurate { primal: 0.707 }`: x0 = -8.9e-16 violates
/// `x0 - x1 = 0` by 8.9e-16, which relative to `|b| + |a| |x| = 1.3e-15` is 0.7: the final
/// primal test has no data-scale term, so at x = 0 rounding alone fails it.
#[test]
fn rows_through_the_origin_at_the_optimum() {
    let o = through_one_point(0.0);
    let (x, ..) = optimal(&o, 1e-9);
    assert!(x.iter().all(|v| v.abs() < 1e-12), "{x:?}");
}

/// A warm-start list whose rows are infeasible together (x0 >= 1 and x0 <= 0 both listed):
/// expected Infeasible with a certificate, as from a cold start.
#[test]
fn warm_start_list_of_contradictory_rows() {
    let o = Owned {
        n: 2,
        p: eye(2, 1.0),
        q: vec![0.0, 0.0],
        c: vec![1.0, 0.0, 1.0, 0.0, 0.0, 1.0],
        l: vec![1.0, -INF, -INF],
        u: vec![INF, 0.0, 5.0],
        ..Owned::default()
    };
    let list = [
        Constraint::IneqLower(0),
        Constraint::IneqUpper(1),
        Constraint::IneqUpper(2),
        Constraint::IneqLower(0),
    ];
    let warm = WarmStart {
        reuse_factorization: false,
        active_set: InitialActiveSet::Given(&list),
    };
    let mut s = solver_for(&o);
    let r = s.solve_warm(&o.as_problem(), &warm).map(|_| ());
    assert!(matches!(r, Err(SolveError::Infeasible { .. })), "{r:?}");
    check_certificate(&o.as_problem(), &s.solution()).unwrap();
}

// ---------------------------------------------------------------------------------------
// Validation at the ends of the exponent range (found by fuzz/solve_fixed and solve_dyn)
// ---------------------------------------------------------------------------------------

/// An asymmetric `P` whose entries are so small (or so large) that the squares of their
/// differences underflow to 0 (overflow to inf, as does the tolerance's square). Expected:
/// `InvalidInput(NotSymmetric)` naming the entry, as at any scale.
#[test]
fn asymmetry_is_found_at_the_ends_of_the_exponent_range() {
    use qp_dual::{Field, InputErrorKind};
    for (d, off) in [
        (1e-300, -1e-300),
        (0.0, 8.9e-318),
        (1e300, 1e300),
        (1e-200, 1e-170),
    ] {
        let o = Owned {
            n: 2,
            p: vec![d, off, 0.0, d],
            q: vec![0.0, 0.0],
            ..Owned::default()
        };
        let mut s = solver_for(&o);
        match s.solve(&o.as_problem()) {
            Err(SolveError::InvalidInput(e)) => {
                assert_eq!(
                    (e.field, e.index, e.kind),
                    (Field::P, 2, InputErrorKind::NotSymmetric)
                );
            }
            other => panic!(
                "P = [[{d:e}, {off:e}], [0, {d:e}]]: {:?}",
                other.map(|s| s.x.to_vec())
            ),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Open defects found by fuzzing (fuzz/README.md), stated as the expected behaviour
// ---------------------------------------------------------------------------------------

/// `n = 1` with the consistent equalities `x = 1` and `2x = 2`. Expected: Optimal at 1, the
/// second row skipped as dependent. Got (D1): a panic, slice index past `R` in
/// `add_equalities`.
#[test]
fn more_equalities_than_variables() {
    let o = Owned {
        n: 1,
        p: vec![1.0],
        q: vec![0.0],
        a: vec![1.0, 2.0],
        b: vec![1.0, 2.0],
        ..Owned::default()
    };
    let (x, ..) = optimal(&o, 1e-12);
    assert_eq!(x, [1.0]);
    let mut qp = FixedProblem::<1, 2, 0>::default();
    qp.p = [[1.0]];
    qp.a = [[1.0], [2.0]];
    qp.b = [1.0, 2.0];
    assert_eq!(FixedSolver::new().solve(&qp).unwrap().x, [1.0]);
}

/// A semidefinite-looking `P = diag(1, 1e-16)`, `q = (1, -1)`, `x0 >= 0`: whatever the
/// status, the iterations stay within the documented cap `10 (me + mi + 2n) + 100 = 140`.
/// Got (D5): `MaxIterations { iterations: 500 }` (the proximal loop runs all its 500 outer
/// steps).
#[test]
fn proximal_loop_respects_the_iteration_cap() {
    let o = Owned {
        n: 2,
        p: vec![1.0, 0.0, 0.0, 1e-16],
        q: vec![1.0, -1.0],
        lb: vec![0.0, -INF],
        ub: vec![INF, INF],
        ..Owned::default()
    };
    let mut s = solver_for(&o);
    let _ = s.solve(&o.as_problem());
    assert!(
        s.solution().iterations <= 140,
        "{}",
        s.solution().iterations
    );
}

/// Found by the fuzzer in CI: a `P` singular to rounding (pivot -6e-13 against 84) that an
/// older pivot tolerance let through, with `|P^-1 q| = 2e14`; a rounding allowance scaled by
/// that size then accepted bounds violated by 1. The bounds force `x = (0, 1, 1)`, which the
/// equality `2.625 x0 + x1 + x2 = 0` cannot meet. Expected: Infeasible, with a certificate.
#[test]
fn nearly_singular_hessian_does_not_widen_the_tolerance() {
    let o = Owned {
        n: 3,
        p: vec![
            37.515625,
            43.2578125,
            43.2578125,
            43.2578125,
            49.9859855426452,
            47.9564316181239,
            43.2578125,
            47.9564316181239,
            84.39453125,
        ],
        q: vec![-0.2313725490196078, -0.0625, 0.0],
        a: vec![2.625, 1.0, 1.0, 2.625, 1.0, 1.0],
        b: vec![0.0, 0.0],
        lb: vec![0.0, 1.0, 1.0],
        ub: vec![0.0, 1.0, 1.0],
        ..Owned::default()
    };
    let mut s = DynSolver::new(3, 2, 0);
    let r = s.solve(&o.as_problem()).map(|_| ());
    assert!(matches!(r, Err(SolveError::Infeasible { .. })), "{r:?}");
    check_certificate(&o.as_problem(), &s.solution()).unwrap();
}

/// Found by an exploratory fuzz run (D11): `P = v v' + 1e-12 I` (rank one plus rounding), so
/// the solve loses about twelve digits, and an active row came back 1e-4 away from its side
/// while the answer was called Optimal. Expected: Optimal with complementarity holding, or
/// Inaccurate (the final check now tests that every active row holds at its side).
#[test]
fn active_rows_hold_at_their_sides_or_the_answer_is_inaccurate() {
    let o = Owned {
        n: 3,
        p: vec![
            0.003906250001,
            -0.0625,
            -0.0625,
            -0.0625,
            1.000000000001,
            1.0,
            -0.0625,
            1.0,
            1.000000000001,
        ],
        q: vec![1.0, 1.0, 1.0],
        c: vec![
            1.0, 1.0, 1.0, -0.5, -0.5, -0.5, 0.25, 0.25, 0.25, -0.5, -0.5, -0.5,
        ],
        l: vec![2.0, -2.5, -0.25, -2.5],
        u: vec![4.0, -0.5, 1.75, -0.5],
        ..Owned::default()
    };
    let mut s = DynSolver::new(3, 0, 4);
    match s.solve(&o.as_problem()) {
        Ok(sol) => check_kkt(&o.as_problem(), &sol, 1e-6).unwrap(),
        Err(SolveError::Inaccurate { .. }) => {}
        Err(e) => panic!("unexpected {e}"),
    }
}

/// Fuzz defect D9: a rank-2 `P` at 1e-14, `q` and rows at 1e-8, so the proximal loop runs.
/// Row 8 of `C` is twice the equality row, with sides `4.27e-14` against `b = 0`: the rows
/// contradict each other by 4.27e-14, below `eps_abs`. Got (before the proximal weight and
/// the rounding allowance were scaled to the regularized problem): Optimal with row 8 off by
/// 30 % of `|row| |x|`, accepted by an allowance of `|q| / max|P_ii| = 2.6e6`. Expected now:
/// Optimal at this scale with every row within the tolerance, and the same data times 1e7
/// (a contradiction of 4.27e-7) Infeasible with a certificate.
#[test]
fn d9_contradiction_below_eps_abs_is_feasible_and_above_it_infeasible() {
    let o = Owned {
        n: 5,
        p: vec![
            1.1628515625e-14,
            1.1580468749999999e-14,
            1.1580468749999999e-14,
            1.1580468749999999e-14,
            1.1580468749999999e-14,
            1.1580468749999999e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            1.1580468749999999e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            1.1580468749999999e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            1.1580468749999999e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
            2.90703125e-14,
        ],
        q: vec![-7.625e-08, -7.625e-08, -7.625e-08, -7.625e-08, -7.625e-08],
        a: vec![2.5e-08, -7.625e-08, -7.625e-08, -7.625e-08, -7.625e-08],
        b: vec![0.0],
        c: vec![
            -7.625e-08,
            -7.625e-08,
            -7.625e-08,
            -4.375e-09,
            0.0,
            -7.625e-08,
            -7.625e-08,
            -7.625e-08,
            -4.375e-09,
            1.3214131876517655e-16,
            -7.625e-08,
            -7.625e-08,
            -7.625e-08,
            -4.375e-09,
            1.322734600839417e-13,
            1e-08,
            -6.25e-10,
            0.0,
            0.0,
            0.0,
            1e-08,
            -6.25e-10,
            1.0019512213675875e-17,
            0.0,
            0.0,
            1e-08,
            1e-08,
            1e-08,
            -6.25e-10,
            0.0,
            1e-08,
            1e-08,
            1e-08,
            0.0,
            -2.5e-09,
            1e-08,
            1e-08,
            1e-08,
            0.0,
            1e-08,
            5e-08,
            -1.525e-07,
            -1.525e-07,
            -1.525e-07,
            -1.525e-07,
            0.0,
            1e-08,
            1e-08,
            -6.25e-10,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],
        l: vec![
            1.777578125e-14,
            1.7775781239924222e-14,
            1.7775771164148666e-14,
            -7.1484375e-16,
            -7.148437507639878e-16,
            -2.23984375e-15,
            -2.096875e-15,
            -3.05e-15,
            4.27e-14,
            -1.47734375e-15,
            -0.0,
            -0.0,
            -0.0,
            -0.0,
        ],
        u: vec![
            1.777578125e-14,
            1.7775781239924222e-14,
            1.7775771164148666e-14,
            -7.1484375e-16,
            -7.148437507639878e-16,
            -2.23984375e-15,
            -2.096875e-15,
            -3.05e-15,
            4.27e-14,
            -1.47734375e-15,
            -0.0,
            -0.0,
            -0.0,
            -0.0,
        ],
        ..Owned::default()
    };
    let mut s = solver_for(&o);
    let sol = s.solve(&o.as_problem()).expect("optimal within eps_abs");
    assert!(sol.proximal_steps > 0);
    check_kkt(&o.as_problem(), &sol, 1e-9).unwrap();
    for i in 0..o.mi() {
        let row = &o.c[i * 5..i * 5 + 5];
        let cx: f64 = row.iter().zip(sol.x).map(|(a, b)| a * b).sum();
        assert!(
            (cx - o.u[i]).abs() <= 1e-13,
            "row {i}: {cx:e} vs {:e}",
            o.u[i]
        );
    }
    let mut big = o.clone();
    for v in big
        .p
        .iter_mut()
        .chain(big.q.iter_mut())
        .chain(big.a.iter_mut())
        .chain(big.b.iter_mut())
        .chain(big.c.iter_mut())
        .chain(big.l.iter_mut())
        .chain(big.u.iter_mut())
    {
        *v *= 1e7;
    }
    infeasible(&big, None);
}

/// D13 (fuzz/README.md): a subnormal unconstrained minimum (`-q / P`) made the scaled 2-norm
/// infinite (it multiplied by `1 / max|x|`), and with it every primal tolerance: a bound far
/// from that minimum went unseen and the answer was called optimal. In both precisions.
#[test]
fn subnormal_iterates_do_not_blind_the_primal_test() {
    use qp_dual::{DenseProblem, Status};
    // f64: x0 = -1e-10 / 1e300 = -1e-310 (subnormal); the bounds put x at 1.
    let mut qp = DenseProblem::new(1);
    qp.p = vec![1e300];
    qp.q = vec![1e-10];
    qp.set_bound(0, 1.0, 2.0);
    let mut solver = qp.solver();
    let sol = solver.solve(&qp.as_problem()).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert_eq!(sol.x[0], 1.0);
    // f32: x0 = -1e-16 / 1e30 = -1e-46 (subnormal in f32).
    let mut single = DenseProblem::<f32>::new(1);
    single.p = vec![1e30];
    single.q = vec![1e-16];
    single.set_bound(0, 1.0, 2.0);
    let mut solver = single.solver();
    let sol = solver.solve(&single.as_problem()).unwrap();
    assert_eq!(sol.x[0], 1.0);
    // The fuzz input: P ~ 1e26, a variable fixed at 1e8. The objective (5e41) overflows
    // f32, so the answer cannot be verified; it must not be called optimal.
    let mut fixed = DenseProblem::<f32>::new(2);
    fixed.p = vec![1e26, 1e20, 1e20, 1e26];
    fixed.q = vec![0.0, 1e-19];
    fixed.set_bound(0, 0.0, 0.0);
    fixed.set_bound(1, 1e8, 1e8);
    let mut solver = fixed.solver();
    assert!(solver.solve(&fixed.as_problem()).is_err());
    assert_ne!(solver.solution().status, Status::Optimal);
}

/// D14 (fuzz/README.md, found by `solve_fixed_f32`): `A x` overflowed f32, and so did the
/// tolerance `|row| |x|`; `inf / inf` is NaN, which the final check's `max` dropped, and an
/// equality off by 2.5e50 was called optimal. A test that cannot be evaluated (a NaN
/// violation or an overflowed tolerance) now fails the check.
#[test]
fn a_row_value_that_overflows_to_nan_is_not_optimal() {
    use qp_dual::{DenseProblem, Status};
    let mut qp = DenseProblem::<f32>::new(2);
    qp.p = vec![2e-40, 2e-40, 2e-40, 2e-40];
    qp.q = vec![1e-20, 1e-12];
    qp.push_equality(&[-2.875, -1e20], 0.0);
    qp.push_equality(&[1.4375, 5e19], 0.0);
    qp.push_equality(&[0.0, 0.0], 0.0);
    qp.push_inequality(&[0.0, 0.0], f32::NEG_INFINITY, f32::INFINITY);
    let mut solver = qp.solver();
    match solver.solve(&qp.as_problem()) {
        Ok(sol) => {
            // Then the equalities hold, in f64.
            let x: Vec<f64> = sol.x.iter().map(|&v| v as f64).collect();
            for k in 0..2 {
                let row = &qp.a[2 * k..2 * k + 2];
                let ax = row[0] as f64 * x[0] + row[1] as f64 * x[1];
                assert!(
                    ax.abs() <= 1e-5 * (1.0 + 1e20 * x[0].abs().max(x[1].abs())),
                    "{ax:e}"
                );
            }
        }
        Err(e) => assert_ne!(solver.solution().status, Status::Optimal, "{e}"),
    }
}

/// D15 (fuzz/README.md, found by `solve_fixed_f32`): the sums of absolute terms of the
/// stationarity test overflowed f32 (entries up to 1e38), the tolerance with them, and a
/// residual of 6.6e35 passed as optimal. An overflowed sum now passes only an exact zero.
/// The data are the fuzzer's, minimized: a semidefinite `P` (the proximal loop), one bound.
#[test]
fn a_stationarity_scale_that_overflows_is_not_optimal() {
    use qp_dual::{DenseProblem, Status};
    #[rustfmt::skip]
    let p: [[f64; 12]; 12] = [
        [1.0, -1.625, -9.999999980506448e+18, 1.0, 0.0, 0.0, 1.0, -9.999999960041972e-12, 1.0, 0.0, 0.0, 0.0],
        [-1.625, 2.640625, 1.6250000105761931e+19, -1.625, -0.0, -0.0, -1.625, 1.6249999609807553e-11, -1.625, -0.0, -0.0, -0.0],
        [-9.999999980506448e+18, 1.6250000105761931e+19, 9.999999680285692e+37, -9.999999980506448e+18, -0.0, -0.0, -9.999999980506448e+18, 100000000.0, -9.999999980506448e+18, -0.0, -0.0, -0.0],
        [1.0, -1.625, -9.999999980506448e+18, 1.0, 0.0, 0.0, 1.0, -9.999999960041972e-12, 1.0, 0.0, 0.0, 0.0],
        [0.0, -0.0, -0.0, 0.0, 0.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, -0.0, -0.0, 0.0, 0.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, -1.625, -9.999999980506448e+18, 1.0, 0.0, 0.0, 1.0, -9.999999960041972e-12, 1.0, 0.0, 0.0, 0.0],
        [-9.999999960041972e-12, 1.6249999609807553e-11, 100000000.0, -9.999999960041972e-12, -0.0, -0.0, -9.999999960041972e-12, 1.000000031374395e-22, -9.999999960041972e-12, -0.0, -0.0, -0.0],
        [1.0, -1.625, -9.999999980506448e+18, 1.0, 0.0, 0.0, 1.0, -9.999999960041972e-12, 1.0, 0.0, 0.0, 0.0],
        [0.0, -0.0, -0.0, 0.0, 0.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, -0.0, -0.0, 0.0, 0.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, -0.0, -0.0, 0.0, 0.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0, 0.0]
    ];
    let mut qp = DenseProblem::<f32>::new(12);
    qp.p = p.iter().flatten().map(|&v| v as f32).collect();
    qp.q = vec![
        0.125, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, -0.0625, 1.0, 0.0,
    ];
    qp.set_bound(2, 1.75, f32::INFINITY);
    let mut solver = qp.solver();
    match solver.solve(&qp.as_problem()) {
        Ok(sol) => {
            // Then stationarity holds in f64, to f32's tolerance.
            let x: Vec<f64> = sol.x.iter().map(|&v| v as f64).collect();
            for i in 0..12 {
                let mut r = qp.q[i] as f64 + sol.y_bounds[i] as f64;
                let mut scale = (qp.q[i] as f64).abs();
                for j in 0..12 {
                    r += p[i][j] * x[j];
                    scale += (p[i][j] * x[j]).abs();
                }
                assert!(
                    r.abs() <= 1e-4 * scale.max(1.0),
                    "row {i}: {r:e} against {scale:e}"
                );
            }
        }
        Err(e) => assert_ne!(solver.solution().status, Status::Optimal, "{e}"),
    }
}

/// D16 (fuzz/README.md, found by `solve_dyn` in a long run): with data at 1e150 and a
/// workspace 3 larger than the problem, the certificate's weight on the active lower bound of
/// variable 2 came out `+2.9e-17` (rounding, of the wrong sign), a weight on its absent upper
/// side `1e20`, and Infeasible was claimed with it. Wrong-signed weights of active
/// inequalities are now zero, and a weight on an absent side never verifies.
#[test]
fn a_certificate_never_weighs_an_absent_side() {
    use qp_dual::Problem;
    #[rustfmt::skip]
    let p = [
        7.89064340482185e+150, -1.4064240482185096e+149, 0.0, -6.75e+150,
        -1.4064240482185096e+149, 8.351848295338367e+150, 6.6875e+150, -5.237048905165179e+149,
        0.0, 6.6875e+150, 7.687500999999999e+150, -1e-11,
        -6.75e+150, -5.237048905165179e+149, -1e-11, 8.273705890516518e+150,
    ];
    let q = [1e+150, 3.3125e+150, 3.3125e+150, 3.3125e+150];
    #[rustfmt::skip]
    let a = [
        -1.0, 0.0, 0.0, 0.0,
        7.375e+150, 7.375e+150, -7.375e+150, 0.0,
        0.0, 0.0, 0.0, 0.0,
    ];
    let b = [7.5e+150, 5.439062499999999e+301, 0.0];
    let (lb, ub) = ([0.0; 4], [1e20; 4]);
    let prob = Problem {
        n: 4,
        p: &p,
        q: &q,
        a: &a,
        b: &b,
        lb: &lb,
        ub: &ub,
        ..Problem::EMPTY
    };
    for extra in [0, 3] {
        let mut solver = DynSolver::new(4 + extra, 3 + extra, extra);
        match solver.solve(&prob) {
            Ok(sol) => check_kkt(&prob, &sol, 1e-6).unwrap(),
            Err(SolveError::Infeasible { .. }) => check_certificate(&prob, &solver.solution())
                .unwrap_or_else(|e| {
                    panic!("workspace +{extra}: {e}");
                }),
            Err(e) => eprintln!("workspace +{extra}: {e}"),
        }
    }
}

/// After D16's fix (found by `solve_fixed_f32` in a long run): the largest weight of a
/// certificate was a wrong-signed one, on a row of norm 2e-20, and zeroing it left the
/// largest entry at 5e-4 instead of 1. The weights are now scaled after the zeroing. (The
/// fuzzer's f32 data, written as the shortest literals of the same f32 values.)
#[test]
fn a_certificate_is_scaled_after_its_wrong_signed_weights_are_zeroed() {
    use qp_dual::Problem;
    const NONE: f32 = f32::INFINITY;
    let big = 1e13f32;
    #[rustfmt::skip]
    let p = [big, 0.0, -big, 0.0, 0.0, 0.0, -big, 0.0, big];
    let q = [1e-8, 1e-8, 1e-19];
    let a = [-1e-8, 1e-20, 1e-20];
    let b = [-1e20];
    let c = [1e-20f32; 6];
    let (l, u) = ([-NONE; 2], [3e-28; 2]);
    let (lb, ub) = ([-NONE; 3], [1e-8; 3]);
    let prob = Problem {
        n: 3,
        p: &p,
        q: &q,
        a: &a,
        b: &b,
        c: &c,
        l: &l,
        u: &u,
        lb: &lb,
        ub: &ub,
    };
    let list = [Constraint::IneqUpper(1); 7];
    let warm = WarmStart {
        reuse_factorization: false,
        active_set: InitialActiveSet::Given(&list),
    };
    let mut solver = DynSolver::<f32>::with_capacity(3, 1, 2);
    for start in [WarmStart::default(), warm] {
        if let Err(SolveError::Infeasible { .. }) = solver.solve_warm(&prob, &start) {
            let sol = solver.solution();
            let all = sol.y_eq.iter().chain(sol.y_ineq).chain(sol.y_bounds);
            let largest = all.fold(0.0f32, |m, v| m.max(v.abs()));
            assert_eq!(
                largest, 1.0,
                "{:?} {:?} {:?}",
                sol.y_eq, sol.y_ineq, sol.y_bounds
            );
            for (j, &y) in sol.y_bounds.iter().enumerate() {
                assert!(
                    y <= 0.0 || ub[j] < 1e20,
                    "weight {y} on an absent upper bound"
                );
                assert!(
                    y >= 0.0 || lb[j] > -1e20,
                    "weight {y} on an absent lower bound"
                );
            }
        }
    }
}
