"""The discrete LTV model of paper eq. (26_3): A = I + dF/dx Ts, B = dF/du Ts,
c = (F - dF/dx x_r - dF/du u_r) Ts, checked against its definition (with the model's Jacobians, with
finite differences of F and, independently of the C++, with the SymPy Jacobians of oracle_model.py)
and against the appendix's closed forms for the MSTTR (with the corrections of docs/paper-notes.md)."""

import numpy as np
import pytest

import oracle_model
from mcbf import _core

TS = 0.2
N_POINTS = 300


def test_matches_the_definition(model, make_states, make_inputs):
    eye = np.eye(model.nx)
    for xr, ur in zip(make_states(model, N_POINTS), make_inputs(model, N_POINTS)):
        ltv = _core.linearize(model, xr, ur, TS)
        A, B, c = ltv  # unpacks
        dfdx, dfdu = model.jacobians(xr, ur)
        F = model.dynamics(xr, ur)
        np.testing.assert_allclose(A, eye + dfdx * TS, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(B, dfdu * TS, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(c, (F - dfdx @ xr - dfdu @ ur) * TS, rtol=1e-12, atol=1e-12)
        # At the reference point the LTV model is exactly the forward-Euler step of F.
        np.testing.assert_allclose(ltv.predict(xr, ur), xr + TS * F, rtol=1e-12, atol=1e-12)


def test_matches_finite_differences_of_f(model, make_states, make_inputs):
    for xr, ur in zip(make_states(model, 100), make_inputs(model, 100)):
        A, B, _ = _core.linearize(model, xr, ur, TS)
        for j in range(model.nx):
            h = 1e-6 * (1 + abs(xr[j]))
            e = np.zeros(model.nx)
            e[j] = h
            col = (model.dynamics(xr + e, ur) - model.dynamics(xr - e, ur)) / (2 * h)
            expected = np.eye(model.nx)[:, j] + col * TS
            assert np.all(np.abs(A[:, j] - expected) <= 1e-6 * np.maximum(1, np.abs(expected)))
        for j in range(model.nu):
            h = 1e-6 * (1 + abs(ur[j]))
            e = np.zeros(model.nu)
            e[j] = h
            col = (model.dynamics(xr, ur + e) - model.dynamics(xr, ur - e)) / (2 * h) * TS
            assert np.all(np.abs(B[:, j] - col) <= 1e-6 * np.maximum(1, np.abs(col)))


def test_matches_the_oracle_models_jacobians(model, make_states, make_inputs):
    p = model.params
    eye = np.eye(model.nx)
    for xr, ur in zip(make_states(model, N_POINTS), make_inputs(model, N_POINTS)):
        A, B, c = _core.linearize(model, xr, ur, TS)
        F, dfdx, dfdu = (oracle_model.evaluate(model.name, what, xr, ur, p.l1, p.l2) for what in ("F", "dFdx", "dFdu"))
        np.testing.assert_allclose(A, eye + dfdx * TS, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(B, dfdu * TS, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(c, (F - dfdx @ xr - dfdu @ ur) * TS, rtol=1e-10, atol=1e-10)


def test_first_order_accuracy(model, make_states, make_inputs):
    # The one-step prediction error against the Euler step of the nonlinear model is O(|d|^2).
    xr, ur = make_states(model, 1)[0], make_inputs(model, 1)[0]
    ltv = _core.linearize(model, xr, ur, TS)
    dx = 0.01 * np.cos(np.arange(model.nx) + 1.0)
    du = 0.01 * np.sin(np.arange(model.nu) + 2.0)

    def error(scale):
        x, u = xr + scale * dx, ur + scale * du
        return np.linalg.norm(ltv.predict(x, u) - (x + TS * model.dynamics(x, u)))

    assert error(1.0) / error(0.5) == pytest.approx(4.0, rel=0.05)


def test_msttr_matches_the_paper_appendix(msttr, make_states, make_inputs):
    p = msttr.params
    for xr, ur in zip(make_states(msttr, N_POINTS), make_inputs(msttr, N_POINTS)):
        A, B, c = _core.linearize(msttr, xr, ur, TS)
        eA, eB, ec = oracle_model.msttr_appendix_ltv(xr, ur, TS, p.l1, p.l2)
        np.testing.assert_allclose(A, eA, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(B, eB, rtol=0, atol=1e-15)
        np.testing.assert_allclose(c, ec, rtol=1e-12, atol=1e-12)


def test_shapes_and_types(msttr, ssttr):
    for model, cls in [(msttr, _core.MsttrDiscreteLtv), (ssttr, _core.SsttrDiscreteLtv)]:
        ltv = _core.linearize(model, np.zeros(model.nx), np.zeros(model.nu), TS)
        assert isinstance(ltv, cls)
        assert ltv.A.shape == (model.nx, model.nx)
        assert ltv.B.shape == (model.nx, model.nu)
        assert ltv.c.shape == (model.nx,)


def test_sample_time_must_be_positive(msttr):
    for ts in (0.0, -0.2, np.nan, np.inf):
        with pytest.raises(ValueError, match="ts = "):
            _core.linearize(msttr, np.zeros(8), np.zeros(3), ts)
