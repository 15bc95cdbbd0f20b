//! Humanoid balance control on qp-dual: the floating-base robot model and its dynamics.
//!
//! - [`model`]: URDF -> immutable [`Model`] (tree of bodies, joint axes, placements,
//!   inertias, named frames, which frames are the feet and hands, the sole rectangle).
//! - [`dynamics`]: the [`Data`] workspace and the allocation-free algorithms
//!   ([`forward_kinematics`], [`compute_all`], [`crba`], [`rnea`], [`frame_jacobian`]),
//!   configuration [`integrate`] and the [`initial_posture`].
//! - [`spatial`]: 6-D spatial algebra in Pinocchio's conventions.
//! - [`contact`]: friction pyramid and contact-wrench-cone rows on the sole wrenches.
//! - [`reference`]: the DCM stabilizer and the task references of the CoM-shift experiment.
//! - [`controllers`]: the five controllers of Table 3 on qp-dual's fixed-size solver.
//! - [`experiment`]: the CoM-shift run, timing and task metrics.
//! - [`report`]: the Table 3 printout, JSON, CSV, SVG plots and QP dumps.
//!
//! All conventions are Pinocchio's (see [`dynamics`] for the full list): `qd` starts with the
//! base twist in the base frame, linear first; sole Jacobians are LOCAL; hand Jacobians are
//! linear, in world axes.
//!
//! ```
//! use balance::{compute_all, initial_posture, Data, Model};
//! let model = Model::humanoid();
//! let mut data = Data::new(&model);
//! let q = initial_posture(&model).unwrap();
//! let qd = nalgebra::DVector::zeros(model.nv());
//! compute_all(&model, &mut data, &q, &qd);
//! assert_eq!(data.a_b().shape(), (6, 26));
//! assert!((data.total_mass() - 6.0).abs() < 1e-12);
//! ```
//!
//! The rigid-body code ([`model`], [`dynamics`], [`spatial`]) does not depend on the solver
//! crate; the controllers do.

pub mod contact;
pub mod controllers;
pub mod dynamics;
pub mod experiment;
pub mod model;
pub mod reference;
pub mod report;
pub mod spatial;

pub use dynamics::{
    compute_all, crba, forward_kinematics, frame_jacobian, initial_posture, integrate,
    integrate_into, rnea, Data, ReferenceFrame,
};
pub use model::{Body, Frame, FrameId, Model, ModelError, SoleGeometry};
pub use spatial::{Force, Inertia, Motion, Se3};
