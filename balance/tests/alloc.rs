//! Computing the quantities for a new state allocates nothing: a counting global allocator
//! (per thread, so tests running in parallel do not disturb each other).

use balance::{
    compute_all, crba, forward_kinematics, frame_jacobian, integrate_into, rnea, Data, Model,
    ReferenceFrame,
};
use nalgebra::{DVector, Matrix6xX};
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
fn computing_a_new_state_allocates_nothing() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let q0 = balance::initial_posture(&model).unwrap();
    let mut q = q0.clone();
    let mut qd = DVector::from_fn(model.nv(), |i, _| 0.05 * i as f64 - 0.4);
    let qdd = DVector::from_fn(model.nv(), |i, _| 0.5 - 0.03 * i as f64);
    let mut jac = Matrix6xX::zeros(model.nv());
    let frame = model.frame_id("r_hand").unwrap();
    let dq = &qd * 0.01;
    let mut q_next = q.clone();
    let before = allocations();
    for _ in 0..20 {
        integrate_into(&model, &q, &dq, &mut q_next);
        std::mem::swap(&mut q, &mut q_next);
        forward_kinematics(&model, &mut data, &q);
        compute_all(&model, &mut data, &q, &qd);
        frame_jacobian(&model, &data, frame, ReferenceFrame::Local, &mut jac);
        let _ = crba(&model, &mut data, &q);
        let _ = rnea(&model, &mut data, &q, &qd, &qdd);
        qd[7] += 0.01;
    }
    let after = allocations();
    assert_eq!(after - before, 0, "allocations while computing new states");
    assert!(data.a_b().amax() > 0.0);
}
