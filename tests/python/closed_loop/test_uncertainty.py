"""The plant is not the model, in closed loop: the simulated world's [plant], [sensing], [actuation]
tables, the controller's [safety.uncertainty] margins and its consistency monitor.

- Without those tables (or with every value zero) a run is the nominal run, bit for bit.
- The world is seeded: the same seed gives the same run, another seed another.
- The Run keeps what the controller saw beside the truth, within the noise's truncation.
- Each deviation of the realism table (state noise, actuation and measurement delay, longer
  wheelbases, obstacle noise) is reported by the monitor when it is not declared, and not when it
  is; declared, turn90 passes without a collision.
- A collision the monitor reported is not silent; one it did not is.
"""

import math

import numpy as np
import pytest

from mcbf import metrics
from mcbf.simulation import simulate

NOISE = {
    "sensing.state_noise.x1": 0.2,
    "sensing.state_noise.y1": 0.2,
    "sensing.state_noise.v": 0.2,
    "sensing.state_noise.theta": 0.04,
    "sensing.state_noise.psi": 0.04,
}
# clip (3) · σ per state; the position bound is the Euclidean norm of x1's and y1's
NOISE_DECLARED = {
    "safety.uncertainty.state.x1": 0.6,
    "safety.uncertainty.state.y1": 0.6,
    "safety.uncertainty.state.v": 0.6,
    "safety.uncertainty.state.theta": 0.12,
    "safety.uncertainty.state.psi": 0.12,
}
CONDITIONS = {
    "state noise": (NOISE, NOISE_DECLARED),
    "actuation delay 0.1 s": ({"actuation.delay": 0.1}, {"safety.uncertainty.delay": 0.1}),
    # a whole control period: without the delay compensation the margin alone let turn90 collide
    "actuation delay 0.2 s": ({"actuation.delay": 0.2}, {"safety.uncertainty.delay": 0.2}),
    "measurement delay 0.1 s": ({"sensing.delay": 0.1}, {"safety.uncertainty.measurement_delay": 0.1}),
    "wheelbases 10 % longer": (
        {"plant.l1": 2.75, "plant.l2": 6.05},
        {"safety.uncertainty.l1": [2.25, 2.75], "safety.uncertainty.l2": [4.95, 6.05]},
    ),
    "obstacle noise": (
        {"sensing.obstacle_position_noise": 0.3},
        {"safety.uncertainty.obstacle_position": 0.3 * 3 * math.sqrt(2)},
    ),
}


def test_no_realism_and_zero_declared_uncertainty_change_nothing():
    plain = simulate("turn90", scheme="multi-cbf", model="msttr")
    zero = simulate(
        "turn90",
        scheme="multi-cbf",
        model="msttr",
        overrides={
            "safety.uncertainty.delay": 0.0,
            "safety.uncertainty.state.x1": 0.0,
            "sensing.clip": 3.0,
            "actuation.lag": 0.0,
            "simulation.seed": 12345,
        },
    )
    for name in ("x", "u_safe", "u_nom", "status", "barrier", "clearance"):
        assert np.array_equal(getattr(plain, name), getattr(zero, name)), name
    assert not plain.uncertainty_exceeded.any() and not plain.dropped.any()
    # the controller saw the truth
    k = np.searchsorted(plain.t, plain.control_t - 1e-9)
    assert np.array_equal(plain.measured_x, plain.x[k])


def test_the_simulated_world_is_seeded():
    a = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**NOISE, "simulation.seed": 1})
    b = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**NOISE, "simulation.seed": 1})
    c = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**NOISE, "simulation.seed": 2})
    assert np.array_equal(a.x, b.x) and np.array_equal(a.measured_x, b.measured_x)
    assert not np.array_equal(a.measured_x, c.measured_x)


def test_the_run_keeps_what_the_controller_saw():
    run = simulate(
        "turn90",
        scheme="multi-cbf",
        model="msttr",
        overrides={**NOISE, "sensing.obstacle_position_noise": 0.3, "sensing.drop_probability": 0.1},
    )
    k = np.searchsorted(run.t, run.control_t - 1e-9)
    seen = ~run.dropped
    error = run.measured_x[seen] - run.x[k][seen]
    sigma = np.array([NOISE.get(f"sensing.state_noise.{n}", 0.0) for n in run.state_names])
    assert np.all(np.abs(error) <= 3 * sigma + 1e-12)
    assert np.all(np.abs(error[:, sigma > 0]).max(axis=0) > 2 * sigma[sigma > 0])  # the tails are drawn
    assert np.all(error[:, sigma == 0] == 0)
    obstacle_error = run.seen_obstacles[seen, :, :2] - run.obstacles[k][seen][:, :, :2]
    assert np.abs(obstacle_error).max() <= 0.9 + 1e-12
    assert 0.05 < run.dropped.mean() < 0.15  # about the 10 % asked for


def test_the_plant_table_changes_the_judged_vehicle_not_the_controller():
    run = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={"plant.l2": 6.5})
    hitch_to_axle = np.hypot(*(run.tractor_pose[:, :2] - run.trailer_pose[:, :2]).T)
    assert np.allclose(hitch_to_axle, 6.5)
    # the reference's poses are the controller's model's
    assert np.allclose(np.hypot(*(run.ref_tractor_pose[:, :2] - run.ref_trailer_pose[:, :2]).T), 5.5)


@pytest.mark.parametrize("condition", list(CONDITIONS))
def test_undeclared_deviations_are_reported_declared_ones_are_not(condition):
    world, declaration = CONDITIONS[condition]
    undeclared = simulate("turn90", scheme="multi-cbf", model="msttr", overrides=world)
    assert undeclared.uncertainty_exceeded.any(), condition
    # latched: once found, every later step says so
    first = int(np.argmax(undeclared.uncertainty_exceeded))
    assert undeclared.uncertainty_exceeded[first:].all()
    declared = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**world, **declaration})
    assert not declared.uncertainty_exceeded.any(), condition
    s = metrics.summarize(declared)
    assert not s["collided"] and s["progress"]["finished"], condition


def test_declared_uncertainty_keeps_the_vehicle_farther_away():
    nominal = metrics.summarize(simulate("turn90", scheme="multi-cbf", model="msttr", overrides=NOISE))
    robust = metrics.summarize(
        simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**NOISE, **NOISE_DECLARED})
    )
    assert robust["min_clearance_m"]["tractor"] > nominal["min_clearance_m"]["tractor"] + 0.5


def test_a_collision_the_monitor_reported_is_not_silent():
    # An undeclared 0.4 s actuation delay makes turn90's MSTTR collide under the paper's filter (the backup
    # check's braking keeps it clear even so: no collision to report); the monitor saw the delay first.
    paper = {"actuation.delay": 0.4, "safety.backup.enabled": False}
    run = simulate("turn90", scheme="multi-cbf", model="msttr", overrides=paper)
    s = metrics.summarize(run)
    assert s["collided"]
    assert (
        run.uncertainty_exceeded.any() and run.control_t[np.argmax(run.uncertainty_exceeded)] < s["first_collision_t"]
    )
    assert s["silent_collision_steps"] == 0
    # The same collision without the monitor: nothing says the world is outside the declaration (here
    # the relaxed steps before the contact still keep it from being silent).
    blind = simulate(
        "turn90", scheme="multi-cbf", model="msttr", overrides={**paper, "safety.uncertainty.monitor": False}
    )
    b = metrics.summarize(blind)
    assert b["collided"] and not blind.uncertainty_exceeded.any()
    assert b["relaxed_steps"] > 0
