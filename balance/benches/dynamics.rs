//! Time of the dynamics the balance controllers need for one state, on the paper's robot
//! (26 velocities) and on TALOS (38): `compute_all` (forward kinematics, A_B, C_B, G_B, the
//! whole bias and gravity vectors, CoM and momentum), then with the task terms
//! (`Inputs::fill`: both sole Jacobians and Jdot qd, P_c, both hand Jacobians and Jdot qd),
//! plus the whole M by CRBA and inverse dynamics by RNEA for reference.
//!
//! `cargo bench -p balance --bench dynamics -- --warm-up-time 1 --measurement-time 3`

use balance::controllers::Inputs;
use balance::{compute_all, crba, integrate, rnea, Data, Robot, RobotSpec};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DVector;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let talos = RobotSpec::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/talos/talos.toml"
    ))
    .and_then(|s| s.load())
    .expect("the vendored TALOS");
    for (name, robot) in [("humanoid", Robot::humanoid().unwrap()), ("talos", talos)] {
        let (model, task) = (&robot.model, &robot.task);
        let mut data = Data::new(model);
        let mut inputs = Inputs::new(model, task);
        let qd = DVector::from_fn(model.nv(), |i, _| 0.3 * ((i as f64) * 0.7).sin());
        let q = integrate(model, &robot.posture, &(&qd * 0.1));
        let qdd = DVector::from_fn(model.nv(), |i, _| ((i as f64) * 1.3).cos());
        let mut g = c.benchmark_group(format!("dynamics {name} (nv = {})", model.nv()));
        g.bench_function("compute_all", |b| {
            b.iter(|| {
                compute_all(model, &mut data, black_box(&q), black_box(&qd));
                black_box(data.a_b()[(0, 0)])
            })
        });
        g.bench_function("compute_all + task terms", |b| {
            b.iter(|| {
                compute_all(model, &mut data, black_box(&q), black_box(&qd));
                inputs.fill(model, &data, task, &q, &qd);
                black_box(inputs.j_feet[0][(0, 0)])
            })
        });
        g.bench_function("crba", |b| {
            b.iter(|| black_box(crba(model, &mut data, black_box(&q))[(0, 0)]))
        });
        g.bench_function("rnea", |b| {
            b.iter(|| black_box(rnea(model, &mut data, black_box(&q), &qd, &qdd)[0]))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
