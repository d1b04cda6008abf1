"""Smoke test of the soak (tools/bench/soak.cpp, `mcbf soak`): a short run (20,000 steps, about a
second) with the fault rates raised, checked twice — by the invariants the executable counts
itself (JSON) and, independently, from its per-step trace (CSV): every injected non-finite state
or time got invalid_state, the good step after an invalid_state step is not invalid_state,
invalid obstacles and more than 32 obstacles got their statuses (or a more severe one), the status
histogram matches the JSON's. No timing assertion: figures are for the README.

Runs the mcbf-soak executable installed with the package (or $MCBF_SOAK; conftest.py).
"""

import csv
import json
import subprocess
from collections import Counter

import pytest

from mcbf import bench

STATUS = {
    "ok": 0,
    "mpc_fallback": 1,
    "relaxed": 2,
    "invalid_obstacle": 3,
    "too_many_obstacles": 4,
    "filter_failure": 5,
    "invalid_state": 6,
    "stale_state": 7,
    "blocked": 8,
    "backup": 9,
    "waiting": 10,
}
#: Least to most severe (mcbf::severity): the codes are wire values, not an order.
SEVERITY = [
    "ok",
    "backup",
    "blocked",
    "mpc_fallback",
    "relaxed",
    "invalid_obstacle",
    "too_many_obstacles",
    "filter_failure",
    "invalid_state",
    "waiting",
    "stale_state",
]
RANK = {STATUS[name]: rank for rank, name in enumerate(SEVERITY)}
BAD_STATE, BAD_TIME, BAD_OBSTACLE, OVERFLOW, JITTER, EPISODE_START = 1, 2, 4, 8, 16, 32
RAISED = ["--p-bad-state", "0.01", "--p-bad-time", "0.002", "--p-invalid-obstacle", "0.01", "--p-overflow", "0.003"]


@pytest.fixture(scope="module")
def exe(soak_exe):
    """mcbf-soak, installed with the package (conftest.py beside this file): missing is a failure."""
    return soak_exe


def _run(exe, tmp_path, steps, seed, extra=()):
    out, trace = tmp_path / f"soak{seed}.json", tmp_path / f"trace{seed}.csv"
    proc = subprocess.run(
        [
            exe,
            "--scenarios",
            str(bench.scenario_dir()),
            "--steps",
            str(steps),
            "--seed",
            str(seed),
            "--json",
            str(out),
            "--trace",
            str(trace),
            *extra,
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode in (0, 1), proc.stderr
    with trace.open() as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    return proc.returncode, json.loads(out.read_text()), rows


@pytest.fixture(scope="module")
def soak_run(exe, tmp_path_factory):
    return _run(exe, tmp_path_factory.mktemp("soak"), 20000, 11, RAISED)


def test_invariants_counted_by_the_soak(soak_run):
    rc, r, _ = soak_run
    assert r["steps"] == r["steps_requested"] == 20000 and r["exception"] is None
    assert r["allocations"] == r["allocations_in_step"] == r["allocations_in_reset"] == 0
    assert r["non_finite_commands"] == 0
    assert r["bound_violations"] == 0, r["first_bound_violation"]
    assert r["checks"]["bad_state_not_flagged"] == 0 and r["checks"]["good_state_flagged_invalid"] == 0
    assert r["checks"]["recovery_failures"] == 0
    assert r["checks"]["bad_obstacle_not_flagged"] == 0 and r["checks"]["overflow_not_flagged"] == 0
    assert set(r["status_counts"]) == set(STATUS)
    assert r["episodes"]["started"] > 2  # episodes ended and the controller was reset
    assert (rc == 0) == r["ok"]


def test_trace_shows_every_fault_flagged_and_recovered(soak_run):
    _, r, rows = soak_run
    assert [int(x["step"]) for x in rows] == list(range(20000))  # every step returned
    status = [int(x["status"]) for x in rows]
    inj = [int(x["injected"]) for x in rows]
    hist = Counter(status)
    assert {name: hist.get(code, 0) for name, code in STATUS.items()} == r["status_counts"]

    bad = [bool(f & (BAD_STATE | BAD_TIME)) for f in inj]
    assert sum(bad) >= 100  # exercised
    for i, b in enumerate(bad):
        assert (status[i] == STATUS["invalid_state"]) == b, (i, status[i], inj[i])
    # Recovery: after an invalid_state step, a good state gets a real answer at once.
    pairs = [i for i in range(len(rows) - 1) if status[i] == STATUS["invalid_state"] and not bad[i + 1]]
    assert len(pairs) >= 50
    assert all(status[i + 1] != STATUS["invalid_state"] for i in pairs)

    obstacle = [i for i, f in enumerate(inj) if f & BAD_OBSTACLE and not bad[i]]
    overflow = [i for i, f in enumerate(inj) if f & OVERFLOW and not bad[i]]
    assert len(obstacle) >= 50 and len(overflow) >= 20
    assert all(RANK[status[i]] >= RANK[STATUS["invalid_obstacle"]] for i in obstacle)
    assert all(RANK[status[i]] >= RANK[STATUS["too_many_obstacles"]] for i in overflow)
    # The overflow flag is what the handed list held: more than 32 valid obstacles.
    assert all((int(x["valid"]) > 32) == bool(int(x["injected"]) & OVERFLOW) for x in rows)
    # Episodes: numbered in order, each starts with the flag, from the reset controller.
    ep = [int(x["episode"]) for x in rows]
    starts = [i for i in range(len(rows)) if inj[i] & EPISODE_START]
    assert starts[0] == 0 and ep[-1] == len(starts) - 1 == r["episodes"]["started"] - 1
    assert all(ep[i] == ep[i - 1] + (1 if i in set(starts) else 0) for i in range(1, len(rows)))


def test_same_seed_same_run_other_seed_other_run(exe, tmp_path):
    def statuses(k, seed):
        d = tmp_path / str(k)
        d.mkdir()
        _, _, rows = _run(exe, d, 3000, seed, RAISED)
        return [(x["status"], x["injected"], x["handed"], x["clearance"]) for x in rows]

    a = statuses(0, 5)
    assert statuses(1, 5) == a
    assert statuses(2, 6) != a


@pytest.mark.parametrize(
    "args,word",
    [
        (["--steps", "0"], "--steps"),
        (["--model", "tricycle"], "--model"),
        (["--p-bad-state", "2"], "--p-bad-state"),
        (["--bogus", "1"], "--bogus"),
    ],
)
def test_bad_arguments_are_refused(exe, args, word):
    proc = subprocess.run([exe, *args], capture_output=True, text=True)
    assert proc.returncode == 2 and word in proc.stderr


def test_cli_runs_it_and_prints_the_table(exe, tmp_path):
    from mcbf import cli

    out, md = tmp_path / "soak.json", tmp_path / "soak.md"
    rc = cli.main(["soak", "--exe", exe, "--steps", "2000", "--no-pin", "--json", str(out), "--md", str(md)])
    r = json.loads(out.read_text())
    assert rc in (0, 1) and (rc == 0) == r["ok"] and r["steps"] == 2000
    text = md.read_text()
    assert "heap allocations" in text and "recovery" in text and r["command"].startswith("mcbf soak")
