"""The discrete LTV model of paper eq. (26_3): A = I + dF/dx Ts, B = dF/du Ts,
c = (F - dF/dx x_r - dF/du u_r) Ts, checked against its definition (with the model's Jacobians and,
independently, with finite differences of F) and against the appendix's closed forms for the
MSTTR (with the corrections of paper/NOTES.md)."""

import numpy as np
import pytest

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


def appendix_msttr(xr, ur, l1, l2, T):
    """A_k, B_k, C_k as printed in the appendix; C_k rows 1-2 with the factor Ts the paper omits and
    c61 as reconstructed in paper/NOTES.md."""
    _, _, v, _, th, psi, d1, d2 = xr
    t1, t2 = np.tan(d1), np.tan(d2)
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
    c[5] = (v / l2 * (np.cos(psi) - t2 * np.sin(psi)) * psi - v / l1 * (1 + t1**2) * d1
            + v / l2 * np.cos(psi) * (1 + t2**2) * d2) * T
    return A, B, c


def test_msttr_matches_the_paper_appendix(msttr, make_states, make_inputs):
    p = msttr.params
    for xr, ur in zip(make_states(msttr, N_POINTS), make_inputs(msttr, N_POINTS)):
        A, B, c = _core.linearize(msttr, xr, ur, TS)
        eA, eB, ec = appendix_msttr(xr, ur, p.l1, p.l2, TS)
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
