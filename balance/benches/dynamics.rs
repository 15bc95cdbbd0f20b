//! Time of everything the balance controllers need for one state: forward kinematics,
//! A_B, C_B, G_B, both sole Jacobians and Jdot*qd, both hand Jacobians and Jdot*qd
//! (`compute_all`), plus the whole M by CRBA and inverse dynamics by RNEA for reference.
//!
//! `CARGO_TARGET_DIR=/work/main/target-balance cargo bench -p balance --bench dynamics -- --warm-up-time 1 --measurement-time 3`

use balance::{compute_all, crba, initial_posture, integrate, rnea, Data, Model};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DVector;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let qd = DVector::from_fn(model.nv(), |i, _| 0.3 * ((i as f64) * 0.7).sin());
    let q = integrate(&model, &initial_posture(&model).unwrap(), &(&qd * 0.1));
    let qdd = DVector::from_fn(model.nv(), |i, _| ((i as f64) * 1.3).cos());
    c.bench_function("compute_all", |b| {
        b.iter(|| {
            compute_all(&model, &mut data, black_box(&q), black_box(&qd));
            black_box(data.a_b()[(0, 0)])
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| black_box(crba(&model, &mut data, black_box(&q))[(0, 0)]))
    });
    c.bench_function("rnea", |b| {
        b.iter(|| black_box(rnea(&model, &mut data, black_box(&q), &qd, &qdd)[0]))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
