//! The CoM-shift experiment, short: every row once over the whole motion with the default
//! weights (no repeated timing runs), on the paper's robot and on TALOS, checking that each
//! controller balances the robot, that every QP answer satisfies KKT (checked here,
//! independently of qp-dual's own verification), and for the torque rows that the equation
//! of motion and the torque limits hold.

use balance::controllers::QpStage;
use balance::experiment::{run_row_with, Config, Row, RowResult, Simulation, StepRecord};
use balance::{Formulation, Robot, RobotSpec};
use qp_dual::Problem;

/// The answer of a QP stage.
struct Answer<'a> {
    x: &'a [f64],
    y_eq: &'a [f64],
    y_ineq: &'a [f64],
    y_bounds: &'a [f64],
}

/// `|x|_inf` tolerance scaled by the size of the terms.
fn close(residual: f64, scale: f64, rel: f64) -> bool {
    residual.abs() <= rel * scale.max(1.0)
}

/// An independent KKT check of a QP answer (qp-json.md's sign convention):
/// stationarity `P x + q + A'y_eq + C'y_ineq + y_bounds = 0`, primal feasibility, the signs of
/// the multipliers and complementarity. Returns a description of the first failure.
fn kkt(pb: &Problem, s: &Answer) -> Result<(), String> {
    let n = pb.n;
    let me = pb.b.len();
    let mi = pb.l.len();
    let x = s.x;
    let rel = 1e-7;
    // Stationarity.
    for i in 0..n {
        let mut r = pb.q[i];
        let mut scale = pb.q[i].abs();
        for j in 0..n {
            let t = pb.p[i * n + j] * x[j];
            r += t;
            scale += t.abs();
        }
        for k in 0..me {
            let t = pb.a[k * n + i] * s.y_eq[k];
            r += t;
            scale += t.abs();
        }
        for k in 0..mi {
            let t = pb.c[k * n + i] * s.y_ineq[k];
            r += t;
            scale += t.abs();
        }
        if !pb.lb.is_empty() {
            r += s.y_bounds[i];
            scale += s.y_bounds[i].abs();
        }
        if !close(r, scale, rel) {
            return Err(format!("stationarity row {i}: {r:e} (scale {scale:e})"));
        }
    }
    let row = |m: &[f64], k: usize| -> (f64, f64) {
        let mut v = 0.0;
        let mut sc = 0.0;
        for j in 0..n {
            v += m[k * n + j] * x[j];
            sc += (m[k * n + j] * x[j]).abs();
        }
        (v, sc)
    };
    // Equalities.
    for k in 0..me {
        let (v, sc) = row(pb.a, k);
        if !close(v - pb.b[k], sc + pb.b[k].abs(), rel) {
            return Err(format!("equality {k}: A x - b = {:e}", v - pb.b[k]));
        }
    }
    // Inequalities, signs, complementarity.
    let side = |v: f64, sc: f64, lo: f64, hi: f64, y: f64, what: &str| -> Result<(), String> {
        let tol = rel * (sc + lo.abs().min(1e6) + hi.abs().min(1e6)).max(1.0);
        if v < lo - tol || v > hi + tol {
            return Err(format!("{what}: {v} outside [{lo}, {hi}]"));
        }
        let ytol = 1e-9 * (1.0 + y.abs());
        if y > ytol && (v - hi).abs() > tol {
            return Err(format!(
                "{what}: y = {y} > 0 but the upper side is inactive"
            ));
        }
        if y < -ytol && (v - lo).abs() > tol {
            return Err(format!(
                "{what}: y = {y} < 0 but the lower side is inactive"
            ));
        }
        Ok(())
    };
    for k in 0..mi {
        let (v, sc) = row(pb.c, k);
        side(
            v,
            sc,
            pb.l[k],
            pb.u[k],
            s.y_ineq[k],
            &format!("inequality {k}"),
        )?;
    }
    if !pb.lb.is_empty() {
        for j in 0..n {
            side(
                x[j],
                0.0,
                pb.lb[j],
                pb.ub[j],
                s.y_bounds[j],
                &format!("bound {j}"),
            )?;
        }
    }
    Ok(())
}

fn check_qp(t: f64, c: &QpStage) {
    let answer = Answer {
        x: c.x(),
        y_eq: c.y_eq(),
        y_ineq: c.y_ineq(),
        y_bounds: c.y_bounds(),
    };
    if let Err(e) = kkt(&c.problem(), &answer) {
        panic!("{} at t = {t:.2}: KKT fails: {e}", c.name());
    }
}

fn talos() -> Robot {
    RobotSpec::from_toml_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/talos/talos.toml"
    ))
    .unwrap()
    .load()
    .unwrap()
}

/// The experiment's configuration; in a debug build (the test profile) TALOS's run is
/// shortened (the shift over 1 s, held to 1.5 s) to keep the suite fast.
fn config(robot: &Robot, short: bool) -> Config {
    let mut config = Config::default_for(&robot.model, &robot.task);
    config.motion.shift.y = robot.shift;
    if short && cfg!(debug_assertions) {
        config.motion.duration = 1.0;
        config.duration = 1.5;
    }
    config
}

fn run(robot: &Robot, config: &Config, row: Row) -> RowResult {
    let (model, task) = (&robot.model, &robot.task);
    let mut checked = 0usize;
    let result = run_row_with(
        model,
        task,
        &robot.posture,
        config,
        row,
        1,
        &mut |sim: &Simulation, rec: &StepRecord| {
            for qp in sim.controller.qps() {
                check_qp(rec.t, qp);
            }
            checked += 1;
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(checked, config.steps());
    let weight = model.total_mass() * 9.81;
    let m = &result.metrics;
    let n = row.number();
    assert!(
        m.com_error_final_m < 1e-3,
        "row {n}: CoM ends {} m off",
        m.com_error_final_m
    );
    assert!(
        m.foot_drift_max_m < 1e-4,
        "row {n}: feet drift {} m",
        m.foot_drift_max_m
    );
    assert!(
        m.foot_rotation_drift_max_rad < 1e-3,
        "row {n}: feet rotate {} rad",
        m.foot_rotation_drift_max_rad
    );
    if n <= 4 || n == 6 {
        assert!(
            m.wrench_residual_max < 1e-6 * weight,
            "row {n}: wrench residual {}",
            m.wrench_residual_max
        );
    }
    if matches!(n, 1 | 2 | 5 | 6 | 7) {
        assert!(
            m.momentum_residual_max < 1e-6 * weight,
            "row {n}: momentum residual {}",
            m.momentum_residual_max
        );
        // The joint rows hold by definition in rows 1-5 and as QP rows in 6 and 7.
        assert!(
            m.dynamics_residual_max < 1e-6 * weight,
            "row {n}: dynamics residual {}",
            m.dynamics_residual_max
        );
    }
    if row.torque_controlled() {
        assert_eq!(
            m.torque_limit_violation_max_nm, 0.0,
            "row {n}: torque limits violated"
        );
    }
    assert_eq!(result.torques.len(), config.steps() * model.n_joints());
    if row.wrench_qp() {
        assert!(
            m.friction_violation_max_n < 1e-6,
            "row {n}: friction violated by {} N",
            m.friction_violation_max_n
        );
    }
    // The CoM really moved: the load went to the left foot. Were the soles points, the
    // normal forces' difference over their sum would be the CoM's offset over half the feet's
    // distance; the wrench QP also moves each sole's CoP (on TALOS's large soles it takes
    // most of the shift that way: the hips' torques cost more than the ankles'), so ask for
    // a tenth of that.
    let last = result.records.last().unwrap();
    let d = (result.records[0].com.y - last.com.y).abs();
    let half = {
        let sim = Simulation::new(model, task, &robot.posture, *config, row).unwrap();
        let f = &sim.controller.inputs().feet;
        0.5 * (f[1].translation - f[0].translation).norm()
    };
    let (fr, fl) = (last.wrench[2], last.wrench[8]);
    let share = (fl - fr) / (fl + fr);
    assert!(
        share > 0.1 * d / half,
        "row {n}: the load did not move to the left foot (share {share}, CoM moved {d} m)"
    );
    // Rows with a wrench QP keep each CoP inside its sole (the CoP cost with the per-foot
    // nominal normal force does that without the cone rows).
    if row.wrench_qp() {
        let sole = task.sole;
        for r in &result.records {
            for c in r.cop {
                assert!(
                    c[0].abs() <= sole.half_length && c[1].abs() <= sole.half_width,
                    "row {n} at t = {:.2}: CoP {c:?} outside the sole",
                    r.t
                );
            }
        }
    }
    result
}

fn humanoid_row(row: Row) -> RowResult {
    let robot = Robot::humanoid().unwrap();
    run(&robot, &config(&robot, false), row)
}

#[test]
fn row1_pinv_pinv() {
    humanoid_row(Row::PinvPinv);
}

#[test]
fn row2_qp_pinv() {
    humanoid_row(Row::QpPinv);
}

#[test]
fn row3_pinv_qp() {
    humanoid_row(Row::PinvQp);
}

#[test]
fn row6_fo_qp_then_jsid() {
    humanoid_row(Row::QpJsid);
}

#[test]
fn row7_complete_dynamics() {
    humanoid_row(Row::CompleteDynamics);
}

#[test]
fn talos_rows_6_and_7() {
    let robot = talos();
    let config = config(&robot, true);
    let r6 = run(&robot, &config, Row::QpJsid);
    let r7 = run(&robot, &config, Row::CompleteDynamics);
    assert!(r6.torque_max_abs.iter().any(|&t| t > 1.0));
    assert!((r6.final_com - r7.final_com).norm() < 1e-3);
}

#[test]
fn talos_rows_1_to_3() {
    let robot = talos();
    let config = config(&robot, true);
    for row in [Row::PinvPinv, Row::QpPinv, Row::PinvQp] {
        run(&robot, &config, row);
    }
}

#[test]
fn talos_rows_4_and_5() {
    let robot = talos();
    let config = config(&robot, true);
    let r4 = run(&robot, &config, Row::QpQp);
    let r5 = run(&robot, &config, Row::NonSequential);
    assert!((r4.final_com - r5.final_com).norm() < 1e-4);
}

#[test]
fn the_papers_formulation_runs_the_same_experiment() {
    // The structured formulation is the default; the paper's gives the same motion.
    let robot = Robot::humanoid().unwrap();
    let mut paper = config(&robot, false);
    paper.duration = 1.0;
    let mut structured = paper;
    paper.formulation = Formulation::Paper;
    structured.formulation = Formulation::Structured;
    for row in [Row::PinvPinv, Row::QpQp, Row::QpJsid] {
        let (model, task) = (&robot.model, &robot.task);
        let a = balance::experiment::run_row(model, task, &robot.posture, &paper, row, 1).unwrap();
        let b =
            balance::experiment::run_row(model, task, &robot.posture, &structured, row, 1).unwrap();
        let dq = (&a.final_q - &b.final_q).amax();
        assert!(
            dq < 1e-9,
            "row {}: the formulations end {dq} apart",
            row.number()
        );
    }
}

#[test]
fn rows4_and_5_qp_end_in_nearly_the_same_posture() {
    let r4 = humanoid_row(Row::QpQp);
    let r5 = humanoid_row(Row::NonSequential);
    let dq = (&r4.final_q - &r5.final_q).amax();
    assert!(dq < 1e-3, "rows 4 and 5 end {dq} apart in q");
    assert!((r4.final_com - r5.final_com).norm() < 1e-4);
}

#[test]
fn the_paper_weights_run_and_are_reported_as_they_are() {
    // W_theta = I: the MO-QP rows trade momentum tracking for joint accelerations (docs/balance.md
    // sec. 4); they still keep the feet and the friction rows.
    let robot = Robot::humanoid().unwrap();
    let (model, task) = (&robot.model, &robot.task);
    let config = Config::paper_for(model, task);
    let r =
        balance::experiment::run_row(model, task, &robot.posture, &config, Row::QpQp, 1).unwrap();
    assert!(r.metrics.foot_drift_max_m < 1e-4);
    assert!(r.metrics.friction_violation_max_n < 1e-6);
    assert!(
        r.metrics.momentum_residual_max > 1e-3,
        "the soft momentum rows show the trade-off"
    );
}

#[test]
fn the_cone_and_a_minimum_normal_force_are_options() {
    use balance::contact::ContactModel;
    let robot = Robot::humanoid().unwrap();
    let (model, task) = (&robot.model, &robot.task);
    let mut config = Config::default_for(model, task);
    config.duration = 1.0;
    let fmin = 5.0;
    config.contact = ContactModel {
        mu: 0.5,
        cone: true,
        min_normal_force: Some(fmin),
    };
    for formulation in [Formulation::Structured, Formulation::Paper] {
        config.formulation = formulation;
        for row in [Row::QpQp, Row::NonSequential] {
            let r = run_row_with(
                model,
                task,
                &robot.posture,
                &config,
                row,
                1,
                &mut |sim: &Simulation, rec: &StepRecord| {
                    for qp in sim.controller.qps() {
                        check_qp(rec.t, qp);
                    }
                    let f = sim.controller.wrench();
                    assert!(f[2] >= fmin - 1e-9 && f[8] >= fmin - 1e-9);
                    for k in 0..2 {
                        let v = config
                            .contact
                            .cone_violation(&task.sole, &f.as_slice()[6 * k..6 * k + 6]);
                        assert!(v < 1e-9, "cone violated by {v}");
                    }
                },
            )
            .unwrap();
            assert!(r.metrics.foot_drift_max_m < 1e-4);
        }
    }
}

#[test]
fn the_report_writes_json_csv_svg_and_qp_dumps() {
    use balance::report;
    let robot = Robot::humanoid().unwrap();
    let (model, task) = (&robot.model, &robot.task);
    let mut config = Config::default_for(model, task);
    config.duration = 0.3;
    let mut dump = None;
    let mut results = Vec::new();
    for row in Row::ALL {
        let r = run_row_with(
            model,
            task,
            &robot.posture,
            &config,
            row,
            2,
            &mut |sim, _| {
                if row == Row::NonSequential {
                    dump = sim.controller.qps().next().map(|q| q.to_json("ns"));
                }
            },
        )
        .unwrap();
        results.push(r);
    }
    let table = report::table(&results, "test");
    assert!(table.contains("431.0/406.0") && table.lines().count() >= 9);
    assert!(table.contains("JSID") && table.contains("(F,qdd,tau)"));
    let v = report::to_json(&results, &config, "default");
    assert_eq!(v["runs"], 2);
    assert_eq!(v["rows"].as_array().unwrap().len(), 7);
    assert_eq!(v["rows"][4]["fo"], "nonseq");
    assert!(v["rows"][4]["timing_us"]["fo"].is_null());
    assert_eq!(v["rows"][5]["mo"], "jsid");
    assert_eq!(v["rows"][6]["fo"], "cd");
    assert!(v["rows"][6]["timing_us"]["mo"].is_null());
    assert!((v["weight_n"].as_f64().unwrap() - 6.0 * 9.81).abs() < 1e-9);
    for key in ["max", "avg", "median", "p99"] {
        assert!(v["rows"][3]["timing_us"]["mo"][key].as_f64().unwrap() > 0.0);
        assert!(v["rows"][5]["timing_us"]["mo"][key].as_f64().unwrap() > 0.0);
    }
    for row in 0..7 {
        let tau = v["rows"][row]["torque_max_abs_nm"].as_object().unwrap();
        assert_eq!(tau.len(), 20);
        assert!(
            tau["r_knee_pitch"].as_f64().unwrap() > 0.1,
            "row {}",
            row + 1
        );
    }
    for key in [
        "com_error_final_m",
        "com_error_max_after_2_5s_m",
        "foot_drift_max_m",
        "foot_rotation_drift_max_rad",
        "friction_violation_max_n",
        "wrench_residual_max",
        "momentum_residual_max",
        "dynamics_residual_max",
        "torque_limit_violation_max_nm",
        "qp_iterations_max",
    ] {
        assert!(v["rows"][0]["metrics"][key].is_number(), "{key}");
    }
    let dir = std::env::temp_dir().join(format!("balance-report-{}", std::process::id()));
    report::write_csv(&dir, &results).unwrap();
    let csv = std::fs::read_to_string(dir.join("row4.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + config.steps());
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 17 + 20);
    assert_eq!(header[17], "tau_r_hip_yaw");
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    assert_eq!(last.len(), header.len());
    let knee: f64 = last[17 + 3].parse().unwrap();
    assert!(knee.abs() > 0.1, "the knee carries the robot: {knee}");
    report::write_plots(&dir, &results, &task.sole).unwrap();
    let svg = std::fs::read_to_string(dir.join("com_y.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<text"));
    std::fs::remove_dir_all(&dir).ok();
    let d = dump.unwrap();
    assert_eq!(d["n"], 38);
    assert_eq!(d["A"].as_array().unwrap().len(), 24);
    assert_eq!(d["C"].as_array().unwrap().len(), 8);
    assert!(d["l"][0].is_null() && d["u"][0] == 0.0);
    assert_eq!(d["solution"]["status"], "optimal");
    assert_eq!(d["solution"]["x"].as_array().unwrap().len(), 38);
}
