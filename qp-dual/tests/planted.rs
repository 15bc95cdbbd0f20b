//! Planted optima: choose x*, the active rows and their multipliers, derive q and the sides,
//! and check that x* and the multipliers come back (they are unique when the active rows are
//! independent and the multipliers nonzero).
#![cfg(feature = "alloc")]

mod common;

use common::{check_kkt, random_spd, Owned, Rng};
use qp_dual::{DynSolver, FixedProblem, FixedSolver};

const INF: f64 = f64::INFINITY;

struct Planted {
    owned: Owned,
    x: Vec<f64>,
    y_eq: Vec<f64>,
    y_ineq: Vec<f64>,
    y_bounds: Vec<f64>,
}

/// `me` equalities, `mi` rows of which `active` are active (alternating sides), bounds with
/// `bounds_active` active; all active rows independent (needs me + active + bounds_active <= n).
fn plant(
    rng: &mut Rng,
    n: usize,
    me: usize,
    mi: usize,
    active: usize,
    bounds_active: usize,
    cond: f64,
) -> Planted {
    assert!(me + active + bounds_active <= n && active <= mi);
    let x: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
    let p = random_spd(rng, n, cond);
    let a: Vec<f64> = (0..me * n).map(|_| rng.normal()).collect();
    let c: Vec<f64> = (0..mi * n).map(|_| rng.normal()).collect();
    let dot = |r: &[f64]| r.iter().zip(&x).map(|(u, v)| u * v).sum::<f64>();
    let b: Vec<f64> = (0..me).map(|i| dot(&a[i * n..(i + 1) * n])).collect();
    let y_eq: Vec<f64> = (0..me).map(|_| rng.range(-3.0, 3.0)).collect();
    let (mut l, mut u, mut y_ineq) = (vec![-INF; mi], vec![INF; mi], vec![0.0; mi]);
    for i in 0..mi {
        let cx = dot(&c[i * n..(i + 1) * n]);
        let mag = rng.range(0.5, 3.0);
        if i < active {
            if i % 2 == 0 {
                l[i] = cx;
                u[i] = if rng.below(2) == 0 {
                    INF
                } else {
                    cx + rng.range(0.1, 1.0)
                };
                y_ineq[i] = -mag;
            } else {
                u[i] = cx;
                l[i] = if rng.below(2) == 0 {
                    -INF
                } else {
                    cx - rng.range(0.1, 1.0)
                };
                y_ineq[i] = mag;
            }
        } else {
            // Inactive: strictly inside.
            l[i] = cx - rng.range(0.1, 1.0);
            u[i] = if rng.below(2) == 0 {
                INF
            } else {
                cx + rng.range(0.1, 1.0)
            };
        }
    }
    // Bounds: the last `bounds_active` variables at a bound, the rest strictly inside. With
    // unit-vector rows, independence from the random rows holds with probability one.
    let (mut lb, mut ub, mut y_bounds) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        lb[j] = x[j] - rng.range(0.1, 1.0);
        ub[j] = x[j] + rng.range(0.1, 1.0);
        if j >= n - bounds_active {
            if j % 2 == 0 {
                lb[j] = x[j];
                y_bounds[j] = -rng.range(0.5, 3.0);
            } else {
                ub[j] = x[j];
                y_bounds[j] = rng.range(0.5, 3.0);
            }
        }
    }
    // Stationarity: P x + q + A'y_eq + C'y_ineq + y_bounds = 0.
    let mut q = vec![0.0; n];
    for i in 0..n {
        let mut g: f64 = (0..n).map(|j| p[i * n + j] * x[j]).sum();
        g += (0..me).map(|k| a[k * n + i] * y_eq[k]).sum::<f64>();
        g += (0..mi).map(|k| c[k * n + i] * y_ineq[k]).sum::<f64>();
        g += y_bounds[i];
        q[i] = -g;
    }
    Planted {
        owned: Owned {
            n,
            p,
            q,
            a,
            b,
            c,
            l,
            u,
            lb,
            ub,
        },
        x,
        y_eq,
        y_ineq,
        y_bounds,
    }
}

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
