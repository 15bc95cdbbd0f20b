//! Contact-wrench constraints: the linearized friction pyramid and the rectangular
//! contact-wrench cone, as rows on one foot's wrench.
//!
//! Every row here acts on a sole wrench `F_k = [f_x, f_y, f_z, m_x, m_y, m_z]` expressed in
//! the sole frame about the sole centre (docs/balance.md, "Conventions"), and reads `row . F_k <= 0`.
//! Because the wrench is in the sole frame, the rows are **constant**: a controller writes them
//! into its QP once, at construction.
//!
//! - [`pyramid_rows`]: 4 rows, `|f_x| <= mu f_z`, `|f_y| <= mu f_z` (they imply `f_z >= 0`).
//! - [`cwc_rows`]: the 16 rows of the contact-wrench cone of a rectangular sole with half
//!   lengths `X` (along x) and `Y` (along y) of Caron, Pham and Nakamura (RSS 2015): the 4
//!   friction rows, 4 rows keeping the CoP in the sole (`|m_x| <= Y f_z`, `|m_y| <= X f_z`) and
//!   8 rows bounding the yaw torque, `tau_min <= m_z <= tau_max` with
//!   `tau_min = -mu (X + Y) f_z + |Y f_x - mu m_x| + |X f_y - mu m_y|` and
//!   `tau_max = mu (X + Y) f_z - |Y f_x + mu m_x| - |X f_y + mu m_y|`.
//!
//! A minimum normal force `f_z >= f_min` ([`ContactModel::min_normal_force`]) is a bound on
//! the QP's variable (or a row, where the structured FO-QP has eliminated that wrench).

use crate::task::SoleGeometry;

/// A row on one foot's wrench `[f; m]`, read `row . F <= 0`.
pub type WrenchRow = [f64; 6];

/// Default friction coefficient.
pub const DEFAULT_FRICTION: f64 = 0.5;

/// The 4 rows of the linearized friction pyramid `|f_x| <= mu f_z`, `|f_y| <= mu f_z`.
pub fn pyramid_rows(mu: f64) -> [WrenchRow; 4] {
    [
        [1.0, 0.0, -mu, 0.0, 0.0, 0.0],
        [-1.0, 0.0, -mu, 0.0, 0.0, 0.0],
        [0.0, 1.0, -mu, 0.0, 0.0, 0.0],
        [0.0, -1.0, -mu, 0.0, 0.0, 0.0],
    ]
}

/// The 16 rows of the rectangular contact-wrench cone (module docs) for friction `mu` and the
/// sole's half lengths.
pub fn cwc_rows(mu: f64, sole: &SoleGeometry) -> [WrenchRow; 16] {
    let (x, y) = (sole.half_length, sole.half_width);
    let mut rows = [[0.0; 6]; 16];
    rows[..4].copy_from_slice(&pyramid_rows(mu));
    // CoP in the sole: p_x = -m_y / f_z in [-X, X], p_y = m_x / f_z in [-Y, Y].
    rows[4] = [0.0, 0.0, -y, 1.0, 0.0, 0.0];
    rows[5] = [0.0, 0.0, -y, -1.0, 0.0, 0.0];
    rows[6] = [0.0, 0.0, -x, 0.0, 1.0, 0.0];
    rows[7] = [0.0, 0.0, -x, 0.0, -1.0, 0.0];
    // Yaw torque. m_z >= tau_min, for every sign pair (s1, s2):
    //   -m_z - mu (X+Y) f_z + s1 (Y f_x - mu m_x) + s2 (X f_y - mu m_y) <= 0
    // m_z <= tau_max:
    //    m_z - mu (X+Y) f_z + s1 (Y f_x + mu m_x) + s2 (X f_y + mu m_y) <= 0
    let mut k = 8;
    for s1 in [1.0, -1.0] {
        for s2 in [1.0, -1.0] {
            rows[k] = [s1 * y, s2 * x, -mu * (x + y), -s1 * mu, -s2 * mu, -1.0];
            rows[k + 1] = [s1 * y, s2 * x, -mu * (x + y), s1 * mu, s2 * mu, 1.0];
            k += 2;
        }
    }
    rows
}

/// Which constraints a wrench QP puts on each foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactModel {
    /// Friction coefficient of the pyramid (and of the cone).
    pub mu: f64,
    /// The 16 rows of the contact-wrench cone per foot instead of the 4 of the pyramid.
    pub cone: bool,
    /// `f_z >= f_min` on each normal force (`0` also gives `f_z >= 0`, which the pyramid
    /// implies anyway; `None`: no such constraint).
    pub min_normal_force: Option<f64>,
}

impl Default for ContactModel {
    fn default() -> Self {
        ContactModel {
            mu: DEFAULT_FRICTION,
            cone: false,
            min_normal_force: None,
        }
    }
}

impl ContactModel {
    /// The pyramid with friction `mu`.
    pub fn new(mu: f64) -> Self {
        ContactModel {
            mu,
            ..ContactModel::default()
        }
    }

    /// Rows per foot: 4 (pyramid) or 16 (cone).
    pub fn rows_per_foot(&self) -> usize {
        if self.cone {
            16
        } else {
            4
        }
    }

    /// The rows of one foot (the first [`ContactModel::rows_per_foot`] are used):
    /// `row . F_k <= 0`.
    pub fn foot_rows(&self, sole: &SoleGeometry) -> [WrenchRow; 16] {
        cwc_rows(self.mu, sole)
    }

    /// The worst violation of the friction pyramid by one foot's wrench, in newtons
    /// (`max(|f_x| - mu f_z, |f_y| - mu f_z, -f_z, 0)`).
    pub fn pyramid_violation(&self, f: &[f64]) -> f64 {
        let (fx, fy, fz) = (f[0], f[1], f[2]);
        (fx.abs() - self.mu * fz)
            .max(fy.abs() - self.mu * fz)
            .max(-fz)
            .max(0.0)
    }

    /// The worst violation of the 16 cone rows (newtons for force rows, newton-metres for the
    /// others), 0 if inside.
    pub fn cone_violation(&self, sole: &SoleGeometry, f: &[f64]) -> f64 {
        cwc_rows(self.mu, sole)
            .iter()
            .map(|r| r.iter().zip(f).map(|(a, b)| a * b).sum::<f64>())
            .fold(0.0, f64::max)
    }
}

/// Centre of pressure `(p_x, p_y)` of a sole wrench in the sole frame (`(-m_y / f_z, m_x /
/// f_z)`); `None` when `f_z <= 0`.
pub fn cop(f: &[f64]) -> Option<(f64, f64)> {
    (f[2] > 0.0).then(|| (-f[4] / f[2], f[3] / f[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dot(r: &WrenchRow, f: &[f64; 6]) -> f64 {
        r.iter().zip(f).map(|(a, b)| a * b).sum()
    }

    #[test]
    fn cone_contains_centred_loads_and_excludes_outside_ones() {
        let sole = SoleGeometry::default();
        let rows = cwc_rows(0.5, &sole);
        let inside = [1.0, -2.0, 20.0, 0.2, -0.3, 0.05];
        assert!(rows.iter().all(|r| dot(r, &inside) <= 0.0));
        // CoP outside the sole along x: m_y = -f_z * 0.06 (p_x = 0.06 > 0.05).
        let out = [0.0, 0.0, 10.0, 0.0, -0.6, 0.0];
        assert!(rows.iter().any(|r| dot(r, &out) > 0.0));
        // Too much yaw torque: tau_max = mu (X + Y) f_z = 0.5 * 0.08 * 10 = 0.4.
        let yaw = [0.0, 0.0, 10.0, 0.0, 0.0, 0.41];
        assert!(rows.iter().any(|r| dot(r, &yaw) > 0.0));
        let yaw_ok = [0.0, 0.0, 10.0, 0.0, 0.0, 0.39];
        assert!(rows.iter().all(|r| dot(r, &yaw_ok) <= 0.0));
        // Sliding.
        let slide = [6.0, 0.0, 10.0, 0.0, 0.0, 0.0];
        assert!(rows.iter().any(|r| dot(r, &slide) > 0.0));
    }

    #[test]
    fn yaw_rows_match_the_closed_form() {
        let sole = SoleGeometry::default();
        let (mu, x, y) = (0.5, sole.half_length, sole.half_width);
        let rows = cwc_rows(mu, &sole);
        let f = [1.5, -0.7, 25.0, 0.3, 0.2, 0.0];
        let tau_min =
            -mu * (x + y) * f[2] + (y * f[0] - mu * f[3]).abs() + (x * f[1] - mu * f[4]).abs();
        let tau_max =
            mu * (x + y) * f[2] - (y * f[0] + mu * f[3]).abs() - (x * f[1] + mu * f[4]).abs();
        for (mz, ok) in [
            (tau_min - 1e-6, false),
            (tau_min + 1e-6, true),
            (tau_max - 1e-6, true),
            (tau_max + 1e-6, false),
        ] {
            let w = [f[0], f[1], f[2], f[3], f[4], mz];
            let inside = rows[8..].iter().all(|r| dot(r, &w) <= 0.0);
            assert_eq!(inside, ok, "m_z = {mz}");
        }
    }
}
