"""Obstacles of every shape in the scenario format: boxes, segments and polygons read to the shapes they
describe (checked against the corners written in the file), write back to the same shapes, take campaign
overrides of their own keys, and every malformed one is refused naming the file, the key and the problem."""

from __future__ import annotations

import numpy as np
import pytest

import mcbf
from mcbf import _core
from mcbf import scenario as sc

BASE = 'name = "case"\n[reference]\nsegments = [{ line = 30.0 }]\n'
SHAPES = """
[[obstacles]]
shape = "box"
x = 10.0
y = 5.0
heading = 0.5
length = 4.0
width = 2.0

[[obstacles]]
shape = "segment"
x0 = 20.0
y0 = -6.0
x1 = 26.0
y1 = -2.0
thickness = 0.4

[[obstacles]]
shape = "polygon"
vertices = [[14.0, -4.0], [17.0, -5.0], [18.0, -2.0], [15.0, -1.0]]
radius = 0.25

[[obstacles]]
x = 5.0
y = -5.0
radius = 1.0
vy = 0.5
"""


def test_shapes_read_to_what_the_file_describes():
    s = _core.parse_scenario(BASE + SHAPES, "shapes")
    box, wall, poly, disc = s.obstacles
    assert [o.kind for o in s.obstacles] == ["box", "segment", "polygon", "disc"]
    # The box's corners from its centre, heading and half-sizes, written out by hand.
    c, sn = np.cos(0.5), np.sin(0.5)
    corners = [(10 + c * a - sn * b, 5 + sn * a + c * b) for a, b in [(2, 1), (-2, 1), (-2, -1), (2, -1)]]
    np.testing.assert_allclose(box.world_vertices(), corners, atol=1e-12)
    np.testing.assert_allclose(wall.world_vertices(), [[20, -6], [26, -2]], atol=1e-12)
    assert wall.radius == pytest.approx(0.2)
    np.testing.assert_allclose(poly.world_vertices(), [[14, -4], [17, -5], [18, -2], [15, -1]], atol=1e-12)
    assert poly.radius == 0.25
    assert (disc.x, disc.y, disc.radius, disc.vy) == (5.0, -5.0, 1.0, 0.5)


def test_shapes_write_back_to_the_same_shapes():
    s = _core.parse_scenario(BASE + SHAPES, "shapes")
    again = _core.parse_scenario(_core.scenario_to_toml(s), "again")
    for a, b in zip(s.obstacles, again.obstacles):
        assert a.kind == b.kind
        np.testing.assert_allclose(a.world_vertices(), b.world_vertices(), atol=1e-12)
        assert (a.radius, a.vx, a.vy, a.yaw_rate) == (b.radius, b.vx, b.vy, b.yaw_rate)


def test_campaign_overrides_reach_the_shape_keys(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(BASE + SHAPES, encoding="utf-8")
    s = sc.load(path, {"obstacles[0].heading": 0.0, "obstacles[1].x1": 30.0, "obstacles[0].width": 3.0})
    np.testing.assert_allclose(s.obstacles[0].world_vertices()[0], [12.0, 6.5], atol=1e-12)
    np.testing.assert_allclose(s.obstacles[1].world_vertices()[1], [30.0, -2.0], atol=1e-12)
    ranged = _core.parse_scenario(BASE + SHAPES + '[campaign]\n"obstacles[1].x0" = [19.0, 21.0]\n', "c")
    assert [r.key for r in ranged.campaign] == ["obstacles[1].x0"]


ERRORS = [
    ("unknown-shape", '[[obstacles]]\nshape = "circle"\nx = 1\ny = 1\nradius = 1\n', "obstacles[0].shape", "one of"),
    ("box-without-width", '[[obstacles]]\nshape = "box"\nx = 1\ny = 1\nlength = 2\n', "obstacles[0].width", "missing"),
    (
        "box-radius-key-of-a-disc",
        '[[obstacles]]\nshape = "box"\nx = 1\ny = 1\nlength = 2\nwidth = 1\nx0 = 3\n',
        "obstacles[0].x0",
        "unknown key",
    ),
    (
        "segment-one-point",
        '[[obstacles]]\nshape = "segment"\nx0 = 1\ny0 = 1\nx1 = 1\ny1 = 1\n',
        "obstacles[0]",
        "same point",
    ),
    (
        "segment-negative-thickness",
        '[[obstacles]]\nshape = "segment"\nx0 = 1\ny0 = 1\nx1 = 2\ny1 = 1\nthickness = -0.1\n',
        "obstacles[0].thickness = -0.1",
        ">= 0",
    ),
    (
        "polygon-clockwise",
        '[[obstacles]]\nshape = "polygon"\nvertices = [[0, 0], [1, 2], [2, 0]]\n',
        "obstacles[0].vertices[1]",
        "not convex and counter-clockwise",
    ),
    (
        "polygon-two-points",
        '[[obstacles]]\nshape = "polygon"\nvertices = [[0, 0], [1, 2]]\n',
        "obstacles[0].vertices",
        "3 to 8 points",
    ),
    (
        "polygon-point-not-a-pair",
        '[[obstacles]]\nshape = "polygon"\nvertices = [[0, 0], [1, 2, 3], [2, 0]]\n',
        "obstacles[0].vertices[1]",
        "a point [x, y]",
    ),
    (
        "disc-with-a-heading",
        "[[obstacles]]\nx = 1\ny = 1\nradius = 1\nheading = 0.3\n",
        "obstacles[0].heading",
        'of shape "disc"',
    ),
]


@pytest.mark.parametrize("text,key,problem", [c[1:] for c in ERRORS], ids=[c[0] for c in ERRORS])
def test_malformed_shapes_are_refused_by_name(tmp_path, text, key, problem):
    path = tmp_path / "case.toml"
    path.write_text(BASE + text, encoding="utf-8")
    with pytest.raises(mcbf.ScenarioError) as e:
        sc.load(path)
    message = str(e.value)
    assert message.startswith(str(path)) and key in message and problem in message, message
