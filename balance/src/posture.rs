//! Initial postures: the state JSON a user gives, checked ([`check_posture`]), or a crouch
//! computed by inverse kinematics on the legs ([`crouch`]).
//!
//! A posture for the balance experiment must have both soles flat on the ground, every
//! joint within its limits and legs that are not singular (bent knees): the feet's rows of
//! the controllers are then full rank. [`check_posture`] checks that and places the base so
//! that both soles rest on `z = 0` with their midpoint at the world origin.
//!
//! ```
//! use balance::posture::{crouch, CrouchOptions};
//! use balance::{Model, Task};
//! let model = Model::humanoid();
//! let task = Task::humanoid(&model).unwrap();
//! let q = crouch(&model, &task, &CrouchOptions::default()).unwrap();
//! let knee = model.joint_index("r_knee_pitch").unwrap();
//! assert!(q[7 + knee] > 0.3); // bent
//! ```

use crate::dynamics::{compute_all, forward_kinematics, frame_jacobian, Data, ReferenceFrame};
use crate::model::Model;
use crate::spatial::{axis_angle, log3};
use crate::task::Task;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;
use std::fmt;

/// Largest tilt of a sole from the ground plane that a posture may have (rad).
pub const FLAT_TOLERANCE: f64 = 1e-3;
/// Largest height difference of the two soles (m).
pub const HEIGHT_TOLERANCE: f64 = 1e-3;
/// Smallest ratio of a leg Jacobian's smallest to largest singular value.
pub const SINGULAR_RATIO: f64 = 1e-3;

/// Why a posture cannot start the balance experiment.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum PostureError {
    /// `q` has the wrong length or a non-finite entry.
    BadState(String),
    /// A joint outside its `<limit>`.
    JointLimit {
        /// The joint.
        joint: String,
        /// Its angle (rad).
        value: f64,
        /// Its limits.
        lower: f64,
        /// Its limits.
        upper: f64,
    },
    /// A sole not flat on the ground.
    Tilted {
        /// The sole frame.
        sole: String,
        /// Angle between its z axis and the world's (rad).
        tilt: f64,
    },
    /// The soles at different heights.
    Heights {
        /// The right sole's height (m).
        right: f64,
        /// The left sole's height (m).
        left: f64,
    },
    /// A leg (or both together) singular at the posture.
    SingularLeg {
        /// The sole frame, or `"both feet"`.
        foot: String,
        /// Its Jacobian's smallest over largest singular value.
        ratio: f64,
        /// How many joints move it.
        joints: usize,
    },
    /// A joint named in the crouch options that the model does not have.
    UnknownJoint(String),
    /// The inverse kinematics of the crouch did not converge.
    NoCrouch(String),
}

impl fmt::Display for PostureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PostureError::BadState(m) => write!(f, "bad posture: {m}"),
            PostureError::JointLimit {
                joint,
                value,
                lower,
                upper,
            } => write!(
                f,
                "joint {joint:?} is at {value:.6} rad, outside its limits [{lower}, {upper}]"
            ),
            PostureError::Tilted { sole, tilt } => write!(
                f,
                "sole {sole:?} is tilted {tilt:.6} rad ({:.3} deg) from the ground plane (at most {FLAT_TOLERANCE} rad): both soles must be flat",
                tilt.to_degrees()
            ),
            PostureError::Heights { right, left } => write!(
                f,
                "the soles are at different heights ({right:.6} m and {left:.6} m): both must rest on the ground"
            ),
            PostureError::SingularLeg {
                foot,
                ratio,
                joints,
            } => write!(
                f,
                "the leg of {foot} is singular at the posture (smallest / largest singular value of its {joints}-joint Jacobian {ratio:.2e}, below {SINGULAR_RATIO:e}): bend the knees"
            ),
            PostureError::UnknownJoint(j) => write!(f, "no revolute joint named {j:?} in the model"),
            PostureError::NoCrouch(m) => write!(f, "cannot compute the crouch: {m}"),
        }
    }
}

impl std::error::Error for PostureError {}

/// Checks a posture (module docs) and returns it with the base moved (translation only) so
/// that the soles rest on `z = 0`, their midpoint at the world origin.
pub fn check_posture(
    model: &Model,
    task: &Task,
    q: &DVector<f64>,
) -> Result<DVector<f64>, PostureError> {
    if q.len() != model.nq() {
        return Err(PostureError::BadState(format!(
            "q has {} entries, the model needs {}",
            q.len(),
            model.nq()
        )));
    }
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        return Err(PostureError::BadState(format!(
            "q[{i}] = {} is not finite",
            q[i]
        )));
    }
    for b in 1..model.bodies().len() {
        if let Some((lower, upper)) = model.bodies()[b].limits() {
            let value = q[model.idx_q(b)];
            if value < lower - 1e-9 || value > upper + 1e-9 {
                return Err(PostureError::JointLimit {
                    joint: model.joint_names()[b - 1].clone(),
                    value,
                    lower,
                    upper,
                });
            }
        }
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let soles = task.feet.map(|f| *data.frame_placement(f));
    for k in 0..2 {
        let tilt = soles[k].rotation[(2, 2)].clamp(-1.0, 1.0).acos();
        if tilt > FLAT_TOLERANCE {
            return Err(PostureError::Tilted {
                sole: task.foot_name(model, k).to_string(),
                tilt,
            });
        }
    }
    let (zr, zl) = (soles[0].translation.z, soles[1].translation.z);
    if (zr - zl).abs() > HEIGHT_TOLERANCE {
        return Err(PostureError::Heights {
            right: zr,
            left: zl,
        });
    }
    check_legs(model, task, &data)?;
    let mid = (soles[0].translation + soles[1].translation) * 0.5;
    let mut out = q.clone();
    out[0] -= mid.x;
    out[1] -= mid.y;
    out[2] -= mid.z;
    Ok(out)
}

/// Each leg's Jacobian (on the joints moving its foot), and both together, well
/// conditioned.
fn check_legs(model: &Model, task: &Task, data: &Data) -> Result<(), PostureError> {
    let mut j = Matrix6xX::zeros(model.nv());
    let mut both: Vec<usize> = Vec::new();
    let mut rows = DMatrix::zeros(12, model.nv());
    for k in 0..2 {
        frame_jacobian(model, data, task.feet[k], ReferenceFrame::Local, &mut j);
        rows.view_mut((6 * k, 0), (6, model.nv())).copy_from(&j);
        let cols = model.supporting_columns(model.frame(task.feet[k]).body());
        let leg = DMatrix::from_fn(6, cols.len(), |r, c| j[(r, cols[c])]);
        let ratio = condition_ratio(&leg, 6);
        if ratio < SINGULAR_RATIO {
            return Err(PostureError::SingularLeg {
                foot: task.foot_name(model, k).to_string(),
                ratio,
                joints: cols.len(),
            });
        }
        for c in cols {
            if !both.contains(&c) {
                both.push(c);
            }
        }
    }
    let stacked = DMatrix::from_fn(12, both.len(), |r, c| rows[(r, both[c])]);
    let ratio = condition_ratio(&stacked, 12);
    if ratio < SINGULAR_RATIO {
        return Err(PostureError::SingularLeg {
            foot: "both feet".into(),
            ratio,
            joints: both.len(),
        });
    }
    Ok(())
}

/// Smallest over largest of the first `rank` singular values (0 when there are fewer).
fn condition_ratio(m: &DMatrix<f64>, rank: usize) -> f64 {
    if m.ncols() < rank {
        return 0.0;
    }
    let s = m.clone().singular_values();
    let mut v: Vec<f64> = s.iter().copied().collect();
    v.sort_by(|a, b| b.total_cmp(a));
    if v[0] <= 0.0 {
        return 0.0;
    }
    v[rank - 1] / v[0]
}

/// How [`crouch`] bends the legs.
#[derive(Clone, Debug, PartialEq)]
pub struct CrouchOptions {
    /// How far the base goes down, as a fraction of the hip-to-sole height (the height of
    /// each leg's first joint above its sole in the zero pose, averaged over the legs).
    pub lower: f64,
    /// Joint angles set before the crouch (for example bent elbows), by name.
    pub joints: Vec<(String, f64)>,
    /// Also move the base horizontally (forward/backward) so that the CoM is above the
    /// midpoint of the soles.
    pub center_com: bool,
}

impl Default for CrouchOptions {
    /// 5 % lower, no preset joints, the CoM not moved.
    fn default() -> Self {
        CrouchOptions {
            lower: 0.05,
            joints: Vec::new(),
            center_com: false,
        }
    }
}

/// A crouch by inverse kinematics on the legs: from the URDF's zero pose (with
/// [`CrouchOptions::joints`] set), both soles kept flat where they stand while the upright
/// base goes down by [`CrouchOptions::lower`] of the hip-to-sole height, so the knees bend.
/// Joints that sit at a limit in the zero pose (a straight knee whose range is one-sided)
/// are first moved 2 % of their range inside it, which tells the IK which way they bend.
/// The result is checked and placed by [`check_posture`].
pub fn crouch(
    model: &Model,
    task: &Task,
    options: &CrouchOptions,
) -> Result<DVector<f64>, PostureError> {
    if !(options.lower > 0.0 && options.lower < 0.5) {
        return Err(PostureError::NoCrouch(format!(
            "the lowering fraction must be in (0, 0.5), not {}",
            options.lower
        )));
    }
    let mut q = model.neutral();
    for (name, value) in &options.joints {
        let j = model
            .joint_index(name)
            .map_err(|_| PostureError::UnknownJoint(name.clone()))?;
        q[model.idx_q(model.joint_body(j))] = *value;
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &q);
    let legs: Vec<Vec<usize>> = task
        .feet
        .iter()
        .map(|f| model.supporting_bodies(model.frame(*f).body()))
        .collect();
    // Hip-to-sole heights, and the sole targets (flat, where they stand).
    let mut height = 0.0;
    let mut targets = [(Matrix3::identity(), Vector3::zeros()); 2];
    for k in 0..2 {
        let sole = *data.frame_placement(task.feet[k]);
        let hip_body = *legs[k].last().ok_or_else(|| {
            PostureError::NoCrouch(format!(
                "{} is not moved by any joint",
                task.foot_name(model, k)
            ))
        })?;
        height += data.body_placement(hip_body).translation.z - sole.translation.z;
        let x = sole.rotation.column(0);
        let yaw = x[1].atan2(x[0]);
        targets[k] = (axis_angle(&Vector3::z(), yaw), sole.translation);
    }
    let h = options.lower * height * 0.5;
    if !(h > 0.0) {
        return Err(PostureError::NoCrouch(
            "the soles are not below the hips in the zero pose".into(),
        ));
    }
    if (targets[0].1.z - targets[1].1.z).abs() > HEIGHT_TOLERANCE {
        return Err(PostureError::Heights {
            right: targets[0].1.z,
            left: targets[1].1.z,
        });
    }
    // Bending direction: move leg joints off a one-sided limit.
    for b in 1..model.bodies().len() {
        if !legs.iter().any(|l| l.contains(&b)) {
            continue;
        }
        if let Some((lo, hi)) = model.bodies()[b].limits() {
            let iq = model.idx_q(b);
            let margin = 0.02 * (hi - lo);
            if (q[iq] - lo).abs() < 1e-9 {
                q[iq] = lo + margin;
            } else if (q[iq] - hi).abs() < 1e-9 {
                q[iq] = hi - margin;
            }
        }
    }
    let mut leg_bodies: Vec<usize> = legs.concat();
    leg_bodies.sort_unstable();
    leg_bodies.dedup();
    let solve = |q: &mut DVector<f64>, dx: f64, data: &mut Data| -> Result<(), PostureError> {
        // Base at the origin, upright: the soles go up by h (and back by dx).
        let goal = targets.map(|(r, p)| (r, p + Vector3::new(-dx, 0.0, h)));
        legs_ik(model, task, &leg_bodies, &goal, q, data)
    };
    let mut dx = 0.0;
    solve(&mut q, dx, &mut data)?;
    if options.center_com {
        let qd = DVector::zeros(model.nv());
        let offset = |q: &mut DVector<f64>, dx: f64, data: &mut Data| {
            solve(q, dx, data)?;
            compute_all(model, data, q, &qd);
            let mid = (data.frame_placement(task.feet[0]).translation
                + data.frame_placement(task.feet[1]).translation)
                * 0.5;
            Ok::<f64, PostureError>(data.com().x - mid.x)
        };
        let (mut x0, mut f0) = (0.0, offset(&mut q, 0.0, &mut data)?);
        let mut x1 = 0.01;
        for _ in 0..30 {
            let f1 = offset(&mut q, x1, &mut data)?;
            if f1.abs() < 1e-12 || (f1 - f0).abs() < 1e-300 {
                break;
            }
            let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
            (x0, f0, x1) = (x1, f1, x2);
        }
        dx = x1;
        solve(&mut q, dx, &mut data)?;
    }
    check_posture(model, task, &q)
}

/// Damped Gauss-Newton on the joints of `bodies` until both soles reach their goals (base
/// fixed at the origin).
fn legs_ik(
    model: &Model,
    task: &Task,
    bodies: &[usize],
    goal: &[(Matrix3<f64>, Vector3<f64>); 2],
    q: &mut DVector<f64>,
    data: &mut Data,
) -> Result<(), PostureError> {
    let mut j = Matrix6xX::zeros(model.nv());
    let n = bodies.len();
    let cols: Vec<usize> = bodies.iter().map(|&b| model.idx_v(b)).collect();
    let col_q: Vec<usize> = bodies.iter().map(|&b| model.idx_q(b)).collect();
    let mut err = f64::INFINITY;
    for _ in 0..200 {
        forward_kinematics(model, data, q);
        let mut e = DVector::zeros(12);
        let mut jac = DMatrix::zeros(12, n);
        for k in 0..2 {
            let s = data.frame_placement(task.feet[k]);
            let (r, p) = goal[k];
            let ep = s.rotation.transpose() * (s.translation - p);
            let er = log3(&(r.transpose() * s.rotation));
            for i in 0..3 {
                e[6 * k + i] = ep[i];
                e[6 * k + 3 + i] = er[i];
            }
            frame_jacobian(model, data, task.feet[k], ReferenceFrame::Local, &mut j);
            for (c, &col) in cols.iter().enumerate() {
                for r in 0..6 {
                    jac[(6 * k + r, c)] = j[(r, col)];
                }
            }
        }
        err = e.amax();
        if err < 1e-13 {
            return Ok(());
        }
        let lambda = 1e-6 + e.norm_squared();
        let mut h = jac.transpose() * &jac;
        for i in 0..n {
            h[(i, i)] += lambda;
        }
        let Some(ch) = h.cholesky() else {
            break;
        };
        let dq = ch.solve(&(jac.transpose() * &e));
        for c in 0..n {
            q[col_q[c]] -= dq[c];
        }
        if !q.iter().all(|v| v.is_finite()) {
            break;
        }
    }
    Err(PostureError::NoCrouch(format!(
        "the legs' inverse kinematics did not converge (sole error {err:.2e}); give a posture with --posture"
    )))
}

fn numbers<const N: usize>(key: &str, v: &Value) -> Result<[f64; N], String> {
    let arr = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| format!("\"{key}\" must be an array of {N} numbers"))?;
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(arr) {
        *o = x
            .as_f64()
            .ok_or_else(|| format!("\"{key}\" must be an array of {N} numbers, found {x}"))?;
    }
    Ok(out)
}

fn joint_map(
    model: &Model,
    key: &str,
    v: &Value,
    out: &mut DVector<f64>,
    velocity: bool,
) -> Result<(), String> {
    let obj = v
        .as_object()
        .ok_or_else(|| format!("\"{key}\" must be an object mapping joint names to numbers"))?;
    for (name, x) in obj {
        let j = model.joint_index(name).map_err(|_| {
            format!(
                "unknown joint {name:?} in \"{key}\"; the model's joints are: {}",
                model.joint_names().join(", ")
            )
        })?;
        let b = model.joint_body(j);
        let i = if velocity {
            model.idx_v(b)
        } else {
            model.idx_q(b)
        };
        out[i] = x
            .as_f64()
            .ok_or_else(|| format!("\"{key}\".{name} must be a number, found {x}"))?;
    }
    Ok(())
}

/// Reads a state JSON (`base_position`, `base_quaternion` `[x, y, z, w]`, `joints`,
/// `base_velocity`, `joint_velocities`; missing entries are zero, identity orientation)
/// into `(q, qd)`.
pub fn state_from_json(model: &Model, text: &str) -> Result<(DVector<f64>, DVector<f64>), String> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| format!("the state is not valid JSON: {e}"))?;
    let obj = v
        .as_object()
        .ok_or_else(|| "the state must be a JSON object".to_string())?;
    let mut q = model.neutral();
    let mut qd = DVector::zeros(model.nv());
    for (key, val) in obj {
        match key.as_str() {
            "base_position" => {
                let p = numbers::<3>(key, val)?;
                q.rows_mut(0, 3).copy_from_slice(&p);
            }
            "base_quaternion" => {
                let [x, y, z, w] = numbers::<4>(key, val)?;
                let quat = Quaternion::new(w, x, y, z);
                if quat.norm().is_nan() || quat.norm() <= 1e-9 {
                    return Err("\"base_quaternion\" must not be zero".into());
                }
                let u = UnitQuaternion::from_quaternion(quat);
                q[3] = u.coords.x;
                q[4] = u.coords.y;
                q[5] = u.coords.z;
                q[6] = u.coords.w;
            }
            "base_velocity" => {
                let t = numbers::<6>(key, val)?;
                qd.rows_mut(0, 6).copy_from_slice(&t);
            }
            "joints" => joint_map(model, key, val, &mut q, false)?,
            "joint_velocities" => joint_map(model, key, val, &mut qd, true)?,
            other => {
                return Err(format!(
                    "unknown key {other:?} in the state; expected base_position, base_quaternion, joints, base_velocity, joint_velocities"
                ))
            }
        }
    }
    Ok((q, qd))
}

/// A configuration as the state JSON of [`state_from_json`] (zero velocities omitted).
pub fn state_to_json(model: &Model, q: &DVector<f64>) -> Value {
    let mut joints = serde_json::Map::new();
    for (j, name) in model.joint_names().iter().enumerate() {
        joints.insert(
            name.clone(),
            serde_json::json!(q[model.idx_q(model.joint_body(j))]),
        );
    }
    serde_json::json!({
        "base_position": [q[0], q[1], q[2]],
        "base_quaternion": [q[3], q[4], q[5], q[6]],
        "joints": joints,
    })
}
