"""The outline of an obstacle of any shape, for every figure, the animation and the Foxglove scene.

An obstacle is a convex core (1 to 8 vertices in its own frame) grown by a radius (mcbf._core.Obstacle):
its outline is the core turned by its heading, moved to its position, and grown by the radius (the
Minkowski sum with a disc: the core's edges pushed out along their normals, joined by arcs about its
vertices). A disc is a one-vertex core (its outline a circle), a wall a two-vertex one (a stadium; a
line when it has no thickness), a box or polygon its own vertices (rounded when its radius is > 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from mcbf.run import Run

#: Arc points per full turn: an arc of radius r is off by at most r (1 − cos(π / ARC_SEGMENTS)) (inside).
ARC_SEGMENTS = 72
KINDS = ("disc", "box", "segment", "polygon")


@dataclass(frozen=True)
class Shape:
    """What an obstacle is, apart from its pose and growth (which a run's log has at every sample):
    its kind and its core's vertices (n, 2), counter-clockwise, in its own frame."""

    kind: str
    core: np.ndarray

    @property
    def is_disc(self) -> bool:
        return self.kind == "disc"

    def reach(self) -> float:
        """How far the core reaches from the obstacle's position [m] (add the radius for the obstacle's)."""
        return float(np.hypot(self.core[:, 0], self.core[:, 1]).max())


DISC = Shape("disc", np.zeros((1, 2)))


def shape_of(obstacle: Any) -> Shape:
    """The Shape of an mcbf._core.Obstacle."""
    return Shape(str(obstacle.kind), np.array(obstacle.vertices, dtype=float).reshape(-1, 2))


def world_core(shape: Shape, x: float, y: float, heading: float) -> np.ndarray:
    """The core's vertices (n, 2) in the world, posed at (x, y, heading)."""
    c, s = math.cos(heading), math.sin(heading)
    return np.asarray(shape.core @ np.array([[c, s], [-s, c]]) + (x, y))


def grown(core: np.ndarray, radius: float, segments: int = ARC_SEGMENTS) -> np.ndarray:
    """The outline (m, 2) of the convex `core` (n, 2, counter-clockwise) grown by `radius`: each vertex
    becomes an arc between the outward normals of its two edges, about ARC_SEGMENTS points per full
    turn. A core of more than one vertex with radius 0 is itself (two points: a line)."""
    core = np.asarray(core, dtype=float).reshape(-1, 2)
    n = len(core)
    if n == 1:
        a = np.linspace(0.0, 2 * math.pi, segments, endpoint=False)
        return np.asarray(core[0] + radius * np.column_stack([np.cos(a), np.sin(a)]))
    if radius <= 0.0:
        return core.copy()
    edges = np.roll(core, -1, axis=0) - core  # edge i runs from vertex i to vertex i + 1
    normal = np.arctan2(-edges[:, 0], edges[:, 1])  # its outward normal's angle (right of the edge)
    points = []
    for i in range(n):
        start, end = normal[i - 1], normal[i]
        sweep = (end - start) % (2 * math.pi)  # counter-clockwise from the edge before to the edge after
        if n == 2:
            sweep = math.pi  # a segment's two edges are one line: half a turn about each end
        steps = max(1, math.ceil(sweep / (2 * math.pi) * segments))
        a = start + sweep * np.linspace(0.0, 1.0, steps + 1)
        points.append(core[i] + radius * np.column_stack([np.cos(a), np.sin(a)]))
    return np.vstack(points)


def outline(shape: Shape, x: float, y: float, heading: float, radius: float) -> np.ndarray:
    """The obstacle's outline (m, 2) in the world, posed at (x, y, heading) and grown by `radius`
    (closed, counter-clockwise; two points for a line)."""
    return grown(world_core(shape, x, y, heading), radius)


def is_line(points: np.ndarray) -> bool:
    """Whether an outline is a line (a wall without thickness), not a closed shape."""
    return len(points) < 3


def core_distance(shape: Shape, x: float, y: float, heading: float, px: Any, py: Any) -> np.ndarray:
    """Distance [m] from the points (px, py) (any shape of arrays) to the posed core (0 inside it);
    the distance to the obstacle is this less its radius."""
    core = world_core(shape, x, y, heading)
    px, py = np.asarray(px, dtype=float), np.asarray(py, dtype=float)
    if len(core) == 1:
        return np.asarray(np.hypot(px - core[0, 0], py - core[0, 1]))
    qx, qy = _closest_on_edges(core, px, py)
    best = np.hypot(px[..., None] - qx, py[..., None] - qy).min(axis=-1)
    return np.asarray(np.where(_inside_core(core, px, py), 0.0, best))


def _closest_on_edges(core: np.ndarray, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closest point of each edge of the core to each point: two arrays of shape px.shape + (n,)."""
    a, d = core, np.roll(core, -1, axis=0) - core
    s = ((px[..., None] - a[:, 0]) * d[:, 0] + (py[..., None] - a[:, 1]) * d[:, 1]) / (d * d).sum(axis=1)
    s = np.clip(s, 0.0, 1.0)
    return a[:, 0] + s * d[:, 0], a[:, 1] + s * d[:, 1]


def _inside_core(core: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Whether each point is inside the core (never, for a segment's or a point's)."""
    if len(core) < 3:
        return np.zeros(np.broadcast(px, py).shape, dtype=bool)
    a, d = core, np.roll(core, -1, axis=0) - core
    return np.all(d[:, 0] * (py[..., None] - a[:, 1]) - d[:, 1] * (px[..., None] - a[:, 0]) >= 0, axis=-1)


def closest_core_point(shape: Shape, x: float, y: float, heading: float, p: Any) -> np.ndarray:
    """The point of the posed core closest to the point p (p itself when it is inside)."""
    core = world_core(shape, x, y, heading)
    px, py = (np.asarray(float(v)) for v in p)
    if len(core) == 1:
        return np.asarray(core[0])
    if _inside_core(core, px, py):
        return np.array([float(px), float(py)])
    qx, qy = _closest_on_edges(core, px, py)
    i = int(np.argmin(np.hypot(px - qx, py - qy)))
    return np.array([qx[i], qy[i]])


def describe(shape: Shape, radius: float) -> str:
    """Its kind and size in a few words: "disc r = 0.40 m", "box 12.0 × 2.5 m", "wall 20.0 m, 0.20 m thick"."""
    if shape.is_disc:
        return f"disc r = {radius:.2f} m"
    if shape.kind == "segment":
        length = float(np.hypot(*(shape.core[1] - shape.core[0])))
        return f"wall {length:.1f} m" + (f", {2 * radius:.2f} m thick" if radius > 0 else " (a line)")
    rounded = f", rounded by {radius:.2f} m" if radius > 0 else ""
    if shape.kind == "box":
        length, width = np.ptp(shape.core, axis=0)
        return f"box {length:.1f} × {width:.1f} m{rounded}"
    return f"polygon of {len(shape.core)} vertices{rounded}"


def of_run(run: Run, j: int, k: int, grow: float = 0.0) -> np.ndarray:
    """Obstacle j's outline at sample k of `run` (grown by `grow` more: a safety outline)."""
    ox, oy, r = (float(v) for v in run.obstacles[k, j])
    return outline(run.obstacle_shapes()[j], ox, oy, float(run.obstacle_headings()[k, j]), r + grow)


def extents(run: Run, samples: Any = slice(None)) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi), each (n, 2): the box about each obstacle at each of the `samples` (all by default),
    from its posed core's vertices and its radius, exactly the outline's box."""
    if not run.obstacles.size:
        return np.zeros((0, 2)), np.zeros((0, 2))
    poses = run.obstacles[samples].reshape(-1, run.obstacles.shape[1], 3)
    headings = run.obstacle_headings()[samples].reshape(len(poses), -1)
    lo, hi = [], []
    for j, shape in enumerate(run.obstacle_shapes()):
        c, s = np.cos(headings[:, j]), np.sin(headings[:, j])
        vx = poses[:, j, None, 0] + c[:, None] * shape.core[None, :, 0] - s[:, None] * shape.core[None, :, 1]
        vy = poses[:, j, None, 1] + s[:, None] * shape.core[None, :, 0] + c[:, None] * shape.core[None, :, 1]
        r = poses[:, j, 2]
        lo.append(np.column_stack([vx.min(axis=1) - r, vy.min(axis=1) - r]))
        hi.append(np.column_stack([vx.max(axis=1) + r, vy.max(axis=1) + r]))
    return np.vstack(lo), np.vstack(hi)


def moves(run: Run, j: int) -> bool:
    """Whether obstacle j moves or turns during the run."""
    if run.obstacles.shape[0] < 2:
        return False
    heading = run.obstacle_headings()[:, j]
    return bool(np.any(run.obstacles[-1, j, :2] != run.obstacles[0, j, :2]) or heading[-1] != heading[0])


def inside(run: Run, k: int, gx: np.ndarray, gy: np.ndarray, min_half_width: float = 0.0) -> np.ndarray:
    """Which of the points (gx, gy) lie inside an obstacle at sample k; a shape thinner than
    2 min_half_width (a wall without thickness) counts as that thick, so that it marks some cells."""
    mask = np.zeros(np.broadcast(gx, gy).shape, dtype=bool)
    for j, shape in enumerate(run.obstacle_shapes()):
        ox, oy, r = (float(v) for v in run.obstacles[k, j])
        grow = max(r, min_half_width) if len(shape.core) == 2 else r
        if len(shape.core) >= 3 or grow > 0:
            mask |= core_distance(shape, ox, oy, float(run.obstacle_headings()[k, j]), gx, gy) <= grow
    return mask
