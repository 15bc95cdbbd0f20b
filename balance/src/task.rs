//! The contact/task description: which frames are the feet (in contact with the ground) and
//! the hand points (tracked), and the soles' rectangle. These are choices of the task, not
//! the robot's physics, so they live here and not in [`Model`].
//!
//! ```
//! use balance::{Model, SoleGeometry, Task};
//! let model = Model::humanoid();
//! let task = Task::new(&model, ["r_sole", "l_sole"], ["r_hand", "l_hand"], SoleGeometry::default())
//!     .unwrap();
//! assert_eq!(model.frame(task.feet[0]).name(), "r_sole");
//! // A foot must be at the end of a chain of joints from the base.
//! assert!(Task::new(&model, ["head", "l_sole"], ["r_hand", "l_hand"], SoleGeometry::default()).is_err());
//! ```

use crate::model::{FrameId, Model, ModelError};
use std::fmt;

/// The rectangular sole of a foot, centred on the sole frame, edges along its x and y axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleGeometry {
    /// Half length along the sole frame's x axis (forward) (m).
    pub half_length: f64,
    /// Half width along the sole frame's y axis (m).
    pub half_width: f64,
}

impl Default for SoleGeometry {
    /// The shipped humanoid's 0.10 m x 0.06 m sole.
    fn default() -> Self {
        Self {
            half_length: 0.05,
            half_width: 0.03,
        }
    }
}

impl SoleGeometry {
    /// A `length` x `width` rectangle (m), centred on the sole frame.
    pub fn new(length: f64, width: f64) -> Self {
        SoleGeometry {
            half_length: 0.5 * length,
            half_width: 0.5 * width,
        }
    }
}

/// Why a task description does not fit a model.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum TaskError {
    /// A frame name that the model does not have.
    UnknownFrame {
        /// `"foot"` or `"hand"`.
        role: &'static str,
        /// The name.
        name: String,
    },
    /// A foot or hand frame on the floating base itself: no joint moves it.
    NotOnAChain {
        /// `"foot"` or `"hand"`.
        role: &'static str,
        /// The frame.
        frame: String,
    },
    /// The same frame named twice.
    SameFrame(String),
    /// A sole with a non-positive or non-finite size.
    InvalidSole {
        /// Length (m).
        length: f64,
        /// Width (m).
        width: f64,
    },
}

impl fmt::Display for TaskError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TaskError::UnknownFrame { role, name } => {
                write!(f, "no frame (link) named {name:?} in the model (given as a {role})")
            }
            TaskError::NotOnAChain { role, frame } => write!(
                f,
                "{role} frame {frame:?} is welded to the floating base: a {role} must be at the end of a chain of joints from the base"
            ),
            TaskError::SameFrame(name) => write!(f, "frame {name:?} is named twice among the feet and hands"),
            TaskError::InvalidSole { length, width } => write!(
                f,
                "the sole must be a positive, finite length x width, not {length} x {width} m"
            ),
        }
    }
}

impl std::error::Error for TaskError {}

/// The feet (`[right, left]` sole frames, 6-D contacts), the hand points (`[right, left]`,
/// 3-D position tasks) and the sole rectangle. Build it with [`Task::new`], which checks it
/// against the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Task {
    /// The sole frames, right then left.
    pub feet: [FrameId; 2],
    /// The hand points, right then left.
    pub hands: [FrameId; 2],
    /// The rectangle of each sole, centred on its frame.
    pub sole: SoleGeometry,
}

impl Task {
    /// The task for `model` with these frame names.
    pub fn new(
        model: &Model,
        feet: [&str; 2],
        hands: [&str; 2],
        sole: SoleGeometry,
    ) -> Result<Task, TaskError> {
        let find = |role: &'static str, name: &str| {
            model.frame_id(name).map_err(|e| match e {
                ModelError::UnknownFrame(name) => TaskError::UnknownFrame { role, name },
                _ => TaskError::UnknownFrame {
                    role,
                    name: name.to_string(),
                },
            })
        };
        let task = Task {
            feet: [find("foot", feet[0])?, find("foot", feet[1])?],
            hands: [find("hand", hands[0])?, find("hand", hands[1])?],
            sole,
        };
        task.validate(model)?;
        Ok(task)
    }

    /// The paper's robot: feet `r_sole`, `l_sole`, hands `r_hand`, `l_hand`, a 0.10 m x
    /// 0.06 m sole.
    pub fn humanoid(model: &Model) -> Result<Task, TaskError> {
        Task::new(
            model,
            ["r_sole", "l_sole"],
            ["r_hand", "l_hand"],
            SoleGeometry::default(),
        )
    }

    /// Checks the task against `model`: frames in range, each on a chain of joints, no frame
    /// twice, a valid sole.
    pub fn validate(&self, model: &Model) -> Result<(), TaskError> {
        let SoleGeometry {
            half_length,
            half_width,
        } = self.sole;
        if !(half_length > 0.0
            && half_width > 0.0
            && half_length.is_finite()
            && half_width.is_finite())
        {
            return Err(TaskError::InvalidSole {
                length: 2.0 * half_length,
                width: 2.0 * half_width,
            });
        }
        let all = [
            ("foot", self.feet[0]),
            ("foot", self.feet[1]),
            ("hand", self.hands[0]),
            ("hand", self.hands[1]),
        ];
        for (i, &(role, id)) in all.iter().enumerate() {
            if id.0 >= model.frames().len() {
                return Err(TaskError::UnknownFrame {
                    role,
                    name: format!("#{}", id.0),
                });
            }
            let frame = model.frame(id);
            if frame.body() == 0 {
                return Err(TaskError::NotOnAChain {
                    role,
                    frame: frame.name().to_string(),
                });
            }
            if all[..i].iter().any(|&(_, other)| other == id) {
                return Err(TaskError::SameFrame(frame.name().to_string()));
            }
        }
        Ok(())
    }

    /// The name of foot `k`.
    pub fn foot_name<'m>(&self, model: &'m Model, k: usize) -> &'m str {
        model.frame(self.feet[k]).name()
    }

    /// The name of hand `k`.
    pub fn hand_name<'m>(&self, model: &'m Model, k: usize) -> &'m str {
        model.frame(self.hands[k]).name()
    }
}

/// The column structure that the structured formulations exploit: each foot is moved by
/// exactly 6 joints of its own (its *leg*: the foot's 6 x 6 joint block is square), the two
/// legs share no joint, and every other joint is in `rest` (torso, arms, head, ...).
///
/// The sole Jacobians are then zero outside the base and their leg's columns, so the feet's
/// rows can be solved for the leg accelerations through the legs' 6 x 6 blocks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The velocity columns of each leg (right, left), from the hip down.
    pub legs: [[usize; 6]; 2],
    /// The other joint columns, increasing.
    pub rest: Vec<usize>,
    /// Whether a hand is moved by a leg joint (then the hands' Jacobians have leg columns).
    pub hands_on_legs: bool,
}

impl Layout {
    /// The layout of `model` and `task`, or `None` when a foot is not moved by exactly 6
    /// joints of its own.
    pub fn of(model: &Model, task: &Task) -> Option<Layout> {
        let mut legs = [[0usize; 6]; 2];
        for k in 0..2 {
            let mut cols = model.supporting_columns(model.frame(task.feet[k]).body());
            if cols.len() != 6 {
                return None;
            }
            cols.reverse();
            legs[k].copy_from_slice(&cols);
        }
        if legs[0].iter().any(|c| legs[1].contains(c)) {
            return None;
        }
        let in_legs = |c: &usize| legs[0].contains(c) || legs[1].contains(c);
        let rest = (6..model.nv()).filter(|c| !in_legs(c)).collect();
        let hands_on_legs = task.hands.iter().any(|h| {
            model
                .supporting_columns(model.frame(*h).body())
                .iter()
                .any(in_legs)
        });
        Some(Layout {
            legs,
            rest,
            hands_on_legs,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_humanoid_has_two_six_joint_legs() {
        let model = Model::humanoid();
        let task = Task::humanoid(&model).unwrap();
        let layout = Layout::of(&model, &task).unwrap();
        assert_eq!(
            layout.legs,
            [[6, 7, 8, 9, 10, 11], [12, 13, 14, 15, 16, 17]]
        );
        assert_eq!(layout.rest, (18..26).collect::<Vec<_>>());
        assert!(!layout.hands_on_legs);
    }

    #[test]
    fn bad_tasks_are_named() {
        let model = Model::humanoid();
        let sole = SoleGeometry::default();
        let e = Task::new(&model, ["r_sole", "nope"], ["r_hand", "l_hand"], sole).unwrap_err();
        assert_eq!(
            e,
            TaskError::UnknownFrame {
                role: "foot",
                name: "nope".into()
            }
        );
        let e = Task::new(&model, ["r_sole", "l_sole"], ["head", "l_hand"], sole).unwrap_err();
        assert!(matches!(e, TaskError::NotOnAChain { role: "hand", .. }));
        assert!(e.to_string().contains("head"));
        let e = Task::new(&model, ["r_sole", "r_sole"], ["r_hand", "l_hand"], sole).unwrap_err();
        assert_eq!(e, TaskError::SameFrame("r_sole".into()));
        let e = Task::new(
            &model,
            ["r_sole", "l_sole"],
            ["r_hand", "l_hand"],
            SoleGeometry::new(0.1, -1.0),
        )
        .unwrap_err();
        assert!(matches!(e, TaskError::InvalidSole { .. }));
        // A foot on the knee is moved by 4 joints: no leg structure (the paper's formulation
        // still applies).
        let knee_task = Task::new(&model, ["r_shank", "l_sole"], ["r_hand", "l_hand"], sole);
        assert!(Layout::of(&model, &knee_task.unwrap()).is_none());
    }
}
