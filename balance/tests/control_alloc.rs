//! A control step allocates nothing, for every row of Table 3: a counting global allocator
//! (per thread) around whole steps (dynamics, references, FO, MO, metrics, integration).

use balance::experiment::{Config, Row, Simulation};
use balance::Model;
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
    let model = Model::humanoid();
    let config = Config::default_for(&model);
    for row in Row::ALL {
        let mut sim = Simulation::new(&model, config).unwrap();
        // Past the start of the motion, then count over steps that solve real problems
        // (active friction rows included at the end of the shift).
        for _ in 0..50 {
            sim.step(row).unwrap();
        }
        let before = allocations();
        let mut iterations = 0;
        for _ in 0..150 {
            let rec = sim.step(row).unwrap();
            iterations += rec.fo_iterations + rec.mo_iterations;
        }
        let n = allocations() - before;
        assert_eq!(
            n,
            0,
            "row {}: {n} allocations in 150 control steps",
            row.number()
        );
        if row != Row::PinvPinv {
            assert!(iterations > 0);
        }
    }
}
