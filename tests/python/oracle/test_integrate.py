"""RK4 with a held input: fourth-order convergence, agreement with scipy's solve_ivp over 10 s of a
curving manoeuvre (right-hand side from oracle_model.py, the paper's eq. (23)), and the last partial
step."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import oracle_model
from mcbf import _core

PERIOD = 0.2  # s, the paper's T_s
DURATION = 10.0  # s


def rhs(name, l1, l2):
    """The right-hand side of oracle_model.py in solve_ivp's form f(t, x, u)."""
    f = oracle_model.flow(name, l1, l2)
    return lambda _t, x, u: f(x, u)


def manoeuvre(model):
    """Initial state and a schedule of inputs held per PERIOD: accelerating, steering both ways,
    with jerk, omega1 and omega2 all non-zero for the MSTTR; within the limits throughout."""
    t = np.arange(0.0, DURATION, PERIOD)
    if isinstance(model, _core.Msttr):
        x0 = np.array([0.0, 0.0, 3.0, 0.0, 0.3, 0.05, 0.1, 0.0])
        u = np.column_stack([0.3 * np.cos(0.5 * t), 0.15 * np.cos(0.6 * t), 0.08 * np.cos(0.8 * t)])
        return x0, u, rhs("msttr", model.params.l1, model.params.l2)
    x0 = np.array([0.0, 0.0, 3.0, 0.3, 0.05])
    u = np.column_stack([0.3 * np.cos(0.5 * t), 0.25 * np.sin(0.6 * t) + 0.1])
    return x0, u, rhs("ssttr", model.params.l1, model.params.l2)


def run(model, x0, inputs, substep):
    x = x0
    for u in inputs:
        x = _core.integrate(model, x, u, PERIOD, substep)
    return x


def test_agrees_with_solve_ivp(model):
    x0, inputs, rhs = manoeuvre(model)
    ours, x = [], x0
    reference, xr = [], x0
    for u in inputs:
        x = _core.integrate(model, x, u, PERIOD, 0.01)
        ours.append(x)
        sol = solve_ivp(rhs, (0.0, PERIOD), xr, method="DOP853", args=(u,), rtol=1e-12, atol=1e-12)
        assert sol.success
        xr = sol.y[:, -1]
        reference.append(xr)
    ours, reference = np.array(ours), np.array(reference)
    # It is a curving manoeuvre indeed: the heading turns and the articulation moves.
    cls = type(model)
    assert np.ptp(reference[:, cls.THETA]) > 0.5 and np.ptp(reference[:, cls.PSI]) > 0.05
    assert np.all(np.abs(reference) <= model.state_max()), "the manoeuvre leaves the state limits"
    np.testing.assert_allclose(ours, reference, rtol=1e-10, atol=1e-9)


@pytest.mark.parametrize("which", ["msttr", "ssttr"])
def test_fourth_order_convergence(which):
    model = _core.Msttr() if which == "msttr" else _core.Ssttr()
    x0, inputs, _ = manoeuvre(model)
    inputs = inputs[:10]  # 2 s is plenty to see the order
    reference = run(model, x0, inputs, 1e-3)
    errors = [np.linalg.norm(run(model, x0, inputs, h) - reference) for h in (0.2, 0.1, 0.05)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(14.0 < r < 18.0 for r in ratios), ratios


def test_last_partial_step_is_exact(model):
    x0, inputs, _ = manoeuvre(model)
    u = inputs[3]
    manual = x0
    for _ in range(4):
        manual = _core.rk4_step(model, manual, u, 0.05)
    manual = _core.rk4_step(model, manual, u, 0.23 - 4 * 0.05)
    np.testing.assert_allclose(_core.integrate(model, x0, u, 0.23, 0.05), manual, rtol=1e-14, atol=1e-14)
    assert _core.substep_count(0.23, 0.05) == 5
    assert _core.substep_count(0.3, 0.1) == 3  # 2.9999999999999996 substeps in doubles: no sliver


def test_zero_duration_is_the_identity(model):
    x0, inputs, _ = manoeuvre(model)
    np.testing.assert_array_equal(_core.integrate(model, x0, inputs[0], 0.0, 0.05), x0)


def test_input_is_held(msttr):
    # One period in one call equals the same period in pieces with the same input.
    x0, inputs, _ = manoeuvre(msttr)
    whole = _core.integrate(msttr, x0, inputs[5], 0.2, 0.05)
    half = _core.integrate(msttr, _core.integrate(msttr, x0, inputs[5], 0.1, 0.05), inputs[5], 0.1, 0.05)
    np.testing.assert_allclose(whole, half, rtol=1e-14, atol=1e-14)


def test_too_many_substeps_is_refused(msttr):
    x0, inputs, _ = manoeuvre(msttr)
    with pytest.raises(ValueError, match="too many substeps"):
        _core.integrate(msttr, x0, inputs[0], 10.0, 1e-3, max_substeps=100)
