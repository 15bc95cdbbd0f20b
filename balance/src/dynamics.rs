//! Floating-base kinematics and dynamics: the [`Data`] workspace and the algorithms that fill
//! it, in Pinocchio's conventions.
//!
//! # Conventions
//!
//! - `q = (p_B, quat_B [x, y, z, w], theta)`, `qd = (v_B, omega_B, thetad)`: the base twist is
//!   expressed in the **base frame**, linear first (Pinocchio's free-flyer). The quaternion
//!   is normalized when read.
//! - Equation of motion: `M(q) qdd + b(q, qd) + g(q) = S^T tau + sum_k J_k^T F_k`, where
//!   `b` is the velocity term (RNEA with `qdd = 0` and no gravity) and `g` the gravity term
//!   (RNEA with `qd = qdd = 0`; `g(q) = -J_com^T m g0`, so for an upright base its linear rows
//!   are `+m |g0|` along the base z axis).
//! - `A_B` = rows 0..6 of `M` (6 x nv), `C_B` = rows 0..6 of `b`, `G_B` = rows 0..6 of `g`.
//!   `A_B qd` is the robot's spatial momentum in the base frame about the base origin,
//!   `[linear; angular]`.
//! - Frame Jacobians ([`frame_jacobian`]): `Local` maps `qd` to the frame's twist in its own
//!   axes, linear first (Pinocchio `LOCAL`); [`frame_acceleration`] is the frame's *spatial*
//!   acceleration at `qdd = 0` in the same axes, so that the frame's spatial acceleration is
//!   `J qdd + Jdot qd`. Points ([`point_jacobian`]): the 3 x nv linear Jacobian in world axes
//!   (*LOCAL_WORLD_ALIGNED*) and the *classical* linear acceleration at `qdd = 0`
//!   ([`point_acceleration`]: spatial linear acceleration plus `omega x v`).
//! - Centroidal momentum: linear momentum and angular momentum about the CoM, world axes.
//!
//! # The passes
//!
//! [`compute_all`] and [`crba`] are built from the same passes over the tree (as in
//! Pinocchio): forward kinematics (placements, joint motion subspaces in world), the
//! velocity pass (velocities and accelerations at `qdd = 0`), the composite-inertia pass
//! (each body's inertia in world, summed over its subtree) and, for `compute_all`, the bias
//! force pass.
//!
//! # Allocation
//!
//! [`Data::new`] allocates everything once; the algorithms allocate nothing.
//!
//! # Example
//!
//! ```
//! use balance::{compute_all, Data, Model, Robot};
//! use nalgebra::DVector;
//!
//! let robot = Robot::humanoid().unwrap();
//! let model = &robot.model;
//! let mut data = Data::new(model);
//! let qd = DVector::zeros(model.nv());
//! compute_all(model, &mut data, &robot.posture, &qd);
//!
//! // Standing still: the base rows of the gravity term carry the weight (m g up, base axes).
//! assert!((data.g_b()[2] - 6.0 * 9.81).abs() < 1e-9);
//! assert!(data.c_b().norm() < 1e-12);
//! assert_eq!(data.a_b().shape(), (6, 26));
//! // Both soles lie flat on the ground.
//! for foot in robot.task.feet {
//!     assert!(data.frame_placement(foot).translation.z.abs() < 1e-12);
//! }
//! ```

use crate::model::{FrameId, Model};
use crate::spatial::{axis_angle, exp6, Force, Inertia, Motion, Se3};
use nalgebra::{
    DMatrix, DVector, Matrix3, Matrix3xX, Matrix6xX, Quaternion, UnitQuaternion, Vector3, Vector6,
};

/// Which axes a frame Jacobian is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// The frame's own axes, at its origin (Pinocchio `LOCAL`).
    Local,
    /// World axes, at the frame's origin (Pinocchio `LOCAL_WORLD_ALIGNED`).
    LocalWorldAligned,
}

/// The workspace of the algorithms, sized from a [`Model`] once ([`Data::new`]).
///
/// All world-frame spatial quantities are expressed in world axes about the world origin.
#[derive(Clone, Debug)]
pub struct Data {
    // Per body.
    limi: Vec<Se3>,
    omi: Vec<Se3>,
    os: Vec<Motion>,
    ov: Vec<Motion>,
    oa: Vec<Motion>,
    oinertia: Vec<Inertia>,
    ocomposite: Vec<Inertia>,
    oforce: Vec<Force>,
    // Local RNEA scratch.
    v: Vec<Motion>,
    a: Vec<Motion>,
    f: Vec<Force>,
    // Per frame.
    omf: Vec<Se3>,
    // Outputs.
    total_mass: f64,
    com: Vector3<f64>,
    com_velocity: Vector3<f64>,
    momentum: Force,
    a_b: Matrix6xX<f64>,
    c_b: Vector6<f64>,
    g_b: Vector6<f64>,
    bias: DVector<f64>,
    gravity: DVector<f64>,
    mass_matrix: DMatrix<f64>,
    tau: DVector<f64>,
}

impl Data {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Data {
        let nb = model.bodies().len();
        let nv = model.nv();
        Data {
            limi: vec![Se3::identity(); nb],
            omi: vec![Se3::identity(); nb],
            os: vec![Motion::zero(); nb],
            ov: vec![Motion::zero(); nb],
            oa: vec![Motion::zero(); nb],
            oinertia: vec![Inertia::zero(); nb],
            ocomposite: vec![Inertia::zero(); nb],
            oforce: vec![Force::zero(); nb],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            omf: vec![Se3::identity(); model.frames().len()],
            total_mass: model.total_mass(),
            com: Vector3::zeros(),
            com_velocity: Vector3::zeros(),
            momentum: Force::zero(),
            a_b: Matrix6xX::zeros(nv),
            c_b: Vector6::zeros(),
            g_b: Vector6::zeros(),
            bias: DVector::zeros(nv),
            gravity: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            tau: DVector::zeros(nv),
        }
    }

    /// World placement of body `b` (0 = base), after [`forward_kinematics`].
    pub fn body_placement(&self, b: usize) -> &Se3 {
        &self.omi[b]
    }
    /// World placement of a frame, after [`forward_kinematics`].
    pub fn frame_placement(&self, id: FrameId) -> &Se3 {
        &self.omf[id.0]
    }
    /// Spatial velocity of body `b` in its own frame (linear first), after [`compute_all`].
    pub fn body_velocity(&self, b: usize) -> Motion {
        self.omi[b].act_inv_motion(&self.ov[b])
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }
    /// Centre of mass in world, after [`compute_all`] (or [`crba`]).
    pub fn com(&self) -> Vector3<f64> {
        self.com
    }
    /// Velocity of the centre of mass in world axes, after [`compute_all`].
    pub fn com_velocity(&self) -> Vector3<f64> {
        self.com_velocity
    }
    /// Centroidal momentum `[linear; angular about the CoM]` in world axes, after
    /// [`compute_all`].
    pub fn centroidal_momentum(&self) -> Vector6<f64> {
        let lin = self.momentum.linear;
        let ang = self.momentum.angular - self.com.cross(&lin);
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }
    /// `A_B`: rows 0..6 of the joint-space inertia matrix (6 x nv), after [`compute_all`] or
    /// [`crba`].
    pub fn a_b(&self) -> &Matrix6xX<f64> {
        &self.a_b
    }
    /// `C_B`: rows 0..6 of the velocity bias `b(q, qd)`, after [`compute_all`].
    pub fn c_b(&self) -> &Vector6<f64> {
        &self.c_b
    }
    /// `G_B`: rows 0..6 of the gravity term `g(q)`, after [`compute_all`].
    pub fn g_b(&self) -> &Vector6<f64> {
        &self.g_b
    }
    /// The whole velocity bias `b(q, qd)` (RNEA, `qdd = 0`, no gravity), after
    /// [`compute_all`].
    pub fn bias(&self) -> &DVector<f64> {
        &self.bias
    }
    /// The whole gravity term `g(q)`, after [`compute_all`].
    pub fn gravity(&self) -> &DVector<f64> {
        &self.gravity
    }
    /// The whole joint-space inertia matrix `M(q)`, after [`crba`] or
    /// [`mass_matrix_after_compute_all`] (not [`compute_all`] alone).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }
    /// The generalized forces of the last [`rnea`] call.
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }
}

#[inline]
fn check_len(what: &str, got: usize, want: usize) {
    assert!(
        got == want,
        "{what} has length {got}, the model needs {want}"
    );
}

#[inline]
fn base_placement(q: &DVector<f64>) -> Se3 {
    let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
    let rot = UnitQuaternion::from_quaternion(quat).to_rotation_matrix();
    Se3::new(*rot.matrix(), Vector3::new(q[0], q[1], q[2]))
}

/// Forward kinematics: world placements of every body and frame for `q`, and the joints'
/// world motion subspaces. Allocates nothing. Panics if `q.len() != model.nq()`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &DVector<f64>) {
    check_len("q", q.len(), model.nq());
    let bodies = model.bodies();
    data.omi[0] = base_placement(q);
    for b in 1..bodies.len() {
        let body = &bodies[b];
        let p = body.parent().unwrap_or(0);
        let jp = body.joint_placement();
        let parent = data.omi[p];
        let angle = q[model.idx_q(b)];
        let rotation = match body.fast_axis() {
            Some((k, sign)) => rotate_columns(&parent.rotation, k, sign * angle),
            None => parent.rotation * jp.rotation * axis_angle(body.axis(), angle),
        };
        let om = Se3::new(
            rotation,
            parent.rotation * jp.translation + parent.translation,
        );
        let aw = match body.fast_axis() {
            Some((k, sign)) => om.rotation.column(k) * sign,
            None => om.rotation * body.axis(),
        };
        data.os[b] = Motion::new(om.translation.cross(&aw), aw);
        data.omi[b] = om;
    }
    for (i, frame) in model.frames().iter().enumerate() {
        data.omf[i] = if frame.is_body_frame() {
            data.omi[frame.body()]
        } else {
            data.omi[frame.body()].compose(frame.placement())
        };
    }
}

/// `r * R_k(angle)` for the rotation `R_k` about coordinate axis `k`: two columns mix.
#[inline]
fn rotate_columns(r: &Matrix3<f64>, k: usize, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let (i, j) = match k {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let (ci, cj) = (r.column(i).into_owned(), r.column(j).into_owned());
    let mut out = *r;
    out.set_column(i, &(ci * c + cj * s));
    out.set_column(j, &(cj * c - ci * s));
    out
}

/// The velocity pass (after [`forward_kinematics`]): every body's spatial velocity and its
/// spatial acceleration at `qdd = 0`, in world axes about the world origin.
fn velocity_pass(model: &Model, data: &mut Data, qd: &DVector<f64>) {
    let base_twist = Motion::new(
        Vector3::new(qd[0], qd[1], qd[2]),
        Vector3::new(qd[3], qd[4], qd[5]),
    );
    data.ov[0] = data.omi[0].act_motion(&base_twist);
    data.oa[0] = Motion::zero();
    for (b, body) in model.bodies().iter().enumerate().skip(1) {
        let p = body.parent().unwrap_or(0);
        let sq = data.os[b] * qd[model.idx_v(b)];
        let v = data.ov[p] + sq;
        data.oa[b] = data.oa[p] + v.cross_motion(&sq);
        data.ov[b] = v;
    }
}

/// The composite-inertia pass (after [`forward_kinematics`]): each body's inertia in world
/// (`oinertia`) and the sum over its subtree (`ocomposite`); then the total mass and the CoM.
fn composite_pass(model: &Model, data: &mut Data) {
    let bodies = model.bodies();
    for b in 0..bodies.len() {
        let inertia = bodies[b].central_inertia().placed(&data.omi[b]);
        data.oinertia[b] = inertia;
        data.ocomposite[b] = inertia;
    }
    for b in (1..bodies.len()).rev() {
        let p = bodies[b].parent().unwrap_or(0);
        let ic = data.ocomposite[b];
        data.ocomposite[p] += ic;
    }
    let total = data.ocomposite[0];
    data.total_mass = total.mass;
    data.com = total.com();
}

/// The bias-force pass (after the velocity and composite passes): each body's
/// `I a + v x* I v` at `qdd = 0`, summed over its subtree (`oforce`), and the momentum.
fn bias_force_pass(model: &Model, data: &mut Data) {
    let bodies = model.bodies();
    let mut momentum = Force::zero();
    for b in 0..bodies.len() {
        let inertia = &data.oinertia[b];
        let h = inertia.mul_motion(&data.ov[b]);
        momentum += h;
        data.oforce[b] = inertia.mul_motion(&data.oa[b]) + data.ov[b].cross_force(&h);
    }
    for b in (1..bodies.len()).rev() {
        let p = bodies[b].parent().unwrap_or(0);
        let f = data.oforce[b];
        data.oforce[p] += f;
    }
    data.momentum = momentum;
    data.com_velocity = momentum.linear / data.total_mass;
}

/// Everything the balance controllers need from the tree for one state, allocation-free:
/// forward kinematics of all bodies and frames; CoM, its velocity and the centroidal
/// momentum; `A_B` (via composite rigid-body inertias), `C_B` and the whole bias `b`,
/// `G_B` and the whole gravity term `g`; and the velocities and accelerations that the
/// frame functions ([`frame_jacobian`], [`frame_acceleration`], [`point_jacobian`],
/// [`point_acceleration`]) read. (The whole `M` is [`crba`]'s.)
///
/// Panics if `q.len() != model.nq()` or `qd.len() != model.nv()`.
pub fn compute_all(model: &Model, data: &mut Data, q: &DVector<f64>, qd: &DVector<f64>) {
    check_len("qd", qd.len(), model.nv());
    forward_kinematics(model, data, q);
    velocity_pass(model, data, qd);
    composite_pass(model, data);
    bias_force_pass(model, data);

    let a_up = -model.gravity();
    let base = data.omi[0];
    // Joint columns of A_B, joint entries of b and g.
    for b in 1..model.bodies().len() {
        let v = model.idx_v(b);
        let s = data.os[b];
        let ic = &data.ocomposite[b];
        let col = base.act_inv_force(&ic.mul_motion(&s)).to_vector();
        data.a_b.set_column(v, &col);
        data.bias[v] = s.dot(&data.oforce[b]);
        let gf = Force::new(a_up * ic.mass, ic.first_moment.cross(&a_up));
        data.gravity[v] = s.dot(&gf);
    }
    // Base block of A_B: the composite inertia of the whole robot in the base frame.
    let total = data.ocomposite[0];
    base_block(&base, &total, &mut data.a_b);
    data.c_b = base.act_inv_force(&data.oforce[0]).to_vector();
    let g0 = Force::new(a_up * total.mass, total.first_moment.cross(&a_up));
    data.g_b = base.act_inv_force(&g0).to_vector();
    for k in 0..6 {
        data.bias[k] = data.c_b[k];
        data.gravity[k] = data.g_b[k];
    }
}

/// Writes columns 0..6 of `A_B`: the whole robot's composite inertia (given in world) as a
/// 6x6 matrix in the base frame.
fn base_block(base: &Se3, total: &Inertia, a_b: &mut Matrix6xX<f64>) {
    let ib = total.transformed(&base.inverse());
    let hx = crate::spatial::skew(&ib.first_moment);
    for c in 0..3 {
        for r in 0..3 {
            a_b[(r, c)] = if r == c { ib.mass } else { 0.0 };
            a_b[(r, c + 3)] = -hx[(r, c)];
            a_b[(r + 3, c)] = hx[(r, c)];
            a_b[(r + 3, c + 3)] = ib.rotational[(r, c)];
        }
    }
}

/// Writes the base columns and the columns of the joints supporting the frame's body of the
/// Jacobian of the frame placed at `omf`; the other columns are left untouched (they are
/// zero for this frame). Crate-internal: the controllers zero their buffers once and then
/// write the supporting columns only.
pub(crate) fn frame_jacobian_support(
    model: &Model,
    data: &Data,
    body: usize,
    omf: &Se3,
    jac: &mut Matrix6xX<f64>,
) {
    let fm0 = omf.inv_compose(&data.omi[0]);
    for c in 0..3 {
        let r = fm0.rotation.column(c).into_owned();
        let l = fm0.translation.cross(&r);
        jac.fixed_view_mut::<3, 1>(0, c).copy_from(&r);
        jac.fixed_view_mut::<3, 1>(3, c).fill(0.0);
        jac.fixed_view_mut::<3, 1>(0, c + 3).copy_from(&l);
        jac.fixed_view_mut::<3, 1>(3, c + 3).copy_from(&r);
    }
    let mut b = body;
    while b != 0 {
        let m = omf.act_inv_motion(&data.os[b]);
        jac.set_column(model.idx_v(b), &m.to_vector());
        b = model.bodies()[b].parent().unwrap_or(0);
    }
}

/// [`point_jacobian`] on the supporting columns only (see [`frame_jacobian_support`]).
pub(crate) fn point_jacobian_support(
    model: &Model,
    data: &Data,
    frame: FrameId,
    jac: &mut Matrix3xX<f64>,
) {
    let body = model.frame(frame).body();
    let p = data.omf[frame.0].translation;
    let base = &data.omi[0];
    let rel = p - base.translation;
    for c in 0..3 {
        let r = base.rotation.column(c).into_owned();
        jac.set_column(c, &r);
        jac.set_column(c + 3, &r.cross(&rel));
    }
    let mut b = body;
    while b != 0 {
        let s = data.os[b];
        jac.set_column(model.idx_v(b), &(s.linear + s.angular.cross(&p)));
        b = model.bodies()[b].parent().unwrap_or(0);
    }
}

/// The 6 x nv Jacobian of any frame, after [`forward_kinematics`] (or [`compute_all`]):
/// `Local` gives the frame's twist in its own axes, `LocalWorldAligned` the twist at the
/// frame origin in world axes; linear first in both. Allocates nothing.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
    out: &mut Matrix6xX<f64>,
) {
    check_len("Jacobian output", out.ncols(), model.nv());
    out.fill(0.0);
    let body = model.frame(frame).body();
    let omf = data.omf[frame.0];
    let at = match reference {
        ReferenceFrame::Local => omf,
        ReferenceFrame::LocalWorldAligned => Se3::new(Matrix3::identity(), omf.translation),
    };
    frame_jacobian_support(model, data, body, &at, out);
}

/// The frame's spatial acceleration at `qdd = 0` (`Jdot qd`), in its own axes (`Local`) or
/// world axes at its origin (`LocalWorldAligned`), after [`compute_all`].
pub fn frame_acceleration(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: ReferenceFrame,
) -> Motion {
    let body = model.frame(frame).body();
    let omf = data.omf[frame.0];
    let at = match reference {
        ReferenceFrame::Local => omf,
        ReferenceFrame::LocalWorldAligned => Se3::new(Matrix3::identity(), omf.translation),
    };
    at.act_inv_motion(&data.oa[body])
}

/// The 3 x nv linear Jacobian of a frame's origin in world axes (the top rows of the
/// `LocalWorldAligned` [`frame_jacobian`]), after [`forward_kinematics`]. Allocates nothing.
pub fn point_jacobian(model: &Model, data: &Data, frame: FrameId, out: &mut Matrix3xX<f64>) {
    check_len("Jacobian output", out.ncols(), model.nv());
    out.fill(0.0);
    point_jacobian_support(model, data, frame, out);
}

/// The classical linear acceleration of a frame's origin at `qdd = 0` (world axes), after
/// [`compute_all`]: the spatial linear acceleration plus `omega x v`.
pub fn point_acceleration(model: &Model, data: &Data, frame: FrameId) -> Vector3<f64> {
    let body = model.frame(frame).body();
    let p = data.omf[frame.0].translation;
    let v = data.ov[body];
    let a = data.oa[body];
    let vp = v.linear + v.angular.cross(&p);
    a.linear + a.angular.cross(&p) + v.angular.cross(&vp)
}

/// The whole joint-space inertia matrix `M(q)` by the composite-rigid-body algorithm (also
/// refreshes forward kinematics, `A_B` and the CoM). Allocates nothing.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &DVector<f64>) -> &'d DMatrix<f64> {
    forward_kinematics(model, data, q);
    composite_pass(model, data);
    let base = data.omi[0];
    let total = data.ocomposite[0];
    base_block(&base, &total, &mut data.a_b);
    for b in 1..model.bodies().len() {
        let f = data.ocomposite[b].mul_motion(&data.os[b]);
        let col = base.act_inv_force(&f).to_vector();
        data.a_b.set_column(model.idx_v(b), &col);
    }
    mass_matrix_pass(model, data);
    &data.mass_matrix
}

/// The whole `M(q)` at the state of the last [`compute_all`], from the composite inertias
/// and the `A_B` it already computed: the last pass of [`crba`] without repeating the
/// kinematics (the torque controllers need `M` every step). Allocates nothing.
pub fn mass_matrix_after_compute_all<'d>(model: &Model, data: &'d mut Data) -> &'d DMatrix<f64> {
    mass_matrix_pass(model, data);
    &data.mass_matrix
}

/// The joint block of `M` from the composite inertias (`M[a, b] = S_a . (I^c_b S_b)` for `a`
/// supporting `b`), the base rows and columns from `A_B`.
fn mass_matrix_pass(model: &Model, data: &mut Data) {
    let bodies = model.bodies();
    data.mass_matrix.fill(0.0);
    for b in 1..bodies.len() {
        let vb = model.idx_v(b);
        let f = data.ocomposite[b].mul_motion(&data.os[b]);
        let mut a = b;
        while a != 0 {
            let va = model.idx_v(a);
            let m = data.os[a].dot(&f);
            data.mass_matrix[(va, vb)] = m;
            data.mass_matrix[(vb, va)] = m;
            a = bodies[a].parent().unwrap_or(0);
        }
    }
    for r in 0..6 {
        for c in 0..model.nv() {
            let v = data.a_b[(r, c)];
            data.mass_matrix[(r, c)] = v;
            data.mass_matrix[(c, r)] = v;
        }
    }
}

/// Inverse dynamics by the recursive Newton-Euler algorithm in body frames, with gravity:
/// `tau = M qdd + b(q, qd) + g(q)`. The first six entries are the wrench on the base (base
/// frame, `[force; moment]`). Allocates nothing. Also written to [`Data::tau`].
///
/// This is an implementation independent of [`compute_all`]'s world-frame recursions (it
/// serves as their check in the tests).
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> &'d DVector<f64> {
    check_len("q", q.len(), model.nq());
    check_len("qd", qd.len(), model.nv());
    check_len("qdd", qdd.len(), model.nv());
    let bodies = model.bodies();
    let nb = bodies.len();
    let base = base_placement(q);
    let g_base = base.rotation.transpose() * (-model.gravity());
    data.v[0] = Motion::new(
        Vector3::new(qd[0], qd[1], qd[2]),
        Vector3::new(qd[3], qd[4], qd[5]),
    );
    data.a[0] = Motion::new(
        Vector3::new(qdd[0], qdd[1], qdd[2]) + g_base,
        Vector3::new(qdd[3], qdd[4], qdd[5]),
    );
    {
        let i = bodies[0].inertia();
        let (v, a) = (data.v[0], data.a[0]);
        data.f[0] = i.mul_motion(&a) + v.cross_force(&i.mul_motion(&v));
    }
    for b in 1..nb {
        let body = &bodies[b];
        let p = body.parent().unwrap_or(0);
        let jp = body.joint_placement();
        let lm = Se3::new(
            jp.rotation * axis_angle(body.axis(), q[model.idx_q(b)]),
            jp.translation,
        );
        data.limi[b] = lm;
        let s = Motion::new(Vector3::zeros(), *body.axis());
        let sq = s * qd[model.idx_v(b)];
        let v = lm.act_inv_motion(&data.v[p]) + sq;
        let a = lm.act_inv_motion(&data.a[p]) + s * qdd[model.idx_v(b)] + v.cross_motion(&sq);
        let i = body.inertia();
        data.f[b] = i.mul_motion(&a) + v.cross_force(&i.mul_motion(&v));
        data.v[b] = v;
        data.a[b] = a;
    }
    for b in (1..nb).rev() {
        let body = &bodies[b];
        let p = body.parent().unwrap_or(0);
        data.tau[model.idx_v(b)] = body.axis().dot(&data.f[b].angular);
        let fp = data.limi[b].act_force(&data.f[b]);
        data.f[p] += fp;
    }
    let f0 = data.f[0].to_vector();
    for k in 0..6 {
        data.tau[k] = f0[k];
    }
    &data.tau
}

/// `q (+) dq`: the configuration reached from `q` moving with constant velocity `dq` for unit
/// time (pass `qd * dt`). The base follows the SE(3) exponential of its body twist,
/// `M_B <- M_B exp6(dq[0..6])` (Pinocchio's free-flyer `integrate`), so its orientation stays
/// on SO(3); the joints add. Allocates the result; see [`integrate_into`].
pub fn integrate(model: &Model, q: &DVector<f64>, dq: &DVector<f64>) -> DVector<f64> {
    let mut out = q.clone();
    integrate_into(model, q, dq, &mut out);
    out
}

/// [`integrate`] into a preallocated `out` (allocation-free).
pub fn integrate_into(model: &Model, q: &DVector<f64>, dq: &DVector<f64>, out: &mut DVector<f64>) {
    check_len("q", q.len(), model.nq());
    check_len("dq", dq.len(), model.nv());
    check_len("out", out.len(), model.nq());
    let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    let step = exp6(&Motion::new(
        Vector3::new(dq[0], dq[1], dq[2]),
        Vector3::new(dq[3], dq[4], dq[5]),
    ));
    let p = Vector3::new(q[0], q[1], q[2]) + quat * step.translation;
    let dquat = UnitQuaternion::from_scaled_axis(Vector3::new(dq[3], dq[4], dq[5]));
    let new = quat * dquat;
    let c = new.coords; // [x, y, z, w]
    out[0] = p.x;
    out[1] = p.y;
    out[2] = p.z;
    out[3] = c.x;
    out[4] = c.y;
    out[5] = c.z;
    out[6] = c.w;
    for b in 1..model.bodies().len() {
        let (iq, iv) = (model.idx_q(b), model.idx_v(b));
        out[iq] = q[iq] + dq[iv];
    }
}
