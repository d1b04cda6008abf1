"""Smoke tests of `mcbf bench` (python/mcbf/bench/). No timing assertions: figures are for the table.

1. The comparison harness itself, on random QPs whose reference solution is computed here by a
   route independent of the solvers compared (CVXPY + Clarabel at tight tolerances): every
   solver's solution must agree with it, so a sign or layout mistake in how mcbf.bench hands a QP
   to DAQP, OSQP, proxsuite or quadprog fails here.
2. A reduced `mcbf bench` run through the CLI (a few hundred steps) with the mcbf-bench-step
   executable installed with the package (or $MCBF_BENCH_STEP; conftest.py); it checks the JSON
   keys of the report and that no step allocated.
3. The LCM latency probe against the real daemon in a private network namespace (root), with the
   real-time options: every state answered, the scheduling what was asked for.
"""

import json

import numpy as np
import pytest

from mcbf import bench


def random_qps(count, n, m, seed):
    """Strictly convex QPs with box bounds and one-sided and two-sided rows, feasible by construction
    (the rows hold at a random point z0 inside the box)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        M = rng.standard_normal((n, n))
        H = M @ M.T + n * np.eye(n)
        C = rng.standard_normal((m, n))
        z0 = rng.uniform(-0.5, 0.5, n)
        slack = rng.uniform(0.0, 1.0, m)
        u = C @ z0 + slack
        l = np.where(rng.random(m) < 0.5, -np.inf, C @ z0 - slack - 0.1)
        g = rng.standard_normal(n) * 5.0  # pushes the optimum onto some constraints
        out.append({"H": H, "g": g, "lb": -np.ones(n), "ub": np.ones(n), "C": C, "l": l, "u": u})
    return out


def kkt_solution(p):
    """The reference solution: CVXPY + Clarabel (an interior-point method, not one of the solvers compared)."""
    import cvxpy as cp

    n = len(p["g"])
    z = cp.Variable(n)
    cons = [z >= p["lb"], z <= p["ub"], p["C"] @ z <= p["u"]]
    fin = np.isfinite(p["l"])
    if fin.any():
        cons.append(p["C"][fin] @ z >= p["l"][fin])
    prob = cp.Problem(cp.Minimize(0.5 * cp.quad_form(z, cp.psd_wrap(p["H"])) + p["g"] @ z), cons)
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
    return np.array(z.value)


@pytest.mark.parametrize("n,m", [(3, 12), (15, 25)])
def test_solvers_agree_with_an_independent_solution(n, m):
    qps = random_qps(12, n, m, seed=n)
    for p in qps:
        p["x_mcbf"] = kkt_solution(p)  # the harness compares every solver with this field
    table = bench.compare_solvers(qps, mcbf_us=None, with_mcbf_wall=False)
    for name in ("daqp", "quadprog", "osqp", "proxsuite"):
        e = table[name]
        assert "error" not in e, e
        assert e["failed"] == 0, (name, e)
        assert e["agreement_max"] < 1e-5, (name, e["agreement_max"])
        assert e["wall"]["n"] == len(qps)


def test_percentiles_and_rel_diff():
    t = np.arange(1, 1001, dtype=float)
    p = bench.pct(t)
    assert p["p50"] == pytest.approx(500.5) and p["max"] == 1000 and 990 <= p["p99"] <= 991
    assert bench.rel_diff([1.0, 2.0], np.array([1.0, 2.5])) == pytest.approx(0.5 / 2.5)
    assert bench.rel_diff([0.0], np.array([1e-3])) == pytest.approx(1e-3)  # absolute below 1


def test_missed_targets_are_reported_not_raised():
    """Every target missed, the LCM ones (margins with a limit of 0) too: each says MISSED and by how
    much, in its own unit for a margin; nothing divides by the limit."""
    daemon = {"latency_us": {"p50": 900.0, "p999": 9000.0}, "daemon_step_us": {"p50": 20.0, "p999": 300.0}}
    echo = {"latency_us": {"p50": 100.0, "p999": 1000.0}}
    result = {
        "full_step_us": {"p50": 10.0, "p999": 100.0},
        "ratios": {"cvxpy_dpp_over_full_step": 100.0},
        "allocations_per_step": 3,
        "mpc_qp_us": {"mcbf": {"p50": 8.0}, "daqp": {"p50": 4.0}},
        "safety_qp_us": {"mcbf": {"p50": 2.0}, "daqp": {"p50": 1.0}},
        "lcm_latency": {"conditions": {"quiet_rt": daemon, "quiet_echo_rt": echo}},
    }
    lines = bench.targets(result)
    assert len(lines) == 7 and all(line.startswith("MISSED") for line in lines), lines
    assert "10.00 x (target <= 3.0 x, 3.33x over)" in lines[0]
    lcm = [line for line in lines if "LCM round trip p50" in line]
    assert lcm and "(target <= 0.0 µs, 760.00 µs over)" in lcm[0], lcm  # 900 - (100 + 20 + 20)


def test_reduced_bench_run_produces_the_json(tmp_path, bench_step_exe):
    exe = bench_step_exe  # installed with the package (conftest.py beside this file): missing is a failure
    from mcbf import cli

    out, md = tmp_path / "bench.json", tmp_path / "bench.md"
    rc = cli.main(
        [
            "bench",
            "--exe",
            exe,
            "--steps",
            "300",
            "--cvxpy-steps",
            "4",
            "--qp-instances",
            "30",
            "--no-latency",
            "--json",
            str(out),
            "--md",
            str(md),
        ]
    )
    assert rc == 0
    r = json.loads(out.read_text())
    for key in (
        "machine",
        "date",
        "full_step_us",
        "allocations_per_step",
        "mpc_qp_us",
        "safety_qp_us",
        "cvxpy_step_ms",
        "ratios",
        "sim_s",
    ):
        assert key in r, key
    assert set(r["full_step_us"]) >= {"p50", "p99", "p999", "max"}
    assert r["allocations_per_step"] == 0
    for kind in ("mpc_qp_us", "safety_qp_us"):
        assert {"mcbf", "daqp", "quadprog", "osqp", "proxsuite"} <= set(r[kind])
        assert r[kind]["daqp"]["agreement_max"] < 1e-6  # same instances, same answer
    assert set(r["cvxpy_step_ms"]) >= {"dpp", "rebuilt"} and r["cvxpy_step_ms"]["dpp"]["p50"] > 0
    assert set(r["sim_s"]) == {"turn90", "cluttered"}
    assert "full controller step" in md.read_text()
    for load in r["full_step_by_load"].values():  # every step is counted as with or without look-ahead
        assert load["lookahead_steps"] <= load["steps"] * len(load["repeats_us"])
        assert (load["lookahead_steps"] > 0) == (load["lookahead_samples"] > 0)
    # Its path is obstructed, so it looks ahead: after the command by default (plan(), timed apart),
    # inside the step with detour.deferred = false.
    loads = r["full_step_by_load"]
    assert loads["cluttered"]["deferred"] and loads["cluttered"]["lookahead_steps"] == 0
    assert loads["cluttered"]["plan_calls"] > 0
    assert not loads["cluttered inline"]["deferred"] and loads["cluttered inline"]["lookahead_steps"] > 0


@pytest.mark.netns
def test_latency_probe_against_the_daemon_with_real_time_options():
    from mcbf.bench import latency

    why = latency.unavailable()
    if why:
        pytest.skip(why)
    doc = latency.measure("turn90", samples=300, options=True, warmup=20)
    assert doc["lost"] == 0 and doc["samples"] == 300
    q = doc["latency_us"]
    assert 0 < q["p50"] <= q["p99"] <= q["p999"] <= q["max"]
    # The daemon's own step is part of the round trip.
    assert doc["daemon_step_us"]["p50"] < q["p50"]
    assert doc["probe"].startswith(f"SCHED_FIFO {latency.PROBE_PRIORITY}, cpu ")
    assert "memory locked" in doc["probe"]
    assert (
        latency.headline({"conditions": {f"{k}_{latency.HEADLINE}": doc for k in ("quiet", "loaded")}})["loaded"][
            "p999"
        ]
        == q["p999"]
    )
    # The floor: the echo answers every state, with no control work (its diagnostics say 0 µs of step),
    # and faster than the daemon at the median.
    echo = latency.measure("cluttered", samples=300, options=True, warmup=20, responder="echo")
    assert echo["lost"] == 0 and echo["samples"] == 300 and echo["responder"] == "echo"
    assert echo["daemon_step_us"]["max"] == 0
    daemon = latency.measure("cluttered", samples=300, options=True, warmup=20)
    assert daemon["lost"] == 0 and daemon["responder"] == "daemon"
    assert echo["latency_us"]["p50"] < daemon["latency_us"]["p50"]
    bounds = latency.against_floor({"conditions": {"quiet_rt": daemon, "quiet_echo_rt": echo}})["quiet"]
    assert bounds["p50_bound"] == echo["latency_us"]["p50"] + daemon["daemon_step_us"]["p50"] + 20.0


def test_the_daemon_refuses_real_time_options_it_cannot_apply():
    import subprocess

    from mcbf.bench import latency

    try:
        controller, _ = latency.apps()
    except FileNotFoundError as e:
        pytest.skip(str(e))
    r = subprocess.run(
        [str(controller), "--scenario", "turn90", "--rt-priority", "200"], capture_output=True, text=True, timeout=30
    )
    assert r.returncode == 2 and "--rt-priority = 200: expected 1..99" in r.stderr
    r = subprocess.run(
        [str(controller), "--scenario", "turn90", "--cpu", "4096", "--lcm-url", "memq://"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert r.returncode == 3 and "--cpu = 4096" in r.stderr


def test_the_step_loop_answers_help_and_refuses_unknown_options(bench_step_exe):
    """--help prints the usage and runs nothing; a mistyped option is refused instead of starting a
    full benchmark with the defaults."""
    import subprocess

    r = subprocess.run([bench_step_exe, "--help"], capture_output=True, text=True, timeout=10)
    assert r.returncode == 0 and r.stdout.startswith("usage: mcbf-bench-step")
    r = subprocess.run([bench_step_exe, "--step", "10"], capture_output=True, text=True, timeout=10)
    assert r.returncode == 2 and "--step: unknown option" in r.stderr
    r = subprocess.run([bench_step_exe, "--steps"], capture_output=True, text=True, timeout=10)
    assert r.returncode == 2 and "--steps: missing value" in r.stderr
