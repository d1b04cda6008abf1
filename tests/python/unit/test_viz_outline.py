"""mcbf.viz.outline against shapely: the outline of every kind of obstacle is its core buffered by its
radius (within the arc's resolution), and the distance to its core is shapely's."""

from __future__ import annotations

import math

import numpy as np
import pytest

shapely = pytest.importorskip("shapely")
from shapely.geometry import LineString, MultiPoint, Point, Polygon  # noqa: E402
from shapely.ops import nearest_points  # noqa: E402

from mcbf import _core  # noqa: E402
from mcbf.viz import outline  # noqa: E402

#: The arc's chords lie inside it by at most r (1 − cos(π / ARC_SEGMENTS)).
SAG = 1.0 - math.cos(math.pi / outline.ARC_SEGMENTS)
#: shapely's buffer is a polygon too, of this many segments per quarter turn (its own sag is far smaller).
QUAD_SEGS = 256
SHAPELY_SAG = 1.0 - math.cos(math.pi / (8 * QUAD_SEGS))

OBSTACLES = {
    "box": _core.Obstacle.box(3.0, -2.0, 0.7, 12.0, 2.5),
    "rounded box": _core.Obstacle.box(-4.0, 1.0, -2.1, 3.0, 1.0, radius=0.6),
    "wall": _core.Obstacle.segment(0.0, 5.0, 20.0, 9.0, 0.4),
    "line": _core.Obstacle.segment(-3.0, -1.0, 4.0, -6.0, 0.0),
    "polygon": _core.Obstacle.polygon([[0.0, 0.0], [4.0, -1.0], [6.0, 2.0], [3.0, 5.0], [-1.0, 3.0]]),
    "rounded polygon": _core.Obstacle.polygon([[10.0, 0.0], [13.0, 0.5], [11.0, 3.0]], radius=1.5),
    "disc": _core.Obstacle(5.0, 6.0, 2.0),
}


def _core_geometry(o):
    corners = np.asarray(o.world_vertices(), dtype=float)
    if len(corners) == 1:
        return Point(corners[0])
    if len(corners) == 2:
        return LineString(corners)
    return MultiPoint([tuple(c) for c in corners]).convex_hull


@pytest.mark.parametrize("name", OBSTACLES)
def test_the_outline_is_the_core_buffered_by_the_radius(name):
    o = OBSTACLES[name]
    shape = outline.shape_of(o)
    assert shape.kind == o.kind
    points = outline.outline(shape, o.x, o.y, o.heading, o.radius)
    core = _core_geometry(o)
    exact = core.buffer(o.radius, quad_segs=QUAD_SEGS) if o.radius > 0 else core
    if name == "line":
        assert outline.is_line(points)
        np.testing.assert_allclose(points, o.world_vertices(), atol=1e-12)
        return
    ours = Polygon(points)
    assert ours.is_valid and ours.exterior.is_ccw
    # every outline point exactly the radius from the core; the chords between them no farther in
    # than the sag
    np.testing.assert_allclose([core.distance(Point(p)) for p in points], o.radius, atol=1e-9)
    tolerance = o.radius * (SAG + SHAPELY_SAG) + 1e-9
    assert ours.hausdorff_distance(exact) <= tolerance
    assert abs(exact.area - ours.area) <= exact.exterior.length * tolerance


@pytest.mark.parametrize("name", OBSTACLES)
def test_the_distance_to_the_core_is_shapely_s(name):
    o = OBSTACLES[name]
    shape = outline.shape_of(o)
    rng = np.random.default_rng(7)
    px, py = rng.uniform(-15, 25, 400), rng.uniform(-15, 15, 400)
    got = outline.core_distance(shape, o.x, o.y, o.heading, px, py)
    want = [_core_geometry(o).distance(Point(x, y)) for x, y in zip(px, py)]
    np.testing.assert_allclose(got, want, atol=1e-9)
    # and the obstacle's own distance is that less its radius
    for x, y, d in [(x, y, d) for x, y, d in zip(px, py, got) if d > o.radius][:20]:
        assert o.distance([x, y]) == pytest.approx(d - o.radius, abs=1e-9)


def test_the_outline_turns_and_moves_with_the_obstacle():
    o = _core.Obstacle.box(1.0, 2.0, 0.3, 4.0, 2.0, vx=1.0, vy=-0.5, yaw_rate=0.4)
    shape = outline.shape_of(o)
    later = o.advanced(2.5)
    np.testing.assert_allclose(
        outline.outline(shape, later.x, later.y, later.heading, 0.0), o.world_vertices(2.5), atol=1e-12
    )


def test_the_closest_core_point_is_shapely_s():
    o = OBSTACLES["polygon"]
    shape = outline.shape_of(o)
    core = _core_geometry(o)
    for p in ([10.0, 10.0], [-5.0, 1.0], [2.0, -6.0], [2.0, 2.0]):
        got = outline.closest_core_point(shape, o.x, o.y, o.heading, p)
        want = nearest_points(core, Point(p))[0] if not core.contains(Point(p)) else Point(p)
        np.testing.assert_allclose(got, (want.x, want.y), atol=1e-9)
