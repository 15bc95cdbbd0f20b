//! MO-QP, problem (17): the generalized accelerations that realise the momentum rate of the
//! chosen wrenches while both feet stay put and both hands track their references.
//!
//! ```text
//! min_qdd  1/2 |A_B qdd + C_B + G_B - P_c F|^2_{W_SD} + 1/2 thd_dd^T W_theta thd_dd
//! s.t.     J_k qdd + Jdot_k qd = a_k^ref      (12 rows: feet, with drift correction)
//!          J_m qdd + Jdot_m qd = Vd_m^ref     (6 rows: hands)
//! ```
//!
//! Using `P_c F` (the admissible momentum rate of the wrenches actually chosen) rather than
//! `F_B^ref` is what the paper's (13)-(15) amount to.
//!
//! The structured formulation solves the feet's rows for the legs (module `legs`:
//! `qdd_leg,k = t_k + T_k qdd_B`) and keeps `y = (qdd_B, qdd_R)` (6 + the other joints):
//!
//! ```text
//! min_y  1/2 w_sd |E y + e_0 + C_B + G_B - P_c F|^2 + 1/2 w_theta (sum_k |t_k + T_k qdd_B|^2 + |qdd_R|^2)
//! s.t.   J~_m y = a_m - Jdot_m qd - sum_k J_mLk t_k      (6 rows)
//! ```
//!
//! with `E = [A~ A_BR]`: the same problem with 12 variables and 12 rows fewer.

use super::legs::Legs;
use super::qp::QpStage;
use super::{
    write_motion_cost, write_motion_rows, ControlError, Formulation, Inputs, Targets, Weights, NF,
};
use crate::task::Layout;
use nalgebra::{DVector, Matrix6, Matrix6xX, SVector, Vector6};

const STAGE: &str = "MO-QP";

/// MO-QP (module docs).
#[derive(Debug)]
pub struct MoQp {
    qp: QpStage,
    structure: Option<(Layout, Legs, Matrix6xX<f64>)>,
    weights: Weights,
    qdd: DVector<f64>,
}

impl MoQp {
    /// The controller for a robot with `nv` velocity coordinates; the structured formulation
    /// needs the robot's `layout`.
    pub fn new(nv: usize, weights: Weights, layout: Option<&Layout>) -> Self {
        let (qp, structure) = match layout {
            None => (QpStage::new(STAGE, nv, NF + 6, 0, false), None),
            Some(layout) => {
                let n = 6 + layout.rest.len();
                (
                    QpStage::new(STAGE, n, 6, 0, false),
                    Some((layout.clone(), Legs::new(layout), Matrix6xX::zeros(n))),
                )
            }
        };
        MoQp {
            qp,
            structure,
            weights,
            qdd: DVector::zeros(nv),
        }
    }

    /// The formulation in use.
    pub fn formulation(&self) -> Formulation {
        if self.structure.is_some() {
            Formulation::Structured
        } else {
            Formulation::Paper
        }
    }

    /// Writes the problem for this step, for the wrenches `wrench` (sole frames).
    pub fn formulate(
        &mut self,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) -> Result<(), ControlError> {
        let rhs: Vector6<f64> = inputs.c_b + inputs.g_b - inputs.p_c * wrench;
        let w = &self.weights;
        let d = self.qp.data();
        let n = d.n;
        match &mut self.structure {
            None => {
                write_motion_cost(d.p, d.q, n, 0, inputs, &rhs, w);
                write_motion_rows(d.a, d.b, n, 0, 0, inputs, targets);
            }
            Some((layout, legs, e)) => {
                legs.compute(STAGE, layout, inputs, targets)?;
                e.fixed_view_mut::<6, 6>(0, 0).copy_from(&legs.a_tilde);
                e.columns_mut(6, n - 6).copy_from(&legs.a_rest);
                let res = legs.e0 + rhs;
                let mut ttt = Matrix6::zeros();
                let mut ttv = Vector6::zeros();
                for k in 0..2 {
                    ttt += super::lin6::ata6(&legs.t[k]);
                    ttv += super::lin6::tmulv6(&legs.t[k], &legs.tv[k]);
                }
                let es = e.as_slice();
                for i in 0..n {
                    let ei = &es[6 * i..6 * i + 6];
                    for j in 0..n {
                        let ej = &es[6 * j..6 * j + 6];
                        let mut s = 0.0;
                        for r in 0..6 {
                            s += ei[r] * ej[r];
                        }
                        d.p[i * n + j] = s * w.w_sd;
                    }
                    let mut s = 0.0;
                    for r in 0..6 {
                        s += ei[r] * res[r];
                    }
                    d.q[i] = s * w.w_sd;
                }
                for i in 0..6 {
                    for j in 0..6 {
                        d.p[i * n + j] += w.w_theta * ttt[(i, j)];
                    }
                    d.q[i] += w.w_theta * ttv[i];
                }
                for i in 6..n {
                    d.p[i * n + i] += w.w_theta;
                }
                for r in 0..6 {
                    for c in 0..6 {
                        d.a[r * n + c] = legs.hands_base[(r, c)];
                    }
                    for c in 6..n {
                        d.a[r * n + c] = legs.hands_rest[(r, c - 6)];
                    }
                    d.b[r] = legs.hands_rhs[r];
                }
            }
        }
        Ok(())
    }

    /// Formulates and solves; the accelerations are then in [`MoQp::qdd`].
    pub fn solve(
        &mut self,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) -> Result<(), ControlError> {
        self.formulate(inputs, targets, wrench)?;
        self.qp.solve()?;
        let x = self.qp.x();
        match &self.structure {
            None => self.qdd.copy_from_slice(x),
            Some((layout, legs, _)) => {
                let base = Vector6::from_column_slice(&x[..6]);
                legs.expand(layout, &base, &x[6..], &mut self.qdd);
            }
        }
        Ok(())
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
