//! Bytes -> a problem of one of a few const shapes -> `FixedSolver` (cold and warm) and
//! `DynSolver` on the same data: no panic, the iteration cap holds, Optimal passes an
//! independent KKT check, Infeasible carries a valid certificate, invalid input is reported
//! as such, and the two front-ends agree.
#![no_main]

use libfuzzer_sys::fuzz_target;
use qp_dual_fuzz::{fixed_case, gen::Bytes};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    match b.u8() % 7 {
        0 => fixed_case::<3, 1, 2, f64>(&mut b),
        1 => fixed_case::<6, 2, 6, f64>(&mut b),
        2 => fixed_case::<12, 6, 8, f64>(&mut b),
        3 => fixed_case::<2, 0, 0, f64>(&mut b),
        // Every row can be active at once and then some: ME + MI > N.
        4 => fixed_case::<4, 4, 3, f64>(&mut b),
        5 => fixed_case::<1, 1, 3, f64>(&mut b),
        // More equalities than variables.
        _ => fixed_case::<2, 3, 1, f64>(&mut b),
    }
});
