//! MO-QP, problem (17): the generalized accelerations that realise the momentum rate of the
//! chosen wrenches while both feet stay put and both hands track their references.
//!
//! ```text
//! min_qdd  1/2 |A_B qdd + C_B + G_B - P_c F|^2_{W_SD} + 1/2 thd_dd^T W_theta thd_dd
//! s.t.     J_k qdd + Jdot_k qd = a_k^ref      (12 rows: feet, with drift correction)
//!          J_m qdd + Jdot_m qd = Vd_m^ref     (6 rows: hands)
//! ```
//!
//! Using `P_c F` (the admissible momentum rate of the wrenches actually chosen) rather than
//! `F_B^ref` is what the paper's (13)-(15) amount to.

use super::{
    view, write_motion_cost, write_motion_rows, ControlError, Inputs, QpController, Targets,
    Weights, NF, NV,
};
use nalgebra::{SVector, Vector6};
use qp_dual::{FixedProblem, FixedSolver, InitialActiveSet, WarmStart};

/// MO-QP on `FixedSolver<26, 18, 0>`.
#[derive(Clone, Debug)]
pub struct MoQp {
    qp: FixedProblem<NV, 18, 0>,
    solver: FixedSolver<NV, 18, 0>,
    weights: Weights,
    qdd: SVector<f64, NV>,
    iterations: usize,
}

impl MoQp {
    pub fn new(weights: Weights) -> Self {
        MoQp {
            qp: FixedProblem::default(),
            solver: FixedSolver::new(),
            weights,
            qdd: SVector::zeros(),
            iterations: 0,
        }
    }

    /// Writes the problem for this step, for the wrenches `wrench` (sole frames).
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets, wrench: &SVector<f64, NF>) {
        let rhs: Vector6<f64> = inputs.c_b + inputs.g_b - inputs.p_c * wrench;
        write_motion_cost(
            &mut self.qp.p,
            &mut self.qp.q,
            0,
            inputs,
            &rhs,
            &self.weights,
        );
        write_motion_rows(&mut self.qp.a, &mut self.qp.b, 0, 0, inputs, targets);
    }

    /// Formulates and solves; the accelerations are then in [`MoQp::qdd`].
    pub fn solve(
        &mut self,
        inputs: &Inputs,
        targets: &Targets,
        wrench: &SVector<f64, NF>,
    ) -> Result<(), ControlError> {
        self.formulate(inputs, targets, wrench);
        let warm = WarmStart {
            reuse_factorization: false,
            active_set: InitialActiveSet::Empty,
        };
        let sol = self
            .solver
            .solve_warm(&self.qp, &warm)
            .map_err(|error| ControlError {
                controller: "MO-QP",
                error,
            })?;
        self.qdd.copy_from_slice(sol.x);
        self.iterations = sol.iterations;
        Ok(())
    }

    /// The last accelerations.
    pub fn qdd(&self) -> &SVector<f64, NV> {
        &self.qdd
    }

    /// Active-set changes of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// The last problem.
    pub fn fixed_problem(&self) -> &FixedProblem<NV, 18, 0> {
        &self.qp
    }
}

impl QpController for MoQp {
    fn dims(&self) -> (usize, usize, usize) {
        (NV, 18, 0)
    }
    fn problem(&self) -> qp_dual::Problem<'_> {
        view(&self.qp)
    }
    fn solution(&self) -> qp_dual::Solution<'_> {
        self.solver.solution()
    }
}
