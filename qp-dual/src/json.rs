//! QPs and their solutions as JSON, in the qp-json format (feature `json`).
//!
//! The format (`docs/qp-json.md`): a problem is an object with `n`, `P` (array of rows, both
//! triangles), `q`, and optionally `A`/`b` (equalities), `C`/`l`/`u` (two-sided inequality
//! rows) and `lb`/`ub` (bounds); a file holds one problem or an array of them. `null`, or any
//! value of magnitude `1e20` or more, on a side of `l`, `u`, `lb`, `ub` means that side is
//! absent. Keys the format does not know (such as an embedded `"solution"`) are ignored.
//!
//! Reading:
//! - [`parse_str`] reads a whole file. Only text that is not JSON at all, or JSON that is
//!   neither a problem object nor an array, is an error ([`ParseError`]). A problem with wrong
//!   lengths, a value that is not a number, NaN, `l > u`, an asymmetric `P` and so on is read
//!   into a [`JsonProblem`] whose `problem` is a [`FieldError`] naming the key and the index
//!   (`"P[2] has 2 entries, expected 3"`, `"l[1] is not a number (a string)"`); the command
//!   line turns it into an `invalid_input` solution.
//! - JSON has no NaN or infinity; the bare tokens `NaN`, `Infinity` and `-Infinity` that
//!   some writers (Python's `json`) produce are accepted anyway, as are the strings `"NaN"`,
//!   `"Infinity"`, `"-Infinity"`, `"inf"`, `"-inf"`. Infinity is fine for a side of a bound;
//!   NaN never is.
//! - The numbers are checked by [`Problem::validate`], the solvers' own check, so the reader
//!   accepts exactly what the solvers do: NaN, `l > u`, `lb > ub`, and a `P` whose mirror
//!   entries differ by more than [`SYMMETRY_TOLERANCE`](crate::SYMMETRY_TOLERANCE) of its
//!   largest entry are `invalid_input`, with a message that names the entries and their
//!   values.
//!
//! Writing:
//! - [`SolutionRecord`] is the qp-json solution object: `name`, `status`, `x`, `objective`,
//!   `y_eq`, `y_ineq`, `y_bounds`, `active_ineq`, `active_bounds` (row and variable
//!   indices, ascending), `iterations`, `message`. Fields that mean nothing for a status are
//!   left out: after `infeasible` there is no `x` but the `y_*` hold the solver's Farkas
//!   certificate and the message names the row at fault; after `max_iterations` `x` is the
//!   last iterate; after `not_convex` and `invalid_input` there is only the message.
//! - Status strings are those of [`Status::as_str`]: `optimal`, `infeasible`, `unbounded`
//!   (`x` holds the direction of unbounded descent), `max_iterations`, `not_convex`,
//!   `invalid_input` and `inaccurate` (the solver stopped but could not verify its answer;
//!   `x` and the multipliers are the unverified answer, and the message says why).
//! - [`problem_to_json`] writes a problem (infinite sides as `null`), and
//!   [`problem_with_solution_to_json`] the same object with a `"solution"` key, for dumps.
//!   Non-finite numbers are written as `null` everywhere.
//!
//! ```
//! use qp_dual::json;
//! let text = r#"{"name": "tiny", "n": 1, "P": [[2]], "q": [-2], "ub": [0.5]}"#;
//! let doc = json::parse_str(text).unwrap();
//! let problem = doc.problems()[0].problem.as_ref().unwrap();
//! let record = json::solve(problem, Some("tiny"));
//! assert_eq!(record.status, json::Status::Optimal);
//! assert!((record.x.as_ref().unwrap()[0] - 0.5).abs() < 1e-12);
//! assert_eq!(record.active_bounds.as_deref(), Some(&[0][..]));
//! let value = record.to_json();
//! assert_eq!(value["status"], "optimal");
//! ```

extern crate std;

use core::fmt;
use std::borrow::ToOwned;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use serde_json::{Map, Value};

use crate::owned::DenseProblem;
use crate::problem::{Problem, INFINITY_BOUND};
use crate::scalar::Real;
pub use crate::status::Status;
use crate::status::{Constraint, Field, InputError, InputErrorKind, Solution, SolveError};

// ---------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------

/// What is wrong with one problem: the key at fault and a message naming the index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// The qp-json key (`"n"`, `"P"`, `"q"`, `"A"`, `"b"`, `"C"`, `"l"`, `"u"`, `"lb"`,
    /// `"ub"`), or `"problem"` when the entry is not an object at all.
    pub key: String,
    /// For people, e.g. `"P[2] has 2 entries, expected 3"`.
    pub message: String,
}

impl FieldError {
    fn new(key: &str, message: String) -> Self {
        FieldError {
            key: key.to_owned(),
            message,
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FieldError {}

/// The file could not be used at all: not JSON, or JSON that holds neither a problem
/// object nor an array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// For people: what is wrong with the file.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ParseError {}

/// One problem as read: its name, and the problem or what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct JsonProblem {
    /// The problem's `"name"`, if it has one.
    pub name: Option<String>,
    /// The problem, or what is wrong with it.
    pub problem: Result<DenseProblem, FieldError>,
}

/// A whole file: one problem object, or an array of them (the output mirrors the shape).
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    problems: Vec<JsonProblem>,
    is_array: bool,
}

impl Document {
    /// The problems in file order (one when the file held a single object).
    pub fn problems(&self) -> &[JsonProblem] {
        &self.problems
    }

    /// The problems, owned.
    pub fn into_problems(self) -> Vec<JsonProblem> {
        self.problems
    }

    /// Whether the file held an array (so the solutions are written as one).
    pub fn is_array(&self) -> bool {
        self.is_array
    }
}

/// Reads a qp-json file's text.
pub fn parse_str(text: &str) -> Result<Document, ParseError> {
    let value: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(first) => match quote_non_finite_tokens(text) {
            Some(rewritten) => serde_json::from_str(&rewritten).map_err(|_| malformed(&first))?,
            None => return Err(malformed(&first)),
        },
    };
    parse_value(&value)
}

fn malformed(e: &serde_json::Error) -> ParseError {
    ParseError {
        message: format!("malformed JSON: {e}"),
    }
}

/// Reads an already parsed qp-json document.
pub fn parse_value(value: &Value) -> Result<Document, ParseError> {
    match value {
        Value::Object(_) => Ok(Document {
            problems: std::vec![problem_from_value(value)],
            is_array: false,
        }),
        Value::Array(items) => Ok(Document {
            problems: items.iter().map(problem_from_value).collect(),
            is_array: true,
        }),
        other => Err(ParseError {
            message: format!(
                "the JSON holds {}, not a problem object or an array of them",
                kind(other)
            ),
        }),
    }
}

/// Reads one problem object (never fails as a whole: what is wrong is in `problem`).
pub fn problem_from_value(value: &Value) -> JsonProblem {
    let name = match value.get("name") {
        None | Some(Value::Null) => None,
        Some(Value::String(s)) => Some(s.clone()),
        Some(other) => Some(other.to_string()),
    };
    JsonProblem {
        name,
        problem: read_problem(value),
    }
}

/// Reads one problem object into a [`DenseProblem`], checking everything docs/qp-json.md asks
/// for: lengths, numbers, NaN, `l <= u`, `lb <= ub`, the symmetry of `P`.
pub fn read_problem(value: &Value) -> Result<DenseProblem, FieldError> {
    let obj = match value {
        Value::Object(obj) => obj,
        other => {
            return Err(FieldError::new(
                "problem",
                format!(
                    "the problem is {}, not an object with n, P and q",
                    kind(other)
                ),
            ))
        }
    };
    let n = read_n(obj)?;
    let (p, _) = read_matrix(obj, "P", Some((n, "n")), n)?
        .ok_or_else(|| FieldError::new("P", "P is missing".to_owned()))?;
    let q = read_vector(obj, "q", n, "n", finite)?
        .ok_or_else(|| FieldError::new("q", "q is missing".to_owned()))?;

    let present = |key: &str| !matches!(obj.get(key), None | Some(Value::Null));
    match (present("A"), present("b")) {
        (true, false) => {
            return Err(FieldError::new(
                "b",
                "A is given but b is missing".to_owned(),
            ))
        }
        (false, true) => {
            return Err(FieldError::new(
                "A",
                "b is given but A is missing".to_owned(),
            ))
        }
        _ => {}
    }
    let (a, me) = read_matrix(obj, "A", None, n)?.unwrap_or_default();
    let b = read_vector(obj, "b", me, "one per row of A", finite)?.unwrap_or_default();

    let (c, mi) = read_matrix(obj, "C", None, n)?.unwrap_or_default();
    let l = read_vector(obj, "l", mi, "one per row of C", lower_side)?;
    let u = read_vector(obj, "u", mi, "one per row of C", upper_side)?;
    let l = l.unwrap_or_else(|| std::vec![f64::NEG_INFINITY; mi]);
    let u = u.unwrap_or_else(|| std::vec![f64::INFINITY; mi]);

    let lb = read_vector(obj, "lb", n, "n", lower_side)?;
    let ub = read_vector(obj, "ub", n, "n", upper_side)?;
    let (lb, ub) = match (lb, ub) {
        (None, None) => (Vec::new(), Vec::new()),
        (lb, ub) => (
            lb.unwrap_or_else(|| std::vec![f64::NEG_INFINITY; n]),
            ub.unwrap_or_else(|| std::vec![f64::INFINITY; n]),
        ),
    };

    let problem = DenseProblem {
        n,
        p,
        q,
        a,
        b,
        c,
        l,
        u,
        lb,
        ub,
    };
    // The solvers' own checks, in the reader's words.
    let view = problem.as_problem();
    if let Err(e) = view.validate(true) {
        return Err(FieldError::new(e.field.name(), describe(&e, &view)));
    }
    Ok(problem)
}

fn read_n(obj: &Map<String, Value>) -> Result<usize, FieldError> {
    let bad = |what: String| Err(FieldError::new("n", what));
    match obj.get("n") {
        None | Some(Value::Null) => bad("n is missing".to_owned()),
        Some(Value::Number(num)) => {
            if let Some(n) = num.as_u64() {
                return usize::try_from(n).or_else(|_| bad(format!("n = {n} is too large")));
            }
            match num.as_f64() {
                Some(v) if v >= 0.0 && v.fract() == 0.0 && v < 1e15 => Ok(v as usize),
                _ => bad(format!("n = {num} is not a non-negative integer")),
            }
        }
        Some(other) => bad(format!("n is not a number ({})", kind(other))),
    }
}

/// An optional matrix: `None` when the key is absent (or `null`), else its row-major entries
/// and its number of rows. `rows` is the required number of rows, if there is one.
fn read_matrix(
    obj: &Map<String, Value>,
    key: &str,
    rows: Option<(usize, &str)>,
    n: usize,
) -> Result<Option<(Vec<f64>, usize)>, FieldError> {
    let value = match obj.get(key) {
        None | Some(Value::Null) => return Ok(None),
        Some(v) => v,
    };
    let err = |message: String| Err(FieldError::new(key, message));
    let Value::Array(row_values) = value else {
        return err(format!("{key} is not an array of rows ({})", kind(value)));
    };
    if let Some((expected, why)) = rows {
        if row_values.len() != expected {
            return err(format!(
                "{key} has {} rows, expected {expected} ({why})",
                row_values.len()
            ));
        }
    }
    let mut data = Vec::with_capacity(row_values.len().saturating_mul(n).min(1 << 20));
    for (i, row) in row_values.iter().enumerate() {
        let Value::Array(entries) = row else {
            return err(format!(
                "{key}[{i}] is not an array ({}); {key} is an array of rows",
                kind(row)
            ));
        };
        if entries.len() != n {
            return err(format!(
                "{key}[{i}] has {}, expected {n}",
                count(entries.len(), "entry", "entries")
            ));
        }
        for (j, entry) in entries.iter().enumerate() {
            data.push(finite(key, &format!("{key}[{i}][{j}]"), entry)?);
        }
    }
    Ok(Some((data, row_values.len())))
}

type EntryReader = fn(&str, &str, &Value) -> Result<f64, FieldError>;

/// An optional vector of `expected` entries, each read by `entry`.
fn read_vector(
    obj: &Map<String, Value>,
    key: &str,
    expected: usize,
    why: &str,
    entry: EntryReader,
) -> Result<Option<Vec<f64>>, FieldError> {
    let value = match obj.get(key) {
        None | Some(Value::Null) => return Ok(None),
        Some(v) => v,
    };
    let Value::Array(items) = value else {
        return Err(FieldError::new(
            key,
            format!("{key} is not an array ({})", kind(value)),
        ));
    };
    if items.len() != expected {
        return Err(FieldError::new(
            key,
            format!(
                "{key} has {}, expected {expected} ({why})",
                count(items.len(), "entry", "entries")
            ),
        ));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, v)| entry(key, &format!("{key}[{i}]"), v))
        .collect::<Result<Vec<f64>, FieldError>>()
        .map(Some)
}

enum Number {
    Value(f64),
    Null,
    Not(&'static str),
}

fn number(value: &Value) -> Number {
    match value {
        Value::Number(num) => match num.as_f64() {
            Some(v) => Number::Value(v),
            None => Number::Not("a number out of range"),
        },
        Value::Null => Number::Null,
        Value::String(s) => match s.as_str() {
            "NaN" | "nan" => Number::Value(f64::NAN),
            "Infinity" | "+Infinity" | "inf" | "+inf" => Number::Value(f64::INFINITY),
            "-Infinity" | "-inf" => Number::Value(f64::NEG_INFINITY),
            _ => Number::Not("a string"),
        },
        other => Number::Not(kind(other)),
    }
}

/// An entry that must be a finite number (`P`, `q`, `A`, `b`, `C`).
fn finite(key: &str, path: &str, value: &Value) -> Result<f64, FieldError> {
    let message = match number(value) {
        Number::Value(v) if v.is_finite() => return Ok(v),
        Number::Value(v) if v.is_nan() => format!("{path} is NaN; a finite number is needed"),
        Number::Value(_) => format!("{path} is infinite; a finite number is needed"),
        Number::Null => format!("{path} is not a number (null); a finite number is needed"),
        Number::Not(what) => format!("{path} is not a number ({what})"),
    };
    Err(FieldError::new(key, message))
}

/// A side of a row or bound: `null` or `|v| >= 1e20` is `inf` of the side's sign.
fn side(key: &str, path: &str, value: &Value, absent: f64) -> Result<f64, FieldError> {
    let message = match number(value) {
        Number::Null => return Ok(absent),
        Number::Value(v) if v.is_nan() => {
            format!("{path} is NaN (write null for an absent side)")
        }
        Number::Value(v) if v.abs() >= INFINITY_BOUND => return Ok(absent),
        Number::Value(v) => return Ok(v),
        Number::Not(what) => format!("{path} is not a number ({what})"),
    };
    Err(FieldError::new(key, message))
}

fn lower_side(key: &str, path: &str, value: &Value) -> Result<f64, FieldError> {
    side(key, path, value, f64::NEG_INFINITY)
}

fn upper_side(key: &str, path: &str, value: &Value) -> Result<f64, FieldError> {
    side(key, path, value, f64::INFINITY)
}

fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn count(k: usize, one: &str, many: &str) -> String {
    if k == 1 {
        format!("1 {one}")
    } else {
        format!("{k} {many}")
    }
}

/// Quotes the bare tokens `NaN`, `Infinity`, `-Infinity` outside strings, so that
/// serde_json can read what Python's `json` writes. `None` if there are none.
fn quote_non_finite_tokens(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len() + 16);
    let mut changed = false;
    let mut in_string = false;
    let mut i = 0;
    let is_word = |b: u8| b.is_ascii_alphanumeric() || b == b'_' || b == b'.';
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            out.push(b);
            if b == b'\\' && i + 1 < bytes.len() {
                out.push(bytes[i + 1]);
                i += 2;
                continue;
            }
            if b == b'"' {
                in_string = false;
            }
            i += 1;
            continue;
        }
        if b == b'"' {
            in_string = true;
            out.push(b);
            i += 1;
            continue;
        }
        let starts_word = i == 0 || !is_word(bytes[i - 1]);
        let mut replaced = false;
        if starts_word {
            for token in ["-Infinity", "Infinity", "NaN"] {
                let t = token.as_bytes();
                let end = i + t.len();
                if bytes[i..].starts_with(t) && (end == bytes.len() || !is_word(bytes[end])) {
                    out.push(b'"');
                    out.extend_from_slice(t);
                    out.push(b'"');
                    i = end;
                    replaced = true;
                    changed = true;
                    break;
                }
            }
        }
        if !replaced {
            out.push(b);
            i += 1;
        }
    }
    if changed {
        String::from_utf8(out).ok()
    } else {
        None
    }
}

// ---------------------------------------------------------------------------------------
// Solving and writing
// ---------------------------------------------------------------------------------------

/// The qp-json solution object, owned. `None` fields are left out of the JSON.
#[derive(Clone, Debug, PartialEq)]
pub struct SolutionRecord {
    /// The problem's name, copied.
    pub name: Option<String>,
    /// What the solve ended with.
    pub status: Status,
    /// The solution (optimal, inaccurate), the last iterate (max_iterations) or the
    /// direction of descent (unbounded).
    pub x: Option<Vec<f64>>,
    /// `1/2 x'Px + q'x` (optimal, inaccurate).
    pub objective: Option<f64>,
    /// Equality multipliers, or the certificate's (infeasible).
    pub y_eq: Option<Vec<f64>>,
    /// Inequality multipliers, or the certificate's (infeasible).
    pub y_ineq: Option<Vec<f64>>,
    /// Bound multipliers, or the certificate's (infeasible).
    pub y_bounds: Option<Vec<f64>>,
    /// Inequality rows with an active side, ascending.
    pub active_ineq: Option<Vec<usize>>,
    /// Variables with an active bound, ascending.
    pub active_bounds: Option<Vec<usize>>,
    /// Active-set changes.
    pub iterations: Option<usize>,
    /// For people: what happened, and what the arrays hold.
    pub message: String,
}

impl SolutionRecord {
    /// A record for a problem that could not be read (no solve ran).
    pub fn invalid_input(name: Option<&str>, message: impl Into<String>) -> Self {
        SolutionRecord {
            name: name.map(str::to_owned),
            status: Status::InvalidInput,
            x: None,
            objective: None,
            y_eq: None,
            y_ineq: None,
            y_bounds: None,
            active_ineq: None,
            active_bounds: None,
            iterations: None,
            message: message.into(),
        }
    }

    /// The record of a solve of `problem` that ended with `error` (`None`: optimal);
    /// `solution` is the solver's [`solution()`](crate::DynSolver::solution) after it (the
    /// same as the returned solution when it succeeded). Works with either front-end:
    ///
    /// ```
    /// use qp_dual::{json, FixedProblem, FixedSolver};
    /// let mut qp = FixedProblem::<1, 0, 0>::default();
    /// qp.p = [[1.0]];
    /// qp.q = [-1.0];
    /// let mut solver = FixedSolver::new();
    /// let error = solver.solve(&qp).err();
    /// let record = json::SolutionRecord::from_solve(Some("one"), &qp.as_problem(), error, &solver.solution());
    /// assert_eq!(record.to_json()["x"][0], 1.0);
    /// ```
    ///
    /// An `f32` solve's record holds its numbers widened to `f64`.
    pub fn from_solve<T: Real>(
        name: Option<&str>,
        problem: &Problem<T>,
        error: Option<SolveError>,
        solution: &Solution<T>,
    ) -> Self {
        let wide = |v: &[T]| -> Vec<f64> { v.iter().map(|x| x.to_f64()).collect() };
        let mut record = SolutionRecord::invalid_input(name, String::new());
        record.status = error.as_ref().map_or(Status::Optimal, SolveError::status);
        let multipliers = |r: &mut SolutionRecord| {
            r.y_eq = Some(wide(solution.y_eq));
            r.y_ineq = Some(wide(solution.y_ineq));
            r.y_bounds = Some(wide(solution.y_bounds));
        };
        let actives = |r: &mut SolutionRecord| {
            let (ineq, bounds) = active_indices(solution.active_set);
            r.active_ineq = Some(ineq);
            r.active_bounds = Some(bounds);
        };
        match error {
            None => {
                record.x = Some(wide(solution.x));
                record.objective = Some(solution.objective.to_f64());
                multipliers(&mut record);
                actives(&mut record);
                record.iterations = Some(solution.iterations);
                record.message = format!(
                    "optimal after {}, {} active at the optimum",
                    count(
                        solution.iterations,
                        "active-set change",
                        "active-set changes"
                    ),
                    count(solution.active_set.len(), "row", "rows")
                );
            }
            Some(e @ SolveError::Infeasible { .. }) => {
                multipliers(&mut record);
                record.iterations = Some(solution.iterations);
                record.message = format!(
                    "{e}; y_eq, y_ineq and y_bounds hold the certificate: A'y_eq + C'y_ineq \
                     + y_bounds = 0, while the sum of each multiplier times the side it \
                     stands for (upper where positive, lower where negative, b for y_eq) is \
                     negative"
                );
            }
            Some(e @ SolveError::Unbounded) => {
                record.x = Some(wide(solution.x));
                record.iterations = Some(solution.iterations);
                record.message = format!(
                    "{e}; x holds the certificate, a direction d (largest entry 1) with P d = \
                     0, q'd < 0, A d = 0, and C d, d within the sides' recession cones"
                );
            }
            Some(e @ (SolveError::MaxIterations { .. } | SolveError::MaxProximalSteps { .. })) => {
                record.x = Some(wide(solution.x));
                record.iterations = Some(solution.iterations);
                record.message = format!("{e}; x is the last iterate, not an optimum");
            }
            Some(SolveError::InvalidInput(e)) => {
                record.message = describe(&e, problem);
            }
            Some(e @ SolveError::Inaccurate { .. }) => {
                record.x = Some(wide(solution.x));
                record.objective = Some(solution.objective.to_f64());
                multipliers(&mut record);
                actives(&mut record);
                record.iterations = Some(solution.iterations);
                record.message = format!(
                    "{e}; x and the multipliers are the solver's answer, not verified optimal"
                );
            }
            Some(e) => {
                record.message = e.to_string();
            }
        }
        record
    }

    /// The solution object as JSON, keys in the order of docs/qp-json.md, non-finite numbers as
    /// `null`.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        if let Some(name) = &self.name {
            m.insert("name".into(), Value::String(name.clone()));
        }
        m.insert("status".into(), Value::String(self.status.as_str().into()));
        if let Some(x) = &self.x {
            m.insert("x".into(), numbers(x));
        }
        if let Some(obj) = self.objective {
            m.insert("objective".into(), num(obj));
        }
        for (key, y) in [
            ("y_eq", &self.y_eq),
            ("y_ineq", &self.y_ineq),
            ("y_bounds", &self.y_bounds),
        ] {
            if let Some(y) = y {
                m.insert(key.into(), numbers(y));
            }
        }
        for (key, idx) in [
            ("active_ineq", &self.active_ineq),
            ("active_bounds", &self.active_bounds),
        ] {
            if let Some(idx) = idx {
                m.insert(
                    key.into(),
                    Value::Array(idx.iter().map(|&i| Value::from(i)).collect()),
                );
            }
        }
        if let Some(it) = self.iterations {
            m.insert("iterations".into(), Value::from(it));
        }
        m.insert("message".into(), Value::String(self.message.clone()));
        Value::Object(m)
    }
}

/// Solves `problem` with a [`DynSolver`](crate::DynSolver) sized for it (cold, default
/// settings) and returns the record.
pub fn solve(problem: &DenseProblem, name: Option<&str>) -> SolutionRecord {
    let mut solver = problem.solver();
    let view = problem.as_problem();
    let error = solver.solve(&view).err();
    SolutionRecord::from_solve(name, &view, error, &solver.solution())
}

/// The record for one problem as read: `invalid_input` with the reader's message, or the
/// solve's record.
pub fn solve_json_problem(problem: &JsonProblem) -> SolutionRecord {
    match &problem.problem {
        Ok(p) => solve(p, problem.name.as_deref()),
        Err(e) => SolutionRecord::invalid_input(problem.name.as_deref(), e.message.clone()),
    }
}

/// [`SolutionRecord::from_solve`] as JSON.
pub fn solution_to_json(
    name: Option<&str>,
    problem: &Problem,
    error: Option<SolveError>,
    solution: &Solution,
) -> Value {
    SolutionRecord::from_solve(name, problem, error, solution).to_json()
}

/// A problem as a qp-json object: `name` (if given), `n`, `P`, `q`, then `A`/`b`, `C`/`l`/`u`
/// and `lb`/`ub` where the problem has them. Infinite sides (`|v| >= 1e20`) are `null`.
pub fn problem_to_json(problem: &Problem, name: Option<&str>) -> Value {
    let n = problem.n;
    let mut m = Map::new();
    if let Some(name) = name {
        m.insert("name".into(), Value::String(name.to_owned()));
    }
    m.insert("n".into(), Value::from(n));
    m.insert("P".into(), rows(problem.p, n, n));
    m.insert("q".into(), numbers(problem.q));
    if !problem.b.is_empty() || !problem.a.is_empty() {
        m.insert("A".into(), rows(problem.a, n, problem.b.len()));
        m.insert("b".into(), numbers(problem.b));
    }
    if !problem.l.is_empty() || !problem.u.is_empty() || !problem.c.is_empty() {
        m.insert("C".into(), rows(problem.c, n, problem.l.len()));
        m.insert("l".into(), sides(problem.l));
        m.insert("u".into(), sides(problem.u));
    }
    if !problem.lb.is_empty() || !problem.ub.is_empty() {
        m.insert("lb".into(), sides(problem.lb));
        m.insert("ub".into(), sides(problem.ub));
    }
    Value::Object(m)
}

/// [`problem_to_json`] with the solve's record under `"solution"` (for QP dumps; readers
/// ignore the key).
pub fn problem_with_solution_to_json(
    problem: &Problem,
    name: Option<&str>,
    error: Option<SolveError>,
    solution: &Solution,
) -> Value {
    let mut value = problem_to_json(problem, name);
    if let Value::Object(m) = &mut value {
        m.insert(
            "solution".into(),
            solution_to_json(name, problem, error, solution),
        );
    }
    value
}

/// An [`InputError`] in the reader's words: matrix entries as `P[i][j]`, with the values
/// at fault where there are some.
pub fn describe<T: Real>(e: &InputError, problem: &Problem<T>) -> String {
    let name = e.field.name();
    let n = problem.n;
    let (i, j) = e.matrix_entry(n);
    let k = e.index;
    match e.kind {
        InputErrorKind::NotFinite if e.field.is_matrix() => {
            format!("{name}[{i}][{j}] is NaN or infinite; a finite number is needed")
        }
        InputErrorKind::NotSymmetric => {
            let (lower, upper) = (problem.p[i * n + j].to_f64(), problem.p[j * n + i].to_f64());
            format!(
                "P is not symmetric: P[{i}][{j}] = {lower} but P[{j}][{i}] = {upper} (mirror \
                 entries must agree to {:e} of max |P_ij|)",
                crate::SYMMETRY_TOLERANCE
            )
        }
        InputErrorKind::LowerAboveUpper => {
            let (lo, hi, hi_name) = match e.field {
                Field::Lb => (problem.lb[k].to_f64(), problem.ub[k].to_f64(), "ub"),
                _ => (problem.l[k].to_f64(), problem.u[k].to_f64(), "u"),
            };
            format!(
                "{name}[{k}] = {lo} > {hi_name}[{k}] = {hi}: the lower side is above the upper \
                 side"
            )
        }
        InputErrorKind::WrongLength { expected, got } if e.field.is_matrix() => {
            format!("{name} has {got} entries in all (row-major), expected {expected}")
        }
        _ => e.to_string(),
    }
}

fn active_indices(active: &[Constraint]) -> (Vec<usize>, Vec<usize>) {
    let mut ineq = Vec::new();
    let mut bounds = Vec::new();
    for c in active {
        match *c {
            Constraint::Equality(_) => {}
            Constraint::IneqLower(i) | Constraint::IneqUpper(i) => ineq.push(i),
            Constraint::BoundLower(j) | Constraint::BoundUpper(j) => bounds.push(j),
        }
    }
    ineq.sort_unstable();
    ineq.dedup();
    bounds.sort_unstable();
    bounds.dedup();
    (ineq, bounds)
}

fn num(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

fn numbers(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

fn sides(v: &[f64]) -> Value {
    Value::Array(
        v.iter()
            .map(|&x| {
                if x.abs() >= INFINITY_BOUND {
                    Value::Null
                } else {
                    num(x)
                }
            })
            .collect(),
    )
}

/// `nrows` rows of `n` entries (a matrix with `n = 0` still has its rows).
fn rows(m: &[f64], n: usize, nrows: usize) -> Value {
    Value::Array(
        (0..nrows)
            .map(|i| numbers(m.get(i * n..(i + 1) * n).unwrap_or(&[])))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_only_bare_tokens() {
        let t = r#"{"a": [NaN, -Infinity, Infinity], "NaN": "x NaN"}"#;
        let q = quote_non_finite_tokens(t).unwrap();
        assert_eq!(
            q,
            r#"{"a": ["NaN", "-Infinity", "Infinity"], "NaN": "x NaN"}"#
        );
        assert!(quote_non_finite_tokens(r#"{"a": "NaN"}"#).is_none());
    }
}
