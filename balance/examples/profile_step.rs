//! A driver for instruction-count profiling (`valgrind --tool=callgrind`): the experiment's
//! state at t = 1 s (as the balance benches take it), then `N` repetitions of one part.
//!
//! ```text
//! cargo build --release -p balance --example profile_step
//! valgrind --tool=callgrind target/release/examples/profile_step row4 1000
//! target/release/examples/profile_step mo1 1000 paper balance/models/talos/talos.toml
//! ```
//!
//! Parts: `row1` .. `row5` (the whole control step of that row: dynamics, stabilizer, FO,
//! MO), `fo1` .. `fo5` (that row's FO), `mo1` .. `mo4` (its MO), `dynamics` (the update:
//! compute_all, the task terms and the stabilizer). Optional: `paper` (the paper's
//! formulation instead of the structured one) and a robot file.

use balance::experiment::{Config, Row, Simulation};
use balance::{Formulation, Robot, RobotSpec};
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let part = args.first().cloned().unwrap_or_else(|| "row4".to_string());
    let n: usize = args.get(1).map_or(1000, |s| s.parse().expect("a count"));
    let paper = args.iter().any(|a| a == "paper");
    let robot = match args.iter().find(|a| a.ends_with(".toml")) {
        Some(path) => RobotSpec::from_toml_file(path)
            .and_then(|s| s.load())
            .expect("the robot file"),
        None => Robot::humanoid().expect("the paper's robot"),
    };
    let digit = part
        .chars()
        .last()
        .and_then(|c| c.to_digit(10))
        .unwrap_or(4) as usize;
    let row = Row::ALL[digit.clamp(1, 5) - 1];
    let mut config = Config::default_for(&robot.model, &robot.task);
    if paper {
        config.formulation = Formulation::Paper;
    }
    let mut sim = Simulation::new(&robot.model, &robot.task, &robot.posture, config, row)
        .expect("the controller");
    for _ in 0..100 {
        sim.step().expect("the experiment runs");
    }
    sim.control().expect("the experiment runs");
    for _ in 0..n {
        let ok = if part.starts_with("row") {
            sim.control().is_ok()
        } else if part.starts_with("fo") {
            sim.controller.solve_forces().is_ok()
        } else if part.starts_with("mo") {
            sim.controller.solve_motion().is_ok()
        } else if part == "dynamics" {
            let (q, qd, r) = (&sim.q, &sim.qd, &sim.references);
            sim.controller.update(q, qd, r).is_ok()
        } else {
            panic!("unknown part {part:?}")
        };
        black_box(ok);
    }
    println!("{part} x {n}: qdd[6] = {:.6e}", sim.controller.qdd()[6]);
}
