"""A user's own vehicles, no barrier points given, driven straight at a closed wall (touching discs of
1 m across the road, no way round): the default covering keeps every box out of the wall, so no run
collides, none silently, and every one ends `blocked` short of it. Random dimensions: tractor
wheelbase 2.4-4.2 m, boxes 0.6-1.4 m beyond the axles, widths 1.9-2.6 m, trailers l2 4-9 m (the
ranges of tools/wall_probe.py, which runs 50 per model). With the paper's discs, which used to be the
default, most of these ran their noses into the wall while every barrier held."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from mcbf import _core, metrics
from mcbf.simulation import SafetyWarning, simulate

N = 6  # vehicles per model


def _vehicle(rng) -> dict:
    l1, l2 = rng.uniform(2.4, 4.2), rng.uniform(4.0, 9.0)
    b, w = rng.uniform(0.6, 1.4, 4), rng.uniform(1.9, 2.6, 2)
    return {
        "l1": float(l1),
        "l2": float(l2),
        "tractor": {"ahead": float(l1 + b[0]), "behind": float(b[1]), "width": float(w[0])},
        "trailer": {"ahead": float(l2 + b[2]), "behind": float(b[3]), "width": float(w[1])},
    }


def _scenario(vehicle: dict, model: str) -> _core.Scenario:
    wall = [{"x": 35.0, "y": 2.0 * k, "radius": 1.0} for k in range(-11, 12)]
    doc = {
        "name": "own",
        "model": model,
        "vehicle": vehicle,
        "reference": {"segments": [{"line": 70.0}], "speed": 4.0, "initial_speed": 4.0},
        "simulation": {"duration": 30.0},
        "obstacles": wall,
    }
    return _core.parse_scenario(_core.toml_dumps(doc), "own")


@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_own_vehicles_stop_short_of_a_wall_without_contact(model):
    rng = np.random.default_rng(5 if model == "msttr" else 6)
    for i in range(N):
        vehicle = _vehicle(rng)
        sc = _scenario(vehicle, model)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SafetyWarning)
            run = simulate(sc)
        s = metrics.summarize(run)
        facts = f"vehicle {i} {vehicle}: {s['min_clearance_m']}, final {s['progress']['final_status']}"
        assert not s["collided"] and s["silent_collision_steps"] == 0, facts
        assert min(s["min_clearance_m"].values()) > 0.0, facts
        assert bool(run.blocked[-1]) and not s["progress"]["finished"], facts
        # The tractor's box held short of the wall's face at x = 34 m.
        assert run.x[:, 0].max() + vehicle["tractor"]["ahead"] < 34.0, facts
