"""mcbf.viz.covering: whether discs on a body's axis cover its box (against points sampled densely on
the box), which discs each scheme keeps clear, and the legend text."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mcbf import scenario as scenario_module
from mcbf.viz import covering


def _sampled_gap(footprint, discs, n=4001):
    """Whether some point of the box's boundary (its long edges, sampled; the short edges lie inside
    whenever the long edges' ends do) is outside every disc, by more than rounding."""
    ahead, behind, width = footprint
    x = np.linspace(-behind, ahead, n)
    inside = np.zeros(n, bool)
    for c, r in discs:
        inside |= (x - c) ** 2 + (width / 2) ** 2 <= r * r + 1e-9
    return not inside.all()


def _random_case(rng):
    ahead, behind, width = rng.uniform(1, 6), rng.uniform(0.2, 2), rng.uniform(1, 4)
    n = int(rng.integers(1, 5))
    discs = [(float(rng.uniform(-behind - 1, ahead + 1)), float(rng.uniform(0.3, 3.5))) for _ in range(n)]
    return (ahead, behind, width), discs


def test_the_sweep_agrees_with_sampling():
    rng = np.random.default_rng(7)
    covered = 0
    for _ in range(400):
        footprint, discs = _random_case(rng)
        mine = covering.uncovered_point(footprint, discs)
        if mine is None:
            covered += 1
            assert not _sampled_gap(footprint, discs), (footprint, discs)
        else:
            along, across, _ = mine
            # the point it names is on the box's long edge and outside every disc
            assert -footprint[1] - 1e-12 <= along <= footprint[0] + 1e-12 and across == pytest.approx(footprint[2] / 2)
            assert all(math.hypot(along - c, across) > r - 1e-9 for c, r in discs), (footprint, discs, mine)
    assert 20 < covered < 380  # both answers were exercised


def test_the_paper_s_discs_do_not_cover_the_default_boxes_and_the_footprint_covering_does():
    tractor, trailer = (3.5, 1.0, 2.0), (4.5, 1.0, 2.0)
    gap = covering.uncovered_point(tractor, [(0.0, 3.6)])
    assert gap is not None and gap[:2] == (3.5, 1.0) and "front-left corner" in gap[2]  # hypot(3.5, 1) > 3.6
    gap = covering.uncovered_point(trailer, [(0.0, 2.0)])
    assert gap is not None and gap[:2] == (4.5, 1.0)  # the 2 m disc reaches 1.73 m ahead along the edge
    assert covering.uncovered_point(tractor, [(0.0, math.hypot(3.5, 1.0) + 1e-9)]) is None
    sc = scenario_module.load("semi_gate")  # safety.covering = "footprint"
    assert covering.covering_kind(sc) == "footprint"
    for body, box in (("tractor", sc.vehicle.tractor), ("trailer", sc.vehicle.trailer)):
        discs = [(p.offset, p.clearance) for p in covering.barrier_points(sc, "multi-cbf") if p.body == body]
        assert len(discs) >= 2
        assert covering.uncovered_point((box.ahead, box.behind, box.width), discs) is None


def test_which_discs_each_scheme_protects():
    sc = scenario_module.load("turn90")  # [[safety.points]]: 1 tractor, 2 trailer points
    assert covering.covering_kind(sc) == "points"
    by = {s: covering.safety_discs(sc, s) for s in ("multi-cbf", "ecbf", "none")}
    assert [(d.name, d.protected) for d in by["multi-cbf"]] == [
        ("tractor[0]", True),
        ("trailer[0]", True),
        ("trailer[1]", True),
    ]
    assert [(d.name, d.protected) for d in by["ecbf"]] == [
        ("tractor[0]", True),
        ("trailer[0]", False),
        ("trailer[1]", False),
    ]
    assert not any(d.protected for d in by["none"])
    # the footprint covering: the ECBF keeps one disc about the tractor's rear axle, the smallest that
    # contains its box, plus the covering's margin (config.hpp); the trailer's discs are judged only
    foot = scenario_module.load("cluttered", {"safety.covering": "footprint"})
    ecbf = covering.safety_discs(foot, "ecbf")
    tractor = [d for d in ecbf if d.body == "tractor"]
    box = foot.vehicle.tractor
    assert len(tractor) == 1 and tractor[0].offset == 0.0 and tractor[0].protected
    assert tractor[0].clearance == pytest.approx(
        math.hypot(max(box.ahead, box.behind), box.width / 2) + foot.safety.covering.margin
    )
    assert [d for d in ecbf if d.body == "trailer"] == [
        d for d in covering.barrier_points(foot, "ecbf") if d.body == "trailer"
    ]


def test_the_legend_text():
    a = covering.BarrierPoint("trailer", 0, 0.4, 2.62, False)
    b = covering.BarrierPoint("trailer", 1, 3.1, 2.62, False)
    assert (
        covering.disc_label("trailer", [a, b], "ecbf") == "trailer safety discs (2, ρ = 2.62 m): not protected (ecbf)"
    )
    c = covering.BarrierPoint("tractor", 0, 0.0, 3.6, True)
    d = covering.BarrierPoint("tractor", 1, 2.0, 1.25, True)
    assert covering.disc_label("tractor", [c], "multi-cbf") == "tractor safety disc (1, ρ = 3.6 m)"
    assert covering.disc_label("tractor", [c, d], "multi-cbf") == "tractor safety discs (2, ρ = 1.25–3.6 m)"


def test_point_positions_is_point_position_for_every_pose():
    poses = np.array([[1.0, 2.0, 0.3], [-4.0, 0.5, -2.0], [0.0, 0.0, math.pi]])
    got = covering.point_positions(poses, 2.5)
    assert np.allclose(got, [covering.point_position(p, 2.5) for p in poses])
