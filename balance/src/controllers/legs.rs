//! Elimination of the feet's rows through the legs' 6 x 6 blocks (the structured
//! formulations; [`crate::task::Layout`]).
//!
//! Foot `k`'s rows `J_k qdd = r_k` (`r_k = a_k - Jdot_k qd`) touch only the base columns
//! (`J_kB`) and its leg's six (`J_kL`, square and invertible away from a singular leg), so
//!
//! ```text
//! qdd_leg,k = t_k + T_k qdd_B,    T_k = -J_kL^-1 J_kB,   t_k = J_kL^-1 r_k.
//! ```
//!
//! The base rows `A_B qdd` then read `A~ qdd_B + A_BR qdd_R + e_0` with
//! `A~ = A_BB + sum_k A_BLk T_k` and `e_0 = sum_k A_BLk t_k` (`R` = the other joints), and
//! `|qdd_joints|^2 = sum_k |t_k + T_k qdd_B|^2 + |qdd_R|^2`.

use super::lin6::{mul6, mulv6, solve6};
use super::{ControlError, Inputs, Targets};
use crate::task::Layout;
use nalgebra::{DVector, Matrix6, Matrix6xX, SMatrix, Vector6};

/// Columns `cols` of a 6-row matrix as a 6 x 6 block.
#[inline]
pub(crate) fn gather6(m: &Matrix6xX<f64>, cols: &[usize; 6]) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    let (src, dst) = (m.as_slice(), out.as_mut_slice());
    for (j, &c) in cols.iter().enumerate() {
        dst[6 * j..6 * j + 6].copy_from_slice(&src[6 * c..6 * c + 6]);
    }
    out
}

/// The base columns of a 6-row matrix.
#[inline]
pub(crate) fn base6(m: &Matrix6xX<f64>) -> Matrix6<f64> {
    Matrix6::from_column_slice(&m.as_slice()[..36])
}

/// The legs eliminated at one state (module docs).
#[derive(Clone, Debug)]
pub(crate) struct Legs {
    /// `T_k`.
    pub t: [Matrix6<f64>; 2],
    /// `t_k`.
    pub tv: [Vector6<f64>; 2],
    /// `A_BLk`.
    pub a_leg: [Matrix6<f64>; 2],
    /// `A~`.
    pub a_tilde: Matrix6<f64>,
    /// `e_0`.
    pub e0: Vector6<f64>,
    /// `A_BR` (6 x n_rest): the base rows on the other joints.
    pub a_rest: Matrix6xX<f64>,
    /// The hands' rows on the base after elimination, `J_mB + sum_k J_mLk T_k`.
    pub hands_base: Matrix6<f64>,
    /// The hands' rows on the other joints, `J_mR` (6 x n_rest).
    pub hands_rest: Matrix6xX<f64>,
    /// The hands' targets less the leg offsets, `a_m - Jdot_m qd - sum_k J_mLk t_k`.
    pub hands_rhs: Vector6<f64>,
}

impl Legs {
    pub fn new(layout: &Layout) -> Self {
        let nr = layout.rest.len();
        Legs {
            t: [Matrix6::zeros(); 2],
            tv: [Vector6::zeros(); 2],
            a_leg: [Matrix6::zeros(); 2],
            a_tilde: Matrix6::zeros(),
            e0: Vector6::zeros(),
            a_rest: Matrix6xX::zeros(nr),
            hands_base: Matrix6::zeros(),
            hands_rest: Matrix6xX::zeros(nr),
            hands_rhs: Vector6::zeros(),
        }
    }

    /// Eliminates the legs at the state of `inputs` for the feet's targets.
    pub fn compute(
        &mut self,
        stage: &'static str,
        layout: &Layout,
        inputs: &Inputs,
        targets: &Targets,
    ) -> Result<(), ControlError> {
        self.a_tilde = base6(&inputs.a_b);
        self.e0 = Vector6::zeros();
        for k in 0..2 {
            let j = &inputs.j_feet[k];
            let mut rhs = SMatrix::<f64, 6, 7>::zeros();
            let js = j.as_slice();
            {
                let r = rhs.as_mut_slice();
                for i in 0..36 {
                    r[i] = -js[i];
                }
                let acc = targets.feet_acc[k] - inputs.jdot_feet[k];
                r[36..42].copy_from_slice(acc.as_slice());
            }
            let sol = solve6(&gather6(j, &layout.legs[k]), &rhs).ok_or(ControlError::Singular {
                stage,
                what: "a leg's 6 x 6 Jacobian block",
            })?;
            self.t[k] = Matrix6::from_column_slice(&sol.as_slice()[..36]);
            self.tv[k] = Vector6::from_column_slice(&sol.as_slice()[36..42]);
            self.a_leg[k] = gather6(&inputs.a_b, &layout.legs[k]);
            self.a_tilde += mul6(&self.a_leg[k], &self.t[k]);
            self.e0 += mulv6(&self.a_leg[k], &self.tv[k]);
        }
        let (ab, ar) = (inputs.a_b.as_slice(), self.a_rest.as_mut_slice());
        let (h0, h1) = (inputs.j_hands[0].as_slice(), inputs.j_hands[1].as_slice());
        let hr = self.hands_rest.as_mut_slice();
        for (i, &c) in layout.rest.iter().enumerate() {
            ar[6 * i..6 * i + 6].copy_from_slice(&ab[6 * c..6 * c + 6]);
            hr[6 * i..6 * i + 3].copy_from_slice(&h0[3 * c..3 * c + 3]);
            hr[6 * i + 3..6 * i + 6].copy_from_slice(&h1[3 * c..3 * c + 3]);
        }
        {
            let hb = self.hands_base.as_mut_slice();
            for c in 0..6 {
                hb[6 * c..6 * c + 3].copy_from_slice(&h0[3 * c..3 * c + 3]);
                hb[6 * c + 3..6 * c + 6].copy_from_slice(&h1[3 * c..3 * c + 3]);
            }
        }
        self.hands_rhs = targets.hands_acc - inputs.jdot_hands;
        if layout.hands_on_legs {
            for k in 0..2 {
                let mut jm_leg = Matrix6::zeros();
                let s = jm_leg.as_mut_slice();
                for (j, &c) in layout.legs[k].iter().enumerate() {
                    s[6 * j..6 * j + 3].copy_from_slice(&h0[3 * c..3 * c + 3]);
                    s[6 * j + 3..6 * j + 6].copy_from_slice(&h1[3 * c..3 * c + 3]);
                }
                self.hands_base += mul6(&jm_leg, &self.t[k]);
                self.hands_rhs -= mulv6(&jm_leg, &self.tv[k]);
            }
        }
        Ok(())
    }

    /// The whole `qdd` from the base and rest accelerations.
    pub fn expand(
        &self,
        layout: &Layout,
        base: &Vector6<f64>,
        rest: &[f64],
        qdd: &mut DVector<f64>,
    ) {
        for i in 0..6 {
            qdd[i] = base[i];
        }
        for k in 0..2 {
            let leg = self.tv[k] + mulv6(&self.t[k], base);
            for (j, &c) in layout.legs[k].iter().enumerate() {
                qdd[c] = leg[j];
            }
        }
        for (i, &c) in layout.rest.iter().enumerate() {
            qdd[c] = rest[i];
        }
    }
}
