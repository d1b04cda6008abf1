"""The footprint covering against shapely's exact geometry: the equal discs of footprint_covering cover
every random box (the box minus the discs' union is empty, with the discs drawn as polygons around
the circles), discs 1 mm smaller do not (the part left out holds the point uncovered_point names),
and on random disc sets uncovered_point says "covered" exactly when shapely does; and in closed loop,
at every sub-step where every obstacle barrier holds, every body's exact clearance does too."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

import mcbf
from mcbf import _core

pytestmark = pytest.mark.oracle

# A 256-gon inscribed in a circle falls short of it by r (1 - cos(pi/256)) < 8e-5 r; scaled up by
# 1/cos(pi/256) it contains the circle. The two bracket the exact disc.
SEGMENTS = 64  # per quarter circle: 256 vertices


def disc(x: float, radius: float, outside: bool):
    r = radius / math.cos(math.pi / (4 * SEGMENTS)) if outside else radius
    return shapely.Point(x, 0.0).buffer(r, quad_segs=SEGMENTS)


def box(f):
    return shapely.box(-f.behind, -f.width / 2, f.ahead, f.width / 2)


def footprint(ahead: float, behind: float, width: float):
    f = _core.Footprint()
    f.ahead, f.behind, f.width = ahead, behind, width
    return f


def left_out(f, discs, outside: bool) -> float:
    """Area of the box outside the discs' union (discs drawn around the circles, or inside them)."""
    union = shapely.union_all([disc(x, r, outside) for x, r in discs])
    return box(f).difference(union).area


def test_equal_discs_cover_random_boxes_and_smaller_ones_do_not():
    rng = np.random.default_rng(3)
    for _ in range(200):
        length, split = rng.uniform(0.5, 14.0), rng.uniform(0.0, 1.0)
        f = footprint(length * split, length * (1 - split), rng.uniform(0.5, 3.5))
        n = int(rng.integers(1, 13))
        discs = _core.footprint_covering(f, n)
        assert len(discs) == n
        assert _core.uncovered_point(f, discs) is None
        # Exact up to the polygon's error: nothing is left out of discs drawn around the circles.
        assert left_out(f, discs, outside=True) < 1e-12
        # 1 mm smaller, even the polygons around the circles leave slivers at the slices' corners,
        # and the point the proof names is in the part left out.
        smaller = [(x, r - 1e-3) for x, r in discs]
        gap = _core.uncovered_point(f, smaller)
        assert gap is not None
        assert left_out(f, smaller, outside=True) > 0
        union = shapely.union_all([disc(x, r, outside=True) for x, r in smaller])
        assert not union.contains(shapely.Point(gap[0], gap[1])), gap


def test_the_proof_agrees_with_shapely_on_random_disc_sets():
    rng = np.random.default_rng(5)
    f = footprint(3.5, 1.0, 2.0)
    agree = {True: 0, False: 0}
    for _ in range(1500):
        discs = [(rng.uniform(-2, 5), rng.uniform(0.3, 3.0)) for _ in range(int(rng.integers(1, 6)))]
        inner, outer = left_out(f, discs, outside=False), left_out(f, discs, outside=True)
        if inner > 1e-6 and outer > 1e-6:
            covered = False
        elif inner < 1e-12:
            covered = True
        else:
            continue  # too close to call with polygons
        gap = _core.uncovered_point(f, discs)
        assert (gap is None) == covered, (discs, gap, inner, outer)
        if gap is not None:
            assert all(math.hypot(gap[0] - x, gap[1]) > r for x, r in discs)
        agree[covered] += 1
    assert agree[True] > 50 and agree[False] > 50


def test_the_default_scenario_points_cover_both_boxes_exactly_as_configured():
    s = _core.parse_scenario(
        'name = "c"\n[safety]\ncovering = "footprint"\n[reference]\nsegments = [{ line = 30.0 }]\n', "c"
    )
    margin = s.safety.covering.margin
    for body, f in ((_core.Body.TRACTOR, s.vehicle.tractor), (_core.Body.TRAILER, s.vehicle.trailer)):
        discs = [(p.offset, p.clearance - margin) for p in s.safety.points if p.body == body]
        assert left_out(f, discs, outside=True) < 1e-12
        radius = discs[0][1]
        assert radius <= (1 + s.safety.covering.tolerance) * f.width / 2


@pytest.mark.closed_loop
@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_where_every_barrier_holds_every_box_is_clear(model):
    """The covering's promise in closed loop, on the sub-step grid the judge records: no body touches an
    obstacle at a sub-step where every obstacle barrier is >= 0 (on the cluttered course, and on the
    same course with its obstacles moved towards the path)."""
    for overrides in ({}, {"obstacles[0].y": 3.0, "obstacles[2].x": 52.0, "obstacles[6].y": 72.5}):
        run = mcbf.simulate("cluttered", overrides={"model": model, "safety.covering": "footprint", **overrides})
        names = run.barrier_names
        obstacle_rows = [i for i, n in enumerate(names) if ":obstacle[" in n]
        barrier = np.asarray(run.barrier)[:, obstacle_rows]
        all_hold = np.all(barrier >= 0.0, axis=1)
        clearance = np.min(np.asarray(run.clearance), axis=1)  # (samples, bodies)
        assert all_hold.any()
        assert np.all(clearance[all_hold] >= -1e-9), float(np.min(clearance[all_hold]))
