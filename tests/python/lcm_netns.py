"""What the UDP multicast tests share: a private network namespace per run (`unshare -n`, loopback up,
239.0.0.0/8 routed to it, so no packet can leave this machine), the apps they drive, and the prelude of
the scripts that run inside the namespace and talk to a real mcbf-controller.

A test skips, with the reason, where unshare is not permitted or the apps are not built.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from mcbf.lcm.demo import DEBIAN_LCM_LOGGER, find_app

URL = "udpm://239.255.76.67:7667?ttl=0"
NETNS_SETUP = "ip link set lo up && ip route add 239.0.0.0/8 dev lo"


def _unshare_prefix() -> list[str]:
    for prefix in (["unshare", "-n"], ["unshare", "-rn"]):
        try:
            r = subprocess.run([*prefix, "sh", "-c", NETNS_SETUP], capture_output=True, timeout=10)
        except (FileNotFoundError, subprocess.TimeoutExpired):
            continue
        if r.returncode == 0:
            return prefix
    pytest.skip(
        "cannot make a private network namespace here (unshare -n and unshare -rn refused): the UDP "
        "multicast tests never run on the machine's own network"
    )


def apps() -> dict[str, Path]:
    """mcbf-plant and mcbf-controller (and Debian's lcm-logger present), else the test skips."""
    try:
        found = {name: find_app(name) for name in ("mcbf-plant", "mcbf-controller")}
    except FileNotFoundError as e:
        pytest.skip(str(e))
    if not Path(DEBIAN_LCM_LOGGER).is_file():
        pytest.skip(f"{DEBIAN_LCM_LOGGER} not installed (liblcm-bin)")
    return found


def run_in_netns(argv: list[str], timeout: float, multicast_route: bool = True, **kw) -> subprocess.CompletedProcess:
    """Runs argv inside a fresh private network namespace with multicast on loopback (or, with
    multicast_route=False, loopback up and no route for 239.0.0.0/8: a machine LCM cannot use)."""
    prefix = _unshare_prefix()
    env = {**os.environ, "LCM_DEFAULT_URL": URL, **kw.pop("env", {})}
    setup = NETNS_SETUP if multicast_route else "ip link set lo up"
    return subprocess.run(
        [*prefix, "sh", "-c", f"{setup} && exec {shlex.join(argv)}"],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        **kw,
    )


def run_lcm_demo(scenario, out: Path, timeout: float = 300) -> None:
    """`mcbf lcm-demo SCENARIO --out OUT` (a shipped name or a path) in a private netns; fails the test
    with its output when it fails."""
    r = run_in_netns(
        [
            sys.executable,
            "-c",
            "import sys; from mcbf.cli import main; sys.exit(main(sys.argv[1:]))",
            "lcm-demo",
            str(scenario),
            "--out",
            str(out),
        ],
        timeout=timeout,
    )
    assert r.returncode == 0, f"lcm-demo failed:\n{r.stdout}\n{r.stderr}"


def run_controller_script(body: str, tmp_path: Path, scenario_path, *args: str, timeout: float = 120) -> dict:
    """Runs SCRIPT_PRELUDE + body in a private netns against the real mcbf-controller; returns the JSON
    object the script printed last (see finish())."""
    script = tmp_path / "controller_script.py"
    script.write_text(SCRIPT_PRELUDE + body)
    r = run_in_netns(
        [sys.executable, str(script), str(apps()["mcbf-controller"]), str(scenario_path), *args], timeout=timeout
    )
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


#: The start of every script run by run_controller_script: argv is [controller, scenario, ...];
#: `sc` is the scenario, `x0` its first state (MSTTR), `lc` the LCM instance (subscribe before
#: start_controller()), and helpers to encode messages, spin LCM and end the run.
SCRIPT_PRELUDE = r"""
import json, struct, subprocess, sys, time
import lcm
from mcbf import scenario as S, _core
from mcbf.lcmtypes import state_t, obstacles_t, command_t, diagnostics_t

controller_bin, scenario_path = sys.argv[1], sys.argv[2]
sc = S.load(scenario_path)
x0 = list(_core.simulate(sc, _core.ModelKind.MSTTR, _core.SafetyScheme.MULTI_CBF)["x"][0])
lc = lcm.LCM()

def start_controller(*args):
    return subprocess.Popen([controller_bin, "--scenario", scenario_path, *args], stderr=subprocess.PIPE, text=True)

def spin(seconds):
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        lc.handle_timeout(max(1, int(left * 1000)))

def state_bytes(seq, utime, model=0, x=None):
    m = state_t(); m.utime = utime; m.seq = seq; m.model = model; m.x = list(x0 if x is None else x); m.nx = len(m.x)
    return m.encode()

def obstacles_bytes(utime, edit=None):  # the scenario's discs, edited by edit(m) if given
    m = obstacles_t(); m.utime = utime; m.count = len(sc.obstacles)
    m.x = [o.x for o in sc.obstacles]; m.y = [o.y for o in sc.obstacles]; m.radius = [o.radius for o in sc.obstacles]
    m.vx = [o.vx for o in sc.obstacles]; m.vy = [o.vy for o in sc.obstacles]
    m.position_error = [o.position_error for o in sc.obstacles]; m.radius_error = [o.radius_error for o in sc.obstacles]
    if edit: edit(m)
    return m.encode()

def finish(proc, res):  # stops the controller, keeps its exit status and stderr, prints res
    proc.terminate()
    try:
        res["exit_status"] = proc.wait(5)
    except subprocess.TimeoutExpired:
        proc.kill(); res["exit_status"] = None
    res["stderr"] = proc.stderr.read()[-4000:]
    print(json.dumps(res))
"""
