//! A robot for the experiment: the URDF, the task (feet, hands, sole) and the initial
//! posture, from a TOML file (`balance table3 --robot FILE.toml`) or the command line.
//!
//! ```toml
//! urdf = "talos_reduced.urdf"              # relative to this file
//! feet = ["right_sole_link", "left_sole_link"]    # right, left
//! hands = ["gripper_right_base_link", "gripper_left_base_link"]
//! sole = [0.20, 0.10]                      # length, width (m), centred on the foot frame
//! shift_mm = 35                            # the CoM shift (optional, default 35)
//! # posture = "posture.json"               # a state JSON (optional; default: the crouch)
//!
//! [crouch]                                 # the default posture's options (all optional)
//! lower = 0.05                             # of the hip-to-sole height
//! center_com = false
//! joints = { arm_right_4_joint = -1.0 }    # set before the crouch
//! ```
//!
//! ```
//! use balance::Robot;
//! let robot = Robot::humanoid().unwrap();
//! assert_eq!(robot.model.nv(), 26);
//! assert_eq!(robot.task.foot_name(&robot.model, 0), "r_sole");
//! ```

use crate::model::{Model, ModelError, HUMANOID_URDF};
use crate::posture::{check_posture, crouch, state_from_json, CrouchOptions, PostureError};
use crate::task::{SoleGeometry, Task, TaskError};
use nalgebra::DVector;
use std::fmt;
use std::path::{Path, PathBuf};

/// The paper's robot's settings (`models/humanoid.toml`).
pub const HUMANOID_TOML: &str = include_str!("../models/humanoid.toml");

/// Where the URDF comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum UrdfSource {
    /// A file.
    File(PathBuf),
    /// The shipped humanoid.
    Humanoid,
}

/// Where the initial posture comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum PostureSource {
    /// A state JSON file (checked by [`check_posture`]).
    File(PathBuf),
    /// The crouch of [`crouch`].
    Crouch(CrouchOptions),
}

/// The settings of a robot (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSpec {
    /// The URDF.
    pub urdf: UrdfSource,
    /// Sole frames, right then left.
    pub feet: [String; 2],
    /// Hand points, right then left.
    pub hands: [String; 2],
    /// Sole length and width (m).
    pub sole: [f64; 2],
    /// The initial posture.
    pub posture: PostureSource,
    /// The CoM shift (mm) (lateral, towards the left foot).
    pub shift_mm: f64,
}

/// A robot ready for the experiment.
#[derive(Clone, Debug)]
pub struct Robot {
    /// The model.
    pub model: Model,
    /// Feet, hands and soles.
    pub task: Task,
    /// The initial posture (checked, soles on `z = 0`).
    pub posture: DVector<f64>,
    /// The CoM shift (m).
    pub shift: f64,
}

/// Why a robot could not be set up.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RobotError {
    /// A file could not be read.
    Io {
        /// The path.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The robot file is not valid TOML or lacks a setting.
    Spec(String),
    /// The URDF.
    Model(ModelError),
    /// The feet, hands or sole.
    Task(TaskError),
    /// The posture.
    Posture(PostureError),
}

impl fmt::Display for RobotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RobotError::Io { path, message } => write!(f, "cannot read {path:?}: {message}"),
            RobotError::Spec(m) => write!(f, "{m}"),
            RobotError::Model(e) => write!(f, "{e}"),
            RobotError::Task(e) => write!(f, "{e}"),
            RobotError::Posture(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RobotError {}

fn read(path: &Path) -> Result<String, RobotError> {
    std::fs::read_to_string(path).map_err(|e| RobotError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

impl RobotSpec {
    /// The paper's robot (`models/humanoid.toml` with the shipped URDF).
    pub fn humanoid() -> RobotSpec {
        let mut spec =
            RobotSpec::from_toml_str(HUMANOID_TOML, Path::new(".")).expect("the shipped TOML");
        spec.urdf = UrdfSource::Humanoid;
        spec
    }

    /// Reads a robot file (paths in it are relative to its folder).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<RobotSpec, RobotError> {
        let path = path.as_ref();
        let text = read(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        RobotSpec::from_toml_str(&text, dir)
            .map_err(|e| RobotError::Spec(format!("{}: {e}", path.display())))
    }

    /// Parses a robot file's text; relative paths are taken from `dir`.
    pub fn from_toml_str(text: &str, dir: &Path) -> Result<RobotSpec, RobotError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| RobotError::Spec(format!("not valid TOML: {e}")))?;
        let known = [
            "urdf", "feet", "hands", "sole", "shift_mm", "posture", "crouch",
        ];
        if let Some(k) = table.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(RobotError::Spec(format!(
                "unknown setting {k:?}; expected one of {known:?}"
            )));
        }
        let get = |key: &str| {
            table
                .get(key)
                .ok_or_else(|| RobotError::Spec(format!("missing setting {key:?}")))
        };
        let string = |key: &str| -> Result<String, RobotError> {
            get(key)?
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| RobotError::Spec(format!("{key:?} must be a string")))
        };
        let pair = |key: &str| -> Result<[String; 2], RobotError> {
            let bad = || RobotError::Spec(format!("{key:?} must be two frame names [right, left]"));
            let a = get(key)?
                .as_array()
                .filter(|a| a.len() == 2)
                .ok_or_else(bad)?;
            let s = |i: usize| a[i].as_str().map(str::to_string).ok_or_else(bad);
            Ok([s(0)?, s(1)?])
        };
        let number = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        let sole = {
            let bad = || RobotError::Spec("\"sole\" must be [length, width] in metres".into());
            let a = get("sole")?
                .as_array()
                .filter(|a| a.len() == 2)
                .ok_or_else(bad)?;
            [
                number(&a[0]).ok_or_else(bad)?,
                number(&a[1]).ok_or_else(bad)?,
            ]
        };
        let shift_mm = match table.get("shift_mm") {
            None => 35.0,
            Some(v) => {
                number(v).ok_or_else(|| RobotError::Spec("\"shift_mm\" must be a number".into()))?
            }
        };
        let posture = if table.contains_key("posture") {
            PostureSource::File(dir.join(string("posture")?))
        } else {
            let mut options = CrouchOptions::default();
            if let Some(c) = table.get("crouch") {
                let c = c
                    .as_table()
                    .ok_or_else(|| RobotError::Spec("[crouch] must be a table".into()))?;
                for (k, v) in c {
                    match k.as_str() {
                        "lower" => {
                            options.lower = number(v).ok_or_else(|| {
                                RobotError::Spec("crouch.lower must be a number".into())
                            })?
                        }
                        "center_com" => {
                            options.center_com = v.as_bool().ok_or_else(|| {
                                RobotError::Spec("crouch.center_com must be true or false".into())
                            })?
                        }
                        "joints" => {
                            let j = v.as_table().ok_or_else(|| {
                                RobotError::Spec("crouch.joints must be a table of angles".into())
                            })?;
                            for (name, a) in j {
                                let a = number(a).ok_or_else(|| {
                                    RobotError::Spec(format!(
                                        "crouch.joints.{name} must be a number"
                                    ))
                                })?;
                                options.joints.push((name.clone(), a));
                            }
                        }
                        other => {
                            return Err(RobotError::Spec(format!(
                            "unknown crouch setting {other:?}; expected lower, center_com, joints"
                        )))
                        }
                    }
                }
            }
            PostureSource::Crouch(options)
        };
        Ok(RobotSpec {
            urdf: UrdfSource::File(dir.join(string("urdf")?)),
            feet: pair("feet")?,
            hands: pair("hands")?,
            sole,
            posture,
            shift_mm,
        })
    }

    /// Loads the URDF, checks the task and computes or checks the posture.
    pub fn load(&self) -> Result<Robot, RobotError> {
        let model = match &self.urdf {
            UrdfSource::Humanoid => Model::from_urdf_str(HUMANOID_URDF),
            UrdfSource::File(p) => Model::from_urdf_file(p),
        }
        .map_err(RobotError::Model)?;
        let [length, width] = self.sole;
        let task = Task::new(
            &model,
            [&self.feet[0], &self.feet[1]],
            [&self.hands[0], &self.hands[1]],
            SoleGeometry::new(length, width),
        )
        .map_err(RobotError::Task)?;
        let posture = match &self.posture {
            PostureSource::Crouch(options) => crouch(&model, &task, options),
            PostureSource::File(path) => {
                let text = read(path)?;
                let (q, _) = state_from_json(&model, &text)
                    .map_err(|e| RobotError::Spec(format!("{}: {e}", path.display())))?;
                check_posture(&model, &task, &q)
            }
        }
        .map_err(RobotError::Posture)?;
        if !self.shift_mm.is_finite() {
            return Err(RobotError::Spec("the shift must be finite".into()));
        }
        Ok(Robot {
            model,
            task,
            posture,
            shift: self.shift_mm * 1e-3,
        })
    }
}

impl Robot {
    /// The paper's robot with its shipped settings ([`RobotSpec::humanoid`]).
    pub fn humanoid() -> Result<Robot, RobotError> {
        RobotSpec::humanoid().load()
    }
}
