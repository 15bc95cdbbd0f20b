//! The CoM-shift experiment of Table 3 (balance.md sec. 6).
//!
//! A position-controlled robot: at every control period the controllers of one [`Row`] turn
//! the state into accelerations `qdd`, which are integrated by semi-implicit Euler
//! (`qd += qdd dt`, then `q = q (+) qd dt` with the base on SE(3), [`crate::integrate_into`]).
//! No contact physics: the wrenches are what the controllers chose.
//!
//! Timing ([`StepTiming`], `std::time::Instant`, at every step):
//! - `dynamics`: [`crate::compute_all`], the copy into [`Inputs`] and the references;
//! - `fo`: FO formulate + solve; `mo`: MO formulate + solve; row 5's one QP is under `fo`
//!   and counted as `all` (its `mo` is 0).
//!
//! A step allocates nothing (see the allocation test).

use crate::contact::{cop, ContactModel};
use crate::controllers::{
    ControlError, FoPinv, FoQp, Inputs, MoPinv, MoPinvGains, MoQp, NonSequential, Targets, Weights,
    NF, NV,
};
use crate::dynamics::{compute_all, initial_posture, integrate_into, Data};
use crate::model::{Model, ModelError};
use crate::reference::{ComShift, Gains, Reference};
use crate::spatial::log3;
use nalgebra::{DVector, SVector, Vector3};
use std::time::Instant;

/// The five rows of Table 3.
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
}

impl Row {
    /// All rows, in the paper's order.
    pub const ALL: [Row; 5] = [
        Row::PinvPinv,
        Row::QpPinv,
        Row::PinvQp,
        Row::QpQp,
        Row::NonSequential,
    ];

    /// The paper's row number (1-5).
    pub fn number(self) -> usize {
        match self {
            Row::PinvPinv => 1,
            Row::QpPinv => 2,
            Row::PinvQp => 3,
            Row::QpQp => 4,
            Row::NonSequential => 5,
        }
    }

    /// `"pinv"`, `"qp"` or `"nonseq"`.
    pub fn fo(self) -> &'static str {
        match self {
            Row::PinvPinv | Row::PinvQp => "pinv",
            Row::QpPinv | Row::QpQp => "qp",
            Row::NonSequential => "nonseq",
        }
    }

    /// `"pinv"`, `"qp"` or `"nonseq"`.
    pub fn mo(self) -> &'static str {
        match self {
            Row::PinvPinv | Row::QpPinv => "pinv",
            Row::PinvQp | Row::QpQp => "qp",
            Row::NonSequential => "nonseq",
        }
    }

    /// Whether the wrenches come from a QP (with friction rows).
    pub fn wrench_qp(self) -> bool {
        matches!(self, Row::QpPinv | Row::QpQp | Row::NonSequential)
    }
}

/// Everything the experiment is parameterized by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    pub weights: Weights,
    pub contact: ContactModel,
    pub gains: Gains,
    pub motion: ComShift,
    pub pinv: MoPinvGains,
    /// Elbow bend of the initial posture [rad] (see [`experiment_posture`]).
    pub elbow_bend: f64,
    /// Control period [s].
    pub dt: f64,
    /// Simulated time [s].
    pub duration: f64,
}

impl Config {
    /// The default weights (`W_theta = 1e-4 I`), `mu = 0.5`, 3 s at 10 ms.
    pub fn default_for(model: &Model) -> Self {
        Config {
            weights: Weights::default_for_mass(model.total_mass()),
            contact: ContactModel::new(crate::contact::DEFAULT_FRICTION, model.sole_geometry()),
            gains: Gains::default(),
            motion: ComShift::default(),
            pinv: MoPinvGains::default(),
            elbow_bend: EXPERIMENT_ELBOW_BEND,
            dt: 0.01,
            duration: 3.0,
        }
    }

    /// The paper's weights as printed (`W_theta = I`).
    pub fn paper_for(model: &Model) -> Self {
        Config {
            weights: Weights::paper_for_mass(model.total_mass()),
            ..Self::default_for(model)
        }
    }

    /// Number of control steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }
}

/// Elbow bend of the experiment's initial posture [rad].
///
/// The hands hold their initial world positions while the CoM (and with it the shoulders)
/// moves 35 mm sideways. With the model's default posture (elbows bent 0.5 rad) the hands are
/// at 97 % of the arms' reach and the shift takes them out of reach: the QP rows, whose hand
/// rows are hard, drive the elbows through the straight-arm singularity. At 1.2 rad the
/// shifted shoulder-hand distance stays at about 90 % of the reach.
pub const EXPERIMENT_ELBOW_BEND: f64 = 1.2;

/// [`initial_posture`] with the elbows bent by `elbow_bend` instead, the hip and ankle pitch
/// corrected (soles flat, upright base) so that the CoM is again above the midpoint of the sole
/// centres, and the base placed so that the soles lie on z = 0 with their midpoint at the
/// origin.
pub fn experiment_posture(model: &Model, elbow_bend: f64) -> Result<DVector<f64>, ModelError> {
    let mut q = initial_posture(model)?;
    let idx = |n: &str| model.joint_index(n);
    let elbows = [idx("r_elbow_pitch").ok(), idx("l_elbow_pitch").ok()];
    let hips = [idx("r_hip_pitch")?, idx("l_hip_pitch")?];
    let ankles = [idx("r_ankle_pitch")?, idx("l_ankle_pitch")?];
    for e in elbows.into_iter().flatten() {
        q[7 + e] = -elbow_bend;
    }
    let mut data = Data::new(model);
    let qd = DVector::zeros(model.nv());
    // Offset of the CoM from the soles' midpoint (x) for a hip-pitch change d; the ankles
    // compensate so that the soles stay flat.
    let mut offset = |q: &mut DVector<f64>, d: f64| -> (f64, Vector3<f64>) {
        for k in 0..2 {
            q[7 + hips[k]] += d;
            q[7 + ankles[k]] -= d;
        }
        compute_all(model, &mut data, q, &qd);
        let mid = (data.sole_placement(0).translation + data.sole_placement(1).translation) * 0.5;
        (data.com().x - mid.x, mid)
    };
    let (mut f0, _) = offset(&mut q, 0.0);
    let mut step = 0.01;
    for _ in 0..30 {
        let (f1, _) = offset(&mut q, step);
        if f1.abs() < 1e-13 || (f1 - f0).abs() < 1e-300 {
            break;
        }
        let next = -f1 * step / (f1 - f0);
        f0 = f1;
        step = next;
    }
    let (_, mid) = offset(&mut q, 0.0);
    q[0] -= mid.x;
    q[1] -= mid.y;
    q[2] -= mid.z;
    Ok(q)
}

/// Time of one step's parts [ns].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTiming {
    pub dynamics_ns: u64,
    pub fo_ns: u64,
    pub mo_ns: u64,
}

/// What one step did, measured outside the timed parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepRecord {
    pub t: f64,
    pub timing: StepTiming,
    pub com: Vector3<f64>,
    pub com_ref: Vector3<f64>,
    /// The wrenches `[F_R; F_L]` (sole frames).
    pub wrench: SVector<f64, NF>,
    /// CoP of each foot in its sole frame (NaN when unloaded).
    pub cop: [[f64; 2]; 2],
    /// `|P_c F - F_B^ref|_inf`.
    pub wrench_residual: f64,
    /// `|A_B qdd + C_B + G_B - P_c F|_inf`.
    pub momentum_residual: f64,
    /// Worst friction-pyramid violation of the two feet [N].
    pub friction_violation: f64,
    /// Largest sole displacement from its initial placement [m] and rotation [rad].
    pub foot_drift: f64,
    pub foot_rotation_drift: f64,
    /// QP iterations (FO + MO, or the one QP).
    pub fo_iterations: usize,
    pub mo_iterations: usize,
}

/// The robot, its state and all five controllers (each row uses two of them, or the one).
pub struct Simulation {
    pub model: Model,
    pub config: Config,
    pub data: Data,
    pub q: DVector<f64>,
    pub qd: DVector<f64>,
    qdd: DVector<f64>,
    dq: DVector<f64>,
    q_next: DVector<f64>,
    pub t: f64,
    pub inputs: Inputs,
    pub targets: Targets,
    pub reference: Reference,
    pub fo_qp: FoQp<8>,
    pub fo_pinv: FoPinv,
    pub mo_qp: MoQp,
    pub mo_pinv: MoPinv,
    pub nonseq: NonSequential<8>,
    /// The last step's wrenches and accelerations.
    pub wrench: SVector<f64, NF>,
    pub accel: SVector<f64, NV>,
}

impl Simulation {
    /// The robot at [`initial_posture`], at rest, `t = 0`.
    pub fn new(model: &Model, config: Config) -> Result<Box<Simulation>, ModelError> {
        let q = experiment_posture(model, config.elbow_bend)?;
        let qd = DVector::zeros(model.nv());
        let mut data = Data::new(model);
        compute_all(model, &mut data, &q, &qd);
        let mut inputs = Inputs::for_model(model);
        inputs.fill(&data, &q, &qd);
        let g = model.gravity().norm();
        let reference = Reference::new(&data, &inputs, config.gains, config.motion, g);
        let w = config.weights;
        Ok(Box::new(Simulation {
            model: model.clone(),
            config,
            qdd: DVector::zeros(model.nv()),
            dq: DVector::zeros(model.nv()),
            q_next: q.clone(),
            q,
            qd,
            data,
            t: 0.0,
            inputs,
            targets: Targets::default(),
            reference,
            fo_qp: FoQp::new(w, &config.contact),
            fo_pinv: FoPinv::new(config.contact.sole.half_width),
            mo_qp: MoQp::new(w),
            mo_pinv: MoPinv::new(config.pinv),
            nonseq: NonSequential::new(w, &config.contact),
            wrench: SVector::zeros(),
            accel: SVector::zeros(),
        }))
    }

    /// One control step of `row`: dynamics, references, FO, MO (each timed), the metrics of
    /// the step, then integration to `t + dt`. Allocates nothing.
    pub fn step(&mut self, row: Row) -> Result<StepRecord, ControlError> {
        let (timing, fo_it, mo_it) = self.control(row)?;
        let record = self.observe(timing, fo_it, mo_it);
        // Semi-implicit Euler.
        let dt = self.config.dt;
        for i in 0..NV {
            self.qdd[i] = self.accel[i];
        }
        self.qd.axpy(dt, &self.qdd, 1.0);
        self.dq.copy_from(&self.qd);
        self.dq *= dt;
        integrate_into(&self.model, &self.q, &self.dq, &mut self.q_next);
        std::mem::swap(&mut self.q, &mut self.q_next);
        self.t += dt;
        Ok(record)
    }

    /// The controller part of a step at the current state, without integration: dynamics and
    /// references, FO, MO; the wrenches and accelerations are then in [`Simulation::wrench`]
    /// and [`Simulation::accel`]. Returns the timing and the FO and MO QP iterations.
    pub fn control(&mut self, row: Row) -> Result<(StepTiming, usize, usize), ControlError> {
        let t0 = Instant::now();
        compute_all(&self.model, &mut self.data, &self.q, &self.qd);
        self.inputs.fill(&self.data, &self.q, &self.qd);
        self.reference
            .update(self.t, &self.data, &self.inputs, &mut self.targets);
        let t1 = Instant::now();
        let (inp, tgt) = (&self.inputs, &self.targets);
        let (mut fo_it, mut mo_it) = (0, 0);
        match row {
            Row::PinvPinv | Row::PinvQp => {
                self.fo_pinv.solve(inp, tgt)?;
                self.wrench = *self.fo_pinv.wrench();
            }
            Row::QpPinv | Row::QpQp => {
                self.fo_qp.solve(inp, tgt)?;
                self.wrench = *self.fo_qp.wrench();
                fo_it = self.fo_qp.iterations();
            }
            Row::NonSequential => {
                self.nonseq.solve(inp, tgt)?;
                self.wrench = *self.nonseq.wrench();
                self.accel = *self.nonseq.qdd();
                fo_it = self.nonseq.iterations();
            }
        }
        let t2 = Instant::now();
        match row {
            Row::PinvPinv | Row::QpPinv => {
                self.mo_pinv.solve(inp, tgt, &self.wrench)?;
                self.accel = *self.mo_pinv.qdd();
            }
            Row::PinvQp | Row::QpQp => {
                self.mo_qp.solve(inp, tgt, &self.wrench)?;
                self.accel = *self.mo_qp.qdd();
                mo_it = self.mo_qp.iterations();
            }
            Row::NonSequential => {}
        }
        let t3 = Instant::now();
        let timing = StepTiming {
            dynamics_ns: (t1 - t0).as_nanos() as u64,
            fo_ns: (t2 - t1).as_nanos() as u64,
            mo_ns: (t3 - t2).as_nanos() as u64,
        };
        Ok((timing, fo_it, mo_it))
    }

    fn observe(
        &self,
        timing: StepTiming,
        fo_iterations: usize,
        mo_iterations: usize,
    ) -> StepRecord {
        let inp = &self.inputs;
        let pf = inp.p_c * self.wrench;
        let wrench_residual = (pf - self.targets.wrench).amax();
        let momentum_residual = (inp.a_b * self.accel + inp.c_b + inp.g_b - pf).amax();
        let mut friction_violation: f64 = 0.0;
        let mut cops = [[f64::NAN; 2]; 2];
        let (mut drift, mut rot_drift): (f64, f64) = (0.0, 0.0);
        for k in 0..2 {
            let f = &self.wrench.as_slice()[6 * k..6 * k + 6];
            friction_violation = friction_violation.max(self.config.contact.pyramid_violation(f));
            if let Some((x, y)) = cop(f) {
                cops[k] = [x, y];
            }
            let s = self.data.sole_placement(k);
            let s0 = &self.reference.feet0()[k];
            drift = drift.max((s.translation - s0.translation).norm());
            rot_drift = rot_drift.max(log3(&(s0.rotation.transpose() * s.rotation)).norm());
        }
        StepRecord {
            t: self.t,
            timing,
            com: self.reference.last.com,
            com_ref: self.reference.last.com_ref,
            wrench: self.wrench,
            cop: cops,
            wrench_residual,
            momentum_residual,
            friction_violation,
            foot_drift: drift,
            foot_rotation_drift: rot_drift,
            fo_iterations,
            mo_iterations,
        }
    }

    /// The CoM of the current state (runs the kinematics).
    pub fn com_now(&mut self) -> Vector3<f64> {
        compute_all(&self.model, &mut self.data, &self.q, &self.qd);
        self.data.com()
    }
}

/// max / average / median / 99th percentile of a sample [us].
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

/// The task metrics of a row (balance.md sec. 5 and 7).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    pub com_error_final_m: f64,
    pub com_error_max_after_2_5s_m: f64,
    pub foot_drift_max_m: f64,
    pub foot_rotation_drift_max_rad: f64,
    pub friction_violation_max_n: f64,
    pub wrench_residual_max: f64,
    pub momentum_residual_max: f64,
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
    let mut final_q = DVector::zeros(0);
    let mut final_com = Vector3::zeros();
    let mut com_target = Vector3::zeros();
    for run in 0..runs {
        let mut sim = Simulation::new(model, *config).expect("the model has the humanoid's joints");
        for _ in 0..steps {
            let t = sim.t;
            let rec = sim.step(row).map_err(|error| RunError { row, t, error })?;
            let tm = rec.timing;
            fo.push(tm.fo_ns);
            mo.push(tm.mo_ns);
            all.push(tm.fo_ns + tm.mo_ns);
            dynamics.push(tm.dynamics_ns);
            if run == 0 {
                on_step(&sim, &rec);
                records.push(rec);
            }
        }
        if run == 0 {
            final_com = sim.com_now();
            final_q = sim.q.clone();
            com_target = sim.reference.com_target();
        }
    }
    let mut metrics = Metrics {
        com_error_final_m: (final_com - com_target).norm(),
        ..Metrics::default()
    };
    for r in &records {
        let m = &mut metrics;
        if r.t >= 2.5 - 1e-9 {
            m.com_error_max_after_2_5s_m = m
                .com_error_max_after_2_5s_m
                .max((r.com - com_target).norm());
        }
        m.foot_drift_max_m = m.foot_drift_max_m.max(r.foot_drift);
        m.foot_rotation_drift_max_rad = m.foot_rotation_drift_max_rad.max(r.foot_rotation_drift);
        m.friction_violation_max_n = m.friction_violation_max_n.max(r.friction_violation);
        m.wrench_residual_max = m.wrench_residual_max.max(r.wrench_residual);
        m.momentum_residual_max = m.momentum_residual_max.max(r.momentum_residual);
        m.qp_iterations_max = m
            .qp_iterations_max
            .max(r.fo_iterations)
            .max(r.mo_iterations);
    }
    metrics.com_error_max_after_2_5s_m = metrics
        .com_error_max_after_2_5s_m
        .max(metrics.com_error_final_m);
    let nonseq = row == Row::NonSequential;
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
        final_q,
        final_com,
        com_target,
    })
}

/// [`run_row_with`] without a per-step hook.
pub fn run_row(
    model: &Model,
    config: &Config,
    row: Row,
    runs: usize,
) -> Result<RowResult, RunError> {
    run_row_with(model, config, row, runs, &mut |_, _| {})
}
