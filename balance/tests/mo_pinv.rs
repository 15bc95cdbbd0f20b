//! MO-pinv against a straightforward reference: the task-priority pseudo-inverses (14)
//! written with nalgebra's SVD and explicit 26 x 26 projectors, on random states.
//!
//! Reference (the same damping as the controller: `A^# = V diag(s / (s^2 + d)) U^T`):
//!
//! ```text
//! qdd_1 = J_1^# r_1,                       N_1 = I - J_1^# J_1   (d = eps)
//! J_2   = J_m N_1,                         J_2^# damped with d = lambda^2
//! qdd   = qdd_1 + J_2^# (r_2 - J_m qdd_1) + (I - J_2^# J_2) N_1 v
//! ```

use balance::controllers::{ChainLayout, Inputs, MoPinv, MoPinvGains, Targets, NF, NV};
use balance::{compute_all, initial_posture, Data, Model};
use nalgebra::{DMatrix, DVector, SVector};

/// A small deterministic generator (xorshift), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn damped_pinv(a: &DMatrix<f64>, d: f64) -> DMatrix<f64> {
    let svd = a.clone().svd(true, true);
    let u = svd.u.unwrap();
    let vt = svd.v_t.unwrap();
    let mut s = DMatrix::zeros(vt.nrows(), u.ncols());
    for i in 0..svd.singular_values.len() {
        let si = svd.singular_values[i];
        s[(i, i)] = si / (si * si + d);
    }
    vt.transpose() * s * u.transpose()
}

fn reference(
    g: &MoPinvGains,
    inp: &Inputs,
    tgt: &Targets,
    wrench: &SVector<f64, NF>,
) -> DVector<f64> {
    let mut j1 = DMatrix::zeros(18, NV);
    j1.rows_mut(0, 6).copy_from(&inp.a_b);
    j1.rows_mut(6, NF).copy_from(&inp.j_feet);
    let mut r1 = DVector::zeros(18);
    r1.rows_mut(0, 6)
        .copy_from(&(inp.p_c * wrench - inp.c_b - inp.g_b));
    r1.rows_mut(6, NF)
        .copy_from(&(tgt.feet_acc - inp.jdot_feet));
    let jm = DMatrix::from_column_slice(6, NV, inp.j_hands.as_slice());
    let r2 = DVector::from_column_slice((tgt.hands_acc - inp.jdot_hands).as_slice());
    let mut v = DVector::zeros(NV);
    v.rows_mut(6, NV - 6).copy_from(&tgt.posture_acc);

    let j1p = damped_pinv(&j1, g.eps_momentum);
    let qdd1 = &j1p * &r1;
    let n1 = DMatrix::identity(NV, NV) - &j1p * &j1;
    let j2 = &jm * &n1;
    let j2p = damped_pinv(&j2, g.lambda2_hands);
    let qdd2 = &qdd1 + &j2p * (r2 - &jm * &qdd1);
    let n2 = DMatrix::identity(NV, NV) - &j2p * &j2;
    qdd2 + n2 * (n1 * v)
}

/// A random state near the experiment's posture with random velocities, references and
/// wrenches (the legs stay bent: the reference's eps-damping and the controller's agree to
/// rounding only where `J_1` is well conditioned, as the controller is meant to be used).
fn random_case(model: &Model, rng: &mut Rng) -> (Inputs, Targets, SVector<f64, NF>) {
    let mut q = initial_posture(model).unwrap();
    for i in 0..3 {
        q[i] += 0.05 * rng.next();
    }
    for i in 7..q.len() {
        q[i] += 0.3 * rng.next();
    }
    let mut qd = DVector::zeros(model.nv());
    for i in 0..qd.len() {
        qd[i] = 0.5 * rng.next();
    }
    let mut data = Data::new(model);
    compute_all(model, &mut data, &q, &qd);
    let mut inputs = Inputs::for_model(model);
    inputs.fill(&data, &q, &qd);
    let mut targets = Targets::default();
    for i in 0..NF {
        targets.feet_acc[i] = rng.next();
    }
    for i in 0..6 {
        targets.hands_acc[i] = rng.next();
    }
    for i in 0..targets.posture_acc.len() {
        targets.posture_acc[i] = 2.0 * rng.next();
    }
    let mut wrench = SVector::<f64, NF>::zeros();
    for k in 0..2 {
        for i in 0..6 {
            wrench[6 * k + i] = if i == 2 { 30.0 } else { 3.0 } * (1.0 + 0.5 * rng.next());
        }
    }
    (inputs, targets, wrench)
}

fn rel_diff(a: &SVector<f64, NV>, b: &DVector<f64>) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..NV {
        d = d.max((a[i] - b[i]).abs());
    }
    d / b.amax()
}

#[test]
fn the_humanoid_has_the_chain_layout() {
    let model = Model::humanoid();
    let layout = ChainLayout::of(&model).expect("the humanoid's chains");
    let mut cols: Vec<usize> = Vec::new();
    for k in 0..2 {
        cols.extend(layout.legs[k]..layout.legs[k] + ChainLayout::LEG);
        cols.extend(layout.arms[k]..layout.arms[k] + ChainLayout::ARM);
    }
    cols.sort_unstable();
    assert_eq!(cols, (6..NV).collect::<Vec<_>>());
}

#[test]
fn mo_pinv_matches_the_svd_reference_on_random_states() {
    let model = Model::humanoid();
    let gains = MoPinvGains::default();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut worst: (f64, f64) = (0.0, 0.0);
    for case in 0..8 {
        let (inputs, targets, wrench) = random_case(&model, &mut rng);
        assert!(inputs.layout.is_some());
        let want = reference(&gains, &inputs, &targets, &wrench);

        let mut structured = MoPinv::new(gains);
        structured.solve(&inputs, &targets, &wrench).unwrap();
        let mut dense_inputs = inputs.clone();
        dense_inputs.layout = None;
        let mut dense = MoPinv::new(gains);
        dense.solve(&dense_inputs, &targets, &wrench).unwrap();

        let (ds, dd) = (
            rel_diff(structured.qdd(), &want),
            rel_diff(dense.qdd(), &want),
        );
        assert!(
            ds <= 1e-9 && dd <= 1e-9,
            "case {case}: structured {ds:e}, dense {dd:e} (relative to the SVD reference)"
        );
        worst = (worst.0.max(ds), worst.1.max(dd));
    }
    eprintln!(
        "worst relative difference to the SVD reference: structured {:e}, dense {:e}",
        worst.0, worst.1
    );
}
