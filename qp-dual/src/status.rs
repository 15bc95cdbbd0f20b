//! What a solve returns: the solution view and its [`Status`], the settings, and errors that
//! name the entry at fault.

use core::fmt;
use core::marker::PhantomData;

use crate::scalar::Real;
use crate::simd::SimdLevel;

/// One side of one row of the problem: the unit the active set is made of.
///
/// Indices are 0-based row numbers (or variable numbers for bounds). The five kinds are the
/// problem's own structure, not an open set, so this enum alone is exhaustive: a match over
/// it needs no wildcard arm.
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

/// What a solve ended with, and so what the [`Solution`] holds.
///
/// The strings of [`Status::as_str`] are the `"status"` values of the qp-json format
/// (`docs/qp-json.md`).
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// No solve has run yet: the solution holds zeros.
    Unsolved,
    /// `x` and the multipliers satisfy the KKT conditions at the stated tolerances.
    Optimal,
    /// No point satisfies the constraints to within the primal tolerance: the `y_*` arrays
    /// hold a Farkas certificate (see [`SolveError::Infeasible`]); `x` means nothing.
    Infeasible,
    /// The objective is unbounded below on the feasible set: `x` holds a direction of
    /// unbounded descent (see [`SolveError::Unbounded`]), not a point.
    Unbounded,
    /// An iteration cap was reached (active-set changes or proximal steps): `x` is the last
    /// iterate, not an optimum.
    MaxIterations,
    /// `P` is not positive semidefinite: nothing was solved.
    NotConvex,
    /// The input is malformed: nothing was solved.
    InvalidInput,
    /// The solver stopped but could not verify its answer (see [`Inaccuracy`]): `x` and the
    /// multipliers are the unverified answer.
    Inaccurate,
}

impl Status {
    /// The string written in qp-json's `"status"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Unsolved => "unsolved",
            Status::Optimal => "optimal",
            Status::Infeasible => "infeasible",
            Status::Unbounded => "unbounded",
            Status::MaxIterations => "max_iterations",
            Status::NotConvex => "not_convex",
            Status::InvalidInput => "invalid_input",
            Status::Inaccurate => "inaccurate",
        }
    }

    /// The status of a solve that ended with `result`.
    pub fn of<T>(result: &Result<T, SolveError>) -> Status {
        match result {
            Ok(_) => Status::Optimal,
            Err(e) => e.status(),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which array of the problem an [`InputError`] is about (named as in qp-json).
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// The Hessian `P`.
    P,
    /// The linear cost `q`.
    Q,
    /// The equality matrix `A`.
    A,
    /// The equality right-hand side `b`.
    B,
    /// The inequality matrix `C`.
    C,
    /// The lower sides `l` of the inequality rows.
    L,
    /// The upper sides `u` of the inequality rows.
    U,
    /// The lower bounds `lb`.
    Lb,
    /// The upper bounds `ub`.
    Ub,
    /// The initial active set handed to a warm start.
    ActiveSet,
    /// A field of [`Settings`] (the kind names which).
    Settings,
}

impl Field {
    /// The key of this array in qp-json (`"settings"` for [`Field::Settings`]).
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
            Field::Settings => "settings",
        }
    }

    /// Whether the field is a matrix (its [`InputError::index`] is row-major).
    pub fn is_matrix(self) -> bool {
        matches!(self, Field::P | Field::A | Field::C)
    }
}

/// What is wrong with an entry.
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputErrorKind {
    /// NaN, or an infinity where a finite number is needed.
    NotFinite,
    /// The array has the wrong length.
    WrongLength {
        /// The length the problem's dimensions call for.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A lower side above its upper side (`l > u` or `lb > ub`); `index` is the row.
    LowerAboveUpper,
    /// A lower side of `+inf` or an upper side of `-inf`: no point can satisfy it.
    InfiniteWrongSide,
    /// `P[i][j]` and `P[j][i]` differ by more than [`SYMMETRY_TOLERANCE`](crate::SYMMETRY_TOLERANCE)
    /// of the largest `|P_ij|`.
    NotSymmetric,
    /// The problem needs more room than the workspace was made for.
    TooLarge {
        /// The workspace's capacity.
        expected: usize,
        /// The problem's size.
        got: usize,
    },
    /// A warm-start constraint that names a row or variable the problem does not have.
    NoSuchRow,
    /// A setting that is NaN, negative or otherwise unusable (the name of the field).
    BadSetting {
        /// The [`Settings`] field at fault.
        name: &'static str,
    },
}

/// Bad input, naming the array and the entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputError {
    /// The array at fault.
    pub field: Field,
    /// Flat index into the array (row-major for matrices), or the row for bound pairs.
    pub index: usize,
    /// What is wrong with it.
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

    /// The error for `field` having `got` entries where `expected` were needed.
    pub fn wrong_length(field: Field, expected: usize, got: usize) -> Self {
        InputError {
            field,
            index: 0,
            kind: InputErrorKind::WrongLength { expected, got },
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
            InputErrorKind::BadSetting { name } => {
                write!(f, "settings: {name} is NaN, negative or out of range")
            }
        }
    }
}

impl core::error::Error for InputError {}

/// Why the final check could not confirm an answer ([`SolveError::Inaccurate`]).
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inaccuracy {
    /// The KKT check failed. Each figure is the worst residual divided by its tolerance
    /// ([`Settings::eps_abs`] plus [`Settings::eps_rel`] times its scale), so a figure
    /// above 1 failed: `stationarity` for `Px + q + A'y_eq + C'y_ineq + y_bounds = 0`,
    /// `primal` for the rows, bounds and the active rows' sides (complementarity).
    Kkt {
        /// Stationarity residual over its tolerance.
        stationarity: f64,
        /// Primal and complementarity residual over its tolerance.
        primal: f64,
    },
    /// A row could not be added to the active set, but the Farkas certificate of that
    /// contradiction did not verify at the tolerances (rows contradictory only to rounding,
    /// or overflow): neither infeasibility nor an optimum could be shown.
    Certificate,
    /// The answer holds a NaN or an infinity (overflow in the data's arithmetic).
    NonFinite,
    /// A step length underflowed or overflowed, so the active set could not change.
    StepUnderflow,
}

impl fmt::Display for Inaccuracy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Inaccuracy::Kkt {
                stationarity,
                primal,
            } => write!(
                f,
                "the KKT check failed: stationarity residual {stationarity:.3e} and primal \
                 residual {primal:.3e} times their tolerances"
            ),
            Inaccuracy::Certificate => f.write_str(
                "a row could not be added, and the certificate of infeasibility did not \
                 verify at the tolerances",
            ),
            Inaccuracy::NonFinite => f.write_str("the answer holds a NaN or an infinity"),
            Inaccuracy::StepUnderflow => f.write_str("a step length underflowed"),
        }
    }
}

/// Why a solve did not end at an optimum. [`SolveError::status`] gives the [`Status`] that
/// the solver's [`solution()`](crate::DynSolver::solution) then carries.
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolveError {
    /// No point satisfies the constraints to within the primal tolerance. `row` could not
    /// be satisfied together with the active rows; the solution's `y_*` arrays hold a Farkas
    /// certificate, scaled to a largest entry of 1: `A'y_eq + C'y_ineq + y_bounds = 0` (to
    /// the tolerance) while the support value
    /// `b'y_eq + sum(u_i y_i : y_i > 0) + sum(l_i y_i : y_i < 0) + (same for bounds)` is below
    /// `-sum(|y_i| (eps_abs + eps_rel |side_i|))`: no point comes within the tolerance of
    /// every row.
    Infeasible {
        /// The row side that could not be added.
        row: Constraint,
    },
    /// The objective is unbounded below on the feasible set (possible only for a
    /// semidefinite `P`). The solution's `x` holds the certificate, a direction `d` scaled
    /// to a largest entry of 1 with `P d = 0`, `q'd < 0`, `A d = 0`, and `d` in the
    /// recession cone of the rows and bounds (`C_i d <= 0` where `u_i` is finite, `>= 0`
    /// where `l_i` is, and so on), each to the tolerance.
    Unbounded,
    /// The cap on active-set changes (every add and drop counts;
    /// [`Settings::iteration_cap`]) was reached; `x` is the last iterate.
    MaxIterations {
        /// Active-set changes made.
        iterations: usize,
    },
    /// The proximal outer loop for a semidefinite `P` reached
    /// [`Settings::max_proximal_steps`] without converging (and without a certificate of
    /// unboundedness); `x` is the last iterate.
    MaxProximalSteps {
        /// Proximal steps made.
        steps: usize,
        /// Active-set changes made in all of them.
        iterations: usize,
    },
    /// `P` is not (numerically) positive semidefinite: the Cholesky pivot of column `pivot`
    /// was `value`.
    NotConvex {
        /// The column whose pivot failed.
        pivot: usize,
        /// The pivot's value.
        value: f64,
    },
    /// Bad input: the array and entry at fault.
    InvalidInput(InputError),
    /// The solver stopped but could not verify its answer; `reason` says why.
    Inaccurate {
        /// What failed.
        reason: Inaccuracy,
    },
}

impl SolveError {
    /// The status a solve that ends with this error reports.
    pub fn status(&self) -> Status {
        match self {
            SolveError::Infeasible { .. } => Status::Infeasible,
            SolveError::Unbounded => Status::Unbounded,
            SolveError::MaxIterations { .. } | SolveError::MaxProximalSteps { .. } => {
                Status::MaxIterations
            }
            SolveError::NotConvex { .. } => Status::NotConvex,
            SolveError::InvalidInput(_) => Status::InvalidInput,
            SolveError::Inaccurate { .. } => Status::Inaccurate,
        }
    }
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
            SolveError::Unbounded => f.write_str(
                "unbounded: the objective decreases without bound along a feasible direction",
            ),
            SolveError::MaxIterations { iterations } => {
                write!(
                    f,
                    "stopped at the iteration cap after {iterations} active-set changes"
                )
            }
            SolveError::MaxProximalSteps { steps, iterations } => write!(
                f,
                "stopped at the proximal step cap after {steps} proximal steps \
                 ({iterations} active-set changes) without converging"
            ),
            SolveError::NotConvex { pivot, value } => write!(
                f,
                "P is not positive semidefinite: Cholesky pivot {pivot} is {value:e}"
            ),
            SolveError::InvalidInput(e) => write!(f, "invalid input: {e}"),
            SolveError::Inaccurate { reason } => write!(f, "inaccurate: {reason}"),
        }
    }
}

impl From<InputError> for SolveError {
    fn from(e: InputError) -> Self {
        SolveError::InvalidInput(e)
    }
}

impl core::error::Error for SolveError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            SolveError::InvalidInput(e) => Some(e),
            _ => None,
        }
    }
}

/// Solver settings for scalar `T` (`f64` unless said otherwise); `Settings::default()` suits
/// most problems, with tolerances scaled to `T`'s precision ([`Real`]'s constants). Change
/// fields on a default:
///
/// ```
/// let mut settings = qp_dual::Settings::<f64>::default();
/// settings.eps_abs = 1e-7;
/// assert!(settings.validate().is_ok());
/// settings.eps_rel = f64::NAN;
/// assert!(settings.validate().is_err());
/// ```
///
/// # Tolerances
///
/// One rule, absolute plus relative as in OSQP and clarabel, decides every test:
/// - a row side is violated when it is off by more than
///   `eps_abs + eps_rel (|side| + |row| |x|) + min(1e3 eps, eps_rel) |row| |q|_inf / (max|P_ii| + rho)`
///   (2-norms; `rho` is the proximal weight, 0 unless `P` is semidefinite; the last term is
///   the rounding of iterates computed from the objective's natural length). The loop adds
///   only violated sides, and the final check holds every row, and every active row's side
///   (complementarity), to the same test.
/// - stationarity holds when `|Px + q + A'y_eq + C'y_ineq + y_bounds|_inf <= eps_abs +
///   eps_rel s`, `s` the largest sum of absolute values of the terms of one component (if
///   such a sum overflows the precision, only a residual of exactly 0 holds: the answer is
///   otherwise `Inaccurate`, since the test cannot be evaluated).
/// - infeasibility and unboundedness are claimed only when their certificates verify at
///   the same tolerances (see [`SolveError::Infeasible`], [`SolveError::Unbounded`]).
///
/// | setting | `f64` | `f32` |
/// |---|---|---|
/// | `eps_abs` | 1e-12 | 1e-7 |
/// | `eps_rel` | 1e-9 | 1e-5 |
/// | `dependency_tolerance` | 1e-10 | 1e-5 |
/// | `pivot_tolerance` | 1e-12 | 1e-6 |
/// | `proximal` | 1e-6 | 1e-3 |
/// | `normal_equations` | true | false |
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings<T = f64> {
    /// Cap on active-set changes (every add and every drop counts). `None`: automatic,
    /// [`Settings::iteration_cap`].
    pub max_iterations: Option<usize>,
    /// Absolute tolerance of the primal, stationarity and certificate tests.
    pub eps_abs: f64,
    /// Relative tolerance of the same tests.
    pub eps_rel: f64,
    /// A row is linearly dependent on the active rows when its part outside their span is
    /// below `dependency_tolerance` of its length (both in the metric of `P^-1`).
    pub dependency_tolerance: f64,
    /// Cholesky pivots below `pivot_tolerance * max |P_ii|` mean "not positive definite"
    /// (condition numbers beyond about `1 / pivot_tolerance` are treated as singular, and go
    /// to the proximal loop if semidefinite).
    pub pivot_tolerance: f64,
    /// Positive semidefinite `P`: when the Cholesky factorization of `P` fails but that of
    /// `P` plus a small multiple of the identity succeeds (so `P` is semidefinite up to
    /// rounding), solve by the proximal-point outer loop: each outer step solves with
    /// `P + rho I` and `q - rho x_k`, warm-started, until `x` stops moving. `rho` is
    /// `proximal` times the problem's curvature scale, the larger of `max |P_ii|` and
    /// `|q|_inf` over the length the rows' sides set. The final check is on the original
    /// problem. `0` turns this off (`NotConvex` instead).
    pub proximal: f64,
    /// Cap on the proximal loop's outer steps. Default 500.
    pub max_proximal_steps: usize,
    /// Check KKT at the end and report [`SolveError::Inaccurate`] if it fails. Default true.
    pub verify: bool,
    /// Which SIMD kernels to use. Default [`SimdLevel::Auto`]: the fastest the CPU has for
    /// the problem's size (AVX-512 only for rows longer than three of its vectors).
    /// Every level runs the same algorithm; results differ only in rounding.
    pub simd: SimdLevel,
    /// Try the equalities by their normal equations first (on a cold start, or a warm
    /// start that lists only equalities): with `B = U^-T A'` (`P = U'U`),
    /// `lambda = (B'B)^-1 (b + B'U^-T q)` and `x = U^-1 (B lambda - U^-T q)`, by a Cholesky
    /// factorization of `B'B` (with no equalities, `x = -P^-1 q`, the same start without
    /// a factor). When no inequality is violated at that `x` the solve ends
    /// there, without the Householder QR of `B`; otherwise the inequality loop runs in the
    /// range space, on that factor: with `m_i = U^-T n_i` for each active row, it keeps
    /// the Cholesky factor of `M'M` (a row appended on an add, rotations on a drop), not
    /// the `J` of Goldfarb and Idnani. Rows that are nearly dependent (a pivot of `B'B`
    /// below `sqrt(eps)` of its diagonal entry, or an entering row with less than
    /// `eps^(1/4)` of its length outside the active rows' span) go to the QR, and a solve
    /// that fails after the normal equations is made again by the QR alone. Default
    /// [`Real::DEFAULT_NORMAL_EQUATIONS`]: `true` for `f64`, `false` for `f32`.
    pub normal_equations: bool,
    scalar: PhantomData<fn() -> T>,
}

impl<T: Real> Default for Settings<T> {
    fn default() -> Self {
        Settings {
            max_iterations: None,
            eps_abs: T::DEFAULT_EPS_ABS,
            eps_rel: T::DEFAULT_EPS_REL,
            dependency_tolerance: T::DEFAULT_DEPENDENCY,
            pivot_tolerance: T::DEFAULT_PIVOT,
            proximal: T::DEFAULT_PROXIMAL,
            max_proximal_steps: 500,
            verify: true,
            simd: SimdLevel::Auto,
            normal_equations: T::DEFAULT_NORMAL_EQUATIONS,
            scalar: PhantomData,
        }
    }
}

impl<T> Settings<T> {
    /// The cap on active-set changes for a problem of `n` variables, `me` equalities and
    /// `mi` inequality rows: `max_iterations`, or `10 (me + mi + 2 n) + 100`.
    pub fn iteration_cap(&self, n: usize, me: usize, mi: usize) -> usize {
        self.max_iterations.unwrap_or(10 * (me + mi + 2 * n) + 100)
    }

    /// Checks that every tolerance is a usable number: finite and nonnegative (`eps_rel`,
    /// `dependency_tolerance` and `pivot_tolerance` below 1).
    pub fn validate(&self) -> Result<(), InputError> {
        let bad = |name| {
            Err(InputError {
                field: Field::Settings,
                index: 0,
                kind: InputErrorKind::BadSetting { name },
            })
        };
        let fraction = |v: f64| (0.0..1.0).contains(&v);
        if !(self.eps_abs >= 0.0 && self.eps_abs.is_finite()) {
            return bad("eps_abs");
        }
        if !fraction(self.eps_rel) {
            return bad("eps_rel");
        }
        if !fraction(self.dependency_tolerance) {
            return bad("dependency_tolerance");
        }
        if !fraction(self.pivot_tolerance) {
            return bad("pivot_tolerance");
        }
        if !(self.proximal >= 0.0 && self.proximal.is_finite()) {
            return bad("proximal");
        }
        Ok(())
    }
}

/// The answer of a solve, borrowed from the solver. [`Solution::status`] says what it
/// holds: an optimum, a certificate of infeasibility (in the `y_*`) or of unboundedness (in
/// `x`), or the last iterate.
///
/// Multipliers follow the qp-json convention (OSQP's): `P x + q + A'y_eq + C'y_ineq +
/// y_bounds = 0`; an inequality or bound multiplier is positive where the upper side is
/// active, negative where the lower side is active, zero where the row is inactive.
#[non_exhaustive]
#[derive(Clone, Copy, Debug)]
pub struct Solution<'s, T = f64> {
    /// What the solve ended with.
    pub status: Status,
    /// The primal solution (see [`Status`] for what it holds otherwise).
    pub x: &'s [T],
    /// Multipliers of the equality rows.
    pub y_eq: &'s [T],
    /// Multipliers of the inequality rows.
    pub y_ineq: &'s [T],
    /// Multipliers of the bounds (all zero when the problem has none).
    pub y_bounds: &'s [T],
    /// The active rows at the optimum, in the order they were added (equalities first).
    /// Dependent equalities that were skipped are not listed.
    pub active_set: &'s [Constraint],
    /// `1/2 x'Px + q'x` at `x` (`-inf` for [`Status::Unbounded`]).
    pub objective: T,
    /// Active-set changes (adds and drops), over all proximal steps.
    pub iterations: usize,
    /// Proximal outer steps (0 when `P` is positive definite).
    pub proximal_steps: usize,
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
#[non_exhaustive]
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
