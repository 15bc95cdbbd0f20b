//! qp-dual (fixed-size and runtime-sized) against clarabel on random strictly convex QPs of
//! the paper's shapes, and a size sweep. Every timed call is a complete cold solve
//! (factorization of P included); clarabel's figure includes its setup for the same reason,
//! and `clarabel-solve` times its solve alone. Each benchmark cycles through `COUNT` different
//! problems so the branch predictor cannot learn one.
//!
//! Run: `CARGO_TARGET_DIR=target-bench cargo bench -p benches --bench qp`, then
//! `cargo run --release -p benches --bin bench_table` for the medians table.

use std::hint::black_box;
use std::time::Duration;

use benches::{clarabel_settings, problem_set, QpData, Shape, SWEEP_SIZES};
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use qp_dual::{DynSolver, FixedSolver};

/// Different problems per shape, cycled through.
const COUNT: usize = 16;

fn bench_fixed<const N: usize, const ME: usize, const MI: usize>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    data: &[QpData],
) {
    let problems: Vec<_> = data.iter().map(|d| d.to_fixed::<N, ME, MI>()).collect();
    let mut solver = Box::new(FixedSolver::<N, ME, MI>::new());
    for p in &problems {
        solver
            .solve(p)
            .expect("qp-dual fixed solves every generated problem");
    }
    let mut k = 0;
    c.bench_function(id, |b| {
        b.iter(|| {
            let p = &problems[k];
            k = (k + 1) % problems.len();
            black_box(solver.solve(black_box(p)).map(|s| s.objective).ok())
        })
    });
}

fn bench_dyn(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    data: &[QpData],
) {
    let s = data[0].shape;
    let problems: Vec<_> = data.iter().map(|d| d.problem()).collect();
    let mut solver = DynSolver::new(s.n, s.me, s.mi);
    for p in &problems {
        solver
            .solve(p)
            .expect("qp-dual dyn solves every generated problem");
    }
    let mut k = 0;
    c.bench_function(id, |b| {
        b.iter(|| {
            let p = &problems[k];
            k = (k + 1) % problems.len();
            black_box(solver.solve(black_box(p)).map(|s| s.objective).ok())
        })
    });
}

fn bench_clarabel(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    setup_id: BenchmarkId,
    solve_id: Option<BenchmarkId>,
    data: &[QpData],
) {
    let problems: Vec<_> = data.iter().map(|d| d.clarabel()).collect();
    let settings = clarabel_settings();
    let mut k = 0;
    c.bench_function(setup_id, |b| {
        b.iter(|| {
            let p = &problems[k];
            k = (k + 1) % problems.len();
            let solver = black_box(p).solve(&settings);
            black_box(solver.solution.obj_val)
        })
    });
    if let Some(id) = solve_id {
        let mut k = 0;
        c.bench_function(id, |b| {
            b.iter_batched_ref(
                || {
                    let p = &problems[k];
                    k = (k + 1) % problems.len();
                    p.setup(&settings)
                },
                |solver| {
                    clarabel::solver::IPSolver::solve(solver);
                    black_box(solver.solution.obj_val)
                },
                BatchSize::SmallInput,
            )
        });
    }
}

macro_rules! paper_shape {
    ($c:expr, $n:literal, $me:literal, $mi:literal) => {{
        let shape = Shape::new($n, $me, $mi);
        let data = problem_set(shape, COUNT);
        let mut g = $c.benchmark_group(format!("{}x{}x{}", $n, $me, $mi));
        bench_fixed::<$n, $me, $mi>(&mut g, BenchmarkId::from_parameter("qp-dual-fixed"), &data);
        bench_dyn(&mut g, BenchmarkId::from_parameter("qp-dual-dyn"), &data);
        bench_clarabel(
            &mut g,
            BenchmarkId::from_parameter("clarabel"),
            Some(BenchmarkId::from_parameter("clarabel-solve")),
            &data,
        );
        g.finish();
    }};
}

fn paper_shapes(c: &mut Criterion) {
    paper_shape!(c, 12, 6, 8);
    paper_shape!(c, 12, 6, 32);
    paper_shape!(c, 26, 18, 0);
    paper_shape!(c, 38, 24, 8);
}

macro_rules! sweep_fixed {
    ($g:expr, $n:literal) => {{
        let data = problem_set(Shape::new($n, 0, $n), COUNT);
        bench_fixed::<$n, 0, $n>($g, BenchmarkId::new("qp-dual-fixed", $n), &data);
    }};
}

fn sweep(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(30);
    for n in SWEEP_SIZES {
        let data = problem_set(Shape::new(n, 0, n), COUNT);
        bench_dyn(&mut g, BenchmarkId::new("qp-dual-dyn", n), &data);
        bench_clarabel(&mut g, BenchmarkId::new("clarabel", n), None, &data);
    }
    sweep_fixed!(&mut g, 6);
    sweep_fixed!(&mut g, 10);
    sweep_fixed!(&mut g, 20);
    sweep_fixed!(&mut g, 40);
    sweep_fixed!(&mut g, 70);
    sweep_fixed!(&mut g, 100);
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = paper_shapes, sweep
}
criterion_main!(benches);
