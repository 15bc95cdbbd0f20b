//! The const-generic front-end: problem and workspace as arrays, no heap at all.

use crate::active_set::{solve_with, State, Storage, Work};
use crate::linalg::Const;
use crate::problem::Problem;
use crate::status::{
    Constraint, Field, InputError, InputErrorKind, Settings, Solution, SolveError, WarmStart,
};

/// A QP with `N` variables, `ME` equality rows and `MI` two-sided inequality rows, stored in
/// arrays (rows of matrices are inner arrays). Bounds are on every variable; leave a side at
/// `±inf` (the default) for none.
#[derive(Clone, Debug)]
pub struct FixedProblem<const N: usize, const ME: usize, const MI: usize> {
    pub p: [[f64; N]; N],
    pub q: [f64; N],
    pub a: [[f64; N]; ME],
    pub b: [f64; ME],
    pub c: [[f64; N]; MI],
    pub l: [f64; MI],
    pub u: [f64; MI],
    pub lb: [f64; N],
    pub ub: [f64; N],
}

impl<const N: usize, const ME: usize, const MI: usize> Default for FixedProblem<N, ME, MI> {
    /// All zeros, with every inequality side and bound at infinity (absent).
    fn default() -> Self {
        FixedProblem {
            p: [[0.0; N]; N],
            q: [0.0; N],
            a: [[0.0; N]; ME],
            b: [0.0; ME],
            c: [[0.0; N]; MI],
            l: [f64::NEG_INFINITY; MI],
            u: [f64::INFINITY; MI],
            lb: [f64::NEG_INFINITY; N],
            ub: [f64::INFINITY; N],
        }
    }
}

impl<const N: usize, const ME: usize, const MI: usize> FixedProblem<N, ME, MI> {
    /// Copies a slice view whose dimensions are exactly `N`, `ME`, `MI` (empty `lb`/`ub`
    /// mean no bounds); a wrong length is an [`InputError`] naming the array.
    ///
    /// ```
    /// use qp_dual::{FixedProblem, Problem};
    /// let view = Problem { n: 1, p: &[2.0], q: &[-2.0], lb: &[0.0], ub: &[0.5], ..Problem::EMPTY };
    /// let qp = FixedProblem::<1, 0, 0>::from_problem(&view).unwrap();
    /// assert_eq!(qp.ub, [0.5]);
    /// assert!(FixedProblem::<2, 0, 0>::from_problem(&view).is_err());
    /// ```
    pub fn from_problem(view: &Problem) -> Result<Self, InputError> {
        let len = |field, got: usize, expected: usize| {
            if got == expected {
                Ok(())
            } else {
                Err(InputError {
                    field,
                    index: 0,
                    kind: InputErrorKind::WrongLength { expected, got },
                })
            }
        };
        len(Field::Q, view.n, N)?;
        len(Field::P, view.p.len(), N * N)?;
        len(Field::Q, view.q.len(), N)?;
        len(Field::A, view.a.len(), ME * N)?;
        len(Field::B, view.b.len(), ME)?;
        len(Field::C, view.c.len(), MI * N)?;
        len(Field::L, view.l.len(), MI)?;
        len(Field::U, view.u.len(), MI)?;
        let mut qp = Self::default();
        qp.p.as_flattened_mut().copy_from_slice(view.p);
        qp.q.copy_from_slice(view.q);
        qp.a.as_flattened_mut().copy_from_slice(view.a);
        qp.b.copy_from_slice(view.b);
        qp.c.as_flattened_mut().copy_from_slice(view.c);
        qp.l.copy_from_slice(view.l);
        qp.u.copy_from_slice(view.u);
        if !(view.lb.is_empty() && view.ub.is_empty()) {
            len(Field::Lb, view.lb.len(), N)?;
            len(Field::Ub, view.ub.len(), N)?;
            qp.lb.copy_from_slice(view.lb);
            qp.ub.copy_from_slice(view.ub);
        }
        Ok(qp)
    }

    /// The same data as the slice view the algorithm reads.
    pub fn as_problem(&self) -> Problem<'_> {
        Problem {
            n: N,
            p: self.p.as_flattened(),
            q: &self.q,
            a: self.a.as_flattened(),
            b: &self.b,
            c: self.c.as_flattened(),
            l: &self.l,
            u: &self.u,
            lb: &self.lb,
            ub: &self.ub,
        }
    }
}

/// The fixed-size solver: every buffer an array sized by the const generics, so a solve
/// touches no heap. Reuse one solver across solves (it keeps the factorization of `P` and
/// the last active set for warm starts).
///
/// ```
/// use qp_dual::{FixedProblem, FixedSolver};
/// // minimize (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0 + x1 = 1,  x0 - x1 <= 0
/// let mut qp = FixedProblem::<2, 1, 1>::default();
/// qp.p = [[2.0, 0.0], [0.0, 2.0]];
/// qp.q = [-2.0, -4.0];
/// qp.a = [[1.0, 1.0]];
/// qp.b = [1.0];
/// qp.c = [[1.0, -1.0]];
/// qp.u = [0.0];
/// let mut solver = FixedSolver::<2, 1, 1>::new();
/// let sol = solver.solve(&qp).unwrap();
/// assert!((sol.x[0] - 0.0).abs() < 1e-12 && (sol.x[1] - 1.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct FixedSolver<const N: usize, const ME: usize, const MI: usize> {
    pub settings: Settings,
    chol: [[f64; N]; N],
    j: [[f64; N]; N],
    r: [[f64; N]; N],
    x: [f64; N],
    d: [f64; N],
    rv: [f64; N],
    u: [f64; N],
    active: [Constraint; N],
    prev_active: [Constraint; N],
    eq_flags: [u8; ME],
    ineq_flags: [u8; MI],
    bound_flags: [u8; N],
    eq_norm: [f64; ME],
    ineq_norm: [f64; MI],
    y_eq: [f64; ME],
    y_ineq: [f64; MI],
    y_bounds: [f64; N],
    q_shift: [f64; N],
    x_prev: [f64; N],
    tau: [f64; N],
    state: State,
}

impl<const N: usize, const ME: usize, const MI: usize> Default for FixedSolver<N, ME, MI> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const ME: usize, const MI: usize> FixedSolver<N, ME, MI> {
    /// A solver with default settings.
    pub fn new() -> Self {
        FixedSolver {
            settings: Settings::default(),
            chol: [[0.0; N]; N],
            j: [[0.0; N]; N],
            r: [[0.0; N]; N],
            x: [0.0; N],
            d: [0.0; N],
            rv: [0.0; N],
            u: [0.0; N],
            active: [Constraint::Equality(0); N],
            prev_active: [Constraint::Equality(0); N],
            eq_flags: [0; ME],
            ineq_flags: [0; MI],
            bound_flags: [0; N],
            eq_norm: [0.0; ME],
            ineq_norm: [0.0; MI],
            y_eq: [0.0; ME],
            y_ineq: [0.0; MI],
            y_bounds: [0.0; N],
            q_shift: [0.0; N],
            x_prev: [0.0; N],
            tau: [0.0; N],
            state: State::default(),
        }
    }

    /// A cold solve: factor `P`, start from the equalities alone.
    pub fn solve(&mut self, problem: &FixedProblem<N, ME, MI>) -> Result<Solution<'_>, SolveError> {
        self.solve_warm(problem, &WarmStart::default())
    }

    /// A solve that reuses what `warm` allows (the factorization of `P`, an active set).
    /// It returns the answer of a cold start.
    pub fn solve_warm(
        &mut self,
        problem: &FixedProblem<N, ME, MI>,
        warm: &WarmStart,
    ) -> Result<Solution<'_>, SolveError> {
        let settings = self.settings;
        solve_with(self, &problem.as_problem(), &settings, warm)
    }

    /// The last solve's answer; after [`SolveError::Infeasible`] the multipliers hold the
    /// certificate, after [`SolveError::MaxIterations`] `x` is the last iterate.
    pub fn solution(&self) -> Solution<'_> {
        Storage::solution(self)
    }
}

impl<const N: usize, const ME: usize, const MI: usize> Storage for FixedSolver<N, ME, MI> {
    type Dim = Const<N>;

    fn work(&mut self, n: usize) -> Work<'_, Const<N>> {
        debug_assert_eq!(n, N);
        Work {
            dim: Const::<N>,
            chol: self.chol.as_flattened_mut(),
            j: self.j.as_flattened_mut(),
            r: self.r.as_flattened_mut(),
            x: &mut self.x,
            d: &mut self.d,
            rv: &mut self.rv,
            u: &mut self.u,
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
        Solution {
            x: &self.x,
            y_eq: &self.y_eq,
            y_ineq: &self.y_ineq,
            y_bounds: &self.y_bounds,
            active_set: &self.active[..self.state.n_active],
            objective: self.state.objective,
            iterations: self.state.iterations,
        }
    }
}
