"""The MSTTR and SSTTR models against the independent SymPy derivation of the paper's equations
(23)-(24) in oracle_model.py, and against central finite differences; the input-affine form; indices, limits,
poses and parameters."""

import pickle

import numpy as np
import pytest

import oracle_model
from mcbf import _core

N_STATES = 1000


def evaluate(what, model, x, u):
    """The oracle model's (oracle_model.py, SymPy) F, dF/dx, dF/du, f or G of `model`'s kind and lengths."""
    p = model.params
    return oracle_model.evaluate(model.name, what, x, u, p.l1, p.l2)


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
    xs, us = make_states(any_model, N_STATES), make_inputs(any_model, N_STATES)
    ours = [(any_model.dynamics(x, u), *any_model.jacobians(x, u)) for x, u in zip(xs, us)]
    theirs = [tuple(evaluate(what, any_model, x, u) for what in ("F", "dFdx", "dFdu")) for x, u in zip(xs, us)]
    for k, what in enumerate(["F", "dF/dx", "dF/du"]):
        np.testing.assert_allclose(
            np.array([o[k] for o in ours]), np.array([t[k] for t in theirs]), rtol=1e-12, atol=1e-12, err_msg=what
        )


def test_affine_form_matches_sympy_and_dynamics(any_model, make_states, make_inputs):
    xs, us = make_states(any_model, N_STATES), make_inputs(any_model, N_STATES)
    ws = np.array([any_model.affine_input(u) for u in us])
    f = np.array([any_model.drift(x) for x in xs])
    G = np.array([any_model.input_matrix(x) for x in xs])
    F = np.array([any_model.dynamics(x, u) for x, u in zip(xs, us)])
    np.testing.assert_allclose(f, [evaluate("f", any_model, x, w) for x, w in zip(xs, ws)], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(G, [evaluate("G", any_model, x, w) for x, w in zip(xs, ws)], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f + np.einsum("nij,nj->ni", G, ws), F, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose([any_model.physical_input(w) for w in ws], us, rtol=1e-14, atol=1e-15)


def test_ssttr_affine_input_is_tan_delta1(ssttr):
    u = np.array([0.3, -0.5])
    np.testing.assert_allclose(ssttr.affine_input(u), [0.3, np.tan(-0.5)])
    np.testing.assert_allclose(
        ssttr.affine_input_max(), [ssttr.params.limits.a_max, np.tan(ssttr.params.limits.delta1_max)]
    )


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
    for model, names in [
        (msttr, ["x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"]),
        (ssttr, ["x1", "y1", "v", "theta", "psi"]),
    ]:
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
    lim = _core.MsttrLimits(
        v_max=7.0, a_max=0.5, psi_max=0.6, delta1_max=0.5, delta2_max=0.4, jerk_max=1.1, omega1_max=0.9, omega2_max=0.3
    )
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
        np.testing.assert_allclose(trailer.to_array(), oracle_model.poses(any_model.name, x, l2)[1], rtol=0, atol=1e-12)
        for body, pose in [(_core.Body.TRACTOR, tractor), (_core.Body.TRAILER, trailer)]:
            np.testing.assert_allclose(any_model.body_point(x, body), [pose.x, pose.y], atol=1e-12)
            np.testing.assert_allclose(
                any_model.body_point(x, body, offset=2.0),
                [pose.x + 2 * np.cos(pose.heading), pose.y + 2 * np.sin(pose.heading)],
                atol=1e-12,
            )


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
