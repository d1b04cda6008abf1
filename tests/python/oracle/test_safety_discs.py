"""The safety discs the map figures and the animation draw (mcbf.viz.covering): one circle of radius ρ
per barrier point at each drawn instant, centred where the model's own body_point puts that point in
the run's state (not the figures' pose arithmetic); the points the scheme does not protect (the ECBF's
trailer) faint and labelled so; one legend entry per body."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from mcbf import _core
from mcbf import scenario as scenario_module
from mcbf.simulation import simulate
from mcbf.viz import animation, plots

BODY = {"tractor": _core.Body.TRACTOR, "trailer": _core.Body.TRAILER}


@pytest.fixture(scope="module")
def runs():
    return {
        "multi-cbf": simulate("turn90", scheme="multi-cbf", model="msttr"),
        "ecbf": simulate("turn90", scheme="ecbf", model="ssttr"),
    }


def _model(run, sc):
    """The simulated vehicle as a model of the run's kind, to place the points independently (body_point
    needs only the lengths; the SSTTR's limits are its own)."""
    p = sc.plant_vehicle
    if run.model == "msttr":
        return _core.Msttr(p)
    return _core.Ssttr(_core.SsttrParams(l1=p.l1, l2=p.l2, tractor=p.tractor, trailer=p.trailer))


def _expected(run):
    """{(point name, sample): (centre, radius)}: every point at the start, and each body's points
    where its clearance is smallest, from the scenario file's [[safety.points]] and body_point."""
    sc = scenario_module.load("turn90")
    model = _model(run, sc)
    closest = {body: int(np.argmin(run.clearance[:, i])) for i, body in enumerate(("tractor", "trailer"))}
    out, counts = {}, {}
    for spec in sc.safety.points:
        body = "tractor" if spec.body == _core.Body.TRACTOR else "trailer"
        i = counts.setdefault(body, 0)
        counts[body] += 1
        for k in {0, closest[body]}:
            out[(f"{body}[{i}]", k)] = (np.asarray(model.body_point(run.x[k], BODY[body], spec.offset)), spec.clearance)
    return out


def _drawn(ax):
    out = {}
    for patch in plots.safety_disc_patches(ax):
        name, k = patch.get_gid().split(":", 1)[1].split("@")
        assert (name, int(k)) not in out, f"{patch.get_gid()} drawn twice"
        out[(name, int(k))] = patch
    return out


@pytest.mark.parametrize("scheme", ["multi-cbf", "ecbf"])
def test_the_map_draws_one_disc_per_point_per_instant_where_the_model_puts_it(runs, scheme):
    run = runs[scheme]
    fig, ax = plt.subplots()
    try:
        plots.draw_map(ax, run)
        drawn = _drawn(ax)
        expected = _expected(run)
        assert set(drawn) == set(expected)
        assert len(drawn) == 2 * 3  # turn90: 1 tractor and 2 trailer points, at the start and at their closest
        for key, (centre, radius) in expected.items():
            patch = drawn[key]
            assert np.allclose(patch.center, centre, atol=1e-6), key
            assert patch.radius == pytest.approx(radius, abs=1e-12)
            assert not patch.get_fill() and patch.get_linestyle() == "--"
            body = key[0].split("[")[0]
            assert matplotlib.colors.same_color(patch.get_edgecolor()[:3], plots.BODY_COLORS[body])
            protected = scheme == "multi-cbf" or body == "tractor"
            faint = key[1] == 0
            assert patch.get_alpha() == plots._DISC_ALPHA[protected][faint]
            if not protected:
                assert patch.get_alpha() <= 0.3
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        discs = [t for t in legend if "safety disc" in t]
        assert discs == [
            "tractor safety disc (1, ρ = 3.6 m)",
            "trailer safety discs (2, ρ = 2.62 m)" + (": not protected (ecbf)" if scheme == "ecbf" else ""),
        ]
    finally:
        plt.close(fig)


def test_the_compare_map_draws_the_discs_in_every_panel(runs, tmp_path, monkeypatch):
    panels = []
    real = plots.draw_map

    def spy(ax, run, legend=True):
        real(ax, run, legend)
        panels.append((run.scheme, len(plots.safety_disc_patches(ax))))

    monkeypatch.setattr(plots, "draw_map", spy)
    plots.figure_compare_maps([runs["multi-cbf"], runs["ecbf"]], tmp_path / "map_compare.png")
    assert panels == [("multi-cbf", 6), ("ecbf", 6)]


def test_a_run_whose_scenario_cannot_be_read_draws_no_discs(runs):
    run = runs["multi-cbf"]
    lost = type(run)(
        **{**run.__dict__, "scenario": "no-such-scenario", "meta": {**run.meta, "source": "/nonexistent.toml"}}
    )
    fig, ax = plt.subplots()
    try:
        plots.draw_map(ax, lost)
        assert plots.safety_disc_patches(ax) == []
    finally:
        plt.close(fig)


def test_the_animation_moves_each_disc_with_its_point(runs, tmp_path, monkeypatch):
    """Every frame draws each point's disc (an animated Circle) centred where body_point puts it."""
    run = runs["ecbf"]
    sc = scenario_module.load("turn90")
    model = _model(run, sc)
    offsets = {}
    counts = {}
    for spec in sc.safety.points:
        body = "tractor" if spec.body == _core.Body.TRACTOR else "trailer"
        offsets[f"{body}[{counts.setdefault(body, 0)}]"] = (BODY[body], spec.offset, spec.clearance)
        counts[body] += 1
    seen = []
    real = plt.Axes.draw_artist

    def draw_artist(self, artist):
        gid = artist.get_gid() or ""
        if gid.startswith(plots.SAFETY_DISC_GID + ":"):
            seen.append((gid.split(":", 1)[1], tuple(artist.center), artist.radius))
        return real(self, artist)

    monkeypatch.setattr(plt.Axes, "draw_artist", draw_artist)
    frames = animation._frames(run, fps=1, speedup=10.0)
    paths = animation.animate(run, tmp_path, fps=1, speedup=10.0, mp4=False)
    assert paths[0].suffix == ".gif" and paths[0].stat().st_size > 0
    assert len(seen) == len(frames) * len(offsets)
    for n, k in enumerate(frames):
        for name, centre, radius in seen[n * len(offsets) : (n + 1) * len(offsets)]:
            body, offset, rho = offsets[name]
            assert np.allclose(centre, model.body_point(run.x[k], body, offset), atol=1e-6), (name, k)
            assert radius == pytest.approx(rho)
