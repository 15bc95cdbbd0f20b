"""Bad input raises ValueError with the message of the Rust check that failed."""

import numpy as np
import pytest

import qp_dual

P = np.eye(3)
q = np.ones(3)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(P=np.eye(2)), "P has shape (2, 2); it must be n x n with n = 3"),
        (dict(P=np.ones((3, 2))), "P has shape (3, 2)"),
        (dict(G=np.ones((2, 4)), h=np.ones(2)), "G has shape (2, 4); it needs n = 3 columns"),
        (dict(G=np.ones((2, 3)), h=np.ones(3)), "h has length 3; it needs one entry per row of G (2)"),
        (dict(G=np.ones((2, 3))), "G is given without h"),
        (dict(b=np.ones(1)), "b is given without A"),
        (dict(A=np.ones((1, 2)), b=np.ones(1)), "A has shape (1, 2)"),
        (dict(lb=np.zeros(2)), "lb has length 2; it needs n = 3 entries"),
        (dict(ub=np.zeros(4)), "ub has length 4"),
        (dict(q=np.ones(0), P=np.zeros((0, 0))), "q is empty"),
        (dict(bogus=1.0), "unknown setting \"bogus\""),
        (dict(eps_abs=-1.0), "setting \"eps_abs\" must be a finite number >= 0"),
        (dict(max_iterations="many"), "setting \"max_iterations\" must be a count or None"),
        (dict(P=np.ones((2, 2, 2))), "P has 3 dimensions"),
        (dict(q=[["a"]]), "q is not a vector of numbers"),
    ],
)
def test_bad_shapes_and_settings(kwargs, message):
    args = dict(P=P, q=q)
    args.update(kwargs)
    with pytest.raises(ValueError) as e:
        qp_dual.solve_qp(**args)
    assert message in str(e.value)


def test_non_finite_entries_are_named_by_qp_dual():
    for name, value in [("P", np.array([[1.0, np.nan, 0], [0, 1, 0], [0, 0, 1]])),
                        ("q", np.array([1.0, np.inf, 0.0]))]:
        args = dict(P=P, q=q)
        args[name] = value
        with pytest.raises(ValueError) as e:
            qp_dual.solve_qp(**args)
        assert name in str(e.value)
    # An infinite upper side is "no constraint", a NaN one is an error.
    assert qp_dual.solve_qp(P, q, G=np.eye(3), h=np.full(3, np.inf)) is not None
    with pytest.raises(ValueError) as e:
        qp_dual.solve_qp(P, q, G=np.eye(3), h=np.array([0.0, np.nan, 0.0]))
    assert "u" in str(e.value) or "h" in str(e.value)
    with pytest.raises(ValueError):
        qp_dual.solve_qp(P, q, lb=np.array([1.0, 0.0, 0.0]), ub=np.array([0.0, 1.0, 1.0]))
