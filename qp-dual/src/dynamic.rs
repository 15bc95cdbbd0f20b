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
