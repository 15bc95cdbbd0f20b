//! The algorithm box: Goldfarb and Idnani's dual active-set method.
//!
//! Constraints are handled GI-style as `n_p' x >= b_p` (equalities as `n_p' x = b_p`): the
//! lower side of `C[i]` is `(C[i], l[i])`, the upper side `(-C[i], -u[i])`, bounds likewise
//! with unit vectors that are never formed. The state between steps is an *S-pair*: `x`
//! minimises the objective on the active rows held as equalities, and the active
//! inequalities' multipliers `lambda` are nonnegative. `J` and `R` satisfy
//! `J' N_A = [R; 0]` and `J J' = P^-1`.
//!
//! `J` is never formed whole. With `P = U'U` and the equalities' Householder QR
//! `U^-T A_E' = Q [R_E; 0]`, it is `J = U^-1 Q diag(I, J_r)`: the leading `n_eq` columns
//! span the equalities and never change (equalities are never dropped), and the inequality
//! phase works in the null space of the equalities, on the small `(n - n_eq)`-square `J_r`
//! (identity when the first inequality enters). `J' n_p` is then a forward solve with `U`,
//! the reflectors, and a product with `J_r`; a step direction the same in reverse. On the
//! paper's non-sequential QP (38 variables, 24 equalities) this replaces a 38 x 38 `J` by a
//! 14 x 14 one.
//!
//! One call of [`Work::solve`]:
//! 1. factor `P` (unless reused);
//! 2. on a cold start ([`Settings::normal_equations`]), `x, lambda` of the equalities by
//!    their normal equations ([`Work::equalities_by_normal`]): with `B = U^-T A'`, a
//!    Cholesky of `B'B` instead of the QR of `B` (with no equalities, the unconstrained
//!    minimiser `-P^-1 q`). If no row is violated at that `x`, go to
//!    step 6: the QR is never made. Otherwise the loop (step 5) starts from that `x` in
//!    the range space ([`Work::enter_range_space`]): no `J`, but `M = U^-T N_A = Q R`,
//!    `R` the Cholesky factor of `M'M` the normal equations left and `Q = M R^-1`; a row
//!    nearly dependent on the active ones there starts the solve over at step 3;
//! 3. else add the equalities (the QR), then `x, lambda` by [`Work::solve_on_active_set`];
//!    skipped dependent equalities must hold there, or the problem is infeasible;
//! 4. add a warm start's rows the same way, then drop any with a negative multiplier;
//! 5. loop: [`Work::most_violated`] picks `p`; [`Work::step_direction`],
//!    [`Work::step_length`], then [`Work::add_constraint`] or [`Work::drop_constraint`];
//! 6. multipliers to the output convention, objective, KKT check ([`Work::finish`]). A
//!    solve that fails after step 2 is made again from step 3 (the normal equations square
//!    the condition number; the QR does not).

use crate::kernels::Kernels;
use crate::problem::{has_lower, has_upper, Problem};
use crate::scalar::Real;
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
pub(crate) struct State<T> {
    /// What the last solve ended with.
    pub status: Status,
    /// Number of active rows (the leading part of `active`, `lambda`, and of `R`).
    pub n_active: usize,
    /// How many of them are equalities (the leading ones; the offset of `J_r`).
    pub n_eq: usize,
    pub iterations: usize,
    pub proximal_steps: usize,
    pub objective: T,
    /// `n` of the factorization held in `chol`, if any.
    pub factored_n: Option<usize>,
    /// Diagonal shift of that factorization (nonzero: the proximal outer loop is in use).
    pub shift: T,
    /// The objective's natural length (see [`natural_length`]): the size the iterates are
    /// computed from, so the scale of their rounding errors (see [`PrimalTest`]).
    pub x_scale: T,
    /// Whether any bound of the current problem is finite.
    pub finite_bounds: bool,
    /// Whether `ineq_norm` holds the norms of this solve's rows of `C` (made on first use:
    /// [`Work::need_ineq_norms`]).
    pub ineq_norms: bool,
    /// Whether `j` holds `J_r` (false until an inequality first needs it: identity then).
    pub j_formed: bool,
    /// Whether the last solve took `x` and the equalities' multipliers from their normal
    /// equations ([`Settings::normal_equations`]) rather than from the QR.
    pub by_normal_equations: bool,
    /// Whether the inequality phase runs in the range space (after the normal equations):
    /// with `M = [m_1 .. m_q]` the active rows' `m_i = U^-T n_i`, `R` satisfies `R'R =
    /// M'M`, and `j` holds as rows the columns of `M`, or (`basis`) those of `Q` in `M = Q
    /// R`; no `J` (see [`Work::enter_range_space`]).
    pub range_space: bool,
    /// Whether the range space keeps `Q` rather than `M` ([`Work::enter_range_space`]).
    pub basis: bool,
    /// Whether `ineq_value` is `C x` at the current `x`: the last scan found no row
    /// violated and `x` has not moved since, so the final check needs no product of its own.
    pub ineq_value_at_x: bool,
    /// How many leading entries of `r_reciprocals` are the reciprocals of `R`'s diagonal,
    /// all finite ([`diagonal_reciprocals`] makes only the rest). An add leaves the leading
    /// columns of `R` as they are; a drop of entry `k` keeps `k` of them; anything else that
    /// writes `R` (the QR, the normal equations, the range space's entry, a new solve)
    /// keeps none.
    pub reciprocals_valid: usize,
    /// `(n, me, mi)` of the last problem, so the solution view knows its lengths.
    pub dims: (usize, usize, usize),
}

impl<T: Real> Default for State<T> {
    fn default() -> Self {
        State {
            status: Status::Unsolved,
            n_active: 0,
            n_eq: 0,
            iterations: 0,
            proximal_steps: 0,
            objective: T::ZERO,
            factored_n: None,
            shift: T::ZERO,
            x_scale: T::ZERO,
            finite_bounds: false,
            ineq_norms: false,
            j_formed: false,
            by_normal_equations: false,
            range_space: false,
            basis: false,
            ineq_value_at_x: false,
            reciprocals_valid: 0,
            dims: (0, 0, 0),
        }
    }
}

/// The one entry point both front-ends call: solves `prob` in `workspace` and labels the
/// solution with its status.
pub(crate) fn solve_with<'s, T: Real, S: Sizes<T>>(
    workspace: &'s mut Workspace<T, S>,
    prob: &Problem<T>,
    settings: &Settings<T>,
    warm: &WarmStart,
) -> Result<Solution<'s, T>, SolveError> {
    let result = {
        let mut work = workspace.work(prob.n, Kernels::for_problem::<T>(settings.simd, prob.n));
        work.state.dims = (prob.n, prob.me(), prob.mi());
        let result = work.solve(prob, settings, warm);
        work.state.status = Status::of(&result);
        result
    };
    result.map(|()| workspace.solution())
}

/// The solver's scratch, borrowed from a front-end's workspace. Every slice is at least as
/// long as the problem needs; matrices use the problem's `n` as their stride.
pub(crate) struct Work<'w, T> {
    /// Number of variables of the problem being solved.
    pub n: usize,
    /// The kernels, on the instruction set of this solve.
    pub k: Kernels,
    /// The Cholesky factor `U` of `P` (`P = U'U`), row-major upper triangle with the
    /// diagonal stored as reciprocals; kept between solves for `reuse_factorization`.
    pub chol: &'w mut [T],
    /// `J_r`, the reduced factor of the inequality phase, column-major with stride
    /// `n - n_eq`; after it, the equality reflectors as whole rows (`build_reflectors`).
    pub j: &'w mut [T],
    /// `R`, column-major with stride `n`; below the diagonal of the equality columns, the
    /// Householder vectors of `Q`.
    pub r: &'w mut [T],
    pub x: &'w mut [T],
    /// `J' n_p` for the row being added; scratch elsewhere.
    pub d: &'w mut [T],
    /// `R^-1 d[0..k]` (`k` active rows): how the active multipliers change per unit step;
    /// scratch elsewhere.
    pub dual_step: &'w mut [T],
    /// Multipliers of the active rows (GI sign: >= 0 for inequalities).
    pub lambda: &'w mut [T],
    /// Scratch of length `n` (the primal step direction, among others).
    pub tmp: &'w mut [T],
    /// The active rows, in the order they were added.
    pub active: &'w mut [Constraint],
    /// A copy of the previous active set, for `InitialActiveSet::Previous`.
    pub prev_active: &'w mut [Constraint],
    /// Per variable: which bound is active.
    pub bound_flags: &'w mut [u8],
    /// Output multipliers of the bounds (qp-json sign).
    pub y_bounds: &'w mut [T],
    /// `q - rho x_k` and `x_k` for the proximal outer loop.
    pub q_shift: &'w mut [T],
    pub x_prev: &'w mut [T],
    /// Householder coefficients of the equality phase.
    pub tau: &'w mut [T],
    /// The reciprocals of `R`'s diagonal, made where missing before each use
    /// ([`diagonal_reciprocals`], [`State::reciprocals_valid`]).
    pub r_reciprocals: &'w mut [T],
    /// Per equality row: active, or skipped as dependent.
    pub eq_flags: &'w mut [u8],
    /// Scratch per equality row (which rows became columns of `R`; `A x`).
    pub eq_accepted: &'w mut [bool],
    pub eq_value: &'w mut [T],
    /// 2-norms of the rows of `A`.
    pub eq_norm: &'w mut [T],
    /// Output multipliers of the equalities.
    pub y_eq: &'w mut [T],
    /// Per inequality row: which side is active.
    pub ineq_flags: &'w mut [u8],
    /// `C x` at the current iterate (refreshed where it is read).
    pub ineq_value: &'w mut [T],
    /// 2-norms of the rows of `C`, made when first needed ([`Work::need_ineq_norms`]).
    pub ineq_norm: &'w mut [T],
    /// Output multipliers of the inequality rows (qp-json sign).
    pub y_ineq: &'w mut [T],
    pub state: &'w mut State<T>,
}

/// Rounding allowance of the primal tests, in units of the objective's natural length:
/// `1e3 eps`, but never above `eps_rel` (in f32, `1e3 eps` is 1.2e-4, which would let a
/// row's violation pass at ten times the relative tolerance).
fn rounding<T: Real>(eps_rel: T) -> T {
    (T::from_f64(1e3) * T::EPSILON).min(T::from_f64(4.0) * eps_rel)
}

/// How the main loop ended without an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Loop {
    /// No row is violated: `x` and the multipliers are the answer.
    Done,
    /// (Range space only.) A row nearly dependent on the active ones: the solve is to be
    /// made again by the QR, which decides dependence at its own tolerance and builds the
    /// certificates.
    StartOver,
}

/// Result of the ratio test over the active inequalities.
struct Step<T> {
    /// Partial (dual) step length and the blocking active index, if any.
    t1: T,
    block: Option<usize>,
}

impl<T: Real> Work<'_, T> {
    #[inline(always)]
    fn a_row<'p>(&self, prob: &Problem<'p, T>, i: usize) -> &'p [T] {
        let n = self.n;
        &prob.a[i * n..i * n + n]
    }

    #[inline(always)]
    fn c_row<'p>(&self, prob: &Problem<'p, T>, i: usize) -> &'p [T] {
        let n = self.n;
        &prob.c[i * n..i * n + n]
    }

    /// Size of the reduced space of the inequality phase, `n - n_eq`.
    #[inline(always)]
    fn nr(&self) -> usize {
        self.n - self.state.n_eq
    }

    /// Solves `prob` (already checked to fit the workspace).
    pub(crate) fn solve(
        &mut self,
        prob: &Problem<T>,
        settings: &Settings<T>,
        warm: &WarmStart,
    ) -> Result<(), SolveError> {
        let n = self.n;
        settings.validate()?;
        let reuse = warm.reuse_factorization && self.state.factored_n == Some(n);
        self.k.validate(prob, !reuse)?;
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
        self.state.proximal_steps = 0;
        if !reuse {
            self.factor(prob, settings)?;
        }
        self.start_over(prob);
        let cap = settings.iteration_cap(n, prob.me(), prob.mi());
        let result = self.attempt(prob, settings, warm.active_set, n_prev, cap, true);
        if result.is_err() && self.state.by_normal_equations {
            // Whatever failed after the normal equations (the final check, most likely, on
            // a problem too ill-conditioned for them) is made again by the QR alone.
            self.start_over(prob);
            return self.attempt(prob, settings, warm.active_set, n_prev, cap, false);
        }
        result
    }

    /// An empty active set and no multipliers, before phase 2 (and again when a solve by
    /// the normal equations is made again by the QR).
    fn start_over(&mut self, prob: &Problem<T>) {
        self.state.iterations = 0;
        self.state.n_active = 0;
        self.state.n_eq = 0;
        self.state.by_normal_equations = false;
        self.state.range_space = false;
        self.reset(prob);
    }

    /// Phases 2-5, the normal equations allowed or not.
    fn attempt(
        &mut self,
        prob: &Problem<T>,
        settings: &Settings<T>,
        initial: InitialActiveSet,
        n_prev: usize,
        cap: usize,
        normal: bool,
    ) -> Result<(), SolveError> {
        if self.state.shift == T::ZERO {
            let normal = normal && settings.normal_equations;
            self.run(prob, settings, initial, n_prev, cap, normal)?;
        } else {
            self.proximal(prob, settings, initial, n_prev, cap)?;
        }
        self.finish(prob, settings)
    }

    /// Factors `P` into `chol`; falls back to `P + rho I` (proximal) when `P` is semidefinite.
    fn factor(&mut self, prob: &Problem<T>, settings: &Settings<T>) -> Result<(), SolveError> {
        let n = self.n;
        self.state.factored_n = None;
        let tol = T::from_f64(settings.pivot_tolerance);
        let not_convex = |(pivot, value): (usize, T)| SolveError::NotConvex {
            pivot,
            value: value.to_f64(),
        };
        match self.k.cholesky(prob.p, n, T::ZERO, self.chol, tol) {
            Ok(()) => self.state.shift = T::ZERO,
            Err(failed) => {
                let scale = max_diagonal(prob);
                if !(settings.proximal > 0.0 && scale > T::ZERO) {
                    return Err(not_convex(failed));
                }
                // Semidefinite up to rounding, or truly indefinite? The probe shift must
                // clear the pivot tolerance for a semidefinite P.
                let probe = (T::from_f64(100.0 * n as f64) * T::EPSILON)
                    .max(T::from_f64(10.0) * tol)
                    * scale;
                self.k
                    .cholesky(prob.p, n, probe, self.chol, tol)
                    .map_err(|_| not_convex(failed))?;
                let rho = T::from_f64(settings.proximal) * curvature_scale(&self.k, prob, scale);
                self.k
                    .cholesky(prob.p, n, rho, self.chol, tol)
                    .map_err(|_| not_convex(failed))?;
                self.state.shift = rho;
            }
        }
        self.state.factored_n = Some(n);
        Ok(())
    }

    /// Phases 2-4: equalities, warm-start rows, the main loop. With `normal`, the
    /// equalities by their normal equations first when the warm start lists no other row.
    fn run(
        &mut self,
        prob: &Problem<T>,
        settings: &Settings<T>,
        initial: InitialActiveSet,
        n_prev: usize,
        cap: usize,
        normal: bool,
    ) -> Result<(), SolveError> {
        let rows = match initial {
            InitialActiveSet::Empty => 0,
            InitialActiveSet::Previous => n_prev,
            InitialActiveSet::Given(list) => list.len(),
        };
        let warm_row = |work: &Self, k: usize| match initial {
            InitialActiveSet::Given(list) => list[k],
            _ => work.prev_active[k],
        };
        let only_equalities =
            (0..rows).all(|k| matches!(warm_row(self, k), Constraint::Equality(_)));
        if normal && only_equalities && self.equalities_by_normal(prob) {
            if rows > 0 {
                self.check_cap(cap)?;
            }
            let Some(p) = self.most_violated(prob, settings) else {
                return Ok(());
            };
            // The warm start lists no row beyond the equalities, all active already.
            self.enter_range_space(prob.me());
            match self.main_loop(prob, settings, cap, Some(p))? {
                Loop::Done => return Ok(()),
                Loop::StartOver => self.start_over(prob),
            }
        }
        self.add_equalities(prob, settings);
        self.solve_on_active_set(prob);
        self.check_skipped_equalities(prob, settings)?;

        // Warm start rows, then drop those whose multiplier came out negative. Every add and
        // drop counts toward the cap.
        let mut added = false;
        for k in 0..rows {
            let c = warm_row(self, k);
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
        // (Only the range space starts over; the QR's loop always ends `Done`.)
        self.main_loop(prob, settings, cap, None).map(|_| ())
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
        prob: &Problem<T>,
        settings: &Settings<T>,
        initial: InitialActiveSet,
        n_prev: usize,
        cap: usize,
    ) -> Result<(), SolveError> {
        let n = self.n;
        let rho = self.state.shift;
        let scale = max_diagonal(prob);
        let qnorm = self.k.max_abs(prob.q);
        // Borrow the two buffers out of `self` so a shifted problem can point at one of them.
        let q_shift = core::mem::take(&mut self.q_shift);
        let x_prev = core::mem::take(&mut self.x_prev);
        x_prev[..n].fill(T::ZERO);
        let mut result = Ok(());
        let mut converged = false;
        let (eps_abs, eps_rel) = (T::from_f64(settings.eps_abs), T::from_f64(settings.eps_rel));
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
                self.run(&shifted, settings, initial, n_prev, cap, false)
            } else {
                let k = self.state.n_active;
                self.prev_active[..k].copy_from_slice(&self.active[..k]);
                self.state.n_active = 0;
                self.reset(&shifted);
                self.run(
                    &shifted,
                    settings,
                    InitialActiveSet::Previous,
                    k,
                    cap,
                    false,
                )
            };
            self.state.proximal_steps = step + 1;
            if result.is_err() {
                break;
            }
            // The original problem's stationarity residual is rho (x_prev - x); d = x - x_prev
            // goes to x_prev for the moment.
            let mut dx = T::ZERO;
            let mut xmax = T::ZERO;
            for i in 0..n {
                let step_i = self.x[i] - x_prev[i];
                dx = dx.max(step_i.abs());
                xmax = xmax.max(self.x[i].abs());
                x_prev[i] = step_i;
            }
            let tol = eps_abs + eps_rel * (qnorm + scale * xmax);
            if rho * dx <= T::from_f64(0.01) * tol {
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
        self.state.x_scale = natural_length(&self.k, prob, self.state.shift);
        result
    }

    /// Whether `d` (a step between proximal iterates) is a certificate of unboundedness for
    /// `prob`: scaled to `|d|_inf = 1`, `|P d|_inf <= eps_rel max|P_ii|`, `q'd < -eps_rel
    /// sum |q_i d_i|`, `|A_i d| <= eps_rel |A_i|`, and `d` in the recession cone of every
    /// finite row side and bound to `eps_rel` of its row's norm. On success `x` holds the
    /// scaled direction, the multipliers are zero and the objective is `-inf`.
    fn unbounded_direction(
        &mut self,
        prob: &Problem<T>,
        settings: &Settings<T>,
        d: &mut [T],
    ) -> bool {
        let n = self.n;
        // (`ineq_value` and `x` are used for the direction.)
        self.state.ineq_value_at_x = false;
        let dmax = self.k.max_abs(&d[..n]);
        if !(dmax > T::ZERO && dmax.is_finite()) {
            return false;
        }
        let tol = T::from_f64(settings.eps_rel);
        let inv = T::ONE / dmax;
        self.need_ineq_norms(prob);
        let unit = &mut self.tmp[..n];
        for i in 0..n {
            unit[i] = d[i] * inv;
        }
        // Descent.
        let (mut qd, mut qd_abs) = (T::ZERO, T::ZERO);
        for i in 0..n {
            qd += prob.q[i] * unit[i];
            qd_abs += (prob.q[i] * unit[i]).abs();
        }
        if !(qd < -tol * qd_abs) {
            return false;
        }
        // No curvature along d (P d into `d`, which is not needed any more).
        let pmax = max_diagonal(prob);
        self.k.gemv(prob.p, n, n, unit, d);
        if !(self.k.max_abs(&d[..n]) <= tol * pmax) {
            return false;
        }
        // Feasible direction: A d = 0, and within the recession cone of every finite side.
        self.k.gemv(prob.a, n, prob.me(), unit, self.eq_value);
        for i in 0..prob.me() {
            if !(self.eq_value[i].abs() <= tol * self.eq_norm[i]) {
                return false;
            }
        }
        self.k.gemv(prob.c, n, prob.mi(), unit, self.ineq_value);
        for i in 0..prob.mi() {
            let cd = self.ineq_value[i];
            let slack = tol * self.ineq_norm[i];
            if (has_lower(prob.l[i]) && !(cd >= -slack)) || (has_upper(prob.u[i]) && !(cd <= slack))
            {
                return false;
            }
        }
        for j in 0..n {
            let dj = unit[j];
            if (has_lower(prob.lower_bound(j)) && !(dj >= -tol))
                || (has_upper(prob.upper_bound(j)) && !(dj <= tol))
            {
                return false;
            }
        }
        self.x[..n].copy_from_slice(unit);
        self.state.n_active = 0;
        self.y_eq[..prob.me()].fill(T::ZERO);
        self.y_ineq[..prob.mi()].fill(T::ZERO);
        self.y_bounds[..n].fill(T::ZERO);
        self.state.objective = T::NEG_INFINITY;
        true
    }

    fn reset(&mut self, prob: &Problem<T>) {
        let n = self.n;
        self.eq_flags[..prob.me()].fill(0);
        self.ineq_flags[..prob.mi()].fill(0);
        self.bound_flags[..n].fill(0);
        self.y_eq[..prob.me()].fill(T::ZERO);
        self.y_ineq[..prob.mi()].fill(T::ZERO);
        self.y_bounds[..n].fill(T::ZERO);
        self.k.row_norms(prob.a, n, prob.me(), self.eq_norm);
        self.state.ineq_norms = false;
        self.state.ineq_value_at_x = false;
        self.state.reciprocals_valid = 0;
        self.state.x_scale = natural_length(&self.k, prob, self.state.shift);
        // The fixed-size problem always carries bound arrays; most are all infinite.
        self.state.finite_bounds =
            prob.has_bounds() && (0..n).any(|j| has_lower(prob.lb[j]) || has_upper(prob.ub[j]));
    }

    /// The GI loop: add the most violated row, taking partial steps (dropping the blocking
    /// row) until it can be added. `violated` is the most violated row at the current `x`
    /// when the caller has just found it (saves a product and a scan).
    fn main_loop(
        &mut self,
        prob: &Problem<T>,
        settings: &Settings<T>,
        cap: usize,
        mut violated: Option<Constraint>,
    ) -> Result<Loop, SolveError> {
        let n = self.n;
        // The iteration count at which `x` was last corrected (`correct_primal`): once per
        // active set, since every add and drop counts.
        let mut corrected_at = None;
        'rows: while let Some(p) = violated
            .take()
            .or_else(|| self.most_violated(prob, settings))
        {
            if !self.state.range_space {
                self.ensure_j();
            }
            // Multiplier the entering row has gathered so far.
            let mut lambda_p = T::ZERO;
            loop {
                self.check_cap(cap)?;
                let q = self.state.n_active;
                let dependent = self.step_direction(prob, settings, p);
                let step = self.step_length();
                let slack = self.normal_dot_x(prob, p) - rhs(prob, p);
                if dependent && self.state.range_space && q < n {
                    // Nearly dependent, as seen through M'M: the QR decides.
                    return Ok(Loop::StartOver);
                }
                if dependent {
                    // z = 0: only a dual step is possible.
                    let Some(block) = step.block else {
                        if self.state.range_space {
                            // The QR's loop makes the certificate (or finds the drift).
                            return Ok(Loop::StartOver);
                        }
                        // No step at all: infeasible, unless p's violation is drift of `x`
                        // off the active rows (D17). Correct `x` once per active set; if p
                        // then holds and has gathered no multiplier, it was never violated.
                        if corrected_at != Some(self.state.iterations) {
                            corrected_at = Some(self.state.iterations);
                            self.correct_primal(prob);
                            if lambda_p == T::ZERO && !self.is_violated(prob, settings, p) {
                                continue 'rows;
                            }
                        }
                        return Err(self.infeasible(prob, settings, p));
                    };
                    self.move_multipliers(step.t1, &mut lambda_p);
                    self.drop_constraint(block);
                    self.state.iterations += 1;
                    continue;
                }
                // Full step: the slack of p goes to zero. z' n_p = d[q]^2 exactly.
                let dq = self.d[q];
                let t2 = -slack / (dq * dq);
                let full = t2 <= step.t1;
                let t = if full { t2 } else { step.t1 };
                self.primal_step(t);
                self.move_multipliers(t, &mut lambda_p);
                self.state.iterations += 1;
                if full {
                    self.add_constraint(p, lambda_p);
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
        Ok(Loop::Done)
    }

    /// Picks the most violated row side, scaled by the row's norm; each side is tested
    /// against its own tolerance ([`PrimalTest`]). Active rows are not candidates.
    fn most_violated(&mut self, prob: &Problem<T>, settings: &Settings<T>) -> Option<Constraint> {
        let n = self.n;
        let test = self.primal_test(settings);
        let mut best: Option<Constraint> = None;
        let mut worst = T::ZERO;
        let mi = prob.mi();
        self.k.gemv(prob.c, n, mi, self.x, self.ineq_value);
        // Slices of one length, so that no index is checked per row. Most rows hold on both
        // sides, which two subtractions and two comparisons settle (a side is tested only
        // when it is crossed at all: the tolerance is never negative, `Settings::validate`).
        if !self.state.ineq_norms && self.crossed_row(prob, false) {
            self.need_ineq_norms(prob);
        }
        let (flags, value) = (&self.ineq_flags[..mi], &self.ineq_value[..mi]);
        let (lower, upper, norms) = (&prob.l[..mi], &prob.u[..mi], &self.ineq_norm[..mi]);
        for i in 0..mi {
            let (lo, cx, hi) = (lower[i], value[i], upper[i]);
            let crossed = lo - cx > T::ZERO || cx - hi > T::ZERO;
            if !crossed || flags[i] & (LOWER | UPPER) != 0 {
                continue;
            }
            let norm = norms[i];
            if lo - cx > T::ZERO && has_lower(lo) && test.violated(lo - cx, lo, norm) {
                let v = scaled(lo - cx, norm);
                if v > worst {
                    worst = v;
                    best = Some(Constraint::IneqLower(i));
                }
            } else if cx - hi > T::ZERO && has_upper(hi) && test.violated(cx - hi, hi, norm) {
                let v = scaled(cx - hi, norm);
                if v > worst {
                    worst = v;
                    best = Some(Constraint::IneqUpper(i));
                }
            }
        }
        if self.state.finite_bounds {
            let (flags, x) = (&self.bound_flags[..n], &self.x[..n]);
            let (lower, upper) = (&prob.lb[..n], &prob.ub[..n]);
            for j in 0..n {
                let (lo, xj, hi) = (lower[j], x[j], upper[j]);
                let crossed = lo - xj > T::ZERO || xj - hi > T::ZERO;
                if !crossed || flags[j] & (LOWER | UPPER) != 0 {
                    continue;
                }
                if lo - xj > T::ZERO && has_lower(lo) && test.violated(lo - xj, lo, T::ONE) {
                    if lo - xj > worst {
                        worst = lo - xj;
                        best = Some(Constraint::BoundLower(j));
                    }
                } else if xj - hi > T::ZERO
                    && has_upper(hi)
                    && test.violated(xj - hi, hi, T::ONE)
                    && xj - hi > worst
                {
                    worst = xj - hi;
                    best = Some(Constraint::BoundUpper(j));
                }
            }
        }
        self.state.ineq_value_at_x = best.is_none();
        best
    }

    /// `d = J' n_p`, rotated so that `d[q]` carries its whole part outside the active span
    /// (`J_r`'s trailing columns rotated alike), and `dual_step = R^-1 d[0..q]`. Returns
    /// whether `n_p` depends on the active rows: the one notion of "zero" used for both the
    /// step and the add, so a full step is always followed by an add that succeeds.
    fn step_direction(&mut self, prob: &Problem<T>, settings: &Settings<T>, p: Constraint) -> bool {
        if self.state.range_space {
            return self.range_step_direction(prob, p);
        }
        let n = self.n;
        let q = self.state.n_active;
        let n_eq = self.state.n_eq;
        self.compute_d(prob, p);
        let dnorm = self.k.norm2(&self.d[..n]);
        if q < n {
            let nr = self.nr();
            self.k
                .rotate_into_first(&mut self.d[n_eq..n], &mut self.j[..nr * nr], q - n_eq);
        }
        let tol = T::from_f64(settings.dependency_tolerance);
        let dependent = q >= n || !(self.d[q].abs() > tol * dnorm);
        self.dual_step[..q].copy_from_slice(&self.d[..q]);
        let inv = diagonal_reciprocals(
            self.r,
            n,
            q,
            self.r_reciprocals,
            &mut self.state.reciprocals_valid,
        );
        self.k.back_substitute(self.r, n, q, inv, self.dual_step);
        dependent
    }

    /// `x += t z`, `z` the primal step direction of the last [`Work::step_direction`]
    /// (`z' n_p = d[q]^2`).
    fn primal_step(&mut self, t: T) {
        let n = self.n;
        self.state.ineq_value_at_x = false;
        if self.state.range_space {
            // z = U^-1 v (in tmp, from the step direction), v the part of m_p outside the
            // active span.
            self.k.axpy(t, &self.tmp[..n], self.x);
        } else {
            // z = d[q] J[:, q].
            let dq = self.d[self.state.n_active];
            self.primal_direction();
            self.k.axpy(t * dq, &self.tmp[..n], self.x);
        }
    }

    /// `tmp = J[:, q]`, the primal step direction per unit of `d[q]`: `U^-1 Q (0, J_r[:, q'])`
    /// with `q' = q - n_eq`.
    fn primal_direction(&mut self) {
        let n = self.n;
        let (q, n_eq, nr) = (self.state.n_active, self.state.n_eq, self.nr());
        let col = q - n_eq;
        self.tmp[..n_eq].fill(T::ZERO);
        self.tmp[n_eq..n].copy_from_slice(&self.j[col * nr..col * nr + nr]);
        self.k
            .apply_reflectors_back(&self.j[nr * nr..], n, self.tau, n_eq, self.tmp);
        self.k.backward_solve(self.chol, n, self.tmp);
    }

    /// Ratio test over the active inequalities with `dual_step_j > 0` (never the
    /// equalities): the longest step that keeps their multipliers nonnegative.
    fn step_length(&self) -> Step<T> {
        let mut t1 = T::INFINITY;
        let mut block = None;
        for k in self.state.n_eq..self.state.n_active {
            if !(self.dual_step[k] > T::ZERO) {
                continue;
            }
            let ratio = (self.lambda[k] / self.dual_step[k]).max(T::ZERO);
            if ratio < t1 {
                t1 = ratio;
                block = Some(k);
            }
        }
        Step { t1, block }
    }

    /// `lambda -= t dual_step` on the active rows (inequalities kept >= 0),
    /// `lambda_p += t`.
    fn move_multipliers(&mut self, t: T, lambda_p: &mut T) {
        let (q, n_eq) = (self.state.n_active, self.state.n_eq);
        let (lambda, step) = (&mut self.lambda[..q], &self.dual_step[..q]);
        for (l, &s) in lambda[..n_eq].iter_mut().zip(&step[..n_eq]) {
            *l -= t * s;
        }
        for (l, &s) in lambda[n_eq..].iter_mut().zip(&step[n_eq..]) {
            *l = (*l - t * s).max(T::ZERO);
        }
        *lambda_p += t;
    }

    /// Appends `p` to the active set; `d[0..=q]` (from `step_direction`) is its column of R.
    /// In the range space with `Q`, row `q` of `j` holds `v` (the step direction's), `Q`'s
    /// next column once divided by its length `d[q]` (`m_p = Q d[..q] + d[q] (v / d[q])`);
    /// with `M`, it holds `m_p` already.
    fn add_constraint(&mut self, p: Constraint, lambda_p: T) {
        let n = self.n;
        let q = self.state.n_active;
        self.r[q * n..q * n + q + 1].copy_from_slice(&self.d[..q + 1]);
        if self.state.range_space && self.state.basis && q < n {
            let inv = T::ONE / self.d[q];
            for v in &mut self.j[q * n..q * n + n] {
                *v *= inv;
            }
        }
        self.active[q] = p;
        self.lambda[q] = lambda_p;
        self.state.n_active = q + 1;
        self.set_flag(p, true);
    }

    /// Removes active entry `k` (an inequality) and restores `R` to triangular form.
    fn drop_constraint(&mut self, k: usize) {
        let n = self.n;
        let q = self.state.n_active;
        let (n_eq, nr) = (self.state.n_eq, self.nr());
        let c = self.active[k];
        self.set_flag(c, false);
        // Columns k.. of R move left and rotate.
        self.state.reciprocals_valid = self.state.reciprocals_valid.min(k);
        if self.state.range_space && self.state.basis {
            // M = Q R without column k: the rotations that make R triangular again, from
            // the left, and on Q's columns (rows of `j`) from the right; the last drops out.
            self.k
                .drop_column(self.r, n, q, k, &mut self.j[..q * n], n, 0);
        } else if self.state.range_space {
            // R alone (R'R = M'M is kept by rotations from the left), and row k of M out.
            self.k.drop_column(self.r, n, q, k, &mut [], 0, n_eq);
            self.j.copy_within((k + 1) * n..q * n, k * n);
        } else {
            self.k
                .drop_column(self.r, n, q, k, &mut self.j[..nr * nr], nr, n_eq);
        }
        for i in k..q - 1 {
            self.active[i] = self.active[i + 1];
            self.lambda[i] = self.lambda[i + 1];
        }
        self.state.n_active = q - 1;
    }

    /// Adds a row without moving `x` (phase 1: warm-start rows). Returns false, changing
    /// nothing in the active set, if it depends on the active rows.
    fn add_forced(&mut self, prob: &Problem<T>, settings: &Settings<T>, c: Constraint) -> bool {
        self.ensure_j();
        let dependent = self.step_direction(prob, settings, c);
        if dependent {
            return false;
        }
        self.add_constraint(c, T::ZERO);
        self.state.iterations += 1;
        true
    }

    fn add_warm_row(&mut self, prob: &Problem<T>, settings: &Settings<T>, c: Constraint) -> bool {
        let usable = match c {
            Constraint::Equality(_) => false,
            Constraint::IneqLower(i) => has_lower(prob.l[i]),
            Constraint::IneqUpper(i) => has_upper(prob.u[i]),
            Constraint::BoundLower(j) => prob.has_bounds() && has_lower(prob.lb[j]),
            Constraint::BoundUpper(j) => prob.has_bounds() && has_upper(prob.ub[j]),
        };
        if !usable || self.flag(c) & (LOWER | UPPER) != 0 || self.state.n_active >= self.n {
            return false;
        }
        self.add_forced(prob, settings, c)
    }

    /// `x` and `lambda` for the current active set held as equalities:
    /// `x = J1 R^-T b_A - J2 J2' q`, `lambda = R^-1 (R^-T b_A + J1' q)`, with
    /// `J = U^-1 Q diag(I, J_r)` applied factor by factor.
    fn solve_on_active_set(&mut self, prob: &Problem<T>) {
        let n = self.n;
        let q = self.state.n_active;
        let (n_eq, nr) = (self.state.n_eq, self.nr());
        // w = R^-T b_A, into dual_step.
        for k in 0..q {
            self.dual_step[k] = rhs(prob, self.active[k]);
        }
        let inv = diagonal_reciprocals(
            self.r,
            n,
            q,
            self.r_reciprocals,
            &mut self.state.reciprocals_valid,
        );
        self.k.forward_substitute(self.r, n, q, inv, self.dual_step);
        // g = J' q, into d: U^-T, then Q', then J_r' on the reduced part (via tmp).
        self.d[..n].copy_from_slice(&prob.q[..n]);
        self.k.forward_solve(self.chol, n, self.d, 0);
        self.k
            .apply_reflectors(&self.j[nr * nr..], n, self.tau, n_eq, self.d);
        if self.state.j_formed {
            self.tmp[..nr].copy_from_slice(&self.d[n_eq..n]);
            self.k.gemv(
                &self.j[..nr * nr],
                nr,
                nr,
                &self.tmp[..nr],
                &mut self.d[n_eq..n],
            );
        }
        // lambda = R^-1 (w + g[0..q]).
        for k in 0..q {
            self.lambda[k] = self.dual_step[k] + self.d[k];
        }
        self.k.back_substitute(self.r, n, q, inv, self.lambda);
        // x = U^-1 Q (w_eq, J_r (w_ineq, -g_tail)).
        for k in q..n {
            self.d[k] = -self.d[k];
        }
        self.d[..q].copy_from_slice(&self.dual_step[..q]);
        self.primal_from_coefficients();
        self.x[..n].copy_from_slice(&self.tmp[..n]);
        self.state.ineq_value_at_x = false;
    }

    /// `tmp = U^-1 Q (d[..n_eq], J_r d[n_eq..n])`: a primal vector from its coefficients
    /// on the equality part and on `J_r`'s columns (`d` is scratch afterwards).
    fn primal_from_coefficients(&mut self) {
        let n = self.n;
        let (n_eq, nr) = (self.state.n_eq, self.nr());
        self.tmp[..n_eq].copy_from_slice(&self.d[..n_eq]);
        if self.state.j_formed {
            self.k.combine_columns(
                &self.j[..nr * nr],
                nr,
                &self.d[n_eq..n],
                &mut self.tmp[n_eq..n],
            );
        } else {
            self.tmp[n_eq..n].copy_from_slice(&self.d[n_eq..n]);
        }
        self.k
            .apply_reflectors_back(&self.j[nr * nr..], n, self.tau, n_eq, self.tmp);
        self.k.backward_solve(self.chol, n, self.tmp);
    }

    /// `x += J1 R^-T (b_A - N_A' x)`: the smallest step (in the metric of `P`) that puts `x`
    /// back on its active rows. The `x += t z` updates drift off them by rounding, and at an
    /// ill-conditioned vertex a drift of 1e-13 in the rows' values moves `x` by 1e-8, enough
    /// to make a dependent row look violated (D17). The multipliers are left as they are.
    fn correct_primal(&mut self, prob: &Problem<T>) {
        let n = self.n;
        self.state.ineq_value_at_x = false;
        let q = self.state.n_active;
        // w = R^-T r, into d[..q]; no J_r part beyond q.
        for k in 0..q {
            let c = self.active[k];
            self.d[k] = rhs(prob, c) - self.normal_dot_x(prob, c);
        }
        let inv = diagonal_reciprocals(
            self.r,
            n,
            q,
            self.r_reciprocals,
            &mut self.state.reciprocals_valid,
        );
        self.k.forward_substitute(self.r, n, q, inv, self.d);
        self.d[q..n].fill(T::ZERO);
        self.primal_from_coefficients();
        self.k.axpy(T::ONE, &self.tmp[..n], self.x);
    }

    /// Phase 1: the equality rows, as one Householder QR of `U^-T A'` (the same `R` the
    /// one-at-a-time adds would build, at lower cost). A row whose part outside the span of
    /// the rows before it is below `dependency_tolerance` of its length is skipped (flagged,
    /// checked for consistency afterwards).
    fn add_equalities(&mut self, prob: &Problem<T>, settings: &Settings<T>) {
        let n = self.n;
        let me = prob.me();
        let q = self.k.equality_qr(
            self.chol,
            n,
            prob.a,
            self.r,
            self.tau,
            &mut self.eq_accepted[..me],
            T::from_f64(settings.dependency_tolerance),
            self.j,
            self.tmp,
            self.d,
        );
        let mut k = 0;
        for i in 0..me {
            if self.eq_accepted[i] {
                self.active[k] = Constraint::Equality(i);
                self.lambda[k] = T::ZERO;
                self.eq_flags[i] |= LOWER | UPPER;
                k += 1;
            } else {
                self.eq_flags[i] |= SKIPPED;
            }
        }
        self.state.iterations += q;
        self.state.n_active = q;
        self.state.n_eq = q;
        self.state.j_formed = false;
        self.state.reciprocals_valid = 0;
        self.build_reflectors();
    }

    /// Phase 1 by the normal equations ([`Kernels::equality_normal`]): `x` and the
    /// multipliers of all `me <= n` equalities (none: `x = -P^-1 q`), with no `R` made.
    /// False (nothing changed but the scratch) when the kernel declines: nearly dependent
    /// rows, left to the QR's own test.
    fn equalities_by_normal(&mut self, prob: &Problem<T>) -> bool {
        let (n, me) = (self.n, prob.me());
        if me > n {
            return false;
        }
        self.state.ineq_value_at_x = false;
        if me == 0 {
            // No equalities: the unconstrained minimiser `x = -U^-1 U^-T q`, and the range
            // space starts empty (no J is formed, as the QR's loop would).
            self.x[..n].copy_from_slice(&prob.q[..n]);
            self.k.forward_solve(self.chol, n, self.x, 0);
            for v in &mut self.x[..n] {
                *v = -*v;
            }
            self.k.backward_solve(self.chol, n, self.x);
        } else if !self.normal_solve(prob) {
            return false;
        }
        self.state.iterations += me;
        self.state.n_active = me;
        self.state.n_eq = me;
        self.state.j_formed = false;
        // (R held the Gram matrix and its factor.)
        self.state.reciprocals_valid = 0;
        self.state.by_normal_equations = true;
        true
    }

    /// The `1 <= me <= n` equalities by [`Kernels::equality_normal`] (`B` left in `j`, the
    /// Cholesky factor of `B'B` in `r`), all made active; false when the kernel declines.
    fn normal_solve(&mut self, prob: &Problem<T>) -> bool {
        let (n, me) = (self.n, prob.me());
        let solved = self.k.equality_normal(
            self.chol,
            n,
            prob.a,
            &prob.b[..me],
            prob.q,
            T::EPSILON.sqrt(),
            self.j,
            self.r,
            self.lambda,
            self.x,
            self.tmp,
            self.d,
        );
        if !solved {
            return false;
        }
        for i in 0..me {
            self.active[i] = Constraint::Equality(i);
            self.eq_flags[i] |= LOWER | UPPER;
        }
        true
    }

    /// From the normal equations to the range space, for the loop: the Cholesky factor of
    /// `B'B` (in `r`, stride `me`, its diagonal as reciprocals) becomes `R` (stride `n`),
    /// `R'R = M'M` with `M = B = U^-T A'` (in `j`): the `R` the QR of `B` would give, up to
    /// the signs of its rows. `B`'s columns, each a row of `j`, are `M`'s; with few
    /// equalities they become those of `Q = B R^-1` ([`State::basis`]).
    fn enter_range_space(&mut self, me: usize) {
        let n = self.n;
        if me > 0 {
            self.k.b_to_columns(n, me, self.j);
        }
        // Column k of R is row k of the factor's lower triangle (`L = U'`), the last first
        // (a row's new place is never below its old one).
        for k in (0..me).rev() {
            self.r.copy_within(k * me..k * me + k + 1, k * n);
            self.r[k * n + k] = T::ONE / self.r[k * n + k];
        }
        // The rows of M become the columns of Q when that is cheap next to what it saves:
        // it costs n me^2 / 2 multiply-adds, and takes each add's R^-T, a serial chain of
        // q steps, off the step direction. With me <= n / 2 (on AVX2, ab.sh 20: dense
        // 12/6/10 0.958 of the M form's time in the lowest rounds, 0.946 with the builds'
        // order swapped; 26/0/24 0.94-0.97), not beyond (38/24/8, 24 equalities and four
        // adds: 1.10-1.13).
        self.state.basis = 2 * me <= n;
        if self.state.basis {
            self.k.rows_to_basis(self.r, n, me, self.j);
        }
        self.state.reciprocals_valid = 0;
        self.state.range_space = true;
    }

    /// [`Work::step_direction`] in the range space: `m_p = U^-T n_p`, `d[..q] = R^-T M' m_p`
    /// (`= Q' m_p`), `dual_step = R^-1 d[..q]`, the part of `m_p` outside the active span
    /// `v` (`m_p - Q d`, or `m_p - M dual_step`), its length into `d[q]` and the primal step
    /// direction `z = U^-1 v` into `tmp`, all in one kernel ([`Kernels::range_step`]). Row
    /// `q` of `j` is left holding what an add keeps there: `v` (with `Q`, its next column
    /// once scaled) or `m_p` (with `M`). A row is taken as dependent when `|v|` keeps no
    /// more than `eps^(1/4)` of `|m_p|`: `R` (and `Q`) are made through `M'M`, whose
    /// condition is the square of `M`'s, so the test is the normal equations' (`sqrt(eps)`
    /// of a squared length); the loop then starts over by the QR. With `n` rows active (`M` square) `p` is
    /// dependent, and `dual_step` is its combination of them (`m_p` is then made in
    /// `x_prev`, free outside the proximal loop).
    fn range_step_direction(&mut self, prob: &Problem<T>, p: Constraint) -> bool {
        let n = self.n;
        let q = self.state.n_active;
        let (rows, free) = self.j.split_at_mut(q * n);
        let m_p = if q < n {
            &mut free[..n]
        } else {
            &mut self.x_prev[..n]
        };
        let (row, sign, start) = normal_of(prob, n, p);
        let inv = diagonal_reciprocals(
            self.r,
            n,
            q,
            self.r_reciprocals,
            &mut self.state.reciprocals_valid,
        );
        let (m_norm, v_norm) = self.k.range_step(
            self.chol,
            n,
            row,
            sign,
            start,
            self.state.basis,
            rows,
            q,
            self.r,
            inv,
            m_p,
            self.d,
            self.dual_step,
            self.tmp,
        );
        if q >= n {
            return true;
        }
        self.d[q] = v_norm;
        !(v_norm > T::EPSILON.sqrt().sqrt() * m_norm)
    }

    /// The equality reflectors as whole rows, for [`Kernels::apply_reflectors`]: row `k` is
    /// `(0, .., 0, 1, w_k)` with `w_k` from below the diagonal of column `k` of R. They live
    /// in `j` after `J_r` (`nr^2 + n_eq n <= n^2` since `n_eq <= n`), which is free once the
    /// equality QR has used `j` as its scratch.
    fn build_reflectors(&mut self) {
        let n = self.n;
        let (n_eq, nr) = (self.state.n_eq, self.nr());
        if n_eq == 0 {
            return;
        }
        let y = &mut self.j[nr * nr..nr * nr + n_eq * n];
        for (k, row) in y.chunks_exact_mut(n).enumerate() {
            row[..k].fill(T::ZERO);
            row[k] = T::ONE;
            row[k + 1..].copy_from_slice(&self.r[k * n + k + 1..k * n + n]);
        }
    }

    /// `J_r = I`, once an inequality first needs it.
    fn ensure_j(&mut self) {
        if self.state.j_formed {
            return;
        }
        let nr = self.nr();
        let j = &mut self.j[..nr * nr];
        j.fill(T::ZERO);
        for c in 0..nr {
            j[c * nr + c] = T::ONE;
        }
        self.state.j_formed = true;
    }

    fn most_negative_multiplier(&self) -> Option<usize> {
        let mut best = None;
        let mut worst = T::ZERO;
        for k in self.state.n_eq..self.state.n_active {
            if self.lambda[k] < worst {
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
        prob: &Problem<T>,
        settings: &Settings<T>,
    ) -> Result<(), SolveError> {
        let n = self.n;
        let test = self.primal_test(settings);
        self.k.gemv(prob.a, n, prob.me(), self.x, self.eq_value);
        for i in 0..prob.me() {
            if self.eq_flags[i] & SKIPPED == 0 {
                continue;
            }
            let res = self.eq_value[i] - prob.b[i];
            if test.violated(res.abs(), prob.b[i], self.eq_norm[i]) {
                // Recompute d and dual_step for this row against the current active set.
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
    fn infeasible(
        &mut self,
        prob: &Problem<T>,
        settings: &Settings<T>,
        p: Constraint,
    ) -> SolveError {
        self.y_eq[..prob.me()].fill(T::ZERO);
        self.y_ineq[..prob.mi()].fill(T::ZERO);
        let n = self.n;
        self.y_bounds[..n].fill(T::ZERO);
        // For an equality, orient the certificate so that its support value is negative.
        let sign = match p {
            Constraint::Equality(i) if self.k.dot(self.a_row(prob, i), self.x) > prob.b[i] => {
                -T::ONE
            }
            _ => T::ONE,
        };
        // GI weights `-dual_step` on the active rows. An active inequality's weight is >= 0;
        // `step_length` judged a positive `dual_step` of rounding size to be zero, so its
        // weight is zero too (left as it is, it would be a weight on the opposite side,
        // which may be absent: D16). Then all are scaled to a largest entry of 1, `p`'s
        // included.
        let n_active = self.state.n_active;
        let weight = |dual_step: T, c: Constraint| {
            let w = -sign * dual_step;
            if !matches!(c, Constraint::Equality(_)) && w < T::ZERO {
                T::ZERO
            } else {
                w
            }
        };
        let mut largest = T::ONE;
        for k in 0..n_active {
            largest = largest.max(weight(self.dual_step[k], self.active[k]).abs());
        }
        let inv = T::ONE / largest;
        self.put_multiplier(p, sign * inv);
        for k in 0..n_active {
            let c = self.active[k];
            let w = weight(self.dual_step[k], c);
            self.put_multiplier(c, w * inv);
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
    fn certificate_holds(&mut self, prob: &Problem<T>, settings: &Settings<T>) -> bool {
        let n = self.n;
        let (eps_abs, eps_rel) = (T::from_f64(settings.eps_abs), T::from_f64(settings.eps_rel));
        let (y_eq, y_ineq) = (&self.y_eq[..prob.me()], &self.y_ineq[..prob.mi()]);
        let y_bounds = Some(&self.y_bounds[..n]);
        let (res, abs) = (&mut self.d[..n], &mut self.dual_step[..n]);
        let sums = self
            .k
            .dual_residual(prob, None, y_eq, y_ineq, y_bounds, true, res, abs);
        let mut support = T::ZERO;
        let mut allowance = T::ZERO;
        // A weight on an absent side of a row or bound (beyond `INFINITY_BOUND`) stands for an
        // infinite support value: no certificate.
        let mut on_absent_side = false;
        let mut side_term = |side: T, y: T, one_sided: bool| {
            if y != T::ZERO {
                if one_sided {
                    on_absent_side |= if y > T::ZERO {
                        !has_upper(side)
                    } else {
                        !has_lower(side)
                    };
                }
                support += side * y;
                allowance += y.abs() * (eps_abs + eps_rel * side.abs());
            }
        };
        for k in 0..prob.me() {
            side_term(prob.b[k], self.y_eq[k], false);
        }
        for k in 0..prob.mi() {
            let y = self.y_ineq[k];
            side_term(if y > T::ZERO { prob.u[k] } else { prob.l[k] }, y, true);
        }
        for j in 0..n {
            let y = self.y_bounds[j];
            let side = if y > T::ZERO {
                prob.upper_bound(j)
            } else {
                prob.lower_bound(j)
            };
            side_term(side, y, true);
        }
        !on_absent_side
            && sums.residual_finite
            && support.is_finite()
            && sums.residual <= eps_rel * sums.scale
            && support < -allowance
    }

    /// Writes GI multiplier `lambda` of `c` into the output arrays (qp-json sign convention).
    fn put_multiplier(&mut self, c: Constraint, lambda: T) {
        match c {
            Constraint::Equality(i) => self.y_eq[i] = -lambda,
            Constraint::IneqLower(i) => self.y_ineq[i] = -lambda,
            Constraint::IneqUpper(i) => self.y_ineq[i] = lambda,
            Constraint::BoundLower(j) => self.y_bounds[j] = -lambda,
            Constraint::BoundUpper(j) => self.y_bounds[j] = lambda,
        }
    }

    /// Output multipliers, objective, and the KKT check.
    fn finish(&mut self, prob: &Problem<T>, settings: &Settings<T>) -> Result<(), SolveError> {
        let n = self.n;
        for k in 0..self.state.n_active {
            let (c, lambda) = (self.active[k], self.lambda[k]);
            self.put_multiplier(c, lambda);
            // An active bound holds exactly (it is off by rounding otherwise).
            let (j, side) = match c {
                Constraint::BoundLower(j) => (j, prob.lb[j]),
                Constraint::BoundUpper(j) => (j, prob.ub[j]),
                _ => continue,
            };
            if self.x[j] != side {
                self.x[j] = side;
                self.state.ineq_value_at_x = false;
            }
        }
        // A NaN or infinity anywhere in the answer is never "optimal" (folds with `max`
        // below would silently drop a NaN).
        // (Without a finite bound no bound is ever active: `y_bounds` stays zero.)
        let bounds = self.state.finite_bounds;
        let (me, mi) = (prob.me(), prob.mi());
        let (y_eq, y_ineq) = (&self.y_eq[..me], &self.y_ineq[..mi]);
        let y_bounds = bounds.then_some(&self.y_bounds[..n]);
        // The stationarity residual and the objective, in one pass (`d` and `dual_step` are
        // its scratch when the sums do not fit in registers).
        let (res, abs) = (&mut self.d[..n], &mut self.dual_step[..n]);
        let x = Some(&self.x[..n]);
        let sums = self
            .k
            .dual_residual(prob, x, y_eq, y_ineq, y_bounds, settings.verify, res, abs);
        self.state.objective = sums.objective;
        if !(sums.answer_finite && sums.objective.is_finite()) {
            return Err(SolveError::Inaccurate {
                reason: Inaccuracy::NonFinite,
            });
        }
        if !settings.verify {
            return Ok(());
        }
        let (eps_abs, eps_rel) = (T::from_f64(settings.eps_abs), T::from_f64(settings.eps_rel));
        // A sum of absolute terms that overflowed makes the tolerance infinite, and any
        // residual would pass (D15, found by solve_fixed_f32: terms beyond f32's range, a
        // residual of 6.6e35 called optimal): then only an exact zero passes.
        let stationarity = if sums.residual == T::ZERO && sums.residual_finite {
            T::ZERO
        } else if !sums.scale_finite {
            T::INFINITY
        } else {
            sums.residual / (eps_abs + eps_rel * sums.scale)
        };
        let primal = self.primal_residual(prob, settings);
        if stationarity <= T::ONE && primal <= T::ONE {
            Ok(())
        } else {
            Err(SolveError::Inaccurate {
                reason: Inaccuracy::Kkt {
                    stationarity: stationarity.to_f64(),
                    primal: primal.to_f64(),
                },
            })
        }
    }

    /// The primal test of the current iterate (see [`PrimalTest`]).
    fn primal_test(&self, settings: &Settings<T>) -> PrimalTest<T> {
        PrimalTest::new(
            settings,
            self.k.norm2(&self.x[..self.n]),
            self.state.x_scale,
        )
    }

    /// Largest violation of any row side, and largest distance of an active row from its
    /// side (complementarity), each over its tolerance: at most 1 passes. For a finite `x`
    /// ([`Work::finish`] checks it first).
    fn primal_residual(&mut self, prob: &Problem<T>, settings: &Settings<T>) -> T {
        let n = self.n;
        let test = self.primal_test(settings);
        self.k.gemv(prob.a, n, prob.me(), self.x, self.eq_value);
        if !self.state.ineq_value_at_x {
            self.k.gemv(prob.c, n, prob.mi(), self.x, self.ineq_value);
        }
        // (The active rows after the equalities are inequalities or bounds.)
        let q = self.state.n_active;
        let active = &self.active[self.state.n_eq.min(q)..q];
        let rows_active = active
            .iter()
            .any(|c| matches!(c, Constraint::IneqLower(_) | Constraint::IneqUpper(_)));
        if !self.state.ineq_norms && (rows_active || self.crossed_row(prob, true)) {
            self.need_ineq_norms(prob);
        }
        let mut worst = T::ZERO;
        for k in 0..self.state.n_active {
            let c = self.active[k];
            let (value, norm) = match c {
                // (The loop over all equalities below makes the same test.)
                Constraint::Equality(_) => continue,
                Constraint::IneqLower(i) => (self.ineq_value[i], self.ineq_norm[i]),
                Constraint::IneqUpper(i) => (-self.ineq_value[i], self.ineq_norm[i]),
                Constraint::BoundLower(j) => (self.x[j], T::ONE),
                Constraint::BoundUpper(j) => (-self.x[j], T::ONE),
            };
            let side = rhs(prob, c);
            worst = larger(worst, test.ratio((value - side).abs(), side, norm));
        }
        for i in 0..prob.me() {
            let v = (self.eq_value[i] - prob.b[i]).abs();
            worst = larger(worst, test.ratio(v, prob.b[i], self.eq_norm[i]));
        }
        for i in 0..prob.mi() {
            let cx = self.ineq_value[i];
            let (lo, hi) = (prob.l[i], prob.u[i]);
            // A side that holds has ratio 0 and needs no norm (a NaN crosses).
            if lo - cx <= T::ZERO && cx - hi <= T::ZERO {
                continue;
            }
            let norm = self.ineq_norm[i];
            if has_lower(lo) {
                worst = larger(worst, test.ratio(lo - cx, lo, norm));
            }
            if has_upper(hi) {
                worst = larger(worst, test.ratio(cx - hi, hi, norm));
            }
        }
        if self.state.finite_bounds {
            for j in 0..n {
                let xj = self.x[j];
                let (lo, hi) = (prob.lb[j], prob.ub[j]);
                if has_lower(lo) {
                    worst = larger(worst, test.ratio(lo - xj, lo, T::ONE));
                }
                if has_upper(hi) {
                    worst = larger(worst, test.ratio(xj - hi, hi, T::ONE));
                }
            }
        }
        worst
    }

    /// `d = J' n_c` for the GI normal of `c`: `m = U^-T n_c` (a forward solve; for a bound,
    /// from its variable on, since `e_j` has leading zeros), `Q' m`, then `J_r'` on the
    /// reduced part.
    fn compute_d(&mut self, prob: &Problem<T>, c: Constraint) {
        let n = self.n;
        let (n_eq, nr) = (self.state.n_eq, self.nr());
        let (row, sign, start) = normal_of(prob, n, c);
        self.k
            .u_space_normal(self.chol, n, row, sign, start, self.d);
        self.k
            .apply_reflectors(&self.j[nr * nr..], n, self.tau, n_eq, self.d);
        if self.state.j_formed && nr > 0 {
            self.tmp[..nr].copy_from_slice(&self.d[n_eq..n]);
            self.k.gemv(
                &self.j[..nr * nr],
                nr,
                nr,
                &self.tmp[..nr],
                &mut self.d[n_eq..n],
            );
        }
    }

    /// Makes the norms of the rows of `C` (`ineq_norm`) unless this solve has made them:
    /// only a row that is active or crosses a side needs its norm (for its tolerance), and
    /// most solves of the balance QPs have none (on FO the norms of its eight rows were
    /// 450 of its 13.8k instructions).
    fn need_ineq_norms(&mut self, prob: &Problem<T>) {
        if !self.state.ineq_norms {
            self.k.row_norms(prob.c, self.n, prob.mi(), self.ineq_norm);
            self.state.ineq_norms = true;
        }
    }

    /// Whether a row of `C` crosses a side at `ineq_value` (a NaN counts), among the rows
    /// not active unless `active_too`.
    fn crossed_row(&self, prob: &Problem<T>, active_too: bool) -> bool {
        let mi = prob.mi();
        let (flags, value) = (&self.ineq_flags[..mi], &self.ineq_value[..mi]);
        let (lower, upper) = (&prob.l[..mi], &prob.u[..mi]);
        (0..mi).any(|i| {
            let (lo, cx, hi) = (lower[i], value[i], upper[i]);
            !(lo - cx <= T::ZERO && cx - hi <= T::ZERO)
                && (active_too || flags[i] & (LOWER | UPPER) == 0)
        })
    }

    /// Whether the side `c` fails its primal test at `x`, as in [`Work::most_violated`].
    fn is_violated(&mut self, prob: &Problem<T>, settings: &Settings<T>, c: Constraint) -> bool {
        let norm = match c {
            Constraint::Equality(i) => self.eq_norm[i],
            Constraint::IneqLower(i) | Constraint::IneqUpper(i) => {
                self.need_ineq_norms(prob);
                self.ineq_norm[i]
            }
            Constraint::BoundLower(_) | Constraint::BoundUpper(_) => T::ONE,
        };
        let side = rhs(prob, c);
        let violation = side - self.normal_dot_x(prob, c);
        self.primal_test(settings).violated(violation, side, norm)
    }

    /// `n_c' x` for the GI normal of `c`.
    #[inline]
    fn normal_dot_x(&self, prob: &Problem<T>, c: Constraint) -> T {
        let x = &self.x[..self.n];
        match c {
            Constraint::Equality(i) => self.k.dot(self.a_row(prob, i), x),
            Constraint::IneqLower(i) => self.k.dot(self.c_row(prob, i), x),
            Constraint::IneqUpper(i) => -self.k.dot(self.c_row(prob, i), x),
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

/// The GI normal `n_c` of `c` as `(row, sign, start)`: `sign row`, or for a bound `sign
/// e_start` (no row; the leading zeros of `e_j` let a forward solve start at `j`), as
/// [`Kernels::u_space_normal`] takes it.
fn normal_of<'p, T: Real>(
    prob: &Problem<'p, T>,
    n: usize,
    c: Constraint,
) -> (Option<&'p [T]>, T, usize) {
    match c {
        Constraint::Equality(i) => (Some(&prob.a[i * n..i * n + n]), T::ONE, 0),
        Constraint::IneqLower(i) => (Some(&prob.c[i * n..i * n + n]), T::ONE, 0),
        Constraint::IneqUpper(i) => (Some(&prob.c[i * n..i * n + n]), -T::ONE, 0),
        Constraint::BoundLower(j) => (None, T::ONE, j),
        Constraint::BoundUpper(j) => (None, -T::ONE, j),
    }
}

/// The reciprocals of the leading `q` diagonal entries of `R` (stride `n`) in `out`, for
/// [`Kernels::forward_substitute`] and [`Kernels::back_substitute`]: a multiplication on
/// their serial chains instead of a division, the divisions made here independent of each
/// other. The leading `valid` are kept from an earlier call ([`State::reciprocals_valid`]);
/// only the rest are made, and `valid` becomes `q`. `None` (the substitutions divide) when
/// one is not finite: a zero, or an entry near the underflow threshold, whose reciprocal
/// overflows where a quotient need not; `valid` then stays.
fn diagonal_reciprocals<'a, T: Real>(
    r: &[T],
    n: usize,
    q: usize,
    out: &'a mut [T],
    valid: &mut usize,
) -> Option<&'a [T]> {
    let from = (*valid).min(q);
    debug_assert!(
        (0..from).all(|k| out[k] == T::ONE / r[k * (n + 1)]),
        "a kept reciprocal of R's diagonal is stale"
    );
    // (Their sum is finite only if each is: one addition an entry, not a test. A sum that
    // overflows on its own only makes the substitutions divide.)
    let mut sum = T::ZERO;
    for k in from..q {
        out[k] = T::ONE / r[k * (n + 1)];
        sum += out[k];
    }
    if !sum.is_finite() {
        return None;
    }
    *valid = q;
    Some(&out[..q])
}

/// The primal test of a row side: violated when it is off by more than
/// `eps_abs + eps_rel (|side| + |row| |x|) + min(1e3 eps, eps_rel) |row| x_scale` (see [`Settings`]; the
/// last term is the rounding of iterates computed from the objective's natural length
/// `x_scale`, see [`natural_length`]).
#[derive(Clone, Copy, Debug)]
struct PrimalTest<T> {
    abs: T,
    rel: T,
    /// The part proportional to the row's norm.
    per_norm: T,
}

impl<T: Real> PrimalTest<T> {
    fn new(settings: &Settings<T>, xnorm: T, x_scale: T) -> Self {
        let rel = T::from_f64(settings.eps_rel);
        PrimalTest {
            abs: T::from_f64(settings.eps_abs),
            rel,
            per_norm: rel * xnorm + rounding(rel) * x_scale,
        }
    }

    #[inline]
    fn tolerance(&self, side: T, norm: T) -> T {
        self.abs + self.rel * side.abs() + norm * self.per_norm
    }

    /// Whether a side that is off by `violation` fails the test.
    #[inline]
    fn violated(&self, violation: T, side: T, norm: T) -> bool {
        violation > self.tolerance(side, norm)
    }

    /// `violation` over its tolerance: 0 when not violated at all; infinite when the test
    /// cannot be evaluated (a NaN violation, as when `C x` overflows into `inf - inf`, or a
    /// tolerance that overflowed with `|row| |x|`), which a `max` over the ratios would
    /// otherwise drop or pass.
    #[inline]
    fn ratio(&self, violation: T, side: T, norm: T) -> T {
        if violation.is_nan() {
            return T::INFINITY;
        }
        if violation <= T::ZERO {
            return T::ZERO;
        }
        let tolerance = self.tolerance(side, norm);
        if tolerance.is_finite() {
            violation / tolerance
        } else {
            T::INFINITY
        }
    }
}

/// `max_i |P_ii|`: the scale of `P` for pivot and proximal tolerances.
fn max_diagonal<T: Real>(prob: &Problem<T>) -> T {
    let n = prob.n;
    // (`P` is finite here: validated.)
    (0..n).fold(T::ZERO, |m, i| larger(m, prob.p[i * n + i].abs()))
}

/// The larger of `a` and `b`, for values known not to be NaN: one instruction, where
/// [`Real::max`]'s handling of NaN takes four.
#[inline(always)]
fn larger<T: Real>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

/// The objective's natural length `|q|_inf / (max |P_ii| + shift)`: how far the
/// unconstrained minimum lies for a well-conditioned `P` (shifted by the proximal weight when
/// `P` is semidefinite), and so the size the iterates are computed from.
fn natural_length<T: Real>(k: &Kernels, prob: &Problem<T>, shift: T) -> T {
    let pmax = max_diagonal(prob) + shift;
    let qmax = k.max_abs(prob.q);
    if pmax > T::ZERO {
        qmax / pmax
    } else {
        T::ZERO
    }
}

/// The curvature the proximal weight is scaled to: the larger of `max |P_ii|` and `|q|_inf`
/// over the length the rows' sides set (`max |side| / |row|` over the finite sides and
/// bounds). For an LP-like problem (`P` tiny next to `q` and the rows) a weight scaled to
/// `P` alone would put each proximal step's unconstrained minimum astronomically far away,
/// and its rounding into the answer (fuzz defect D9).
fn curvature_scale<T: Real>(k: &Kernels, prob: &Problem<T>, pmax: T) -> T {
    let n = prob.n;
    let mut length = T::ZERO;
    let mut side = |value: T, norm: T| {
        if has_lower(value) && has_upper(value) && norm > T::ZERO {
            let v = value.abs() / norm;
            if v.is_finite() {
                length = length.max(v);
            }
        }
    };
    for i in 0..prob.me() {
        side(prob.b[i], k.norm2(&prob.a[i * n..i * n + n]));
    }
    for i in 0..prob.mi() {
        let norm = k.norm2(&prob.c[i * n..i * n + n]);
        side(prob.l[i], norm);
        side(prob.u[i], norm);
    }
    for j in 0..prob.lb.len().min(prob.ub.len()) {
        side(prob.lb[j], T::ONE);
        side(prob.ub[j], T::ONE);
    }
    let qmax = k.max_abs(prob.q);
    if length > T::ZERO && (qmax / length).is_finite() {
        pmax.max(qmax / length)
    } else {
        pmax
    }
}

#[inline]
fn scaled<T: Real>(violation: T, norm: T) -> T {
    if norm > T::ZERO {
        violation / norm
    } else {
        T::INFINITY
    }
}

/// GI right-hand side `b_c` of `c`.
#[inline]
pub(crate) fn rhs<T: Real>(prob: &Problem<T>, c: Constraint) -> T {
    match c {
        Constraint::Equality(i) => prob.b[i],
        Constraint::IneqLower(i) => prob.l[i],
        Constraint::IneqUpper(i) => -prob.u[i],
        Constraint::BoundLower(j) => prob.lb[j],
        Constraint::BoundUpper(j) => -prob.ub[j],
    }
}

/// Every row a warm start names must exist.
fn check_rows<T: Real>(prob: &Problem<T>, list: &[Constraint]) -> Result<(), InputError> {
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

#[cfg(test)]
mod tests {
    use super::diagonal_reciprocals;

    #[test]
    fn diagonal_reciprocals_fall_back_to_division_when_one_overflows() {
        // R (stride 3), column-major: diagonal 2, -4 and 1e-310 (whose reciprocal overflows).
        let r = [2.0, 0.0, 0.0, 7.0, -4.0, 0.0, 5.0, 3.0, 1e-310];
        let mut out = [0.0; 3];
        let mut valid = 0;
        assert_eq!(
            diagonal_reciprocals(&r, 3, 2, &mut out, &mut valid),
            Some(&[0.5, -0.25][..])
        );
        assert_eq!(valid, 2);
        // The third does not extend the kept prefix.
        assert_eq!(diagonal_reciprocals(&r, 3, 3, &mut out, &mut valid), None);
        assert_eq!(valid, 2);
        // Fewer rows than are kept (after a drop the caller lowers `valid` itself).
        assert_eq!(
            diagonal_reciprocals(&r, 3, 1, &mut out, &mut valid),
            Some(&[0.5][..])
        );
        // A zero on the diagonal: the substitutions divide (and give what division gives).
        let r = [2.0, 0.0, 0.0, 0.0];
        let mut valid = 0;
        assert_eq!(
            diagonal_reciprocals(&r, 2, 2, &mut [0.0; 2], &mut valid),
            None
        );
        assert_eq!(valid, 0);
        assert_eq!(
            diagonal_reciprocals(&r, 2, 0, &mut [0.0; 2], &mut valid),
            Some(&[][..])
        );
        // f32's range is narrower: 1e-39 is subnormal there and its reciprocal infinite.
        let r = [1e-39f32];
        assert_eq!(
            diagonal_reciprocals(&r, 1, 1, &mut [0.0f32; 1], &mut 0),
            None
        );
    }

    #[test]
    #[cfg(debug_assertions)]
    #[should_panic(expected = "stale")]
    fn a_stale_kept_reciprocal_is_caught_in_debug_builds() {
        let mut r = [2.0, 0.0, 0.0, 4.0];
        let (mut out, mut valid) = ([0.0; 2], 0);
        diagonal_reciprocals(&r, 2, 2, &mut out, &mut valid);
        // R written without lowering `valid`.
        r[3] = 8.0;
        diagonal_reciprocals(&r, 2, 2, &mut out, &mut valid);
    }
}
