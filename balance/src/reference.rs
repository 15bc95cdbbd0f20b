//! The references of the CoM-shift experiment (balance.md sec. 4): a DCM stabilizer for the
//! linear momentum, orientation holding for the angular part, fixed feet and hands.
//!
//! - CoM target: `r_C^des(t) = c_0 + s(t / T) * shift`, `s` the quintic `10 u^3 - 15 u^4 + 6 u^5`
//!   (zero velocity and acceleration at both ends), held after `T`. Defaults: shift
//!   `(0, +35, 0)` mm, `T = 2` s.
//! - DCM: `w = sqrt(g / z_c)` (`z_c` the initial CoM height above the soles), `xi = c + cd / w`,
//!   `xi_ref = c_ref + cd_ref / w`, desired CMP
//!   `r_cmp = xi - xid_ref / w + (k_xi / w)(xi - xi_ref)` (horizontal), so that the DCM error
//!   decays as `exp(-k_xi t)`. Desired contact force: horizontal `m w^2 (c - r_cmp)`, vertical
//!   `m (g + kp_z (z_ref - z) - kd_z zd)`.
//! - Angular: the desired rate of centroidal angular momentum
//!   `I_C (kp_rot log(R_0 R^T) - kd_rot omega)` (world axes), `I_C` the composite rotational
//!   inertia about the CoM (from the base block of `A_B`), `R`, `omega` the base's orientation
//!   and angular velocity.
//! - `F_B^ref`: the contact wrench (force above, moment about the CoM above) moved to the base
//!   origin and expressed in the base frame, the frame of the rows of `A_B` (Pinocchio's
//!   free-flyer); `L_B_dot^ref = F_B^ref - G_B`.
//! - Feet: `a_k = -kp_foot e_k - kd_foot v_k` (LOCAL), `e_k = [R_k^T (p_k - p_k0); log(R_k0^T
//!   R_k)]`, `v_k = J_k qd`: the drift correction of the closed chain.
//! - Hands: `Vd = kp_hand (p_0 - p) - kd_hand v`.
//! - Posture (MO-pinv's self-motion): `kp_posture (theta_0 - theta) - kd_posture thetad`.
//! - Load share: the desired CMP projected on the segment between the sole centres; the
//!   share of the left foot is the projection's parameter from right (0) to left (1).

use crate::controllers::{Inputs, Targets, NJ};
use crate::dynamics::Data;
use crate::spatial::{log3, Force, Se3};
use nalgebra::{Matrix3, SVector, Vector2, Vector3};

/// Gains of the references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// DCM convergence rate `k_xi` [1/s].
    pub k_xi: f64,
    pub kp_z: f64,
    pub kd_z: f64,
    pub kp_rot: f64,
    pub kd_rot: f64,
    pub kp_hand: f64,
    pub kd_hand: f64,
    pub kp_foot: f64,
    pub kd_foot: f64,
    pub kp_posture: f64,
    pub kd_posture: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains {
            k_xi: 5.0,
            kp_z: 100.0,
            kd_z: 20.0,
            kp_rot: 100.0,
            kd_rot: 20.0,
            kp_hand: 100.0,
            kd_hand: 20.0,
            kp_foot: 400.0,
            kd_foot: 40.0,
            kp_posture: 10.0,
            kd_posture: 6.0,
        }
    }
}

/// The CoM motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComShift {
    /// Total displacement [m] (world axes).
    pub shift: Vector3<f64>,
    /// Duration of the quintic [s].
    pub duration: f64,
}

impl Default for ComShift {
    fn default() -> Self {
        ComShift {
            shift: Vector3::new(0.0, 0.035, 0.0),
            duration: 2.0,
        }
    }
}

/// The state the references are computed from, kept for logging.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceState {
    pub com: Vector3<f64>,
    pub com_ref: Vector3<f64>,
    /// Desired CMP (world, horizontal).
    pub cmp: Vector2<f64>,
}

/// The DCM stabilizer and the task references (module docs).
#[derive(Clone, Debug)]
pub struct Reference {
    pub gains: Gains,
    pub motion: ComShift,
    c0: Vector3<f64>,
    r0: Matrix3<f64>,
    feet0: [Se3; 2],
    hands0: [Vector3<f64>; 2],
    theta0: SVector<f64, NJ>,
    omega: f64,
    mass: f64,
    g: f64,
    /// The last state (for logging).
    pub last: ReferenceState,
}

/// Quintic `s(u)`, `s'(u)`, `s''(u)` on `[0, 1]`, constant outside.
fn quintic(u: f64) -> (f64, f64, f64) {
    if u <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if u >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let (u2, u3) = (u * u, u * u * u);
        (
            u3 * (10.0 - 15.0 * u + 6.0 * u2),
            30.0 * u2 * (1.0 - u) * (1.0 - u),
            60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
        )
    }
}

impl Reference {
    /// References around the state in `data` (after [`crate::compute_all`] at the initial
    /// posture `inputs` were filled from).
    pub fn new(data: &Data, inputs: &Inputs, gains: Gains, motion: ComShift, g: f64) -> Self {
        let c0 = data.com();
        let ground =
            0.5 * (data.sole_placement(0).translation.z + data.sole_placement(1).translation.z);
        let zc = c0.z - ground;
        Reference {
            gains,
            motion,
            c0,
            r0: data.body_placement(0).rotation,
            feet0: [*data.sole_placement(0), *data.sole_placement(1)],
            hands0: [data.hand_position(0), data.hand_position(1)],
            theta0: inputs.theta,
            omega: (g / zc).sqrt(),
            mass: data.total_mass(),
            g,
            last: ReferenceState::default(),
        }
    }

    /// The CoM reference at `t`: position, velocity, acceleration.
    pub fn com_reference(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let d = self.motion.duration;
        let (s, sd, sdd) = quintic(t / d);
        let sh = self.motion.shift;
        (self.c0 + sh * s, sh * (sd / d), sh * (sdd / (d * d)))
    }

    /// The final CoM target.
    pub fn com_target(&self) -> Vector3<f64> {
        self.c0 + self.motion.shift
    }

    /// The initial sole placements.
    pub fn feet0(&self) -> &[Se3; 2] {
        &self.feet0
    }

    /// `omega = sqrt(g / z_c)`.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Fills `out` for time `t` from the state in `data` / `inputs`. Allocates nothing.
    pub fn update(&mut self, t: f64, data: &Data, inputs: &Inputs, out: &mut Targets) {
        let gk = &self.gains;
        let w = self.omega;
        let m = self.mass;
        let (c_ref, cd_ref, cdd_ref) = self.com_reference(t);
        let c = data.com();
        let cd = data.com_velocity();
        let xi = c + cd / w;
        let xi_ref = c_ref + cd_ref / w;
        let xid_ref = cd_ref + cdd_ref / w;
        let cmp = xi - xid_ref / w + (xi - xi_ref) * (gk.k_xi / w);
        let force = Vector3::new(
            m * w * w * (c.x - cmp.x),
            m * w * w * (c.y - cmp.y),
            m * (self.g + gk.kp_z * (c_ref.z - c.z) - gk.kd_z * cd.z),
        );

        // Angular: composite rotational inertia about the CoM from A_B's base block.
        let base = data.body_placement(0);
        let hx = inputs.a_b.fixed_view::<3, 3>(3, 0).into_owned(); // m [c_B]x
        let io = inputs.a_b.fixed_view::<3, 3>(3, 3).into_owned();
        let ic_base = io + hx * hx / m;
        let rot = base.rotation;
        let ic = rot * ic_base * rot.transpose();
        let omega_w = rot * inputs.qd.fixed_rows::<3>(3);
        let e_rot = log3(&(self.r0 * rot.transpose()));
        let kdot = ic * (e_rot * gk.kp_rot - omega_w * gk.kd_rot);

        // The contact wrench about the world origin, then at the base in base axes.
        let world = Force::new(force, kdot + c.cross(&force));
        let fb = base.act_inv_force(&world).to_vector();
        out.wrench = fb;
        out.momentum_rate = fb - inputs.g_b;

        // Feet.
        for k in 0..2 {
            let s = data.sole_placement(k);
            let s0 = &self.feet0[k];
            let ep = s.rotation.transpose() * (s.translation - s0.translation);
            let er = log3(&(s0.rotation.transpose() * s.rotation));
            let v = inputs.j_feet.fixed_rows::<6>(6 * k) * inputs.qd;
            for i in 0..3 {
                out.feet_acc[6 * k + i] = -gk.kp_foot * ep[i] - gk.kd_foot * v[i];
                out.feet_acc[6 * k + 3 + i] = -gk.kp_foot * er[i] - gk.kd_foot * v[3 + i];
            }
        }
        // Hands.
        let vh = inputs.j_hands * inputs.qd;
        for k in 0..2 {
            let p = data.hand_position(k);
            for i in 0..3 {
                out.hands_acc[3 * k + i] =
                    gk.kp_hand * (self.hands0[k][i] - p[i]) - gk.kd_hand * vh[3 * k + i];
            }
        }
        // Posture.
        for j in 0..NJ {
            out.posture_acc[j] = gk.kp_posture * (self.theta0[j] - inputs.theta[j])
                - gk.kd_posture * inputs.qd[6 + j];
        }
        // Load share from the CMP projected on the segment right -> left.
        let pr = data.sole_placement(0).translation.xy();
        let pl = data.sole_placement(1).translation.xy();
        let seg = pl - pr;
        let len2 = seg.norm_squared();
        let tt = if len2 > 1e-12 {
            ((cmp.xy() - pr).dot(&seg) / len2).clamp(0.0, 1.0)
        } else {
            0.5
        };
        out.load_share = [1.0 - tt, tt];
        self.last = ReferenceState {
            com: c,
            com_ref: c_ref,
            cmp: cmp.xy(),
        };
    }
}
