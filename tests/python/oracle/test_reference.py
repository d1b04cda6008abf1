"""The reference planner: its states are a trajectory of the model, within the vehicle's limits.

The model is oracle_model.py's NumPy one (paper eq. (23), and the SSTTR with δ2 = 0),
integrated with SciPy's DOP853 at a tight tolerance, independently of the C++ integrator.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import oracle_model
from mcbf import _core as core

TURN90 = [{"line": 30.0}, {"arc_radius": 15.0, "turn_deg": 90.0}, {"line": 40.0}]


MODELS = {"msttr": (core.Msttr, oracle_model.flow("msttr")), "ssttr": (core.Ssttr, oracle_model.flow("ssttr"))}


@pytest.fixture(scope="module", params=["msttr", "ssttr"])
def planned(request):
    cls, f = MODELS[request.param]
    model = cls()
    ref = core.Reference(model, start=[2.0, -1.0, 0.4], segments=TURN90, speed=4.0, initial_speed=2.0)
    return request.param, model, ref, f


def integrate_cells(f, x0, inputs, dt):
    """Integrates the piecewise-constant input cell by cell with DOP853 (rtol = atol = 1e-13)."""
    xs = [np.array(x0)]
    x = np.array(x0)
    for u in inputs:
        sol = solve_ivp(lambda _t, y, u=u: f(y, u), (0.0, dt), x, method="DOP853", rtol=1e-13, atol=1e-13)
        x = sol.y[:, -1]
        xs.append(x)
    return np.array(xs)


def test_states_are_the_model_integrated_under_the_inputs(planned):
    _, _, ref, f = planned
    states, inputs = ref.grid_states, ref.grid_inputs
    assert states.shape == (ref.num_cells + 1, len(states[0]))
    xs = integrate_cells(f, states[0], inputs, ref.grid_step)
    err = np.abs(xs - states).max()
    assert err <= 1e-9, err


def test_sampling_between_grid_instants_is_exact_and_the_end_is_held(planned):
    _, model, ref, f = planned
    rng = np.random.default_rng(3)
    for t in rng.uniform(0.0, ref.duration, 20):
        i = int(t / ref.grid_step)
        x, u = ref.sample(t)
        np.testing.assert_array_equal(u, ref.grid_inputs[i])
        tau = t - i * ref.grid_step
        sol = solve_ivp(
            lambda _t, y, u=u: f(y, u), (0.0, tau), ref.grid_states[i], method="DOP853", rtol=1e-13, atol=1e-13
        )
        np.testing.assert_allclose(x, sol.y[:, -1], rtol=0, atol=1e-10)
    x_end, u_end = ref.sample(ref.duration + 10.0)
    np.testing.assert_array_equal(x_end, ref.grid_states[-1])
    assert not u_end.any() and x_end[2] == 0.0
    np.testing.assert_array_equal(model.dynamics(x_end, u_end), np.zeros(model.nx))


def test_limits_hold_and_the_path_is_followed(planned):
    name, model, ref, _ = planned
    states, inputs = ref.grid_states, ref.grid_inputs
    xmax = model.state_max()
    assert np.all(np.abs(states) <= xmax)
    assert np.all(np.abs(inputs) <= model.input_max() + 1e-12)
    lim = model.params.limits
    if name == "msttr":
        assert np.abs(inputs[:, 1]).max() <= 0.5 * lim.omega1_max + 1e-9  # steering_rate_fraction
        assert np.abs(inputs[:, 0]).max() <= 0.5 * lim.jerk_max + 1e-9
        assert not inputs[:, 2].any() and not states[:, 7].any()  # δ2_r = 0
        assert np.abs(states[:, 3]).max() <= 0.5 * lim.a_max + 1e-9
        heading = states[:, 4]
    else:
        rate = np.abs(np.diff(inputs[:, 1])) / ref.grid_step
        assert rate.max() <= 0.5 * lim.omega1_max + 1e-9
        assert np.abs(inputs[:, 0]).max() <= 0.5 * lim.a_max + 1e-9
        heading = states[:, 3]
    # Heading follows the planned path at the distance travelled; the turn is exactly 90°.
    planned_heading = np.array([ref.path_heading(s) for s in ref.grid_distance])
    assert np.abs(heading - planned_heading).max() < 1e-4
    assert heading[-1] == pytest.approx(0.4 + math.pi / 2, abs=1e-4)
    # Starts at the initial speed, cruises at 4 m/s, stops at most one cell's travel before the end.
    assert states[0, 2] == 2.0 and states[:, 2].max() == pytest.approx(4.0, abs=1e-12)
    assert ref.path_length - 4.0 * ref.grid_step - 1e-3 <= ref.grid_distance[-1] <= ref.path_length + 1e-3
    # The trailer starts and ends in steady state (ψ̇ = 0 on a straight line: ψ = 0).
    assert abs(states[-1, 5 if name == "msttr" else 4]) < 1e-3


def test_errors_name_the_segment_and_key():
    model = core.Msttr()
    with pytest.raises(ValueError, match=r"segments\[1\]\.arc_radius = 2"):
        core.Reference(model, [0, 0, 0], [{"line": 10}, {"arc_radius": 2.0, "turn_deg": 45}])
    with pytest.raises(ValueError, match=r"segments\[0\]\.arc_radius = 7.*psi_max"):
        core.Reference(model, [0, 0, 0], [{"arc_radius": 7.0, "turn_deg": 45}, {"line": 50}])
    with pytest.raises(ValueError, match=r"segments\[1\]\.radius: unknown key"):
        core.Reference(model, [0, 0, 0], [{"line": 10}, {"radius": 20.0, "turn_deg": 45}])
    with pytest.raises(ValueError, match=r"transition_length = 0.1"):
        core.Reference(model, [0, 0, 0], TURN90, transition_length=0.1)
    with pytest.raises(ValueError, match=r"reference\.speed = 30"):
        core.Reference(model, [0, 0, 0], TURN90, speed=30.0)
    with pytest.raises(ValueError, match=r"start"):
        core.Reference(model, [0, 0], TURN90)
    with pytest.raises(ValueError, match=r"lower the speed"):
        core.Reference(model, [0, 0, 0], [{"line": 3.0}], initial_speed=0.0)


def test_transitions_shorten_with_speed_and_keep_the_steering_rate():
    model = core.Msttr()
    slow = core.Reference(model, [0, 0, 0], TURN90, speed=2.0, initial_speed=2.0)
    fast = core.Reference(model, [0, 0, 0], TURN90, speed=8.0, initial_speed=8.0)
    assert fast.transition_lengths[0] == pytest.approx(4 * slow.transition_lengths[0])
    for ref in (slow, fast):
        assert np.abs(ref.grid_inputs[:, 1]).max() <= 0.75 + 1e-9
