#!/usr/bin/env python3
"""A real-time LCM session per run, the controller killed (SIGKILL) at a random moment and restarted after a
random gap: does the vehicle stop along its committed stop, and does the restarted controller take over?

    .venv/bin/python tools/controller_kills.py [--scenarios turn90,cluttered,semi_gate] [--kills 10]
                                              [--seed 1] [--speed 2] [--delay 0.03] [--workers 2]

Each run is `mcbf-plant --mode realtime` and `mcbf-controller` in a private network namespace of its own
(unshare -n, multicast routed to loopback: no packet leaves the machine), the scenario with the command
delay a real-time deployment declares ([safety.uncertainty] delay, docs/lcm.md) and a duration long enough
for the gap. Judged on the plant's trajectory channel (every sub-step of the truth) and the commands:
- contact: either body's box touching an obstacle at any sub-step (exact geometry);
- the stop: the plant braked by the lapsed command's stop (its stderr); the least speed in the gap, and
  in the whole run (where the realtime goal stop may undershoot zero: the time it happens is kept);
- the restarted controller: its statuses (relaxed ones are the guarantee suspended), and how the run
  ended (finished, blocked, or neither) by its last diagnostics.
Prints one row per run and a summary; `--json FILE` keeps them.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shlex
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

URL = "udpm://239.255.76.67:7667?ttl=0"
NETNS_SETUP = "ip link set lo up && ip route add 239.0.0.0/8 dev lo"
# When the vehicle reaches the end of each course undisturbed at its speed [s]: the kills fall before.
FINISH = {"turn90": 21.0, "cluttered": 60.0, "semi_gate": 33.0, "semi": 33.0}

SESSION = r"""
import json, signal, subprocess, sys, time
import lcm
from mcbf.lcmtypes import command_t, diagnostics_t, trajectory_t
plant_bin, ctl_bin, scenario, speed, kill_at, gap = sys.argv[1:7]
speed, kill_at, gap = float(speed), float(kill_at), float(gap)
lc = lcm.LCM()
samples, commands, diagnostics = [], [], []
def on_trajectory(channel, data):
    m = trajectory_t.decode(data)
    for i in range(m.num_samples):
        samples.append((m.sample_utime[i], list(m.x[i])))
def on_command(channel, data):
    m = command_t.decode(data)
    commands.append((m.utime, m.state_utime, m.status_text))
def on_diagnostics(channel, data):
    m = diagnostics_t.decode(data)
    diagnostics.append((m.state_utime, int(m.finished), int(m.blocked)))
lc.subscribe("MCBF_PLANT_TRAJECTORY", on_trajectory)
lc.subscribe("MCBF_COMMAND", on_command)
lc.subscribe("MCBF_DIAGNOSTICS", on_diagnostics)
def spin(seconds):
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        lc.handle_timeout(max(1, int(left * 1000)))
def controller():
    return subprocess.Popen([ctl_bin, "--scenario", scenario], stderr=subprocess.DEVNULL)
plant = subprocess.Popen([plant_bin, "--scenario", scenario, "--mode", "realtime", "--speed", str(speed)],
                         stderr=subprocess.PIPE, text=True)
ctl = controller()
while not samples and plant.poll() is None:
    spin(0.05)
t0 = samples[0][0] if samples else 0
while plant.poll() is None and (samples[-1][0] - t0) / 1e6 < kill_at:
    spin(0.01)
ctl.send_signal(signal.SIGKILL)
ctl.wait(5)
killed = (samples[-1][0] - t0) / 1e6
while plant.poll() is None and (samples[-1][0] - t0) / 1e6 < killed + gap:
    spin(0.01)
restarted = (samples[-1][0] - t0) / 1e6
ctl = controller()
while plant.poll() is None:
    spin(0.1)
spin(0.3)
ctl.terminate()
ctl.wait(5)
err = plant.communicate(timeout=10)[1]
print(json.dumps({"t0": t0, "killed": killed, "restarted": restarted, "samples": samples, "commands": commands,
                  "diagnostics": diagnostics, "plant_stderr": err[-2000:]}))
"""


def prepared_scenario(name: str, delay: float, duration: float, directory: Path) -> Path:
    """The scenario as a TOML file with this declared command delay and duration."""
    from mcbf import scenario as scenario_module

    s = scenario_module.load(name, {"simulation.duration": duration, "safety.uncertainty.delay": delay})
    path = directory / f"{name}.toml"
    path.write_text(s.to_toml())
    return path


def judge(name: str, path: Path, record: dict) -> dict:
    from mcbf import _core
    from mcbf import scenario as scenario_module

    s = scenario_module.load(str(path))
    vehicle = s.plant_vehicle
    model = _core.Msttr(_core.MsttrParams(tractor=vehicle.tractor, trailer=vehicle.trailer))
    t0, killed, restarted = record["t0"], record["killed"], record["restarted"]
    least, least_speed_gap, least_speed, least_speed_at = float("inf"), float("inf"), float("inf"), float("nan")
    bodies = (_core.Body.TRACTOR, _core.Body.TRAILER)
    for utime, x in record["samples"]:
        t = (utime - t0) / 1e6
        for o in s.obstacles:
            moved = o.advanced(t)
            least = min(least, *(_core.clearance(model, x, b, moved) for b in bodies))
        if killed < t <= restarted:
            least_speed_gap = min(least_speed_gap, x[2])
        if x[2] < least_speed:
            least_speed, least_speed_at = x[2], t
    at_restart = [x for utime, x in record["samples"] if (utime - t0) / 1e6 <= restarted]
    after = [status for _, state_utime, status in record["commands"] if (state_utime - t0) / 1e6 > restarted]
    last = record["diagnostics"][-1] if record["diagnostics"] else (0, 0, 0)
    end = "finished" if last[1] else "blocked" if last[2] else "neither"
    return {
        "scenario": name,
        "killed_s": round(killed, 2),
        "gap_s": round(restarted - killed, 2),
        "speed_at_restart": round(at_restart[-1][2], 3) if at_restart else None,
        "least_clearance_m": round(least, 3),
        "contact": least <= 0.0,
        "least_speed_in_gap": round(least_speed_gap, 4),
        "least_speed": round(least_speed, 4),
        "least_speed_at_s": round(least_speed_at, 2),
        "braked_by_its_stop": "braking by its stop" in record["plant_stderr"],
        "relaxed_after_restart": after.count("relaxed"),
        "statuses_after_restart": {k: after.count(k) for k in sorted(set(after))},
        "end": end,
    }


def one_run(args: argparse.Namespace, name: str, path: Path, kill_at: float, gap: float) -> dict:
    from mcbf.lcm.demo import find_app

    inner = [
        sys.executable,
        "-c",
        SESSION,
        str(find_app("mcbf-plant")),
        str(find_app("mcbf-controller")),
        str(path),
        str(args.speed),
        f"{kill_at:.3f}",
        f"{gap:.3f}",
    ]
    env = {**os.environ, "LCM_DEFAULT_URL": URL}
    r = subprocess.run(
        ["unshare", "-n", "sh", "-c", f"{NETNS_SETUP} && exec {shlex.join(inner)}"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    if r.returncode != 0 or not r.stdout.strip():
        return {"scenario": name, "killed_s": kill_at, "error": (r.stderr or r.stdout)[-500:]}
    return judge(name, path, json.loads(r.stdout.strip().splitlines()[-1]))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenarios", default="turn90,cluttered,semi_gate")
    p.add_argument("--kills", type=int, default=10, help="runs per scenario, one kill each")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--speed", type=float, default=2.0, help="simulated seconds per wall second")
    p.add_argument("--delay", type=float, default=0.03, help="the command delay declared [s]")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--json", type=Path)
    args = p.parse_args()
    names = [n for n in args.scenarios.split(",") if n]
    unknown = [n for n in names if n not in FINISH]
    if unknown:
        print(f"controller_kills: --scenarios: {', '.join(unknown)}: expected some of {', '.join(FINISH)}")
        return 2
    rng = random.Random(args.seed)
    directory = Path(tempfile.mkdtemp(prefix="controller_kills_"))
    jobs = []
    for name in names:
        path = prepared_scenario(name, args.delay, FINISH[name] * 1.6 + 10.0, directory)
        jobs.extend((name, path, rng.uniform(1.0, FINISH[name]), rng.uniform(0.5, 4.0)) for _ in range(args.kills))
    with ThreadPoolExecutor(args.workers) as pool:
        rows = list(pool.map(lambda j: one_run(args, *j), jobs))
    for r in rows:
        print(json.dumps(r))
    good = [r for r in rows if "error" not in r]
    print(
        f"\n{len(rows)} runs ({len(rows) - len(good)} failed to run): contacts {sum(r['contact'] for r in good)}, "
        f"least clearance {min((r['least_clearance_m'] for r in good), default=float('nan')):.3f} m, "
        f"least speed in a gap {min((r['least_speed_in_gap'] for r in good), default=float('nan')):.4f} m/s "
        f"(in the whole run {min((r['least_speed'] for r in good), default=float('nan')):.4f}), "
        f"braked by the lapsed command's stop {sum(r['braked_by_its_stop'] for r in good)}, "
        f"runs with relaxed steps after the restart {sum(r['relaxed_after_restart'] > 0 for r in good)}, "
        f"ends: " + ", ".join(f"{e} {sum(r['end'] == e for r in good)}" for e in ("finished", "blocked", "neither"))
    )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
