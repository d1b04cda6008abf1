"""The controller from Python: its step equals the C++ simulator's, it never returns a non-finite
command, and bad input is refused with a message that names it."""

import math

import numpy as np
import pytest

from mcbf import _core, scenario, simulation
from mcbf.controller import Controller


def _plant_loop(sc, model, scheme, seconds):
    """An independent closed loop written here: the controller at its period, RK4 sub-steps with the
    input held, obstacles advanced at their velocity — the simulator's loop, re-implemented."""
    run = simulation.simulate(sc, scheme=scheme, model=model)
    ctrl = Controller(sc, model, scheme)
    plant = _core.Msttr(sc.vehicle) if model == "msttr" else _core.Ssttr(sc.ssttr_params)
    dt = sc.simulation.substep
    per = round(ctrl.period / dt)
    x = run.x[0].copy()
    xs = [x.copy()]
    u = None
    for k in range(round(seconds / dt)):
        t = round(k * dt * 1e6) / 1e6  # the simulator's clock: whole microseconds, as LCM's utime
        if k % per == 0:
            obstacles = [o.advanced(t) for o in sc.obstacles]
            cmd = ctrl.step(t, x, obstacles)
            u = cmd["u_safe"]
        x = _core.rk4_step(plant, x, u, dt)
        xs.append(x.copy())
    return run, np.array(xs)


@pytest.mark.parametrize("model,scheme", [("msttr", "multi-cbf"), ("ssttr", "ecbf"), ("ssttr", "multi-cbf")])
def test_python_loop_reproduces_the_simulator(model, scheme):
    sc = scenario.load("turn90")
    run, xs = _plant_loop(sc, model, scheme, seconds=12.0)
    n = len(xs)
    assert np.max(np.abs(xs - run.x[:n])) < 1e-9


def test_commands_are_finite_within_bounds_and_report_the_steps():
    sc = scenario.load("turn90")
    ctrl = Controller(sc)
    x = ctrl.reference_state(0.0)
    cmd = ctrl.step(0.0, x, sc.obstacles)
    assert cmd["status"] == _core.ControllerStatus.OK and cmd["mpc_ran"] and cmd["filtered"]
    assert np.all(np.isfinite(cmd["u_safe"]))
    assert np.all(np.abs(cmd["u_safe"]) <= _core.Msttr(sc.vehicle).input_max() + 1e-12)
    assert len(cmd["barrier_names"]) == len(cmd["barrier_values"]) == len(cmd["barrier_margins"])
    assert np.all(cmd["barrier_margins"] >= -1e-9)


def test_a_faster_filter_holds_the_mpc_input_between_its_periods():
    sc = scenario.load("turn90", {"safety.period": 0.05})
    ctrl = Controller(sc)
    assert math.isclose(ctrl.period, 0.05) and math.isclose(ctrl.mpc_period, 0.2)
    x = ctrl.reference_state(0.0)
    ran = [ctrl.step(0.05 * k, x, sc.obstacles)["mpc_ran"] for k in range(8)]
    assert ran == [True, False, False, False, True, False, False, False]


def test_non_finite_state_is_refused_or_answered_with_the_fail_safe():
    sc = scenario.load("turn90")
    ctrl = Controller(sc)
    x = ctrl.reference_state(0.0)
    ctrl.step(0.0, x, sc.obstacles)
    bad = x.copy()
    bad[2] = math.nan
    with pytest.raises(ValueError, match=r"x\[2\] = nan"):
        ctrl.step(0.2, bad, sc.obstacles)
    cmd = ctrl.step(0.2, bad, sc.obstacles, strict=False)
    assert cmd["status"] == _core.ControllerStatus.INVALID_STATE and cmd["fail_safe"]
    assert np.all(np.isfinite(cmd["u_safe"]))
    assert cmd["u_safe"][0] < 0 and cmd["u_safe"][1] == 0 and cmd["u_safe"][2] == 0  # brake, steering held
    assert ctrl.step(0.4, x, sc.obstacles)["status"] == _core.ControllerStatus.OK  # recovers by itself


def test_more_obstacles_than_the_capacity_is_an_error_not_a_silent_drop():
    sc = scenario.load("turn90")
    ctrl = Controller(sc)
    too_many = np.array([[100.0 + i, 100.0, 1.0] for i in range(_core.ControllerMsttr.capacity + 1)])
    with pytest.raises(ValueError, match="capacity is 32"):
        ctrl.step(0.0, ctrl.reference_state(0.0), too_many)


def test_bad_model_or_scheme_names_are_refused():
    with pytest.raises(ValueError, match="model = 'truck'"):
        Controller("turn90", model="truck")
    with pytest.raises(ValueError, match="scheme = 'cbf'"):
        Controller("turn90", scheme="cbf")
