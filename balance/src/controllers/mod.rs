//! The controllers of Table 3 (docs/balance.md, "The controllers"), for any robot with
//! two feet and two hand points, and the [`BalanceController`] that a control loop calls.
//!
//! | type | what | problem (paper's formulation / structured) |
//! |---|---|---|
//! | [`FoQp`] | force optimization, QP (16) | 12 / 6 / 8 or 32; structured 6 / 0 / 8 |
//! | [`FoPinv`] | force optimization, DCM-weighted pseudo-inverse | 6 x 6 Cholesky |
//! | [`MoQp`] | motion optimization, QP (17) | nv / 18 / 0; structured 6 + n_rest / 6 / 0 |
//! | [`MoPinv`] | motion optimization, task-priority pseudo-inverses (14) | (18 x 18) / 6 x 6 blocks |
//! | [`NonSequential`] | one QP over (F, qdd) | 12 + nv / 24 / 8 or 32 |
//! | [`Jsid`] | row 6: joint-space inverse dynamics, QP over (qdd, tau) | 2 nv - 6 / nv + 12 / 0, torque bounds |
//! | [`CompleteDynamics`] | row 7: one QP over (F, qdd, tau) | 2 nv + 6 / nv + 12 / 8 or 32, torque bounds |
//!
//! All of them read the same [`Inputs`] (the dynamics and the task frames' Jacobians, filled
//! once per step by [`Inputs::fill`]) and [`Targets`] (what the stabilizer of
//! [`crate::reference`] asks for), own every buffer they need, and write their problem in
//! place: a control step allocates nothing. The QPs share one solve stage ([`QpStage`]):
//! qp-dual's const-generic `FixedSolver` for the sizes of the paper's robot, its
//! runtime-sized `DynSolver` (one workspace, allocated when the controller is built) for
//! any other robot.
//!
//! # Two formulations ([`Formulation`])
//!
//! - `Paper`: the problems as the paper writes them, over all wrench components and all
//!   accelerations. Any robot.
//! - `Structured`: the same problems with the equality constraints eliminated where the
//!   robot's structure ([`crate::task::Layout`]: each foot moved by 6 joints of its own)
//!   makes it cheap: the feet's rows are solved for the leg accelerations through the legs'
//!   6 x 6 blocks (`qdd_leg,k = t_k + T_k qdd_base`), and in FO-QP the wrench equation for the
//!   left foot's wrench through the left sole's 6 x 6 block of `P_c`. The optimum is the same
//!   (the tests compare them to rounding); the problems are smaller.
//!
//! # Weights ([`Weights`])
//!
//! - `c_c = 1/2 F^T J_c W_c J_c^T F` with `W_c = w_c I` on the joint torques `J_c^T F`
//!   caused by the wrenches (`J_c` = the joint columns of the sole Jacobians).
//! - `c_CoP = 1/2 sum_k |e_k|^2 w_p`, `e_k = [m_y + p_x^des f_z, m_x - p_y^des f_z] / f_nom,k`:
//!   the paper's `e_P = P_P m - r_P^des` with the moment-to-CoP map `P_P` linearized at a
//!   nominal normal force `f_nom,k`, so that it reads in metres; `p^des` = the sole centre.
//!   `f_nom,k = max(alpha_k, alpha_min) m g` is foot `k`'s expected load from the CMP load
//!   share ([`Targets::load_share`]): a half-weight nominal for both feet would let the nearly
//!   unloaded foot's CoP leave its sole (the CoP is its moment over *its own* normal force).
//! - `1/2 |A_B qdd + C_B + G_B - P_c F|^2` with `W_SD = w_sd I_6`.
//! - `1/2 thd_dd^T W_theta thd_dd` with `W_theta = w_theta I`.
//! - qp-dual needs `P` positive definite. In FO-QP `P = J_c W_c J_c^T + CoP term` is positive
//!   definite whenever both legs are non-singular; `regularization * I` (default 1e-9) is added
//!   to the wrench block so that it stays so at a singular leg. The acceleration block
//!   `A_B^T W_SD A_B + diag(0, W_theta)` is positive definite because the base block of `A_B`
//!   (the composite inertia) is.
//!
//! [`Weights::default_for_mass`] uses `W_theta = 1e-4 I` (the paper's `I` makes MO-QP stop
//! ~10 mm short of the CoM target on a 6 kg robot); [`Weights::paper_for_mass`] is as printed.

mod balance;
mod fo_pinv;
mod fo_qp;
mod jsid;
mod legs;
mod lin6;
mod mo_pinv;
mod mo_qp;
mod nonseq;
mod qp;

pub use balance::{BalanceController, ControllerConfig, Formulation, Row};
pub use fo_pinv::FoPinv;
pub use fo_qp::FoQp;
pub use jsid::{CompleteDynamics, Jsid};
pub use mo_pinv::{MoPinv, MoPinvGains};
pub use mo_qp::MoQp;
pub use nonseq::NonSequential;
pub use qp::QpStage;

use crate::dynamics::{
    frame_acceleration, frame_jacobian_support, point_acceleration, point_jacobian_support, Data,
    ReferenceFrame,
};
use crate::model::Model;
use crate::spatial::Se3;
use crate::task::{Task, TaskError};
use core::fmt;
use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6xX, SMatrix, SVector, Vector3, Vector6};
use qp_dual::SolveError;

/// Contact-wrench components (2 feet x 6).
pub const NF: usize = 12;
/// Hand rows (2 hands x 3).
pub const NH: usize = 6;

/// The dynamics and task terms one control step needs (see [`crate::dynamics`] for the
/// conventions). Sized for one model and task by [`Inputs::new`].
#[derive(Clone, Debug)]
pub struct Inputs {
    /// `A_B` (6 x nv).
    pub a_b: Matrix6xX<f64>,
    /// `C_B`.
    pub c_b: Vector6<f64>,
    /// `G_B`.
    pub g_b: Vector6<f64>,
    /// `P_c = [J_R[:, 0:6]^T  J_L[:, 0:6]^T]` (6 x 12).
    pub p_c: SMatrix<f64, 6, NF>,
    /// The sole Jacobians (right, left; LOCAL, 6 x nv; zero outside the base and the joints
    /// that move the foot).
    pub j_feet: [Matrix6xX<f64>; 2],
    /// The soles' `Jdot qd` (LOCAL spatial accelerations at `qdd = 0`).
    pub jdot_feet: [Vector6<f64>; 2],
    /// The hands' linear Jacobians (right, left; world axes, 3 x nv).
    pub j_hands: [Matrix3xX<f64>; 2],
    /// The hands' `Jdot qd` (classical, world axes), right then left.
    pub jdot_hands: Vector6<f64>,
    /// The generalized velocity.
    pub qd: DVector<f64>,
    /// The joint angles, in velocity-column order (`theta[c - 6]` is column `c`'s joint).
    pub theta: DVector<f64>,
    /// The sole frames in world.
    pub feet: [Se3; 2],
    /// The hand points in world.
    pub hands: [Vector3<f64>; 2],
    /// The base in world.
    pub base: Se3,
    /// The centre of mass and its velocity (world).
    pub com: Vector3<f64>,
    /// The CoM velocity (world).
    pub com_velocity: Vector3<f64>,
    /// Total mass (kg).
    pub mass: f64,
    /// Gravity's magnitude (m/s^2).
    pub g: f64,
    /// The whole joint-space inertia matrix `M` (nv x nv), filled only for the rows that
    /// solve the whole dynamics (6 and 7; [`Inputs::fill_full_dynamics`]), zero otherwise.
    pub mass_matrix: DMatrix<f64>,
    /// The whole `b + g` (velocity and gravity terms, nv), filled with `mass_matrix`.
    pub nonlinear: DVector<f64>,
    /// The joints' torque limits (N m), in velocity-column order like [`Inputs::theta`]
    /// (`+inf` where the URDF gives none).
    pub effort: DVector<f64>,
    /// Per foot, the bodies whose joints move it (the Jacobian's nonzero joint columns).
    feet_support: [Vec<usize>; 2],
    hands_support: [Vec<usize>; 2],
}

impl Inputs {
    /// Zeroed inputs for `model` and `task`.
    pub fn new(model: &Model, task: &Task) -> Self {
        let nv = model.nv();
        let support = |f: crate::model::FrameId| model.supporting_bodies(model.frame(f).body());
        Inputs {
            a_b: Matrix6xX::zeros(nv),
            c_b: Vector6::zeros(),
            g_b: Vector6::zeros(),
            p_c: SMatrix::zeros(),
            j_feet: [Matrix6xX::zeros(nv), Matrix6xX::zeros(nv)],
            jdot_feet: [Vector6::zeros(); 2],
            j_hands: [Matrix3xX::zeros(nv), Matrix3xX::zeros(nv)],
            jdot_hands: Vector6::zeros(),
            qd: DVector::zeros(nv),
            theta: DVector::zeros(nv - 6),
            feet: [Se3::identity(); 2],
            hands: [Vector3::zeros(); 2],
            base: Se3::identity(),
            com: Vector3::zeros(),
            com_velocity: Vector3::zeros(),
            mass: model.total_mass(),
            g: model.gravity().norm(),
            mass_matrix: DMatrix::zeros(nv, nv),
            nonlinear: DVector::zeros(nv),
            effort: DVector::from_fn(nv - 6, |c, _| {
                let b = (1..model.bodies().len())
                    .find(|&b| model.idx_v(b) == c + 6)
                    .expect("one joint per velocity column");
                model.bodies()[b].effort().unwrap_or(f64::INFINITY)
            }),
            feet_support: task.feet.map(support),
            hands_support: task.hands.map(support),
        }
    }

    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.qd.len()
    }

    /// Fills the inputs from `data` (after [`crate::compute_all`] at `q`, `qd`) for the task's
    /// frames. Allocates nothing. `q` and `qd` must have the model's lengths.
    pub fn fill(
        &mut self,
        model: &Model,
        data: &Data,
        task: &Task,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) {
        self.a_b.copy_from(data.a_b());
        self.c_b = *data.c_b();
        self.g_b = *data.g_b();
        for k in 0..2 {
            let foot = task.feet[k];
            let body = model.frame(foot).body();
            let omf = *data.frame_placement(foot);
            frame_jacobian_support(model, data, body, &omf, &mut self.j_feet[k]);
            self.jdot_feet[k] =
                frame_acceleration(model, data, foot, ReferenceFrame::Local).to_vector();
            self.feet[k] = omf;
            self.p_c
                .fixed_view_mut::<6, 6>(0, 6 * k)
                .copy_from(&self.j_feet[k].fixed_view::<6, 6>(0, 0).transpose());
            let hand = task.hands[k];
            point_jacobian_support(model, data, hand, &mut self.j_hands[k]);
            self.jdot_hands
                .fixed_rows_mut::<3>(3 * k)
                .copy_from(&point_acceleration(model, data, hand));
            self.hands[k] = data.frame_placement(hand).translation;
        }
        self.qd.copy_from(qd);
        for b in 1..model.bodies().len() {
            self.theta[model.idx_v(b) - 6] = q[model.idx_q(b)];
        }
        self.base = *data.body_placement(0);
        self.com = data.com();
        self.com_velocity = data.com_velocity();
        self.mass = data.total_mass();
    }

    /// The whole dynamics, `M` and `b + g`, from `data` (after [`crate::compute_all`] and
    /// [`crate::mass_matrix_after_compute_all`]). Allocates nothing.
    pub fn fill_full_dynamics(&mut self, data: &Data) {
        self.mass_matrix.copy_from(data.mass_matrix());
        self.nonlinear.copy_from(data.bias());
        self.nonlinear += data.gravity();
    }

    /// The bodies whose joints move foot `k` (its sole Jacobian's nonzero joint columns are
    /// their `idx_v`).
    pub fn foot_support(&self, k: usize) -> &[usize] {
        &self.feet_support[k]
    }

    /// The bodies whose joints move hand `k`.
    pub fn hand_support(&self, k: usize) -> &[usize] {
        &self.hands_support[k]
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
    pub feet_acc: [Vector6<f64>; 2],
    /// Desired classical accelerations of the hand points (world axes), right then left.
    pub hands_acc: Vector6<f64>,
    /// Desired joint accelerations of the self-motion (MO-pinv's last level), in
    /// velocity-column order like [`Inputs::theta`].
    pub posture_acc: DVector<f64>,
    /// Load share `[right, left]` from the desired CMP (FO-pinv's weights); sums to 1.
    pub load_share: [f64; 2],
}

impl Targets {
    /// Zero targets for a robot with `nv` velocity coordinates.
    pub fn new(nv: usize) -> Self {
        Targets {
            wrench: Vector6::zeros(),
            momentum_rate: Vector6::zeros(),
            feet_acc: [Vector6::zeros(); 2],
            hands_acc: Vector6::zeros(),
            posture_acc: DVector::zeros(nv - 6),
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
    /// The robot's weight `m g` (N): the nominal normal forces of the CoP residual are
    /// `max(alpha_k, cop_min_share)` of it.
    pub cop_force_scale: f64,
    /// Smallest load share used for a foot's nominal normal force.
    pub cop_min_share: f64,
    /// `W_SD = w_sd I_6`.
    pub w_sd: f64,
    /// `W_theta = w_theta I`.
    pub w_theta: f64,
    /// The hands' tracking weight in the torque rows (6 and 7), where the hands are a cost
    /// (`1/2 w_hand |J_m qdd + Jdot_m qd - Vd_m^ref|^2`) rather than rows: with the momentum
    /// rows exact, hard hand rows would leave the QP the same near-singular hands' level that
    /// MO-pinv has to damp.
    pub w_hand: f64,
    /// `1/2 w_tau |tau|^2`: the torque regularization of the torque rows (6 and 7).
    pub w_tau: f64,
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
            w_hand: 1.0,
            w_tau: 1.0e-6,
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

/// Why a controller could not be built or could not compute a step.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum ControlError {
    /// A QP solve failed (qp-dual's reason).
    Solve {
        /// Which stage: `"FO-QP"`, `"MO-QP"`, `"non-sequential QP"`.
        stage: &'static str,
        /// What qp-dual said.
        error: SolveError,
    },
    /// A factorization failed: a matrix that should be positive definite or invertible was
    /// not (a singular leg, a degenerate state).
    Singular {
        /// Which stage.
        stage: &'static str,
        /// Which matrix.
        what: &'static str,
    },
    /// A state vector of the wrong length.
    InputLength {
        /// `"q"` or `"qd"`.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The model's.
        want: usize,
    },
    /// A non-finite entry in the state or the references.
    NotFinite {
        /// Which input.
        what: &'static str,
    },
    /// The task does not fit the model.
    Task(TaskError),
    /// The structured formulation was asked for on a robot without the leg structure.
    NoLegStructure,
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlError::Solve { stage, error } => write!(f, "{stage}: {error}"),
            ControlError::Singular { stage, what } => write!(
                f,
                "{stage}: {what} is singular (a singular leg or a degenerate state)"
            ),
            ControlError::InputLength { what, got, want } => {
                write!(f, "{what} has length {got}, the model needs {want}")
            }
            ControlError::NotFinite { what } => write!(f, "{what} has a non-finite entry"),
            ControlError::Task(e) => write!(f, "{e}"),
            ControlError::NoLegStructure => write!(
                f,
                "the structured formulation needs each foot moved by 6 joints of its own; use Formulation::Paper"
            ),
        }
    }
}

impl std::error::Error for ControlError {}

/// The joint columns that move each foot, and those that move both: the sparsity of
/// `J_c J_c^T`.
#[derive(Clone, Debug)]
pub(crate) struct FootColumns {
    pub own: [Vec<usize>; 2],
    pub shared: Vec<usize>,
}

impl FootColumns {
    pub fn of(inputs: &Inputs, model: &Model) -> Self {
        let cols = |k: usize| -> Vec<usize> {
            let mut c: Vec<usize> = inputs
                .foot_support(k)
                .iter()
                .map(|&b| model.idx_v(b))
                .collect();
            c.sort_unstable();
            c
        };
        let own = [cols(0), cols(1)];
        let shared = own[0]
            .iter()
            .copied()
            .filter(|c| own[1].contains(c))
            .collect();
        FootColumns { own, shared }
    }
}

/// `P_F = J_c W_c J_c^T + CoP term + reg I` (12 x 12) into `p` (row-major, stride `n`) at
/// `(o, o)`: entry `(i, j)` is `w_c` times the dot product of the sole Jacobians' rows over
/// the joints moving both feet of `i` and `j` (all other joint entries are zero).
pub(crate) fn write_wrench_cost(
    p: &mut [f64],
    n: usize,
    o: usize,
    inputs: &Inputs,
    cols: &FootColumns,
    w: &Weights,
    targets: &Targets,
) {
    for ki in 0..2 {
        for kj in 0..2 {
            let set = if ki == kj {
                &cols.own[ki]
            } else {
                &cols.shared
            };
            let (ji, jj) = (inputs.j_feet[ki].as_slice(), inputs.j_feet[kj].as_slice());
            // Sum of rank-one terms, one per joint column (columns are 6 contiguous rows).
            let mut blk = [[0.0f64; 6]; 6];
            for &c in set {
                let (a, b) = (&ji[6 * c..6 * c + 6], &jj[6 * c..6 * c + 6]);
                for (col, &bs) in blk.iter_mut().zip(b) {
                    for r in 0..6 {
                        col[r] += a[r] * bs;
                    }
                }
            }
            for (s, col) in blk.iter().enumerate() {
                for (r, v) in col.iter().enumerate() {
                    p[(o + 6 * ki + r) * n + o + 6 * kj + s] = v * w.w_c;
                }
            }
        }
    }
    for k in 0..2 {
        let f_nom = targets.load_share[k].max(w.cop_min_share) * w.cop_force_scale;
        let s = w.w_p / (f_nom * f_nom);
        // r = [m_y + px f_z, m_x - py f_z] with px = py = 0: diagonal on m_x, m_y.
        for i in [3, 4] {
            let d = o + 6 * k + i;
            p[d * n + d] += s;
        }
    }
    for i in 0..NF {
        p[(o + i) * n + o + i] += w.regularization;
    }
}

/// The acceleration block of the cost: `P = w_sd A_B^T A_B + diag(0, w_theta I)` at `(o, o)`,
/// `q = w_sd A_B^T rhs` at `o` (`rhs` = `C_B + G_B - P_c F` or `C_B - L_B_dot^ref`).
pub(crate) fn write_motion_cost(
    p: &mut [f64],
    q: &mut [f64],
    n: usize,
    o: usize,
    inputs: &Inputs,
    rhs: &Vector6<f64>,
    w: &Weights,
) {
    let nv = inputs.nv();
    let a = inputs.a_b.as_slice(); // by columns of 6
    for i in 0..nv {
        let ai = &a[6 * i..6 * i + 6];
        let row = &mut p[(o + i) * n + o..(o + i) * n + o + nv];
        for (j, out) in row.iter_mut().enumerate() {
            let aj = &a[6 * j..6 * j + 6];
            let mut d = 0.0;
            for r in 0..6 {
                d += ai[r] * aj[r];
            }
            *out = d * w.w_sd;
        }
        let mut d = 0.0;
        for r in 0..6 {
            d += ai[r] * rhs[r];
        }
        q[o + i] = d * w.w_sd;
    }
    for j in 6..nv {
        p[(o + j) * n + o + j] += w.w_theta;
    }
}

/// The closed-chain and hand rows `[J_feet; J_hands] qdd = [a_feet - Jdot qd; a_hands -
/// Jdot qd]` into rows `r0..r0 + 18` of `a` (stride `n`), columns `c0..c0 + nv`.
pub(crate) fn write_motion_rows(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    r0: usize,
    c0: usize,
    inputs: &Inputs,
    targets: &Targets,
) {
    write_feet_rows(a, b, n, r0, c0, inputs, targets);
    let nv = inputs.nv();
    for k in 0..2 {
        for r in 0..3 {
            let i = r0 + NF + 3 * k + r;
            let row = &mut a[i * n + c0..i * n + c0 + nv];
            for (c, out) in row.iter_mut().enumerate() {
                *out = inputs.j_hands[k][(r, c)];
            }
            b[i] = targets.hands_acc[3 * k + r] - inputs.jdot_hands[3 * k + r];
        }
    }
}

/// The closed-chain rows `J_feet qdd = a_feet - Jdot qd` (12) into rows `r0..r0 + 12` of `a`
/// (stride `n`), columns `c0..c0 + nv`.
pub(crate) fn write_feet_rows(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    r0: usize,
    c0: usize,
    inputs: &Inputs,
    targets: &Targets,
) {
    let nv = inputs.nv();
    for k in 0..2 {
        for r in 0..6 {
            let i = r0 + 6 * k + r;
            let row = &mut a[i * n + c0..i * n + c0 + nv];
            for (c, out) in row.iter_mut().enumerate() {
                *out = inputs.j_feet[k][(r, c)];
            }
            b[i] = targets.feet_acc[k][r] - inputs.jdot_feet[k][r];
        }
    }
}

/// The hands as a cost on the accelerations at `(o, o)`:
/// `1/2 w_hand |J_m qdd + Jdot_m qd - Vd_m^ref|^2` adds `w_hand J_m^T J_m` to `P` and
/// `w_hand J_m^T (Jdot_m qd - Vd_m^ref)` to `q`.
pub(crate) fn add_hand_cost(
    p: &mut [f64],
    q: &mut [f64],
    n: usize,
    o: usize,
    inputs: &Inputs,
    targets: &Targets,
    w: &Weights,
) {
    let nv = inputs.nv();
    for k in 0..2 {
        let jm = inputs.j_hands[k].as_slice(); // by columns of 3
        let mut e = [0.0; 3];
        for r in 0..3 {
            e[r] = inputs.jdot_hands[3 * k + r] - targets.hands_acc[3 * k + r];
        }
        for i in 0..nv {
            let ji = &jm[3 * i..3 * i + 3];
            if ji.iter().all(|&v| v == 0.0) {
                continue;
            }
            for j in 0..nv {
                let jj = &jm[3 * j..3 * j + 3];
                p[(o + i) * n + o + j] +=
                    w.w_hand * (ji[0] * jj[0] + ji[1] * jj[1] + ji[2] * jj[2]);
            }
            q[o + i] += w.w_hand * (ji[0] * e[0] + ji[1] * e[1] + ji[2] * e[2]);
        }
    }
}

/// The equation of motion as equality rows `r0..r0 + nv` of `a` (stride `n`):
/// `M qdd - S^T tau [- J_c^T F] = -(b + g) [+ J_c^T F]`, with the variables where `cols`
/// says. Needs [`Inputs::fill_full_dynamics`].
pub(crate) fn write_dynamics_rows(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    r0: usize,
    cols: DynamicsColumns<'_>,
    inputs: &Inputs,
) {
    let DynamicsColumns {
        qdd: c_qdd,
        tau: c_tau,
        wrench,
    } = cols;
    let nv = inputs.nv();
    let m = inputs.mass_matrix.as_slice(); // symmetric: column i is row i
    for i in 0..nv {
        let row = &mut a[(r0 + i) * n..(r0 + i + 1) * n];
        row.fill(0.0);
        row[c_qdd..c_qdd + nv].copy_from_slice(&m[i * nv..(i + 1) * nv]);
        if i >= 6 {
            row[c_tau + i - 6] = -1.0;
        }
        b[r0 + i] = -inputs.nonlinear[i];
    }
    for k in 0..2 {
        let j = inputs.j_feet[k].as_slice(); // by columns of 6: column i of J is row i of J^T
        for i in 0..nv {
            let ji = &j[6 * i..6 * i + 6];
            match wrench {
                WrenchIn::Variables(c_f) => {
                    let row = &mut a[(r0 + i) * n..(r0 + i + 1) * n];
                    for r in 0..6 {
                        row[c_f + 6 * k + r] = -ji[r];
                    }
                }
                WrenchIn::Given(f) => {
                    let mut s = 0.0;
                    for r in 0..6 {
                        s += ji[r] * f[6 * k + r];
                    }
                    b[r0 + i] += s;
                }
            }
        }
    }
}

/// Where the variables of [`write_dynamics_rows`] are.
#[derive(Clone, Copy)]
pub(crate) struct DynamicsColumns<'a> {
    /// The accelerations' first column.
    pub qdd: usize,
    /// The joint torques' first column (one per joint column).
    pub tau: usize,
    /// The wrenches: variables, or given (moved to the right-hand side).
    pub wrench: WrenchIn<'a>,
}

/// Where the contact wrenches of [`write_dynamics_rows`] come from.
#[derive(Clone, Copy)]
pub(crate) enum WrenchIn<'a> {
    /// QP variables, starting at this column.
    Variables(usize),
    /// Fixed (from FO).
    Given(&'a SVector<f64, NF>),
}

/// The generalized force the state, the accelerations and the wrenches leave to the joints:
/// `out = M qdd + b + g - J_c^T F` (nv). Its joint entries are the torques of (4); its base
/// entries are the momentum residual `A_B qdd + C_B + G_B - P_c F`. Needs `M` and `b + g` in
/// `inputs` ([`Inputs::fill_full_dynamics`]). Allocates nothing.
pub fn joint_space_residual(
    inputs: &Inputs,
    qdd: &DVector<f64>,
    wrench: &SVector<f64, NF>,
    out: &mut DVector<f64>,
) {
    out.copy_from(&inputs.nonlinear);
    out.gemv(1.0, &inputs.mass_matrix, qdd, 1.0);
    for k in 0..2 {
        let f = wrench.fixed_rows::<6>(6 * k);
        out.gemv_tr(-1.0, &inputs.j_feet[k], &f, 1.0);
    }
}
