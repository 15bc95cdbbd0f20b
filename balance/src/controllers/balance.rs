//! The controller a control loop calls: one of the rows of Table 3 (the paper's five, and
//! the two torque rows of its JSID path), built once, then called every tick with the state
//! and the references.

use super::{
    joint_space_residual, CompleteDynamics, ControlError, FoPinv, FoQp, Inputs, Jsid, MoPinv,
    MoPinvGains, MoQp, NonSequential, QpStage, Targets, Weights, NF,
};
use crate::contact::ContactModel;
use crate::dynamics::{compute_all, mass_matrix_after_compute_all, Data};
use crate::model::Model;
use crate::reference::{Gains, References, Stabilizer};
use crate::task::{Layout, Task};
use nalgebra::{DVector, SVector, Vector6};

/// The rows of Table 3: which force and motion optimizations run. Rows 1-5 are the paper's
/// (accelerations, for a position-controlled robot); rows 6 and 7 its JSID path (torques,
/// for a torque-controlled robot), which the paper describes but does not time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Row {
    /// 1: FO pseudo-inverse, MO pseudo-inverse.
    PinvPinv,
    /// 2: FO QP, MO pseudo-inverse.
    QpPinv,
    /// 3: FO pseudo-inverse, MO QP.
    PinvQp,
    /// 4: FO QP, MO QP.
    QpQp,
    /// 5: one QP over (F, qdd).
    NonSequential,
    /// 6: FO QP, then the joint-space inverse dynamics, a QP over (qdd, tau).
    QpJsid,
    /// 7: one QP over (F, qdd, tau), the complete dynamics (CD).
    CompleteDynamics,
}

impl Row {
    /// All rows: the paper's five, then the two torque rows.
    pub const ALL: [Row; 7] = [
        Row::PinvPinv,
        Row::QpPinv,
        Row::PinvQp,
        Row::QpQp,
        Row::NonSequential,
        Row::QpJsid,
        Row::CompleteDynamics,
    ];

    /// The row number (1-5 the paper's, 6 and 7 the torque rows).
    pub fn number(self) -> usize {
        match self {
            Row::PinvPinv => 1,
            Row::QpPinv => 2,
            Row::PinvQp => 3,
            Row::QpQp => 4,
            Row::NonSequential => 5,
            Row::QpJsid => 6,
            Row::CompleteDynamics => 7,
        }
    }

    /// The row of number `n` (1-7).
    pub fn from_number(n: usize) -> Option<Row> {
        Row::ALL.get(n.wrapping_sub(1)).copied()
    }

    /// `"pinv"`, `"qp"`, `"nonseq"` or `"cd"`.
    pub fn fo(self) -> &'static str {
        match self {
            Row::PinvPinv | Row::PinvQp => "pinv",
            Row::QpPinv | Row::QpQp | Row::QpJsid => "qp",
            Row::NonSequential => "nonseq",
            Row::CompleteDynamics => "cd",
        }
    }

    /// `"pinv"`, `"qp"`, `"nonseq"`, `"jsid"` or `"cd"`.
    pub fn mo(self) -> &'static str {
        match self {
            Row::PinvPinv | Row::QpPinv => "pinv",
            Row::PinvQp | Row::QpQp => "qp",
            Row::NonSequential => "nonseq",
            Row::QpJsid => "jsid",
            Row::CompleteDynamics => "cd",
        }
    }

    /// The row's controllers, as printed in the table.
    pub fn label(self) -> &'static str {
        match self {
            Row::PinvPinv => "FO pinv + MO pinv",
            Row::QpPinv => "FO QP   + MO pinv",
            Row::PinvQp => "FO pinv + MO QP  ",
            Row::QpQp => "FO QP   + MO QP  ",
            Row::NonSequential => "one QP (F, qdd)  ",
            Row::QpJsid => "FO QP   + JSID QP",
            Row::CompleteDynamics => "one QP (F,qdd,tau)",
        }
    }

    /// Whether the wrenches come from a QP (with friction rows).
    pub fn wrench_qp(self) -> bool {
        !matches!(self, Row::PinvPinv | Row::PinvQp)
    }

    /// Whether the row's output is joint torques (a torque-controlled robot: rows 6 and 7)
    /// rather than accelerations.
    pub fn torque_controlled(self) -> bool {
        matches!(self, Row::QpJsid | Row::CompleteDynamics)
    }

    /// Whether one QP computes everything (rows 5 and 7: their time is reported as a whole).
    pub fn one_qp(self) -> bool {
        matches!(self, Row::NonSequential | Row::CompleteDynamics)
    }
}

/// Which form of the problems the controllers solve (module docs of
/// [`crate::controllers`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Formulation {
    /// As the paper writes them (any robot).
    Paper,
    /// With the feet's rows eliminated through the legs' 6 x 6 blocks (robots whose feet
    /// are each moved by 6 joints of their own: [`Layout`]). The same optimum.
    #[default]
    Structured,
}

/// Everything a [`BalanceController`] is parameterized by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Which row of Table 3.
    pub row: Row,
    /// Cost weights.
    pub weights: Weights,
    /// Friction and contact rows of the wrench QPs.
    pub contact: ContactModel,
    /// Gains of the stabilizer.
    pub gains: Gains,
    /// Damping of MO-pinv.
    pub pinv: MoPinvGains,
    /// The problems' form.
    pub formulation: Formulation,
}

impl ControllerConfig {
    /// The defaults for `model` (weights for its mass, `mu = 0.5`), row `row`, the
    /// structured formulation where the robot has the leg structure and the paper's
    /// otherwise.
    pub fn default_for(model: &Model, task: &Task, row: Row) -> Self {
        ControllerConfig {
            row,
            weights: Weights::default_for_mass(model.total_mass()),
            contact: ContactModel::default(),
            gains: Gains::default(),
            pinv: MoPinvGains::default(),
            formulation: if Layout::of(model, task).is_some() {
                Formulation::Structured
            } else {
                Formulation::Paper
            },
        }
    }
}

#[derive(Debug)]
enum ForceStage {
    Pinv(FoPinv),
    Qp(Box<FoQp>),
    NonSequential(Box<NonSequential>),
    CompleteDynamics(Box<CompleteDynamics>),
}

#[derive(Debug)]
enum MotionStage {
    Pinv(Box<MoPinv>),
    Qp(Box<MoQp>),
    Jsid(Box<Jsid>),
    /// Rows 5 and 7: the accelerations came with the wrenches.
    InForceStage,
}

/// A balance controller for one robot, task and row of Table 3: built once, then called
/// every tick with `q`, `qd` and the [`References`]; returns the accelerations `qdd` and the
/// contact wrenches, and in rows 6 and 7 the joint torques ([`BalanceController::torques`]).
/// It owns every buffer it needs: a tick allocates nothing.
///
/// A tick is [`BalanceController::step`], or its three parts (timed separately by the
/// experiment): [`BalanceController::update`] (dynamics, task Jacobians, stabilizer),
/// [`BalanceController::solve_forces`] (FO) and [`BalanceController::solve_motion`] (MO).
/// See the crate docs for a whole loop.
#[derive(Debug)]
pub struct BalanceController {
    model: Model,
    task: Task,
    config: ControllerConfig,
    data: Data,
    inputs: Inputs,
    targets: Targets,
    stabilizer: Stabilizer,
    force: ForceStage,
    motion: MotionStage,
    wrench: SVector<f64, NF>,
    qdd: DVector<f64>,
    tau: DVector<f64>,
    residual: DVector<f64>,
}

impl BalanceController {
    /// The controller for `model`, `task` and `config`.
    pub fn new(model: &Model, task: &Task, config: ControllerConfig) -> Result<Self, ControlError> {
        task.validate(model).map_err(ControlError::Task)?;
        let layout = match config.formulation {
            Formulation::Paper => None,
            Formulation::Structured => {
                Some(Layout::of(model, task).ok_or(ControlError::NoLegStructure)?)
            }
        };
        let nv = model.nv();
        let inputs = Inputs::new(model, task);
        let w = config.weights;
        let force =
            match config.row {
                Row::PinvPinv | Row::PinvQp => ForceStage::Pinv(FoPinv::new(task.sole.half_width)),
                Row::QpPinv | Row::QpQp => ForceStage::Qp(Box::new(FoQp::new(
                    model,
                    task,
                    &inputs,
                    w,
                    config.contact,
                    config.formulation,
                ))),
                Row::NonSequential => ForceStage::NonSequential(Box::new(NonSequential::new(
                    model,
                    task,
                    &inputs,
                    w,
                    config.contact,
                ))),
                Row::QpJsid => ForceStage::Qp(Box::new(FoQp::new(
                    model,
                    task,
                    &inputs,
                    w,
                    config.contact,
                    config.formulation,
                ))),
                Row::CompleteDynamics => ForceStage::CompleteDynamics(Box::new(
                    CompleteDynamics::new(model, task, &inputs, w, config.contact),
                )),
            };
        let motion = match config.row {
            Row::PinvPinv | Row::QpPinv => {
                MotionStage::Pinv(Box::new(MoPinv::new(nv, config.pinv, layout.as_ref())))
            }
            Row::PinvQp | Row::QpQp => MotionStage::Qp(Box::new(MoQp::new(nv, w, layout.as_ref()))),
            Row::QpJsid => MotionStage::Jsid(Box::new(Jsid::new(&inputs, w))),
            Row::NonSequential | Row::CompleteDynamics => MotionStage::InForceStage,
        };
        Ok(BalanceController {
            model: model.clone(),
            task: *task,
            config,
            data: Data::new(model),
            inputs,
            targets: Targets::new(nv),
            stabilizer: Stabilizer::new(config.gains),
            force,
            motion,
            wrench: SVector::zeros(),
            qdd: DVector::zeros(nv),
            tau: DVector::zeros(nv - 6),
            residual: DVector::zeros(nv),
        })
    }

    /// One tick: [`update`](Self::update), [`solve_forces`](Self::solve_forces),
    /// [`solve_motion`](Self::solve_motion). Returns the accelerations and the wrenches
    /// `[F_R; F_L]` (each foot's, in its sole frame about the sole centre).
    pub fn step(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        references: &References,
    ) -> Result<(&DVector<f64>, &SVector<f64, NF>), ControlError> {
        self.update(q, qd, references)?;
        self.solve_forces()?;
        self.solve_motion()?;
        Ok((&self.qdd, &self.wrench))
    }

    /// The dynamics and the task Jacobians at `(q, qd)`, and the stabilizer's targets for
    /// `references`.
    pub fn update(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        references: &References,
    ) -> Result<(), ControlError> {
        let model = &self.model;
        for (what, got, want) in [("q", q.len(), model.nq()), ("qd", qd.len(), model.nv())] {
            if got != want {
                return Err(ControlError::InputLength { what, got, want });
            }
        }
        if !q.iter().all(|v| v.is_finite()) {
            return Err(ControlError::NotFinite { what: "q" });
        }
        if !qd.iter().all(|v| v.is_finite()) {
            return Err(ControlError::NotFinite { what: "qd" });
        }
        if references.posture.len() != model.n_joints() {
            return Err(ControlError::InputLength {
                what: "the posture reference",
                got: references.posture.len(),
                want: model.n_joints(),
            });
        }
        if !references.is_valid() {
            return Err(ControlError::NotFinite {
                what: "the references (or the CoM reference is not above the feet)",
            });
        }
        let quat = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        if !(quat > 1e-9) {
            return Err(ControlError::NotFinite {
                what: "q (the base quaternion is zero)",
            });
        }
        compute_all(model, &mut self.data, q, qd);
        self.inputs.fill(model, &self.data, &self.task, q, qd);
        if self.config.row.torque_controlled() {
            mass_matrix_after_compute_all(model, &mut self.data);
            self.inputs.fill_full_dynamics(&self.data);
        }
        self.stabilizer
            .update(references, &self.inputs, &mut self.targets);
        Ok(())
    }

    /// The force optimization (FO) for the last [`update`](Self::update); the one QP of rows
    /// 5 and 7 (wrenches and accelerations, and row 7's torques) runs here.
    pub fn solve_forces(&mut self) -> Result<(), ControlError> {
        let (inp, tgt) = (&self.inputs, &self.targets);
        match &mut self.force {
            ForceStage::Pinv(c) => {
                c.solve(inp, tgt)?;
                self.wrench = *c.wrench();
            }
            ForceStage::Qp(c) => {
                c.solve(inp, tgt)?;
                self.wrench = *c.wrench();
            }
            ForceStage::NonSequential(c) => {
                c.solve(inp, tgt)?;
                self.wrench = *c.wrench();
                self.qdd.copy_from(c.qdd());
            }
            ForceStage::CompleteDynamics(c) => {
                c.solve(inp, tgt)?;
                self.wrench = *c.wrench();
                self.qdd.copy_from(c.qdd());
                self.tau.copy_from(c.tau());
            }
        }
        Ok(())
    }

    /// The motion optimization (MO) for the last wrenches: MO-pinv, MO-QP or row 6's JSID QP
    /// (nothing in rows 5 and 7).
    pub fn solve_motion(&mut self) -> Result<(), ControlError> {
        let (inp, tgt) = (&self.inputs, &self.targets);
        match &mut self.motion {
            MotionStage::Pinv(c) => {
                c.solve(inp, tgt, &self.wrench)?;
                self.qdd.copy_from(c.qdd());
            }
            MotionStage::Qp(c) => {
                c.solve(inp, tgt, &self.wrench)?;
                self.qdd.copy_from(c.qdd());
            }
            MotionStage::Jsid(c) => {
                c.solve(inp, tgt, &self.wrench)?;
                self.qdd.copy_from(c.qdd());
                self.tau.copy_from(c.tau());
            }
            MotionStage::InForceStage => {}
        }
        if !self.qdd.iter().all(|v| v.is_finite())
            || !self.wrench.iter().all(|v| v.is_finite())
            || !self.tau.iter().all(|v| v.is_finite())
        {
            return Err(ControlError::NotFinite {
                what: "the controller's output (a degenerate state)",
            });
        }
        Ok(())
    }

    /// The last accelerations.
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }
    /// The last wrenches `[F_R; F_L]`.
    pub fn wrench(&self) -> &SVector<f64, NF> {
        &self.wrench
    }
    /// The joint torques (velocity-column order, one per joint): in rows 6 and 7 the QP's,
    /// after every step; in rows 1-5 those that the step's accelerations and wrenches imply
    /// by the joint rows of the equation of motion (the paper's (4)), after
    /// [`evaluate_dynamics`](Self::evaluate_dynamics) (zero before).
    pub fn torques(&self) -> &DVector<f64> {
        &self.tau
    }
    /// For the last step: in rows 1-5 the torques of (4) (into [`torques`](Self::torques));
    /// in every row the residual of the equation of motion,
    /// `M qdd + b + g - S^T tau - J_c^T F` (into
    /// [`dynamics_residual`](Self::dynamics_residual)). Rows 1-5 compute the mass matrix
    /// here (rows 6 and 7 have it from the step). Allocates nothing.
    pub fn evaluate_dynamics(&mut self) {
        if !self.config.row.torque_controlled() {
            mass_matrix_after_compute_all(&self.model, &mut self.data);
            self.inputs.fill_full_dynamics(&self.data);
        }
        joint_space_residual(&self.inputs, &self.qdd, &self.wrench, &mut self.residual);
        let nv = self.residual.len();
        if self.config.row.torque_controlled() {
            for j in 6..nv {
                self.residual[j] -= self.tau[j - 6];
            }
        } else {
            for j in 6..nv {
                self.tau[j - 6] = self.residual[j];
                self.residual[j] = 0.0;
            }
        }
    }
    /// The residual of the equation of motion of the last
    /// [`evaluate_dynamics`](Self::evaluate_dynamics) (nv): its first six entries are the
    /// momentum residual `A_B qdd + C_B + G_B - P_c F`, the others the joint rows (zero in rows
    /// 1-5, where the torques are defined by them).
    pub fn dynamics_residual(&self) -> &DVector<f64> {
        &self.residual
    }
    /// The largest excess of a torque over its joint's limit, `max_j (|tau_j| - effort_j)^+`
    /// (N m), for the last [`torques`](Self::torques).
    pub fn torque_limit_violation(&self) -> f64 {
        self.tau
            .iter()
            .zip(self.inputs.effort.iter())
            .map(|(t, e)| (t.abs() - e).max(0.0))
            .fold(0.0, f64::max)
    }
    /// Foot `k`'s last wrench.
    pub fn foot_wrench(&self, k: usize) -> Vector6<f64> {
        self.wrench.fixed_rows::<6>(6 * k).into_owned()
    }
    /// The inputs of the last update (dynamics, Jacobians, state).
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    /// The targets of the last update.
    pub fn targets(&self) -> &Targets {
        &self.targets
    }
    /// The stabilizer (its gains, and the last CMP).
    pub fn stabilizer(&self) -> &Stabilizer {
        &self.stabilizer
    }
    /// The dynamics workspace of the last update.
    pub fn data(&self) -> &Data {
        &self.data
    }
    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }
    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }
    /// The QPs this row solves, with their last problems and answers (none in row 1).
    pub fn qps(&self) -> impl Iterator<Item = &QpStage> {
        let fo = match &self.force {
            ForceStage::Qp(c) => Some(c.qp()),
            ForceStage::NonSequential(c) => Some(c.qp()),
            ForceStage::CompleteDynamics(c) => Some(c.qp()),
            ForceStage::Pinv(_) => None,
        };
        let mo = match &self.motion {
            MotionStage::Qp(c) => Some(c.qp()),
            MotionStage::Jsid(c) => Some(c.qp()),
            _ => None,
        };
        fo.into_iter().chain(mo)
    }
    /// The references that hold the robot where it is at `q` (at rest): a starting point
    /// for a control loop's references.
    pub fn hold(&mut self, q: &DVector<f64>) -> Result<References, ControlError> {
        let qd = DVector::zeros(self.model.nv());
        if q.len() != self.model.nq() {
            return Err(ControlError::InputLength {
                what: "q",
                got: q.len(),
                want: self.model.nq(),
            });
        }
        compute_all(&self.model, &mut self.data, q, &qd);
        self.inputs
            .fill(&self.model, &self.data, &self.task, q, &qd);
        Ok(References::hold(&self.inputs))
    }
}
