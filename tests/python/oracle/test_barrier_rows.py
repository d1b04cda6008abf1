"""The safety filter's constraint rows against an independent SymPy derivation.

The models are oracle_model.py's SymPy model of the paper's equations (23) (MSTTR) and its δ2 = 0
reading with the affine input w = [a, tan δ1] (SSTTR, docs/paper-notes.md); Lie derivatives, including the time
derivative of a moving obstacle, are taken symbolically; the rows
    a = −L_g L_f^(r−1) h,   b = L_f^r h + Σ_j c_j L_f^j h
are lambdified once and evaluated vectorised at >= 1,000 random states and obstacles, then compared
with SafetyFilter.rows (relative 1e-9). The relative degrees are found symbolically too: the input
must vanish from every lower derivative.
"""

import functools

import numpy as np
import pytest
import sympy as sp

import mcbf._core as core
import oracle_model
from paper_vehicle import paper_sized
from qp_layer import qp_only

L1, L2 = oracle_model.L1, oracle_model.L2
N_STATES = 1000
N_OBSTACLES = 3
RTOL = 1e-9


def _poly(nested):
    """Coefficients c_0..c_(r-1) of prod (s + k_j), computed with SymPy (not the library)."""
    s = sp.Symbol("s")
    p = sp.Poly(sp.prod([s + k for k in nested]), s)
    c = p.all_coeffs()[::-1]
    return [float(v) for v in c[:-1]]


class SymModel:
    """The drift f(x), G(x) and points of oracle_model.py's SymPy model (affine input), with the
    obstacle's symbols, Lie derivatives and barriers."""

    def __init__(self, name):
        self.t = sp.Symbol("t")
        self.ox, self.oy, self.orad, self.ovx, self.ovy, self.rho = sp.symbols("ox oy orad ovx ovy rho")
        m = oracle_model.symbolic(name, L1, L2)
        self.x = list(m.state)
        self.f = list(m.f)
        self.G = m.G
        self.points = m.points

    def lie(self, h):
        """d/dt of h(x, t) along the drift (obstacle motion through t)."""
        return sum(sp.diff(h, xi) * fi for xi, fi in zip(self.x, self.f)) + sp.diff(h, self.t)

    def lg(self, h):
        return [sum(sp.diff(h, xi) * self.G[i, k] for i, xi in enumerate(self.x)) for k in range(self.G.shape[1])]

    def derivatives(self, h, max_order=4):
        """h, L h, ..., up to the relative degree r; returns (list, r, L_g L_f^(r-1) h)."""
        hs = [h]
        for r in range(1, max_order + 1):
            row = [sp.simplify(e) for e in self.lg(hs[-1])]
            if any(e != 0 for e in row):
                hs.append(self.lie(hs[-1]))
                return hs, r, row
            hs.append(self.lie(hs[-1]))
        raise AssertionError(f"no input up to order {max_order}")

    def obstacle_h(self, body):
        px, py = self.points[body]
        ox = self.ox + self.ovx * self.t
        oy = self.oy + self.ovy * self.t
        return (px - ox) ** 2 + (py - oy) ** 2 - (self.rho + self.orad) ** 2


@functools.cache
def _row_functions(name, kind, which, gains):
    """Lambdified (a(x, o), b(x, o)) for one barrier kind; kind 'point' (which = body) or 'limit'."""
    sm = SymModel(name)
    if kind == "point":
        h = sm.obstacle_h(which)
    else:
        index, limit, upper = which
        h = (limit - sm.x[index]) if upper else (sm.x[index] + limit)
    hs, r, lg = sm.derivatives(h)
    c = _poly(gains)
    assert len(c) == r
    b = hs[r] + sum(cj * hj for cj, hj in zip(c, hs[:r]))
    args = [*sm.x, sm.ox, sm.oy, sm.orad, sm.ovx, sm.ovy, sm.rho, sm.t]
    fa = [sp.lambdify(args, -e, "numpy") for e in lg]
    fb = sp.lambdify(args, b, "numpy")
    return r, fa, fb


def _eval(fn, X, O, rho):
    n = X.shape[0]
    args = [X[:, i] for i in range(X.shape[1])] + [O[:, i] for i in range(5)] + [np.full(n, rho), np.zeros(n)]
    return np.broadcast_to(np.asarray(fn(*args), dtype=float), (n,))


def _random_msttr(rng, n):
    return np.column_stack(
        [
            rng.uniform(-30, 30, n),
            rng.uniform(-30, 30, n),
            rng.uniform(-3, 15, n),
            rng.uniform(-1, 1, n),
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-0.75, 0.75, n),
            rng.uniform(-0.75, 0.75, n),
            rng.uniform(-0.75, 0.75, n),
        ]
    )


def _random_ssttr(rng, n):
    return np.column_stack(
        [
            rng.uniform(-30, 30, n),
            rng.uniform(-30, 30, n),
            rng.uniform(-3, 15, n),
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-0.75, 0.75, n),
        ]
    )


def _random_obstacles(rng, X, n_obs):
    """Obstacles near the vehicle, half of them moving."""
    n = X.shape[0]
    O = np.zeros((n, n_obs, 5))
    O[:, :, 0] = X[:, None, 0] + rng.uniform(-25, 25, (n, n_obs))
    O[:, :, 1] = X[:, None, 1] + rng.uniform(-25, 25, (n, n_obs))
    O[:, :, 2] = rng.uniform(0.3, 2.5, (n, n_obs))
    moving = rng.random((n, n_obs)) < 0.5
    O[:, :, 3] = np.where(moving, rng.uniform(-3, 3, (n, n_obs)), 0.0)
    O[:, :, 4] = np.where(moving, rng.uniform(-3, 3, (n, n_obs)), 0.0)
    return O


CASES = {
    # model: (constructor, random states, points [(body, rho, nested gains)], state limits [(index, nested gains)])
    "msttr": (
        functools.partial(paper_sized, core.Msttr),
        _random_msttr,
        [("tractor", 3.6, (1.0, 2.0, 2.0)), ("trailer", 2.0, (4.0, 4.0))],
        [(6, (5.0,)), (7, (5.0,)), (5, (2.0, 5.0)), (2, (2.0, 5.0)), (3, (5.0,))],
    ),  # δ1, δ2, ψ, v, a
    "ssttr": (
        functools.partial(paper_sized, core.Ssttr),
        _random_ssttr,
        [("tractor", 3.6, (1.0, 2.0)), ("trailer", 2.0, (4.0, 4.0))],
        [(4, (5.0,)), (2, (5.0,))],
    ),  # ψ, v
}


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
def test_rows_match_sympy(name):
    make, random_states, points, limits = CASES[name]
    model = make()
    filt = core.SafetyFilter(model, core.paper_safety_config(model))  # the gains listed in CASES
    cfg = filt.config
    assert [(p.clearance, tuple(p.gains.values)) for p in cfg.points] == [(rho, g) for _, rho, g in points]
    assert [(s.index, tuple(s.gains.values)) for s in cfg.state_limits] == [(i, g) for i, g in limits]

    rng = np.random.default_rng(4 if name == "msttr" else 5)
    X = random_states(rng, N_STATES)
    O = _random_obstacles(rng, X, N_OBSTACLES)

    # Expected rows, vectorised: for each point, each obstacle; then each limit (upper, lower).
    expected_A, expected_b, degrees = [], [], []
    for body, rho, gains in points:
        r, fa, fb = _row_functions(name, "point", body, gains)
        degrees.append(r)
        for k in range(N_OBSTACLES):
            expected_A.append(np.column_stack([_eval(f, X, O[:, k], rho) for f in fa]))
            expected_b.append(_eval(fb, X, O[:, k], rho))
    limit_values = filt.state_limit_values
    for (index, gains), limit in zip(limits, limit_values):
        for upper in (True, False):
            r, fa, fb = _row_functions(name, "limit", (index, limit, upper), gains)
            if upper:
                degrees.append(r)
            expected_A.append(np.column_stack([_eval(f, X, O[:, 0], 0.0) for f in fa]))
            expected_b.append(_eval(fb, X, O[:, 0], 0.0))
    expected_A = np.stack(expected_A, axis=1)  # (n, rows, nu)
    expected_b = np.stack(expected_b, axis=1)

    assert filt.point_degrees + filt.state_limit_degrees == degrees, "AD and SymPy disagree on relative degrees"

    A = np.empty_like(expected_A)
    b = np.empty_like(expected_b)
    for i in range(N_STATES):
        A[i], b[i] = filt.rows(X[i], O[i])
    scale_a = np.maximum(1.0, np.abs(expected_A).max(axis=2, keepdims=True))
    scale_b = np.maximum(1.0, np.abs(expected_b))
    err_a = np.abs(A - expected_A) / scale_a
    err_b = np.abs(b - expected_b) / scale_b
    print(f"{name}: worst row error {err_a.max():.2e}, bound error {err_b.max():.2e}")
    assert err_a.max() < RTOL, f"worst row error {err_a.max():.3g}"
    assert err_b.max() < RTOL, f"worst bound error {err_b.max():.3g}"


def test_paper_degrees_and_rows_from_notes():
    """The hand-derived decoupling rows of docs/paper-notes.md, re-derived here symbolically (a second opinion)."""
    sm = SymModel("msttr")
    x1, y1, v, _a, th, psi, d1, d2 = sm.x
    _, r1, lg1 = sm.derivatives(sm.obstacle_h("tractor").subs({sm.ovx: 0, sm.ovy: 0}))
    _, r2, lg2 = sm.derivatives(sm.obstacle_h("trailer").subs({sm.ovx: 0, sm.ovy: 0}))
    assert (r1, r2) == (3, 2)
    dx, dy = x1 - sm.ox, y1 - sm.oy
    expected1 = [
        2 * (dx * sp.cos(th) + dy * sp.sin(th)),
        -2 * v**2 * (dx * sp.sin(th) - dy * sp.cos(th)) / (L1 * sp.cos(d1) ** 2),
        0,
    ]
    expected2 = [0, 0, 2 * v * sp.cos(psi) / sp.cos(d2) ** 2 * (dx * sp.sin(th - psi) - dy * sp.cos(th - psi))]
    for got, want in zip(lg1 + lg2, expected1 + expected2):
        assert sp.simplify(sp.expand_trig(got - want)) == 0


def test_nested_and_coefficient_forms_give_the_same_rows():
    model = paper_sized(core.Msttr)
    nested = core.SafetyFilter(model, core.paper_safety_config(model))
    cfg = core.paper_safety_config(model)
    points = cfg.points
    points[0].gains = core.Gains.coefficients(_poly([1, 2, 2]))  # [4, 8, 5], by SymPy
    points[1].gains = core.Gains.coefficients(_poly([4, 4]))  # [16, 8]
    cfg.points = points
    coeff = core.SafetyFilter(model, cfg)
    assert _poly([1, 2, 2]) == [4.0, 8.0, 5.0]
    assert core.Gains.nested([1, 2, 2]).polynomial == [4.0, 8.0, 5.0]
    rng = np.random.default_rng(6)
    X = _random_msttr(rng, 200)
    O = _random_obstacles(rng, X, 4)
    for x, o in zip(X, O):
        A1, b1 = nested.rows(x, o)
        A2, b2 = coeff.rows(x, o)
        np.testing.assert_allclose(A1, A2, rtol=0, atol=0)
        np.testing.assert_allclose(b1, b2, rtol=1e-14, atol=1e-12)
    # And the SSTTR's ECBF: K'1 = [1, 2] as coefficients is the nested chain [1, 1].
    s = paper_sized(core.Ssttr)
    ecbf = core.SafetyFilter(s, core.ecbf_config(s))
    cfg = core.ecbf_config(s)
    points = cfg.points
    points[0].gains = core.Gains.nested([1.0, 1.0])
    cfg.points = points
    ecbf_nested = core.SafetyFilter(s, cfg)
    for x, o in zip(_random_ssttr(rng, 100), O[:100]):
        A1, b1 = ecbf.rows(x, o)
        A2, b2 = ecbf_nested.rows(x, o)
        np.testing.assert_allclose(A1, A2, rtol=0, atol=0)
        np.testing.assert_allclose(b1, b2, rtol=1e-14, atol=1e-12)


def test_paper_literal_gains_warn_and_are_flagged():
    g = core.Gains.coefficients([1, 2, 2])
    assert not g.theorem_backed
    roots = np.array(g.roots)
    assert np.sum(np.abs(roots.imag) > 0.5) == 2  # (s + 1)(s^2 + s + 1)
    np.testing.assert_allclose(np.sort_complex(roots), np.sort_complex(np.roots([1, 2, 2, 1])), atol=1e-12)
    assert core.Gains.coefficients([4, 8, 5]).theorem_backed
    assert core.Gains.coefficients([1, 2]).theorem_backed  # (s + 1)^2, a double root
    assert not core.Gains.coefficients([1, -2]).theorem_backed
    model = paper_sized(core.Msttr)
    cfg = qp_only(core.paper_safety_config(model))  # Theorem 2's guarantee: the paper's filter
    points = cfg.points
    points[0].gains = g
    cfg.points = points
    with pytest.warns(core.GainWarning, match=r"tractor\[0\]"):
        filt = core.SafetyFilter(model, cfg)
    assert not filt.gains_theorem_backed
    x = np.zeros(8)
    x[2] = 4.0
    res = filt.filter(x, [core.Obstacle(30.0, 1.0, 1.0)], np.zeros(3))
    assert not res.gains_theorem_backed and not res.guarantee_holds
    # The theorem-backed defaults do not warn.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        core.SafetyFilter(model)
        core.SafetyFilter(core.Msttr())
        core.SafetyFilter(paper_sized(core.Ssttr), core.ecbf_config(core.Ssttr()))
