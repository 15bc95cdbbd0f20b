//! `qp_dual._core`: the Python bindings. The Python package (`qp_dual/__init__.py`) converts
//! its arguments to contiguous float64 arrays and calls these; every check of shapes and
//! values is made here or by qp-dual, so the messages are the Rust ones.
//!
//! - [`solve`]: one dense QP, `min 1/2 x'Px + q'x` s.t. `G x <= h`, `A x = b`,
//!   `lb <= x <= ub` (qpsolvers' form), on qp-dual's `DynSolver`.
//! - [`PyRobot`], [`PyController`], [`PyReferences`]: the balance crate's robot (model,
//!   task, initial posture) and controller of one row of Table 3, stepped from Python.

use balance::experiment::Row;
use balance::reference::ComShift;
use balance::robot::{PostureSource, RobotError, RobotSpec, UrdfSource};
use balance::{compute_all, crba, BalanceController, ControlError, ControllerConfig, Data};
use balance::{Formulation, References, Robot};
use nalgebra::{DVector, Vector3};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use qp_dual::{DynSolver, Problem, Settings, SolveError};

/// A frame's world placement for Python: the rotation matrix and the position.
type Placement<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

pyo3::create_exception!(
    _core,
    ControllerError,
    PyRuntimeError,
    "A balance controller could not compute a step (a QP without solution, a singular leg)."
);

fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

// ---------------------------------------------------------------------------------------
// solve
// ---------------------------------------------------------------------------------------

/// The answer of [`solve`], in qpsolvers' names: `x`; `y` the multipliers of `A x = b`, `z`
/// those of `G x <= h` (`>= 0`), `z_box` those of the bounds (`< 0` at a lower bound, `> 0`
/// at an upper one), so that `P x + q + G'z + A'y + z_box = 0`.
#[pyclass(name = "Solution", module = "qp_dual", frozen, get_all)]
struct PySolution {
    /// qp-dual's status: "optimal", "infeasible", "unbounded", "max_iterations",
    /// "not_convex", "inaccurate".
    status: String,
    /// Whether the status is "optimal" (then `x` and the multipliers are set).
    found: bool,
    /// The solution (`None` unless optimal).
    x: Option<Py<PyArray1<f64>>>,
    /// Multipliers of `A x = b`.
    y: Option<Py<PyArray1<f64>>>,
    /// Multipliers of `G x <= h`.
    z: Option<Py<PyArray1<f64>>>,
    /// Multipliers of `lb <= x <= ub`.
    z_box: Option<Py<PyArray1<f64>>>,
    /// The objective value `1/2 x'Px + q'x` (NaN unless optimal).
    obj: f64,
    /// Active-set changes (qp-dual's iteration count).
    iterations: usize,
    /// Steps of the proximal outer loop (semidefinite `P`), 0 otherwise.
    proximal_steps: usize,
    /// Why no solution was found ("" when optimal): qp-dual's error message.
    message: String,
}

#[pymethods]
impl PySolution {
    fn __repr__(&self) -> String {
        if self.found {
            format!(
                "Solution(status='optimal', obj={:e}, iterations={})",
                self.obj, self.iterations
            )
        } else {
            format!(
                "Solution(status={:?}, message={:?})",
                self.status, self.message
            )
        }
    }
}

fn shape2(a: &PyReadonlyArray2<'_, f64>) -> (usize, usize) {
    let s = a.shape();
    (s[0], s[1])
}

fn slice1<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| value_error(format!("{name} is not a contiguous array")))
}

fn slice2<'a>(name: &str, a: &'a PyReadonlyArray2<'_, f64>) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| value_error(format!("{name} is not a C-contiguous array")))
}

/// A matrix with `n` columns and its right-hand side: `(rows, matrix, rhs)`.
fn rows<'a>(
    names: (&str, &str),
    n: usize,
    m: &'a Option<PyReadonlyArray2<'_, f64>>,
    r: &'a Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<(usize, &'a [f64], &'a [f64])> {
    match (m, r) {
        (None, None) => Ok((0, &[], &[])),
        (Some(_), None) => Err(value_error(format!(
            "{} is given without {}",
            names.0, names.1
        ))),
        (None, Some(_)) => Err(value_error(format!(
            "{} is given without {}",
            names.1, names.0
        ))),
        (Some(m), Some(r)) => {
            let (k, c) = shape2(m);
            if c != n {
                return Err(value_error(format!(
                    "{} has shape ({k}, {c}); it needs n = {n} columns (the length of q)",
                    names.0
                )));
            }
            if r.len() != k {
                return Err(value_error(format!(
                    "{} has length {}; it needs one entry per row of {} ({k})",
                    names.1,
                    r.len(),
                    names.0
                )));
            }
            Ok((k, slice2(names.0, m)?, slice1(names.1, r)?))
        }
    }
}

fn settings_from(dict: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut s = Settings::default();
    let Some(dict) = dict else { return Ok(s) };
    for (key, value) in dict.iter() {
        let key: String = key.extract()?;
        let bad = |what: &str| value_error(format!("setting {key:?} must be {what}"));
        match key.as_str() {
            "eps_abs" => s.eps_abs = value.extract().map_err(|_| bad("a number"))?,
            "eps_rel" => s.eps_rel = value.extract().map_err(|_| bad("a number"))?,
            "dependency_tolerance" => {
                s.dependency_tolerance = value.extract().map_err(|_| bad("a number"))?
            }
            "pivot_tolerance" => {
                s.pivot_tolerance = value.extract().map_err(|_| bad("a number"))?
            }
            "proximal" => s.proximal = value.extract().map_err(|_| bad("a number"))?,
            "max_proximal_steps" => {
                s.max_proximal_steps = value.extract().map_err(|_| bad("a count"))?
            }
            "max_iterations" => {
                s.max_iterations = value.extract().map_err(|_| bad("a count or None"))?
            }
            "verify" => s.verify = value.extract().map_err(|_| bad("a bool"))?,
            "normal_equations" => {
                s.normal_equations = value.extract().map_err(|_| bad("a bool"))?
            }
            // qpsolvers passes it to every solver; qp-dual prints nothing either way.
            "verbose" => {}
            _ => {
                return Err(value_error(format!(
                    "unknown setting {key:?}; qp-dual's settings are eps_abs, eps_rel, \
                     max_iterations, verify, dependency_tolerance, pivot_tolerance, proximal, \
                     max_proximal_steps, normal_equations (and verbose, ignored)"
                )))
            }
        }
    }
    for (name, v) in [
        ("eps_abs", s.eps_abs),
        ("eps_rel", s.eps_rel),
        ("dependency_tolerance", s.dependency_tolerance),
        ("pivot_tolerance", s.pivot_tolerance),
        ("proximal", s.proximal),
    ] {
        if !(v >= 0.0 && v.is_finite()) {
            return Err(value_error(format!(
                "setting {name:?} must be a finite number >= 0, not {v}"
            )));
        }
    }
    Ok(s)
}

/// Solves `min 1/2 x'Px + q'x` s.t. `G x <= h`, `A x = b`, `lb <= x <= ub` with qp-dual (the
/// arrays contiguous float64, as the Python wrapper passes them). Raises `ValueError` for bad
/// input (shapes, non-finite entries, unknown settings) with the message of the check that
/// failed; any other outcome is a `Solution` with its status.
#[pyfunction]
#[pyo3(signature = (p, q, g=None, h=None, a=None, b=None, lb=None, ub=None, settings=None))]
// `..Problem::EMPTY`: qp-dual's Problem may gain fields.
#[allow(clippy::too_many_arguments, clippy::needless_update)]
fn solve<'py>(
    py: Python<'py>,
    p: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    g: Option<PyReadonlyArray2<'py, f64>>,
    h: Option<PyReadonlyArray1<'py, f64>>,
    a: Option<PyReadonlyArray2<'py, f64>>,
    b: Option<PyReadonlyArray1<'py, f64>>,
    lb: Option<PyReadonlyArray1<'py, f64>>,
    ub: Option<PyReadonlyArray1<'py, f64>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<PySolution> {
    let n = q.len();
    if n == 0 {
        return Err(value_error(
            "q is empty: the problem needs at least one variable",
        ));
    }
    let (pr, pc) = shape2(&p);
    if (pr, pc) != (n, n) {
        return Err(value_error(format!(
            "P has shape ({pr}, {pc}); it must be n x n with n = {n} (the length of q)"
        )));
    }
    let (mi, gs, hs) = rows(("G", "h"), n, &g, &h)?;
    let (me, as_, bs) = rows(("A", "b"), n, &a, &b)?;
    let bound =
        |name: &str, v: &Option<PyReadonlyArray1<'py, f64>>| -> PyResult<Option<Vec<f64>>> {
            match v {
                None => Ok(None),
                Some(v) if v.len() != n => Err(value_error(format!(
                    "{name} has length {}; it needs n = {n} entries (the length of q)",
                    v.len()
                ))),
                Some(v) => Ok(Some(slice1(name, v)?.to_vec())),
            }
        };
    let (lb, ub) = (bound("lb", &lb)?, bound("ub", &ub)?);
    let bounds = lb.is_some() || ub.is_some();
    let lbv = lb.unwrap_or_else(|| vec![f64::NEG_INFINITY; if bounds { n } else { 0 }]);
    let ubv = ub.unwrap_or_else(|| vec![f64::INFINITY; if bounds { n } else { 0 }]);
    let l = vec![f64::NEG_INFINITY; mi];
    let mut solver = DynSolver::new(n, me, mi);
    solver.settings = settings_from(settings)?;
    let problem = Problem {
        n,
        p: slice2("P", &p)?,
        q: slice1("q", &q)?,
        a: as_,
        b: bs,
        c: gs,
        l: &l,
        u: hs,
        lb: &lbv,
        ub: &ubv,
        ..Problem::EMPTY
    };
    let array = |v: &[f64]| Some(PyArray1::from_slice(py, v).unbind());
    match solver.solve(&problem) {
        Ok(sol) => Ok(PySolution {
            status: sol.status.as_str().to_string(),
            found: true,
            x: array(sol.x),
            y: array(sol.y_eq),
            z: array(sol.y_ineq),
            z_box: array(if bounds { sol.y_bounds } else { &[] }),
            obj: sol.objective,
            iterations: sol.iterations,
            proximal_steps: sol.proximal_steps,
            message: String::new(),
        }),
        Err(SolveError::InvalidInput(e)) => Err(value_error(e.to_string())),
        Err(e) => {
            let last = solver.solution();
            Ok(PySolution {
                status: e.status().as_str().to_string(),
                found: false,
                x: None,
                y: None,
                z: None,
                z_box: None,
                obj: f64::NAN,
                iterations: last.iterations,
                proximal_steps: last.proximal_steps,
                message: e.to_string(),
            })
        }
    }
}

// ---------------------------------------------------------------------------------------
// balance
// ---------------------------------------------------------------------------------------

fn robot_error(e: RobotError) -> PyErr {
    match e {
        RobotError::Io { .. } => PyOSError::new_err(e.to_string()),
        e => value_error(e.to_string()),
    }
}

fn control_error(e: ControlError) -> PyErr {
    match e {
        ControlError::InputLength { .. } | ControlError::NotFinite { .. } => {
            value_error(e.to_string())
        }
        ControlError::NoLegStructure | ControlError::Task(_) => value_error(e.to_string()),
        e => ControllerError::new_err(e.to_string()),
    }
}

fn vector(name: &str, v: &PyReadonlyArray1<'_, f64>, len: usize) -> PyResult<DVector<f64>> {
    let s = slice1(name, v)?;
    if s.len() != len {
        return Err(value_error(format!(
            "{name} has length {}, the model needs {len}",
            s.len()
        )));
    }
    Ok(DVector::from_column_slice(s))
}

fn vec3(name: &str, v: &PyReadonlyArray1<'_, f64>) -> PyResult<Vector3<f64>> {
    let s = slice1(name, v)?;
    if s.len() != 3 {
        return Err(value_error(format!(
            "{name} needs 3 entries, not {}",
            s.len()
        )));
    }
    Ok(Vector3::new(s[0], s[1], s[2]))
}

fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect();
    PyArray2::from_vec2(py, &rows).expect("rows of equal length")
}

/// A robot: its model (URDF), its task (feet, hands, sole) and its initial posture.
///
/// `Robot.humanoid()` is the paper's 20-joint robot; `Robot.from_file(path)` reads a robot
/// file (TOML, as `balance table3 --robot`); `Robot.from_urdf(...)` takes the settings
/// directly. Coordinates are Pinocchio's (docs/balance.md): `q = (p_B, quat_B [x, y, z, w],
/// joints)`, `qd = (v_B, omega_B, joint rates)` with the base twist in the base frame.
#[pyclass(name = "Robot", module = "qp_dual", frozen)]
struct PyRobot {
    robot: Robot,
    spec: RobotSpec,
    urdf: String,
}

impl PyRobot {
    fn load(spec: RobotSpec) -> PyResult<PyRobot> {
        let robot = spec.load().map_err(robot_error)?;
        let urdf = match &spec.urdf {
            UrdfSource::Humanoid => balance::model::HUMANOID_URDF.to_string(),
            UrdfSource::File(p) => std::fs::read_to_string(p).map_err(|e| {
                PyOSError::new_err(format!("cannot read URDF {}: {e}", p.display()))
            })?,
        };
        Ok(PyRobot { robot, spec, urdf })
    }
}

#[pymethods]
impl PyRobot {
    /// The paper's robot (20 joints, 6 kg), crouched.
    #[staticmethod]
    fn humanoid() -> PyResult<PyRobot> {
        PyRobot::load(RobotSpec::humanoid())
    }

    /// A robot file (TOML: urdf, feet, hands, sole, optional posture and crouch).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<PyRobot> {
        PyRobot::load(RobotSpec::from_toml_file(&path).map_err(robot_error)?)
    }

    /// Any URDF: the sole frames and hand points (right, left), the sole's length and width
    /// (m), an optional posture (a state JSON file; default: the crouch) and the CoM shift.
    #[staticmethod]
    #[pyo3(signature = (urdf, feet, hands, sole, posture=None, shift_mm=35.0))]
    fn from_urdf(
        urdf: std::path::PathBuf,
        feet: (String, String),
        hands: (String, String),
        sole: (f64, f64),
        posture: Option<std::path::PathBuf>,
        shift_mm: f64,
    ) -> PyResult<PyRobot> {
        PyRobot::load(RobotSpec {
            urdf: UrdfSource::File(urdf),
            feet: [feet.0, feet.1],
            hands: [hands.0, hands.1],
            sole: [sole.0, sole.1],
            posture: match posture {
                Some(p) => PostureSource::File(p),
                None => PostureSource::Crouch(Default::default()),
            },
            shift_mm,
        })
    }

    /// Number of configuration coordinates (7 + joints).
    #[getter]
    fn nq(&self) -> usize {
        self.robot.model.nq()
    }
    /// Number of velocity coordinates (6 + joints).
    #[getter]
    fn nv(&self) -> usize {
        self.robot.model.nv()
    }
    /// The joint names, in the coordinates' order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.robot.model.joint_names().to_vec()
    }
    /// Total mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.robot.model.total_mass()
    }
    /// The initial posture `q0` (soles flat on z = 0).
    #[getter]
    fn posture<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.robot.posture.as_slice())
    }
    /// The sole frames (right, left).
    #[getter]
    fn feet(&self) -> (String, String) {
        let (m, t) = (&self.robot.model, &self.robot.task);
        (t.foot_name(m, 0).to_string(), t.foot_name(m, 1).to_string())
    }
    /// The hand frames (right, left).
    #[getter]
    fn hands(&self) -> (String, String) {
        let (m, t) = (&self.robot.model, &self.robot.task);
        (t.hand_name(m, 0).to_string(), t.hand_name(m, 1).to_string())
    }
    /// The sole rectangle's length and width (m), centred on the sole frame.
    #[getter]
    fn sole(&self) -> (f64, f64) {
        let s = &self.robot.task.sole;
        (2.0 * s.half_length, 2.0 * s.half_width)
    }
    /// The joints' torque limits from the URDF's `effort` (N m; inf where none).
    #[getter]
    fn effort<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let m = &self.robot.model;
        let e: Vec<f64> = (0..m.n_joints())
            .map(|j| {
                m.bodies()[m.joint_body(j)]
                    .effort()
                    .unwrap_or(f64::INFINITY)
            })
            .collect();
        PyArray1::from_vec(py, e)
    }
    /// The CoM shift of the experiment (m, along y).
    #[getter]
    fn shift(&self) -> f64 {
        self.robot.shift
    }
    /// The URDF's text.
    #[getter]
    fn urdf(&self) -> &str {
        &self.urdf
    }
    /// The robot file's settings, for display.
    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, {} joints, {:.2} kg, feet {:?}, hands {:?})",
            self.robot.model.name(),
            self.robot.model.n_joints(),
            self.robot.model.total_mass(),
            self.spec.feet,
            self.spec.hands
        )
    }

    /// The dynamics at `(q, qd)`: a dict with `M` (nv x nv), `bias` (the velocity term
    /// `b`), `gravity` (`g`), `com` and `com_velocity`, so that
    /// `M qdd + b + g = S^T tau + sum_k J_k^T F_k`.
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.robot.model;
        let q = vector("q", &q, m.nq())?;
        let qd = vector("qd", &qd, m.nv())?;
        if !q.iter().chain(qd.iter()).all(|v| v.is_finite()) {
            return Err(value_error("q or qd has a non-finite entry"));
        }
        let mut data = Data::new(m);
        compute_all(m, &mut data, &q, &qd);
        let (bias, gravity, com, com_velocity) = (
            data.bias().clone(),
            data.gravity().clone(),
            data.com(),
            data.com_velocity(),
        );
        let mass = crba(m, &mut data, &q).clone();
        let d = PyDict::new(py);
        d.set_item("M", matrix(py, &mass))?;
        d.set_item("bias", PyArray1::from_slice(py, bias.as_slice()))?;
        d.set_item("gravity", PyArray1::from_slice(py, gravity.as_slice()))?;
        d.set_item("com", PyArray1::from_slice(py, com.as_slice()))?;
        d.set_item(
            "com_velocity",
            PyArray1::from_slice(py, com_velocity.as_slice()),
        )?;
        Ok(d)
    }
}

/// What a control loop asks for (from `Controller.hold(q)`): the CoM reference (settable)
/// and the held soles, hands, base orientation and posture.
#[pyclass(name = "References", module = "qp_dual")]
#[derive(Clone)]
struct PyReferences {
    references: References,
}

#[pymethods]
impl PyReferences {
    /// CoM position reference (world, m).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.references.com.as_slice())
    }
    #[setter]
    fn set_com(&mut self, v: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.references.com = vec3("com", &v)?;
        Ok(())
    }
    /// CoM velocity reference (m/s).
    #[getter]
    fn com_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.references.com_velocity.as_slice())
    }
    #[setter]
    fn set_com_velocity(&mut self, v: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.references.com_velocity = vec3("com_velocity", &v)?;
        Ok(())
    }
    /// CoM acceleration reference (m/s^2).
    #[getter]
    fn com_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.references.com_acceleration.as_slice())
    }
    #[setter]
    fn set_com_acceleration(&mut self, v: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.references.com_acceleration = vec3("com_acceleration", &v)?;
        Ok(())
    }
    /// The sole placements held (right, left): each `(R, p)` in world.
    #[getter]
    fn feet<'py>(&self, py: Python<'py>) -> Vec<Placement<'py>> {
        self.references
            .feet
            .iter()
            .map(|f| {
                let r = nalgebra::DMatrix::from_column_slice(3, 3, f.rotation.as_slice());
                (
                    matrix(py, &r),
                    PyArray1::from_slice(py, f.translation.as_slice()),
                )
            })
            .collect()
    }
    /// Sets the CoM reference to the experiment's shift at time `t` from `c0`: a quintic over
    /// `duration` seconds by `shift` (m, world axes), then held.
    #[pyo3(signature = (c0, t, shift, duration=2.0))]
    fn set_com_shift(
        &mut self,
        c0: PyReadonlyArray1<'_, f64>,
        t: f64,
        shift: PyReadonlyArray1<'_, f64>,
        duration: f64,
    ) -> PyResult<()> {
        if !(duration > 0.0 && t.is_finite()) {
            return Err(value_error("duration must be > 0 and t finite"));
        }
        let motion = ComShift {
            shift: vec3("shift", &shift)?,
            duration,
        };
        let (c, cd, cdd) = motion.at(&vec3("c0", &c0)?, t);
        self.references.com = c;
        self.references.com_velocity = cd;
        self.references.com_acceleration = cdd;
        Ok(())
    }
}

fn parse_row(row: usize) -> PyResult<Row> {
    Row::from_number(row).ok_or_else(|| {
        value_error(format!(
            "row {row} does not exist: rows 1-5 are the paper's, 6 and 7 the torque rows"
        ))
    })
}

/// A balance controller of one row of Table 3 for a robot: 1 FO pinv + MO pinv, 2 FO QP +
/// MO pinv, 3 FO pinv + MO QP, 4 FO QP + MO QP, 5 one QP over (F, qdd), 6 FO QP + JSID QP,
/// 7 one QP over (F, qdd, tau). `weights` is "default" or "paper"; `formulation`
/// "structured" (default where the robot allows it) or "paper"; `mu` the friction
/// coefficient of the wrench rows.
#[pyclass(name = "Controller", module = "qp_dual")]
struct PyController {
    controller: BalanceController,
    q: DVector<f64>,
    qd: DVector<f64>,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (robot, row, weights="default", formulation=None, mu=None))]
    fn new(
        robot: &PyRobot,
        row: usize,
        weights: &str,
        formulation: Option<&str>,
        mu: Option<f64>,
    ) -> PyResult<PyController> {
        let (model, task) = (&robot.robot.model, &robot.robot.task);
        let mut config = ControllerConfig::default_for(model, task, parse_row(row)?);
        match weights {
            "default" => {}
            "paper" => {
                config.weights = balance::controllers::Weights::paper_for_mass(model.total_mass())
            }
            other => {
                return Err(value_error(format!(
                    "weights is 'default' or 'paper', not {other:?}"
                )))
            }
        }
        match formulation {
            None => {}
            Some("paper") => config.formulation = Formulation::Paper,
            Some("structured") => config.formulation = Formulation::Structured,
            Some(other) => {
                return Err(value_error(format!(
                    "formulation is 'structured' or 'paper', not {other:?}"
                )))
            }
        }
        if let Some(mu) = mu {
            if !(mu > 0.0 && mu.is_finite()) {
                return Err(value_error(format!("mu must be a number > 0, not {mu}")));
            }
            config.contact.mu = mu;
        }
        let controller = BalanceController::new(model, task, config).map_err(control_error)?;
        Ok(PyController {
            controller,
            q: DVector::zeros(model.nq()),
            qd: DVector::zeros(model.nv()),
        })
    }

    /// The references that hold the robot where it is at `q` (at rest).
    fn hold(&mut self, q: PyReadonlyArray1<'_, f64>) -> PyResult<PyReferences> {
        let q = vector("q", &q, self.controller.model().nq())?;
        let references = self.controller.hold(&q).map_err(control_error)?;
        Ok(PyReferences { references })
    }

    /// One control step at the measured `(q, qd)`: returns `(qdd, wrench, tau)`: the
    /// accelerations (nv), the sole wrenches `[F_R; F_L]` (12; each in its sole frame about
    /// the sole centre, `[force; moment]`, the ground's action on the foot) and the joint
    /// torques (rows 6-7: the QP's; rows 1-5: those that `qdd` and the wrenches imply).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
        references: &PyReferences,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let (nq, nv) = (self.controller.model().nq(), self.controller.model().nv());
        self.q.copy_from_slice(vector("q", &q, nq)?.as_slice());
        self.qd.copy_from_slice(vector("qd", &qd, nv)?.as_slice());
        self.controller
            .step(&self.q, &self.qd, &references.references)
            .map_err(control_error)?;
        self.controller.evaluate_dynamics();
        let c = &self.controller;
        Ok((
            PyArray1::from_slice(py, c.qdd().as_slice()),
            PyArray1::from_slice(py, c.wrench().as_slice()),
            PyArray1::from_slice(py, c.torques().as_slice()),
        ))
    }

    /// The row number.
    #[getter]
    fn row(&self) -> usize {
        self.controller.config().row.number()
    }
    /// Whether the row outputs torques (rows 6 and 7).
    #[getter]
    fn torque_controlled(&self) -> bool {
        self.controller.config().row.torque_controlled()
    }
    /// The measured CoM of the last step (world).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.controller.inputs().com.as_slice())
    }
    /// `|M qdd + b + g - S^T tau - J^T F|_inf` of the last step.
    #[getter]
    fn dynamics_residual(&self) -> f64 {
        self.controller.dynamics_residual().amax()
    }
    /// Largest excess of a torque of the last step over its limit (N m).
    #[getter]
    fn torque_limit_violation(&self) -> f64 {
        self.controller.torque_limit_violation()
    }
    /// The sole frames' world placements of the last step (right, left): `(R, p)`.
    #[getter]
    fn feet<'py>(&self, py: Python<'py>) -> Vec<Placement<'py>> {
        self.controller
            .inputs()
            .feet
            .iter()
            .map(|f| {
                let r = nalgebra::DMatrix::from_column_slice(3, 3, f.rotation.as_slice());
                (
                    matrix(py, &r),
                    PyArray1::from_slice(py, f.translation.as_slice()),
                )
            })
            .collect()
    }
}

/// The native part of the `qp_dual` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_class::<PySolution>()?;
    m.add_class::<PyRobot>()?;
    m.add_class::<PyReferences>()?;
    m.add_class::<PyController>()?;
    m.add("ControllerError", m.py().get_type::<ControllerError>())?;
    Ok(())
}
