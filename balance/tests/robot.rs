//! Robots other than the paper's: robot files, the default crouch, and every kind of bad
//! input giving a clear error (never a panic or a NaN), through the library and the
//! `balance table3` command line.

use balance::posture::{check_posture, crouch, CrouchOptions, PostureError};
use balance::robot::{PostureSource, RobotError, RobotSpec};
use balance::task::TaskError;
use balance::{forward_kinematics, Data, Model, Robot, Task};
use std::path::PathBuf;
use std::process::Command;

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models")
}

fn talos_spec() -> RobotSpec {
    RobotSpec::from_toml_file(models().join("talos/talos.toml")).unwrap()
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_balance"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_crouch_of_talos_bends_the_knees_with_flat_soles_on_the_ground() {
    let robot = talos_spec().load().unwrap();
    let (model, task) = (&robot.model, &robot.task);
    assert_eq!(model.n_joints(), 32);
    assert!((model.total_mass() - 90.272192).abs() < 1e-6);
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &robot.posture);
    let soles = task.feet.map(|f| *data.frame_placement(f));
    for s in &soles {
        assert!(s.translation.z.abs() < 1e-12, "on z = 0");
        assert!((s.rotation[(2, 2)] - 1.0).abs() < 1e-12, "flat");
    }
    // Where they stood in the zero pose: 0.17 m apart, the midpoint at the origin.
    assert!((soles[1].translation.y - soles[0].translation.y - 0.17).abs() < 1e-9);
    assert!((soles[0].translation + soles[1].translation).norm() < 1e-12);
    // The base went down 5 % of the hip-to-sole height (0.812 m), and stays upright.
    let zero = model.neutral();
    let mut d0 = Data::new(model);
    forward_kinematics(model, &mut d0, &zero);
    let hip = model.frame_id("leg_left_1_link").unwrap();
    let sole = task.feet[1];
    let h0 = d0.frame_placement(hip).translation.z - d0.frame_placement(sole).translation.z;
    let h1 = data.frame_placement(hip).translation.z - soles[1].translation.z;
    assert!((h0 - h1 - 0.05 * h0).abs() < 1e-9, "{h0} -> {h1}");
    assert!((data.body_placement(0).rotation[(2, 2)] - 1.0).abs() < 1e-12);
    let knee = model.joint_index("leg_left_4_joint").unwrap();
    assert!(robot.posture[7 + knee] > 0.3, "bent knee");
    // Within every joint's limits (check_posture passes on its own output).
    assert!(check_posture(model, task, &robot.posture).is_ok());
}

#[test]
fn the_papers_robot_file_is_the_default() {
    let file = RobotSpec::from_toml_file(models().join("humanoid.toml")).unwrap();
    let builtin = RobotSpec::humanoid();
    assert_eq!(file.feet, builtin.feet);
    assert_eq!(file.posture, builtin.posture);
    let a = file.load().unwrap();
    let b = Robot::humanoid().unwrap();
    assert_eq!(a.posture, b.posture);
    assert_eq!(a.shift, 0.035);
}

#[test]
fn bad_robots_give_named_errors() {
    // Unknown frame.
    let mut spec = talos_spec();
    spec.feet[1] = "left_foot_typo".into();
    let e = spec.load().unwrap_err();
    assert!(
        matches!(&e, RobotError::Task(TaskError::UnknownFrame { name, .. }) if name == "left_foot_typo")
    );
    assert!(e.to_string().contains("left_foot_typo"));
    // A foot frame welded to the base: not at the end of a chain of joints.
    let mut spec = talos_spec();
    spec.feet[0] = "base_link".into();
    let e = spec.load().unwrap_err();
    assert!(matches!(
        &e,
        RobotError::Task(TaskError::NotOnAChain { role: "foot", .. })
    ));
    assert!(e.to_string().contains("base_link"), "{e}");
    // A bad sole.
    let mut spec = talos_spec();
    spec.sole = [0.2, 0.0];
    assert!(matches!(
        spec.load().unwrap_err(),
        RobotError::Task(TaskError::InvalidSole { .. })
    ));
}

#[test]
fn bad_postures_give_named_errors() {
    let model = Model::humanoid();
    let task = Task::humanoid(&model).unwrap();
    let good = Robot::humanoid().unwrap().posture;
    let j = |n: &str| 7 + model.joint_index(n).unwrap();
    // A tilted sole: named, with its tilt.
    let mut q = good.clone();
    q[j("r_ankle_roll")] += 0.1;
    match check_posture(&model, &task, &q).unwrap_err() {
        PostureError::Tilted { sole, tilt } => {
            assert_eq!(sole, "r_sole");
            assert!((tilt - 0.1).abs() < 1e-9, "tilt {tilt}");
        }
        other => panic!("{other:?}"),
    }
    // Straight legs (the zero pose): singular.
    let e = check_posture(&model, &task, &model.neutral()).unwrap_err();
    assert!(
        matches!(&e, PostureError::SingularLeg { foot, .. } if foot == "r_sole"),
        "{e:?}"
    );
    assert!(e.to_string().contains("singular"));
    // Joint limits.
    let mut q = good.clone();
    q[j("l_knee_pitch")] = -0.2;
    let e = check_posture(&model, &task, &q).unwrap_err();
    assert!(matches!(&e, PostureError::JointLimit { joint, .. } if joint == "l_knee_pitch"));
    // Soles at different heights.
    let mut q = good.clone();
    q[j("r_knee_pitch")] += 0.2;
    q[j("r_hip_pitch")] -= 0.1;
    q[j("r_ankle_pitch")] -= 0.1;
    assert!(matches!(
        check_posture(&model, &task, &q).unwrap_err(),
        PostureError::Heights { .. }
    ));
    // Non-finite entries and wrong lengths.
    let mut q = good.clone();
    q[9] = f64::NAN;
    assert!(matches!(
        check_posture(&model, &task, &q),
        Err(PostureError::BadState(_))
    ));
    let short = good.rows(0, 10).into_owned();
    assert!(matches!(
        check_posture(&model, &task, &short),
        Err(PostureError::BadState(_))
    ));
    // The crouch: unknown preset joint, a bad fraction.
    let options = CrouchOptions {
        joints: vec![("elbow".into(), 1.0)],
        ..CrouchOptions::default()
    };
    assert_eq!(
        crouch(&model, &task, &options).unwrap_err(),
        PostureError::UnknownJoint("elbow".into())
    );
    let options = CrouchOptions {
        lower: 0.9,
        ..CrouchOptions::default()
    };
    assert!(matches!(
        crouch(&model, &task, &options),
        Err(PostureError::NoCrouch(_))
    ));
    // A posture file through the robot spec.
    let path = std::env::temp_dir().join(format!("balance-posture-{}.json", std::process::id()));
    std::fs::write(&path, r#"{"joints": {"r_knee_pitch": 0.6}}"#).unwrap();
    let mut spec = RobotSpec::humanoid();
    spec.posture = PostureSource::File(path.clone());
    let e = spec.load().unwrap_err();
    std::fs::remove_file(&path).ok();
    assert!(
        matches!(
            e,
            RobotError::Posture(PostureError::Tilted { .. } | PostureError::Heights { .. })
        ),
        "{e:?}"
    );
}

#[test]
fn bad_robot_files_give_named_errors() {
    let dir = std::env::temp_dir();
    let bad = |text: &str| {
        RobotSpec::from_toml_str(text, &dir)
            .unwrap_err()
            .to_string()
    };
    assert!(bad("urdf = ").contains("TOML"));
    assert!(
        bad("urdf = \"x.urdf\"\nfeet = [\"a\"]\nhands = [\"c\", \"d\"]\nsole = [1, 1]")
            .contains("feet")
    );
    assert!(
        bad("urdf = \"x.urdf\"\nfeet = [\"a\", \"b\"]\nhands = [\"c\", \"d\"]").contains("sole")
    );
    assert!(bad("urdf = \"x.urdf\"\nfeet = [\"a\", \"b\"]\nhands = [\"c\", \"d\"]\nsole = [1, 1]\ncolour = 3").contains("colour"));
    let missing = RobotSpec::from_toml_str(
        "urdf = \"no/such.urdf\"\nfeet = [\"a\", \"b\"]\nhands = [\"c\", \"d\"]\nsole = [1, 1]",
        &dir,
    )
    .unwrap()
    .load()
    .unwrap_err();
    assert!(missing.to_string().contains("such.urdf"), "{missing}");
}

#[test]
fn table3_runs_a_users_robot_from_the_command_line() {
    let urdf = models().join("talos/talos_reduced.urdf");
    let (code, out, err) = run(&[
        "table3",
        "--urdf",
        urdf.to_str().unwrap(),
        "--feet",
        "right_sole_link,left_sole_link",
        "--hands",
        "gripper_right_base_link,gripper_left_base_link",
        "--sole",
        "0.2,0.1",
        "--shift",
        "20",
        "--runs",
        "1",
        "--duration",
        "0.2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("32 joints") && out.contains("+20.0 mm"),
        "{out}"
    );
    assert_eq!(out.lines().filter(|l| l.starts_with("5 ")).count(), 2);
    // The robot file runs the same robot.
    let toml = models().join("talos/talos.toml");
    let (code, out, err) = run(&[
        "table3",
        "--robot",
        toml.to_str().unwrap(),
        "--runs",
        "1",
        "--duration",
        "0.1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("talos_reduced.urdf"));
}

#[test]
fn table3_reports_bad_robots_clearly() {
    let urdf = models().join("talos/talos_reduced.urdf");
    let u = urdf.to_str().unwrap();
    let (code, _, err) = run(&["table3", "--urdf", u, "--feet", "a,b"]);
    assert_eq!(code, 2);
    assert!(err.contains("--hands") && err.contains("--sole"), "{err}");
    let (code, _, err) = run(&[
        "table3",
        "--urdf",
        u,
        "--feet",
        "right_sole_link,nope",
        "--hands",
        "gripper_right_base_link,gripper_left_base_link",
        "--sole",
        "0.2,0.1",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("\"nope\""), "{err}");
    let (code, _, err) = run(&["table3", "--sole", "0.2"]);
    assert_eq!(code, 2);
    assert!(err.contains("LENGTH,WIDTH"), "{err}");
    let (code, _, err) = run(&["table3", "--feet", "r_sole"]);
    assert_eq!(code, 2);
    assert!(err.contains("RIGHT,LEFT"), "{err}");
    // A posture file with a tilted sole names it.
    let path = std::env::temp_dir().join(format!("balance-tilted-{}.json", std::process::id()));
    std::fs::write(
        &path,
        r#"{"joints": {"r_knee_pitch": 0.6, "r_hip_pitch": -0.3, "r_ankle_pitch": -0.2,
            "l_knee_pitch": 0.6, "l_hip_pitch": -0.3, "l_ankle_pitch": -0.3}}"#,
    )
    .unwrap();
    let (code, _, err) = run(&["table3", "--posture", path.to_str().unwrap()]);
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 1);
    assert!(err.contains("r_sole") && err.contains("tilted"), "{err}");
    // The posture command prints a posture that table3 accepts back.
    let (code, out, err) = run(&["posture"]);
    assert_eq!(code, 0, "{err}");
    let path = std::env::temp_dir().join(format!("balance-crouch-{}.json", std::process::id()));
    std::fs::write(&path, &out).unwrap();
    let (code, out, err) = run(&[
        "table3",
        "--posture",
        path.to_str().unwrap(),
        "--runs",
        "1",
        "--duration",
        "0.1",
    ]);
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Table 3"));
}

#[test]
fn talos_dynamics_match_pinocchio() {
    // Pinocchio 4.1.0 (pip `pin`), buildModelFromUrdf(talos_reduced.urdf, FreeFlyer), at the
    // neutral configuration with three joints bent: crba and computeGeneralizedGravity
    // entries by joint name (Pinocchio orders siblings by name, this crate by the file), the
    // left sole's position and the CoM.
    let robot = talos_spec().load().unwrap();
    let model = &robot.model;
    let mut q = model.neutral();
    let iq = |n: &str| model.idx_q(model.joint_body(model.joint_index(n).unwrap()));
    let iv = |n: &str| model.idx_v(model.joint_body(model.joint_index(n).unwrap()));
    q[iq("leg_left_4_joint")] = 0.5;
    q[iq("arm_right_4_joint")] = -1.0;
    q[iq("torso_2_joint")] = 0.2;
    let mut data = Data::new(model);
    let m = balance::crba(model, &mut data, &q).clone();
    balance::compute_all(model, &mut data, &q, &nalgebra::DVector::zeros(model.nv()));
    let pinocchio = [
        ("leg_left_4_joint", 0.43134372419248296, 6.497913893525521),
        ("arm_right_4_joint", 0.329465034040821, -6.908107742281144),
        ("torso_2_joint", 2.2549696255279743, -10.426973206712091),
        ("leg_right_3_joint", 2.741898161122515, -0.5215041861749999),
    ];
    for (name, m_ii, g_i) in pinocchio {
        let i = iv(name);
        assert!(
            (m[(i, i)] - m_ii).abs() < 1e-12,
            "{name}: M {} vs {m_ii}",
            m[(i, i)]
        );
        assert!(
            (data.gravity()[i] - g_i).abs() < 1e-11,
            "{name}: g {}",
            data.gravity()[i]
        );
    }
    assert!((m[(4, iv("torso_2_joint"))] - 2.5206053787342153).abs() < 1e-12);
    let sole = data
        .frame_placement(model.frame_id("left_sole_link").unwrap())
        .translation;
    let want = nalgebra::Vector3::new(-0.22711183267701568, 0.085, -1.030165666736641);
    assert!((sole - want).norm() < 1e-12);
    let com = nalgebra::Vector3::new(
        -0.012787704678841619,
        0.0012298949237430478,
        -0.15028679997463543,
    );
    assert!((data.com() - com).norm() < 1e-12);
}
