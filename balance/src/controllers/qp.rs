//! The QP controllers' shared solve stage: the problem's storage, the solver, and a copy of
//! the last answer.
//!
//! The storage is qp-dual's const-generic `FixedProblem` / `FixedSolver` when the sizes are
//! those of the paper's robot (a fixed list), and a runtime-sized problem with a
//! `DynSolver` otherwise; both are allocated once, when the controller is built, and the
//! controllers write their problem through the same row-major slices either way.

// `..Problem::EMPTY` in every view: qp-dual's `Problem` may gain fields.
#![allow(clippy::needless_update)]

use super::ControlError;
use qp_dual::{DynSolver, FixedProblem, FixedSolver, Problem, Solution, SolveError};

/// The problem's arrays, row-major, for a formulation to write.
pub(crate) struct QpData<'a> {
    pub n: usize,
    pub p: &'a mut [f64],
    pub q: &'a mut [f64],
    pub a: &'a mut [f64],
    pub b: &'a mut [f64],
    pub c: &'a mut [f64],
    pub l: &'a mut [f64],
    pub u: &'a mut [f64],
    pub lb: &'a mut [f64],
    pub ub: &'a mut [f64],
}

trait Backend: Send + Sync {
    fn data(&mut self) -> QpData<'_>;
    fn problem(&self, bounds: bool) -> Problem<'_>;
    fn solve(&mut self, bounds: bool) -> Result<Solution<'_>, SolveError>;
}

struct Fixed<const N: usize, const ME: usize, const MI: usize> {
    qp: FixedProblem<N, ME, MI>,
    solver: FixedSolver<N, ME, MI>,
}

impl<const N: usize, const ME: usize, const MI: usize> Backend for Fixed<N, ME, MI> {
    fn data(&mut self) -> QpData<'_> {
        let qp = &mut self.qp;
        QpData {
            n: N,
            p: qp.p.as_flattened_mut(),
            q: &mut qp.q,
            a: qp.a.as_flattened_mut(),
            b: &mut qp.b,
            c: qp.c.as_flattened_mut(),
            l: &mut qp.l,
            u: &mut qp.u,
            lb: &mut qp.lb,
            ub: &mut qp.ub,
        }
    }
    fn problem(&self, bounds: bool) -> Problem<'_> {
        let qp = &self.qp;
        Problem {
            n: N,
            p: qp.p.as_flattened(),
            q: &qp.q,
            a: qp.a.as_flattened(),
            b: &qp.b,
            c: qp.c.as_flattened(),
            l: &qp.l,
            u: &qp.u,
            lb: if bounds { &qp.lb } else { &[] },
            ub: if bounds { &qp.ub } else { &[] },
            ..Problem::EMPTY
        }
    }
    fn solve(&mut self, _bounds: bool) -> Result<Solution<'_>, SolveError> {
        self.solver.solve(&self.qp)
    }
}

struct Dyn {
    n: usize,
    p: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    l: Vec<f64>,
    u: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    solver: DynSolver,
}

impl Dyn {
    fn new(n: usize, me: usize, mi: usize) -> Self {
        Dyn {
            n,
            p: vec![0.0; n * n],
            q: vec![0.0; n],
            a: vec![0.0; me * n],
            b: vec![0.0; me],
            c: vec![0.0; mi * n],
            l: vec![f64::NEG_INFINITY; mi],
            u: vec![f64::INFINITY; mi],
            lb: vec![f64::NEG_INFINITY; n],
            ub: vec![f64::INFINITY; n],
            solver: DynSolver::new(n, me, mi),
        }
    }
}

impl Backend for Dyn {
    fn data(&mut self) -> QpData<'_> {
        QpData {
            n: self.n,
            p: &mut self.p,
            q: &mut self.q,
            a: &mut self.a,
            b: &mut self.b,
            c: &mut self.c,
            l: &mut self.l,
            u: &mut self.u,
            lb: &mut self.lb,
            ub: &mut self.ub,
        }
    }
    fn problem(&self, bounds: bool) -> Problem<'_> {
        Problem {
            n: self.n,
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            c: &self.c,
            l: &self.l,
            u: &self.u,
            lb: if bounds { &self.lb } else { &[] },
            ub: if bounds { &self.ub } else { &[] },
            ..Problem::EMPTY
        }
    }
    fn solve(&mut self, bounds: bool) -> Result<Solution<'_>, SolveError> {
        let problem = Problem {
            n: self.n,
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            c: &self.c,
            l: &self.l,
            u: &self.u,
            lb: if bounds { &self.lb } else { &[] },
            ub: if bounds { &self.ub } else { &[] },
            ..Problem::EMPTY
        };
        self.solver.solve(&problem)
    }
}

/// The const-generic storage for the listed sizes (those of the paper's robot in both
/// formulations), the runtime-sized one for any other.
macro_rules! backend {
    ($n:expr, $me:expr, $mi:expr; $(($N:literal, $ME:literal, $MI:literal)),* $(,)?) => {
        match ($n, $me, $mi) {
            $(($N, $ME, $MI) => (
                Box::new(Fixed::<$N, $ME, $MI> {
                    qp: FixedProblem::default(),
                    solver: FixedSolver::new(),
                }) as Box<dyn Backend>,
                true,
            ),)*
            (n, me, mi) => (Box::new(Dyn::new(n, me, mi)) as Box<dyn Backend>, false),
        }
    };
}

/// One QP of a controller: its storage and solver, and the last answer (solution and
/// multipliers, in qp-dual's sign convention) copied out.
pub struct QpStage {
    name: &'static str,
    backend: Box<dyn Backend>,
    fixed: bool,
    bounds: bool,
    dims: (usize, usize, usize),
    x: Vec<f64>,
    y_eq: Vec<f64>,
    y_ineq: Vec<f64>,
    y_bounds: Vec<f64>,
    objective: f64,
    iterations: usize,
}

impl core::fmt::Debug for QpStage {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("QpStage")
            .field("name", &self.name)
            .field("dims", &self.dims)
            .field("fixed", &self.fixed)
            .field("iterations", &self.iterations)
            .finish()
    }
}

impl QpStage {
    /// A stage for `n` variables, `me` equality rows, `mi` inequality rows (with bounds on
    /// the variables when `bounds`).
    pub(crate) fn new(name: &'static str, n: usize, me: usize, mi: usize, bounds: bool) -> Self {
        let (backend, fixed) = backend!(n, me, mi;
            (12, 6, 8), (12, 6, 32), (6, 0, 8), (6, 0, 9), (6, 0, 32), (6, 0, 33),
            (26, 18, 0), (14, 6, 0), (38, 24, 8), (38, 24, 32),
            (46, 38, 0), (58, 38, 8), (58, 38, 32));
        QpStage {
            name,
            backend,
            fixed,
            bounds,
            dims: (n, me, mi),
            x: vec![0.0; n],
            y_eq: vec![0.0; me],
            y_ineq: vec![0.0; mi],
            y_bounds: vec![0.0; if bounds { n } else { 0 }],
            objective: 0.0,
            iterations: 0,
        }
    }

    /// The arrays to write the problem into.
    pub(crate) fn data(&mut self) -> QpData<'_> {
        self.backend.data()
    }

    /// Solves the problem as written; the answer is then in [`QpStage::x`] and the
    /// multipliers.
    pub(crate) fn solve(&mut self) -> Result<(), ControlError> {
        let sol = self
            .backend
            .solve(self.bounds)
            .map_err(|error| ControlError::Solve {
                stage: self.name,
                error,
            })?;
        let copy = |dst: &mut [f64], src: &[f64]| {
            let k = dst.len().min(src.len());
            dst[..k].copy_from_slice(&src[..k]);
        };
        copy(&mut self.x, sol.x);
        copy(&mut self.y_eq, sol.y_eq);
        copy(&mut self.y_ineq, sol.y_ineq);
        copy(&mut self.y_bounds, sol.y_bounds);
        self.objective = sol.objective;
        self.iterations = sol.iterations;
        Ok(())
    }

    /// The controller stage's name (`"FO-QP"`, `"MO-QP"`, `"non-sequential QP"`,
    /// `"JSID QP"`, `"CD QP"`).
    pub fn name(&self) -> &'static str {
        self.name
    }
    /// Variables, equality rows, inequality rows.
    pub fn dims(&self) -> (usize, usize, usize) {
        self.dims
    }
    /// Whether the problem is held in qp-dual's const-generic `FixedSolver`.
    pub fn is_fixed_size(&self) -> bool {
        self.fixed
    }
    /// The last problem, as qp-dual's slice view.
    pub fn problem(&self) -> Problem<'_> {
        self.backend.problem(self.bounds)
    }
    /// The last solution.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// The last equality multipliers.
    pub fn y_eq(&self) -> &[f64] {
        &self.y_eq
    }
    /// The last inequality multipliers.
    pub fn y_ineq(&self) -> &[f64] {
        &self.y_ineq
    }
    /// The last bound multipliers (empty without bounds).
    pub fn y_bounds(&self) -> &[f64] {
        &self.y_bounds
    }
    /// The last objective value.
    pub fn objective(&self) -> f64 {
        self.objective
    }
    /// Active-set changes of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }
    /// Solves the last problem again with a fresh runtime-sized solver and returns the JSON
    /// of `qp_dual::json` (problem and solution), for dumps.
    pub fn to_json(&self, name: &str) -> serde_json::Value {
        let problem = self.problem();
        let (n, me, mi) = self.dims;
        let mut solver = DynSolver::new(n, me, mi);
        match solver.solve(&problem) {
            Ok(sol) => {
                qp_dual::json::problem_with_solution_to_json(&problem, Some(name), None, &sol)
            }
            Err(_) => qp_dual::json::problem_to_json(&problem, Some(name)),
        }
    }
}
