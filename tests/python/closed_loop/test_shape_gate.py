"""A wall of two segments across `semi_gate`'s road, its gate narrowed: the semi-trailer passes a gate it
fits through, and stops without contact and without a relaxed step before one it does not fit through.
The second is the guarantee at its edge: the backup check keeps the barrier's own (smooth, conservative)
distance from a shape, so the vehicle comes to rest inside the barrier's set, where the filter's rows
still have an answer within the input bounds (kept only by the exact distance, it stopped a few
centimetres further in, with the barrier already negative, and every step after that was relaxed)."""

import copy

import numpy as np
import pytest

from mcbf import _core, metrics
from mcbf import scenario as sc
from mcbf.simulation import simulate


def wall_with_gate(gate: float):
    """semi_gate's wall (y = 50 m, 2 m thick, 38.5..81.5 m) as two segments, its gate centred on the path."""
    doc = copy.deepcopy(sc.read_document("semi_gate"))
    left, right = 60.0 - gate / 2 - 1.0, 60.0 + gate / 2 + 1.0  # the segments' ends (their caps: 1 m)
    doc["obstacles"] = [
        {"shape": "segment", "x0": 38.5, "y0": 50.0, "x1": left, "y1": 50.0, "thickness": 2.0},
        {"shape": "segment", "x0": right, "y0": 50.0, "x1": 81.5, "y1": 50.0, "thickness": 2.0},
    ]
    return _core.parse_scenario(sc.to_toml(doc), f"semi_gate, segments, gate {gate} m")


@pytest.mark.parametrize("gate", [3.0, 3.2])
def test_a_gate_too_narrow_holds_the_vehicle_without_contact_or_relaxation(gate):
    run = simulate(wall_with_gate(gate))
    entry = metrics.summarize(run)
    assert entry["progress"]["outcome"] == "blocked", entry["progress"]
    assert not entry["collided"] and entry["silent_collision_steps"] == 0
    assert entry["relaxed_steps"] == 0
    obstacle_barriers = [j for j, n in enumerate(run.barrier_names) if ":obstacle[" in n]
    assert np.nanmin(run.barrier[:, obstacle_barriers]) >= -1e-6  # at rest inside the barrier's set


def test_a_gate_it_fits_is_passed():
    entry = metrics.summarize(simulate(wall_with_gate(3.6)))
    assert entry["progress"]["finished"], entry["progress"]
    assert not entry["collided"] and entry["relaxed_steps"] == 0
