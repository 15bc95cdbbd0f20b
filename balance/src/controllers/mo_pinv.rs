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
//!
//! # The structured path
//!
//! With the model's [`ChainLayout`] in [`Inputs::layout`] (the experiment sets it) the same
//! formulas are evaluated in product form on the blocks that are not zero (a foot's rows touch
//! the base and its leg, a hand's the base and its arm):
//!
//! - `G = J_1 J_1^T + eps I` (18 x 18) block by block, Cholesky `G = L L^T`;
//! - one solve with 8 right-hand sides: `Y = G^-1 X` with `X = J_1 J_m^T` (18 x 6),
//!   `lambda_1 = G^-1 r_1`, `w = G^-1 J_1 v`;
//! - `H = J_2 J_2^T + lambda^2 I = J_m J_m^T - Y^T (X + eps Y) + lambda^2 I` (6 x 6; exact:
//!   `J_2 = J_m - Y^T J_1` and `J_1 J_1^T Y = X - eps Y`);
//! - `J_m qdd_1 = X^T lambda_1`, `J_2 v_1 = J_m v - X^T w - eps Y^T w` (`J_1 v_1 = eps w`),
//!   `mu = H^-1 (r_2 - J_m qdd_1)`, `nu = H^-1 J_2 v_1`, `delta = mu - nu`;
//! - `qdd = qdd_1 + J_2^T mu + v_1 - J_2^T nu = v + J_1^T (lambda_1 - w - Y delta) + J_m^T delta`.
//!
//! Neither `J_2` nor any 26 x 26 matrix is formed. Without a layout the dense products are used.

use super::{ChainLayout, ControlError, Inputs, Targets, NF, NH, NV};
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
        match inputs.layout {
            Some(layout) => self.solve_structured(&layout, inputs, targets, wrench),
            None => self.solve_dense(inputs, targets, wrench),
        }
        Ok(())
    }

    /// The module docs' formulas with dense products (any column structure).
    fn solve_dense(&mut self, inputs: &Inputs, targets: &Targets, wrench: &SVector<f64, NF>) {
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
            return;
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
            return;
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
    }

    /// The same on the blocks of `layout` (module docs, "the structured path").
    fn solve_structured(
        &mut self,
        layout: &ChainLayout,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) {
        const LEG: usize = ChainLayout::LEG;
        const ARM: usize = ChainLayout::ARM;
        let eps = self.gains.eps_momentum;
        let [l0, l1] = layout.legs;
        let legs = [l0, l1];
        let arms = layout.arms;
        // Columns of J_1 = [A_B; J_feet] (rows: A 0..6, foot k 6 + 6k..12 + 6k).
        let a = inputs.a_b.as_slice();
        let f = inputs.j_feet.as_slice();
        let m = inputs.j_hands.as_slice();
        let mut j1 = [[0.0f64; N1]; NV];
        for c in 0..NV {
            j1[c][..6].copy_from_slice(&a[6 * c..6 * c + 6]);
            j1[c][6..].copy_from_slice(&f[NF * c..NF * c + NF]);
        }
        let hand = |c: usize| -> &[f64] { &m[NH * c..NH * c + NH] };

        // G (by columns: g[j][i]) = sum over the nonzero columns; the whole square (constant
        // loop lengths vectorize better than the triangle; the Cholesky reads i >= j).
        let mut g = [[0.0f64; N1]; N1];
        for j in 0..N1 {
            let col = &mut g[j];
            // Base columns: every row.
            for c in 0..6 {
                let s = j1[c][j];
                for i in 0..N1 {
                    col[i] += j1[c][i] * s;
                }
            }
            // Leg k's columns: rows A and foot k; arm columns: rows A.
            for k in 0..2 {
                let r = 6 + 6 * k;
                if j < 6 || (r..r + 6).contains(&j) {
                    for c in legs[k]..legs[k] + LEG {
                        let s = j1[c][j];
                        for i in 0..6 {
                            col[i] += j1[c][i] * s;
                        }
                        for i in r..r + 6 {
                            col[i] += j1[c][i] * s;
                        }
                    }
                }
                if j < 6 {
                    for c in arms[k]..arms[k] + ARM {
                        let s = j1[c][j];
                        for i in 0..6 {
                            col[i] += j1[c][i] * s;
                        }
                    }
                }
            }
            col[j] += eps;
        }
        if !cholesky_lower(&mut g) {
            self.qdd.fill(0.0);
            return;
        }

        // Right-hand sides, row-major: X = J_1 J_m^T (0..6), r_1 (6), u = J_1 v (7).
        let mut v = [0.0f64; NV];
        v[6..].copy_from_slice(targets.posture_acc.as_slice());
        let mut rhs = [[0.0f64; 8]; N1];
        for i in 0..N1 {
            let row = &mut rhs[i];
            for c in 0..6 {
                let s = j1[c][i];
                let h = hand(c);
                for t in 0..NH {
                    row[t] += s * h[t];
                }
            }
            if i < 6 {
                for k in 0..2 {
                    for c in arms[k]..arms[k] + ARM {
                        let s = j1[c][i];
                        let h = hand(c);
                        for t in 3 * k..3 * k + 3 {
                            row[t] += s * h[t];
                        }
                    }
                }
            }
        }
        let pf: SVector<f64, 6> = inputs.p_c * wrench;
        for i in 0..6 {
            rhs[i][6] = pf[i] - inputs.c_b[i] - inputs.g_b[i];
            let mut u = 0.0;
            for c in 6..NV {
                u += j1[c][i] * v[c];
            }
            rhs[i][7] = u;
        }
        for k in 0..2 {
            for r in 0..6 {
                let i = 6 + 6 * k + r;
                rhs[i][6] = targets.feet_acc[6 * k + r] - inputs.jdot_feet[6 * k + r];
                let mut u = 0.0;
                for c in legs[k]..legs[k] + LEG {
                    u += j1[c][i] * v[c];
                }
                rhs[i][7] = u;
            }
        }
        let mut x = [[0.0f64; NH]; N1];
        for i in 0..N1 {
            x[i].copy_from_slice(&rhs[i][..NH]);
        }
        cholesky_solve(&g, &mut rhs);

        // H = J_m J_m^T - Y^T (X + eps Y) + lambda^2 I.
        let mut hh = [[0.0f64; NH]; NH];
        for c in (0..6)
            .chain(arms[0]..arms[0] + ARM)
            .chain(arms[1]..arms[1] + ARM)
        {
            let hc = hand(c);
            for q in 0..NH {
                for p in 0..NH {
                    hh[q][p] += hc[p] * hc[q];
                }
            }
        }
        for i in 0..N1 {
            let y = &rhs[i];
            let mut xe = [0.0f64; NH];
            for t in 0..NH {
                xe[t] = x[i][t] + eps * y[t];
            }
            for q in 0..NH {
                for p in 0..NH {
                    hh[q][p] -= y[p] * xe[q];
                }
            }
        }
        let mut h = SMatrix::<f64, NH, NH>::zeros();
        for q in 0..NH {
            for p in 0..NH {
                h[(p, q)] = hh[q][p];
            }
            h[(q, q)] += self.gains.lambda2_hands;
        }
        let Some(h) = h.cholesky() else {
            // Level 1 only: qdd_1 = J_1^T lambda_1.
            let mut s = [0.0f64; N1];
            for i in 0..N1 {
                s[i] = rhs[i][6];
            }
            self.qdd = SVector::from(j1_transpose_mul(&j1, layout, &s));
            return;
        };

        // r_2 - J_m qdd_1 and J_2 v_1.
        let mut r2 = SVector::<f64, NH>::zeros();
        let mut j2v1 = SVector::<f64, NH>::zeros();
        for t in 0..NH {
            r2[t] = targets.hands_acc[t] - inputs.jdot_hands[t];
        }
        for k in 0..2 {
            for c in arms[k]..arms[k] + ARM {
                let hc = hand(c);
                for t in 3 * k..3 * k + 3 {
                    j2v1[t] += hc[t] * v[c];
                }
            }
        }
        for i in 0..N1 {
            let (l1, w) = (rhs[i][6], rhs[i][7]);
            for t in 0..NH {
                r2[t] -= x[i][t] * l1;
                j2v1[t] -= (x[i][t] + eps * rhs[i][t]) * w;
            }
        }
        let delta = h.solve(&r2) - h.solve(&j2v1);

        // qdd = v + J_1^T (lambda_1 - w - Y delta) + J_m^T delta.
        let mut s = [0.0f64; N1];
        for i in 0..N1 {
            let mut yd = 0.0;
            for t in 0..NH {
                yd += rhs[i][t] * delta[t];
            }
            s[i] = rhs[i][6] - rhs[i][7] - yd;
        }
        let mut qdd = j1_transpose_mul(&j1, layout, &s);
        for c in 6..NV {
            qdd[c] += v[c];
        }
        for c in (0..6)
            .chain(arms[0]..arms[0] + ARM)
            .chain(arms[1]..arms[1] + ARM)
        {
            let hc = hand(c);
            let mut d = 0.0;
            for t in 0..NH {
                d += hc[t] * delta[t];
            }
            qdd[c] += d;
        }
        self.qdd = SVector::from(qdd);
    }

    /// The last accelerations.
    pub fn qdd(&self) -> &SVector<f64, NV> {
        &self.qdd
    }
}

/// `J_1^T s` on the blocks of `layout` (`j1` by columns).
fn j1_transpose_mul(j1: &[[f64; N1]; NV], layout: &ChainLayout, s: &[f64; N1]) -> [f64; NV] {
    let mut out = [0.0f64; NV];
    for c in 0..NV {
        let col = &j1[c];
        let mut d = 0.0;
        for i in 0..6 {
            d += col[i] * s[i];
        }
        out[c] = d;
    }
    for c in 0..6 {
        let col = &j1[c];
        let mut d = out[c];
        for i in 6..N1 {
            d += col[i] * s[i];
        }
        out[c] = d;
    }
    for k in 0..2 {
        let r = 6 + 6 * k;
        for c in layout.legs[k]..layout.legs[k] + ChainLayout::LEG {
            let col = &j1[c];
            let mut d = out[c];
            for i in r..r + 6 {
                d += col[i] * s[i];
            }
            out[c] = d;
        }
    }
    out
}

/// In-place Cholesky `G = L L^T` of the lower triangle of `g` (by columns: `g[j][i]`,
/// `i >= j`). False if `G` is not positive definite.
fn cholesky_lower<const N: usize>(g: &mut [[f64; N]; N]) -> bool {
    for k in 0..N {
        let d = g[k][k];
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        g[k][k] = d;
        let inv = 1.0 / d;
        for i in k + 1..N {
            g[k][i] *= inv;
        }
        let (done, rest) = g.split_at_mut(k + 1);
        let lk = &done[k];
        for (jj, col) in rest.iter_mut().enumerate() {
            let j = k + 1 + jj;
            let s = lk[j];
            for i in j..N {
                col[i] -= lk[i] * s;
            }
        }
    }
    true
}

/// Solves `L L^T X = B` in place for the `R` right-hand sides of `b` (row-major: `b[i][r]`).
fn cholesky_solve<const N: usize, const R: usize>(l: &[[f64; N]; N], b: &mut [[f64; R]; N]) {
    for k in 0..N {
        let inv = 1.0 / l[k][k];
        for r in 0..R {
            b[k][r] *= inv;
        }
        let bk = b[k];
        for i in k + 1..N {
            let s = l[k][i];
            for r in 0..R {
                b[i][r] -= s * bk[r];
            }
        }
    }
    for k in (0..N).rev() {
        let mut bk = b[k];
        for i in k + 1..N {
            let s = l[k][i];
            for r in 0..R {
                bk[r] -= s * b[i][r];
            }
        }
        let inv = 1.0 / l[k][k];
        for r in 0..R {
            bk[r] *= inv;
        }
        b[k] = bk;
    }
}
