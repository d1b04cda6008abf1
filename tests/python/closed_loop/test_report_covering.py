"""report.md's line on each run's covering (mcbf.narrative.covering_line): kind, discs per body and
their ρ, and that they cover each body's box, checked here against the box and the discs directly
(sampled edges): the paper's two discs on boxes they cover, the footprint covering, the ECBF's own disc.
(The paper's discs on the default boxes, which they leave out, are refused before a run exists.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mcbf import metrics, narrative, report
from mcbf import scenario as scenario_module
from mcbf.simulation import simulate

SHORT = 2.0  # [s]: the covering does not depend on how long the run is


def _covers(footprint, discs) -> bool:
    ahead, behind, width = footprint
    x = np.linspace(-behind, ahead, 2001)
    inside = np.zeros(x.size, bool)
    for c, r in discs:
        inside |= np.hypot(x - c, width / 2) <= r
    return bool(inside.all())


#: Boxes the paper's discs cover: corners 3.54 m and 1.97 m from the axles (3.6 m and 2 m discs).
PAPER_BOXES = {"tractor": (3.4, 1.0, 2.0), "trailer": (1.7, 1.0, 2.0)}


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """turn90 with the paper's covering (its [[safety.points]] left out) on boxes its discs cover."""
    doc = scenario_module.read_document("turn90")
    doc["vehicle"] = {body: dict(zip(("ahead", "behind", "width"), box)) for body, box in PAPER_BOXES.items()}
    del doc["safety"]["points"]
    doc["safety"]["covering"] = "paper"
    doc["simulation"]["duration"] = SHORT
    path = tmp_path_factory.mktemp("paper") / "turn90_paper.toml"
    path.write_text(scenario_module.to_toml(doc))
    return simulate(str(path), scheme="multi-cbf", model="msttr")


def test_the_paper_s_covering_is_said_to_cover_boxes_it_fits(paper_run, tmp_path):
    run = paper_run
    tractor, trailer = run.footprints["tractor"], run.footprints["trailer"]
    assert (tractor, trailer) == (PAPER_BOXES["tractor"], PAPER_BOXES["trailer"])
    # the tractor's front corner is sqrt(3.4² + 1²) < 3.6 m from the axle; the trailer's 2 m disc meets
    # its long edges within sqrt(2² − 1²) = 1.73 m of the axle, beyond its 1.7 m front
    assert math.hypot(tractor[0], tractor[2] / 2) < 3.6 and _covers(tractor, [(0.0, 3.6)])
    assert math.sqrt(2.0**2 - (trailer[2] / 2) ** 2) > trailer[0] and _covers(trailer, [(0.0, 2.0)])
    line = narrative.covering_line(run)
    assert line.startswith("Covering: the paper's")
    assert "tractor 1 disc, ρ = 3.6 m" in line and "trailer 1 disc, ρ = 2 m" in line
    assert line.endswith("; the discs cover both boxes.")
    path = report.write_report(tmp_path, metrics.summary(run.scenario, [run]), [], [], runs=[run])
    text = path.read_text()
    assert line in text
    assert text.index("**MSTTR multi-cbf.**") < text.index(line) < text.index("## Summary")


def test_the_footprint_covering_is_said_to_cover_the_boxes():
    run = simulate("semi_gate", scheme="multi-cbf", model="msttr", overrides={"simulation.duration": SHORT})
    sc = scenario_module.load("semi_gate")  # the default covering
    line = narrative.covering_line(run)
    assert line.startswith("Covering: footprint, the default")
    for body in ("tractor", "trailer"):
        discs = [
            (p.offset, p.clearance) for p in sc.barrier_points if ("tractor" if int(p.body) == 0 else "trailer") == body
        ]
        assert _covers(run.footprints[body], discs)
        rho = {round(r, 9) for _, r in discs}
        assert len(rho) == 1  # equal discs
        assert f"{body} {len(discs)} discs, ρ = {rho.pop():.3g} m" in line
    assert line.endswith("the discs cover both boxes.")


def test_the_ecbf_s_line_names_its_own_tractor_disc_and_the_unprotected_trailer():
    run = simulate("semi_gate", scheme="ecbf", model="ssttr", overrides={"simulation.duration": SHORT})
    line = narrative.covering_line(run)
    assert "tractor 1 disc" in line and "(the ECBF's own, about the rear axle)" in line
    assert "(not protected by the ecbf scheme)" in line
    assert line.endswith("; the discs cover the tractor box; nothing keeps the trailer clear.")


def test_a_run_whose_scenario_is_gone_says_so(paper_run):
    lost = type(paper_run)(
        **{
            **paper_run.__dict__,
            "scenario": "no-such-scenario",
            "meta": {**paper_run.meta, "source": "/nonexistent/turn90_paper.toml"},
        }
    )
    assert narrative.covering_line(lost).startswith("Covering: unknown")
