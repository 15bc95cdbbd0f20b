//! The five controllers of Table 3 (balance.md sec. 5), each in its own file:
//!
//! | type | what | problem |
//! |---|---|---|
//! | [`FoQp`] | force optimization, QP (16) | `FixedSolver<12, 6, MI>` (MI = 8 pyramid, 32 cone) |
//! | [`FoPinv`] | force optimization, DCM-weighted pseudo-inverse | 6 x 6 Cholesky |
//! | [`MoQp`] | motion optimization, QP (17) | `FixedSolver<26, 18, 0>` |
//! | [`MoPinv`] | motion optimization, task-priority pseudo-inverses (14) | 18 x 18 and 6 x 6 Cholesky |
//! | [`NonSequential`] | one QP over (F, qdd) | `FixedSolver<38, 24, MI>` |
//!
//! All of them read the same [`Inputs`] (fixed-size copies of the dynamics, filled once per
//! step by [`Inputs::fill`]) and [`Targets`] (the references of [`crate::reference`]), own
//! every buffer they need, and write their problem in place: a control step allocates nothing.
//!
//! They are sized for the paper's robot: 2 feet (12 contact-wrench components), 2 hand points
//! (6 rows), `NV = 26` velocity coordinates (6 base + 20 joints).
//!
//! # Weights ([`Weights`])
//!
//! - `c_c = 1/2 F^T J_c W_c J_c^T F` with `W_c = w_c I_20` on the joint torques `J_c^T F`
//!   caused by the wrenches (`J_c` = the joint columns of the sole Jacobians).
//! - `c_CoP = 1/2 sum_k |e_k|^2 w_p`, `e_k = [m_y + p_x^des f_z, m_x - p_y^des f_z] / f_nom,k`:
//!   the paper's `e_P = P_P m - r_P^des` with the moment-to-CoP map `P_P` linearized at a
//!   nominal normal force `f_nom,k`, so that it reads in metres; `p^des` = the sole centre.
//!   `f_nom,k = max(alpha_k, alpha_min) m g` is foot `k`'s expected load from the CMP load
//!   share ([`Targets::load_share`]): a half-weight nominal for both feet would let the nearly
//!   unloaded foot's CoP leave its sole (the CoP is its moment over *its own* normal force).
//! - `1/2 |A_B qdd + C_B + G_B - P_c F|^2` with `W_SD = w_sd I_6`.
//! - `1/2 thd_dd^T W_theta thd_dd` with `W_theta = w_theta I_20`.
//! - qp-dual needs `P` positive definite. In FO-QP `P = J_c W_c J_c^T + CoP term` is positive
//!   definite whenever both legs are non-singular; `regularization * I` (default 1e-9) is added
//!   to the wrench block so that it stays so at a singular leg. The acceleration block
//!   `A_B^T W_SD A_B + diag(0, W_theta)` is positive definite because the base block of `A_B`
//!   (the composite inertia) is.
//!
//! [`Weights::default`] uses `W_theta = 1e-4 I` (the paper's `I` makes MO-QP stop ~10 mm short
//! of the CoM target on a 6 kg robot, balance.md sec. 4); [`Weights::paper`] is as printed.

mod fo_pinv;
mod fo_qp;
mod mo_pinv;
mod mo_qp;
mod nonseq;

pub use fo_pinv::FoPinv;
pub use fo_qp::FoQp;
pub use mo_pinv::{MoPinv, MoPinvGains};
pub use mo_qp::MoQp;
pub use nonseq::NonSequential;

use crate::dynamics::Data;
use crate::model::{FrameId, Model};
use core::fmt;
use nalgebra::{DVector, SMatrix, SVector, Vector6};
use qp_dual::{FixedProblem, SolveError};

/// Velocity coordinates of the paper's robot.
pub const NV: usize = 26;
/// Joints.
pub const NJ: usize = 20;
/// Contact-wrench components (2 feet x 6).
pub const NF: usize = 12;
/// Hand rows (2 hands x 3).
pub const NH: usize = 6;

/// The dynamics one control step needs, as fixed-size copies (see [`crate::dynamics`] for the
/// conventions).
#[derive(Clone, Debug)]
pub struct Inputs {
    /// `A_B` (6 x 26).
    pub a_b: SMatrix<f64, 6, NV>,
    /// `C_B`.
    pub c_b: Vector6<f64>,
    /// `G_B`.
    pub g_b: Vector6<f64>,
    /// `P_c` (6 x 12).
    pub p_c: SMatrix<f64, 6, NF>,
    /// Both sole Jacobians stacked (right, left; LOCAL).
    pub j_feet: SMatrix<f64, NF, NV>,
    /// The joint part of `j_feet` (12 x 20): the paper's `J_c`.
    pub j_c: SMatrix<f64, NF, NJ>,
    /// Both soles' `Jdot qd`.
    pub jdot_feet: SVector<f64, NF>,
    /// Both hands' linear Jacobians stacked (world axes).
    pub j_hands: SMatrix<f64, NH, NV>,
    /// Both hands' `Jdot qd`.
    pub jdot_hands: SVector<f64, NH>,
    /// The generalized velocity.
    pub qd: SVector<f64, NV>,
    /// The joint angles.
    pub theta: SVector<f64, NJ>,
    /// Which columns the feet's and hands' Jacobians can touch ([`ChainLayout::of`] the
    /// model), for the controllers' structured products; `None` (the default) makes them use
    /// dense products. Must describe the model `fill` is given data of.
    pub layout: Option<ChainLayout>,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            a_b: SMatrix::zeros(),
            c_b: Vector6::zeros(),
            g_b: Vector6::zeros(),
            p_c: SMatrix::zeros(),
            j_feet: SMatrix::zeros(),
            j_c: SMatrix::zeros(),
            jdot_feet: SVector::zeros(),
            j_hands: SMatrix::zeros(),
            jdot_hands: SVector::zeros(),
            qd: SVector::zeros(),
            theta: SVector::zeros(),
            layout: None,
        }
    }
}

impl Inputs {
    /// Zeroed inputs with the [`ChainLayout`] of `model` (when it has one).
    pub fn for_model(model: &Model) -> Self {
        Inputs {
            layout: ChainLayout::of(model),
            ..Inputs::default()
        }
    }

    /// Copies what the controllers need from `data` (after [`crate::compute_all`] at `q`,
    /// `qd`). Allocates nothing.
    ///
    /// # Panics
    /// If the model is not the paper's shape (26 velocities, 2 feet, 2 hands).
    pub fn fill(&mut self, data: &Data, q: &DVector<f64>, qd: &DVector<f64>) {
        assert!(
            qd.len() == NV && data.n_feet() == 2 && data.n_hands() == 2,
            "the controllers are sized for 26 velocities, 2 feet and 2 hands"
        );
        self.a_b.copy_from(data.a_b());
        self.c_b = *data.c_b();
        self.g_b = *data.g_b();
        self.p_c.copy_from(data.p_c());
        for k in 0..2 {
            self.j_feet
                .fixed_view_mut::<6, NV>(6 * k, 0)
                .copy_from(data.sole_jacobian(k));
            self.jdot_feet
                .fixed_rows_mut::<6>(6 * k)
                .copy_from(data.sole_jdot_qd(k));
            self.j_hands
                .fixed_view_mut::<3, NV>(3 * k, 0)
                .copy_from(data.hand_jacobian(k));
            self.jdot_hands
                .fixed_rows_mut::<3>(3 * k)
                .copy_from(data.hand_jdot_qd(k));
        }
        self.j_c.copy_from(&self.j_feet.fixed_view::<NF, NJ>(0, 6));
        self.qd.copy_from(qd);
        self.theta.copy_from(&q.rows(7, NJ));
    }
}

/// The column structure of the paper's robot: each foot's Jacobian touches only the base
/// columns and the 6 (contiguous) columns of its leg, each hand's only the base and the 4 of
/// its arm, and the four chains are disjoint. Entries outside these blocks are exactly zero
/// (the Jacobians are written on the supporting joints only), so products over the blocks are
/// the dense products with the zero terms left out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainLayout {
    /// First velocity column of each leg (right, left).
    pub legs: [usize; 2],
    /// First velocity column of each arm (right, left).
    pub arms: [usize; 2],
}

impl ChainLayout {
    /// Joints of a leg.
    pub const LEG: usize = 6;
    /// Joints of an arm.
    pub const ARM: usize = 4;

    /// The layout of `model` if it has this structure (26 velocities; 2 feet on disjoint
    /// 6-joint chains and 2 hands on disjoint 4-joint chains from the base), else `None`.
    pub fn of(model: &Model) -> Option<ChainLayout> {
        if model.nv() != NV || model.feet().len() != 2 || model.hands().len() != 2 {
            return None;
        }
        let bodies = model.bodies();
        // The velocity columns of the joints supporting a frame: 5 + body index.
        let chain = |id: FrameId, len: usize| -> Option<usize> {
            let mut cols = [0usize; NV];
            let mut n = 0;
            let mut b = model.frame(id).body();
            while b != 0 {
                if n == len {
                    return None;
                }
                cols[n] = 5 + b;
                n += 1;
                b = bodies[b].parent()?;
            }
            let cols = &mut cols[..n];
            cols.sort_unstable();
            let contiguous = n == len && cols.windows(2).all(|w| w[1] == w[0] + 1);
            contiguous.then_some(cols[0])
        };
        let legs = [
            chain(model.feet()[0], Self::LEG)?,
            chain(model.feet()[1], Self::LEG)?,
        ];
        let arms = [
            chain(model.hands()[0], Self::ARM)?,
            chain(model.hands()[1], Self::ARM)?,
        ];
        let mut used = [false; NV];
        for (start, len) in [
            (legs[0], Self::LEG),
            (legs[1], Self::LEG),
            (arms[0], Self::ARM),
            (arms[1], Self::ARM),
        ] {
            for c in start..start + len {
                if used[c] {
                    return None;
                }
                used[c] = true;
            }
        }
        Some(ChainLayout { legs, arms })
    }
}

/// What the controllers are asked for at one step (filled by [`crate::reference`]).
#[derive(Clone, Debug)]
pub struct Targets {
    /// `F_B^ref`: the desired net contact wrench, in the base frame about the base origin
    /// (the same frame as the rows of `A_B`).
    pub wrench: Vector6<f64>,
    /// `L_B_dot^ref = F_B^ref - G_B`.
    pub momentum_rate: Vector6<f64>,
    /// Desired spatial accelerations of the soles (LOCAL), drift correction included.
    pub feet_acc: SVector<f64, NF>,
    /// Desired classical accelerations of the hand points (world axes).
    pub hands_acc: SVector<f64, NH>,
    /// Desired joint accelerations of the self-motion (MO-pinv's last level).
    pub posture_acc: SVector<f64, NJ>,
    /// Load share `[right, left]` from the desired CMP (FO-pinv's weights); sums to 1.
    pub load_share: [f64; 2],
}

impl Default for Targets {
    fn default() -> Self {
        Targets {
            wrench: Vector6::zeros(),
            momentum_rate: Vector6::zeros(),
            feet_acc: SVector::zeros(),
            hands_acc: SVector::zeros(),
            posture_acc: SVector::zeros(),
            load_share: [0.5, 0.5],
        }
    }
}

/// Cost weights (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// `W_c = w_c I` on the joint torques `J_c^T F`.
    pub w_c: f64,
    /// `W_P = w_p I_2` per foot on the scaled CoP residual.
    pub w_p: f64,
    /// The robot's weight `m g` [N]: the nominal normal forces of the CoP residual are
    /// `max(alpha_k, cop_min_share)` of it.
    pub cop_force_scale: f64,
    /// Smallest load share used for a foot's nominal normal force.
    pub cop_min_share: f64,
    /// `W_SD = w_sd I_6`.
    pub w_sd: f64,
    /// `W_theta = w_theta I_20`.
    pub w_theta: f64,
    /// Added to the diagonal of the wrench block of `P` (keeps it positive definite).
    pub regularization: f64,
}

impl Weights {
    /// The defaults for a `mass` kg robot: the paper's, except `W_theta = 1e-4 I`.
    pub fn default_for_mass(mass: f64) -> Self {
        Weights {
            w_c: 4.0e-4,
            w_p: 1.0,
            cop_force_scale: mass * crate::model::STANDARD_GRAVITY,
            cop_min_share: 0.1,
            w_sd: 1.0,
            w_theta: 1.0e-4,
            regularization: 1e-9,
        }
    }

    /// The paper's weights as printed (`W_theta = I`).
    pub fn paper_for_mass(mass: f64) -> Self {
        Weights {
            w_theta: 1.0,
            ..Self::default_for_mass(mass)
        }
    }
}

/// A controller whose QP solve failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlError {
    /// Which controller.
    pub controller: &'static str,
    /// What qp-dual said.
    pub error: SolveError,
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.controller, self.error)
    }
}

impl std::error::Error for ControlError {}

/// A QP controller's last problem and answer, for checks and dumps.
pub trait QpController {
    /// Variables, equality rows, inequality rows.
    fn dims(&self) -> (usize, usize, usize);
    /// The last problem, as qp-dual's slice view.
    fn problem(&self) -> qp_dual::Problem<'_>;
    /// The last answer.
    fn solution(&self) -> qp_dual::Solution<'_>;
}

/// Writes a fixed-size nalgebra matrix into rows of a `FixedProblem` array block at
/// `(r0, c0)`.
#[inline]
pub(crate) fn write_block<const R: usize, const C: usize, const N: usize>(
    dst: &mut [[f64; N]],
    r0: usize,
    c0: usize,
    src: &SMatrix<f64, R, C>,
) {
    for r in 0..R {
        let row = &mut dst[r0 + r];
        for c in 0..C {
            row[c0 + c] = src[(r, c)];
        }
    }
}

/// Adds the CoP term and the regularization of both feet to the wrench block of `P` at
/// offset `o` (the CoP residual rows of the module docs with `p^des` = the sole centre).
pub(crate) fn add_cop_term<const N: usize>(
    p: &mut [[f64; N]; N],
    o: usize,
    w: &Weights,
    targets: &Targets,
) {
    for k in 0..2 {
        let f_nom = targets.load_share[k].max(w.cop_min_share) * w.cop_force_scale;
        let s = w.w_p / (f_nom * f_nom);
        // r = [m_y + px f_z, m_x - py f_z] with px = py = 0: diagonal on m_x, m_y.
        p[o + 6 * k + 3][o + 6 * k + 3] += s;
        p[o + 6 * k + 4][o + 6 * k + 4] += s;
    }
    for i in 0..NF {
        p[o + i][o + i] += w.regularization;
    }
}

/// `P_F = J_c W_c J_c^T` (12 x 12) into `p` at `(o, o)`: each entry `w_c (J_c J_c^T)_ij` is
/// one dot product written to both triangles; with a [`ChainLayout`] the feet's blocks
/// touch disjoint legs, so the off-diagonal blocks are zero and the diagonal ones are sums
/// over the leg's 6 joints (the same nonzero terms in the same order as the dense sum).
pub(crate) fn write_torque_term<const N: usize>(
    p: &mut [[f64; N]; N],
    o: usize,
    inputs: &Inputs,
    w: &Weights,
) {
    let jc = inputs.j_c.as_slice(); // 12 x 20 by columns
    let dot = |i: usize, j: usize, cols: core::ops::Range<usize>| -> f64 {
        let mut d = 0.0;
        for c in cols {
            d += jc[NF * c + i] * jc[NF * c + j];
        }
        d * w.w_c
    };
    match inputs.layout {
        Some(layout) => {
            for k in 0..2 {
                // Joint columns of leg k in J_c (joint j is velocity column 6 + j).
                let cols = layout.legs[k] - 6..layout.legs[k] - 6 + ChainLayout::LEG;
                let (r, other) = (6 * k, 6 * (1 - k));
                for i in r..r + 6 {
                    for j in i..r + 6 {
                        let v = dot(i, j, cols.clone());
                        p[o + i][o + j] = v;
                        p[o + j][o + i] = v;
                    }
                    for j in other..other + 6 {
                        p[o + i][o + j] = 0.0;
                    }
                }
            }
        }
        None => {
            for i in 0..NF {
                for j in i..NF {
                    let v = dot(i, j, 0..NJ);
                    p[o + i][o + j] = v;
                    p[o + j][o + i] = v;
                }
            }
        }
    }
}

/// The closed-chain and hand rows `[J_feet; J_hands] qdd = [a_feet - Jdot qd; a_hands - Jdot
/// qd]` into rows `r0..r0 + 18`, columns `c0..c0 + 26`.
pub(crate) fn write_motion_rows<const N: usize>(
    a: &mut [[f64; N]],
    b: &mut [f64],
    r0: usize,
    c0: usize,
    inputs: &Inputs,
    targets: &Targets,
) {
    for r in 0..NF {
        let row = &mut a[r0 + r];
        for c in 0..NV {
            row[c0 + c] = inputs.j_feet[(r, c)];
        }
        b[r0 + r] = targets.feet_acc[r] - inputs.jdot_feet[r];
    }
    for r in 0..NH {
        let row = &mut a[r0 + NF + r];
        for c in 0..NV {
            row[c0 + c] = inputs.j_hands[(r, c)];
        }
        b[r0 + NF + r] = targets.hands_acc[r] - inputs.jdot_hands[r];
    }
}

/// The acceleration block of the cost: `P = A_B^T W_SD A_B + diag(0, W_theta)` at `(o, o)`,
/// `q = A_B^T W_SD rhs` at `o` (`rhs` = `C_B + G_B - P_c F` or `C_B - L_B_dot^ref`). Row `i`
/// of `A_B^T A_B` is `sum_r A_B[r, i] A_B[r, :]`, accumulated straight into `P`'s row.
pub(crate) fn write_motion_cost<const N: usize>(
    p: &mut [[f64; N]; N],
    q: &mut [f64; N],
    o: usize,
    inputs: &Inputs,
    rhs: &Vector6<f64>,
    w: &Weights,
) {
    // A_B by rows (26 contiguous), so that a row of P is 6 axpys of constant length.
    let mut rows = [[0.0f64; NV]; 6];
    for c in 0..NV {
        for r in 0..6 {
            rows[r][c] = inputs.a_b[(r, c)];
        }
    }
    for i in 0..NV {
        let mut acc = [0.0f64; NV];
        for r in 0..6 {
            let s = rows[r][i];
            for j in 0..NV {
                acc[j] += s * rows[r][j];
            }
        }
        let row = &mut p[o + i][o..o + NV];
        for j in 0..NV {
            row[j] = acc[j] * w.w_sd;
        }
        let mut d = 0.0;
        for r in 0..6 {
            d += rows[r][i] * rhs[r];
        }
        q[o + i] = d * w.w_sd;
    }
    for j in 6..NV {
        p[o + j][o + j] += w.w_theta;
    }
}

/// The slice view of a fixed problem (shared by the QP controllers' [`QpController`]).
pub(crate) fn view<const N: usize, const ME: usize, const MI: usize>(
    qp: &FixedProblem<N, ME, MI>,
) -> qp_dual::Problem<'_> {
    qp.as_problem()
}
