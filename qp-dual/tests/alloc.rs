//! No allocation in the solve path: a counting global allocator watches the fixed-size
//! solver (and the runtime-sized one after its workspace exists).
#![cfg(feature = "alloc")]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{random_problem, Rng, Shape, LEVELS};
use qp_dual::{DynSolver, FixedProblem, FixedSolver, InitialActiveSet, WarmStart};

struct Counting;

thread_local! {
    // Only the test's own thread is watched and counted: the test harness allocates on its
    // threads too, and the tests run in parallel.
    static WATCHED: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if WATCHED.with(|w| w.get()) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        // SAFETY: forwarding the caller's layout to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|a| a.get());
    WATCHED.with(|w| w.set(true));
    f();
    WATCHED.with(|w| w.set(false));
    ALLOCATIONS.with(|a| a.get()) - before
}

#[test]
fn solves_allocate_nothing() {
    // Build problems (allocating) first.
    let mut rng = Rng(1);
    let s = Shape {
        n: 12,
        me: 6,
        mi: 8,
        bounds: true,
        cond: 100.0,
    };
    let problems: Vec<_> = (0..20).map(|_| random_problem(&mut rng, s).0).collect();
    let fixed: Vec<FixedProblem<12, 6, 8>> = problems
        .iter()
        .map(|o| FixedProblem::from_problem(&o.as_problem()).unwrap())
        .collect();
    let mut fixed_solver = FixedSolver::<12, 6, 8>::new();
    let mut dyn_solver = DynSolver::new(12, 6, 8);
    let warm = WarmStart {
        reuse_factorization: true,
        active_set: InitialActiveSet::Previous,
    };
    let mut solved = 0;
    let count = allocations_during(|| {
        for (qp, o) in fixed.iter().zip(&problems) {
            solved += fixed_solver.solve(qp).is_ok() as usize;
            solved += fixed_solver.solve_warm(qp, &warm).is_ok() as usize;
            solved += dyn_solver.solve(&o.as_problem()).is_ok() as usize;
            solved += dyn_solver.solve_warm(&o.as_problem(), &warm).is_ok() as usize;
        }
        // Error paths too.
        let mut bad = fixed[0].clone();
        bad.q[0] = f64::NAN;
        assert!(fixed_solver.solve(&bad).is_err());
        bad.q[0] = 0.0;
        bad.p[0][0] = -1.0;
        assert!(fixed_solver.solve(&bad).is_err());
    });
    assert_eq!(solved, 80);
    assert_eq!(count, 0, "the solve path allocated {count} times");
    // The counter works: a Vec allocates.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 10]))) > 0);
}

/// The same in single precision, on every dispatch level.
#[test]
fn f32_solves_allocate_nothing() {
    use qp_dual::DenseProblem;
    let mut rng = Rng(2);
    let s = Shape {
        n: 12,
        me: 6,
        mi: 8,
        bounds: true,
        cond: 100.0,
    };
    let problems: Vec<DenseProblem<f32>> = (0..20)
        .map(|_| random_problem(&mut rng, s).0.cast())
        .collect();
    let fixed: Vec<FixedProblem<12, 6, 8, f32>> = problems
        .iter()
        .map(|o| FixedProblem::from_problem(&o.as_problem()).unwrap())
        .collect();
    let mut fixed_solver = FixedSolver::<12, 6, 8, f32>::new();
    let mut dyn_solver = DynSolver::<f32>::with_capacity(12, 6, 8);
    let warm = WarmStart {
        reuse_factorization: true,
        active_set: InitialActiveSet::Previous,
    };
    let mut solved = 0;
    let count = allocations_during(|| {
        for simd in LEVELS {
            fixed_solver.settings.simd = simd;
            dyn_solver.settings.simd = simd;
            for (qp, o) in fixed.iter().zip(&problems) {
                solved += fixed_solver.solve(qp).is_ok() as usize;
                solved += fixed_solver.solve_warm(qp, &warm).is_ok() as usize;
                solved += dyn_solver.solve(&o.as_problem()).is_ok() as usize;
                solved += dyn_solver.solve_warm(&o.as_problem(), &warm).is_ok() as usize;
            }
        }
        let mut bad = fixed[0].clone();
        bad.q[0] = f32::NAN;
        assert!(fixed_solver.solve(&bad).is_err());
    });
    assert_eq!(solved, 240);
    assert_eq!(count, 0, "the f32 solve path allocated {count} times");
}
