//! Spatial (6D) algebra in Pinocchio's conventions.
//!
//! - A rigid placement [`Se3`] `aMb` maps coordinates in frame `b` to frame `a`:
//!   `x_a = R x_b + t`.
//! - A [`Motion`] (twist, spatial velocity or spatial acceleration) is `[linear; angular]`:
//!   the velocity of the point at the frame origin and the angular velocity, both in the
//!   frame's axes.
//! - A [`Force`] (wrench, momentum) is `[force; moment]`, the moment taken about the frame
//!   origin, both in the frame's axes.
//! - An [`Inertia`] is stored about the frame origin as (mass `m`, first moment `h = m c`,
//!   rotational inertia `I_o` about the origin), so that inertias expressed in one frame add.
//!
//! Spatial accelerations are Featherstone's (the time derivative of the spatial velocity in a
//! fixed frame); the *classical* acceleration of a point adds `omega x v`.

use core::ops::{Add, AddAssign, Mul, Neg, Sub};
use nalgebra::{Matrix3, UnitQuaternion, Vector3, Vector6};

/// A rigid placement `aMb`: rotation and translation of frame `b` in frame `a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation: columns are the axes of `b` in `a`.
    pub rotation: Matrix3<f64>,
    /// Position of the origin of `b` in `a`.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity placement.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A placement from its parts.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// `self * other`: `aMb * bMc = aMc`.
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// `aMb^-1 = bMa`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// `self^-1 * other`: `aMb^-1 * aMc = bMc`.
    #[inline]
    pub fn inv_compose(&self, other: &Se3) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 {
            rotation: rt * other.rotation,
            translation: rt * (other.translation - self.translation),
        }
    }

    /// Maps a point from `b` to `a` coordinates.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Expresses a motion given in `b` in frame `a` (the adjoint `aXb`).
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// Expresses a motion given in `a` in frame `b` (`bXa`).
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion {
            linear: rt * (m.linear - self.translation.cross(&m.angular)),
            angular: rt * m.angular,
        }
    }

    /// Expresses a force given in `b` in frame `a` (`aXb^*`).
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }

    /// Expresses a force given in `a` in frame `b` (`bXa^*`).
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        let rt = self.rotation.transpose();
        Force {
            linear: rt * f.linear,
            angular: rt * (f.angular - self.translation.cross(&f.linear)),
        }
    }
}

/// A spatial motion vector `[linear; angular]` (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear part: velocity (or acceleration) of the point at the frame origin.
    pub linear: Vector3<f64>,
    /// Angular part.
    pub angular: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self::default()
    }

    /// A motion from its parts.
    #[inline]
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// From a 6-vector `[linear; angular]`.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            linear: v.fixed_rows::<3>(0).into_owned(),
            angular: v.fixed_rows::<3>(3).into_owned(),
        }
    }

    /// As a 6-vector `[linear; angular]`.
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }

    /// The motion cross product `self x m` (spatial velocity acting on a motion).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// The force cross product `self x* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.linear.cross(&f.linear) + self.angular.cross(&f.angular),
        }
    }

    /// The power pairing `m . f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

impl Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion::new(self.linear + o.linear, self.angular + o.angular)
    }
}

impl Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion::new(self.linear - o.linear, self.angular - o.angular)
    }
}

impl Neg for Motion {
    type Output = Motion;
    #[inline]
    fn neg(self) -> Motion {
        Motion::new(-self.linear, -self.angular)
    }
}

impl Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion::new(self.linear * s, self.angular * s)
    }
}

impl AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

/// A spatial force vector `[force; moment]` (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// The force (or linear momentum).
    pub linear: Vector3<f64>,
    /// The moment about the frame origin (or angular momentum about it).
    pub angular: Vector3<f64>,
}

impl Force {
    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Self::default()
    }

    /// A force from its parts.
    #[inline]
    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Self { linear, angular }
    }

    /// As a 6-vector `[force; moment]`.
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.linear.x,
            self.linear.y,
            self.linear.z,
            self.angular.x,
            self.angular.y,
            self.angular.z,
        )
    }
}

impl Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force::new(self.linear + o.linear, self.angular + o.angular)
    }
}

impl Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force::new(self.linear - o.linear, self.angular - o.angular)
    }
}

impl AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

/// A rigid-body spatial inertia about a frame origin: mass, first moment `h = m c`
/// and rotational inertia `I_o` about the origin (not about the centre of mass).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` (kg m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (kg m^2).
    pub rotational: Matrix3<f64>,
}

/// `|x|^2 I - x x^T`, the parallel-axis term per unit mass.
#[inline]
fn parallel_axis(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_diagonal_element(x.norm_squared()) - x * x.transpose()
}

impl Inertia {
    /// The zero inertia.
    pub fn zero() -> Self {
        Self::default()
    }

    /// From mass, centre of mass and rotational inertia about the centre of mass.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_about_com: Matrix3<f64>) -> Self {
        Self {
            mass,
            first_moment: com * mass,
            rotational: inertia_about_com + parallel_axis(&com) * mass,
        }
    }

    /// Centre of mass (the origin if the mass is zero).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        if self.mass > 0.0 {
            let c = self.com();
            self.rotational - parallel_axis(&c) * self.mass
        } else {
            self.rotational
        }
    }

    /// This inertia (given in frame `b`) expressed in frame `a`, for `aMb = m`.
    #[inline]
    pub fn transformed(&self, m: &Se3) -> Inertia {
        let r = &m.rotation;
        let t = &m.translation;
        let h = r * self.first_moment;
        // I_a = R I_b R^T + (shift of origin) ; with c_b = h/m the parallel-axis identity
        // gives I_a = R I_b R^T + m S(t) + S2(t, R h) where S2 is the mixed term.
        let rot = r * self.rotational * r.transpose();
        let mixed =
            Matrix3::from_diagonal_element(2.0 * t.dot(&h)) - t * h.transpose() - h * t.transpose();
        Inertia {
            mass: self.mass,
            first_moment: h + t * self.mass,
            rotational: rot + parallel_axis(t) * self.mass + mixed,
        }
    }

    /// The momentum `I v` of a body with this inertia moving with spatial velocity `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        let h = &self.first_moment;
        Force {
            linear: v.linear * self.mass - h.cross(&v.angular),
            angular: self.rotational * v.angular + h.cross(&v.linear),
        }
    }

    /// The 6x6 matrix of this inertia, `[linear; angular]` ordering.
    pub fn to_matrix(&self) -> nalgebra::Matrix6<f64> {
        let mut out = nalgebra::Matrix6::zeros();
        let hx = skew(&self.first_moment);
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::from_diagonal_element(self.mass));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hx));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotational);
        out
    }
}

/// A rigid-body inertia given by mass, centre of mass and rotational inertia about the
/// centre of mass: the cheapest form to move to another frame ([`CentralInertia::placed`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CentralInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass (symmetric).
    pub about_com: Matrix3<f64>,
}

impl CentralInertia {
    /// From an [`Inertia`] about a frame origin.
    pub fn from_inertia(i: &Inertia) -> Self {
        Self {
            mass: i.mass,
            com: i.com(),
            about_com: i.inertia_about_com(),
        }
    }

    /// This inertia (given in frame `b`) as an [`Inertia`] about the origin of frame `a`, in
    /// `a`'s axes, for `aMb = m`. Equal to `Inertia::from(self).transformed(m)`, cheaper.
    #[inline]
    pub fn placed(&self, m: &Se3) -> Inertia {
        let r = &m.rotation;
        let c = r * self.com + m.translation;
        let ri = r * self.about_com;
        let mut rot = Matrix3::zeros();
        let mc2 = self.mass * c.norm_squared();
        for i in 0..3 {
            for j in i..3 {
                let mut v =
                    ri[(i, 0)] * r[(j, 0)] + ri[(i, 1)] * r[(j, 1)] + ri[(i, 2)] * r[(j, 2)];
                v -= self.mass * c[i] * c[j];
                if i == j {
                    v += mc2;
                }
                rot[(i, j)] = v;
                rot[(j, i)] = v;
            }
        }
        Inertia {
            mass: self.mass,
            first_moment: c * self.mass,
            rotational: rot,
        }
    }
}

impl Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// The skew-symmetric matrix `[x]` with `[x] y = x cross y`.
#[inline]
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Rotation about a unit `axis` by `angle` (Rodrigues).
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// URDF roll-pitch-yaw to a rotation matrix: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    axis_angle(&Vector3::z(), yaw)
        * axis_angle(&Vector3::y(), pitch)
        * axis_angle(&Vector3::x(), roll)
}

/// The SO(3) exponential: the rotation by `|w|` about `w / |w|`.
pub fn exp3(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let k = skew(w);
    let (a, b) = if theta2 < 1e-12 {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        let theta = theta2.sqrt();
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    Matrix3::identity() + k * a + k * k * b
}

/// The SO(3) logarithm: the rotation vector `w` with `exp3(w) = r`, `|w| <= pi`.
pub fn log3(r: &Matrix3<f64>) -> Vector3<f64> {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(*r);
    UnitQuaternion::from_rotation_matrix(&rot).scaled_axis()
}

/// `V(w)` of the SE(3) exponential: `p = V(w) v`.
fn se3_v(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let k = skew(w);
    let (b, c) = if theta2 < 1e-10 {
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        let theta = theta2.sqrt();
        (
            (1.0 - theta.cos()) / theta2,
            (theta - theta.sin()) / (theta2 * theta),
        )
    };
    Matrix3::identity() + k * b + k * k * c
}

/// The SE(3) exponential of a twist `[v; w]` (linear first): the placement reached after
/// moving for unit time with constant body twist `xi`.
pub fn exp6(xi: &Motion) -> Se3 {
    Se3 {
        rotation: exp3(&xi.angular),
        translation: se3_v(&xi.angular) * xi.linear,
    }
}

/// The SE(3) logarithm: the twist `xi` (linear first) with `exp6(xi) = m`.
pub fn log6(m: &Se3) -> Motion {
    let w = log3(&m.rotation);
    let theta2 = w.norm_squared();
    let k = skew(&w);
    let c = if theta2 < 1e-10 {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        let theta = theta2.sqrt();
        (1.0 - theta * theta.sin() / (2.0 * (1.0 - theta.cos()))) / theta2
    };
    let v_inv = Matrix3::identity() - k * 0.5 + k * k * c;
    Motion {
        linear: v_inv * m.translation,
        angular: w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_se3() -> Se3 {
        Se3::new(
            exp3(&Vector3::new(0.3, -0.7, 1.1)),
            Vector3::new(0.2, -0.4, 0.9),
        )
    }

    #[test]
    fn exp_log_roundtrip() {
        let xi = Motion::new(Vector3::new(0.1, -0.3, 0.5), Vector3::new(0.4, 0.2, -1.3));
        let back = log6(&exp6(&xi));
        assert!((back.linear - xi.linear).norm() < 1e-12);
        assert!((back.angular - xi.angular).norm() < 1e-12);
        let small = Motion::new(Vector3::new(1e-3, 2e-3, 0.0), Vector3::new(1e-7, 0.0, 2e-7));
        let back = log6(&exp6(&small));
        assert!((back.to_vector() - small.to_vector()).norm() < 1e-15);
    }

    #[test]
    fn actions_are_consistent() {
        let m = sample_se3();
        let v = Motion::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(-0.5, 0.1, 0.7));
        let f = Force::new(Vector3::new(0.3, -1.0, 2.0), Vector3::new(0.2, 0.0, -0.4));
        // Power is frame invariant.
        let p1 = m.act_motion(&v).dot(&m.act_force(&f));
        assert!((p1 - v.dot(&f)).abs() < 1e-12);
        let back = m.act_inv_motion(&m.act_motion(&v));
        assert!((back.to_vector() - v.to_vector()).norm() < 1e-12);
        let back = m.act_inv_force(&m.act_force(&f));
        assert!((back.to_vector() - f.to_vector()).norm() < 1e-12);
        let c = m.compose(&m.inverse());
        assert!((c.rotation - Matrix3::identity()).norm() < 1e-12);
        assert!(c.translation.norm() < 1e-12);
    }

    #[test]
    fn inertia_transform_matches_matrix_form() {
        let body = Inertia::from_com(
            1.3,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, -0.002, 0.0, -0.002, 0.01),
        );
        let m = sample_se3();
        let v_a = Motion::new(Vector3::new(0.3, 0.1, -0.2), Vector3::new(1.0, -2.0, 0.5));
        // Momentum computed in b then mapped to a equals the a-frame inertia times v_a.
        let v_b = m.act_inv_motion(&v_a);
        let h_a1 = m.act_force(&body.mul_motion(&v_b));
        let h_a2 = body.transformed(&m).mul_motion(&v_a);
        assert!((h_a1.to_vector() - h_a2.to_vector()).norm() < 1e-12);
        let back = body.transformed(&m).transformed(&m.inverse());
        assert!((back.rotational - body.rotational).norm() < 1e-12);
        assert!((back.inertia_about_com() - body.inertia_about_com()).norm() < 1e-12);
        let placed = CentralInertia::from_inertia(&body).placed(&m);
        let direct = body.transformed(&m);
        assert!((placed.rotational - direct.rotational).norm() < 1e-12);
        assert!((placed.first_moment - direct.first_moment).norm() < 1e-12);
        // Matrix form agrees with mul_motion.
        let mv = body.to_matrix() * v_b.to_vector();
        assert!((mv - body.mul_motion(&v_b).to_vector()).norm() < 1e-12);
    }
}
