//! The `balance` command line.
//!
//! ```text
//! balance dynamics [--urdf PATH] [--feet A,B] [--hands C,D] [STATE.json | -]
//! balance table3 [--robot FILE.toml | --urdf FILE --feet R,L --hands R,L --sole LENGTH,WIDTH]
//!                [--posture STATE.json] [--shift MM] [--weights default|paper]
//!                [--formulation structured|paper] [--runs N] [--duration S]
//!                [--json FILE] [--csv DIR] [--plot DIR] [--dump-qps DIR]
//! balance posture [the robot options of table3]
//! ```
//!
//! Subcommands are dispatched from [`COMMANDS`]; add one by adding a row there.

use balance::experiment::{run_row_with, Config, Row, Simulation, StepRecord};
use balance::posture::{state_from_json, state_to_json, CrouchOptions};
use balance::robot::{PostureSource, RobotSpec, UrdfSource};
use balance::{
    compute_all, crba, frame_acceleration, frame_jacobian, point_acceleration, point_jacobian,
    report, Data, Formulation, Model, ReferenceFrame, Robot,
};
use nalgebra::{DVector, Dim, Matrix, Matrix3xX, Matrix6xX, RawStorage};
use serde_json::{json, Map, Value};
use std::io::Read;
use std::path::PathBuf;
use std::process::ExitCode;

/// A failed command: the message and whether it was a usage error (exit 2) or not (exit 1).
struct Failure {
    message: String,
    usage: bool,
}

impl Failure {
    fn usage(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            usage: true,
        }
    }
    fn run(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            usage: false,
        }
    }
}

type Command = fn(&[String]) -> Result<(), Failure>;

const ROBOT_OPTIONS: &str = "[--robot FILE.toml | --urdf FILE --feet RIGHT,LEFT --hands RIGHT,LEFT --sole LENGTH,WIDTH] [--posture STATE.json] [--shift MM]";

/// The subcommands: name, one-line synopsis, entry point.
const COMMANDS: &[(&str, &str, Command)] = &[
    (
        "dynamics",
        "dynamics [--urdf PATH] [--feet A,B] [--hands C,D] [STATE.json | -]\n      print the dynamics of a state (JSON in, JSON out; no file or '-' reads stdin)",
        dynamics,
    ),
    (
        "table3",
        "table3 [robot options] [--weights default|paper] [--formulation structured|paper] [--runs N]\n         [--duration S] [--json FILE] [--csv DIR] [--plot DIR] [--dump-qps DIR]\n      run the CoM-shift experiment for the five rows of the paper's Table 3 and print\n      the timings beside the paper's and the task metrics (default: the paper's robot)",
        table3,
    ),
    (
        "posture",
        "posture [robot options]\n      print the robot's initial posture (the crouch, or the checked --posture) as state JSON",
        posture,
    ),
];

fn usage() -> String {
    let mut s = String::from("usage: balance <command> [options]\n\ncommands:\n");
    for (_, synopsis, _) in COMMANDS {
        s.push_str("  ");
        s.push_str(synopsis);
        s.push('\n');
    }
    s.push_str("\nrobot options (table3, posture):\n  ");
    s.push_str(ROBOT_OPTIONS);
    s.push_str(
        "\n      metres; the sole rectangle is centred on the foot frame; frames right then left.\n      Without --posture the posture is a crouch by inverse kinematics on the legs.\n",
    );
    s
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = args.first() else {
        eprint!("{}", usage());
        return ExitCode::from(2);
    };
    if cmd == "-h" || cmd == "--help" || cmd == "help" {
        print!("{}", usage());
        return ExitCode::SUCCESS;
    }
    let Some((_, _, run)) = COMMANDS.iter().find(|(name, _, _)| name == cmd) else {
        eprint!("balance: unknown command {cmd:?}\n\n{}", usage());
        return ExitCode::from(2);
    };
    match run(&args[1..]) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("balance {cmd}: {}", f.message);
            if f.usage {
                eprint!("\n{}", usage());
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

fn names(list: &str) -> Vec<String> {
    list.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

fn dynamics(args: &[String]) -> Result<(), Failure> {
    let mut urdf: Option<String> = None;
    let mut feet: Vec<String> = vec!["r_sole".into(), "l_sole".into()];
    let mut hands: Vec<String> = vec!["r_hand".into(), "l_hand".into()];
    let mut input: Option<String> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |flag: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| Failure::usage(format!("{flag} needs a value")))
        };
        match a.as_str() {
            "--urdf" => urdf = Some(value("--urdf")?),
            "--feet" => feet = names(&value("--feet")?),
            "--hands" => hands = names(&value("--hands")?),
            "-h" | "--help" => {
                print!("{}", usage());
                return Ok(());
            }
            s if s.starts_with("--") => {
                return Err(Failure::usage(format!("unknown option {s:?}")))
            }
            s => {
                if input.is_some() {
                    return Err(Failure::usage(format!("unexpected argument {s:?}")));
                }
                input = Some(s.to_string());
            }
        }
    }
    let model = match &urdf {
        Some(path) => Model::from_urdf_file(path).map_err(|e| Failure::run(e.to_string()))?,
        None => Model::humanoid(),
    };
    let frames = |list: &[String]| -> Result<Vec<balance::FrameId>, Failure> {
        list.iter()
            .map(|n| model.frame_id(n))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| {
                Failure::run(format!(
                    "{e}; name the model's sole and hand frames with --feet A,B and --hands C,D (an empty list is allowed)"
                ))
            })
    };
    let (feet_ids, hand_ids) = (frames(&feet)?, frames(&hands)?);
    let text = match input.as_deref() {
        None | Some("-") => {
            let mut s = String::new();
            std::io::stdin()
                .read_to_string(&mut s)
                .map_err(|e| Failure::run(format!("cannot read the state from stdin: {e}")))?;
            s
        }
        Some(path) => std::fs::read_to_string(path)
            .map_err(|e| Failure::run(format!("cannot read the state {path:?}: {e}")))?,
    };
    let (q, qd) = state_from_json(&model, &text).map_err(Failure::run)?;
    let out = dynamics_json(&model, &feet, &feet_ids, &hands, &hand_ids, &q, &qd);
    let mut s = serde_json::to_string_pretty(&out).map_err(|e| Failure::run(e.to_string()))?;
    s.push('\n');
    print!("{s}");
    Ok(())
}

fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|r| Value::Array((0..m.ncols()).map(|c| json!(m[(r, c)])).collect()))
            .collect(),
    )
}

fn vector<R: Dim, S: RawStorage<f64, R>>(v: &Matrix<f64, R, nalgebra::U1, S>) -> Value {
    Value::Array(v.iter().map(|x| json!(x)).collect())
}

fn dynamics_json(
    model: &Model,
    feet: &[String],
    feet_ids: &[balance::FrameId],
    hands: &[String],
    hand_ids: &[balance::FrameId],
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> Value {
    let mut data = Data::new(model);
    let m = crba(model, &mut data, q).clone();
    compute_all(model, &mut data, q, qd);
    let cm = data.centroidal_momentum();
    let mut out = Map::new();
    out.insert("joint_names".into(), json!(model.joint_names()));
    out.insert("total_mass".into(), json!(data.total_mass()));
    out.insert("com".into(), vector(&data.com()));
    out.insert("com_velocity".into(), vector(&data.com_velocity()));
    out.insert(
        "centroidal_momentum".into(),
        json!({"linear": vector(&cm.fixed_rows::<3>(0)), "angular": vector(&cm.fixed_rows::<3>(3))}),
    );
    out.insert("M".into(), rows(&m));
    out.insert("A_B".into(), rows(data.a_b()));
    out.insert("C_B".into(), vector(data.c_b()));
    out.insert("G_B".into(), vector(data.g_b()));
    out.insert("bias".into(), vector(data.bias()));
    out.insert("gravity".into(), vector(data.gravity()));
    let mut j6 = Matrix6xX::zeros(model.nv());
    let mut f = Map::new();
    for (name, &id) in feet.iter().zip(feet_ids) {
        let s = data.frame_placement(id);
        frame_jacobian(model, &data, id, ReferenceFrame::Local, &mut j6);
        let a = frame_acceleration(model, &data, id, ReferenceFrame::Local).to_vector();
        f.insert(
            name.clone(),
            json!({
                "J": rows(&j6),
                "Jdot_qd": vector(&a),
                "position": vector(&s.translation),
                "rotation": rows(&s.rotation),
            }),
        );
    }
    out.insert("feet".into(), Value::Object(f));
    let mut j3 = Matrix3xX::zeros(model.nv());
    let mut h = Map::new();
    for (name, &id) in hands.iter().zip(hand_ids) {
        point_jacobian(model, &data, id, &mut j3);
        h.insert(
            name.clone(),
            json!({
                "J": rows(&j3),
                "Jdot_qd": vector(&point_acceleration(model, &data, id)),
                "position": vector(&data.frame_placement(id).translation),
            }),
        );
    }
    out.insert("hands".into(), Value::Object(h));
    Value::Object(out)
}

/// The robot options of `table3` and `posture`, collected.
#[derive(Default)]
struct RobotArgs {
    robot: Option<PathBuf>,
    urdf: Option<PathBuf>,
    feet: Option<Vec<String>>,
    hands: Option<Vec<String>>,
    sole: Option<[f64; 2]>,
    posture: Option<PathBuf>,
    shift: Option<f64>,
}

impl RobotArgs {
    /// Takes `flag` (and its value) if it is a robot option.
    fn take(
        &mut self,
        flag: &str,
        value: &mut dyn FnMut() -> Result<String, Failure>,
    ) -> Result<bool, Failure> {
        let pair = |v: String, flag: &str| -> Result<Vec<String>, Failure> {
            let n = names(&v);
            if n.len() == 2 {
                Ok(n)
            } else {
                Err(Failure::usage(format!(
                    "{flag} needs two frame names RIGHT,LEFT, not {v:?}"
                )))
            }
        };
        match flag {
            "--robot" => self.robot = Some(value()?.into()),
            "--urdf" => self.urdf = Some(value()?.into()),
            "--feet" => self.feet = Some(pair(value()?, "--feet")?),
            "--hands" => self.hands = Some(pair(value()?, "--hands")?),
            "--posture" => self.posture = Some(value()?.into()),
            "--sole" => {
                let v = value()?;
                let parts: Vec<Option<f64>> = v.split(',').map(|s| s.trim().parse().ok()).collect();
                match parts.as_slice() {
                    [Some(l), Some(w)]
                        if *l > 0.0 && *w > 0.0 && l.is_finite() && w.is_finite() =>
                    {
                        self.sole = Some([*l, *w])
                    }
                    _ => {
                        return Err(Failure::usage(format!(
                            "--sole needs LENGTH,WIDTH in metres (two positive numbers), not {v:?}"
                        )))
                    }
                }
            }
            "--shift" => {
                let v = value()?;
                self.shift = Some(v.parse().ok().filter(|s: &f64| s.is_finite()).ok_or_else(
                    || {
                        Failure::usage(format!(
                            "--shift needs a distance in millimetres, not {v:?}"
                        ))
                    },
                )?);
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// The settings: the robot file (or the paper's robot), with the options over it.
    fn spec(&self) -> Result<RobotSpec, Failure> {
        let mut spec = match (&self.robot, &self.urdf) {
            (Some(path), _) => {
                RobotSpec::from_toml_file(path).map_err(|e| Failure::run(e.to_string()))?
            }
            (None, Some(_)) => {
                let missing: Vec<&str> = [
                    ("--feet", self.feet.is_none()),
                    ("--hands", self.hands.is_none()),
                    ("--sole", self.sole.is_none()),
                ]
                .iter()
                .filter(|(_, m)| *m)
                .map(|(f, _)| *f)
                .collect();
                if !missing.is_empty() {
                    return Err(Failure::usage(format!(
                        "--urdf needs {} too (or give a --robot FILE.toml)",
                        missing.join(", ")
                    )));
                }
                RobotSpec {
                    urdf: UrdfSource::Humanoid,
                    feet: [String::new(), String::new()],
                    hands: [String::new(), String::new()],
                    sole: [0.0; 2],
                    posture: PostureSource::Crouch(CrouchOptions::default()),
                    shift_mm: 35.0,
                }
            }
            (None, None) => RobotSpec::humanoid(),
        };
        if let Some(u) = &self.urdf {
            spec.urdf = UrdfSource::File(u.clone());
        }
        if let Some(f) = &self.feet {
            spec.feet = [f[0].clone(), f[1].clone()];
        }
        if let Some(h) = &self.hands {
            spec.hands = [h[0].clone(), h[1].clone()];
        }
        if let Some(s) = self.sole {
            spec.sole = s;
        }
        if let Some(p) = &self.posture {
            spec.posture = PostureSource::File(p.clone());
        }
        if let Some(s) = self.shift {
            spec.shift_mm = s;
        }
        Ok(spec)
    }

    fn load(&self) -> Result<(Robot, String), Failure> {
        let spec = self.spec()?;
        let name = match &spec.urdf {
            UrdfSource::Humanoid => "the paper's humanoid".to_string(),
            UrdfSource::File(p) => p.display().to_string(),
        };
        let robot = spec.load().map_err(|e| Failure::run(e.to_string()))?;
        Ok((robot, name))
    }
}

fn posture(args: &[String]) -> Result<(), Failure> {
    let mut robot = RobotArgs::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| Failure::usage(format!("{a} needs a value")))
        };
        if !robot.take(a, &mut value)? {
            return Err(Failure::usage(format!("unknown argument {a:?}")));
        }
    }
    let (robot, _) = robot.load()?;
    let v = state_to_json(&robot.model, &robot.posture);
    println!(
        "{}",
        serde_json::to_string_pretty(&v).map_err(|e| Failure::run(e.to_string()))?
    );
    Ok(())
}

fn table3(args: &[String]) -> Result<(), Failure> {
    let mut robot_args = RobotArgs::default();
    let mut paper = false;
    let mut formulation: Option<Formulation> = None;
    let mut runs = 20usize;
    let mut duration: Option<f64> = None;
    let mut json_out: Option<PathBuf> = None;
    let mut csv_dir: Option<PathBuf> = None;
    let mut plot_dir: Option<PathBuf> = None;
    let mut dump_dir: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| Failure::usage(format!("{a} needs a value")))
        };
        if robot_args.take(a, &mut value)? {
            continue;
        }
        match a.as_str() {
            "--weights" => match value()?.as_str() {
                "paper" => paper = true,
                "default" => paper = false,
                other => {
                    return Err(Failure::usage(format!(
                        "--weights is 'default' or 'paper', not {other:?}"
                    )))
                }
            },
            "--formulation" => {
                formulation = Some(match value()?.as_str() {
                    "paper" => Formulation::Paper,
                    "structured" => Formulation::Structured,
                    other => {
                        return Err(Failure::usage(format!(
                            "--formulation is 'structured' or 'paper', not {other:?}"
                        )))
                    }
                })
            }
            "--runs" => {
                let v = value()?;
                runs = v.parse().ok().filter(|&n: &usize| n >= 1).ok_or_else(|| {
                    Failure::usage(format!("--runs needs a count >= 1, not {v:?}"))
                })?;
            }
            "--duration" => {
                let v = value()?;
                duration = Some(
                    v.parse()
                        .ok()
                        .filter(|&d: &f64| d > 0.0 && d < 1e4)
                        .ok_or_else(|| {
                            Failure::usage(format!("--duration needs seconds > 0, not {v:?}"))
                        })?,
                );
            }
            "--json" => json_out = Some(value()?.into()),
            "--csv" => csv_dir = Some(value()?.into()),
            "--plot" => plot_dir = Some(value()?.into()),
            "--dump-qps" => dump_dir = Some(value()?.into()),
            "-h" | "--help" => {
                print!("{}", usage());
                return Ok(());
            }
            s => return Err(Failure::usage(format!("unknown argument {s:?}"))),
        }
    }
    let (robot, robot_name) = robot_args.load()?;
    let (model, task) = (&robot.model, &robot.task);
    let mut config = if paper {
        Config::paper_for(model, task)
    } else {
        Config::default_for(model, task)
    };
    config.motion.shift = nalgebra::Vector3::new(0.0, robot.shift, 0.0);
    if let Some(f) = formulation {
        config.formulation = f;
    }
    if let Some(d) = duration {
        config.duration = d;
    }
    let weights_name = if paper {
        "paper (W_theta = I)"
    } else {
        "default (W_theta = 1e-4 I)"
    };
    let form_name = match config.formulation {
        Formulation::Paper => "paper's formulation",
        Formulation::Structured => "structured formulation",
    };
    println!(
        "Robot: {robot_name} ({} joints, {:.2} kg; feet {}, {}; hands {}, {}; {form_name})",
        model.n_joints(),
        model.total_mass(),
        task.foot_name(model, 0),
        task.foot_name(model, 1),
        task.hand_name(model, 0),
        task.hand_name(model, 1),
    );
    let mut results = Vec::new();
    let mut dumps: Vec<(String, Vec<Value>)> = Vec::new();
    for row in Row::ALL {
        let mut lists: Vec<(&'static str, Vec<Value>)> = Vec::new();
        let dumping = dump_dir.is_some();
        let mut hook = |sim: &Simulation, rec: &StepRecord| {
            if !dumping {
                return;
            }
            let k = (rec.t / config.dt).round() as usize;
            for qp in sim.controller.qps() {
                let name = format!("row{} {} step {k} t={:.2}", row.number(), qp.name(), rec.t);
                let v = qp.to_json(&name);
                match lists.iter_mut().find(|(n, _)| *n == qp.name()) {
                    Some((_, l)) => l.push(v),
                    None => lists.push((qp.name(), vec![v])),
                }
            }
        };
        let r = run_row_with(model, task, &robot.posture, &config, row, runs, &mut hook)
            .map_err(|e| Failure::run(e.to_string()))?;
        for (name, list) in lists {
            let which = match name {
                "FO-QP" => "fo",
                "MO-QP" => "mo",
                "JSID QP" => "jsid",
                "CD QP" => "cd",
                _ => "nonseq",
            };
            dumps.push((format!("row{}_{which}.json", row.number()), list));
        }
        results.push(r);
    }
    println!("{}", report::table(&results, weights_name));
    println!(
        "Task metrics ({weights_name}; CoM target: {:+.1} mm in y over {} s, held to {} s)",
        robot.shift * 1e3,
        config.motion.duration,
        config.duration
    );
    println!("{}", report::metrics_table(&results));
    if let Some(path) = &json_out {
        let mut v = report::to_json(&results, &config, weights_name);
        if let Value::Object(m) = &mut v {
            m.insert("robot".into(), json!(robot_name));
            m.insert("formulation".into(), json!(form_name));
        }
        let mut s = serde_json::to_string_pretty(&v).map_err(|e| Failure::run(e.to_string()))?;
        s.push('\n');
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|e| Failure::run(format!("cannot create {}: {e}", parent.display())))?;
        }
        std::fs::write(path, s)
            .map_err(|e| Failure::run(format!("cannot write {}: {e}", path.display())))?;
        println!("wrote {}", path.display());
    }
    if let Some(dir) = &csv_dir {
        report::write_csv(dir, &results)
            .map_err(|e| Failure::run(format!("cannot write CSV into {}: {e}", dir.display())))?;
        println!(
            "wrote {}/row1.csv .. row{}.csv",
            dir.display(),
            Row::ALL.len()
        );
    }
    if let Some(dir) = &plot_dir {
        report::write_plots(dir, &results, &task.sole)
            .map_err(|e| Failure::run(format!("cannot draw into {}: {e}", dir.display())))?;
        println!(
            "wrote {0}/com_y.svg, {0}/normal_forces.svg, {0}/cop.svg, {0}/solve_times.svg",
            dir.display()
        );
    }
    if let Some(dir) = &dump_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| Failure::run(format!("cannot create {}: {e}", dir.display())))?;
        let mut total = 0;
        for (file, list) in dumps {
            total += list.len();
            let path = dir.join(&file);
            let s = serde_json::to_string(&Value::Array(list))
                .map_err(|e| Failure::run(e.to_string()))?;
            std::fs::write(&path, s)
                .map_err(|e| Failure::run(format!("cannot write {}: {e}", path.display())))?;
        }
        println!(
            "wrote {total} QPs (qp-json, with qp-dual's solution) into {}",
            dir.display()
        );
    }
    Ok(())
}
