"""The filter's QP solutions against quadprog on the filter's own problems, and its claims of
infeasibility against an LP. Also the Python-side input checks.

For each random scene the problem is rebuilt here from the result's raw rows (A, b) exactly as the
filter documents it: min ½ (w − w_nom)ᵀ W (w − w_nom) s.t. A w <= b (rows normalised to unit norm,
zero rows dropped when they hold, right sides clamped to what the bounds can reach) and
|w| <= model.affine_input_max(); when the filter says
RELAXED, the relaxed problem with one slack s >= 0 on every row and ½ penalty s².
"""

import zlib

import numpy as np
import pytest
import quadprog
from scipy.optimize import linprog

import mcbf._core as core
from paper_vehicle import paper_sized
from qp_layer import qp_only

TOL = 1e-8


def _scene(rng, name):
    if name == "msttr":
        x = np.array(
            [
                0,
                0,
                rng.uniform(0, 10),
                rng.uniform(-1, 1),
                rng.uniform(-np.pi, np.pi),
                rng.uniform(-0.7, 0.7),
                rng.uniform(-0.7, 0.7),
                rng.uniform(-0.7, 0.7),
            ]
        )
        theta = x[4]
    else:
        x = np.array([0, 0, rng.uniform(0, 10), rng.uniform(-np.pi, np.pi), rng.uniform(-0.7, 0.7)])
        theta = x[3]
    n = rng.integers(1, 9)
    dist = rng.uniform(4, 30, n)
    bearing = theta + rng.uniform(-1.2, 1.2, n)
    obstacles = np.column_stack(
        [
            dist * np.cos(bearing),
            dist * np.sin(bearing),
            rng.uniform(0.3, 2, n),
            rng.uniform(-1, 1, n),
            rng.uniform(-1, 1, n),
        ]
    )
    return x, obstacles


def _clamped(An, bn, w_max):
    """The filter's documented clamp of a normalised right side to [-reach - 1, reach + 1], reach =
    sum |a_l| w_max,l: the hard problem is unchanged (beyond reach a row holds for every bounded w,
    below -reach for none), the relaxed one is kept well scaled."""
    reach = np.abs(An) @ w_max
    return np.clip(bn, -reach - 1, reach + 1)


def _hard_problem(res, w_max):
    A, b = res.A, res.b
    norms = np.linalg.norm(A, axis=1)
    keep = norms > 0
    An = A[keep] / norms[keep, None]
    return An, _clamped(An, b[keep] / norms[keep], w_max), np.all(b[~keep] >= 0)


def _solve_hard(W, w_nom, An, bn, w_max):
    nu = len(w_nom)
    C = np.vstack([-An, np.eye(nu), -np.eye(nu)]).T
    lo = np.concatenate([-bn, -w_max, -w_max])
    return quadprog.solve_qp(np.diag(W), W * w_nom, C, lo)[0]


def _solve_relaxed(W, w_nom, A, b, w_max, penalty, slackened):
    """The relaxed QP with one slack s >= 0 on the rows where slackened is True, the others hard;
    None where that is infeasible."""
    nu = len(w_nom)
    norms = np.linalg.norm(A, axis=1)
    keep = (norms > 0) | (b < 0)
    scale = np.where(norms > 0, norms, 1.0)[keep]
    An, bn = A[keep] / scale[:, None], b[keep] / scale
    bn = np.where(norms[keep] > 0, _clamped(An, bn, w_max), bn)
    # variables z = [w, s]: rows -a_i.w + s >= -b_i (s only on the slackened rows), s >= 0, |w| <= w_max
    rows = np.hstack([-An, np.asarray(slackened, float)[keep][:, None]])
    bounds = np.hstack([np.vstack([np.eye(nu), -np.eye(nu)]), np.zeros((2 * nu, 1))])
    slack = np.zeros((1, nu + 1))
    slack[0, nu] = 1
    C = np.vstack([rows, bounds, slack]).T
    lo = np.concatenate([-bn, -w_max, -w_max, [0.0]])
    G = np.diag(np.concatenate([W, [penalty]]))
    try:
        return quadprog.solve_qp(G, np.concatenate([W * w_nom, [0.0]]), C, lo)[0]
    except ValueError:  # quadprog: "constraints are inconsistent, no solution"
        return None


def _solve_relaxed_in_tiers(W, w_nom, res, w_max, penalty):
    """The filter's relaxation, written independently: the obstacle rows hard and the state limits
    slackened first; every row slackened where that is infeasible. Returns (z, obstacles_relaxed)."""
    limit = np.array([":obstacle[" not in n for n in res.names])
    z = _solve_relaxed(W, w_nom, res.A, res.b, w_max, penalty, limit)
    if z is not None:
        return z, False
    return _solve_relaxed(W, w_nom, res.A, res.b, w_max, penalty, np.ones(len(limit), bool)), True


def _hard_is_infeasible(An, bn, w_max):
    lp = linprog(np.zeros(len(w_max)), A_ub=An, b_ub=bn, bounds=list(zip(-w_max, w_max)), method="highs")
    return lp.status == 2


@pytest.mark.parametrize("configuration", ["default", "paper"])
@pytest.mark.parametrize(
    "name,weights", [("msttr", None), ("msttr", [1.0, 4.0, 9.0]), ("ssttr", None), ("ssttr", [2.0, 0.5])]
)
def test_solutions_equal_quadprog(name, weights, configuration):
    """The default configuration (each box covered by its discs, the speed term) on the default model,
    and the paper's two discs on a model they cover."""
    model_class = core.Msttr if name == "msttr" else core.Ssttr
    if configuration == "default":
        model = model_class()
        cfg = qp_only(core.default_safety_config(model))
    else:
        model = paper_sized(model_class)
        cfg = qp_only(core.paper_safety_config(model))
    if weights:
        cfg.weights = weights
    filt = core.SafetyFilter(model, cfg)
    W = np.asarray(weights or np.ones(model.nu))
    w_max = model.affine_input_max()
    u_max = model.input_max()
    # A seed of the case alone (hash() of a str changes with every interpreter: PYTHONHASHSEED).
    rng = np.random.default_rng(zlib.crc32(f"{name} {bool(weights)}".encode()))
    counts = {"ok": 0, "active": 0, "relaxed": 0, "obstacles relaxed": 0}
    # The default's nine discs come closer to more obstacles: more scenes relaxed, so more scenes.
    for _ in range(600 if configuration == "paper" else 900):
        x, obstacles = _scene(rng, name)
        u_nom = rng.uniform(-1.5, 1.5, model.nu) * u_max
        res = filt.filter(x, obstacles, u_nom)
        w_nom = model.affine_input(u_nom)
        np.testing.assert_allclose(res.w_nom, w_nom, rtol=1e-15)
        assert np.all(np.abs(res.w_safe) <= w_max * (1 + 1e-12)), "input bounds are hard"
        An, bn, zero_rows_hold = _hard_problem(res, w_max)
        if res.status == core.SafetyStatus.OK:
            counts["ok"] += 1
            counts["active"] += res.num_active_rows > 0
            ref = _solve_hard(W, w_nom, An, bn, w_max)
            np.testing.assert_allclose(res.w_safe, ref, rtol=0, atol=TOL * (1 + np.abs(ref).max()))
            assert np.all(res.margins >= -1e-9 * (1 + np.abs(res.b)))
            assert res.slack == 0 and not res.relaxed
        else:
            assert res.status == core.SafetyStatus.RELAXED, res.status_name
            counts["relaxed"] += 1
            assert (not zero_rows_hold) or _hard_is_infeasible(An, bn, w_max), (
                "relaxed although the hard QP is feasible"
            )
            ref, obstacles_relaxed = _solve_relaxed_in_tiers(W, w_nom, res, w_max, filt.slack_penalty)
            assert res.obstacles_relaxed == obstacles_relaxed
            counts["obstacles relaxed"] += obstacles_relaxed
            np.testing.assert_allclose(res.w_safe, ref[:-1], rtol=0, atol=TOL * (1 + np.abs(ref).max()))
            np.testing.assert_allclose(res.slack, ref[-1], rtol=0, atol=TOL * (1 + abs(ref[-1])))
        np.testing.assert_allclose(res.u_safe, model.physical_input(res.w_safe), rtol=1e-15)
    print(name, weights, counts)
    assert counts["active"] >= 100 and counts["relaxed"] >= 20, counts  # the test exercises both paths


def test_python_input_errors_are_clear():
    model = paper_sized(core.Msttr)  # the paper's two points, so that the counts below are simple
    filt = core.SafetyFilter(model, core.paper_safety_config(model))
    x = np.zeros(8)
    x[2] = 4
    with pytest.raises(ValueError, match=r"capacity is 32"):
        filt.filter(x, np.tile([50.0, 0.0, 1.0], (33, 1)), np.zeros(3))
    with pytest.raises(ValueError, match=r"obstacles\[1\]\.radius = 0: a disc needs a radius > 0"):
        filt.filter(x, np.array([[10, 0, 1], [10, 0, 0]]), np.zeros(3))
    with pytest.raises(ValueError, match=r"obstacles\[0\].y = nan"):
        filt.filter(x, np.array([[10, np.nan, 1]]), np.zeros(3))
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        filt.filter(x, np.zeros((2, 4)), np.zeros(3))
    with pytest.raises(ValueError, match=r"x\[2\] = nan"):
        filt.filter(np.array([0, 0, np.nan, 0, 0, 0, 0, 0]), None, np.zeros(3))
    with pytest.raises(ValueError, match=r"u_nom: expected shape \(3,\)"):
        filt.filter(x, None, np.zeros(2))
    cfg = core.paper_safety_config(model)
    points = cfg.points
    points[0].gains = core.Gains.nested([1.0, 2.0])
    cfg.points = points
    with pytest.raises(ValueError, match=r"points\[0\] \(tractor\[0\]\).gains: 2 gains given .* relative degree 3"):
        core.SafetyFilter(model, cfg)
    with pytest.raises(ValueError, match=r"nested\[1\]"):
        core.Gains.nested([1.0, 0.0])
    # Exactly the capacity is fine, and a list of Obstacle works like the array.
    res = filt.filter(x, np.tile([50.0, 0.0, 1.0], (32, 1)), np.zeros(3))
    assert res.num_obstacles_used == 32 and res.num_barriers == 2 * 32 + 10
    a = filt.filter(x, [core.Obstacle(12, 1, 1, 0.5, 0)], np.zeros(3))
    b = filt.filter(x, np.array([[12, 1, 1, 0.5, 0]]), np.zeros(3))
    np.testing.assert_array_equal(a.w_safe, b.w_safe)
    assert a.names[:2] == ["tractor[0]:obstacle[0]", "trailer[0]:obstacle[0]"]
    assert a.names[2:] == [
        "delta1_max:upper",
        "delta1_max:lower",
        "delta2_max:upper",
        "delta2_max:lower",
        "psi_max:upper",
        "psi_max:lower",
        "v_max:upper",
        "v_max:lower",
        "a_max:upper",
        "a_max:lower",
    ]
