//! What a solve returns: the solution view, the settings, and errors that name the entry at
//! fault.

use core::fmt;

/// One side of one row of the problem: the unit the active set is made of.
///
/// Indices are 0-based row numbers (or variable numbers for bounds).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Constraint {
    /// Equality row `i`: `A[i] x = b[i]`.
    Equality(usize),
    /// Lower side of inequality row `i`: `C[i] x >= l[i]`.
    IneqLower(usize),
    /// Upper side of inequality row `i`: `C[i] x <= u[i]`.
    IneqUpper(usize),
    /// Lower bound of variable `j`: `x[j] >= lb[j]`.
    BoundLower(usize),
    /// Upper bound of variable `j`: `x[j] <= ub[j]`.
    BoundUpper(usize),
}

impl Constraint {
    /// Whether this is an equality row (never dropped, multiplier of either sign).
    pub fn is_equality(self) -> bool {
        matches!(self, Constraint::Equality(_))
    }
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Constraint::Equality(i) => write!(f, "equality row {i} (A[{i}] x = b[{i}])"),
            Constraint::IneqLower(i) => {
                write!(f, "inequality row {i}, lower side (C[{i}] x >= l[{i}])")
            }
            Constraint::IneqUpper(i) => {
                write!(f, "inequality row {i}, upper side (C[{i}] x <= u[{i}])")
            }
            Constraint::BoundLower(j) => write!(f, "lower bound of x[{j}] (x[{j}] >= lb[{j}])"),
            Constraint::BoundUpper(j) => write!(f, "upper bound of x[{j}] (x[{j}] <= ub[{j}])"),
        }
    }
}

/// Which array of the problem an [`InputError`] is about (named as in qp-json.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    P,
    Q,
    A,
    B,
    C,
    L,
    U,
    Lb,
    Ub,
    /// The initial active set handed to a warm start.
    ActiveSet,
}

impl Field {
    /// The key of this array in qp-json.md.
    pub fn name(self) -> &'static str {
        match self {
            Field::P => "P",
            Field::Q => "q",
            Field::A => "A",
            Field::B => "b",
            Field::C => "C",
            Field::L => "l",
            Field::U => "u",
            Field::Lb => "lb",
            Field::Ub => "ub",
            Field::ActiveSet => "active_set",
        }
    }

    fn is_matrix(self) -> bool {
        matches!(self, Field::P | Field::A | Field::C)
    }
}

/// What is wrong with an entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputErrorKind {
    /// NaN, or an infinity where a finite number is needed.
    NotFinite,
    /// The array has the wrong length (runtime-sized API).
    WrongLength { expected: usize, got: usize },
    /// A lower side above its upper side (`l > u` or `lb > ub`); `index` is the row.
    LowerAboveUpper,
    /// A lower side of `+inf` or an upper side of `-inf`: no point can satisfy it.
    InfiniteWrongSide,
    /// `P[i][j]` and `P[j][i]` differ by more than the symmetry tolerance.
    NotSymmetric,
    /// The problem needs more room than the workspace was made for (`expected` is the
    /// capacity, `got` the problem's size).
    TooLarge { expected: usize, got: usize },
    /// A warm-start constraint that names a row or variable the problem does not have.
    NoSuchRow,
}

/// Bad input, naming the array and the entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputError {
    pub field: Field,
    /// Flat index into the array (row-major for matrices), or the row for bound pairs.
    pub index: usize,
    pub kind: InputErrorKind,
}

impl InputError {
    /// `(row, column)` of a matrix entry, given the number of columns.
    pub fn matrix_entry(&self, n: usize) -> (usize, usize) {
        match self.index.checked_div(n) {
            Some(row) => (row, self.index % n),
            None => (self.index, 0),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self.field.name();
        let i = self.index;
        match self.kind {
            InputErrorKind::NotFinite if self.field.is_matrix() => {
                write!(f, "{name}: entry {i} (row-major) is NaN or infinite")
            }
            InputErrorKind::NotFinite => write!(f, "{name}[{i}] is NaN or infinite"),
            InputErrorKind::WrongLength { expected, got } => {
                write!(f, "{name} has length {got}, expected {expected}")
            }
            InputErrorKind::LowerAboveUpper => {
                let upper = if self.field == Field::Lb { "ub" } else { "u" };
                write!(
                    f,
                    "{name}[{i}] > {upper}[{i}]: the row can never be satisfied"
                )
            }
            InputErrorKind::InfiniteWrongSide => {
                write!(
                    f,
                    "{name}[{i}] is infinite on the wrong side (no point satisfies it)"
                )
            }
            InputErrorKind::NotSymmetric => {
                write!(
                    f,
                    "P is not symmetric: entry {i} (row-major) differs from its mirror"
                )
            }
            InputErrorKind::TooLarge { expected, got } => write!(
                f,
                "{name}: the problem needs {got} but the workspace was made for {expected}"
            ),
            InputErrorKind::NoSuchRow => {
                write!(
                    f,
                    "active_set[{i}] names a row or variable the problem does not have"
                )
            }
        }
    }
}

/// Why a solve did not end at an optimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolveError {
    /// No point satisfies the constraints. `row` could not be satisfied together with the
    /// active rows; the solver's `y_*` arrays then hold a Farkas certificate: with them,
    /// `A'y_eq + C'y_ineq + y_bounds = 0` and
    /// `b'y_eq + sum(u_i y_i : y_i > 0) + sum(l_i y_i : y_i < 0) + (same for bounds) < 0`.
    Infeasible { row: Constraint },
    /// The iteration cap (every add and drop counts) was reached; `x` is the last iterate.
    MaxIterations { iterations: usize },
    /// `P` is not (numerically) positive definite: the Cholesky pivot of column `pivot` was
    /// `value`.
    NotConvex { pivot: usize, value: f64 },
    /// Bad input: the array and entry at fault.
    InvalidInput(InputError),
    /// The final KKT check failed: the answer is not optimal to the stated tolerance
    /// (ill-conditioned data). Residuals are relative to the data's scale.
    Inaccurate { stationarity: f64, primal: f64 },
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::Infeasible { row } => {
                write!(
                    f,
                    "infeasible: {row} cannot be satisfied together with the active rows"
                )
            }
            SolveError::MaxIterations { iterations } => {
                write!(
                    f,
                    "stopped after {iterations} active-set changes (the iteration cap)"
                )
            }
            SolveError::NotConvex { pivot, value } => write!(
                f,
                "P is not positive definite: Cholesky pivot {pivot} is {value:e}"
            ),
            SolveError::InvalidInput(e) => write!(f, "invalid input: {e}"),
            SolveError::Inaccurate {
                stationarity,
                primal,
            } => write!(
                f,
                "KKT check failed: relative stationarity residual {stationarity:e}, \
                 relative primal residual {primal:e}"
            ),
        }
    }
}

impl From<InputError> for SolveError {
    fn from(e: InputError) -> Self {
        SolveError::InvalidInput(e)
    }
}

#[cfg(feature = "std")]
extern crate std;
#[cfg(feature = "std")]
impl std::error::Error for SolveError {}
#[cfg(feature = "std")]
impl std::error::Error for InputError {}

/// Solver settings; `Settings::default()` suits most problems.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Cap on active-set changes (every add and every drop counts). `None`: automatic,
    /// `10 * (me + mi + 2 n) + 100`.
    pub max_iterations: Option<usize>,
    /// A row side counts as violated when it is off by more than
    /// `primal_tolerance * (|bound| + |row|_2 x_size)`, where
    /// `x_size = |x|_2 + (1e3 eps / primal_tolerance) |q|_inf / max|P_ii|`: the second term
    /// is a rounding allowance of `1e3 eps` times the objective's natural length, since the
    /// iterates are computed by cancellation from quantities of that size. The final check
    /// uses the same test.
    pub primal_tolerance: f64,
    /// A row is linearly dependent on the active rows when its part outside their span is
    /// below `dependency_tolerance` of its length (both in the metric of `P^-1`).
    pub dependency_tolerance: f64,
    /// Cholesky pivots below `pivot_tolerance * max |P_ii|` mean "not positive definite"
    /// (condition numbers beyond about `1 / pivot_tolerance` are treated as singular, and go
    /// to the proximal loop if semidefinite).
    pub pivot_tolerance: f64,
    /// Positive semidefinite `P`: when the Cholesky factorization of `P` fails but that of
    /// `P + max(100 n eps, 10 pivot_tolerance) max|P_ii| I` succeeds (so `P` is semidefinite up to rounding), solve by
    /// the proximal-point outer loop with `rho = proximal * max |P_ii|`: each outer step
    /// solves with `P + rho I` and `q - rho x_k`, warm-started, until `x` stops moving. The
    /// final KKT check is on the original problem. `0` turns this off (`NotConvex` instead).
    pub proximal: f64,
    /// Check KKT at the end and report [`SolveError::Inaccurate`] if it fails.
    pub verify: bool,
    /// Relative stationarity tolerance of the final check:
    /// `|Px + q + A'y_eq + C'y_ineq + y_bounds|_inf <= kkt_tolerance * max_i sum_j |terms_ij|`.
    pub kkt_tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iterations: None,
            primal_tolerance: 1e-9,
            dependency_tolerance: 1e-10,
            pivot_tolerance: 1e-12,
            proximal: 1e-6,
            verify: true,
            kkt_tolerance: 1e-8,
        }
    }
}

impl Settings {
    pub(crate) fn iteration_cap(&self, n: usize, me: usize, mi: usize) -> usize {
        self.max_iterations.unwrap_or(10 * (me + mi + 2 * n) + 100)
    }
}

/// The answer of a solve, borrowed from the solver.
///
/// Multipliers follow qp-json.md (OSQP's convention): `P x + q + A'y_eq + C'y_ineq +
/// y_bounds = 0`; an inequality or bound multiplier is positive where the upper side is
/// active, negative where the lower side is active, zero where the row is inactive.
#[derive(Clone, Copy, Debug)]
pub struct Solution<'s> {
    pub x: &'s [f64],
    pub y_eq: &'s [f64],
    pub y_ineq: &'s [f64],
    pub y_bounds: &'s [f64],
    /// The active rows at the optimum, in the order they were added (equalities first).
    /// Dependent equalities that were skipped are not listed.
    pub active_set: &'s [Constraint],
    pub objective: f64,
    /// Active-set changes (adds and drops).
    pub iterations: usize,
}

/// What the previous solve left that a new one may reuse (see the solvers' `solve_warm`).
#[derive(Clone, Copy, Debug, Default)]
pub struct WarmStart<'a> {
    /// Reuse the factorization of `P` from the previous solve: only `q`, `b`, `l`, `u`, `lb`,
    /// `ub` (and `A`, `C`) may have changed. `P` is then neither read nor checked.
    pub reuse_factorization: bool,
    /// Where to start the active set from.
    pub active_set: InitialActiveSet<'a>,
}

/// The active set a warm start begins from. Rows are added in order; one that is dependent
/// on those before it is skipped, and rows with negative multipliers are then dropped, so
/// any list gives the answer of a cold start.
#[derive(Clone, Copy, Debug, Default)]
pub enum InitialActiveSet<'a> {
    /// Only the equalities (a cold start).
    #[default]
    Empty,
    /// The active set at the end of the previous solve.
    Previous,
    /// The given rows (equalities in the list are ignored: they are always added first).
    Given(&'a [Constraint]),
}
