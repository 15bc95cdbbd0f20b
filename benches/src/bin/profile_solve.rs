//! A bench-like driver for profilers (callgrind, perf): repeated cold solves of the generated
//! problems of one paper shape, cycling through 16 of them as the criterion bench does.
//!
//! Usage: `profile_solve SHAPE [REPS] [fixed|dyn]`, SHAPE one of 12x6x8, 12x6x32, 26x18x0,
//! 38x24x8. Prints the sum of the objectives so the work cannot be optimised away.

use std::hint::black_box;

use benches::{problem_set, QpData, Shape};
use qp_dual::{DynSolver, FixedSolver};

const COUNT: usize = 16;

#[inline(never)]
fn run_fixed<const N: usize, const ME: usize, const MI: usize>(
    data: &[QpData],
    reps: usize,
) -> f64 {
    let problems: Vec<_> = data.iter().map(|d| d.to_fixed::<N, ME, MI>()).collect();
    let mut solver = Box::new(FixedSolver::<N, ME, MI>::new());
    let mut sum = 0.0;
    for r in 0..reps {
        let p = &problems[r % problems.len()];
        sum += solver
            .solve(black_box(p))
            .map(|s| s.objective)
            .unwrap_or(f64::NAN);
    }
    sum
}

#[inline(never)]
fn run_dyn(data: &[QpData], reps: usize) -> f64 {
    let s = data[0].shape;
    let problems: Vec<_> = data.iter().map(|d| d.problem()).collect();
    let mut solver = DynSolver::new(s.n, s.me, s.mi);
    let mut sum = 0.0;
    for r in 0..reps {
        let p = &problems[r % problems.len()];
        sum += solver
            .solve(black_box(p))
            .map(|s| s.objective)
            .unwrap_or(f64::NAN);
    }
    sum
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shape = args.first().map(String::as_str).unwrap_or("12x6x8");
    let reps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let dynamic = args.get(2).is_some_and(|s| s == "dyn");
    let dims: Vec<usize> = shape.split('x').filter_map(|s| s.parse().ok()).collect();
    let [n, me, mi] = dims[..] else {
        eprintln!("shape must look like 12x6x8");
        std::process::exit(2);
    };
    let data = problem_set(Shape::new(n, me, mi), COUNT);
    let sum = if dynamic {
        run_dyn(&data, reps)
    } else {
        match (n, me, mi) {
            (12, 6, 8) => run_fixed::<12, 6, 8>(&data, reps),
            (12, 6, 32) => run_fixed::<12, 6, 32>(&data, reps),
            (26, 18, 0) => run_fixed::<26, 18, 0>(&data, reps),
            (38, 24, 8) => run_fixed::<38, 24, 8>(&data, reps),
            _ => run_dyn(&data, reps),
        }
    };
    println!("{shape} x {reps}: objective sum {sum}");
}
