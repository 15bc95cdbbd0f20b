//! MO-pinv, (14): task-priority pseudo-inverses.
//!
//! 1. Momentum and feet, `J_1 = [A_B; J_feet]` (18 x nv, full row rank away from leg
//!    singularities): `qdd_1 = J_1^+ r_1` with `r_1 = [P_c F - C_B - G_B; a_feet - Jdot qd]`,
//!    the least-norm solution (this level is met exactly, so the momentum residual is ~0).
//! 2. Hands in the null space of level 1: `J_2 = J_m N_1` with `N_1 = I - J_1^+ J_1`,
//!    `qdd_2 = qdd_1 + J_2^T (J_2 J_2^T + lambda^2 I)^-1 (r_2 - J_m qdd_1)`, damped least squares
//!    (`lambda^2` ~1e-4: without damping this level diverges within about a second).
//!    `J_2^T` lies in the range of `N_1`, so level 1 is untouched.
//! 3. Self-motion in what is left: `qdd = qdd_2 + N_1 (I - J_2^# J_2) v` with `v` the posture
//!    PD of [`Targets::posture_acc`] on the joints (damping of the remaining DOF).
//!
//! # The paper's formulation (the reference)
//!
//! The formulas above with `J_1^+ = J_1^T (J_1 J_1^T + eps I)^-1` (`eps` tiny) and
//! `N_1 x = x - J_1^T G^-1 (J_1 x)`, `G = J_1 J_1^T + eps I` (18 x 18): any robot.
//!
//! # The structured formulation
//!
//! With the legs eliminated (module `legs`: every `qdd` that meets the feet's rows is
//! `qdd = phi_0 + Phi y`, `y = (qdd_B, qdd_R)`, `Phi y = (qdd_B, T_k qdd_B, qdd_R)`,
//! `phi_0 = (0, t_k, 0)`), `|qdd|^2 = y^T W y + 2 c^T y + const` with
//! `W = diag(W_B = I + sum_k T_k^T T_k, I)`, `c = (sum_k T_k^T t_k, 0)`, and the momentum rows
//! read `E y = e~` with `E = [A~ A_BR]`, `e~ = r_A - e_0`. Least norm in `qdd` is least
//! `W`-norm in `y`, and the null-space projector `N_1` is `Phi Q Phi^T` with
//! `Q = W^-1 - W^-1 E^T C^-1 E W^-1`, `C = E W^-1 E^T` (6 x 6). With `J~_m = J_m Phi` and
//! `v~ = Phi^T v`, all three levels collapse to 6 x 6 systems:
//!
//! ```text
//! w     = W^-1 (v~ - c)
//! y_a   = w + W^-1 E^T C^-1 (e~ - E w)                      (levels 1 and 3 before the hands)
//! D     = W^-1 J~_m^T,   F = E D
//! H     = J~_m D - F^T C^-1 F + lambda^2 I                   (= J_2 J_2^T + lambda^2 I)
//! delta = H^-1 (a_m - Jdot_m qd - J_m phi_0 - J~_m y_a)
//! y     = y_a + D delta - W^-1 E^T C^-1 F delta
//! ```
//!
//! Only `W_B`, `C` and `H` (6 x 6) are factored; the other joints enter through `A_BR` and
//! `J_mR` (6 x n_rest) only. Level 1 is solved exactly here (`eps = 0`).

use super::legs::Legs;
use super::lin6::{ata6, backward6, chol_solve6, cholesky6, forward6, mulv6, tmul6, tmulv6};
use super::{ControlError, Inputs, Targets, NF};
use crate::task::Layout;
use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, SVector, Vector6};

const STAGE: &str = "MO-pinv";

/// Damping of MO-pinv's levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoPinvGains {
    /// `eps` of level 1 in the paper's formulation (`G`'s entries are ~1 to ~40 for the
    /// paper's robot); the structured formulation solves level 1 exactly.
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

/// The buffers of the paper's formulation.
#[derive(Clone, Debug)]
struct Dense {
    j1: DMatrix<f64>,
    jm: DMatrix<f64>,
    j2: DMatrix<f64>,
    g: DMatrix<f64>,
    y: DMatrix<f64>,
    v: DVector<f64>,
    t1: DVector<f64>,
    t2: DVector<f64>,
}

/// The buffers of the structured formulation.
#[derive(Clone, Debug)]
struct Structured {
    layout: Layout,
    legs: Legs,
    v_rest: DVector<f64>,
    y_rest: DVector<f64>,
}

#[derive(Clone, Debug)]
enum Form {
    Dense(Box<Dense>),
    Structured(Box<Structured>),
}

/// The task-priority pseudo-inverse controller (module docs).
#[derive(Clone, Debug)]
pub struct MoPinv {
    /// The damping.
    pub gains: MoPinvGains,
    form: Form,
    qdd: DVector<f64>,
}

impl MoPinv {
    /// The controller for a robot with `nv` velocity coordinates: the structured formulation
    /// with the robot's `layout`, the paper's without.
    pub fn new(nv: usize, gains: MoPinvGains, layout: Option<&Layout>) -> Self {
        let form = match layout {
            None => Form::Dense(Box::new(Dense {
                j1: DMatrix::zeros(6 + NF, nv),
                jm: DMatrix::zeros(6, nv),
                j2: DMatrix::zeros(6, nv),
                g: DMatrix::zeros(6 + NF, 6 + NF),
                y: DMatrix::zeros(6 + NF, 6),
                v: DVector::zeros(nv),
                t1: DVector::zeros(6 + NF),
                t2: DVector::zeros(nv),
            })),
            Some(layout) => Form::Structured(Box::new(Structured {
                layout: layout.clone(),
                legs: Legs::new(layout),
                v_rest: DVector::zeros(layout.rest.len()),
                y_rest: DVector::zeros(layout.rest.len()),
            })),
        };
        MoPinv {
            gains,
            form,
            qdd: DVector::zeros(nv),
        }
    }

    /// Computes the accelerations for the wrenches `wrench`. Errors with
    /// [`ControlError::Singular`] when a factorization fails (a singular leg).
    pub fn solve(
        &mut self,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) -> Result<(), ControlError> {
        let gains = self.gains;
        match &mut self.form {
            Form::Dense(d) => d.solve(&gains, inputs, targets, wrench, &mut self.qdd),
            Form::Structured(s) => s.solve(&gains, inputs, targets, wrench, &mut self.qdd),
        }
    }

    /// The last accelerations.
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }
}

/// `sum_c a[:, c] b[:, c]^T` (6 x 6).
fn abt(a: &Matrix6xX<f64>, b: &Matrix6xX<f64>) -> Matrix6<f64> {
    let mut out = [[0.0f64; 6]; 6];
    for (ac, bc) in a
        .as_slice()
        .chunks_exact(6)
        .zip(b.as_slice().chunks_exact(6))
    {
        let (ac, bc): (&[f64; 6], &[f64; 6]) = (ac.try_into().unwrap(), bc.try_into().unwrap());
        for (col, &s) in out.iter_mut().zip(bc) {
            // The hands' rows on the other joints are half zeros (a hand's arm).
            if s == 0.0 {
                continue;
            }
            for i in 0..6 {
                col[i] += ac[i] * s;
            }
        }
    }
    Matrix6::from_data(nalgebra::ArrayStorage(out))
}

/// `a x` (6).
fn a_x(a: &Matrix6xX<f64>, x: &[f64]) -> Vector6<f64> {
    let mut out = Vector6::zeros();
    let a = a.as_slice();
    for (c, xc) in x.iter().enumerate() {
        for i in 0..6 {
            out[i] += a[6 * c + i] * xc;
        }
    }
    out
}

/// `out += a^T v`.
fn add_at_v(a: &Matrix6xX<f64>, v: &Vector6<f64>, out: &mut [f64]) {
    let a = a.as_slice();
    for (c, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for i in 0..6 {
            s += a[6 * c + i] * v[i];
        }
        *o += s;
    }
}

impl Structured {
    /// The module docs' structured formulas, with `W_B = L L^T` folded in: `Z_1 = L^-1 A~^T`,
    /// `Z_2 = L^-1 J~_mB^T`, so that `A~ W_B^-1 A~^T = Z_1^T Z_1`, `F = Z_1^T Z_2 + A_BR J_mR^T`,
    /// `J~_mB W_B^-1 J~_mB^T = Z_2^T Z_2`; and `C = L_C L_C^T`, `Z_3 = L_C^-1 F`.
    fn solve(
        &mut self,
        gains: &MoPinvGains,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let singular = |what| ControlError::Singular { stage: STAGE, what };
        let layout = &self.layout;
        let legs = &mut self.legs;
        legs.compute(STAGE, layout, inputs, targets)?;
        let (at, ar) = (&legs.a_tilde, &legs.a_rest);
        let (jb, jr) = (&legs.hands_base, &legs.hands_rest);

        let mut wb = Matrix6::identity();
        let mut c_b = Vector6::zeros();
        let mut vt_b = Vector6::zeros();
        for k in 0..2 {
            wb += ata6(&legs.t[k]);
            let mut vl = Vector6::zeros();
            for (j, &c) in layout.legs[k].iter().enumerate() {
                vl[j] = targets.posture_acc[c - 6];
            }
            c_b += tmulv6(&legs.t[k], &legs.tv[k]);
            vt_b += tmulv6(&legs.t[k], &vl);
        }
        for (i, &c) in layout.rest.iter().enumerate() {
            self.v_rest[i] = targets.posture_acc[c - 6];
        }
        let l = cholesky6(&wb).ok_or(singular("I + sum_k T_k^T T_k"))?;
        let z1 = forward6(&l, &at.transpose());
        let z2 = forward6(&l, &jb.transpose());
        let lc = cholesky6(&(ata6(&z1) + abt(ar, ar))).ok_or(singular("E W^-1 E^T"))?;

        // y_a = w + W^-1 E^T C^-1 (e~ - E w), w = W^-1 (v~ - c).
        let e_t = inputs.p_c * wrench - inputs.c_b - inputs.g_b - legs.e0;
        let w_b = chol_solve6(&l, &(vt_b - c_b));
        let ew = mulv6(at, &w_b) + a_x(ar, self.v_rest.as_slice());
        let lam = chol_solve6(&lc, &(e_t - ew));
        let ya_b = w_b + backward6(&l, &mulv6(&z1, &lam));
        self.y_rest.copy_from(&self.v_rest);
        add_at_v(ar, &lam, self.y_rest.as_mut_slice());

        // H = J~_m D - F^T C^-1 F + lambda^2 I.
        let f = tmul6(&z1, &z2) + abt(ar, jr);
        let z3 = forward6(&lc, &f);
        let mut h = ata6(&z2) + abt(jr, jr) - ata6(&z3);
        for i in 0..6 {
            h[(i, i)] += gains.lambda2_hands;
        }
        let lh = cholesky6(&h).ok_or(singular("J_2 J_2^T + lambda^2 I"))?;
        let r2 = legs.hands_rhs - mulv6(jb, &ya_b) - a_x(jr, self.y_rest.as_slice());
        let delta = chol_solve6(&lh, &r2);

        // y = y_a + D delta - W^-1 E^T C^-1 F delta.
        let mu = backward6(&lc, &mulv6(&z3, &delta));
        let y_b = ya_b + backward6(&l, &(mulv6(&z2, &delta) - mulv6(&z1, &mu)));
        add_at_v(jr, &delta, self.y_rest.as_mut_slice());
        add_at_v(ar, &(-mu), self.y_rest.as_mut_slice());
        legs.expand(layout, &y_b, self.y_rest.as_slice(), qdd);
        Ok(())
    }
}

/// In-place Cholesky `M = L L^T` of a square matrix (lower triangle). False if `M` is not
/// positive definite.
fn cholesky_in_place(m: &mut DMatrix<f64>) -> bool {
    let n = m.nrows();
    for k in 0..n {
        let mut d = m[(k, k)];
        for p in 0..k {
            d -= m[(k, p)] * m[(k, p)];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        m[(k, k)] = d;
        for i in k + 1..n {
            let mut s = m[(i, k)];
            for p in 0..k {
                s -= m[(i, p)] * m[(k, p)];
            }
            m[(i, k)] = s / d;
        }
    }
    true
}

/// Solves `L L^T x = b` in place.
fn cholesky_solve(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for p in 0..i {
            s -= l[(i, p)] * b[p];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for p in i + 1..n {
            s -= l[(p, i)] * b[p];
        }
        b[i] = s / l[(i, i)];
    }
}

impl Dense {
    fn solve(
        &mut self,
        gains: &MoPinvGains,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), ControlError> {
        let singular = |what| ControlError::Singular { stage: STAGE, what };
        let nv = inputs.nv();
        let n1 = 6 + NF;
        for c in 0..nv {
            for r in 0..6 {
                self.j1[(r, c)] = inputs.a_b[(r, c)];
                self.j1[(6 + r, c)] = inputs.j_feet[0][(r, c)];
                self.j1[(12 + r, c)] = inputs.j_feet[1][(r, c)];
            }
            for h in 0..2 {
                for r in 0..3 {
                    self.jm[(3 * h + r, c)] = inputs.j_hands[h][(r, c)];
                }
            }
        }
        // G = J_1 J_1^T + eps I.
        for i in 0..n1 {
            for j in 0..=i {
                let mut s = 0.0;
                for c in 0..nv {
                    s += self.j1[(i, c)] * self.j1[(j, c)];
                }
                self.g[(i, j)] = s;
                self.g[(j, i)] = s;
            }
            self.g[(i, i)] += gains.eps_momentum;
        }
        if !cholesky_in_place(&mut self.g) {
            return Err(singular("J_1 J_1^T + eps I"));
        }
        // qdd_1 = J_1^T G^-1 r_1.
        let pf = inputs.p_c * wrench - inputs.c_b - inputs.g_b;
        for r in 0..6 {
            self.t1[r] = pf[r];
            for k in 0..2 {
                self.t1[6 + 6 * k + r] = targets.feet_acc[k][r] - inputs.jdot_feet[k][r];
            }
        }
        cholesky_solve(&self.g, self.t1.as_mut_slice());
        self.j1.tr_mul_to(&self.t1, qdd);
        // J_2 = J_m - (G^-1 J_1 J_m^T)^T J_1.
        for t in 0..6 {
            for i in 0..n1 {
                let mut s = 0.0;
                for c in 0..nv {
                    s += self.j1[(i, c)] * self.jm[(t, c)];
                }
                self.y[(i, t)] = s;
            }
            let mut col = self.y.column_mut(t);
            cholesky_solve(&self.g, col.as_mut_slice());
        }
        for c in 0..nv {
            for t in 0..6 {
                let mut s = self.jm[(t, c)];
                for i in 0..n1 {
                    s -= self.y[(i, t)] * self.j1[(i, c)];
                }
                self.j2[(t, c)] = s;
            }
        }
        let mut h = Matrix6::zeros();
        for i in 0..6 {
            for j in 0..6 {
                let mut s = 0.0;
                for c in 0..nv {
                    s += self.j2[(i, c)] * self.j2[(j, c)];
                }
                h[(i, j)] = s;
            }
            h[(i, i)] += gains.lambda2_hands;
        }
        let h = h.cholesky().ok_or(singular("J_2 J_2^T + lambda^2 I"))?;
        let mut r2 = Vector6::zeros();
        for t in 0..6 {
            let mut s = targets.hands_acc[t] - inputs.jdot_hands[t];
            for c in 0..nv {
                s -= self.jm[(t, c)] * qdd[c];
            }
            r2[t] = s;
        }
        let mu = h.solve(&r2);
        // Level 3: v_1 = N_1 v, v_2 = v_1 - J_2^T H^-1 J_2 v_1.
        self.v.fill(0.0);
        for c in 6..nv {
            self.v[c] = targets.posture_acc[c - 6];
        }
        self.j1.mul_to(&self.v, &mut self.t1);
        cholesky_solve(&self.g, self.t1.as_mut_slice());
        self.j1.tr_mul_to(&self.t1, &mut self.t2);
        for c in 0..nv {
            self.v[c] -= self.t2[c];
        }
        let mut j2v = Vector6::zeros();
        for t in 0..6 {
            let mut s = 0.0;
            for c in 0..nv {
                s += self.j2[(t, c)] * self.v[c];
            }
            j2v[t] = s;
        }
        let nu = h.solve(&j2v);
        let delta = mu - nu;
        for c in 0..nv {
            let mut s = 0.0;
            for t in 0..6 {
                s += self.j2[(t, c)] * delta[t];
            }
            qdd[c] += s + self.v[c];
        }
        Ok(())
    }
}
