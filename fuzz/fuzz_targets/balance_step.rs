//! Bytes -> a robot state (joint angles, base pose, velocities; sane, extreme or NaN) and
//! references (time, CoM shift) -> `balance::compute_all` and one to three control steps of
//! one of the five rows, in either formulation (`Simulation::step`: dynamics, references, FO
//! and MO controllers, integration).
//!
//! Always: no panic. For a sane state (finite, angles within a few radians, velocities
//! within +-20, a non-degenerate base quaternion, a sane reference): the dynamics are finite,
//! and every step gives finite wrenches, accelerations and next state, or a `ControlError`.
#![no_main]

use std::sync::OnceLock;

use balance::controllers::Inputs;
use balance::experiment::{Config, Row, Simulation};
use balance::{compute_all, Data, Formulation, Robot};
use libfuzzer_sys::fuzz_target;
use nalgebra::{DVector, Vector3};
use qp_dual_fuzz::gen::{self, Bytes, Mode};

fn robot() -> &'static Robot {
    static ROBOT: OnceLock<Robot> = OnceLock::new();
    ROBOT.get_or_init(|| Robot::humanoid().expect("the paper's robot"))
}

fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

fuzz_target!(|data: &[u8]| {
    let robot = robot();
    let (model, task) = (&robot.model, &robot.task);
    let mut b = Bytes::new(data);
    let row = Row::ALL[b.below(5)];
    let formulation = if b.bool() {
        Formulation::Structured
    } else {
        Formulation::Paper
    };
    // 0..=3: sane; 4..=5: extreme finite values; 6: anything (NaN, inf).
    let regime = b.below(7);
    let sane = regime <= 3;
    let wild = Mode {
        wild: regime == 6,
        scale: [1.0, 1e3, 1e8, 1e150][b.below(4)],
    };
    let draw = |b: &mut Bytes, sane_range: f64| -> f64 {
        if sane {
            b.unit() * sane_range
        } else {
            gen::value(b, wild)
        }
    };

    let mut config = Config::default_for(model, task);
    config.formulation = formulation;
    let mut sim =
        Simulation::new(model, task, &robot.posture, config, row).expect("the controller");
    let nq = model.nq();
    let nv = model.nv();
    let mut q: DVector<f64> = sim.q.clone();
    // Base position, then the quaternion [x, y, z, w], then the joints.
    for i in 0..3 {
        if b.bool() {
            q[i] += draw(&mut b, 0.5);
        }
    }
    if b.bool() {
        let mut quat = [0.0; 4];
        for v in quat.iter_mut() {
            *v = draw(&mut b, 1.0);
        }
        if sane {
            // Keep it away from zero: it is normalized when read.
            quat[3] += 2.0f64.copysign(quat[3]);
        }
        q.as_mut_slice()[3..7].copy_from_slice(&quat);
    }
    for i in 7..nq {
        if b.bool() {
            q[i] += draw(&mut b, 3.0);
        }
    }
    let mut qd = DVector::zeros(nv);
    for i in 0..nv {
        if b.bool() {
            qd[i] = draw(&mut b, 20.0);
        }
    }

    // The dynamics on their own.
    let mut dyn_data = Data::new(model);
    compute_all(model, &mut dyn_data, &q, &qd);
    let mut terms = Inputs::new(model, task);
    terms.fill(model, &dyn_data, task, &q, &qd);
    if sane {
        let finite = all_finite(dyn_data.a_b().iter())
            && all_finite(dyn_data.c_b().iter())
            && all_finite(dyn_data.g_b().iter())
            && all_finite(terms.p_c.iter())
            && all_finite(dyn_data.com().iter())
            && (0..2).all(|k| {
                all_finite(terms.j_feet[k].iter())
                    && all_finite(terms.jdot_feet[k].iter())
                    && all_finite(terms.j_hands[k].iter())
            })
            && all_finite(terms.jdot_hands.iter());
        assert!(
            finite,
            "compute_all: non-finite output for q = {q:?}, qd = {qd:?}"
        );
    }

    // References: the time and the CoM shift.
    sim.t = if b.bool() {
        draw(&mut b, 3.0).abs()
    } else {
        0.0
    };
    if b.bool() {
        let s = Vector3::new(draw(&mut b, 0.05), draw(&mut b, 0.05), draw(&mut b, 0.02));
        sim.motion.shift = s;
        let d = draw(&mut b, 3.0).abs();
        sim.motion.duration = if sane { d + 0.1 } else { d };
    }
    sim.q.copy_from(&q);
    sim.qd.copy_from(&qd);

    let steps = 1 + b.below(3);
    for k in 0..steps {
        match sim.step() {
            Ok(record) => {
                if sane {
                    let finite = all_finite(record.wrench.iter())
                        && all_finite(sim.controller.qdd().iter())
                        && all_finite(sim.q.iter())
                        && all_finite(sim.qd.iter())
                        && all_finite(record.com.iter());
                    assert!(
                        finite,
                        "row {row:?} step {k}: Ok but non-finite output: wrench {:?}, \
                         accel {:?}; start q = {q:?}, qd = {qd:?}",
                        record.wrench.as_slice(),
                        sim.controller.qdd().as_slice()
                    );
                }
            }
            // A clear error (which controller, what qp-dual said): fine.
            Err(e) => {
                let _ = e.to_string();
                break;
            }
        }
    }
});
