"""mcbf-plant + mcbf-controller + Debian's lcm-logger over UDP multicast, inside a private network
namespace made by each test (lcm_netns.py): no packet can leave this machine. Skipped, with the
reason, where unshare is not permitted or the apps are not built.

- turn90 in lock-step through `mcbf lcm-demo`: the report rebuilt from the log matches the in-process run
  (mcbf.simulation.simulate): the same collision outcome, barrier minima equal to 1e-6, the same number of
  control steps and sub-step samples.
- faults against the real mcbf-controller binary, with a Python stand-in for the plant: the state stream
  stops → fail-safe commands within the timeout, repeated at the period; a malformed message → counted,
  the controller still answers; obstacles with NaN → rejected; the plant restarts → control resumes.
- a realistic world ([plant], [sensing], [actuation]) and obstacles declaring their own errors: the
  lock-step run over UDP is the in-process one.
"""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")

from lcm_netns import apps as _apps
from lcm_netns import run_controller_script, run_in_netns, run_lcm_demo
from mcbf import scenario as scenario_module
from mcbf.lcm.demo import DEBIAN_LCM_LOGGER

pytestmark = pytest.mark.netns  # every test here makes a private network namespace (lcm_netns.py)


def test_turn90_lockstep_over_udp_matches_the_in_process_run(tmp_path):
    _apps()
    out = tmp_path / "demo"
    run_lcm_demo("turn90", out)
    assert (out / "lcm.log").stat().st_size > 0
    assert (out / "report.md").is_file()
    doc = json.loads((out / "summary.json").read_text())
    got = doc["runs"][0]

    from mcbf.run import load_runs
    from mcbf.simulation import simulate

    want_run = simulate("turn90")
    from mcbf import metrics

    want = metrics.summarize(want_run)
    log_run = load_runs(out)[0]

    # The apps' own account first: a fail-safe answer to a state explains any difference below. (The
    # watchdog's fail-safe commands before the first state are the plant's --wait-for-controller.)
    stderr = {name: (out / f"{name}.stderr").read_text() for name in ("mcbf-controller", "mcbf-plant")}
    context = "\n".join(f"{name}: {text.strip()}" for name, text in stderr.items())
    assert " 0 stale-obstacle, 0 rejected, 0 restarts" in stderr["mcbf-controller"], context
    # Both apps say at start-up what covers the vehicle: turn90's points (the paper's tractor disc).
    covering = "covering points ([[safety.points]]): tractor 1 disc of rho 3.6 m over its box (3.4 m ahead"
    assert f"mcbf-controller: {covering}" in stderr["mcbf-controller"], context
    assert f"mcbf-plant: turn90: {covering}" in stderr["mcbf-plant"], context
    assert got["collided"] == want["collided"]
    assert got["control_steps"] == want["control_steps"]
    assert len(log_run.t) == len(want_run.t), "every sub-step sample must be in the log"
    np.testing.assert_array_equal(log_run.status, want_run.status, err_msg=context)
    assert set(got["min_barrier"]) == set(want["min_barrier"])
    for name, value in want["min_barrier"].items():
        assert got["min_barrier"][name] == pytest.approx(value, abs=1e-6), name
    for body in ("tractor", "trailer"):
        assert got["min_clearance_m"][body] == pytest.approx(want["min_clearance_m"][body], abs=1e-6)
    np.testing.assert_allclose(log_run.t, want_run.t, atol=1e-9)
    np.testing.assert_allclose(log_run.x, want_run.x, atol=1e-6)
    np.testing.assert_allclose(log_run.u_safe, want_run.u_safe, atol=1e-6)
    assert doc["lcm"]["latency_us"]["count"] == want["control_steps"]
    assert doc["lcm"]["rejected_messages"] == 0

    # `mcbf log` on the same file (no network needed to read a log) writes the same summary.
    from mcbf.cli import main

    assert main(["log", str(out / "lcm.log"), "--out", str(tmp_path / "again")]) == 0
    again = json.loads((tmp_path / "again" / "summary.json").read_text())["runs"][0]
    assert again["min_barrier"] == got["min_barrier"] and again["control_steps"] == got["control_steps"]
    assert (tmp_path / "again" / "report.md").is_file()


def test_lockstep_plant_waits_for_the_controller_then_gives_up(tmp_path):
    """Without a controller the lock-step plant sends no state (the first one would meet a controller
    still joining the group: once in CI it saw the state but not the obstacles before it, and answered
    with the fail-safe), and says after --wait-for-controller what it waited for."""
    apps = _apps()
    log = tmp_path / "alone.log"
    script = (
        f"{shlex.quote(DEBIAN_LCM_LOGGER)} -f -q {shlex.quote(str(log))} & sleep 0.3; "
        f"{shlex.quote(str(apps['mcbf-plant']))} --scenario {shlex.quote(str(scenario_module.path_of('turn90')))} "
        "--mode lockstep --wait-for-controller 0.4; status=$?; sleep 0.2; kill -INT $!; wait $!; exit $status"
    )
    r = run_in_netns(["sh", "-c", script], timeout=60)
    assert r.returncode == 3, r.stderr
    assert "no command on MCBF_COMMAND within 0.4 s (--wait-for-controller)" in r.stderr, r.stderr
    from mcbf.lcm.log import read_log

    assert log.is_file(), "the logger never started"
    channels = set(read_log(log).channel_counts) if log.stat().st_size else set()
    assert "MCBF_STATE" not in channels and "MCBF_OBSTACLES" not in channels, channels


FAULT_SCRIPT = r"""
TIMEOUT = 0.3
got = []  # (arrival, kind, msg)
lc.subscribe("MCBF_COMMAND", lambda ch, d: got.append((time.monotonic(), "c", command_t.decode(d))))
lc.subscribe("MCBF_DIAGNOSTICS", lambda ch, d: got.append((time.monotonic(), "d", diagnostics_t.decode(d))))
proc = start_controller("--timeout", str(TIMEOUT))

def obstacles(utime, nan=False):
    lc.publish("MCBF_OBSTACLES", obstacles_bytes(utime, (lambda m: m.x.__setitem__(0, float("nan"))) if nan else None))

def state(seq, utime):
    lc.publish("MCBF_STATE", state_bytes(seq, utime))

def answers(since, seq=None):
    return [m for (t, k, m) in got if t >= since and k == "c" and (seq is None or m.state_seq == seq)]

def last_diag():
    return [m for (t, k, m) in got if k == "d"][-1]

res = {}
# The daemon comes up: wait for its first (watchdog) command, so it is subscribed.
t_start = time.monotonic()
while not got and time.monotonic() - t_start < 10:
    spin(0.05)
res["up"] = bool(got)
# 1. normal control, 10 states.
t = time.monotonic()
for k in range(10):
    obstacles(k * 200000); state(k, k * 200000); t_last = time.monotonic(); spin(0.03)
# 2. the state stream stops (t_last: the last state was published).
spin(1.0)
res["answered"] = sorted({m.state_seq for m in answers(t) if m.state_seq >= 0})
res["normal_status"] = sorted({m.status_text for m in answers(t) if m.state_seq >= 0})
stale = [(a, m) for (a, k, m) in got if a >= t_last and k == "c" and m.state_seq == -1]
res["stale_count"] = len(stale)
res["first_stale_after"] = (stale[0][0] - t_last) if stale else None
res["stale_intervals"] = [stale[i][0] - stale[i - 1][0] for i in range(1, len(stale))]
res["stale_status"] = sorted({m.status_text for _, m in stale})
# 3. a malformed message, then a valid state: counted, still answered.
rej0 = last_diag().rejected_messages
lc.publish("MCBF_STATE", b"\x01\x02\x03 not an lcm message")
t = time.monotonic()
obstacles(2200000); state(11, 2200000); spin(0.2)
res["after_malformed_answered"] = [m.state_seq for m in answers(t, 11)]
res["rejected_after_malformed"] = last_diag().rejected_messages - rej0
res["alive_after_malformed"] = proc.poll() is None
# 4. obstacles with a NaN: rejected.
rej1 = last_diag().rejected_messages
obstacles(2400000, nan=True); state(12, 2400000); spin(0.2)
res["rejected_after_nan"] = last_diag().rejected_messages - rej1
res["nan_reason"] = last_diag().last_rejection
res["nan_state_answered"] = [m.status_text for m in answers(0, 12)]
# 5. the plant restarts (seq, utime from 0) after a silence: control resumes.
spin(0.6)
t = time.monotonic()
obstacles(0); state(0, 0); spin(0.2)
obstacles(200000); state(1, 200000); spin(0.2)
res["after_restart"] = [(m.state_seq, m.status_text) for m in answers(t) if m.state_seq >= 0]
res["alive_at_end"] = proc.poll() is None
finish(proc, res)
"""


def test_controller_faults_over_udp(tmp_path):
    res = run_controller_script(FAULT_SCRIPT, tmp_path, scenario_module.path_of("turn90"))
    assert res["up"]
    assert res["answered"] == list(range(10))
    assert "stale_state" not in res["normal_status"]
    # Watchdog: fail-safe within the timeout (0.3 s; + the daemon's wake-up and delivery), then at the period.
    assert res["stale_count"] >= 3
    assert 0.3 <= res["first_stale_after"] <= 0.3 + 0.1, res["first_stale_after"]
    assert res["stale_status"] == ["stale_state"]
    assert np.median(res["stale_intervals"]) == pytest.approx(0.2, abs=0.03)
    # Malformed message: counted, the controller alive and answering.
    assert res["rejected_after_malformed"] == 1
    assert res["alive_after_malformed"]
    assert res["after_malformed_answered"] == [11]
    # NaN obstacles: rejected (the state is still answered, with the previous obstacles).
    assert res["rejected_after_nan"] == 1
    assert res["nan_reason"] == "obstacles: non_finite: x[0] = nan: expected a finite number"
    assert res["nan_state_answered"] and "stale_state" not in res["nan_state_answered"]
    # Restart: both states answered normally again.
    assert [s for s, _ in res["after_restart"]] == [0, 1]
    assert all(status != "stale_state" for _, status in res["after_restart"])
    assert "restarted" in res["stderr"] or "resumed" in res["stderr"]
    assert res["alive_at_end"] and res["exit_status"] == 0


def test_lcm_demo_without_a_multicast_route_says_what_to_do(tmp_path):
    """On a machine without a route for 239.0.0.0/8, lcm-logger only prints "Couldn't initialize LCM!":
    `mcbf lcm-demo` must say which route is missing and how to add one, before starting anything."""
    _apps()
    mcbf = Path(sys.executable).parent / "mcbf"
    r = run_in_netns(
        [str(mcbf), "lcm-demo", "turn90", "--out", str(tmp_path / "demo")], timeout=60, multicast_route=False
    )
    assert r.returncode == 2, (r.returncode, r.stderr)
    message = r.stderr.strip().splitlines()[-1]
    for words in (
        "mcbf lcm-demo:",
        "udpm://239.255.76.67:7667?ttl=0",
        "route",
        "239.255.76.67",
        "ip route add 239.0.0.0/8 dev lo",
    ):
        assert words in message, (words, message)
    assert not (tmp_path / "demo" / "lcm.log").exists()  # nothing was started


def test_a_realistic_world_over_udp_is_the_in_process_one(tmp_path):
    """mcbf-plant simulates the same world as the in-process simulator: its [plant] vehicle, noisy and
    late measurements ([sensing], seeded) and late commands ([actuation]); lock-step, the two agree."""
    _apps()
    from mcbf import scenario as scenario_module
    from mcbf.run import load_runs
    from mcbf.simulation import simulate

    overrides = {
        "plant.l2": 6.0,
        "sensing.state_noise.x1": 0.1,
        "sensing.state_noise.theta": 0.02,
        "sensing.obstacle_position_noise": 0.2,
        "sensing.delay": 0.05,
        "actuation.delay": 0.1,
        "actuation.lag": 0.05,
        "simulation.seed": 7,
        "simulation.duration": 12.0,
    }
    path = tmp_path / "realistic.toml"
    path.write_text(scenario_module.to_toml(scenario_module.load("turn90", overrides)))
    out = tmp_path / "demo"
    run_lcm_demo(str(path), out)
    want = simulate(str(path))
    got = load_runs(out)[0]
    assert want.uncertainty_exceeded.any()  # undeclared: the controller said so, over LCM too
    np.testing.assert_allclose(got.t, want.t, atol=1e-9)
    np.testing.assert_allclose(got.x, want.x, atol=1e-6)
    np.testing.assert_allclose(got.clearance, want.clearance, atol=1e-6)
    np.testing.assert_array_equal(got.uncertainty_exceeded, want.uncertainty_exceeded[~want.dropped])


def test_each_obstacles_declared_error_reaches_the_controller_over_udp(tmp_path):
    """turn90 with one obstacle declaring its position error and the other its radius error: mcbf-plant
    sends them with each obstacle, mcbf-controller filters with them, and the log is read back with them.
    Lock-step, the run is the in-process one with the errors, which is not the one without (so a run
    that lost them on the wire would fail here)."""
    _apps()
    from mcbf import metrics
    from mcbf.run import load_runs
    from mcbf.simulation import simulate

    declared = {"obstacles[0].position_error": 0.5, "obstacles[1].radius_error": 0.3, "simulation.duration": 12.0}
    path = tmp_path / "declared.toml"
    path.write_text(scenario_module.to_toml(scenario_module.load("turn90", declared)))
    out = tmp_path / "demo"
    run_lcm_demo(str(path), out)
    want = simulate(str(path))
    undeclared = simulate("turn90", overrides={"simulation.duration": 12.0})
    got = load_runs(out)[0]
    np.testing.assert_array_equal(got.obstacle_errors, [[0.5, -1.0], [-1.0, 0.3]])
    np.testing.assert_array_equal(want.obstacle_errors, [[0.5, -1.0], [-1.0, 0.3]])
    np.testing.assert_allclose(got.t, want.t, atol=1e-9)
    np.testing.assert_allclose(got.x, want.x, atol=1e-6)
    closest = {
        name: metrics.summarize(run)["min_clearance_m"]["tractor"]
        for name, run in (("lcm", got), ("declared", want), ("undeclared", undeclared))
    }
    assert closest["lcm"] == pytest.approx(closest["declared"], abs=1e-6), closest
    assert abs(closest["declared"] - closest["undeclared"]) > 0.1, closest
