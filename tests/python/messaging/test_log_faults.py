"""The log reader and the monitor on LCM logs with faults, written with the lcm module's EventLog from
real encoded messages: an in-process turn90 run (mcbf.simulation.simulate, 8 s) published as
mcbf-plant and mcbf-controller publish it (obstacles, a far box on the shapes channel, the state, the
command and diagnostics answering it, each period's sub-steps), at the control period on the logger's
clock.

- Malformed and refused messages, 20 of each kind on every channel the reader reads: `mcbf log` and
  `mcbf export` read the log whole, count each skipped message with its reason, and keep every good one:
  the good messages, the Run and the summary are those of the same log without the bad ones.
- Command gaps and a controller restart injected (commands and diagnostics left out for states known
  beforehand; the counters of the diagnostics after the gap start again from 0): `mcbf log` reports each
  gap's moment and length, what the vehicle did over it (the distance against the state messages' own
  positions, its speed, the least clearance against the in-process run's), the restart and the segments;
  `mcbf monitor --replay` raises its alarms within two control periods of the injected moments, none
  on the clean log, and says so by its exit status.
"""

from __future__ import annotations

import json
import math
import re
from functools import cache

import numpy as np
import pytest

lcm = pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")
from mcbf.lcmtypes import (  # noqa: E402
    command_t,
    diagnostics_t,
    obstacle_shapes_t,
    obstacles_t,
    state_t,
    trajectory_t,
)

PERIOD_US = 200_000  # turn90's control period (mpc.ts = 0.2 s)
SUBSTEPS = 20  # sub-steps of 0.01 s per period
BASE_US = 1_700_000_000_000_000  # the logger's clock at the run's t = 0
DURATION_S = 8.0
CHANNEL = {
    "state": "MCBF_STATE",
    "obstacles": "MCBF_OBSTACLES",
    "obstacle_shapes": "MCBF_OBSTACLE_SHAPES",
    "command": "MCBF_COMMAND",
    "diagnostics": "MCBF_DIAGNOSTICS",
    "trajectory": "MCBF_PLANT_TRAJECTORY",
}
TYPE = {
    "state": state_t,
    "obstacles": obstacles_t,
    "obstacle_shapes": obstacle_shapes_t,
    "command": command_t,
    "diagnostics": diagnostics_t,
    "trajectory": trajectory_t,
}


@cache
def _sim():
    from mcbf import scenario as S
    from mcbf.simulation import simulate

    sc = S.load("turn90", {"simulation.duration": DURATION_S})
    return sc, simulate(sc)


def _discs(sc, utime):
    m = obstacles_t()
    m.utime, m.count = utime, len(sc.obstacles)
    m.x, m.y = [o.x for o in sc.obstacles], [o.y for o in sc.obstacles]
    m.radius = [o.radius for o in sc.obstacles]
    m.vx, m.vy = [0.0] * m.count, [0.0] * m.count
    m.position_error, m.radius_error = [-1.0] * m.count, [-1.0] * m.count
    return m


def _box(utime):
    """A 2 m × 1 m box far from the path (60, 60), on the shapes channel."""
    m = obstacle_shapes_t()
    m.utime, m.count, m.kind = utime, 1, [1]
    m.x, m.y, m.heading, m.radius = [60.0], [60.0], [0.0], [0.0]
    m.vx, m.vy, m.yaw_rate = [0.0], [0.0], [0.0]
    m.num_vertices, m.total_vertices = [4], 4
    m.vertex_x, m.vertex_y = [1.0, -1.0, -1.0, 1.0], [0.5, 0.5, -0.5, -0.5]
    m.position_error, m.radius_error = [-1.0], [-1.0]
    return m


def _state(k, x, seq=None):
    m = state_t()
    m.utime, m.seq, m.model, m.nx, m.x = k * PERIOD_US, k if seq is None else seq, 0, len(x), [float(v) for v in x]
    return m


def _command(run, k, i, seq=None):
    m = command_t()
    m.utime, m.state_seq, m.state_utime, m.nu = k * PERIOD_US + 300, k if seq is None else seq, k * PERIOD_US, 3
    m.u_safe, m.u_nom = [float(v) for v in run.u_safe[i]], [float(v) for v in run.u_nom[i]]
    m.setpoint, m.setpoint_valid, m.period_s = [0.0] * 3, 1, PERIOD_US / 1e6
    m.status, m.status_text = int(run.status[k]), run.status_names[int(run.status[k])]
    return m


def _diagnostics(run, k, rejected, seq=None):
    m = diagnostics_t()
    m.utime, m.state_seq, m.state_utime = k * PERIOD_US + 300, k if seq is None else seq, k * PERIOD_US
    m.scenario, m.model, m.scheme = run.scenario, run.model, run.scheme
    m.num_barriers, m.barrier_names, m.barrier_values, m.barrier_margins = 0, [], [], []
    m.controller_status = int(run.status[k])
    m.controller_status_text = run.status_names[m.controller_status]
    m.mpc_status, m.filter_status = run.meta["mpc_status"][k], run.meta["filter_status"][k]
    m.guarantee_holds = m.guarantee_covers_uncertainty = 1
    m.mpc_iterations, m.filter_iterations = (int(v) for v in run.qp_iterations[k])
    m.step_time_us, m.filter_time_us = float(run.step_time_us[k]), float(run.filter_time_us[k])
    m.mpc_time_us, m.progress_m = float(run.mpc_time_us[k]), float(run.progress[k])
    m.detour_offset_m, m.blocked, m.on_detour = float(run.detour_offset[k]), int(run.blocked[k]), 0
    m.obstacle_age_s, m.rejected_messages, m.last_rejection = 0.0, rejected, "obstacles: non_finite" if rejected else ""
    m.num_blocking, m.blocking = 0, []
    return m


def _trajectory(run, k, first, last):
    m = trajectory_t()
    m.utime, m.first_index, m.model, m.nx = k * PERIOD_US, first, 0, 8
    m.num_samples = last - first
    m.sample_utime = [round(float(run.t[i]) * 1e6) for i in range(first, last)]
    m.x = [[float(v) for v in run.x[i]] for i in range(first, last)]
    return m


def _events(unanswered=(), restart_at=None, vehicle_restart_at=None):
    """[(receipt µs, channel, bytes)] of the run: per control period k the discs, the box, the state,
    the command and diagnostics answering it (not for k in `unanswered`), that period's sub-steps.
    The diagnostics count 2 rejected messages until `restart_at` (a period), 0 from there: a new daemon.
    From `vehicle_restart_at` on the states' seq starts again from 0: the vehicle restarted."""
    sc, run = _sim()
    out = []
    steps = len(run.control_t)
    for k in range(steps):
        i = k * SUBSTEPS
        ts = BASE_US + k * PERIOD_US
        seq = k - vehicle_restart_at if vehicle_restart_at is not None and k >= vehicle_restart_at else k
        out += [
            (ts + 10, CHANNEL["obstacles"], _discs(sc, k * PERIOD_US).encode()),
            (ts + 20, CHANNEL["obstacle_shapes"], _box(k * PERIOD_US).encode()),
            (ts + 30, CHANNEL["state"], _state(k, run.x[i], seq).encode()),
        ]
        if k not in unanswered:
            rejected = 2 if restart_at is None or k < restart_at else 0
            out += [
                (ts + 330, CHANNEL["command"], _command(run, k, i, seq).encode()),
                (ts + 340, CHANNEL["diagnostics"], _diagnostics(run, k, rejected, seq).encode()),
            ]
        last = min(i + SUBSTEPS, len(run.t)) if k < steps - 1 else len(run.t)
        out.append((ts + 150_000, CHANNEL["trajectory"], _trajectory(run, k, i, last).encode()))
    return out


def _write(path, events):
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for ts, channel, data in sorted(events, key=lambda e: e[0]):
        log.write_event(ts, channel, data)
    log.close()
    return path


def _scenario_file(tmp_path):
    from mcbf import scenario as S

    path = tmp_path / "turn90.toml"
    path.write_text(S.to_toml(_sim()[0]))
    return path


# ---- malformed and refused messages ----


def _good(role, k):
    """A good message of `role` for control period k (to be spoiled)."""
    sc, run = _sim()
    i = k * SUBSTEPS
    return {
        "state": lambda: _state(k, run.x[i]),
        "obstacles": lambda: _discs(sc, k * PERIOD_US),
        "obstacle_shapes": lambda: _box(k * PERIOD_US),
        "command": lambda: _command(run, k, i),
        "diagnostics": lambda: _diagnostics(run, k, 2),
        "trajectory": lambda: _trajectory(run, k, i, i + SUBSTEPS),
    }[role]()


def _spoilt(role, kind, k, rng):
    """(bytes, the reason the reader must give: a regular expression) of a `kind` of bad message on
    `role`'s channel, from the words of the check that refuses it (the apps' wire check and validation)."""
    name = TYPE[role].__name__
    m = _good(role, k)
    if kind == "garbage":
        data = bytes(rng.integers(0, 256, int(rng.integers(9, 80)), dtype=np.uint8))
        return data, rf"{name}: fingerprint [0-9a-f]{{16}} is not that of {name} \(byte 0 of {len(data)}\)"
    if kind == "wrong fingerprint":  # a well-formed message of another type
        other = _box(k * PERIOD_US) if role == "state" else _state(k, np.zeros(8))
        data = other.encode()
        return data, re.escape(f"{name}: fingerprint {data[:8].hex()} is not that of {name} (byte 0 of {len(data)})")
    if kind == "truncated":
        data = m.encode()
        data = data[: len(data) - int(rng.integers(1, len(data) - 8))]
        return data, rf"{name}: .*needs \d+ bytes, \d+ left \(byte \d+ of {len(data)}\)"
    nan = float("nan")
    if kind == "NaN":
        field = {
            "state": "x[2] (v) = nan",
            "obstacles": "x[0] = nan",
            "obstacle_shapes": "x[0] = nan",
            "command": "u_safe[1] = nan",
            "diagnostics": "step_time_us = nan",
            "trajectory": "x[3][4] (theta) = nan",
        }[role]
        if role == "state":
            m.x[2] = nan
        elif role in ("obstacles", "obstacle_shapes"):
            m.x[0] = nan
        elif role == "command":
            m.u_safe[1] = nan
        elif role == "diagnostics":
            m.step_time_us = nan
        else:
            m.x[3][4] = nan
        return m.encode(), "non_finite: " + re.escape(field) + ": expected a finite number"
    if kind == "radius 0":
        m.radius[1] = 0.0
        return m.encode(), r"radius_not_positive: radius\[1\] = 0"
    if kind == "radius < 0":
        m.radius[0] = -1.0
        return (
            m.encode(),
            r"radius_not_positive: radius\[0\] = -1" if role == "obstacles" else r"invalid_shape: .*radius",
        )
    if kind == "not convex":  # the box's corners clockwise
        m.vertex_x, m.vertex_y = m.vertex_x[::-1], m.vertex_y[::-1]
        return m.encode(), r"invalid_shape: obstacles\[0\]\..*not convex and counter-clockwise"
    if kind == "unknown kind":
        m.kind = [7]
        return m.encode(), r"unknown_kind: "
    if kind == "vertex count":  # a box of 3 vertices
        m.num_vertices, m.total_vertices = [3], 3
        m.vertex_x, m.vertex_y = m.vertex_x[:3], m.vertex_y[:3]
        return m.encode(), r"vertex_count: "
    if kind == "negative utime":
        m.utime = -5
        return m.encode(), re.escape("negative_utime: utime = -5: expected >= 0")
    if kind == "wrong model":
        m.model = 4
        return m.encode(), re.escape("model_mismatch: model = 4: expected 0 (msttr) or 1 (ssttr)")
    if kind == "wrong size":
        if role == "command":
            m.nu, m.u_safe, m.u_nom, m.setpoint = 4, [0.0] * 4, [0.0] * 4, [0.0] * 4
            return m.encode(), re.escape("size_mismatch: nu = 4: expected 3 (msttr) or 2 (ssttr)")
        if role == "state":
            m.nx, m.x = 7, m.x[:7]
        else:
            m.nx, m.x = 7, [row[:7] for row in m.x]
        return m.encode(), re.escape("size_mismatch: nx = 7: expected 8 for model 0")
    raise AssertionError(kind)


COMMON = ("garbage", "wrong fingerprint", "truncated", "NaN")
KINDS = {
    "state": (*COMMON, "negative utime", "wrong model", "wrong size"),
    "obstacles": (*COMMON, "radius 0", "radius < 0"),
    "obstacle_shapes": (*COMMON, "radius < 0", "not convex", "unknown kind", "vertex count"),
    "command": (*COMMON, "wrong size"),
    "diagnostics": COMMON,
    "trajectory": (*COMMON, "wrong model", "wrong size"),
}
EACH = 20


def _bad_log(tmp_path):
    """The clean log and the same with EACH bad messages of every kind on every channel, each at a
    random moment of the run; and the reasons expected per channel (regular expressions, EACH each)."""
    rng = np.random.default_rng(7)
    clean = _events()
    steps = len(_sim()[1].control_t)
    bad, expected = list(clean), {}
    for role, kinds in KINDS.items():
        for kind in kinds:
            for _ in range(EACH):
                k = int(rng.integers(0, steps - 1))
                data, why = _spoilt(role, kind, k, rng)
                bad.append((BASE_US + k * PERIOD_US + int(rng.integers(1, PERIOD_US)), CHANNEL[role], data))
                expected.setdefault(CHANNEL[role], []).append(why)
    return _write(tmp_path / "clean.lcm", clean), _write(tmp_path / "bad.lcm", bad), expected


def _assert_runs_equal(got, want):
    from dataclasses import fields

    for f in fields(want):
        a, b = getattr(got, f.name), getattr(want, f.name)
        if f.name == "meta":
            skip = {"lcm_log", "channel_counts", "undecodable", "problems", "notes"}
            assert {k: v for k, v in a.items() if k not in skip} == {k: v for k, v in b.items() if k not in skip}
        elif isinstance(b, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            assert a == b or (a != a and b != b), f.name  # NaN == NaN here


def test_a_log_with_every_kind_of_bad_message_reads_whole(tmp_path, capsys, caplog):
    from mcbf.cli import main
    from mcbf.lcm.log import read_log, run_from_lcm_log

    clean_path, bad_path, expected = _bad_log(tmp_path)
    clean, bad = read_log(clean_path), read_log(bad_path)

    # Every good message kept, byte for byte, in order; nothing else.
    for role in TYPE:
        assert [e.msg.encode() for e in bad.events[role]] == [e.msg.encode() for e in clean.events[role]], role
        assert len(clean.events[role]) > 0, role
    assert clean.undecodable == {} and clean.problems == {}
    # Every bad one counted on its channel, with its reason.
    for channel, patterns in expected.items():
        assert bad.channel_counts[channel] == clean.channel_counts[channel] + len(patterns)
        assert bad.undecodable[channel] == len(patterns), channel
        reasons = [why for why, n in bad.problems[channel].items() for _ in range(n)]
        assert len(reasons) == len(patterns)
        for pattern in set(patterns):  # each kind's reason, EACH times on its channel
            hits = sum(bool(re.search(pattern, why)) for why in reasons)
            assert hits == patterns.count(pattern), (channel, pattern, sorted(bad.problems[channel]))
    assert set(bad.undecodable) == set(CHANNEL.values())

    # The Run is the clean log's.
    sc = _sim()[0]
    run = run_from_lcm_log(bad, sc)
    _assert_runs_equal(run, run_from_lcm_log(clean, sc))
    notes = " | ".join(run.meta["notes"])
    for channel, patterns in expected.items():
        assert f"{len(patterns)} malformed message(s) on {channel} skipped: " in notes

    # mcbf log: the same summary as the clean log's, and the skipped messages said with their reasons.
    scenario = _scenario_file(tmp_path)
    for name, path in (("clean", clean_path), ("bad", bad_path)):
        assert main(["log", str(path), "--scenario", str(scenario), "--out", str(tmp_path / name)]) == 0
    out = capsys.readouterr().out
    summaries = {name: json.loads((tmp_path / name / "summary.json").read_text()) for name in ("clean", "bad")}
    assert summaries["bad"]["runs"] == summaries["clean"]["runs"]
    assert summaries["bad"]["lcm"]["undecodable"] == {ch: len(p) for ch, p in expected.items()}
    assert summaries["bad"]["lcm"]["problems"] == bad.problems
    report = (tmp_path / "bad" / "report.md").read_text()
    for channel, patterns in expected.items():
        assert f"note: {len(patterns)} malformed message(s) on {channel} skipped: " in out
        assert f"- {len(patterns)} malformed message(s) on {channel} skipped: " in report

    # mcbf export: the same messages per topic as the clean log's, and it says what it skipped.
    counts = {}
    for name, path in (("clean", clean_path), ("bad", bad_path)):
        caplog.clear()
        assert main(["export", str(path), "--scenario", str(scenario), "--mcap", str(tmp_path / f"{name}.mcap")]) == 0
        counts[name] = capsys.readouterr().out.split("MB): ")[1]
        said = [r.getMessage() for r in caplog.records if r.name == "mcbf.lcm.log"]
        assert len(said) == (len(expected) if name == "bad" else 0), said
    assert counts["bad"] == counts["clean"]
    assert all(f"{len(p)} malformed message(s) on {ch} skipped: " in " ".join(said) for ch, p in expected.items())


# ---- command gaps and controller restarts ----

GAP = range(12, 19)  # states 12..18 unanswered: a gap of 7 periods from t = 2.4 s to 3.8 s
RESTART = 19  # the daemon that answers state 19 is a new one (its counters start from 0)
TAIL = range(36, 41)  # the controller dies for good after answering state 35


def _gap_log(tmp_path):
    return _write(tmp_path / "gaps.lcm", _events(unanswered=(*GAP, *TAIL), restart_at=RESTART))


def test_mcbf_log_reports_each_command_gap_and_restart(tmp_path, capsys):
    from mcbf.cli import main
    from mcbf.lcm.log import read_log

    sim = _sim()[1]
    path = _gap_log(tmp_path)
    assert main(["log", str(path), "--scenario", str(_scenario_file(tmp_path)), "--out", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    doc = json.loads((tmp_path / "r" / "summary.json").read_text())["lcm"]
    gaps, restarts, segments = doc["command_gaps"], doc["controller_restarts"], doc["segments"]
    assert len(gaps) == 2, gaps
    T = PERIOD_US / 1e6
    states = {e.msg.seq: e.msg for e in read_log(path).events["state"]}  # the state messages' own positions

    def travelled(first, last):  # along the states, chord by chord
        return sum(math.dist(states[k].x[:2], states[k + 1].x[:2]) for k in range(first, last))

    for g, (first, last, until_end) in zip(gaps, ((GAP[0], GAP[-1] + 1, False), (TAIL[0], TAIL[-1], True))):
        assert g["start_s"] == pytest.approx(first * T, abs=1e-9)
        assert g["end_s"] == pytest.approx(last * T, abs=1e-9)
        assert g["length_s"] == pytest.approx((last - first) * T, abs=1e-9)
        assert g["unanswered_states"] == (len(TAIL) if until_end else len(GAP))
        assert g["until_end"] is until_end
        chords = travelled(first, last)
        # The sub-steps' path is at least the chords between the states, and close to them (0.8 m chords
        # of a path turning at most 1/8 m⁻¹: well under 1 mm each).
        assert chords - 1e-9 <= g["distance_m"] <= chords + 1e-3 * (last - first), (g["distance_m"], chords)
        assert g["distance_m"] > 2.0  # it drove on meanwhile (4 m/s)
        assert g["speed_start_mps"] == states[first].x[2] and g["speed_end_mps"] == states[last].x[2]
        inside = (sim.t >= first * T - 1e-9) & (sim.t <= last * T + 1e-9)
        assert g["min_clearance_m"] == pytest.approx(float(sim.clearance[inside].min()), abs=1e-9)
    assert gaps[0]["controller_restarted"] and not gaps[1]["controller_restarted"]
    assert len(restarts) == 1
    assert restarts[0]["t_s"] == pytest.approx(RESTART * T, abs=1e-9)
    assert restarts[0]["after_gap_s"] == pytest.approx(len(GAP) * T, abs=1e-9)
    assert "rejected messages 2 -> 0" in restarts[0]["why"]
    assert [(s["start_s"], s["end_s"], s["answered_states"], s["controller"]) for s in segments] == [
        (0.0, pytest.approx((GAP[0] - 1) * T), GAP[0], 0),
        (pytest.approx(RESTART * T), pytest.approx((TAIL[0] - 1) * T), TAIL[0] - RESTART, 1),
    ]
    report = (tmp_path / "r" / "report.md").read_text()
    assert "## Command gaps and controller restarts" in report
    assert f"| 1 | {GAP[0] * T:.2f} | {RESTART * T:.2f} | {len(GAP) * T:.2f} | {len(GAP)} |" in report
    assert f"- t = {RESTART * T:.2f} s, after a gap of {len(GAP) * T:.2f} s: its counters went back" in report
    assert f"command gap 1: {GAP[0] * T:.2f}–{RESTART * T:.2f} s ({len(GAP) * T:.2f} s, {len(GAP)} state(s)" in out
    assert f"the controller restarted at t = {RESTART * T:.2f} s" in out

    # The clean log: no gap, no restart, one segment; the report says so.
    clean = _write(tmp_path / "clean.lcm", _events())
    assert main(["log", str(clean), "--scenario", str(_scenario_file(tmp_path)), "--out", str(tmp_path / "c")]) == 0
    doc = json.loads((tmp_path / "c" / "summary.json").read_text())["lcm"]
    assert doc["command_gaps"] == [] and doc["controller_restarts"] == [] and len(doc["segments"]) == 1
    assert "no command gap, no restart" in (tmp_path / "c" / "report.md").read_text()


def test_the_monitor_replays_a_log_on_its_own_clock(tmp_path, capsys):
    """The gap and restart log through `mcbf monitor --replay`: the unanswered states raise their alarm
    within two periods of the first one's receipt, the restart its own at the new daemon's first answer;
    the clean log none, and the exit status of --fail-on-alarm says which."""
    from mcbf.cli import main
    from mcbf.lcm.monitor import replay

    T = PERIOD_US / 1e6
    snap = replay(_gap_log(tmp_path))
    first = {}
    for t, kind, text in snap["transitions"]:
        if text is not None:
            first.setdefault(kind, t)
    t0 = 10e-6  # the log's first event: the discs of state 0
    assert set(first) == {"no command answers the states", "the controller restarted"}, snap["transitions"]
    fault = GAP[0] * T + 30e-6 - t0  # receipt of the first unanswered state
    assert 0 < first["no command answers the states"] - fault <= 2 * T
    answer = RESTART * T + 330e-6 - t0  # the new daemon's first command
    assert 0 <= first["the controller restarted"] - answer <= 2 * T
    ends = [t for t, kind, text in snap["transitions"] if kind == "no command answers the states" and text is None]
    assert ends and ends[0] == pytest.approx(answer, abs=1e-6)  # answered again at the restart
    # The controller that died for good: alarmed again, within two periods of the first state unanswered.
    again = [t for t, kind, text in snap["transitions"] if kind == "no command answers the states" and text]
    assert len(again) == 2 and 0 < again[1] - (TAIL[0] * T + 30e-6 - t0) <= 2 * T
    out = capsys.readouterr().out
    assert "ALARM: no command answers the states" in out and "ALARM: the controller restarted 1 time(s)" in out

    gaps = tmp_path / "gaps.lcm"
    clean = _write(tmp_path / "clean.lcm", _events())
    assert replay(clean)["fired"] == {}
    capsys.readouterr()
    assert main(["monitor", "--replay", str(clean), "--fail-on-alarm"]) == 0
    assert "no alarm fired" in capsys.readouterr().out
    assert main(["monitor", "--replay", str(gaps), "--fail-on-alarm"]) == 1
    err = capsys.readouterr().err
    assert "mcbf monitor: alarms fired: no command answers the states (2×); the controller restarted (1×)" in err
    assert main(["monitor", "--replay", str(gaps)]) == 0  # without the flag, a view only


def test_the_monitor_sees_a_new_daemon_waiting_and_a_vehicle_starting_again(tmp_path):
    """A `waiting` command after answers (only a daemon that has seen no state says so: a new one)
    and a state stream whose seq starts again from 0 (the vehicle restarted): each alarm begins at
    the message that shows it, and nothing else is alarmed (every state is still answered)."""
    from mcbf.lcm.monitor import replay

    _, run = _sim()
    waiting = command_t()
    waiting.utime, waiting.state_seq, waiting.state_utime, waiting.nu = 0, -1, -1, 3
    waiting.u_safe, waiting.u_nom, waiting.setpoint = [0.0] * 3, [0.0] * 3, [0.0] * 3
    waiting.period_s, waiting.status, waiting.status_text = 0.2, run.status_names.index("waiting"), "waiting"
    at = BASE_US + 10 * PERIOD_US + 100_000  # between the answer to state 10 and state 11
    events = [*_events(vehicle_restart_at=25), (at, CHANNEL["command"], waiting.encode())]
    snap = replay(_write(tmp_path / "restarts.lcm", events))
    began = {kind: t for t, kind, text in reversed(snap["transitions"]) if text is not None}
    assert set(began) == {"the controller restarted", "the state stream restarted"}, snap["transitions"]
    t0 = BASE_US + 10  # the log's first event
    assert began["the controller restarted"] == pytest.approx((at - t0) / 1e6, abs=1e-6)
    assert began["the state stream restarted"] == pytest.approx(25 * PERIOD_US / 1e6 + 20e-6, abs=1e-6)
    assert snap["restarts"] == 1 and snap["state_restarts"] == 1


def test_replay_answers_bad_input_with_a_line(tmp_path, capsys):
    from mcbf.cli import main

    cases = [
        (["--replay", str(tmp_path / "none.lcm")], f"{tmp_path / 'none.lcm'}: no such log file"),
        (
            ["--replay", str(tmp_path / "text.lcm")],
            f"{tmp_path / 'text.lcm'}: no LCM events (not a log of lcm-logger?)",
        ),
        (
            ["--replay", str(tmp_path / "text.lcm"), "--duration", "3"],
            "--replay reads a log: --duration does not apply to it",
        ),
        (["--obstacle-timeout", "-1"], "--obstacle-timeout -1: expected >= 0 s (0: not judged)"),
    ]
    (tmp_path / "text.lcm").write_text("not a log\n")
    for args, line in cases:
        assert main(["monitor", *args]) == 2, args
        err = capsys.readouterr().err
        assert err == f"mcbf monitor: {line}\n", err
