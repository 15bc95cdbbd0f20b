//! The `qp-dual` command line and the `json` module (feature `cli`).
#![cfg(feature = "cli")]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use qp_dual::json::{self, Status};
use qp_dual::{DenseProblem, DynSolver, Problem};
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_qp-dual");

fn example(name: &str) -> String {
    let mut p = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    p.push("examples/data");
    p.push(name);
    p.to_string_lossy().into_owned()
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

impl Run {
    fn json(&self) -> Value {
        serde_json::from_str(&self.stdout)
            .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", self.stdout))
    }
}

fn run(args: &[&str], stdin: Option<&str>) -> Run {
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn qp-dual");
    {
        let mut input = child.stdin.take().unwrap();
        if let Some(text) = stdin {
            input.write_all(text.as_bytes()).unwrap();
        }
    }
    let out = child.wait_with_output().unwrap();
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Solves `text` from standard input; asserts exit status 0.
fn solve_stdin(text: &str) -> Value {
    let r = run(&["solve", "-"], Some(text));
    assert_eq!(r.code, 0, "stderr: {}\nstdout: {}", r.stderr, r.stdout);
    r.json()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

fn indices(v: &Value) -> Vec<u64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn assert_invalid(sol: &Value, needles: &[&str]) {
    assert_eq!(sol["status"], "invalid_input", "{sol}");
    let msg = sol["message"].as_str().unwrap();
    for n in needles {
        assert!(msg.contains(n), "message {msg:?} does not name {n:?}");
    }
    assert!(sol.get("x").is_none(), "{sol}");
}

/// `P x + q + A'y_eq + C'y_ineq + y_bounds`, from the problem file and the solution object.
fn stationarity_residual(problem: &Value, sol: &Value) -> f64 {
    let n = problem["n"].as_u64().unwrap() as usize;
    let x = floats(&sol["x"]);
    let mut r = floats(&problem["q"]);
    let rows = |key: &str| -> Vec<Vec<f64>> {
        problem
            .get(key)
            .map(|m| m.as_array().unwrap().iter().map(floats).collect())
            .unwrap_or_default()
    };
    for (i, row) in rows("P").iter().enumerate() {
        r[i] += row.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>();
    }
    for (key, y) in [("A", "y_eq"), ("C", "y_ineq")] {
        let y = floats(&sol[y]);
        for (row, yi) in rows(key).iter().zip(&y) {
            for j in 0..n {
                r[j] += row[j] * yi;
            }
        }
    }
    for (j, yb) in floats(&sol["y_bounds"]).iter().enumerate() {
        r[j] += yb;
    }
    r.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn hs21_solves_to_its_known_optimum() {
    let r = run(&["solve", &example("hs21.json")], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let sol = r.json();
    assert_eq!(sol["status"], "optimal");
    let x = floats(&sol["x"]);
    assert!(close(x[0], 2.0, 1e-9) && x[1].abs() < 1e-9, "x = {x:?}");
    let obj = sol["objective"].as_f64().unwrap();
    assert!(close(obj, 0.04, 1e-9), "objective {obj}");
    // The Hock-Schittkowski optimum adds the constant -100.
    assert!(close(obj - 100.0, -99.96, 1e-12));
    assert_eq!(indices(&sol["active_bounds"]), vec![0]);
    assert_eq!(indices(&sol["active_ineq"]), Vec::<u64>::new());
    // Lower bound active: negative multiplier, P x + q + y = 0.
    let yb = floats(&sol["y_bounds"]);
    assert!(close(yb[0], -0.04, 1e-9) && yb[1] == 0.0, "y_bounds {yb:?}");
    assert!(sol["name"].as_str().unwrap().contains("-99.96"));
    assert!(sol["iterations"].as_u64().unwrap() >= 1);
}

#[test]
fn hs35_solves_to_its_known_optimum() {
    let sol = run(&["solve", &example("hs35.json")], None).json();
    assert_eq!(sol["status"], "optimal");
    let x = floats(&sol["x"]);
    for (xi, want) in x.iter().zip([4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]) {
        assert!(close(*xi, want, 1e-9), "x = {x:?}");
    }
    let obj = sol["objective"].as_f64().unwrap();
    assert!(close(obj + 9.0, 0.1111111, 1e-6), "objective {obj}");
    assert_eq!(indices(&sol["active_ineq"]), vec![0]);
    assert!(
        floats(&sol["y_ineq"])[0] > 0.0,
        "upper side active: positive multiplier"
    );
}

#[test]
fn qp_json_example_is_optimal_and_stationary() {
    let path = example("qp-json-example.json");
    let problem: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let sol = run(&["solve", &path], None).json();
    assert_eq!(sol["status"], "optimal");
    assert_eq!(sol["name"], problem["name"]);
    let x = floats(&sol["x"]);
    assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-12, "A x = b");
    assert!(x[0] - x[1] <= 0.5 + 1e-12 && x[1] >= -1e-12 && x[2].abs() <= 2.0 + 1e-12);
    assert!(close(sol["objective"].as_f64().unwrap(), 0.5, 1e-9));
    assert!(stationarity_residual(&problem, &sol) < 1e-12);
    for key in ["y_eq", "y_ineq", "y_bounds"] {
        assert!(sol[key].is_array(), "{key} missing");
    }
    assert_eq!(floats(&sol["y_eq"]).len(), 1);
    assert_eq!(floats(&sol["y_ineq"]).len(), 2);
    assert_eq!(floats(&sol["y_bounds"]).len(), 3);
}

#[test]
fn solution_keys_come_in_qp_json_order() {
    let r = run(&["solve", &example("qp-json-example.json")], None);
    let keys = [
        "\"name\"",
        "\"status\"",
        "\"x\"",
        "\"objective\"",
        "\"y_eq\"",
        "\"y_ineq\"",
        "\"y_bounds\"",
        "\"active_ineq\"",
        "\"active_bounds\"",
        "\"iterations\"",
        "\"message\"",
    ];
    let pos: Vec<usize> = keys
        .iter()
        .map(|k| r.stdout.find(k).unwrap_or_else(|| panic!("{k} missing")))
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{}", r.stdout);
}

#[test]
fn infeasible_is_a_normal_result_with_a_certificate() {
    let path = example("infeasible.json");
    let r = run(&["solve", &path], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let sol = r.json();
    assert_eq!(sol["status"], "infeasible");
    assert!(sol.get("x").is_none(), "x means nothing here");
    let msg = sol["message"].as_str().unwrap();
    assert!(msg.contains("row") || msg.contains("bound"), "{msg}");
    // Farkas: C'y_ineq + y_bounds = 0 and the sides weighted by y sum to < 0.
    let yi = floats(&sol["y_ineq"]);
    let yb = floats(&sol["y_bounds"]);
    let (c, l, ub) = ([1.0, 1.0], 2.0, [1.0, 0.25]);
    for j in 0..2 {
        assert!((c[j] * yi[0] + yb[j]).abs() < 1e-12, "{yi:?} {yb:?}");
    }
    assert!(yi[0] <= 0.0 && yb.iter().all(|&y| y >= 0.0));
    let value = l * yi[0] + ub[0] * yb[0] + ub[1] * yb[1];
    assert!(value < -1e-9, "certificate value {value}");
}

#[test]
fn malformed_json_is_a_hard_error() {
    let r = run(&["solve", "-"], Some(r#"{"n": 2, "P": [[1, 0], [0, 1]"#));
    assert_ne!(r.code, 0);
    assert!(r.stderr.contains("malformed JSON"), "stderr: {}", r.stderr);
    let sol = r.json();
    assert_eq!(sol["status"], "invalid_input");
    assert!(sol["message"].as_str().unwrap().contains("line"));
}

#[test]
fn unreadable_file_is_a_hard_error() {
    let r = run(&["solve", "/definitely/not/here.json"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("cannot read"), "{}", r.stderr);
}

#[test]
fn json_that_is_not_a_problem_is_a_hard_error() {
    let r = run(&["solve", "-"], Some("42"));
    assert_eq!(r.code, 1);
    assert!(!r.stderr.is_empty());
}

#[test]
fn wrong_lengths_are_invalid_input_naming_key_and_index() {
    let cases: &[(&str, &[&str])] = &[
        (
            r#"{"n": 3, "P": [[1,0,0],[0,1,0],[0,1]], "q": [0,0,0]}"#,
            &["P[2] has 2 entries, expected 3"],
        ),
        (
            r#"{"n": 3, "P": [[1,0,0],[0,1,0]], "q": [0,0,0]}"#,
            &["P has 2 rows, expected 3"],
        ),
        (
            r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0]}"#,
            &["q has 1 entry, expected 2"],
        ),
        (
            r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0,0], "A": [[1,1]], "b": [1, 2]}"#,
            &["b has 2 entries, expected 1"],
        ),
        (
            r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0,0], "A": [[1,1],[1]], "b": [1, 2]}"#,
            &["A[1] has 1 entry, expected 2"],
        ),
        (
            r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0,0], "C": [[1,1],[1,0]], "l": [0], "u": [1,1]}"#,
            &["l has 1 entry, expected 2"],
        ),
        (
            r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0,0], "ub": [1,2,3]}"#,
            &["ub has 3 entries, expected 2"],
        ),
        (r#"{"P": [[1]], "q": [0]}"#, &["n is missing"]),
        (r#"{"n": 1, "q": [0]}"#, &["P is missing"]),
        (r#"{"n": 1, "P": [[1]]}"#, &["q is missing"]),
        (r#"{"n": -1, "P": [[1]], "q": [0]}"#, &["n"]),
    ];
    for (text, needles) in cases {
        let sol = solve_stdin(text);
        assert_invalid(&sol, needles);
    }
}

#[test]
fn non_numbers_and_nan_are_invalid_input() {
    let cases: &[(&str, &[&str])] = &[
        (
            r#"{"n": 1, "P": [[1]], "q": [0], "C": [[1],[1]], "l": [0, "x"], "u": [1, 1]}"#,
            &["l[1] is not a number"],
        ),
        (
            r#"{"n": 1, "P": [[true]], "q": [0]}"#,
            &["P[0][0] is not a number"],
        ),
        (r#"{"n": 1, "P": [[1]], "q": [null]}"#, &["q[0]"]),
        // Bare NaN, as Python's json writes it.
        (
            r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0, NaN]}"#,
            &["q[1]", "NaN"],
        ),
        (
            r#"{"n": 2, "P": [[1,0],[0,NaN]], "q": [0, 0]}"#,
            &["P[1][1]", "NaN"],
        ),
        (
            r#"{"n": 1, "P": [[1]], "q": [0], "C": [[1]], "l": [NaN], "u": [1]}"#,
            &["l[0]", "NaN"],
        ),
        (
            r#"{"n": 1, "P": [[1]], "q": [0], "ub": ["NaN"]}"#,
            &["ub[0]", "NaN"],
        ),
        (
            r#"{"n": 1, "P": [[1]], "q": [Infinity]}"#,
            &["q[0]", "infinite"],
        ),
    ];
    for (text, needles) in cases {
        assert_invalid(&solve_stdin(text), needles);
    }
}

#[test]
fn lower_above_upper_is_invalid_input() {
    let sol = solve_stdin(
        r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0,0], "C": [[1,0],[0,1]], "l": [0, 3], "u": [1, 2]}"#,
    );
    assert_invalid(&sol, &["l[1]", "u[1]"]);
    let sol =
        solve_stdin(r#"{"n": 2, "P": [[1,0],[0,1]], "q": [0,0], "lb": [0, 1], "ub": [0, 0]}"#);
    assert_invalid(&sol, &["lb[1]", "ub[1]"]);
}

#[test]
fn asymmetric_p_is_reported() {
    let sol = solve_stdin(r#"{"n": 2, "P": [[2, 1], [1.000001, 2]], "q": [0, 0]}"#);
    assert_invalid(&sol, &["symmetric", "P[1][0]", "P[0][1]"]);
    // Within 1e-12 of max |P| is fine.
    let sol = solve_stdin(r#"{"n": 2, "P": [[2, 1], [1.0000000000001, 2]], "q": [0, 0]}"#);
    assert_eq!(sol["status"], "optimal", "{sol}");
}

#[test]
fn indefinite_p_is_not_convex() {
    let sol = solve_stdin(r#"{"n": 2, "P": [[1, 0], [0, -1]], "q": [0, 0]}"#);
    assert_eq!(sol["status"], "not_convex", "{sol}");
    assert!(sol["message"].as_str().unwrap().contains("pivot"));
    assert!(sol.get("x").is_none());
}

#[test]
fn huge_null_and_infinity_sides_are_absent() {
    // min 1/2 x^2 - x: x = 1 unless a finite side says otherwise.
    for side in ["null", "1e20", "-1e30", "Infinity", "-Infinity", "\"inf\""] {
        let text = format!(
            r#"{{"n": 1, "P": [[1]], "q": [-1], "C": [[1]], "l": [{side}], "u": [{side}], "lb": [{side}], "ub": [{side}]}}"#
        );
        let sol = solve_stdin(&text);
        assert_eq!(sol["status"], "optimal", "{side}: {sol}");
        assert!(close(floats(&sol["x"])[0], 1.0, 1e-12), "{side}: {sol}");
    }
}

#[test]
fn array_in_array_out_in_order() {
    let hs21 = std::fs::read_to_string(example("hs21.json")).unwrap();
    let text = format!(
        r#"[{hs21}, {{"name": "bad", "n": 1, "P": [[1]], "q": [0, 0]}}, {{"name": "tiny", "n": 1, "P": [[2]], "q": [-2]}}]"#
    );
    let out = solve_stdin(&text);
    let items = out.as_array().expect("an array for an array");
    assert_eq!(items.len(), 3);
    assert_eq!(items[0]["status"], "optimal");
    assert!(items[0]["name"]
        .as_str()
        .unwrap()
        .starts_with("Hock-Schittkowski 21"));
    assert_eq!(items[1]["name"], "bad");
    assert_invalid(&items[1], &["q has 2 entries, expected 1"]);
    assert_eq!(items[2]["name"], "tiny");
    assert!(close(floats(&items[2]["x"])[0], 1.0, 1e-12));

    assert_eq!(solve_stdin("[]"), Value::Array(vec![]));
    let one = solve_stdin(r#"{"n": 1, "P": [[2]], "q": [-2]}"#);
    assert!(one.is_object(), "an object for an object");
}

fn check_timing(sol: &Value) {
    let t = &sol["solve_ns"];
    let (min, med, max) = (
        t["min"].as_u64().expect("min"),
        t["median"].as_u64().expect("median"),
        t["max"].as_u64().expect("max"),
    );
    assert!(min <= med && med <= max, "{t}");
    assert!(max > 0);
}

#[test]
fn repeat_adds_solve_ns() {
    let r = run(&["solve", &example("hs21.json"), "--repeat", "5"], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let sol = r.json();
    assert_eq!(sol["status"], "optimal");
    check_timing(&sol);

    let hs35 = std::fs::read_to_string(example("hs35.json")).unwrap();
    let out = run(
        &["solve", "--repeat=4", "-"],
        Some(&format!("[{hs35}, {hs35}]")),
    )
    .json();
    for sol in out.as_array().unwrap() {
        check_timing(sol);
    }
    // Without --repeat there is no timing.
    let plain = run(&["solve", &example("hs21.json")], None).json();
    assert!(plain.get("solve_ns").is_none());
}

#[test]
fn usage() {
    let r = run(&["--help"], None);
    assert_eq!(r.code, 0);
    assert!(r.stdout.contains("qp-dual solve FILE [--repeat N]"));
    assert!(run(&["solve", "--help"], None).stdout.contains("usage"));
    for bad in [
        &[][..],
        &["frobnicate"][..],
        &["solve"][..],
        &["solve", "a.json", "--repeat"][..],
        &["solve", "a.json", "--repeat", "0"][..],
        &["solve", "a.json", "--repeat", "x"][..],
        &["solve", "a.json", "b.json"][..],
        &["solve", "a.json", "--fast"][..],
        &["solve", "a.json", "--normal-equations", "yes"][..],
    ] {
        let r = run(bad, None);
        assert_eq!(r.code, 2, "{bad:?}");
        assert!(r.stderr.contains("usage"), "{bad:?}: {}", r.stderr);
    }
}

#[test]
fn unknown_keys_such_as_an_embedded_solution_are_ignored() {
    let sol = solve_stdin(
        r#"{"n": 1, "P": [[2]], "q": [-2], "solution": {"status": "optimal"}, "comment": 3}"#,
    );
    assert_eq!(sol["status"], "optimal");
}

// ----- the json module as a library -----

fn sample_problem() -> DenseProblem {
    let mut qp = DenseProblem::new(3);
    qp.p = vec![4.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 1.0];
    qp.q = vec![1.0, 1.0, 0.0];
    qp.push_equality(&[1.0, 1.0, 1.0], 1.0);
    qp.push_inequality(&[1.0, -1.0, 0.0], f64::NEG_INFINITY, 0.5);
    qp.push_inequality(&[0.0, 1.0, 0.0], 0.0, f64::INFINITY);
    qp.set_bound(2, -2.0, 2.0);
    qp
}

#[test]
fn problem_to_json_round_trips() {
    let qp = sample_problem();
    let value = json::problem_to_json(&qp.as_problem(), Some("round trip"));
    assert_eq!(value["name"], "round trip");
    assert_eq!(value["l"][0], Value::Null, "infinite sides are null");
    assert_eq!(value["ub"][0], Value::Null);
    assert_eq!(value["ub"][2], 2.0);
    let doc = json::parse_value(&value).unwrap();
    let back = doc.problems()[0].problem.clone().unwrap();
    assert_eq!(back, qp);
    assert_eq!(doc.problems()[0].name.as_deref(), Some("round trip"));

    // Also through text, and with no rows at all.
    let empty = DenseProblem {
        p: vec![1.0],
        q: vec![0.0],
        n: 1,
        ..DenseProblem::default()
    };
    let text = json::problem_to_json(&empty.as_problem(), None).to_string();
    assert_eq!(text, r#"{"n":1,"P":[[1.0]],"q":[0.0]}"#);
    let doc = json::parse_str(&text).unwrap();
    assert_eq!(doc.problems()[0].problem.as_ref().unwrap(), &empty);
}

#[test]
fn problem_with_solution_embeds_the_solution_object() {
    let qp = sample_problem();
    let view = qp.as_problem();
    let mut solver = DynSolver::new(3, 1, 2);
    let error = solver.solve(&view).err();
    let value = json::problem_with_solution_to_json(&view, Some("dump"), error, &solver.solution());
    assert_eq!(value["solution"]["status"], "optimal");
    assert_eq!(value["solution"]["name"], "dump");
    assert!(close(
        value["solution"]["objective"].as_f64().unwrap(),
        0.5,
        1e-9
    ));
    // A dump reads back as its problem, and solves to the embedded answer.
    let doc = json::parse_value(&value).unwrap();
    let record = json::solve_json_problem(&doc.problems()[0]);
    assert_eq!(record.to_json(), value["solution"]);
}

#[test]
fn records_for_every_status() {
    // Infeasible: certificate, no x.
    let mut qp = DenseProblem::new(1);
    qp.p = vec![1.0];
    qp.push_inequality(&[1.0], 2.0, f64::INFINITY);
    qp.set_bound(0, f64::NEG_INFINITY, 1.0);
    let rec = json::solve(&qp, None);
    assert_eq!(rec.status, Status::Infeasible);
    assert!(rec.x.is_none() && rec.y_ineq.is_some() && rec.y_bounds.is_some());
    assert_eq!(rec.to_json()["status"], "infeasible");
    assert!(rec.to_json().get("name").is_none());

    // Max iterations: x is the last iterate. (The bound must be added: one change.)
    let mut qp = DenseProblem::new(1);
    qp.p = vec![1.0];
    qp.q = vec![-1.0];
    qp.set_bound(0, f64::NEG_INFINITY, 0.5);
    let view = qp.as_problem();
    let mut solver = qp.solver();
    solver.settings.max_iterations = Some(0);
    let error = solver.solve(&view).err();
    assert!(
        matches!(error, Some(qp_dual::SolveError::MaxIterations { .. })),
        "{error:?}"
    );
    let rec = json::SolutionRecord::from_solve(None, &view, error, &solver.solution());
    assert_eq!(rec.status, Status::MaxIterations);
    assert_eq!(rec.to_json()["status"], "max_iterations");
    assert!(rec.x.is_some() && rec.objective.is_none());

    // Invalid input found by the solver (not the reader): matrix entries by row and column.
    let p = [1.0, 0.0, 0.0, f64::NAN];
    let bad = Problem {
        n: 2,
        p: &p,
        q: &[0.0, 0.0],
        ..Problem::EMPTY
    };
    let mut solver = DynSolver::new(2, 0, 0);
    let error = solver.solve(&bad).err();
    let rec = json::SolutionRecord::from_solve(Some("nan"), &bad, error, &solver.solution());
    assert_eq!(rec.status, Status::InvalidInput);
    assert!(rec.message.contains("P[1][1]"), "{}", rec.message);

    // Unbounded: x holds the direction, no objective, a message that says so.
    let mut qp = DenseProblem::new(2);
    qp.p = vec![1.0, 0.0, 0.0, 0.0];
    qp.q = vec![0.0, -1.0];
    qp.set_bound(1, 0.0, f64::INFINITY);
    let rec = json::solve(&qp, Some("ray"));
    assert_eq!(rec.status, Status::Unbounded);
    assert_eq!(rec.x.as_deref(), Some(&[0.0, 1.0][..]));
    assert!(rec.objective.is_none());
    assert!(rec.message.contains("direction"), "{}", rec.message);
    assert_eq!(rec.to_json()["status"], "unbounded");

    // Every status string.
    let names: Vec<&str> = [
        Status::Optimal,
        Status::Infeasible,
        Status::Unbounded,
        Status::MaxIterations,
        Status::NotConvex,
        Status::InvalidInput,
        Status::Inaccurate,
    ]
    .iter()
    .map(|s| s.as_str())
    .collect();
    assert_eq!(
        names,
        [
            "optimal",
            "infeasible",
            "unbounded",
            "max_iterations",
            "not_convex",
            "invalid_input",
            "inaccurate"
        ]
    );
}

#[test]
fn non_finite_output_is_null() {
    let rec = json::SolutionRecord {
        x: Some(vec![f64::NAN, 1.0]),
        objective: Some(f64::INFINITY),
        ..json::SolutionRecord::invalid_input(None, "test")
    };
    let v = rec.to_json();
    assert_eq!(v["x"][0], Value::Null);
    assert_eq!(v["x"][1], 1.0);
    assert_eq!(v["objective"], Value::Null);
    // And the text is still JSON.
    serde_json::from_str::<Value>(&v.to_string()).unwrap();
}

#[test]
fn numbers_are_read_to_the_nearest_double() {
    // Two neighbouring doubles (one unit in the last place apart), each written in its
    // shortest form: a fast decimal reader (serde_json without `float_roundtrip`) reads the
    // first as the second.
    let values = [0.44444432854652405, 0.4444443285465241];
    let text = format!(
        r#"{{"n": 2, "P": [[1, 0], [0, 1]], "q": [{:?}, {:?}]}}"#,
        values[0], values[1]
    );
    let doc = qp_dual::json::parse_str(&text).unwrap();
    let problems = doc.problems();
    let problem = problems[0].problem.as_ref().unwrap();
    assert_eq!(problem.q, values);
}

#[test]
fn equalities_need_both_a_and_b() {
    for (text, key) in [
        (
            r#"{"n": 2, "P": [[1, 0], [0, 1]], "q": [0, 0], "A": [[1, 1]]}"#,
            "b is missing",
        ),
        (
            r#"{"n": 2, "P": [[1, 0], [0, 1]], "q": [0, 0], "b": [1]}"#,
            "A is missing",
        ),
    ] {
        let doc = qp_dual::json::parse_str(text).unwrap();
        let problems = doc.problems();
        let err = problems[0].problem.as_ref().unwrap_err();
        assert!(err.message.contains(key), "{}", err.message);
    }
}

#[test]
fn normal_equations_on_and_off_give_the_same_answer() {
    // Two equalities, one inequality active at the optimum (so "on" goes on to the QR) and
    // one not.
    let text = r#"{"n": 3, "P": [[4, 1, 0], [1, 3, 0], [0, 0, 2]], "q": [1, -2, 1],
        "A": [[1, 1, 1], [1, -1, 0]], "b": [1, 0.5],
        "C": [[0, 0, 1], [1, 0, 0]], "l": [0.5, -10], "u": [10, 10]}"#;
    let problem: Value = serde_json::from_str(text).unwrap();
    let mut answers = Vec::new();
    for setting in ["on", "off"] {
        let r = run(&["solve", "-", "--normal-equations", setting], Some(text));
        assert_eq!(r.code, 0, "{}", r.stderr);
        let sol = r.json();
        assert_eq!(sol["status"], "optimal", "{setting}");
        assert!(stationarity_residual(&problem, &sol) < 1e-12, "{setting}");
        assert_eq!(indices(&sol["active_ineq"]), vec![0], "{setting}");
        answers.push(floats(&sol["x"]));
    }
    for (on, off) in answers[0].iter().zip(&answers[1]) {
        assert!(close(*on, *off, 1e-14), "{answers:?}");
    }
}

#[test]
fn precision_f32_solves_in_single_precision() {
    let path = example("hs35.json");
    let single = run(&["solve", &path, "--precision", "f32"], None);
    assert_eq!(single.code, 0, "{}", single.stderr);
    let sol = single.json();
    assert_eq!(sol["status"], "optimal");
    let x = floats(&sol["x"]);
    for (xi, want) in x.iter().zip([4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]) {
        // Right to f32's precision, and visibly not an f64 answer.
        assert!(close(*xi, want, 1e-5), "x = {x:?}");
        assert_eq!(*xi, *xi as f32 as f64, "{xi} is not an f32 value");
    }
    assert_eq!(indices(&sol["active_ineq"]), vec![0]);
    // The same keys as an f64 solve.
    let double = run(&["solve", &path, "--precision=f64"], None).json();
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&sol), keys(&double));
    // Data beyond f32's range is invalid input that says so, not an infinity.
    let r = run(
        &["solve", "-", "--precision", "f32"],
        Some(r#"{"n": 1, "P": [[1e39]], "q": [1]}"#),
    );
    assert_eq!(r.code, 0);
    assert_invalid(&r.json(), &["P[0][0]", "f32"]);
    // A bad precision is a usage error.
    let r = run(&["solve", &path, "--precision", "f16"], None);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--precision"), "{}", r.stderr);
}
