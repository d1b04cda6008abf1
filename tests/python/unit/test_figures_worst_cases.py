"""A campaign's worst cases per kind (campaign.report.write_worst_cases) on a results table written by
hand: every kind that occurs gets its group, ranked worst first, in the JSON document and campaign.md;
a variation worst in several ways is one file; kinds that do not occur have no group."""

from __future__ import annotations

import numpy as np
import pytest

from mcbf import campaign
from mcbf import scenario as scenario_module
from mcbf.campaign.execution import FIELDS, TIMING_FIELDS, Results
from mcbf.campaign.report import document, write_markdown, write_worst_cases

LABEL = "msttr/multi-cbf"


def _row(**values) -> np.ndarray:
    """A finished run 1 m from every obstacle, with `values` written over it."""
    row = dict.fromkeys(FIELDS, 0.0)
    row.update(
        min_clearance_m=1.0,
        min_clearance_tractor_m=1.0,
        min_clearance_trailer_m=1.0,
        min_barrier=3.0,
        control_steps=300.0,
        finished=1.0,
        time_to_finish_s=40.0,
        final_lag_m=0.5,
    )
    row.update(values)
    return np.array([row[f] for f in FIELDS])


UNFINISHED = dict(finished=0.0, time_to_finish_s=np.nan)
ROWS = [
    _row(),  # 0 fine
    _row(min_clearance_m=-0.3, collided=1.0, silent_collision_steps=12.0),  # 1 silent collision
    _row(**UNFINISHED, stranded=1.0, final_lag_m=30.0, min_clearance_m=0.8),  # 2 stranded, far behind
    _row(**UNFINISHED, stranded=1.0, final_lag_m=12.0),  # 3 stranded
    _row(**UNFINISHED, timed_out_moving=1.0, final_lag_m=5.0),  # 4 still driving at the end
    _row(**UNFINISHED, ended_blocked=1.0, time_blocked_s=20.0),  # 5 blocked, saying so
    _row(relaxed_steps=7.0, min_clearance_m=0.2),  # 6 relaxed
    _row(min_clearance_m=-0.1, collided=1.0),  # 7 collision, reported
    np.full(len(FIELDS), np.nan),  # 8 failed: in no group
]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign")
    spec = campaign.prepare("turn90", seed=1, schemes=[LABEL])
    values = np.vstack(ROWS)
    results = Results(
        values={LABEL: values},
        timing={LABEL: np.zeros((len(ROWS), len(TIMING_FIELDS)))},
        errors=[],
        wall_s=1.0,
        executor="synthetic",
        workers=1,
        batch=1,
        tasks=1,
    )
    worst = write_worst_cases(spec, results, out, k=2)
    doc = document(spec, results, len(ROWS), worst, [])
    write_markdown(doc, out)
    return out, doc


def test_every_kind_that_occurs_has_its_group_worst_first(written):
    _, doc = written
    groups = doc["schemes"][LABEL]["worst_by_kind"]
    assert list(groups) == [
        "collision",
        "silent_collision",
        "stranded",
        "timed_out_moving",
        "blocked",
        "relaxed",
        "closest",
    ]
    variations = {kind: [w["variation"] for w in entries] for kind, entries in groups.items()}
    assert variations == {
        "collision": [1, 7],
        "silent_collision": [1],
        "stranded": [2, 3],
        "timed_out_moving": [4],
        "blocked": [5],
        "relaxed": [6],
        "closest": [1, 7],
    }
    assert (
        groups["stranded"][0]["outcome"] == "stranded"
        and groups["timed_out_moving"][0]["outcome"] == "timed_out_moving"
    )
    assert doc["schemes"][LABEL]["worst"] == groups["closest"]  # the lowest clearances, as before


def test_kinds_that_do_not_occur_have_no_group(tmp_path):
    spec = campaign.prepare("turn90", seed=1, schemes=[LABEL])
    values = np.vstack([_row(), _row(min_clearance_m=0.4)])
    results = Results(
        values={LABEL: values},
        timing={LABEL: np.zeros((2, len(TIMING_FIELDS)))},
        errors=[],
        wall_s=1.0,
        executor="synthetic",
        workers=1,
        batch=1,
        tasks=1,
    )
    assert list(write_worst_cases(spec, results, tmp_path, k=3)[LABEL]) == ["closest"]


def test_one_file_per_variation_that_reproduces_it(written):
    out, doc = written
    files = doc["outputs"]["worst_cases"]
    assert files == sorted(f"worst/msttr-multi-cbf_variation{i}.toml" for i in (1, 2, 3, 4, 5, 6, 7))
    header = (out / "worst/msttr-multi-cbf_variation1.toml").read_text().splitlines()[0]
    assert "collision 1 of 2" in header and "silent_collision 1 of 1" in header and "closest 1 of 2" in header
    sc = scenario_module.load(out / "worst/msttr-multi-cbf_variation2.toml")
    assert (scenario_module.model_name(sc), scenario_module.scheme_name(sc)) == ("msttr", "multi-cbf")


def test_campaign_md_lists_the_worst_cases_by_kind(written):
    out, _ = written
    text = (out / "campaign.md").read_text()
    section = text[text.index("## Worst cases") :]
    assert (
        section.index("Collisions")
        < section.index("Stranded")
        < section.index("Timed out while still moving")
        < section.index("Ended blocked")
        < section.index("Relaxed steps")
        < section.index("Closest")
    )
    stranded = section[section.index("Stranded") : section.index("Timed out")]
    assert "variation 2, stranded" in stranded and "30.0 m behind the reference" in stranded
    assert "[worst/msttr-multi-cbf_variation3.toml](worst/msttr-multi-cbf_variation3.toml)" in stranded
