"""qp-dual from Python: a dense dual active-set QP solver (Goldfarb-Idnani), and the
humanoid balance controllers of the ``balance`` crate built on it.

>>> import numpy as np, qp_dual
>>> P = np.eye(2); q = np.array([-1.0, -1.0])
>>> G = np.array([[1.0, 1.0]]); h = np.array([1.0])
>>> qp_dual.solve_qp(P, q, G, h)
array([0.5, 0.5])

``solve_qp`` follows the argument and sign conventions of the ``qpsolvers`` package:
minimise ``1/2 x'Px + q'x`` subject to ``G x <= h``, ``A x = b``, ``lb <= x <= ub``. It
returns ``x``, or ``None`` when there is no solution; ``solve`` returns the whole
``Solution`` (status, ``x``, multipliers ``y``, ``z``, ``z_box`` with
``P x + q + G'z + A'y + z_box = 0``, iterations). Bad input (shapes, NaN, unknown settings)
raises ``ValueError`` with the message of the check that failed.

The balance part: ``Robot`` (a URDF with its feet, hands and soles, or a robot file),
``Controller`` (one row of Table 3, stepped with the measured state) and ``References``;
``qp_dual.sim`` runs them in MuJoCo (``pip install qp-dual[sim]``).
"""

from __future__ import annotations

import numpy as np

from . import _core
from ._core import Controller, ControllerError, References, Robot, Solution

__all__ = [
    "solve_qp",
    "solve",
    "Solution",
    "Robot",
    "Controller",
    "References",
    "ControllerError",
]


def _matrix(name, m, n=None):
    """A 2-D contiguous float64 array; a 1-D array is one row (as in qpsolvers); scipy
    sparse matrices are made dense (the solver is dense)."""
    if m is None:
        return None
    if hasattr(m, "toarray"):
        m = m.toarray()
    try:
        a = np.asarray(m, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} is not a matrix of numbers: {e}") from None
    if a.ndim == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2:
        raise ValueError(f"{name} has {a.ndim} dimensions; it must be a matrix")
    return np.ascontiguousarray(a)


def _vector(name, v):
    if v is None:
        return None
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name} is not a vector of numbers: {e}") from None
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1:
        if a.ndim == 2 and 1 in a.shape:
            a = a.reshape(-1)
        else:
            raise ValueError(f"{name} has shape {a.shape}; it must be a vector")
    return np.ascontiguousarray(a)


def solve(P, q, G=None, h=None, A=None, b=None, lb=None, ub=None, initvals=None, **settings):
    """Solves the QP and returns a ``Solution`` (see the module docs).

    ``initvals`` is accepted for qpsolvers' signature and ignored: a dual method starts
    from the unconstrained minimum. ``settings`` are qp-dual's (``eps_abs``, ``eps_rel``,
    ``max_iterations``, ``verify``, ``dependency_tolerance``, ``pivot_tolerance``,
    ``proximal``, ``max_proximal_steps``, ``normal_equations``); ``verbose`` is accepted
    and ignored.
    """
    del initvals
    return _core.solve(
        _matrix("P", P),
        _vector("q", q),
        _matrix("G", G),
        _vector("h", h),
        _matrix("A", A),
        _vector("b", b),
        _vector("lb", lb),
        _vector("ub", ub),
        settings or None,
    )


def solve_qp(P, q, G=None, h=None, A=None, b=None, lb=None, ub=None, initvals=None, **settings):
    """Solves ``min 1/2 x'Px + q'x`` s.t. ``G x <= h``, ``A x = b``, ``lb <= x <= ub``
    (qpsolvers' conventions) and returns ``x``, or ``None`` when no solution was found
    (infeasible, unbounded, not convex, iteration cap, or an answer that failed the final
    KKT check). Raises ``ValueError`` for bad input."""
    sol = solve(P, q, G, h, A, b, lb, ub, initvals, **settings)
    return sol.x if sol.found else None
