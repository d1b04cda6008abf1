"""Histograms of a campaign's per-variation numbers: for each quantity one panel per scheme, side by
side on the same bins and the same count axis, so that no scheme hides another and they compare by
reading across. The panels are laid out in a grid of a sane aspect however many quantities and
schemes there are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

#: One panel's size [in].
PANEL_IN = (3.3, 2.3)
#: The width over height the grid comes closest to.
TARGET_ASPECT = 1.4
BINS = 30
DPI = 110


@dataclass(frozen=True)
class Quantity:
    """A histogrammed quantity: its name, and per scheme the values of every variation (NaN: the
    variation gave none, e.g. no time to finish for a run that did not finish; inf: nothing to measure)."""

    name: str
    values: dict[str, np.ndarray]


def grid(quantities: int, schemes: int) -> tuple[int, int]:
    """(rows, blocks per row): each quantity is a block of `schemes` panels side by side, and the
    blocks fill rows so that the figure's width over height comes closest to TARGET_ASPECT."""

    def aspect(per_row: int) -> float:
        return per_row * schemes * PANEL_IN[0] / (math.ceil(quantities / per_row) * PANEL_IN[1])

    per_row = min(range(1, quantities + 1), key=lambda c: abs(math.log(aspect(c) / TARGET_ASPECT)))
    return math.ceil(quantities / per_row), per_row


def _bins(finite: np.ndarray, scale: str) -> np.ndarray:
    lo, hi = float(finite.min()), float(finite.max())
    if scale == "log":
        lo = max(lo, 1e-6)
        return np.geomspace(lo, max(hi, lo * 1.01), BINS + 1)
    if hi <= lo:
        hi = lo + 1.0
    if scale == "symlog":  # evenly spaced in asinh, which is linear near 0 and logarithmic far out
        return np.sinh(np.linspace(np.arcsinh(lo), np.arcsinh(hi), BINS + 1))
    return np.linspace(lo, hi, BINS + 1)


def figure(quantities: list[Quantity], path: Path, title: str, xlabel: str, **kw) -> Path:
    """Writes draw()'s figure to `path`."""
    fig = draw(quantities, title, xlabel, **kw)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def draw(
    quantities: list[Quantity],
    title: str,
    xlabel: str,
    scale: str = "linear",
    zero_line: bool = False,
    colors: dict[str, Any] | None = None,  # scheme -> a matplotlib colour
):
    """The histograms of `quantities`: per quantity a block of panels, one per scheme, sharing their bins
    and count axis. scale: "linear", "log" or "symlog" (the x axis); zero_line: a dashed line at 0
    (where a clearance or a barrier says collision). The caller closes the figure."""
    schemes = list(quantities[0].values) if quantities else []
    rows, per_row = grid(len(quantities), max(1, len(schemes)))
    cols = per_row * max(1, len(schemes))
    fig, axes = plt.subplots(rows, cols, figsize=(cols * PANEL_IN[0], rows * PANEL_IN[1] + 0.5), squeeze=False)
    palette = plt.get_cmap("tab10")
    colors = colors or {lb: palette(i % 10) for i, lb in enumerate(schemes)}
    used: set[int] = set()  # id() of the axes drawn on
    for q_index, quantity in enumerate(quantities):
        row, block = divmod(q_index, per_row)
        panels = [axes[row][block * len(schemes) + i] for i in range(len(schemes))]
        used.update(id(ax) for ax in panels)
        finite = np.concatenate([v[np.isfinite(v)] for v in quantity.values.values()])
        if finite.size == 0:
            for ax, lb in zip(panels, schemes):
                ax.text(0.5, 0.5, "no finite values", ha="center", va="center", transform=ax.transAxes, fontsize=8)
                ax.set_title(f"{quantity.name}\n{lb}", fontsize=8)
                ax.set_yticks([])
                ax.set_xticks([])
            continue
        bins = _bins(finite, scale)
        top = 0
        for ax, lb in zip(panels, schemes):
            v = quantity.values[lb]
            shown = v[np.isfinite(v)]
            counts, _, _ = ax.hist(
                np.clip(shown, bins[0], bins[-1]), bins=bins, color=colors[lb], alpha=0.85, lw=0.4, ec="white"
            )
            top = max(top, int(np.max(counts, initial=0)))
            missing = v.size - shown.size
            if missing:
                ax.text(
                    0.98,
                    0.95,
                    f"{missing} of {v.size}\nwithout a value",
                    ha="right",
                    va="top",
                    transform=ax.transAxes,
                    fontsize=6.5,
                    color="0.35",
                )
            if scale in ("log", "symlog"):
                ax.set_xscale(scale, **({"linthresh": 1.0} if scale == "symlog" else {}))
            if zero_line:
                ax.axvline(0.0, color="k", lw=0.8, ls="--")
            ax.set_xlim(bins[0], bins[-1])
            ax.set_title(f"{quantity.name}\n{lb}", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
        for i, ax in enumerate(panels):  # one count axis per quantity, labelled once
            ax.set_ylim(0, max(1, top) * 1.15)
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
            if i == 0:
                ax.set_ylabel("variations", fontsize=8)
            else:
                ax.tick_params(labelleft=False)
    for ax in axes.flat:
        if id(ax) not in used:
            fig.delaxes(ax)
    fig.suptitle(title, fontsize=10)
    fig.supxlabel(xlabel, fontsize=9)
    fig.tight_layout()
    return fig
