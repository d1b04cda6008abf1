"""The paper's experiments as regression tests, asserted from the summary.json that `mcbf` writes.

turn90 (Fig. 2-5): the SSTTR protected by a tractor-only ECBF collides with its trailer; the MSTTR
with multiple CBFs does not, keeps every barrier >= 0 and tracks the reference once past the
obstacles. cluttered (Fig. 6-7): the MSTTR with multiple CBFs passes all eight obstacles and then
tracks the reference within 0.1 m. Clearances are exact rectangle-to-disc distances on the plant's
0.01 s grid, computed independently of the barriers the filter enforces.
"""

import json

import numpy as np
import pytest

from mcbf import cli
from mcbf.run import load_runs


def _runs(summary):
    return {(r["model"], r["scheme"]): r for r in summary["runs"]}


def _mcbf(tmp_path_factory, command, scenario):
    """`mcbf COMMAND SCENARIO` into a fresh folder: (the folder, its summary.json)."""
    out = tmp_path_factory.mktemp(scenario)
    assert cli.main([command, scenario, "--out", str(out), "--no-animation", "--quiet"]) == 0
    return out, json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def turn90(tmp_path_factory):
    return _mcbf(tmp_path_factory, "compare", "turn90")


@pytest.fixture(scope="module")
def cluttered(tmp_path_factory):
    return _mcbf(tmp_path_factory, "run", "cluttered")


@pytest.fixture(scope="module")
def yard(tmp_path_factory):
    return _mcbf(tmp_path_factory, "run", "yard")


def test_summary_has_the_documented_keys(turn90):
    _, summary = turn90
    assert summary["scenario"] == "turn90"
    keys = {
        "scheme",
        "model",
        "collided",
        "first_collision_t",
        "min_clearance_m",
        "min_barrier",
        "tracking_rmse_m",
        "input_bound_violations",
        "state_bound_violations",
        "relaxed_steps",
        "step_time_us",
    }
    for run in summary["runs"]:
        assert keys <= set(run)
        assert set(run["min_clearance_m"]) == {"tractor", "trailer"}
        assert {"tractor", "trailer", "window_s"} <= set(run["tracking_rmse_m"])
        assert {"p50", "p99", "max"} <= set(run["step_time_us"])


def test_turn90_ssttr_ecbf_collides_with_its_trailer(turn90):
    run = _runs(turn90[1])[("ssttr", "ecbf")]
    assert run["collided"]
    assert run["min_clearance_m"]["trailer"] < 0.0  # the trailer hits ...
    assert run["min_clearance_m"]["tractor"] > 0.0  # ... while the protected tractor does not
    assert run["first_collision_t"] is not None


def test_turn90_msttr_multi_cbf_is_safe_and_tracks(turn90):
    run = _runs(turn90[1])[("msttr", "multi-cbf")]
    assert not run["collided"]
    assert run["first_collision_t"] is None
    assert min(run["min_clearance_m"].values()) > 0.0
    assert run["min_barrier"], "the barrier values were recorded"
    assert min(run["min_barrier"].values()) >= -1e-6  # every barrier, on the 0.01 s grid
    assert run["relaxed_steps"] == 0
    assert run["input_bound_violations"] == 0
    assert run["state_bound_violations"] == 0
    assert run["tracking_rmse_m"]["tractor"] <= 0.1
    t0, t1 = run["tracking_rmse_m"]["window_s"]
    assert t1 - t0 >= 5.0


def test_cluttered_msttr_multi_cbf_passes_all_eight_and_tracks(cluttered):
    _out, summary = cluttered
    (run,) = summary["runs"]
    assert (run["model"], run["scheme"]) == ("msttr", "multi-cbf")
    assert not run["collided"]
    assert min(run["min_clearance_m"].values()) > 0.0
    assert min(run["min_barrier"].values()) >= -1e-6
    # Approaching a gate the tractor's barrier asks for more braking than |a| <= a_max allows at some
    # steps (the limit is a barrier too): the QP is relaxed there, and says so; no barrier goes negative.
    assert run["relaxed_steps"] <= 0.03 * run["control_steps"]
    assert run["tracking_rmse_m"]["tractor"] <= 0.1
    assert run["progress"]["finished"] and run["progress"]["time_blocked_s"] == 0.0
    assert run["progress"]["max_speed_over_reference"] <= 1.1 and run["progress"]["driven_over_path_length"] <= 1.1
    assert run["state_bound_violations"] == 0 and run["input_bound_violations"] == 0
    assert len({name.split(":")[1] for name in run["min_barrier"] if "obstacle" in name}) == 8


def test_outputs_are_written_and_plot_redraws_them(turn90):
    out, _ = turn90
    for name in (
        "summary.json",
        "report.md",
        "map_compare.png",
        "clearances.png",
        "map_msttr_multicbf.png",
        "footprint_msttr_multicbf.png",
        "inputs_ssttr_ecbf.png",
        "barriers_msttr_multicbf.png",
    ):
        assert (out / name).stat().st_size > 0, name
    (out / "map_compare.png").unlink()
    assert cli.main(["plot", str(out)]) == 0
    assert (out / "map_compare.png").stat().st_size > 0
    report = (out / "report.md").read_text()
    assert "| MSTTR multi-cbf |" in report and "![map_compare](map_compare.png)" in report


def _strict_json(text):
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.slow  # a whole run with its animation (about 25 s)
def test_an_obstacle_free_run_writes_everything(tmp_path):
    """The first thing a user tunes is tracking without obstacles: the run, its figures and its summary
    must not depend on having something to clear (its clearances are +inf)."""
    from mcbf import scenario

    text = scenario.path_of("turn90").read_text()
    free = tmp_path / "free.toml"
    free.write_text(text[: text.index("[[obstacles]]")])
    out = tmp_path / "out"
    assert cli.main(["run", str(free), "--out", str(out), "--quiet"]) == 0
    for name in (
        "summary.json",
        "report.md",
        "clearances.png",
        "map_msttr_multicbf.png",
        "barriers_msttr_multicbf.png",
        "footprint_msttr_multicbf.png",
        "inputs_msttr_multicbf.png",
        "anim_msttr_multicbf.gif",
    ):
        assert (out / name).is_file(), name
    run = _strict_json((out / "summary.json").read_text())["runs"][0]
    assert run["min_clearance_m"] == {"tractor": None, "trailer": None} and not run["collided"]
    assert "no obstacles" in (out / "report.md").read_text()


def test_a_collision_no_status_reported_is_counted_as_silent(turn90):
    """The ECBF protects the tractor only: its trailer's collision in turn90 happens while every
    command says ok, so every colliding sub-step is silent. The multi-CBF run has none."""
    runs = _runs(turn90[1])
    ecbf = runs[("ssttr", "ecbf")]
    assert ecbf["collided"] and ecbf["silent_collision_steps"] > 0
    (run,) = [r for r in load_runs(turn90[0]) if (r.model, r.scheme) == ("ssttr", "ecbf")]
    colliding = np.any(run.clearance < 0.0, axis=1)
    statuses = {run.status_names[int(s)] for s in run.status}
    assert statuses <= {"ok", "blocked", "backup"}  # nothing in this run reports a weakened guarantee
    assert ecbf["silent_collision_steps"] == int(colliding.sum())
    assert runs[("msttr", "multi-cbf")]["silent_collision_steps"] == 0


def test_yard_msttr_multi_cbf_finishes_among_shapes_without_contact(yard):
    """The logistics yard: parked boxes, a fence with a gate, a dock wall and a pedestrian crossing. The
    clearances are the judge's exact rectangle-to-box and rectangle-to-segment distances."""
    _, summary = yard
    r = _runs(summary)[("msttr", "multi-cbf")]
    assert not r["collided"] and not r["struck_while_stopped"]
    assert r["silent_collision_steps"] == 0
    assert r["relaxed_steps"] == 0
    assert r["progress"]["finished"], r["progress"]
    assert min(r["min_clearance_m"].values()) > 0.05
    # It passed the gate and stopped short of the dock wall: the path's end is within a few metres of it.
    assert r["progress"]["max_speed_over_reference"] <= 1.05
