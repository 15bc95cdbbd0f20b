//! nalgebra and faer front doors (features `nalgebra`, `faer`) give the same problem, and the
//! same solution, as the plain API.
#![cfg(any(feature = "nalgebra", feature = "faer"))]
#![allow(dead_code)]

/// A problem with distinct entries everywhere (a transposed copy would change it), as
/// row-major arrays: 3 variables, 1 equality, 2 inequality rows, bounds on x2.
struct Data {
    p: [[f64; 3]; 3],
    q: [f64; 3],
    a: [[f64; 3]; 1],
    b: [f64; 1],
    c: [[f64; 3]; 2],
    l: [f64; 2],
    u: [f64; 2],
    lb: [f64; 3],
    ub: [f64; 3],
}

fn data() -> Data {
    Data {
        p: [[5.0, 1.0, 0.5], [1.0, 4.0, -0.3], [0.5, -0.3, 3.0]],
        q: [-1.0, 2.0, -3.0],
        a: [[1.0, 2.0, 3.0]],
        b: [1.0],
        c: [[1.0, -1.0, 0.5], [0.2, 0.7, -1.1]],
        l: [f64::NEG_INFINITY, 0.1],
        u: [0.3, f64::INFINITY],
        lb: [f64::NEG_INFINITY, -0.2, -1.0],
        ub: [f64::INFINITY, f64::INFINITY, 0.25],
    }
}

fn plain() -> qp_dual::FixedProblem<3, 1, 2> {
    let d = data();
    qp_dual::FixedProblem {
        p: d.p,
        q: d.q,
        a: d.a,
        b: d.b,
        c: d.c,
        l: d.l,
        u: d.u,
        lb: d.lb,
        ub: d.ub,
    }
}

/// x, y_eq, y_ineq, y_bounds, objective of the plain fixed-size solve.
fn reference() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    let qp = plain();
    let mut solver = qp_dual::FixedSolver::new();
    let s = solver.solve(&qp).expect("the reference problem solves");
    (
        s.x.to_vec(),
        s.y_eq.to_vec(),
        s.y_ineq.to_vec(),
        s.y_bounds.to_vec(),
        s.objective,
    )
}

fn assert_same(got: &qp_dual::Solution) {
    let (x, y_eq, y_ineq, y_bounds, obj) = reference();
    assert_eq!(got.x, &x[..]);
    assert_eq!(got.y_eq, &y_eq[..]);
    assert_eq!(got.y_ineq, &y_ineq[..]);
    assert_eq!(got.y_bounds, &y_bounds[..]);
    assert_eq!(got.objective, obj);
}

#[test]
fn the_reference_problem_has_active_rows() {
    let qp = plain();
    let mut solver = qp_dual::FixedSolver::new();
    let s = solver.solve(&qp).unwrap();
    // Not a trivial test: something besides the equality is active.
    assert!(s.active_set.len() >= 2, "{:?}", s.active_set);
}

#[cfg(feature = "nalgebra")]
mod nalgebra_front {
    use super::*;
    use nalgebra::{SMatrix, SVector};
    use qp_dual::{FixedProblem, FixedSolver};

    fn mat<const R: usize, const C: usize>(rows: &[[f64; C]; R]) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|i, j| rows[i][j])
    }

    #[test]
    fn from_nalgebra_equals_the_plain_problem() {
        let d = data();
        let qp = FixedProblem::<3, 1, 2>::from_nalgebra(
            &mat(&d.p),
            &SVector::from(d.q),
            &mat(&d.a),
            &SVector::from(d.b),
            &mat(&d.c),
            &SVector::from(d.l),
            &SVector::from(d.u),
        )
        .with_bounds_nalgebra(&SVector::from(d.lb), &SVector::from(d.ub));
        let reference = plain();
        assert_eq!(qp.p, reference.p);
        assert_eq!(qp.a, reference.a);
        assert_eq!(qp.c, reference.c);
        assert_eq!(
            (qp.q, qp.b, qp.l, qp.u),
            (reference.q, reference.b, reference.l, reference.u)
        );
        assert_eq!((qp.lb, qp.ub), (reference.lb, reference.ub));
        let mut solver = FixedSolver::new();
        assert_same(&solver.solve(&qp).unwrap());
    }

    #[test]
    fn from_nalgebra_without_bounds_has_none() {
        let d = data();
        let qp = FixedProblem::<3, 1, 2>::from_nalgebra(
            &mat(&d.p),
            &SVector::from(d.q),
            &mat(&d.a),
            &SVector::from(d.b),
            &mat(&d.c),
            &SVector::from(d.l),
            &SVector::from(d.u),
        );
        assert!(qp.lb.iter().all(|v| *v == f64::NEG_INFINITY));
        assert!(qp.ub.iter().all(|v| *v == f64::INFINITY));
        // A 2 x 3 C read column-major by mistake would put C[0][1] = -1 at C[1][0].
        assert_eq!(qp.c[1][0], 0.2);
    }
}

#[cfg(feature = "faer")]
mod faer_front {
    use super::*;
    use faer::{Col, Mat};
    use qp_dual::{DenseProblem, DynSolver, Field, InputErrorKind};

    fn mat<const R: usize, const C: usize>(rows: &[[f64; C]; R]) -> Mat<f64> {
        Mat::from_fn(R, C, |i, j| rows[i][j])
    }

    fn col(v: &[f64]) -> Col<f64> {
        Col::from_fn(v.len(), |i| v[i])
    }

    fn built() -> DenseProblem {
        let d = data();
        DenseProblem::from_faer(mat(&d.p).as_ref(), col(&d.q).as_ref())
            .unwrap()
            .with_equalities_faer(mat(&d.a).as_ref(), col(&d.b).as_ref())
            .unwrap()
            .with_inequalities_faer(mat(&d.c).as_ref(), col(&d.l).as_ref(), col(&d.u).as_ref())
            .unwrap()
            .with_bounds_faer(col(&d.lb).as_ref(), col(&d.ub).as_ref())
            .unwrap()
    }

    #[test]
    fn from_faer_equals_the_plain_problem() {
        let qp = built();
        assert_eq!(qp, DenseProblem::from_problem(&plain().as_problem()));
        let mut solver = DynSolver::new(3, 1, 2);
        assert_same(&solver.solve(&qp.as_problem()).unwrap());
    }

    #[test]
    fn strided_and_transposed_views_read_the_same() {
        let d = data();
        // C stored transposed (3 x 2) and viewed through .transpose(): a row-stride view.
        let ct = Mat::from_fn(3, 2, |i, j| d.c[j][i]);
        let qp = DenseProblem::from_faer(mat(&d.p).as_ref(), col(&d.q).as_ref())
            .unwrap()
            .with_equalities_faer(mat(&d.a).as_ref(), col(&d.b).as_ref())
            .unwrap()
            .with_inequalities_faer(
                ct.as_ref().transpose(),
                col(&d.l).as_ref(),
                col(&d.u).as_ref(),
            )
            .unwrap()
            .with_bounds_faer(col(&d.lb).as_ref(), col(&d.ub).as_ref())
            .unwrap();
        assert_eq!(qp, built());
    }

    #[test]
    fn wrong_shapes_are_input_errors() {
        let d = data();
        let p = mat(&d.p);
        let short_q = col(&d.q[..2]);
        let e = DenseProblem::from_faer(p.as_ref(), short_q.as_ref()).unwrap_err();
        assert_eq!(e.field, Field::P);
        let qp = DenseProblem::from_faer(p.as_ref(), col(&d.q).as_ref()).unwrap();
        let e = qp
            .clone()
            .with_equalities_faer(mat(&d.a).as_ref(), col(&[1.0, 2.0]).as_ref())
            .unwrap_err();
        assert_eq!(e.field, Field::B);
        assert_eq!(
            e.kind,
            InputErrorKind::WrongLength {
                expected: 1,
                got: 2
            }
        );
        let wide_c = Mat::<f64>::zeros(2, 4);
        let e = qp
            .clone()
            .with_inequalities_faer(wide_c.as_ref(), col(&d.l).as_ref(), col(&d.u).as_ref())
            .unwrap_err();
        assert_eq!(e.field, Field::C);
        let e = qp
            .with_bounds_faer(col(&d.lb).as_ref(), col(&d.ub[..1]).as_ref())
            .unwrap_err();
        assert_eq!(e.field, Field::Ub);
    }
}

#[cfg(all(feature = "nalgebra", feature = "faer"))]
#[test]
fn both_front_ends_agree() {
    use nalgebra::{SMatrix, SVector};
    let d = data();
    let m = |rows: &[[f64; 3]]| faer::Mat::from_fn(rows.len(), 3, |i, j| rows[i][j]);
    let c = |v: &[f64]| faer::Col::from_fn(v.len(), |i| v[i]);
    let dense = qp_dual::DenseProblem::from_faer(m(&d.p).as_ref(), c(&d.q).as_ref())
        .unwrap()
        .with_equalities_faer(m(&d.a).as_ref(), c(&d.b).as_ref())
        .unwrap()
        .with_inequalities_faer(m(&d.c).as_ref(), c(&d.l).as_ref(), c(&d.u).as_ref())
        .unwrap()
        .with_bounds_faer(c(&d.lb).as_ref(), c(&d.ub).as_ref())
        .unwrap();
    let fixed = qp_dual::FixedProblem::<3, 1, 2>::from_nalgebra(
        &SMatrix::from_fn(|i, j| d.p[i][j]),
        &SVector::from(d.q),
        &SMatrix::from_fn(|i, j| d.a[i][j]),
        &SVector::from(d.b),
        &SMatrix::from_fn(|i, j| d.c[i][j]),
        &SVector::from(d.l),
        &SVector::from(d.u),
    )
    .with_bounds_nalgebra(&SVector::from(d.lb), &SVector::from(d.ub));
    let mut dyn_solver = dense.solver();
    let mut fixed_solver = qp_dual::FixedSolver::new();
    let a = dyn_solver.solve(&dense.as_problem()).unwrap();
    let b = fixed_solver.solve(&fixed).unwrap();
    assert_eq!(a.x, b.x);
    assert_eq!(a.y_ineq, b.y_ineq);
    assert_eq!(a.active_set, b.active_set);
}
