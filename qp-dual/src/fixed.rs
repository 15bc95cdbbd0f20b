//! The const-generic front-end: problem and workspace as arrays, no heap at all.

use crate::active_set::solve_with;
use crate::problem::Problem;
use crate::status::{InputError, Settings, Solution, SolveError, WarmStart};
use crate::workspace::{Fixed, Workspace};

/// A QP with `N` variables, `ME` equality rows and `MI` two-sided inequality rows, stored in
/// arrays (rows of matrices are inner arrays). Bounds are on every variable; leave a side at
/// `±inf` (the default) for none.
#[derive(Clone, Debug)]
pub struct FixedProblem<const N: usize, const ME: usize, const MI: usize> {
    /// Hessian, symmetric positive (semi)definite; rows are the inner arrays.
    pub p: [[f64; N]; N],
    /// Linear cost.
    pub q: [f64; N],
    /// Equality rows: `A x = b`.
    pub a: [[f64; N]; ME],
    /// Equality right-hand sides.
    pub b: [f64; ME],
    /// Inequality rows: `l <= C x <= u`.
    pub c: [[f64; N]; MI],
    /// Lower sides of the inequality rows (`-inf`: none).
    pub l: [f64; MI],
    /// Upper sides of the inequality rows (`+inf`: none).
    pub u: [f64; MI],
    /// Lower bounds on `x` (`-inf`: none).
    pub lb: [f64; N],
    /// Upper bounds on `x` (`+inf`: none).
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
        view.check_dimensions(N, ME, MI)?;
        let mut qp = Self::default();
        qp.p.as_flattened_mut().copy_from_slice(view.p);
        qp.q.copy_from_slice(view.q);
        qp.a.as_flattened_mut().copy_from_slice(view.a);
        qp.b.copy_from_slice(view.b);
        qp.c.as_flattened_mut().copy_from_slice(view.c);
        qp.l.copy_from_slice(view.l);
        qp.u.copy_from_slice(view.u);
        if view.has_bounds() {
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
/// use qp_dual::{FixedProblem, FixedSolver, Status};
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
/// assert_eq!(sol.status, Status::Optimal);
/// assert!((sol.x[0] - 0.0).abs() < 1e-12 && (sol.x[1] - 1.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct FixedSolver<const N: usize, const ME: usize, const MI: usize> {
    /// The settings every solve uses.
    pub settings: Settings,
    workspace: Workspace<Fixed<N, ME, MI>>,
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
            workspace: Workspace::new(N, ME, MI),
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
        solve_with(
            &mut self.workspace,
            &problem.as_problem(),
            &self.settings,
            warm,
        )
    }

    /// The last solve's answer, labelled by its [`Solution::status`]: after
    /// [`SolveError::Infeasible`] the multipliers hold the certificate, after
    /// [`SolveError::Unbounded`] `x` holds the direction, after an iteration cap `x` is the
    /// last iterate.
    pub fn solution(&self) -> Solution<'_> {
        self.workspace.solution()
    }
}
