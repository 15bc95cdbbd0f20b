//! The runtime-sized front-end: one workspace allocated up front for maximum dimensions,
//! reused across solves without further allocation (`alloc` feature).

use crate::active_set::solve_with;
use crate::problem::Problem;
use crate::scalar::Real;
use crate::status::{
    Field, InputError, InputErrorKind, Settings, Solution, SolveError, Status, WarmStart,
};
use crate::workspace::{Heap, Workspace};

/// A solver for problems of up to `max_n` variables, `max_me` equalities and `max_mi`
/// inequality rows. All memory is allocated by [`DynSolver::new`]; solves allocate nothing.
///
/// ```
/// use qp_dual::{DynSolver, Problem};
/// // minimize x0^2 + x1^2 - 2 x0 - 5 x1  s.t.  x0 + x1 <= 1,  0 <= x <= 10
/// let (p, q) = ([2.0, 0.0, 0.0, 2.0], [-2.0, -5.0]);
/// let problem = Problem {
///     n: 2, p: &p, q: &q,
///     c: &[1.0, 1.0], l: &[f64::NEG_INFINITY], u: &[1.0],
///     lb: &[0.0, 0.0], ub: &[10.0, 10.0],
///     ..Problem::EMPTY
/// };
/// let mut solver = DynSolver::new(2, 0, 1);
/// let sol = solver.solve(&problem).unwrap();
/// assert!((sol.x[0] - 0.0).abs() < 1e-12 && (sol.x[1] - 1.0).abs() < 1e-12);
/// assert!(sol.y_ineq[0] > 0.0); // the upper side is active
/// ```
///
/// `DynSolver<f32>` solves `Problem<f32>` in single precision, with [`Settings`] scaled to it.
#[derive(Clone, Debug)]
pub struct DynSolver<T: Real = f64> {
    /// The settings every solve uses.
    pub settings: Settings<T>,
    max: (usize, usize, usize),
    workspace: Workspace<T, Heap>,
}

impl DynSolver<f64> {
    /// A workspace for problems up to the given sizes, with default settings (`f64`; see
    /// [`DynSolver::with_capacity`] for `f32`).
    pub fn new(max_n: usize, max_me: usize, max_mi: usize) -> Self {
        Self::with_capacity(max_n, max_me, max_mi)
    }
}

impl<T: Real> DynSolver<T> {
    /// A workspace for problems up to the given sizes, with default settings, in any
    /// scalar: `DynSolver::<f32>::with_capacity(n, me, mi)`.
    pub fn with_capacity(max_n: usize, max_me: usize, max_mi: usize) -> Self {
        DynSolver {
            settings: Settings::default(),
            max: (max_n, max_me, max_mi),
            workspace: Workspace::new(max_n, max_me, max_mi),
        }
    }

    /// The maximum `(n, me, mi)` this workspace was made for.
    pub fn capacity(&self) -> (usize, usize, usize) {
        self.max
    }

    /// A cold solve: factor `P`, start from the equalities alone.
    pub fn solve(&mut self, problem: &Problem<T>) -> Result<Solution<'_, T>, SolveError> {
        self.solve_warm(problem, &WarmStart::default())
    }

    /// A solve that reuses what `warm` allows (the factorization of `P`, an active set).
    /// It returns the answer of a cold start.
    pub fn solve_warm(
        &mut self,
        problem: &Problem<T>,
        warm: &WarmStart,
    ) -> Result<Solution<'_, T>, SolveError> {
        if let Err(e) = self.check_capacity(problem) {
            self.workspace.state.status = Status::InvalidInput;
            return Err(e.into());
        }
        solve_with(&mut self.workspace, problem, &self.settings, warm)
    }

    /// The last solve's answer, labelled by its [`Solution::status`]: after
    /// [`SolveError::Infeasible`] the multipliers hold the certificate, after
    /// [`SolveError::Unbounded`] `x` holds the direction, after an iteration cap `x` is the
    /// last iterate.
    pub fn solution(&self) -> Solution<'_, T> {
        self.workspace.solution()
    }

    fn check_capacity(&self, problem: &Problem<T>) -> Result<(), InputError> {
        let (n, me, mi) = self.max;
        let too_large = |field, expected, got| {
            Err(InputError {
                field,
                index: 0,
                kind: InputErrorKind::TooLarge { expected, got },
            })
        };
        if problem.n > n {
            return too_large(Field::Q, n, problem.n);
        }
        if problem.me() > me {
            return too_large(Field::B, me, problem.me());
        }
        if problem.mi() > mi {
            return too_large(Field::L, mi, problem.mi());
        }
        Ok(())
    }
}

// The two ways of the solve (`Settings::normal_equations`: the normal equations and the
// range space, or the QR and `J`): which one a solve took is read from the workspace's
// state, so these tests live beside the solver.
#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::status::{Constraint, InitialActiveSet};
    use std::vec::Vec;

    struct Lcg(u64);

    impl Lcg {
        /// Uniform in [-1, 1).
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }

        fn vec(&mut self, len: usize) -> Vec<f64> {
            (0..len).map(|_| self.next()).collect()
        }
    }

    /// A strictly convex `P` (diagonally dominant), `q`, and `me` rows kept well apart.
    fn data(rng: &mut Lcg, n: usize, me: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut p = std::vec![0.0; n * n];
        for i in 0..n {
            for j in 0..i {
                let v = 0.3 * rng.next();
                p[i * n + j] = v;
                p[j * n + i] = v;
            }
            p[i * n + i] = n as f64;
        }
        let mut a = rng.vec(me * n);
        for c in 0..me {
            a[c * n + c] += 3.0;
        }
        (p, rng.vec(n), a, rng.vec(me))
    }

    /// `|P x + q + A'y_eq + C'y_ineq + y_bounds|_inf`.
    fn stationarity(prob: &Problem<f64>, sol: &Solution<f64>) -> f64 {
        let n = prob.n;
        (0..n)
            .map(|i| {
                let mut r = prob.q[i] + sol.y_bounds[i];
                r += (0..n).map(|j| prob.p[i * n + j] * sol.x[j]).sum::<f64>();
                r += (0..prob.me())
                    .map(|k| prob.a[k * n + i] * sol.y_eq[k])
                    .sum::<f64>();
                r += (0..prob.mi())
                    .map(|k| prob.c[k * n + i] * sol.y_ineq[k])
                    .sum::<f64>();
                r.abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn equalities_alone_end_on_the_normal_equations() {
        let mut rng = Lcg(7);
        for n in 1..=40usize {
            for me in [1, n.div_ceil(2), n] {
                let (p, q, a, b) = data(&mut rng, n, me);
                let prob = Problem {
                    n,
                    p: &p,
                    q: &q,
                    a: &a,
                    b: &b,
                    ..Problem::EMPTY
                };
                let mut solver = DynSolver::new(n, me, 0);
                let sol = solver.solve(&prob).unwrap();
                assert_eq!(sol.iterations, me, "n {n} me {me}");
                assert!(stationarity(&prob, &sol) < 1e-9, "n {n} me {me}");
                for (k, &bk) in b.iter().enumerate() {
                    let ax: f64 = (0..n).map(|j| a[k * n + j] * sol.x[j]).sum();
                    assert!((ax - bk).abs() < 1e-10, "n {n} me {me}: row {k}");
                }
                assert!(solver.workspace.state.by_normal_equations, "n {n} me {me}");
            }
        }
    }

    #[test]
    fn violated_rows_go_to_the_qr_from_the_normal_equations_answer() {
        let mut rng = Lcg(11);
        let (n, me, mi) = (26, 18, 8);
        let (p, q, a, b) = data(&mut rng, n, me);
        let c = rng.vec(mi * n);
        // First every row far away (inactive), then every row's upper side just below its
        // value at the equalities' solution (violated).
        let (lo, far) = (std::vec![f64::NEG_INFINITY; mi], std::vec![1e6; mi]);
        let base = Problem {
            n,
            p: &p,
            q: &q,
            a: &a,
            b: &b,
            c: &c,
            l: &lo,
            u: &far,
            ..Problem::EMPTY
        };
        let mut solver = DynSolver::new(n, me, mi);
        let x_eq = solver.solve(&base).unwrap().x.to_vec();
        assert!(solver.workspace.state.by_normal_equations);
        let near: Vec<f64> = (0..mi)
            .map(|i| (0..n).map(|j| c[i * n + j] * x_eq[j]).sum::<f64>() - 0.1)
            .collect();
        let tight = Problem { u: &near, ..base };
        for prob in [base, tight] {
            let mut qr = DynSolver::new(n, me, mi);
            qr.settings.normal_equations = false;
            let want = qr.solve(&prob).unwrap();
            let (iterations, active_set, x) =
                (want.iterations, want.active_set.to_vec(), want.x.to_vec());
            assert!(!qr.workspace.state.by_normal_equations);
            let sol = solver.solve(&prob).unwrap();
            assert_eq!(sol.iterations, iterations);
            assert_eq!(sol.active_set, &active_set[..]);
            for (got, w) in sol.x.iter().zip(&x) {
                assert!((got - w).abs() < 1e-10, "{got} against {w}");
            }
            assert!(stationarity(&prob, &sol) < 1e-9);
            assert!(solver.workspace.state.by_normal_equations);
        }
        // Some inequality is active in the tight problem.
        assert!(solver.solution().active_set.len() > me);
        // A warm start that lists an inequality goes to the QR.
        let tight = Problem { u: &near, ..base };
        let given = [Constraint::IneqUpper(0)];
        let warm = WarmStart {
            active_set: InitialActiveSet::Given(&given),
            ..WarmStart::default()
        };
        solver.solve_warm(&tight, &warm).unwrap();
        assert!(!solver.workspace.state.by_normal_equations);
        // One that lists only the previous equalities and rows does too, after a solve that
        // left an inequality active; after the base problem, the equalities alone: normal.
        let previous = WarmStart {
            active_set: InitialActiveSet::Previous,
            ..WarmStart::default()
        };
        solver.solve_warm(&tight, &previous).unwrap();
        assert!(!solver.workspace.state.by_normal_equations);
        solver.solve(&base).unwrap();
        solver.solve_warm(&base, &previous).unwrap();
        assert!(solver.workspace.state.by_normal_equations);
    }

    /// `M x` for the row-major `m` with `n` columns.
    fn times(m: &[f64], n: usize, x: &[f64]) -> Vec<f64> {
        m.chunks_exact(n)
            .map(|row| row.iter().zip(x).map(|(r, x)| r * x).sum())
            .collect()
    }

    /// Sides of the rows of `c` and bounds tight around `x0` (some absent): feasible at
    /// `x0`, and many violated at the equalities' solution, so that the loop adds and drops.
    fn tight_sides(
        rng: &mut Lcg,
        c: &[f64],
        n: usize,
        x0: &[f64],
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let cx = times(c, n, x0);
        let l = cx.iter().map(|v| v - 0.025 * (1.0 + rng.next())).collect();
        let u = cx.iter().map(|v| v + 0.025 * (1.0 + rng.next())).collect();
        let lb = x0
            .iter()
            .map(|v| {
                if rng.next() > 0.0 {
                    v - 0.01
                } else {
                    f64::NEG_INFINITY
                }
            })
            .collect();
        let ub = x0
            .iter()
            .map(|v| {
                if rng.next() > 0.3 {
                    v + 0.005 * (1.0 + rng.next())
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        (l, u, lb, ub)
    }

    #[test]
    fn the_inequality_phase_runs_in_the_range_space_as_the_qr_does() {
        let mut rng = Lcg(23);
        let mut dropped = 0;
        for (n, me, mi) in [
            (12, 6, 10),
            (26, 18, 8),
            (38, 24, 8),
            (10, 2, 24),
            (16, 8, 16),
            // No equalities: the range space from the unconstrained minimiser.
            (12, 0, 10),
            (20, 0, 30),
        ] {
            for _ in 0..4 {
                let (p, q, a, _) = data(&mut rng, n, me);
                let c = rng.vec(mi * n);
                // The equalities hold at x0, a feasible point of the sides below.
                let x0 = rng.vec(n);
                let b = times(&a, n, &x0);
                let base = Problem {
                    n,
                    p: &p,
                    q: &q,
                    a: &a,
                    b: &b,
                    ..Problem::EMPTY
                };
                let mut solver = DynSolver::new(n, me, mi);
                let (l, u, lb, ub) = tight_sides(&mut rng, &c, n, &x0);
                let prob = Problem {
                    c: &c,
                    l: &l,
                    u: &u,
                    lb: &lb,
                    ub: &ub,
                    ..base
                };
                let mut qr = DynSolver::new(n, me, mi);
                qr.settings.normal_equations = false;
                let want = qr.solve(&prob).unwrap();
                let (iterations, active_set, x) =
                    (want.iterations, want.active_set.to_vec(), want.x.to_vec());
                solver.solve(&prob).unwrap();
                let at = std::format!("n {n} me {me} mi {mi}");
                assert!(solver.workspace.state.range_space, "{at}");
                assert!(solver.workspace.state.by_normal_equations, "{at}");
                let sol = solver.solution();
                assert_eq!(sol.iterations, iterations, "{at}");
                assert_eq!(sol.active_set, &active_set[..], "{at}");
                for (got, w) in sol.x.iter().zip(&x) {
                    assert!(
                        (got - w).abs() < 1e-9 * (1.0 + w.abs()),
                        "{at}: {got} against {w}"
                    );
                }
                assert!(stationarity(&prob, &sol) < 1e-9, "{at}");
                // Each add and each drop counts: the drops are what is left over.
                dropped += (sol.iterations - sol.active_set.len()) / 2;
            }
        }
        // The rank-one drop of R and of M's row was exercised.
        assert!(dropped > 0);
    }

    #[test]
    fn a_row_nearly_dependent_on_the_active_ones_starts_over_by_the_qr() {
        let mut rng = Lcg(31);
        let (n, me) = (12, 6);
        let (p, q, a, b) = data(&mut rng, n, me);
        let base = Problem {
            n,
            p: &p,
            q: &q,
            a: &a,
            b: &b,
            ..Problem::EMPTY
        };
        let mut solver = DynSolver::new(n, me, 1);
        let x_eq = solver.solve(&base).unwrap().x.to_vec();
        // The one inequality is equality row 0 tilted by 1e-6 (kept by the QR, above its
        // 1e-10; dependent for the range space), its upper side just below its value.
        let c: Vec<f64> = (0..n).map(|j| a[j] + 1e-6 * rng.next()).collect();
        let cx: f64 = (0..n).map(|j| c[j] * x_eq[j]).sum();
        let (l, u) = ([f64::NEG_INFINITY], [cx - 1e-8]);
        let prob = Problem {
            c: &c,
            l: &l,
            u: &u,
            ..base
        };
        let got = solver.solve(&prob).unwrap().x.to_vec();
        assert!(!solver.workspace.state.by_normal_equations);
        assert!(!solver.workspace.state.range_space);
        assert_eq!(solver.solution().active_set.len(), me + 1);
        solver.settings.normal_equations = false;
        let want = solver.solve(&prob).unwrap();
        assert_eq!(got, want.x);
    }

    #[test]
    fn a_nearly_dependent_row_goes_to_the_qr_bit_for_bit() {
        let mut rng = Lcg(5);
        let (n, me) = (12, 6);
        let (p, q, mut a, _) = data(&mut rng, n, me);
        // Row 5 is row 0 plus 1e-7 of noise: its part outside the others is 1e-7 of its
        // length, kept by the QR (above its 1e-10) but not by the normal equations.
        for j in 0..n {
            a[5 * n + j] = a[j] + 1e-7 * rng.next();
        }
        let x0 = rng.vec(n);
        let b = times(&a, n, &x0);
        let prob = Problem {
            n,
            p: &p,
            q: &q,
            a: &a,
            b: &b,
            ..Problem::EMPTY
        };
        let mut solver = DynSolver::new(n, me, 0);
        let got = solver.solve(&prob).unwrap().x.to_vec();
        assert!(!solver.workspace.state.by_normal_equations);
        solver.settings.normal_equations = false;
        let want = solver.solve(&prob).unwrap();
        assert_eq!(got, want.x);
        assert_eq!(want.active_set.len(), me);
    }
}
