"""Every boundary refuses bad input with a message that names it: where (file, argument, channel),
which key or field, the value given, and what was expected. One case per kind of bad input, at each
boundary: the Python API, scenario TOML files, the `mcbf` command line, the C++ apps' command line.
(LCM messages: tests/python/messaging/test_lcm_validation.py.)

Each case lists the words its message must contain — what a user needs to find and fix the input —
written from the input, not copied from the output. Run as a script, this file prints the table of
cases and the messages they get (the table in the README's "Bad input" section):

    .venv/bin/python tests/python/cli/test_validation_table.py
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import subprocess
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from mcbf import _core, scenario, simulation
from mcbf.controller import Controller


@dataclass
class Case:
    boundary: str
    bad_input: str  # what was given, for the table
    run: Callable[[], str]  # returns the message it got (raises AssertionError if none)
    must_contain: list[str] = field(default_factory=list)


def error_of(call, error=Exception) -> str:
    """The message of the exception `call` raises (an AssertionError when it raises none)."""
    try:
        call()
    except error as e:
        return str(e)
    raise AssertionError("no error raised")


def warning_of(call, category) -> str:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    got = [str(w.message) for w in caught if issubclass(w.category, category)]
    if not got:
        raise AssertionError(f"no {category.__name__}")
    return got[0]


# ---------------------------------------------------------------- scenario files
_TMP = Path(tempfile.mkdtemp(prefix="mcbf-validation-"))
TURN90 = scenario.path_of("turn90").read_text()


def scenario_file(name: str, text: str) -> Path:
    p = _TMP / f"{name}.toml"
    p.write_text(text)
    return p


def with_section(section: str, lines: str) -> str:
    """turn90 with `lines` appended to its [section] (a new section if it has none)."""
    head = f"[{section}]"
    if head in TURN90:
        return TURN90.replace(head, f"{head}\n{lines}", 1)
    return TURN90 + f"\n{head}\n{lines}\n"


def load_error(name: str, text: str) -> Callable[[], str]:
    return lambda: error_of(lambda: scenario.load(scenario_file(name, text)), scenario.ScenarioError)


def too_many_obstacles() -> str:
    text = TURN90 + "".join(f"\n[[obstacles]]\nx = {200 + 5 * i}\ny = 200.0\nradius = 1.0\n" for i in range(31))
    sc = scenario.load(scenario_file("too_many", text))
    return error_of(lambda: simulation.simulate(sc), ValueError)


def start_inside_safety_distance() -> str:
    sc = scenario.load("turn90", {"obstacles[1].x": 2.0, "obstacles[1].y": 2.0, "simulation.duration": 1.0})
    return warning_of(lambda: simulation.simulate(sc), simulation.SafetyWarning)


F = str(_TMP)  # every scenario-file message must name the file
SCENARIO_CASES = [
    Case(
        "scenario file",
        "TOML syntax error (`[vehicle` unclosed)",
        load_error("syntax", "name = 'x'\n[vehicle\nl1 = 1\n"),
        [F, "syntax.toml:2:", "syntax error"],
    ),
    Case(
        "scenario file",
        "TOML nested 70 levels deep (a dotted key `a.a.a…`; found by fuzz_scenario)",
        load_error("deep", TURN90 + "\n[extra]\n" + ".".join(["a"] * 70) + " = 1\n"),
        [F, "deep.toml", "nested deeper than 64"],
    ),
    Case(
        "scenario file",
        "unknown key `vehicle.l3`",
        load_error("unknown", with_section("vehicle", "l3 = 2.0")),
        [F, "vehicle.l3", "unknown key", "l1", "l2"],
    ),
    Case(
        "scenario file",
        "misspelt key `vehicle.tractor.widht`",
        load_error("typo", with_section("vehicle.tractor", "widht = 2.0").replace("width = 2.0", "", 1)),
        [F, "vehicle.tractor.widht", 'did you mean "width"'],
    ),
    Case(
        "scenario file",
        "NaN `vehicle.l1 = nan`",
        load_error("nan", with_section("vehicle", "l1 = nan")),
        [F, "vehicle.l1", "nan", "expected", "finite"],
    ),
    Case(
        "scenario file",
        "infinity `limits.v_max = inf`",
        load_error("inf", with_section("limits", "v_max = inf")),
        [F, "limits.v_max", "inf", "expected"],
    ),
    Case(
        "scenario file",
        "negative radius `obstacles[0].radius = -1`",
        load_error("radius", TURN90.replace("radius = 2.0", "radius = -1.0", 1)),
        [F, "obstacles[0].radius", "-1", "> 0"],
    ),
    Case(
        "scenario file",
        "zero limit `limits.a_max = 0`",
        load_error("zero", with_section("limits", "a_max = 0.0")),
        [F, "limits.a_max", "0", "> 0"],
    ),
    Case(
        "scenario file",
        "wrong size `mpc.msttr.q` (2 numbers)",
        load_error("size", with_section("mpc.msttr", "q = [1.0, 2.0]")),
        [F, "mpc.msttr.q", "8 numbers", "got 2"],
    ),
    Case(
        "scenario file",
        'wrong type `reference.speed = "fast"`',
        load_error("type", TURN90.replace("speed = 4.0", 'speed = "fast"', 1)),
        [F, "reference.speed", "fast", "expected"],
    ),
    Case(
        "scenario file",
        "negative speed `initial.speed = -1` (v < 0)",
        load_error("vneg", with_section("initial", "speed = -1.0")),
        [F, "initial.speed", "-1", ">= 0"],
    ),
    Case(
        "scenario file",
        "speed above v_max `reference.speed = 100`",
        load_error("vmax", TURN90.replace("speed = 4.0", "speed = 100.0", 1)),
        [F, "reference.speed", "100", "<= "],
    ),
    Case(
        "scenario file",
        "horizon not compiled in `mpc.horizon = 7`",
        load_error("horizon", with_section("mpc", "horizon = 7")),
        [F, "mpc.horizon", "7", "5"],
    ),
    Case(
        "scenario file",
        "iteration cap 0 `safety.qp_max_iterations = 0`",
        load_error("cap", with_section("safety", "qp_max_iterations = 0")),
        [F, "safety.qp_max_iterations", "0", "integer in [1, 10000]"],
    ),
    Case(
        "scenario file",
        "tractor barrier point 3 m ahead of the axle: the box's rear is outside its disc",
        lambda: error_of(
            lambda: scenario.load(
                scenario_file(
                    "uncovered", TURN90.replace('body = "tractor"\noffset = 0.0', 'body = "tractor"\noffset = 3.0', 1)
                )
            ),
            scenario.ScenarioError,
        ),
        [
            F,
            "uncovered.toml",
            "safety.points",
            "tractor's box",
            "rear-left corner",
            "outside every tractor point's disc",
        ],
    ),
    Case(
        "scenario file",
        'the paper\'s discs on the default boxes, `safety.covering = "paper"`',
        load_error(
            "paper", 'name = "paper"\n[reference]\nsegments = [{ line = 30.0 }]\n[safety]\ncovering = "paper"\n'
        ),
        [
            F,
            "paper.toml",
            'safety.covering = "paper"',
            "tractor's box (3.5 m ahead, 1 m behind, 2 m wide)",
            "front-left corner (3.500, 1.000)",
            "footprint covering of the vehicle's own boxes",
        ],
    ),
    Case(
        "scenario file",
        "file that does not exist",
        lambda: error_of(lambda: scenario.load(_TMP / "missing.toml")),
        ["missing.toml"],
    ),
    Case(
        "scenario name",
        "unknown shipped name `turn91`",
        lambda: error_of(lambda: scenario.load("turn91"), scenario.ScenarioError),
        ["turn91", "did you mean 'turn90'", "cluttered"],
    ),
    Case(
        "scenario override",
        "override of an unknown key `vehicle.l9`",
        lambda: error_of(lambda: scenario.load("turn90", {"vehicle.l9": 1.0}), scenario.ScenarioError),
        ["vehicle.l9", "unknown key"],
    ),
    Case("simulation", "33 obstacles (capacity 32)", too_many_obstacles, ["obstacles", "33", "capacity 32"]),
    Case(
        "simulation (warning)",
        "obstacle inside the safety distance at t = 0",
        start_inside_safety_distance,
        ["turn90", "t = 0", "tractor[0]:obstacle[1]", "< 0", "guarantee", "does not hold", "filter still acts"],
    ),
]

# ---------------------------------------------------------------- Python API
M = _core.Msttr()
X0 = np.zeros(8)
CTRL = Controller("turn90")


def with_nan(i):
    x = X0.copy()
    x[i] = math.nan
    return x


API_CASES = [
    Case(
        "Python API",
        "state with NaN: `Msttr().dynamics(x, u)`, x[2] = nan",
        lambda: error_of(lambda: M.dynamics(with_nan(2), np.zeros(3)), ValueError),
        ["x[2] = nan", "finite"],
    ),
    Case(
        "Python API",
        "state of the wrong size (7 for the MSTTR's 8)",
        lambda: error_of(lambda: M.drift(np.zeros(7)), ValueError),
        ["x", "shape (8,)", "got (7,)"],
    ),
    Case(
        "Python API",
        "input with inf: `rk4_step(model, x, u, dt)`, u[1] = inf",
        lambda: error_of(lambda: _core.rk4_step(M, X0, np.array([0, math.inf, 0]), 0.1), ValueError),
        ["u[1] = inf"],
    ),
    Case(
        "Python API",
        "negative time step `rk4_step(..., dt=-1)`",
        lambda: error_of(lambda: _core.rk4_step(M, X0, np.zeros(3), -1.0), ValueError),
        ["dt = -1", ">= 0"],
    ),
    Case(
        "Python API",
        "zero obstacle radius `Obstacle(radius=0)`",
        lambda: error_of(lambda: _core.Obstacle(radius=0.0), ValueError),
        ["obstacle.radius = 0", "> 0"],
    ),
    Case(
        "Python API",
        "negative limit `MsttrLimits(v_max=-1)`",
        lambda: error_of(lambda: _core.MsttrLimits(v_max=-1.0), ValueError),
        ["msttr.limits.v_max = -1"],
    ),
    Case(
        "Python API",
        "obstacle with NaN to `Controller.step`",
        lambda: error_of(
            lambda: CTRL.step(0.0, CTRL.reference_state(0.0), np.array([[math.nan, 0.0, 1.0]])), ValueError
        ),
        ["obstacles[0].x = nan", "finite"],
    ),
    Case(
        "Python API",
        "33 obstacles to `Controller.step` (capacity 32)",
        lambda: error_of(
            lambda: CTRL.step(0.0, CTRL.reference_state(0.0), np.tile([100.0, 0.0, 1.0], (33, 1))), ValueError
        ),
        ["33 given", "capacity is 32"],
    ),
    Case(
        "Python API",
        "obstacle array of shape (2, 4)",
        lambda: error_of(lambda: CTRL.step(0.0, CTRL.reference_state(0.0), np.zeros((2, 4))), ValueError),
        ["obstacles", "(n, 3)", "(n, 5)", "(2, 4)"],
    ),
    Case(
        "Python API",
        "time NaN to `Controller.step`",
        lambda: error_of(lambda: CTRL.step(math.nan, CTRL.reference_state(0.0)), ValueError),
        ["t = nan"],
    ),
    Case(
        "Python API",
        "unknown model `Controller('turn90', model='truck')`",
        lambda: error_of(lambda: Controller("turn90", model="truck"), ValueError),
        ["model = 'truck'", "msttr", "ssttr"],
    ),
    Case(
        "Python API",
        "unknown scheme `simulate('turn90', scheme='cbf')`",
        lambda: error_of(lambda: simulation.simulate("turn90", scheme="cbf"), ValueError),
        ["scheme = 'cbf'", "multi-cbf"],
    ),
    Case(
        "Python API",
        "filter iteration cap 0 `SafetyFilter(model, cfg)`",
        lambda: error_of(lambda: _core.SafetyFilter(M, _cfg_with_cap(0)), ValueError),
        ["max_iterations = 0", ">= 1"],
    ),
]


def _cfg_with_cap(n):
    cfg = _core.default_safety_config(M)
    cfg.qp_max_iterations = n
    return cfg


# ---------------------------------------------------------------- mcbf command line
def cli(*argv: str) -> Callable[[], str]:
    """stderr of `mcbf ARGV`; it must exit with status 2."""

    def run():
        from mcbf.cli import main

        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                rc = main(list(argv))
            except SystemExit as e:  # argparse
                rc = e.code
        assert rc == 2, f"exit status {rc}"
        return err.getvalue().strip().splitlines()[-1]

    return run


CLI_CASES = [
    Case(
        "mcbf CLI",
        "`mcbf run turn91`",
        cli("run", "turn91", "--out", str(_TMP / "o")),
        ["turn91", "did you mean 'turn90'"],
    ),
    Case(
        "mcbf CLI",
        "`mcbf run turn90 --scheme cbf`",
        cli("run", "turn90", "--scheme", "cbf"),
        ["--scheme", "invalid choice", "cbf"],
    ),
    Case(
        "mcbf CLI",
        "`mcbf run BAD.toml` (a scenario file with a NaN)",
        cli("run", str(scenario_file("cli_nan", with_section("vehicle", "l2 = nan"))), "--out", str(_TMP / "o")),
        ["cli_nan.toml", "vehicle.l2", "nan"],
    ),
    Case("mcbf CLI", "`mcbf campaign turn90 --n 0`", cli("campaign", "turn90", "--n", "0"), ["--n", "0"]),
    Case(
        "mcbf CLI",
        "`mcbf campaign turn90 --n 4 --vary vehicle.l7=1:2`",
        cli("campaign", "turn90", "--n", "4", "--vary", "vehicle.l7=1:2", "--out", str(_TMP / "c"), "--quiet"),
        ["vehicle.l7"],
    ),
    Case(
        "mcbf CLI",
        "`mcbf campaign turn90 --n 4 --vary limits.a_max=2:1`",
        cli("campaign", "turn90", "--n", "4", "--vary", "limits.a_max=2:1", "--out", str(_TMP / "c"), "--quiet"),
        ["limits.a_max", "2", "1"],
    ),
    Case("mcbf CLI", "`mcbf plot DIR` of a directory with no run", cli("plot", str(_TMP / "empty")), ["empty"]),
    Case("mcbf CLI", "`mcbf log FILE` of a file that does not exist", cli("log", str(_TMP / "none.log")), ["none.log"]),
]


# ---------------------------------------------------------------- the C++ apps' command line
def app(name: str, *argv: str) -> Callable[[], str]:
    """stderr of the C++ app; it must exit with status 2 before opening LCM (memq:// in any case:
    nothing leaves the process)."""

    def run():
        from mcbf.lcm.demo import find_app

        try:
            exe = find_app(name)
        except FileNotFoundError as e:
            pytest.skip(str(e))
        r = subprocess.run([str(exe), "--lcm-url", "memq://", *argv], capture_output=True, text=True, timeout=30)
        assert r.returncode == 2, f"exit status {r.returncode}: {r.stderr}"
        return r.stderr.strip().splitlines()[-1]

    return run


T90 = str(scenario.path_of("turn90"))
APP_CASES = [
    Case("mcbf-controller", "no `--scenario`", app("mcbf-controller"), ["--scenario", "required"]),
    Case(
        "mcbf-controller",
        "`--timeout -1`",
        app("mcbf-controller", "--scenario", T90, "--timeout", "-1"),
        ["--timeout", "-1", "finite number > 0"],
    ),
    Case(
        "mcbf-controller",
        "`--timeout inf` (no watchdog)",
        app("mcbf-controller", "--scenario", T90, "--timeout", "inf"),
        ["--timeout", "inf", "finite number > 0"],
    ),
    Case(
        "mcbf-controller",
        "`--timeout abc`",
        app("mcbf-controller", "--scenario", T90, "--timeout", "abc"),
        ["--timeout", "abc", "number"],
    ),
    Case(
        "mcbf-controller",
        "`--model truck`",
        app("mcbf-controller", "--scenario", T90, "--model", "truck"),
        ["--model", "truck", "msttr"],
    ),
    Case("mcbf-controller", "`--bogus`", app("mcbf-controller", "--bogus"), ["--bogus", "unknown option"]),
    Case(
        "mcbf-controller",
        "`--scenario turn91` (no such shipped name)",
        app("mcbf-controller", "--scenario", "turn91"),
        ["turn91", "did you mean 'turn90'", "shipped: cluttered, crossing, semi, semi_gate, turn90, yard"],
    ),
    Case(
        "mcbf-controller",
        "`--scenario` file with an unknown key",
        app("mcbf-controller", "--scenario", str(scenario_file("app_key", with_section("mpc", "tss = 0.1")))),
        ["app_key.toml", "mpc.tss", "unknown key", 'did you mean "ts"'],
    ),
    Case(
        "mcbf-plant",
        "`--scenario` that does not exist",
        app("mcbf-plant", "--scenario", str(_TMP / "gone.toml")),
        ["gone.toml"],
    ),
    Case(
        "mcbf-plant",
        "`--wait-for-controller -1`",
        app("mcbf-plant", "--scenario", T90, "--mode", "lockstep", "--wait-for-controller", "-1"),
        ["--wait-for-controller", "-1", "finite number >= 0"],
    ),
]

ALL_CASES = SCENARIO_CASES + API_CASES + CLI_CASES + APP_CASES
(_TMP / "empty").mkdir(exist_ok=True)


@pytest.mark.parametrize("case", ALL_CASES, ids=lambda c: f"{c.boundary}: {c.bad_input}")
def test_bad_input_gets_a_message_that_names_it(case):
    message = case.run()
    missing = [w for w in case.must_contain if w not in message]
    assert not missing, f"message {message!r} does not name {missing}"


def markdown_table(cases=ALL_CASES) -> str:
    rows = ["| where | bad input | message |", "|---|---|---|"]
    for c in cases:
        try:
            msg = c.run()
        except BaseException as e:  # noqa: BLE001 - a table row, not a test
            msg = f"(not run: {e})"
        msg = msg.replace(str(_TMP) + os.sep, "").replace("|", "\\|")
        rows.append(f"| {c.boundary} | {c.bad_input} | `{msg}` |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(markdown_table())
