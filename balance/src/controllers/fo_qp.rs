//! FO-QP, problem (16): the contact wrenches that produce the desired net wrench at least
//! cost.
//!
//! ```text
//! min_F  1/2 F^T (J_c W_c J_c^T + CoP term + reg I) F
//! s.t.   P_c F = F_B^ref                    (6 rows)
//!        row . F_k <= 0 for each foot k     (4 pyramid rows, or 16 cone rows, per foot)
//!        f_z,k >= f_min                     (optional)
//! ```
//!
//! The structured formulation eliminates the wrench equation through the left sole's block
//! of `P_c = [X_R X_L]` (an invertible 6 x 6 adjoint): `F_L = B F_R + f_0` with
//! `B = -X_L^-1 X_R`, `f_0 = X_L^-1 F_B^ref`. The QP is then over `F_R` alone (6 variables,
//! no equality): the cost and the left foot's rows are composed with that map, and the left
//! foot's `f_z >= f_min` becomes a row.

use super::lin6::{mul6, mulv6, solve6, tmul6, tmulv6};
use super::qp::QpStage;
use super::{
    write_wrench_cost, ControlError, FootColumns, Formulation, Inputs, Targets, Weights, NF,
};
use crate::contact::{ContactModel, WrenchRow};
use crate::model::Model;
use crate::task::Task;
use nalgebra::{Matrix6, SMatrix, SVector, Vector6};

const STAGE: &str = "FO-QP";

/// FO-QP (module docs).
#[derive(Debug)]
pub struct FoQp {
    qp: QpStage,
    formulation: Formulation,
    weights: Weights,
    contact: ContactModel,
    rows: [WrenchRow; 16],
    per_foot: usize,
    cols: FootColumns,
    full: [f64; NF * NF],
    left: (Matrix6<f64>, Vector6<f64>),
    wrench: SVector<f64, NF>,
}

impl FoQp {
    /// The controller for `model` and `task` (`inputs` sized for them).
    pub fn new(
        model: &Model,
        task: &Task,
        inputs: &Inputs,
        weights: Weights,
        contact: ContactModel,
        formulation: Formulation,
    ) -> Self {
        let per_foot = contact.rows_per_foot();
        let rows = contact.foot_rows(&task.sole);
        let fmin = contact.min_normal_force;
        let bounds = fmin.is_some();
        let mut qp = match formulation {
            Formulation::Paper => QpStage::new(STAGE, NF, 6, 2 * per_foot, bounds),
            Formulation::Structured => {
                QpStage::new(STAGE, 6, 0, 2 * per_foot + usize::from(bounds), bounds)
            }
        };
        // The rows that do not change: all of them in the paper's form, the right foot's in
        // the structured one.
        let d = qp.data();
        let n = d.n;
        let feet = if formulation == Formulation::Paper {
            2
        } else {
            1
        };
        for k in 0..feet {
            for r in 0..per_foot {
                let i = k * per_foot + r;
                d.c[i * n + 6 * k..i * n + 6 * k + 6].copy_from_slice(&rows[r]);
                d.l[i] = f64::NEG_INFINITY;
                d.u[i] = 0.0;
            }
        }
        if let Some(f) = fmin {
            d.lb[2] = f;
            if formulation == Formulation::Paper {
                d.lb[8] = f;
            }
        }
        FoQp {
            qp,
            formulation,
            weights,
            contact,
            rows,
            per_foot,
            cols: FootColumns::of(inputs, model),
            full: [0.0; NF * NF],
            left: (Matrix6::zeros(), Vector6::zeros()),
            wrench: SVector::zeros(),
        }
    }

    /// Writes the problem for this step into the preallocated arrays.
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets) -> Result<(), ControlError> {
        let w = &self.weights;
        match self.formulation {
            Formulation::Paper => {
                let d = self.qp.data();
                write_wrench_cost(d.p, NF, 0, inputs, &self.cols, w, targets);
                d.q.fill(0.0);
                for r in 0..6 {
                    for c in 0..NF {
                        d.a[r * NF + c] = inputs.p_c[(r, c)];
                    }
                    d.b[r] = targets.wrench[r];
                }
            }
            Formulation::Structured => {
                write_wrench_cost(&mut self.full, NF, 0, inputs, &self.cols, w, targets);
                let (bm, f0) = left_map(inputs, targets)?;
                self.left = (bm, f0);
                let block = |i: usize, j: usize| {
                    Matrix6::from_fn(|r, c| self.full[(6 * i + r) * NF + 6 * j + c])
                };
                let (prr, prl, plr, pll) = (block(0, 0), block(0, 1), block(1, 0), block(1, 1));
                let pll_b = mul6(&pll, &bm);
                let p = prr + mul6(&prl, &bm) + tmul6(&bm, &(plr + pll_b));
                let q = mulv6(&prl, &f0) + tmulv6(&bm, &mulv6(&pll, &f0));
                let d = self.qp.data();
                for r in 0..6 {
                    for c in 0..6 {
                        // Symmetrize: the two triangles come from different products.
                        d.p[r * 6 + c] = 0.5 * (p[(r, c)] + p[(c, r)]);
                    }
                    d.q[r] = q[r];
                }
                let pf = self.per_foot;
                for r in 0..pf {
                    let row = nalgebra::RowVector6::from_row_slice(&self.rows[r]);
                    let cb = row * bm;
                    let i = pf + r;
                    d.c[i * 6..i * 6 + 6].copy_from_slice(cb.as_slice());
                    d.l[i] = f64::NEG_INFINITY;
                    d.u[i] = -(row * f0)[0];
                }
                if let Some(fmin) = self.contact.min_normal_force {
                    let i = 2 * pf;
                    for c in 0..6 {
                        d.c[i * 6 + c] = bm[(2, c)];
                    }
                    d.l[i] = fmin - f0[2];
                    d.u[i] = f64::INFINITY;
                }
            }
        }
        Ok(())
    }

    /// Formulates and solves; the wrenches are then in [`FoQp::wrench`].
    pub fn solve(&mut self, inputs: &Inputs, targets: &Targets) -> Result<(), ControlError> {
        self.formulate(inputs, targets)?;
        self.qp.solve()?;
        match self.formulation {
            Formulation::Paper => self.wrench.copy_from_slice(self.qp.x()),
            Formulation::Structured => {
                let fr = Vector6::from_column_slice(self.qp.x());
                let (bm, f0) = self.left;
                let fl = bm * fr + f0;
                self.wrench.fixed_rows_mut::<6>(0).copy_from(&fr);
                self.wrench.fixed_rows_mut::<6>(6).copy_from(&fl);
            }
        }
        Ok(())
    }

    /// The last wrenches `[F_R; F_L]` (sole frames).
    pub fn wrench(&self) -> &SVector<f64, NF> {
        &self.wrench
    }

    /// The QP as solved.
    pub fn qp(&self) -> &QpStage {
        &self.qp
    }
}

/// `(B, f_0)` of the module docs.
fn left_map(
    inputs: &Inputs,
    targets: &Targets,
) -> Result<(Matrix6<f64>, Vector6<f64>), ControlError> {
    let xl: Matrix6<f64> = inputs.p_c.fixed_view::<6, 6>(0, 6).into_owned();
    let mut rhs = SMatrix::<f64, 6, 7>::zeros();
    rhs.fixed_view_mut::<6, 6>(0, 0)
        .copy_from(&(-inputs.p_c.fixed_view::<6, 6>(0, 0)));
    rhs.set_column(6, &targets.wrench);
    let sol = solve6(&xl, &rhs).ok_or(ControlError::Singular {
        stage: STAGE,
        what: "the left sole's block of P_c",
    })?;
    Ok((
        sol.fixed_view::<6, 6>(0, 0).into_owned(),
        sol.column(6).into_owned(),
    ))
}
