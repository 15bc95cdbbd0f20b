"""The balance controllers in the MuJoCo physics engine (``pip install qp-dual[sim]``).

``python -m qp_dual.sim --row R [--robot FILE.toml] [--push-sweep] [--duration S] --json OUT``
runs the Table 3 experiment, the 35 mm sideways CoM shift over 2 s held to 3 s, on a
physical robot instead of integrating the commanded accelerations:

- The model: the robot's URDF loaded by MuJoCo (``MjSpec``) with a free joint on its root
  link, a floor, and on each sole frame a collision box of the sole's size (density 0: the
  mass stays the URDF's), friction 1, a 1 ms time step and the ``implicitfast`` integrator.
  Only the soles collide (the shipped URDFs have no collision geometry). The joints keep the
  URDF's position limits and, as actuator force limits, its ``effort``.
- Control at 1 kHz, every step on the simulator's state (``q``, ``qd``), converted to the
  controller's coordinates (Pinocchio's: base twist in the base frame).
- Rows 6 and 7 (torque control): ``tau`` goes to motor actuators.
- Rows 1-5 (position control): the commanded accelerations are integrated into joint
  position and velocity commands (``qd_cmd += qdd dt``, ``q_cmd += qd_cmd dt``, as a
  position-controlled robot's controller does), which stiff PD servos (MuJoCo position and
  velocity actuators, ``kp``, ``kv``) track.
- Measured: whether the robot fell (the base below 70 % of its initial height, or a QP
  without solution), the CoM error at the end, each sole's largest slip and tilt, and
  MuJoCo's contact wrench on each sole (from its contact forces, in the sole frame about the
  sole centre, as the controllers' ``F``) against the controller's.
- ``--push-sweep``: a lateral impulse on the base at t = 1 s (over 10 ms, along +y, the
  direction of the shift), increased until the robot falls; ``max_push_survived_ns``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from . import Controller, ControllerError, Robot

try:
    import mujoco
except ImportError as e:  # pragma: no cover - depends on the extra
    raise ImportError(
        "qp_dual.sim needs MuJoCo: pip install 'qp-dual[sim]' (or pip install mujoco)"
    ) from e

TIMESTEP = 1e-3
FRICTION = 1.0
SOLE_THICKNESS = 0.006
# Position servos of rows 1-5 (N m/rad, N m s/rad): stiff for a 6 kg robot.
KP = 300.0
KV = 3.0
# The position servos' reflected rotor inertia (kg m^2 per hinge) in rows 1-5. Without it
# the stiff servos on these small links make the position rows oscillate (README, the
# MuJoCo section); the torque rows have none, as the controllers' model.
SERVO_ARMATURE = 1e-3
PUSH_DURATION = 0.01
# Before t = 0 the robot, put down with its soles just touching, stands this long under
# the same controller and references (MuJoCo's soft contacts need some penetration to
# carry the weight); the experiment and its measurements start after it.
SETTLE = 0.2
# Contact: "stiff" (solref time constant 5 ms, the no-slip solver against the soft
# constraints' creep) or "default" (MuJoCo's: 20 ms, creep allowed).
CONTACTS = ("stiff", "default")


def _quat_to_matrix(w, x, y, z):
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _rotation_angle(r):
    return math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(r) - 1.0))))


class MujocoRobot:
    """A robot of ``qp_dual.Robot`` in MuJoCo, with the state and contact conversions.

    ``control`` is ``"torque"`` (motor actuators) or ``"position"`` (PD servos: one position
    and one velocity actuator per joint). ``armature`` (kg m^2) is added to every hinge; the
    controllers' model has none, so keep it 0 for the torque rows (the default).
    """

    def __init__(self, robot: Robot, control: str = "torque", armature: float = 0.0,
                 kp: float = KP, kv: float = KV, friction: float = FRICTION,
                 contact: str = "stiff"):
        if control not in ("torque", "position"):
            raise ValueError(f"control is 'torque' or 'position', not {control!r}")
        if contact not in CONTACTS:
            raise ValueError(f"contact is one of {CONTACTS}, not {contact!r}")
        self.robot = robot
        self.control = control
        spec = mujoco.MjSpec.from_string(robot.urdf)
        spec.option.timestep = TIMESTEP
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        solref = [0.02, 1.0]
        if contact == "stiff":
            spec.option.noslip_iterations = 10
            solref = [0.005, 1.0]
        root = spec.worldbody.first_body()
        root.add_freejoint()
        # Collision classes: the floor (contype 0, conaffinity 1) meets the soles
        # (contype 1, conaffinity 0); nothing else collides.
        spec.worldbody.add_geom(
            name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10, 10, 0.1],
            contype=0, conaffinity=1, friction=[friction, 0.005, 0.0001], solref=solref,
        )
        length, width = robot.sole
        self.sole_geoms = []
        for k, frame in enumerate(robot.feet):
            body = spec.body(frame)
            if body is None:
                raise ValueError(f"the sole frame {frame!r} is not a link of the URDF")
            name = f"sole_box_{k}"
            body.add_geom(
                name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.5 * length, 0.5 * width, 0.5 * SOLE_THICKNESS],
                pos=[0, 0, 0.5 * SOLE_THICKNESS], density=0, contype=1, conaffinity=0,
                friction=[friction, 0.005, 0.0001], solref=solref,
            )
            self.sole_geoms.append(name)
        names = robot.joint_names
        for j in spec.joints:
            if j.type == mujoco.mjtJoint.mjJNT_HINGE:
                j.armature = armature
        for name in names:
            if control == "torque":
                a = spec.add_actuator(name=f"motor_{name}", target=name,
                                      trntype=mujoco.mjtTrn.mjTRN_JOINT)
                a.gainprm[0] = 1.0
                a.ctrllimited = False
            else:
                a = spec.add_actuator(name=f"pos_{name}", target=name,
                                      trntype=mujoco.mjtTrn.mjTRN_JOINT)
                a.set_to_position(kp=kp)
                v = spec.add_actuator(name=f"vel_{name}", target=name,
                                      trntype=mujoco.mjtTrn.mjTRN_JOINT)
                v.set_to_velocity(kv=kv)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.nj = len(names)
        self.qadr = np.array([m.jnt_qposadr[m.joint(n).id] for n in names])
        self.vadr = np.array([m.jnt_dofadr[m.joint(n).id] for n in names])
        self.root_body = m.body(root.name).id
        self.sole_geom_ids = [m.geom(n).id for n in self.sole_geoms]
        self.floor_id = m.geom("floor").id
        self.set_state(robot.posture, np.zeros(robot.nv))

    # --- state -----------------------------------------------------------------------

    def set_state(self, q, qd):
        """Sets MuJoCo's state from the controller's coordinates."""
        d = self.data
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        d.qpos[0:3] = q[0:3]
        d.qpos[3:7] = [q[6], q[3], q[4], q[5]]
        d.qpos[self.qadr] = q[7:]
        r = _quat_to_matrix(q[6], q[3], q[4], q[5])
        d.qvel[0:3] = r @ qd[0:3]
        d.qvel[3:6] = qd[3:6]
        d.qvel[self.vadr] = qd[6:]
        mujoco.mj_forward(self.model, d)

    def state(self):
        """The simulator's state as the controller's ``(q, qd)``: quaternion ``[x, y, z,
        w]`` last in the base part, the base's linear velocity in the base frame."""
        d = self.data
        w, x, y, z = d.qpos[3:7]
        n = math.sqrt(w * w + x * x + y * y + z * z)
        w, x, y, z = w / n, x / n, y / n, z / n
        q = np.empty(7 + self.nj)
        q[0:3] = d.qpos[0:3]
        q[3:7] = [x, y, z, w]
        q[7:] = d.qpos[self.qadr]
        r = _quat_to_matrix(w, x, y, z)
        qd = np.empty(6 + self.nj)
        qd[0:3] = r.T @ d.qvel[0:3]
        qd[3:6] = d.qvel[3:6]
        qd[6:] = d.qvel[self.vadr]
        return q, qd

    def com(self):
        return self.data.subtree_com[self.root_body].copy()

    def base_height(self):
        return float(self.data.xpos[self.root_body][2])

    def sole_frame(self, k):
        """Sole frame ``k``'s world placement ``(R, p)`` (the box's bottom face centre)."""
        g = self.sole_geom_ids[k]
        r = self.data.geom_xmat[g].reshape(3, 3).copy()
        p = self.data.geom_xpos[g] - r[:, 2] * (0.5 * SOLE_THICKNESS)
        return r, p

    # --- contact ---------------------------------------------------------------------

    def sole_wrenches(self):
        """MuJoCo's contact wrench on each sole, in the controllers' convention: the
        ground's action on the foot, ``[force; moment]`` in the sole frame about its
        centre (12 entries, right then left), from the contacts of the last step."""
        m, d = self.model, self.data
        out = np.zeros(12)
        frames = [self.sole_frame(k) for k in range(2)]
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            geoms = (c.geom1, c.geom2)
            if self.floor_id not in geoms:
                continue
            other = c.geom2 if c.geom1 == self.floor_id else c.geom1
            if other not in self.sole_geom_ids:
                continue
            k = self.sole_geom_ids.index(other)
            mujoco.mj_contactForce(m, d, i, f6)
            frame = c.frame.reshape(3, 3)  # rows: normal, tangents (world)
            f_world = frame.T @ f6[0:3]  # the force of geom1 on geom2
            if c.geom2 != other:
                f_world = -f_world
            torque_world = frame.T @ f6[3:6]
            if c.geom2 != other:
                torque_world = -torque_world
            r, p = frames[k]
            moment = np.cross(c.pos - p, f_world) + torque_world
            out[6 * k:6 * k + 3] += r.T @ f_world
            out[6 * k + 3:6 * k + 6] += r.T @ moment
        return out

    def floor_contact_elsewhere(self):
        """Whether anything but a sole touches the floor."""
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            if self.floor_id in (c.geom1, c.geom2):
                other = c.geom2 if c.geom1 == self.floor_id else c.geom1
                if other not in self.sole_geom_ids:
                    return True
        return False


def run(robot: Robot, row: int, duration: float = 3.0, push_ns: float = 0.0,
        push_time: float = 1.0, armature: float | None = None, kp: float = KP,
        kv: float = KV, contact: str = "stiff", settle: float = SETTLE,
        record: bool = False) -> dict:
    """One MuJoCo run of ``row`` over the CoM shift; returns the measurements (module
    docs). ``push_ns`` is a lateral impulse on the base at ``push_time``; ``armature``
    defaults to 0 in the torque rows and ``SERVO_ARMATURE`` in the position rows."""
    controller = Controller(robot, row)
    control = "torque" if controller.torque_controlled else "position"
    if armature is None:
        armature = 0.0 if control == "torque" else SERVO_ARMATURE
    sim = MujocoRobot(robot, control=control, armature=armature, kp=kp, kv=kv,
                      contact=contact)
    m, d = sim.model, sim.data
    q, qd = sim.state()
    references = controller.hold(q)
    com0 = references.com.copy()
    shift = np.array([0.0, robot.shift, 0.0])
    base0 = sim.base_height()
    nj = sim.nj
    q_cmd = q[7:].copy()
    qd_cmd = np.zeros(nj)
    settle_steps = int(round(settle / TIMESTEP))
    feet_start = [sim.sole_frame(k) for k in range(2)]
    error = None
    for _ in range(settle_steps):
        q, qd = sim.state()
        try:
            qdd, _, tau = controller.step(q, qd, references)
        except ControllerError as e:
            error = f"while settling: {e}"
            break
        if control == "torque":
            d.ctrl[:] = tau
        else:
            qd_cmd += qdd[6:] * TIMESTEP
            q_cmd += qd_cmd * TIMESTEP
            d.ctrl[0:2 * nj:2] = q_cmd
            d.ctrl[1:2 * nj:2] = qd_cmd
        mujoco.mj_step(m, d)
    feet0 = [sim.sole_frame(k) for k in range(2)]
    settle_slip = max(float(np.linalg.norm((feet0[k][1] - feet_start[k][1])[:2]))
                      for k in range(2))
    settle_tilt = max(_rotation_angle(feet_start[k][0].T @ feet0[k][0]) for k in range(2))
    steps = int(round(duration / TIMESTEP)) if error is None else 0
    slip = np.zeros(2)
    tilt = np.zeros(2)
    force_err = np.zeros(2)
    moment_err = np.zeros(2)
    force_err_sq = np.zeros(2)
    residual = 0.0
    tau_violation = 0.0
    tau_max = np.zeros(nj)
    step_times = []
    fell = error is not None
    fall_time = 0.0 if fell else None
    trace = [] if record else None
    body = sim.root_body
    push_steps = int(round(PUSH_DURATION / TIMESTEP))
    push_start = int(round(push_time / TIMESTEP))
    effort = robot.effort
    for k in range(steps):
        t = k * TIMESTEP
        q, qd = sim.state()
        references.set_com_shift(com0, t, shift)
        t0 = time.perf_counter()
        try:
            qdd, wrench, tau = controller.step(q, qd, references)
        except ControllerError as e:
            fell, fall_time, error = True, t, str(e)
            break
        step_times.append(time.perf_counter() - t0)
        residual = max(residual, controller.dynamics_residual)
        tau_max = np.maximum(tau_max, np.abs(tau))
        if control == "torque":
            tau_violation = max(tau_violation, float(np.max(np.abs(tau) - effort)))
            d.ctrl[:] = tau
        else:
            qd_cmd += qdd[6:] * TIMESTEP
            q_cmd += qd_cmd * TIMESTEP
            d.ctrl[0:2 * nj:2] = q_cmd
            d.ctrl[1:2 * nj:2] = qd_cmd
        d.xfrc_applied[body, :] = 0.0
        if push_ns and push_start <= k < push_start + push_steps:
            d.xfrc_applied[body, 1] = push_ns / PUSH_DURATION
        mujoco.mj_step(m, d)
        # The contacts of the step just taken were computed at the state the controller
        # saw: compare the wrenches.
        measured = sim.sole_wrenches()
        for f in range(2):
            e = measured[6 * f:6 * f + 3] - wrench[6 * f:6 * f + 3]
            force_err[f] = max(force_err[f], float(np.linalg.norm(e)))
            force_err_sq[f] += float(e @ e)
            em = measured[6 * f + 3:6 * f + 6] - wrench[6 * f + 3:6 * f + 6]
            moment_err[f] = max(moment_err[f], float(np.linalg.norm(em)))
            r, p = sim.sole_frame(f)
            r0, p0 = feet0[f]
            slip[f] = max(slip[f], float(np.linalg.norm((p - p0)[:2])))
            tilt[f] = max(tilt[f], _rotation_angle(r0.T @ r))
        if record:
            trace.append(
                {"t": t + TIMESTEP, "com": sim.com().tolist(), "wrench_qp": wrench.tolist(),
                 "wrench_mujoco": measured.tolist()}
            )
        if sim.base_height() < 0.7 * base0 or sim.floor_contact_elsewhere():
            fell, fall_time = True, t + TIMESTEP
            break
    com = sim.com()
    # The reference at the end of the run (the shift's end, com0 + shift, after 2 s).
    references.set_com_shift(com0, len(step_times) * TIMESTEP, shift)
    target = references.com.copy()
    n_steps = max(1, len(step_times))
    control_name = "torque (motor actuators)" if control == "torque" else (
        f"position (PD servos kp {kp} N m/rad, kv {kv} N m s/rad, on the integrated commands)")
    result = {
        "row": row,
        "control": control_name,
        "duration_s": duration,
        "timestep_s": TIMESTEP,
        "control_rate_hz": 1.0 / TIMESTEP,
        "friction": FRICTION,
        "armature_kg_m2": armature,
        "integrator": "implicitfast",
        "contact": contact,
        "settle_s": settle,
        "settle_slip_m": settle_slip,
        "settle_tilt_rad": settle_tilt,
        "fell": bool(fell),
        "fall_time_s": fall_time,
        "controller_error": error,
        "com_target_m": target.tolist(),
        "com_final_m": com.tolist(),
        # Against the CoM reference at the end (the target com0 + shift once the 2 s shift
        # is over).
        "com_error_final_m": float(np.linalg.norm(com - target)),
        "foot_slip_max_m": float(slip.max()),
        "foot_tilt_max_rad": float(tilt.max()),
        "feet": {
            side: {
                "slip_max_m": float(slip[f]),
                "tilt_max_rad": float(tilt[f]),
            }
            for f, side in enumerate(["right", "left"])
        },
        "contact_force_error_max_n": {
            "right": float(force_err[0]), "left": float(force_err[1])},
        "contact_force_error_rms_n": {
            side: float(math.sqrt(force_err_sq[f] / n_steps))
            for f, side in enumerate(["right", "left"])},
        "contact_moment_error_max_nm": {
            "right": float(moment_err[0]), "left": float(moment_err[1])},
        "weight_n": robot.mass * 9.81,
        "torque_max_abs_nm": dict(zip(robot.joint_names, map(float, tau_max))),
        "torque_limit_violation_max_nm": max(0.0, tau_violation),
        "dynamics_residual_max": residual,
        "controller_step_us_median": float(np.median(step_times) * 1e6) if step_times else None,
        "steps": len(step_times),
    }
    if push_ns:
        result["push_ns"] = push_ns
    if record:
        result["trace"] = trace
    return result


def push_sweep(robot: Robot, row: int, duration: float = 3.0, start: float = 0.1,
               resolution: float = 0.02, limit: float = 60.0, **kwargs):
    """The largest lateral impulse on the base at t = 1 s (N s) that the robot survives
    (stands to the end of the run): doubling from ``start`` until it falls, then bisection
    down to ``resolution``. Returns ``(largest survived, trials)``; when the doubling passes
    ``limit`` without a fall, the largest impulse tried (a lower bound; the last trial
    survived)."""
    trials = []

    def survives(impulse):
        r = run(robot, row, duration=duration, push_ns=impulse, **kwargs)
        ok = not r["fell"]
        trials.append({"impulse_ns": impulse, "survived": ok, "fall_time_s": r["fall_time_s"],
                       "controller_error": r["controller_error"]})
        return ok

    lo, hi = 0.0, start
    while hi <= limit and survives(hi):
        lo, hi = hi, 2 * hi
    if hi > limit:
        return lo, trials
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        if survives(mid):
            lo = mid
        else:
            hi = mid
    return lo, trials


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m qp_dual.sim",
        description="Runs a row of Table 3 on the robot in MuJoCo (the 35 mm CoM shift).",
    )
    parser.add_argument("--row", type=int, required=True, help="1-7 (6, 7: torque control)")
    parser.add_argument("--robot", help="a robot file (TOML); default: the paper's robot")
    parser.add_argument("--duration", type=float, default=3.0, help="seconds (default 3)")
    parser.add_argument("--push-sweep", action="store_true",
                        help="find the largest lateral impulse at t = 1 s it survives")
    parser.add_argument("--push", type=float, default=0.0,
                        help="one lateral impulse at t = 1 s (N s)")
    parser.add_argument("--push-limit", type=float, default=60.0,
                        help="the sweep's largest impulse (N s, default 60)")
    parser.add_argument("--armature", type=float, default=None,
                        help="joint armature in MuJoCo (kg m^2; default: 0 in the torque "
                        f"rows, {SERVO_ARMATURE} in the position rows)")
    parser.add_argument("--kp", type=float, default=KP, help="position servos' stiffness")
    parser.add_argument("--kv", type=float, default=KV, help="position servos' damping")
    parser.add_argument("--contact", choices=CONTACTS, default="stiff",
                        help="MuJoCo contact settings (default: stiff, no-slip solver)")
    parser.add_argument("--json", required=True, help="output file")
    args = parser.parse_args(argv)
    if not 1 <= args.row <= 7:
        parser.error(f"--row is 1-7, not {args.row}")
    if not args.duration > 0:
        parser.error("--duration must be > 0")
    if not args.push_limit > 0:
        parser.error("--push-limit must be > 0")
    robot = Robot.from_file(args.robot) if args.robot else Robot.humanoid()
    kwargs = dict(armature=args.armature, kp=args.kp, kv=args.kv, contact=args.contact)
    result = run(robot, args.row, duration=args.duration, push_ns=args.push, **kwargs)
    result["robot"] = repr(robot)
    if args.push_sweep:
        best, trials = push_sweep(robot, args.row, duration=args.duration,
                                  limit=args.push_limit, **kwargs)
        result["max_push_survived_ns"] = best
        # True when no trial fell (the doubling passed the sweep's limit): a lower bound.
        result["max_push_is_lower_bound"] = all(t["survived"] for t in trials)
        result["push_direction"] = "+y (lateral, the direction of the shift), on the base"
        result["push_duration_s"] = PUSH_DURATION
        result["push_trials"] = trials
    with open(args.json, "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    summary = (
        f"row {args.row}: fell {result['fell']}, CoM error {result['com_error_final_m'] * 1e3:.3f} mm, "
        f"slip {result['foot_slip_max_m'] * 1e3:.3f} mm, tilt {result['foot_tilt_max_rad'] * 1e3:.2f} mrad, "
        f"contact force error max {result['contact_force_error_max_n']['right']:.3f} / "
        f"{result['contact_force_error_max_n']['left']:.3f} N"
    )
    if args.push_sweep:
        bound = " (or more: none fell)" if result["max_push_is_lower_bound"] else ""
        summary += f", push survived {result['max_push_survived_ns']:.3f} N s{bound}"
    print(summary)
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
