"""An obstacle's own declared error (a surveyed post against a tracked animal): in the scenario format,
in the filter's clearances, in the consistency monitor; the global [safety.uncertainty] value is the
default of every obstacle that declares none.

- The scenario keeps it (and writes it back); a negative or non-finite one is refused by name.
- Its clearance carries its own error and no other obstacle's: the barrier of an obstacle declaring
  e keeps its points e farther (the closed form), the others' are the undeclared ones.
- Obstacle noise declared on every obstacle alone (no global value) silences the monitor, as the
  global value does; declared too small on one obstacle, the monitor reports it.
"""

import math

import numpy as np
import pytest

from mcbf import _core
from mcbf.scenario import ScenarioError, load
from mcbf.simulation import simulate

# turn90's obstacles, each reported with a 0.3 m Gaussian error per axis (truncated at 3 σ): declared
# as the Euclidean 3 σ bound.
NOISE = {"sensing.obstacle_position_noise": 0.3}
BOUND = 0.3 * 3 * math.sqrt(2)


def test_the_scenario_keeps_an_obstacles_own_error_and_refuses_a_bad_one():
    sc = load("turn90", {"obstacles[0].position_error": 0.05, "obstacles[0].radius_error": 0.02})
    assert sc.obstacles[0].position_error == 0.05 and sc.obstacles[0].radius_error == 0.02
    assert sc.obstacles[1].position_error < 0 and sc.obstacles[1].radius_error < 0  # the default
    again = _core.parse_scenario(sc.to_toml(), "written")
    assert again.obstacles[0].position_error == 0.05 and again.obstacles[1].position_error < 0
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.position_error"):
        load("turn90", {"obstacles[0].position_error": -0.1})


def test_an_obstacles_clearance_carries_its_own_error_and_no_other():
    model = _core.Msttr()
    config = _core.default_safety_config(model)
    filt = _core.SafetyFilter(model, config)
    x = np.zeros(8)
    x[2] = 2.0
    post = _core.Obstacle(15.0, 3.0, 0.5)
    dog = _core.Obstacle(20.0, -3.0, 0.5)
    plain = filt.evaluate(x, [post, dog])
    dog.position_error = 0.4
    own = filt.evaluate(x, [post, dog])
    assert plain.names == own.names
    for i, name in enumerate(plain.names):
        if ":obstacle[" not in name:
            continue
        h_plain, h_own = plain.derivatives[i, 0], own.derivatives[i, 0]
        if name.endswith("obstacle[0]"):  # the post: untouched by the dog's error
            assert h_own == h_plain
        else:  # the dog: h = |p - o|² - (rho + r + 0.4)² instead of ... - (rho + r)²
            c = config.points[i // 2].clearance + dog.radius
            assert h_plain - h_own == pytest.approx((c + 0.4) ** 2 - c**2, rel=1e-9)


def test_the_monitor_reads_each_obstacles_own_error():
    n = len(load("turn90").obstacles)
    each = {f"obstacles[{i}].position_error": BOUND for i in range(n)}
    declared = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**NOISE, **each})
    assert not declared.uncertainty_exceeded.any()
    too_small = {**each, "obstacles[0].position_error": 0.1}
    reported = simulate("turn90", scheme="multi-cbf", model="msttr", overrides={**NOISE, **too_small})
    assert reported.uncertainty_exceeded.any()
