//! Independent re-checks of what a solve claims, written from the documented conventions
//! (qp-dual's `Settings`, `SolveError::Infeasible`, `Solution`), not from the solver's code.
//!
//! Each check returns `Err(description)` when the claim is false; the fuzz targets panic
//! with it, so libFuzzer records the input.

use qp_dual::{Constraint, Problem, Real, Settings, Solution, SolveError, Status, INFINITY_BOUND};

/// A solve's answer in f64: an f64 solve's as it is, an f32 solve's widened (exactly), so
/// that one set of checks serves both precisions. The checks take the problem as the solver
/// saw it, also in f64 (for an f32 solve, its f32 data widened), and the solve's
/// `Settings<T>`, whose scalar sets the precision-dependent allowances ([`Precision`]).
pub struct Answer {
    pub status: Status,
    pub x: Vec<f64>,
    pub y_eq: Vec<f64>,
    pub y_ineq: Vec<f64>,
    pub y_bounds: Vec<f64>,
    pub active_set: Vec<Constraint>,
    pub objective: f64,
    pub iterations: usize,
}

impl Answer {
    pub fn of<T: Real>(s: &Solution<'_, T>) -> Self {
        let wide = |v: &[T]| v.iter().map(|x| x.to_f64()).collect();
        Answer {
            status: s.status,
            x: wide(s.x),
            y_eq: wide(s.y_eq),
            y_ineq: wide(s.y_ineq),
            y_bounds: wide(s.y_bounds),
            active_set: s.active_set.to_vec(),
            objective: s.objective.to_f64(),
            iterations: s.iterations,
        }
    }
}

/// The allowances that depend on the solve's precision, from its epsilon.
#[derive(Clone, Copy, Debug)]
pub struct Precision {
    /// The scalar's machine epsilon.
    pub eps: f64,
    /// Its smallest normal number.
    pub min_positive: f64,
}

impl Precision {
    pub fn of<T: Real>() -> Self {
        Precision {
            eps: T::EPSILON.to_f64(),
            min_positive: T::MIN_POSITIVE.to_f64(),
        }
    }
    /// A relative tolerance that is `f64_value` in f64 and as many roundings in coarser
    /// precisions (never tighter than `f64_value`).
    pub fn scaled(&self, f64_value: f64) -> f64 {
        f64_value.max(f64_value / f64::EPSILON * self.eps)
    }
    /// An absolute floor near the bottom of the exponent range: `f64_value` in f64, as many
    /// smallest normal numbers in another precision (an f32 objective of 1e-50 is 0).
    pub fn tiny(&self, f64_value: f64) -> f64 {
        f64_value.max(f64_value / f64::MIN_POSITIVE * self.min_positive)
    }
}

/// How much looser than the solver's own final check these checks are.
pub const SLACK: f64 = 10.0;

/// The documented iteration cap.
pub fn iteration_cap<T: Real>(settings: &Settings<T>, prob: &Problem) -> usize {
    settings.iteration_cap(prob.n, prob.me(), prob.mi())
}

fn has_lower(v: f64) -> bool {
    v > -INFINITY_BOUND
}
fn has_upper(v: f64) -> bool {
    v < INFINITY_BOUND
}
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
/// The 2-norm, scaled so that entries near 1e-300 or 1e300 neither underflow nor overflow.
fn norm(a: &[f64]) -> f64 {
    let m = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * a.iter().map(|v| (v / m) * (v / m)).sum::<f64>().sqrt()
}
fn row(m: &[f64], n: usize, i: usize) -> &[f64] {
    &m[i * n..(i + 1) * n]
}

/// The rounding allowance of the solver's primal tests (`Settings`' docs), relative to the
/// objective's natural length: `min(1e3 eps, 4 eps_rel)`.
pub fn rounding<T: Real>(settings: &Settings<T>) -> f64 {
    (1e3 * Precision::of::<T>().eps).min(4.0 * settings.eps_rel)
}

/// `|q|_inf / max |P_ii|`, the objective's natural length: the scale of the solver's
/// rounding allowance (`Settings`' docs).
pub fn unconstrained_size(prob: &Problem) -> f64 {
    let n = prob.n;
    let dmax = (0..n).fold(0.0f64, |m, i| m.max(prob.p[i * n + i].abs()));
    let qmax = prob.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if dmax > 0.0 {
        qmax / dmax
    } else {
        0.0
    }
}

/// Whether the data is valid input, by the rules of `Problem::validate` (lengths assumed
/// right): `Some(reason)` when it is not.
pub fn invalid_reason<T: Real>(prob: &Problem, warm: &[Constraint]) -> Option<String> {
    let n = prob.n;
    if let Some(i) = prob.p.iter().position(|v| !v.is_finite()) {
        return Some(format!("P[{i}] not finite"));
    }
    let largest = prob.p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // One rule (`SYMMETRY_TOLERANCE`'s docs): for f32 data, 1e3 eps if larger.
    let relative = if Precision::of::<T>().eps > f64::EPSILON {
        qp_dual::SYMMETRY_TOLERANCE.max(1e3 * Precision::of::<T>().eps)
    } else {
        qp_dual::SYMMETRY_TOLERANCE
    };
    let tol = relative * largest;
    for i in 0..n {
        for j in 0..i {
            if (prob.p[i * n + j] - prob.p[j * n + i]).abs() > tol {
                return Some(format!("P not symmetric at ({i}, {j})"));
            }
        }
    }
    for (name, v) in [("q", prob.q), ("A", prob.a), ("b", prob.b), ("C", prob.c)] {
        if let Some(i) = v.iter().position(|v| !v.is_finite()) {
            return Some(format!("{name}[{i}] not finite"));
        }
    }
    for (name, lo, hi) in [("l/u", prob.l, prob.u), ("lb/ub", prob.lb, prob.ub)] {
        for (i, (&l, &u)) in lo.iter().zip(hi).enumerate() {
            if l.is_nan() || u.is_nan() || l >= INFINITY_BOUND || u <= -INFINITY_BOUND || l > u {
                return Some(format!("{name}[{i}] = ({l}, {u})"));
            }
        }
    }
    for (k, c) in warm.iter().enumerate() {
        let ok = match *c {
            Constraint::Equality(i) => i < prob.me(),
            Constraint::IneqLower(i) | Constraint::IneqUpper(i) => i < prob.mi(),
            Constraint::BoundLower(j) | Constraint::BoundUpper(j) => j < n,
        };
        if !ok {
            return Some(format!("warm-start entry {k} ({c:?}) names no row"));
        }
    }
    None
}

/// The row value, the side and the row norm of one side of one row.
fn side_of(prob: &Problem, x: &[f64], c: Constraint) -> (f64, f64, f64) {
    let n = prob.n;
    match c {
        Constraint::Equality(i) => {
            let r = row(prob.a, n, i);
            (dot(r, x), prob.b[i], norm(r))
        }
        Constraint::IneqLower(i) => {
            let r = row(prob.c, n, i);
            (dot(r, x), prob.l[i], norm(r))
        }
        Constraint::IneqUpper(i) => {
            let r = row(prob.c, n, i);
            (dot(r, x), prob.u[i], norm(r))
        }
        Constraint::BoundLower(j) => (x[j], prob.lb[j], 1.0),
        Constraint::BoundUpper(j) => (x[j], prob.ub[j], 1.0),
    }
}

/// Optimality, as `Settings` documents it, `SLACK` times looser: stationarity within
/// `eps_abs + eps_rel` times the largest sum of absolute terms, every row side within
/// `eps_abs + eps_rel (|side| + |row| |x|)` plus the rounding allowance; and what `Solution` documents: multipliers of the right sign, nonzero only on
/// the listed active rows, the listed rows at their sides, at most `n` of them, no
/// duplicates; a finite `x` and the objective `1/2 x'Px + q'x`.
pub fn check_optimal<T: Real>(
    prob: &Problem,
    sol: &Answer,
    settings: &Settings<T>,
) -> Result<(), String> {
    let n = prob.n;
    let precision = Precision::of::<T>();
    let x = &sol.x[..];
    if x.len() != n
        || sol.y_eq.len() != prob.me()
        || sol.y_ineq.len() != prob.mi()
        || sol.y_bounds.len() != n
    {
        return Err("solution arrays of the wrong length".into());
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(format!("{NOT_FINITE}x[{i}] = {} is not finite", x[i]));
    }
    for (name, y) in [
        ("y_eq", &sol.y_eq[..]),
        ("y_ineq", &sol.y_ineq[..]),
        ("y_bounds", &sol.y_bounds[..]),
    ] {
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(format!("{NOT_FINITE}{name}[{i}] = {} is not finite", y[i]));
        }
    }

    // Stationarity.
    let mut res = vec![0.0; n];
    let mut abs = vec![0.0; n];
    let mut objective = 0.0;
    let mut objective_abs = 0.0;
    for i in 0..n {
        let mut px = 0.0;
        for j in 0..n {
            let t = prob.p[i * n + j] * x[j];
            px += t;
            abs[i] += t.abs();
        }
        res[i] = px + prob.q[i];
        // The rounding of `P x` (whose terms may cancel) is part of the objective's.
        objective_abs += (0.5 * x[i]).abs() * abs[i] + (x[i] * prob.q[i]).abs();
        abs[i] += prob.q[i].abs();
        objective += x[i] * (0.5 * px + prob.q[i]);
    }
    let mut add = |m: &[f64], y: &[f64]| {
        for (k, &yk) in y.iter().enumerate() {
            if yk != 0.0 {
                for i in 0..n {
                    res[i] += m[k * n + i] * yk;
                    abs[i] += (m[k * n + i] * yk).abs();
                }
            }
        }
    };
    add(prob.a, &sol.y_eq);
    add(prob.c, &sol.y_ineq);
    for i in 0..n {
        res[i] += sol.y_bounds[i];
        abs[i] += sol.y_bounds[i].abs();
    }
    let r = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = abs.iter().fold(0.0f64, |m, v| m.max(*v));
    let stat_tol = SLACK * (settings.eps_abs + settings.eps_rel * scale);
    // When this evaluation itself overflows (data near 1e300), there is nothing to check.
    let evaluable = r.is_finite() && scale.is_finite();
    if evaluable && !(r <= stat_tol) {
        return Err(format!(
            "stationarity residual {r:e} > {stat_tol:e} (scale {scale:e})"
        ));
    }

    // Objective.
    // An objective that overflows (x near 1e308) must overflow the same way; when only the
    // terms of this evaluation overflow (data spanning 1e-40 to 1e40 and a huge x), the
    // order of summation decides, and there is nothing to compare.
    let same = if !objective_abs.is_finite() && sol.objective.is_finite() {
        true
    } else if objective.is_finite() {
        (sol.objective - objective).abs()
            <= precision.scaled(1e-9) * objective_abs + precision.tiny(1e-300)
    } else {
        sol.objective == objective || (sol.objective.is_nan() && objective.is_nan())
    };
    if !same {
        return Err(format!(
            "objective {} but 1/2 x'Px + q'x = {objective} (terms {objective_abs:e})",
            sol.objective
        ));
    }

    // Primal feasibility, side by side, with the solver's rounding allowance: `1e3 eps`
    // times the row's norm times the objective's natural length |q| / |P|.
    let xn = norm(x);
    let allowance = rounding(settings) * unconstrained_size(prob);
    let tolerance = |side: f64, rn: f64| {
        SLACK * (settings.eps_abs + settings.eps_rel * (side.abs() + rn * xn) + rn * allowance)
    };
    let violated = |viol: f64, side: f64, rn: f64| viol > tolerance(side, rn);
    for i in 0..prob.me() {
        let (v, s, rn) = side_of(prob, x, Constraint::Equality(i));
        if violated((v - s).abs(), s, rn) {
            return Err(format!("equality {i}: A x = {v:e}, b = {s:e}"));
        }
    }
    for i in 0..prob.mi() {
        let (v, _, rn) = side_of(prob, x, Constraint::IneqLower(i));
        let (lo, hi) = (prob.l[i], prob.u[i]);
        if has_lower(lo) && violated(lo - v, lo, rn) {
            return Err(format!("inequality {i}: C x = {v:e} < l = {lo:e}"));
        }
        if has_upper(hi) && violated(v - hi, hi, rn) {
            return Err(format!("inequality {i}: C x = {v:e} > u = {hi:e}"));
        }
    }
    for j in 0..prob.lb.len() {
        let (lo, hi) = (prob.lb[j], prob.ub[j]);
        if has_lower(lo) && violated(lo - x[j], lo, 1.0) {
            return Err(format!("bound {j}: x = {:e} < lb = {lo:e}", x[j]));
        }
        if has_upper(hi) && violated(x[j] - hi, hi, 1.0) {
            return Err(format!("bound {j}: x = {:e} > ub = {hi:e}", x[j]));
        }
    }

    // The active set: at most n rows, no duplicates, each at its side, with a multiplier of
    // the right sign; rows not listed carry no multiplier.
    if sol.active_set.len() > n {
        return Err(format!(
            "{} active rows for {n} variables",
            sol.active_set.len()
        ));
    }
    // Complementarity is judged with the size of x the data implies (|q| / |P|) added to
    // |x|, as a row through x = 0 is only as exact as the cancellation that put x there.
    let pmax = prob.p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let qmax = prob.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let xn_data = xn + if pmax > 0.0 { qmax / pmax } else { 0.0 };
    // With entries below 1e-290 the products with x underflow and "at its side" has no
    // relative meaning: the active rows are then not held to their sides.
    let precise = magnitude_span(prob, precision.min_positive).is_finite();
    let mut listed_eq = vec![false; prob.me()];
    let mut listed_ineq = vec![false; prob.mi()];
    let mut listed_bound = vec![false; n];
    for (k, &c) in sol.active_set.iter().enumerate() {
        if sol.active_set[..k].contains(&c) {
            return Err(format!("{c:?} listed twice in the active set"));
        }
        let (slot, y, rn) = match c {
            Constraint::Equality(i) => (&mut listed_eq[i], 0.0, 0.0),
            Constraint::IneqLower(i) => {
                (&mut listed_ineq[i], -sol.y_ineq[i], norm(row(prob.c, n, i)))
            }
            Constraint::IneqUpper(i) => {
                (&mut listed_ineq[i], sol.y_ineq[i], norm(row(prob.c, n, i)))
            }
            Constraint::BoundLower(j) => (&mut listed_bound[j], -sol.y_bounds[j], 1.0),
            Constraint::BoundUpper(j) => (&mut listed_bound[j], sol.y_bounds[j], 1.0),
        };
        if *slot {
            return Err(format!("both sides of the row of {c:?} are active"));
        }
        *slot = true;
        if c.is_equality() {
            continue;
        }
        // A wrong-sign multiplier moves stationarity by |y| |row|: judge it on that scale.
        if y * rn < -stat_tol {
            return Err(format!(
                "{c:?} is active with a multiplier of the wrong sign ({y:e})"
            ));
        }
        let (v, s, _) = side_of(prob, x, c);
        let at_side = if !precise {
            true
        } else if matches!(c, Constraint::BoundLower(_) | Constraint::BoundUpper(_)) {
            // An active bound holds exactly (Solution's docs).
            v == s
        } else {
            (v - s).abs()
                <= 1e3 * SLACK * (settings.eps_abs + settings.eps_rel * (s.abs() + rn * xn_data))
                    + tolerance(s, rn)
        };
        if !at_side {
            return Err(format!(
                "{c:?} is listed active but its row is {v:e}, its side {s:e}"
            ));
        }
    }
    let unlisted = |listed: &[bool], y: &[f64], name: &str| -> Result<(), String> {
        for (i, (&l, &v)) in listed.iter().zip(y).enumerate() {
            if !l && v != 0.0 {
                return Err(format!(
                    "{name}[{i}] = {v:e} but the row is not in the active set"
                ));
            }
        }
        Ok(())
    };
    unlisted(&listed_ineq, &sol.y_ineq, "y_ineq")?;
    unlisted(&listed_bound, &sol.y_bounds, "y_bounds")?;
    // A skipped (dependent) equality is not listed and carries no multiplier.
    unlisted(&listed_eq, &sol.y_eq, "y_eq")?;
    Ok(())
}

/// The Farkas certificate `SolveError::Infeasible` documents: scaled to a largest entry of
/// 1, `A'y_eq + C'y_ineq + y_bounds = 0` (relative to the sum of absolute terms, `1e-6`)
/// and `b'y_eq + sum(u y : y > 0) + sum(l y : y < 0) + (bounds)` below
/// `-sum |y_i| (eps_abs + eps_rel |side_i|)` (`SLACK` times looser), no weight on an absent
/// side.
pub fn check_certificate<T: Real>(
    prob: &Problem,
    sol: &Answer,
    settings: &Settings<T>,
) -> Result<(), String> {
    let n = prob.n;
    let precision = Precision::of::<T>();
    for (name, y) in [
        ("y_eq", &sol.y_eq[..]),
        ("y_ineq", &sol.y_ineq[..]),
        ("y_bounds", &sol.y_bounds[..]),
    ] {
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "{OVERFLOW_CERTIFICATE}certificate {name}[{i}] = {} is not finite",
                y[i]
            ));
        }
    }
    let mut res = vec![0.0; n];
    let mut abs = vec![0.0; n];
    let mut add = |m: &[f64], y: &[f64]| {
        for (k, &yk) in y.iter().enumerate() {
            for i in 0..n {
                res[i] += m[k * n + i] * yk;
                abs[i] += (m[k * n + i] * yk).abs();
            }
        }
    };
    add(prob.a, &sol.y_eq);
    add(prob.c, &sol.y_ineq);
    for i in 0..n {
        res[i] += sol.y_bounds[i];
        abs[i] += sol.y_bounds[i].abs();
    }
    let scale = abs.iter().fold(0.0f64, |m, v| m.max(*v));
    let resid = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(resid <= precision.scaled(1e-6) * scale) {
        return Err(format!(
            "{OVERFLOW_CERTIFICATE}certificate: A'y + C'y + y_b = {resid:e} (terms {scale:e})"
        ));
    }
    let largest = sol
        .y_eq
        .iter()
        .chain(&sol.y_ineq)
        .chain(&sol.y_bounds)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if (largest - 1.0).abs() > precision.scaled(1e-12) {
        return Err(format!("certificate: largest |y| is {largest:e}, not 1"));
    }
    // Each weight with the side it stands for (upper where positive, lower where negative,
    // b for an equality).
    let mut terms: Vec<(f64, f64)> = Vec::new();
    for (k, &y) in sol.y_eq.iter().enumerate() {
        terms.push((prob.b[k], y));
    }
    let mut side = |what: &str, k: usize, y: f64, lo: f64, hi: f64| -> Result<(), String> {
        let s = if y > 0.0 {
            if !has_upper(hi) {
                return Err(format!(
                    "certificate: weight {y:e} on the absent upper side of {what} {k}"
                ));
            }
            hi
        } else if y < 0.0 {
            if !has_lower(lo) {
                return Err(format!(
                    "certificate: weight {y:e} on the absent lower side of {what} {k}"
                ));
            }
            lo
        } else {
            return Ok(());
        };
        terms.push((s, y));
        Ok(())
    };
    for (k, &y) in sol.y_ineq.iter().enumerate() {
        side("inequality", k, y, prob.l[k], prob.u[k])?;
    }
    for (j, &y) in sol.y_bounds.iter().enumerate() {
        if y != 0.0 {
            if prob.lb.is_empty() {
                return Err(format!(
                    "certificate: weight {y:e} on bound {j} of a problem without bounds"
                ));
            }
            side("bound", j, y, prob.lb[j], prob.ub[j])?;
        }
    }
    // The sums in units of the largest side: sides near f64::MAX would overflow them
    // (two sides of 1.8e308 gave |terms| = inf, and a valid certificate was refused).
    let unit = terms
        .iter()
        .filter(|(_, y)| *y != 0.0)
        .fold(0.0f64, |m, (s, _)| m.max(s.abs()));
    let unit = if unit > 0.0 { unit } else { 1.0 };
    let (mut support, mut support_abs, mut allowance) = (0.0, 0.0, 0.0);
    // (Zero weights skipped: a large side over a small unit is inf, and inf * 0 is NaN.)
    for &(s, y) in terms.iter().filter(|(_, y)| *y != 0.0) {
        let s = s / unit;
        support += s * y;
        support_abs += (s * y).abs();
        allowance += y.abs() * (settings.eps_abs / unit + settings.eps_rel * s.abs());
    }
    if !(support < 0.0)
        // Rounding of the terms: 1e-12 of them in f64; in f32 the scaled figure (5e-4) would
        // exceed the solver's own relative tolerance, which caps it.
        || -support < precision.scaled(1e-12).min(settings.eps_rel) * support_abs
        || -support <= allowance / SLACK
    {
        return Err(format!(
            "{ROUNDING_CERTIFICATE}certificate: support value {support:e} is not negative \
             beyond the tolerance {allowance:e} (terms {support_abs:e}; all in units of \
             {unit:e})"
        ));
    }
    Ok(())
}

/// The certificate `SolveError::Unbounded` documents, in `x`: a direction `d` with a largest
/// entry of 1, `P d = 0` (to `SLACK eps_rel max |P_ii|`), `q'd < 0`, `A d = 0` and `d` in
/// the recession cone of every finite side and bound (to `SLACK eps_rel` of the row's
/// 2-norm); the objective `-inf`.
pub fn check_unbounded<T: Real>(
    prob: &Problem,
    sol: &Answer,
    settings: &Settings<T>,
) -> Result<(), String> {
    let n = prob.n;
    let precision = Precision::of::<T>();
    let d = &sol.x[..];
    let tol = SLACK * settings.eps_rel;
    let dmax = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !((dmax - 1.0).abs() <= precision.scaled(1e-12)) {
        return Err(format!("unbounded: largest |d| is {dmax:e}, not 1"));
    }
    if sol.objective != f64::NEG_INFINITY {
        return Err(format!("unbounded with objective {}", sol.objective));
    }
    let pmax = (0..n).fold(0.0f64, |m, i| m.max(prob.p[i * n + i].abs()));
    for i in 0..n {
        let pd = dot(row(prob.p, n, i), d);
        if !(pd.abs() <= tol * pmax) {
            return Err(format!(
                "unbounded: (P d)[{i}] = {pd:e}, max |P_ii| {pmax:e}"
            ));
        }
    }
    let qd = dot(prob.q, d);
    if !(qd < 0.0) {
        return Err(format!("unbounded: q'd = {qd:e} is not negative"));
    }
    for i in 0..prob.me() {
        let r = row(prob.a, n, i);
        let ad = dot(r, d);
        if !(ad.abs() <= tol * norm(r)) {
            return Err(format!("unbounded: (A d)[{i}] = {ad:e}"));
        }
    }
    for i in 0..prob.mi() {
        let r = row(prob.c, n, i);
        let cd = dot(r, d);
        if (has_lower(prob.l[i]) && !(cd >= -tol * norm(r)))
            || (has_upper(prob.u[i]) && !(cd <= tol * norm(r)))
        {
            return Err(format!(
                "unbounded: (C d)[{i}] = {cd:e} leaves a finite side"
            ));
        }
    }
    for j in 0..prob.lb.len() {
        if (has_lower(prob.lb[j]) && !(d[j] >= -tol)) || (has_upper(prob.ub[j]) && !(d[j] <= tol)) {
            return Err(format!(
                "unbounded: d[{j}] = {:e} leaves a finite bound",
                d[j]
            ));
        }
    }
    Ok(())
}

/// Prefix of the message of a certificate whose support value is at rounding level
/// (the class of defect D2, README.md).
pub const ROUNDING_CERTIFICATE: &str = "D2: ";

/// Prefix of the message of a certificate whose `A'y + C'y + y_b` is not zero
/// (the class of defect D3, README.md).
pub const OVERFLOW_CERTIFICATE: &str = "D3: ";

/// Ratio of the largest to the smallest nonzero magnitude in `P`, `q`, `A` and `C`
/// (infinite when an entry is below 1e-290 in f64, within the same factor of the smallest
/// normal number `min_positive` of another precision).
pub fn magnitude_span(prob: &Problem, min_positive: f64) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for &v in prob.p.iter().chain(prob.q).chain(prob.a).chain(prob.c) {
        let a = v.abs();
        if a > 0.0 {
            lo = lo.min(a);
            hi = hi.max(a);
        }
    }
    if hi == 0.0 {
        1.0
    } else if lo < 1e-290 / f64::MIN_POSITIVE * min_positive {
        // Near or below the subnormal range no relative precision is left.
        f64::INFINITY
    } else {
        hi / lo
    }
}

/// Prefix of the message of an iteration count above the documented cap (the class of
/// defect D5, README.md).
pub const CAP_EXCEEDED: &str = "D5: ";

/// Prefix of the message of an Optimal with a NaN or infinite entry (the class of
/// defect D6, README.md).
pub const NOT_FINITE: &str = "D6: ";

/// The kind of outcome, for comparing front-ends.
pub fn kind(r: &Result<(), SolveError>) -> &'static str {
    Status::of(r).as_str()
}

/// Everything a solve's outcome must satisfy, whatever it is. `solution` is the solver's
/// `solution()` after the solve.
pub fn check_outcome<T: Real>(
    prob: &Problem,
    warm: &[Constraint],
    result: &Result<(), SolveError>,
    solution: &Answer,
    settings: &Settings<T>,
) -> Result<(), String> {
    let invalid = invalid_reason::<T>(prob, warm);
    match (result, &invalid) {
        (Err(SolveError::InvalidInput(_)), Some(_)) => return Ok(()),
        (Err(SolveError::InvalidInput(e)), None) => {
            return Err(format!("valid input reported invalid: {e}"))
        }
        (_, Some(why)) => {
            return Err(format!(
                "invalid input ({why}) not reported: {}",
                kind(result)
            ))
        }
        (_, None) => {}
    }
    if solution.status != Status::of(result) {
        return Err(format!(
            "the solution's status {} is not the solve's {}",
            solution.status,
            kind(result)
        ));
    }
    let cap = iteration_cap(settings, prob);
    if solution.iterations > cap {
        return Err(format!(
            "{CAP_EXCEEDED}{} iterations > the cap {cap}",
            solution.iterations
        ));
    }
    match result {
        Ok(()) => check_optimal(prob, solution, settings),
        Err(SolveError::Infeasible { .. }) => check_certificate(prob, solution, settings),
        Err(SolveError::Unbounded) => check_unbounded(prob, solution, settings),
        Err(SolveError::MaxProximalSteps { steps, .. }) if *steps > settings.max_proximal_steps => {
            Err(format!(
                "{CAP_EXCEEDED}{steps} proximal steps > the cap {}",
                settings.max_proximal_steps
            ))
        }
        Err(SolveError::MaxIterations { iterations }) => {
            if *iterations > cap {
                Err(format!(
                    "{CAP_EXCEEDED}MaxIterations {{ {iterations} }} > the cap {cap}"
                ))
            } else {
                Ok(())
            }
        }
        Err(SolveError::NotConvex { pivot, .. }) if *pivot >= prob.n.max(1) => {
            Err(format!("NotConvex names pivot {pivot} of {}", prob.n))
        }
        Err(_) => Ok(()),
    }
}

/// Two solves of the same data by the two front-ends: the same kind of outcome, and the
/// same `x` when optimal.
pub fn check_agree(
    r1: &Result<(), SolveError>,
    x1: &[f64],
    r2: &Result<(), SolveError>,
    x2: &[f64],
    precision: Precision,
) -> Result<(), String> {
    if kind(r1) != kind(r2) {
        return Err(format!("front-ends disagree: {r1:?} vs {r2:?}"));
    }
    if r1.is_ok() {
        let xmax = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (a, b)) in x1.iter().zip(x2).enumerate() {
            if !((a - b).abs() <= precision.scaled(1e-9) * xmax) {
                return Err(format!("front-ends disagree on x[{i}]: {a:e} vs {b:e}"));
            }
        }
    }
    Ok(())
}
