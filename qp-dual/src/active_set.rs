//! The algorithm box: Goldfarb and Idnani's dual active-set method.
//!
//! Constraints are handled GI-style as `n_p' x >= b_p` (equalities as `n_p' x = b_p`): the
//! lower side of `C[i]` is `(C[i], l[i])`, the upper side `(-C[i], -u[i])`, bounds likewise
//! with unit vectors that are never formed. The state between steps is an *S-pair*: `x`
//! minimises the objective on the active rows held as equalities, and the active
//! inequalities' multipliers `lambda` are nonnegative. `J` and `R` satisfy `J' N_A = [R; 0]`,
//! `J J' = P^-1`.
//!
//! One call of [`Work::solve`]:
//! 1. factor `P` (unless reused), reset `J = L^-T`;
//! 2. add the equalities (factor updates only), then `x, u` by [`Work::solve_on_active_set`];
//!    skipped dependent equalities must hold there, or the problem is infeasible;
//! 3. add a warm start's rows the same way, then drop any with a negative multiplier;
//! 4. loop: [`Work::most_violated`] picks `p`; [`Work::step_direction`],
//!    [`Work::step_length`], then [`Work::add_constraint`] or [`Work::drop_constraint`];
//! 5. multipliers to the output convention, objective, KKT check.

use crate::factor::{
    apply_reflector, back_substitute, backward_solve, cholesky, drop_column, forward_solve,
    invert_factor, make_reflector, max_diagonal, rotate_into_first,
};
use crate::linalg::{all_finite, axpy, dot, norm2, Dim};
use crate::problem::{has_lower, has_upper, Problem};
use crate::status::{
    Constraint, Field, Inaccuracy, InitialActiveSet, InputError, InputErrorKind, Settings,
    Solution, SolveError, Status, WarmStart,
};
use crate::workspace::{Sizes, Workspace};

/// Flags per row: which side is active, or (equalities) skipped as dependent.
pub(crate) const LOWER: u8 = 1;
pub(crate) const UPPER: u8 = 2;
pub(crate) const SKIPPED: u8 = 4;

/// Scalars that persist between solves.
#[derive(Clone, Copy, Debug)]
pub(crate) struct State {
    /// What the last solve ended with.
    pub status: Status,
    /// Number of active rows (the leading part of `active`, `lambda`, and of `R`).
    pub n_active: usize,
    pub iterations: usize,
    pub proximal_steps: usize,
    pub objective: f64,
    /// `n` of the factorization held in `chol`, if any.
    pub factored_n: Option<usize>,
    /// Diagonal shift of that factorization (nonzero: the proximal outer loop is in use).
    pub shift: f64,
    /// `|q|_inf / max |P_ii|`, the objective's natural length: the size the iterates are
    /// computed from, so the scale of their rounding errors (see [`PrimalTest`]).
    pub x_scale: f64,
    /// Whether any bound of the current problem is finite.
    pub finite_bounds: bool,
    /// Whether `j` holds `J0 Q` (false right after the equality phase; see `ensure_j`).
    pub j_formed: bool,
    /// `(n, me, mi)` of the last problem, so the solution view knows its lengths.
    pub dims: (usize, usize, usize),
}

impl Default for State {
    fn default() -> Self {
        State {
            status: Status::Unsolved,
            n_active: 0,
            iterations: 0,
            proximal_steps: 0,
            objective: 0.0,
            factored_n: None,
            shift: 0.0,
            x_scale: 0.0,
            finite_bounds: false,
            j_formed: false,
            dims: (0, 0, 0),
        }
    }
}

/// The one entry point both front-ends call: solves `prob` in `workspace` and labels the
/// solution with its status.
pub(crate) fn solve_with<'s, S: Sizes>(
    workspace: &'s mut Workspace<S>,
    prob: &Problem,
    settings: &Settings,
    warm: &WarmStart,
) -> Result<Solution<'s>, SolveError> {
    let result = {
        let mut work = workspace.work(prob.n);
        work.state.dims = (prob.n, prob.me(), prob.mi());
        let result = work.solve(prob, settings, warm);
        work.state.status = Status::of(&result);
        result
    };
    result.map(|()| workspace.solution())
}

/// The solver's scratch, borrowed from a front-end's storage. Every slice is at least as long
/// as the problem needs; the algorithm uses prefixes laid out with the problem's `n`.
pub(crate) struct Work<'w, D: Dim> {
    /// Number of variables of the problem being solved (the layout stride of `J` and `R`):
    /// a compile-time constant for the fixed-size solver, so its loops have fixed trip counts.
    pub dim: D,
    /// The Cholesky factor `U` of `P` (`P = U'U`), row-major upper triangle; kept between
    /// solves for `reuse_factorization`. `J0 = U^-1` is formed from it only when needed.
    pub chol: &'w mut [f64],
    /// Current `J`, column-major.
    pub j: &'w mut [f64],
    /// `R`, column-major; also the Cholesky scratch.
    pub r: &'w mut [f64],
    pub x: &'w mut [f64],
    /// `J' n_p` for the row being added; scratch elsewhere.
    pub d: &'w mut [f64],
    /// `R^-1 d[0..k]` (`k` active rows): how the active multipliers change per unit step;
    /// scratch elsewhere.
    pub dual_step: &'w mut [f64],
    /// Multipliers of the active rows (GI sign: >= 0 for inequalities).
    pub lambda: &'w mut [f64],
    /// The active rows, in the order they were added.
    pub active: &'w mut [Constraint],
    /// A copy of the previous active set, for `InitialActiveSet::Previous`.
    pub prev_active: &'w mut [Constraint],
    /// Per variable: which bound is active.
    pub bound_flags: &'w mut [u8],
    /// Output multipliers of the bounds (qp-json sign).
    pub y_bounds: &'w mut [f64],
    /// `q - rho x_k` and `x_k` for the proximal outer loop.
    pub q_shift: &'w mut [f64],
    pub x_prev: &'w mut [f64],
    /// Householder coefficients of the equality phase.
    pub tau: &'w mut [f64],
    /// Per equality row: active, or skipped as dependent.
    pub eq_flags: &'w mut [u8],
    /// 2-norms of the rows of `A`.
    pub eq_norm: &'w mut [f64],
    /// Output multipliers of the equalities.
    pub y_eq: &'w mut [f64],
    /// Per inequality row: which side is active.
    pub ineq_flags: &'w mut [u8],
    /// 2-norms of the rows of `C`.
    pub ineq_norm: &'w mut [f64],
    /// Output multipliers of the inequality rows (qp-json sign).
    pub y_ineq: &'w mut [f64],
    pub state: &'w mut State,
}

/// Rounding allowance of the primal tests, relative to the unconstrained minimum's size.
const ROUNDING: f64 = 1e3 * f64::EPSILON;

/// Result of the ratio test over the active inequalities.
struct Step {
    /// Partial (dual) step length and the blocking active index, if any.
    t1: f64,
    block: Option<usize>,
}

impl<D: Dim> Work<'_, D> {
    #[inline(always)]
    fn n(&self) -> usize {
        self.dim.get()
    }

    #[inline(always)]
    fn a_row<'p>(&self, prob: &Problem<'p>, i: usize) -> &'p [f64] {
        let n = self.n();
        &prob.a[i * n..i * n + n]
    }

    #[inline(always)]
    fn c_row<'p>(&self, prob: &Problem<'p>, i: usize) -> &'p [f64] {
        let n = self.n();
        &prob.c[i * n..i * n + n]
    }

    /// Solves `prob` (already checked to fit the workspace).
    pub(crate) fn solve(
        &mut self,
        prob: &Problem,
        settings: &Settings,
        warm: &WarmStart,
    ) -> Result<(), SolveError> {
        let n = self.n();
        settings.validate()?;
        let reuse = warm.reuse_factorization && self.state.factored_n == Some(n);
        prob.validate(!reuse)?;
        if let InitialActiveSet::Given(list) = warm.active_set {
            check_rows(prob, list)?;
        }
        // Keep the previous active set before the reset overwrites it.
        let n_prev = if matches!(warm.active_set, InitialActiveSet::Previous) {
            let k = self.state.n_active.min(n);
            self.prev_active[..k].copy_from_slice(&self.active[..k]);
            k
        } else {
            0
        };
        self.state.iterations = 0;
        self.state.proximal_steps = 0;
        self.state.n_active = 0;
        if !reuse {
            self.factor(prob, settings)?;
        }
        self.reset(prob);
        let cap = settings.iteration_cap(n, prob.me(), prob.mi());
        if self.state.shift == 0.0 {
            self.run(prob, settings, warm.active_set, n_prev, cap)?;
        } else {
            self.proximal(prob, settings, warm.active_set, n_prev, cap)?;
        }
        self.finish(prob, settings)
    }

    /// Factors `P` into `chol`; falls back to `P + rho I` (proximal) when `P` is semidefinite.
    fn factor(&mut self, prob: &Problem, settings: &Settings) -> Result<(), SolveError> {
        let n = self.n();
        self.state.factored_n = None;
        let tol = settings.pivot_tolerance;
        let not_convex = |(pivot, value)| SolveError::NotConvex { pivot, value };
        match cholesky(self.dim, prob.p, 0.0, self.chol, tol) {
            Ok(()) => self.state.shift = 0.0,
            Err(failed) => {
                let scale = max_diagonal(self.dim, prob.p);
                if !(settings.proximal > 0.0 && scale > 0.0) {
                    return Err(not_convex(failed));
                }
                // Semidefinite up to rounding, or truly indefinite?
                // The probe shift must clear the pivot tolerance for a semidefinite P.
                let probe = (100.0 * n as f64 * f64::EPSILON).max(10.0 * tol) * scale;
                cholesky(self.dim, prob.p, probe, self.chol, tol)
                    .map_err(|_| not_convex(failed))?;
                let rho = settings.proximal * curvature_scale(prob, scale);
                cholesky(self.dim, prob.p, rho, self.chol, tol).map_err(|_| not_convex(failed))?;
                self.state.shift = rho;
            }
        }
        self.state.factored_n = Some(n);
        Ok(())
    }

    /// Phases 2-4: equalities, warm-start rows, the main loop.
    fn run(
        &mut self,
        prob: &Problem,
        settings: &Settings,
        initial: InitialActiveSet,
        n_prev: usize,
        cap: usize,
    ) -> Result<(), SolveError> {
        // Equalities first, as one Householder QR (J formed later, only if needed), then
        // one solve on the active set.
        self.add_equalities(prob, settings);
        self.solve_on_active_set(prob);
        self.check_skipped_equalities(prob, settings)?;

        // Warm start rows, then drop those whose multiplier came out negative. Every add and
        // drop counts toward the cap.
        let mut added = false;
        let rows = match initial {
            InitialActiveSet::Empty => 0,
            InitialActiveSet::Previous => n_prev,
            InitialActiveSet::Given(list) => list.len(),
        };
        for k in 0..rows {
            let c = match initial {
                InitialActiveSet::Given(list) => list[k],
                _ => self.prev_active[k],
            };
            self.check_cap(cap)?;
            added |= self.add_warm_row(prob, settings, c);
        }
        if added {
            self.solve_on_active_set(prob);
            while let Some(k) = self.most_negative_multiplier() {
                self.check_cap(cap)?;
                self.drop_constraint(k);
                self.state.iterations += 1;
                self.solve_on_active_set(prob);
            }
        }
        self.main_loop(prob, settings, cap)
    }

    fn check_cap(&self, cap: usize) -> Result<(), SolveError> {
        if self.state.iterations >= cap {
            Err(SolveError::MaxIterations {
                iterations: self.state.iterations,
            })
        } else {
            Ok(())
        }
    }

    /// The proximal-point outer loop for semidefinite `P`: `chol` holds the factor of
    /// `P + rho I`; each step solves with `q - rho x_k`, warm-started from the last active set.
    /// It ends when `x` stops moving (the original problem's stationarity residual
    /// `rho (x_k - x_{k+1})` is well inside the tolerance), when the step between iterates
    /// is a verified direction of unbounded descent, or at a cap.
    fn proximal(
        &mut self,
        prob: &Problem,
        settings: &Settings,
        initial: InitialActiveSet,
        n_prev: usize,
        cap: usize,
    ) -> Result<(), SolveError> {
        let n = self.n();
        let rho = self.state.shift;
        let scale = max_diagonal(self.dim, prob.p);
        let qnorm = prob.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // Borrow the two buffers out of `self` so a shifted problem can point at one of them.
        let q_shift = core::mem::take(&mut self.q_shift);
        let x_prev = core::mem::take(&mut self.x_prev);
        x_prev[..n].fill(0.0);
        let mut result = Ok(());
        let mut converged = false;
        for step in 0..settings.max_proximal_steps {
            // A step re-adds the equalities and the active rows before its own loop: stop
            // while that still fits under the cap.
            if self.state.iterations + prob.me() + self.state.n_active >= cap {
                result = Err(SolveError::MaxIterations {
                    iterations: self.state.iterations,
                });
                break;
            }
            for i in 0..n {
                q_shift[i] = prob.q[i] - rho * x_prev[i];
            }
            let shifted = Problem {
                q: &q_shift[..n],
                ..*prob
            };
            result = if step == 0 {
                self.run(&shifted, settings, initial, n_prev, cap)
            } else {
                let k = self.state.n_active;
                self.prev_active[..k].copy_from_slice(&self.active[..k]);
                self.state.n_active = 0;
                self.reset(&shifted);
                self.run(&shifted, settings, InitialActiveSet::Previous, k, cap)
            };
            self.state.proximal_steps = step + 1;
            if result.is_err() {
                break;
            }
            // The original problem's stationarity residual is rho (x_prev - x); d = x - x_prev
            // goes to x_prev for the next step.
            let mut dx = 0.0f64;
            let mut xmax = 0.0f64;
            for i in 0..n {
                let step_i = self.x[i] - x_prev[i];
                dx = dx.max(step_i.abs());
                xmax = xmax.max(self.x[i].abs());
                x_prev[i] = step_i;
            }
            let tol = settings.eps_abs + settings.eps_rel * (qnorm + scale * xmax);
            if rho * dx <= 0.01 * tol {
                converged = true;
                break;
            }
            // Diverging steps of a constant direction: unbounded, if their direction passes
            // as a certificate (checked on the original problem).
            if step > 0 && self.unbounded_direction(prob, settings, x_prev) {
                self.q_shift = q_shift;
                self.x_prev = x_prev;
                return Err(SolveError::Unbounded);
            }
            x_prev[..n].copy_from_slice(&self.x[..n]);
        }
        self.q_shift = q_shift;
        self.x_prev = x_prev;
        if result.is_ok() && !converged {
            result = Err(SolveError::MaxProximalSteps {
                steps: self.state.proximal_steps,
                iterations: self.state.iterations,
            });
        }
        // The final check is on the original problem, with its own rounding allowance.
        self.state.x_scale = natural_length(self.dim, prob, self.state.shift);
        result
    }

    /// Whether `d` (a step between proximal iterates) is a certificate of unboundedness for
    /// `prob`: scaled to `|d|_inf = 1`, `|P d|_inf <= eps_rel max|P_ii|`, `q'd < -eps_rel
    /// sum |q_i d_i|`, `|A_i d| <= eps_rel |A_i|`, and `d` in the recession cone of every
    /// finite row side and bound to `eps_rel` of its row's norm. On success `x` holds the
    /// scaled direction, the multipliers are zero and the objective is `-inf`.
    fn unbounded_direction(&mut self, prob: &Problem, settings: &Settings, d: &[f64]) -> bool {
        let n = self.n();
        let dmax = d[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(dmax > 0.0 && dmax.is_finite()) {
            return false;
        }
        let tol = settings.eps_rel;
        let unit = |i: usize| d[i] / dmax;
        // Descent.
        let (mut qd, mut qd_abs) = (0.0, 0.0);
        for i in 0..n {
            qd += prob.q[i] * unit(i);
            qd_abs += (prob.q[i] * unit(i)).abs();
        }
        if !(qd < -tol * qd_abs) {
            return false;
        }
        // No curvature along d.
        let pmax = max_diagonal(self.dim, prob.p);
        for i in 0..n {
            let row = &prob.p[i * n..i * n + n];
            let pd: f64 = (0..n).map(|j| row[j] * unit(j)).sum();
            if !(pd.abs() <= tol * pmax) {
                return false;
            }
        }
        // Feasible direction: A d = 0, and within the recession cone of every finite side.
        let along = |row: &[f64]| -> f64 { (0..n).map(|j| row[j] * unit(j)).sum() };
        for i in 0..prob.me() {
            if !(along(self.a_row(prob, i)).abs() <= tol * self.eq_norm[i]) {
                return false;
            }
        }
        for i in 0..prob.mi() {
            let cd = along(self.c_row(prob, i));
            let slack = tol * self.ineq_norm[i];
            if (has_lower(prob.l[i]) && !(cd >= -slack)) || (has_upper(prob.u[i]) && !(cd <= slack))
            {
                return false;
            }
        }
        for j in 0..n {
            let dj = unit(j);
            if (has_lower(prob.lower_bound(j)) && !(dj >= -tol))
                || (has_upper(prob.upper_bound(j)) && !(dj <= tol))
            {
                return false;
            }
        }
        for i in 0..n {
            self.x[i] = unit(i);
        }
        self.state.n_active = 0;
        self.y_eq[..prob.me()].fill(0.0);
        self.y_ineq[..prob.mi()].fill(0.0);
        self.y_bounds[..n].fill(0.0);
        self.state.objective = f64::NEG_INFINITY;
        true
    }

    fn reset(&mut self, prob: &Problem) {
        let n = self.n();
        self.eq_flags[..prob.me()].fill(0);
        self.ineq_flags[..prob.mi()].fill(0);
        self.bound_flags[..n].fill(0);
        self.y_eq[..prob.me()].fill(0.0);
        self.y_ineq[..prob.mi()].fill(0.0);
        self.y_bounds[..n].fill(0.0);
        for i in 0..prob.me() {
            self.eq_norm[i] = norm2(self.a_row(prob, i));
        }
        for i in 0..prob.mi() {
            self.ineq_norm[i] = norm2(self.c_row(prob, i));
        }
        self.state.x_scale = natural_length(self.dim, prob, self.state.shift);
        // The fixed-size problem always carries bound arrays; most are all infinite.
        self.state.finite_bounds =
            prob.has_bounds() && (0..n).any(|j| has_lower(prob.lb[j]) || has_upper(prob.ub[j]));
    }

    /// The GI loop: add the most violated row, taking partial steps (dropping the blocking
    /// row) until it can be added.
    fn main_loop(
        &mut self,
        prob: &Problem,
        settings: &Settings,
        cap: usize,
    ) -> Result<(), SolveError> {
        let n = self.n();
        while let Some(p) = self.most_violated(prob, settings) {
            self.ensure_j();
            // Multiplier the entering row has gathered so far.
            let mut u_p = 0.0;
            loop {
                self.check_cap(cap)?;
                let q = self.state.n_active;
                let dependent = self.step_direction(prob, settings, p);
                let step = self.step_length();
                let slack = self.normal_dot_x(prob, p) - rhs(prob, p);
                if dependent {
                    // z = 0: only a dual step is possible.
                    let Some(block) = step.block else {
                        return Err(self.infeasible(prob, settings, p));
                    };
                    self.move_multipliers(step.t1, &mut u_p);
                    self.drop_constraint(block);
                    self.state.iterations += 1;
                    continue;
                }
                // Full step: the slack of p goes to zero. z' n_p = d[q]^2 exactly.
                let dq = self.d[q];
                let t2 = -slack / (dq * dq);
                let full = t2 <= step.t1;
                let t = if full { t2 } else { step.t1 };
                // x += t z with z = d[q] J[:, q].
                axpy(t * dq, &self.j[q * n..q * n + n], self.x);
                self.move_multipliers(t, &mut u_p);
                self.state.iterations += 1;
                if full {
                    self.add_constraint(p, u_p);
                    break;
                }
                match step.block {
                    Some(block) => self.drop_constraint(block),
                    // t2 not finite (underflow of d[q]^2): no sensible step exists.
                    None => {
                        return Err(SolveError::Inaccurate {
                            reason: Inaccuracy::StepUnderflow,
                        })
                    }
                }
            }
        }
        Ok(())
    }

    /// Picks the most violated row side, scaled by the row's norm; each side is tested
    /// against its own tolerance ([`PrimalTest`]). Active rows are not candidates.
    fn most_violated(&self, prob: &Problem, settings: &Settings) -> Option<Constraint> {
        let x = &*self.x;
        let test = self.primal_test(settings);
        let mut best: Option<Constraint> = None;
        let mut worst = 0.0;
        for i in 0..prob.mi() {
            if self.ineq_flags[i] & (LOWER | UPPER) != 0 {
                continue;
            }
            let (lo, hi) = (prob.l[i], prob.u[i]);
            let norm = self.ineq_norm[i];
            let cx = dot(self.c_row(prob, i), x);
            if has_lower(lo) && test.violated(lo - cx, lo, norm) {
                let v = scaled(lo - cx, norm);
                if v > worst {
                    worst = v;
                    best = Some(Constraint::IneqLower(i));
                }
            } else if has_upper(hi) && test.violated(cx - hi, hi, norm) {
                let v = scaled(cx - hi, norm);
                if v > worst {
                    worst = v;
                    best = Some(Constraint::IneqUpper(i));
                }
            }
        }
        if self.state.finite_bounds {
            for (j, &xj) in x.iter().enumerate().take(self.n()) {
                if self.bound_flags[j] & (LOWER | UPPER) != 0 {
                    continue;
                }
                let (lo, hi) = (prob.lb[j], prob.ub[j]);
                if has_lower(lo) && test.violated(lo - xj, lo, 1.0) {
                    if lo - xj > worst {
                        worst = lo - xj;
                        best = Some(Constraint::BoundLower(j));
                    }
                } else if has_upper(hi) && test.violated(xj - hi, hi, 1.0) && xj - hi > worst {
                    worst = xj - hi;
                    best = Some(Constraint::BoundUpper(j));
                }
            }
        }
        best
    }

    /// `d = J' n_p`, rotated so that `d[q]` carries its whole part outside the active span
    /// (`J`'s trailing columns rotated alike), and `rv = R^-1 d[0..q]`. Returns whether
    /// `n_p` depends on the active rows: the one notion of "zero" used for both the step
    /// and the add, so a full step is always followed by an add that succeeds.
    fn step_direction(&mut self, prob: &Problem, settings: &Settings, p: Constraint) -> bool {
        let n = self.n();
        let q = self.state.n_active;
        self.compute_d(prob, p);
        let dnorm = norm2(&self.d[..n]);
        rotate_into_first(self.dim, self.d, self.j, q);
        let dependent = q >= n || !(self.d[q].abs() > settings.dependency_tolerance * dnorm);
        self.dual_step[..q].copy_from_slice(&self.d[..q]);
        back_substitute(self.dim, self.r, q, self.dual_step);
        dependent
    }

    /// Ratio test over the active inequalities with `rv_j > 0` (never the equalities): the
    /// longest step that keeps their multipliers nonnegative.
    fn step_length(&self) -> Step {
        let mut t1 = f64::INFINITY;
        let mut block = None;
        for k in 0..self.state.n_active {
            if self.active[k].is_equality() || !(self.dual_step[k] > 0.0) {
                continue;
            }
            let ratio = (self.lambda[k] / self.dual_step[k]).max(0.0);
            if ratio < t1 {
                t1 = ratio;
                block = Some(k);
            }
        }
        Step { t1, block }
    }

    /// `u -= t rv` on the active rows (inequalities kept >= 0), `u_p += t`.
    fn move_multipliers(&mut self, t: f64, u_p: &mut f64) {
        for k in 0..self.state.n_active {
            let v = self.lambda[k] - t * self.dual_step[k];
            self.lambda[k] = if self.active[k].is_equality() {
                v
            } else {
                v.max(0.0)
            };
        }
        *u_p += t;
    }

    /// Appends `p` to the active set; `d[0..=q]` (from `step_direction`) is its column of R.
    fn add_constraint(&mut self, p: Constraint, u_p: f64) {
        let n = self.n();
        let q = self.state.n_active;
        self.r[q * n..q * n + q + 1].copy_from_slice(&self.d[..q + 1]);
        self.active[q] = p;
        self.lambda[q] = u_p;
        self.state.n_active = q + 1;
        self.set_flag(p, true);
    }

    /// Removes active entry `k` (an inequality) and restores `R` to triangular form.
    fn drop_constraint(&mut self, k: usize) {
        let q = self.state.n_active;
        let c = self.active[k];
        self.set_flag(c, false);
        drop_column(self.dim, self.r, self.j, q, k);
        for i in k..q - 1 {
            self.active[i] = self.active[i + 1];
            self.lambda[i] = self.lambda[i + 1];
        }
        self.state.n_active = q - 1;
    }

    /// Adds a row without moving `x` (phase 1: equalities and warm-start rows). Returns
    /// false, changing nothing in the active set, if it depends on the active rows.
    fn add_forced(&mut self, prob: &Problem, settings: &Settings, c: Constraint) -> bool {
        self.ensure_j();
        let dependent = self.step_direction(prob, settings, c);
        if dependent {
            return false;
        }
        self.add_constraint(c, 0.0);
        self.state.iterations += 1;
        true
    }

    fn add_warm_row(&mut self, prob: &Problem, settings: &Settings, c: Constraint) -> bool {
        let usable = match c {
            Constraint::Equality(_) => false,
            Constraint::IneqLower(i) => has_lower(prob.l[i]),
            Constraint::IneqUpper(i) => has_upper(prob.u[i]),
            Constraint::BoundLower(j) => prob.has_bounds() && has_lower(prob.lb[j]),
            Constraint::BoundUpper(j) => prob.has_bounds() && has_upper(prob.ub[j]),
        };
        if !usable || self.flag(c) & (LOWER | UPPER) != 0 || self.state.n_active >= self.n() {
            return false;
        }
        self.add_forced(prob, settings, c)
    }

    /// `x` and `u` for the current active set held as equalities:
    /// `x = J1 R^-T b_A - J2 J2' q`, `u = R^-1 (R^-T b_A + J1' q)`.
    fn solve_on_active_set(&mut self, prob: &Problem) {
        let n = self.n();
        let q = self.state.n_active;
        // w = R^-T b_A (forward substitution with R'), into rv.
        for k in 0..q {
            let col = &self.r[k * n..k * n + k];
            let s = rhs(prob, self.active[k]) - dot(col, &self.dual_step[..k]);
            self.dual_step[k] = s / self.r[k * n + k];
        }
        if !self.state.j_formed {
            return self.solve_on_equalities(prob);
        }
        // g = J' q, into d.
        for i in 0..n {
            self.d[i] = dot(&self.j[i * n..i * n + n], prob.q);
        }
        self.x[..n].fill(0.0);
        for i in 0..n {
            let coef = if i < q { self.dual_step[i] } else { -self.d[i] };
            if coef != 0.0 {
                axpy(coef, &self.j[i * n..i * n + n], &mut self.x[..n]);
            }
        }
        for k in 0..q {
            self.lambda[k] = self.dual_step[k] + self.d[k];
        }
        back_substitute(self.dim, self.r, q, self.lambda);
    }

    /// `solve_on_active_set` while `J = J0 Q` is still implicit (only equalities active, `Q`
    /// the product of the Householder reflectors stored below `R`'s diagonal). Expects
    /// `rv[0..q] = R^-T b_A`.
    fn solve_on_equalities(&mut self, prob: &Problem) {
        let n = self.n();
        let q = self.state.n_active;
        // g = Q' J0' q, into d.
        self.d[..n].copy_from_slice(&prob.q[..n]);
        forward_solve(self.dim, self.chol, self.d);
        for k in 0..q {
            apply_reflector(&self.r[k * n..k * n + n], self.tau[k], k, self.d);
        }
        for k in 0..q {
            self.lambda[k] = self.dual_step[k] + self.d[k];
        }
        back_substitute(self.dim, self.r, q, self.lambda);
        // x = J0 Q (w; -g2).
        self.d[..q].copy_from_slice(&self.dual_step[..q]);
        for v in &mut self.d[q..n] {
            *v = -*v;
        }
        for k in (0..q).rev() {
            apply_reflector(&self.r[k * n..k * n + n], self.tau[k], k, self.d);
        }
        self.x[..n].copy_from_slice(&self.d[..n]);
        backward_solve(self.dim, self.chol, self.x);
    }

    /// Phase 1: the equality rows, as a left-looking Householder QR of `B = J0' A'` — the
    /// same `R` the one-at-a-time adds would build, at lower cost, and without touching `J`:
    /// [`Work::form_j`] applies the reflectors to `J` when an inequality first needs it. A row
    /// whose part outside the span of the rows before it is below `dependency_tolerance` of
    /// its length is skipped (flagged, checked for consistency afterwards).
    fn add_equalities(&mut self, prob: &Problem, settings: &Settings) {
        let n = self.n();
        let mut q = 0;
        self.state.j_formed = false;
        for i in 0..prob.me() {
            if q >= n {
                // n independent rows already: every further one depends on them.
                self.eq_flags[i] |= SKIPPED;
                continue;
            }
            let a = self.a_row(prob, i);
            let (done, rest) = self.r.split_at_mut(q * n);
            let col = &mut rest[..n];
            col.copy_from_slice(a);
            forward_solve(self.dim, self.chol, col);
            let norm = norm2(col);
            for k in 0..q {
                apply_reflector(&done[k * n..k * n + n], self.tau[k], k, col);
            }
            let tail = norm2(&col[q..]);
            if !(tail > settings.dependency_tolerance * norm) {
                self.eq_flags[i] |= SKIPPED;
                continue;
            }
            self.tau[q] = make_reflector(&mut col[q..], tail);
            self.active[q] = Constraint::Equality(i);
            self.lambda[q] = 0.0;
            self.eq_flags[i] |= LOWER | UPPER;
            self.state.iterations += 1;
            q += 1;
        }
        self.state.n_active = q;
    }

    /// `J = J0 H_0 H_1 ... H_{q-1}`: makes the equality phase's `J` explicit, so that
    /// `J' N_A = [R; 0]` holds for the GI steps.
    fn ensure_j(&mut self) {
        if self.state.j_formed {
            return;
        }
        let n = self.n();
        invert_factor(self.dim, self.chol, self.j);
        for k in 0..self.state.n_active {
            let v = &self.r[k * n..k * n + n];
            let tau = self.tau[k];
            // w = J[:, k..] v (v[k] = 1 implicitly), then J[:, c] -= tau v_c w.
            self.d[..n].copy_from_slice(&self.j[k * n..k * n + n]);
            for c in k + 1..n {
                axpy(v[c], &self.j[c * n..c * n + n], &mut self.d[..n]);
            }
            axpy(-tau, &self.d[..n], &mut self.j[k * n..k * n + n]);
            for c in k + 1..n {
                axpy(-tau * v[c], &self.d[..n], &mut self.j[c * n..c * n + n]);
            }
        }
        self.state.j_formed = true;
    }

    fn most_negative_multiplier(&self) -> Option<usize> {
        let mut best = None;
        let mut worst = 0.0;
        for k in 0..self.state.n_active {
            if !self.active[k].is_equality() && self.lambda[k] < worst {
                worst = self.lambda[k];
                best = Some(k);
            }
        }
        best
    }

    /// A dependent equality must hold at the solution of the others; if not, the equalities
    /// are inconsistent and the dependency itself is the certificate.
    fn check_skipped_equalities(
        &mut self,
        prob: &Problem,
        settings: &Settings,
    ) -> Result<(), SolveError> {
        let test = self.primal_test(settings);
        for i in 0..prob.me() {
            if self.eq_flags[i] & SKIPPED == 0 {
                continue;
            }
            let res = dot(self.a_row(prob, i), self.x) - prob.b[i];
            if test.violated(res.abs(), prob.b[i], self.eq_norm[i]) {
                // Recompute d and rv for this row against the current active set.
                self.ensure_j();
                self.step_direction(prob, settings, Constraint::Equality(i));
                return Err(self.infeasible(prob, settings, Constraint::Equality(i)));
            }
        }
        Ok(())
    }

    /// Builds the Farkas certificate for `p` being dependent on the active rows with
    /// `n_p = N_A dual_step` and `dual_step_j <= 0` on the active inequalities: GI
    /// multipliers `1` on `p` and `-dual_step_j` on the active rows, written in the output
    /// sign convention and scaled to a largest entry of 1. Infeasible only if it verifies.
    fn infeasible(&mut self, prob: &Problem, settings: &Settings, p: Constraint) -> SolveError {
        self.y_eq[..prob.me()].fill(0.0);
        self.y_ineq[..prob.mi()].fill(0.0);
        let n = self.n();
        self.y_bounds[..n].fill(0.0);
        // For an equality, orient the certificate so that its support value is negative.
        let sign = match p {
            Constraint::Equality(i) if dot(self.a_row(prob, i), self.x) > prob.b[i] => -1.0,
            _ => 1.0,
        };
        let mut largest = 1.0f64;
        for k in 0..self.state.n_active {
            largest = largest.max(self.dual_step[k].abs());
        }
        let inv = 1.0 / largest;
        self.put_multiplier(p, sign * inv);
        for k in 0..self.state.n_active {
            let c = self.active[k];
            self.put_multiplier(c, -sign * self.dual_step[k] * inv);
        }
        if self.certificate_holds(prob, settings) {
            SolveError::Infeasible { row: p }
        } else {
            // The "contradiction" is within the tolerances (or overflow): do not claim
            // infeasibility.
            SolveError::Inaccurate {
                reason: Inaccuracy::Certificate,
            }
        }
    }

    /// Checks the certificate in `y_*` as a user would: `A'y_eq + C'y_ineq + y_bounds = 0`
    /// to `eps_rel` of its terms, and a support value below `-sum |y_i| (eps_abs + eps_rel
    /// |side_i|)`, so that no point is within the primal tolerance of every row.
    fn certificate_holds(&mut self, prob: &Problem, settings: &Settings) -> bool {
        let n = self.n();
        self.d[..n].fill(0.0);
        self.dual_step[..n].fill(0.0);
        let mut support = 0.0;
        let mut allowance = 0.0;
        let mut side_term = |side: f64, y: f64| {
            if y != 0.0 {
                support += side * y;
                allowance += y.abs() * (settings.eps_abs + settings.eps_rel * side.abs());
            }
        };
        for k in 0..prob.me() {
            let y = self.y_eq[k];
            add_row_term(self.a_row(prob, k), y, self.d, self.dual_step);
            side_term(prob.b[k], y);
        }
        for k in 0..prob.mi() {
            let y = self.y_ineq[k];
            add_row_term(self.c_row(prob, k), y, self.d, self.dual_step);
            side_term(if y > 0.0 { prob.u[k] } else { prob.l[k] }, y);
        }
        for j in 0..n {
            let y = self.y_bounds[j];
            self.d[j] += y;
            self.dual_step[j] += y.abs();
            side_term(
                if y > 0.0 {
                    prob.upper_bound(j)
                } else {
                    prob.lower_bound(j)
                },
                y,
            );
        }
        let mut res = 0.0f64;
        let mut scale = 0.0f64;
        for i in 0..n {
            res = res.max(self.d[i].abs());
            scale = scale.max(self.dual_step[i]);
        }
        all_finite(&self.d[..n])
            && support.is_finite()
            && res <= settings.eps_rel * scale
            && support < -allowance
    }

    /// Writes GI multiplier `lambda` of `c` into the output arrays (qp-json sign convention).
    fn put_multiplier(&mut self, c: Constraint, lambda: f64) {
        match c {
            Constraint::Equality(i) => self.y_eq[i] = -lambda,
            Constraint::IneqLower(i) => self.y_ineq[i] = -lambda,
            Constraint::IneqUpper(i) => self.y_ineq[i] = lambda,
            Constraint::BoundLower(j) => self.y_bounds[j] = -lambda,
            Constraint::BoundUpper(j) => self.y_bounds[j] = lambda,
        }
    }

    /// Output multipliers, objective, and the KKT check.
    fn finish(&mut self, prob: &Problem, settings: &Settings) -> Result<(), SolveError> {
        let n = self.n();
        for k in 0..self.state.n_active {
            let (c, lambda) = (self.active[k], self.lambda[k]);
            self.put_multiplier(c, lambda);
            // An active bound holds exactly (it is off by rounding otherwise).
            match c {
                Constraint::BoundLower(j) => self.x[j] = prob.lb[j],
                Constraint::BoundUpper(j) => self.x[j] = prob.ub[j],
                _ => {}
            }
        }
        // Stationarity residual (into d) and the sum of absolute terms (into dual_step); Px
        // first, which also gives the objective.
        let mut objective = 0.0;
        for i in 0..n {
            let row = &prob.p[i * n..i * n + n];
            let px = dot(row, self.x);
            let abs: f64 = row
                .iter()
                .zip(self.x.iter())
                .map(|(a, b)| (a * b).abs())
                .sum();
            objective += self.x[i] * (0.5 * px + prob.q[i]);
            self.d[i] = px + prob.q[i];
            self.dual_step[i] = abs + prob.q[i].abs();
        }
        self.state.objective = objective;
        // A NaN or infinity anywhere in the answer is never "optimal" (folds with `max`
        // below would silently drop a NaN).
        let finite = all_finite(&self.x[..n])
            && all_finite(&self.y_eq[..prob.me()])
            && all_finite(&self.y_ineq[..prob.mi()])
            && all_finite(&self.y_bounds[..n])
            && objective.is_finite();
        if !finite {
            return Err(SolveError::Inaccurate {
                reason: Inaccuracy::NonFinite,
            });
        }
        if !settings.verify {
            return Ok(());
        }
        for k in 0..prob.me() {
            add_row_term(self.a_row(prob, k), self.y_eq[k], self.d, self.dual_step);
        }
        for k in 0..prob.mi() {
            add_row_term(self.c_row(prob, k), self.y_ineq[k], self.d, self.dual_step);
        }
        for j in 0..n {
            let y = self.y_bounds[j];
            self.d[j] += y;
            self.dual_step[j] += y.abs();
        }
        let res = self.d[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = self.dual_step[..n].iter().fold(0.0f64, |m, v| m.max(*v));
        let stationarity = if res == 0.0 {
            0.0
        } else {
            res / (settings.eps_abs + settings.eps_rel * scale)
        };
        let primal = self.primal_residual(prob, settings);
        if stationarity <= 1.0 && primal <= 1.0 {
            Ok(())
        } else {
            Err(SolveError::Inaccurate {
                reason: Inaccuracy::Kkt {
                    stationarity,
                    primal,
                },
            })
        }
    }

    /// The primal test of the current iterate (see [`PrimalTest`]).
    fn primal_test(&self, settings: &Settings) -> PrimalTest {
        PrimalTest::new(settings, norm2(&self.x[..self.n()]), self.state.x_scale)
    }

    /// Largest violation of any row side, and largest distance of an active row from its
    /// side (complementarity), each over its tolerance: at most 1 passes.
    fn primal_residual(&self, prob: &Problem, settings: &Settings) -> f64 {
        let x = &self.x[..self.n()];
        if !all_finite(x) {
            return f64::INFINITY;
        }
        let test = self.primal_test(settings);
        let mut worst = 0.0f64;
        for k in 0..self.state.n_active {
            let c = self.active[k];
            let norm = match c {
                Constraint::Equality(i) => self.eq_norm[i],
                Constraint::IneqLower(i) | Constraint::IneqUpper(i) => self.ineq_norm[i],
                Constraint::BoundLower(_) | Constraint::BoundUpper(_) => 1.0,
            };
            let side = rhs(prob, c);
            worst = worst.max(test.ratio((self.normal_dot_x(prob, c) - side).abs(), side, norm));
        }
        for i in 0..prob.me() {
            let v = (dot(self.a_row(prob, i), x) - prob.b[i]).abs();
            worst = worst.max(test.ratio(v, prob.b[i], self.eq_norm[i]));
        }
        for i in 0..prob.mi() {
            let cx = dot(self.c_row(prob, i), x);
            let (lo, hi) = (prob.l[i], prob.u[i]);
            if has_lower(lo) {
                worst = worst.max(test.ratio(lo - cx, lo, self.ineq_norm[i]));
            }
            if has_upper(hi) {
                worst = worst.max(test.ratio(cx - hi, hi, self.ineq_norm[i]));
            }
        }
        if self.state.finite_bounds {
            for (j, &xj) in x.iter().enumerate() {
                let (lo, hi) = (prob.lb[j], prob.ub[j]);
                if has_lower(lo) {
                    worst = worst.max(test.ratio(lo - xj, lo, 1.0));
                }
                if has_upper(hi) {
                    worst = worst.max(test.ratio(xj - hi, hi, 1.0));
                }
            }
        }
        worst
    }

    /// `d = J' n_c` for the GI normal of `c`.
    fn compute_d(&mut self, prob: &Problem, c: Constraint) {
        let n = self.n();
        let (row, sign) = match c {
            Constraint::Equality(i) => (Some(self.a_row(prob, i)), 1.0),
            Constraint::IneqLower(i) => (Some(self.c_row(prob, i)), 1.0),
            Constraint::IneqUpper(i) => (Some(self.c_row(prob, i)), -1.0),
            Constraint::BoundLower(_) => (None, 1.0),
            Constraint::BoundUpper(_) => (None, -1.0),
        };
        match (row, c) {
            (Some(row), _) => {
                for i in 0..n {
                    self.d[i] = sign * dot(&self.j[i * n..i * n + n], row);
                }
            }
            (None, Constraint::BoundLower(j) | Constraint::BoundUpper(j)) => {
                // J' e_j is row j of J.
                for i in 0..n {
                    self.d[i] = sign * self.j[i * n + j];
                }
            }
            _ => unreachable!(),
        }
    }

    /// `n_c' x` for the GI normal of `c`.
    #[inline]
    fn normal_dot_x(&self, prob: &Problem, c: Constraint) -> f64 {
        let x = &self.x[..self.n()];
        match c {
            Constraint::Equality(i) => dot(self.a_row(prob, i), x),
            Constraint::IneqLower(i) => dot(self.c_row(prob, i), x),
            Constraint::IneqUpper(i) => -dot(self.c_row(prob, i), x),
            Constraint::BoundLower(j) => x[j],
            Constraint::BoundUpper(j) => -x[j],
        }
    }

    fn flag(&self, c: Constraint) -> u8 {
        match c {
            Constraint::Equality(i) => self.eq_flags[i],
            Constraint::IneqLower(i) | Constraint::IneqUpper(i) => self.ineq_flags[i],
            Constraint::BoundLower(j) | Constraint::BoundUpper(j) => self.bound_flags[j],
        }
    }

    fn set_flag(&mut self, c: Constraint, on: bool) {
        let (slot, bit) = match c {
            Constraint::Equality(i) => (&mut self.eq_flags[i], LOWER | UPPER),
            Constraint::IneqLower(i) => (&mut self.ineq_flags[i], LOWER),
            Constraint::IneqUpper(i) => (&mut self.ineq_flags[i], UPPER),
            Constraint::BoundLower(j) => (&mut self.bound_flags[j], LOWER),
            Constraint::BoundUpper(j) => (&mut self.bound_flags[j], UPPER),
        };
        if on {
            *slot |= bit;
        } else {
            *slot &= !bit;
        }
    }
}

/// The primal test of a row side: violated when it is off by more than
/// `eps_abs + eps_rel (|side| + |row| |x|) + ROUNDING |row| x_scale` (see [`Settings`]; the
/// last term is the rounding of iterates computed from the objective's natural length
/// `x_scale`, see [`natural_length`]).
#[derive(Clone, Copy, Debug)]
struct PrimalTest {
    abs: f64,
    rel: f64,
    /// The part proportional to the row's norm.
    per_norm: f64,
}

impl PrimalTest {
    fn new(settings: &Settings, xnorm: f64, x_scale: f64) -> Self {
        PrimalTest {
            abs: settings.eps_abs,
            rel: settings.eps_rel,
            per_norm: settings.eps_rel * xnorm + ROUNDING * x_scale,
        }
    }

    #[inline]
    fn tolerance(&self, side: f64, norm: f64) -> f64 {
        self.abs + self.rel * side.abs() + norm * self.per_norm
    }

    /// Whether a side that is off by `violation` fails the test.
    #[inline]
    fn violated(&self, violation: f64, side: f64, norm: f64) -> bool {
        violation > self.tolerance(side, norm)
    }

    /// `violation` over its tolerance (0 when not violated at all).
    #[inline]
    fn ratio(&self, violation: f64, side: f64, norm: f64) -> f64 {
        if violation <= 0.0 {
            0.0
        } else {
            violation / self.tolerance(side, norm)
        }
    }
}

/// The objective's natural length `|q|_inf / (max |P_ii| + shift)`: how far the
/// unconstrained minimum lies for a well-conditioned `P` (shifted by the proximal weight when
/// `P` is semidefinite), and so the size the iterates are computed from.
fn natural_length(dim: impl Dim, prob: &Problem, shift: f64) -> f64 {
    let pmax = max_diagonal(dim, prob.p) + shift;
    let qmax = prob.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if pmax > 0.0 {
        qmax / pmax
    } else {
        0.0
    }
}

/// The curvature the proximal weight is scaled to: the larger of `max |P_ii|` and `|q|_inf`
/// over the length the rows' sides set (`max |side| / |row|` over the finite sides and
/// bounds). For an LP-like problem (`P` tiny next to `q` and the rows) a weight scaled to
/// `P` alone would put each proximal step's unconstrained minimum astronomically far away,
/// and its rounding into the answer (fuzz defect D9).
fn curvature_scale(prob: &Problem, pmax: f64) -> f64 {
    let n = prob.n;
    let mut length = 0.0f64;
    let mut side = |value: f64, norm: f64| {
        if value.abs() < crate::problem::INFINITY_BOUND && norm > 0.0 {
            let v = value.abs() / norm;
            if v.is_finite() {
                length = length.max(v);
            }
        }
    };
    for i in 0..prob.me() {
        side(prob.b[i], norm2(&prob.a[i * n..i * n + n]));
    }
    for i in 0..prob.mi() {
        let norm = norm2(&prob.c[i * n..i * n + n]);
        side(prob.l[i], norm);
        side(prob.u[i], norm);
    }
    for j in 0..prob.lb.len().min(prob.ub.len()) {
        side(prob.lb[j], 1.0);
        side(prob.ub[j], 1.0);
    }
    let qmax = prob.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if length > 0.0 && (qmax / length).is_finite() {
        pmax.max(qmax / length)
    } else {
        pmax
    }
}

#[inline]
fn scaled(violation: f64, norm: f64) -> f64 {
    if norm > 0.0 {
        violation / norm
    } else {
        f64::INFINITY
    }
}

fn add_row_term(row: &[f64], y: f64, res: &mut [f64], abs: &mut [f64]) {
    if y == 0.0 {
        return;
    }
    for ((r, a), &v) in res.iter_mut().zip(abs.iter_mut()).zip(row) {
        *r += v * y;
        *a += (v * y).abs();
    }
}

/// GI right-hand side `b_c` of `c`.
#[inline]
pub(crate) fn rhs(prob: &Problem, c: Constraint) -> f64 {
    match c {
        Constraint::Equality(i) => prob.b[i],
        Constraint::IneqLower(i) => prob.l[i],
        Constraint::IneqUpper(i) => -prob.u[i],
        Constraint::BoundLower(j) => prob.lb[j],
        Constraint::BoundUpper(j) => -prob.ub[j],
    }
}

/// Every row a warm start names must exist.
fn check_rows(prob: &Problem, list: &[Constraint]) -> Result<(), InputError> {
    for (index, &c) in list.iter().enumerate() {
        let ok = match c {
            Constraint::Equality(i) => i < prob.me(),
            Constraint::IneqLower(i) | Constraint::IneqUpper(i) => i < prob.mi(),
            Constraint::BoundLower(j) | Constraint::BoundUpper(j) => j < prob.n,
        };
        if !ok {
            return Err(InputError {
                field: Field::ActiveSet,
                index,
                kind: InputErrorKind::NoSuchRow,
            });
        }
    }
    Ok(())
}
