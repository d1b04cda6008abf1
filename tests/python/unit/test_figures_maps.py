"""The map figures on synthetic runs: obstacle labels that never overlap however crowded the obstacles
(the closest ones named first), compare panels on one set of limits and one scale, and a footprint
figure cropped to its map (no empty bands)."""

from __future__ import annotations

import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.text import Text
from PIL import Image

from mcbf.run import Run
from mcbf.viz import labels, plots

DT = 0.1
STATES = ["x1", "y1", "v", "theta", "psi"]
FOOTPRINTS = {"tractor": (4.0, 1.0, 2.0), "trailer": (0.5, 8.0, 2.0)}


def _run(obstacles: np.ndarray, length: float = 60.0, y: float = 0.0) -> Run:
    """A vehicle driving along y = `y` from x = 0 to `length` at 2 m/s past static `obstacles` (n, 3);
    clearances from the tractor's and the trailer's axle points (close enough for a figure)."""
    t = np.arange(0.0, length / 2.0 + DT / 2, DT)
    k = len(t)
    tractor = np.column_stack([2.0 * t, np.full(k, y), np.zeros(k)])
    trailer = tractor - [6.0, 0.0, 0.0]
    per = np.stack(
        [
            np.hypot(p[:, None, 0] - obstacles[None, :, 0], p[:, None, 1] - obstacles[None, :, 1])
            - obstacles[None, :, 2]
            - 1.0
            for p in (tractor, trailer)
        ],
        axis=1,
    )  # (k, 2, n)
    x = np.zeros((k, len(STATES)))
    x[:, STATES.index("v")] = 2.0
    m = len(t[::2])
    return Run(
        scenario="synthetic",
        scheme="multi-cbf",
        model="ssttr",
        state_names=STATES,
        input_names=["a", "delta"],
        barrier_names=[],
        status_names=["ok", "blocked"],
        footprints=FOOTPRINTS,
        t=t,
        x=x,
        x_ref=x.copy(),
        tractor_pose=tractor,
        trailer_pose=trailer,
        ref_tractor_pose=tractor,
        ref_trailer_pose=trailer,
        u_nom=np.zeros((k, 2)),
        u_safe=np.zeros((k, 2)),
        barrier=np.zeros((k, 0)),
        clearance=per.min(axis=2),
        clearance_per_obstacle=per,
        obstacles=np.repeat(obstacles[None], k, axis=0),
        control_t=t[::2],
        status=np.zeros(m, int),
        relaxed=np.zeros(m, bool),
        step_time_us=np.zeros(m),
        filter_time_us=np.zeros(m),
        mpc_time_us=np.zeros(m),
        qp_iterations=np.zeros((m, 2)),
        state_max=np.full(len(STATES), np.inf),
        input_max=np.full(2, np.inf),
        reference_path=np.column_stack([np.linspace(0, length, 61), np.full(61, y)]),
    )


def _crowd() -> np.ndarray:
    """Twenty discs of 0.5 m, 1.3 m apart in a 5 x 4 block beside the path: far too close for a label each."""
    xs, ys = np.meshgrid(28.0 + 1.3 * np.arange(5), 3.0 + 1.3 * np.arange(4))
    return np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.5)])


def _boxes(ax):
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    out = []
    for t in labels.labels_on(ax):
        t.update_positions(renderer)
        out.append((t.get_text(), Text.get_window_extent(t, renderer)))  # the text alone, not its leader line
    return out


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_labels_of_a_crowded_map_never_overlap_and_the_closest_obstacle_is_named():
    run = _run(_crowd())
    fig, ax = plt.subplots(figsize=(7, 4))
    try:
        plots.draw_map(ax, run)
        fig.tight_layout()
        plots.label_obstacles(ax, run)
        boxes = _boxes(ax)
        assert boxes, "no obstacle labelled at all"
        for (ta, a), (tb, b) in itertools.combinations(boxes, 2):
            assert not _overlap(a, b), f"{ta!r} overlaps {tb!r}"
        frame = ax.get_window_extent()
        assert all(frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1 for _, b in boxes)
        closest = int(np.argmin(run.clearance_per_obstacle.min(axis=(0, 1))))
        assert any(text.startswith(f"obstacle[{closest}]: ") for text, _ in boxes)
        assert len(boxes) < len(_crowd())  # the crowd cannot all be labelled: some are left out, not piled
    finally:
        plt.close(fig)


def test_labels_are_placed_again_for_the_final_layout_not_added():
    # Four discs well apart beside the path: room for a label each, so the named ones are all there.
    run = _run(np.array([[10.0, 4.0, 1.0], [25.0, -4.0, 1.0], [40.0, 4.0, 1.0], [55.0, -4.0, 1.0]]))
    fig, ax = plt.subplots()
    try:
        plots.draw_map(ax, run)
        first = [t.get_text() for t in labels.labels_on(ax)]
        plots.label_obstacles(ax, run)
        assert [t.get_text() for t in labels.labels_on(ax)] == first
        assert len(first) >= plots.NAMED_OBSTACLES
    finally:
        plt.close(fig)


def test_compare_panels_share_their_limits_and_scale(tmp_path, monkeypatch):
    short = _run(np.array([[20.0, 4.0, 1.0]]), length=40.0)
    long = _run(np.array([[50.0, -6.0, 1.5]]), length=80.0, y=-2.0)
    saved = []
    real = plots._save_map

    def keep(fig, path):
        saved.append([(ax.get_xlim(), ax.get_ylim(), ax.get_aspect(), ax.get_position().bounds) for ax in fig.axes])
        real(fig, path)

    monkeypatch.setattr(plots, "_save_map", keep)
    plots.figure_compare_maps([short, long], tmp_path / "map_compare.png")
    (panels,) = saved
    assert len(panels) == 2
    (xa, ya, aspect_a, box_a), (xb, yb, aspect_b, box_b) = panels
    assert xa == pytest.approx(xb) and ya == pytest.approx(yb)
    assert aspect_a == aspect_b == 1.0
    assert box_a[2:] == pytest.approx(box_b[2:])  # the same size on the page: the same scale
    lo, hi = plots.map_limits([short, long])
    assert xa[0] <= 0.0 and xa[1] >= 80.0 and ya[0] <= -7.5 and ya[1] >= 5.0
    assert [*xa, *ya] == pytest.approx([lo[0], hi[0], lo[1], hi[1]])


def _white_bands(path) -> tuple[float, float]:
    """The largest fractions of the image's height and width that are rows / columns of pure white."""
    img = np.asarray(Image.open(path).convert("L"))
    white_rows, white_cols = np.all(img >= 250, axis=1), np.all(img >= 250, axis=0)

    def longest(mask) -> int:
        best = run = 0
        for w in mask:
            run = run + 1 if w else 0
            best = max(best, run)
        return best

    return longest(white_rows) / img.shape[0], longest(white_cols) / img.shape[1]


@pytest.mark.parametrize("length", [150.0, 20.0])
def test_the_footprint_figure_is_cropped_to_its_map(tmp_path, length):
    """A long course and a short one: neither leaves an empty band across the figure."""
    run = _run(np.array([[length / 2, 4.0, 1.0]]), length=length)
    path = plots.figure_footprint(run, tmp_path / "footprint.png", cell_m=0.25)
    rows, cols = _white_bands(path)
    assert rows < 0.06 and cols < 0.06, (rows, cols)
    width, height = Image.open(path).size
    assert 0.4 <= height / width <= 1.6, (width, height)
