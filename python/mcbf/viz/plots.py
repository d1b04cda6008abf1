"""Figures of a run: the map, the swept footprint, inputs, barrier values and clearances (PNG)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Polygon

from mcbf.run import BODIES, Run
from mcbf.viz import covering, labels, outline

REFERENCE_COLOR = "0.25"  # dark grey, as in the paper's figures
BODY_COLORS = {"tractor": "tab:blue", "trailer": "tab:orange"}
OBSTACLE_COLOR = "tab:red"
DPI = 130

_UNITS = {"jerk": "m/s³", "omega1": "rad/s", "omega2": "rad/s", "accel": "m/s²", "delta1": "rad"}
_LABELS = {
    "jerk": "jerk J",
    "omega1": "tractor steering rate ω₁",
    "omega2": "trailer steering rate ω₂",
    "accel": "acceleration a",
    "delta1": "tractor steering angle δ₁",
}


def rectangle(pose: np.ndarray, footprint: tuple[float, float, float]) -> np.ndarray:
    """Corners (4, 2) of a body's rectangle at pose (x, y, heading)."""
    ahead, behind, width = footprint
    c, s = np.cos(pose[2]), np.sin(pose[2])
    local = np.array([[ahead, width / 2], [-behind, width / 2], [-behind, -width / 2], [ahead, -width / 2]])
    return pose[:2] + local @ np.array([[c, s], [-s, c]])


def _poses(run: Run, body: str) -> np.ndarray:
    return run.tractor_pose if body == "tractor" else run.trailer_pose


#: The gid of every obstacle patch of a map: "obstacle:<j>@<sample>".
OBSTACLE_GID = "obstacle"


def obstacle_patch(run: Run, j: int, k: int, fill: bool = True, **kw: Any) -> Polygon:
    """Obstacle j at sample k as a patch of its outline (mcbf.viz.outline): filled, or an outline only;
    a wall without thickness as a line."""
    points = outline.of_run(run, j, k)
    line = outline.is_line(points)
    if fill:
        style = dict(fc=OBSTACLE_COLOR, ec=OBSTACLE_COLOR, alpha=0.6, lw=2.0 if line else 0.0)
    else:  # outline only, above what it would hide
        style = dict(fill=False, ec=OBSTACLE_COLOR, lw=1.6, zorder=4)
    return Polygon(points, closed=not line, gid=f"{OBSTACLE_GID}:{j}@{k}", **(style | kw))


def obstacle_patches(ax) -> list[Any]:
    """The obstacle patches of an axes (by their gid)."""
    return [p for p in ax.patches if (p.get_gid() or "").startswith(OBSTACLE_GID + ":")]


def _draw_obstacles(ax, run: Run, k: int = 0, label: bool = True, fill: bool = True) -> None:
    """The obstacles at sample k as their true shapes (and the paths of those that move);
    label_obstacles names them."""
    legend = OBSTACLE_LEGEND if fill else f"{OBSTACLE_LEGEND}, outline"
    for j in range(run.obstacles.shape[1] if run.obstacles.size else 0):
        ax.add_patch(obstacle_patch(run, j, k, fill=fill, label=legend if (label and j == 0) else None))
        if run.obstacles.shape[0] > 1 and np.any(run.obstacles[-1, j, :2] != run.obstacles[0, j, :2]):
            ax.plot(run.obstacles[:, j, 0], run.obstacles[:, j, 1], ":", color=OBSTACLE_COLOR, lw=1)


#: The legend entry of the obstacles: what their labels say.
OBSTACLE_LEGEND = "obstacle (label: the closest the vehicle came to it)"
#: Obstacles named in full, with the closest either body came to them, besides the one collided with and
#: those that held the vehicle back: the closest ones. The others get their index where room is left.
NAMED_OBSTACLES = 3


def _blocking_obstacles(run: Run) -> list[int]:
    """The obstacles whose barriers held the vehicle back while the controller said blocked."""
    import re

    found: set[int] = set()
    for names, blocked in zip(run.blocking, run.blocked):
        if blocked and names:
            found.update(int(j) for j in re.findall(r"obstacle\[(\d+)\]", names))
    return sorted(found)


def obstacle_labels(run: Run) -> list[labels.DiscLabel]:
    """The labels of the obstacles (at their first position), most important first: the one the run
    first collided with, those that held it back, the NAMED_OBSTACLES closest, then the others by
    closeness. The named ones say the closest either body came to them; the others only their index."""
    if not run.obstacles.size:
        return []
    count = run.obstacles.shape[1]
    lowest = run.clearance_per_obstacle.min(axis=(0, 1)) if run.clearance_per_obstacle.size else np.full(count, np.inf)
    by_closeness = [int(j) for j in np.argsort(lowest, kind="stable")]
    first = first_collision(run)
    held = _blocking_obstacles(run)
    named = list(
        dict.fromkeys(
            ([first[2]] if first else []) + sorted(held, key=lambda j: lowest[j]) + by_closeness[:NAMED_OBSTACLES]
        )
    )
    out = []
    shapes = run.obstacle_shapes()
    lo, hi = outline.extents(run, slice(0, 1))
    for j in named + [j for j in by_closeness if j not in named]:
        ox, oy, r = (float(v) for v in run.obstacles[0, j])
        where: dict[str, Any] = {"x": ox, "y": oy, "radius": r}
        if not shapes[j].is_disc:  # beside the box about its outline
            (cx, cy), (hx, hy) = (lo[j] + hi[j]) / 2, (hi[j] - lo[j]) / 2
            where = {"x": float(cx), "y": float(cy), "radius": float(max(hx, hy)), "half_size": (float(hx), float(hy))}
        if j not in named:
            out.append(labels.DiscLabel(**where, text=f"[{j}]", important=False))
            continue
        text = f"obstacle[{j}]" + (f": {lowest[j]:.2f} m" if np.isfinite(lowest[j]) else "")
        out.append(labels.DiscLabel(**where, text=text + (", held it back" if j in held else ""), short=f"[{j}]"))
    return out


def label_obstacles(ax, run: Run, fontsize: float = 6.5) -> list[Any]:
    """Places the obstacle labels on `ax` where none overlaps another (mcbf.viz.labels), off the paths
    where there is room; again after every change of the layout. Moving obstacles are labelled where
    they start."""
    paths = np.vstack([run.reference_path, run.tractor_pose[:, :2], run.trailer_pose[:, :2]])
    return labels.place(ax, obstacle_labels(run), keep_clear=paths, fontsize=fontsize, color=OBSTACLE_COLOR)


def _draw_vehicle(
    ax, run: Run, k: int, alpha: float = 1.0, fill: bool = False, label: bool = False, bodies: tuple[str, ...] = BODIES
) -> None:
    for body in bodies:
        corners = rectangle(_poses(run, body)[k], run.footprints[body])
        ax.add_patch(
            Polygon(
                corners,
                closed=True,
                fill=fill,
                alpha=alpha,
                lw=1.2,
                ec=BODY_COLORS[body],
                fc=BODY_COLORS[body],
                label=f"{body} where it came closest to an obstacle" if label else None,
            )
        )
    if tuple(bodies) != BODIES:
        return
    hitch = run.tractor_pose[k, :2]
    ax.plot([run.trailer_pose[k, 0], hitch[0]], [run.trailer_pose[k, 1], hitch[1]], "-", color="0.4", lw=1, alpha=alpha)


#: The gid of every safety disc patch of a map: "safety-disc:<body>[<i>]@<sample>".
SAFETY_DISC_GID = "safety-disc"
#: Edge alpha of a safety disc: (at a closest approach, at the start), protected and not.
_DISC_ALPHA = {True: (0.9, 0.35), False: (0.3, 0.12)}


def closest_indices(run: Run) -> dict[str, int]:
    """For each body that has something to clear, the sample at which its box came closest to any
    obstacle (its smallest clearance)."""
    out = {}
    for i, body in enumerate(BODIES):
        if run.clearance.size and np.isfinite(run.clearance[:, i]).any():
            out[body] = int(np.argmin(run.clearance[:, i]))
    return out


def safety_disc_instants(run: Run) -> list[tuple[int, tuple[str, ...], bool]]:
    """Where the map draws the safety discs: (sample, bodies, faint): every body's discs faintly at
    the start (unless it came closest there), and each body's own where it came closest to an obstacle."""
    closest = closest_indices(run)
    start = tuple(b for b in BODIES if closest.get(b) != 0)
    return ([(0, start, True)] if start else []) + [(k, (body,), False) for body, k in closest.items()]


def _draw_safety_discs(ax, run: Run, discs: list[Any]) -> None:
    """Each safety disc (radius ρ about its barrier point) at safety_disc_instants: thin dashed
    outlines in the body's colour, very faint where the scheme does not protect it; one legend entry
    per body."""
    if not discs or not len(run.t):
        return
    labelled = set()
    for faint_pass in (False, True):  # the closest approach first, so that it carries the legend entry
        for k, bodies, faint in safety_disc_instants(run):
            if faint != faint_pass:
                continue
            for body in bodies:
                mine = [d for d in discs if d.body == body]
                for d in mine:
                    centre = covering.point_position(_poses(run, body)[k], d.offset)
                    label = None
                    if body not in labelled:
                        labelled.add(body)
                        label = covering.disc_label(body, mine, run.scheme)
                    ax.add_patch(
                        Circle(
                            centre,
                            d.clearance,
                            fill=False,
                            ec=BODY_COLORS[body],
                            ls="--",
                            lw=0.6 if faint else 0.9,
                            alpha=_DISC_ALPHA[d.protected][faint],
                            zorder=3,
                            label=label,
                            gid=f"{SAFETY_DISC_GID}:{d.name}@{k}",
                        )
                    )


def safety_disc_patches(ax) -> list[Any]:
    """The safety disc patches of a map axes (by their gid)."""
    return [p for p in ax.patches if (p.get_gid() or "").startswith(SAFETY_DISC_GID + ":")]


def _pass_indices(run: Run) -> list[int]:
    """For each obstacle, the sample at which the vehicle came closest to it."""
    if run.clearance_per_obstacle.size == 0:
        return []
    per_obstacle = run.clearance_per_obstacle.min(axis=1)  # (K, no)
    return sorted({int(np.argmin(per_obstacle[:, j])) for j in range(per_obstacle.shape[1])})


#: A map's height over its width lies within these (the shorter side is widened to reach them), so
#: that a long straight course does not become a sliver, nor a short one a tower.
MAP_ASPECT = (0.42, 1.25)
#: Free space around everything a map draws [m].
MAP_MARGIN_M = 2.0


def map_limits(runs: list[Run]) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi): the (x, y) box of everything a map of `runs` draws (reference, both bodies' boxes and
    safety discs, obstacles' outlines along their paths) plus MAP_MARGIN_M, its shorter side widened to MAP_ASPECT."""
    points = []
    for run in runs:
        points.append(run.reference_path)
        discs = _disc_reach(run)
        for body in BODIES:
            ahead, behind, width = run.footprints[body]
            reach = max(np.hypot(ahead, width / 2), np.hypot(behind, width / 2), discs)
            p = _poses(run, body)[:, :2]
            points += [p - reach, p + reach]
        points += list(outline.extents(run))
    everything = np.vstack(points)
    lo, hi = everything.min(axis=0) - MAP_MARGIN_M, everything.max(axis=0) + MAP_MARGIN_M
    return fit_aspect(lo, hi)


def fit_aspect(lo: np.ndarray, hi: np.ndarray, bounds: tuple[float, float] = MAP_ASPECT):
    """(lo, hi) with the shorter side widened about its centre until height / width lies in bounds."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    width, height = hi - lo
    if height < bounds[0] * width:
        grow = (bounds[0] * width - height) / 2
        lo[1], hi[1] = lo[1] - grow, hi[1] + grow
    elif height > bounds[1] * width:
        grow = (height / bounds[1] - width) / 2
        lo[0], hi[0] = lo[0] - grow, hi[0] + grow
    return lo, hi


def _disc_reach(run: Run) -> float:
    """How far the safety discs reach from their body's pose: the largest |offset| + ρ (0 without discs)."""
    return max((abs(d.offset) + d.clearance for d in covering.discs_of(run)), default=0.0)


def _finish_map(ax, title: str, limits: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """Axes labels, title, grid and equal aspect; with `limits`, exactly those (the box of the axes
    shrinks to their aspect: savefig with bbox_inches="tight" crops what it leaves)."""
    if limits is not None:
        ax.set_xlim(limits[0][0], limits[1][0])
        ax.set_ylim(limits[0][1], limits[1][1])
        ax.set_aspect("equal", adjustable="box")
    else:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)


def _legend_below(ax, fontsize: float = 6.5, **kw):
    """The legend under the axes (below the x axis' label), where it hides nothing of the map."""
    from matplotlib.transforms import offset_copy

    return ax.legend(
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=2,
        fontsize=fontsize,
        framealpha=0.85,
        bbox_transform=offset_copy(ax.transAxes, fig=ax.figure, y=-32, units="points"),
        borderaxespad=0.0,
        **kw,
    )


def draw_map(ax, run: Run, legend: bool = True) -> None:
    ax.plot(
        run.reference_path[:, 0],
        run.reference_path[:, 1],
        "-",
        color=REFERENCE_COLOR,
        lw=2.5,
        alpha=0.7,
        label="reference",
    )
    for body in BODIES:
        p = _poses(run, body)
        ax.plot(p[:, 0], p[:, 1], "-", color=BODY_COLORS[body], lw=1.4, label=f"{body} path")
    _draw_obstacles(ax, run)
    passes = _pass_indices(run)
    for n, k in enumerate(passes):
        _draw_vehicle(ax, run, k, label=(n == 0))
    for body, k in closest_indices(run).items():  # a body's own closest approach, where its discs are drawn
        if k not in passes:
            _draw_vehicle(ax, run, k, bodies=(body,))
    discs = covering.discs_of(run)
    if discs and len(run.t):
        _draw_vehicle(ax, run, 0, alpha=0.35)  # the start, where the discs are drawn faintly
    _draw_safety_discs(ax, run, discs)
    first = first_collision(run)
    if first is not None:
        k, body, j = first
        corners = rectangle(_poses(run, body)[k], run.footprints[body])
        ax.add_patch(Polygon(corners, closed=True, fill=False, lw=2.2, ec="red", zorder=5))
        centre = corners.mean(axis=0)
        ax.plot(
            centre[0],
            centre[1],
            "x",
            color="red",
            ms=11,
            mew=2.5,
            zorder=6,
            label=f"first collision, t = {run.t[k]:.1f} s: the {body}'s box (red) overlaps obstacle[{j}]",
        )
    _finish_map(ax, f"{run.label}: paths", map_limits([run]))
    if legend:
        _legend_below(ax)
    label_obstacles(ax, run)


def first_collision(run: Run) -> tuple[int, str, int] | None:
    """(sample, body, obstacle) of the first overlap of a body's box with an obstacle, or None."""
    if not run.clearance.size:
        return None
    hit = np.flatnonzero(np.any(run.clearance < 0, axis=1))
    if not hit.size:
        return None
    k = int(hit[0])
    i = int(np.argmin(run.clearance[k]))
    j = int(np.argmin(run.clearance_per_obstacle[k, i])) if run.clearance_per_obstacle.size else 0
    return k, BODIES[i], j


def _map_figsize(limits, panels: int = 1, panel_width: float = 6.0) -> tuple[float, float]:
    """A figure of `panels` maps side by side, each `panel_width` wide and as high as its limits' aspect,
    with room for the title, the axis labels and the legend below (savefig crops what is left over)."""
    lo, hi = limits
    aspect = float((hi[1] - lo[1]) / (hi[0] - lo[0]))
    return panel_width * panels + 0.9, panel_width * aspect + 2.8


def _save_map(fig, path: Path) -> None:
    fig.savefig(path, dpi=DPI, bbox_inches="tight", pad_inches=0.08)
    plt.close(fig)


def figure_map(run: Run, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=_map_figsize(map_limits([run])))
    draw_map(ax, run)
    fig.tight_layout()
    label_obstacles(ax, run)  # again, at the final size
    _save_map(fig, path)
    return path


def figure_compare_maps(runs: list[Run], path: Path) -> Path:
    """The runs' maps side by side on the same limits and scale, so that their paths compare by eye."""
    limits = map_limits(runs)
    fig, axes = plt.subplots(
        1, len(runs), figsize=_map_figsize(limits, len(runs), 5.0), squeeze=False, sharex=True, sharey=True
    )
    for ax, run in zip(axes[0], runs):
        draw_map(ax, run)
    _finish_map(axes[0][0], axes[0][0].get_title(), limits)  # shared: every panel takes them
    for ax in axes[0][1:]:
        ax.set_ylabel("")
    fig.tight_layout()
    for ax, run in zip(axes[0], runs):
        label_obstacles(ax, run)
    _save_map(fig, path)
    return path


def swept_mask(run: Run, body: str, xs: np.ndarray, ys: np.ndarray, stride: int = 1) -> np.ndarray:
    """(len(ys), len(xs)) bool: the grid points covered by the body's box at any sample (every `stride`-th)."""
    mask = np.zeros((len(ys), len(xs)), dtype=bool)
    dx, dy = xs[1] - xs[0], ys[1] - ys[0]
    for k in range(0, len(run.t), stride):
        c = rectangle(_poses(run, body)[k], run.footprints[body])
        i0, i1 = np.searchsorted(xs, [c[:, 0].min() - dx, c[:, 0].max() + dx])
        j0, j1 = np.searchsorted(ys, [c[:, 1].min() - dy, c[:, 1].max() + dy])
        gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1])
        inside = np.ones(gx.shape, dtype=bool)
        for a, b in zip(c, np.roll(c, -1, axis=0)):  # a convex quadrilateral, corners counter-clockwise
            inside &= (b[0] - a[0]) * (gy - a[1]) - (b[1] - a[1]) * (gx - a[0]) >= 0
        mask[j0:j1, i0:i1] |= inside
    return mask


def obstacle_mask(run: Run, gx: np.ndarray, gy: np.ndarray, cell_m: float) -> np.ndarray:
    """Which grid points (gx, gy) the footprint figure counts as inside an obstacle (as they are at the
    start, where it draws them): inside its true shape, or within half a cell of a wall without
    thickness, which covers no cell otherwise."""
    return outline.inside(run, 0, gx, gy, min_half_width=cell_m / 2)


def figure_footprint(run: Run, path: Path, every_s: float = 0.05, cell_m: float = 0.1) -> Path:
    """The area swept by each body (the union of its boxes, drawn every `every_s` seconds), each body's
    area translucent in its colour so that where they overlap shows; obstacles as outlines above them,
    and in solid red wherever a swept area reaches into an obstacle."""
    dt = float(run.t[1] - run.t[0]) if len(run.t) > 1 else every_s
    stride = max(1, round(every_s / dt))
    everything = [run.reference_path]
    for body in BODIES:
        p = _poses(run, body)[:, :2]
        reach = max(run.footprints[body][0], run.footprints[body][1]) + run.footprints[body][2]
        everything += [p - reach, p + reach]
    everything += list(outline.extents(run, slice(0, 1)))
    lo, hi = fit_aspect(np.vstack(everything).min(axis=0) - 1.0, np.vstack(everything).max(axis=0) + 1.0)
    xs, ys = np.arange(lo[0], hi[0], cell_m), np.arange(lo[1], hi[1], cell_m)
    gx, gy = np.meshgrid(xs, ys)
    inside_obstacle = obstacle_mask(run, gx, gy, cell_m)
    extent = (xs[0] - cell_m / 2, xs[-1] + cell_m / 2, ys[0] - cell_m / 2, ys[-1] + cell_m / 2)
    from matplotlib.colors import ListedColormap, to_rgba
    from matplotlib.patches import Patch

    masks = {body: swept_mask(run, body, xs, ys, stride) for body in ("trailer", "tractor")}
    overlaps = {body: masks[body] & inside_obstacle for body in masks}

    def layers(a, legend: bool) -> list[Any]:
        handles = []
        for body, mask in masks.items():  # the narrower tractor above the wide trailer
            a.imshow(
                np.where(mask, 1.0, np.nan),
                origin="lower",
                extent=extent,
                interpolation="nearest",
                cmap=ListedColormap([to_rgba(BODY_COLORS[body], 0.35)]),
                zorder=2,
            )
            a.contour(xs, ys, mask.astype(float), levels=[0.5], colors=[BODY_COLORS[body]], linewidths=1.0, zorder=3)
            handles.append(Patch(fc=to_rgba(BODY_COLORS[body], 0.35), ec=BODY_COLORS[body], label=f"{body} swept area"))
            if overlaps[body].any():
                a.imshow(
                    np.where(overlaps[body], 1.0, np.nan),
                    origin="lower",
                    extent=extent,
                    interpolation="nearest",
                    cmap=ListedColormap(["red"]),
                    zorder=5,
                )
                handles.append(
                    Patch(fc="red", label=f"{body} swept into an obstacle: {overlaps[body].sum() * cell_m**2:.2f} m²")
                )
        a.plot(
            run.reference_path[:, 0],
            run.reference_path[:, 1],
            "--",
            color=REFERENCE_COLOR,
            lw=1.2,
            label="reference" if legend else None,
            zorder=4,
        )
        _draw_obstacles(a, run, fill=False, label=legend)
        return handles

    hit = np.zeros(gx.shape, dtype=bool)
    for o in overlaps.values():
        hit |= o
    width, height = _map_figsize((lo, hi))
    if hit.any():  # beside the map, a zoom on the overlap: a sliver at the map's scale
        fig, (ax, axins) = plt.subplots(1, 2, figsize=(width * 1.5, height), gridspec_kw={"width_ratios": [2, 1]})
    else:
        fig, ax = plt.subplots(figsize=(width, height))
    handles = layers(ax, legend=True)
    if hit.any():
        layers(axins, legend=False)
        hx, hy = gx[hit], gy[hit]
        half = max(3.0, float(max(np.ptp(hx), np.ptp(hy))))
        cx, cy = float(hx.mean()), float(hy.mean())
        axins.set_xlim(cx - half, cx + half)
        axins.set_ylim(cy - half, cy + half)
        axins.set_aspect("equal", adjustable="box")
        axins.tick_params(labelsize=7)
        axins.grid(True, alpha=0.3)
        axins.set_title("zoom on the overlap", fontsize=9)
        ax.indicate_inset_zoom(axins, edgecolor="0.3")
    line_handles, _ = ax.get_legend_handles_labels()
    _finish_map(ax, f"{run.label}: area swept by tractor and trailer", (lo, hi))
    _legend_below(ax, fontsize=7, handles=line_handles + handles)
    fig.tight_layout()
    label_obstacles(ax, run)
    if hit.any():
        label_obstacles(axins, run)
    _save_map(fig, path)
    return path


def figure_inputs(run: Run, path: Path) -> Path:
    nu = len(run.input_names)
    fig, axes = plt.subplots(nu, 1, figsize=(8, 2.3 * nu), sharex=True, squeeze=False)
    for i, name in enumerate(run.input_names):
        ax = axes[i][0]
        ax.plot(run.t, run.u_nom[:, i], "--", color="0.45", lw=1.2, label="nominal (MPC)")
        ax.plot(run.t, run.u_safe[:, i], "-", color="tab:green", lw=1.4, label="safe (applied)")
        bound = run.input_max[i]
        if np.isfinite(bound):
            for b in (-bound, bound):
                ax.axhline(b, color="k", ls=":", lw=1)
        ax.set_ylabel(f"{_LABELS.get(name, name)}\n[{_UNITS.get(name, '')}]", fontsize=8)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(loc="upper right", fontsize=7)
            ax.set_title(f"{run.label}: inputs (dotted: bounds)")
    axes[-1][0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


#: A barrier panel with more barriers than this colours and labels only this many, the closest ones
#: (smallest minimum h); the others are drawn thin and grey.
LABELLED_BARRIERS = 6


def figure_barriers(run: Run, path: Path) -> Path:
    """Every barrier's value h over time, one panel per kind (mcbf.barriers): the obstacle barriers of
    each body [m²] (symlog), then the state limits of each unit. In each panel the closest barriers
    are coloured, labelled with their minimum, and marked where it occurs."""
    from mcbf import barriers as barrier_kinds

    finite = [j for j in range(len(run.barrier_names)) if np.isfinite(run.barrier[:, j]).any()]
    groups = {g: [j for j in idx if j in finite] for g, idx in barrier_kinds.groups(list(run.barrier_names)).items()}
    groups = {g: idx for g, idx in groups.items() if idx}
    n = max(1, len(groups))
    fig, axes = plt.subplots(n, 1, figsize=(9, 2.6 * n + 0.6), sharex=True, squeeze=False)
    unprotected = {"ecbf": {"trailer"}, "none": {"tractor", "trailer"}}.get(run.scheme, set())
    for ax, (group, idx) in zip(axes[:, 0], groups.items()):
        lows = {j: float(np.nanmin(run.barrier[:, j])) for j in idx}
        order = sorted(idx, key=lambda j: lows[j])
        labelled = order[:LABELLED_BARRIERS]
        colours = plt.get_cmap("tab10")
        for j in order[LABELLED_BARRIERS:]:
            ax.plot(run.t, run.barrier[:, j], lw=0.7, color="0.7", zorder=1)
        farther = len(order) - len(labelled)
        if farther:
            ax.plot([], [], lw=0.7, color="0.7", label=f"{farther} farther barrier{'s' if farther > 1 else ''} (grey)")
        unit = barrier_kinds.parse(run.barrier_names[idx[0]]).unit
        for n_colour, j in enumerate(labelled):
            k = int(np.nanargmin(run.barrier[:, j]))
            (line,) = ax.plot(
                run.t,
                run.barrier[:, j],
                lw=1.4,
                color=colours(n_colour),
                zorder=3,
                label=f"{run.barrier_names[j]}: min {lows[j]:.3g} {unit} at t = {run.t[k]:.1f} s",
            )
            ax.plot(run.t[k], run.barrier[k, j], "o", ms=4, color=line.get_color(), zorder=4)
        ax.axhline(0.0, color="k", lw=1)
        kind, _, rest = group.partition(":")
        title = barrier_kinds.group_title(group)
        if kind == "obstacle":
            ax.set_yscale("symlog", linthresh=1.0)
            lowest = min(lows.values())
            ax.set_ylim(bottom=-1.0 if lowest >= 0 else 3 * lowest)  # no empty decades below 0
            if rest in unprotected:
                title += f" — judged only: the {run.scheme} scheme does not protect the {rest}"
        ax.set_title(title, fontsize=9, loc="left")
        ax.set_ylabel(f"h [{unit}]" + (" (symlog)" if kind == "obstacle" else ""), fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, framealpha=0.85)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"{run.label}: barrier values h (≥ 0: safe; black line: h = 0)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def figure_clearances(runs: list[Run], path: Path) -> Path:
    """Each body's exact clearance over time. A run without obstacles has none (its clearances are
    +inf): the panel says so instead of drawing nothing on limits it cannot compute."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for i, body in enumerate(BODIES):
        ax = axes[i]
        finite = [r.clearance[:, i][np.isfinite(r.clearance[:, i])] for r in runs if r.clearance.size]
        finite = [c for c in finite if c.size]
        for run in runs:
            if run.clearance.size and np.isfinite(run.clearance[:, i]).any():
                ax.plot(run.t, run.clearance[:, i], lw=1.2, label=run.label)
        ax.axhline(0.0, color="k", lw=1)
        ax.set_ylabel(f"{body} clearance [m]")
        ax.grid(True, alpha=0.3)
        if not finite:
            ax.text(0.5, 0.5, "no obstacles: nothing to clear", transform=ax.transAxes, ha="center", va="center")
            ax.set_ylim(-0.5, 2.0)
            continue
        top = max(float(np.percentile(c, 60)) for c in finite)
        ax.set_ylim(bottom=min(-0.5, min(float(c.min()) for c in finite) - 0.2), top=max(top, 2.0))
    axes[0].set_title("exact clearance between body rectangles and obstacles (< 0: collision)")
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(loc="upper right", fontsize=7)
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def all_figures(runs: list[Run], directory: Path) -> list[Path]:
    """Every figure of the runs into `directory`; returns their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    out: list[Path] = []
    if len(runs) > 1:
        out.append(figure_compare_maps(runs, directory / "map_compare.png"))
    for run in runs:
        out.append(figure_map(run, directory / f"map_{run.slug}.png"))
        out.append(figure_footprint(run, directory / f"footprint_{run.slug}.png"))
        out.append(figure_inputs(run, directory / f"inputs_{run.slug}.png"))
        out.append(figure_barriers(run, directory / f"barriers_{run.slug}.png"))
    out.append(figure_clearances(runs, directory / "clearances.png"))
    return out
