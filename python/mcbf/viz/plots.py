"""Figures of a run: the map, the swept footprint, inputs, barrier values and clearances (PNG)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from mcbf.run import BODIES, Run  # noqa: E402

REFERENCE_COLOR = "0.25"  # dark grey, as in the paper's figures
BODY_COLORS = {"tractor": "tab:blue", "trailer": "tab:orange"}
OBSTACLE_COLOR = "tab:red"
DPI = 130

_UNITS = {"jerk": "m/s³", "omega1": "rad/s", "omega2": "rad/s", "accel": "m/s²", "delta1": "rad"}
_LABELS = {"jerk": "jerk J", "omega1": "tractor steering rate ω₁", "omega2": "trailer steering rate ω₂",
           "accel": "acceleration a", "delta1": "tractor steering angle δ₁"}


def rectangle(pose: np.ndarray, footprint: tuple[float, float, float]) -> np.ndarray:
    """Corners (4, 2) of a body's rectangle at pose (x, y, heading)."""
    ahead, behind, width = footprint
    c, s = np.cos(pose[2]), np.sin(pose[2])
    local = np.array([[ahead, width / 2], [-behind, width / 2], [-behind, -width / 2], [ahead, -width / 2]])
    return pose[:2] + local @ np.array([[c, s], [-s, c]])


def _poses(run: Run, body: str) -> np.ndarray:
    return run.tractor_pose if body == "tractor" else run.trailer_pose


def _draw_obstacles(ax, run: Run, k: int = 0, label: bool = True) -> None:
    for j, (ox, oy, r) in enumerate(run.obstacles[k]):
        ax.add_patch(Circle((ox, oy), r, color=OBSTACLE_COLOR, alpha=0.6, lw=0,
                            label="obstacle" if (label and j == 0) else None))
        if run.obstacles.shape[0] > 1 and np.any(run.obstacles[-1, j, :2] != run.obstacles[0, j, :2]):
            ax.plot(run.obstacles[:, j, 0], run.obstacles[:, j, 1], ":", color=OBSTACLE_COLOR, lw=1)


def _draw_vehicle(ax, run: Run, k: int, alpha: float = 1.0, fill: bool = False, label: bool = False) -> None:
    for body in BODIES:
        corners = rectangle(_poses(run, body)[k], run.footprints[body])
        ax.add_patch(Polygon(corners, closed=True, fill=fill, alpha=alpha, lw=1.2, ec=BODY_COLORS[body],
                             fc=BODY_COLORS[body], label=f"{body} at closest approach" if label else None))
    hitch = run.tractor_pose[k, :2]
    ax.plot([run.trailer_pose[k, 0], hitch[0]], [run.trailer_pose[k, 1], hitch[1]], "-", color="0.4", lw=1,
            alpha=alpha)


def _pass_indices(run: Run) -> list[int]:
    """For each obstacle, the sample at which the vehicle came closest to it."""
    if run.clearance_per_obstacle.size == 0:
        return []
    per_obstacle = run.clearance_per_obstacle.min(axis=1)  # (K, no)
    return sorted({int(np.argmin(per_obstacle[:, j])) for j in range(per_obstacle.shape[1])})


def _finish_map(ax, title: str) -> None:
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)


def draw_map(ax, run: Run, legend: bool = True) -> None:
    ax.plot(run.reference_path[:, 0], run.reference_path[:, 1], "-", color=REFERENCE_COLOR, lw=2.5, alpha=0.7,
            label="reference")
    for body in BODIES:
        p = _poses(run, body)
        ax.plot(p[:, 0], p[:, 1], "-", color=BODY_COLORS[body], lw=1.4, label=f"{body} path")
    _draw_obstacles(ax, run)
    for n, k in enumerate(_pass_indices(run)):
        _draw_vehicle(ax, run, k, label=(n == 0))
    collided = np.flatnonzero(np.any(run.clearance < 0, axis=1)) if run.clearance.size else []
    if len(collided):
        k = int(collided[0])
        body = BODIES[int(np.argmin(run.clearance[k]))]
        p = _poses(run, body)[k]
        ax.plot(p[0], p[1], "kx", ms=10, mew=2, label=f"first collision ({body}, t = {run.t[k]:.1f} s)")
    _finish_map(ax, f"{run.label}: paths")
    if legend:
        ax.legend(loc="best", fontsize=7)


def figure_map(run: Run, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(7, 6.5))
    draw_map(ax, run)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def figure_compare_maps(runs: list[Run], path: Path) -> Path:
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 5.4), squeeze=False)
    for ax, run in zip(axes[0], runs):
        draw_map(ax, run, legend=(ax is axes[0][0]))
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def figure_footprint(run: Run, path: Path, every_s: float = 0.1) -> Path:
    """The area swept by both bodies: their rectangles drawn every `every_s` seconds."""
    fig, ax = plt.subplots(figsize=(7, 6.5))
    dt = float(run.t[1] - run.t[0]) if len(run.t) > 1 else every_s
    stride = max(1, int(round(every_s / dt)))
    for k in range(0, len(run.t), stride):
        for body in BODIES:
            corners = rectangle(_poses(run, body)[k], run.footprints[body])
            ax.add_patch(Polygon(corners, closed=True, fc=BODY_COLORS[body], ec="none", alpha=0.08))
    ax.plot(run.reference_path[:, 0], run.reference_path[:, 1], "--", color=REFERENCE_COLOR, lw=1.2,
            label="reference")
    _draw_obstacles(ax, run)
    for body in BODIES:
        ax.plot([], [], "s", color=BODY_COLORS[body], alpha=0.4, label=f"{body} swept area")
    _finish_map(ax, f"{run.label}: footprint (area swept by tractor and trailer)")
    ax.autoscale_view()
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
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


def figure_barriers(run: Run, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    if run.barrier.size:
        for j, name in enumerate(run.barrier_names):
            if np.isfinite(run.barrier[:, j]).any():
                ax.plot(run.t, run.barrier[:, j], lw=1, label=name)
        ax.set_yscale("symlog", linthresh=1.0)
    ax.axhline(0.0, color="k", lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("barrier value h (symlog)")
    ax.set_title(f"{run.label}: barrier values (obstacle barriers in m², state limits in rad)")
    ax.grid(True, alpha=0.3)
    if 0 < len(run.barrier_names) <= 24:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6)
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
    axes[0].set_title("exact clearance between body rectangles and obstacle discs (< 0: collision)")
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
