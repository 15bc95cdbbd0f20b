//! Computing the quantities for a new state allocates nothing: a counting global allocator
//! (per thread, so tests running in parallel do not disturb each other).

use balance::controllers::Inputs;
use balance::{
    compute_all, crba, forward_kinematics, frame_acceleration, frame_jacobian, integrate_into,
    point_acceleration, point_jacobian, rnea, Data, ReferenceFrame, Robot, RobotSpec,
};
use nalgebra::{DVector, Matrix3xX, Matrix6xX};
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
    let talos = RobotSpec::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/talos/talos.toml"
    ))
    .unwrap()
    .load()
    .unwrap();
    for robot in [Robot::humanoid().unwrap(), talos] {
        let (model, task) = (&robot.model, &robot.task);
        let mut data = Data::new(model);
        let mut inputs = Inputs::new(model, task);
        let mut q = robot.posture.clone();
        let mut qd = DVector::from_fn(model.nv(), |i, _| 0.05 * i as f64 - 0.4);
        let qdd = DVector::from_fn(model.nv(), |i, _| 0.5 - 0.03 * i as f64);
        let mut jac = Matrix6xX::zeros(model.nv());
        let mut jac3 = Matrix3xX::zeros(model.nv());
        let frame = task.hands[0];
        let dq = &qd * 0.01;
        let mut q_next = q.clone();
        let before = allocations();
        for _ in 0..20 {
            integrate_into(model, &q, &dq, &mut q_next);
            std::mem::swap(&mut q, &mut q_next);
            forward_kinematics(model, &mut data, &q);
            compute_all(model, &mut data, &q, &qd);
            inputs.fill(model, &data, task, &q, &qd);
            frame_jacobian(model, &data, frame, ReferenceFrame::Local, &mut jac);
            point_jacobian(model, &data, frame, &mut jac3);
            let _ = frame_acceleration(model, &data, frame, ReferenceFrame::Local);
            let _ = point_acceleration(model, &data, frame);
            let _ = crba(model, &mut data, &q);
            let _ = rnea(model, &mut data, &q, &qd, &qdd);
            qd[7] += 0.01;
        }
        let after = allocations();
        assert_eq!(after - before, 0, "allocations while computing new states");
        assert!(data.a_b().amax() > 0.0 && inputs.j_feet[0].amax() > 0.0);
    }
}
