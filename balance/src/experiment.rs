//! The CoM-shift experiment of Table 3 (docs/balance.md, "The experiment").
//!
//! A position-controlled robot: at every control period the [`BalanceController`] of one
//! [`Row`] turns the state into accelerations `qdd`, which are integrated by semi-implicit
//! Euler (`qd += qdd dt`, then `q = q (+) qd dt` with the base on SE(3),
//! [`crate::integrate_into`]). No contact physics: the wrenches are what the controllers
//! chose. The references hold the initial soles, hands, base orientation and posture, and
//! move the CoM along a [`ComShift`].
//!
//! Timing ([`StepTiming`], `std::time::Instant`, at every step):
//! - `dynamics`: [`BalanceController::update`] (dynamics, task Jacobians, stabilizer);
//! - `fo`: FO formulate + solve; `mo`: MO formulate + solve (row 6: the JSID QP); the one
//!   QP of rows 5 and 7 is under `fo` and counted as `all` (its `mo` is 0).
//!
//! Rows 6 and 7 are torque controllers; here their accelerations are integrated like the
//! others' (the torques are checked against a physics engine by the Python package's MuJoCo
//! run). Every row's torques are recorded: rows 1-5 those that their accelerations and
//! wrenches imply by (4) ([`BalanceController::evaluate_dynamics`], outside the timed
//! parts).
//!
//! A step allocates nothing (see the allocation test).

use crate::contact::{cop, ContactModel};
pub use crate::controllers::Row;
use crate::controllers::{
    BalanceController, ControlError, ControllerConfig, Formulation, MoPinvGains, Weights, NF,
};
use crate::dynamics::integrate_into;
use crate::model::Model;
use crate::reference::{ComShift, Gains, References};
use crate::spatial::{log3, Se3};
use crate::task::{Layout, Task};
use nalgebra::{DVector, SVector, Vector3};
use std::time::Instant;

/// Everything the experiment is parameterized by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Cost weights.
    pub weights: Weights,
    /// Friction and contact rows.
    pub contact: ContactModel,
    /// Stabilizer gains.
    pub gains: Gains,
    /// The CoM motion.
    pub motion: ComShift,
    /// MO-pinv's damping.
    pub pinv: MoPinvGains,
    /// The problems' form.
    pub formulation: Formulation,
    /// Control period (s).
    pub dt: f64,
    /// Simulated time (s).
    pub duration: f64,
}

impl Config {
    /// The default weights (`W_theta = 1e-4 I`), `mu = 0.5`, the paper's 35 mm shift over
    /// 2 s, 3 s at 10 ms, the structured formulation where the robot allows it.
    pub fn default_for(model: &Model, task: &Task) -> Self {
        Config {
            weights: Weights::default_for_mass(model.total_mass()),
            contact: ContactModel::default(),
            gains: Gains::default(),
            motion: ComShift::default(),
            pinv: MoPinvGains::default(),
            formulation: if Layout::of(model, task).is_some() {
                Formulation::Structured
            } else {
                Formulation::Paper
            },
            dt: 0.01,
            duration: 3.0,
        }
    }

    /// The paper's weights as printed (`W_theta = I`).
    pub fn paper_for(model: &Model, task: &Task) -> Self {
        Config {
            weights: Weights::paper_for_mass(model.total_mass()),
            ..Self::default_for(model, task)
        }
    }

    /// Number of control steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// The controller configuration for `row`.
    pub fn controller(&self, row: Row) -> ControllerConfig {
        ControllerConfig {
            row,
            weights: self.weights,
            contact: self.contact,
            gains: self.gains,
            pinv: self.pinv,
            formulation: self.formulation,
        }
    }
}

/// Time of one step's parts (ns).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTiming {
    /// Dynamics, task Jacobians and stabilizer.
    pub dynamics_ns: u64,
    /// FO (row 5: the one QP).
    pub fo_ns: u64,
    /// MO.
    pub mo_ns: u64,
}

/// What one step did, measured outside the timed parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepRecord {
    /// Time at the start of the step.
    pub t: f64,
    /// The parts' times.
    pub timing: StepTiming,
    /// The CoM.
    pub com: Vector3<f64>,
    /// The CoM reference.
    pub com_ref: Vector3<f64>,
    /// The wrenches `[F_R; F_L]` (sole frames).
    pub wrench: SVector<f64, NF>,
    /// CoP of each foot in its sole frame (NaN when unloaded).
    pub cop: [[f64; 2]; 2],
    /// `|P_c F - F_B^ref|_inf`.
    pub wrench_residual: f64,
    /// `|A_B qdd + C_B + G_B - P_c F|_inf`.
    pub momentum_residual: f64,
    /// Worst friction-pyramid violation of the two feet (N).
    pub friction_violation: f64,
    /// Largest sole displacement from its initial placement (m).
    pub foot_drift: f64,
    /// Largest sole rotation from its initial placement (rad).
    pub foot_rotation_drift: f64,
    /// Largest excess of a joint torque over its limit (N m).
    pub torque_limit_violation: f64,
    /// `|M qdd + b + g - S^T tau - J_c^T F|_inf`.
    pub dynamics_residual: f64,
    /// QP iterations of FO (or the one QP).
    pub fo_iterations: usize,
    /// QP iterations of MO.
    pub mo_iterations: usize,
}

/// The robot, its state, the references and the controller of one row.
pub struct Simulation {
    /// The configuration.
    pub config: Config,
    /// The row's controller.
    pub controller: BalanceController,
    /// The configuration.
    pub q: DVector<f64>,
    /// The velocity.
    pub qd: DVector<f64>,
    qd_next: DVector<f64>,
    dq: DVector<f64>,
    q_next: DVector<f64>,
    /// Time (s).
    pub t: f64,
    /// The references of the current step (the CoM part follows [`Config::motion`]).
    pub references: References,
    /// The CoM motion (starts at the initial CoM).
    pub motion: ComShift,
    com0: Vector3<f64>,
    feet0: [Se3; 2],
}

impl Simulation {
    /// The robot at `q0`, at rest, `t = 0`, controlled by `row`.
    pub fn new(
        model: &Model,
        task: &Task,
        q0: &DVector<f64>,
        config: Config,
        row: Row,
    ) -> Result<Simulation, ControlError> {
        let mut controller = BalanceController::new(model, task, config.controller(row))?;
        let references = controller.hold(q0)?;
        let com0 = references.com;
        let feet0 = references.feet;
        let nv = model.nv();
        Ok(Simulation {
            config,
            controller,
            q: q0.clone(),
            qd: DVector::zeros(nv),
            qd_next: DVector::zeros(nv),
            dq: DVector::zeros(nv),
            q_next: q0.clone(),
            t: 0.0,
            references,
            motion: config.motion,
            com0,
            feet0,
        })
    }

    /// One control step: the references at `t`, the controller (each part timed), the
    /// metrics of the step, then integration to `t + dt`. Allocates nothing.
    pub fn step(&mut self) -> Result<StepRecord, ControlError> {
        let timing = self.control()?;
        self.controller.evaluate_dynamics();
        let record = self.observe(timing);
        // Semi-implicit Euler.
        let dt = self.config.dt;
        self.qd_next.copy_from(&self.qd);
        self.qd_next.axpy(dt, self.controller.qdd(), 1.0);
        std::mem::swap(&mut self.qd, &mut self.qd_next);
        self.dq.copy_from(&self.qd);
        self.dq *= dt;
        integrate_into(self.controller.model(), &self.q, &self.dq, &mut self.q_next);
        std::mem::swap(&mut self.q, &mut self.q_next);
        self.t += dt;
        Ok(record)
    }

    /// The controller part of a step at the current state, without integration; the
    /// wrenches and accelerations are then in the controller. Returns the timing.
    pub fn control(&mut self) -> Result<StepTiming, ControlError> {
        let (c, cd, cdd) = self.motion.at(&self.com0, self.t);
        self.references.com = c;
        self.references.com_velocity = cd;
        self.references.com_acceleration = cdd;
        let t0 = Instant::now();
        self.controller
            .update(&self.q, &self.qd, &self.references)?;
        let t1 = Instant::now();
        self.controller.solve_forces()?;
        let t2 = Instant::now();
        self.controller.solve_motion()?;
        let t3 = Instant::now();
        Ok(StepTiming {
            dynamics_ns: (t1 - t0).as_nanos() as u64,
            fo_ns: (t2 - t1).as_nanos() as u64,
            mo_ns: (t3 - t2).as_nanos() as u64,
        })
    }

    fn observe(&self, timing: StepTiming) -> StepRecord {
        let ctl = &self.controller;
        let inp = ctl.inputs();
        let wrench = *ctl.wrench();
        let pf = inp.p_c * wrench;
        let wrench_residual = (pf - ctl.targets().wrench).amax();
        let qdd = ctl.qdd();
        let mut ab_qdd = nalgebra::Vector6::zeros();
        for c in 0..qdd.len() {
            ab_qdd += inp.a_b.fixed_view::<6, 1>(0, c) * qdd[c];
        }
        let momentum_residual = (ab_qdd + inp.c_b + inp.g_b - pf).amax();
        let contact = &ctl.config().contact;
        let mut friction_violation: f64 = 0.0;
        let mut cops = [[f64::NAN; 2]; 2];
        let (mut drift, mut rot_drift): (f64, f64) = (0.0, 0.0);
        for k in 0..2 {
            let f = &wrench.as_slice()[6 * k..6 * k + 6];
            friction_violation = friction_violation.max(contact.pyramid_violation(f));
            if let Some((x, y)) = cop(f) {
                cops[k] = [x, y];
            }
            let s = &inp.feet[k];
            let s0 = &self.feet0[k];
            drift = drift.max((s.translation - s0.translation).norm());
            rot_drift = rot_drift.max(log3(&(s0.rotation.transpose() * s.rotation)).norm());
        }
        let mut its = ctl.qps().map(|q| q.iterations());
        let (fo_iterations, mo_iterations) = match ctl.config().row {
            Row::PinvQp => (0, its.next().unwrap_or(0)),
            _ => (its.next().unwrap_or(0), its.next().unwrap_or(0)),
        };
        let last = &ctl.stabilizer().last;
        let torque_limit_violation = ctl.torque_limit_violation();
        let dynamics_residual = ctl.dynamics_residual().amax();
        StepRecord {
            t: self.t,
            timing,
            com: last.com,
            com_ref: last.com_ref,
            wrench,
            cop: cops,
            wrench_residual,
            momentum_residual,
            friction_violation,
            foot_drift: drift,
            foot_rotation_drift: rot_drift,
            torque_limit_violation,
            dynamics_residual,
            fo_iterations,
            mo_iterations,
        }
    }

    /// The CoM of the current state (runs the kinematics).
    pub fn com_now(&mut self) -> Vector3<f64> {
        let q = self.q.clone();
        match self.controller.hold(&q) {
            Ok(r) => r.com,
            Err(_) => Vector3::repeat(f64::NAN),
        }
    }

    /// The final CoM target.
    pub fn com_target(&self) -> Vector3<f64> {
        self.com0 + self.motion.shift
    }
}

/// max / average / median / 99th percentile of a sample (us).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    pub max: f64,
    pub avg: f64,
    pub median: f64,
    pub p99: f64,
}

impl Stats {
    /// Of samples in nanoseconds, reported in microseconds.
    pub fn of_ns(samples: &mut [u64]) -> Stats {
        if samples.is_empty() {
            return Stats::default();
        }
        samples.sort_unstable();
        let n = samples.len();
        let us = |v: u64| v as f64 * 1e-3;
        let pick = |p: f64| us(samples[((p * (n - 1) as f64).round() as usize).min(n - 1)]);
        Stats {
            max: us(samples[n - 1]),
            avg: samples.iter().map(|&v| v as f64).sum::<f64>() / n as f64 * 1e-3,
            median: pick(0.5),
            p99: pick(0.99),
        }
    }
}

/// The timings of a row (over all runs and steps).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowTiming {
    pub fo: Stats,
    pub mo: Stats,
    pub all: Stats,
    pub dynamics: Stats,
}

/// The task metrics of a row (docs/balance.md, "The experiment").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    pub com_error_final_m: f64,
    pub com_error_max_after_2_5s_m: f64,
    pub foot_drift_max_m: f64,
    pub foot_rotation_drift_max_rad: f64,
    pub friction_violation_max_n: f64,
    pub wrench_residual_max: f64,
    pub momentum_residual_max: f64,
    /// Largest excess of a joint torque over its `effort` limit (N m).
    pub torque_limit_violation_max_nm: f64,
    /// Largest `|M qdd + b + g - S^T tau - J_c^T F|_inf`; in rows 1-5 the joint rows define
    /// the torques, so this is the momentum residual.
    pub dynamics_residual_max: f64,
    pub qp_iterations_max: usize,
}

/// One row's results.
#[derive(Clone, Debug)]
pub struct RowResult {
    pub row: Row,
    pub runs: usize,
    pub timing: RowTiming,
    pub metrics: Metrics,
    /// The steps of the first run.
    pub records: Vec<StepRecord>,
    /// The joint names, in the torques' order.
    pub joint_names: Vec<String>,
    /// The joint torques of every step of the first run (N m), row-major: step `k`'s are
    /// `torques[k * n_joints..(k + 1) * n_joints]`.
    pub torques: Vec<f64>,
    /// The largest `|tau_j|` per joint over the first run (N m).
    pub torque_max_abs: Vec<f64>,
    /// The final configuration and CoM of the first run.
    pub final_q: DVector<f64>,
    pub final_com: Vector3<f64>,
    pub com_target: Vector3<f64>,
}

/// A failed run: which row, at which time, and why.
#[derive(Clone, Debug)]
pub struct RunError {
    pub row: Row,
    pub t: f64,
    pub error: ControlError,
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "row {} at t = {:.2} s: {}",
            self.row.number(),
            self.t,
            self.error
        )
    }
}

impl std::error::Error for RunError {}

/// Runs `row` `runs` times (at least once) over the whole motion; `on_step` sees the
/// simulation and the record after every step of the first run (before integration the
/// controllers still hold that step's problem).
pub fn run_row_with(
    model: &Model,
    task: &Task,
    q0: &DVector<f64>,
    config: &Config,
    row: Row,
    runs: usize,
    on_step: &mut dyn FnMut(&Simulation, &StepRecord),
) -> Result<RowResult, RunError> {
    let steps = config.steps();
    let runs = runs.max(1);
    let mut fo = Vec::with_capacity(steps * runs);
    let mut mo = Vec::with_capacity(steps * runs);
    let mut all = Vec::with_capacity(steps * runs);
    let mut dynamics = Vec::with_capacity(steps * runs);
    let mut records = Vec::with_capacity(steps);
    let nj = model.n_joints();
    let mut torques = Vec::with_capacity(steps * nj);
    let mut final_q = DVector::zeros(0);
    let mut final_com = Vector3::zeros();
    let mut com_target = Vector3::zeros();
    for run in 0..runs {
        let mut sim = Simulation::new(model, task, q0, *config, row).map_err(|error| RunError {
            row,
            t: 0.0,
            error,
        })?;
        for _ in 0..steps {
            let t = sim.t;
            let rec = sim.step().map_err(|error| RunError { row, t, error })?;
            let tm = rec.timing;
            fo.push(tm.fo_ns);
            mo.push(tm.mo_ns);
            all.push(tm.fo_ns + tm.mo_ns);
            dynamics.push(tm.dynamics_ns);
            if run == 0 {
                on_step(&sim, &rec);
                records.push(rec);
                torques.extend_from_slice(sim.controller.torques().as_slice());
            }
        }
        if run == 0 {
            final_com = sim.com_now();
            final_q = sim.q.clone();
            com_target = sim.com_target();
        }
    }
    let mut metrics = Metrics {
        com_error_final_m: (final_com - com_target).norm(),
        ..Metrics::default()
    };
    for r in &records {
        let m = &mut metrics;
        if r.t >= config.duration - 0.5 - 1e-9 {
            m.com_error_max_after_2_5s_m = m
                .com_error_max_after_2_5s_m
                .max((r.com - com_target).norm());
        }
        m.foot_drift_max_m = m.foot_drift_max_m.max(r.foot_drift);
        m.foot_rotation_drift_max_rad = m.foot_rotation_drift_max_rad.max(r.foot_rotation_drift);
        m.friction_violation_max_n = m.friction_violation_max_n.max(r.friction_violation);
        m.wrench_residual_max = m.wrench_residual_max.max(r.wrench_residual);
        m.momentum_residual_max = m.momentum_residual_max.max(r.momentum_residual);
        m.torque_limit_violation_max_nm = m
            .torque_limit_violation_max_nm
            .max(r.torque_limit_violation);
        m.dynamics_residual_max = m.dynamics_residual_max.max(r.dynamics_residual);
        m.qp_iterations_max = m
            .qp_iterations_max
            .max(r.fo_iterations)
            .max(r.mo_iterations);
    }
    metrics.com_error_max_after_2_5s_m = metrics
        .com_error_max_after_2_5s_m
        .max(metrics.com_error_final_m);
    let mut torque_max_abs = vec![0.0f64; nj];
    for step in torques.chunks_exact(nj.max(1)) {
        for (m, t) in torque_max_abs.iter_mut().zip(step) {
            *m = m.max(t.abs());
        }
    }
    let nonseq = row.one_qp();
    let timing = RowTiming {
        fo: if nonseq {
            Stats::default()
        } else {
            Stats::of_ns(&mut fo)
        },
        mo: if nonseq {
            Stats::default()
        } else {
            Stats::of_ns(&mut mo)
        },
        all: Stats::of_ns(&mut all),
        dynamics: Stats::of_ns(&mut dynamics),
    };
    Ok(RowResult {
        row,
        runs,
        timing,
        metrics,
        records,
        joint_names: model.joint_names().to_vec(),
        torques,
        torque_max_abs,
        final_q,
        final_com,
        com_target,
    })
}

/// [`run_row_with`] without a per-step hook.
pub fn run_row(
    model: &Model,
    task: &Task,
    q0: &DVector<f64>,
    config: &Config,
    row: Row,
    runs: usize,
) -> Result<RowResult, RunError> {
    run_row_with(model, task, q0, config, row, runs, &mut |_, _| {})
}
