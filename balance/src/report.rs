//! Reporting the experiment: the Table 3 printout beside the paper's figures, the task
//! metrics, the JSON of docs/balance.md, CSV trajectories and SVG plots (the qp-json dumps
//! of `--dump-qps` are written by `qp_dual::json`).

use crate::experiment::{Config, Row, RowResult, Stats};
use crate::task::SoleGeometry;
use plotters::prelude::*;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// The paper's Table 3 (QuadProg++ on an i7 3.4 GHz), microseconds: per row, FO, MO and
/// all as `(max, avg)`; `None` where the paper has no separate figure (row 5).
pub struct PaperRow {
    pub fo: Option<(f64, f64)>,
    pub mo: Option<(f64, f64)>,
    pub all: (f64, f64),
}

/// The paper's figures, rows 1-5.
pub const PAPER: [PaperRow; 5] = [
    PaperRow {
        fo: Some((1.62, 1.19)),
        mo: Some((2.12, 1.88)),
        all: (3.74, 3.07),
    },
    PaperRow {
        fo: Some((48.9, 42.4)),
        mo: Some((2.12, 1.88)),
        all: (51.0, 44.3),
    },
    PaperRow {
        fo: Some((1.62, 1.19)),
        mo: Some((216.0, 181.0)),
        all: (218.0, 182.0),
    },
    PaperRow {
        fo: Some((48.9, 42.4)),
        mo: Some((216.0, 181.0)),
        all: (261.0, 224.0),
    },
    PaperRow {
        fo: None,
        mo: None,
        all: (431.0, 406.0),
    },
];

/// The paper's figures for `row` (none for the torque rows 6 and 7, which it does not time).
fn paper(row: Row) -> Option<&'static PaperRow> {
    PAPER.get(row.number() - 1)
}

fn cell(ours: &Stats, paper: Option<(f64, f64)>, nonseq: bool) -> String {
    if nonseq {
        return format!("{:>27}", "-");
    }
    match paper {
        Some((pm, pa)) => format!(
            "{:>6.2} / {:>5.2} ({:>5.1}/{:>5.1})",
            ours.max, ours.avg, pm, pa
        ),
        None => format!("{:<27}", format!("{:>6.2} / {:>5.2}", ours.max, ours.avg)),
    }
}

/// Table 3 in the paper's layout: per row FO, MO and All as `max / avg` in microseconds,
/// ours and (in parentheses) the paper's, then the speed-up of the averages and our median,
/// 99th percentile and the dynamics.
pub fn table(results: &[RowResult], title: &str) -> String {
    let mut s = String::new();
    let runs = results.first().map_or(0, |r| r.runs);
    let steps = results.first().map_or(0, |r| r.records.len());
    let _ = writeln!(
        s,
        "Table 3: {title} ({runs} runs x {steps} steps; us, ours max / avg (paper max / avg))"
    );
    let _ = writeln!(
        s,
        "{:<3} {:<18} {:<27} {:<27} {:<27} {:>8} | {:>7} {:>7} {:>9}",
        "row", "controllers", "FO", "MO", "All", "speed-up", "median", "p99", "dynamics"
    );
    for r in results {
        let p = paper(r.row);
        let ns = r.row.one_qp();
        let t = &r.timing;
        let speed_up = match p {
            Some(p) => format!("{:>7.1}x", p.all.1 / t.all.avg),
            None => format!("{:>8}", "-"),
        };
        let _ = writeln!(
            s,
            "{:<3} {:<18} {} {} {} {} | {:>7.2} {:>7.2} {:>9.2}",
            r.row.number(),
            r.row.label(),
            cell(&t.fo, p.and_then(|p| p.fo), ns),
            cell(&t.mo, p.and_then(|p| p.mo), ns),
            cell(&t.all, p.map(|p| p.all), false),
            speed_up,
            t.all.median,
            t.all.p99,
            t.dynamics.median,
        );
    }
    s.push_str(
        "speed-up: the paper's All average over ours. median / p99: All; dynamics (median): \
         kinematics, A_B, C_B, G_B, Jacobians, Jdot qd and the references, not in All \
         (rows 6-7: with the whole mass matrix). Rows 6-7 are the torque rows (the paper's \
         JSID path, not timed in the paper); row 6's MO column is its JSID QP.\n",
    );
    s
}

/// The task metrics, one line per row.
pub fn metrics_table(results: &[RowResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<3} {:>11} {:>11} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>6}",
        "row",
        "CoM err end",
        "max >2.5 s",
        "foot drift",
        "foot rot",
        "friction",
        "wrench res",
        "moment res",
        "dyn res",
        "tau max",
        "tau > lim",
        "QP it"
    );
    let _ = writeln!(
        s,
        "{:<3} {:>11} {:>11} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>6}",
        "",
        "[mm]",
        "[mm]",
        "[mm]",
        "[mrad]",
        "[N]",
        "[N, Nm]",
        "[N, Nm]",
        "[N, Nm]",
        "[Nm]",
        "[Nm]",
        "max"
    );
    for r in results {
        let m = &r.metrics;
        let tau_max = r.torque_max_abs.iter().copied().fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "{:<3} {:>11.4} {:>11.4} {:>10.5} {:>10.5} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.3} {:>10.2e} {:>6}",
            r.row.number(),
            m.com_error_final_m * 1e3,
            m.com_error_max_after_2_5s_m * 1e3,
            m.foot_drift_max_m * 1e3,
            m.foot_rotation_drift_max_rad * 1e3,
            m.friction_violation_max_n,
            m.wrench_residual_max,
            m.momentum_residual_max,
            m.dynamics_residual_max,
            tau_max,
            m.torque_limit_violation_max_nm,
            m.qp_iterations_max
        );
    }
    s.push_str(
        "friction: worst violation of the pyramid; wrench res: max |P_c F - F_B^ref|; \
         moment res: max |A_B qdd + C_B + G_B - P_c F|; dyn res: max |M qdd + b + g - S^T tau \
         - J_c^T F| (inf-norms over the steps); tau max: the largest joint torque (rows 1-5: \
         implied by (4)); tau > lim: its largest excess over the URDF's effort limit.\n",
    );
    s
}

fn stats_json(s: &Stats) -> Value {
    json!({"max": s.max, "avg": s.avg, "median": s.median, "p99": s.p99})
}

/// The results as the JSON of docs/balance.md; `weight_n` is the robot's weight `m g` (the
/// scale of the dynamics residual).
pub fn to_json(results: &[RowResult], config: &Config, weights_name: &str) -> Value {
    let runs = results.first().map_or(0, |r| r.runs);
    let rows: Vec<Value> = results
        .iter()
        .map(|r| {
            let t = &r.timing;
            let m = &r.metrics;
            let ns = r.row.one_qp();
            let part = |s: &Stats| if ns { Value::Null } else { stats_json(s) };
            let torque_max: serde_json::Map<String, Value> = r
                .joint_names
                .iter()
                .zip(&r.torque_max_abs)
                .map(|(n, t)| (n.clone(), json!(t)))
                .collect();
            json!({
                "row": r.row.number(),
                "fo": r.row.fo(),
                "mo": r.row.mo(),
                "timing_us": {
                    "fo": part(&t.fo),
                    "mo": part(&t.mo),
                    "all": stats_json(&t.all),
                    "dynamics": stats_json(&t.dynamics),
                },
                "metrics": {
                    "com_error_final_m": m.com_error_final_m,
                    "com_error_max_after_2_5s_m": m.com_error_max_after_2_5s_m,
                    "foot_drift_max_m": m.foot_drift_max_m,
                    "foot_rotation_drift_max_rad": m.foot_rotation_drift_max_rad,
                    "friction_violation_max_n": m.friction_violation_max_n,
                    "wrench_residual_max": m.wrench_residual_max,
                    "momentum_residual_max": m.momentum_residual_max,
                    "dynamics_residual_max": m.dynamics_residual_max,
                    "torque_limit_violation_max_nm": m.torque_limit_violation_max_nm,
                    "qp_iterations_max": m.qp_iterations_max,
                },
                "torque_max_abs_nm": torque_max,
            })
        })
        .collect();
    let paper_rows: Vec<Value> = PAPER
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mm = |v: Option<(f64, f64)>| {
                v.map_or(Value::Null, |(max, avg)| json!({"max": max, "avg": avg}))
            };
            json!({"row": i + 1, "fo": mm(p.fo), "mo": mm(p.mo), "all": mm(Some(p.all))})
        })
        .collect();
    json!({
        "control_period_s": config.dt,
        "duration_s": config.duration,
        "runs": runs,
        "weights": weights_name,
        "weight_n": config.weights.cop_force_scale,
        "rows": rows,
        "paper": {
            "solver": "QuadProg++ (Goldfarb-Idnani), Intel Core i7 3.4 GHz",
            "unit": "us",
            "rows": paper_rows,
        },
    })
}

/// Writes `row<N>.csv` per row into `dir`: time, CoM and reference, per-foot normal force
/// and CoP (sole frame), per-step timings (us), then the joint torques `tau_<joint>` (N m;
/// rows 1-5: implied by (4)).
pub fn write_csv(dir: &Path, results: &[RowResult]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for r in results {
        let path = dir.join(format!("row{}.csv", r.row.number()));
        let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
        write!(
            f,
            "t,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,fz_right,fz_left,\
             cop_right_x,cop_right_y,cop_left_x,cop_left_y,dynamics_us,fo_us,mo_us,all_us"
        )?;
        for name in &r.joint_names {
            write!(f, ",tau_{name}")?;
        }
        writeln!(f)?;
        let nj = r.joint_names.len();
        for (k, s) in r.records.iter().enumerate() {
            let tm = &s.timing;
            write!(
                f,
                "{:.3},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.6},{:.6},{:.9},{:.9},{:.9},{:.9},{:.3},{:.3},{:.3},{:.3}",
                s.t,
                s.com.x,
                s.com.y,
                s.com.z,
                s.com_ref.x,
                s.com_ref.y,
                s.com_ref.z,
                s.wrench[2],
                s.wrench[8],
                s.cop[0][0],
                s.cop[0][1],
                s.cop[1][0],
                s.cop[1][1],
                tm.dynamics_ns as f64 * 1e-3,
                tm.fo_ns as f64 * 1e-3,
                tm.mo_ns as f64 * 1e-3,
                (tm.fo_ns + tm.mo_ns) as f64 * 1e-3,
            )?;
            for t in r.torques.get(k * nj..(k + 1) * nj).unwrap_or(&[]) {
                write!(f, ",{t:.6}")?;
            }
            writeln!(f)?;
        }
        f.flush()?;
    }
    Ok(())
}

const COLORS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

type PlotResult = Result<(), Box<dyn std::error::Error>>;

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let d = (hi - lo).max(1e-9) * pad;
    (lo - d, hi + d)
}

/// Draws the four plots into `dir` as SVG: `com_y.svg` (CoM y against the reference),
/// `normal_forces.svg` (the load moving between the feet), `cop.svg` (each foot's CoP inside
/// its sole), `solve_times.svg` (per-step FO + MO time per row).
pub fn write_plots(dir: &Path, results: &[RowResult], sole: &SoleGeometry) -> PlotResult {
    std::fs::create_dir_all(dir)?;
    plot_com(&dir.join("com_y.svg"), results)?;
    plot_forces(&dir.join("normal_forces.svg"), results)?;
    plot_cop(&dir.join("cop.svg"), results, sole)?;
    plot_times(&dir.join("solve_times.svg"), results)?;
    Ok(())
}

fn plot_com(path: &Path, results: &[RowResult]) -> PlotResult {
    let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let t_end = results
        .iter()
        .flat_map(|r| r.records.last())
        .map(|s| s.t)
        .fold(0.0, f64::max);
    let (lo, hi) = range(
        results
            .iter()
            .flat_map(|r| r.records.iter().flat_map(|s| [s.com.y, s.com_ref.y])),
        0.05,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "CoM lateral position y against the reference",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, lo * 1e3..hi * 1e3)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("y [mm]")
        .draw()?;
    if let Some(r) = results.first() {
        chart
            .draw_series(LineSeries::new(
                r.records.iter().map(|s| (s.t, s.com_ref.y * 1e3)),
                BLACK.stroke_width(3),
            ))?
            .label("reference")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    }
    for (i, r) in results.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                r.records.iter().map(|s| (s.t, s.com.y * 1e3)),
                c.stroke_width(1),
            ))?
            .label(format!("row {} ({})", r.row.number(), r.row.label().trim()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn plot_forces(path: &Path, results: &[RowResult]) -> PlotResult {
    let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let t_end = results
        .iter()
        .flat_map(|r| r.records.last())
        .map(|s| s.t)
        .fold(0.0, f64::max);
    let (_, hi) = range(
        results
            .iter()
            .flat_map(|r| r.records.iter().flat_map(|s| [s.wrench[2], s.wrench[8]])),
        0.05,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Normal force of each foot (solid: left, dashed: right)",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, 0.0..hi)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("f_z [N]")
        .draw()?;
    for (i, r) in results.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                r.records.iter().map(|s| (s.t, s.wrench[8])),
                c.stroke_width(2),
            ))?
            .label(format!("row {}", r.row.number()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(DashedLineSeries::new(
            r.records.iter().map(|s| (s.t, s.wrench[2])),
            6,
            4,
            c.stroke_width(2),
        ))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::MiddleLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn plot_cop(path: &Path, results: &[RowResult], sole: &SoleGeometry) -> PlotResult {
    let root = SVGBackend::new(path, (1000, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let (x, y) = (sole.half_length * 1e3, sole.half_width * 1e3);
    for (k, panel) in panels.iter().enumerate() {
        let foot = if k == 0 { "right" } else { "left" };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("CoP in the {foot} sole [mm] (sole frame)"),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-1.2 * y..1.2 * y, -1.2 * x..1.2 * x)?;
        chart
            .configure_mesh()
            .x_desc("y (left) [mm]")
            .y_desc("x (forward) [mm]")
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(-y, -x), (y, -x), (y, x), (-y, x), (-y, -x)],
            BLACK.stroke_width(2),
        )))?;
        for (i, r) in results.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    r.records
                        .iter()
                        .filter(|s| s.cop[k][0].is_finite())
                        .map(|s| (s.cop[k][1] * 1e3, s.cop[k][0] * 1e3)),
                    c.stroke_width(2),
                ))?
                .label(format!("row {}", r.row.number()))
                .legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 20, py)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn plot_times(path: &Path, results: &[RowResult]) -> PlotResult {
    let root = SVGBackend::new(path, (900, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let t_end = results
        .iter()
        .flat_map(|r| r.records.last())
        .map(|s| s.t)
        .fold(0.0, f64::max);
    let us = |s: &crate::experiment::StepRecord| (s.timing.fo_ns + s.timing.mo_ns) as f64 * 1e-3;
    // Clip at the largest p99 (the first run's outliers would flatten the picture).
    let hi = results.iter().map(|r| r.timing.all.p99).fold(0.0, f64::max) * 1.5;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Per-step solve time, FO + MO (first run)",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, 0.0..hi.max(1.0))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("time [us]")
        .draw()?;
    for (i, r) in results.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                r.records.iter().map(|s| (s.t, us(s).min(hi))),
                c.stroke_width(1),
            ))?
            .label(format!("row {} ({})", r.row.number(), r.row.label().trim()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
