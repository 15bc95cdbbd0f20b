//! The torque rows (the paper's joint-space inverse dynamics, JSID; Fig. 2, eq. (4), end of
//! section 3.3): controllers whose output is the joint torques `tau` of a torque-controlled
//! robot, with the accelerations `qdd` they produce.
//!
//! Both solve the whole equation of motion as equality rows,
//! `M qdd + b + g = S^T tau + J_c^T F` (nv rows), with the closed chain
//! `J_k qdd + Jdot_k qd = a_k^ref` (12 rows, the same drift correction as MO) and the torque
//! limits of the URDF's `effort` as bounds `|tau_j| <= effort_j`.
//!
//! - [`Jsid`] (row 6, sequential): FO-QP (16) gives the wrenches `F`; then a QP over
//!   `(qdd, tau)` (nv + n_joints variables):
//!
//!   ```text
//!   min  1/2 w_sd |A_B qdd + C_B + G_B - P_c F|^2 + 1/2 w_theta |thd_dd|^2      (17)'s terms
//!        + 1/2 w_hand |J_m qdd + Jdot_m qd - Vd_m^ref|^2 + 1/2 w_tau |tau|^2
//!   s.t. M qdd - S^T tau = J_c^T F - b - g,   J_c qdd = a_c^ref - Jdot_c qd,   |tau| <= effort
//!   ```
//!
//!   The base rows of the equation of motion are the spatial-dynamics equation, so the
//!   momentum term is zero on the feasible set: it is kept because it makes the
//!   acceleration block of `P` positive definite (the base block of `A_B` is the composite
//!   inertia), which qp-dual needs, without moving the optimum.
//! - [`CompleteDynamics`] (row 7, non-sequential: the paper's complete-dynamics, CD,
//!   optimization): one QP over `(F, qdd, tau)` (12 + nv + n_joints variables) with the
//!   FO costs, the momentum tracking against `L_B_dot^ref` of row 5, the same hand, posture
//!   and torque terms, the same rows with `F` as variables, and the friction rows on `F`.
//!
//! The hands are a cost here, not rows as in MO-QP and row 5 (see [`Weights::w_hand`]).
//! Both problems are written in the paper's form for every robot.

use super::qp::QpStage;
use super::{
    add_hand_cost, write_dynamics_rows, write_feet_rows, write_motion_cost, write_wrench_cost,
    ControlError, DynamicsColumns, FootColumns, Inputs, Targets, Weights, WrenchIn, NF,
};
use crate::contact::ContactModel;
use crate::model::Model;
use crate::task::Task;
use nalgebra::{DVector, SVector, Vector6};

const JSID: &str = "JSID QP";
const CD: &str = "CD QP";

/// Bounds `|tau| <= effort` on the torque columns `c_tau..`.
fn torque_bounds(qp: &mut QpStage, c_tau: usize, inputs: &Inputs) {
    let d = qp.data();
    for (j, &e) in inputs.effort.iter().enumerate() {
        d.lb[c_tau + j] = -e;
        d.ub[c_tau + j] = e;
    }
}

/// `+= w_tau` on the torque block's diagonal.
fn torque_cost(p: &mut [f64], n: usize, c_tau: usize, nj: usize, w: &Weights) {
    for j in 0..nj {
        let d = c_tau + j;
        p[d * n + d] += w.w_tau;
    }
}

/// Row 6's QP over `(qdd, tau)` for given wrenches (module docs).
#[derive(Debug)]
pub struct Jsid {
    qp: QpStage,
    weights: Weights,
    qdd: DVector<f64>,
    tau: DVector<f64>,
}

impl Jsid {
    /// The controller for `inputs`' robot.
    pub fn new(inputs: &Inputs, weights: Weights) -> Self {
        let nv = inputs.nv();
        let nj = nv - 6;
        let mut qp = QpStage::new(JSID, nv + nj, nv + NF, 0, true);
        torque_bounds(&mut qp, nv, inputs);
        Jsid {
            qp,
            weights,
            qdd: DVector::zeros(nv),
            tau: DVector::zeros(nj),
        }
    }

    /// Writes the problem for the wrenches `wrench` (sole frames). Needs the whole dynamics in
    /// `inputs` ([`Inputs::fill_full_dynamics`]).
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets, wrench: &SVector<f64, NF>) {
        let w = &self.weights;
        let nv = inputs.nv();
        let d = self.qp.data();
        let n = d.n;
        d.p.fill(0.0);
        d.q.fill(0.0);
        let rhs: Vector6<f64> = inputs.c_b + inputs.g_b - inputs.p_c * wrench;
        write_motion_cost(d.p, d.q, n, 0, inputs, &rhs, w);
        add_hand_cost(d.p, d.q, n, 0, inputs, targets, w);
        torque_cost(d.p, n, nv, nv - 6, w);
        let cols = DynamicsColumns {
            qdd: 0,
            tau: nv,
            wrench: WrenchIn::Given(wrench),
        };
        write_dynamics_rows(d.a, d.b, n, 0, cols, inputs);
        write_feet_rows(d.a, d.b, n, nv, 0, inputs, targets);
    }

    /// Formulates and solves; the accelerations and torques are then in [`Jsid::qdd`] and
    /// [`Jsid::tau`].
    pub fn solve(
        &mut self,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) -> Result<(), ControlError> {
        self.formulate(inputs, targets, wrench);
        self.qp.solve()?;
        let nv = inputs.nv();
        let x = self.qp.x();
        self.qdd.copy_from_slice(&x[..nv]);
        self.tau.copy_from_slice(&x[nv..]);
        Ok(())
    }

    /// The last accelerations.
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }
    /// The last joint torques (velocity-column order).
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }
    /// The QP as solved.
    pub fn qp(&self) -> &QpStage {
        &self.qp
    }
}

/// Row 7's one QP over `(F, qdd, tau)` (module docs).
#[derive(Debug)]
pub struct CompleteDynamics {
    qp: QpStage,
    weights: Weights,
    cols: FootColumns,
    wrench: SVector<f64, NF>,
    qdd: DVector<f64>,
    tau: DVector<f64>,
}

impl CompleteDynamics {
    /// The controller for `model` and `task` (`inputs` sized for them).
    pub fn new(
        model: &Model,
        task: &Task,
        inputs: &Inputs,
        weights: Weights,
        contact: ContactModel,
    ) -> Self {
        let nv = inputs.nv();
        let nj = nv - 6;
        let n = NF + nv + nj;
        let per_foot = contact.rows_per_foot();
        let rows = contact.foot_rows(&task.sole);
        let mut qp = QpStage::new(CD, n, nv + NF, 2 * per_foot, true);
        torque_bounds(&mut qp, NF + nv, inputs);
        let d = qp.data();
        for k in 0..2 {
            for r in 0..per_foot {
                let i = k * per_foot + r;
                d.c[i * n + 6 * k..i * n + 6 * k + 6].copy_from_slice(&rows[r]);
                d.l[i] = f64::NEG_INFINITY;
                d.u[i] = 0.0;
            }
        }
        if let Some(f) = contact.min_normal_force {
            d.lb[2] = f;
            d.lb[8] = f;
        }
        CompleteDynamics {
            qp,
            weights,
            cols: FootColumns::of(inputs, model),
            wrench: SVector::zeros(),
            qdd: DVector::zeros(nv),
            tau: DVector::zeros(nj),
        }
    }

    /// Writes the problem for this step. Needs the whole dynamics in `inputs`
    /// ([`Inputs::fill_full_dynamics`]).
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets) {
        let w = &self.weights;
        let nv = inputs.nv();
        let d = self.qp.data();
        let n = d.n;
        d.p.fill(0.0);
        d.q.fill(0.0);
        write_wrench_cost(d.p, n, 0, inputs, &self.cols, w, targets);
        let rhs: Vector6<f64> = inputs.c_b - targets.momentum_rate;
        write_motion_cost(d.p, d.q, n, NF, inputs, &rhs, w);
        add_hand_cost(d.p, d.q, n, NF, inputs, targets, w);
        torque_cost(d.p, n, NF + nv, nv - 6, w);
        let cols = DynamicsColumns {
            qdd: NF,
            tau: NF + nv,
            wrench: WrenchIn::Variables(0),
        };
        write_dynamics_rows(d.a, d.b, n, 0, cols, inputs);
        write_feet_rows(d.a, d.b, n, nv, NF, inputs, targets);
    }

    /// Formulates and solves.
    pub fn solve(&mut self, inputs: &Inputs, targets: &Targets) -> Result<(), ControlError> {
        self.formulate(inputs, targets);
        self.qp.solve()?;
        let nv = inputs.nv();
        let x = self.qp.x();
        self.wrench.copy_from_slice(&x[..NF]);
        self.qdd.copy_from_slice(&x[NF..NF + nv]);
        self.tau.copy_from_slice(&x[NF + nv..]);
        Ok(())
    }

    /// The last wrenches.
    pub fn wrench(&self) -> &SVector<f64, NF> {
        &self.wrench
    }
    /// The last accelerations.
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }
    /// The last joint torques (velocity-column order).
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }
    /// The QP as solved.
    pub fn qp(&self) -> &QpStage {
        &self.qp
    }
}
