//! Textbook problems with published optima (Hock-Schittkowski, as in the Maros-Meszaros QP
//! set). Constant terms of the objectives are added back before comparing.

mod common;

use common::check_kkt;
use qp_dual::{FixedProblem, FixedSolver, SolveError};

const INF: f64 = f64::INFINITY;

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn hs21() {
    // min 0.01 x1^2 + x2^2 - 100  s.t.  10 x1 - x2 >= 10,  2 <= x1 <= 50,  -50 <= x2 <= 50
    let mut qp = FixedProblem::<2, 0, 1>::default();
    qp.p = [[0.02, 0.0], [0.0, 2.0]];
    qp.c = [[10.0, -1.0]];
    qp.l = [10.0];
    qp.lb = [2.0, -50.0];
    qp.ub = [50.0, 50.0];
    let mut solver = FixedSolver::new();
    let sol = solver.solve(&qp).unwrap();
    assert_close(sol.objective - 100.0, -99.96, 1e-10, "HS21 objective");
    assert_close(sol.x[0], 2.0, 1e-10, "x1");
    assert!(sol.x[1].abs() < 1e-10);
    check_kkt(&qp.as_problem(), &sol, 1e-9).unwrap();
    // x1 >= 2 is the active constraint, with multiplier -0.04 (lower side).
    assert_close(sol.y_bounds[0], -0.04, 1e-10, "y_bounds[0]");
}

#[test]
fn hs35() {
    // min 9 - 8x1 - 6x2 - 4x3 + 2x1^2 + 2x2^2 + x3^2 + 2x1x2 + 2x1x3
    // s.t. x1 + x2 + 2x3 <= 3, x >= 0
    let mut qp = FixedProblem::<3, 0, 1>::default();
    qp.p = [[4.0, 2.0, 2.0], [2.0, 4.0, 0.0], [2.0, 0.0, 2.0]];
    qp.q = [-8.0, -6.0, -4.0];
    qp.c = [[1.0, 1.0, 2.0]];
    qp.u = [3.0];
    qp.lb = [0.0; 3];
    let mut solver = FixedSolver::new();
    let sol = solver.solve(&qp).unwrap();
    assert_close(sol.objective + 9.0, 1.0 / 9.0, 1e-10, "HS35 objective");
    for (got, want) in sol.x.iter().zip([4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]) {
        assert_close(*got, want, 1e-10, "HS35 x");
    }
    check_kkt(&qp.as_problem(), &sol, 1e-9).unwrap();
}

#[test]
fn hs76() {
    // min x1^2 + 0.5x2^2 + x3^2 + 0.5x4^2 - x1x3 + x3x4 - x1 - 3x2 + x3 - x4
    let mut qp = FixedProblem::<4, 0, 3>::default();
    qp.p = [
        [2.0, 0.0, -1.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [-1.0, 0.0, 2.0, 1.0],
        [0.0, 0.0, 1.0, 1.0],
    ];
    qp.q = [-1.0, -3.0, 1.0, -1.0];
    qp.c = [
        [1.0, 2.0, 1.0, 1.0],
        [3.0, 1.0, 2.0, -1.0],
        [0.0, 1.0, 4.0, 0.0],
    ];
    qp.l = [-INF, -INF, 1.5];
    qp.u = [5.0, 4.0, INF];
    qp.lb = [0.0; 4];
    let mut solver = FixedSolver::new();
    let sol = solver.solve(&qp).unwrap();
    assert_close(sol.objective, -4.681818181818182, 1e-9, "HS76 objective");
    for (got, want) in sol.x.iter().zip([3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0]) {
        assert_close(*got, want, 1e-9, "HS76 x");
    }
    check_kkt(&qp.as_problem(), &sol, 1e-9).unwrap();
}

#[test]
fn hs118() {
    let mut qp = FixedProblem::<15, 0, 17>::default();
    for k in 0..5 {
        qp.p[3 * k][3 * k] = 0.0002;
        qp.p[3 * k + 1][3 * k + 1] = 0.0002;
        qp.p[3 * k + 2][3 * k + 2] = 0.0003;
        qp.q[3 * k] = 2.3;
        qp.q[3 * k + 1] = 1.7;
        qp.q[3 * k + 2] = 2.2;
    }
    // Ramp rows: x_{3j+i} - x_{3(j-1)+i} in [-7, 6] (i = 0, 2) or [-7, 7] (i = 1).
    let mut row = 0;
    for j in 1..5 {
        for i in 0..3 {
            qp.c[row][3 * j + i] = 1.0;
            qp.c[row][3 * (j - 1) + i] = -1.0;
            qp.l[row] = -7.0;
            qp.u[row] = if i == 1 { 7.0 } else { 6.0 };
            row += 1;
        }
    }
    for (k, demand) in [60.0, 50.0, 70.0, 85.0, 100.0].into_iter().enumerate() {
        qp.c[row][3 * k..3 * k + 3].copy_from_slice(&[1.0; 3]);
        qp.l[row] = demand;
        row += 1;
    }
    assert_eq!(row, 17);
    qp.lb = [
        8.0, 43.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    qp.ub = [
        21.0, 57.0, 16.0, 90.0, 120.0, 60.0, 90.0, 120.0, 60.0, 90.0, 120.0, 60.0, 90.0, 120.0,
        60.0,
    ];
    let mut solver = FixedSolver::new();
    let sol = solver.solve(&qp).unwrap();
    assert_close(sol.objective, 664.82045, 1e-8, "HS118 objective");
    check_kkt(&qp.as_problem(), &sol, 1e-9).unwrap();
}

/// HS51 has a singular Hessian (positive semidefinite, definite on the equalities' null
/// space): the proximal outer loop solves it; with it switched off the answer is NotConvex.
#[test]
fn hs51_semidefinite() {
    // min (x1-x2)^2 + (x2+x3-2)^2 + (x4-1)^2 + (x5-1)^2
    // s.t. x1 + 3x2 = 4, x3 + x4 - 2x5 = 0, x2 - x5 = 0
    let mut qp = FixedProblem::<5, 3, 0>::default();
    qp.p = [
        [2.0, -2.0, 0.0, 0.0, 0.0],
        [-2.0, 4.0, 2.0, 0.0, 0.0],
        [0.0, 2.0, 2.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 2.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 2.0],
    ];
    qp.q = [0.0, -4.0, -4.0, -2.0, -2.0];
    qp.a = [
        [1.0, 3.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 1.0, -2.0],
        [0.0, 1.0, 0.0, 0.0, -1.0],
    ];
    qp.b = [4.0, 0.0, 0.0];
    let mut solver = FixedSolver::new();
    let sol = solver.solve(&qp).unwrap();
    assert!(
        (sol.objective + 6.0).abs() < 1e-9,
        "HS51 objective {}",
        sol.objective + 6.0
    );
    for &xi in sol.x {
        assert!((xi - 1.0).abs() < 1e-6, "HS51 x = {:?}", sol.x);
    }
    check_kkt(&qp.as_problem(), &sol, 1e-8).unwrap();

    solver.settings.proximal = 0.0;
    assert!(matches!(
        solver.solve(&qp),
        Err(SolveError::NotConvex { .. })
    ));
}
