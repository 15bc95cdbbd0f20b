//! The non-sequential controller: one QP over `x = (F, qdd)` (12 + nv variables).
//!
//! ```text
//! min_x  c_c(F) + c_CoP(F) + 1/2 |A_B qdd + C_B - L_B_dot^ref|^2_{W_SD}
//!        + 1/2 thd_dd^T W_theta thd_dd
//! s.t.   P_c F - A_B qdd = C_B + G_B           (6 rows: the spatial-dynamics equation)
//!        J_k qdd + Jdot_k qd = a_k^ref         (12 rows: feet)
//!        J_m qdd + Jdot_m qd = Vd_m^ref        (6 rows: hands)
//!        row . F_k <= 0                        (friction rows, as in FO-QP)
//! ```
//!
//! Here the momentum equation is hard and the desired wrench soft (the reverse of FO-QP +
//! MO-QP). It is solved in the paper's formulation for every robot (it is already more than
//! ten times faster than the paper's figure).

use super::qp::QpStage;
use super::{
    write_motion_cost, write_motion_rows, write_wrench_cost, ControlError, FootColumns, Inputs,
    Targets, Weights, NF,
};
use crate::contact::ContactModel;
use crate::model::Model;
use crate::task::Task;
use nalgebra::{DVector, SVector, Vector6};

const STAGE: &str = "non-sequential QP";

/// The one-QP controller (module docs).
#[derive(Debug)]
pub struct NonSequential {
    qp: QpStage,
    weights: Weights,
    cols: FootColumns,
    wrench: SVector<f64, NF>,
    qdd: DVector<f64>,
}

impl NonSequential {
    /// The controller for `model` and `task` (`inputs` sized for them).
    pub fn new(
        model: &Model,
        task: &Task,
        inputs: &Inputs,
        weights: Weights,
        contact: ContactModel,
    ) -> Self {
        let nv = model.nv();
        let n = NF + nv;
        let per_foot = contact.rows_per_foot();
        let rows = contact.foot_rows(&task.sole);
        let fmin = contact.min_normal_force;
        let mut qp = QpStage::new(STAGE, n, 24, 2 * per_foot, fmin.is_some());
        let d = qp.data();
        for k in 0..2 {
            for r in 0..per_foot {
                let i = k * per_foot + r;
                d.c[i * n + 6 * k..i * n + 6 * k + 6].copy_from_slice(&rows[r]);
                d.l[i] = f64::NEG_INFINITY;
                d.u[i] = 0.0;
            }
        }
        if let Some(f) = fmin {
            d.lb[2] = f;
            d.lb[8] = f;
        }
        NonSequential {
            qp,
            weights,
            cols: FootColumns::of(inputs, model),
            wrench: SVector::zeros(),
            qdd: DVector::zeros(nv),
        }
    }

    /// Writes the problem for this step.
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets) {
        let w = &self.weights;
        let d = self.qp.data();
        let n = d.n;
        let nv = inputs.nv();
        d.p.fill(0.0);
        write_wrench_cost(d.p, n, 0, inputs, &self.cols, w, targets);
        for i in 0..NF {
            d.q[i] = 0.0;
        }
        let rhs: Vector6<f64> = inputs.c_b - targets.momentum_rate;
        write_motion_cost(d.p, d.q, n, NF, inputs, &rhs, w);
        // SD rows: P_c F - A_B qdd = C_B + G_B.
        for r in 0..6 {
            let row = &mut d.a[r * n..(r + 1) * n];
            for c in 0..NF {
                row[c] = inputs.p_c[(r, c)];
            }
            for c in 0..nv {
                row[NF + c] = -inputs.a_b[(r, c)];
            }
            d.b[r] = inputs.c_b[r] + inputs.g_b[r];
        }
        write_motion_rows(d.a, d.b, n, 6, NF, inputs, targets);
    }

    /// Formulates and solves.
    pub fn solve(&mut self, inputs: &Inputs, targets: &Targets) -> Result<(), ControlError> {
        self.formulate(inputs, targets);
        self.qp.solve()?;
        let x = self.qp.x();
        self.wrench.copy_from_slice(&x[..NF]);
        self.qdd.copy_from_slice(&x[NF..]);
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

    /// The QP as solved.
    pub fn qp(&self) -> &QpStage {
        &self.qp
    }
}
