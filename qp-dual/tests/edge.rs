//! Stated expectations for the cases other Goldfarb-Idnani codes got wrong: infeasibility
//! with certificates, every kind of invalid input, non-convex `P`, warm starts, all rows
//! active, nearly dependent and duplicated rows, empty problems.
#![cfg(feature = "alloc")]

mod common;

use common::{check_certificate, check_kkt, random_problem, Owned, Rng, Shape, LEVELS};
use qp_dual::{
    Constraint, DynSolver, Field, FixedProblem, FixedSolver, InitialActiveSet, InputErrorKind,
    Problem, SolveError, Status, WarmStart,
};

const INF: f64 = f64::INFINITY;

fn eye(n: usize) -> Vec<f64> {
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        p[i * n + i] = 1.0;
    }
    p
}

fn solve(owned: &Owned) -> (DynSolver, Result<(), SolveError>) {
    let mut s = DynSolver::new(owned.n, owned.b.len(), owned.l.len());
    let r = s.solve(&owned.as_problem()).map(|_| ());
    (s, r)
}

fn expect_infeasible(owned: &Owned, row: Constraint) {
    let (s, r) = solve(owned);
    assert_eq!(r, Err(SolveError::Infeasible { row }), "status");
    check_certificate(&owned.as_problem(), &s.solution()).unwrap();
}

#[test]
fn contradictory_rows_are_infeasible_with_certificate() {
    // x0 >= 1 (row 0) and x0 + x1 <= 0 (row 1) and x1 >= 0 (bound).
    let owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![0.0, 0.0],
        c: vec![1.0, 0.0, 1.0, 1.0],
        l: vec![1.0, -INF],
        u: vec![INF, 0.0],
        lb: vec![-INF, 0.0],
        ub: vec![INF, INF],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    assert!(matches!(r, Err(SolveError::Infeasible { .. })), "{r:?}");
    check_certificate(&owned.as_problem(), &s.solution()).unwrap();
}

#[test]
fn inconsistent_dependent_equalities_are_infeasible() {
    // x0 + x1 = 1 and 2x0 + 2x1 = 3.
    let owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![0.0; 2],
        a: vec![1.0, 1.0, 2.0, 2.0],
        b: vec![1.0, 3.0],
        ..Owned::default()
    };
    expect_infeasible(&owned, Constraint::Equality(1));
}

#[test]
fn consistent_dependent_equalities_are_solved_with_zero_multiplier() {
    // x0 + x1 = 1, 2x0 + 2x1 = 2 (redundant), x0 - x1 = 0.
    let owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![1.0, -3.0],
        a: vec![1.0, 1.0, 2.0, 2.0, 1.0, -1.0],
        b: vec![1.0, 2.0, 0.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    let sol = s.solution();
    assert!((sol.x[0] - 0.5).abs() < 1e-12 && (sol.x[1] - 0.5).abs() < 1e-12);
    assert_eq!(sol.y_eq[1], 0.0, "the redundant row carries no multiplier");
    check_kkt(&owned.as_problem(), &sol, 1e-10).unwrap();
}

#[test]
fn equality_and_identical_inequality_row() {
    // A = C = [1 1]; b = 1. With 0 <= Cx <= 2 the row is redundant; with Cx >= 2 infeasible.
    let mut owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![-4.0, -4.0],
        a: vec![1.0, 1.0],
        b: vec![1.0],
        c: vec![1.0, 1.0],
        l: vec![0.0],
        u: vec![2.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    check_kkt(&owned.as_problem(), &s.solution(), 1e-10).unwrap();
    assert!((s.solution().x[0] - 0.5).abs() < 1e-12);
    owned.l = vec![2.0];
    owned.u = vec![INF];
    expect_infeasible(&owned, Constraint::IneqLower(0));
    // Same, with the row equal to the equality's value exactly (l = u = b): feasible.
    owned.l = vec![1.0];
    owned.u = vec![1.0];
    let (s, r) = solve(&owned);
    r.unwrap();
    check_kkt(&owned.as_problem(), &s.solution(), 1e-10).unwrap();
}

#[test]
fn zero_rows() {
    // A zero row with 0 inside [l, u] is harmless; with l > 0 it is infeasible.
    let mut owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![1.0, 1.0],
        c: vec![0.0, 0.0],
        l: vec![-1.0],
        u: vec![1.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    assert_eq!(s.solution().x, &[-1.0, -1.0]);
    owned.l = vec![0.5];
    expect_infeasible(&owned, Constraint::IneqLower(0));
    // A zero equality row with b != 0.
    let owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![0.0; 2],
        a: vec![0.0; 2],
        b: vec![1.0],
        ..Owned::default()
    };
    expect_infeasible(&owned, Constraint::Equality(0));
}

#[test]
fn indefinite_and_zero_hessians_are_not_convex() {
    let owned = Owned {
        n: 2,
        p: vec![1.0, 2.0, 2.0, 1.0],
        q: vec![0.0; 2],
        ..Owned::default()
    };
    let (_, r) = solve(&owned);
    assert!(
        matches!(r, Err(SolveError::NotConvex { pivot: 1, value }) if value < 0.0),
        "{r:?}"
    );
    let owned = Owned {
        n: 2,
        p: vec![-1.0, 0.0, 0.0, -1.0],
        q: vec![0.0; 2],
        ..Owned::default()
    };
    assert!(matches!(
        solve(&owned).1,
        Err(SolveError::NotConvex { pivot: 0, .. })
    ));
    // An LP (P = 0) is not a strictly convex QP either.
    let owned = Owned {
        n: 2,
        p: vec![0.0; 4],
        q: vec![1.0; 2],
        ..Owned::default()
    };
    assert!(matches!(solve(&owned).1, Err(SolveError::NotConvex { .. })));
}

#[test]
fn tiny_hessian_is_still_positive_definite() {
    // 1e-20 I: pivots are relative to the largest diagonal, so this solves (x = -q / 1e-20
    // clipped by the bounds).
    let owned = Owned {
        n: 2,
        p: vec![1e-20, 0.0, 0.0, 1e-20],
        q: vec![1e-20, -2e-20],
        lb: vec![-0.5, -0.5],
        ub: vec![0.5, 0.5],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    let sol = s.solution();
    assert!(
        (sol.x[0] + 0.5).abs() < 1e-12 && (sol.x[1] - 0.5).abs() < 1e-12,
        "{:?}",
        sol.x
    );
    check_kkt(&owned.as_problem(), &sol, 1e-9).unwrap();
}

fn base() -> Owned {
    Owned {
        n: 2,
        p: eye(2),
        q: vec![0.0; 2],
        a: vec![1.0, 1.0],
        b: vec![1.0],
        c: vec![1.0, -1.0],
        l: vec![-1.0],
        u: vec![1.0],
        lb: vec![-5.0, -5.0],
        ub: vec![5.0, 5.0],
    }
}

/// The solver validates inside its kernels, compiled for each instruction set: every level
/// must name the same error.
fn expect_invalid(owned: &Owned, field: Field, index: usize, kind: InputErrorKind) {
    let mut s = DynSolver::new(owned.n.max(4), 4, 4);
    for simd in LEVELS {
        s.settings.simd = simd;
        match s.solve(&owned.as_problem()) {
            Err(SolveError::InvalidInput(e)) => {
                assert_eq!(
                    (e.field, e.index, e.kind),
                    (field, index, kind),
                    "{simd:?}: {e}"
                );
                // The message names the array.
                assert!(e.to_string().contains(field.name()), "{e}");
            }
            other => panic!("{simd:?}: expected invalid input, got {other:?}"),
        }
    }
}

/// A NaN or a broken mirror at any entry of a `P` of 9 variables (two 4 x 4 blocks of the
/// one-pass check and a remainder row) is found and named on every instruction set.
#[test]
fn every_entry_of_p_is_validated_on_every_instruction_set() {
    let n = 9;
    let mut base = Owned {
        n,
        p: eye(n),
        q: vec![1.0; n],
        ..Owned::default()
    };
    for i in 0..n {
        for j in 0..i {
            let v = 0.01 * (i + 2 * j) as f64;
            base.p[i * n + j] = v;
            base.p[j * n + i] = v;
        }
    }
    base.as_problem().validate(true).unwrap();
    for at in 0..n * n {
        let mut o = base.clone();
        o.p[at] = f64::NAN;
        expect_invalid(&o, Field::P, at, InputErrorKind::NotFinite);
        let (i, j) = (at / n, at % n);
        if i != j {
            let mut o = base.clone();
            o.p[at] += 0.5;
            // Named at the entry below the diagonal of the pair.
            let named = i.max(j) * n + i.min(j);
            expect_invalid(&o, Field::P, named, InputErrorKind::NotSymmetric);
        }
    }
}

#[test]
fn every_invalid_input_is_named() {
    use InputErrorKind::*;
    let nan = f64::NAN;
    base().as_problem().validate(true).unwrap();
    type Case<'a> = (Box<dyn Fn(&mut Owned) + 'a>, Field, usize, InputErrorKind);
    let cases: Vec<Case> = vec![
        (Box::new(|o| o.p[3] = nan), Field::P, 3, NotFinite),
        (Box::new(|o| o.p[0] = INF), Field::P, 0, NotFinite),
        (Box::new(|o| o.q[1] = nan), Field::Q, 1, NotFinite),
        (Box::new(|o| o.q[0] = -INF), Field::Q, 0, NotFinite),
        (Box::new(|o| o.a[1] = nan), Field::A, 1, NotFinite),
        (Box::new(|o| o.b[0] = INF), Field::B, 0, NotFinite),
        (Box::new(|o| o.c[0] = nan), Field::C, 0, NotFinite),
        (Box::new(|o| o.l[0] = nan), Field::L, 0, NotFinite),
        (Box::new(|o| o.u[0] = nan), Field::U, 0, NotFinite),
        (Box::new(|o| o.lb[1] = nan), Field::Lb, 1, NotFinite),
        (Box::new(|o| o.ub[0] = nan), Field::Ub, 0, NotFinite),
        (Box::new(|o| o.l[0] = 2.0), Field::L, 0, LowerAboveUpper),
        (Box::new(|o| o.lb[1] = 6.0), Field::Lb, 1, LowerAboveUpper),
        (Box::new(|o| o.l[0] = INF), Field::L, 0, InfiniteWrongSide),
        (Box::new(|o| o.u[0] = -1e20), Field::U, 0, InfiniteWrongSide),
        (
            Box::new(|o| o.ub[1] = -INF),
            Field::Ub,
            1,
            InfiniteWrongSide,
        ),
        (Box::new(|o| o.p[1] = 0.5), Field::P, 2, NotSymmetric),
        (
            Box::new(|o| o.p.push(0.0)),
            Field::P,
            0,
            WrongLength {
                expected: 4,
                got: 5,
            },
        ),
        (
            Box::new(|o| o.q.pop().map(|_| ()).unwrap()),
            Field::Q,
            0,
            WrongLength {
                expected: 2,
                got: 1,
            },
        ),
        (
            Box::new(|o| o.a.push(1.0)),
            Field::A,
            0,
            WrongLength {
                expected: 2,
                got: 3,
            },
        ),
        (
            Box::new(|o| o.c.clear()),
            Field::C,
            0,
            WrongLength {
                expected: 2,
                got: 0,
            },
        ),
        (
            Box::new(|o| o.u.push(1.0)),
            Field::U,
            0,
            WrongLength {
                expected: 1,
                got: 2,
            },
        ),
        (
            Box::new(|o| o.lb.pop().map(|_| ()).unwrap()),
            Field::Lb,
            0,
            WrongLength {
                expected: 2,
                got: 1,
            },
        ),
        (
            Box::new(|o| o.ub.clear()),
            Field::Ub,
            0,
            WrongLength {
                expected: 2,
                got: 0,
            },
        ),
    ];
    for (edit, field, index, kind) in cases {
        let mut o = base();
        edit(&mut o);
        expect_invalid(&o, field, index, kind);
    }
    // Larger than the workspace.
    let mut s = DynSolver::new(1, 1, 1);
    assert!(matches!(
        s.solve(&base().as_problem()),
        Err(SolveError::InvalidInput(e)) if e.kind == TooLarge { expected: 1, got: 2 }
    ));
    // A warm start naming a row that does not exist.
    let mut s = DynSolver::new(2, 1, 1);
    let warm = WarmStart {
        reuse_factorization: false,
        active_set: InitialActiveSet::Given(&[Constraint::IneqUpper(3)]),
    };
    assert!(matches!(
        s.solve_warm(&base().as_problem(), &warm),
        Err(SolveError::InvalidInput(e)) if e.field == Field::ActiveSet && e.kind == NoSuchRow
    ));
}

#[test]
fn fixed_size_rejects_nan_too() {
    let mut qp = FixedProblem::<2, 0, 0>::default();
    qp.p = [[1.0, 0.0], [0.0, 1.0]];
    qp.q = [f64::NAN, 0.0];
    let mut s = FixedSolver::new();
    assert!(
        matches!(s.solve(&qp), Err(SolveError::InvalidInput(e)) if e.field == Field::Q && e.index == 0)
    );
}

#[test]
fn warm_starts_give_the_cold_answer() {
    for seed in 0..60u64 {
        let mut rng = Rng(seed);
        let s = Shape {
            n: 10,
            me: 3,
            mi: 14,
            bounds: true,
            cond: 1e3,
        };
        let (mut owned, _) = random_problem(&mut rng, s);
        let mut solver = DynSolver::new(10, 3, 14);
        solver.solve(&owned.as_problem()).unwrap();
        // Perturb everything but P (and keep the problem feasible around the same x0 by
        // widening the sides a little).
        for v in owned.q.iter_mut() {
            *v += rng.range(-0.5, 0.5);
        }
        for (lo, hi) in owned.l.iter_mut().zip(owned.u.iter_mut()) {
            *lo -= rng.range(0.0, 0.1);
            *hi += rng.range(0.0, 0.1);
        }
        let prob = owned.as_problem();
        let mut cold = DynSolver::new(10, 3, 14);
        let x_cold = cold.solve(&prob).unwrap().x.to_vec();
        for warm in [
            WarmStart {
                reuse_factorization: true,
                active_set: InitialActiveSet::Previous,
            },
            WarmStart {
                reuse_factorization: true,
                active_set: InitialActiveSet::Empty,
            },
            WarmStart {
                reuse_factorization: false,
                active_set: InitialActiveSet::Previous,
            },
        ] {
            // Re-run the previous problem's active set first where asked.
            let sol = solver.solve_warm(&prob, &warm).unwrap();
            check_kkt(&prob, &sol, 1e-8).unwrap();
            for (a, b) in sol.x.iter().zip(&x_cold) {
                assert!(
                    (a - b).abs() < 1e-8 * (1.0 + b.abs()),
                    "seed {seed} {warm:?}"
                );
            }
        }
        // An arbitrary (dependent, dual-infeasible) list of rows gives the same answer.
        let list: Vec<Constraint> = (0..12)
            .map(|k| match rng.below(4) {
                0 => Constraint::IneqLower(rng.below(14)),
                1 => Constraint::IneqUpper(rng.below(14)),
                2 => Constraint::BoundLower(rng.below(10)),
                _ => Constraint::BoundUpper(k % 10),
            })
            .collect();
        let warm = WarmStart {
            reuse_factorization: true,
            active_set: InitialActiveSet::Given(&list),
        };
        let sol = solver.solve_warm(&prob, &warm).unwrap();
        check_kkt(&prob, &sol, 1e-8).unwrap();
        for (a, b) in sol.x.iter().zip(&x_cold) {
            assert!(
                (a - b).abs() < 1e-8 * (1.0 + b.abs()),
                "seed {seed} given list"
            );
        }
    }
}

/// Every row active at the optimum, in a fixed-size solver whose sizes leave no slack
/// (`ME + MI = N`): the buffer-overrun trap.
#[test]
fn every_row_active() {
    // x* = (1, 2, 3, 4); rows through x*, multipliers chosen nonzero; q derived.
    let x = [1.0, 2.0, 3.0, 4.0];
    let mut qp = FixedProblem::<4, 2, 2>::default();
    qp.p = [
        [2.0, 0.5, 0.0, 0.0],
        [0.5, 2.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 3.0],
    ];
    qp.a = [[1.0, 1.0, 0.0, 0.0], [0.0, 1.0, 1.0, 1.0]];
    qp.c = [[1.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, -1.0]];
    let dot = |r: &[f64; 4]| r.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>();
    qp.b = [dot(&qp.a[0]), dot(&qp.a[1])];
    qp.l = [dot(&qp.c[0]), -INF]; // lower side active
    qp.u = [INF, dot(&qp.c[1])]; // upper side active
    let (y_eq, y_ineq) = ([0.7, -1.3], [-2.0, 1.5]);
    for i in 0..4 {
        let px: f64 = (0..4).map(|j| qp.p[i][j] * x[j]).sum();
        qp.q[i] = -(px
            + qp.a[0][i] * y_eq[0]
            + qp.a[1][i] * y_eq[1]
            + qp.c[0][i] * y_ineq[0]
            + qp.c[1][i] * y_ineq[1]);
    }
    let mut s = FixedSolver::new();
    let sol = s.solve(&qp).unwrap();
    assert_eq!(sol.active_set.len(), 4);
    for i in 0..4 {
        assert!((sol.x[i] - x[i]).abs() < 1e-10);
    }
    for k in 0..2 {
        assert!((sol.y_eq[k] - y_eq[k]).abs() < 1e-10);
        assert!((sol.y_ineq[k] - y_ineq[k]).abs() < 1e-10);
    }
}

/// More rows through the optimum than variables: at most `n` can be active.
#[test]
fn more_active_rows_than_variables() {
    // min |x - (5, 5)|^2 with six rows c_k' x <= 0 all passing through the origin, which is
    // the optimum.
    let mut c = Vec::new();
    for k in 0..6 {
        let t = 0.2 + 0.2 * k as f64;
        c.extend_from_slice(&[t.cos(), t.sin()]);
    }
    let owned = Owned {
        n: 2,
        p: vec![2.0, 0.0, 0.0, 2.0],
        q: vec![-10.0, -10.0],
        c,
        l: vec![-INF; 6],
        u: vec![0.0; 6],
        lb: vec![-1.0, -1.0],
        ub: vec![0.0, 0.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    let sol = s.solution();
    assert!(sol.x.iter().all(|v| v.abs() < 1e-12), "{:?}", sol.x);
    assert!(sol.active_set.len() <= 2);
    check_kkt(&owned.as_problem(), &sol, 1e-9).unwrap();
}

/// A row nearly parallel to an active one (angle 1e-12): treated as dependent, so the answer
/// is a prompt `Infeasible` with an (approximate) certificate, not an endless add/drop loop.
#[test]
fn nearly_dependent_row_is_rejected_without_looping() {
    let owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![0.0; 2],
        c: vec![1.0, 1e-12, 1.0, 0.0],
        l: vec![1.5, -INF],
        u: vec![INF, 1.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    assert!(matches!(r, Err(SolveError::Infeasible { .. })), "{r:?}");
    assert!(
        s.solution().iterations <= 4,
        "{} iterations",
        s.solution().iterations
    );
    check_certificate(&owned.as_problem(), &s.solution()).unwrap();
}

#[test]
fn duplicated_rows() {
    // The same row three times (two as lower sides, one as an upper side with the same value).
    let owned = Owned {
        n: 2,
        p: eye(2),
        q: vec![0.0; 2],
        c: vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        l: vec![2.0, 2.0, -INF],
        u: vec![INF, INF, 2.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    let sol = s.solution();
    assert!((sol.x[0] - 1.0).abs() < 1e-12 && (sol.x[1] - 1.0).abs() < 1e-12);
    check_kkt(&owned.as_problem(), &sol, 1e-10).unwrap();
    assert_eq!(sol.active_set.len(), 1);
}

#[test]
fn empty_problems() {
    // No variables at all.
    let mut s = FixedSolver::<0, 0, 0>::new();
    let sol = s.solve(&FixedProblem::default()).unwrap();
    assert_eq!(sol.objective, 0.0);
    // No variables but a row: feasible iff 0 is within its sides.
    let mut s = DynSolver::new(0, 0, 1);
    let prob = Problem {
        l: &[-1.0],
        u: &[1.0],
        ..Problem::EMPTY
    };
    s.solve(&prob).unwrap();
    let prob = Problem {
        l: &[1.0],
        u: &[2.0],
        ..Problem::EMPTY
    };
    assert!(matches!(s.solve(&prob), Err(SolveError::Infeasible { .. })));
    // Variables, no constraints: the unconstrained minimum.
    let mut s = DynSolver::new(3, 0, 0);
    let prob = Problem {
        n: 1,
        p: &[4.0],
        q: &[-2.0],
        ..Problem::EMPTY
    };
    assert_eq!(s.solve(&prob).unwrap().x, &[0.5]);
}

#[test]
fn iteration_cap_is_reported() {
    let mut rng = Rng(7);
    let (owned, _) = random_problem(
        &mut rng,
        Shape {
            n: 20,
            me: 2,
            mi: 40,
            bounds: true,
            cond: 10.0,
        },
    );
    let mut s = DynSolver::new(20, 2, 40);
    let iters = s.solve(&owned.as_problem()).unwrap().iterations;
    assert!(iters > 3);
    s.settings.max_iterations = Some(3);
    assert_eq!(
        s.solve(&owned.as_problem()).unwrap_err(),
        SolveError::MaxIterations { iterations: 3 }
    );
}

#[test]
fn active_bounds_hold_exactly() {
    // min (x - 1)^2 s.t. x <= 0.5: the answer is the bound itself, not a rounding of it.
    let owned = Owned {
        n: 1,
        p: vec![2.0],
        q: vec![-2.0],
        lb: vec![-INF],
        ub: vec![0.5],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap();
    assert_eq!(s.solution().x, &[0.5]);
    assert_eq!(s.solution().active_set, &[Constraint::BoundUpper(0)]);
}

// ---------------------------------------------------------------------------------------
// Statuses: what a solution holds
// ---------------------------------------------------------------------------------------

/// `P = diag(1, 0, 2, 1)`, `q = 1`, no constraints: unbounded along `-e1` (the proximal loop
/// used to run out and call it the iteration cap). Expected: `Unbounded`, with `x` the
/// direction `(0, -1, 0, 0)`, which an independent check accepts.
#[test]
fn unbounded_semidefinite_problem_has_a_certificate() {
    let mut p = vec![0.0; 16];
    for (i, v) in [1.0, 0.0, 2.0, 1.0].into_iter().enumerate() {
        p[i * 4 + i] = v;
    }
    let owned = Owned {
        n: 4,
        p,
        q: vec![1.0; 4],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    assert_eq!(r, Err(SolveError::Unbounded));
    let sol = s.solution();
    assert_eq!(sol.status, Status::Unbounded);
    assert_eq!(sol.objective, f64::NEG_INFINITY);
    common::check_unbounded(&owned.as_problem(), sol.x, 1e-9).unwrap();
    assert!((sol.x[1] + 1.0).abs() < 1e-12, "{:?}", sol.x);
    let message = SolveError::Unbounded.to_string();
    assert!(message.contains("unbounded"), "{message}");
}

/// Unbounded only along a direction the rows allow: `min x0^2 - x1 - x2` with `x1 - x2 <= 1`,
/// `x1 >= 0`, `x2 <= 3`: `x1` and `x2` can grow together only while `x2 <= 3`, so the problem
/// is bounded; dropping the bound on `x2` makes it unbounded along `(0, 1, 1) / 1`.
#[test]
fn unbounded_along_the_recession_cone_only() {
    let mut owned = Owned {
        n: 3,
        p: vec![2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        q: vec![0.0, -1.0, -1.0],
        c: vec![0.0, 1.0, -1.0],
        l: vec![-INF],
        u: vec![1.0],
        lb: vec![-INF, 0.0, -INF],
        ub: vec![INF, INF, 3.0],
        ..Owned::default()
    };
    let (s, r) = solve(&owned);
    r.unwrap_or_else(|e| panic!("bounded: {e}"));
    let sol = s.solution();
    check_kkt(&owned.as_problem(), &sol, 1e-8).unwrap();
    assert!((sol.x[1] - 4.0).abs() < 1e-6 && (sol.x[2] - 3.0).abs() < 1e-6);
    owned.ub = vec![INF; 3];
    let (s, r) = solve(&owned);
    assert_eq!(r, Err(SolveError::Unbounded));
    let d = s.solution().x;
    common::check_unbounded(&owned.as_problem(), d, 1e-9).unwrap();
    assert!(
        (d[1] - 1.0).abs() < 1e-6 && (d[2] - 1.0).abs() < 1e-6,
        "{d:?}"
    );
}

/// A semidefinite problem whose proximal loop needs more steps than allowed: the error and
/// its message name the proximal step cap, not the iteration cap; `x` is the last iterate.
#[test]
fn proximal_step_cap_is_named() {
    // HS51-like: bounded, but the loop needs a few steps.
    let owned = Owned {
        n: 2,
        p: vec![1.0, -1.0, -1.0, 1.0],
        q: vec![0.0, -1.0],
        a: vec![1.0, 1.0],
        b: vec![1.0],
        lb: vec![-INF, -INF],
        ub: vec![INF, 0.7],
        ..Owned::default()
    };
    let mut s = DynSolver::new(2, 1, 0);
    let sol = s
        .solve(&owned.as_problem())
        .expect("converges with the default cap");
    assert!(
        sol.proximal_steps > 1,
        "{} proximal steps",
        sol.proximal_steps
    );
    check_kkt(&owned.as_problem(), &sol, 1e-8).unwrap();
    s.settings.max_proximal_steps = 1;
    let err = s.solve(&owned.as_problem()).unwrap_err();
    assert!(
        matches!(err, SolveError::MaxProximalSteps { steps: 1, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("proximal step cap"), "{err}");
    assert_eq!(s.solution().status, Status::MaxIterations);
}

/// The solution says what it holds, before any solve and after each kind of end.
#[test]
fn solution_status_follows_the_solve() {
    let mut s = DynSolver::new(1, 0, 1);
    assert_eq!(s.solution().status, Status::Unsolved);
    let ok = Problem {
        n: 1,
        p: &[1.0],
        q: &[-1.0],
        c: &[1.0],
        l: &[-INF],
        u: &[0.5],
        ..Problem::EMPTY
    };
    assert_eq!(s.solve(&ok).unwrap().status, Status::Optimal);
    let infeasible = Problem {
        l: &[2.0],
        u: &[1.5],
        ..ok
    };
    let err = s.solve(&infeasible).unwrap_err();
    assert_eq!(err.status(), Status::InvalidInput);
    assert_eq!(s.solution().status, Status::InvalidInput);
    let empty_side = Problem {
        c: &[0.0],
        l: &[1.0],
        u: &[INF],
        ..ok
    };
    let err = s.solve(&empty_side).unwrap_err();
    assert!(matches!(err, SolveError::Infeasible { .. }));
    assert_eq!(s.solution().status, Status::Infeasible);
    let too_big = Problem {
        n: 2,
        p: &[1.0, 0.0, 0.0, 1.0],
        q: &[0.0, 0.0],
        ..Problem::EMPTY
    };
    assert!(s.solve(&too_big).is_err());
    assert_eq!(s.solution().status, Status::InvalidInput);
}

/// A NaN or negative tolerance is invalid input naming the setting, not a solve with
/// meaningless tests.
#[test]
fn bad_settings_are_invalid_input() {
    let owned = base();
    type Spoil = fn(&mut qp_dual::Settings);
    let cases: [(&str, Spoil); 5] = [
        ("eps_abs", |s| s.eps_abs = f64::NAN),
        ("eps_abs", |s| s.eps_abs = -1.0),
        ("eps_rel", |s| s.eps_rel = 1.0),
        ("dependency_tolerance", |s| s.dependency_tolerance = -1e-3),
        ("pivot_tolerance", |s| s.pivot_tolerance = f64::NAN),
    ];
    for (name, spoil) in cases {
        let mut s = DynSolver::new(owned.n, owned.b.len(), owned.l.len());
        spoil(&mut s.settings);
        let err = s.solve(&owned.as_problem()).unwrap_err();
        assert_eq!(
            err,
            SolveError::InvalidInput(qp_dual::InputError {
                field: Field::Settings,
                index: 0,
                kind: InputErrorKind::BadSetting { name },
            })
        );
        assert!(err.to_string().contains(name), "{err}");
    }
}

/// Errors are `core::error::Error`s (usable with `?` into `Box<dyn Error>`), and an input
/// error is the source of the solve error that carries it.
#[test]
fn errors_implement_error() {
    use core::error::Error;
    let e = SolveError::InvalidInput(qp_dual::InputError::wrong_length(Field::Q, 2, 3));
    let source = e.source().expect("the input error");
    assert_eq!(source.to_string(), "q has length 3, expected 2");
    let boxed: Box<dyn Error> = Box::new(e);
    assert!(boxed.to_string().starts_with("invalid input"));
}

/// Without the final check (`verify: false`) a solve gives the same answer and objective as
/// with it: the objective comes from the same pass over `P`, which then stops (on every
/// instruction set, at sizes whose sums fit in registers and past them).
#[test]
fn unverified_solves_give_the_checked_answer_and_objective() {
    let mut rng = Rng(41);
    for (n, me, mi) in [(3, 1, 4), (12, 6, 8), (26, 10, 12), (40, 8, 20)] {
        let shape = Shape {
            n,
            me,
            mi,
            bounds: true,
            cond: 1e2,
        };
        let (owned, _) = random_problem(&mut rng, shape);
        let prob = owned.as_problem();
        for simd in LEVELS {
            let mut checked = DynSolver::new(n, me, mi);
            checked.settings.simd = simd;
            let want = checked.solve(&prob).expect("the checked solve");
            check_kkt(&prob, &want, 1e-6).unwrap();
            let mut unchecked = DynSolver::new(n, me, mi);
            unchecked.settings.simd = simd;
            unchecked.settings.verify = false;
            let got = unchecked.solve(&prob).expect("the unchecked solve");
            assert_eq!(got.x, want.x, "n = {n}, {simd:?}: x");
            assert_eq!(
                got.objective, want.objective,
                "n = {n}, {simd:?}: objective"
            );
            let half_pxx: f64 = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| 0.5 * prob.p[i * n + j] * got.x[i] * got.x[j])
                        .sum::<f64>()
                })
                .sum();
            let qx: f64 = (0..n).map(|i| prob.q[i] * got.x[i]).sum();
            let scale = half_pxx.abs() + qx.abs() + 1.0;
            assert!(
                (got.objective - (half_pxx + qx)).abs() <= 1e-12 * scale,
                "n = {n}, {simd:?}: objective {} against {}",
                got.objective,
                half_pxx + qx
            );
        }
    }
}
