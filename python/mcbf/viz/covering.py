"""The discs that cover each body's box: the barrier points of a scenario, which of them the run's
scheme protects, where they are at a pose, and whether they cover the box. The map figures, the
animation, report.md and the Foxglove scene all take them from here. No matplotlib: the Foxglove
scene and the narrative import this module too.

A barrier point sits `offset` ahead of its body's pose (the rear axle) on the body's axis; its
barriers h = |p − o|² − (ρ + r)² keep every obstacle disc (radius r) outside the disc of radius ρ
(its clearance) about the point: that disc is the point's safety disc. The body is safe while its box
lies inside the union of its safety discs ([safety] covering, cpp/include/mcbf/model/covering.hpp).

Which discs the filter keeps clear depends on the scheme (cpp/include/mcbf/scenario/config.hpp,
filter_config): multi-cbf every point; none no point; ecbf the tractor's only, and with the footprint
covering not the covering's tractor discs but one disc about the tractor's rear axle, the smallest
containing its (grown) box plus the covering's margin, as in the paper. The judged multi-CBF set (the
Run's barrier_names) is always the scenario's points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from mcbf import _core
    from mcbf.run import Run

BODIES = ("tractor", "trailer")


@dataclass(frozen=True)
class BarrierPoint:
    """A barrier point of the judged multi-CBF set: body, index on the body (its name is body[index]),
    offset ahead of the body's pose [m], clearance ρ [m], and whether the run's scheme protects it."""

    body: str
    index: int
    offset: float
    clearance: float
    protected: bool = True

    @property
    def name(self) -> str:
        return f"{self.body}[{self.index}]"


def _body(spec_body) -> str:
    return "tractor" if int(spec_body) == 0 else "trailer"


def protects(scheme: str, body: str) -> bool:
    """Whether `scheme` ("multi-cbf", "ecbf", "none") keeps `body`'s discs clear."""
    return scheme == "multi-cbf" or (scheme == "ecbf" and body == "tractor")


def barrier_points(scenario, scheme: str) -> list[BarrierPoint]:
    """The barrier points of a scenario (scenario.barrier_points: its covering, proved to hold every box):
    the judged multi-CBF set. "ecbf" protects the tractor's points only, "none" none."""
    out: list[BarrierPoint] = []
    counts: dict[str, int] = {}
    for p in scenario.barrier_points:
        body = _body(p.body)
        i = counts.get(body, 0)
        counts[body] = i + 1
        out.append(BarrierPoint(body, i, float(p.offset), float(p.clearance), protects(scheme, body)))
    return out


def covering_kind(scenario) -> str:
    """ "footprint", "paper" or "points" ([safety] covering)."""
    kind = scenario.safety.covering.kind
    return str(getattr(kind, "name", kind)).rsplit(".", 1)[-1]


def ecbf_axle_disc(scenario) -> BarrierPoint:
    """The ECBF's one tractor disc, as its filter is configured (mcbf._core.filter_points): under the
    footprint covering the smallest disc about the rear axle that contains the (grown) box, plus the
    covering's margin."""
    from mcbf import _core

    _body, offset, clearance, _ = _core.filter_points(scenario, _core.ModelKind.SSTTR, _core.SafetyScheme.ECBF)[0]
    return BarrierPoint("tractor", 0, float(offset), float(clearance), True)


def safety_discs(scenario, scheme: str) -> list[BarrierPoint]:
    """Every body's safety discs under `scheme`: the ones its filter keeps clear (protected) and the
    judged ones it does not (protected False). The same as barrier_points except for the ECBF with the
    footprint covering, whose tractor disc is its own (ecbf_axle_disc)."""
    points = barrier_points(scenario, scheme)
    if scheme == "ecbf" and covering_kind(scenario) == "footprint":
        points = [ecbf_axle_disc(scenario)] + [p for p in points if p.body != "tractor"]
    return points


def point_position(pose, offset: float) -> tuple[float, float]:
    """The point `offset` ahead of a body's pose (x, y, heading) along its axis."""
    return (float(pose[0] + offset * math.cos(pose[2])), float(pose[1] + offset * math.sin(pose[2])))


def point_positions(poses: np.ndarray, offset: float) -> np.ndarray:
    """point_position for every pose of a (K, 3) array: (K, 2)."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    return poses[:, :2] + offset * np.column_stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])])


def uncovered_point(footprint, discs) -> tuple[float, float, str] | None:
    """None when the discs [(offset, radius)] on the body's axis cover the box footprint (ahead,
    behind, width) exactly, else (along, across, description) of a point of its boundary that no disc
    contains (mcbf._core.uncovered_point: the exact sweep of cpp/include/mcbf/model/covering.hpp)."""
    from mcbf import _core

    ahead, behind, width = (float(v) for v in footprint)
    box = _core.Footprint()
    box.ahead, box.behind, box.width = ahead, behind, width
    return _core.uncovered_point(box, [(float(c), float(r)) for c, r in discs])


def scenario_of(run: Run) -> _core.Scenario | None:
    """The scenario a Run was made from (its source file when that still exists, else its name), or
    None when it cannot be read or its barrier points are not the ones the run was judged with (a
    scenario file changed since, a run made with overrides): then nothing can say where its discs were."""
    from mcbf import scenario as scenario_module

    source = run.meta.get("source")
    try:
        sc = scenario_module.load(source if source and Path(source).is_file() else run.scenario)
    except (OSError, ValueError):  # ScenarioError is a ValueError
        return None
    return sc if matches(run, sc) else None


def matches(run, scenario) -> bool:
    """Whether the scenario's barrier points are the run's: as many per body as its obstacle barriers
    name (a run without obstacles has no such barrier: it cannot tell, and matches)."""
    from mcbf import barriers as barrier_kinds

    judged: dict[str, int] = {}
    for name in run.barrier_names:
        kind = barrier_kinds.parse(name)
        if kind.kind == "obstacle":
            judged[kind.body] = max(judged.get(kind.body, 0), kind.point + 1)
    if not judged:
        return True
    counts = {b: sum(1 for p in barrier_points(scenario, "multi-cbf") if p.body == b) for b in BODIES}
    return all(judged.get(b, 0) == counts[b] for b in BODIES)


def discs_of(run) -> list[BarrierPoint]:
    """The safety discs of a run (safety_discs of its scenario and scheme); [] when its scenario
    cannot be read (scenario_of)."""
    sc = scenario_of(run)
    return safety_discs(sc, run.scheme) if sc is not None else []


def radii_text(discs: list[BarrierPoint]) -> str:
    """ "ρ = 2.62 m" when the discs share one clearance, else "ρ = 1.2–2.6 m"."""
    rhos = sorted({round(d.clearance, 9) for d in discs})
    if len(rhos) == 1:
        return f"ρ = {rhos[0]:.3g} m"
    return f"ρ = {rhos[0]:.3g}–{rhos[-1]:.3g} m"


def disc_label(body: str, discs: list[BarrierPoint], scheme: str) -> str:
    """The legend entry of a body's discs: "tractor safety discs (2, ρ = 2.62 m)", "... not protected"."""
    n = len(discs)
    text = f"{body} safety disc{'s' if n != 1 else ''} ({n}, {radii_text(discs)})"
    if not any(d.protected for d in discs):
        text += f": not protected ({scheme})"
    return text
