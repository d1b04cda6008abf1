"""Randomised cross-check of mcbf's QP solver (Goldfarb-Idnani) against quadprog and DAQP.

10,000+ random feasible strictly convex QPs of the sizes met in mcbf (3-20 variables, up to
100 rows), in families that stress an active-set method: generic, duplicated and rescaled rows,
equalities (l = u) and fixed variables (lb = ub), all-zero rows, badly scaled rows, degenerate
vertices (more constraints through the solution than variables), and many active constraints.
The solution and objective must agree with both references to 1e-8 (relative); the KKT
conditions are checked on our own multipliers. Random infeasible problems (Farkas-certified)
must be reported infeasible, and quadprog must agree that they are.
"""

import zlib

import numpy as np
import pytest

quadprog = pytest.importorskip("quadprog")
daqp = pytest.importorskip("daqp")

from mcbf import _core, oracles  # noqa: E402
from oracle_judge import Answer, judge  # noqa: E402

REL = 1e-8
INF = np.inf


def _spd(rng, n):
    # Well-conditioned to moderately conditioned SPD Hessians (eigenvalues 1e-2 .. 1e2).
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    eig = 10.0 ** rng.uniform(-2, 2, n)
    H = (q * eig) @ q.T
    return 0.5 * (H + H.T)


def _base(rng, n, m, active_push=3.0):
    """A feasible QP around an interior point x0, with the unconstrained minimiser pushed out."""
    H = _spd(rng, n)
    x0 = rng.standard_normal(n)
    C = rng.standard_normal((m, n))
    s = C @ x0
    l = s - rng.uniform(0.05, 1.0, m)
    u = s + rng.uniform(0.05, 1.0, m)
    l[rng.random(m) < 0.25] = -INF
    u[rng.random(m) < 0.25] = INF
    lb = x0 - rng.uniform(0.1, 2.0, n)
    ub = x0 + rng.uniform(0.1, 2.0, n)
    lb[rng.random(n) < 0.2] = -INF
    ub[rng.random(n) < 0.2] = INF
    g = -H @ (x0 + active_push * rng.standard_normal(n))
    return dict(H=H, g=g, lb=lb, ub=ub, C=C, l=l, u=u), x0


def family_generic(rng):
    n, m = rng.integers(3, 21), rng.integers(0, 101)
    return _base(rng, n, m)[0], None


def family_duplicated(rng):
    """Rows repeated verbatim and rescaled by positive factors (redundant, degenerate)."""
    n, m = rng.integers(3, 21), rng.integers(5, 60)
    p, _ = _base(rng, n, m)
    k = rng.integers(1, m + 1)
    idx = rng.integers(0, m, k)
    scale = np.where(rng.random(k) < 0.5, 1.0, 10.0 ** rng.uniform(-3, 3, k))
    p["C"] = np.vstack([p["C"], p["C"][idx] * scale[:, None]])
    p["l"] = np.concatenate([p["l"], p["l"][idx] * scale])
    p["u"] = np.concatenate([p["u"], p["u"][idx] * scale])
    return p, None


def family_equalities(rng):
    """Equality rows (l = u), fixed variables (lb = ub), and duplicated equality rows.

    The references get the same problem without the duplicated equalities (quadprog rejects
    linearly dependent equalities); the problems are equivalent."""
    n, m = rng.integers(3, 21), rng.integers(2, 60)
    p, x0 = _base(rng, n, m)
    n_eq = rng.integers(1, max(2, n // 2))
    rows = rng.choice(m, size=min(n_eq, m), replace=False)
    p["l"][rows] = p["u"][rows] = p["C"][rows] @ x0
    fixed = rng.random(n) < 0.2
    fixed[np.flatnonzero(fixed)[max(0, n - 1 - len(rows)) :]] = False  # at most n - 1 equalities in all
    p["lb"][fixed] = p["ub"][fixed] = x0[fixed]
    ref = {k: v.copy() for k, v in p.items()}
    dup = rows[: rng.integers(0, len(rows) + 1)]
    if len(dup):
        f = 10.0 ** rng.uniform(-2, 2, len(dup))
        p["C"] = np.vstack([p["C"], p["C"][dup] * f[:, None]])
        p["l"] = np.concatenate([p["l"], p["l"][dup] * f])
        p["u"] = np.concatenate([p["u"], p["u"][dup] * f])
    return p, ref


def family_zero_rows(rng):
    """All-zero rows with 0 in [l, u]: they must be ignored."""
    n, m = rng.integers(3, 21), rng.integers(1, 60)
    p, _ = _base(rng, n, m)
    k = rng.integers(1, 10)
    p["C"] = np.vstack([p["C"], np.zeros((k, n))])
    p["l"] = np.concatenate([p["l"], np.where(rng.random(k) < 0.5, -rng.uniform(0, 1, k), -INF)])
    p["u"] = np.concatenate([p["u"], np.where(rng.random(k) < 0.5, rng.uniform(0, 1, k), INF)])
    perm = rng.permutation(len(p["l"]))
    p["C"], p["l"], p["u"] = p["C"][perm], p["l"][perm], p["u"][perm]
    ref = dict(p)
    keep = np.any(p["C"] != 0.0, axis=1)
    ref["C"], ref["l"], ref["u"] = p["C"][keep], p["l"][keep], p["u"][keep]
    return p, ref


def family_badly_scaled(rng):
    """Each row (and its bounds) multiplied by 10^k, k in [-6, 6].

    The references get the equivalent unscaled problem (DAQP's absolute tolerances cannot
    handle a 1e-6 row); we must get the same answer from the scaled one."""
    n, m = rng.integers(3, 21), rng.integers(1, 101)
    ref, _ = _base(rng, n, m)
    f = 10.0 ** rng.uniform(-6, 6, m)
    p = dict(ref)
    p["C"] = ref["C"] * f[:, None]
    p["l"] = ref["l"] * f
    p["u"] = ref["u"] * f
    return p, ref


def family_degenerate_vertex(rng):
    """More constraints through the solution than variables (primal degenerate optimum)."""
    n = rng.integers(3, 21)
    m = rng.integers(n + 1, min(100, 3 * n + 10) + 1)
    H = _spd(rng, n)
    xs = rng.standard_normal(n)
    # Rows c with c·(x - xs) >= 0 for all rows: a pointed cone at xs, so xs is a vertex.
    axis = rng.standard_normal(n)
    axis /= np.linalg.norm(axis)
    C = rng.standard_normal((m, n))
    C = C + (np.abs(C @ axis) + 0.5)[:, None] * axis[None, :]
    l = C @ xs
    u = np.full(m, INF)
    # Minimiser pulled through the vertex so that it is optimal: g = -H xs + (positive comb. of rows)
    y = rng.uniform(0.1, 1.0, m) * (rng.random(m) < 0.7)
    g = -H @ xs + C.T @ y
    lb = np.full(n, -INF)
    ub = np.full(n, INF)
    return dict(H=H, g=g, lb=lb, ub=ub, C=C, l=l, u=u), None


def family_many_active(rng):
    """Tight boxes and rows, minimiser far away: many constraints active at once."""
    n, m = rng.integers(3, 21), rng.integers(10, 101)
    p, x0 = _base(rng, n, m, active_push=50.0)
    s = p["C"] @ x0
    p["l"] = s - rng.uniform(0.0, 0.05, m)
    p["u"] = s + rng.uniform(0.0, 0.05, m)
    return p, None


def family_nearly_parallel(rng):
    """Rows that differ from another row by a relative 1e-14 .. 1e-5 (nearly dependent)."""
    n, m = rng.integers(3, 21), rng.integers(5, 60)
    p, x0 = _base(rng, n, m)
    k = rng.integers(1, 6)
    idx = rng.integers(0, m, k)
    eps = 10.0 ** rng.uniform(-14, -5, (k, 1))
    C2 = p["C"][idx] * (1.0 + eps * rng.standard_normal((k, n)))
    s = C2 @ x0
    p["C"] = np.vstack([p["C"], C2])
    p["l"] = np.concatenate([p["l"], s - rng.uniform(0.0, 0.5, k)])
    p["u"] = np.concatenate([p["u"], s + rng.uniform(0.0, 0.5, k)])
    return p, None


FAMILIES = [
    (family_generic, 3000),
    (family_duplicated, 1200),
    (family_equalities, 1200),
    (family_zero_rows, 1000),
    (family_badly_scaled, 1200),
    (family_degenerate_vertex, 1200),
    (family_many_active, 1200),
    (family_nearly_parallel, 600),
]


def quadprog_solve(p):
    x, f = quadprog.solve_qp(*oracles.quadprog_form(p))[:2]
    return x, f


def quadprog_answer(p):
    try:
        x, f = quadprog_solve(p)
    except ValueError as e:  # quadprog's only failure report
        return Answer("quadprog", None, None, False, str(e))
    return Answer("quadprog", x, f, True, "solved")


def daqp_answer(p):
    n = len(p["g"])
    C = p["C"].reshape(-1, n)
    bu = np.concatenate([p["ub"], p["u"]])
    bl = np.concatenate([p["lb"], p["l"]])
    sense = np.where(bu == bl, 5, 0).astype(np.int32)
    x, f, flag, _info = daqp.solve(p["H"], p["g"], C, bu, bl, sense, primal_tol=1e-12, iter_limit=2000)
    return Answer("daqp", np.asarray(x), f, oracles.daqp_solved(flag), oracles.daqp_status(flag))


def ours(p):
    return _core.solve_qp(p["H"], p["g"], p["lb"], p["ub"], p["C"], p["l"], p["u"])


def kkt_error(p, r):
    """Stationarity, primal feasibility, sign and complementarity residuals (relative)."""
    H, g, C = p["H"], p["g"], p["C"].reshape(-1, len(p["g"]))
    x, yb, yr = r.x, r.y_bounds, r.y_rows
    scale = 1.0 + np.abs(g).max() + np.abs(H @ x).max()
    stat = np.abs(H @ x + g + yb + C.T @ yr).max() / scale
    s = C @ x
    prim = max(np.max(p["lb"] - x, initial=0), np.max(x - p["ub"], initial=0))
    rs = 1.0 + np.abs(C).max(axis=1, initial=0) * (1 + np.abs(x).max())
    prim = max(prim, np.max((p["l"] - s) / rs, initial=0), np.max((s - p["u"]) / rs, initial=0))

    # Complementarity: y > 0 only at an active upper side, y < 0 only at an active lower side.
    # A multiplier on an infinite side is a violation in itself.
    def comp(y, val, lo, hi):
        with np.errstate(invalid="ignore"):
            up = np.where(y > 0, y * np.abs(hi - val), 0.0)
            dn = np.where(y < 0, -y * np.abs(val - lo), 0.0)
        up = np.nan_to_num(up, nan=np.inf, posinf=np.inf)
        dn = np.nan_to_num(dn, nan=np.inf, posinf=np.inf)
        return max(np.max(up, initial=0), np.max(dn, initial=0))

    compl = max(comp(yb, x, p["lb"], p["ub"]), comp(yr, s, p["l"], p["u"])) / scale
    return stat, prim, compl


@pytest.mark.parametrize("family,count", FAMILIES, ids=[f.__name__ for f, _ in FAMILIES])
def test_random_feasible_agree_with_quadprog_and_daqp(family, count):
    """mcbf's own KKT conditions hold to 1e-8, and the oracles' answers (not their status codes)
    agree with it (oracle_judge.judge)."""
    rng = np.random.default_rng(zlib.crc32(family.__name__.encode()))
    worst = dict(quadprog=0.0, daqp=0.0, stat=0.0, prim=0.0, compl=0.0)
    for trial in range(count):
        p, ref = family(rng)
        ref = ref or p
        r = ours(p)
        assert r.status == _core.QpStatus.OPTIMAL, (family.__name__, trial, r)
        errs = dict(zip(("stat", "prim", "compl"), kkt_error(p, r)))
        assert max(errs.values()) <= REL, (family.__name__, trial, errs)
        errs.update(
            judge(
                family.__name__,
                ref,
                r.x,
                r.objective,
                [quadprog_answer(ref), daqp_answer(ref)],
                REL,
                case=f"trial {trial}",
            )
        )
        for k, v in errs.items():
            worst[k] = max(worst[k], v)
    print(family.__name__, {k: f"{v:.1e}" for k, v in worst.items()})


def test_total_count_is_at_least_ten_thousand():
    assert sum(c for _, c in FAMILIES) >= 10_000


def _infeasible_farkas(rng):
    """Rows with a positive combination summing to zero whose lower bounds sum positive."""
    n = rng.integers(3, 21)
    k = rng.integers(2, min(n + 2, 15))
    C = rng.standard_normal((k, n))
    y = rng.uniform(0.1, 1.0, k)
    C[-1] = -(y[:-1] @ C[:-1]) / y[-1]
    l = rng.standard_normal(k)
    l[-1] = (1.0 + rng.uniform(0.1, 1) - y[:-1] @ l[:-1]) / y[-1]  # y·l > 0
    extra = rng.integers(0, 40)
    x0 = rng.standard_normal(n)
    Ce = rng.standard_normal((extra, n))
    se = Ce @ x0
    C = np.vstack([C, Ce])
    l = np.concatenate([l, se - 1.0])
    u = np.concatenate([np.full(k, INF), se + 1.0])
    perm = rng.permutation(len(l))
    H = _spd(rng, n)
    return dict(H=H, g=rng.standard_normal(n), lb=np.full(n, -INF), ub=np.full(n, INF), C=C[perm], l=l[perm], u=u[perm])


def _infeasible_box(rng):
    """A box and a row whose bound is out of the box's reach."""
    n = rng.integers(3, 21)
    a = rng.standard_normal(n)
    C = np.vstack([a, rng.standard_normal((rng.integers(0, 20), n))])
    l = np.concatenate([[np.abs(a).sum() * rng.uniform(1.01, 3.0)], np.full(len(C) - 1, -INF)])
    u = np.full(len(C), INF)
    return dict(H=_spd(rng, n), g=rng.standard_normal(n), lb=-np.ones(n), ub=np.ones(n), C=C, l=l, u=u)


def _infeasible_equalities(rng):
    """A fixed variable and an equality row that contradicts it."""
    n = rng.integers(3, 21)
    lb, ub = np.full(n, -INF), np.full(n, INF)
    i = rng.integers(n)
    lb[i] = ub[i] = 1.0
    f = 10.0 ** rng.uniform(-3, 3)
    C = np.zeros((1, n))
    C[0, i] = f
    return dict(
        H=_spd(rng, n), g=rng.standard_normal(n), lb=lb, ub=ub, C=C, l=np.array([2.0 * f]), u=np.array([2.0 * f])
    )


def _infeasible_zero_row(rng):
    n = rng.integers(3, 21)
    C = np.vstack([rng.standard_normal((3, n)), np.zeros((1, n))])
    return dict(
        H=_spd(rng, n),
        g=np.zeros(n),
        lb=np.full(n, -INF),
        ub=np.full(n, INF),
        C=C,
        l=np.array([-INF, -INF, -INF, rng.uniform(0.1, 1)]),
        u=np.full(4, INF),
    )


@pytest.mark.parametrize("maker", [_infeasible_farkas, _infeasible_box, _infeasible_equalities, _infeasible_zero_row])
def test_random_infeasible_reported(maker):
    rng = np.random.default_rng(zlib.crc32(maker.__name__.encode()))
    for trial in range(300):
        p = maker(rng)
        r = ours(p)
        assert r.status == _core.QpStatus.INFEASIBLE, (maker.__name__, trial, r)
        assert r.status_name == "infeasible"
        assert r.iterations <= 200
        with pytest.raises(ValueError, match="no solution"):  # the reference agrees
            quadprog_solve(p)
