"""report.md's narrative (mcbf.narrative) against facts this test computes itself from turn90's runs:
when the MSTTR with multiple CBFs finished, which body of the SSTTR with the paper's ECBF hit which
obstacle and when, that its negative trailer barriers are said to be unenforced, the limits reached;
and the scenario's description and the comment block of its file in report.md."""

from __future__ import annotations

import numpy as np
import pytest

from mcbf import narrative, report
from mcbf import scenario as scenario_module
from mcbf.simulation import simulate


@pytest.fixture(scope="module")
def runs():
    return {
        "msttr": simulate("turn90", scheme="multi-cbf", model="msttr"),
        "ecbf": simulate("turn90", scheme="ecbf", model="ssttr"),
    }


def _finish_time(run) -> float:
    end = np.asarray(run.path_end)
    d = np.hypot(run.tractor_pose[:, 0] - end[0], run.tractor_pose[:, 1] - end[1])
    return float(run.t[np.flatnonzero(d <= run.finish_distance)[0]])


def test_the_msttr_run_finished_cleanly(runs):
    run = runs["msttr"]
    text = " ".join(narrative.facts(run))
    assert f"at t = {_finish_time(run):.1f} s" in text
    assert "It finished" in text and "did not finish" not in text
    assert "hit" not in text
    # closest approach of the trailer, computed here from the per-obstacle clearances
    per = run.clearance_per_obstacle[:, 1, :]
    k, j = np.unravel_index(np.argmin(per), per.shape)
    assert f"The trailer came closest to obstacle[{j}]: {per[k, j]:.2f} m at t = {run.t[k]:.1f} s." in text
    assert "No control step was relaxed" in text and "for every barrier" in text


def test_the_ecbf_run_says_which_body_hit_what_and_that_it_was_not_protected(runs):
    run = runs["ecbf"]
    text = " ".join(narrative.facts(run))
    per = run.clearance_per_obstacle[:, 1, :]  # the trailer
    k, j = np.unravel_index(np.argmin(per), per.shape)
    assert per[k, j] < 0
    hit = np.any(per < 0, axis=1)
    first = float(run.t[np.flatnonzero(hit)[0]])
    assert f"The trailer hit obstacle[{j}]" in text
    assert f"by up to {-per[k, j]:.2f} m" in text
    assert f"({first:.1f}–" in text  # the overlap starts at the first sample with a negative clearance
    # the tractor's clearance stayed positive
    assert "The tractor came closest" in text
    # every negative trailer barrier is named and said to be unenforced by the ECBF
    for jb, name in enumerate(run.barrier_names):
        if name.startswith("trailer[") and np.nanmin(run.barrier[:, jb]) < 0:
            assert f"{name} (min" in text
    assert "not enforced: the ecbf scheme does not protect the trailer" in text
    assert "protects the tractor only" in text
    psi = run.barrier_names.index("psi_max:upper")
    if np.nanmin(run.barrier[:, psi]) < 0:
        assert "psi above its upper limit" in text


def test_report_md_carries_the_narrative_and_the_scenario_s_own_account(runs, tmp_path):
    from mcbf import metrics

    rs = [runs["msttr"], runs["ecbf"]]
    path = report.write_report(tmp_path, metrics.summary("turn90", rs), [], [], runs=rs)
    text = path.read_text()
    assert text.index("## What happened") < text.index("## Summary")
    assert "**MSTTR multi-cbf.** It finished" in text
    assert "**SSTTR ecbf.**" in text and "The trailer hit obstacle[0]" in text
    # the file's own words, read here from the file
    source = scenario_module.path_of("turn90").read_text().splitlines()
    leading = source[: next(i for i, line in enumerate(source) if not line.startswith("#"))]
    comment = [line[2:] for line in leading if line.startswith("# ")]
    assert "- obstacles[1] (radius 1 m) sits 2.5 m right of the approach straight, 15 m in: the tractor's" in comment
    for line in comment[:3] + comment[-3:]:
        assert line in text
    description = next(line for line in source if line.startswith("description = "))
    assert description.split("=", 1)[1].strip().strip('"') in text


def test_a_barrier_below_zero_between_relaxed_free_steps_is_not_called_held(runs):
    """No relaxed step is not enough: a barrier of an enforced body below zero on the judged sub-steps
    is named with its least value and time, and the guarantee is not said to have held."""
    import dataclasses

    run = runs["msttr"]
    j = next(i for i, name in enumerate(run.barrier_names) if name.startswith("trailer[") and ":obstacle[" in name)
    barrier = np.array(run.barrier, dtype=float, copy=True)
    k = len(run.t) // 2
    barrier[k, j] = -0.25
    text = " ".join(narrative.facts(dataclasses.replace(run, barrier=barrier)))
    assert not np.any(run.relaxed)
    assert "held throughout" not in text
    assert f"yet {run.barrier_names[j]} went below zero (least -0.25 at t = {run.t[k]:.2f} s" in text
