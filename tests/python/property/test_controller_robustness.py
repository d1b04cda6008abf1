"""The control step never fails open: whatever it is handed — states far off the path or past every
limit, finite values large enough to overflow the barrier arithmetic, NaN and infinities, obstacles
that are NaN, have no radius, sit on the vehicle or exceed the capacity, a clock that jumps back —
it returns a finite command within the input bounds with a defined status, and the next step on a
sane state recovers by itself (nothing is latched).

Properties are drawn by hypothesis (derandomised: the same examples every CI run); the faults the
library documents (a safety QP stopped by its iteration cap, an MPC QP stopped by its cap) are
injected through the scenario's qp_max_iterations keys, the way a user would bound the step's work.
"""

import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mcbf import _core, scenario
from mcbf.controller import Controller

SETTINGS = settings(
    max_examples=120, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)
STATUS_NAMES = set(_core.controller_status_names())
FAIL_SAFE = {"filter_failure", "invalid_state", "stale_state", "waiting"}
TURN90 = scenario.load("turn90")
CONFIGS = [("msttr", "multi-cbf"), ("ssttr", "multi-cbf"), ("ssttr", "ecbf"), ("msttr", "none")]


def plant(model):
    return _core.Msttr(TURN90.vehicle) if model == "msttr" else _core.Ssttr(TURN90.ssttr_params)


def check_command(cmd, model):
    """What every command must be, whatever came in."""
    u_max = np.asarray(plant(model).input_max())
    assert cmd["status_name"] in STATUS_NAMES
    assert cmd["fail_safe"] == (cmd["status_name"] in FAIL_SAFE)
    assert np.all(np.isfinite(cmd["u_safe"])), cmd
    assert np.all(np.abs(cmd["u_safe"]) <= u_max * (1 + 1e-9)), (cmd["u_safe"], u_max)
    assert np.all(np.isfinite(cmd["u_nom"])), cmd
    assert math.isfinite(cmd["step_time_us"])


# A perturbation of the reference state: small noise, large offsets, overflow-sized finite values,
# or a non-finite component.
magnitudes = st.sampled_from([0.0, 0.1, 1.0, 10.0, 1e3, 1e8, 1e150, 1e300])
specials = st.sampled_from([None, None, None, math.nan, math.inf, -math.inf])


@st.composite
def states_near(draw, ctrl, t, nx):
    x = np.array(ctrl.reference_state(max(t, 0.0)), dtype=float)
    scale = draw(magnitudes)
    x += scale * np.array(draw(st.lists(st.floats(-1, 1), min_size=nx, max_size=nx)))
    special = draw(specials)
    if special is not None:
        x[draw(st.integers(0, nx - 1))] = special
    return x


@st.composite
def obstacle_lists(draw, x):
    """0–40 discs (the capacity is 32) around the vehicle; some NaN, infinite, radius <= 0, huge or moving."""
    n = draw(st.sampled_from([0, 1, 3, 8, 33, 40]))
    cx = x[0] if math.isfinite(x[0]) and abs(x[0]) < 1e6 else 0.0
    cy = x[1] if math.isfinite(x[1]) and abs(x[1]) < 1e6 else 0.0
    rows = []
    for _ in range(n):
        kind = draw(st.sampled_from(["near", "near", "near", "on", "far", "nan", "inf", "radius0", "huge"]))
        r = draw(st.floats(0.1, 3.0))
        ang = draw(st.floats(-math.pi, math.pi))
        d = {"near": draw(st.floats(3.0, 30.0)), "on": draw(st.floats(0.0, 2.0)), "far": 500.0}.get(kind, 10.0)
        o = [cx + d * math.cos(ang), cy + d * math.sin(ang), r, draw(st.floats(-2, 2)), draw(st.floats(-2, 2))]
        if kind == "nan":
            o[draw(st.integers(0, 4))] = math.nan
        elif kind == "inf":
            o[draw(st.integers(0, 4))] = math.inf
        elif kind == "radius0":
            o[2] = draw(st.sampled_from([0.0, -1.0]))
        elif kind == "huge":
            o[0] = draw(st.sampled_from([1e160, 1e300, -1e300]))
        rows.append(o)
    return np.array(rows, dtype=float).reshape(-1, 5)


@pytest.mark.parametrize("model,scheme", CONFIGS)
@SETTINGS
@given(data=st.data())
def test_any_input_gives_a_finite_bounded_command_and_the_next_sane_step_recovers(model, scheme, data):
    ctrl = Controller(TURN90, model, scheme)
    nx = plant(model).nx
    t = 0.0
    for _ in range(data.draw(st.integers(1, 4))):
        t = data.draw(st.sampled_from([t + 0.2, t + 0.2, t + 5.0, t - 3.0, t]))  # incl. a clock that jumps back
        x = data.draw(states_near(ctrl, t, nx))
        obs = data.draw(obstacle_lists(x))
        check_command(ctrl.step(t, x, obs, strict=False), model)
    # A sane state on the reference, no obstacles: the controller is itself again.
    t_ok = max(t, 0.0) + 0.2
    cmd = ctrl.step(t_ok, ctrl.reference_state(t_ok), None)
    check_command(cmd, model)
    assert cmd["status_name"] in ("ok", "mpc_fallback"), cmd["status_name"]
    t_ok += 0.2
    cmd = ctrl.step(t_ok, ctrl.reference_state(t_ok), None)
    assert cmd["status_name"] == "ok", cmd["status_name"]
    assert cmd["mpc_ran"] if scheme == "none" else cmd["filtered"]


def test_non_finite_time_is_the_fail_safe_and_recovers():
    ctrl = Controller(TURN90)
    x = ctrl.reference_state(0.0)
    for bad_t in (math.nan, math.inf):
        cmd = ctrl.step(bad_t, x, None, strict=False)
        assert cmd["status_name"] == "invalid_state"
        check_command(cmd, "msttr")
    assert ctrl.step(0.2, ctrl.reference_state(0.2), None)["status_name"] == "ok"


def test_a_clock_that_jumps_back_runs_the_mpc_at_once():
    """A restarted clock must not leave the nominal input held until the old schedule comes round."""
    ctrl = Controller(TURN90)
    for k in range(30):
        ctrl.step(0.2 * k, ctrl.reference_state(0.2 * k), TURN90.obstacles)
    cmd = ctrl.step(0.0, ctrl.reference_state(0.0), TURN90.obstacles)
    assert cmd["mpc_ran"] and cmd["status_name"] == "ok"


def test_overflowing_obstacle_arithmetic_is_never_a_non_finite_command():
    """An obstacle at 1e300 m is finite and 'valid', but its barrier overflows: the command is still
    finite (the fail-safe, or the filter's answer when the overflow is harmless)."""
    ctrl = Controller(TURN90)
    x = ctrl.reference_state(0.0)
    cmd = ctrl.step(0.0, x, np.array([[1e300, 0.0, 1.0], [30.0, 7.0, 2.0]]))
    check_command(cmd, "msttr")
    assert ctrl.step(0.2, ctrl.reference_state(0.2), TURN90.obstacles)["status_name"] == "ok"


def test_a_safety_qp_stopped_by_its_cap_gives_the_fail_safe_and_recovers():
    sc = scenario.load("turn90", {"safety.qp_max_iterations": 1})
    assert sc.safety.qp_max_iterations == 1
    ctrl = Controller(sc)
    free = Controller(TURN90)
    x = np.array(ctrl.reference_state(0.0), dtype=float)
    # Straight at an obstacle 9 m ahead at 4 m/s: several barrier rows are active, so the capped
    # QP cannot finish in one active-set step.
    heading = x[_core.Msttr.THETA]
    ahead = [x[0] + 9.0 * math.cos(heading), x[1] + 9.0 * math.sin(heading), 1.0]
    blocking = np.array([ahead, [ahead[0] + 1.0, ahead[1] + 2.0, 1.0]])
    assert free.step(0.0, x, blocking)["filter_iterations"] > 1  # the uncapped filter needs more
    cmd = ctrl.step(0.0, x, blocking)
    check_command(cmd, "msttr")
    assert cmd["status_name"] == "filter_failure" and cmd["fail_safe"]
    v, a = x[_core.Msttr.V], x[_core.Msttr.A]
    limits = sc.vehicle.limits
    jerk = np.clip((-limits.a_max * np.clip(v, -1, 1) - a) / 0.3, -limits.jerk_max, limits.jerk_max)
    np.testing.assert_allclose(cmd["u_safe"], [jerk, 0.0, 0.0], rtol=1e-12, atol=1e-12)  # brake, steering held
    cmd = ctrl.step(0.2, ctrl.reference_state(0.2), None)  # nothing to avoid: one step suffices
    assert cmd["status_name"] == "ok"


def test_an_mpc_qp_stopped_by_its_cap_is_a_fallback_still_filtered():
    sc = scenario.load("turn90", {"mpc.qp_max_iterations": 1})
    ctrl = Controller(sc)
    x = np.array(ctrl.reference_state(0.0), dtype=float)
    x[1] += 3.0  # 3 m off the path: the MPC's input bounds become active
    statuses = set()
    for k in range(10):
        t = 0.2 * k
        cmd = ctrl.step(t, x if k == 0 else ctrl.reference_state(t) + np.r_[0, 3.0, np.zeros(6)], sc.obstacles)
        check_command(cmd, "msttr")
        statuses.add(cmd["status_name"])
        if cmd["status_name"] == "mpc_fallback":
            assert cmd["filtered"] and cmd["mpc_status"] != "ok"
    assert "mpc_fallback" in statuses, statuses


def test_qp_max_iterations_keys_are_validated():
    for key, bad in (
        ("safety.qp_max_iterations", 0),
        ("mpc.qp_max_iterations", -3),
        ("safety.qp_max_iterations", 2.5),
        ("mpc.qp_max_iterations", 10**6),
    ):
        with pytest.raises(
            scenario.ScenarioError, match=re.escape(key) + r" = .*: expected an integer in \[1, 10000\]"
        ):
            scenario.load("turn90", {key: bad})
