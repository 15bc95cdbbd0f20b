//! The `balance` command line.
//!
//! ```text
//! balance dynamics [--urdf PATH] [--feet A,B] [--hands C,D] [STATE.json | -]
//! balance table3 [--weights default|paper] [--runs N] [--json FILE] [--csv DIR]
//!                [--plot DIR] [--dump-qps DIR]
//! ```
//!
//! Subcommands are dispatched from [`COMMANDS`]; add one by adding a row there.

use balance::model::{DEFAULT_FEET, DEFAULT_HANDS};
use balance::{compute_all, crba, Data, Model};
use nalgebra::{DVector, Dim, Matrix, Quaternion, RawStorage, UnitQuaternion};
use serde_json::{json, Map, Value};
use std::io::Read;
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

/// The subcommands: name, one-line synopsis, entry point.
const COMMANDS: &[(&str, &str, Command)] = &[
    (
        "dynamics",
        "dynamics [--urdf PATH] [--feet A,B] [--hands C,D] [STATE.json | -]\n      print the dynamics of a state (JSON in, JSON out; no file or '-' reads stdin)",
        dynamics,
    ),
    (
        "table3",
        "table3 [--weights default|paper] [--runs N] [--json FILE] [--csv DIR] [--plot DIR] [--dump-qps DIR]\n      run the 35 mm CoM-shift experiment for the five rows of the paper's Table 3 and print\n      the timings beside the paper's and the task metrics",
        table3,
    ),
];

fn usage() -> String {
    let mut s = String::from("usage: balance <command> [options]\n\ncommands:\n");
    for (_, synopsis, _) in COMMANDS {
        s.push_str("  ");
        s.push_str(synopsis);
        s.push('\n');
    }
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
    let mut feet: Vec<String> = DEFAULT_FEET.iter().map(|s| s.to_string()).collect();
    let mut hands: Vec<String> = DEFAULT_HANDS.iter().map(|s| s.to_string()).collect();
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
    let feet_refs: Vec<&str> = feet.iter().map(String::as_str).collect();
    let hand_refs: Vec<&str> = hands.iter().map(String::as_str).collect();
    let model = model
        .with_end_effectors(&feet_refs, &hand_refs)
        .map_err(|e| {
            Failure::run(format!(
                "{e}; name the model's sole and hand frames with --feet A,B and --hands C,D (an empty list is allowed)"
            ))
        })?;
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
    let (q, qd) = parse_state(&model, &text).map_err(Failure::run)?;
    let out = dynamics_json(&model, &feet, &hands, &q, &qd);
    let mut s = serde_json::to_string_pretty(&out).map_err(|e| Failure::run(e.to_string()))?;
    s.push('\n');
    print!("{s}");
    Ok(())
}

fn numbers<const N: usize>(key: &str, v: &Value) -> Result<[f64; N], String> {
    let arr = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| format!("\"{key}\" must be an array of {N} numbers"))?;
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(arr) {
        *o = x
            .as_f64()
            .ok_or_else(|| format!("\"{key}\" must be an array of {N} numbers, found {x}"))?;
    }
    Ok(out)
}

fn joint_map(
    model: &Model,
    key: &str,
    v: &Value,
    out: &mut DVector<f64>,
    offset: usize,
) -> Result<(), String> {
    let obj = v
        .as_object()
        .ok_or_else(|| format!("\"{key}\" must be an object mapping joint names to numbers"))?;
    for (name, x) in obj {
        let j = model.joint_index(name).map_err(|_| {
            format!(
                "unknown joint {name:?} in \"{key}\"; the model's joints are: {}",
                model.joint_names().join(", ")
            )
        })?;
        out[offset + j] = x
            .as_f64()
            .ok_or_else(|| format!("\"{key}\".{name} must be a number, found {x}"))?;
    }
    Ok(())
}

/// Reads the state JSON of balance.md section 7; missing entries are zero (identity
/// orientation).
fn parse_state(model: &Model, text: &str) -> Result<(DVector<f64>, DVector<f64>), String> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| format!("the state is not valid JSON: {e}"))?;
    let obj = v
        .as_object()
        .ok_or_else(|| "the state must be a JSON object".to_string())?;
    let mut q = model.neutral();
    let mut qd = DVector::zeros(model.nv());
    for (key, val) in obj {
        match key.as_str() {
            "base_position" => {
                let p = numbers::<3>(key, val)?;
                q.rows_mut(0, 3).copy_from_slice(&p);
            }
            "base_quaternion" => {
                let [x, y, z, w] = numbers::<4>(key, val)?;
                let quat = Quaternion::new(w, x, y, z);
                if quat.norm().is_nan() || quat.norm() <= 1e-9 {
                    return Err("\"base_quaternion\" must not be zero".into());
                }
                let u = UnitQuaternion::from_quaternion(quat);
                q[3] = u.coords.x;
                q[4] = u.coords.y;
                q[5] = u.coords.z;
                q[6] = u.coords.w;
            }
            "base_velocity" => {
                let t = numbers::<6>(key, val)?;
                qd.rows_mut(0, 6).copy_from_slice(&t);
            }
            "joints" => joint_map(model, key, val, &mut q, 7)?,
            "joint_velocities" => joint_map(model, key, val, &mut qd, 6)?,
            other => {
                return Err(format!(
                    "unknown key {other:?} in the state; expected base_position, base_quaternion, joints, base_velocity, joint_velocities"
                ))
            }
        }
    }
    Ok((q, qd))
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
    hands: &[String],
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
    let mut f = Map::new();
    for (k, name) in feet.iter().enumerate() {
        let s = data.sole_placement(k);
        f.insert(
            name.clone(),
            json!({
                "J": rows(data.sole_jacobian(k)),
                "Jdot_qd": vector(data.sole_jdot_qd(k)),
                "position": vector(&s.translation),
                "rotation": rows(&s.rotation),
            }),
        );
    }
    out.insert("feet".into(), Value::Object(f));
    let mut h = Map::new();
    for (k, name) in hands.iter().enumerate() {
        h.insert(
            name.clone(),
            json!({
                "J": rows(data.hand_jacobian(k)),
                "Jdot_qd": vector(data.hand_jdot_qd(k)),
                "position": vector(&data.hand_position(k)),
            }),
        );
    }
    out.insert("hands".into(), Value::Object(h));
    Value::Object(out)
}

fn table3(args: &[String]) -> Result<(), Failure> {
    use balance::controllers::QpController;
    use balance::experiment::{run_row_with, Config, Row, Simulation, StepRecord};
    use balance::report;
    use std::path::PathBuf;

    let mut paper = false;
    let mut runs = 20usize;
    let mut json_out: Option<PathBuf> = None;
    let mut csv_dir: Option<PathBuf> = None;
    let mut plot_dir: Option<PathBuf> = None;
    let mut dump_dir: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |flag: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| Failure::usage(format!("{flag} needs a value")))
        };
        match a.as_str() {
            "--weights" => match value("--weights")?.as_str() {
                "paper" => paper = true,
                "default" => paper = false,
                other => {
                    return Err(Failure::usage(format!(
                        "--weights is 'default' or 'paper', not {other:?}"
                    )))
                }
            },
            "--runs" => {
                let v = value("--runs")?;
                runs = v.parse().ok().filter(|&n: &usize| n >= 1).ok_or_else(|| {
                    Failure::usage(format!("--runs needs a count >= 1, not {v:?}"))
                })?;
            }
            "--json" => json_out = Some(value("--json")?.into()),
            "--csv" => csv_dir = Some(value("--csv")?.into()),
            "--plot" => plot_dir = Some(value("--plot")?.into()),
            "--dump-qps" => dump_dir = Some(value("--dump-qps")?.into()),
            "-h" | "--help" => {
                print!("{}", usage());
                return Ok(());
            }
            s => return Err(Failure::usage(format!("unknown argument {s:?}"))),
        }
    }
    let model = Model::humanoid();
    let config = if paper {
        Config::paper_for(&model)
    } else {
        Config::default_for(&model)
    };
    let weights_name = if paper {
        "paper (W_theta = I)"
    } else {
        "default (W_theta = 1e-4 I)"
    };
    let mut results = Vec::new();
    let mut dumps: Vec<(String, Vec<Value>)> = Vec::new();
    for row in Row::ALL {
        let mut fo: Vec<Value> = Vec::new();
        let mut mo: Vec<Value> = Vec::new();
        let dumping = dump_dir.is_some();
        let mut hook = |sim: &Simulation, rec: &StepRecord| {
            if !dumping {
                return;
            }
            let k = (rec.t / config.dt).round() as usize;
            let add = |list: &mut Vec<Value>, what: &str, c: &dyn QpController| {
                let name = format!("row{} {what} step {k} t={:.2}", row.number(), rec.t);
                list.push(qp_dual::json::problem_with_solution_to_json(
                    &c.problem(),
                    Some(&name),
                    None,
                    &c.solution(),
                ));
            };
            match row {
                Row::QpPinv => add(&mut fo, "FO-QP (16)", &sim.fo_qp),
                Row::PinvQp => add(&mut mo, "MO-QP (17)", &sim.mo_qp),
                Row::QpQp => {
                    add(&mut fo, "FO-QP (16)", &sim.fo_qp);
                    add(&mut mo, "MO-QP (17)", &sim.mo_qp);
                }
                Row::NonSequential => add(&mut fo, "non-sequential QP", &sim.nonseq),
                Row::PinvPinv => {}
            }
        };
        let r = run_row_with(&model, &config, row, runs, &mut hook)
            .map_err(|e| Failure::run(e.to_string()))?;
        let n = row.number();
        if !fo.is_empty() {
            let which = if row == Row::NonSequential {
                "nonseq"
            } else {
                "fo"
            };
            dumps.push((format!("row{n}_{which}.json"), fo));
        }
        if !mo.is_empty() {
            dumps.push((format!("row{n}_mo.json"), mo));
        }
        results.push(r);
    }
    println!("{}", report::table(&results, weights_name));
    println!("Task metrics ({weights_name}; CoM target: +35 mm in y over 2 s, held to 3 s)");
    println!("{}", report::metrics_table(&results));
    if let Some(path) = &json_out {
        let v = report::to_json(&results, &config, weights_name);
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
        println!("wrote {}/row1.csv .. row5.csv", dir.display());
    }
    if let Some(dir) = &plot_dir {
        report::write_plots(dir, &results, &model.sole_geometry())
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
            "wrote {total} QPs (qp-json, with our solution) into {}",
            dir.display()
        );
    }
    Ok(())
}
