//! Writes the benchmark problems of `benches/data/` as qp-json files.
//!
//! - `dense_12_6_10.json`, `dense_26_18_0.json`, `dense_38_24_8.json`: eight dense random
//!   problems each, of the paper's three shapes, with a planted optimum: `x*`, the active
//!   rows and their multipliers are chosen, and `q` and the sides derived from the KKT
//!   conditions, so each file's embedded `"solution"` is the known optimum. `P` has condition
//!   number 1e3; the 12/6/10 rows are two-sided, three of them active at the optimum (the
//!   38/24/8 problems have four).
//! - `dense_26_0_24.json`: eight of 26 variables and 24 two-sided rows, no equalities,
//!   eight rows active: the inequality loop alone.
//! - `balance_fo_12_6_8.json`, `balance_mo_26_18_0.json`, `balance_nonseq_38_24_8.json`:
//!   eight real QPs each (every 37th step) from `balance table3 --dump-qps DIR` (row 4 for FO
//!   and MO, row 5 for the non-sequential QP), when `--dumps DIR` is given.
//!
//! - With `--sweep DIR`: into DIR (not the committed data), two planted problems each of
//!   twelve shapes from 8 to 48 variables, with and without equalities, as
//!   `sweep_N_ME_MI.json`: the sizes `benches/scripts/simd.sh` compares the instruction sets
//!   on (`docs/benchmark-log.md`, "The stop of 795853e and 3c9d425").
//!
//! Usage: `cargo run --release -p benches --bin bench_data -- [--dumps DIR] [--sweep DIR]
//! [OUT_DIR]`.

use std::path::{Path, PathBuf};

use benches::SplitMix64;
use serde_json::{json, Value};

const COUNT: usize = 8;

/// A planted dense problem: `me` equalities, `mi` two-sided rows of which `active` are
/// active (alternating sides), `cond(P) = cond`.
fn planted(rng: &mut SplitMix64, n: usize, me: usize, mi: usize, active: usize) -> Value {
    let cond: f64 = 1e3;
    // P = Q diag(d) Q' with d log-spaced in [1, cond] (Q from Gram-Schmidt).
    let mut q = vec![0.0; n * n];
    for v in q.iter_mut() {
        *v = rng.normal();
    }
    for i in 0..n {
        for k in 0..i {
            let d: f64 = (0..n).map(|j| q[i * n + j] * q[k * n + j]).sum();
            for j in 0..n {
                q[i * n + j] -= d * q[k * n + j];
            }
        }
        let norm: f64 = (0..n).map(|j| q[i * n + j].powi(2)).sum::<f64>().sqrt();
        for j in 0..n {
            q[i * n + j] /= norm;
        }
    }
    let eig: Vec<f64> = (0..n)
        .map(|k| cond.powf(k as f64 / (n - 1).max(1) as f64))
        .collect();
    let mut p = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            p[i * n + j] = (0..n).map(|k| q[k * n + i] * eig[k] * q[k * n + j]).sum();
        }
    }
    for i in 0..n {
        for j in 0..i {
            let v = 0.5 * (p[i * n + j] + p[j * n + i]);
            p[i * n + j] = v;
            p[j * n + i] = v;
        }
    }
    let x: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
    let dot = |r: &[f64], v: &[f64]| r.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    let a: Vec<f64> = (0..me * n).map(|_| rng.normal()).collect();
    let c: Vec<f64> = (0..mi * n).map(|_| rng.normal()).collect();
    let b: Vec<f64> = (0..me).map(|i| dot(&a[i * n..i * n + n], &x)).collect();
    let y_eq: Vec<f64> = (0..me).map(|_| rng.range(-2.0, 2.0)).collect();
    let (mut l, mut u, mut y_ineq) = (vec![0.0; mi], vec![0.0; mi], vec![0.0; mi]);
    for i in 0..mi {
        let cx = dot(&c[i * n..i * n + n], &x);
        let (below, above) = (rng.range(0.1, 1.0), rng.range(0.1, 1.0));
        if i < active && i % 2 == 0 {
            (l[i], u[i], y_ineq[i]) = (cx, cx + above, -rng.range(0.5, 2.0));
        } else if i < active {
            (l[i], u[i], y_ineq[i]) = (cx - below, cx, rng.range(0.5, 2.0));
        } else {
            (l[i], u[i]) = (cx - below, cx + above);
        }
    }
    // Stationarity: q = -(P x + A'y_eq + C'y_ineq).
    let mut qv: Vec<f64> = (0..n).map(|i| -dot(&p[i * n..i * n + n], &x)).collect();
    for (k, &y) in y_eq.iter().enumerate() {
        for j in 0..n {
            qv[j] -= a[k * n + j] * y;
        }
    }
    for (k, &y) in y_ineq.iter().enumerate() {
        for j in 0..n {
            qv[j] -= c[k * n + j] * y;
        }
    }
    let rows = |m: &[f64], r: usize| -> Vec<Vec<f64>> {
        (0..r).map(|i| m[i * n..i * n + n].to_vec()).collect()
    };
    let objective = 0.5
        * (0..n)
            .map(|i| x[i] * dot(&p[i * n..i * n + n], &x))
            .sum::<f64>()
        + dot(&qv, &x);
    let mut problem = json!({
        "name": format!("dense planted {n}/{me}/{mi}, cond 1e3, {active} active rows"),
        "n": n, "P": rows(&p, n), "q": qv,
        "solution": {"status": "optimal", "x": x, "objective": objective,
                     "y_eq": y_eq, "y_ineq": y_ineq},
    });
    if me > 0 {
        problem["A"] = json!(rows(&a, me));
        problem["b"] = json!(b);
    }
    if mi > 0 {
        problem["C"] = json!(rows(&c, mi));
        problem["l"] = json!(l);
        problem["u"] = json!(u);
    }
    problem
}

fn write(dir: &Path, name: &str, problems: Vec<Value>) {
    let path = dir.join(name);
    let text = serde_json::to_string(&Value::Array(problems)).expect("serialise");
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("wrote {}", path.display());
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut dumps: Option<PathBuf> = None;
    let mut sweep: Option<PathBuf> = None;
    let mut out = PathBuf::from("benches/data");
    while let Some(a) = args.next() {
        if a == "--dumps" {
            dumps = args.next().map(PathBuf::from);
        } else if a == "--sweep" {
            sweep = args.next().map(PathBuf::from);
        } else {
            out = PathBuf::from(a);
        }
    }
    std::fs::create_dir_all(&out).expect("output directory");
    let mut rng = SplitMix64::new(20261215);
    // (The inequality-only shape last: the three before it keep their streams.)
    for (n, me, mi, active) in [
        (12, 6, 10, 3),
        (26, 18, 0, 0),
        (38, 24, 8, 4),
        (26, 0, 24, 8),
    ] {
        let problems = (0..COUNT)
            .map(|_| planted(&mut rng, n, me, mi, active))
            .collect();
        write(&out, &format!("dense_{n}_{me}_{mi}.json"), problems);
    }
    if let Some(dir) = sweep {
        std::fs::create_dir_all(&dir).expect("sweep directory");
        // (A stream of its own: the committed files above do not change.)
        let mut rng = SplitMix64::new(20261224);
        for (n, me, mi, active) in [
            (8, 4, 7, 3),
            (16, 8, 13, 3),
            (16, 0, 14, 6),
            (20, 10, 16, 3),
            (20, 0, 18, 7),
            (24, 12, 20, 4),
            (28, 14, 22, 4),
            (28, 0, 24, 8),
            (32, 16, 26, 4),
            (32, 0, 28, 8),
            (40, 20, 30, 5),
            (48, 24, 36, 5),
        ] {
            let problems = (0..2)
                .map(|_| planted(&mut rng, n, me, mi, active))
                .collect();
            write(&dir, &format!("sweep_{n}_{me}_{mi}.json"), problems);
        }
    }
    if let Some(dir) = dumps {
        for (file, name) in [
            ("row4_fo.json", "balance_fo_12_6_8.json"),
            ("row4_mo.json", "balance_mo_26_18_0.json"),
            ("row5_nonseq.json", "balance_nonseq_38_24_8.json"),
        ] {
            let text = std::fs::read_to_string(dir.join(file)).expect("a --dump-qps file");
            let Value::Array(all) = serde_json::from_str(&text).expect("qp-json") else {
                panic!("{file}: not an array");
            };
            let step = (all.len() / COUNT).max(1);
            let picked = all.into_iter().step_by(step).take(COUNT).collect();
            write(&out, name, picked);
        }
    }
}
