"""Obstacles of every shape (boxes, convex polygons, segments, each a convex core grown by a radius)
against shapely: the signed distance from a point and from a footprint rectangle, on random pairs apart
and overlapping; the obstacle's world vertices and motion; and what the bindings refuse."""

import pickle

import numpy as np
import pytest
import shapely
import shapely.affinity

from mcbf import _core

N_PAIRS = 6000


def random_obstacle(rng):
    """A box, a convex polygon (the hull of random points), a segment or a rounded one of them."""
    kind = rng.integers(0, 4)
    x, y = rng.uniform(-10, 10, 2)
    if kind == 0:
        return _core.Obstacle.box(x, y, rng.uniform(-np.pi, np.pi), rng.uniform(0.5, 14), rng.uniform(0.3, 4))
    if kind == 1:
        while True:
            pts = rng.uniform(-4, 4, (rng.integers(3, 9), 2)) + np.array([x, y])
            hull = shapely.convex_hull(shapely.multipoints(pts))
            if isinstance(hull, shapely.Polygon) and hull.area > 0.5:
                ring = np.asarray(shapely.geometry.polygon.orient(hull, 1.0).exterior.coords)[:-1]
                if 3 <= len(ring) <= 8:
                    return _core.Obstacle.polygon(ring.tolist())
    if kind == 2:
        a, b = rng.uniform(-10, 10, (2, 2))
        return _core.Obstacle.segment(a[0], a[1], b[0], b[1], rng.uniform(0.0, 0.6))
    return _core.Obstacle.box(x, y, rng.uniform(-np.pi, np.pi), rng.uniform(0.5, 6), rng.uniform(0.3, 3), radius=0.5)


def core_geometry(ob):
    """The obstacle's core as shapely geometry (a polygon, a segment or a point)."""
    v = ob.world_vertices()
    if len(v) >= 3:
        return shapely.Polygon(v)
    if len(v) == 2:
        return shapely.LineString(v)
    return shapely.Point(v[0])


def rectangle(pose, footprint):
    ahead, behind, width = footprint
    poly = shapely.Polygon([(ahead, width / 2), (-behind, width / 2), (-behind, -width / 2), (ahead, -width / 2)])
    poly = shapely.affinity.rotate(poly, pose[2], origin=(0, 0), use_radians=True)
    return shapely.affinity.translate(poly, pose[0], pose[1])


def test_rectangle_distance_agrees_with_shapely(rng):
    apart = overlapping = 0
    for _ in range(N_PAIRS):
        ob = random_obstacle(rng)
        pose = np.array([*rng.uniform(-9, 9, 2), rng.uniform(-np.pi, np.pi)])
        footprint = (rng.uniform(0.5, 6), rng.uniform(0, 2), rng.uniform(0.5, 3))
        ours = _core.signed_distance(_core.Pose2(*pose), _core.Footprint(*footprint), ob)
        rect, core = rectangle(pose, footprint), core_geometry(ob)
        # Apart: shapely's distance between the rectangle and the core, less the growth.
        expected = shapely.distance(rect, core) - ob.radius
        if expected > 1e-9:
            assert ours == pytest.approx(expected, abs=1e-9), (ob, pose, footprint)
            apart += 1
        else:  # touching or overlapping: never reported apart, and no deeper than the smaller one is wide
            assert ours <= 1e-9, (ob, pose, footprint)
            assert ours >= -max(footprint[0] + footprint[1], footprint[2], 2 * ob.bounding_radius()) - 1e-9
            overlapping += 1
    assert apart > N_PAIRS / 4 and overlapping > N_PAIRS / 10


def test_penetration_depth_is_the_least_separating_translation(rng):
    """Overlapping: moving the rectangle by -d along the best of many directions separates it, and no
    shorter translation along them does (the separating-axis depth, within the directions' resolution)."""
    directions = np.column_stack([np.cos(a := np.linspace(0, 2 * np.pi, 180, endpoint=False)), np.sin(a)])
    checked = 0
    while checked < 30:
        ob = _core.Obstacle.box(*rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi), *rng.uniform(1, 6, 2))
        pose = np.array([*rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)])
        footprint = (rng.uniform(1, 5), rng.uniform(0, 2), rng.uniform(0.8, 3))
        ours = _core.signed_distance(_core.Pose2(*pose), _core.Footprint(*footprint), ob)
        if ours >= -1e-3:
            continue
        rect, core = rectangle(pose, footprint), core_geometry(ob)
        least = np.inf
        for u in directions:  # bisect the separating length along u
            lo, hi = 0.0, 20.0
            for _ in range(30):
                mid = (lo + hi) / 2
                if shapely.intersects(shapely.affinity.translate(rect, *(mid * u)), core):
                    lo = mid
                else:
                    hi = mid
            least = min(least, hi)
        assert -ours <= least + 1e-6
        assert -ours >= least * np.cos(np.pi / 180) - 1e-6
        checked += 1


def test_point_distance_agrees_with_shapely(rng):
    for _ in range(N_PAIRS):
        ob = random_obstacle(rng)
        p = rng.uniform(-15, 15, 2)
        core = core_geometry(ob)
        boundary = core.exterior if isinstance(core, shapely.Polygon) else core
        d = shapely.distance(boundary, shapely.Point(p))
        inside = isinstance(core, shapely.Polygon) and core.contains(shapely.Point(p))
        assert ob.distance(p) == pytest.approx((-d if inside else d) - ob.radius, abs=1e-9)


def test_shapes_move_and_turn():
    box = _core.Obstacle.box(1.0, 2.0, 0.0, 4.0, 2.0, vx=1.0, vy=0.0, yaw_rate=np.pi / 2)
    later = box.advanced(1.0)
    assert (later.x, later.y, later.heading) == pytest.approx((2.0, 2.0, np.pi / 2))
    # A quarter turn: the front-left corner (2, 1) about the centre is now (-1, 2) about it.
    np.testing.assert_allclose(later.world_vertices()[0], [2.0 - 1.0, 2.0 + 2.0], atol=1e-12)
    np.testing.assert_allclose(box.world_vertices(1.0), later.world_vertices(), atol=1e-12)
    assert box.kind == "box" and later.kind == "box"
    wall = _core.Obstacle.segment(0, 0, 10, 0, thickness=0.4)
    assert wall.kind == "segment" and wall.radius == pytest.approx(0.2)
    assert wall.distance([5.0, 3.0]) == pytest.approx(2.8)
    assert wall.distance([13.0, 4.0]) == pytest.approx(4.8)
    for ob in (box, wall, _core.Obstacle.polygon([(0, 0), (2, 0), (1, 2)]), _core.Obstacle(1, 2, 3)):
        back = pickle.loads(pickle.dumps(ob))
        assert repr(back) == repr(ob)
        np.testing.assert_array_equal(back.world_vertices(), ob.world_vertices())


def test_bad_shapes_are_refused_by_name():
    with pytest.raises(ValueError, match=r"not convex and counter-clockwise"):
        _core.Obstacle.polygon([(0, 0), (1, 2), (2, 0)])  # clockwise
    with pytest.raises(ValueError, match=r"same point"):
        _core.Obstacle.segment(1, 1, 1, 1)
    with pytest.raises(ValueError, match=r"box width = 0"):
        _core.Obstacle.box(0, 0, 0, 3, 0)
    with pytest.raises(ValueError, match=r"polygon vertices: 9 given"):
        _core.Obstacle.polygon([(np.cos(a), np.sin(a)) for a in np.linspace(0, 6, 9)])
    box = _core.Obstacle.box(0, 0, 0, 3, 2)
    with pytest.raises(ValueError, match=r"obstacle\.heading = nan: expected a finite number"):
        box.heading = float("nan")
    assert box.heading == 0.0  # nothing was changed
