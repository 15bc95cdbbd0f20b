//! A driver for instruction-count profiling (`valgrind --tool=callgrind`): the experiment's
//! state at t = 1 s (as the balance benches take it), then `N` repetitions of one part.
//!
//! ```text
//! cargo build --release -p balance --example profile_step
//! valgrind --tool=callgrind target/release/examples/profile_step row4 1000
//! ```
//!
//! Parts: `row1`, `row4`, `row5` (the whole control step of that row: dynamics, references,
//! FO, MO), `fo-qp`, `mo-qp`, `nonseq`, `fo-pinv`, `mo-pinv` (`mo-pinv-dense`: without the
//! chain layout) (one controller's formulate +
//! solve), `dynamics` (compute_all + Inputs::fill + references).

use balance::experiment::{Config, Row, Simulation};
use balance::Model;
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let part = args.next().unwrap_or_else(|| "row4".to_string());
    let n: usize = args.next().map_or(1000, |s| s.parse().expect("a count"));
    let setup_row = match part.as_str() {
        "row1" | "fo-pinv" | "mo-pinv" | "mo-pinv-dense" => Row::PinvPinv,
        "row5" | "nonseq" => Row::NonSequential,
        _ => Row::QpQp,
    };
    let model = Model::humanoid();
    let config = Config::default_for(&model);
    let mut sim = Simulation::new(&model, config).expect("humanoid");
    for _ in 0..100 {
        sim.step(setup_row).expect("the experiment runs");
    }
    sim.control(setup_row).expect("the experiment runs");
    let s = &mut *sim;
    let f = s.wrench;
    for _ in 0..n {
        let ok = match part.as_str() {
            "row1" => s.control(Row::PinvPinv).is_ok(),
            "row4" => s.control(Row::QpQp).is_ok(),
            "row5" => s.control(Row::NonSequential).is_ok(),
            "fo-qp" => s.fo_qp.solve(&s.inputs, &s.targets).is_ok(),
            "mo-qp" => s.mo_qp.solve(&s.inputs, &s.targets, &f).is_ok(),
            "nonseq" => s.nonseq.solve(&s.inputs, &s.targets).is_ok(),
            "fo-pinv" => s.fo_pinv.solve(&s.inputs, &s.targets).is_ok(),
            "mo-pinv" => s.mo_pinv.solve(&s.inputs, &s.targets, &f).is_ok(),
            "mo-pinv-dense" => {
                let mut inputs = s.inputs.clone();
                inputs.layout = None;
                s.mo_pinv.solve(&inputs, &s.targets, &f).is_ok()
            }
            "dynamics" => {
                balance::compute_all(&s.model, &mut s.data, &s.q, &s.qd);
                s.inputs.fill(&s.data, &s.q, &s.qd);
                s.reference.update(s.t, &s.data, &s.inputs, &mut s.targets);
                true
            }
            other => panic!("unknown part {other:?}"),
        };
        black_box(ok);
    }
    println!("{part} x {n}: qdd[6] = {:.6e}", sim.accel[6]);
}
