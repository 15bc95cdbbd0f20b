//! Test support: an owned problem, a seeded generator of random strictly convex QPs built
//! around a feasible point, and KKT / certificate checks written independently of the solver.
#![allow(dead_code)]

use qp_dual::{Problem, SimdLevel, Solution, INFINITY_BOUND};

/// Every dispatch level, to force each one through `Settings::simd` (a level the CPU lacks
/// falls back to the best one below it).
pub const LEVELS: [SimdLevel; 3] = [SimdLevel::Portable, SimdLevel::Avx2, SimdLevel::Avx512];

/// Row-major owned problem data: the crate's own `DenseProblem`.
#[cfg(feature = "alloc")]
pub use qp_dual::DenseProblem as Owned;

pub fn objective(prob: &Problem, x: &[f64]) -> f64 {
    let n = prob.n;
    let mut f = 0.0;
    for i in 0..n {
        let px: f64 = (0..n).map(|j| prob.p[i * n + j] * x[j]).sum();
        f += x[i] * (0.5 * px + prob.q[i]);
    }
    f
}

/// How much worse than any feasible `x0` a KKT point's objective can be, by convexity:
/// `f(x0) >= f(x) + g'(x0 - x)` with `g = Px + q = -(A'y_eq + C'y_ineq + y_bounds) + res`
/// gives `f(x) - f(x0) <= sum_i |y_i| |side_i - n_i'x| + sum_j |res_j| |x0_j - x_j|`: the
/// complementarity gap of the point plus its stationarity residual along `x0 - x`. (At an
/// ill-conditioned vertex, multipliers of 1e6 times a rounding-size distance of `x` from its
/// active rows make the first term 1e-5 while every KKT test passes.)
pub fn objective_gap_bound(prob: &Problem, sol: &Solution, x0: &[f64]) -> f64 {
    let n = prob.n;
    let x = sol.x;
    let mut res: Vec<f64> = (0..n)
        .map(|i| dotp(row(prob.p, n, i), x) + prob.q[i])
        .collect();
    let mut gap = 0.0;
    for i in 0..prob.me() {
        let r = row(prob.a, n, i);
        let y = sol.y_eq[i];
        gap += y.abs() * (prob.b[i] - dotp(r, x)).abs();
        res.iter_mut().zip(r).for_each(|(s, a)| *s += a * y);
    }
    for i in 0..prob.mi() {
        let r = row(prob.c, n, i);
        let y = sol.y_ineq[i];
        let side = if y > 0.0 { prob.u[i] } else { prob.l[i] };
        if y != 0.0 {
            gap += y.abs() * (side - dotp(r, x)).abs();
        }
        res.iter_mut().zip(r).for_each(|(s, c)| *s += c * y);
    }
    for j in 0..sol.y_bounds.len().min(n) {
        let y = sol.y_bounds[j];
        if y != 0.0 {
            let side = if y > 0.0 { prob.ub[j] } else { prob.lb[j] };
            gap += y.abs() * (side - x[j]).abs();
        }
        res[j] += y;
    }
    gap + (0..n)
        .map(|j| res[j].abs() * (x0[j] - x[j]).abs())
        .sum::<f64>()
}

fn row(m: &[f64], n: usize, i: usize) -> &[f64] {
    &m[i * n..(i + 1) * n]
}

fn dotp(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn finite_lower(v: f64) -> bool {
    v > -INFINITY_BOUND
}
fn finite_upper(v: f64) -> bool {
    v < INFINITY_BOUND
}

/// The solver's documented default absolute tolerance (`Settings::eps_abs`): row sides
/// within it count as satisfied, whatever the data's scale.
pub const EPS_ABS: f64 = 1e-12;

/// KKT at relative tolerance `tol` plus the absolute [`EPS_ABS`]: stationarity (relative to
/// the largest sum of absolute terms), primal feasibility and complementarity (relative to
/// |bound| + |row| |x|), and the multiplier signs.
pub fn check_kkt(prob: &Problem, sol: &Solution, tol: f64) -> Result<(), String> {
    let point = Point {
        x: sol.x,
        y_eq: sol.y_eq,
        y_ineq: sol.y_ineq,
        y_bounds: sol.y_bounds,
    };
    check_kkt_at(prob, &point, tol, EPS_ABS)
}

/// A primal-dual point in the output convention (a [`Solution`]'s vectors, or another
/// precision's converted to f64).
pub struct Point<'a> {
    pub x: &'a [f64],
    pub y_eq: &'a [f64],
    pub y_ineq: &'a [f64],
    pub y_bounds: &'a [f64],
}

/// [`check_kkt`] of a [`Point`], with the absolute tolerance `eps_abs` of its precision.
pub fn check_kkt_at(prob: &Problem, sol: &Point, tol: f64, eps_abs: f64) -> Result<(), String> {
    let n = prob.n;
    let x = sol.x;
    // The size of x the data implies (|q| / |P|) joins |x|: rows through x = 0 are then
    // judged with a tolerance at the rounding level of the data rather than of zero.
    let pmax = prob.p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let qmax = prob.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let xnorm =
        x.iter().map(|v| v * v).sum::<f64>().sqrt() + if pmax > 0.0 { qmax / pmax } else { 0.0 };
    // Stationarity.
    let mut res = vec![0.0; n];
    let mut abs = vec![0.0; n];
    for i in 0..n {
        for j in 0..n {
            res[i] += prob.p[i * n + j] * x[j];
            abs[i] += (prob.p[i * n + j] * x[j]).abs();
        }
        res[i] += prob.q[i];
        abs[i] += prob.q[i].abs();
    }
    let mut add = |m: &[f64], y: &[f64]| {
        for (k, &yk) in y.iter().enumerate() {
            for i in 0..n {
                res[i] += m[k * n + i] * yk;
                abs[i] += (m[k * n + i] * yk).abs();
            }
        }
    };
    add(prob.a, sol.y_eq);
    add(prob.c, sol.y_ineq);
    for i in 0..n {
        res[i] += sol.y_bounds[i];
        abs[i] += sol.y_bounds[i].abs();
    }
    let scale = abs.iter().cloned().fold(1e-300, f64::max);
    let stat = res.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
    if !(stat <= tol) {
        return Err(format!("stationarity residual {stat:e} > {tol:e}"));
    }
    // Primal feasibility and complementarity, row by row.
    let rel_tol = |bound: f64, rnorm: f64| eps_abs + tol * (bound.abs() + rnorm * xnorm);
    for i in 0..prob.me() {
        let r = row(prob.a, n, i);
        let v = dotp(r, x) - prob.b[i];
        let rn = dotp(r, r).sqrt();
        if v.abs() > rel_tol(prob.b[i], rn) {
            return Err(format!("equality {i} violated by {v:e}"));
        }
    }
    // Multipliers are compared with the scale of the gradient.
    let ytol = tol * scale.max(1e-300) * 1e3;
    let check_side =
        |name: &str, i: usize, cx: f64, lo: f64, hi: f64, y: f64, rn: f64| -> Result<(), String> {
            if finite_lower(lo) && lo - cx > rel_tol(lo, rn) {
                return Err(format!("{name} {i}: lower side violated by {:e}", lo - cx));
            }
            if finite_upper(hi) && cx - hi > rel_tol(hi, rn) {
                return Err(format!("{name} {i}: upper side violated by {:e}", cx - hi));
            }
            let at_lower = finite_lower(lo) && (cx - lo).abs() <= 1e3 * rel_tol(lo, rn);
            let at_upper = finite_upper(hi) && (cx - hi).abs() <= 1e3 * rel_tol(hi, rn);
            if y > ytol && !at_upper {
                return Err(format!(
                "{name} {i}: y = {y:e} > 0 but the upper side is not active (cx = {cx}, u = {hi})"
            ));
            }
            if y < -ytol && !at_lower {
                return Err(format!(
                "{name} {i}: y = {y:e} < 0 but the lower side is not active (cx = {cx}, l = {lo})"
            ));
            }
            Ok(())
        };
    for i in 0..prob.mi() {
        let r = row(prob.c, n, i);
        let rn = dotp(r, r).sqrt();
        check_side(
            "inequality",
            i,
            dotp(r, x),
            prob.l[i],
            prob.u[i],
            sol.y_ineq[i],
            rn,
        )?;
    }
    if !prob.lb.is_empty() {
        for j in 0..n {
            check_side(
                "bound",
                j,
                x[j],
                prob.lb[j],
                prob.ub[j],
                sol.y_bounds[j],
                1.0,
            )?;
        }
    } else if sol.y_bounds.iter().any(|&y| y != 0.0) {
        return Err("bound multipliers without bounds".into());
    }
    Ok(())
}

/// A Farkas certificate in the output convention: `A'y_eq + C'y_ineq + y_bounds = 0` (relative
/// to the sum of absolute terms) and the support value
/// `b'y_eq + sum(u y, y > 0) + sum(l y, y < 0) + (bounds)` negative; no weight on an infinite
/// side.
pub fn check_certificate(prob: &Problem, sol: &Solution) -> Result<(), String> {
    let n = prob.n;
    let mut res = vec![0.0; n];
    let mut abs = vec![0.0; n];
    for (k, &y) in sol.y_eq.iter().enumerate() {
        for i in 0..n {
            res[i] += prob.a[k * n + i] * y;
            abs[i] += (prob.a[k * n + i] * y).abs();
        }
    }
    for (k, &y) in sol.y_ineq.iter().enumerate() {
        for i in 0..n {
            res[i] += prob.c[k * n + i] * y;
            abs[i] += (prob.c[k * n + i] * y).abs();
        }
    }
    for i in 0..n {
        res[i] += sol.y_bounds[i];
        abs[i] += sol.y_bounds[i].abs();
    }
    let scale = abs.iter().cloned().fold(0.0, f64::max);
    let resid = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if resid > 1e-8 * scale.max(1e-300) && resid > 1e-12 {
        return Err(format!("A'y + C'y + y_b = {resid:e} (scale {scale:e})"));
    }
    let mut support = 0.0;
    let mut support_abs = 0.0;
    for (k, &y) in sol.y_eq.iter().enumerate() {
        support += prob.b[k] * y;
        support_abs += (prob.b[k] * y).abs();
    }
    let mut side = |y: f64, lo: f64, hi: f64| -> Result<(), String> {
        if y > 0.0 {
            if !finite_upper(hi) {
                return Err(format!("weight {y} on an infinite upper side"));
            }
            support += hi * y;
            support_abs += (hi * y).abs();
        } else if y < 0.0 {
            if !finite_lower(lo) {
                return Err(format!("weight {y} on an infinite lower side"));
            }
            support += lo * y;
            support_abs += (lo * y).abs();
        }
        Ok(())
    };
    for (k, &y) in sol.y_ineq.iter().enumerate() {
        side(y, prob.l[k], prob.u[k])?;
    }
    for (j, &y) in sol.y_bounds.iter().enumerate() {
        if y != 0.0 {
            side(y, prob.lb[j], prob.ub[j])?;
        }
    }
    if !(support < 0.0) {
        return Err(format!("support value {support:e} is not negative"));
    }
    // The negativity must not be rounding noise.
    if -support < 1e-12 * support_abs {
        return Err(format!(
            "support value {support:e} is within rounding of zero ({support_abs:e})"
        ));
    }
    Ok(())
}

/// splitmix64: small, seeded, good enough for test data.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn below(&mut self, k: usize) -> usize {
        (self.next_u64() % k as u64) as usize
    }
    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// A random orthogonal matrix (row-major), by Gram-Schmidt on a Gaussian matrix.
pub fn random_orthogonal(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut m: Vec<f64> = (0..n * n).map(|_| rng.normal()).collect();
    for i in 0..n {
        for k in 0..i {
            let d: f64 = (0..n).map(|j| m[i * n + j] * m[k * n + j]).sum();
            for j in 0..n {
                m[i * n + j] -= d * m[k * n + j];
            }
        }
        let nrm: f64 = (0..n).map(|j| m[i * n + j].powi(2)).sum::<f64>().sqrt();
        for j in 0..n {
            m[i * n + j] /= nrm;
        }
    }
    m
}

/// `P = Q diag(e) Q'` with eigenvalues log-spaced over `[1, cond]` (random order), symmetric
/// by construction.
pub fn random_spd(rng: &mut Rng, n: usize, cond: f64) -> Vec<f64> {
    let qm = random_orthogonal(rng, n);
    let eig: Vec<f64> = (0..n).map(|_| cond.powf(rng.uniform())).collect();
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let v: f64 = (0..n).map(|k| qm[k * n + i] * eig[k] * qm[k * n + j]).sum();
            p[i * n + j] = v;
            p[j * n + i] = v;
        }
    }
    p
}

/// Shape of a random problem.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    pub n: usize,
    pub me: usize,
    pub mi: usize,
    pub bounds: bool,
    pub cond: f64,
}

#[cfg(feature = "alloc")]
/// A random strictly convex QP that `x0` (returned) satisfies: equalities through `x0`,
/// inequality rows of all kinds (lower only, upper only, two-sided, some tight at `x0`),
/// bounds around `x0`, and a linear term that pulls the unconstrained minimum far away so
/// that rows become active.
pub fn random_problem(rng: &mut Rng, s: Shape) -> (Owned, Vec<f64>) {
    let n = s.n;
    let x0: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let p = random_spd(rng, n, s.cond);
    let pscale = (0..n).map(|i| p[i * n + i]).fold(0.0, f64::max);
    let q: Vec<f64> = (0..n).map(|_| rng.normal() * pscale * 3.0).collect();
    let me = s.me.min(n.saturating_sub(1));
    let a: Vec<f64> = (0..me * n).map(|_| rng.normal()).collect();
    let b: Vec<f64> = (0..me).map(|i| dotp(&a[i * n..(i + 1) * n], &x0)).collect();
    let c: Vec<f64> = (0..s.mi * n).map(|_| rng.normal()).collect();
    let mut l = vec![f64::NEG_INFINITY; s.mi];
    let mut u = vec![f64::INFINITY; s.mi];
    for i in 0..s.mi {
        let cx = dotp(&c[i * n..(i + 1) * n], &x0);
        let gap = |rng: &mut Rng| {
            if rng.below(4) == 0 {
                0.0
            } else {
                rng.range(0.0, 1.0)
            }
        };
        match rng.below(3) {
            0 => l[i] = cx - gap(rng),
            1 => u[i] = cx + gap(rng),
            _ => {
                l[i] = cx - gap(rng);
                u[i] = cx + gap(rng);
            }
        }
    }
    let (mut lb, mut ub) = (Vec::new(), Vec::new());
    if s.bounds {
        for &x in &x0 {
            let lo = if rng.below(3) == 0 {
                f64::NEG_INFINITY
            } else {
                x - rng.range(0.0, 1.0)
            };
            let hi = if rng.below(3) == 0 {
                f64::INFINITY
            } else {
                x + rng.range(0.0, 1.0)
            };
            lb.push(lo);
            ub.push(hi);
        }
    }
    (
        Owned {
            n,
            p,
            q,
            a,
            b,
            c,
            l,
            u,
            lb,
            ub,
        },
        x0,
    )
}

/// A certificate of unboundedness in `d`: `|d|_inf = 1`, `P d = 0` (to `tol` of `max |P|`),
/// `q'd < 0`, `A d = 0` and `d` in the recession cone of every finite side and bound (to
/// `tol` of the row's 1-norm).
pub fn check_unbounded(prob: &Problem, d: &[f64], tol: f64) -> Result<(), String> {
    let n = prob.n;
    let dmax = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if (dmax - 1.0).abs() > 1e-12 {
        return Err(format!("|d|_inf = {dmax}, expected 1"));
    }
    let pmax = prob.p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..n {
        let pd = dotp(row(prob.p, n, i), d);
        if pd.abs() > tol * pmax {
            return Err(format!("(P d)[{i}] = {pd:e}"));
        }
    }
    let qd = dotp(prob.q, d);
    if !(qd < 0.0) {
        return Err(format!("q'd = {qd:e} is not negative"));
    }
    let norm1 = |r: &[f64]| r.iter().map(|v| v.abs()).sum::<f64>();
    for i in 0..prob.me() {
        let r = row(prob.a, n, i);
        let ad = dotp(r, d);
        if ad.abs() > tol * norm1(r) {
            return Err(format!("(A d)[{i}] = {ad:e}"));
        }
    }
    for i in 0..prob.mi() {
        let r = row(prob.c, n, i);
        let cd = dotp(r, d);
        if finite_lower(prob.l[i]) && cd < -tol * norm1(r) {
            return Err(format!("(C d)[{i}] = {cd:e} leaves the lower side"));
        }
        if finite_upper(prob.u[i]) && cd > tol * norm1(r) {
            return Err(format!("(C d)[{i}] = {cd:e} leaves the upper side"));
        }
    }
    if !prob.lb.is_empty() {
        for j in 0..n {
            if finite_lower(prob.lb[j]) && d[j] < -tol {
                return Err(format!("d[{j}] = {:e} leaves the lower bound", d[j]));
            }
            if finite_upper(prob.ub[j]) && d[j] > tol {
                return Err(format!("d[{j}] = {:e} leaves the upper bound", d[j]));
            }
        }
    }
    Ok(())
}

/// Planted optima: choose x*, the active rows and their multipliers, derive q and the
/// sides; x* and the multipliers are then the unique answer when the active rows are
/// independent and the multipliers nonzero.
/// A problem with a known optimum (see [`plant`]).
#[cfg(feature = "alloc")]
pub struct Planted {
    pub owned: Owned,
    pub x: Vec<f64>,
    pub y_eq: Vec<f64>,
    pub y_ineq: Vec<f64>,
    pub y_bounds: Vec<f64>,
}

/// `me` equalities, `mi` rows of which `active` are active (alternating sides), bounds with
/// `bounds_active` active; all active rows independent (needs me + active + bounds_active <= n).
#[cfg(feature = "alloc")]
pub fn plant(
    rng: &mut Rng,
    n: usize,
    me: usize,
    mi: usize,
    active: usize,
    bounds_active: usize,
    cond: f64,
) -> Planted {
    assert!(me + active + bounds_active <= n && active <= mi);
    let x: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
    let p = random_spd(rng, n, cond);
    let a: Vec<f64> = (0..me * n).map(|_| rng.normal()).collect();
    let c: Vec<f64> = (0..mi * n).map(|_| rng.normal()).collect();
    let dot = |r: &[f64]| r.iter().zip(&x).map(|(u, v)| u * v).sum::<f64>();
    let b: Vec<f64> = (0..me).map(|i| dot(&a[i * n..(i + 1) * n])).collect();
    let y_eq: Vec<f64> = (0..me).map(|_| rng.range(-3.0, 3.0)).collect();
    let (mut l, mut u, mut y_ineq) = (
        vec![-f64::INFINITY; mi],
        vec![f64::INFINITY; mi],
        vec![0.0; mi],
    );
    for i in 0..mi {
        let cx = dot(&c[i * n..(i + 1) * n]);
        let mag = rng.range(0.5, 3.0);
        if i < active {
            if i % 2 == 0 {
                l[i] = cx;
                u[i] = if rng.below(2) == 0 {
                    f64::INFINITY
                } else {
                    cx + rng.range(0.1, 1.0)
                };
                y_ineq[i] = -mag;
            } else {
                u[i] = cx;
                l[i] = if rng.below(2) == 0 {
                    -f64::INFINITY
                } else {
                    cx - rng.range(0.1, 1.0)
                };
                y_ineq[i] = mag;
            }
        } else {
            // Inactive: strictly inside.
            l[i] = cx - rng.range(0.1, 1.0);
            u[i] = if rng.below(2) == 0 {
                f64::INFINITY
            } else {
                cx + rng.range(0.1, 1.0)
            };
        }
    }
    // Bounds: the last `bounds_active` variables at a bound, the rest strictly inside. With
    // unit-vector rows, independence from the random rows holds with probability one.
    let (mut lb, mut ub, mut y_bounds) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        lb[j] = x[j] - rng.range(0.1, 1.0);
        ub[j] = x[j] + rng.range(0.1, 1.0);
        if j >= n - bounds_active {
            if j % 2 == 0 {
                lb[j] = x[j];
                y_bounds[j] = -rng.range(0.5, 3.0);
            } else {
                ub[j] = x[j];
                y_bounds[j] = rng.range(0.5, 3.0);
            }
        }
    }
    // Stationarity: P x + q + A'y_eq + C'y_ineq + y_bounds = 0.
    let mut q = vec![0.0; n];
    for i in 0..n {
        let mut g: f64 = (0..n).map(|j| p[i * n + j] * x[j]).sum();
        g += (0..me).map(|k| a[k * n + i] * y_eq[k]).sum::<f64>();
        g += (0..mi).map(|k| c[k * n + i] * y_ineq[k]).sum::<f64>();
        g += y_bounds[i];
        q[i] = -g;
    }
    Planted {
        owned: Owned {
            n,
            p,
            q,
            a,
            b,
            c,
            l,
            u,
            lb,
            ub,
        },
        x,
        y_eq,
        y_ineq,
        y_bounds,
    }
}
