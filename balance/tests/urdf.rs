//! Loading URDFs: a user's robot, and every kind of bad file giving its error, not a panic.

use balance::{compute_all, crba, rnea, Data, Model, ModelError};
use nalgebra::{DVector, Vector3};

const LINK: &str =
    r#"<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{LINK}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/></joint>"#
    )
}

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="test">{body}</robot>"#)
}

/// A floating base with one arm of two links and a tool frame.
fn arm() -> String {
    robot(&format!(
        "{}{}{}{}{}{}<link name=\"tool\"/>",
        link("base"),
        link("upper"),
        link("lower"),
        joint("shoulder", "revolute", "base", "upper"),
        joint("elbow", "continuous", "upper", "lower"),
        joint("tool_fixed", "fixed", "lower", "tool"),
    ))
}

#[test]
fn a_users_urdf_loads_and_computes() {
    let model = Model::from_urdf_str(&arm()).unwrap();
    assert_eq!(model.nv(), 8);
    assert_eq!(model.joint_names(), ["shoulder", "elbow"]);
    let mut data = Data::new(&model);
    let mut q = model.neutral();
    q[7] = 0.4;
    q[8] = -0.9;
    let qd = DVector::from_fn(8, |i, _| 0.1 * i as f64 - 0.3);
    compute_all(&model, &mut data, &q, &qd);
    let mut j = nalgebra::Matrix6xX::zeros(8);
    let tool = model.frame_id("tool").unwrap();
    balance::frame_jacobian(&model, &data, tool, balance::ReferenceFrame::Local, &mut j);
    // The tool moves with both joints: every column is used.
    assert!((0..8).all(|c| j.column(c).amax() > 0.0));
    let m = crba(&model, &mut data, &q).clone();
    compute_all(&model, &mut data, &q, &qd);
    let qdd = DVector::from_element(8, 0.7);
    let lhs = &m * &qdd + data.bias() + data.gravity();
    let tau = rnea(&model, &mut data, &q, &qd, &qdd);
    assert!((lhs - tau).norm() < 1e-10);
    assert!((model.total_mass() - 3.0).abs() < 1e-15);
    assert!(matches!(
        model.frame_id("nope"),
        Err(ModelError::UnknownFrame(n)) if n == "nope"
    ));
}

#[test]
fn fixed_links_with_mass_are_welded_to_their_parent() {
    // A base with a massive link welded 0.2 m above it.
    let welded = robot(&format!(
        "{}{}<joint name=\"w\" type=\"fixed\"><parent link=\"base\"/><child link=\"top\"/><origin xyz=\"0 0 0.2\" rpy=\"0.3 0 0\"/></joint>",
        link("base"),
        link("top")
    ));
    let model = Model::from_urdf_str(&welded).unwrap();
    assert_eq!(model.bodies().len(), 1);
    assert_eq!(model.frames().len(), 2);
    let i = model.bodies()[0].inertia();
    assert!((i.mass - 2.0).abs() < 1e-15);
    assert!((i.com() - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-15);
    // Two 0.01 kg m^2 spheres-like inertias plus 2 * 1 kg * 0.1^2 about the common CoM in x.
    assert!((i.inertia_about_com()[(0, 0)] - (0.02 + 0.02)).abs() < 1e-12);
}

#[test]
fn massless_links_have_zero_mass_unless_the_mass_matrix_is_singular() {
    // A moving link without <inertial> at the end of the tree moves no mass: M is singular.
    let bad = robot(&format!(
        "{}<link name=\"upper\"/>{}",
        link("base"),
        joint("shoulder", "revolute", "base", "upper")
    ));
    let err = Model::from_urdf_str(&bad).unwrap_err();
    assert_eq!(
        err,
        ModelError::SingularMassMatrix {
            joint: "joint \"shoulder\"".into()
        }
    );
    assert!(err.to_string().contains("shoulder"));
    // A massless link between massive ones is accepted with zero mass (as Pinocchio does):
    // the elbow's link carries the mass of the forearm welded below it.
    let middle = robot(&format!(
        "{}<link name=\"upper\"/>{}{}{}",
        link("base"),
        link("lower"),
        joint("shoulder", "revolute", "base", "upper"),
        joint("elbow", "continuous", "upper", "lower"),
    ));
    let model = Model::from_urdf_str(&middle).unwrap();
    assert_eq!(model.bodies()[1].inertia().mass, 0.0);
    assert!((model.total_mass() - 2.0).abs() < 1e-15);
    let mut data = Data::new(&model);
    let m = crba(&model, &mut data, &model.neutral()).clone();
    assert!(m.cholesky().is_some());
    // A massless dummy root welded to a massive link is accepted.
    let dummy_root = robot(&format!(
        "<link name=\"root\"/>{}{}",
        link("pelvis"),
        joint("root_fixed", "fixed", "root", "pelvis")
    ));
    assert!(Model::from_urdf_str(&dummy_root).is_ok());
    // Limits are read, and lower > upper is refused.
    let limits = robot(&format!(
        "{}{}<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 1 0\"/><limit lower=\"1\" upper=\"-1\"/></joint>",
        link("a"),
        link("b")
    ));
    assert!(matches!(
        Model::from_urdf_str(&limits),
        Err(ModelError::InvalidLimits { joint, .. }) if joint == "j"
    ));
}

fn err(text: &str) -> ModelError {
    match Model::from_urdf_str(text) {
        Ok(_) => panic!("expected an error for {text}"),
        Err(e) => {
            // Every error has a non-empty, human message.
            assert!(!e.to_string().is_empty());
            e
        }
    }
}

#[test]
fn bad_urdfs_give_named_errors() {
    assert!(matches!(err("<robot><link name="), ModelError::Xml(_)));
    assert!(matches!(err("not xml at all"), ModelError::Xml(_)));
    assert!(matches!(err("<model/>"), ModelError::NotARobot(t) if t == "model"));
    assert!(matches!(err(&robot("")), ModelError::NoLinks));
    for kind in ["prismatic", "planar", "floating", "spherical", "screw"] {
        let text = robot(&format!(
            "{}{}{}",
            link("a"),
            link("b"),
            joint("j", kind, "a", "b")
        ));
        assert_eq!(
            err(&text),
            ModelError::UnsupportedJoint {
                joint: "j".into(),
                kind: kind.into()
            }
        );
    }
    // A loop: a -> b -> c -> b is two parents; a cycle b -> c -> b detached from the root.
    let cycle = robot(&format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("bc", "revolute", "b", "c"),
        joint("cb", "revolute", "c", "b"),
    ));
    assert!(matches!(err(&cycle), ModelError::Loop(_)));
    let full_cycle = robot(&format!(
        "{}{}{}{}",
        link("a"),
        link("b"),
        joint("ab", "revolute", "a", "b"),
        joint("ba", "revolute", "b", "a"),
    ));
    assert!(matches!(err(&full_cycle), ModelError::Loop(_)));
    let self_loop = robot(&format!(
        "{}{}",
        link("a"),
        joint("aa", "revolute", "a", "a")
    ));
    assert!(matches!(err(&self_loop), ModelError::Loop(l) if l == "a"));
    let two_parents = robot(&format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("ac", "revolute", "a", "c"),
        joint("bc", "revolute", "b", "c"),
    ));
    assert_eq!(
        err(&two_parents),
        ModelError::MultipleParents {
            link: "c".into(),
            first: "ac".into(),
            second: "bc".into()
        }
    );
    let two_roots = robot(&format!("{}{}", link("a"), link("b")));
    assert_eq!(
        err(&two_roots),
        ModelError::MultipleRoots(vec!["a".into(), "b".into()])
    );
    let unknown = robot(&format!(
        "{}{}",
        link("a"),
        joint("j", "revolute", "a", "ghost")
    ));
    assert_eq!(
        err(&unknown),
        ModelError::UnknownLink {
            joint: "j".into(),
            link: "ghost".into()
        }
    );
    let dup = robot(&format!("{}{}", link("a"), link("a")));
    assert!(matches!(
        err(&dup),
        ModelError::DuplicateName {
            element: "link",
            ..
        }
    ));
    let bad_number = robot(
        r#"<link name="a"><inertial><mass value="heavy"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>"#,
    );
    assert!(
        matches!(err(&bad_number), ModelError::InvalidNumber { attribute, .. } if attribute == "value")
    );
    let nan = robot(
        r#"<link name="a"><inertial><origin xyz="0 NaN 0"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>"#,
    );
    assert!(matches!(err(&nan), ModelError::InvalidNumber { .. }));
    let short = robot(
        r#"<link name="a"><inertial><origin xyz="0 0"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>"#,
    );
    assert!(matches!(err(&short), ModelError::InvalidNumber { .. }));
    let negative = robot(
        r#"<link name="a"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>"#,
    );
    assert!(matches!(err(&negative), ModelError::InvalidInertial { link, .. } if link == "a"));
    let not_psd = robot(
        r#"<link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="-1" izz="1"/></inertial></link>"#,
    );
    assert!(matches!(err(&not_psd), ModelError::InvalidInertial { .. }));
    let no_mass =
        robot(r#"<link name="a"><inertial><inertia ixx="1" iyy="1" izz="1"/></inertial></link>"#);
    assert!(matches!(err(&no_mass), ModelError::Missing { .. }));
    let zero_axis = robot(&format!(
        "{}{}<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint>",
        link("a"),
        link("b")
    ));
    assert_eq!(
        err(&zero_axis),
        ModelError::InvalidAxis { joint: "j".into() }
    );
    let no_type = robot(&format!(
        "{}{}<joint name=\"j\"><parent link=\"a\"/><child link=\"b\"/></joint>",
        link("a"),
        link("b")
    ));
    assert!(matches!(err(&no_type), ModelError::Missing { .. }));
    let no_child = robot(&format!(
        "{}<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>",
        link("a")
    ));
    assert!(matches!(err(&no_child), ModelError::Missing { .. }));
    let no_name = robot("<link/>");
    assert!(matches!(err(&no_name), ModelError::Missing { .. }));
    // Name look-ups.
    let model = Model::humanoid();
    assert_eq!(
        model.frame_id("r_foot_typo").unwrap_err(),
        ModelError::UnknownFrame("r_foot_typo".into())
    );
    assert_eq!(
        model.joint_index("r_knee").unwrap_err(),
        ModelError::UnknownJoint("r_knee".into())
    );
    assert!(matches!(
        Model::from_urdf_file("/nonexistent/robot.urdf"),
        Err(ModelError::Io { .. })
    ));
}

#[test]
fn truncated_or_mangled_urdf_never_panics() {
    let text = balance::model::HUMANOID_URDF;
    let bytes: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
    for &cut in bytes.iter().step_by(53) {
        let _ = Model::from_urdf_str(&text[..cut]);
    }
    // Mangle single characters throughout the file.
    for (n, &at) in bytes.iter().step_by(211).enumerate() {
        let mut s = String::from(&text[..at]);
        s.push(['"', '<', '>', '-', 'x', '9'][n % 6]);
        s.push_str(&text[at..]);
        let _ = Model::from_urdf_str(&s);
    }
}

#[test]
fn effort_limits_are_read_and_checked() {
    let with_limit = |limit: &str| {
        robot(&format!(
            "{}{}<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"upper\"/><axis xyz=\"0 1 0\"/>{limit}</joint>",
            link("base"),
            link("upper"),
        ))
    };
    let m = Model::from_urdf_str(&with_limit(
        r#"<limit lower="-1" upper="1" effort="3.5" velocity="2"/>"#,
    ))
    .unwrap();
    assert_eq!(m.bodies()[m.joint_body(0)].effort(), Some(3.5));
    // No effort attribute, or no <limit>: no torque limit.
    let m = Model::from_urdf_str(&with_limit(r#"<limit lower="-1" upper="1"/>"#)).unwrap();
    assert_eq!(m.bodies()[m.joint_body(0)].effort(), None);
    let m = Model::from_urdf_str(&with_limit("")).unwrap();
    assert_eq!(m.bodies()[m.joint_body(0)].effort(), None);
    // A negative or malformed one is an error naming the joint.
    match Model::from_urdf_str(&with_limit(r#"<limit lower="-1" upper="1" effort="-2"/>"#)) {
        Err(e @ ModelError::InvalidEffort { .. }) => {
            assert!(e.to_string().contains("\"j\"") && e.to_string().contains("-2"))
        }
        other => panic!("{other:?}"),
    }
    match Model::from_urdf_str(&with_limit(r#"<limit effort="lots"/>"#)) {
        Err(e @ ModelError::InvalidNumber { .. }) => assert!(e.to_string().contains("effort")),
        other => panic!("{other:?}"),
    }
    // The shipped robots' limits.
    let h = Model::humanoid();
    for j in 0..h.n_joints() {
        assert_eq!(h.bodies()[h.joint_body(j)].effort(), Some(2.5));
    }
}
