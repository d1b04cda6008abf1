"""The 3D scene of a run as foxglove.SceneUpdate messages: the reference path, the obstacles with their
safety outlines, and the vehicle (each body's footprint, the hitch, the barrier points).

Geometry is the figures' (mcbf.viz.plots.rectangle, mcbf.viz.outline): a body's pose (x, y, heading)
is its axle point, its box reaches `ahead` in front of it and `behind` behind it. A barrier point sits
`offset` ahead of its body's pose; its barrier keeps the point at least its clearance ρ from the
obstacle, i.e. outside the obstacle grown by ρ: that is the obstacle's safety outline for the point
(for a disc of radius r the circle of radius ρ + r about it, whose barrier is >= 0 exactly outside
it; another shape's barrier is on a smooth lower bound of the distance, so >= 0 only outside it).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    Duration,
    FrameTransform,
    FrameTransforms,
    KeyValuePair,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    TextPrimitive,
    Timestamp,
    TriangleListPrimitive,
    Vector3,
)

from mcbf.foxglove.topics import WORLD
from mcbf.viz import outline

# The barrier points and where they are: shared with the figures, the animation and report.md.
from mcbf.viz.covering import BarrierPoint as BarrierPoint
from mcbf.viz.covering import barrier_points as barrier_points
from mcbf.viz.covering import point_position

#: The figures' colours (matplotlib's tab:blue, tab:orange, tab:red), as RGBA in [0, 1].
BODY_RGB = {"tractor": (0.122, 0.467, 0.706), "trailer": (1.0, 0.498, 0.055)}
OBSTACLE_RGB = (0.839, 0.153, 0.157)
REFERENCE_RGB = (0.25, 0.25, 0.25)
PLAN_RGB = (0.173, 0.627, 0.173)  # tab:green
BODY_HEIGHT = {"tractor": 1.6, "trailer": 1.0}  # [m]: only for the 3D view
OBSTACLE_HEIGHT = 2.0  # [m]
CIRCLE_SEGMENTS = 72
#: A barrier point closer than this to a safety circle is drawn with a line to it and its distance [m].
NEAR_M = 4.0


def stamp(t: float) -> Timestamp:
    """A message timestamp from t [s]; Foxglove's are unsigned, so a t before 0 is 0."""
    ns = max(0, round(t * 1e9))
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _color(rgb, a: float = 1.0) -> Color:
    return Color(r=rgb[0], g=rgb[1], b=rgb[2], a=a)


def _yaw(heading: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(heading / 2), w=math.cos(heading / 2))


def _circle(cx: float, cy: float, radius: float, z: float = 0.02) -> list[Point3]:
    a = np.linspace(0.0, 2 * math.pi, CIRCLE_SEGMENTS, endpoint=False)
    return [Point3(x=float(cx + radius * math.cos(v)), y=float(cy + radius * math.sin(v)), z=z) for v in a]


def body_center(pose, footprint) -> tuple[float, float]:
    """The centre of a body's box: (ahead − behind)/2 ahead of its pose."""
    ahead, behind, _ = footprint
    return point_position(pose, (ahead - behind) / 2)


def reference_update(
    t: float, reference_path: np.ndarray, path_end=None, finish_distance: float = math.nan
) -> SceneUpdate:
    """The reference path (and the circle within which the run counts as finished): sent once."""
    lines = [
        LinePrimitive(
            type=LinePrimitiveLineType.LineStrip,
            thickness=0.25,
            color=_color(REFERENCE_RGB, 0.8),
            points=[Point3(x=float(x), y=float(y), z=0.0) for x, y in reference_path],
        )
    ]
    if path_end is not None and math.isfinite(finish_distance) and all(map(math.isfinite, path_end)):
        lines.append(
            LinePrimitive(
                type=LinePrimitiveLineType.LineLoop,
                thickness=0.08,
                color=_color(REFERENCE_RGB, 0.8),
                points=_circle(path_end[0], path_end[1], finish_distance),
            )
        )
    return SceneUpdate(
        entities=[
            SceneEntity(
                timestamp=stamp(t), frame_id=WORLD, id="reference", lines=lines, lifetime=Duration(sec=0, nsec=0)
            )
        ]
    )


def obstacles_update(
    t: float,
    obstacles: np.ndarray,
    points: list[BarrierPoint],
    shapes: list[outline.Shape] | None = None,
    headings: Any = None,
) -> SceneUpdate:
    """Every obstacle (x, y, radius; `shapes` say what each is, discs by default, posed at `headings`,
    0 by default) as its true shape, with a safety outline (the obstacle grown by ρ) for each distinct
    clearance ρ of the barrier points, in the colour of the point's body (faint when not protected). A
    disc is a cylinder and its safety circles; any other shape a prism of its outline, the outline
    itself first among its lines, then its safety outlines."""
    entities = []
    rings = sorted({(p.body, p.clearance, p.protected) for p in points}, key=lambda r: (r[0], r[1]))
    poses = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    shapes = shapes if shapes is not None else [outline.DISC] * len(poses)
    turned = np.zeros(len(poses)) if headings is None else np.asarray(headings, dtype=float).reshape(-1)
    for j, (ox, oy, r) in enumerate(poses):
        if shapes[j].is_disc:
            entities.append(_disc_entity(t, j, ox, oy, r, rings))
            continue
        core = tuple(map(tuple, shapes[j].core.tolist()))
        triangles, lines, texts = _shape_primitives(
            j, shapes[j].kind, core, float(ox), float(oy), float(turned[j]), float(r), tuple(rings)
        )
        entities.append(
            SceneEntity(
                timestamp=stamp(t),
                frame_id=WORLD,
                id=f"obstacle[{j}]",
                lifetime=Duration(sec=0, nsec=0),
                metadata=[KeyValuePair(key="kind", value=shapes[j].kind)],
                triangles=triangles,
                lines=lines,
                texts=texts,
            )
        )
    return SceneUpdate(entities=entities)


@functools.lru_cache(maxsize=4 * 32)
def _shape_primitives(
    j: int,
    kind: str,
    core: tuple[tuple[float, ...], ...],
    x: float,
    y: float,
    heading: float,
    r: float,
    rings: tuple[tuple[str, float, bool], ...],
) -> tuple[list[TriangleListPrimitive], list[LinePrimitive], list[TextPrimitive]]:
    """A shape's prism, outline, safety outlines and label at one pose: remembered, so that the many
    updates in which only another obstacle moved (an MCAP of a run with a moving one) reuse them."""
    shape = outline.Shape(kind, np.array(core, dtype=float).reshape(-1, 2))
    world = outline.world_core(shape, x, y, heading)
    edge = outline.grown(world, r)
    lines = [_outline_line(edge, 0.1, _color(OBSTACLE_RGB, 0.9))] + [
        _outline_line(
            outline.grown(world, r + rho),
            0.06 if protected else 0.03,
            _color(BODY_RGB[body], 0.9 if protected else 0.35),
        )
        for body, rho, protected in rings
    ]
    cx, cy = world.mean(axis=0)
    label = _label(j, float(cx), float(cy), outline.describe(shape, r))
    return [_prism(edge, OBSTACLE_HEIGHT, _color(OBSTACLE_RGB, 0.7))], lines, [label]


def _outline_line(points: np.ndarray, thickness: float, color: Color, z: float = 0.02) -> LinePrimitive:
    """An outline as a closed loop (a line without thickness as a strip)."""
    return LinePrimitive(
        type=LinePrimitiveLineType.LineStrip if outline.is_line(points) else LinePrimitiveLineType.LineLoop,
        thickness=thickness,
        color=color,
        points=[Point3(x=float(x), y=float(y), z=z) for x, y in points],
    )


def _prism(points: np.ndarray, height: float, color: Color) -> TriangleListPrimitive:
    """The convex outline raised to `height`: its walls, and its top (a fan; none for a line)."""
    loop = len(points) if not outline.is_line(points) else 1
    corners = []
    for i in range(loop):
        (ax, ay), (bx, by) = points[i], points[(i + 1) % len(points)]
        a0, b0 = Point3(x=float(ax), y=float(ay), z=0.0), Point3(x=float(bx), y=float(by), z=0.0)
        a1, b1 = Point3(x=float(ax), y=float(ay), z=height), Point3(x=float(bx), y=float(by), z=height)
        corners += [a0, b0, b1, a0, b1, a1]
    if loop > 1:
        cx, cy = points.mean(axis=0)
        centre = Point3(x=float(cx), y=float(cy), z=height)
        for i in range(loop):
            (ax, ay), (bx, by) = points[i], points[(i + 1) % loop]
            corners += [centre, Point3(x=float(ax), y=float(ay), z=height), Point3(x=float(bx), y=float(by), z=height)]
    return TriangleListPrimitive(
        pose=Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=_yaw(0.0)), points=corners, color=color
    )


def _label(j: int, x: float, y: float, text: str) -> TextPrimitive:
    return TextPrimitive(
        pose=Pose(position=Vector3(x=x, y=y, z=OBSTACLE_HEIGHT + 0.5), orientation=_yaw(0.0)),
        billboard=True,
        font_size=14,
        scale_invariant=True,
        color=_color((0, 0, 0)),
        text=f"obstacle[{j}] {text}",
    )


def _disc_entity(t: float, j: int, ox: float, oy: float, r: float, rings) -> SceneEntity:
    """A disc obstacle as a cylinder, with its safety circles (radius r + ρ)."""
    lines = [
        LinePrimitive(
            type=LinePrimitiveLineType.LineLoop,
            thickness=0.06 if protected else 0.03,
            color=_color(BODY_RGB[body], 0.9 if protected else 0.35),
            points=_circle(ox, oy, r + rho),
        )
        for body, rho, protected in rings
    ]
    return SceneEntity(
        timestamp=stamp(t),
        frame_id=WORLD,
        id=f"obstacle[{j}]",
        lifetime=Duration(sec=0, nsec=0),
        cylinders=[
            CylinderPrimitive(
                pose=Pose(position=Vector3(x=float(ox), y=float(oy), z=OBSTACLE_HEIGHT / 2), orientation=_yaw(0.0)),
                size=Vector3(x=2 * float(r), y=2 * float(r), z=OBSTACLE_HEIGHT),
                bottom_scale=1.0,
                top_scale=1.0,
                color=_color(OBSTACLE_RGB, 0.7),
            )
        ],
        lines=lines,
        texts=[_label(j, float(ox), float(oy), f"r = {r:.2f} m")],
    )


def vehicle_update(
    t: float,
    poses: dict[str, Any],
    footprints: dict[str, Any],
    obstacles: np.ndarray,
    points: list[BarrierPoint],
    colliding: dict[str, Any] | None = None,
    shapes: list[outline.Shape] | None = None,
    headings: Any = None,
) -> SceneUpdate:
    """Both bodies' boxes at their poses (red edge when `colliding[body]`), the hitch, and each barrier
    point; a point within NEAR_M of one of its safety outlines (obstacles_update's: `shapes` and
    `headings` as there) gets a line to that outline and the distance it has left (negative: inside,
    its barrier is negative)."""
    cubes, lines, spheres, texts = [], [], [], []
    for body, pose in poses.items():
        cx, cy = body_center(pose, footprints[body])
        ahead, behind, width = footprints[body]
        hit = bool(colliding and colliding.get(body))
        cubes.append(
            CubePrimitive(
                pose=Pose(position=Vector3(x=cx, y=cy, z=BODY_HEIGHT[body] / 2), orientation=_yaw(float(pose[2]))),
                size=Vector3(x=ahead + behind, y=width, z=BODY_HEIGHT[body]),
                color=_color(OBSTACLE_RGB if hit else BODY_RGB[body], 0.55),
            )
        )
    if "tractor" in poses and "trailer" in poses:
        a, b = poses["trailer"], poses["tractor"]
        lines.append(
            LinePrimitive(
                type=LinePrimitiveLineType.LineStrip,
                thickness=0.15,
                color=_color((0.3, 0.3, 0.3)),
                points=[Point3(x=float(a[0]), y=float(a[1]), z=0.5), Point3(x=float(b[0]), y=float(b[1]), z=0.5)],
            )
        )
    discs = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    shapes = shapes if shapes is not None else [outline.DISC] * len(discs)
    turned = np.zeros(len(discs)) if headings is None else np.asarray(headings, dtype=float).reshape(-1)
    shown = [p for p in points if p.body in poses]
    where = np.array([point_position(poses[p.body], p.offset) for p in shown]).reshape(-1, 2)
    # every point's distance to every obstacle's core, one obstacle at a time: (points, obstacles)
    to_core = (
        np.column_stack(
            [
                outline.core_distance(s, ox, oy, float(turned[j]), where[:, 0], where[:, 1])
                for j, (s, (ox, oy, _)) in enumerate(zip(shapes, discs))
            ]
        )
        if len(discs)
        else np.zeros((len(shown), 0))
    )
    for n, p in enumerate(shown):
        px, py = (float(v) for v in where[n])
        rgb = BODY_RGB[p.body] if p.protected else (0.5, 0.5, 0.5)
        spheres.append(
            SpherePrimitive(
                pose=Pose(position=Vector3(x=px, y=py, z=0.3), orientation=_yaw(0.0)),
                size=Vector3(x=0.5, y=0.5, z=0.5),
                color=_color(rgb, 1.0),
            )
        )
        if not len(discs):
            continue
        left = to_core[n] - (discs[:, 2] + p.clearance)
        j = int(np.argmin(left))
        if left[j] < NEAR_M:
            ox, oy, r = discs[j]
            # the closest point of its safety outline: out from the core's closest point by r + ρ
            c = outline.closest_core_point(shapes[j], ox, oy, turned[j], (px, py))
            d = math.hypot(px - c[0], py - c[1]) or 1.0
            qx, qy = c[0] + (px - c[0]) * (r + p.clearance) / d, c[1] + (py - c[1]) * (r + p.clearance) / d
            lines.append(
                LinePrimitive(
                    type=LinePrimitiveLineType.LineStrip,
                    thickness=0.06,
                    color=_color(OBSTACLE_RGB if left[j] < 0 else rgb),
                    points=[Point3(x=px, y=py, z=0.3), Point3(x=float(qx), y=float(qy), z=0.3)],
                )
            )
            texts.append(
                TextPrimitive(
                    pose=Pose(position=Vector3(x=px, y=py, z=1.0), orientation=_yaw(0.0)),
                    billboard=True,
                    font_size=12,
                    scale_invariant=True,
                    color=_color((0, 0, 0)),
                    text=f"{p.name}{'' if p.protected else ' (unprotected)'}: {left[j]:+.2f} m "
                    f"to obstacle[{j}]'s safety {'circle' if shapes[j].is_disc else 'outline'}",
                )
            )
    entity = SceneEntity(
        timestamp=stamp(t),
        frame_id=WORLD,
        id="vehicle",
        lifetime=Duration(sec=0, nsec=0),
        cubes=cubes,
        lines=lines,
        spheres=spheres,
        texts=texts,
    )
    return SceneUpdate(entities=[entity])


def plan_update(t: float, predicted_xy) -> SceneUpdate:
    """The MPC's plan at a control step: its predicted tractor points x_0..x_N (a row x0, y0, x1, y1,
    ...) as a line with a dot at each; it replaces the previous plan."""
    xy = np.asarray(predicted_xy, dtype=float).reshape(-1, 2)
    xy = xy[np.isfinite(xy).all(axis=1)]
    points = [Point3(x=float(x), y=float(y), z=0.1) for x, y in xy]
    spheres = [
        SpherePrimitive(
            pose=Pose(position=Vector3(x=float(x), y=float(y), z=0.1), orientation=_yaw(0.0)),
            size=Vector3(x=0.3, y=0.3, z=0.3),
            color=_color(PLAN_RGB),
        )
        for x, y in xy
    ]
    return SceneUpdate(
        entities=[
            SceneEntity(
                timestamp=stamp(t),
                frame_id=WORLD,
                id="plan",
                lifetime=Duration(sec=0, nsec=0),
                spheres=spheres,
                lines=[
                    LinePrimitive(
                        type=LinePrimitiveLineType.LineStrip, thickness=0.12, color=_color(PLAN_RGB, 0.9), points=points
                    )
                ]
                if len(points) > 1
                else [],
            )
        ]
    )


def transforms(t: float, poses: dict[str, Any]) -> FrameTransforms:
    """world -> tractor and world -> trailer, so that a 3D panel can follow either body."""
    return FrameTransforms(
        transforms=[
            FrameTransform(
                timestamp=stamp(t),
                parent_frame_id=WORLD,
                child_frame_id=body,
                translation=Vector3(x=float(pose[0]), y=float(pose[1]), z=0.0),
                rotation=_yaw(float(pose[2])),
            )
            for body, pose in poses.items()
        ]
    )
