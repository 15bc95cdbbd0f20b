//! The references a control loop gives the [`crate::BalanceController`] ([`References`]), the
//! stabilizer that turns them and the state into what the controllers are asked for
//! ([`Stabilizer`] -> [`Targets`]), and the CoM motion of the experiment ([`ComShift`]).
//!
//! - Linear momentum from the divergent component of motion (DCM): `w = sqrt(g / z_c)` (`z_c`
//!   the CoM reference's height above the feet references), `xi = c + cd / w`,
//!   `xi_ref = c_ref + cd_ref / w`, desired CMP
//!   `r_cmp = xi - xid_ref / w + (k_xi / w)(xi - xi_ref)` (horizontal), so that the DCM error
//!   decays as `exp(-k_xi t)`. Desired contact force: horizontal `m w^2 (c - r_cmp)`, vertical
//!   `m (g + kp_z (z_ref - z) - kd_z zd)`.
//! - Angular: the desired rate of centroidal angular momentum
//!   `I_C (kp_rot log(R_ref R^T) - kd_rot omega)` (world axes), `I_C` the composite rotational
//!   inertia about the CoM (from the base block of `A_B`), `R`, `omega` the base's orientation
//!   and angular velocity.
//! - `F_B^ref`: the contact wrench (force above, moment about the CoM above) moved to the base
//!   origin and expressed in the base frame, the frame of the rows of `A_B` (Pinocchio's
//!   free-flyer); `L_B_dot^ref = F_B^ref - G_B`.
//! - Feet: `a_k = -kp_foot e_k - kd_foot v_k` (LOCAL), `e_k = [R_k^T (p_k - p_k,ref);
//!   log(R_k,ref^T R_k)]`, `v_k = J_k qd`: the drift correction of the closed chain.
//! - Hands: `Vd = a_ref + kp_hand (p_ref - p) + kd_hand (v_ref - v)`.
//! - Posture (MO-pinv's self-motion): `kp_posture (theta_ref - theta) - kd_posture thetad`.
//! - Load share: the desired CMP projected on the segment between the sole centres; the
//!   share of the left foot is the projection's parameter from right (0) to left (1).

use crate::controllers::{Inputs, Targets};
use crate::spatial::{log3, Force, Se3};
use nalgebra::{DVector, Matrix3, Vector2, Vector3};

/// Gains of the references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// DCM convergence rate `k_xi` (1/s).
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

/// The state the targets were computed from, kept for logging.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReferenceState {
    /// The CoM.
    pub com: Vector3<f64>,
    /// The CoM reference.
    pub com_ref: Vector3<f64>,
    /// Desired CMP (world, horizontal).
    pub cmp: Vector2<f64>,
}

/// The CoM motion of the experiment: a quintic from `c_0` to `c_0 + shift` over
/// `duration`, then held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComShift {
    /// Total displacement (m) (world axes).
    pub shift: Vector3<f64>,
    /// Duration of the quintic (s).
    pub duration: f64,
}

impl Default for ComShift {
    /// The paper's `(0, +35, 0)` mm over 2 s.
    fn default() -> Self {
        ComShift {
            shift: Vector3::new(0.0, 0.035, 0.0),
            duration: 2.0,
        }
    }
}

impl ComShift {
    /// Position, velocity and acceleration at `t` from `c0`.
    pub fn at(&self, c0: &Vector3<f64>, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let d = self.duration;
        let (s, sd, sdd) = quintic(t / d);
        let sh = self.shift;
        (c0 + sh * s, sh * (sd / d), sh * (sdd / (d * d)))
    }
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

/// What a control loop asks of the robot at one tick (module docs): where the CoM should be
/// (with its velocity and acceleration), the base's orientation, where the soles stand, where
/// the hands should be, and a posture for the remaining freedom.
#[derive(Clone, Debug, PartialEq)]
pub struct References {
    /// CoM position (world).
    pub com: Vector3<f64>,
    /// CoM velocity (world).
    pub com_velocity: Vector3<f64>,
    /// CoM acceleration (world).
    pub com_acceleration: Vector3<f64>,
    /// Base orientation (world).
    pub base_rotation: Matrix3<f64>,
    /// Sole placements (right, left; world): the contacts to hold.
    pub feet: [Se3; 2],
    /// Hand point positions (right, left; world).
    pub hands: [Vector3<f64>; 2],
    /// Hand point velocities (world).
    pub hand_velocities: [Vector3<f64>; 2],
    /// Hand point accelerations (world).
    pub hand_accelerations: [Vector3<f64>; 2],
    /// Joint angles for the self-motion, in velocity-column order (`posture[c - 6]`).
    pub posture: DVector<f64>,
}

impl References {
    /// The state in `inputs` held: its CoM, base orientation, soles, hands and joint angles,
    /// at rest.
    pub fn hold(inputs: &Inputs) -> References {
        References {
            com: inputs.com,
            com_velocity: Vector3::zeros(),
            com_acceleration: Vector3::zeros(),
            base_rotation: inputs.base.rotation,
            feet: inputs.feet,
            hands: inputs.hands,
            hand_velocities: [Vector3::zeros(); 2],
            hand_accelerations: [Vector3::zeros(); 2],
            posture: inputs.theta.clone(),
        }
    }

    /// Whether every entry is finite and the CoM is above the feet.
    pub fn is_valid(&self) -> bool {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        finite(self.com.as_slice())
            && finite(self.com_velocity.as_slice())
            && finite(self.com_acceleration.as_slice())
            && finite(self.base_rotation.as_slice())
            && self
                .feet
                .iter()
                .all(|f| finite(f.rotation.as_slice()) && finite(f.translation.as_slice()))
            && (0..2).all(|k| {
                finite(self.hands[k].as_slice())
                    && finite(self.hand_velocities[k].as_slice())
                    && finite(self.hand_accelerations[k].as_slice())
            })
            && finite(self.posture.as_slice())
            && self.com_height() > 0.0
    }

    /// The CoM reference's height above the mean of the soles' references.
    pub fn com_height(&self) -> f64 {
        self.com.z - 0.5 * (self.feet[0].translation.z + self.feet[1].translation.z)
    }
}

/// The DCM stabilizer and the task references (module docs).
#[derive(Clone, Debug, Default)]
pub struct Stabilizer {
    /// The gains.
    pub gains: Gains,
    /// The last step's CoM, CoM reference and desired CMP (for logging).
    pub last: ReferenceState,
}

impl Stabilizer {
    /// A stabilizer with these gains.
    pub fn new(gains: Gains) -> Self {
        Stabilizer {
            gains,
            last: ReferenceState::default(),
        }
    }

    /// Fills `out` from the references and the state in `inputs` (filled for this step).
    /// Allocates nothing. `refs` must be valid ([`References::is_valid`]).
    pub fn update(&mut self, refs: &References, inputs: &Inputs, out: &mut Targets) {
        let gk = &self.gains;
        let g = inputs.g;
        let w = (g / refs.com_height()).sqrt();
        let m = inputs.mass;
        let (c_ref, cd_ref, cdd_ref) = (refs.com, refs.com_velocity, refs.com_acceleration);
        let c = inputs.com;
        let cd = inputs.com_velocity;
        let xi = c + cd / w;
        let xi_ref = c_ref + cd_ref / w;
        let xid_ref = cd_ref + cdd_ref / w;
        let cmp = xi - xid_ref / w + (xi - xi_ref) * (gk.k_xi / w);
        let force = Vector3::new(
            m * w * w * (c.x - cmp.x),
            m * w * w * (c.y - cmp.y),
            m * (g + gk.kp_z * (c_ref.z - c.z) - gk.kd_z * cd.z),
        );

        // Angular: composite rotational inertia about the CoM from A_B's base block.
        let base = &inputs.base;
        let hx = inputs.a_b.fixed_view::<3, 3>(3, 0).into_owned(); // m [c_B]x
        let io = inputs.a_b.fixed_view::<3, 3>(3, 3).into_owned();
        let ic_base = io + hx * hx / m;
        let rot = base.rotation;
        let ic = rot * ic_base * rot.transpose();
        let omega_w = rot * inputs.qd.fixed_rows::<3>(3);
        let e_rot = log3(&(refs.base_rotation * rot.transpose()));
        let kdot = ic * (e_rot * gk.kp_rot - omega_w * gk.kd_rot);

        // The contact wrench about the world origin, then at the base in base axes.
        let world = Force::new(force, kdot + c.cross(&force));
        let fb = base.act_inv_force(&world).to_vector();
        out.wrench = fb;
        out.momentum_rate = fb - inputs.g_b;

        // Feet.
        for k in 0..2 {
            let s = &inputs.feet[k];
            let s0 = &refs.feet[k];
            let ep = s.rotation.transpose() * (s.translation - s0.translation);
            let er = log3(&(s0.rotation.transpose() * s.rotation));
            let v = velocity6(&inputs.j_feet[k], &inputs.qd);
            for i in 0..3 {
                out.feet_acc[k][i] = -gk.kp_foot * ep[i] - gk.kd_foot * v[i];
                out.feet_acc[k][3 + i] = -gk.kp_foot * er[i] - gk.kd_foot * v[3 + i];
            }
        }
        // Hands.
        for k in 0..2 {
            let p = inputs.hands[k];
            let v = velocity3(&inputs.j_hands[k], &inputs.qd);
            for i in 0..3 {
                out.hands_acc[3 * k + i] = refs.hand_accelerations[k][i]
                    + gk.kp_hand * (refs.hands[k][i] - p[i])
                    + gk.kd_hand * (refs.hand_velocities[k][i] - v[i]);
            }
        }
        // Posture.
        for j in 0..out.posture_acc.len() {
            out.posture_acc[j] = gk.kp_posture * (refs.posture[j] - inputs.theta[j])
                - gk.kd_posture * inputs.qd[6 + j];
        }
        // Load share from the CMP projected on the segment right -> left.
        let pr = inputs.feet[0].translation.xy();
        let pl = inputs.feet[1].translation.xy();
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

/// `J qd` for a 6-row Jacobian, without allocating.
fn velocity6(j: &nalgebra::Matrix6xX<f64>, qd: &DVector<f64>) -> nalgebra::Vector6<f64> {
    let mut v = nalgebra::Vector6::zeros();
    for (c, &x) in qd.iter().enumerate() {
        if x != 0.0 {
            v += j.fixed_view::<6, 1>(0, c) * x;
        }
    }
    v
}

/// `J qd` for a 3-row Jacobian, without allocating.
fn velocity3(j: &nalgebra::Matrix3xX<f64>, qd: &DVector<f64>) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    for (c, &x) in qd.iter().enumerate() {
        if x != 0.0 {
            v += j.fixed_view::<3, 1>(0, c) * x;
        }
    }
    v
}
