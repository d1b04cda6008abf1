"""The figures, the animation and the report of a run among boxes, walls and a disc draw and describe
each obstacle as its true shape (mcbf.viz.outline), moving and turning with it."""

from __future__ import annotations

import json
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from mcbf import _core, narrative
from mcbf import scenario as scenario_module
from mcbf.run import Run
from mcbf.simulation import simulate
from mcbf.viz import animation, outline, plots

COURSE = """
name = "{name}"
model = "msttr"

[reference]
start = [0.0, 0.0, 0.0]
speed = 3.0
initial_speed = 3.0
segments = [{{ line = 30.0 }}]

[safety]
covering = "footprint"

[simulation]
duration = {duration}
"""

# A box that drives along and turns beside the path, a wall across its far side, a disc.
SHAPES = """
[[obstacles]]
shape = "box"
x = 12.0
y = 7.0
heading = 0.3
length = 6.0
width = 2.5
vx = 0.8
yaw_rate = 0.25

[[obstacles]]
shape = "segment"
x0 = 4.0
y0 = -6.0
x1 = 26.0
y1 = -8.5
thickness = 0.4

[[obstacles]]
x = 24.0
y = 6.0
radius = 1.0
"""

# A box on the path itself (a run without a filter drives into it).
BLOCKED = """
[[obstacles]]
shape = "box"
x = 12.0
y = 0.5
heading = 0.2
length = 3.0
width = 2.0
"""


def _scenario(tmp_path, name: str, obstacles: str, duration: float) -> _core.Scenario:
    path = tmp_path / f"{name}.toml"
    path.write_text(COURSE.format(name=name, duration=duration) + obstacles)
    return scenario_module.load(path)


@pytest.fixture(scope="module")
def shapes(tmp_path_factory):
    sc = _scenario(tmp_path_factory.mktemp("shapes"), "shapes", SHAPES, 6.0)
    return sc, simulate(sc)


def test_the_run_knows_each_obstacle_s_kind_core_and_heading(shapes):
    sc, run = shapes
    assert [s.kind for s in run.obstacle_shapes()] == ["box", "segment", "disc"]
    box = sc.obstacles[0]
    np.testing.assert_allclose(run.obstacle_shapes()[0].core, box.vertices)
    np.testing.assert_allclose(run.obstacle_headings()[:, 0], 0.3 + 0.25 * run.t, atol=1e-9)
    assert np.all(run.obstacle_headings()[:, 1:] == 0.0)


def test_a_map_draws_each_shape_as_its_outline(shapes):
    sc, run = shapes
    fig, ax = plt.subplots()
    try:
        plots.draw_map(ax, run)
        patches = {p.get_gid(): p for p in plots.obstacle_patches(ax)}
        assert sorted(patches) == [f"obstacle:{j}@0" for j in range(3)]
        for j in range(len(sc.obstacles)):
            xy = patches[f"obstacle:{j}@0"].get_xy()
            want = outline.of_run(run, j, 0)
            np.testing.assert_allclose(xy[: len(want)], want, atol=1e-12)
        # the box is its own four corners, the wall a stadium about its two ends
        np.testing.assert_allclose(patches["obstacle:0@0"].get_xy()[:4], sc.obstacles[0].world_vertices(), atol=1e-12)
        wall = patches["obstacle:1@0"].get_xy()
        d = [sc.obstacles[1].distance(p) for p in wall]
        assert max(np.abs(d)) < 1e-9
        # the map reaches the whole wall, not a disc about its middle
        lo, hi = plots.map_limits([run])
        assert np.all(lo <= wall.min(axis=0)) and np.all(hi >= wall.max(axis=0))
        plots.label_obstacles(ax, run)
    finally:
        plt.close(fig)


def test_the_footprint_mask_marks_the_cells_inside_a_box(tmp_path, monkeypatch):
    sc = _scenario(tmp_path, "blocked", BLOCKED, 6.0)
    run = simulate(sc, scheme="none")
    box = sc.obstacles[0]
    cell = 0.1
    xs, ys = np.arange(5.0, 20.0, cell), np.arange(-4.0, 4.0, cell)
    gx, gy = np.meshgrid(xs, ys)
    mask = plots.obstacle_mask(run, gx, gy, cell)
    signed = np.vectorize(lambda x, y: box.distance([x, y]))(gx, gy)
    assert mask[signed < 0].all() and not mask[signed > 1e-9].any()
    assert mask.sum() * cell**2 == pytest.approx(3.0 * 2.0, rel=0.05)

    figures = []
    monkeypatch.setattr(plots, "_save_map", lambda fig, path: figures.append(fig))
    plots.figure_footprint(run, tmp_path / "footprint.png")
    (fig,) = figures
    try:
        said = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        swept = [float(m.group(1)) for t in said if (m := re.search(r"swept into an obstacle: ([\d.]+) m²", t))]
        assert swept and min(swept) > 0.5  # both bodies drove through the box
    finally:
        plt.close(fig)


def test_a_wall_without_thickness_still_marks_the_cells_it_crosses(shapes):
    _, run = shapes
    line = _core.Obstacle.segment(0.0, 0.0, 10.0, 3.0, 0.0)
    thin = Run(
        **{**run.__dict__, "obstacles": np.zeros((len(run.t), 1, 3)), "obstacle_heading": np.zeros((len(run.t), 1))}
    )
    thin.obstacles[:, 0, :2] = line.x, line.y
    thin.obstacle_kinds, thin.obstacle_cores = ["segment"], [line.vertices.tolist()]
    gx, gy = np.meshgrid(np.arange(0.0, 10.0, 0.1), np.arange(-1.0, 4.0, 0.1))
    mask = plots.obstacle_mask(thin, gx, gy, 0.1)
    assert mask.any() and np.all(np.abs(np.vectorize(lambda x, y: line.distance([x, y]))(gx, gy)[mask]) <= 0.05 + 1e-9)


def test_the_animation_moves_and_turns_a_box(shapes, tmp_path, monkeypatch):
    sc, run = shapes
    drawn: list[np.ndarray] = []
    real = plt.Axes.draw_artist

    def draw_artist(self, artist):
        if artist.get_gid() == "obstacle:0@0":
            drawn.append(np.array(artist.get_xy()))
        return real(self, artist)

    monkeypatch.setattr(plt.Axes, "draw_artist", draw_artist)
    frames = animation._frames(run, fps=2, speedup=4.0)
    paths = animation.animate(run, tmp_path, fps=2, speedup=4.0, mp4=False)
    assert paths[0].stat().st_size > 0
    assert len(drawn) == len(frames)
    # the last frame's box: the scenario's, advanced to the run's last sample (moved and turned)
    last = sc.obstacles[0].advanced(float(run.t[frames[-1]]))
    np.testing.assert_allclose(drawn[-1][:4], last.world_vertices(), atol=1e-9)
    assert not np.allclose(drawn[-1][:4], drawn[0][:4])


def test_the_report_names_the_shapes(shapes):
    _, run = shapes
    assert narrative.obstacles_line(run) == "3 obstacles: 1 disc, 1 box, 1 wall (1 of them moving)."
    text = " ".join(narrative.facts(run))
    for j in re.findall(r"came closest to obstacle\[(\d)\]", text):
        kind = run.obstacle_shapes()[int(j)].kind
        if kind != "disc":
            assert f"obstacle[{j}] ({'wall' if kind == 'segment' else kind} " in text


def test_a_run_saved_before_shapes_loads_as_discs(shapes, tmp_path):
    _, run = shapes
    npz = run.save(tmp_path)
    again = Run.load(npz)
    assert [s.kind for s in again.obstacle_shapes()] == ["box", "segment", "disc"]
    np.testing.assert_array_equal(again.obstacle_headings(), run.obstacle_headings())

    with np.load(npz) as data:
        arrays = {k: data[k] for k in data.files if k != "obstacle_heading"}
    np.savez(npz, **arrays)
    header = json.loads(npz.with_suffix(".json").read_text())
    del header["obstacle_kinds"], header["obstacle_cores"]
    npz.with_suffix(".json").write_text(json.dumps(header))
    old = Run.load(npz)
    assert [s.kind for s in old.obstacle_shapes()] == ["disc"] * 3
    assert np.all(old.obstacle_headings() == 0.0)
    fig, ax = plt.subplots()
    try:
        plots.draw_map(ax, old)
        assert len(plots.obstacle_patches(ax)) == 3
    finally:
        plt.close(fig)
