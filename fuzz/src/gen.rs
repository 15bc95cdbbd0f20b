//! Bytes to problems: a cursor over the fuzzer's bytes (zeros once they run out) and a
//! generator of QPs of bounded size with every kind of nasty data.

use qp_dual::{Constraint, DenseProblem};

/// Reads the fuzzer's bytes front to back; past the end every read gives zero.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }

    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }

    pub fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        for v in b.iter_mut() {
            *v = self.u8();
        }
        u64::from_le_bytes(b)
    }

    /// `0..k` (k > 0).
    pub fn below(&mut self, k: usize) -> usize {
        self.u8() as usize % k
    }

    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// Uniform-ish in `[-1, 1]`.
    pub fn unit(&mut self) -> f64 {
        self.u16() as f64 / 32767.5 - 1.0
    }

    pub fn exhausted(&self) -> bool {
        self.pos >= self.data.len()
    }
}

/// The values that break numerical code.
pub const SPECIALS: [f64; 16] = [
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN_POSITIVE,
    5e-324,
    1e20,
    -1e20,
    1e-20,
    1e150,
    -0.0,
    f64::EPSILON,
];

/// How the values of one problem are drawn.
#[derive(Clone, Copy, Debug)]
pub struct Mode {
    /// NaN, infinities, 1e300, subnormals, raw bit patterns allowed.
    pub wild: bool,
    /// Every "ordinary" value is multiplied by this.
    pub scale: f64,
}

const SCALES: [f64; 10] = [1.0, 1.0, 1.0, 1.0, 1e-8, 1e8, 1e-150, 1e150, 1e-300, 1e300];

impl Mode {
    pub fn read(b: &mut Bytes) -> Mode {
        let s = b.u8();
        Mode {
            wild: s & 0x80 != 0,
            scale: SCALES[(s & 0x7f) as usize % SCALES.len()],
        }
    }
}

/// One value.
pub fn value(b: &mut Bytes, mode: Mode) -> f64 {
    let sel = b.u8();
    let v = match sel % 16 {
        // Small multiples of 1/16 in [-8, 8): most of the data, so that rows interact.
        0..=6 => (b.u8() as i8) as f64 / 16.0,
        7..=8 => ((b.u8() as i8) % 5) as f64,
        9 => 0.0,
        10..=11 => b.unit(),
        12 if mode.wild => return SPECIALS[b.below(SPECIALS.len())],
        13 if mode.wild => return f64::from_bits(b.u64()),
        // A power of ten, +-1e-20 .. 1e20.
        14 => {
            let e = b.below(41) as i32 - 20;
            let s = if b.bool() { -1.0 } else { 1.0 };
            return s * 10f64.powi(e);
        }
        _ => 1.0,
    };
    v * mode.scale
}

/// Limits of the generated shapes.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub max_n: usize,
    pub max_me: usize,
    pub max_mi: usize,
}

/// A generated case: the problem, and an optional warm-start list.
#[derive(Clone, Debug)]
pub struct Case {
    pub problem: DenseProblem,
    pub warm: Vec<Constraint>,
}

/// A problem with exactly `n` variables, `me` equalities, `mi` inequalities; `force_bounds`
/// gives every variable a (possibly infinite) bound pair (the fixed-size layout).
pub fn problem(b: &mut Bytes, n: usize, me: usize, mi: usize, force_bounds: bool) -> Case {
    let mode = Mode::read(b);
    let flags = b.u8();
    let around_point = flags & 0x01 != 0; // rows built through / around a point x0
    let bounds = force_bounds || flags & 0x02 != 0;
    let want_warm = flags & 0x04 != 0;
    let p_kind = (flags >> 3) % 8;

    let mut qp = DenseProblem::new(n);
    qp.p = hessian(b, n, p_kind, mode);
    for v in qp.q.iter_mut() {
        *v = value(b, mode);
    }
    let x0: Vec<f64> = (0..n).map(|_| value(b, mode)).collect();

    // Rows: equalities first, then inequalities; each may copy any earlier row.
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(me + mi);
    for _ in 0..me + mi {
        let r = row(b, n, &rows, mode);
        rows.push(r);
    }
    let dot = |r: &[f64]| r.iter().zip(&x0).map(|(a, c)| a * c).sum::<f64>();
    for r in &rows[..me] {
        let rhs = if around_point && !b.u8().is_multiple_of(4) {
            dot(r)
        } else {
            value(b, mode)
        };
        qp.push_equality(r, rhs);
    }
    for r in &rows[me..] {
        let (lo, hi) = if around_point {
            let cx = dot(r);
            sides_around(b, cx, mode)
        } else {
            sides_raw(b, mode)
        };
        qp.push_inequality(r, lo, hi);
    }
    if bounds {
        qp.lb = vec![f64::NEG_INFINITY; n];
        qp.ub = vec![f64::INFINITY; n];
        for j in 0..n {
            let (lo, hi) = if around_point {
                sides_around(b, x0[j], mode)
            } else {
                sides_raw(b, mode)
            };
            qp.lb[j] = lo;
            qp.ub[j] = hi;
        }
    }
    let mut warm = Vec::new();
    if want_warm {
        let k = b.below(2 * n + 4);
        for _ in 0..k {
            let which = b.u8();
            let idx = b.u8() as usize;
            // Mostly rows that exist, sometimes one that does not (an input error).
            let (m_eq, m_in) = (me.max(1), mi.max(1));
            let c = match which % 5 {
                0 => Constraint::Equality(idx % (m_eq + 1)),
                1 => Constraint::IneqLower(idx % (m_in + usize::from(which > 250))),
                2 => Constraint::IneqUpper(idx % m_in),
                3 => Constraint::BoundLower(idx % n.max(1)),
                _ => Constraint::BoundUpper(idx % n.max(1)),
            };
            warm.push(c);
        }
    }
    Case { problem: qp, warm }
}

/// `P` of one of eight kinds.
fn hessian(b: &mut Bytes, n: usize, kind: u8, mode: Mode) -> Vec<f64> {
    let mut p = vec![0.0; n * n];
    let eps = [0.0, 1e-12, 1e-6, 1.0][b.below(4)] * mode.scale;
    match kind {
        // M M' + eps I (positive semidefinite, definite when eps > 0 or M full rank).
        0..=2 => {
            let k = if kind == 2 { 1 + b.below(n.max(1)) } else { n };
            let m: Vec<f64> = (0..n * k).map(|_| value(b, mode)).collect();
            for i in 0..n {
                for j in 0..=i {
                    let v: f64 = (0..k).map(|t| m[i * k + t] * m[j * k + t]).sum();
                    p[i * n + j] = v;
                    p[j * n + i] = v;
                }
                p[i * n + i] += eps;
            }
        }
        // Diagonal, positive.
        3 => {
            for i in 0..n {
                p[i * n + i] = value(b, mode).abs() + eps;
            }
        }
        // The identity times the scale.
        4 => {
            for i in 0..n {
                p[i * n + i] = mode.scale;
            }
        }
        // Arbitrary symmetric (often indefinite).
        5 => {
            for i in 0..n {
                for j in 0..=i {
                    let v = value(b, mode);
                    p[i * n + j] = v;
                    p[j * n + i] = v;
                }
            }
        }
        // Arbitrary, asymmetric too.
        6 => {
            for v in p.iter_mut() {
                *v = value(b, mode);
            }
        }
        // Diagonally dominant with a nasty off-diagonal.
        _ => {
            for i in 0..n {
                for j in 0..i {
                    let v = value(b, mode);
                    p[i * n + j] = v;
                    p[j * n + i] = v;
                }
            }
            for i in 0..n {
                let s: f64 = (0..n).filter(|&j| j != i).map(|j| p[i * n + j].abs()).sum();
                p[i * n + i] = s + eps + mode.scale;
            }
        }
    }
    p
}

/// A constraint row: random, a scaled copy of an earlier one, zero, a unit vector, or an
/// earlier one tilted by a tiny angle.
fn row(b: &mut Bytes, n: usize, earlier: &[Vec<f64>], mode: Mode) -> Vec<f64> {
    let kind = b.u8() % 10;
    match kind {
        5 | 6 if !earlier.is_empty() => {
            let src = &earlier[b.below(earlier.len())];
            let s = [1.0, -1.0, 2.0, -0.5, 1e-8, 1e8][b.below(6)];
            src.iter().map(|v| v * s).collect()
        }
        7 => vec![0.0; n],
        8 if n > 0 => {
            let mut r = vec![0.0; n];
            r[b.below(n)] = if b.bool() { 1.0 } else { -1.0 };
            r
        }
        9 if !earlier.is_empty() && n > 0 => {
            let mut r = earlier[b.below(earlier.len())].clone();
            let angle = [1e-6, 1e-9, 1e-12, 1e-15][b.below(4)];
            let j = b.below(n);
            let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            r[j] += angle * if norm > 0.0 { norm } else { 1.0 };
            r
        }
        _ => (0..n).map(|_| value(b, mode)).collect(),
    }
}

/// Sides of a row whose value at x0 is `cx`: tight, a gap, absent, equal, or crossed.
fn sides_around(b: &mut Bytes, cx: f64, mode: Mode) -> (f64, f64) {
    let gap = |b: &mut Bytes| match b.below(4) {
        0 => 0.0,
        1 => f64::INFINITY,
        _ => value(b, mode).abs(),
    };
    match b.below(8) {
        0 => (cx, cx),
        1 => (cx - gap(b), f64::INFINITY),
        2 => (f64::NEG_INFINITY, cx + gap(b)),
        // The side beyond x0: x0 is infeasible for the row, the problem may still be fine.
        3 => (cx + gap(b), f64::INFINITY),
        4 => (f64::NEG_INFINITY, cx - gap(b)),
        _ => (cx - gap(b), cx + gap(b)),
    }
}

/// Sides drawn directly (may be crossed, NaN, infinite on the wrong side).
fn sides_raw(b: &mut Bytes, mode: Mode) -> (f64, f64) {
    let lo = if b.below(4) == 0 {
        f64::NEG_INFINITY
    } else {
        value(b, mode)
    };
    let hi = match b.below(5) {
        0 => f64::INFINITY,
        1 => lo,
        2 if lo.is_finite() => lo + value(b, mode).abs(),
        _ => value(b, mode),
    };
    (lo, hi)
}
