//! FO-QP, problem (16): the contact wrenches that produce the desired net wrench at least
//! cost.
//!
//! ```text
//! min_F  1/2 F^T (J_c W_c J_c^T + CoP term + reg I) F
//! s.t.   P_c F = F_B^ref                    (6 rows)
//!        row . F_k <= 0 for each foot k     (4 pyramid rows, or 16 cone rows, per foot)
//!        f_z,k >= f_min                     (optional bound)
//! ```

use super::{
    add_cop_term, view, write_block, write_torque_term, ControlError, Inputs, QpController,
    Targets, Weights, NF,
};
use crate::contact::ContactModel;
use nalgebra::SVector;
use qp_dual::{FixedProblem, FixedSolver, InitialActiveSet, WarmStart};

/// FO-QP on `FixedSolver<12, 6, MI>`: `MI = 8` for the friction pyramid (4 rows per foot),
/// `MI = 32` for the full contact-wrench cone (16 rows per foot).
#[derive(Clone, Debug)]
pub struct FoQp<const MI: usize> {
    qp: FixedProblem<NF, 6, MI>,
    solver: FixedSolver<NF, 6, MI>,
    weights: Weights,
    wrench: SVector<f64, NF>,
    iterations: usize,
    /// Start each solve from the previous active set (the answer is the same as cold).
    pub warm_start: bool,
}

impl<const MI: usize> FoQp<MI> {
    /// The controller for `weights` and `contact` (rows written once: they are constant in
    /// the sole frames).
    pub fn new(weights: Weights, contact: &ContactModel) -> Self {
        let mut qp = FixedProblem::<NF, 6, MI>::default();
        contact.write_rows(2, 0, &mut qp.c, &mut qp.l, &mut qp.u);
        if let Some(fmin) = contact.min_normal_force {
            qp.lb[2] = fmin;
            qp.lb[8] = fmin;
        }
        FoQp {
            qp,
            solver: FixedSolver::new(),
            weights,
            wrench: SVector::zeros(),
            iterations: 0,
            warm_start: true,
        }
    }

    /// Writes the problem for this step into the preallocated arrays.
    pub fn formulate(&mut self, inputs: &Inputs, targets: &Targets) {
        write_torque_term(&mut self.qp.p, 0, inputs, &self.weights);
        add_cop_term(&mut self.qp.p, 0, &self.weights, targets);
        write_block(&mut self.qp.a, 0, 0, &inputs.p_c);
        for i in 0..6 {
            self.qp.b[i] = targets.wrench[i];
        }
    }

    /// Formulates and solves; the wrenches are then in [`FoQp::wrench`].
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
                controller: "FO-QP",
                error,
            })?;
        self.wrench.copy_from_slice(sol.x);
        self.iterations = sol.iterations;
        Ok(())
    }

    /// The last wrenches `[F_R; F_L]` (sole frames).
    pub fn wrench(&self) -> &SVector<f64, NF> {
        &self.wrench
    }

    /// Active-set changes of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// The last problem.
    pub fn fixed_problem(&self) -> &FixedProblem<NF, 6, MI> {
        &self.qp
    }
}

impl<const MI: usize> QpController for FoQp<MI> {
    fn dims(&self) -> (usize, usize, usize) {
        (NF, 6, MI)
    }
    fn problem(&self) -> qp_dual::Problem<'_> {
        view(&self.qp)
    }
    fn solution(&self) -> qp_dual::Solution<'_> {
        self.solver.solution()
    }
}
