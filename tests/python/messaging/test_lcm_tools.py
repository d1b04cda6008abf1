"""The Python LCM tools without a network: the monitor over memq:// (counts, last status, minimum barrier,
latency matched by state_seq), and the log reader on a log written with the PyPI lcm EventLog (commands
held between states, control steps counted once per answered state)."""

from __future__ import annotations

import numpy as np
import pytest

lcm = pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")
from mcbf.lcmtypes import command_t, diagnostics_t, obstacles_t, state_t, trajectory_t  # noqa: E402


def _state(seq, utime, x):
    m = state_t()
    m.utime, m.seq, m.model, m.nx, m.x = utime, seq, 0, len(x), list(map(float, x))
    return m


def _command(seq, utime, u, status="ok", code=0):
    m = command_t()
    m.utime, m.state_seq, m.state_utime, m.nu = utime + 50, seq, utime, len(u)
    m.u_safe, m.u_nom, m.setpoint, m.status, m.status_text = list(u), list(u), list(u), code, status
    return m


def _diag(seq, utime, values, names):
    m = diagnostics_t()
    m.utime, m.state_seq, m.state_utime = utime + 50, seq, utime
    m.scenario, m.model, m.scheme = "turn90", "msttr", "multi-cbf"
    m.num_barriers, m.barrier_names, m.barrier_values = len(values), names, list(values)
    m.barrier_margins = [1.0] * len(values)
    m.controller_status_text, m.last_rejection = "ok", ""
    m.obstacle_age_s = 0.0
    m.step_time_us = 42.0
    return m


def test_monitor_over_memq():
    from mcbf.lcm.monitor import Monitor

    lc = lcm.LCM("memq://")
    mon = Monitor(lc)
    for k in range(5):
        lc.publish("MCBF_STATE", _state(k, k * 200000, np.zeros(8)).encode())
        lc.publish("MCBF_COMMAND", _command(k, k * 200000, [0.0, 0.1, 0.0]).encode())
        lc.publish("MCBF_DIAGNOSTICS", _diag(k, k * 200000, [5.0 - k, 3.0, 7.0], ["a", "b", "c"]).encode())
    lc.publish("MCBF_COMMAND", _command(-1, -1, [-1.0, 0, 0], "stale_state", 7).encode())
    mon.spin(0.3)
    s = mon.snapshot()
    assert s["totals"] == {"MCBF_STATE": 5, "MCBF_COMMAND": 6, "MCBF_DIAGNOSTICS": 5}
    assert s["last_status"] == "stale_state" and s["last_state_seq"] == -1
    assert s["min_barrier"] == 1.0 and s["min_barrier_name"] == "a"  # last diagnostics: min(1, 3, 7)
    assert s["latency_p50_us"] is not None and s["latency_p50_us"] >= 0
    assert "MCBF_STATE" in mon.render()


def _discs(sc, utime, position_error=None, radius_error=None):
    """turn90's discs at rest at `utime`, declaring `position_error`, `radius_error` (default: none)."""
    o = obstacles_t()
    o.utime, o.count = utime, len(sc.obstacles)
    o.x = [ob.x for ob in sc.obstacles]
    o.y = [ob.y for ob in sc.obstacles]
    o.radius = [ob.radius for ob in sc.obstacles]
    o.vx = [0.0] * o.count
    o.vy = [0.0] * o.count
    o.position_error = list(position_error) if position_error is not None else [-1.0] * o.count
    o.radius_error = list(radius_error) if radius_error is not None else [-1.0] * o.count
    return o


def _hand_log(path, sc, obstacles=None, before=()):
    """A hand-made log of 3 control steps (period 0.2 s, sub-step 0.1 s) of turn90 (a resent state at
    the second), with the events obstacles(k, utime) -> [(channel, message or bytes)] before each state
    (default: its discs), and the (channel, bytes) events `before` first."""
    log = lcm.EventLog(str(path), "w", overwrite=True)
    x = np.zeros(8)
    x[2] = 4.0
    ts = 1

    def write(channel, msg):
        nonlocal ts
        log.write_event(ts, channel, msg if isinstance(msg, bytes) else msg.encode())
        ts += 10

    for channel, data in before:
        write(channel, data)
    names = ["n"]
    for k in range(3):
        utime = k * 200000
        for event in obstacles(k, utime) if obstacles else [("MCBF_OBSTACLES", _discs(sc, utime))]:
            write(*event)
        xs = x.copy()
        xs[0] = k
        write("MCBF_STATE", _state(k, utime, xs))
        if k == 1:
            write("MCBF_STATE", _state(k, utime, xs))  # a resend
        for _ in range(2 if k == 1 else 1):
            write("MCBF_COMMAND", _command(k, utime, [float(k), 0.0, 0.0]))
            write("MCBF_DIAGNOSTICS", _diag(k, utime, [1.0], names))
        tr = trajectory_t()
        tr.utime, tr.first_index, tr.model, tr.nx, tr.num_samples = utime, 2 * k, 0, 8, 2
        tr.sample_utime = [utime, utime + 100000]
        a, b = xs.copy(), xs.copy()
        b[0] += 0.5
        tr.x = [list(a), list(b)]
        write("MCBF_PLANT_TRAJECTORY", tr)
    log.close()
    return path


def test_log_reader_holds_commands_and_counts_steps(tmp_path):
    """A hand-made log of 3 control steps (period 0.2 s, sub-step 0.1 s) of turn90: the Run holds each
    command from its state's time, has one control step per answered state (a resent state once), and the
    sub-step grid from the trajectory channel."""
    from mcbf import scenario as S
    from mcbf.lcm.log import read_log, run_from_lcm_log

    sc = S.load("turn90", {"simulation.substep": 0.1})
    run = run_from_lcm_log(read_log(_hand_log(tmp_path / "hand.lcm", sc)), sc)
    np.testing.assert_allclose(run.t, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(run.x[:, 0], [0, 0.5, 1, 1.5, 2, 2.5])
    np.testing.assert_allclose(run.u_safe[:, 0], [0, 0, 1, 1, 2, 2])  # held from each state's time
    assert len(run.control_t) == 3
    np.testing.assert_allclose(run.control_t, [0.0, 0.2, 0.4])
    assert run.barrier.shape[0] == 6 and np.isfinite(run.barrier).all()
    assert run.meta["grid_channel"] == "MCBF_PLANT_TRAJECTORY"
    assert run.meta["latency_us"]["count"] == 3
    assert run.scheme == "multi-cbf"
    np.testing.assert_array_equal(run.obstacle_errors, np.full((len(sc.obstacles), 2), -1.0))  # none declared


def test_log_reader_reads_each_obstacles_declared_error(tmp_path):
    """Obstacles that declare their own errors (turn90's discs, then a box on the shapes channel): the
    Run carries each one's [position_error, radius_error] as the last messages declared them, in the
    daemon's order (the discs, then the shapes); a negative one (the default) as it was sent."""
    from mcbf import scenario as S
    from mcbf.lcm.log import read_log, run_from_lcm_log
    from mcbf.lcmtypes import obstacle_shapes_t

    sc = S.load("turn90", {"simulation.substep": 0.1})
    n = len(sc.obstacles)
    assert n >= 2
    box = obstacle_shapes_t()
    box.utime, box.count, box.kind = 0, 1, [1]
    box.x, box.y, box.heading, box.radius = [60.0], [60.0], [0.0], [0.0]
    box.vx, box.vy, box.yaw_rate = [0.0], [0.0], [0.0]
    box.num_vertices, box.total_vertices = [4], 4
    box.vertex_x, box.vertex_y = [1.0, -1.0, -1.0, 1.0], [0.5, 0.5, -0.5, -0.5]
    box.position_error, box.radius_error = [0.125], [0.0]

    def obstacles(k, utime):  # the declared errors change at the last message: the Run has those
        first = [0.5] * n if k < 2 else [0.02] + [-1.0] * (n - 2) + [0.25]
        return [("MCBF_OBSTACLES", _discs(sc, utime, first, [0.0] + [-3.0] * (n - 1)))]

    path = _hand_log(tmp_path / "errors.lcm", sc, obstacles, before=[("MCBF_OBSTACLE_SHAPES", box.encode())])
    lg = read_log(path)
    assert lg.undecodable == {}
    run = run_from_lcm_log(lg, sc)
    want = [[0.02, 0.0]] + [[-1.0, -3.0]] * (n - 2) + [[0.25, -3.0], [0.125, 0.0]]
    np.testing.assert_array_equal(run.obstacle_errors, want)
    assert run.obstacles.shape[1] == n + 1
    # Saved and loaded with the run.
    from mcbf.run import Run

    np.testing.assert_array_equal(Run.load(run.save(tmp_path / "out")).obstacle_errors, want)


def test_monitor_counts_malformed_messages_and_keeps_running():
    """A truncated message (struct.error inside lcm-gen's Python decode) or bytes of another type are
    counted as undecodable; the monitor goes on with the good ones."""
    from mcbf.lcm.monitor import Monitor

    lc = lcm.LCM("memq://")
    mon = Monitor(lc)
    good = _state(0, 0, np.zeros(8)).encode()
    lc.publish("MCBF_STATE", good[:-5])  # truncated
    lc.publish("MCBF_STATE", good + b"\x00")  # trailing byte
    lc.publish("MCBF_COMMAND", good)  # a state_t on the command channel
    lc.publish("MCBF_DIAGNOSTICS", b"\x00" * 3)
    lc.publish("MCBF_STATE", good)
    lc.publish("MCBF_COMMAND", _command(0, 0, [0.0, 0.1, 0.0]).encode())
    mon.spin(0.3)
    s = mon.snapshot()
    assert mon.undecodable == 4
    assert s["last_status"] == "ok" and s["last_state_seq"] == 0


def test_monitor_raises_its_own_alarms():
    """The monitor says what it sees: states with no command answering them (a controller that died),
    a controller whose counters went back (restarted), a measurement the declared uncertainty cannot
    explain, a weakened status. A healthy stream raises none."""
    import time

    from mcbf.lcm.monitor import Monitor

    lc = lcm.LCM("memq://")
    mon = Monitor(lc)

    def step(k, answer=True, rejected=0, fail_safe=0, exceeded=0, status="ok"):
        lc.publish("MCBF_STATE", _state(k, k * 200000, np.zeros(8)).encode())
        if answer:
            c = _command(k, k * 200000, [0.0, 0.0, 0.0], status)
            c.period_s = 0.1
            lc.publish("MCBF_COMMAND", c.encode())
            d = _diag(k, k * 200000, [1.0], ["a"])
            d.rejected_messages, d.fail_safe_commands, d.uncertainty_exceeded = rejected, fail_safe, exceeded
            d.guarantee_holds = d.guarantee_covers_uncertainty = 1 - exceeded
            lc.publish("MCBF_DIAGNOSTICS", d.encode())
        mon.spin(0.1)

    for k in range(5):
        step(k, rejected=3, fail_safe=1)
    assert mon.alarms() == []
    assert "ALARM" not in mon.render()
    start = time.monotonic()
    k = 5
    while time.monotonic() - start < 0.8:  # the controller stops answering; states go on
        step(k, answer=False)
        k += 1
    alarms = mon.alarms()
    assert len(alarms) == 1 and alarms[0].startswith("no command answers the states for "), alarms
    step(k, rejected=0, fail_safe=0)  # a new controller answers: its counters start from 0
    assert mon.snapshot()["restarts"] == 1
    assert mon.alarms() == ["the controller restarted 1 time(s) (its counters went back)"]
    step(k + 1, exceeded=1, status="relaxed")
    alarms = mon.alarms()
    assert "uncertainty exceeded: a measurement the declared uncertainty cannot explain" in alarms
    assert "status relaxed: the guarantee is weakened" in alarms
    text = mon.render()
    assert "ALARM: status relaxed" in text and "uncertainty exceeded: yes" in text
    assert "answers per status: ok 6, relaxed 1" in text
    mon.spin(0.7)  # nothing at all: the state stream stopped too
    assert any(a.startswith("no state for ") for a in mon.alarms())
    assert set(mon.fired) >= {
        "no command answers the states",
        "no state",
        "uncertainty exceeded: a measurement the declared uncertainty cannot explain",
        "status relaxed: the guarantee is weakened",
    }


def test_the_monitor_says_by_its_exit_status_whether_an_alarm_fired(monkeypatch, capsys):
    from mcbf.cli import main
    from mcbf.lcm import monitor as monitor_module

    fired = {"no state": 3}
    monkeypatch.setattr(monitor_module, "monitor", lambda *a, **k: {"fired": fired})
    assert main(["monitor", "--duration", "1", "--fail-on-alarm"]) == 1
    assert "mcbf monitor: alarms fired: no state (3×)" in capsys.readouterr().err
    assert main(["monitor", "--duration", "1"]) == 0  # without the flag, a view only
    fired.clear()
    assert main(["monitor", "--duration", "1", "--fail-on-alarm"]) == 0


def test_the_lcm_tools_answer_a_missing_route_with_a_line(monkeypatch, capsys):
    """Without a multicast route (a fresh container) `mcbf monitor` says what to do, in one line, and
    exits 2: no traceback."""
    from mcbf.cli import main
    from mcbf.lcm import connect

    monkeypatch.setattr(connect, "multicast_problem", lambda url: "no route for 239.255.76.67 (test)")
    assert main(["monitor", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "mcbf monitor: no route for 239.255.76.67 (test)"


def test_open_lcm_turns_a_failure_to_open_into_a_value_error(monkeypatch):
    from mcbf.lcm import connect

    def refuse(*args):
        raise RuntimeError("Couldn't create LCM")

    monkeypatch.setattr(connect, "multicast_problem", lambda url: None)
    monkeypatch.setattr(lcm, "LCM", refuse)
    with pytest.raises(ValueError, match=r"cannot open LCM \(udpm://10.0.0.1:1\): Couldn't create LCM"):
        connect.open_lcm("udpm://10.0.0.1:1")


def test_apps_are_found_beside_the_interpreter_without_path():
    """`.venv/bin/mcbf lcm-demo` run by its path, with neither the venv on PATH nor a build tree set:
    the apps that `pip install .` put beside the interpreter are found there."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    here = Path(sys.executable).parent
    if not (here / "mcbf-plant").is_file():
        pytest.skip(f"no mcbf-plant beside {sys.executable} (the package was not installed with the apps)")
    env = {k: v for k, v in os.environ.items() if k != "MCBF_BUILD_DIR"}
    env["PATH"] = "/usr/bin:/bin"
    out = subprocess.run(
        [sys.executable, "-c", "from mcbf.lcm.demo import find_app; print(find_app('mcbf-plant'))"],
        env=env,
        capture_output=True,
        text=True,
        cwd="/",
    )
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()).resolve() == (here / "mcbf-plant").resolve()


def test_the_controller_takes_a_shipped_scenario_name(tmp_path):
    """`mcbf-controller --scenario turn90` from a folder without such a file: the shipped scenario, as
    `mcbf run turn90` takes it (memq://: nothing leaves the process)."""
    import signal
    import subprocess
    import time

    from mcbf.lcm.demo import find_app

    try:
        exe = find_app("mcbf-controller")
    except FileNotFoundError as e:
        pytest.skip(str(e))
    proc = subprocess.Popen(
        [str(exe), "--scenario", "turn90", "--lcm-url", "memq://"], cwd=tmp_path, stderr=subprocess.PIPE, text=True
    )
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "mcbf-controller: turn90, msttr multi-cbf" in err
    assert "mcbf-controller: covering points ([[safety.points]]): tractor 1 disc of rho 3.6 m" in err


@pytest.mark.parametrize("app", ["mcbf-controller", "mcbf-plant"])
def test_the_apps_refuse_a_covering_that_leaves_a_box_out(tmp_path, app):
    """A scenario whose covering (the paper's discs) leaves the default tractor's nose out: neither app
    starts (exit 2), and each says which box, which corner, and what to do instead."""
    import subprocess

    from mcbf.lcm.demo import find_app

    try:
        exe = find_app(app)
    except FileNotFoundError as e:
        pytest.skip(str(e))
    scenario = tmp_path / "paper.toml"
    scenario.write_text('name = "paper"\n[reference]\nsegments = [{ line = 30.0 }]\n[safety]\ncovering = "paper"\n')
    r = subprocess.run(
        [str(exe), "--scenario", str(scenario), "--lcm-url", "memq://"],
        capture_output=True,
        text=True,
        timeout=30,
        cwd=tmp_path,
    )
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert f'{app}: {scenario}: safety.covering = "paper": the tractor\'s box (3.5 m ahead' in r.stderr, r.stderr
    assert "the front-left corner (3.500, 1.000)" in r.stderr and "footprint covering" in r.stderr, r.stderr


def test_log_reader_skips_malformed_disc_messages_and_follows_a_changing_count(tmp_path):
    """Garbage bytes and a disc message with a NaN among good ones on MCBF_OBSTACLES, and the controller
    seeing only turn90's first obstacle for one control step: the log reads (mcbf log and mcbf export
    too), the bad messages are skipped and counted with their reasons (summary.json, report.md), and
    obstacle 1 is judged only where the controller had it: there its clearances are those of the log
    without the gap, elsewhere inf, and its barriers NaN."""
    import json
    import math

    from mcbf import scenario as S
    from mcbf.cli import main
    from mcbf.lcm.log import read_log, run_from_lcm_log

    sc = S.load("turn90", {"simulation.substep": 0.1})
    assert len(sc.obstacles) == 2

    def obstacles(k, utime):
        nan = _discs(sc, utime)
        nan.x[0] = math.nan
        good = _discs(sc, utime)
        if k == 1:  # the second obstacle unseen for this control step
            good.count, good.x, good.y, good.radius = 1, good.x[:1], good.y[:1], good.radius[:1]
            good.vx, good.vy, good.position_error, good.radius_error = [0.0], [0.0], [-1.0], [-1.0]
        return [("MCBF_OBSTACLES", b"\x01\x02\x03 not an lcm message"), ("MCBF_OBSTACLES", good)] + (
            [("MCBF_OBSTACLES", nan)] if k == 2 else []
        )

    path = _hand_log(tmp_path / "bad.lcm", sc, obstacles)
    lg = read_log(path)
    assert lg.undecodable == {"MCBF_OBSTACLES": 4}
    assert lg.problems == {
        "MCBF_OBSTACLES": {
            "obstacles_t: fingerprint 010203206e6f7420 is not that of obstacles_t (byte 0 of 22)": 3,
            "non_finite: x[0] = nan: expected a finite number": 1,
        }
    }
    run = run_from_lcm_log(lg, sc)
    whole = run_from_lcm_log(read_log(_hand_log(tmp_path / "good.lcm", sc)), sc)
    gap = np.zeros(len(run.t), dtype=bool)
    gap[2:4] = True  # t = 0.2, 0.3: after the message of the second control step, before the third's
    assert run.clearance_per_obstacle.shape == (6, 2, 2)
    np.testing.assert_array_equal(run.clearance_per_obstacle[:, :, 0], whole.clearance_per_obstacle[:, :, 0])
    np.testing.assert_array_equal(run.clearance_per_obstacle[~gap, :, 1], whole.clearance_per_obstacle[~gap, :, 1])
    assert np.isinf(run.clearance_per_obstacle[gap, :, 1]).all()
    np.testing.assert_array_equal(run.clearance[gap], whole.clearance_per_obstacle[gap, :, 0])
    of_1 = [i for i, name in enumerate(run.barrier_names) if name.endswith("obstacle[1]")]
    assert of_1 and np.isnan(run.barrier[gap][:, of_1]).all()
    np.testing.assert_array_equal(run.barrier[~gap][:, of_1], whole.barrier[~gap][:, of_1])
    np.testing.assert_array_equal(run.obstacles[gap, 1], whole.obstacles[gap, 1])  # drawn where it was
    notes = " | ".join(run.meta["notes"])
    assert "4 malformed message(s) on MCBF_OBSTACLES skipped: " in notes
    assert "non_finite: x[0] = nan: expected a finite number (1×)" in notes
    assert "the number of obstacles changes in the log (discs [1, 2], shapes [])" in notes

    scenario = tmp_path / "turn90.toml"
    scenario.write_text(S.to_toml(sc))
    assert main(["log", str(path), "--scenario", str(scenario), "--out", str(tmp_path / "report")]) == 0
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert summary["lcm"]["undecodable"] == {"MCBF_OBSTACLES": 4}
    assert summary["lcm"]["problems"] == lg.problems
    assert "non_finite: x[0] = nan: expected a finite number (1×)" in (tmp_path / "report" / "report.md").read_text()
    mcap = tmp_path / "bad.mcap"
    assert main(["export", str(path), "--scenario", str(scenario), "--mcap", str(mcap)]) == 0
    assert mcap.stat().st_size > 0


def test_log_reader_refuses_a_log_whose_obstacles_it_cannot_read(tmp_path):
    """Every message on MCBF_OBSTACLES unreadable (here: the bytes of another layout): judged without its
    obstacles the run would look safe. The reader refuses it, naming the channel and the reason, and
    `mcbf log` answers with that line."""
    from mcbf import scenario as S
    from mcbf.cli import main
    from mcbf.lcm.log import read_log, run_from_lcm_log

    sc = S.load("turn90", {"simulation.substep": 0.1})
    other = b"\x0d\x59\xed\x9f\x5b\x7e\xc6\xe9" + bytes(40)  # a fingerprint that is not obstacles_t's
    path = _hand_log(tmp_path / "old.lcm", sc, lambda k, utime: [("MCBF_OBSTACLES", other)])
    with pytest.raises(ValueError, match=r"none of the 3 message\(s\) on MCBF_OBSTACLES can be read \(obstacles_t: "):
        run_from_lcm_log(read_log(path), sc)
    scenario = tmp_path / "turn90.toml"
    scenario.write_text(S.to_toml(sc))
    assert main(["log", str(path), "--scenario", str(scenario), "--out", str(tmp_path / "report")]) != 0
