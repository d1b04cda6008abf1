"""A campaign's histograms (mcbf.viz.histograms through campaign.report.write_histograms): one panel
per scheme for each quantity, each drawing one scheme only, the panels of a quantity on the same bins
and count axis, and a figure of a sane aspect and size however many quantities and schemes."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_hex
from PIL import Image

from mcbf.campaign.execution import FIELDS
from mcbf.campaign.report import write_histograms
from mcbf.viz import histograms

N = 20


def _results(labels: list[str]) -> SimpleNamespace:
    """Random per-variation rows for each scheme; a quarter of them did not finish (no time to finish)."""
    rng = np.random.default_rng(3)
    values = {}
    for i, lb in enumerate(labels):
        v = rng.uniform(0.1, 3.0, size=(N, len(FIELDS))) + i
        v[: N // 4, FIELDS.index("time_to_finish_s")] = np.nan
        values[lb] = v
    return SimpleNamespace(values=values)


def _quantities(labels: list[str], count: int) -> list[histograms.Quantity]:
    rng = np.random.default_rng(1)
    return [
        histograms.Quantity(f"q{q}", {lb: rng.normal(q + i, 1.0, N) for i, lb in enumerate(labels)})
        for q in range(count)
    ]


@pytest.mark.parametrize("schemes", [1, 2, 3])
@pytest.mark.parametrize("count", [2, 3, 5])
def test_one_panel_per_scheme_and_quantity_each_with_one_scheme(schemes, count):
    labels = [f"model/scheme{i}" for i in range(schemes)]
    fig = histograms.draw(_quantities(labels, count), "title", "x")
    try:
        assert len(fig.axes) == schemes * count
        for ax in fig.axes:
            colours = {to_hex(p.get_facecolor()) for p in ax.patches}
            assert len(colours) == 1, ax.get_title()  # one scheme's bars, nothing drawn over them
            assert sum(lb in ax.get_title() for lb in labels) == 1
        by_quantity = {}
        for ax in fig.axes:
            by_quantity.setdefault(ax.get_title().split("\n")[0], []).append(ax)
        assert len(by_quantity) == count
        for panels in by_quantity.values():
            assert len(panels) == schemes
            assert len({ax.get_xlim() for ax in panels}) == 1 and len({ax.get_ylim() for ax in panels}) == 1
        width, height = fig.get_size_inches()
        assert 0.6 <= width / height <= 3.0, (width, height)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("schemes", [1, 3])
def test_the_written_histograms_have_a_sane_aspect_and_size(tmp_path, schemes):
    labels = [f"msttr/scheme{i}" for i in range(schemes)]
    spec = SimpleNamespace(labels=labels, scenario="synthetic", seed=0)
    names = write_histograms(spec, _results(labels), tmp_path)
    assert "hist_progress.png" in names
    for name in names:
        width, height = Image.open(tmp_path / name).size
        assert 0.6 <= width / height <= 3.0 and max(width, height) <= 2000, (name, width, height)


def test_a_panel_says_how_many_variations_have_no_value():
    fig = histograms.draw(
        [histograms.Quantity("time to finish [s]", {"a/b": np.r_[np.full(5, np.nan), np.ones(15)]})], "title", "x"
    )
    try:
        texts = [t.get_text() for t in fig.axes[0].texts]
        assert "5 of 20\nwithout a value" in texts
    finally:
        plt.close(fig)
