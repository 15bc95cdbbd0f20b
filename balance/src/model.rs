//! The robot: an immutable kinematic tree of rigid bodies built from a URDF.
//!
//! The URDF's root link is the floating base (its 6-DOF "free-flyer" joint is implicit, as in
//! Pinocchio's `buildModel(urdf, JointModelFreeFlyer())`). Every `revolute` or `continuous`
//! joint becomes one degree of freedom. A link on a `fixed` joint is welded to its parent: its
//! inertia (if it has one) is added to the parent body and it becomes a named *frame*.
//! `prismatic`, `planar`, `floating` and `spherical` joints are refused with
//! [`ModelError::UnsupportedJoint`].
//!
//! # Coordinates
//!
//! - `q` (length [`Model::nq`] = 7 + n): base position in world, base orientation as a unit
//!   quaternion `[x, y, z, w]`, then the n joint angles in the order of [`Model::joint_names`].
//! - `qd` (length [`Model::nv`] = 6 + n): the base twist in the **base frame**, linear first
//!   (`v_B`, `omega_B`), then the joint rates. This is Pinocchio's free-flyer convention.
//!
//! Joints are numbered depth first from the root, children in the order their joints appear
//! in the file (Pinocchio's order); a body's parent always has a smaller index.
//!
//! # Inertials
//!
//! The root link and every link moved by a revolute joint must carry an `<inertial>` — either
//! its own or one on a link welded to it by fixed joints — otherwise loading fails with
//! [`ModelError::MissingInertial`]. Links on fixed joints without `<inertial>` are massless
//! frames (the sole and hand points of the shipped model are such frames).
//!
//! ```
//! use balance::Model;
//! let model = Model::humanoid();
//! assert_eq!(model.nv(), 26);
//! assert_eq!(model.nq(), 27);
//! assert!((model.total_mass() - 6.0).abs() < 1e-12);
//! let sole = model.frame_id("r_sole").unwrap();
//! assert_eq!(model.frame(sole).name(), "r_sole");
//! assert!(model.frame_id("no_such_frame").is_err());
//! ```

use crate::spatial::{rpy, CentralInertia, Inertia, Se3};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// The shipped humanoid's URDF text.
pub const HUMANOID_URDF: &str = include_str!("../models/humanoid.urdf");

/// Standard gravity (m/s^2); the model's gravity is `(0, 0, -STANDARD_GRAVITY)` in world axes.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Why a URDF could not be turned into a [`Model`], or a name could not be found in it.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// The text is not well-formed XML (the parser's message, with line and column).
    Xml(String),
    /// The file could not be read.
    Io {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The document's root element is not `<robot>`.
    NotARobot(String),
    /// An element lacks a required attribute or child.
    Missing {
        /// Where: e.g. `joint "r_knee_pitch"`.
        context: String,
        /// What is missing: e.g. `attribute "name"`.
        what: String,
    },
    /// An attribute that should hold numbers does not.
    InvalidNumber {
        /// Where.
        context: String,
        /// The attribute.
        attribute: String,
        /// Its text.
        value: String,
    },
    /// A joint of a type this model does not support.
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its `type` attribute.
        kind: String,
    },
    /// Two links or two joints share a name.
    DuplicateName {
        /// `"link"` or `"joint"`.
        element: &'static str,
        /// The name.
        name: String,
    },
    /// A joint names a parent or child link that is not in the file.
    UnknownLink {
        /// The joint.
        joint: String,
        /// The link it names.
        link: String,
    },
    /// A link is the child of two joints (the graph is not a tree).
    MultipleParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// More than one link has no parent.
    MultipleRoots(Vec<String>),
    /// The joints form a closed loop through this link (no root reaches it).
    Loop(String),
    /// The file has no links.
    NoLinks,
    /// A moving body (root or child of a revolute joint) has no `<inertial>`.
    MissingInertial {
        /// The link.
        link: String,
    },
    /// An `<inertial>` is physically impossible (negative mass, inertia not positive
    /// semi-definite, not finite).
    InvalidInertial {
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A revolute joint's axis is zero or not finite.
    InvalidAxis {
        /// The joint.
        joint: String,
    },
    /// No frame (link) of this name.
    UnknownFrame(String),
    /// No moving joint of this name.
    UnknownJoint(String),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Xml(m) => write!(f, "malformed URDF XML: {m}"),
            ModelError::Io { path, message } => write!(f, "cannot read URDF {path:?}: {message}"),
            ModelError::NotARobot(tag) => {
                write!(f, "the URDF root element is <{tag}>, expected <robot>")
            }
            ModelError::Missing { context, what } => write!(f, "{context}: missing {what}"),
            ModelError::InvalidNumber {
                context,
                attribute,
                value,
            } => write!(
                f,
                "{context}: attribute {attribute:?} = {value:?} is not a valid list of numbers"
            ),
            ModelError::UnsupportedJoint { joint, kind } => write!(
                f,
                "joint {joint:?} has type {kind:?}; only revolute, continuous and fixed joints are supported"
            ),
            ModelError::DuplicateName { element, name } => {
                write!(f, "two {element}s are named {name:?}")
            }
            ModelError::UnknownLink { joint, link } => {
                write!(f, "joint {joint:?} refers to link {link:?}, which is not defined")
            }
            ModelError::MultipleParents {
                link,
                first,
                second,
            } => write!(
                f,
                "link {link:?} is the child of two joints ({first:?} and {second:?}); the URDF must be a tree"
            ),
            ModelError::MultipleRoots(roots) => write!(
                f,
                "the URDF has several root links (links without a parent joint): {roots:?}"
            ),
            ModelError::Loop(link) => write!(
                f,
                "the joints form a closed loop through link {link:?}; the URDF must be a tree"
            ),
            ModelError::NoLinks => write!(f, "the URDF has no links"),
            ModelError::MissingInertial { link } => write!(
                f,
                "link {link:?} moves (it is the floating base or the child of a revolute joint) but neither it nor a link welded to it has an <inertial>"
            ),
            ModelError::InvalidInertial { link, reason } => {
                write!(f, "link {link:?} has an invalid <inertial>: {reason}")
            }
            ModelError::InvalidAxis { joint } => {
                write!(f, "joint {joint:?} has a zero or non-finite axis")
            }
            ModelError::UnknownFrame(name) => write!(f, "no frame (link) named {name:?} in the model"),
            ModelError::UnknownJoint(name) => {
                write!(f, "no revolute joint named {name:?} in the model")
            }
        }
    }
}

impl std::error::Error for ModelError {}

/// Index of a frame in [`Model::frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// A rigid body of the tree: the floating base (index 0) or the child of one revolute joint.
#[derive(Clone, Debug)]
pub struct Body {
    name: String,
    parent: Option<usize>,
    placement: Se3,
    axis: Vector3<f64>,
    inertia: Inertia,
    central: CentralInertia,
    /// `Some((k, sign))` when the joint placement has no rotation and the axis is `sign e_k`:
    /// forward kinematics then rotates two columns instead of multiplying matrices.
    fast_axis: Option<(usize, f64)>,
}

impl Body {
    pub(crate) fn fast_axis(&self) -> Option<(usize, f64)> {
        self.fast_axis
    }
    /// The body's inertia as mass, CoM and inertia about the CoM (body frame).
    pub fn central_inertia(&self) -> &CentralInertia {
        &self.central
    }
    /// The URDF name of the body's link.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The parent body (`None` for the floating base).
    pub fn parent(&self) -> Option<usize> {
        self.parent
    }
    /// Placement of the joint frame in the parent body's frame at zero joint angle (the
    /// joint's `<origin>`, composed with any fixed joints between the bodies).
    pub fn joint_placement(&self) -> &Se3 {
        &self.placement
    }
    /// Unit joint axis in the body (= joint) frame; zero for the floating base.
    pub fn axis(&self) -> &Vector3<f64> {
        &self.axis
    }
    /// The body's inertia about its own origin, in its own axes, including welded links.
    pub fn inertia(&self) -> &Inertia {
        &self.inertia
    }
}

/// A named frame rigidly attached to a body: every URDF link is one.
#[derive(Clone, Debug)]
pub struct Frame {
    name: String,
    body: usize,
    placement: Se3,
    identity: bool,
}

impl Frame {
    /// The link name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The body it is attached to.
    pub fn body(&self) -> usize {
        self.body
    }
    /// Its placement in the body's frame.
    pub fn placement(&self) -> &Se3 {
        &self.placement
    }
    /// Whether the frame is its body's own frame (identity placement).
    pub fn is_body_frame(&self) -> bool {
        self.identity
    }
}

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

/// The robot: an immutable tree of rigid bodies, joint axes, placements, inertias and named
/// frames, plus which frames are the feet (soles) and hands. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct Model {
    name: String,
    bodies: Vec<Body>,
    joint_names: Vec<String>,
    frames: Vec<Frame>,
    frame_index: HashMap<String, usize>,
    feet: Vec<FrameId>,
    hands: Vec<FrameId>,
    sole: SoleGeometry,
    gravity: Vector3<f64>,
    total_mass: f64,
}

/// Default foot (sole) frame names.
pub const DEFAULT_FEET: [&str; 2] = ["r_sole", "l_sole"];
/// Default hand-point frame names.
pub const DEFAULT_HANDS: [&str; 2] = ["r_hand", "l_hand"];

struct RawLink {
    name: String,
    inertial: Option<(f64, Se3, Matrix3<f64>)>,
}

struct RawJoint {
    name: String,
    moving: bool,
    parent: usize,
    child: usize,
    origin: Se3,
    axis: Vector3<f64>,
}

fn numbers<const N: usize>(
    node: roxmltree::Node<'_, '_>,
    attr: &str,
    context: &dyn Fn() -> String,
    default: Option<[f64; N]>,
) -> Result<[f64; N], ModelError> {
    let Some(text) = node.attribute(attr) else {
        return default.ok_or_else(|| ModelError::Missing {
            context: context(),
            what: format!("attribute {attr:?} on <{}>", node.tag_name().name()),
        });
    };
    let bad = || ModelError::InvalidNumber {
        context: context(),
        attribute: attr.to_string(),
        value: text.to_string(),
    };
    let mut out = [0.0; N];
    let mut it = text.split_whitespace();
    for slot in out.iter_mut() {
        let v: f64 = it.next().ok_or_else(bad)?.parse().map_err(|_| bad())?;
        if !v.is_finite() {
            return Err(bad());
        }
        *slot = v;
    }
    if it.next().is_some() {
        return Err(bad());
    }
    Ok(out)
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn origin(node: roxmltree::Node<'_, '_>, context: &dyn Fn() -> String) -> Result<Se3, ModelError> {
    match child(node, "origin") {
        None => Ok(Se3::identity()),
        Some(o) => {
            let xyz = numbers::<3>(o, "xyz", context, Some([0.0; 3]))?;
            let r = numbers::<3>(o, "rpy", context, Some([0.0; 3]))?;
            Ok(Se3::new(rpy(r[0], r[1], r[2]), Vector3::from(xyz)))
        }
    }
}

fn name_of(node: roxmltree::Node<'_, '_>, element: &str) -> Result<String, ModelError> {
    node.attribute("name")
        .map(str::to_string)
        .ok_or_else(|| ModelError::Missing {
            context: format!("<{element}> at byte {}", node.range().start),
            what: "attribute \"name\"".to_string(),
        })
}

fn parse_inertial(
    link: roxmltree::Node<'_, '_>,
    name: &str,
) -> Result<Option<(f64, Se3, Matrix3<f64>)>, ModelError> {
    let Some(inertial) = child(link, "inertial") else {
        return Ok(None);
    };
    let ctx = || format!("link {name:?} <inertial>");
    let placement = origin(inertial, &ctx)?;
    let mass_node = child(inertial, "mass").ok_or_else(|| ModelError::Missing {
        context: ctx(),
        what: "<mass>".to_string(),
    })?;
    let [mass] = numbers::<1>(mass_node, "value", &ctx, None)?;
    let inertia_node = child(inertial, "inertia").ok_or_else(|| ModelError::Missing {
        context: ctx(),
        what: "<inertia>".to_string(),
    })?;
    let get = |a: &str| numbers::<1>(inertia_node, a, &ctx, Some([0.0])).map(|[v]| v);
    let (ixx, ixy, ixz, iyy, iyz, izz) = (
        get("ixx")?,
        get("ixy")?,
        get("ixz")?,
        get("iyy")?,
        get("iyz")?,
        get("izz")?,
    );
    if mass < 0.0 {
        return Err(ModelError::InvalidInertial {
            link: name.to_string(),
            reason: format!("negative mass {mass}"),
        });
    }
    let i = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let eig = i.symmetric_eigenvalues();
    let tol = 1e-12 * (1.0 + i.norm());
    if eig.iter().any(|&e| e < -tol) {
        return Err(ModelError::InvalidInertial {
            link: name.to_string(),
            reason: format!(
                "rotational inertia is not positive semi-definite (eigenvalues {eig:?})",
                eig = eig.as_slice()
            ),
        });
    }
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Err(ModelError::InvalidInertial {
            link: name.to_string(),
            reason: "principal moments violate the triangle inequality".to_string(),
        });
    }
    Ok(Some((mass, placement, i)))
}

impl Model {
    /// The shipped 0.50 m, 6.0 kg, 20-joint humanoid (`balance/models/humanoid.urdf`).
    pub fn humanoid() -> Model {
        Model::from_urdf_str(HUMANOID_URDF).expect("the shipped humanoid URDF is valid")
    }

    /// Reads a URDF file; see [`Model::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Model::from_urdf_str(&text)
    }

    /// Builds a model from URDF text. The root link is the floating base. Feet default to
    /// the frames `r_sole`, `l_sole` and hands to `r_hand`, `l_hand` when the URDF has them
    /// (otherwise none); change them with [`Model::with_end_effectors`].
    pub fn from_urdf_str(text: &str) -> Result<Model, ModelError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| ModelError::Xml(e.to_string()))?;
        let robot = doc.root_element();
        if robot.tag_name().name() != "robot" {
            return Err(ModelError::NotARobot(robot.tag_name().name().to_string()));
        }
        let robot_name = robot.attribute("name").unwrap_or("").to_string();

        // Links.
        let mut links: Vec<RawLink> = Vec::new();
        let mut link_index: HashMap<String, usize> = HashMap::new();
        for node in robot
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "link")
        {
            let name = name_of(node, "link")?;
            let inertial = parse_inertial(node, &name)?;
            if link_index.insert(name.clone(), links.len()).is_some() {
                return Err(ModelError::DuplicateName {
                    element: "link",
                    name,
                });
            }
            links.push(RawLink { name, inertial });
        }
        if links.is_empty() {
            return Err(ModelError::NoLinks);
        }

        // Joints.
        let mut joints: Vec<RawJoint> = Vec::new();
        let mut joint_names_seen: HashMap<String, ()> = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        for node in robot
            .children()
            .filter(|c| c.is_element() && c.tag_name().name() == "joint")
        {
            let name = name_of(node, "joint")?;
            if joint_names_seen.insert(name.clone(), ()).is_some() {
                return Err(ModelError::DuplicateName {
                    element: "joint",
                    name,
                });
            }
            let ctx = || format!("joint {name:?}");
            let kind = node.attribute("type").ok_or_else(|| ModelError::Missing {
                context: ctx(),
                what: "attribute \"type\"".to_string(),
            })?;
            let moving = match kind {
                "revolute" | "continuous" => true,
                "fixed" => false,
                other => {
                    return Err(ModelError::UnsupportedJoint {
                        joint: name,
                        kind: other.to_string(),
                    })
                }
            };
            let link_ref = |tag: &str| -> Result<usize, ModelError> {
                let n = child(node, tag).ok_or_else(|| ModelError::Missing {
                    context: ctx(),
                    what: format!("<{tag}>"),
                })?;
                let l = n.attribute("link").ok_or_else(|| ModelError::Missing {
                    context: ctx(),
                    what: format!("attribute \"link\" on <{tag}>"),
                })?;
                link_index
                    .get(l)
                    .copied()
                    .ok_or_else(|| ModelError::UnknownLink {
                        joint: name.clone(),
                        link: l.to_string(),
                    })
            };
            let parent = link_ref("parent")?;
            let child_link = link_ref("child")?;
            if parent == child_link {
                return Err(ModelError::Loop(links[parent].name.clone()));
            }
            let placement = origin(node, &ctx)?;
            let axis = if moving {
                let a = match child(node, "axis") {
                    Some(a) => Vector3::from(numbers::<3>(a, "xyz", &ctx, Some([1.0, 0.0, 0.0]))?),
                    None => Vector3::x(),
                };
                let n = a.norm();
                if n < 1e-9 || !n.is_finite() {
                    return Err(ModelError::InvalidAxis { joint: name });
                }
                a / n
            } else {
                Vector3::zeros()
            };
            if let Some(first) = parent_joint[child_link] {
                return Err(ModelError::MultipleParents {
                    link: links[child_link].name.clone(),
                    first: joints[first].name.clone(),
                    second: name,
                });
            }
            parent_joint[child_link] = Some(joints.len());
            joints.push(RawJoint {
                name,
                moving,
                parent,
                child: child_link,
                origin: placement,
                axis,
            });
        }

        // Root.
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        if roots.len() > 1 {
            return Err(ModelError::MultipleRoots(
                roots.iter().map(|&l| links[l].name.clone()).collect(),
            ));
        }
        let Some(&root) = roots.first() else {
            // Every link has a parent: there is a loop.
            return Err(ModelError::Loop(links[0].name.clone()));
        };

        // Children lists in file order of the joints.
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        for (j, joint) in joints.iter().enumerate() {
            children[joint.parent].push(j);
        }

        // Depth-first traversal (explicit stack, children in file order).
        // For each link: (body it belongs to, placement of the link in that body's frame).
        let mut link_body: Vec<Option<(usize, Se3)>> = vec![None; links.len()];
        let mut bodies: Vec<Body> = Vec::new();
        let mut joint_names = Vec::new();
        let mut frames = Vec::new();
        let mut has_inertial: Vec<bool> = Vec::new();
        bodies.push(Body {
            name: links[root].name.clone(),
            parent: None,
            placement: Se3::identity(),
            axis: Vector3::zeros(),
            inertia: Inertia::zero(),
            central: CentralInertia::default(),
            fast_axis: None,
        });
        has_inertial.push(false);
        link_body[root] = Some((0, Se3::identity()));
        let mut stack: Vec<usize> = vec![root];
        let mut visit_order = Vec::new();
        while let Some(l) = stack.pop() {
            visit_order.push(l);
            let (body, in_body) = link_body[l].expect("visited links have a body");
            frames.push(Frame {
                name: links[l].name.clone(),
                body,
                placement: in_body,
                identity: in_body == Se3::identity(),
            });
            if let Some((mass, com_frame, i_com)) = &links[l].inertial {
                let p = in_body.compose(com_frame);
                let com = p.translation;
                let i_body = p.rotation * i_com * p.rotation.transpose();
                bodies[body].inertia += Inertia::from_com(*mass, com, i_body);
                has_inertial[body] = true;
            }
            for &j in &children[l] {
                let joint = &joints[j];
                if joint.moving {
                    let b = bodies.len();
                    bodies.push(Body {
                        name: links[joint.child].name.clone(),
                        parent: Some(body),
                        placement: in_body.compose(&joint.origin),
                        axis: joint.axis,
                        inertia: Inertia::zero(),
                        central: CentralInertia::default(),
                        fast_axis: None,
                    });
                    has_inertial.push(false);
                    joint_names.push(joint.name.clone());
                    link_body[joint.child] = Some((b, Se3::identity()));
                } else {
                    link_body[joint.child] = Some((body, in_body.compose(&joint.origin)));
                }
            }
            // Push in reverse so that the first child is visited first. Moving bodies are
            // numbered when their parent is visited, which keeps parent < child; the
            // depth-first order of the joint numbering follows from visiting subtrees whole.
            for &j in children[l].iter().rev() {
                stack.push(joints[j].child);
            }
        }
        if let Some(l) = (0..links.len()).find(|&l| link_body[l].is_none()) {
            return Err(ModelError::Loop(links[l].name.clone()));
        }
        for (b, body) in bodies.iter().enumerate() {
            if !has_inertial[b] {
                return Err(ModelError::MissingInertial {
                    link: body.name.clone(),
                });
            }
        }

        let mut model = Model {
            name: robot_name,
            bodies,
            joint_names,
            frame_index: HashMap::new(),
            frames,
            feet: Vec::new(),
            hands: Vec::new(),
            sole: SoleGeometry::default(),
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            total_mass: 0.0,
        };
        model.renumber_depth_first();
        for body in model.bodies.iter_mut() {
            body.central = CentralInertia::from_inertia(&body.inertia);
        }
        for body in model.bodies.iter_mut().skip(1) {
            if body.placement.rotation == Matrix3::identity() {
                body.fast_axis = (0..3).find_map(|k| {
                    let a = body.axis;
                    let others = (0..3).filter(|&i| i != k).all(|i| a[i] == 0.0);
                    (others && a[k].abs() == 1.0).then_some((k, a[k]))
                });
            }
        }
        model.frame_index = model
            .frames
            .iter()
            .enumerate()
            .map(|(i, f)| (f.name.clone(), i))
            .collect();
        model.total_mass = model.bodies.iter().map(|b| b.inertia.mass).sum();
        let ids = |names: &[&str]| -> Vec<FrameId> {
            if names.iter().all(|n| model.frame_index.contains_key(*n)) {
                names
                    .iter()
                    .map(|n| FrameId(model.frame_index[*n]))
                    .collect()
            } else {
                Vec::new()
            }
        };
        model.feet = ids(&DEFAULT_FEET);
        model.hands = ids(&DEFAULT_HANDS);
        Ok(model)
    }

    /// Renumbers the bodies so that each subtree's bodies are contiguous (true depth-first
    /// order, as Pinocchio numbers joints), keeping parent < child.
    fn renumber_depth_first(&mut self) {
        let n = self.bodies.len();
        let mut kids: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (b, body) in self.bodies.iter().enumerate().skip(1) {
            kids[body.parent.expect("non-root bodies have parents")].push(b);
        }
        let mut order = Vec::with_capacity(n);
        let mut stack = vec![0usize];
        while let Some(b) = stack.pop() {
            order.push(b);
            for &k in kids[b].iter().rev() {
                stack.push(k);
            }
        }
        let mut new_of_old = vec![0usize; n];
        for (new, &old) in order.iter().enumerate() {
            new_of_old[old] = new;
        }
        let mut bodies: Vec<Body> = order.iter().map(|&o| self.bodies[o].clone()).collect();
        for body in bodies.iter_mut() {
            body.parent = body.parent.map(|p| new_of_old[p]);
        }
        let names: Vec<String> = order
            .iter()
            .skip(1)
            .map(|&o| self.joint_names[o - 1].clone())
            .collect();
        for f in self.frames.iter_mut() {
            f.body = new_of_old[f.body];
        }
        self.bodies = bodies;
        self.joint_names = names;
    }

    /// Chooses which frames are the feet (sole frames, 6-D contacts) and the hands (points,
    /// 3-D tasks) for which [`crate::compute_all`] computes Jacobians.
    pub fn with_end_effectors(
        mut self,
        feet: &[&str],
        hands: &[&str],
    ) -> Result<Model, ModelError> {
        let feet = feet
            .iter()
            .map(|n| self.frame_id(n))
            .collect::<Result<Vec<_>, _>>()?;
        let hands = hands
            .iter()
            .map(|n| self.frame_id(n))
            .collect::<Result<Vec<_>, _>>()?;
        self.feet = feet;
        self.hands = hands;
        Ok(self)
    }

    /// Sets the sole rectangle used by the contact models.
    pub fn with_sole_geometry(mut self, sole: SoleGeometry) -> Model {
        self.sole = sole;
        self
    }

    /// The URDF's robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Length of `q`: 7 + number of revolute joints.
    pub fn nq(&self) -> usize {
        7 + self.joint_names.len()
    }
    /// Length of `qd`: 6 + number of revolute joints (26 for the humanoid).
    pub fn nv(&self) -> usize {
        6 + self.joint_names.len()
    }
    /// Number of revolute joints.
    pub fn n_joints(&self) -> usize {
        self.joint_names.len()
    }
    /// Revolute joint names in coordinate order: joint `j` is `q[7 + j]` and `qd[6 + j]`.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    /// Index `j` of a revolute joint (`q[7 + j]`, `qd[6 + j]`).
    pub fn joint_index(&self, name: &str) -> Result<usize, ModelError> {
        self.joint_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ModelError::UnknownJoint(name.to_string()))
    }
    /// The bodies: 0 is the floating base, body `j + 1` is moved by joint `j`.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// Every URDF link as a frame.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// One frame.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }
    /// Looks a frame (link) up by name.
    pub fn frame_id(&self, name: &str) -> Result<FrameId, ModelError> {
        self.frame_index
            .get(name)
            .map(|&i| FrameId(i))
            .ok_or_else(|| ModelError::UnknownFrame(name.to_string()))
    }
    /// The foot (sole) frames, in order: `[r_sole, l_sole]` for the humanoid.
    pub fn feet(&self) -> &[FrameId] {
        &self.feet
    }
    /// The hand-point frames, in order: `[r_hand, l_hand]` for the humanoid.
    pub fn hands(&self) -> &[FrameId] {
        &self.hands
    }
    /// The sole rectangle (default: 0.10 m x 0.06 m, half-lengths 0.05 x 0.03).
    pub fn sole_geometry(&self) -> SoleGeometry {
        self.sole
    }
    /// Gravity in world axes, `(0, 0, -9.81)`.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }
    /// The neutral configuration: base at the origin, identity orientation, joints at 0.
    pub fn neutral(&self) -> nalgebra::DVector<f64> {
        let mut q = nalgebra::DVector::zeros(self.nq());
        q[6] = 1.0;
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn humanoid_structure() {
        let m = Model::humanoid();
        assert_eq!(m.n_joints(), 20);
        assert_eq!(m.name(), "humanoid");
        for (b, body) in m.bodies().iter().enumerate().skip(1) {
            assert!(body.parent().unwrap() < b);
        }
        assert_eq!(m.joint_names()[0], "r_hip_yaw");
        assert_eq!(m.joint_names()[5], "r_ankle_roll");
        assert_eq!(m.joint_names()[6], "l_hip_yaw");
        assert_eq!(m.joint_names()[12], "r_shoulder_pitch");
        assert_eq!(m.joint_names()[19], "l_elbow_pitch");
        assert_eq!(m.feet().len(), 2);
        assert_eq!(m.hands().len(), 2);
        // The head is welded to the waist.
        let head = m.frame_id("head").unwrap();
        assert_eq!(m.frame(head).body(), 0);
        assert!((m.bodies()[0].inertia().mass - 2.8).abs() < 1e-12);
    }
}
