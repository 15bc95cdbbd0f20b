//! Checks of the dynamics against finite differences, energy, momentum and an independent
//! RNEA. Every expected value is computed here from forward kinematics, the model's inertias
//! or first principles, not read back from the quantity under test.

use balance::controllers::Inputs;
use balance::spatial::{log6, Force, Motion, Se3};
use balance::{
    compute_all, crba, forward_kinematics, frame_jacobian, integrate, rnea, Data, Model,
    ReferenceFrame, Robot, Task,
};
use nalgebra::{DMatrix, DVector, Matrix6xX, UnitQuaternion, Vector3};

/// A small deterministic generator (xorshift), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vector(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| scale * self.next())
    }
    fn config(&mut self, model: &Model) -> DVector<f64> {
        let mut q = self.vector(model.nq(), 1.0);
        let quat = UnitQuaternion::from_scaled_axis(Vector3::new(
            2.0 * self.next(),
            2.0 * self.next(),
            2.0 * self.next(),
        ));
        q[3] = quat.coords.x;
        q[4] = quat.coords.y;
        q[5] = quat.coords.z;
        q[6] = quat.coords.w;
        q
    }
}

fn states(model: &Model, count: usize) -> Vec<(DVector<f64>, DVector<f64>)> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let posture = Robot::humanoid().unwrap().posture;
    let mut out = vec![(posture, rng.vector(model.nv(), 1.0))];
    for _ in 0..count {
        out.push((rng.config(model), rng.vector(model.nv(), 1.5)));
    }
    out
}

fn unit(n: usize, k: usize) -> DVector<f64> {
    let mut e = DVector::zeros(n);
    e[k] = 1.0;
    e
}

fn placements(model: &Model, q: &DVector<f64>) -> (Vec<Se3>, Vec<Se3>) {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let bodies = (0..model.bodies().len())
        .map(|b| *data.body_placement(b))
        .collect();
    let frames = (0..model.frames().len())
        .map(|f| *data.frame_placement(balance::FrameId(f)))
        .collect();
    (bodies, frames)
}

/// Local twist of a placement along a curve, by central differences of the SE(3) log.
fn local_twist(m0: &Se3, plus: &Se3, minus: &Se3, eps: f64) -> Motion {
    let a = log6(&m0.inv_compose(plus));
    let b = log6(&m0.inv_compose(minus));
    (a - b) * (0.5 / eps)
}

/// The task terms (sole and hand Jacobians, Jdot qd, P_c) of the paper's task at a state.
fn terms(model: &Model, data: &mut Data, q: &DVector<f64>, qd: &DVector<f64>) -> Inputs {
    let task = Task::humanoid(model).unwrap();
    compute_all(model, data, q, qd);
    let mut inputs = Inputs::new(model, &task);
    inputs.fill(model, data, &task, q, qd);
    inputs
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

#[test]
fn shipped_model_numbers() {
    let model = Model::humanoid();
    assert_eq!(model.nv(), 26);
    assert_eq!(model.nq(), 27);
    assert_eq!(model.n_joints(), 20);
    assert!((model.total_mass() - 6.0).abs() < 1e-12);
    let expected = [
        "r_hip_yaw",
        "r_hip_roll",
        "r_hip_pitch",
        "r_knee_pitch",
        "r_ankle_pitch",
        "r_ankle_roll",
        "l_hip_yaw",
        "l_hip_roll",
        "l_hip_pitch",
        "l_knee_pitch",
        "l_ankle_pitch",
        "l_ankle_roll",
        "r_shoulder_pitch",
        "r_shoulder_roll",
        "r_shoulder_yaw",
        "r_elbow_pitch",
        "l_shoulder_pitch",
        "l_shoulder_roll",
        "l_shoulder_yaw",
        "l_elbow_pitch",
    ];
    assert_eq!(model.joint_names(), expected);
    // Standing straight with the waist at the origin.
    let (_, frames) = placements(&model, &model.neutral());
    let z = |n: &str| frames[model.frame_id(n).unwrap().0].translation;
    let (r, l) = (z("r_sole"), z("l_sole"));
    assert!((r.z - l.z).abs() < 1e-12);
    assert!((z("head_top").z - r.z - 0.50).abs() < 1e-12, "0.50 m tall");
    let (ra, la) = (z("r_ankle_link"), z("l_ankle_link"));
    assert!(
        (la.y - ra.y - 0.078).abs() < 1e-12,
        "0.078 m between ankles"
    );
    // Sole centre directly under the ankle, sole frame z up.
    assert!((ra.xy() - r.xy()).norm() < 1e-12);
    let rs = frames[model.frame_id("r_sole").unwrap().0].rotation;
    assert!((rs.column(2) - Vector3::z()).norm() < 1e-12);
    let sole = Task::humanoid(&model).unwrap().sole;
    assert_eq!((sole.half_length, sole.half_width), (0.05, 0.03));
}

#[test]
fn the_crouch_stands_on_flat_soles_with_com_over_feet() {
    let model = Model::humanoid();
    let q = Robot::humanoid().unwrap().posture;
    let mut data = Data::new(&model);
    let inputs = terms(&model, &mut data, &q, &DVector::zeros(model.nv()));
    let knee = model.joint_index("r_knee_pitch").unwrap();
    assert!(q[7 + knee] > 0.3, "bent knees");
    let mut mid = Vector3::zeros();
    for k in 0..2 {
        let s = &inputs.feet[k];
        assert!(s.translation.z.abs() < 1e-12);
        assert!((s.rotation - nalgebra::Matrix3::identity()).norm() < 1e-12);
        mid += s.translation * 0.5;
    }
    assert!((data.com().xy() - mid.xy()).norm() < 1e-9);
    assert!(data.com().z > 0.15 && data.com().z < 0.35);
    // Static equilibrium: half the weight on each sole, no moments, balances gravity exactly.
    let w = model.total_mass() * 9.81;
    let f = DVector::from_column_slice(&[0., 0., w / 2., 0., 0., 0., 0., 0., w / 2., 0., 0., 0.]);
    let lhs = inputs.p_c * f;
    assert!(
        (lhs - data.g_b()).norm() < 1e-9,
        "P_c F = G_B standing still"
    );
}

#[test]
fn sole_and_hand_jacobians_match_finite_differences() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let eps = 1e-6;
    let task = Task::humanoid(&model).unwrap();
    for (q, qd) in states(&model, 4) {
        let inputs = terms(&model, &mut data, &q, &qd);
        let (_, f0) = placements(&model, &q);
        for k in 0..model.nv() {
            let e = unit(model.nv(), k);
            let (_, fp) = placements(&model, &integrate(&model, &q, &(&e * eps)));
            let (_, fm) = placements(&model, &integrate(&model, &q, &(&e * -eps)));
            for (i, &id) in task.feet.iter().enumerate() {
                let t = local_twist(&f0[id.0], &fp[id.0], &fm[id.0], eps).to_vector();
                let col = inputs.j_feet[i].column(k).into_owned();
                assert!((t - col).norm() < 1e-7, "foot {i} column {k}: {t} vs {col}");
            }
            for (i, &id) in task.hands.iter().enumerate() {
                let v = (fp[id.0].translation - fm[id.0].translation) / (2.0 * eps);
                let col = inputs.j_hands[i].column(k).into_owned();
                assert!((v - col).norm() < 1e-7, "hand {i} column {k}");
            }
        }
    }
}

#[test]
fn every_frame_jacobian_matches_finite_differences() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let eps = 1e-6;
    let mut jac = Matrix6xX::zeros(model.nv());
    for (q, _) in states(&model, 2) {
        forward_kinematics(&model, &mut data, &q);
        let (_, f0) = placements(&model, &q);
        let plus: Vec<_> = (0..model.nv())
            .map(|k| placements(&model, &integrate(&model, &q, &(unit(model.nv(), k) * eps))).1)
            .collect();
        let minus: Vec<_> = (0..model.nv())
            .map(|k| {
                placements(
                    &model,
                    &integrate(&model, &q, &(unit(model.nv(), k) * -eps)),
                )
                .1
            })
            .collect();
        for f in 0..model.frames().len() {
            let id = balance::FrameId(f);
            frame_jacobian(&model, &data, id, ReferenceFrame::Local, &mut jac);
            for k in 0..model.nv() {
                let t = local_twist(&f0[f], &plus[k][f], &minus[k][f], eps).to_vector();
                assert!((t - jac.column(k)).norm() < 1e-7, "frame {f} column {k}");
            }
            frame_jacobian(
                &model,
                &data,
                id,
                ReferenceFrame::LocalWorldAligned,
                &mut jac,
            );
            for k in 0..model.nv() {
                let t = local_twist(&f0[f], &plus[k][f], &minus[k][f], eps);
                let r = f0[f].rotation;
                let (lin, ang) = (r * t.linear, r * t.angular);
                assert!((lin - jac.fixed_view::<3, 1>(0, k)).norm() < 1e-7);
                assert!((ang - jac.fixed_view::<3, 1>(3, k)).norm() < 1e-7);
            }
        }
    }
}

#[test]
fn jdot_qd_matches_finite_differences_of_j_qd() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let mut dp = Data::new(&model);
    let mut dm = Data::new(&model);
    let eps = 1e-6;
    for (q, qd) in states(&model, 4) {
        let i0 = terms(&model, &mut data, &q, &qd);
        let ip = terms(&model, &mut dp, &integrate(&model, &q, &(&qd * eps)), &qd);
        let im = terms(&model, &mut dm, &integrate(&model, &q, &(&qd * -eps)), &qd);
        for k in 0..2 {
            let fd = (&ip.j_feet[k] * &qd - &im.j_feet[k] * &qd) / (2.0 * eps);
            let got = i0.jdot_feet[k];
            assert!((fd - got).norm() < 1e-6 * (1.0 + got.norm()), "foot {k}");
        }
        for k in 0..2 {
            let fd = (&ip.j_hands[k] * &qd - &im.j_hands[k] * &qd) / (2.0 * eps);
            let got = i0.jdot_hands.fixed_rows::<3>(3 * k).into_owned();
            assert!((fd - got).norm() < 1e-6 * (1.0 + got.norm()), "hand {k}");
        }
        // The CoM velocity is the derivative of the CoM.
        let fd = (dp.com() - dm.com()) / (2.0 * eps);
        assert!((fd - data.com_velocity()).norm() < 1e-7);
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_a_b_is_its_top() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let mut other = Data::new(&model);
    for (q, qd) in states(&model, 5) {
        let m = crba(&model, &mut data, &q).clone();
        assert!(max_abs(&(&m - m.transpose())) < 1e-14);
        let chol = m.clone().cholesky().expect("M positive definite");
        assert!(chol.l().diagonal().iter().all(|&d| d > 1e-6));
        compute_all(&model, &mut other, &q, &qd);
        let top = m.rows(0, 6).into_owned();
        assert!((top - other.a_b()).amax() < 1e-14);
        // The base block is the whole robot's spatial inertia: mass on the diagonal.
        for i in 0..3 {
            assert!((m[(i, i)] - 6.0).abs() < 1e-12);
        }
    }
}

#[test]
fn kinetic_energy_equals_sum_over_bodies() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let eps = 1e-6;
    for (q, qd) in states(&model, 4) {
        let m = crba(&model, &mut data, &q).clone();
        let ke = 0.5 * qd.dot(&(&m * &qd));
        // Body twists from finite differences of forward kinematics.
        let (b0, _) = placements(&model, &q);
        let (bp, _) = placements(&model, &integrate(&model, &q, &(&qd * eps)));
        let (bm, _) = placements(&model, &integrate(&model, &q, &(&qd * -eps)));
        let mut sum = 0.0;
        for (b, body) in model.bodies().iter().enumerate() {
            let v = local_twist(&b0[b], &bp[b], &bm[b], eps);
            let i = body.inertia();
            let c = i.com();
            let vc = v.linear + v.angular.cross(&c);
            sum += 0.5 * i.mass * vc.norm_squared()
                + 0.5 * v.angular.dot(&(i.inertia_about_com() * v.angular));
        }
        assert!((ke - sum).abs() < 1e-7 * (1.0 + ke), "{ke} vs {sum}");
    }
}

#[test]
fn momentum_a_b_qd_equals_sum_over_bodies() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let eps = 1e-6;
    for (q, qd) in states(&model, 4) {
        compute_all(&model, &mut data, &q, &qd);
        let h = data.a_b() * &qd;
        let (b0, _) = placements(&model, &q);
        let (bp, _) = placements(&model, &integrate(&model, &q, &(&qd * eps)));
        let (bm, _) = placements(&model, &integrate(&model, &q, &(&qd * -eps)));
        let mut sum = Force::zero();
        for (b, body) in model.bodies().iter().enumerate() {
            let v = local_twist(&b0[b], &bp[b], &bm[b], eps);
            let hb = body.inertia().mul_motion(&v);
            // Body frame -> base frame.
            sum += b0[0].inv_compose(&b0[b]).act_force(&hb);
        }
        assert!((h - sum.to_vector()).norm() < 1e-7, "{h} vs {:?}", sum);
        // Centroidal momentum: the same momentum in world axes about the CoM.
        let world = b0[0].act_force(&Force::new(
            h.fixed_rows::<3>(0).into_owned(),
            h.fixed_rows::<3>(3).into_owned(),
        ));
        let about_com = world.angular - data.com().cross(&world.linear);
        let cm = data.centroidal_momentum();
        assert!((cm.fixed_rows::<3>(0) - world.linear).norm() < 1e-12);
        assert!((cm.fixed_rows::<3>(3) - about_com).norm() < 1e-12);
        assert!((world.linear - data.com_velocity() * model.total_mass()).norm() < 1e-12);
    }
}

#[test]
fn equation_of_motion_matches_rnea() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let mut rng = Rng(12345);
    for (q, qd) in states(&model, 6) {
        let qdd = rng.vector(model.nv(), 3.0);
        let m = crba(&model, &mut data, &q).clone();
        compute_all(&model, &mut data, &q, &qd);
        let lhs = &m * &qdd + data.bias() + data.gravity();
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
        assert!(
            (&lhs - &tau).norm() < 1e-10 * (1.0 + tau.norm()),
            "{lhs} vs {tau}"
        );
        // The pieces separately: bias = RNEA(q, qd, 0) - g, gravity = RNEA(q, 0, 0).
        let zero = DVector::zeros(model.nv());
        let g = rnea(&model, &mut data, &q, &zero, &zero).clone();
        let bg = rnea(&model, &mut data, &q, &qd, &zero).clone();
        compute_all(&model, &mut data, &q, &qd);
        assert!((&g - data.gravity()).norm() < 1e-10);
        assert!((&bg - &g - data.bias()).norm() < 1e-10);
        assert!((data.bias().rows(0, 6) - data.c_b()).norm() == 0.0);
        assert!((data.gravity().rows(0, 6) - data.g_b()).norm() == 0.0);
    }
}

#[test]
fn gravity_base_rows_are_the_weight_in_base_axes() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    for (q, qd) in states(&model, 5) {
        compute_all(&model, &mut data, &q, &qd);
        let r = *data.body_placement(0);
        let up = Vector3::new(0.0, 0.0, model.total_mass() * 9.81);
        let lin = r.rotation.transpose() * up;
        let ang = r.rotation.transpose() * (data.com() - r.translation).cross(&up);
        assert!((data.g_b().fixed_rows::<3>(0) - lin).norm() < 1e-12);
        assert!((data.g_b().fixed_rows::<3>(3) - ang).norm() < 1e-12);
        // Joint entries: minus the gravity power of each joint, by finite differences of
        // the potential energy m g z_com.
        let eps = 1e-6;
        let mut d2 = Data::new(&model);
        for k in 0..model.nv() {
            let e = unit(model.nv(), k) * eps;
            compute_all(&model, &mut d2, &integrate(&model, &q, &e), &qd);
            let zp = d2.com().z;
            compute_all(&model, &mut d2, &integrate(&model, &q, &-e), &qd);
            let zm = d2.com().z;
            let fd = model.total_mass() * 9.81 * (zp - zm) / (2.0 * eps);
            assert!((fd - data.gravity()[k]).abs() < 1e-7, "gravity[{k}]");
        }
    }
}

#[test]
fn bias_vanishes_at_rest_and_is_quadratic_in_velocity() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    for (q, qd) in states(&model, 4) {
        let inputs = terms(&model, &mut data, &q, &DVector::zeros(model.nv()));
        assert_eq!(data.bias().amax(), 0.0);
        assert_eq!(data.c_b().amax(), 0.0);
        for k in 0..2 {
            assert_eq!(inputs.jdot_feet[k].amax(), 0.0);
        }
        assert_eq!(inputs.jdot_hands.amax(), 0.0);
        compute_all(&model, &mut data, &q, &qd);
        let b1 = data.bias().clone();
        assert!(b1.amax() > 1e-3);
        compute_all(&model, &mut data, &q, &(&qd * 2.0));
        assert!((data.bias() - &b1 * 4.0).norm() < 1e-10 * (1.0 + b1.norm()));
    }
}

#[test]
fn p_c_comes_from_the_sole_jacobians() {
    let model = Model::humanoid();
    let mut data = Data::new(&model);
    let mut full = Matrix6xX::zeros(model.nv());
    let task = Task::humanoid(&model).unwrap();
    for (q, qd) in states(&model, 2) {
        let inputs = terms(&model, &mut data, &q, &qd);
        for k in 0..2 {
            let j = &inputs.j_feet[k];
            assert_eq!(
                inputs.p_c.columns(6 * k, 6).into_owned(),
                j.columns(0, 6).transpose()
            );
            // The controllers' Jacobian (supporting columns only) is the whole one.
            frame_jacobian(
                &model,
                &data,
                task.feet[k],
                ReferenceFrame::Local,
                &mut full,
            );
            assert_eq!(j, &full);
        }
        // A wrench on a sole seen at the base equals the transported wrench.
        let f = Force::new(Vector3::new(1.0, -2.0, 30.0), Vector3::new(0.3, 0.1, -0.2));
        let mut stacked = DVector::zeros(12);
        stacked.rows_mut(0, 6).copy_from(&f.to_vector());
        let base = data.body_placement(0).inv_compose(&inputs.feet[0]);
        let expect = base.act_force(&f).to_vector();
        assert!((inputs.p_c * stacked - expect).norm() < 1e-12);
    }
}

#[test]
fn integrate_follows_the_base_twist() {
    let model = Model::humanoid();
    let mut rng = Rng(7);
    let q = rng.config(&model);
    let zero = integrate(&model, &q, &DVector::zeros(model.nv()));
    assert!((&zero - &q).norm() < 1e-15);
    // A pure linear step moves the base along its own axes.
    let mut dq = DVector::zeros(model.nv());
    dq[0] = 0.1;
    dq[6] = 0.3;
    let q2 = integrate(&model, &q, &dq);
    let (b, _) = placements(&model, &q);
    let moved = Vector3::new(q2[0], q2[1], q2[2]) - Vector3::new(q[0], q[1], q[2]);
    assert!((moved - b[0].rotation.column(0) * 0.1).norm() < 1e-12);
    assert!((q2[7] - q[7] - 0.3).abs() < 1e-15);
    // The quaternion stays unit.
    let mut w = DVector::zeros(model.nv());
    w[3] = 1.0;
    w[5] = -2.0;
    let q3 = integrate(&model, &q, &w);
    assert!((q3.rows(3, 4).norm() - 1.0).abs() < 1e-12);
}

#[test]
fn the_mass_matrix_after_compute_all_is_crbas() {
    let model = Model::humanoid();
    let mut a = Data::new(&model);
    let mut b = Data::new(&model);
    for (q, qd) in states(&model, 5) {
        compute_all(&model, &mut a, &q, &qd);
        let m1 = balance::mass_matrix_after_compute_all(&model, &mut a).clone();
        let m2 = crba(&model, &mut b, &q).clone();
        assert!(max_abs(&(&m1 - &m2)) < 1e-12 * max_abs(&m2));
        // And M qdd + b + g is RNEA's (an independent implementation).
        let qdd = DVector::from_fn(model.nv(), |i, _| ((i * 7) % 5) as f64 - 2.0);
        let tau = &m1 * &qdd + a.bias() + a.gravity();
        let r = rnea(&model, &mut b, &q, &qd, &qdd).clone();
        assert!(
            (&tau - &r).amax() < 1e-9 * r.amax(),
            "{}",
            (&tau - &r).amax()
        );
    }
}
