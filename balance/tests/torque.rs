//! The torques of every row checked against the recursive Newton-Euler algorithm (an
//! implementation of the dynamics independent of the one the controllers use), and the
//! torque rows' limits: planted limits that bind are met and the problems stay optimal.

use balance::experiment::{Config, Row, Simulation};
use balance::model::HUMANOID_URDF;
use balance::task::Task;
use balance::{rnea, Data, Model, Robot};
use nalgebra::DVector;

/// `rnea(q, qd, qdd) - J_c^T F`: the generalized force the joints must supply.
fn rnea_torques(
    model: &Model,
    data: &mut Data,
    sim: &Simulation,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> DVector<f64> {
    let c = &sim.controller;
    let mut tau = rnea(model, data, q, qd, c.qdd()).clone();
    for k in 0..2 {
        let f = c.wrench().fixed_rows::<6>(6 * k);
        tau -= c.inputs().j_feet[k].transpose() * f;
    }
    tau
}

#[test]
fn every_rows_torques_are_those_of_rnea() {
    let robot = Robot::humanoid().unwrap();
    let (model, task) = (&robot.model, &robot.task);
    let config = Config::default_for(model, task);
    let mut data = Data::new(model);
    let weight = model.total_mass() * 9.81;
    for row in Row::ALL {
        let mut sim = Simulation::new(model, task, &robot.posture, config, row).unwrap();
        for _ in 0..120 {
            let (q, qd) = (sim.q.clone(), sim.qd.clone());
            let rec = sim.step().unwrap();
            let tau = rnea_torques(model, &mut data, &sim, &q, &qd);
            let ours = sim.controller.torques();
            let joints = (tau.rows(6, model.n_joints()) - ours).amax();
            assert!(
                joints < 1e-9,
                "row {} at t = {:.2}: torques {joints} N m from RNEA's",
                row.number(),
                rec.t
            );
            // The base rows: what the momentum residual says (zero where it is exact).
            let base = tau.rows(0, 6).amax();
            assert!(
                (base - rec.momentum_residual).abs() < 1e-9,
                "row {}: base rows {base}, momentum residual {}",
                row.number(),
                rec.momentum_residual
            );
            if row.torque_controlled() {
                assert!(base < 1e-6 * weight);
                assert!(rec.dynamics_residual < 1e-6 * weight);
            }
        }
        // The robot stands on its legs: the knees carry real load.
        let knee = model.joint_index("l_knee_pitch").unwrap();
        assert!(sim.controller.torques()[knee].abs() > 0.1);
    }
}

/// The humanoid with every joint's effort limit set to `effort` (N m).
fn limited_humanoid(effort: f64) -> (Model, Task, DVector<f64>) {
    let urdf = HUMANOID_URDF.replace("effort=\"2.5\"", &format!("effort=\"{effort}\""));
    let model = Model::from_urdf_str(&urdf).unwrap();
    let robot = Robot::humanoid().unwrap();
    (model, robot.task, robot.posture)
}

#[test]
fn torque_limits_that_bind_are_met_by_the_complete_dynamics() {
    // Unlimited, the left knee's torque reaches ~1.09 N m over the CoM shift (the loaded
    // leg). Row 7 chooses the wrenches with the torques: with a 1 N m limit on every joint
    // the bounds become active and hold, and the robot still makes the shift.
    let (model, task, posture) = limited_humanoid(LIMIT);
    let config = Config::default_for(&model, &task);
    let mut sim = Simulation::new(&model, &task, &posture, config, Row::CompleteDynamics).unwrap();
    let mut bound = 0usize;
    for _ in 0..config.steps() {
        let rec = sim.step().unwrap_or_else(|e| panic!("row 7: {e}"));
        assert_eq!(rec.torque_limit_violation, 0.0);
        assert!(rec.dynamics_residual < 1e-6 * model.total_mass() * 9.81);
        let tau = sim.controller.torques();
        bound += tau.iter().filter(|t| t.abs() >= LIMIT - 1e-12).count();
        let qp = sim.controller.qps().next().unwrap();
        // An active upper bound has a positive multiplier (OSQP's convention).
        let nv = model.nv();
        for (j, t) in tau.iter().enumerate() {
            let y = qp.y_bounds()[12 + nv + j];
            if *t >= LIMIT - 1e-12 {
                assert!(y >= 0.0, "joint {j}: bound multiplier {y}");
            }
        }
    }
    assert!(bound > 0, "the limit never bound");
    let com_error = (sim.com_now() - sim.com_target()).norm();
    assert!(com_error < 1e-3, "CoM {com_error} m off");
}

#[test]
fn the_sequential_jsid_reports_limits_it_cannot_meet() {
    // Row 6 takes FO's wrenches as given; with the feet fixed they decide the loaded leg's
    // torques, so a limit below them leaves no feasible JSID: a named error, not a clamp.
    let (model, task, posture) = limited_humanoid(LIMIT);
    let config = Config::default_for(&model, &task);
    let mut sim = Simulation::new(&model, &task, &posture, config, Row::QpJsid).unwrap();
    let err = (0..config.steps())
        .find_map(|_| sim.step().err())
        .expect("the limit binds within the shift");
    let text = err.to_string();
    assert!(
        text.starts_with("JSID QP: infeasible"),
        "unexpected error: {text}"
    );
}

const LIMIT: f64 = 1.0;
