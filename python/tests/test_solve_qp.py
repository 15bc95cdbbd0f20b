"""solve_qp against qpsolvers' daqp and quadprog backends (a second and a third method), on
random problems with planted optima and on qpsolvers' own test problems; the KKT conditions
of the multipliers in qpsolvers' sign convention; the statuses of problems without a
solution."""

import numpy as np
import pytest
import qpsolvers
from qpsolvers import problems

import qp_dual

BACKENDS = ["daqp", "quadprog"]


def kkt_residual(P, q, G, h, A, b, lb, ub, sol):
    """The largest violation of stationarity P x + q + G'z + A'y + z_box = 0, primal
    feasibility, dual signs and complementarity (qpsolvers' convention)."""
    x = sol.x
    r = P @ x + q
    worst = 0.0
    if G is not None:
        r = r + G.T @ sol.z
        s = G @ x - h
        worst = max(worst, s.max(initial=0.0), -sol.z.min(initial=0.0),
                    np.abs(sol.z * s).max(initial=0.0))
    if A is not None:
        r = r + A.T @ sol.y
        worst = max(worst, np.abs(A @ x - b).max(initial=0.0))
    if lb is not None or ub is not None:
        r = r + sol.z_box
        lo = lb if lb is not None else np.full_like(x, -np.inf)
        hi = ub if ub is not None else np.full_like(x, np.inf)
        worst = max(worst, (lo - x).max(initial=0.0), (x - hi).max(initial=0.0))
        zl = np.minimum(sol.z_box, 0.0)
        zu = np.maximum(sol.z_box, 0.0)
        # A multiplier on an infinite bound is a violation by itself.
        gap_l = np.where(np.isfinite(lo), x - lo, 1e300)
        gap_u = np.where(np.isfinite(hi), hi - x, 1e300)
        worst = max(worst, np.abs(zl * gap_l).max(initial=0.0))
        worst = max(worst, np.abs(zu * gap_u).max(initial=0.0))
    return max(worst, np.abs(r).max())


def planted(rng, n, me, mi, bounds):
    """A strictly convex QP whose optimum x* is known: some inequality rows and one bound
    active at x*, with positive multipliers, and P, q built to make x* optimal. At most n
    rows are active (equalities included), so that the active rows are independent and
    the multipliers unique."""
    M = rng.normal(size=(n, n))
    P = M @ M.T + 0.1 * np.eye(n)
    x = rng.normal(size=n)
    A = rng.normal(size=(me, n)) if me else None
    b = A @ x if me else None
    G = rng.normal(size=(mi, n)) if mi else None
    h = None
    grad = np.zeros(n)
    if mi:
        free = max(0, n - me - int(bounds))
        active = np.zeros(mi, dtype=bool)
        active[rng.permutation(mi)[: int(rng.integers(0, min(mi, free) + 1))]] = True
        h = G @ x + np.where(active, 0.0, rng.uniform(0.1, 1.0, mi))
        z = np.where(active, rng.uniform(0.5, 2.0, mi), 0.0)
        grad += G.T @ z
    lb = ub = None
    if bounds:
        lb = x - rng.uniform(0.1, 1.0, n)
        ub = x + rng.uniform(0.1, 1.0, n)
        k = rng.integers(n)
        ub[k] = x[k]
        grad[k] += 1.0  # an active upper bound, multiplier 1
    if me:
        grad += A.T @ rng.normal(size=me)
    q = -P @ x - grad
    return P, q, G, h, A, b, lb, ub, x


@pytest.mark.parametrize("seed", range(30))
def test_random_planted_problems_match_daqp_and_quadprog(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 25))
    me = int(rng.integers(0, n // 2 + 1))
    mi = int(rng.integers(0, 2 * n))
    bounds = bool(rng.integers(2))
    P, q, G, h, A, b, lb, ub, x_star = planted(rng, n, me, mi, bounds)
    x = qp_dual.solve_qp(P, q, G, h, A, b, lb, ub)
    assert x is not None
    scale = 1.0 + np.abs(x_star).max()
    assert np.abs(x - x_star).max() < 1e-7 * scale
    for backend in BACKENDS:
        other = qpsolvers.solve_qp(P, q, G, h, A, b, lb, ub, solver=backend)
        assert other is not None, backend
        assert np.abs(x - other).max() < 1e-6 * scale, backend
    sol = qp_dual.solve(P, q, G, h, A, b, lb, ub)
    assert sol.status == "optimal" and sol.found
    assert kkt_residual(P, q, G, h, A, b, lb, ub, sol) < 1e-7 * (1 + np.abs(q).max())
    # The multipliers are unique here (independent active rows, strictly complementary
    # optimum): daqp's.
    ref = qpsolvers.solve_problem(qpsolvers.Problem(P, q, G, h, A, b, lb, ub), solver="daqp")
    if G is not None:
        assert np.abs(sol.z - ref.z).max() < 1e-5 * (1 + np.abs(ref.z).max())
    if A is not None:
        assert np.abs(sol.y - ref.y).max() < 1e-5 * (1 + np.abs(ref.y).max())
    if lb is not None:
        assert np.abs(sol.z_box - ref.z_box).max() < 1e-5 * (1 + np.abs(ref.z_box).max())


TEST_PROBLEMS = [
    "get_qpsut01", "get_qpsut02", "get_qpsut03", "get_qpsut04", "get_qpsut05", "get_qptest",
    "get_qpgurabs", "get_qpgurdu", "get_qpgureq",
]


@pytest.mark.parametrize("name", TEST_PROBLEMS)
def test_qpsolvers_test_problems(name):
    problem, expected = getattr(problems, name)()
    args = (problem.P, problem.q, problem.G, problem.h, problem.A, problem.b, problem.lb,
            problem.ub)
    reference = qpsolvers.solve_qp(*args, solver="daqp")
    x = qp_dual.solve_qp(*args)
    if reference is None:
        assert x is None
        return
    assert x is not None
    tol = 1e-6 * (1 + np.abs(reference).max())
    assert np.abs(x - reference).max() < tol
    if expected is not None and expected.x is not None:
        assert np.abs(x - expected.x).max() < 1e-5 * (1 + np.abs(expected.x).max())
    sol = qp_dual.solve(*args)
    assert kkt_residual(*args, sol) < 1e-7 * (1 + np.abs(problem.q).max() + np.abs(
        problem.P).max())


def test_lists_sparse_matrices_and_one_row_constraints_are_accepted():
    from scipy import sparse

    x = qp_dual.solve_qp([[2.0, 0.0], [0.0, 2.0]], [-2.0, -4.0], G=[1.0, -1.0], h=0.0,
                         A=sparse.csc_matrix([[1.0, 1.0]]), b=[1.0])
    # min (x0 - 1)^2 + (x1 - 2)^2 s.t. x0 + x1 = 1, x0 <= x1: x = (0, 1)
    assert np.abs(x - [0.0, 1.0]).max() < 1e-12


def test_problems_without_solution_return_none_with_their_status():
    P = np.eye(2)
    q = np.zeros(2)
    # Infeasible: x0 <= -1 and x0 >= 1.
    G = np.array([[1.0, 0.0], [-1.0, 0.0]])
    h = np.array([-1.0, -1.0])
    assert qp_dual.solve_qp(P, q, G, h) is None
    sol = qp_dual.solve(P, q, G, h)
    assert sol.status == "infeasible" and not sol.found and sol.x is None
    assert "infeasible" in sol.message
    assert qpsolvers.solve_qp(P, q, G, h, solver="daqp") is None
    # Unbounded: P semidefinite, q pointing along its null space.
    sol = qp_dual.solve(np.diag([1.0, 0.0]), np.array([0.0, -1.0]))
    assert sol.status == "unbounded" and qp_dual.solve_qp(np.diag([1.0, 0.0]), [0.0, -1.0]) is None
    # Not convex.
    sol = qp_dual.solve(np.diag([1.0, -1.0]), np.zeros(2))
    assert sol.status == "not_convex"
    # The iteration cap.
    rng = np.random.default_rng(0)
    args = planted(rng, 10, 0, 20, False)[:4]
    assert qp_dual.solve(*args).iterations > 1
    sol = qp_dual.solve(*args, max_iterations=1)
    assert sol.status == "max_iterations" and sol.x is None


def test_settings_reach_the_solver():
    rng = np.random.default_rng(3)
    args = planted(rng, 8, 2, 10, True)[:8]
    a = qp_dual.solve(*args, eps_abs=1e-10, eps_rel=1e-8, verify=False, verbose=True,
                      initvals=np.zeros(8))
    assert a.found
