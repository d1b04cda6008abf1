"""Labels beside discs (or the boxes about other shapes) on a map that never overlap one another: each
label is tried at spots around its disc (next to it, then, if it is important, farther out with a
leader line) and kept at the first spot inside the axes where it overlaps no label placed before it,
no leader line and not the legend, and where its own leader line crosses none of those; spots clear
of the other discs are preferred. A label that fits nowhere is left out. Callers pass the labels in
order of importance, so that what matters most gets the room.

Placement works in pixels, so it must run once the axes have their final size and limits: call
place() again after tight_layout (it removes the labels it placed before).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: The gid of every label placed here.
LABEL_GID = "disc-label"
#: Distances of the label from its disc's edge [pt]: the first ring touches it, the others need a leader line.
_RINGS_PT = (2.0, 14.0, 30.0)
#: Directions tried around the disc, in order of preference: above, right, below, left, then the diagonals.
_DIRECTIONS = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1))
#: Pixels kept free around each label.
_PAD_PX = 1.5


@dataclass(frozen=True)
class DiscLabel:
    """A label for the disc of `radius` about (x, y) in data units: `text`, or `short` when `text` fits
    nowhere (None: nothing shorter). An important label may stand off its disc with a leader line, and
    cover another disc when nothing else is free; any other only fits right beside its disc, clear of
    the other discs."""

    x: float
    y: float
    radius: float
    text: str
    short: str | None = None
    important: bool = True
    #: For a shape other than a disc: the half width and half height of its box about (x, y) [data
    #: units], which the label keeps clear of instead of the disc's.
    half_size: tuple[float, float] | None = None


def _alignment(dx: int, dy: int) -> tuple[str, str]:
    """The text's alignment that makes it extend away from the disc in direction (dx, dy)."""
    return ({1: "left", 0: "center", -1: "right"}[dx], {1: "bottom", 0: "center", -1: "top"}[dy])


def _overlaps(box, others) -> bool:
    return any(box.x0 < o.x1 and o.x0 < box.x1 and box.y0 < o.y1 and o.y0 < box.y1 for o in others)


def _crosses_box(a, b, box) -> bool:
    """Whether the segment a-b passes through `box` (sampled: finer than any label)."""
    for s in np.linspace(0.0, 1.0, 25):
        x, y = a + s * (b - a)
        if box.x0 < x < box.x1 and box.y0 < y < box.y1:
            return True
    return False


def _crosses_segment(a, b, c, d) -> bool:
    """Whether the segments a-b and c-d cross (strictly)."""

    def side(p, q, r) -> float:
        return float((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    return side(a, b, c) * side(a, b, d) < 0 and side(c, d, a) * side(c, d, b) < 0


def _text_extent(text, renderer):
    """The text's own box, without its leader line (Annotation's extent includes the arrow)."""
    from matplotlib.text import Text

    text.update_positions(renderer)  # where its offset puts it at the current limits
    return Text.get_window_extent(text, renderer).padded(_PAD_PX)


def remove(ax) -> None:
    """Removes the labels place() put on `ax`."""
    for text in labels_on(ax):
        text.remove()


def labels_on(ax) -> list[Any]:
    """The labels place() put on `ax`."""
    return [t for t in ax.texts if t.get_gid() == LABEL_GID]


def place(ax, labels: list[DiscLabel], avoid=(), keep_clear: np.ndarray | None = None, **text_kw) -> list[Any]:
    """Places `labels` on `ax` (most important first) and returns the Annotations placed. `avoid`: more
    artists (besides the legend) that no label may cover; `keep_clear`: (n, 2) points in data
    coordinates (a path, say) that a label covers only when nothing else is free. text_kw go to every
    Annotation (fontsize, color...)."""
    from matplotlib.transforms import Bbox

    remove(ax)
    fig = ax.figure
    fig.canvas.draw()  # final limits (equal aspect) and the legend's extent
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    taken = [a.get_window_extent(renderer) for a in (ax.get_legend(), *avoid) if a is not None]
    leaders: list[tuple[np.ndarray, np.ndarray]] = []
    px_per_pt = fig.dpi / 72.0
    clear_px = (
        ax.transData.transform(np.asarray(keep_clear, dtype=float).reshape(-1, 2))
        if keep_clear is not None
        else np.zeros((0, 2))
    )
    discs = []
    for label in labels:
        centre = ax.transData.transform((label.x, label.y))
        hx, hy = label.half_size if label.half_size is not None else (label.radius, label.radius)
        half = np.abs(ax.transData.transform((label.x + hx, label.y + hy)) - centre)
        discs.append(Bbox([centre - half, centre + half]))

    def covers_points(box) -> bool:
        return bool(
            np.any(
                (clear_px[:, 0] > box.x0)
                & (clear_px[:, 0] < box.x1)
                & (clear_px[:, 1] > box.y0)
                & (clear_px[:, 1] < box.y1)
            )
        )

    placed = []
    for i, label in enumerate(labels):
        centre, half = discs[i].get_points().mean(axis=0), np.array([discs[i].width, discs[i].height]) / 2
        others = discs[:i] + discs[i + 1 :]
        texts = [t for t in (label.text, label.short) if t is not None]
        rings = _RINGS_PT if label.important else _RINGS_PT[:1]
        # The best spot so far, by tier: 0 clear of everything, 1 over a kept-clear point, 2 over another
        # disc (important labels only).
        best = None
        for text, ring, (dx, dy) in ((t, r, d) for t in texts for r in rings for d in _DIRECTIONS):
            unit = np.array([dx, dy], dtype=float) / np.hypot(dx, dy)
            edge = centre + unit * half
            end = edge + unit * ring * px_per_pt
            leader = (edge, end) if ring > _RINGS_PT[0] else None
            ha, va = _alignment(dx, dy)
            candidate = ax.annotate(
                text,
                tuple(ax.transData.inverted().transform(edge)),
                xytext=tuple(unit * ring),
                textcoords="offset points",
                ha=ha,
                va=va,
                gid=LABEL_GID,
                zorder=7,
                annotation_clip=False,
                arrowprops=dict(arrowstyle="-", lw=0.6, color=text_kw.get("color", "k"), shrinkA=0, shrinkB=0)
                if leader
                else None,
                **text_kw,
            )
            box = _text_extent(candidate, renderer)
            ok = (
                frame.x0 <= box.x0
                and box.x1 <= frame.x1
                and frame.y0 <= box.y0
                and box.y1 <= frame.y1
                and not _overlaps(box, taken)
                and not any(_crosses_box(a, b, box) for a, b in leaders)
            )
            if ok and leader:
                ok = not any(_crosses_box(*leader, t) for t in taken) and not any(
                    _crosses_segment(*leader, a, b) for a, b in leaders
                )
            tier = 2 if _overlaps(box, others) else 1 if covers_points(box) else 0
            if not ok or (tier == 2 and not label.important) or (best is not None and tier >= best[0]):
                candidate.remove()
                continue
            if best is not None:
                best[1].remove()
            best = (tier, candidate, box, leader)
            if tier == 0:
                break
        if best is None:
            continue
        _, candidate, box, leader = best
        taken.append(box)
        if leader is not None:
            leaders.append(leader)
        placed.append(candidate)
    return placed
