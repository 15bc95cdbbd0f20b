//! MO-pinv, (14): task-priority pseudo-inverses.
//!
//! 1. Momentum and feet, `J_1 = [A_B; J_feet]` (18 x 26, full row rank away from leg
//!    singularities): `qdd_1 = J_1^+ r_1` with `r_1 = [P_c F - C_B - G_B; a_feet - Jdot qd]`,
//!    `J_1^+ = J_1^T (J_1 J_1^T + eps I)^-1` (`eps` tiny: this level is met exactly, so the
//!    momentum residual is ~0).
//! 2. Hands in the null space of level 1: `J_2 = J_m N_1` with `N_1 = I - J_1^+ J_1`,
//!    `qdd_2 = qdd_1 + J_2^T (J_2 J_2^T + lambda^2 I)^-1 (r_2 - J_m qdd_1)`, damped least squares
//!    (`lambda^2` ~1e-4: without damping this level diverges within about a second,
//!    balance.md sec. 4). `J_2^T` lies in the range of `N_1`, so level 1 is untouched.
//! 3. Self-motion in what is left: `qdd = qdd_2 + N_1 (I - J_2^# J_2) v` with `v` the posture
//!    PD of [`Targets::posture_acc`] on the joints (damping of the remaining 2 DOF).
//!
//! `N_1` is never formed: every product with it is `x - J_1^T G^-1 (J_1 x)`, `G = J_1 J_1^T`.

use super::{ControlError, Inputs, Targets, NF, NH, NV};
use nalgebra::{SMatrix, SVector};

/// Damping of MO-pinv's levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoPinvGains {
    /// `eps` of level 1 (relative to nothing: `G`'s entries are ~1 to ~40).
    pub eps_momentum: f64,
    /// `lambda^2` of the hands' level.
    pub lambda2_hands: f64,
}

impl Default for MoPinvGains {
    fn default() -> Self {
        MoPinvGains {
            eps_momentum: 1e-12,
            lambda2_hands: 1e-4,
        }
    }
}

const N1: usize = 6 + NF;

/// The task-priority pseudo-inverse controller (module docs).
#[derive(Clone, Debug)]
pub struct MoPinv {
    pub gains: MoPinvGains,
    j1: SMatrix<f64, N1, NV>,
    j2: SMatrix<f64, NH, NV>,
    qdd: SVector<f64, NV>,
}

impl MoPinv {
    pub fn new(gains: MoPinvGains) -> Self {
        MoPinv {
            gains,
            j1: SMatrix::zeros(),
            j2: SMatrix::zeros(),
            qdd: SVector::zeros(),
        }
    }

    /// Computes the accelerations for the wrenches `wrench`. Errors never (a failed
    /// factorization, which needs a singular leg, gives zero accelerations for that level).
    pub fn solve(
        &mut self,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) -> Result<(), ControlError> {
        // Level 1.
        self.j1.fixed_rows_mut::<6>(0).copy_from(&inputs.a_b);
        self.j1.fixed_rows_mut::<NF>(6).copy_from(&inputs.j_feet);
        let mut r1 = SVector::<f64, N1>::zeros();
        r1.fixed_rows_mut::<6>(0)
            .copy_from(&(inputs.p_c * wrench - inputs.c_b - inputs.g_b));
        r1.fixed_rows_mut::<NF>(6)
            .copy_from(&(targets.feet_acc - inputs.jdot_feet));
        let mut g: SMatrix<f64, N1, N1> = self.j1 * self.j1.transpose();
        for i in 0..N1 {
            g[(i, i)] += self.gains.eps_momentum;
        }
        let Some(g) = g.cholesky() else {
            self.qdd.fill(0.0);
            return Ok(());
        };
        let qdd1: SVector<f64, NV> = self.j1.transpose() * g.solve(&r1);

        // Level 2: J_2 = J_m - (G^-1 J_1 J_m^T)^T J_1.
        let x: SMatrix<f64, N1, NH> = self.j1 * inputs.j_hands.transpose();
        let y = g.solve(&x);
        self.j2 = inputs.j_hands - y.transpose() * self.j1;
        let mut h: SMatrix<f64, NH, NH> = self.j2 * self.j2.transpose();
        for i in 0..NH {
            h[(i, i)] += self.gains.lambda2_hands;
        }
        let Some(h) = h.cholesky() else {
            self.qdd = qdd1;
            return Ok(());
        };
        let r2 = targets.hands_acc - inputs.jdot_hands - inputs.j_hands * qdd1;
        let qdd2 = qdd1 + self.j2.transpose() * h.solve(&r2);

        // Level 3: v projected on the null space of both levels.
        let mut v = SVector::<f64, NV>::zeros();
        v.fixed_rows_mut::<{ NV - 6 }>(6)
            .copy_from(&targets.posture_acc);
        let v1 = v - self.j1.transpose() * g.solve(&(self.j1 * v));
        let v2 = v1 - self.j2.transpose() * h.solve(&(self.j2 * v1));
        self.qdd = qdd2 + v2;
        Ok(())
    }

    /// The last accelerations.
    pub fn qdd(&self) -> &SVector<f64, NV> {
        &self.qdd
    }
}
