//! Humanoid balance control on qp-dual: the floating-base robot model and its dynamics, the
//! five controllers of Shirai, Sato and Kanamiya's Table 3 for any humanoid with two feet and
//! two hand points, and the experiment that times them.
//!
//! - [`model`]: URDF -> immutable [`Model`] (tree of bodies, joint axes and limits,
//!   placements, inertias, named frames).
//! - [`task`]: which frames are the feet and hands, and the sole rectangle ([`Task`]).
//! - [`dynamics`]: the [`Data`] workspace and the allocation-free algorithms
//!   ([`forward_kinematics`], [`compute_all`], [`crba`], [`rnea`], [`frame_jacobian`], ...).
//! - [`spatial`]: 6-D spatial algebra in Pinocchio's conventions.
//! - [`contact`]: friction pyramid and contact-wrench-cone rows on the sole wrenches.
//! - [`reference`](mod@reference): what a control loop asks for ([`References`]) and the DCM stabilizer.
//! - [`controllers`]: the five controllers and the [`BalanceController`] a loop calls.
//! - [`posture`], [`robot`]: initial postures (checked, or a crouch by inverse kinematics)
//!   and robot files.
//! - [`experiment`], [`report`]: the CoM-shift run, timing, task metrics, the Table 3
//!   printout, JSON, CSV, SVG plots and QP dumps.
//!
//! The conventions, controllers and experiment are described in `docs/balance.md` of the
//! repository. All conventions are Pinocchio's: `qd` starts with the base twist in the base
//! frame, linear first; sole Jacobians are LOCAL; hand Jacobians are linear, in world axes.
//!
//! # A control loop
//!
//! Build the controller once from the model, the task and the configuration (which row of
//! Table 3, the weights); then call it every tick with the state and the references. Here
//! the robot is position controlled: the accelerations are integrated.
//!
//! ```
//! use balance::{
//!     integrate, BalanceController, ControllerConfig, Model, Robot, Row, Task,
//! };
//! use nalgebra::DVector;
//!
//! let robot = Robot::humanoid().unwrap(); // model, task and a crouched posture
//! let (model, task) = (&robot.model, &robot.task);
//! let config = ControllerConfig::default_for(model, task, Row::PinvPinv);
//! let mut controller = BalanceController::new(model, task, config).unwrap();
//!
//! let mut q = robot.posture.clone();
//! let mut qd = DVector::zeros(model.nv());
//! // Hold the soles, hands and orientation where they are; move the CoM 1 cm to the left.
//! let mut references = controller.hold(&q).unwrap();
//! let start = references.com;
//! references.com.y += 0.01;
//! let dt = 0.01;
//! for _ in 0..200 {
//!     let (qdd, wrenches) = controller.step(&q, &qd, &references).unwrap();
//!     assert!(wrenches[8] > 0.0); // the left foot pushes on the ground
//!     qd += qdd * dt;
//!     q = integrate(model, &q, &(&qd * dt));
//! }
//! let com = controller.inputs().com;
//! assert!((com.y - start.y - 0.01).abs() < 1e-3);
//! ```
//!
//! The rigid-body code ([`model`], [`dynamics`], [`spatial`]) does not depend on the solver
//! crate; the controllers do.

pub mod contact;
pub mod controllers;
pub mod dynamics;
pub mod experiment;
pub mod model;
pub mod posture;
pub mod reference;
pub mod report;
pub mod robot;
pub mod spatial;
pub mod task;

pub use controllers::{BalanceController, ControlError, ControllerConfig, Formulation, Row};
pub use dynamics::{
    compute_all, crba, forward_kinematics, frame_acceleration, frame_jacobian, integrate,
    integrate_into, mass_matrix_after_compute_all, point_acceleration, point_jacobian, rnea, Data,
    ReferenceFrame,
};
pub use model::{Body, Frame, FrameId, Model, ModelError};
pub use reference::References;
pub use robot::{Robot, RobotSpec};
pub use spatial::{Force, Inertia, Motion, Se3};
pub use task::{Layout, SoleGeometry, Task};
