//! The non-sequential controller: one QP over `x = (F, qdd)` (38 variables).
//!
//! ```text
//! min_x  c_c(F) + c_CoP(F) + 1/2 |A_B qdd + C_B - L_B_dot^ref|^2_{W_SD}
//!        + 1/2 thd_dd^T W_theta thd_dd
//! s.t.   P_c F - A_B qdd = C_B + G_B           (6 rows: the spatial-dynamics equation)
//!        J_k qdd + Jdot_k qd = a_k^ref         (12 rows: feet)
//!        J_m qdd + Jdot_m qd = Vd_m^ref        (6 rows: hands)
//!        row . F_k <= 0                        (friction rows, as in FO-QP)
//! ```
//!
//! Here the momentum equation is hard and the desired wrench soft (the reverse of FO-QP +
//! MO-QP).

use super::{
    add_cop_term, view, write_motion_cost, write_motion_rows, write_torque_term, ControlError,
    Inputs, QpController, Targets, Weights, NF, NV,
};
use crate::contact::ContactModel;
use nalgebra::{SVector, Vector6};
use qp_dual::{FixedProblem, FixedSolver, InitialActiveSet, WarmStart};

/// Variables of the non-sequential QP.
pub const N_ALL: usize = NF + NV;

/// The one-QP controller on `FixedSolver<38, 24, MI>` (`MI` = 8 pyramid, 32 cone).
#[derive(Clone, Debug)]
pub struct NonSequential<const MI: usize> {
    qp: FixedProblem<N_ALL, 24, MI>,
    solver: FixedSolver<N_ALL, 24, MI>,
    weights: Weights,
    wrench: SVector<f64, NF>,
    qdd: SVector<f64, NV>,
    iterations: usize,
    /// Start each solve from the previous active set.
    pub warm_start: bool,
}

impl<const MI: usize> NonSequential<MI> {
    pub fn new(weights: Weights, contact: &ContactModel) -> Self {
        let mut qp = FixedProblem::<N_ALL, 24, MI>::default();
        contact.write_rows(2, 0, &mut qp.c, &mut qp.l, &mut qp.u);
        if let Some(fmin) = contact.min_normal_force {
            qp.lb[2] = fmin;
            qp.lb[8] = fmin;
        }
        NonSequential {
            qp,
            solver: FixedSolver::new(),
            weights,
            wrench: SVector::zeros(),
            qdd: SVector::zeros(),
            iterations: 0,
            warm_start: true,
        }
    }

    /// Writes the problem for this step.
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets) {
        let w = &self.weights;
        write_torque_term(&mut self.qp.p, 0, inputs, w);
        add_cop_term(&mut self.qp.p, 0, w, targets);
        let rhs: Vector6<f64> = inputs.c_b - targets.momentum_rate;
        write_motion_cost(&mut self.qp.p, &mut self.qp.q, NF, inputs, &rhs, w);
        // SD rows: P_c F - A_B qdd = C_B + G_B.
        for r in 0..6 {
            let row = &mut self.qp.a[r];
            for c in 0..NF {
                row[c] = inputs.p_c[(r, c)];
            }
            for c in 0..NV {
                row[NF + c] = -inputs.a_b[(r, c)];
            }
            self.qp.b[r] = inputs.c_b[r] + inputs.g_b[r];
        }
        write_motion_rows(&mut self.qp.a, &mut self.qp.b, 6, NF, inputs, targets);
    }

    /// Formulates and solves.
    pub fn solve(&mut self, inputs: &Inputs, targets: &Targets) -> Result<(), ControlError> {
        self.formulate(inputs, targets);
        let warm = WarmStart {
            reuse_factorization: false,
            active_set: if self.warm_start {
                InitialActiveSet::Previous
            } else {
                InitialActiveSet::Empty
            },
        };
        let sol = self
            .solver
            .solve_warm(&self.qp, &warm)
            .map_err(|error| ControlError {
                controller: "non-sequential QP",
                error,
            })?;
        self.wrench.copy_from_slice(&sol.x[..NF]);
        self.qdd.copy_from_slice(&sol.x[NF..]);
        self.iterations = sol.iterations;
        Ok(())
    }

    /// The last wrenches.
    pub fn wrench(&self) -> &SVector<f64, NF> {
        &self.wrench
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
    pub fn fixed_problem(&self) -> &FixedProblem<N_ALL, 24, MI> {
        &self.qp
    }
}

impl<const MI: usize> QpController for NonSequential<MI> {
    fn dims(&self) -> (usize, usize, usize) {
        (N_ALL, 24, MI)
    }
    fn problem(&self) -> qp_dual::Problem<'_> {
        view(&self.qp)
    }
    fn solution(&self) -> qp_dual::Solution<'_> {
        self.solver.solution()
    }
}
