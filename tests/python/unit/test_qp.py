"""The Python face of mcbf's QP solver: mcbf._core.solve_qp, QpSolver, QpResult, benchmark_qp.

Shapes and sizes are checked with ValueErrors; data errors come back as a status; the multiplier
convention is DAQP's (checked against DAQP's own multipliers); a warm-started QpSolver gives the
cold answer. The large randomised cross-check is in oracle/test_qp_random.py.
"""

import numpy as np
import pytest

from mcbf import _core, oracles
from oracle_judge import NOTES

daqp = pytest.importorskip("daqp")

INF = np.inf


def random_qp(rng, n=6, m=10):
    A = rng.standard_normal((n, n))
    H = A @ A.T + np.eye(n)
    x0 = rng.standard_normal(n)
    C = rng.standard_normal((m, n))
    s = C @ x0
    return dict(
        H=H,
        g=-H @ (x0 + 3 * rng.standard_normal(n)),
        lb=x0 - 1,
        ub=x0 + 1,
        C=C,
        l=s - rng.uniform(0.1, 1, m),
        u=s + rng.uniform(0.1, 1, m),
    )


def test_hand_solved_example_and_result_fields():
    # min ½|x|² − 2x1 − 2x2 s.t. x1 + x2 <= 1  →  x = (½, ½), row multiplier 3/2 (upper side).
    r = _core.solve_qp(np.eye(2), [-2.0, -2.0], C=[[1.0, 1.0]], u=[1.0])
    assert r.status == _core.QpStatus.OPTIMAL and r.status_name == "optimal"
    np.testing.assert_allclose(r.x, [0.5, 0.5], atol=1e-14)
    assert r.objective == pytest.approx(0.25 - 2.0, abs=1e-14)
    np.testing.assert_allclose(r.y_rows, [1.5], atol=1e-14)
    np.testing.assert_array_equal(r.y_bounds, [0.0, 0.0])
    assert list(r.row_sides) == [1] and list(r.bound_sides) == [0, 0]
    assert r.active_set == [("row", 0, 1)]
    assert r.iterations == 1
    assert "optimal" in repr(r)


def test_unconstrained_and_bounds_only():
    H = np.diag([1.0, 4.0])
    r = _core.solve_qp(H, [1.0, -4.0])
    np.testing.assert_allclose(r.x, [-1.0, 1.0], atol=1e-15)
    assert r.iterations == 0 and r.active_set == []
    r = _core.solve_qp(H, [1.0, -4.0], lb=[-0.5, -INF], ub=[INF, 0.25])
    np.testing.assert_allclose(r.x, [-0.5, 0.25], atol=1e-15)
    # lower bound active: negative multiplier; upper bound active: positive.
    assert r.y_bounds[0] < 0 < r.y_bounds[1]
    np.testing.assert_allclose(H @ r.x + [1.0, -4.0] + r.y_bounds, 0, atol=1e-14)
    assert list(r.bound_sides) == [-1, 1]


def test_multipliers_match_daqp_convention():
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(50):
        p = random_qp(rng)
        r = _core.solve_qp(**p)
        assert r.status == _core.QpStatus.OPTIMAL
        n = len(p["g"])
        x, _f, flag, info = daqp.solve(
            p["H"],
            p["g"],
            p["C"],
            np.concatenate([p["ub"], p["u"]]),
            np.concatenate([p["lb"], p["l"]]),
            primal_tol=1e-12,
        )
        if not oracles.daqp_solved(flag):  # judged by its answer below, not by its status
            NOTES[("test_multipliers_match_daqp_convention", "daqp", f"status '{oracles.daqp_status(flag)}'")] += 1
        np.testing.assert_allclose(r.x, x, atol=1e-9)
        lam = info["lam"]
        np.testing.assert_allclose(r.y_bounds, lam[:n], atol=1e-7)
        np.testing.assert_allclose(r.y_rows, lam[n:], atol=1e-7)
        checked += int(np.count_nonzero(lam) > 0)
    assert checked > 25  # the comparison covered active constraints, not just zeros


def test_active_set_agrees_with_sides_and_multipliers():
    rng = np.random.default_rng(4)
    p = random_qp(rng, 8, 20)
    r = _core.solve_qp(**p)
    sides = {("bound", i): s for i, s in enumerate(r.bound_sides) if s}
    sides.update({("row", j): s for j, s in enumerate(r.row_sides) if s})
    assert {(k, i): s for k, i, s in r.active_set} == sides
    for k, i, s in r.active_set:
        y = r.y_bounds[i] if k == "bound" else r.y_rows[i]
        assert y * s >= 0  # upper (1) >= 0, lower (-1) <= 0


def test_equalities_and_fixed_variables():
    r = _core.solve_qp(
        np.eye(3),
        np.zeros(3),
        lb=[1.0, -INF, -INF],
        ub=[1.0, INF, INF],
        C=[[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]],
        l=[3.0, 6.0],
        u=[3.0, 6.0],
    )
    assert r.status == _core.QpStatus.OPTIMAL
    np.testing.assert_allclose(r.x, [1.0, 1.0, 1.0], atol=1e-14)
    assert r.bound_sides[0] == 2 and list(r.row_sides) == [2, 2]  # the duplicate is redundant
    r = _core.solve_qp(np.eye(3), np.zeros(3), C=[[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]], l=[3.0, 7.0], u=[3.0, 7.0])
    assert r.status == _core.QpStatus.INFEASIBLE
    assert r.blocking[0] == "row"


def test_zero_rows():
    r = _core.solve_qp(np.eye(2), [-1.0, -1.0], C=[[0.0, 0.0]], l=[-1.0], u=[1.0])
    assert r.status == _core.QpStatus.OPTIMAL
    np.testing.assert_allclose(r.x, [1.0, 1.0])
    r = _core.solve_qp(np.eye(2), [-1.0, -1.0], C=[[0.0, 0.0]], l=[0.5])
    assert r.status == _core.QpStatus.INFEASIBLE and r.blocking == ("row", 0, 0)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(H=[[1.0, 0.0], [0.0, np.nan]], g=[0.0, 0.0]),
        dict(H=[[1.0, 0.0], [0.0, -1.0]], g=[0.0, 0.0]),
        dict(H=np.eye(2), g=[np.inf, 0.0]),
        dict(H=np.eye(2), g=[0.0, 0.0], lb=[1.0, 0.0], ub=[0.0, 1.0]),
        dict(H=np.eye(2), g=[0.0, 0.0], lb=[np.nan, 0.0]),
        dict(H=np.eye(2), g=[0.0, 0.0], C=[[1.0, np.nan]]),
        dict(H=np.eye(2), g=[0.0, 0.0], C=[[1.0, 1.0]], l=[2.0], u=[1.0]),
    ],
    ids=["nan_H", "indefinite_H", "inf_g", "lb_gt_ub", "nan_lb", "nan_C", "l_gt_u"],
)
def test_bad_data_is_a_status(kwargs):
    r = _core.solve_qp(**kwargs)
    assert r.status == _core.QpStatus.INVALID_INPUT and r.status_name == "invalid_input"
    assert np.isnan(r.objective)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(H=np.eye(2), g=[0.0]), "g: expected shape"),
        (dict(H=np.ones((2, 3)), g=[0.0, 0.0]), "H: expected a square"),
        (dict(H=np.eye(33), g=np.zeros(33)), "at most 32"),
        (dict(H=np.eye(2), g=[0.0, 0.0], C=np.ones((129, 2))), "at most 128"),
        (dict(H=np.eye(2), g=[0.0, 0.0], C=np.ones((3, 3))), "C: expected shape"),
        (dict(H=np.eye(2), g=[0.0, 0.0], l=[1.0]), "l: given without C"),
        (dict(H=np.eye(2), g=[0.0, 0.0], C=np.ones((2, 2)), u=[1.0]), "u: expected shape"),
        (dict(H=np.eye(2), g=[0.0, 0.0], max_iterations=0), "max_iterations"),
        (dict(H=np.eye(2), g=[0.0, 0.0], tolerance=-1.0), "tolerance"),
    ],
)
def test_wrong_shapes_and_settings_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _core.solve_qp(**kwargs)


def test_iteration_limit():
    rng = np.random.default_rng(5)
    p = random_qp(rng, 10, 40)
    full = _core.solve_qp(**p)
    assert full.iterations > 2
    r = _core.solve_qp(**p, max_iterations=2)
    assert r.status == _core.QpStatus.ITERATION_LIMIT and r.iterations == 2


def test_warm_started_solver_gives_the_cold_answer_with_fewer_iterations():
    rng = np.random.default_rng(6)
    p = random_qp(rng, 12, 40)
    g0 = p["g"].copy()
    warm = _core.QpSolver()
    cold_it = warm_it = 0
    for k in range(30):
        p["g"] = g0 * (1 + 0.01 * k) + 0.05 * rng.standard_normal(len(g0))
        c = _core.solve_qp(**p)
        w = warm.solve(**p)
        assert w.status == c.status == _core.QpStatus.OPTIMAL
        np.testing.assert_allclose(w.x, c.x, atol=1e-10)
        cold_it += c.iterations
        warm_it += w.iterations
    assert warm_it < cold_it
    warm.reset_warm_start()
    assert warm.solve(**p).iterations == _core.solve_qp(**p).iterations
    with pytest.raises(ValueError, match="max_iterations"):
        _core.QpSolver(max_iterations=0)


def test_benchmark_qp_times_in_cpp():
    rng = np.random.default_rng(7)
    problems = [random_qp(rng, 3, 16) for _ in range(5)] + [random_qp(rng, 15, 25)]
    res = _core.benchmark_qp(problems, repeats=3, warm_start=True, reuse_factorization=True)
    assert res["times_us"].shape == (18,) and np.all(res["times_us"] > 0)
    assert np.all(res["status"] == int(_core.QpStatus.OPTIMAL))
    assert res["max_vars"] >= 15
    with pytest.raises(ValueError, match="repeats"):
        _core.benchmark_qp(problems, repeats=0)
