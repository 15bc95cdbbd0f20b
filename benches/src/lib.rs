//! Shared problem generators for the criterion benchmarks.
//!
//! Every problem is a random strictly convex dense QP
//!
//! ```text
//! minimize    1/2 x'Px + q'x
//! subject to  A x = b,   l <= C x <= u,   lb <= x <= ub (optional)
//! ```
//!
//! built around a known point `x0` that satisfies every row, so it is always feasible.
//! `P = M M' + delta I` with `delta = lambda_max(M M') / kappa`, `kappa` drawn in
//! `[1e2, 1e3]`, so `cond(P) <= kappa + 1`. The linear term places the unconstrained minimum at
//! `x0 + w` for a random `w` large enough to violate some of the inequality rows, so the
//! optimum has a mix of active and inactive rows.
//!
//! The data is held in a neutral owned form ([`QpData`], row-major `Vec<f64>`) and can be
//! viewed as a [`qp_dual::Problem`], copied into a [`qp_dual::FixedProblem`], or converted to
//! a clarabel problem ([`ClarabelQp`]) with the same rows, so both solvers get exactly the
//! same QP.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, SupportedConeT, ZeroConeT,
};
use qp_dual::{DynSolver, FixedProblem, Problem, INFINITY_BOUND};

/// A small deterministic PRNG (splitmix64): good enough for test data, no dependency.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (core::f64::consts::TAU * u2).cos()
    }
}

/// The dimensions of a generated problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    /// Variables.
    pub n: usize,
    /// Equality rows.
    pub me: usize,
    /// Two-sided inequality rows (each side may be absent).
    pub mi: usize,
    /// Whether to generate bounds `lb <= x <= ub`.
    pub bounds: bool,
}

impl Shape {
    pub const fn new(n: usize, me: usize, mi: usize) -> Self {
        Shape {
            n,
            me,
            mi,
            bounds: false,
        }
    }

    pub const fn with_bounds(self) -> Self {
        Shape {
            bounds: true,
            ..self
        }
    }

    /// `n/me/mi` (and `+b` with bounds), as used in benchmark names.
    pub fn label(&self) -> String {
        let b = if self.bounds { "+b" } else { "" };
        format!("{}/{}/{}{}", self.n, self.me, self.mi, b)
    }
}

/// The paper's shapes: FO-QP (8 and 32 friction rows), MO-QP, and the non-sequential QP.
pub const PAPER_SHAPES: [Shape; 4] = [
    Shape::new(12, 6, 8),
    Shape::new(12, 6, 32),
    Shape::new(26, 18, 0),
    Shape::new(38, 24, 8),
];

/// The size sweep: `n` variables, `n` inequality rows, no equalities.
pub const SWEEP_SIZES: [usize; 6] = [6, 10, 20, 40, 70, 100];

/// A QP in neutral owned form; matrices row-major. `lb`/`ub` are empty when the problem has
/// no bounds; absent sides are `±inf`.
#[derive(Clone, Debug)]
pub struct QpData {
    pub shape: Shape,
    pub seed: u64,
    pub n: usize,
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    pub l: Vec<f64>,
    pub u: Vec<f64>,
    pub lb: Vec<f64>,
    pub ub: Vec<f64>,
    /// The feasible point the problem was built around.
    pub x0: Vec<f64>,
    /// The bound `kappa` used for `delta` (`cond(P) <= kappa + 1`).
    pub kappa: f64,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

fn finite(v: f64) -> bool {
    v.abs() < INFINITY_BOUND
}

/// `y = P x` for a row-major `n x n` matrix.
fn matvec(n: usize, p: &[f64], x: &[f64]) -> Vec<f64> {
    (0..n).map(|i| dot(&p[i * n..i * n + n], x)).collect()
}

/// Largest eigenvalue of a symmetric positive semidefinite matrix by power iteration.
fn lambda_max(n: usize, p: &[f64], rng: &mut SplitMix64) -> f64 {
    let mut v: Vec<f64> = (0..n).map(|_| 1.0 + 0.1 * rng.uniform()).collect();
    let mut lambda = 0.0;
    for _ in 0..200 {
        let nv = norm(&v);
        v.iter_mut().for_each(|x| *x /= nv);
        let w = matvec(n, p, &v);
        lambda = dot(&v, &w);
        v = w;
    }
    lambda
}

/// A random strictly convex QP of the given shape. Deterministic in `(shape, seed)`.
pub fn generate(shape: Shape, seed: u64) -> QpData {
    let Shape { n, me, mi, bounds } = shape;
    // Mix the shape into the stream so equal seeds of different shapes differ.
    let mut rng = SplitMix64::new(
        seed.wrapping_mul(0x2545_F491_4F6C_DD1D)
            ^ ((n as u64) << 40 | (me as u64) << 20 | mi as u64 | (bounds as u64) << 60),
    );

    // P = M M' + delta I.
    let m: Vec<f64> = (0..n * n).map(|_| rng.normal()).collect();
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let v = dot(&m[i * n..i * n + n], &m[j * n..j * n + n]);
            p[i * n + j] = v;
            p[j * n + i] = v;
        }
    }
    let kappa = 10f64.powf(rng.range(2.0, 3.0));
    let delta = lambda_max(n, &p, &mut rng).max(1.0) / kappa;
    for i in 0..n {
        p[i * n + i] += delta;
    }

    let x0: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();

    // Equalities through x0.
    let a: Vec<f64> = (0..me * n).map(|_| rng.normal()).collect();
    let b: Vec<f64> = (0..me).map(|i| dot(&a[i * n..i * n + n], &x0)).collect();

    // Inequality rows with x0 strictly inside; gaps relative to the row norm.
    let c: Vec<f64> = (0..mi * n).map(|_| rng.normal()).collect();
    let mut l = vec![f64::NEG_INFINITY; mi];
    let mut u = vec![f64::INFINITY; mi];
    for i in 0..mi {
        let row = &c[i * n..i * n + n];
        let r = dot(row, &x0);
        let rn = norm(row);
        let kind = rng.uniform();
        let gap_l = rn * rng.range(0.05, 1.0);
        let gap_u = rn * rng.range(0.05, 1.0);
        if kind < 0.5 {
            l[i] = r - gap_l;
            u[i] = r + gap_u;
        } else if kind < 0.75 {
            l[i] = r - gap_l;
        } else {
            u[i] = r + gap_u;
        }
    }

    let (mut lb, mut ub) = (Vec::new(), Vec::new());
    if bounds {
        lb = vec![f64::NEG_INFINITY; n];
        ub = vec![f64::INFINITY; n];
        for j in 0..n {
            if rng.uniform() < 0.8 {
                lb[j] = x0[j] - rng.range(0.05, 1.0);
            }
            if rng.uniform() < 0.8 {
                ub[j] = x0[j] + rng.range(0.05, 1.0);
            }
        }
    }

    // Unconstrained minimum at x0 + w, |w_j| ~ 1.5: outside many rows.
    let xu: Vec<f64> = x0.iter().map(|x| x + 1.5 * rng.normal()).collect();
    let q: Vec<f64> = matvec(n, &p, &xu).into_iter().map(|v| -v).collect();

    QpData {
        shape,
        seed,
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
        x0,
        kappa,
    }
}

/// `count` problems of one shape, seeds `0..count`.
pub fn problem_set(shape: Shape, count: usize) -> Vec<QpData> {
    (0..count as u64).map(|s| generate(shape, s)).collect()
}

impl QpData {
    /// The runtime-sized view qp-dual's [`DynSolver`] takes.
    pub fn problem(&self) -> Problem<'_> {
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

    /// Copies the data into a fixed-size problem of matching dimensions.
    ///
    /// Panics if `N, ME, MI` do not match the shape.
    pub fn fill_fixed<const N: usize, const ME: usize, const MI: usize>(
        &self,
        fp: &mut FixedProblem<N, ME, MI>,
    ) {
        let s = self.shape;
        assert!(
            (N, ME, MI) == (s.n, s.me, s.mi),
            "FixedProblem<{N}, {ME}, {MI}> does not match shape {}",
            s.label()
        );
        let n = N;
        for i in 0..N {
            fp.p[i].copy_from_slice(&self.p[i * n..i * n + n]);
        }
        fp.q.copy_from_slice(&self.q);
        for i in 0..ME {
            fp.a[i].copy_from_slice(&self.a[i * n..i * n + n]);
        }
        fp.b.copy_from_slice(&self.b);
        for i in 0..MI {
            fp.c[i].copy_from_slice(&self.c[i * n..i * n + n]);
        }
        fp.l.copy_from_slice(&self.l);
        fp.u.copy_from_slice(&self.u);
        if self.lb.is_empty() {
            fp.lb = [f64::NEG_INFINITY; N];
            fp.ub = [f64::INFINITY; N];
        } else {
            fp.lb.copy_from_slice(&self.lb);
            fp.ub.copy_from_slice(&self.ub);
        }
    }

    /// A boxed fixed-size copy (boxed so large shapes do not sit on the stack).
    pub fn to_fixed<const N: usize, const ME: usize, const MI: usize>(
        &self,
    ) -> Box<FixedProblem<N, ME, MI>> {
        let mut fp = Box::<FixedProblem<N, ME, MI>>::default();
        self.fill_fixed(&mut fp);
        fp
    }

    /// `1/2 x'Px + q'x`.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let px = matvec(self.n, &self.p, x);
        0.5 * dot(x, &px) + dot(&self.q, x)
    }

    /// Largest violation of any row side at `x` (absolute).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        let n = self.n;
        let mut worst = 0.0f64;
        for i in 0..self.b.len() {
            worst = worst.max((dot(&self.a[i * n..i * n + n], x) - self.b[i]).abs());
        }
        for i in 0..self.l.len() {
            let cx = dot(&self.c[i * n..i * n + n], x);
            worst = worst.max(self.l[i] - cx).max(cx - self.u[i]);
        }
        for j in 0..self.lb.len() {
            worst = worst.max(self.lb[j] - x[j]).max(x[j] - self.ub[j]);
        }
        worst
    }

    /// The same QP for clarabel: `P` upper triangle, rows `[A; C (finite u); -C (finite l);
    /// e_j (finite ub); -e_j (finite lb)]` with cones `Zero(me) x Nonnegative(rest)`.
    pub fn clarabel(&self) -> ClarabelQp {
        let n = self.n;
        let me = self.b.len();
        // Upper triangle of P, column by column.
        let mut colptr = vec![0usize];
        let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
        for j in 0..n {
            for i in 0..=j {
                let v = self.p[i * n + j];
                if v != 0.0 {
                    rowval.push(i);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(n, n, colptr, rowval, nzval);

        // Dense rows of the stacked constraint matrix and their right-hand sides.
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut b = Vec::new();
        for i in 0..me {
            rows.push(self.a[i * n..i * n + n].to_vec());
            b.push(self.b[i]);
        }
        for i in 0..self.l.len() {
            let row = &self.c[i * n..i * n + n];
            if finite(self.u[i]) {
                rows.push(row.to_vec());
                b.push(self.u[i]);
            }
            if finite(self.l[i]) {
                rows.push(row.iter().map(|v| -v).collect());
                b.push(-self.l[i]);
            }
        }
        for j in 0..self.lb.len() {
            let mut e = vec![0.0; n];
            if finite(self.ub[j]) {
                e[j] = 1.0;
                rows.push(e.clone());
                b.push(self.ub[j]);
            }
            if finite(self.lb[j]) {
                e[j] = -1.0;
                rows.push(e);
                b.push(-self.lb[j]);
            }
        }
        let m = rows.len();
        let mut colptr = vec![0usize];
        let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
        for j in 0..n {
            for (i, row) in rows.iter().enumerate() {
                if row[j] != 0.0 {
                    rowval.push(i);
                    nzval.push(row[j]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let mut cones = Vec::new();
        if me > 0 {
            cones.push(ZeroConeT(me));
        }
        if m > me {
            cones.push(NonnegativeConeT(m - me));
        }
        ClarabelQp {
            p,
            q: self.q.clone(),
            a,
            b,
            cones,
        }
    }
}

/// A QP in clarabel's form: `min 1/2 x'Px + q'x  s.t.  A x + s = b, s in cones`.
#[derive(Clone, Debug)]
pub struct ClarabelQp {
    pub p: CscMatrix<f64>,
    pub q: Vec<f64>,
    pub a: CscMatrix<f64>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
}

/// Default clarabel settings, quiet.
pub fn clarabel_settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .expect("valid clarabel settings")
}

impl ClarabelQp {
    /// Builds clarabel's solver (setup: data copy, equilibration, KKT symbolic factorization).
    pub fn setup(&self, settings: &DefaultSettings<f64>) -> DefaultSolver<f64> {
        DefaultSolver::new(
            &self.p,
            &self.q,
            &self.a,
            &self.b,
            &self.cones,
            settings.clone(),
        )
        .expect("clarabel setup")
    }

    /// Setup and solve; returns the solver so the caller can read the solution.
    pub fn solve(&self, settings: &DefaultSettings<f64>) -> DefaultSolver<f64> {
        let mut solver = self.setup(settings);
        solver.solve();
        solver
    }
}

/// What one comparison of qp-dual against clarabel found.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub shape: Shape,
    pub seed: u64,
    pub qp_dual_objective: f64,
    pub clarabel_objective: f64,
    /// `|f_qp - f_cl| / max(1, |f_qp|)`.
    pub rel_objective_diff: f64,
    /// `max |x_qp - x_cl|`.
    pub x_diff: f64,
    /// Active inequality sides and bounds at qp-dual's optimum (equalities excluded).
    pub active_inequalities: usize,
    pub iterations: usize,
    pub clarabel_iterations: u32,
}

/// Solves `data` with qp-dual (runtime-sized front-end) and clarabel and compares the
/// objectives (both evaluated from the returned `x` with the same formula).
pub fn compare(data: &QpData) -> Result<Comparison, String> {
    let s = data.shape;
    let who = format!("shape {} seed {}", s.label(), data.seed);
    let mut solver = DynSolver::new(s.n, s.me, s.mi);
    let sol = solver
        .solve(&data.problem())
        .map_err(|e| format!("{who}: qp-dual failed: {e} ({e:?})"))?;
    let x_qp = sol.x.to_vec();
    let active_inequalities = sol.active_set.len() - s.me.min(sol.active_set.len());
    let iterations = sol.iterations;
    let f_qp = data.objective(&x_qp);
    if (sol.objective - f_qp).abs() > 1e-9 * f_qp.abs().max(1.0) {
        return Err(format!(
            "{who}: qp-dual reports objective {} but x gives {f_qp}",
            sol.objective
        ));
    }

    let cl = data.clarabel().solve(&clarabel_settings());
    if cl.solution.status != SolverStatus::Solved {
        return Err(format!("{who}: clarabel status {:?}", cl.solution.status));
    }
    let x_cl = &cl.solution.x;
    let f_cl = data.objective(x_cl);
    let rel = (f_qp - f_cl).abs() / f_qp.abs().max(1.0);
    let x_diff = x_qp
        .iter()
        .zip(x_cl)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Ok(Comparison {
        shape: s,
        seed: data.seed,
        qp_dual_objective: f_qp,
        clarabel_objective: f_cl,
        rel_objective_diff: rel,
        x_diff,
        active_inequalities,
        iterations,
        clarabel_iterations: cl.solution.iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use qp_dual::FixedSolver;

    /// Eigenvalues of a symmetric matrix by cyclic Jacobi (test-only, small n).
    fn eigenvalues(n: usize, p: &[f64]) -> Vec<f64> {
        let mut a = p.to_vec();
        for _sweep in 0..100 {
            let off: f64 = (0..n)
                .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| a[i * n + j] * a[i * n + j])
                .sum();
            if off < 1e-22 * a.iter().map(|v| v * v).sum::<f64>() {
                break;
            }
            for pi in 0..n {
                for qi in pi + 1..n {
                    let apq = a[pi * n + qi];
                    if apq == 0.0 {
                        continue;
                    }
                    let theta = (a[qi * n + qi] - a[pi * n + pi]) / (2.0 * apq);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let t = if theta == 0.0 { 1.0 } else { t };
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for k in 0..n {
                        let (akp, akq) = (a[k * n + pi], a[k * n + qi]);
                        a[k * n + pi] = c * akp - s * akq;
                        a[k * n + qi] = s * akp + c * akq;
                    }
                    for k in 0..n {
                        let (apk, aqk) = (a[pi * n + k], a[qi * n + k]);
                        a[pi * n + k] = c * apk - s * aqk;
                        a[qi * n + k] = s * apk + c * aqk;
                    }
                }
            }
        }
        (0..n).map(|i| a[i * n + i]).collect()
    }

    #[test]
    fn generator_is_deterministic_and_feasible() {
        for shape in PAPER_SHAPES {
            let (d1, d2) = (generate(shape, 3), generate(shape, 3));
            assert_eq!(d1.p, d2.p);
            assert_eq!(d1.q, d2.q);
            assert_ne!(generate(shape, 4).q, d1.q);
            assert!(d1.max_violation(&d1.x0) < 1e-9, "{}", shape.label());
        }
    }

    #[test]
    fn condition_numbers_are_moderate() {
        for shape in PAPER_SHAPES {
            for seed in 0..4 {
                let d = generate(shape, seed);
                let ev = eigenvalues(d.n, &d.p);
                let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
                let cond = hi / lo;
                assert!(lo > 0.0, "{} seed {seed}: not PD", shape.label());
                assert!(
                    (50.0..=1.2e3).contains(&cond),
                    "{} seed {seed}: cond {cond}",
                    shape.label()
                );
            }
        }
    }

    /// The benchmark's claim rests on this: both solvers get the same QP and find the same
    /// optimum, on every problem the benches time.
    #[test]
    fn qp_dual_and_clarabel_agree() {
        let mut shapes: Vec<Shape> = PAPER_SHAPES.to_vec();
        shapes.extend(SWEEP_SIZES.iter().map(|&n| Shape::new(n, 0, n)));
        shapes.push(Shape::new(12, 6, 8).with_bounds());
        shapes.push(Shape::new(20, 5, 20).with_bounds());
        let mut failures = Vec::new();
        for shape in shapes {
            let (mut active, mut inactive) = (0, 0);
            for seed in 0..16 {
                match compare(&generate(shape, seed)) {
                    Ok(c) => {
                        if c.rel_objective_diff > 1e-5 {
                            failures.push(format!("{c:?}"));
                        }
                        active += c.active_inequalities;
                        inactive += shape.mi + if shape.bounds { shape.n } else { 0 };
                    }
                    Err(e) => failures.push(e),
                }
            }
            if shape.mi > 0 {
                // A mix: some rows active, most not.
                assert!(active > 0, "{}: no active rows", shape.label());
                assert!(active < inactive, "{}: every row active", shape.label());
            }
        }
        assert!(failures.is_empty(), "{failures:#?}");
    }

    #[test]
    fn fixed_and_dyn_agree() {
        let data = problem_set(Shape::new(12, 6, 8), 16);
        let mut fixed = FixedSolver::<12, 6, 8>::new();
        let mut dynamic = DynSolver::new(12, 6, 8);
        for d in &data {
            let fp = d.to_fixed::<12, 6, 8>();
            let a = fixed.solve(&fp).expect("fixed").objective;
            let b = dynamic.solve(&d.problem()).expect("dyn").objective;
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "seed {}", d.seed);
        }
    }

    #[test]
    fn clarabel_rows_match_the_problem() {
        let d = generate(Shape::new(12, 6, 8).with_bounds(), 1);
        let cl = d.clarabel();
        let finite_sides = d.l.iter().chain(&d.u).chain(&d.lb).chain(&d.ub);
        let m = d.b.len() + finite_sides.filter(|v| v.is_finite()).count();
        assert_eq!(cl.a.m, m);
        assert_eq!(cl.b.len(), m);
        // x0 is feasible in clarabel's form too: b - A x0 >= 0 on the nonnegative rows.
        let mut ax = vec![0.0; m];
        for j in 0..cl.a.n {
            for k in cl.a.colptr[j]..cl.a.colptr[j + 1] {
                ax[cl.a.rowval[k]] += cl.a.nzval[k] * d.x0[j];
            }
        }
        for i in 0..m {
            let s = cl.b[i] - ax[i];
            if i < d.b.len() {
                assert!(s.abs() < 1e-9);
            } else {
                assert!(s > 0.0);
            }
        }
    }
}
