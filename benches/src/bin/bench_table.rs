//! Prints the medians of the `qp` criterion bench as Markdown tables, plus what the generated
//! problems look like (active rows, iterations, agreement with clarabel).
//!
//! Usage: `bench_table [CRITERION_DIR]` (default: `$CARGO_TARGET_DIR/criterion`, else
//! `target/criterion`). `--no-stats` skips the problem statistics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use benches::{compare, problem_set, Shape, PAPER_SHAPES, SWEEP_SIZES};
use serde_json::Value;

/// (group, function, parameter) -> median in ns.
type Medians = BTreeMap<(String, String), f64>;

fn collect(dir: &Path, out: &mut Medians) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if !path.is_dir() {
            continue;
        }
        if path.file_name().is_some_and(|n| n == "new") {
            if let Some((key, median)) = read_one(&path) {
                out.insert(key, median);
            }
        } else {
            collect(&path, out);
        }
    }
}

fn read_json(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

fn read_one(new_dir: &Path) -> Option<((String, String), f64)> {
    let bench = read_json(&new_dir.join("benchmark.json"))?;
    let est = read_json(&new_dir.join("estimates.json"))?;
    let group = bench["group_id"].as_str()?.to_string();
    let func = bench["function_id"].as_str();
    let value = bench["value_str"].as_str();
    // Ids are either "group/value" (from_parameter) or "group/function/value".
    let id = match (func, value) {
        (Some(f), Some(v)) => format!("{f}/{v}"),
        (Some(f), None) => f.to_string(),
        (None, Some(v)) => v.to_string(),
        (None, None) => return None,
    };
    let median = est["median"]["point_estimate"].as_f64()?;
    Some(((group, id), median))
}

fn fmt_ns(ns: Option<f64>) -> String {
    match ns {
        None => "-".into(),
        Some(v) if v < 1e4 => format!("{:.3} us", v / 1e3),
        Some(v) if v < 1e6 => format!("{:.1} us", v / 1e3),
        Some(v) => format!("{:.2} ms", v / 1e6),
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.0}x", a / b),
        _ => "-".into(),
    }
}

fn get(m: &Medians, group: &str, id: &str) -> Option<f64> {
    m.get(&(group.to_string(), id.to_string())).copied()
}

fn stats(shapes: &[Shape]) {
    println!("\n| shape | problems | active ineq. rows (mean, min..max) | qp-dual iterations (mean) | clarabel iterations (mean) | max rel. objective diff vs clarabel |");
    println!("|---|---|---|---|---|---|");
    for &shape in shapes {
        let data = problem_set(shape, 16);
        let (mut act, mut it, mut cit, mut worst) = (Vec::new(), 0.0, 0.0, 0.0f64);
        for d in &data {
            match compare(d) {
                Ok(c) => {
                    act.push(c.active_inequalities);
                    it += c.iterations as f64;
                    cit += c.clarabel_iterations as f64;
                    worst = worst.max(c.rel_objective_diff);
                }
                Err(e) => println!("FAILED: {e}"),
            }
        }
        let k = act.len().max(1) as f64;
        println!(
            "| {} | {} | {:.1} ({}..{}) | {:.1} | {:.1} | {:.1e} |",
            shape.label(),
            act.len(),
            act.iter().sum::<usize>() as f64 / k,
            act.iter().min().unwrap_or(&0),
            act.iter().max().unwrap_or(&0),
            it / k,
            cit / k,
            worst
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let no_stats = args.iter().any(|a| a == "--no-stats");
    let dir = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
            Path::new(&target).join("criterion")
        });
    let mut m = Medians::new();
    collect(&dir, &mut m);
    if m.is_empty() {
        eprintln!("no criterion results under {}", dir.display());
    }
    println!("Medians from {}\n", dir.display());
    println!("| shape (n/me/mi) | qp-dual fixed | qp-dual dyn | clarabel (setup+solve) | clarabel (solve only) | clarabel / qp-dual fixed |");
    println!("|---|---|---|---|---|---|");
    for s in PAPER_SHAPES {
        let g = format!("{}x{}x{}", s.n, s.me, s.mi);
        let (f, d) = (get(&m, &g, "qp-dual-fixed"), get(&m, &g, "qp-dual-dyn"));
        let (c, cs) = (get(&m, &g, "clarabel"), get(&m, &g, "clarabel-solve"));
        println!(
            "| {} | {} | {} | {} | {} | {} |",
            s.label(),
            fmt_ns(f),
            fmt_ns(d),
            fmt_ns(c),
            fmt_ns(cs),
            ratio(c, f)
        );
    }
    println!("\nSize sweep (me = 0, mi = n):\n");
    println!(
        "| n | qp-dual fixed | qp-dual dyn | clarabel (setup+solve) | clarabel / qp-dual dyn |"
    );
    println!("|---|---|---|---|---|");
    for n in SWEEP_SIZES {
        let f = get(&m, "sweep", &format!("qp-dual-fixed/{n}"));
        let d = get(&m, "sweep", &format!("qp-dual-dyn/{n}"));
        let c = get(&m, "sweep", &format!("clarabel/{n}"));
        println!(
            "| {n} | {} | {} | {} | {} |",
            fmt_ns(f),
            fmt_ns(d),
            fmt_ns(c),
            ratio(c, d)
        );
    }
    if !no_stats {
        let mut shapes = PAPER_SHAPES.to_vec();
        shapes.extend(SWEEP_SIZES.iter().map(|&n| Shape::new(n, 0, n)));
        stats(&shapes);
    }
}
