"""A controller that dies leaves the vehicle braking to a stop, not carrying out its last command.

In a private network namespace: `mcbf-plant --mode realtime` (turn90, at twice the wall clock) and a
real `mcbf-controller`; the controller is killed (SIGKILL) 2 s into the run. The plant's command guard
must then brake the vehicle by the last command's stop (the backup manoeuvre the filter verified: the
jerk-limited stop) once that command lapses, a control period and two sub-steps after the state it
answered, and hold it at rest: its true speed, read from its trajectory channel, falls without
reversing to 0 and stays there. With the guard off (--command-timeout 0) the same kill leaves the
vehicle driving on: the test can tell the two apart. And a controller started again after the kill
takes over from where the vehicle stands: no relaxed step, the run finishes, no contact.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
from pathlib import Path

import pytest

pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")

from lcm_netns import apps, run_controller_script
from mcbf import scenario as scenario_module

SCRIPT = r"""
import signal
from mcbf.lcmtypes import trajectory_t
plant_bin, timeout = sys.argv[3], sys.argv[4]
samples = []  # (simulated time [s], v) of every sub-step of the truth
def on_trajectory(channel, data):
    m = trajectory_t.decode(data)
    for i in range(m.num_samples):
        samples.append((m.sample_utime[i], m.x[i][2]))
lc.subscribe("MCBF_PLANT_TRAJECTORY", on_trajectory)
plant = subprocess.Popen([plant_bin, "--scenario", scenario_path, "--mode", "realtime", "--speed", "2",
                          "--command-timeout", timeout], stderr=subprocess.PIPE, text=True)
ctl = start_controller()
spin(2.0)
ctl.send_signal(signal.SIGKILL)
ctl.wait(5)
killed_at = max(u for u, _ in samples)
spin(4.0)
plant.terminate()
plant_err = plant.communicate(timeout=10)[1]
t0 = min(u for u, _ in samples)
print(json.dumps({"killed_at": (killed_at - t0) / 1e6, "t": [(u - t0) / 1e6 for u, _ in samples],
                  "v": [v for _, v in samples], "plant_stderr": plant_err[-3000:]}))
"""


def run(tmp_path, timeout: str) -> dict:
    return run_controller_script(
        SCRIPT, tmp_path, scenario_module.path_of("turn90"), str(apps()["mcbf-plant"]), timeout, timeout=90
    )


def test_a_dead_controller_leaves_the_vehicle_braking_to_a_stop(tmp_path):
    res = run(tmp_path, "-1")
    t, v, killed = res["t"], res["v"], res["killed_at"]
    assert "braking by its stop" in res["plant_stderr"], res["plant_stderr"]
    before = [s for s, u in zip(v, t) if u <= killed]
    assert before and before[-1] > 1.0, "the vehicle was not driving when the controller died"
    after = [s for s, u in zip(v, t) if u > killed]
    assert after, "no samples after the kill"
    assert min(after) >= -0.01, "the stop reversed"
    assert after[-1] <= 0.05, f"still moving at {after[-1]:.3f} m/s {t[-1] - killed:.1f} s after the kill"
    # The last command may still act for a period and two sub-steps, and the stop then releases any
    # acceleration within the jerk bound: at most a_max (0.22 s) + a_max² / (2 J_max) = 0.42 m/s more.
    assert max(after) <= before[-1] + 0.42
    # From 4 m/s at a_max = 1 m/s², jerk-limited: at rest within 5 s of braking (measured: 4.3 s).
    stopped = [u for s, u in zip(v, t) if u > killed and s <= 0.05]
    assert stopped and stopped[0] - killed <= 0.22 + 5.0


def test_without_the_guard_the_last_command_stays_applied(tmp_path):
    res = run(tmp_path, "0")
    after = [s for s, u in zip(res["v"], res["t"]) if u > res["killed_at"]]
    assert "braking by its stop" not in res["plant_stderr"]
    assert after and after[-1] > 0.5, json.dumps(after[-5:])


def _controller_kills():
    """tools/controller_kills.py as a module: the session the test runs is the tool's."""
    path = Path(__file__).resolve().parents[3] / "tools" / "controller_kills.py"
    spec = importlib.util.spec_from_file_location("mcbf_tools_controller_kills", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_controller_restarted_after_a_kill_takes_over_and_the_run_finishes(tmp_path):
    """turn90 in real time at twice the wall clock, with the command delay a real-time deployment
    declares (docs/lcm.md): the controller SIGKILLed at 3 s (driving at 4 m/s toward the turn) and a new
    one started 2 s later, as tools/controller_kills.py runs and judges it. The vehicle brakes by the
    lapsed command's stop meanwhile, v never below zero; the new controller takes over from where it
    stands without a relaxed step and the run finishes, no body's box ever touching an obstacle."""
    apps()  # skips without the apps or lcm-logger
    kills = _controller_kills()
    path = kills.prepared_scenario("turn90", 0.03, 32.0, tmp_path)
    row = kills.one_run(argparse.Namespace(speed=2.0), "turn90", path, 3.0, 2.0)
    assert "error" not in row, row
    assert row["braked_by_its_stop"], row
    assert row["least_speed_in_gap"] >= -0.01, row
    assert row["speed_at_restart"] < 3.0, row  # it braked in the gap (from 4 m/s)
    assert sum(row["statuses_after_restart"].values()) > 50, row  # the new controller took over
    assert row["relaxed_after_restart"] == 0, row
    assert row["end"] == "finished", row
    assert not row["contact"] and row["least_clearance_m"] > 0.0, row
