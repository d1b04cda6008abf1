"""The footprint covering against shapely's exact geometry: the equal discs of footprint_covering cover
every random box (the box minus the discs' union is empty, with the discs drawn as polygons around
the circles), discs 1 mm smaller do not (the part left out holds the point uncovered_point names),
and on random disc sets uncovered_point says "covered" exactly when shapely does; and in closed loop,
at every sub-step where every obstacle barrier holds, every body's exact clearance does too."""

from __future__ import annotations

import math
import re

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
        discs = [(p.offset, p.clearance - margin) for p in s.barrier_points if p.body == body]
        assert left_out(f, discs, outside=True) < 1e-12
        radius = discs[0][1]
        assert radius <= (1 + s.safety.covering.tolerance) * f.width / 2


def _table(f) -> str:
    return f"ahead = {float(f[0])!r}\nbehind = {float(f[1])!r}\nwidth = {float(f[2])!r}\n"


def _random_vehicle(rng) -> dict:
    """A user's own vehicle: wheelbases, each box 0.6-1.4 m beyond its axles, widths 1.9-2.6 m; sometimes
    a [plant] box of its own (up to 0.4 m larger each way) and a declared footprint uncertainty."""
    l1, l2 = rng.uniform(2.4, 4.2), rng.uniform(4.0, 9.0)
    b = rng.uniform(0.6, 1.4, 4)
    v = {
        "l1": l1,
        "l2": l2,
        "tractor": (l1 + b[0], b[1], rng.uniform(1.9, 2.6)),
        "trailer": (l2 + b[2], b[3], rng.uniform(1.9, 2.6)),
        "plant": None,
        "grow": 0.0,
    }
    if rng.random() < 0.4:
        body = "tractor" if rng.random() < 0.5 else "trailer"
        v["plant"] = (body, tuple(x + rng.uniform(0.0, 0.4) for x in v[body]))
    if rng.random() < 0.3:
        v["grow"] = float(rng.uniform(0.0, 0.3))
    return v


def _vehicle_text(v, model: str = "msttr", covering: str | None = None, points=None) -> str:
    """The scenario of vehicle v: no covering key and no points unless given."""
    text = f'name = "own"\nmodel = "{model}"\n[reference]\nsegments = [{{ line = 30.0 }}]\n'
    text += f"[vehicle]\nl1 = {float(v['l1'])!r}\nl2 = {float(v['l2'])!r}\n"
    text += "[vehicle.tractor]\n" + _table(v["tractor"]) + "[vehicle.trailer]\n" + _table(v["trailer"])
    if v["plant"]:
        text += f"[plant.{v['plant'][0]}]\n" + _table(v["plant"][1])
    text += "[safety]\n" + (f'covering = "{covering}"\n' if covering else "")
    for body, discs in (points or {}).items():
        for x, r in discs:
            text += f'[[safety.points]]\nbody = "{body}"\noffset = {float(x)!r}\nclearance = {float(r)!r}\n'
    if v["grow"]:
        text += f"[safety.uncertainty]\nfootprint = {v['grow']!r}\n"
    return text


def _boxes_to_cover(v) -> dict[str, list]:
    """Every box each body's discs must hold, as shapely polygons in the body frame: [vehicle]'s grown
    by the declared footprint uncertainty, and [plant]'s."""
    out = {}
    for body in ("tractor", "trailer"):
        ahead, behind, width = v[body]
        g = v["grow"]
        boxes = [shapely.box(-(behind + g), -(width / 2 + g), ahead + g, width / 2 + g)]
        if v["plant"] and v["plant"][0] == body:
            a, bh, w = v["plant"][1]
            boxes.append(shapely.box(-bh, -w / 2, a, w / 2))
        out[body] = boxes
    return out


def _named_point(message: str) -> tuple[str, float, float]:
    """(body, along, across) of the boundary point a refusal names: a corner's coordinates, or the long
    edge's at the distance named (across = half the named box's width)."""
    body = re.search(r"lies outside every (tractor|trailer) point's disc", message)
    assert body, message
    corner = re.search(r"corner \((-?[\d.]+), (-?[\d.]+)\) lies outside", message)
    if corner:
        return body.group(1), float(corner.group(1)), float(corner.group(2))
    edge = re.search(r"m wide\) is not covered: its left and right edges (-?[\d.]+) m ahead", message)
    width = re.search(r"(-?[\d.]+) m wide\) is not covered", message)
    assert edge and width, message
    return body.group(1), float(edge.group(1)), float(width.group(1)) / 2


@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_the_default_covering_of_any_own_vehicle_covers_every_box(model):
    """For random vehicles (no points given): each box a body must be kept by ([vehicle]'s, grown by the
    declared footprint uncertainty, and [plant]'s) lies inside the union of that body's discs, by shapely
    (the discs drawn as polygons inside the circles); the controller built from the scenario keeps those
    discs."""
    rng = np.random.default_rng(17 if model == "msttr" else 18)
    for _ in range(60):
        v = _random_vehicle(rng)
        s = _core.parse_scenario(_vehicle_text(v, model), "own.toml")
        points = s.barrier_points
        for body, boxes in _boxes_to_cover(v).items():
            mine = [(p.offset, p.clearance) for p in points if str(p.body).endswith(body.upper())]
            union = shapely.union_all([disc(x, r, outside=False) for x, r in mine])
            for b in boxes:
                assert b.difference(union).area < 1e-9, (v, body)
        assert [(b, o, c) for b, o, c, _ in _core.filter_points(s)] == [(p.body, p.offset, p.clearance) for p in points]


@pytest.mark.parametrize("kind", ["paper", "points"])
def test_a_covering_that_leaves_a_box_out_is_refused_naming_the_point(kind):
    """The paper's discs, or given points (equal discs over each box, their radii 0.97-1.25 times the
    exact ones: some cover, some do not), on random vehicles: the loader refuses every set that leaves
    part of a box outside (by shapely), accepts those that do not, and the point it names is outside
    every disc of its body."""
    rng = np.random.default_rng(23 if kind == "paper" else 24)
    refused = accepted = 0
    for _ in range(120):
        v = _random_vehicle(rng)
        if kind == "paper":
            chosen = {"tractor": [(0.0, 3.6)], "trailer": [(0.0, 2.0)]}
            text = _vehicle_text(v, covering="paper")
        else:
            chosen = {}
            for body in ("tractor", "trailer"):
                ahead, behind, width = v[body]
                n = int(rng.integers(1, 4))
                exact = math.hypot((ahead + behind) / (2 * n), width / 2)
                centres = [-behind + (i + 0.5) * (ahead + behind) / n for i in range(n)]
                chosen[body] = [(c, exact * rng.uniform(0.97, 1.25)) for c in centres]
            text = _vehicle_text(v, points=chosen)
        outer = {b: shapely.union_all([disc(x, r, outside=True) for x, r in ds]) for b, ds in chosen.items()}
        inner = {b: shapely.union_all([disc(x, r, outside=False) for x, r in ds]) for b, ds in chosen.items()}
        boxes = _boxes_to_cover(v)
        covered = all(box.difference(inner[b]).area < 1e-12 for b in boxes for box in boxes[b])
        left_out_somewhere = any(box.difference(outer[b]).area > 1e-9 for b in boxes for box in boxes[b])
        if not covered and not left_out_somewhere:
            continue  # within the polygons' error of touching: too close to call
        try:
            _core.parse_scenario(text, "own.toml")
        except mcbf.ScenarioError as e:
            message = str(e)
            assert left_out_somewhere, (v, chosen, message)
            key = 'safety.covering = "paper"' if kind == "paper" else "safety.points"
            assert message.startswith(f"own.toml: {key}: "), message
            body, along, across = _named_point(message)
            assert all(math.hypot(along - x, across) > r - 1e-3 for x, r in chosen[body]), (message, chosen[body])
            refused += 1
            continue
        assert covered, (v, chosen)
        accepted += 1
    assert refused > 20
    if kind == "points":
        assert accepted > 20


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
