"""atheris harness of scenario loading in Python (mcbf.scenario, through the bindings to the C++ parser).

The input is the bytes of a scenario file. The contract checked:
  - scenario.load(path) returns a Scenario or raises ScenarioError (a ValueError) naming the file;
  - scenario.read_document(path) returns a dict or raises ScenarioError; the dict written out by
    scenario.to_toml reads back (toml_loads) to an equal dict: overrides edit documents losslessly;
  - scenario.load(path, overrides) with overrides that cross tables, arrays of tables and indices
    returns a Scenario or raises ScenarioError, whatever shape the document has;
  - an accepted scenario round-trips: to_toml(parse_scenario(to_toml(s))) == to_toml(s), and pickles;
  - mcbf.controller.Controller(s) either raises ValueError (a configuration the controller refuses,
    naming the key) or its first three steps along the reference return a finite command. (The
    libFuzzer harness fuzz_scenario_controller checks the same under the sanitizers, in the long run.)
Anything else raised is a bug (atheris reports it with the input).

    .venv/bin/python tests/fuzz/fuzz_scenario.py CORPUS_DIR -atheris_runs=N   (or -max_total_time=S)
    .venv/bin/python tests/fuzz/fuzz_scenario.py FILE...                       (replays the files)
"""

import math
import os
import pickle
import sys
import tempfile

import atheris

import numpy  # noqa: F401  (not instrumented: only mcbf's code is, atheris's startup stays short)

with atheris.instrument_imports(include=["mcbf"]):
    from mcbf import _core
    from mcbf import controller as controller_module
    from mcbf import scenario as scenario_module
    from mcbf.scenario import ScenarioError

_DIR = tempfile.mkdtemp(prefix="fuzz_scenario_")
_PATH = os.path.join(_DIR, "fuzz.toml")

# Overrides that walk every kind of node: a top-level key, a table key, a key across an array of
# tables, indexed elements (one past the end appends), a nested table that may not exist.
_OVERRIDES = [
    {"name": "fuzzed"},
    {"initial.lateral_offset": 0.5, "reference.speed": 3},
    {"obstacles.radius": 1.25},
    {"obstacles[0].x": 12.0, "reference.segments[0].line": 5.0},
    {"safety.gains.msttr.tractor[2]": 2.5, "safety.points[0].clearance": 3.0},
    {"campaign.\"obstacles[0].x\"": [1.0, 2.0]},
]


def _same(a, b) -> bool:
    """Equality with NaN == NaN and int/float kept apart."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def _expect_source(e: Exception) -> None:
    if _PATH not in str(e):
        raise AssertionError(f"ScenarioError without the file name: {e}")


def TestOneInput(data: bytes) -> None:
    with open(_PATH, "wb") as f:
        f.write(data)
    try:
        doc = scenario_module.read_document(_PATH)
    except ScenarioError as e:
        _expect_source(e)
        doc = None
    if doc is not None:
        text = scenario_module.to_toml(doc)
        again = _core.toml_loads(text, "<written>")
        if not _same(doc, again):
            raise AssertionError(f"to_toml(doc) does not read back to the same document:\n{text}")
    try:
        s = scenario_module.load(_PATH)
    except ScenarioError as e:
        _expect_source(e)
        s = None
    if s is not None:
        t1 = scenario_module.to_toml(s)
        t2 = scenario_module.to_toml(_core.parse_scenario(t1, "<written>"))
        if t1 != t2:
            raise AssertionError(f"to_toml(parse(to_toml(s))) != to_toml(s):\n{t1}\n---\n{t2}")
        if scenario_module.to_toml(pickle.loads(pickle.dumps(s))) != t1:
            raise AssertionError("a pickled scenario does not come back the same")
        _run_controller(s)
    if doc is not None:
        for overrides in _OVERRIDES:
            try:
                scenario_module.load(_PATH, overrides)
            except ScenarioError as e:
                _expect_source(e)


def _run_controller(s) -> None:
    try:
        c = controller_module.Controller(s)
    except ValueError:
        return
    obstacles = list(s.obstacles)[: c.capacity]
    for k in range(3):
        t = k * c.period
        cmd = c.step(t, c.reference_state(t), obstacles or None)
        if not all(math.isfinite(u) for u in cmd["u_safe"]):
            raise AssertionError(f"controller step {k} returned a non-finite command {cmd['u_safe']}")


def main() -> None:
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
