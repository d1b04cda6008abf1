"""The tests' own model of the two tractor-trailers, in NumPy and in SymPy: the oracle that mcbf's C++
models, barriers and linearisation are checked against. Typed from the paper's equations (23)-(24)
and its δ2 = 0 reading for the SSTTR (docs/paper-notes.md), it imports nothing from mcbf, so that a
mistake in the C++ cannot hide behind the same mistake here.

MSTTR, eq. (23): state x = [x1, y1, v, a, θ, ψ, δ1, δ2], input u = [J, ω1, ω2];
    ẋ1 = v cos θ,  ẏ1 = v sin θ,  v̇ = a,  ȧ = J,  θ̇ = v tan δ1 / l1,
    ψ̇ = v tan δ1 / l1 − v (tan δ2 cos ψ + sin ψ) / l2,  δ̇1 = ω1,  δ̇2 = ω2.
SSTTR, δ2 = 0 with a and δ1 as inputs: state x = [x1, y1, v, θ, ψ], input u = [a, δ1], and the affine
input w = [a, tan δ1] (the model is input-affine in w: ẋ = f(x) + G(x) w).
Body points, eq. (24): the tractor's p1 = (x1, y1) with heading θ; the trailer's
p2 = p1 − l2 (cos(θ − ψ), sin(θ − ψ)) with heading θ − ψ.
A disc obstacle o(t) = o + v_o t of radius r and a point p with clearance ρ have the barrier
h = |p − o(t)|² − (ρ + r)².

The NumPy functions take one state (shape (nx,)) or a batch (shape (n, nx)), components on the last
axis. The SymPy model (symbolic(), lambdified()) takes l1 and l2 as symbols or as numbers.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

#: The paper's lengths [m]: tractor wheelbase l1, hitch to trailer axle l2 (Table 1).
L1, L2 = 2.5, 5.5

STATE_NAMES = {
    "msttr": ("x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"),
    "ssttr": ("x1", "y1", "v", "theta", "psi"),
}
INPUT_NAMES = {"msttr": ("jerk", "omega1", "omega2"), "ssttr": ("accel", "delta1")}
#: The affine input: the MSTTR's is its physical input, the SSTTR's replaces δ1 by tan δ1.
AFFINE_INPUT_NAMES = {"msttr": INPUT_NAMES["msttr"], "ssttr": ("accel", "tan_delta1")}


def index(name: str, state: str) -> int:
    """The index of a state component, e.g. index("ssttr", "theta") == 3."""
    return STATE_NAMES[name].index(state)


# ---------------------------------------------------------------- NumPy


def _components(x, u):
    """The components of x and u, the functions to use on them and how to pack the result: plain
    floats and math for one state (a plant loop evaluates F millions of times), arrays and NumPy
    for a batch."""
    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    if x.ndim == 1 and u.ndim == 1:
        return x.tolist(), u.tolist(), math, np.array
    return (
        list(np.moveaxis(x, -1, 0)),
        list(np.moveaxis(u, -1, 0)),
        np,
        lambda parts: np.stack(np.broadcast_arrays(*parts), axis=-1),
    )


def msttr_flow(x, u, l1: float = L1, l2: float = L2) -> np.ndarray:
    """F(x, u) of eq. (23); x (..., 8), u = [J, ω1, ω2] (..., 3)."""
    (_, _, v, a, th, psi, d1, d2), (jerk, w1, w2), m, pack = _components(x, u)
    yaw = v / l1 * m.tan(d1)
    return pack(
        [v * m.cos(th), v * m.sin(th), a, jerk, yaw, yaw - v / l2 * (m.tan(d2) * m.cos(psi) + m.sin(psi)), w1, w2]
    )


def ssttr_flow(x, u, l1: float = L1, l2: float = L2, affine: bool = False) -> np.ndarray:
    """F(x, u) of the SSTTR; x (..., 5), u = [a, δ1] (..., 2), or with affine=True w = [a, tan δ1]."""
    (_, _, v, th, psi), (a, steer), m, pack = _components(x, u)
    yaw = v / l1 * (steer if affine else m.tan(steer))
    return pack([v * m.cos(th), v * m.sin(th), a, yaw, yaw - v / l2 * m.sin(psi)])


def flow(name: str, l1: float = L1, l2: float = L2, affine: bool = False):
    """F of model `name` as a function (x, u) -> ẋ; with affine=True the SSTTR takes w = [a, tan δ1]."""
    if name == "msttr":
        return lambda x, u: msttr_flow(x, u, l1, l2)
    return lambda x, u: ssttr_flow(x, u, l1, l2, affine)


def rk4_step(f, x, u, dt: float) -> np.ndarray:
    """One classical Runge-Kutta step of ẋ = f(x, u) with u held."""
    k1 = f(x, u)
    k2 = f(x + 0.5 * dt * k1, u)
    k3 = f(x + 0.5 * dt * k2, u)
    k4 = f(x + dt * k3, u)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk4_hold(f, x, u, duration: float, h: float) -> np.ndarray:
    """RK4 steps of h (round(duration / h) of them) with u held: the plant over one control period."""
    for _ in range(round(duration / h)):
        x = rk4_step(f, x, u, h)
    return x


def poses(name: str, x, l2: float = L2) -> tuple[np.ndarray, np.ndarray]:
    """(tractor, trailer) poses [x, y, heading] of eq. (24), each (..., 3)."""
    x = np.asarray(x, dtype=float)
    th, psi = x[..., index(name, "theta")], x[..., index(name, "psi")]
    heading = th - psi
    tractor = np.stack([x[..., 0], x[..., 1], th], axis=-1)
    trailer = np.stack([x[..., 0] - l2 * np.cos(heading), x[..., 1] - l2 * np.sin(heading), heading], axis=-1)
    return tractor, trailer


def body_points(name: str, x, l2: float = L2) -> tuple[np.ndarray, np.ndarray]:
    """(p1, p2): the tractor's and the trailer's reference points, each (..., 2)."""
    tractor, trailer = poses(name, x, l2)
    return tractor[..., :2], trailer[..., :2]


def disc_barrier(p, centre, clearance, radius) -> np.ndarray:
    """h = |p − o|² − (ρ + r)² of a point p (..., 2) and a disc at `centre` (..., 2)."""
    d = np.asarray(p, dtype=float) - np.asarray(centre, dtype=float)
    return np.sum(d**2, axis=-1) - (np.asarray(clearance) + np.asarray(radius)) ** 2


def msttr_appendix_ltv(xr, ur, ts: float, l1: float = L1, l2: float = L2):
    """A_k, B_k, C_k of the MSTTR as the paper's appendix prints them, with its errata corrected
    (docs/paper-notes.md): C_k rows 1-2 with the factor T_s the paper omits, and c61 as derived from
    the model's Jacobian."""
    _, _, v, _, th, psi, d1, d2 = xr
    t1, t2 = np.tan(d1), np.tan(d2)
    T = ts
    A = np.eye(8)
    A[0, 2], A[0, 4] = np.cos(th) * T, -v * np.sin(th) * T
    A[1, 2], A[1, 4] = np.sin(th) * T, v * np.cos(th) * T
    A[2, 3] = T
    A[4, 2], A[4, 6] = t1 / l1 * T, v / l1 * (1 + t1**2) * T
    A[5, 2] = (t1 / l1 - (t2 * np.cos(psi) + np.sin(psi)) / l2) * T
    A[5, 5] = 1 - v / l2 * (-t2 * np.sin(psi) + np.cos(psi)) * T
    A[5, 6] = v / l1 * (1 + t1**2) * T
    A[5, 7] = -v / l2 * (1 + t2**2) * np.cos(psi) * T
    B = np.zeros((8, 3))
    B[3, 0] = B[6, 1] = B[7, 2] = T
    c = np.zeros(8)
    c[0] = v * th * np.sin(th) * T
    c[1] = -v * th * np.cos(th) * T
    c[4] = -v / l1 * (1 + t1**2) * d1 * T
    c[5] = (
        v / l2 * (np.cos(psi) - t2 * np.sin(psi)) * psi
        - v / l1 * (1 + t1**2) * d1
        + v / l2 * np.cos(psi) * (1 + t2**2) * d2
    ) * T
    return A, B, c


# ---------------------------------------------------------------- SymPy


@dataclass(frozen=True)
class Symbolic:
    """One model, symbolically. F is the right-hand side with the physical input; f and G the
    input-affine form ẋ = f(x) + G(x) w in the affine input (the physical one for the MSTTR)."""

    name: str
    state: tuple  #: state symbols, in the order of STATE_NAMES
    inputs: tuple  #: physical input symbols
    affine: tuple  #: affine input symbols (the same as `inputs` for the MSTTR)
    l1: sp.Expr  #: a symbol, or the number it was built with
    l2: sp.Expr
    F: sp.Matrix  #: F(x, u)
    f: sp.Matrix  #: drift f(x)
    G: sp.Matrix  #: G(x), nx × len(affine)
    points: dict  #: "tractor", "trailer" -> (px, py) of eq. (24)

    def symbol(self, state_name: str) -> sp.Symbol:
        return self.state[STATE_NAMES[self.name].index(state_name)]


@functools.cache
def symbolic(name: str, l1: float | None = None, l2: float | None = None) -> Symbolic:
    """The model `name` ('msttr' or 'ssttr') in SymPy, with l1, l2 as symbols (None) or numbers."""
    x1, y1, v, a, th, psi, d1, d2 = sp.symbols("x1 y1 v a theta psi delta1 delta2", real=True)
    jerk, w1, w2, t1 = sp.symbols("J omega1 omega2 tan_delta1", real=True)
    l1_ = sp.Symbol("l1", positive=True) if l1 is None else sp.Float(l1)
    l2_ = sp.Symbol("l2", positive=True) if l2 is None else sp.Float(l2)
    # Eq. (23).
    rhs = {
        x1: v * sp.cos(th),
        y1: v * sp.sin(th),
        v: a,
        a: jerk,
        th: v / l1_ * sp.tan(d1),
        psi: v / l1_ * sp.tan(d1) - v / l2_ * (sp.tan(d2) * sp.cos(psi) + sp.sin(psi)),
        d1: w1,
        d2: w2,
    }
    if name == "msttr":
        state, inputs = (x1, y1, v, a, th, psi, d1, d2), (jerk, w1, w2)
        affine = inputs
        F = sp.Matrix([rhs[s] for s in state])
        F_affine = F
    elif name == "ssttr":
        # "An SSTTR model can be obtained by substituting delta2 = 0": a and delta1 become inputs.
        state, inputs = (x1, y1, v, th, psi), (a, d1)
        affine = (a, t1)
        F = sp.Matrix([rhs[s].subs(d2, 0) for s in state])
        F_affine = F.subs(sp.tan(d1), t1)
        assert not F_affine.has(d1), "the SSTTR's steering enters through tan(delta1) only"
    else:
        raise ValueError(f"model = {name!r}: expected 'msttr' or 'ssttr'")
    W = sp.Matrix(affine)
    f = F_affine.subs(dict.fromkeys(affine, 0))
    G = F_affine.jacobian(W)
    assert sp.simplify(f + G * W - F_affine) == sp.zeros(len(state), 1), "not affine in the input"
    points = {"tractor": (x1, y1), "trailer": (x1 - l2_ * sp.cos(th - psi), y1 - l2_ * sp.sin(th - psi))}
    return Symbolic(name, state, inputs, affine, l1_, l2_, F, f, G, points)


@functools.cache
def lambdified(name: str) -> dict:
    """NumPy functions of the SymPy model with symbolic lengths, each called as fn(x, u_or_w, l1, l2):
    "F", "dFdx", "dFdu" (physical input u), "f", "G" (affine input w). They return what lambdify
    returns (nested lists or arrays); evaluate() makes float arrays of them."""
    m = symbolic(name)
    X = sp.Matrix(m.state)
    args = (list(m.state), list(m.inputs), m.l1, m.l2)
    args_w = (list(m.state), list(m.affine), m.l1, m.l2)
    lam = lambda expr, a_: sp.lambdify(a_, expr, "numpy")  # noqa: E731
    return {
        "F": lam(m.F, args),
        "dFdx": lam(m.F.jacobian(X), args),
        "dFdu": lam(m.F.jacobian(sp.Matrix(m.inputs)), args),
        "f": lam(m.f, args_w),
        "G": lam(m.G, args_w),
    }


def evaluate(name: str, what: str, x, u, l1: float = L1, l2: float = L2) -> np.ndarray:
    """lambdified(name)[what] at (x, u) as a float array: F, f of shape (nx,); the Jacobians, G 2-D."""
    out = np.array(lambdified(name)[what](list(x), list(u), l1, l2), dtype=float)
    return out.ravel() if what in ("F", "f") else out
