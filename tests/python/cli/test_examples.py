"""The Python examples (examples/NN_*.py), each run as a user runs it, in an interpreter of its own: each
prints what it did and exits non-zero when its result is wrong. 04_lcm_client starts the real
mcbf-controller and talks to it over UDP multicast, so it runs in a private network namespace (loopback
up, 239.0.0.0/8 routed to it): no packet can leave this machine. The C++ twins are built against the
installed package and run by the ctest installed_examples."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from lcm_netns import URL, apps, run_in_netns

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "examples" / "CMakeLists.txt").is_file())
EXAMPLES = ROOT / "examples"

#: Each example and a line of what it prints when it worked.
IN_PROCESS = {
    "01_safety_filter": "status = ok, guarantee holds: yes",
    "02_controller_loop": "end: tractor at (38.0",
    "03_scenario_overrides": "refused: ",
    "05_own_vehicle": "; blocked",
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


@pytest.mark.netns
def test_lcm_client_against_the_real_daemon():
    for module in ("lcm", "mcbf.lcmtypes"):
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not importable (the LCM Python package, or a build without liblcm)")
    apps()  # the packaged mcbf-controller that the example starts, or the reason it is missing
    example = EXAMPLES / "04_lcm_client.py"
    check(
        run_in_netns([sys.executable, str(example), "--lcm-url", URL], timeout=300, cwd=EXAMPLES),
        "end: tractor at (38.0",
    )
