//! The const-generic front-end: problem and workspace as arrays, no heap at all.

use crate::active_set::solve_with;
use crate::problem::Problem;
use crate::scalar::Real;
use crate::status::{InputError, Settings, Solution, SolveError, WarmStart};
use crate::workspace::{Fixed, Workspace};

/// A QP with `N` variables, `ME` equality rows and `MI` two-sided inequality rows, stored in
/// arrays (rows of matrices are inner arrays), in scalar `T` (`f64` or `f32`). Bounds are on
/// every variable; leave a side at `±inf` (the default) for none.
#[derive(Clone, Debug)]
pub struct FixedProblem<const N: usize, const ME: usize, const MI: usize, T = f64> {
    /// Hessian, symmetric positive (semi)definite; rows are the inner arrays.
    pub p: [[T; N]; N],
    /// Linear cost.
    pub q: [T; N],
    /// Equality rows: `A x = b`.
    pub a: [[T; N]; ME],
    /// Equality right-hand sides.
    pub b: [T; ME],
    /// Inequality rows: `l <= C x <= u`.
    pub c: [[T; N]; MI],
    /// Lower sides of the inequality rows (`-inf`: none).
    pub l: [T; MI],
    /// Upper sides of the inequality rows (`+inf`: none).
    pub u: [T; MI],
    /// Lower bounds on `x` (`-inf`: none).
    pub lb: [T; N],
    /// Upper bounds on `x` (`+inf`: none).
    pub ub: [T; N],
}

impl<const N: usize, const ME: usize, const MI: usize, T: Real> Default
    for FixedProblem<N, ME, MI, T>
{
    /// All zeros, with every inequality side and bound at infinity (absent).
    fn default() -> Self {
        let zero = T::ZERO;
        FixedProblem {
            p: [[zero; N]; N],
            q: [zero; N],
            a: [[zero; N]; ME],
            b: [zero; ME],
            c: [[zero; N]; MI],
            l: [T::NEG_INFINITY; MI],
            u: [T::INFINITY; MI],
            lb: [T::NEG_INFINITY; N],
            ub: [T::INFINITY; N],
        }
    }
}

impl<const N: usize, const ME: usize, const MI: usize, T: Real> FixedProblem<N, ME, MI, T> {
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
    pub fn from_problem(view: &Problem<T>) -> Result<Self, InputError> {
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
    pub fn as_problem(&self) -> Problem<'_, T> {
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
///
/// `FixedSolver<N, ME, MI, f32>` solves `FixedProblem<N, ME, MI, f32>` in single precision,
/// with [`Settings`] scaled to it.
#[derive(Clone, Debug)]
pub struct FixedSolver<const N: usize, const ME: usize, const MI: usize, T: Real = f64> {
    /// The settings every solve uses.
    pub settings: Settings<T>,
    workspace: Workspace<T, Fixed<N, ME, MI>>,
}

impl<const N: usize, const ME: usize, const MI: usize, T: Real> Default
    for FixedSolver<N, ME, MI, T>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const ME: usize, const MI: usize, T: Real> FixedSolver<N, ME, MI, T> {
    /// A solver with default settings.
    pub fn new() -> Self {
        FixedSolver {
            settings: Settings::default(),
            workspace: Workspace::new(N, ME, MI),
        }
    }

    /// A cold solve: factor `P`, start from the equalities alone.
    pub fn solve(
        &mut self,
        problem: &FixedProblem<N, ME, MI, T>,
    ) -> Result<Solution<'_, T>, SolveError> {
        self.solve_warm(problem, &WarmStart::default())
    }

    /// A solve that reuses what `warm` allows (the factorization of `P`, an active set).
    /// It returns the answer of a cold start.
    pub fn solve_warm(
        &mut self,
        problem: &FixedProblem<N, ME, MI, T>,
        warm: &WarmStart,
    ) -> Result<Solution<'_, T>, SolveError> {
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
    pub fn solution(&self) -> Solution<'_, T> {
        self.workspace.solution()
    }
}
