//! The balance QPs of the CoM-shift experiment, taken from a real run (the state at t = 1 s,
//! mid-shift), qp-dual against clarabel on exactly the same problem, plus the controllers
//! and the whole control step, on the paper's robot and on TALOS (32 joints).
//!
//! - `qp-dual cold`: a complete cold solve of the problem as the controller built it, by the
//!   runtime-sized `DynSolver` (the figure that compares with clarabel).
//! - `controller`: the controller's formulate + solve as the experiment runs it.
//! - `clarabel`: setup + solve (clarabel has to see the data), default settings.
//! - `control step`: update (dynamics, task terms, stabilizer) + FO + MO at the same state
//!   (no integration).
//!
//! Run: `CARGO_TARGET_DIR=target-bench cargo bench -p benches --bench balance`

use std::hint::black_box;
use std::time::Duration;

use balance::experiment::{Config, Row, Simulation};
use balance::{Robot, RobotSpec};
use benches::{clarabel_settings, QpData, Shape};
use criterion::{criterion_group, criterion_main, Criterion};
use qp_dual::{DynSolver, Problem};

fn robots() -> Vec<(&'static str, Robot)> {
    let talos = RobotSpec::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../balance/models/talos/talos.toml"
    ))
    .and_then(|s| s.load())
    .expect("the vendored TALOS");
    vec![
        ("humanoid", Robot::humanoid().expect("humanoid")),
        ("talos", talos),
    ]
}

/// The simulation of `row` after 1 s, with the controller holding the problems of t = 1 s.
fn state_at_1s(robot: &Robot, row: Row) -> Simulation {
    let config = Config::default_for(&robot.model, &robot.task);
    let mut sim = Simulation::new(&robot.model, &robot.task, &robot.posture, config, row)
        .expect("the controller");
    for _ in 0..100 {
        sim.step().expect("the experiment runs");
    }
    sim.control().expect("the experiment runs");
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

fn compare(c: &mut Criterion, name: &str, problem: &Problem) {
    let (n, me, mi) = (problem.n, problem.b.len(), problem.l.len());
    let mut solver = DynSolver::new(n, me, mi);
    let ours = solver
        .solve(problem)
        .expect("qp-dual solves the balance QP");
    let (obj, it) = (ours.objective, ours.iterations);
    let x: Vec<f64> = ours.x.to_vec();
    let data = qp_data(problem);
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
        b.iter(|| black_box(solver.solve(black_box(problem)).map(|s| s.objective).ok()))
    });
    g.bench_function("clarabel", |b| {
        b.iter(|| black_box(cq.solve(black_box(&settings)).solution.obj_val))
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    for (robot_name, robot) in robots() {
        let seq = state_at_1s(&robot, Row::QpQp);
        let ns = state_at_1s(&robot, Row::NonSequential);
        let jsid = state_at_1s(&robot, Row::QpJsid);
        let cd = state_at_1s(&robot, Row::CompleteDynamics);
        // The torque rows' QPs (row 6's second, the JSID QP; row 7's one).
        let torque_qps = jsid.controller.qps().skip(1).chain(cd.controller.qps());
        for qp in seq
            .controller
            .qps()
            .chain(ns.controller.qps())
            .chain(torque_qps)
        {
            let (n, me, mi) = qp.dims();
            let name = format!("{robot_name} {} {n}/{me}/{mi}", qp.name());
            compare(c, &name, &qp.problem());
        }
        let mut g = c.benchmark_group(format!("{robot_name} controllers (formulate + solve)"));
        for (label, row, force) in [
            ("FO-QP", Row::QpQp, true),
            ("FO-pinv", Row::PinvPinv, true),
            ("MO-QP", Row::QpQp, false),
            ("MO-pinv", Row::PinvPinv, false),
            ("non-sequential", Row::NonSequential, true),
            ("JSID (row 6)", Row::QpJsid, false),
            ("CD (row 7)", Row::CompleteDynamics, true),
        ] {
            let mut sim = state_at_1s(&robot, row);
            g.bench_function(label, |b| {
                b.iter(|| {
                    let ctl = &mut sim.controller;
                    black_box(
                        if force {
                            ctl.solve_forces()
                        } else {
                            ctl.solve_motion()
                        }
                        .is_ok(),
                    )
                })
            });
        }
        g.finish();

        let mut g = c.benchmark_group(format!(
            "{robot_name} control step (dynamics + references + FO + MO)"
        ));
        for row in Row::ALL {
            let mut sim = state_at_1s(&robot, row);
            g.bench_function(format!("row {}", row.number()), |b| {
                b.iter(|| black_box(sim.control().map(|t| t.fo_ns).ok()))
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
