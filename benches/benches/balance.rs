//! The balance QPs of the CoM-shift experiment, taken from a real run (the state at t = 1 s,
//! mid-shift), qp-dual against clarabel on exactly the same problem, plus the pseudo-inverse
//! controllers and the whole control step.
//!
//! - `qp-dual cold`: a complete cold solve of the problem as the controller built it
//!   (factorization of `P` included, no warm start), the figure that compares with clarabel.
//! - `controller`: the controller's formulate + solve as the experiment runs it (warm active
//!   set where the controller uses one).
//! - `clarabel`: setup + solve (clarabel has to see the data), default settings.
//! - `control step`: dynamics + references + FO + MO at the same state (no integration).
//!
//! Run: `CARGO_TARGET_DIR=target-bench cargo bench -p benches --bench balance`

use std::hint::black_box;
use std::time::Duration;

use balance::experiment::{Config, Row, Simulation};
use balance::Model;
use benches::{clarabel_settings, QpData, Shape};
use criterion::{criterion_group, criterion_main, Criterion};
use qp_dual::{FixedProblem, FixedSolver, Problem};

/// The simulation of `row` after 1 s, with the controllers holding the problems of t = 1 s.
fn state_at_1s(row: Row) -> Box<Simulation> {
    let model = Model::humanoid();
    let config = Config::default_for(&model);
    let mut sim = Simulation::new(&model, config).expect("humanoid");
    for _ in 0..100 {
        sim.step(row).expect("the experiment runs");
    }
    sim.control(row).expect("the experiment runs");
    sim
}

/// The same problem in the benches crate's neutral form (for its clarabel conversion).
fn qp_data(p: &Problem) -> QpData {
    let has_bounds =
        p.lb.iter()
            .chain(p.ub.iter())
            .any(|v| v.abs() < qp_dual::INFINITY_BOUND);
    QpData {
        shape: Shape {
            n: p.n,
            me: p.b.len(),
            mi: p.l.len(),
            bounds: has_bounds,
        },
        seed: 0,
        n: p.n,
        p: p.p.to_vec(),
        q: p.q.to_vec(),
        a: p.a.to_vec(),
        b: p.b.to_vec(),
        c: p.c.to_vec(),
        l: p.l.to_vec(),
        u: p.u.to_vec(),
        lb: if has_bounds {
            p.lb.to_vec()
        } else {
            Vec::new()
        },
        ub: if has_bounds {
            p.ub.to_vec()
        } else {
            Vec::new()
        },
        x0: vec![0.0; p.n],
        kappa: 0.0,
    }
}

fn compare<const N: usize, const ME: usize, const MI: usize>(
    c: &mut Criterion,
    name: &str,
    qp: &FixedProblem<N, ME, MI>,
) {
    let mut solver = Box::new(FixedSolver::<N, ME, MI>::new());
    let ours = solver.solve(qp).expect("qp-dual solves the balance QP");
    let (obj, it) = (ours.objective, ours.iterations);
    let x: Vec<f64> = ours.x.to_vec();
    let data = qp_data(&qp.as_problem());
    let cq = data.clarabel();
    let settings = clarabel_settings();
    let cs = cq.solve(&settings);
    let dx = x
        .iter()
        .zip(&cs.solution.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{name}: qp-dual objective {obj:.9e} ({it} iterations), clarabel {:.9e} ({:?}), max |dx| {dx:.1e}",
        cs.solution.obj_val, cs.solution.status
    );
    let mut g = c.benchmark_group(name);
    g.bench_function("qp-dual cold", |b| {
        b.iter(|| black_box(solver.solve(black_box(qp)).map(|s| s.objective).ok()))
    });
    g.bench_function("clarabel", |b| {
        b.iter(|| black_box(cq.solve(black_box(&settings)).solution.obj_val))
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    let mut seq = state_at_1s(Row::QpQp);
    let mut ns = state_at_1s(Row::NonSequential);
    compare(c, "FO-QP (16) 12/6/8", seq.fo_qp.fixed_problem());
    compare(c, "MO-QP (17) 26/18/0", seq.mo_qp.fixed_problem());
    compare(c, "non-sequential 38/24/8", ns.nonseq.fixed_problem());

    let mut g = c.benchmark_group("controllers (formulate + solve)");
    {
        let s = &mut *seq;
        g.bench_function("FO-QP", |b| {
            b.iter(|| black_box(s.fo_qp.solve(&s.inputs, &s.targets).is_ok()))
        });
        g.bench_function("FO-pinv", |b| {
            b.iter(|| black_box(s.fo_pinv.solve(&s.inputs, &s.targets).is_ok()))
        });
        let f = *s.fo_qp.wrench();
        g.bench_function("MO-QP", |b| {
            b.iter(|| black_box(s.mo_qp.solve(&s.inputs, &s.targets, &f).is_ok()))
        });
        g.bench_function("MO-pinv", |b| {
            b.iter(|| black_box(s.mo_pinv.solve(&s.inputs, &s.targets, &f).is_ok()))
        });
    }
    {
        let s = &mut *ns;
        g.bench_function("non-sequential", |b| {
            b.iter(|| black_box(s.nonseq.solve(&s.inputs, &s.targets).is_ok()))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("control step (dynamics + references + FO + MO)");
    for (label, row) in [
        ("row 1 pinv + pinv", Row::PinvPinv),
        ("row 4 QP + QP", Row::QpQp),
        ("row 5 one QP", Row::NonSequential),
    ] {
        let mut sim = state_at_1s(row);
        g.bench_function(label, |b| {
            b.iter(|| black_box(sim.control(row).map(|t| t.1).ok()))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
