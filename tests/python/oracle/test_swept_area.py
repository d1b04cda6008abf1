"""The swept area of the footprint figure (mcbf.viz.plots.swept_mask, a union of boxes on a grid)
against shapely's exact union of the same boxes, and the part of it inside an obstacle against the exact
intersection: the red area the figure reports is the overlap, to the grid's resolution."""

from __future__ import annotations

import numpy as np
import pytest

shapely = pytest.importorskip("shapely")
from shapely.geometry import Point, Polygon  # noqa: E402
from shapely.ops import unary_union  # noqa: E402

from mcbf.simulation import simulate  # noqa: E402
from mcbf.viz import plots  # noqa: E402

CELL = 0.05  # [m]
STRIDE = 5


@pytest.fixture(scope="module")
def ecbf_run():
    return simulate("turn90", scheme="ecbf", model="ssttr")


@pytest.mark.parametrize("body", ["tractor", "trailer"])
def test_swept_mask_is_the_union_of_the_boxes(ecbf_run, body):
    run = ecbf_run
    poses = run.tractor_pose if body == "tractor" else run.trailer_pose
    # the boxes from the footprint alone (not plots.rectangle): ahead/behind along the heading, width across
    ahead, behind, width = run.footprints[body]
    boxes = []
    for k in range(0, len(run.t), STRIDE):
        x, y, th = poses[k]
        f, l = np.array([np.cos(th), np.sin(th)]), np.array([-np.sin(th), np.cos(th)])
        c = [
            np.array([x, y]) + a * f + b * l
            for a, b in ((ahead, width / 2), (-behind, width / 2), (-behind, -width / 2), (ahead, -width / 2))
        ]
        boxes.append(Polygon(c))
    exact = unary_union(boxes)
    xmin, ymin, xmax, ymax = exact.bounds
    xs = np.arange(xmin - 1, xmax + 1, CELL)
    ys = np.arange(ymin - 1, ymax + 1, CELL)
    mask = plots.swept_mask(run, body, xs, ys, stride=STRIDE)
    # grid area vs exact area: within the cells along the boundary
    assert mask.sum() * CELL**2 == pytest.approx(exact.area, abs=exact.length * CELL)

    ox, oy, r = run.obstacles[0, 0]
    disc = Point(ox, oy).buffer(r, 256)
    gx, gy = np.meshgrid(xs, ys)
    inside = np.hypot(gx - ox, gy - oy) <= r
    overlap = exact.intersection(disc)
    got = (mask & inside).sum() * CELL**2
    assert got == pytest.approx(overlap.area, abs=max(overlap.length, 1e-9) * CELL + 2 * CELL**2)
    if body == "trailer":
        assert overlap.area > 0.1  # the ECBF's trailer sweeps over obstacle[0]
    else:
        assert overlap.area == 0.0 and got == 0.0
