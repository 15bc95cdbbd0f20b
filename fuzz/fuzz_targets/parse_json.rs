//! Bytes -> the qp-json reader and the CLI's solve path (`json::solve_json_problem`, the
//! record's JSON): an error or a record, never a panic. Problems the reader accepts are also
//! checked like solve_dyn's.
#![no_main]

use libfuzzer_sys::fuzz_target;
use qp_dual::json;
use qp_dual_fuzz::check::{check_outcome, Answer};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(doc) = json::parse_str(text) else {
        return;
    };
    for p in doc.problems() {
        if let Ok(dense) = &p.problem {
            if qp_dual_fuzz::known_defect(&dense.as_problem()).is_some() {
                continue;
            }
        }
        // Bounded work: the reader checks n against P's rows, so n is small here anyway.
        let record = json::solve_json_problem(p);
        let value = record.to_json();
        let _ = value.to_string();
        if let Ok(dense) = &p.problem {
            // Known D7 (README.md): the reader accepts `A` without `b` (or `b` without `A`);
            // the solve then reports invalid input naming `A`.
            if dense.a.len() != dense.b.len() * dense.n {
                assert_eq!(record.status, json::Status::InvalidInput);
                continue;
            }
            let view = dense.as_problem();
            let mut solver = dense.solver();
            let settings = solver.settings;
            let r = solver.solve(&view).map(|_| ());
            assert_eq!(json::Status::of(&r), record.status);
            if let Err(m) =
                check_outcome(&view, &[], &r, &Answer::of(&solver.solution()), &settings)
            {
                qp_dual_fuzz::fail(&view, "json problem", &m);
            }
            // The writer's output reads back as the same problem.
            let again = json::problem_to_json(&view, p.name.as_deref());
            let back = json::parse_value(&again).expect("a written problem parses");
            let back = &back.problems()[0];
            let back = back.problem.as_ref().expect("a written problem is valid");
            assert_eq!(back.n, dense.n);
        }
    }
});
