"""An animation of a run: GIF always (Pillow), MP4 as well when ffmpeg is on the PATH."""

from __future__ import annotations

import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation as mpl_animation  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from mcbf.viz.plots import BODY_COLORS, OBSTACLE_COLOR, REFERENCE_COLOR, rectangle  # noqa: E402
from mcbf.run import BODIES, Run  # noqa: E402


def animate(run: Run, directory: Path, fps: int = 10, speedup: float = 2.0, mp4: bool | None = None) -> list[Path]:
    """Writes anim_<slug>.gif (and .mp4 when ffmpeg exists and mp4 is not False); returns the paths.

    One frame every speedup/fps seconds of simulated time: real time × speedup."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    dt = float(run.t[1] - run.t[0]) if len(run.t) > 1 else 0.1
    stride = max(1, int(round(speedup / fps / dt)))
    frames = list(range(0, len(run.t), stride))
    if frames[-1] != len(run.t) - 1:
        frames.append(len(run.t) - 1)

    fig, ax = plt.subplots(figsize=(6, 5.5))
    ax.plot(run.reference_path[:, 0], run.reference_path[:, 1], "-", color=REFERENCE_COLOR, lw=2, alpha=0.6,
            label="reference")
    everything = np.vstack([run.reference_path, run.tractor_pose[:, :2], run.trailer_pose[:, :2],
                            run.obstacles[:, :, :2].reshape(-1, 2)]) if run.obstacles.size else \
        np.vstack([run.reference_path, run.tractor_pose[:, :2], run.trailer_pose[:, :2]])
    lo, hi = everything.min(axis=0) - 6.0, everything.max(axis=0) + 6.0
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    trails = {b: ax.plot([], [], "-", color=BODY_COLORS[b], lw=1.2, label=f"{b} path")[0] for b in BODIES}
    bodies = {b: ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc=BODY_COLORS[b], ec="k", alpha=0.8))
              for b in BODIES}
    hitch, = ax.plot([], [], "-", color="0.3", lw=1.5)
    discs = [ax.add_patch(Circle((0, 0), r, color=OBSTACLE_COLOR, alpha=0.6)) for r in run.obstacles[0, :, 2]]
    title = ax.set_title("")
    ax.legend(loc="upper left", fontsize=7)

    def draw(k: int):
        poses = {"tractor": run.tractor_pose, "trailer": run.trailer_pose}
        for b in BODIES:
            trails[b].set_data(poses[b][: k + 1, 0], poses[b][: k + 1, 1])
            bodies[b].set_xy(rectangle(poses[b][k], run.footprints[b]))
            colliding = run.clearance.size and run.clearance[k, BODIES.index(b)] < 0
            bodies[b].set_edgecolor("red" if colliding else "k")
            bodies[b].set_linewidth(2.5 if colliding else 1.0)
        hitch.set_data([run.trailer_pose[k, 0], run.tractor_pose[k, 0]], [run.trailer_pose[k, 1], run.tractor_pose[k, 1]])
        for j, disc in enumerate(discs):
            disc.center = tuple(run.obstacles[k, j, :2])
        clear = run.clearance[k].min() if run.clearance.size else float("inf")
        title.set_text(f"{run.label}   t = {run.t[k]:5.1f} s   v = {run.x[k, 2]:4.1f} m/s   "
                       f"clearance = {clear:5.2f} m")
        return [*trails.values(), *bodies.values(), hitch, *discs, title]

    anim = mpl_animation.FuncAnimation(fig, draw, frames=frames, blit=False)
    paths = []
    gif = directory / f"anim_{run.slug}.gif"
    anim.save(gif, writer=mpl_animation.PillowWriter(fps=fps), dpi=80)
    paths.append(gif)
    if (mp4 is None or mp4) and shutil.which("ffmpeg"):
        path = directory / f"anim_{run.slug}.mp4"
        anim.save(path, writer=mpl_animation.FFMpegWriter(fps=fps, bitrate=1800), dpi=110)
        paths.append(path)
    plt.close(fig)
    return paths
