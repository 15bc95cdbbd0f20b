//! An owned, runtime-sized QP (`alloc` feature): the same data as [`Problem`], kept in
//! row-major vectors.
//!
//! This is what the JSON reader ([`json`](crate::json), feature `cli`) and the faer
//! constructors (feature `faer`) produce; [`DenseProblem::as_problem`] gives the slice view
//! that [`DynSolver`] solves.

extern crate alloc;
use alloc::vec;
use alloc::vec::Vec;

use crate::dynamic::DynSolver;
use crate::problem::Problem;
use crate::scalar::Real;

/// A QP in owned row-major vectors (see [`Problem`] for the meaning and the lengths of each
/// array). Infinite sides of `l, u, lb, ub` are stored as `±inf`; `lb` and `ub` are either
/// both empty (no bounds) or both of length `n`.
///
/// ```
/// use qp_dual::DenseProblem;
/// // minimize 1/2 |x|^2 - x0 - x1  s.t.  x0 + x1 <= 1
/// let mut qp = DenseProblem::new(2);
/// qp.p = vec![1.0, 0.0, 0.0, 1.0];
/// qp.q = vec![-1.0, -1.0];
/// qp.push_inequality(&[1.0, 1.0], f64::NEG_INFINITY, 1.0);
/// let mut solver = qp.solver();
/// let sol = solver.solve(&qp.as_problem()).unwrap();
/// assert!((sol.x[0] - 0.5).abs() < 1e-12 && (sol.x[1] - 0.5).abs() < 1e-12);
/// ```
///
/// In single precision, `DenseProblem<f32>`; [`DenseProblem::cast`] converts between the two.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DenseProblem<T = f64> {
    /// Number of variables.
    pub n: usize,
    /// Hessian, `n * n`, row-major.
    pub p: Vec<T>,
    /// Linear cost, `n`.
    pub q: Vec<T>,
    /// Equality matrix, `me * n`, row-major.
    pub a: Vec<T>,
    /// Equality right-hand side, `me`.
    pub b: Vec<T>,
    /// Inequality matrix, `mi * n`, row-major.
    pub c: Vec<T>,
    /// Lower sides, `mi`.
    pub l: Vec<T>,
    /// Upper sides, `mi`.
    pub u: Vec<T>,
    /// Lower bounds: empty or `n`.
    pub lb: Vec<T>,
    /// Upper bounds: empty or `n`.
    pub ub: Vec<T>,
}

impl<T: Real> DenseProblem<T> {
    /// `n` variables, `P = 0`, `q = 0`, no rows and no bounds.
    pub fn new(n: usize) -> Self {
        DenseProblem {
            n,
            p: vec![T::ZERO; n * n],
            q: vec![T::ZERO; n],
            a: Vec::new(),
            b: Vec::new(),
            c: Vec::new(),
            l: Vec::new(),
            u: Vec::new(),
            lb: Vec::new(),
            ub: Vec::new(),
        }
    }

    /// A copy of a borrowed problem.
    pub fn from_problem(problem: &Problem<T>) -> Self {
        DenseProblem {
            n: problem.n,
            p: problem.p.to_vec(),
            q: problem.q.to_vec(),
            a: problem.a.to_vec(),
            b: problem.b.to_vec(),
            c: problem.c.to_vec(),
            l: problem.l.to_vec(),
            u: problem.u.to_vec(),
            lb: problem.lb.to_vec(),
            ub: problem.ub.to_vec(),
        }
    }

    /// The slice view the solvers read.
    pub fn as_problem(&self) -> Problem<'_, T> {
        Problem {
            n: self.n,
            p: &self.p,
            q: &self.q,
            a: &self.a,
            b: &self.b,
            c: &self.c,
            l: &self.l,
            u: &self.u,
            lb: &self.lb,
            ub: &self.ub,
        }
    }

    /// Number of equality rows.
    pub fn me(&self) -> usize {
        self.b.len()
    }

    /// Number of inequality rows.
    pub fn mi(&self) -> usize {
        self.l.len()
    }

    /// Appends the equality row `row' x = rhs` (`row` should have `n` entries).
    pub fn push_equality(&mut self, row: &[T], rhs: T) {
        self.a.extend_from_slice(row);
        self.b.push(rhs);
    }

    /// Appends the inequality row `lower <= row' x <= upper` (`row` should have `n` entries;
    /// `±inf` for an absent side).
    pub fn push_inequality(&mut self, row: &[T], lower: T, upper: T) {
        self.c.extend_from_slice(row);
        self.l.push(lower);
        self.u.push(upper);
    }

    /// Sets bound `lower <= x[j] <= upper`, creating infinite bounds on every variable first
    /// if the problem had none. Does nothing if `j >= n`.
    pub fn set_bound(&mut self, j: usize, lower: T, upper: T) {
        if j >= self.n {
            return;
        }
        if self.lb.is_empty() && self.ub.is_empty() {
            self.lb = vec![T::NEG_INFINITY; self.n];
            self.ub = vec![T::INFINITY; self.n];
        }
        if let (Some(lo), Some(hi)) = (self.lb.get_mut(j), self.ub.get_mut(j)) {
            *lo = lower;
            *hi = upper;
        }
    }

    /// A [`DynSolver`] sized exactly for this problem.
    pub fn solver(&self) -> DynSolver<T> {
        DynSolver::with_capacity(self.n, self.me(), self.mi())
    }

    /// The same problem in another precision (each entry rounded to the nearest `U`;
    /// infinities stay infinite). For example, to solve an `f64` problem in single
    /// precision:
    ///
    /// ```
    /// use qp_dual::DenseProblem;
    /// let mut qp = DenseProblem::new(1);
    /// qp.p = vec![2.0];
    /// qp.q = vec![-1.0];
    /// let single: DenseProblem<f32> = qp.cast();
    /// let mut solver = single.solver();
    /// let sol = solver.solve(&single.as_problem()).unwrap();
    /// assert!((sol.x[0] - 0.5).abs() < 1e-6);
    /// ```
    pub fn cast<U: Real>(&self) -> DenseProblem<U> {
        let cast = |v: &[T]| v.iter().map(|x| U::from_f64(x.to_f64())).collect();
        DenseProblem {
            n: self.n,
            p: cast(&self.p),
            q: cast(&self.q),
            a: cast(&self.a),
            b: cast(&self.b),
            c: cast(&self.c),
            l: cast(&self.l),
            u: cast(&self.u),
            lb: cast(&self.lb),
            ub: cast(&self.ub),
        }
    }
}

impl<T: Real> From<&Problem<'_, T>> for DenseProblem<T> {
    fn from(problem: &Problem<'_, T>) -> Self {
        DenseProblem::from_problem(problem)
    }
}
