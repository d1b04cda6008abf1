"""05 — your own vehicle: a semi-trailer's boxes and nothing else about its shape. The default
covering covers both boxes with discs (proved, not sampled); a footprint covering with disc counts
given does too; the paper's discs, which leave the boxes out, are refused naming the corner. Then the
truck drives straight at a closed wall and stops short of it without contact.
Twin: 05_own_vehicle.cpp."""

import sys
from typing import Any

import mcbf
from mcbf import _core

# A 6 m x 2.5 m tractor (l1 = 3.8 m) and a 12 m x 2.5 m semi-trailer (l2 = 8 m) on a 70 m straight
# at 4 m/s, into a wall of touching discs of 1 m across the road at x = 35 m (no way round).
document: dict[str, Any] = {
    "name": "own truck",
    "vehicle": {
        "l1": 3.8,
        "l2": 8.0,
        "tractor": {"ahead": 4.8, "behind": 1.2, "width": 2.5},  # of the rear axle, width [m]
        "trailer": {"ahead": 9.2, "behind": 2.8, "width": 2.5},
    },
    "reference": {"segments": [{"line": 70.0}]},
    "simulation": {"duration": 30.0},
    "obstacles": [{"x": 35.0, "y": 2.0 * k, "radius": 1.0} for k in range(-11, 12)],
}


def scenario_of(doc: dict[str, Any]) -> _core.Scenario:
    return _core.parse_scenario(_core.toml_dumps(doc), "05_own_vehicle")


def covers(scenario: _core.Scenario) -> bool:
    """Whether its barrier points cover each body's box (the exact proof of model/covering.hpp)."""
    boxes = {"TRACTOR": scenario.vehicle.tractor, "TRAILER": scenario.vehicle.trailer}
    for body, box in boxes.items():
        discs = [(p.offset, p.clearance) for p in scenario.barrier_points if p.body.name == body]
        if _core.uncovered_point(box, discs) is not None:
            return False
    return True


# The default: each body's own box, covered.
truck = scenario_of(document)
default_covers = covers(truck)
print(truck.covering_summary())

# A footprint covering with its disc counts given takes effect, and covers too.
fewer = scenario_of({**document, "safety": {"covering": {"discs": {"tractor": 3, "trailer": 6}}}})
fewer_covers = covers(fewer) and len(fewer.barrier_points) == 9
print(fewer.covering_summary())

# The paper's discs (3.6 m and 2 m about the rear axles) leave these boxes out: refused.
try:
    scenario_of({**document, "safety": {"covering": "paper"}})
    paper_refused = False
except mcbf.ScenarioError as e:
    print(f"refused: {e}")
    paper_refused = "the front-left corner" in str(e)

# Straight at the wall: the filter holds every box out of it, and the controller says blocked.
run = mcbf.simulate(truck)
clearance = mcbf.summarize(run)["min_clearance_m"]
blocked = bool(run.blocked[-1])
print(
    f"at the wall: closest approach tractor {clearance['tractor']:.2f} m, trailer {clearance['trailer']:.2f} m; "
    f"{'blocked' if blocked else 'not blocked'}"
)

ok = default_covers and fewer_covers and paper_refused and min(clearance.values()) > 0 and blocked
if not ok:
    sys.exit("05_own_vehicle: unexpected result")
