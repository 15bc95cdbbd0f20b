//! `qp-dual`: solve QPs given in the qp-json format (see the `json` module docs).
//!
//! ```text
//! qp-dual solve FILE [--repeat N] [--simd LEVEL] [--precision f64|f32]
//!     [--normal-equations on|off]
//! ```
//!
//! Exit status: 0 when the file was read and parsed (whatever the problems' statuses, even
//! `invalid_input` or `infeasible`); 1 when the file could not be read or is not JSON (an
//! `invalid_input` object with the reason is still written to standard output); 2 for a
//! usage error.

use std::io::{Read, Write};
use std::process::ExitCode;
use std::time::Instant;

use qp_dual::json::{self, JsonProblem, SolutionRecord};
use qp_dual::{DenseProblem, Real, SimdLevel};
use serde_json::{json, Value};

const USAGE: &str = "\
qp-dual: a dense dual active-set (Goldfarb-Idnani) QP solver

usage:
    qp-dual solve FILE [--repeat N] [--simd LEVEL] [--precision f64|f32]
                   [--normal-equations on|off]
    qp-dual --help

    solve FILE      solve the problem(s) in FILE (qp-json format: one problem object or an
                    array of them; FILE may be - for standard input) and write the
                    solution(s) as JSON on standard output: one object, or an array in the
                    order of the input
    --repeat N      also time N complete cold solves of each problem in-process (the
                    factorization of P included, no warm start; one workspace allocated
                    beforehand) and add \"solve_ns\": {\"min\", \"median\", \"max\"}
    --simd LEVEL    the SIMD kernels: auto (default: the fastest the CPU has for the
                    problem's size; AVX-512 only beyond 24 variables in f64, 48 in f32),
                    portable, avx2, avx512 (a level the CPU lacks falls back to the best
                    one below it)
    --precision P   f64 (default) or f32: solve in single precision (the data rounded to
                    f32, f32's default tolerances); the answer is written in the same JSON
    --normal-equations on|off
                    whether the equalities are tried by their normal equations first
                    (Settings::normal_equations; default on in f64, off in f32)

exit status: 0 when the file was parsed, whatever the problems' statuses (optimal,
infeasible, max_iterations, not_convex, invalid_input, inaccurate); 1 when the file could not
be read or is not JSON; 2 for a usage error
";

struct Args {
    file: String,
    repeat: Option<usize>,
    simd: SimdLevel,
    single: bool,
    /// `Settings::normal_equations`, when given.
    normal_equations: Option<bool>,
}

enum Command {
    Help,
    Solve(Args),
}

fn parse_args(args: &[String]) -> Result<Command, String> {
    let mut iter = args.iter();
    let first = match iter.next() {
        None => return Err("no command given".into()),
        Some(a) => a.as_str(),
    };
    match first {
        "-h" | "--help" | "help" => return Ok(Command::Help),
        "solve" => {}
        other => return Err(format!("unknown command '{other}'")),
    }
    let mut file = None;
    let mut repeat = None;
    let mut simd = SimdLevel::Auto;
    let mut single = false;
    let mut normal_equations = None;
    while let Some(arg) = iter.next() {
        let arg = arg.as_str();
        // `--name value` or `--name=value`.
        let mut option = |name: &str| -> Result<Option<String>, String> {
            if arg == name {
                iter.next()
                    .map(|v| Some(v.clone()))
                    .ok_or_else(|| format!("{name} needs a value"))
            } else {
                Ok(arg
                    .strip_prefix(name)
                    .and_then(|rest| rest.strip_prefix('='))
                    .map(str::to_string))
            }
        };
        if let Some(v) = option("--repeat")? {
            let n: usize = v
                .parse()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| format!("--repeat needs a positive integer, not '{v}'"))?;
            repeat = Some(n);
            continue;
        }
        if let Some(v) = option("--simd")? {
            simd = match v.as_str() {
                "auto" => SimdLevel::Auto,
                "portable" => SimdLevel::Portable,
                "avx2" => SimdLevel::Avx2,
                "avx512" => SimdLevel::Avx512,
                other => {
                    return Err(format!(
                        "--simd is one of auto, portable, avx2, avx512, not '{other}'"
                    ))
                }
            };
            continue;
        }
        if let Some(v) = option("--precision")? {
            single = match v.as_str() {
                "f64" => false,
                "f32" => true,
                other => return Err(format!("--precision is f64 or f32, not '{other}'")),
            };
            continue;
        }
        if let Some(v) = option("--normal-equations")? {
            normal_equations = Some(match v.as_str() {
                "on" => true,
                "off" => false,
                other => return Err(format!("--normal-equations is on or off, not '{other}'")),
            });
            continue;
        }
        if arg == "-h" || arg == "--help" {
            return Ok(Command::Help);
        }
        if arg.starts_with('-') && arg != "-" {
            return Err(format!("unknown option '{arg}'"));
        }
        if file.is_some() {
            return Err(format!("more than one FILE given ('{arg}')"));
        }
        file = Some(arg.to_string());
    }
    let file = file.ok_or_else(|| "solve needs a FILE (or - for standard input)".to_string())?;
    Ok(Command::Solve(Args {
        file,
        repeat,
        simd,
        single,
        normal_equations,
    }))
}

fn read_input(file: &str) -> Result<String, String> {
    let mut text = String::new();
    if file == "-" {
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| format!("cannot read standard input: {e}"))?;
    } else {
        text = std::fs::read_to_string(file).map_err(|e| format!("cannot read {file}: {e}"))?;
    }
    Ok(text)
}

/// Solves one problem (in f32 if `single`), and times `repeat` more cold solves of it with
/// the same workspace.
fn solve_one(problem: &JsonProblem, args: &Args) -> Value {
    let name = problem.name.as_deref();
    let dense = match &problem.problem {
        Ok(p) => p,
        Err(e) => return SolutionRecord::invalid_input(name, e.message.clone()).to_json(),
    };
    if !args.single {
        return solve_in(dense, name, args);
    }
    let rounded: DenseProblem<f32> = dense.cast();
    match beyond_f32(dense) {
        Some(message) => SolutionRecord::invalid_input(name, message).to_json(),
        None => solve_in(&rounded, name, args),
    }
}

/// The first matrix or vector entry that is finite in f64 but overflows f32 (sides and
/// bounds that overflow are infinite in either precision and fine).
fn beyond_f32(problem: &DenseProblem) -> Option<String> {
    let n = problem.n.max(1);
    let arrays: [(&str, &[f64], bool); 5] = [
        ("P", &problem.p, true),
        ("q", &problem.q, false),
        ("A", &problem.a, true),
        ("b", &problem.b, false),
        ("C", &problem.c, true),
    ];
    arrays.iter().find_map(|&(name, values, matrix)| {
        let k = values
            .iter()
            .position(|&v| v.is_finite() && !(v as f32).is_finite())?;
        let at = if matrix {
            format!("{name}[{}][{}]", k / n, k % n)
        } else {
            format!("{name}[{k}]")
        };
        Some(format!(
            "{at} = {:e} is beyond the range of f32 (largest {:e}); solve it in f64",
            values[k],
            f32::MAX
        ))
    })
}

fn solve_in<T: Real>(dense: &DenseProblem<T>, name: Option<&str>, args: &Args) -> Value {
    let view = dense.as_problem();
    let mut solver = dense.solver();
    solver.settings.simd = args.simd;
    if let Some(on) = args.normal_equations {
        solver.settings.normal_equations = on;
    }
    let error = solver.solve(&view).err();
    let mut value = SolutionRecord::from_solve(name, &view, error, &solver.solution()).to_json();
    if let Some(n) = args.repeat {
        let mut times: Vec<u64> = Vec::with_capacity(n);
        for _ in 0..n {
            let start = Instant::now();
            let ok = solver.solve(std::hint::black_box(&view)).is_ok();
            let elapsed = start.elapsed();
            std::hint::black_box(ok);
            times.push(u64::try_from(elapsed.as_nanos()).unwrap_or(u64::MAX));
        }
        times.sort_unstable();
        let mid = times.len() / 2;
        let median = if times.len() % 2 == 1 {
            times[mid]
        } else {
            times[mid - 1] + (times[mid] - times[mid - 1]) / 2
        };
        if let Value::Object(m) = &mut value {
            m.insert(
                "solve_ns".into(),
                json!({"min": times[0], "median": median, "max": times[times.len() - 1]}),
            );
        }
    }
    value
}

fn write_json(value: &Value) -> ExitCode {
    let mut out = std::io::stdout().lock();
    let text = serde_json::to_string_pretty(value).unwrap_or_else(|_| "null".into());
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("qp-dual: cannot write the solution: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The file could not be used: an `invalid_input` object on stdout, the reason on stderr,
/// exit status 1.
fn hard_error(message: &str) -> ExitCode {
    eprintln!("qp-dual: {message}");
    let _ = write_json(&SolutionRecord::invalid_input(None, message).to_json());
    ExitCode::FAILURE
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse_args(&args) {
        Ok(Command::Help) => {
            print!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Ok(Command::Solve(a)) => a,
        Err(e) => {
            eprintln!("qp-dual: {e}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let text = match read_input(&args.file) {
        Ok(t) => t,
        Err(e) => return hard_error(&e),
    };
    let document = match json::parse_str(&text) {
        Ok(d) => d,
        Err(e) => {
            let source = if args.file == "-" {
                "standard input"
            } else {
                &args.file
            };
            return hard_error(&format!("{source}: {e}"));
        }
    };
    let mut solutions: Vec<Value> = document
        .problems()
        .iter()
        .map(|p| solve_one(p, &args))
        .collect();
    let output = if document.is_array() {
        Value::Array(solutions)
    } else {
        solutions.pop().unwrap_or(Value::Null)
    };
    write_json(&output)
}
