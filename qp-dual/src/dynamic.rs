//! The runtime-sized front-end: one workspace allocated up front for maximum dimensions,
//! reused across solves without further allocation (`alloc` feature).

extern crate alloc;
use alloc::vec;
use alloc::vec::Vec;

use crate::active_set::{solve_with, State, Storage, Work};
use crate::linalg::Runtime;
use crate::problem::Problem;
use crate::status::{
    Constraint, Field, InputError, InputErrorKind, Settings, Solution, SolveError, WarmStart,
};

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
#[derive(Clone, Debug)]
pub struct DynSolver {
    pub settings: Settings,
    max: (usize, usize, usize),
    chol: Vec<f64>,
    j: Vec<f64>,
    r: Vec<f64>,
    x: Vec<f64>,
    d: Vec<f64>,
    rv: Vec<f64>,
    u: Vec<f64>,
    active: Vec<Constraint>,
    prev_active: Vec<Constraint>,
    eq_flags: Vec<u8>,
    ineq_flags: Vec<u8>,
    bound_flags: Vec<u8>,
    eq_norm: Vec<f64>,
    ineq_norm: Vec<f64>,
    y_eq: Vec<f64>,
    y_ineq: Vec<f64>,
    y_bounds: Vec<f64>,
    q_shift: Vec<f64>,
    x_prev: Vec<f64>,
    tau: Vec<f64>,
    state: State,
}

impl DynSolver {
    /// A workspace for problems up to the given sizes, with default settings.
    pub fn new(max_n: usize, max_me: usize, max_mi: usize) -> Self {
        let (n, me, mi) = (max_n, max_me, max_mi);
        DynSolver {
            settings: Settings::default(),
            max: (n, me, mi),
            chol: vec![0.0; n * n],
            j: vec![0.0; n * n],
            r: vec![0.0; n * n],
            x: vec![0.0; n],
            d: vec![0.0; n],
            rv: vec![0.0; n],
            u: vec![0.0; n],
            active: vec![Constraint::Equality(0); n],
            prev_active: vec![Constraint::Equality(0); n],
            eq_flags: vec![0; me],
            ineq_flags: vec![0; mi],
            bound_flags: vec![0; n],
            eq_norm: vec![0.0; me],
            ineq_norm: vec![0.0; mi],
            y_eq: vec![0.0; me],
            y_ineq: vec![0.0; mi],
            y_bounds: vec![0.0; n],
            q_shift: vec![0.0; n],
            x_prev: vec![0.0; n],
            tau: vec![0.0; n],
            state: State::default(),
        }
    }

    /// The maximum `(n, me, mi)` this workspace was made for.
    pub fn capacity(&self) -> (usize, usize, usize) {
        self.max
    }

    /// A cold solve: factor `P`, start from the equalities alone.
    pub fn solve(&mut self, problem: &Problem) -> Result<Solution<'_>, SolveError> {
        self.solve_warm(problem, &WarmStart::default())
    }

    /// A solve that reuses what `warm` allows (the factorization of `P`, an active set).
    /// It returns the answer of a cold start.
    pub fn solve_warm(
        &mut self,
        problem: &Problem,
        warm: &WarmStart,
    ) -> Result<Solution<'_>, SolveError> {
        self.check_capacity(problem)?;
        let settings = self.settings;
        solve_with(self, problem, &settings, warm)
    }

    /// The last solve's answer; after [`SolveError::Infeasible`] the multipliers hold the
    /// certificate, after [`SolveError::MaxIterations`] `x` is the last iterate.
    pub fn solution(&self) -> Solution<'_> {
        Storage::solution(self)
    }

    fn check_capacity(&self, problem: &Problem) -> Result<(), InputError> {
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

impl Storage for DynSolver {
    type Dim = Runtime;

    fn work(&mut self, n: usize) -> Work<'_, Runtime> {
        Work {
            dim: Runtime(n),
            chol: &mut self.chol,
            j: &mut self.j,
            r: &mut self.r,
            x: &mut self.x[..n],
            d: &mut self.d[..n],
            rv: &mut self.rv[..n],
            u: &mut self.u[..n],
            active: &mut self.active,
            prev_active: &mut self.prev_active,
            eq_flags: &mut self.eq_flags,
            ineq_flags: &mut self.ineq_flags,
            bound_flags: &mut self.bound_flags,
            eq_norm: &mut self.eq_norm,
            ineq_norm: &mut self.ineq_norm,
            y_eq: &mut self.y_eq,
            y_ineq: &mut self.y_ineq,
            y_bounds: &mut self.y_bounds,
            q_shift: &mut self.q_shift,
            x_prev: &mut self.x_prev,
            tau: &mut self.tau,
            state: &mut self.state,
        }
    }

    fn solution(&self) -> Solution<'_> {
        let (n, me, mi) = self.state.dims;
        Solution {
            x: &self.x[..n],
            y_eq: &self.y_eq[..me],
            y_ineq: &self.y_ineq[..mi],
            y_bounds: &self.y_bounds[..n],
            active_set: &self.active[..self.state.n_active],
            objective: self.state.objective,
            iterations: self.state.iterations,
        }
    }
}
