//! The robot: an immutable kinematic tree of rigid bodies built from a URDF.
//!
//! The URDF's root link is the floating base (its 6-DOF "free-flyer" joint is implicit, as in
//! Pinocchio's `buildModel(urdf, JointModelFreeFlyer())`). Every `revolute` or `continuous`
//! joint becomes one degree of freedom. A link on a `fixed` joint is welded to its parent: its
//! inertia (if it has one) is added to the parent body and it becomes a named *frame*.
//! `prismatic`, `planar`, `floating` and `spherical` joints are refused with
//! [`ModelError::UnsupportedJoint`].
//!
//! The model is the robot's physics only. Which frames are the feet and the hands, and the
//! soles' rectangle, are task choices: see [`crate::task::Task`].
//!
//! # Coordinates
//!
//! - `q` (length [`Model::nq`] = 7 + n): base position in world, base orientation as a unit
//!   quaternion `[x, y, z, w]`, then the n joint angles in the order of [`Model::joint_names`].
//! - `qd` (length [`Model::nv`] = 6 + n): the base twist in the **base frame**, linear first
//!   (`v_B`, `omega_B`), then the joint rates. This is Pinocchio's free-flyer convention.
//! - [`Model::idx_v`] / [`Model::idx_q`] give, per body, where its joint's coordinates start
//!   (Pinocchio's `idx_v` / `idx_q`): body 0 (the base) owns `qd[0..6]` and `q[0..7]`.
//!
//! Joints are numbered depth first from the root, children in the order their joints appear
//! in the file; a body's parent always has a smaller index and each subtree's bodies are
//! contiguous. (Pinocchio, through urdfdom, orders siblings by joint name instead: where a
//! file's order differs, compare with Pinocchio by joint name.)
//!
//! # Inertials
//!
//! A link without `<inertial>` has zero mass, as in Pinocchio. A model whose mass matrix is
//! then singular (a joint that moves no mass) is refused with
//! [`ModelError::SingularMassMatrix`], naming the joint.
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
//! // The first joint (r_hip_yaw) moves body 1, whose velocity coordinate is qd[6].
//! assert_eq!(model.idx_v(1), 6);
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
#[non_exhaustive]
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
    /// The mass matrix is singular: this joint moves no mass (for example a chain of links
    /// without `<inertial>` at the end of the tree).
    SingularMassMatrix {
        /// The joint (or `"floating base"`) whose pivot vanished.
        joint: String,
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
    /// A `<limit>` with `lower > upper`.
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// A `<limit>` whose `effort` is negative or not a number.
    InvalidEffort {
        /// The joint.
        joint: String,
        /// The value read.
        effort: f64,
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
            ModelError::SingularMassMatrix { joint } => write!(
                f,
                "the mass matrix is singular: {joint} moves no mass (links without <inertial> have zero mass; give the links it moves an <inertial>)"
            ),
            ModelError::InvalidInertial { link, reason } => {
                write!(f, "link {link:?} has an invalid <inertial>: {reason}")
            }
            ModelError::InvalidAxis { joint } => {
                write!(f, "joint {joint:?} has a zero or non-finite axis")
            }
            ModelError::InvalidLimits {
                joint,
                lower,
                upper,
            } => write!(
                f,
                "joint {joint:?} has lower limit {lower} above its upper limit {upper}"
            ),
            ModelError::InvalidEffort { joint, effort } => write!(
                f,
                "joint {joint:?} has effort limit {effort}; it must be a non-negative number (N m)"
            ),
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
    limits: Option<(f64, f64)>,
    effort: Option<f64>,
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
    /// The joint's position limits `(lower, upper)` from its `<limit>` (`None` for a
    /// continuous joint, a revolute joint without `<limit>`, and the base).
    pub fn limits(&self) -> Option<(f64, f64)> {
        self.limits
    }
    /// The joint's torque limit (N m) from its `<limit effort>`: `|tau| <= effort`. `None`
    /// without a `<limit>` or `effort` attribute, and for the base.
    pub fn effort(&self) -> Option<f64> {
        self.effort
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

/// The robot: an immutable tree of rigid bodies, joint axes, placements, inertias and named
/// frames. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct Model {
    name: String,
    bodies: Vec<Body>,
    joint_names: Vec<String>,
    idx_v: Vec<usize>,
    idx_q: Vec<usize>,
    frames: Vec<Frame>,
    frame_index: HashMap<String, usize>,
    gravity: Vector3<f64>,
    total_mass: f64,
}

// ---------------------------------------------------------------------------------------
// Loading, in three stages: `parse` (XML -> links and joints, each checked on its own),
// `tree` (the link graph -> a root and a depth-first order), `number` (bodies, frames and
// coordinate indices in that order).
// ---------------------------------------------------------------------------------------

/// A `<link>`: its name and `(mass, inertial frame, inertia about the CoM)`.
struct RawLink {
    name: String,
    inertial: Option<(f64, Se3, Matrix3<f64>)>,
}

/// A `<joint>`, its links as indices into the link list.
struct RawJoint {
    name: String,
    moving: bool,
    parent: usize,
    child: usize,
    origin: Se3,
    axis: Vector3<f64>,
    limits: Option<(f64, f64)>,
    effort: Option<f64>,
}

/// What the XML says, before any tree is built.
struct RawRobot {
    name: String,
    links: Vec<RawLink>,
    joints: Vec<RawJoint>,
}

/// The link graph as a rooted tree: the links in depth-first order (children in the order
/// their joints appear in the file) and each link's parent joint.
struct Tree {
    order: Vec<usize>,
    parent_joint: Vec<Option<usize>>,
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

/// Stage 1: the XML's links and joints, each checked on its own.
fn parse(text: &str) -> Result<RawRobot, ModelError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| ModelError::Xml(e.to_string()))?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(ModelError::NotARobot(robot.tag_name().name().to_string()));
    }
    let name = robot.attribute("name").unwrap_or("").to_string();
    let elements = |tag: &'static str| {
        robot
            .children()
            .filter(move |c| c.is_element() && c.tag_name().name() == tag)
    };

    let mut links: Vec<RawLink> = Vec::new();
    let mut link_index: HashMap<String, usize> = HashMap::new();
    for node in elements("link") {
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

    let mut joints: Vec<RawJoint> = Vec::new();
    let mut joint_names: HashMap<String, ()> = HashMap::new();
    for node in elements("joint") {
        let joint = parse_joint(node, &link_index)?;
        if joint_names.insert(joint.name.clone(), ()).is_some() {
            return Err(ModelError::DuplicateName {
                element: "joint",
                name: joint.name,
            });
        }
        if joint.parent == joint.child {
            return Err(ModelError::Loop(links[joint.parent].name.clone()));
        }
        joints.push(joint);
    }
    Ok(RawRobot {
        name,
        links,
        joints,
    })
}

fn parse_joint(
    node: roxmltree::Node<'_, '_>,
    link_index: &HashMap<String, usize>,
) -> Result<RawJoint, ModelError> {
    let name = name_of(node, "joint")?;
    let ctx = || format!("joint {name:?}");
    let kind = node.attribute("type").ok_or_else(|| ModelError::Missing {
        context: ctx(),
        what: "attribute \"type\"".to_string(),
    })?;
    let (moving, limited) = match kind {
        "revolute" => (true, true),
        "continuous" => (true, false),
        "fixed" => (false, false),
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
    let origin = origin(node, &ctx)?;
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
    let limits = match (limited, child(node, "limit")) {
        (true, Some(l)) => {
            let lower = numbers::<1>(l, "lower", &ctx, Some([f64::NEG_INFINITY]));
            let upper = numbers::<1>(l, "upper", &ctx, Some([f64::INFINITY]));
            let ([lower], [upper]) = (lower?, upper?);
            if lower > upper {
                return Err(ModelError::InvalidLimits {
                    joint: name,
                    lower,
                    upper,
                });
            }
            Some((lower, upper))
        }
        _ => None,
    };
    // The torque limit, on revolute and continuous joints alike (the URDF requires
    // `effort` on a revolute joint's <limit>; a missing one is taken as no limit).
    let effort = match (moving, child(node, "limit")) {
        (true, Some(l)) if l.attribute("effort").is_some() => {
            let [effort] = numbers::<1>(l, "effort", &ctx, None)?;
            if !(effort >= 0.0) {
                return Err(ModelError::InvalidEffort {
                    joint: name,
                    effort,
                });
            }
            Some(effort)
        }
        _ => None,
    };
    Ok(RawJoint {
        name,
        moving,
        parent,
        child: child_link,
        origin,
        axis,
        limits,
        effort,
    })
}

/// Stage 2: one root, every link reached once, in depth-first order.
fn tree(raw: &RawRobot) -> Result<Tree, ModelError> {
    let n = raw.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; n];
    for (j, joint) in raw.joints.iter().enumerate() {
        if let Some(first) = parent_joint[joint.child] {
            return Err(ModelError::MultipleParents {
                link: raw.links[joint.child].name.clone(),
                first: raw.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[joint.child] = Some(j);
    }
    let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.len() > 1 {
        return Err(ModelError::MultipleRoots(
            roots.iter().map(|&l| raw.links[l].name.clone()).collect(),
        ));
    }
    let Some(&root) = roots.first() else {
        // Every link has a parent: there is a loop.
        return Err(ModelError::Loop(raw.links[0].name.clone()));
    };
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for joint in &raw.joints {
        children[joint.parent].push(joint.child);
    }
    // Explicit stack; children pushed in reverse so that the first in the file is visited
    // first and each subtree is visited whole (preorder).
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        seen[l] = true;
        order.push(l);
        stack.extend(children[l].iter().rev());
    }
    if let Some(l) = (0..n).find(|&l| !seen[l]) {
        return Err(ModelError::Loop(raw.links[l].name.clone()));
    }
    Ok(Tree {
        order,
        parent_joint,
    })
}

/// Stage 3: bodies (numbered in the tree's depth-first order, so parent < child and
/// subtrees are contiguous), welded inertias, frames and coordinate indices.
fn number(raw: RawRobot, tree: &Tree) -> Model {
    // For each link: the body it belongs to and its placement in that body's frame.
    let mut link_body: Vec<(usize, Se3)> = vec![(0, Se3::identity()); raw.links.len()];
    let mut bodies: Vec<Body> = Vec::new();
    let mut joint_names = Vec::new();
    let mut frames = Vec::new();
    for &l in &tree.order {
        let (body, in_body) = match tree.parent_joint[l] {
            None => {
                bodies.push(Body::new(&raw.links[l].name, None, Se3::identity(), None));
                (0, Se3::identity())
            }
            Some(j) => {
                let joint = &raw.joints[j];
                let (parent_body, parent_in_body) = link_body[joint.parent];
                let placement = parent_in_body.compose(&joint.origin);
                if joint.moving {
                    let mut b = Body::new(
                        &raw.links[l].name,
                        Some(parent_body),
                        placement,
                        joint.limits,
                    );
                    b.axis = joint.axis;
                    b.effort = joint.effort;
                    bodies.push(b);
                    joint_names.push(joint.name.clone());
                    (bodies.len() - 1, Se3::identity())
                } else {
                    (parent_body, placement)
                }
            }
        };
        link_body[l] = (body, in_body);
        frames.push(Frame {
            name: raw.links[l].name.clone(),
            body,
            placement: in_body,
            identity: in_body == Se3::identity(),
        });
        if let Some((mass, com_frame, i_com)) = &raw.links[l].inertial {
            let p = in_body.compose(com_frame);
            let i_body = p.rotation * i_com * p.rotation.transpose();
            bodies[body].inertia += Inertia::from_com(*mass, p.translation, i_body);
        }
    }
    for body in bodies.iter_mut() {
        body.central = CentralInertia::from_inertia(&body.inertia);
        if body.parent.is_some() && body.placement.rotation == Matrix3::identity() {
            let a = body.axis;
            body.fast_axis = (0..3).find_map(|k| {
                let others = (0..3).filter(|&i| i != k).all(|i| a[i] == 0.0);
                (others && a[k].abs() == 1.0).then_some((k, a[k]))
            });
        }
    }
    // One coordinate per revolute joint, in body order; the base has 7 (q) and 6 (qd).
    let idx_v = (0..bodies.len())
        .map(|b| if b == 0 { 0 } else { 5 + b })
        .collect();
    let idx_q = (0..bodies.len())
        .map(|b| if b == 0 { 0 } else { 6 + b })
        .collect();
    let frame_index = frames
        .iter()
        .enumerate()
        .map(|(i, f)| (f.name.clone(), i))
        .collect();
    let total_mass = bodies.iter().map(|b| b.inertia.mass).sum();
    Model {
        name: raw.name,
        bodies,
        joint_names,
        idx_v,
        idx_q,
        frames,
        frame_index,
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        total_mass,
    }
}

impl Body {
    fn new(name: &str, parent: Option<usize>, placement: Se3, limits: Option<(f64, f64)>) -> Body {
        Body {
            name: name.to_string(),
            parent,
            placement,
            axis: Vector3::zeros(),
            limits,
            effort: None,
            inertia: Inertia::zero(),
            central: CentralInertia::default(),
            fast_axis: None,
        }
    }
}

/// Refuses a model whose mass matrix is singular at the neutral configuration (a joint, or
/// the base, that moves no mass): the Cholesky pivot of its coordinate vanishes. Massless
/// links are fine otherwise.
fn check_mass_matrix(model: &Model) -> Result<(), ModelError> {
    let mut data = crate::dynamics::Data::new(model);
    let m = crate::dynamics::crba(model, &mut data, &model.neutral()).clone();
    let nv = model.nv();
    let scale = (0..nv).map(|i| m[(i, i)].abs()).fold(0.0, f64::max);
    let mut l = m;
    for k in 0..nv {
        let mut d = l[(k, k)];
        for p in 0..k {
            d -= l[(k, p)] * l[(k, p)];
        }
        if !(d > 1e-12 * scale) {
            let joint = if k < 6 {
                "the floating base".to_string()
            } else {
                format!("joint {:?}", model.joint_names[k - 6])
            };
            return Err(ModelError::SingularMassMatrix { joint });
        }
        let d = d.sqrt();
        l[(k, k)] = d;
        for i in k + 1..nv {
            let mut s = l[(i, k)];
            for p in 0..k {
                s -= l[(i, p)] * l[(k, p)];
            }
            l[(i, k)] = s / d;
        }
    }
    Ok(())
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

    /// Builds a model from URDF text. The root link is the floating base.
    pub fn from_urdf_str(text: &str) -> Result<Model, ModelError> {
        let raw = parse(text)?;
        let tree = tree(&raw)?;
        let model = number(raw, &tree);
        check_mass_matrix(&model)?;
        Ok(model)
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
    /// The body moved by joint `j`.
    pub fn joint_body(&self, j: usize) -> usize {
        j + 1
    }
    /// The first velocity coordinate of body `b`'s joint: `qd[idx_v(b)]` (the base: 0..6).
    #[inline]
    pub fn idx_v(&self, b: usize) -> usize {
        self.idx_v[b]
    }
    /// The first configuration coordinate of body `b`'s joint: `q[idx_q(b)]` (the base:
    /// 0..7).
    #[inline]
    pub fn idx_q(&self, b: usize) -> usize {
        self.idx_q[b]
    }
    /// The bodies: 0 is the floating base, body `j + 1` is moved by joint `j`.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// The bodies whose joints move `body`: the body itself up to (not including) the base.
    pub fn supporting_bodies(&self, body: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut b = body;
        while b != 0 {
            out.push(b);
            b = self.bodies[b].parent.unwrap_or(0);
        }
        out
    }
    /// The velocity columns of the joints that move `body`, from the body up to the base.
    pub fn supporting_columns(&self, body: usize) -> Vec<usize> {
        self.supporting_bodies(body)
            .into_iter()
            .map(|b| self.idx_v[b])
            .collect()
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
            assert_eq!(m.idx_v(b), 6 + (b - 1));
            assert_eq!(m.idx_q(b), 7 + (b - 1));
        }
        assert_eq!(m.joint_names()[0], "r_hip_yaw");
        assert_eq!(m.joint_names()[5], "r_ankle_roll");
        assert_eq!(m.joint_names()[6], "l_hip_yaw");
        assert_eq!(m.joint_names()[12], "r_shoulder_pitch");
        assert_eq!(m.joint_names()[19], "l_elbow_pitch");
        // The head is welded to the waist.
        let head = m.frame_id("head").unwrap();
        assert_eq!(m.frame(head).body(), 0);
        assert!((m.bodies()[0].inertia().mass - 2.8).abs() < 1e-12);
        // Limits from <limit>: the knee bends one way.
        let knee = m.joint_index("r_knee_pitch").unwrap();
        assert_eq!(m.bodies()[m.joint_body(knee)].limits(), Some((0.0, 2.4)));
        assert_eq!(m.bodies()[m.joint_body(knee)].effort(), Some(2.5));
        assert_eq!(m.bodies()[0].effort(), None);
        let sole = m.frame(m.frame_id("r_sole").unwrap()).body();
        assert_eq!(m.supporting_columns(sole), vec![11, 10, 9, 8, 7, 6]);
    }
}
