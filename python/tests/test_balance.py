"""The balance controllers from Python: robots from the shipped model, a robot file and a
URDF; every row steps; the torque rows satisfy the equation of motion; bad input is a
ValueError; the model's dynamics agree with MuJoCo's (an independent implementation)."""

import numpy as np
import pytest

import qp_dual
from qp_dual import Controller, ControllerError, Robot


def test_the_humanoid():
    r = Robot.humanoid()
    assert (r.nq, r.nv, len(r.joint_names)) == (27, 26, 20)
    assert abs(r.mass - 6.0) < 1e-9
    assert r.feet == ("r_sole", "l_sole") and r.hands == ("r_hand", "l_hand")
    assert np.allclose(r.sole, (0.10, 0.06))
    assert np.all(r.effort == 2.5)
    assert r.posture.shape == (27,) and abs(np.linalg.norm(r.posture[3:7]) - 1) < 1e-12
    assert "<robot" in r.urdf and abs(r.shift - 0.035) < 1e-12


def test_a_robot_file_and_a_urdf(talos_file):
    t = Robot.from_file(talos_file)
    assert len(t.joint_names) == 32 and t.mass > 80
    u = Robot.from_urdf(talos_file.parent / "talos_reduced.urdf", t.feet, t.hands, t.sole)
    assert u.joint_names == t.joint_names
    with pytest.raises(OSError):
        Robot.from_file(talos_file.parent / "missing.toml")
    with pytest.raises(ValueError) as e:
        Robot.from_urdf(talos_file.parent / "talos_reduced.urdf", ("nope", t.feet[1]),
                        t.hands, t.sole)
    assert "nope" in str(e.value)


@pytest.mark.parametrize("row", range(1, 8))
def test_every_row_steps_and_its_torques_satisfy_the_dynamics(row):
    r = Robot.humanoid()
    c = Controller(r, row)
    refs = c.hold(r.posture)
    q, qd = r.posture, np.zeros(r.nv)
    qdd, wrench, tau = c.step(q, qd, refs)
    assert qdd.shape == (26,) and wrench.shape == (12,) and tau.shape == (20,)
    # The weight is carried by the soles (standing at rest).
    assert abs(wrench[2] + wrench[8] - r.mass * 9.81) < 1e-6 * r.mass * 9.81
    # M qdd + b + g = S^T tau + J^T F: the joint rows give tau, the base rows the weight.
    d = r.dynamics(q, qd)
    gen = d["M"] @ qdd + d["bias"] + d["gravity"]
    assert c.dynamics_residual < 1e-6 * r.mass * 9.81
    assert c.torque_limit_violation == 0.0
    assert np.abs(tau).max() > 0.1  # the legs hold the weight
    assert c.torque_controlled == (row >= 6)
    # Upright base, flat soles: the base rows' vertical force is the soles' normal forces.
    assert abs(gen[2] - (wrench[2] + wrench[8])) < 1e-6 * r.mass * 9.81


def test_bad_input_is_a_value_error():
    r = Robot.humanoid()
    with pytest.raises(ValueError, match="row 8 does not exist"):
        Controller(r, 8)
    with pytest.raises(ValueError, match="weights"):
        Controller(r, 1, weights="heavy")
    c = Controller(r, 6)
    refs = c.hold(r.posture)
    with pytest.raises(ValueError, match="q has length 26, the model needs 27"):
        c.step(r.posture[:-1], np.zeros(26), refs)
    q = r.posture.copy()
    q[9] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        c.step(q, np.zeros(26), refs)
    with pytest.raises(ValueError, match="com needs 3 entries"):
        refs.com = np.zeros(2)
    assert issubclass(ControllerError, RuntimeError)


def test_dynamics_agree_with_mujoco():
    mujoco = pytest.importorskip("mujoco")
    from qp_dual import sim

    r = Robot.humanoid()
    m = sim.MujocoRobot(r)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = r.posture.copy()
        q[7:] += rng.uniform(-0.3, 0.3, r.nq - 7)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        qd = rng.normal(size=r.nv)
        m.set_state(q, qd)
        q2, qd2 = m.state()
        assert np.abs(q2 - q).max() < 1e-12 and np.abs(qd2 - qd).max() < 1e-12
        full = np.zeros((m.model.nv, m.model.nv))
        mujoco.mj_fullM(m.model, m.data, full)
        idx = np.concatenate([np.arange(6), m.vadr])
        mass = full[np.ix_(idx, idx)]
        # MuJoCo's free joint: linear velocity in world axes. qvel = T qd, and its
        # acceleration has the extra R (omega x v) of the rotating base frame.
        rot = sim._quat_to_matrix(q[6], q[3], q[4], q[5])
        t = np.eye(r.nv)
        t[0:3, 0:3] = rot
        extra = np.zeros(r.nv)
        extra[0:3] = rot @ np.cross(qd[3:6], qd[0:3])
        ours = r.dynamics(q, qd)
        assert np.abs(t.T @ mass @ t - ours["M"]).max() < 1e-12 * np.abs(ours["M"]).max()
        nle = t.T @ (m.data.qfrc_bias[idx] + mass @ extra)
        want = ours["bias"] + ours["gravity"]
        assert np.abs(nle - want).max() < 1e-10 * np.abs(want).max()
        assert np.abs(m.com() - ours["com"]).max() < 1e-12
