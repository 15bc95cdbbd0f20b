//! A control step allocates nothing, for every row of Table 3, on the paper's robot (the
//! const-generic solvers) and on TALOS (the runtime-sized ones), in both formulations: a
//! counting global allocator (per thread) around whole steps (dynamics, references, FO, MO,
//! metrics, integration).

use balance::experiment::{Config, Row, Simulation};
use balance::{Formulation, Robot, RobotSpec};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 10]);
    assert!(allocations() > before);
    drop(v);
}

#[test]
fn control_steps_of_every_row_allocate_nothing() {
    let talos = RobotSpec::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/talos/talos.toml"
    ))
    .unwrap()
    .load()
    .unwrap();
    for (name, robot) in [("humanoid", Robot::humanoid().unwrap()), ("talos", talos)] {
        let (model, task) = (&robot.model, &robot.task);
        for formulation in [Formulation::Structured, Formulation::Paper] {
            let mut config = Config::default_for(model, task);
            config.formulation = formulation;
            for row in Row::ALL {
                let mut sim = Simulation::new(model, task, &robot.posture, config, row).unwrap();
                for qp in sim.controller.qps() {
                    // The wrench QP has the same sizes on every robot.
                    let want = name == "humanoid" || qp.name() == "FO-QP";
                    assert_eq!(
                        qp.is_fixed_size(),
                        want,
                        "{name} {}: const-generic",
                        qp.name()
                    );
                }
                // Into the motion, then count over steps that solve real problems.
                for _ in 0..30 {
                    sim.step().unwrap();
                }
                let before = allocations();
                let mut iterations = 0;
                for _ in 0..60 {
                    let rec = sim.step().unwrap();
                    iterations += rec.fo_iterations + rec.mo_iterations;
                }
                let n = allocations() - before;
                assert_eq!(
                    n,
                    0,
                    "{name} {formulation:?} row {}: {n} allocations in 60 control steps",
                    row.number()
                );
                if matches!(
                    row,
                    Row::PinvQp
                        | Row::QpQp
                        | Row::NonSequential
                        | Row::QpJsid
                        | Row::CompleteDynamics
                ) {
                    assert!(iterations > 0);
                }
            }
        }
    }
}
