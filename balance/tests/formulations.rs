//! The structured formulations against the paper's, and MO-pinv against a straightforward
//! reference, on random states near the experiment's posture.
//!
//! MO-pinv reference: the task-priority pseudo-inverses (14) written with nalgebra's SVD and
//! explicit nv x nv projectors (`A^# = V diag(s / (s^2 + d)) U^T`):
//!
//! ```text
//! qdd_1 = J_1^# r_1,                       N_1 = I - J_1^# J_1   (d = eps)
//! J_2   = J_m N_1,                         J_2^# damped with d = lambda^2
//! qdd   = qdd_1 + J_2^# (r_2 - J_m qdd_1) + (I - J_2^# J_2) N_1 v
//! ```

use balance::contact::ContactModel;
use balance::controllers::{
    FoQp, Formulation, Inputs, MoPinv, MoPinvGains, MoQp, Targets, Weights, NF,
};
use balance::{compute_all, Data, Layout, Model, Robot, Task};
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
    let nv = inp.nv();
    let mut j1 = DMatrix::zeros(18, nv);
    let mut jm = DMatrix::zeros(6, nv);
    for c in 0..nv {
        for r in 0..6 {
            j1[(r, c)] = inp.a_b[(r, c)];
            j1[(6 + r, c)] = inp.j_feet[0][(r, c)];
            j1[(12 + r, c)] = inp.j_feet[1][(r, c)];
        }
        for h in 0..2 {
            for r in 0..3 {
                jm[(3 * h + r, c)] = inp.j_hands[h][(r, c)];
            }
        }
    }
    let mut r1 = DVector::zeros(18);
    let pf = inp.p_c * wrench - inp.c_b - inp.g_b;
    for r in 0..6 {
        r1[r] = pf[r];
        r1[6 + r] = tgt.feet_acc[0][r] - inp.jdot_feet[0][r];
        r1[12 + r] = tgt.feet_acc[1][r] - inp.jdot_feet[1][r];
    }
    let r2 = DVector::from_column_slice((tgt.hands_acc - inp.jdot_hands).as_slice());
    let mut v = DVector::zeros(nv);
    v.rows_mut(6, nv - 6).copy_from(&tgt.posture_acc);

    let j1p = damped_pinv(&j1, g.eps_momentum);
    let qdd1 = &j1p * &r1;
    let n1 = DMatrix::identity(nv, nv) - &j1p * &j1;
    let j2 = &jm * &n1;
    let j2p = damped_pinv(&j2, g.lambda2_hands);
    let qdd2 = &qdd1 + &j2p * (r2 - &jm * &qdd1);
    let n2 = DMatrix::identity(nv, nv) - &j2p * &j2;
    qdd2 + n2 * (n1 * v)
}

/// A random state near `q0` with random velocities, references and wrenches (the legs stay
/// bent: the formulations agree to rounding where the legs are well conditioned, as the
/// controllers are meant to be used).
fn random_case(
    model: &Model,
    task: &Task,
    q0: &DVector<f64>,
    rng: &mut Rng,
) -> (Inputs, Targets, SVector<f64, NF>) {
    let mut q = q0.clone();
    for i in 0..3 {
        q[i] += 0.05 * rng.next();
    }
    for i in 7..q.len() {
        q[i] += 0.2 * rng.next();
    }
    let qd = DVector::from_fn(model.nv(), |_, _| 0.5 * rng.next());
    let mut data = Data::new(model);
    compute_all(model, &mut data, &q, &qd);
    let mut inputs = Inputs::new(model, task);
    inputs.fill(model, &data, task, &q, &qd);
    let mut targets = Targets::new(model.nv());
    for k in 0..2 {
        for i in 0..6 {
            targets.feet_acc[k][i] = rng.next();
        }
    }
    for i in 0..6 {
        targets.hands_acc[i] = rng.next();
    }
    for i in 0..targets.posture_acc.len() {
        targets.posture_acc[i] = 2.0 * rng.next();
    }
    let weight = model.total_mass() * 9.81;
    let a = 0.5 + 0.3 * rng.next();
    targets.load_share = [a, 1.0 - a];
    // Wrenches well inside each sole's contact-wrench cone (mu = 0.5).
    let (x, y) = (task.sole.half_length, task.sole.half_width);
    let mut wrench = SVector::<f64, NF>::zeros();
    for k in 0..2 {
        let fz = 0.5 * weight * (1.0 + 0.5 * rng.next());
        let f = [
            0.05 * fz * rng.next(),
            0.05 * fz * rng.next(),
            fz,
            0.2 * y * fz * rng.next(),
            0.2 * x * fz * rng.next(),
            0.02 * x.min(y) * fz * rng.next(),
        ];
        for i in 0..6 {
            wrench[6 * k + i] = f[i];
        }
    }
    // A reachable net wrench (the one of some wrenches near the expected ones).
    targets.wrench = inputs.p_c * wrench;
    (inputs, targets, wrench)
}

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn robots() -> Vec<(&'static str, Robot)> {
    let talos = balance::RobotSpec::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/talos/talos.toml"
    ))
    .unwrap()
    .load()
    .unwrap();
    vec![("humanoid", Robot::humanoid().unwrap()), ("talos", talos)]
}

#[test]
fn both_robots_have_the_leg_structure() {
    for (name, r) in robots() {
        let layout = Layout::of(&r.model, &r.task).unwrap_or_else(|| panic!("{name}"));
        let mut cols: Vec<usize> = layout.legs.concat();
        cols.extend(&layout.rest);
        cols.sort_unstable();
        assert_eq!(cols, (6..r.model.nv()).collect::<Vec<_>>(), "{name}");
    }
}

#[test]
fn mo_pinv_structured_and_paper_match_the_svd_reference() {
    // The structured formulation solves level 1 exactly: compare it with the reference at
    // eps = 0, and with the paper's formulation at eps = 0 (to rounding); the paper's at the
    // default eps with the reference at that eps (1e-12 changes the answer by ~1e-8 relative
    // where J_1 is less well conditioned). The explicit projectors of the SVD reference lose
    // more digits on TALOS (momentum rows ~90 kg next to unit foot rows): up to ~5e-8.
    let exact = MoPinvGains {
        eps_momentum: 0.0,
        ..MoPinvGains::default()
    };
    let gains = MoPinvGains::default();
    for (name, robot) in robots() {
        let (model, task) = (&robot.model, &robot.task);
        let layout = Layout::of(model, task).unwrap();
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut worst: (f64, f64) = (0.0, 0.0);
        for case in 0..6 {
            let (inputs, targets, wrench) = random_case(model, task, &robot.posture, &mut rng);
            let want = reference(&gains, &inputs, &targets, &wrench);
            let want_exact = reference(&exact, &inputs, &targets, &wrench);
            let mut structured = MoPinv::new(model.nv(), gains, Some(&layout));
            structured.solve(&inputs, &targets, &wrench).unwrap();
            let mut paper = MoPinv::new(model.nv(), gains, None);
            paper.solve(&inputs, &targets, &wrench).unwrap();
            let mut paper_exact = MoPinv::new(model.nv(), exact, None);
            paper_exact.solve(&inputs, &targets, &wrench).unwrap();
            let (ds, dp) = (
                rel_diff(structured.qdd().as_slice(), want_exact.as_slice()),
                rel_diff(paper.qdd().as_slice(), want.as_slice()),
            );
            let de = rel_diff(paper_exact.qdd().as_slice(), structured.qdd().as_slice());
            assert!(
                ds <= 1e-7 && dp <= 1e-7 && de <= 1e-10,
                "{name} case {case}: structured {ds:e}, paper {dp:e} (relative to the SVD reference), structured vs paper at eps = 0 {de:e}"
            );
            worst = (worst.0.max(ds), worst.1.max(dp));
        }
        eprintln!(
            "{name}: worst relative difference to the SVD reference: structured {:e}, paper {:e}",
            worst.0, worst.1
        );
    }
}

#[test]
fn mo_qp_structured_gives_the_papers_accelerations() {
    for (name, robot) in robots() {
        let (model, task) = (&robot.model, &robot.task);
        let layout = Layout::of(model, task).unwrap();
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        for w in [
            Weights::default_for_mass(model.total_mass()),
            Weights::paper_for_mass(model.total_mass()),
        ] {
            for case in 0..4 {
                let (inputs, targets, wrench) = random_case(model, task, &robot.posture, &mut rng);
                let mut paper = MoQp::new(model.nv(), w, None);
                let mut structured = MoQp::new(model.nv(), w, Some(&layout));
                paper.solve(&inputs, &targets, &wrench).unwrap();
                structured.solve(&inputs, &targets, &wrench).unwrap();
                assert_eq!(paper.qp().dims(), (model.nv(), 18, 0));
                assert_eq!(structured.qp().dims(), (6 + layout.rest.len(), 6, 0));
                let d = rel_diff(structured.qdd().as_slice(), paper.qdd().as_slice());
                assert!(
                    d < 1e-8,
                    "{name} case {case}: qdd differ by {d:e} (relative)"
                );
                // Both meet the feet's and hands' rows.
                for k in 0..2 {
                    let mut jq = nalgebra::Vector6::zeros();
                    for c in 0..model.nv() {
                        jq += inputs.j_feet[k].column(c) * structured.qdd()[c];
                    }
                    let r = jq + inputs.jdot_feet[k] - targets.feet_acc[k];
                    assert!(
                        r.amax() < 1e-8,
                        "{name}: foot {k} row residual {}",
                        r.amax()
                    );
                }
            }
        }
    }
}

#[test]
fn fo_qp_structured_gives_the_papers_wrenches() {
    for (name, robot) in robots() {
        let (model, task) = (&robot.model, &robot.task);
        let w = Weights::default_for_mass(model.total_mass());
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for contact in [
            ContactModel::default(),
            ContactModel {
                cone: true,
                min_normal_force: Some(0.05 * model.total_mass() * 9.81),
                ..ContactModel::default()
            },
        ] {
            for case in 0..6 {
                let (inputs, targets, _) = random_case(model, task, &robot.posture, &mut rng);
                let mut paper = FoQp::new(model, task, &inputs, w, contact, Formulation::Paper);
                let mut structured =
                    FoQp::new(model, task, &inputs, w, contact, Formulation::Structured);
                paper.solve(&inputs, &targets).unwrap();
                structured.solve(&inputs, &targets).unwrap();
                let d = rel_diff(structured.wrench().as_slice(), paper.wrench().as_slice());
                assert!(
                    d < 1e-7,
                    "{name} case {case} (cone {}): wrenches differ by {d:e} (relative)",
                    contact.cone
                );
                let res = (inputs.p_c * structured.wrench() - targets.wrench).amax();
                assert!(
                    res < 1e-8 * model.total_mass() * 9.81,
                    "{name}: P_c F residual {res:e}"
                );
            }
        }
    }
}

#[test]
fn a_singular_leg_is_an_error_not_zero_accelerations() {
    use balance::ControlError;
    let robot = Robot::humanoid().unwrap();
    let (model, task) = (&robot.model, &robot.task);
    let layout = Layout::of(model, task).unwrap();
    let mut rng = Rng(5);
    let (mut inputs, targets, wrench) = random_case(model, task, &robot.posture, &mut rng);
    inputs.j_feet[0].fill(0.0);
    let exact = MoPinvGains {
        eps_momentum: 0.0,
        ..MoPinvGains::default()
    };
    for layout in [Some(&layout), None] {
        let mut c = MoPinv::new(model.nv(), exact, layout);
        let e = c.solve(&inputs, &targets, &wrench).unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::Singular {
                    stage: "MO-pinv",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("singular"));
    }
    let mut qp = MoQp::new(model.nv(), Weights::default_for_mass(6.0), Some(&layout));
    assert!(matches!(
        qp.solve(&inputs, &targets, &wrench),
        Err(ControlError::Singular { stage: "MO-QP", .. })
    ));
}
