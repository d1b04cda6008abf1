"""The fuzzers' bounded CI run and their regression tests (tests/fuzz, tools/fuzz).

- The checked-in corpora (tests/fuzz/corpus: seeds and the reproducers of every bug found) are replayed
  through each harness, so that past crashes stay fixed; then each fuzzer runs for MCBF_FUZZ_SECONDS / 4
  seconds (default 60 s for all four together) on a copy of its corpus. C++ (libFuzzer under ASan and
  UBSan, built with clang in build/fuzz) skips when clang or its fuzzer runtime is missing; Python
  (atheris) skips without atheris.
- Plain tests of what the fuzzers found: the checked LCM decoding of mcbf.lcm.log against lcm-gen's
  encoder, a log with malformed events, and the scenario bounds that keep the work finite.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import math
import os
import random
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]  # tests/python/tools/test_fuzz.py
TOOL = ROOT / "tools" / "fuzz"


def _seconds_each() -> float:
    return float(os.environ.get("MCBF_FUZZ_SECONDS", "60")) / 4


def _tool_module():
    loader = importlib.machinery.SourceFileLoader("mcbf_tools_fuzz", str(TOOL))
    spec = importlib.util.spec_from_loader("mcbf_tools_fuzz", loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    loader.exec_module(module)
    return module


def _run_tool(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, MCBF_FUZZ_PYTHON=sys.executable)  # the harnesses see the mcbf this test sees
    return subprocess.run([sys.executable, str(TOOL), *args], capture_output=True, text=True, env=env, cwd=ROOT)


def _check(p: subprocess.CompletedProcess) -> None:
    print(p.stdout)
    assert p.returncode == 0, f"tools/fuzz failed (exit {p.returncode}):\n{p.stdout}\n{p.stderr[-6000:]}"


@pytest.mark.slow  # MCBF_FUZZ_SECONDS / 4 of fuzzing per harness, after the replay (and the first clang build)
def test_cpp_fuzzers_replay_corpus_then_fuzz():
    why = _tool_module().missing_toolchain()
    if why:
        pytest.skip(f"C++ fuzzers not built: {why}")
    cpp = "fuzz_scenario,fuzz_lcm_messages"
    _check(_run_tool("--replay", "--only", cpp))
    _check(_run_tool("--only", cpp, "--seconds", str(_seconds_each())))


@pytest.mark.slow  # MCBF_FUZZ_SECONDS / 4 of fuzzing per harness, after the replay
def test_python_fuzzers_replay_corpus_then_fuzz():
    pytest.importorskip("atheris", reason="atheris is not installed (tools/requirements.lock)")
    pytest.importorskip("lcm", reason="the lcm Python package is not installed")
    pytest.importorskip("mcbf.lcmtypes", reason="mcbf was built without lcm-gen")
    _check(_run_tool("--no-cpp", "--replay"))
    _check(_run_tool("--no-cpp", "--seconds", str(_seconds_each())))


# ---- the checked LCM decoding (mcbf.lcm.log.decode_message) ----


def _random_messages(rng: random.Random):
    from mcbf.lcmtypes import command_t, diagnostics_t, obstacles_t, state_t, trajectory_t

    n, k = rng.randint(0, 6), rng.randint(0, 6)
    s = state_t()
    s.utime, s.seq, s.model, s.nx, s.x = 1, 2, 0, n, [rng.uniform(-9, 9) for _ in range(n)]
    o = obstacles_t()
    o.utime, o.count = 3, n
    o.x, o.y, o.radius, o.vx, o.vy = ([rng.uniform(0, 9) for _ in range(n)] for _ in range(5))
    o.position_error, o.radius_error = ([rng.uniform(-1, 1) for _ in range(n)] for _ in range(2))
    c = command_t()
    c.utime = c.state_seq = c.state_utime = 4
    c.nu, c.u_safe, c.u_nom, c.setpoint = n, [0.5] * n, [0.25] * n, [0.125] * n
    c.status, c.status_text = 1, "é" * k
    d = diagnostics_t()
    d.utime = d.state_seq = d.state_utime = 5
    d.scenario, d.model, d.scheme = "s" * k, "msttr", ""
    d.num_barriers = n
    d.barrier_names = [f"b{i}" for i in range(n)]
    d.barrier_values, d.barrier_margins = [1.0] * n, [2.0] * n
    d.slack, d.controller_status, d.controller_status_text = 0.0, 0, "ok"
    d.mpc_status = d.filter_status = d.mpc_ran = d.guarantee_holds = 0
    d.mpc_iterations = d.filter_iterations = 1
    d.mpc_time_us = d.filter_time_us = d.step_time_us = 1.0
    d.num_obstacles, d.obstacle_age_s, d.rejected_messages = 0, -1.0, 0
    d.last_rejection, d.fail_safe_commands = "r" * n, 0
    t = trajectory_t()
    t.utime, t.first_index, t.model, t.nx, t.num_samples = 6, 7, 0, k, n
    t.sample_utime = list(range(n))
    t.x = [[0.125 * i] * k for i in range(n)]
    return [s, o, c, d, t]


def test_decode_message_layout_matches_lcm_gen_encoder():
    """The layouts in lcm_log mirror msgs/*.lcm by hand: every message lcm-gen encodes is accepted and
    decodes to the same bytes; every proper prefix, one byte more and another type's class are refused."""
    pytest.importorskip("mcbf.lcmtypes", reason="mcbf was built without lcm-gen")
    from mcbf.lcm import log as lcm_log

    rng = random.Random(3)
    classes = list(lcm_log.lcmtypes().values())
    for _ in range(8):
        for msg in _random_messages(rng):
            data = msg.encode()
            assert lcm_log.decode_message(type(msg), data).encode() == data
            for n in range(len(data)):
                with pytest.raises(ValueError, match=type(msg).__name__):
                    lcm_log.decode_message(type(msg), data[:n])
            with pytest.raises(ValueError, match="after the end"):
                lcm_log.decode_message(type(msg), data + b"\0")
            for other in classes:
                if other is not type(msg):
                    with pytest.raises(ValueError, match="fingerprint"):
                        lcm_log.decode_message(other, data)


def test_decode_message_refuses_lying_counts_and_bad_strings():
    pytest.importorskip("mcbf.lcmtypes", reason="mcbf was built without lcm-gen")
    from mcbf.lcm import log as lcm_log
    from mcbf.lcmtypes import command_t, obstacles_t

    o = obstacles_t()
    o.utime, o.count, o.x, o.y, o.radius, o.vx, o.vy = 1, 1, [1.0], [2.0], [0.5], [0.0], [0.0]
    o.position_error, o.radius_error = [0.1], [-1.0]
    good = o.encode()  # fingerprint 8, utime 8, count at byte 16, 7 doubles
    for count, problem in ((-1, "count = -1 < 0"), (2, "needs 80 bytes, 56 left"), (0x7FFFFFFF, "needs")):
        with pytest.raises(ValueError, match=problem):
            lcm_log.decode_message(obstacles_t, good[:16] + struct.pack(">i", count) + good[20:])
    c = command_t()
    c.utime = c.state_seq = c.state_utime = 1
    c.nu, c.u_safe, c.u_nom, c.setpoint, c.status, c.status_text = 0, [], [], [], 0, "ok"
    data = c.encode()  # ... status 4, length 4, "ok\0", then valid_until_utime 8, two int8
    text, tail = data[:-10], data[-10:]
    with pytest.raises(ValueError, match="string length 0"):
        lcm_log.decode_message(command_t, text[:-7] + struct.pack(">i", 0) + text[-3:] + tail)
    with pytest.raises(ValueError, match="NUL"):
        lcm_log.decode_message(command_t, text[:-1] + b"x" + tail)
    with pytest.raises(ValueError, match="not UTF-8"):  # lcm-gen would decode it to "\ufffdk"
        lcm_log.decode_message(command_t, text[:-3] + b"\xe5k\0" + tail)


def test_read_log_counts_malformed_events_and_the_analysis_runs(tmp_path):
    """A hand-made log of turn90 (3 control steps) with malformed events mixed in: a truncated state, a
    state and a plant trajectory whose nx does not match their model (before: the trajectory samples of
    8 and 3 states made the Run's grid ragged and run_from_lcm_log raised), a command with trailing bytes,
    an obstacles message with a negative count. Each is counted per channel with its reason, and the
    Run is the one of the valid events."""
    lcm = pytest.importorskip("lcm")
    pytest.importorskip("mcbf.lcmtypes", reason="mcbf was built without lcm-gen")
    from mcbf import scenario as S
    from mcbf.lcm.log import read_log, run_from_lcm_log
    from mcbf.lcmtypes import command_t, diagnostics_t, obstacles_t, state_t, trajectory_t

    sc = S.load("turn90", {"simulation.substep": 0.1})
    path = tmp_path / "malformed.lcm"
    log = lcm.EventLog(str(path), "w", overwrite=True)
    ts = 1

    def write(channel, data):
        nonlocal ts
        log.write_event(ts, channel, data)
        ts += 10

    def state(seq, utime, x, model=0):
        m = state_t()
        m.utime, m.seq, m.model, m.nx, m.x = utime, seq, model, len(x), list(x)
        return m.encode()

    def command(seq, utime):
        m = command_t()
        m.utime, m.state_seq, m.state_utime, m.nu = utime, seq, utime, 3
        m.u_safe, m.u_nom, m.status, m.status_text = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0, "ok"
        m.setpoint = [0.0, 0.0, 0.0]
        return m.encode()

    x = np.zeros(8)
    x[2] = 4.0
    for k in range(3):
        utime = k * 200000
        o = obstacles_t()
        o.utime, o.count = utime, len(sc.obstacles)
        o.x, o.y = [ob.x for ob in sc.obstacles], [ob.y for ob in sc.obstacles]
        o.radius, o.vx, o.vy = [ob.radius for ob in sc.obstacles], [0.0] * o.count, [0.0] * o.count
        o.position_error = o.radius_error = [-1.0] * o.count
        write("MCBF_OBSTACLES", o.encode())
        xs = x.copy()
        xs[0] = k
        write("MCBF_STATE", state(k, utime, xs))
        write("MCBF_COMMAND", command(k, utime))
        d = diagnostics_t()
        d.utime = d.state_utime = utime
        d.state_seq, d.scenario, d.model, d.scheme = k, "turn90", "msttr", "multi-cbf"
        d.num_barriers, d.barrier_names, d.barrier_values, d.barrier_margins = 0, [], [], []
        d.slack, d.controller_status, d.controller_status_text = 0.0, 0, "ok"
        d.mpc_status = d.filter_status = d.mpc_ran = d.guarantee_holds = 0
        d.mpc_iterations = d.filter_iterations = 0
        d.mpc_time_us = d.filter_time_us = d.step_time_us = 1.0
        d.num_obstacles, d.obstacle_age_s, d.rejected_messages, d.last_rejection, d.fail_safe_commands = (
            2,
            0.0,
            0,
            "",
            0,
        )
        write("MCBF_DIAGNOSTICS", d.encode())
        tr = trajectory_t()
        tr.utime, tr.first_index, tr.model, tr.nx, tr.num_samples = utime, 2 * k, 0, 8, 2
        tr.sample_utime = [utime, utime + 100000]
        b = xs.copy()
        b[0] += 0.5
        tr.x = [list(xs), list(b)]
        write("MCBF_PLANT_TRAJECTORY", tr.encode())
    # The malformed events.
    write("MCBF_STATE", state(9, 700000, x)[:-3])  # truncated
    write("MCBF_STATE", state(9, 700000, x[:5], model=0))  # nx 5 for the msttr
    bad = trajectory_t()
    bad.utime, bad.first_index, bad.model, bad.nx, bad.num_samples = 800000, 9, 0, 3, 1
    bad.sample_utime, bad.x = [800000], [[1.0, 2.0, 3.0]]
    write("MCBF_PLANT_TRAJECTORY", bad.encode())  # nx 3 for the msttr
    write("MCBF_COMMAND", command(1, 200000) + b"\0\0")  # trailing bytes
    o = obstacles_t()
    o.utime, o.count, o.x, o.y, o.radius, o.vx, o.vy = 0, 0, [], [], [], [], []
    o.position_error, o.radius_error = [], []
    data = o.encode()
    write("MCBF_OBSTACLES", data[:16] + struct.pack(">i", -1))  # negative count
    log.close()

    lg = read_log(path)
    assert lg.undecodable == {"MCBF_STATE": 2, "MCBF_PLANT_TRAJECTORY": 1, "MCBF_COMMAND": 1, "MCBF_OBSTACLES": 1}
    assert any("nx = 3: expected 8" in why for why in lg.problems["MCBF_PLANT_TRAJECTORY"])
    assert any("nx = 5: expected 8" in why for why in lg.problems["MCBF_STATE"])
    assert any("after the end" in why for why in lg.problems["MCBF_COMMAND"])
    assert any("count = -1 < 0" in why for why in lg.problems["MCBF_OBSTACLES"])
    run = run_from_lcm_log(lg, sc)
    np.testing.assert_allclose(run.t, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    assert run.meta["undecodable"]["MCBF_STATE"] == 2
    assert np.isfinite(run.barrier).all()


# ---- scenario bounds (found by fuzz_scenario under UBSan) ----


def test_scenario_refuses_unbounded_simulation():
    """duration / substep beyond 10^6 sub-steps was accepted (the simulator then cast 1e300 / 0.01 to
    int: undefined behaviour, or allocated its log for billions of sub-steps)."""
    from mcbf import _core

    text = 'name = "d"\n[reference]\nsegments = [{ line = 40 }]\n[simulation]\nduration = 1e300\n'
    with pytest.raises(
        ValueError, match=r"^fuzz\.toml: simulation\.duration = 1e\+?300: expected at most 1000000 sub-steps"
    ):
        _core.parse_scenario(text, "fuzz.toml")
    ok = text.replace("1e300", "10000.0")  # exactly 10^6 sub-steps of 0.01 s
    assert _core.parse_scenario(ok, "fuzz.toml").simulation.duration == 10000.0


def test_scenario_huge_period_ratio_is_refused_not_undefined():
    """mpc.ts / simulation.substep = 1e300 was cast to long (UBSan: outside the range of long)."""
    from mcbf import _core

    text = (
        'name = "w"\n[reference]\nsegments = [{ line = 10 }]\n[mpc]\nts = 1e200\n'
        "[simulation]\nsubstep = 1e-100\nduration = 1e-99\n"
    )
    with pytest.raises(ValueError, match=r"simulation.substep = 1e-100: expected a divisor of mpc.ts"):
        _core.parse_scenario(text, "fuzz.toml")


def test_controller_refuses_a_reference_too_long_to_plan():
    """A 10^9 m line made the reference planner cast 2.5e10 cells to int (UBSan) and, below that, plan
    millions of cells; it is refused when the file is read (the load builds the controller), with a
    message naming the file and the reference."""
    from mcbf import _core, controller

    for line, ok in ((1e9, False), (1e6, False), (1000.0, True)):
        text = f'name = "l"\n[reference]\nsegments = [{{ line = {line!r} }}]\n'
        if ok:
            c = controller.Controller(_core.parse_scenario(text, "fuzz.toml"))
            assert math.isfinite(c.reference_duration) and c.reference_duration < 400
        else:
            with pytest.raises(_core.ScenarioError, match=r"fuzz\.toml: reference: the reference takes .* cells"):
                _core.parse_scenario(text, "fuzz.toml")
