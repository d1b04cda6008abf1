"""The MSTTR and SSTTR models against an independent SymPy derivation of the paper's equations
(23)-(24), and against central finite differences; the input-affine form; indices, limits,
poses and parameters."""

import functools
import pickle

import numpy as np
import pytest
import sympy as sp

from mcbf import _core

N_STATES = 1000


# ---- the paper's model, derived here symbolically (shares nothing with the C++) ----

@functools.lru_cache(maxsize=None)
def sympy_model(name):
    """Lambdified F, dF/dx, dF/du, f, G (affine input) for 'msttr' or 'ssttr'; each takes
    (x, u_or_w, l1, l2)."""
    x1, y1, v, a, th, psi, d1, d2 = sp.symbols("x1 y1 v a theta psi delta1 delta2", real=True)
    jerk, w1, w2, l1, l2 = sp.symbols("J omega1 omega2 l1 l2", real=True)
    # Eq. (23).
    rhs = {
        x1: v * sp.cos(th),
        y1: v * sp.sin(th),
        v: a,
        a: jerk,
        th: v / l1 * sp.tan(d1),
        psi: v / l1 * sp.tan(d1) - v / l2 * (sp.tan(d2) * sp.cos(psi) + sp.sin(psi)),
        d1: w1,
        d2: w2,
    }
    if name == "msttr":
        state = [x1, y1, v, a, th, psi, d1, d2]
        inputs = [jerk, w1, w2]
        F = sp.Matrix([rhs[s] for s in state])
        affine = inputs
        F_affine = F
    else:
        # "An SSTTR model can be obtained by substituting delta2 = 0": a and delta1 become inputs.
        state = [x1, y1, v, th, psi]
        inputs = [a, d1]
        F = sp.Matrix([rhs[s].subs(d2, 0) for s in state])
        t1 = sp.symbols("t1", real=True)  # the affine input tan(delta1)
        affine = [a, t1]
        F_affine = F.subs(sp.tan(d1), t1)
    X, U, W = sp.Matrix(state), sp.Matrix(inputs), sp.Matrix(affine)
    assert not F_affine.has(sp.tan(d1)) or name == "msttr"
    f = F_affine.subs({w: 0 for w in affine})
    G = F_affine.jacobian(W)
    assert sp.simplify(f + G * W - F_affine) == sp.zeros(len(state), 1)  # affine in W indeed
    args = (list(state), list(inputs), l1, l2)
    args_w = (list(state), list(affine), l1, l2)
    lam = lambda expr, a_: sp.lambdify(a_, expr, "numpy")  # noqa: E731
    return {
        "F": lam(F, args),
        "dFdx": lam(F.jacobian(X), args),
        "dFdu": lam(F.jacobian(U), args),
        "f": lam(f, args_w),
        "G": lam(G, args_w),
    }


def evaluate(fn, x, u, params):
    return np.array(fn(list(x), list(u), params.l1, params.l2), dtype=float)


def non_default(model):
    """The same kind of model with other lengths, so that l1 and l2 are exercised."""
    if isinstance(model, _core.Msttr):
        return _core.Msttr(_core.MsttrParams(l1=3.1, l2=7.3))
    return _core.Ssttr(_core.SsttrParams(l1=3.1, l2=7.3))


@pytest.fixture(params=["default", "other lengths"])
def any_model(model, request):
    return model if request.param == "default" else non_default(model)


# ---- against SymPy ----

def test_dynamics_and_jacobians_match_sympy(any_model, make_states, make_inputs):
    ref = sympy_model(any_model.name)
    p = any_model.params
    xs, us = make_states(any_model, N_STATES), make_inputs(any_model, N_STATES)
    ours = [(any_model.dynamics(x, u),) + tuple(any_model.jacobians(x, u)) for x, u in zip(xs, us)]
    theirs = [(evaluate(ref["F"], x, u, p).ravel(), evaluate(ref["dFdx"], x, u, p), evaluate(ref["dFdu"], x, u, p))
              for x, u in zip(xs, us)]
    for k, what in enumerate(["F", "dF/dx", "dF/du"]):
        np.testing.assert_allclose(np.array([o[k] for o in ours]), np.array([t[k] for t in theirs]),
                                   rtol=1e-12, atol=1e-12, err_msg=what)


def test_affine_form_matches_sympy_and_dynamics(any_model, make_states, make_inputs):
    ref = sympy_model(any_model.name)
    p = any_model.params
    xs, us = make_states(any_model, N_STATES), make_inputs(any_model, N_STATES)
    ws = np.array([any_model.affine_input(u) for u in us])
    f = np.array([any_model.drift(x) for x in xs])
    G = np.array([any_model.input_matrix(x) for x in xs])
    F = np.array([any_model.dynamics(x, u) for x, u in zip(xs, us)])
    np.testing.assert_allclose(f, [evaluate(ref["f"], x, w, p).ravel() for x, w in zip(xs, ws)], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(G, [evaluate(ref["G"], x, w, p) for x, w in zip(xs, ws)], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f + np.einsum("nij,nj->ni", G, ws), F, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose([any_model.physical_input(w) for w in ws], us, rtol=1e-14, atol=1e-15)


def test_ssttr_affine_input_is_tan_delta1(ssttr):
    u = np.array([0.3, -0.5])
    np.testing.assert_allclose(ssttr.affine_input(u), [0.3, np.tan(-0.5)])
    np.testing.assert_allclose(ssttr.affine_input_max(), [ssttr.params.limits.a_max, np.tan(ssttr.params.limits.delta1_max)])


def test_msttr_affine_input_is_the_input(msttr):
    u = np.array([0.3, -0.5, 0.2])
    np.testing.assert_array_equal(msttr.affine_input(u), u)
    np.testing.assert_array_equal(msttr.physical_input(u), u)
    np.testing.assert_array_equal(msttr.affine_input_max(), msttr.input_max())


# ---- against finite differences ----

def central_differences(model, x, u):
    def column(fun, z, j):
        h = 1e-6 * (1.0 + abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        return (fun(zp) - fun(zm)) / (2 * h)

    dfdx = np.column_stack([column(lambda z: model.dynamics(z, u), x, j) for j in range(model.nx)])
    dfdu = np.column_stack([column(lambda z: model.dynamics(x, z), u, j) for j in range(model.nu)])
    return dfdx, dfdu


def test_jacobians_match_finite_differences(any_model, make_states, make_inputs):
    xs, us = make_states(any_model, N_STATES), make_inputs(any_model, N_STATES)
    for x, u in zip(xs, us):
        dfdx, dfdu = any_model.jacobians(x, u)
        ndx, ndu = central_differences(any_model, x, u)
        # Relative 1e-6, with a floor of 1 so that exact zeros compare absolutely.
        assert np.all(np.abs(dfdx - ndx) <= 1e-6 * np.maximum(1.0, np.abs(ndx))), (x, u)
        assert np.all(np.abs(dfdu - ndu) <= 1e-6 * np.maximum(1.0, np.abs(ndu))), (x, u)


# ---- names, limits, poses, parameters ----

def test_named_indices(msttr, ssttr):
    for model, names in [(msttr, ["x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"]),
                         (ssttr, ["x1", "y1", "v", "theta", "psi"])]:
        assert list(model.state_names) == names
        assert model.nx == len(names)
        for i, n in enumerate(names):
            assert model.state_index[n] == i
            assert getattr(type(model), n.upper()) == i
    assert list(msttr.input_names) == ["jerk", "omega1", "omega2"] and msttr.nu == 3
    assert (_core.Msttr.JERK, _core.Msttr.OMEGA1, _core.Msttr.OMEGA2) == (0, 1, 2)
    assert list(ssttr.input_names) == ["accel", "delta1"] and ssttr.nu == 2
    assert (_core.Ssttr.ACCEL, _core.Ssttr.DELTA1, _core.Ssttr.TAN_DELTA1) == (0, 1, 1)


def test_limits_come_from_the_params():
    lim = _core.MsttrLimits(v_max=7.0, a_max=0.5, psi_max=0.6, delta1_max=0.5, delta2_max=0.4, jerk_max=1.1,
                            omega1_max=0.9, omega2_max=0.3)
    m = _core.Msttr(_core.MsttrParams(limits=lim))
    np.testing.assert_array_equal(m.state_max(), [np.inf, np.inf, 7.0, 0.5, np.inf, 0.6, 0.5, 0.4])
    np.testing.assert_array_equal(m.input_max(), [1.1, 0.9, 0.3])
    s = _core.Ssttr(_core.SsttrParams(limits=_core.SsttrLimits(v_max=6.0, a_max=0.7, psi_max=0.5, delta1_max=0.6)))
    np.testing.assert_array_equal(s.state_max(), [np.inf, np.inf, 6.0, np.inf, 0.5])
    np.testing.assert_array_equal(s.input_max(), [0.7, 0.6])


def test_paper_defaults():
    p = _core.MsttrParams()
    assert (p.l1, p.l2) == (2.5, 5.5)
    lim = p.limits
    assert (lim.v_max, lim.a_max, lim.psi_max, lim.delta1_max, lim.delta2_max) == (20.0, 1.0, 0.784, 0.784, 0.784)
    assert (lim.jerk_max, lim.omega1_max, lim.omega2_max) == (2.5, 1.5, 0.5)


def test_poses_follow_eq_24(any_model, make_states):
    l2 = any_model.params.l2
    cls = type(any_model)
    for x in make_states(any_model, 200):
        tractor = any_model.pose(x, _core.Body.TRACTOR)
        assert (tractor.x, tractor.y, tractor.heading) == (x[cls.X1], x[cls.Y1], x[cls.THETA])
        trailer = any_model.pose(x, _core.Body.TRAILER)
        heading = x[cls.THETA] - x[cls.PSI]
        np.testing.assert_allclose(trailer.to_array(),
                                   [x[cls.X1] - l2 * np.cos(heading), x[cls.Y1] - l2 * np.sin(heading), heading],
                                   rtol=0, atol=1e-12)
        for body, pose in [(_core.Body.TRACTOR, tractor), (_core.Body.TRAILER, trailer)]:
            np.testing.assert_allclose(any_model.body_point(x, body), [pose.x, pose.y], atol=1e-12)
            np.testing.assert_allclose(any_model.body_point(x, body, offset=2.0),
                                       [pose.x + 2 * np.cos(pose.heading), pose.y + 2 * np.sin(pose.heading)], atol=1e-12)


def test_footprints_come_from_the_params():
    m = _core.Msttr(_core.MsttrParams(tractor=_core.Footprint(3.0, 0.5, 2.2), trailer=_core.Footprint(6.0, 1.5, 2.5)))
    t = m.footprint(_core.Body.TRACTOR)
    assert (t.ahead, t.behind, t.width) == (3.0, 0.5, 2.2)
    t = m.footprint(_core.Body.TRAILER)
    assert (t.ahead, t.behind, t.width) == (6.0, 1.5, 2.5)


def test_params_are_copied_and_pickle(model):
    m2 = pickle.loads(pickle.dumps(model))
    assert repr(m2) == repr(model)
    p = model.params
    p.l1 = 9.0  # a copy: the model is immutable
    assert model.params.l1 == 2.5
    p.limits.v_max = 3.0  # nested structs are edited in place
    assert p.limits.v_max == 3.0
    assert type(model)(p).state_max()[type(model).V] == 3.0
