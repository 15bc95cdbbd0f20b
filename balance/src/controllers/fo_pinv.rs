//! FO-pinv, the "DCM pseudo-inverse": the weighted least-norm wrenches that produce the
//! desired net wrench exactly,
//!
//! ```text
//! F = W^-1 P_c^T (P_c W^-1 P_c^T)^-1 F_B^ref
//! ```
//!
//! with a block-diagonal `W^-1 = diag(alpha_k I_3, alpha_k l^2 I_3)` per foot: `alpha_k` is the
//! load share of foot `k` from the desired CMP projected on the segment between the two sole
//! centres (the foot nearer the CMP carries more; [`Targets::load_share`]), and `l` (the sole's
//! half width) makes the moments cost like forces at a lever of `l`, so that the load moves by
//! the normal forces rather than by moments at the soles. It ignores friction: the experiment
//! reports how far it violates the pyramid.

use super::{ControlError, Inputs, Targets, NF};
use nalgebra::{Matrix6, SMatrix, SVector, Vector6};

/// The DCM-weighted pseudo-inverse (module docs).
#[derive(Clone, Debug)]
pub struct FoPinv {
    lever2: f64,
    /// Smallest load share (keeps `W` finite).
    pub min_share: f64,
    winv: SVector<f64, NF>,
    wrench: SVector<f64, NF>,
}

impl FoPinv {
    /// `lever` is `l` of the module docs (the sole half width is a good choice).
    pub fn new(lever: f64) -> Self {
        FoPinv {
            lever2: lever * lever,
            min_share: 1e-3,
            winv: SVector::zeros(),
            wrench: SVector::zeros(),
        }
    }

    /// Computes the wrenches for this step. `P_c W^-1 P_c^T` is positive definite because
    /// each foot's block of `P_c` is an invertible adjoint, so the factorization fails only
    /// on a degenerate state (non-finite inputs).
    pub fn solve(&mut self, inputs: &Inputs, targets: &Targets) -> Result<(), ControlError> {
        for k in 0..2 {
            let a = targets.load_share[k].clamp(self.min_share, 1.0);
            for i in 0..3 {
                self.winv[6 * k + i] = a;
                self.winv[6 * k + 3 + i] = a * self.lever2;
            }
        }
        // P_c W^-1 (6 x 12), then the 6 x 6 normal matrix.
        let mut pw: SMatrix<f64, 6, NF> = inputs.p_c;
        for c in 0..NF {
            let s = self.winv[c];
            pw.column_mut(c).scale_mut(s);
        }
        let m: Matrix6<f64> = pw * inputs.p_c.transpose();
        let lambda: Vector6<f64> = m
            .cholesky()
            .ok_or(ControlError::Singular {
                stage: "FO-pinv",
                what: "P_c W^-1 P_c^T",
            })?
            .solve(&targets.wrench);
        self.wrench = pw.transpose() * lambda;
        Ok(())
    }

    /// The last wrenches `[F_R; F_L]` (sole frames).
    pub fn wrench(&self) -> &SVector<f64, NF> {
        &self.wrench
    }
}
