//! Single precision: the same algorithm in `f32`, with tolerances from `f32`'s epsilon
//! (`Settings::<f32>::default()`), checked against the f32 data it was given (converted to
//! f64 exactly) and against the f64 solve of the same problem.
#![cfg(feature = "alloc")]

mod common;

use common::{
    check_kkt_at, objective, plant, random_problem, Owned, Planted, Point, Rng, Shape, LEVELS,
};
use proptest::prelude::*;
use qp_dual::{
    DenseProblem, DynSolver, FixedProblem, FixedSolver, Inaccuracy, Settings, SimdLevel,
    SolveError, Status,
};

/// `Settings::<f32>::default().eps_abs`: sides within it count as satisfied.
const EPS_ABS_F32: f64 = 1e-7;

/// The relative KKT tolerance of the independent check on f32 answers to problems with
/// condition numbers up to 1e3: "about 1e-5" (the solver's own `eps_rel` default is 1e-5;
/// the rounding allowance of its primal test adds up to 4 `eps_rel` times the objective's
/// natural length, which this check counts in its `x` norm).
const KKT_F32: f64 = 5e-5;

fn to_f64(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| x as f64).collect()
}

/// What an f32 solve of a well-conditioned problem may end with.
enum Outcome {
    /// Optimal, and x (in f64) passed the independent KKT check.
    Checked(Vec<f64>),
    /// `Inaccurate` from the solver's own check, with the residuals within a small factor
    /// (`NEAR`) of the tolerances (the point is KKT to a few times 1e-5 and the solver says
    /// it is not to 1e-5), or a certificate that did not verify. Rare (see
    /// `f32_reaches_its_tolerance_on_nearly_every_problem`).
    Flagged,
}

/// How far above its tolerances a flagged answer may be.
const NEAR: f64 = 4.0;

/// Solves `owned` rounded to f32 and checks KKT against the rounded data.
fn solve_f32_checked(owned: &Owned, simd: SimdLevel, tol: f64) -> Result<Outcome, String> {
    let single: DenseProblem<f32> = owned.cast();
    let rounded: Owned = single.cast(); // exactly the data the f32 solve saw
    let mut solver = single.solver();
    solver.settings.simd = simd;
    let sol = match solver.solve(&single.as_problem()) {
        Ok(sol) => sol,
        Err(SolveError::Inaccurate {
            reason:
                Inaccuracy::Kkt {
                    stationarity,
                    primal,
                },
        }) if stationarity <= NEAR && primal <= NEAR => return Ok(Outcome::Flagged),
        // A row that could not be added, with a contradiction at f32's rounding that the
        // certificate check would not call infeasible: refused honestly. Rare (one seed in
        // precision.proptest-regressions, n = 17, 50 rows, cond 73); open in the notes.
        Err(SolveError::Inaccurate {
            reason: Inaccuracy::Certificate,
        }) => return Ok(Outcome::Flagged),
        Err(e) => return Err(format!("{e}")),
    };
    if sol.status != Status::Optimal {
        return Err(format!("status {:?}", sol.status));
    }
    let (x, y_eq, y_ineq, y_bounds) = (
        to_f64(sol.x),
        to_f64(sol.y_eq),
        to_f64(sol.y_ineq),
        to_f64(sol.y_bounds),
    );
    let point = Point {
        x: &x,
        y_eq: &y_eq,
        y_ineq: &y_ineq,
        y_bounds: &y_bounds,
    };
    check_kkt_at(&rounded.as_problem(), &point, tol, EPS_ABS_F32)?;
    let f = objective(&rounded.as_problem(), &x);
    let reported = sol.objective as f64;
    if (f - reported).abs() > 1e-4 * (1.0 + f.abs()) {
        return Err(format!("objective {reported} reported, {f} at x"));
    }
    Ok(Outcome::Checked(x))
}

/// Nearly every well-conditioned problem (cond <= 1e3, up to 40 variables) is solved to
/// f32's default tolerances: at most 1 % flagged `Inaccurate` near them, none worse.
#[test]
fn f32_reaches_its_tolerance_on_nearly_every_problem() {
    let (mut checked, mut flagged) = (0, 0);
    let mut rng = Rng(4242);
    for case in 0..600 {
        let n = 1 + rng.below(40);
        let s = Shape {
            n,
            me: rng.below(n * 4 / 5 + 1),
            mi: rng.below(60),
            bounds: rng.below(2) == 0,
            cond: 10f64.powf(rng.range(0.0, 3.0)),
        };
        let (owned, _) = random_problem(&mut rng, s);
        match solve_f32_checked(&owned, SimdLevel::Auto, KKT_F32) {
            Ok(Outcome::Checked(_)) => checked += 1,
            Ok(Outcome::Flagged) => flagged += 1,
            Err(e) => panic!("case {case} {s:?}: {e}"),
        }
    }
    println!("f32, cond <= 1e3: {checked} optimal and checked, {flagged} flagged inaccurate");
    assert!(
        flagged * 100 <= checked + flagged,
        "{flagged} of {} flagged",
        checked + flagged
    );
}

fn level() -> impl Strategy<Value = SimdLevel> {
    proptest::sample::select(LEVELS.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(300)))]

    /// The KKT property suite in f32 (condition numbers to 1e3), on every dispatch level.
    #[test]
    fn random_feasible_problems_satisfy_kkt_in_f32(
        seed in any::<u64>(),
        n in 1usize..=40,
        eq_frac in 0.0f64..=1.0,
        mi in 0usize..=60,
        bounds in any::<bool>(),
        log_cond in 0.0f64..=3.0,
        simd in level(),
    ) {
        let s = Shape { n, me: ((n as f64) * eq_frac * 0.8) as usize, mi, bounds, cond: 10f64.powf(log_cond) };
        let (owned, _) = random_problem(&mut Rng(seed), s);
        if let Err(msg) = solve_f32_checked(&owned, simd, KKT_F32) {
            return Err(TestCaseError::fail(format!("{s:?} {simd:?}: {msg}")));
        }
    }
}

/// Planted optima in f32: the answer passes KKT against the rounded data, its objective is
/// the planted one to f32's tolerance, and x and the multipliers are the planted ones to
/// what the rounding of the data allows. Rounding the data to f32 is itself a perturbation
/// of 6e-8 relative, and an active set with nearly as many rows as variables can turn it into
/// 1e-3 in the multipliers (the f64 solve of the rounded data moves as much); and a row
/// whose violation is within f32's tolerance may be left out, which changes the other
/// multipliers by as much or more. Hence the tolerances below, and the exact active set and
/// the multipliers only where a quarter of the variables stay free.
#[test]
fn planted_optima_in_f32() {
    let mut rng = Rng(31);
    for trial in 0..200 {
        let n = 2 + rng.below(30);
        let me = rng.below(n / 2 + 1);
        let active = rng.below(n - me + 1);
        let bounds_active = rng.below(n - me - active + 1);
        let mi = active + rng.below(2 * n);
        let cond = 10f64.powf(rng.range(0.0, 3.0));
        let pl = plant(&mut rng, n, me, mi, active, bounds_active, cond);
        check_planted_f32(&pl, trial, |single| {
            let mut solver = single.solver();
            solver.solve(&single.as_problem()).map(|s| answer(&s))
        });
    }
    // The paper's wrench shape on the fixed-size solver, which agrees bit for bit with the
    // runtime-sized one.
    let mut rng = Rng(32);
    for trial in 0..100 {
        let active = rng.below(5);
        let bounds_active = rng.below(12 - 6 - active + 1);
        let pl = plant(&mut rng, 12, 6, 8, active, bounds_active, 1e2);
        check_planted_f32(&pl, trial, |single| {
            let qp = FixedProblem::<12, 6, 8, f32>::from_problem(&single.as_problem()).unwrap();
            let mut fixed = FixedSolver::<12, 6, 8, f32>::new();
            let sol = answer(&fixed.solve(&qp)?);
            let mut dynamic = DynSolver::<f32>::with_capacity(12, 6, 8);
            let dsol = answer(&dynamic.solve(&single.as_problem())?);
            assert_eq!(sol.x, dsol.x, "one algorithm: identical results");
            Ok(sol)
        });
    }
}

/// An f32 answer in f64.
struct Answer {
    x: Vec<f64>,
    y_eq: Vec<f64>,
    y_ineq: Vec<f64>,
    y_bounds: Vec<f64>,
    active: usize,
    objective: f64,
}

fn answer(s: &qp_dual::Solution<'_, f32>) -> Answer {
    Answer {
        x: to_f64(s.x),
        y_eq: to_f64(s.y_eq),
        y_ineq: to_f64(s.y_ineq),
        y_bounds: to_f64(s.y_bounds),
        active: s.active_set.len(),
        objective: s.objective as f64,
    }
}

fn check_planted_f32(
    pl: &Planted,
    trial: usize,
    solve: impl Fn(&DenseProblem<f32>) -> Result<Answer, SolveError>,
) {
    let single: DenseProblem<f32> = pl.owned.cast();
    let rounded: Owned = single.cast();
    let a = solve(&single).unwrap_or_else(|e| panic!("trial {trial}: {e}"));
    let point = Point {
        x: &a.x,
        y_eq: &a.y_eq,
        y_ineq: &a.y_ineq,
        y_bounds: &a.y_bounds,
    };
    check_kkt_at(&rounded.as_problem(), &point, KKT_F32, EPS_ABS_F32)
        .unwrap_or_else(|e| panic!("trial {trial}: {e}"));
    let f = objective(&pl.owned.as_problem(), &pl.x);
    assert!(
        (a.objective - f).abs() <= 1e-4 * (1.0 + f.abs()),
        "trial {trial}: objective {} against the planted {f}",
        a.objective
    );
    let n = pl.owned.n;
    let planted_active = pl.y_eq.len()
        + pl.y_ineq.iter().filter(|&&y| y != 0.0).count()
        + pl.y_bounds.iter().filter(|&&y| y != 0.0).count();
    let (x_tol, y_tol) = if 4 * planted_active <= 3 * n {
        assert_eq!(a.active, planted_active, "trial {trial}: active rows");
        (1e-3, 1e-2)
    } else {
        // Multipliers of a nearly full active set are not determined to f32's tolerance.
        (1e-2, f64::INFINITY)
    };
    assert_recovered(pl, &a, x_tol, y_tol, trial);
}

fn assert_recovered(pl: &Planted, a: &Answer, x_tol: f64, y_tol: f64, trial: usize) {
    let close = |got: &[f64], want: &[f64], name: &str, tol: f64| {
        let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= tol * scale,
                "trial {trial}: {name}[{k}] = {g}, planted {w} (tol {tol:e})"
            );
        }
    };
    close(&a.x, &pl.x, "x", x_tol);
    close(&a.y_eq, &pl.y_eq, "y_eq", y_tol);
    close(&a.y_ineq, &pl.y_ineq, "y_ineq", y_tol);
    close(&a.y_bounds, &pl.y_bounds, "y_bounds", y_tol);
}

/// On the paper's three shapes (FO 12/6/8, MO 26/18/0, non-sequential 38/24/8), well
/// conditioned, the f32 answer is within 1e-4 (relative to |x|) of the f64 answer.
#[test]
fn f32_agrees_with_f64_on_the_papers_shapes() {
    let mut worst: f64 = 0.0;
    for (n, me, mi) in [(12, 6, 8), (26, 18, 0), (38, 24, 8)] {
        for seed in 0..40 {
            let s = Shape {
                n,
                me,
                mi,
                bounds: true,
                cond: 1e2,
            };
            let (owned, _) = random_problem(&mut Rng(1000 + seed), s);
            let single: DenseProblem<f32> = owned.cast();
            let rounded: Owned = single.cast();
            // f64 on the rounded data, so that the difference is the f32 arithmetic's.
            let x64 = rounded
                .solver()
                .solve(&rounded.as_problem())
                .unwrap()
                .x
                .to_vec();
            let x32 = match solve_f32_checked(&owned, SimdLevel::Auto, KKT_F32) {
                Ok(Outcome::Checked(x)) => x,
                Ok(Outcome::Flagged) => panic!("{n}/{me}/{mi} seed {seed}: flagged inaccurate"),
                Err(e) => panic!("{n}/{me}/{mi} seed {seed}: {e}"),
            };
            let scale = x64.iter().fold(1e-30f64, |m, v| m.max(v.abs()));
            let diff = x64
                .iter()
                .zip(&x32)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / scale;
            worst = worst.max(diff);
            assert!(
                diff <= 1e-4,
                "{n}/{me}/{mi} seed {seed}: relative difference {diff:e}"
            );
        }
    }
    println!("largest relative difference f32 against f64: {worst:e}");
}

/// A badly conditioned problem in f32 must not be called optimal with a wrong answer: it is
/// either an error (not convex to f32's precision, inaccurate) or passes the KKT check.
#[test]
fn badly_conditioned_f32_is_refused_or_right() {
    let mut refused = 0;
    let mut solved = 0;
    for seed in 0..60 {
        let s = Shape {
            n: 20,
            me: 6,
            mi: 20,
            bounds: true,
            cond: 1e9,
        };
        let (owned, _) = random_problem(&mut Rng(7000 + seed), s);
        let single: DenseProblem<f32> = owned.cast();
        match single.solver().solve(&single.as_problem()) {
            Ok(_) => {
                solved += 1;
                // Called optimal: then it must pass the check in f32's own terms
                // (the solver's final check uses the same tolerances, scaled to the data).
                solve_f32_checked(&owned, SimdLevel::Auto, 1e-3).unwrap_or_else(|e| {
                    panic!("seed {seed}: called optimal but {e}");
                });
            }
            Err(
                SolveError::Inaccurate { .. }
                | SolveError::NotConvex { .. }
                | SolveError::MaxIterations { .. }
                | SolveError::MaxProximalSteps { .. }
                | SolveError::Infeasible { .. },
            ) => refused += 1,
            Err(e) => panic!("seed {seed}: unexpected {e}"),
        }
    }
    println!("cond 1e9 in f32: {solved} passed the check, {refused} refused");
}

/// The defaults per precision are the documented ones.
#[test]
fn f32_defaults_are_scaled_from_its_epsilon() {
    let s = Settings::<f32>::default();
    assert_eq!(s.eps_abs, 1e-7);
    assert_eq!(s.eps_rel, 1e-5);
    let d = Settings::<f64>::default();
    assert_eq!(d.eps_abs, 1e-12);
    assert_eq!(d.eps_rel, 1e-9);
}
