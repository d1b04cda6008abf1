"""The Python examples (examples/NN_*.py), each run as a user runs it, in an interpreter of its own: each
prints what it did and exits non-zero when its result is wrong. 04_lcm_client starts the real
mcbf-controller and talks to it over UDP multicast, so it runs in a private network namespace (loopback
up, 239.0.0.0/8 routed to it): no packet can leave this machine. The C++ twins are built against the
installed package and run by the ctest installed_examples."""

from __future__ import annotations

import importlib.util
import os
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "examples" / "CMakeLists.txt").is_file())
EXAMPLES = ROOT / "examples"
URL = "udpm://239.255.76.67:7667?ttl=0"
NETNS_SETUP = "ip link set lo up && ip route add 239.0.0.0/8 dev lo"

#: Each example and a line of what it prints when it worked.
IN_PROCESS = {
    "01_safety_filter": "status = ok, guarantee holds: yes",
    "02_controller_loop": "end: tractor at (38.0",
    "03_scenario_overrides": "refused: ",
}


def run_example(argv: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=EXAMPLES)


def check(r: subprocess.CompletedProcess, expected: str) -> None:
    assert r.returncode == 0, f"exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    assert expected in r.stdout, r.stdout


def test_every_example_has_a_twin_and_a_test():
    python = {p.stem for p in EXAMPLES.glob("[0-9][0-9]_*.py")}
    cpp = {p.stem for p in EXAMPLES.glob("[0-9][0-9]_*.cpp")}
    assert python == cpp
    assert python == set(IN_PROCESS) | {"04_lcm_client"}


@pytest.mark.parametrize("name", sorted(IN_PROCESS))
def test_example(name):
    check(run_example([sys.executable, str(EXAMPLES / f"{name}.py")]), IN_PROCESS[name])


def _netns_prefix() -> list[str]:
    for prefix in (["unshare", "-n"], ["unshare", "-rn"]):
        try:
            r = subprocess.run(prefix + ["sh", "-c", NETNS_SETUP], capture_output=True, timeout=10)
        except (FileNotFoundError, subprocess.TimeoutExpired):
            continue
        if r.returncode == 0:
            return prefix
    pytest.skip("cannot make a private network namespace here (unshare -n and unshare -rn refused): the example "
                "never runs on the machine's own network")


def test_lcm_client_against_the_real_daemon():
    for module in ("lcm", "mcbf.lcmtypes"):
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not importable (the LCM Python package, or a build without liblcm)")
    from mcbf.lcm.demo import find_app

    try:
        find_app("mcbf-controller")
    except FileNotFoundError as e:
        pytest.skip(str(e))
    example = EXAMPLES / "04_lcm_client.py"
    command = f"{NETNS_SETUP} && exec {shlex.join([sys.executable, str(example), '--lcm-url', URL])}"
    r = subprocess.run(_netns_prefix() + ["sh", "-c", command], capture_output=True, text=True, timeout=300,
                       cwd=EXAMPLES, env={**os.environ, "LCM_DEFAULT_URL": URL})
    check(r, "end: tractor at (38.0")
