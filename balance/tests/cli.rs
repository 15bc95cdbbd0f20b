//! The `balance dynamics` command: the JSON of docs/balance.md ("The JSON interfaces"), on the shipped model and
//! on a user's URDF.

use balance::{compute_all, crba, Data, Model};
use nalgebra::DVector;
use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};

fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_balance"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The command may fail (and exit) before reading its input: ignore a broken pipe.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

const STATE: &str = r#"{"base_position": [0, 0, 0.3], "base_quaternion": [0, 0, 0.0998, 0.995],
 "joints": {"r_knee_pitch": 0.6, "l_elbow_pitch": -0.4},
 "base_velocity": [0.1, 0, 0, 0, 0.2, 0], "joint_velocities": {"r_knee_pitch": 0.1}}"#;

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn dynamics_on_the_shipped_model_matches_the_library() {
    let (code, out, err) = run(&["dynamics", "-"], STATE);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    for key in [
        "joint_names",
        "total_mass",
        "com",
        "com_velocity",
        "centroidal_momentum",
        "M",
        "A_B",
        "C_B",
        "G_B",
        "bias",
        "gravity",
        "feet",
        "hands",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["total_mass"].as_f64().unwrap(), 6.0);
    let m = matrix(&v["M"]);
    assert_eq!((m.len(), m[0].len()), (26, 26));
    assert_eq!(matrix(&v["A_B"]).len(), 6);
    let feet = v["feet"].as_object().unwrap();
    assert_eq!(feet.keys().collect::<Vec<_>>(), ["r_sole", "l_sole"]);
    let j = matrix(&feet["r_sole"]["J"]);
    assert_eq!((j.len(), j[0].len()), (6, 26));
    assert_eq!(matrix(&feet["r_sole"]["rotation"]).len(), 3);
    let hands = v["hands"].as_object().unwrap();
    assert_eq!(matrix(&hands["l_hand"]["J"]).len(), 3);

    // The same state through the library.
    let model = Model::humanoid();
    let mut q = model.neutral();
    q[2] = 0.3;
    let n = (0.0998f64 * 0.0998 + 0.995 * 0.995).sqrt();
    q[5] = 0.0998 / n;
    q[6] = 0.995 / n;
    q[7 + model.joint_index("r_knee_pitch").unwrap()] = 0.6;
    q[7 + model.joint_index("l_elbow_pitch").unwrap()] = -0.4;
    let mut qd = DVector::zeros(26);
    qd[0] = 0.1;
    qd[4] = 0.2;
    qd[6 + model.joint_index("r_knee_pitch").unwrap()] = 0.1;
    let mut data = Data::new(&model);
    let mm = crba(&model, &mut data, &q).clone();
    compute_all(&model, &mut data, &q, &qd);
    for r in 0..26 {
        for c in 0..26 {
            assert!((m[r][c] - mm[(r, c)]).abs() < 1e-12);
        }
    }
    let cb = vector(&v["C_B"]);
    let gb = vector(&v["G_B"]);
    for k in 0..6 {
        assert!((cb[k] - data.c_b()[k]).abs() < 1e-12);
        assert!((gb[k] - data.g_b()[k]).abs() < 1e-12);
    }
    let jd = vector(&feet["l_sole"]["Jdot_qd"]);
    let l_sole = model.frame_id("l_sole").unwrap();
    let a = balance::frame_acceleration(&model, &data, l_sole, balance::ReferenceFrame::Local);
    for (k, x) in jd.iter().enumerate() {
        assert!((x - a.to_vector()[k]).abs() < 1e-12);
    }
    assert_eq!(vector(&v["bias"]).len(), 26);
    assert_eq!(v["joint_names"][3], "r_knee_pitch");
}

#[test]
fn missing_entries_are_zero_and_files_work() {
    let path = std::env::temp_dir().join(format!("balance-state-{}.json", std::process::id()));
    std::fs::write(&path, "{}").unwrap();
    let (code, out, err) = run(&["dynamics", path.to_str().unwrap()], "");
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(vector(&v["C_B"]).iter().all(|&x| x == 0.0));
    let g = vector(&v["G_B"]);
    assert!((g[2] - 6.0 * 9.81).abs() < 1e-9);
}

#[test]
fn bad_input_gives_clear_errors() {
    let (code, _, err) = run(&["dynamics"], r#"{"joints": {"r_knee": 0.1}}"#);
    assert_eq!(code, 1);
    assert!(err.contains("unknown joint \"r_knee\""), "{err}");
    let (code, _, err) = run(&["dynamics"], r#"{"base_pos": [0, 0, 0]}"#);
    assert_eq!(code, 1);
    assert!(err.contains("base_pos"), "{err}");
    let (code, _, err) = run(&["dynamics"], r#"{"base_quaternion": [0, 0, 0]}"#);
    assert_eq!(code, 1);
    assert!(err.contains("base_quaternion"), "{err}");
    let (code, _, err) = run(&["dynamics"], "not json");
    assert_eq!(code, 1);
    assert!(err.contains("JSON"), "{err}");
    let (code, _, err) = run(&["dynamics", "--bogus"], "{}");
    assert_eq!(code, 2);
    assert!(err.contains("--bogus"), "{err}");
    let (code, _, err) = run(&["frobnicate"], "");
    assert_eq!(code, 2);
    assert!(err.contains("frobnicate"), "{err}");
    let (code, _, err) = run(&["dynamics", "--hands", "r_hand,nowhere"], "{}");
    assert_eq!(code, 1);
    assert!(err.contains("nowhere"), "{err}");
    let (code, _, err) = run(&["dynamics", "--urdf", "/nonexistent.urdf"], "{}");
    assert_eq!(code, 1);
    assert!(err.contains("nonexistent"), "{err}");
}

#[test]
fn dynamics_on_a_users_urdf() {
    let urdf = r#"<robot name="arm">
      <link name="base"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.02"/></inertial></link>
      <link name="link1"><inertial><origin xyz="0 0 -0.1"/><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.0005"/></inertial></link>
      <link name="foot"/>
      <link name="tip"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="f" type="fixed"><parent link="base"/><child link="foot"/><origin xyz="0 0 -0.2"/></joint>
      <joint name="t" type="fixed"><parent link="link1"/><child link="tip"/><origin xyz="0 0 -0.2"/></joint>
    </robot>"#;
    let path = std::env::temp_dir().join(format!("balance-user-{}.urdf", std::process::id()));
    std::fs::write(&path, urdf).unwrap();
    let p = path.to_str().unwrap();
    // The default frame names are not in this robot: a clear error.
    let (code, _, err) = run(&["dynamics", "--urdf", p], "{}");
    assert_eq!(code, 1);
    assert!(err.contains("r_sole") && err.contains("--feet"), "{err}");
    let (code, out, err) = run(
        &["dynamics", "--urdf", p, "--feet", "foot", "--hands", "tip"],
        r#"{"joints": {"j1": 0.3}, "joint_velocities": {"j1": -1}}"#,
    );
    std::fs::remove_file(&path).ok();
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["joint_names"], serde_json::json!(["j1"]));
    assert_eq!(v["total_mass"].as_f64().unwrap(), 2.5);
    assert_eq!(matrix(&v["M"]).len(), 7);
    assert_eq!(matrix(&v["feet"]["foot"]["J"])[0].len(), 7);
    assert_eq!(matrix(&v["hands"]["tip"]["J"]).len(), 3);
    let tip = vector(&v["hands"]["tip"]["position"]);
    assert!((tip[0] - (-0.2 * 0.3f64.sin())).abs() < 1e-12);
    assert!((tip[2] - (-0.2 * 0.3f64.cos())).abs() < 1e-12);
}
