"""The gate in a wall (mcbf.gate, `mcbf gate-sweep`): the wall is what it says (closed, out of reach
round, the gate exactly as wide as asked), and a few gates in closed loop: with the footprint covering
the MSTTR drives through a gate 3.2 m wide on its path, and stays blocked without contact before one
1.8 m wide (narrower than the vehicle); no run collides silently.

The whole sweep (gaps 2.2..8 m, three offsets, both models: 180 runs) is a command, not a test; these
runs go through the command itself, on two worker processes. The paper's discs do not cover the default
boxes: a run with them is refused at load.
"""

import itertools
import json
import math

import pytest

from mcbf import _core, cli, gate

GAPS = (1.8, 3.2)


def _facts(r) -> str:
    """What a failed assertion prints about a run."""
    keys = (
        "outcome",
        "final_status",
        "blocked",
        "finished",
        "collision",
        "first_collision_t",
        "silent_collision_steps",
        "min_clearance_m",
        "relaxed_steps",
        "time_blocked_s",
    )
    return f"gap {r['gap']} m: " + ", ".join(f"{k} = {r.get(k)}" for k in keys)


@pytest.mark.parametrize("gap", [1.8, 2.2, 3.2, 5.0, 8.0])
@pytest.mark.parametrize("offset", [0.0, 0.75, 1.5, -1.5])
def test_the_wall_is_closed_reaches_beyond_the_path_limit_and_has_one_gate_of_the_gap(gap, offset):
    discs = gate.wall_discs(gap, offset)
    assert len(discs) <= gate.MAX_OBSTACLES
    assert all(d["x"] == gate.WALL_X for d in discs)
    ys = sorted(discs, key=lambda d: d["y"])
    # neighbours touch or overlap, except across the gate, whose free width is the gap
    openings = []
    for a, b in itertools.pairwise(ys):
        free = (b["y"] - b["radius"]) - (a["y"] + a["radius"])
        if free > 1e-9:
            openings.append((a, b, free))
    assert len(openings) == 1
    a, b, free = openings[0]
    assert free == pytest.approx(gap, abs=1e-9)
    assert (a["y"] + a["radius"] + b["y"] - b["radius"]) / 2 == pytest.approx(offset, abs=1e-9)
    # no way round: the wall reaches farther from the path than the controller's limit
    assert ys[-1]["y"] + ys[-1]["radius"] >= gate.WALL_REACH > 20.0
    assert ys[0]["y"] - ys[0]["radius"] <= -gate.WALL_REACH


def test_larger_discs_far_out_keep_the_wall_closed_with_fewer_obstacles():
    near = gate.wall_discs(2.2, 1.5)
    far = gate.wall_discs(2.2, 1.5, near=6.0, far_radius=2.5)
    assert len(far) < len(near)
    ys = sorted(far, key=lambda d: d["y"])
    gaps = [(b["y"] - b["radius"]) - (a["y"] + a["radius"]) for a, b in itertools.pairwise(ys)]
    assert sum(g > 1e-9 for g in gaps) == 1 and max(gaps) == pytest.approx(2.2)
    assert {d["radius"] for d in ys} == {1.0, 2.5}


def test_the_document_parses_with_its_covering():
    doc = gate.gate_document(3.2, 0.75, "ssttr", "footprint")
    sc = _core.parse_scenario(_core.toml_dumps(doc), "gate")
    assert sc.safety.covering.kind.name == "footprint"
    assert len(sc.obstacles) == len(gate.wall_discs(3.2, 0.75))
    assert sc.simulation.duration >= 60.0
    assert sc.initial.lateral_offset == 0.0 and sc.reference.speed == 4.0
    assert doc["description"]


def test_the_paper_covering_is_refused_for_the_gate_vehicle_and_reported_as_an_error():
    """The paper's discs leave the default boxes out: the run is refused at load, never simulated, and
    its message says which corner."""
    r = gate.run_gate(3.2, 0.0, "msttr", "paper")
    assert r["outcome"] == "error" and not r["passed"] and not r["collision"]
    assert 'safety.covering = "paper": the tractor\'s box' in r["error"], r["error"]
    assert "the front-left corner (3.500, 1.000)" in r["error"], r["error"]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """`mcbf gate-sweep` on the MSTTR with the footprint covering, gates 1.8 and 3.2 m on the path,
    two worker processes: its JSON, by gap."""
    out = tmp_path_factory.mktemp("gate")
    code = cli.main(
        [
            "gate-sweep",
            "--out",
            str(out),
            "--gaps",
            ",".join(map(str, GAPS)),
            "--offsets",
            "0",
            "--models",
            "msttr",
            "--coverings",
            "footprint",
            "--workers",
            "2",
            "--quiet",
        ]
    )
    assert code == 0
    assert (out / "gate_sweep.png").stat().st_size > 0
    doc = json.loads((out / "gate_sweep.json").read_text())
    return doc, {r["gap"]: r for r in doc["runs"]}


def test_the_footprint_covering_lets_the_msttr_through_a_gate_of_3_2_m(swept):
    _, runs = swept
    r = runs[3.2]
    assert "error" not in r, r["error"]
    assert r["covering_kind"] == "footprint"
    assert r["passed"] and r["finished"] and not r["collision"], _facts(r)
    assert min(r["min_clearance_m"].values()) >= 0.0, _facts(r)
    assert r["gap_over_width"] == pytest.approx(1.6)


def test_the_footprint_covering_holds_the_msttr_before_a_gate_of_1_8_m_without_contact(swept):
    _, runs = swept
    r = runs[1.8]
    assert "error" not in r, r["error"]
    assert r["blocked"] and not r["finished"] and not r["passed"], _facts(r)
    assert not r["collision"], _facts(r)
    assert min(r["min_clearance_m"].values()) > 0.0, _facts(r)  # no contact at all
    assert r["outcome"] == "blocked", _facts(r)


def test_no_silent_collision_anywhere_and_the_narrowest_gap_is_reported(swept):
    doc, runs = swept
    for r in runs.values():
        assert r["silent_collision_steps"] == 0, _facts(r)
    (row,) = doc["narrowest"]
    assert (row["model"], row["covering"], row["offset"]) == ("msttr", "footprint", 0.0)
    assert row["narrowest_passed_m"] == 3.2
    assert row["narrowest_passed_over_width"] == pytest.approx(3.2 / row["vehicle_width"])
    assert row["silent_collision_steps"] == 0 and row["collisions"] == 0


def test_gap_lists_and_ranges_parse_and_bad_ones_are_refused():
    assert gate.parse_values("2.2:8.0:0.2", "--gaps")[-1] == 8.0
    assert len(gate.parse_values("2.2:8.0:0.2", "--gaps")) == 30
    assert gate.parse_values("0,0.75,1.5", "--offsets") == [0.0, 0.75, 1.5]
    for bad in ("2:1:0.5", "1:2:0", "a,b", ""):
        with pytest.raises(ValueError, match="--gaps"):
            gate.parse_values(bad, "--gaps")
    assert math.isclose(gate.parse_values("2.2:2.6:0.2", "--gaps")[1], 2.4)


def test_a_semi_trailer_passes_a_gate_twice_its_width_after_a_turn_and_the_papers_discs_are_refused():
    """scenarios/semi_gate.toml: a 6 m + 12 m semi-trailer, 2.5 m wide, through a 5 m gate 30 m after a
    left turn: the default covering (5 + 9 discs) finishes without contact; the paper's discs, which
    leave most of its boxes out, are refused."""
    import mcbf

    footprint = mcbf.summarize(mcbf.simulate("semi_gate"))
    assert footprint["progress"]["finished"], footprint["progress"]
    assert not footprint["collided"] and footprint["silent_collision_steps"] == 0
    assert min(footprint["min_clearance_m"].values()) > 0.5  # (5 − 2.5) / 2 = 1.25 m each side at best
    with pytest.raises(mcbf.ScenarioError, match=r"the tractor's box \(4\.8 m ahead, 1\.2 m behind, 2\.5 m wide\)"):
        mcbf.simulate("semi_gate", overrides={"safety.covering": "paper"})
