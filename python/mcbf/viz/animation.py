"""An animation of a run: GIF always (Pillow), MP4 as well when ffmpeg is on the PATH.

Every frame is rendered once, at WIDTH_PX wide, and both files are written from the same pixels. The
parts that do not move (axes, grid, reference, static obstacles, legend) are drawn once; each frame
restores that background and draws only the moving artists on it (matplotlib's blitting), so a frame
costs the vehicle, its safety discs (mcbf.viz.covering), its trails and the title. Animator renders
runs in worker processes while the caller goes on.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path
from typing import cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon
from PIL import Image

from mcbf.run import BODIES, Run
from mcbf.viz import covering, outline, plots
from mcbf.viz.plots import BODY_COLORS, REFERENCE_COLOR, SAFETY_DISC_GID, rectangle

#: Width of the frames [px]; the height follows the figure's aspect (both even, as H.264 wants).
WIDTH_PX = 960
_DPI = 100
#: The frame's map has a height over width within these (plots.MAP_ASPECT, a little taller for the legend inside).
_ASPECT = (0.6, 1.1)


def _frames(run: Run, fps: int, speedup: float) -> list[int]:
    dt = float(run.t[1] - run.t[0]) if len(run.t) > 1 else 0.1
    stride = max(1, round(speedup / fps / dt))
    frames = list(range(0, len(run.t), stride))
    if frames[-1] != len(run.t) - 1:
        frames.append(len(run.t) - 1)
    return frames


def animate(run: Run, directory: Path, fps: int = 10, speedup: float = 2.0, mp4: bool | None = None) -> list[Path]:
    """Writes anim_<slug>.gif (and .mp4 when ffmpeg exists and mp4 is not False); returns the paths.

    One frame every speedup/fps seconds of simulated time: real time × speedup."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    frames = _frames(run, fps, speedup)
    everything = np.vstack(
        [run.reference_path, run.tractor_pose[:, :2], run.trailer_pose[:, :2], *outline.extents(run)]
    )
    lo, hi = plots.fit_aspect(everything.min(axis=0) - 6.0, everything.max(axis=0) + 6.0, _ASPECT)
    width_in = WIDTH_PX / _DPI
    # as high as the map's aspect wants (no empty bands), plus the title and the axis labels
    fig, ax = plt.subplots(figsize=(width_in, 0.9 * width_in * (hi[1] - lo[1]) / (hi[0] - lo[0]) + 0.9), dpi=_DPI)
    ax.plot(
        run.reference_path[:, 0],
        run.reference_path[:, 1],
        "-",
        color=REFERENCE_COLOR,
        lw=2,
        alpha=0.6,
        label="reference",
    )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    count = run.obstacles.shape[1] if run.obstacles.size else 0
    moving_obstacles = any(outline.moves(run, j) for j in range(count))
    # every obstacle's outline (mcbf.viz.outline), moved and turned at each frame when any moves
    obstacle_shapes = [
        plots.obstacle_patch(run, j, 0, label=plots.OBSTACLE_LEGEND if j == 0 else None, animated=moving_obstacles)
        for j in range(count)
    ]
    for patch in obstacle_shapes:
        ax.add_patch(patch)
    trails = {
        b: ax.plot([], [], "-", color=BODY_COLORS[b], lw=1.2, label=f"{b} path", animated=True)[0] for b in BODIES
    }
    bodies = {
        b: ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc=BODY_COLORS[b], ec="k", alpha=0.6, animated=True))
        for b in BODIES
    }
    (hitch,) = ax.plot([], [], "-", color="0.3", lw=1.5, animated=True)
    # Each barrier point's safety disc (radius ρ about it), moving with its body; faint where the
    # scheme does not protect it.
    discs = covering.discs_of(run)
    rings = [
        (
            d,
            ax.add_patch(
                Circle(
                    (0.0, 0.0),
                    d.clearance,
                    fill=False,
                    ec=BODY_COLORS[d.body],
                    ls="--",
                    lw=1.0,
                    alpha=0.9 if d.protected else 0.3,
                    animated=True,
                    gid=f"{SAFETY_DISC_GID}:{d.name}",
                )
            ),
        )
        for d in discs
    ]
    title = ax.text(0.5, 1.01, "", transform=ax.transAxes, ha="center", va="bottom", fontsize=11, animated=True)
    handles, _ = ax.get_legend_handles_labels()
    for b in BODIES:
        mine = [d for d in discs if d.body == b]
        if mine:
            handles.append(
                Circle(
                    (0, 0),
                    1,
                    fill=False,
                    ec=BODY_COLORS[b],
                    ls="--",
                    lw=1.0,
                    alpha=0.9 if any(d.protected for d in mine) else 0.3,
                    label=covering.disc_label(b, mine, run.scheme),
                )
            )
    handles.append(
        Polygon(np.zeros((4, 2)), fc="none", ec="red", lw=2.5, label="red edge: the body overlaps an obstacle")
    )
    ax.legend(handles=[*handles, Line2D([], [], color="0.3", lw=1.5, label="hitch")], loc="upper left", fontsize=8)
    fig.tight_layout()
    # room for the title, an animated artist that tight_layout leaves out
    fig.subplots_adjust(top=1.0 - 0.45 / fig.get_figheight())
    if not moving_obstacles:  # labels where the obstacles stay; a moving one's would be left behind
        plots.label_obstacles(ax, run, fontsize=8)
    canvas = cast(FigureCanvasAgg, fig.canvas)  # matplotlib.use("Agg") above
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    animated = [*trails.values(), *bodies.values(), *(ring for _, ring in rings), hitch, title] + (
        obstacle_shapes if moving_obstacles else []
    )
    poses = {"tractor": run.tractor_pose, "trailer": run.trailer_pose}

    def render(k: int) -> np.ndarray:
        for b in BODIES:
            trails[b].set_data(poses[b][: k + 1, 0], poses[b][: k + 1, 1])
            bodies[b].set_xy(rectangle(poses[b][k], run.footprints[b]))  # type: ignore[attr-defined]  # a Polygon
            colliding = bool(run.clearance.size and run.clearance[k, BODIES.index(b)] < 0)
            bodies[b].set_edgecolor("red" if colliding else "k")
            bodies[b].set_linewidth(2.5 if colliding else 1.0)
        hitch.set_data(
            [run.trailer_pose[k, 0], run.tractor_pose[k, 0]], [run.trailer_pose[k, 1], run.tractor_pose[k, 1]]
        )
        for j, shape in enumerate(obstacle_shapes):
            shape.set_xy(outline.of_run(run, j, k))
        for d, ring in rings:
            ring.center = covering.point_position(poses[d.body][k], d.offset)  # type: ignore[attr-defined]  # a Circle
        clear = run.clearance[k].min() if run.clearance.size else float("inf")
        title.set_text(f"{run.label}   t = {run.t[k]:5.1f} s   v = {run.x[k, 2]:4.1f} m/s   clearance = {clear:5.2f} m")
        canvas.restore_region(background)
        for artist in animated:
            ax.draw_artist(artist)
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    width, height = canvas.get_width_height()
    width, height = width - width % 2, height - height % 2
    paths = []
    gif_frames = []
    mp4_path = directory / f"anim_{run.slug}.mp4"
    encoder = None
    if (mp4 is None or mp4) and shutil.which("ffmpeg"):
        encoder = subprocess.Popen(
            [
                "ffmpeg",
                "-y",
                "-loglevel",
                "error",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgb24",
                "-s",
                f"{width}x{height}",
                "-r",
                str(fps),
                "-i",
                "-",
                "-c:v",
                "libx264",
                "-preset",
                "veryfast",
                "-pix_fmt",
                "yuv420p",
                str(mp4_path),
            ],
            stdin=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
    try:
        for k in frames:
            pixels = render(k)[:height, :width]
            if encoder is not None:
                assert encoder.stdin is not None  # stdin=PIPE
                encoder.stdin.write(pixels.tobytes())
            gif_frames.append(Image.fromarray(pixels).quantize(colors=64, method=Image.Quantize.FASTOCTREE))
    finally:
        plt.close(fig)
        if encoder is not None:
            assert encoder.stdin is not None and encoder.stderr is not None  # both PIPE
            encoder.stdin.close()
            if encoder.wait() != 0:
                raise RuntimeError(
                    f"ffmpeg could not write {mp4_path}: {encoder.stderr.read().decode(errors='replace')}"
                )
    gif = directory / f"anim_{run.slug}.gif"
    gif_frames[0].save(
        gif, save_all=True, append_images=gif_frames[1:], duration=round(1000 / fps), loop=0, optimize=False
    )
    paths.append(gif)
    if encoder is not None:
        paths.append(mp4_path)
    return paths


class Animator:
    """Animations rendered in up to `jobs` worker processes (default: one per core): submit() a run as
    soon as it exists and return at once, so that the caller can simulate the next run or draw the
    figures meanwhile; wait() returns every path, in the order the runs were submitted."""

    def __init__(self, directory: Path, jobs: int | None = None, **kwargs):
        self.directory, self.kwargs = Path(directory), kwargs
        self.pool = ProcessPoolExecutor(max_workers=max(1, jobs or os.cpu_count() or 1))
        self.futures: list[Future[list[Path]]] = []

    def submit(self, run: Run) -> None:
        self.futures.append(self.pool.submit(animate, run, self.directory, **self.kwargs))

    def wait(self) -> list[Path]:
        try:
            return [p for f in self.futures for p in f.result()]
        finally:
            self.pool.shutdown()
