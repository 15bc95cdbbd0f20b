"""Short MuJoCo runs (1 s of the CoM shift) of a position row (4) and a torque row (6): they
stand, and the torque row's contact wrenches are those MuJoCo produces."""

import pytest

pytest.importorskip("mujoco")

from qp_dual import Robot, sim  # noqa: E402


@pytest.fixture(scope="module")
def robot():
    return Robot.humanoid()


def test_row6_torque_control_stands_and_its_wrenches_are_physical(robot):
    r = sim.run(robot, 6, duration=1.0)
    weight = robot.mass * 9.81
    assert not r["fell"] and r["controller_error"] is None
    assert r["steps"] == 1000
    assert r["com_error_final_m"] < 2e-3
    assert r["foot_slip_max_m"] < 1e-3
    assert r["foot_tilt_max_rad"] < 0.01
    # MuJoCo's contact wrench on each sole against the QP's: within 1 % of the weight.
    for side in ("right", "left"):
        assert r["contact_force_error_max_n"][side] < 0.01 * weight
    assert r["dynamics_residual_max"] < 1e-6 * weight
    assert r["torque_limit_violation_max_nm"] == 0.0


def test_row4_position_control_stands(robot):
    r = sim.run(robot, 4, duration=1.0)
    assert not r["fell"] and r["controller_error"] is None
    assert r["com_error_final_m"] < 5e-3
    assert r["foot_slip_max_m"] < 1e-3
    assert r["control"].startswith("position")


def test_a_hard_push_topples_it(robot):
    # 3 N s on a 6 kg robot (0.5 m/s of CoM velocity) at t = 0.3 s.
    r = sim.run(robot, 6, duration=1.0, push_ns=3.0, push_time=0.3)
    assert r["fell"]


def test_the_command_line(tmp_path):
    import json

    out = tmp_path / "r6.json"
    assert sim.main(["--row", "6", "--duration", "0.2", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    for key in ["fell", "com_error_final_m", "foot_slip_max_m", "foot_tilt_max_rad",
                "contact_force_error_max_n"]:
        assert key in data
    with pytest.raises(SystemExit):
        sim.main(["--row", "9", "--json", str(out)])


def test_a_push_sweep_without_a_fall_is_a_lower_bound(tmp_path):
    import json

    # 0.05 s runs: the push (at t = 1 s) never comes, so the first trial (0.1 N s) survives
    # and the next (0.2 N s) is past the limit: the result is only a lower bound.
    out = tmp_path / "sweep.json"
    args = ["--row", "6", "--duration", "0.05", "--push-sweep", "--push-limit", "0.15"]
    assert sim.main(args + ["--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["max_push_is_lower_bound"] is True
    assert [(t["impulse_ns"], t["survived"]) for t in data["push_trials"]] == [(0.1, True)]
    assert data["max_push_survived_ns"] == 0.1
