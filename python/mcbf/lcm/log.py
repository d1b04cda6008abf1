"""LCM logs (recorded by lcm-logger) of mcbf-plant + mcbf-controller, rebuilt into a Run.

The Run has the same layout as an in-process simulation (mcbf.simulation.simulate), so metrics, plots and
report.md are computed from a log exactly as from a simulation:

- the fine grid: every sub-step's true state from MCBF_PLANT_TRAJECTORY (mcbf-plant publishes the sub-steps
  of each control period in one trajectory_t); a log of a vehicle without that channel falls back to
  MCBF_STATE (one sample per control period, noted in meta);
- inputs: the command answering the latest state at or before each sample (by the state's utime), held;
- control steps: one per answered state (diagnostics with state_seq >= 0; resent states counted once);
- judged quantities (barriers of the full multi-CBF set, clearances, reference, poses): the simulator's
  judge in C++ (mcbf._core.judge_trajectory) on the obstacles the controller had at each sample, as the
  daemon puts them together: the latest MCBF_OBSTACLES message's discs, then the latest
  MCBF_OBSTACLE_SHAPES message's obstacles (any shape), each moved at its constant velocity (and turn
  rate) to the sample's time. A message the controller would refuse (a disc with a NaN, a shape that is
  not convex...) is skipped as it skipped it, and counted with its reason (meta "problems", a note). When
  the number of obstacles changes, the Run has the most the controller had at once: obstacle j is the
  j-th of the union at each sample, judged only while there is one (clearance inf, barrier NaN otherwise);
- declared errors (Run.obstacle_errors): each obstacle's, as the last message that had it declared it.
Time: t = (utime - utime of the first state) / 1e6, the controller daemon's own time base.
When the state stream restarts within the log (seq going back), the last run is used and noted in meta.
That run is read in segments (meta "command_gaps", "controller_restarts", "segments"): a command gap is
where answers stop for more than GAP_PERIODS control periods, with what the plant did meanwhile on the
grid; a controller restart is where a new daemon answers (its counters went back, or it said waiting).
"""

from __future__ import annotations

import itertools
import logging
import math
import re
import struct
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mcbf import _core, names
from mcbf.run import BODIES, Run

#: Default channel names (the apps' defaults).
CHANNELS = {
    "state": "MCBF_STATE",
    "obstacles": "MCBF_OBSTACLES",
    "obstacle_shapes": "MCBF_OBSTACLE_SHAPES",
    "command": "MCBF_COMMAND",
    "diagnostics": "MCBF_DIAGNOSTICS",
    "trajectory": "MCBF_PLANT_TRAJECTORY",
}

_MODEL_CODES = {0: "msttr", 1: "ssttr"}
_logger = logging.getLogger(__name__)


def lcmtypes():
    """The generated message classes (mcbf.lcmtypes), with a clear error when they were not built."""
    try:
        from mcbf.lcmtypes import (
            command_t,
            diagnostics_t,
            obstacle_shapes_t,
            obstacles_t,
            state_t,
            trajectory_t,
        )
    except ImportError as e:  # pragma: no cover - a build without lcm-gen
        raise RuntimeError(
            "mcbf.lcmtypes is missing: the package was built without lcm-gen (install liblcm-bin)"
        ) from e
    return {
        "state": state_t,
        "obstacles": obstacles_t,
        "obstacle_shapes": obstacle_shapes_t,
        "command": command_t,
        "diagnostics": diagnostics_t,
        "trajectory": trajectory_t,
    }


@dataclass
class Event:
    timestamp: int  # receipt time at the logger [µs]
    msg: Any  # an lcm-gen message (mcbf.lcmtypes: untyped)


@dataclass
class LcmLog:
    """The decoded messages of a log, per role (state, obstacles, obstacle_shapes, command, diagnostics,
    trajectory)."""

    path: Path
    events: dict[str, list[Event]]
    channel_counts: dict[str, int]  # every channel in the log, decoded or not
    undecodable: dict[str, int] = field(default_factory=dict)  # per channel: malformed events skipped
    problems: dict[str, dict[str, int]] = field(default_factory=dict)  # per channel: why, and how often


# ---- checked decoding ----
#
# lcm-gen's Python decode raises struct.error on a truncated message or a negative count, ignores bytes
# after the end, and replaces invalid UTF-8 in strings; a message of the right type can still carry
# sizes that do not fit its model (a trajectory of 3-element states for the MSTTR made the Run's grid
# ragged and run_from_lcm_log raise). So every message is first walked by the C++ apps' own check
# (mcbf::lcm_io::decode through _core.lcm_wire_problem): every count and string length against the
# bytes that remain, strings NUL-terminated UTF-8, every byte used. message_problem then checks the
# sizes against the model.


def decode_message(cls, data: bytes):
    """Decodes one message of type `cls` (a class of mcbf.lcmtypes) from `data`, the payload as LCM
    delivers it. Raises ValueError naming the type, the field and the problem unless `data` is exactly
    one well-formed message (the check of mcbf-controller and mcbf-plant)."""
    name = cls.__name__
    if not hasattr(_core, "lcm_wire_problem"):  # pragma: no cover - a package built without liblcm-dev
        raise RuntimeError("mcbf._core was built without LCM (liblcm-dev): cannot check LCM messages")
    data = bytes(data)
    problem = _core.lcm_wire_problem(name, data)
    if problem is not None:
        raise ValueError(problem)
    try:
        return cls.decode(data)
    except (ValueError, struct.error) as e:  # pragma: no cover - the check above rules these out
        raise ValueError(f"{name}: {e}") from None


_NX = {0: 8, 1: 5}
_NU = {0: 3, 1: 2}


def shapes_of(msg) -> list[Any]:
    """The obstacles (mcbf._core.Obstacle, any shape, with their declared errors) of a decoded
    obstacle_shapes_t, checked as mcbf-controller checks them. Raises ValueError with the daemon's
    reason and words."""
    return list(_core.lcm_obstacle_shapes(msg.encode()))


def discs_of(msg) -> list[Any]:
    """The discs (mcbf._core.Obstacle, with their declared errors) of a decoded obstacles_t, checked as
    mcbf-controller checks them. Raises ValueError with the daemon's reason and words."""
    return list(_core.lcm_obstacles(msg.encode()))


def declared_errors(discs: list[Any], shapes: list[Any]) -> np.ndarray:
    """(no, 2) each obstacle's declared [position_error, radius_error] [m] (negative: the controller's
    default) as the last disc and shapes messages gave them, in the daemon's order (the discs, then the
    shapes)."""
    last = (discs_of(discs[-1]) if discs else []) + (shapes_of(shapes[-1]) if shapes else [])
    return np.array([[o.position_error, o.radius_error] for o in last], dtype=float).reshape(-1, 2)


#: The numbers of a diagnostics message the analysis takes (the Run's step times, progress, detour).
_DIAGNOSTICS_NUMBERS = ("step_time_us", "filter_time_us", "mpc_time_us", "progress_m", "detour_offset_m")


def _not_finite(values) -> int | None:
    """The index of the first value that is a NaN or an infinity, or None."""
    return next((i for i, v in enumerate(values) if not math.isfinite(v)), None)


def message_problem(role: str, msg) -> str | None:
    """Why a decoded message cannot be used by the analysis (None if it can), in the words of the app
    that would refuse it: a model code other than 0 (msttr) or 1 (ssttr), a state or input size that
    does not match it, a state with a negative utime, a NaN or an infinity in a state, a sub-step, an
    applied input (u_safe) or the numbers the analysis takes from diagnostics, or obstacles that
    mcbf-controller would refuse (a disc with a NaN or a radius <= 0; a kind, a vertex count, a shape
    that is not convex...): the controller kept its previous obstacles then, and so does the analysis."""
    if role in ("state", "trajectory"):
        model = int(msg.model)
        if model not in _NX:
            return f"model_mismatch: model = {model}: expected 0 (msttr) or 1 (ssttr)"
        if msg.nx != _NX[model]:
            return f"size_mismatch: nx = {msg.nx}: expected {_NX[model]} for model {model}"
        state_names = (_core.Msttr if model == 0 else _core.Ssttr).state_names
        if role == "state":
            if msg.utime < 0:
                return f"negative_utime: utime = {msg.utime}: expected >= 0"
            i = _not_finite(msg.x)
            if i is not None:
                return f"non_finite: x[{i}] ({state_names[i]}) = {msg.x[i]:g}: expected a finite number"
        else:
            for k in range(msg.num_samples):
                i = _not_finite(msg.x[k])
                if i is not None:
                    return f"non_finite: x[{k}][{i}] ({state_names[i]}) = {msg.x[k][i]:g}: expected a finite number"
    if role == "command":
        if msg.nu not in (2, 3):
            return f"size_mismatch: nu = {msg.nu}: expected 3 (msttr) or 2 (ssttr)"
        i = _not_finite(msg.u_safe)
        if i is not None:
            return f"non_finite: u_safe[{i}] = {msg.u_safe[i]:g}: expected a finite number"
    if role == "diagnostics":
        for name in _DIAGNOSTICS_NUMBERS:
            if not math.isfinite(getattr(msg, name)):
                return f"non_finite: {name} = {getattr(msg, name):g}: expected a finite number"
    if role in ("obstacles", "obstacle_shapes"):
        try:
            (discs_of if role == "obstacles" else shapes_of)(msg)
        except ValueError as e:
            return str(e)
    return None


#: A note names at most this many reasons per channel, the most frequent first (summary.json has all).
SKIPPED_REASONS = 6


def skipped_lines(problems: dict[str, dict[str, int]]) -> list[str]:
    """One line per channel: how many malformed messages were skipped there, and why (each reason once,
    the most frequent first; past SKIPPED_REASONS, how many more)."""
    lines = []
    for channel, why in problems.items():
        reasons = sorted(why.items(), key=lambda r: -r[1])
        line = f"{sum(why.values())} malformed message(s) on {channel} skipped: " + "; ".join(
            f"{text} ({n}×)" for text, n in reasons[:SKIPPED_REASONS]
        )
        if len(reasons) > SKIPPED_REASONS:
            rest = reasons[SKIPPED_REASONS:]
            line += f"; {len(rest)} other reason(s) ({sum(n for _, n in rest)}×; summary.json of mcbf log has each)"
        lines.append(line)
    return lines


def read_log(path: str | Path, channels: dict[str, str] | None = None, say_skipped: bool = True) -> LcmLog:
    """Reads and decodes every mcbf message of an lcm-logger file. A malformed event (see
    decode_message and message_problem) is skipped and counted per channel in `undecodable`, with its
    reason in `problems`; it never stops the reading. With `say_skipped`, a warning (logging, one line
    per channel: on stderr when nothing else is configured) says what was skipped, for the tools that
    print nothing else about it."""
    import lcm

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such log file")
    channels = {**CHANNELS, **(channels or {})}
    types = lcmtypes()
    role_of: dict[str, list[str]] = {}
    for role, channel in channels.items():
        role_of.setdefault(channel, []).append(role)
    events: dict[str, list[Event]] = {role: [] for role in channels}
    counts: dict[str, int] = {}
    bad: dict[str, int] = {}
    problems: dict[str, dict[str, int]] = {}
    log = lcm.EventLog(str(path), "r")
    try:
        for ev in log:
            counts[ev.channel] = counts.get(ev.channel, 0) + 1
            for role in role_of.get(ev.channel, ()):
                try:
                    msg = decode_message(types[role], ev.data)
                    why = message_problem(role, msg)
                except ValueError as e:
                    why = str(e)
                if why is not None:  # a malformed message: counted, skipped
                    bad[ev.channel] = bad.get(ev.channel, 0) + 1
                    reasons = problems.setdefault(ev.channel, {})
                    reasons[why] = reasons.get(why, 0) + 1
                    continue
                events[role].append(Event(ev.timestamp, msg))
    finally:
        log.close()
    if say_skipped:
        for line in skipped_lines(problems):
            _logger.warning("%s: %s", path, line)
    return LcmLog(path=path, events=events, channel_counts=counts, undecodable=bad, problems=problems)


def _last_run(events: list[Event], key) -> tuple[list[Event], int]:
    """The events after the last point where key(msg) went back (a restart); and how many restarts."""
    start, restarts = 0, 0
    for i in range(1, len(events)):
        if key(events[i].msg) < key(events[i - 1].msg):
            start, restarts = i, restarts + 1
    return events[start:], restarts


def latencies_us(log: LcmLog) -> np.ndarray:
    """State published → command received, as the logger saw them: receipt time of each command minus
    that of the state it answers (first copy of each), [µs]."""
    first_state: dict[tuple[int, int], int] = {}
    for e in log.events["state"]:
        first_state.setdefault((e.msg.seq, e.msg.utime), e.timestamp)
    out, seen = [], set()
    for e in log.events["command"]:
        key = (e.msg.state_seq, e.msg.state_utime)
        if e.msg.state_seq < 0 or key in seen or key not in first_state:
            continue
        seen.add(key)
        out.append(e.timestamp - first_state[key])
    return np.asarray(out, dtype=float)


def run_from_lcm_log(log: LcmLog | str | Path, scenario, scheme: str | None = None) -> Run:
    """Rebuilds a Run from a log. `scenario`: a loaded mcbf._core.Scenario, a shipped name or a path (the
    scenario the controller ran: the log does not carry it). Raises ValueError when the log has no usable
    run (no states, no commands)."""
    from mcbf import scenario as scenario_module

    if not isinstance(log, LcmLog):
        log = read_log(log)
    sc = scenario if isinstance(scenario, _core.Scenario) else scenario_module.load(scenario)
    notes: list[str] = []

    states, state_restarts = _last_run(log.events["state"], lambda m: (m.seq, m.utime))
    if not states:
        raise ValueError(f"{log.path}: no state messages on {CHANNELS['state']}: not a log of an mcbf run")
    model = _MODEL_CODES.get(int(states[0].msg.model))
    if model is None:
        raise ValueError(f"{log.path}: state model code {states[0].msg.model}: expected 0 (msttr) or 1 (ssttr)")
    for obstacle_role in ("obstacles", "obstacle_shapes"):
        # Messages on an obstacle channel and not one of them readable (another message layout: an older
        # sender's or logger's): judged without its obstacles the run would look safe, whatever it hit.
        obstacle_channel = CHANNELS[obstacle_role]
        sent = log.channel_counts.get(obstacle_channel, 0)
        if sent and not log.events[obstacle_role]:
            first_reason = next(iter(log.problems.get(obstacle_channel, {})), "no reason recorded")
            raise ValueError(
                f"{log.path}: none of the {sent} message(s) on {obstacle_channel} can be read ({first_reason}): "
                "the run cannot be judged without its obstacles (recorded with another message layout?)"
            )
    t0 = states[0].msg.utime
    if state_restarts:
        notes.append(f"the state stream restarted {state_restarts} time(s) in the log: the last run is analysed")

    # The fine grid.
    plant, _ = _last_run(log.events["trajectory"], lambda m: m.first_index)
    # The run starts at the plant's first sample, which precedes the first state when the plant's
    # world withholds the first measurements ([sensing] delay, drops).
    first = [e.msg for e in plant if e.msg.first_index == 0 and e.msg.num_samples > 0]
    if first and first[0].sample_utime[0] < t0:
        t0 = first[0].sample_utime[0]
    samples: dict[int, tuple[int, list[float]]] = {}  # sub-step index -> (utime, x)
    for e in plant:
        m = e.msg
        for i in range(m.num_samples):
            if m.sample_utime[i] >= t0:
                samples.setdefault(m.first_index + i, (m.sample_utime[i], list(m.x[i])))
    if samples:
        index = np.array(sorted(samples))
        missing = int(index[-1] - index[0] + 1 - len(index))
        if missing:
            notes.append(f"{missing} sub-step samples are missing from {CHANNELS['trajectory']} (dropped messages)")
            warnings.warn(f"{log.path}: {missing} plant sub-step samples missing", RuntimeWarning, stacklevel=2)
        utime = np.array([samples[i][0] for i in index], dtype=np.int64)
        x = np.array([samples[i][1] for i in index], dtype=np.float64)
        grid_source = CHANNELS["trajectory"]
    else:
        by_seq: dict[int, Any] = {}
        for e in states:
            by_seq.setdefault(e.msg.seq, e.msg)
        grid = [by_seq[s] for s in sorted(by_seq)]
        utime = np.array([m.utime for m in grid], dtype=np.int64)
        x = np.array([list(m.x) for m in grid], dtype=float)
        grid_source = CHANNELS["state"]
        notes.append(f"no {CHANNELS['trajectory']} channel: states are judged at the control period only")
    t = (utime - t0) / 1e6  # correctly rounded, as the daemon's and the simulator's clocks
    nx = x.shape[1]

    # Commands answering states, first copy of each (a resent state is answered again, identically).
    answers: dict[tuple[int, int], Any] = {}
    for e in log.events["command"]:
        m = e.msg
        if m.state_seq >= 0 and m.state_utime >= t0:
            answers.setdefault((m.state_seq, m.state_utime), m)
    if not answers:
        raise ValueError(f"{log.path}: no command answers a state on {CHANNELS['command']}")
    cmd_utime = np.array(sorted(k[1] for k in answers), dtype=np.int64)
    by_utime = {k[1]: v for k, v in answers.items()}
    nu = int(next(iter(answers.values())).nu)
    idx = np.searchsorted(cmd_utime, utime, side="right") - 1
    u_safe = np.zeros((len(t), nu))
    u_nom = np.zeros((len(t), nu))
    for k, i in enumerate(idx):
        if i >= 0:
            c = by_utime[int(cmd_utime[i])]
            u_safe[k] = c.u_safe
            u_nom[k] = c.u_nom
    before_first = int(np.count_nonzero(idx < 0))
    if before_first:
        notes.append(f"{before_first} samples precede the first command (zero input shown)")
    notes += skipped_lines(log.problems)  # skipped, never fatal: said here with the reasons
    watchdog = sum(1 for e in log.events["command"] if e.msg.state_seq < 0)
    if watchdog:
        notes.append(f"{watchdog} watchdog fail-safe commands (state_seq = -1) in the log")

    # Obstacles on the grid: the latest message at or before each sample, advanced at constant velocity.
    obs_events = sorted((e.msg for e in log.events["obstacles"]), key=lambda m: m.utime)
    shape_events = sorted((e.msg for e in log.events.get("obstacle_shapes", [])), key=lambda m: m.utime)
    counts = {int(m.count) for m in obs_events}
    shape_counts = {int(m.count) for m in shape_events}
    varying = len(counts) > 1 or len(shape_counts) > 1
    no = max(counts, default=0) + max(shape_counts, default=0)
    judged_obstacles: Any
    present = np.ones((len(t), no), dtype=bool)  # (K, no): whether the controller had obstacle j
    if varying:
        # The Run's layout has a fixed number of obstacles: the most the controller had at once.
        # Obstacle j is the j-th of its union at each sample; where it had fewer, j is judged against
        # a disc far from the run and masked below (_absent).
        unions = _obstacles_on_grid(obs_events, shape_events, utime)
        no = max((len(u) for u in unions), default=0)
        present = np.array([[j < len(u) for j in range(no)] for u in unions], dtype=bool).reshape(len(t), no)
        far = _core.Obstacle(1e6 + float(np.abs(x[:, :2]).max(initial=0.0)), 0.0, 1.0)
        judged_obstacles = [u + [far] * (no - len(u)) for u in unions]
        notes.append(
            f"the number of obstacles changes in the log (discs {sorted(counts)}, shapes {sorted(shape_counts)}): "
            f"obstacle[j] is the j-th the controller had at each sample (the discs, then the shapes), judged "
            f"only while it had one (clearance inf, barrier NaN otherwise; drawn then where it was at the nearest "
            f"sample that had it)"
        )
    elif shape_events:
        judged_obstacles = _obstacles_on_grid(obs_events, shape_events, utime)
    else:
        judged_obstacles = np.zeros((len(t), no, 5))
        if no:
            o_utime = np.array([m.utime for m in obs_events], dtype=np.int64)
            table = np.array([[m.x, m.y, m.radius, m.vx, m.vy] for m in obs_events], dtype=float)  # (n, 5, no)
            j = np.searchsorted(o_utime, utime, side="right") - 1
            j = np.clip(j, 0, len(o_utime) - 1)
            dt = (utime - o_utime[j]) * 1e-6
            cur = table[j].transpose(0, 2, 1).copy()  # (K, no, 5)
            cur[:, :, 0] += cur[:, :, 3] * dt[:, None]
            cur[:, :, 1] += cur[:, :, 4] * dt[:, None]
            judged_obstacles = cur

    if sc.realistic and no == len(sc.obstacles) and not varying:
        # A simulated world ([sensing]) told the controller noisy or late obstacles: the truth the
        # run is judged by is the scenario's, advanced at constant velocity (mcbf-plant's own).
        if shape_events:
            judged_obstacles = [[o.advanced(float(tk)) for o in sc.obstacles] for tk in t]
        else:
            for i, o in enumerate(sc.obstacles):
                judged_obstacles[:, i] = np.column_stack(
                    [
                        o.x + o.vx * t,
                        o.y + o.vy * t,
                        np.full(len(t), o.radius),
                        np.full(len(t), o.vx),
                        np.full(len(t), o.vy),
                    ]
                )
    judged = _core.judge_trajectory(sc, names.model_kind(model), t, x, judged_obstacles)
    errors = declared_errors(obs_events, shape_events)
    if varying:
        judged = _absent(judged, present)
        errors = np.array(
            [[o.position_error, o.radius_error] for o in _last_of_each(judged_obstacles, present)], dtype=float
        ).reshape(-1, 2)

    # Control steps.
    diags: dict[tuple[int, int], Any] = {}
    for e in log.events["diagnostics"]:
        m = e.msg
        if m.state_seq >= 0 and m.state_utime >= t0:
            diags.setdefault((m.state_seq, m.state_utime), m)
    steps = [diags[k] for k in sorted(diags, key=lambda k: k[1])]
    status_names = _status_names()
    relaxed_code = status_names.index("relaxed")
    control_t = np.array([(m.state_utime - t0) / 1e6 for m in steps])
    status = np.array([m.controller_status for m in steps], dtype=int)
    scheme = scheme or (steps[0].scheme if steps and steps[0].scheme else None) or _scheme_name(sc)

    clearance = np.asarray(judged["clearance"], dtype=float).reshape(len(t), 2)
    gaps, restarts, segments = _gaps_and_restarts(log, states, answers, t0, t, x, clearance)

    K = len(t)
    vehicle = sc.plant_vehicle  # the simulated vehicle's rectangles (its [plant] table), as judged
    footprints = {
        "tractor": (vehicle.tractor.ahead, vehicle.tractor.behind, vehicle.tractor.width),
        "trailer": (vehicle.trailer.ahead, vehicle.trailer.behind, vehicle.trailer.width),
    }
    lat = latencies_us(log)
    meta = {
        "gain_warnings": list(judged["gain_warnings"]),
        "initial_inside_safety_distance": bool(judged["initial_inside_safety_distance"]),
        "initial_in_level_sets": bool(judged["initial_in_level_sets"]),
        "mpc_status": [int(m.mpc_status) for m in steps],
        "filter_status": [int(m.filter_status) for m in steps],
        "guarantee_steps": int(sum(int(m.guarantee_holds) for m in steps)),
        "source": sc.source,
        "lcm_log": str(log.path),
        "grid_channel": grid_source,
        "channel_counts": dict(log.channel_counts),
        "undecodable": dict(log.undecodable),
        "problems": {channel: dict(why) for channel, why in log.problems.items()},
        "rejected_messages": int(max((m.rejected_messages for m in steps), default=0)),
        "watchdog_commands": watchdog,
        "latency_us": _percentiles(lat),
        "command_gaps": gaps,
        "controller_restarts": restarts,
        "segments": segments,
        "notes": notes,
    }
    return Run(
        scenario=sc.name,
        scheme=scheme,
        model=model,
        state_names=list(judged["state_names"]),
        input_names=list(judged["input_names"]),
        barrier_names=list(judged["barrier_names"]),
        status_names=status_names,
        footprints=footprints,
        t=t,
        x=x.reshape(K, nx),
        x_ref=np.asarray(judged["x_ref"]),
        tractor_pose=np.asarray(judged["tractor_pose"]),
        trailer_pose=np.asarray(judged["trailer_pose"]),
        ref_tractor_pose=np.asarray(judged["ref_tractor_pose"]),
        ref_trailer_pose=np.asarray(judged["ref_trailer_pose"]),
        u_nom=u_nom,
        u_safe=u_safe,
        barrier=np.asarray(judged["barrier"]).reshape(K, -1),
        clearance=np.asarray(judged["clearance"]),
        clearance_per_obstacle=np.asarray(judged["clearance_per_obstacle"]).reshape(K, 2, no),
        obstacles=np.asarray(judged["obstacles"]).reshape(K, no, 3),
        obstacle_errors=errors,
        control_t=control_t,
        status=status,
        relaxed=status == relaxed_code,
        step_time_us=np.array([m.step_time_us for m in steps]),
        filter_time_us=np.array([m.filter_time_us for m in steps]),
        mpc_time_us=np.array([m.mpc_time_us for m in steps]),
        qp_iterations=np.array([[m.mpc_iterations, m.filter_iterations] for m in steps], dtype=int).reshape(-1, 2),
        state_max=np.asarray(judged["state_max"]),
        input_max=np.asarray(judged["input_max"]),
        reference_path=np.asarray(judged["reference_path"]),
        path_progress=np.asarray(judged["path_progress"]),
        path_distance=np.asarray(judged["path_distance"]),
        blocked=np.array([bool(m.blocked) for m in steps], dtype=bool),
        progress=np.array([m.progress_m for m in steps]),
        on_detour=np.array([bool(m.on_detour) for m in steps], dtype=bool),
        detour_offset=np.array([m.detour_offset_m for m in steps]),
        no_detour=np.array([bool(m.no_detour) for m in steps], dtype=bool),
        # diagnostics from before the field existed decode it as 0
        uncertainty_exceeded=np.array([bool(getattr(m, "uncertainty_exceeded", 0)) for m in steps], dtype=bool),
        blocking=[", ".join(m.barrier_names[i] for i in m.blocking if 0 <= i < m.num_barriers) for m in steps],
        path_length=float(judged["path_length"]),
        path_end=(float(judged["path_end"][0]), float(judged["path_end"][1])),
        reference_speed=float(judged["reference_speed"]),
        finish_distance=float(judged["finish_distance"]),
        meta=meta,
    )


#: Answers further apart than this many control periods (by the times of the states they answer)
#: leave a command gap: a state went unanswered, or none came.
GAP_PERIODS = 1.5


def _period_s(answers: dict[tuple[int, int], Any], states: list[Event]) -> float:
    """The control period [s]: the commands' own (period_s), else the states' median spacing."""
    periods = [float(m.period_s) for m in answers.values() if math.isfinite(m.period_s) and m.period_s > 0]
    if periods:
        return float(np.median(periods))
    utimes = np.unique([e.msg.utime for e in states])
    return float(np.median(np.diff(utimes))) / 1e6 if len(utimes) > 1 else 0.2


def _stretch(t: np.ndarray, x: np.ndarray, clearance: np.ndarray, start: float, end: float) -> dict[str, Any]:
    """What the plant did over [start, end] [s] on the grid: the distance its reference point (x1, y1)
    travelled, its speed at the first and last sample, and the least clearance of either body."""
    inside = np.flatnonzero((t >= start - 1e-9) & (t <= end + 1e-9))
    out: dict[str, Any] = dict.fromkeys(
        ("distance_m", "speed_start_mps", "speed_end_mps", "min_clearance_m", "min_clearance_body", "min_clearance_t_s")
    )
    out["samples"] = int(inside.size)
    if not inside.size:
        return out
    xy = x[inside, :2]
    out["distance_m"] = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    out["speed_start_mps"] = float(x[inside[0], 2])
    out["speed_end_mps"] = float(x[inside[-1], 2])
    c = clearance[inside]
    if np.isfinite(c).any():
        k, body = np.unravel_index(int(np.nanargmin(np.where(np.isfinite(c), c, np.inf))), c.shape)
        out["min_clearance_m"] = float(c[k, body])
        out["min_clearance_body"] = BODIES[int(body)]
        out["min_clearance_t_s"] = float(t[inside[k]])
    return out


def _controller_restarts(log: LcmLog, since_timestamp: int) -> list[tuple[int, str, int | None]]:
    """(receipt time, why, the utime of the state it answers or None) of each sign that a new
    controller daemon answers, from `since_timestamp` on: its diagnostics carry another start time, its
    counters (rejected messages, fail-safe commands) went back, or it said `waiting` (a daemon says so
    only before its first state) after answering states. One restart is counted once."""
    seen: list[tuple[int, int, str, Any]] = [(e.timestamp, 0, "diagnostics", e.msg) for e in log.events["diagnostics"]]
    seen += [(e.timestamp, 1, "command", e.msg) for e in log.events["command"]]
    seen.sort(key=lambda s: (s[0], s[1]))
    out: list[tuple[int, str, int | None]] = []
    counters: tuple[int, int] | None = None
    daemon: int | None = None  # daemon_start_utime of the last diagnostics
    answered = seen_by_command = False
    for timestamp, _, kind, m in seen:
        why = None
        if kind == "diagnostics":
            now = (int(m.rejected_messages), int(m.fail_safe_commands))
            if daemon is not None and int(m.daemon_start_utime) != daemon:
                if not seen_by_command:
                    why = (
                        f"another daemon answers: it started at utime {int(m.daemon_start_utime)}, the last at {daemon}"
                    )
                answered = False  # its first waiting, if any, is the same restart
            elif counters is not None and (now[0] < counters[0] or now[1] < counters[1]):
                why = (
                    f"its counters went back: rejected messages {counters[0]} -> {now[0]}, fail-safe commands "
                    f"{counters[1]} -> {now[1]}"
                )
            counters, daemon, seen_by_command = now, int(m.daemon_start_utime), False
        elif m.state_seq >= 0:
            answered = True
        elif m.status_text == "waiting" and answered:
            why, answered, seen_by_command = "it said waiting (for a first state) after answering states", False, True
        if why is not None and timestamp >= since_timestamp:
            out.append((timestamp, why, int(m.state_utime) if m.state_seq >= 0 else None))
    return out


def _gaps_and_restarts(
    log: LcmLog,
    states: list[Event],
    answers: dict[tuple[int, int], Any],
    t0: int,
    t: np.ndarray,
    x: np.ndarray,
    clearance: np.ndarray,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], list[dict[str, Any]]]:
    """The command gaps, the controller restarts and the segments between them, in the Run's time.

    A gap: the states answered at times a and then b (no answer in between) are more than GAP_PERIODS
    control periods T apart. It lasts from a + T, when the next command was due, to b, when one came;
    the plant's stretch over it is judged on the grid (until the end of the log when no answer came
    again). A restart is dated by the first state the new daemon answered. The segments are the
    stretches of answers between gaps and restarts, each with the controller that answered them
    (0 the first, +1 at each restart)."""
    T = _period_s(answers, states)
    answered = np.array(sorted({k[1] for k in answers}), dtype=np.int64)  # state utimes answered, in order
    state_utimes = np.array(sorted({e.msg.utime for e in states}), dtype=np.int64)
    to_s = lambda u: (int(u) - t0) / 1e6  # noqa: E731

    restarts: list[dict[str, Any]] = []
    first_receipt: dict[int, int] = {}  # state utime -> receipt of its first answer
    for e in log.events["command"]:
        if e.msg.state_seq >= 0:
            first_receipt.setdefault(int(e.msg.state_utime), e.timestamp)
    by_receipt = sorted((ts, u) for u, ts in first_receipt.items() if u >= t0)
    receipts = np.array([ts for ts, _ in by_receipt], dtype=np.int64)
    for timestamp, why, answering in _controller_restarts(log, states[0].timestamp if states else 0):
        at = answering  # the new daemon's diagnostics of an answer; else its next answer
        if at is None or at < t0:
            j = int(np.searchsorted(receipts, timestamp, side="left"))
            at = by_receipt[j][1] if j < len(by_receipt) else None
        if restarts and restarts[-1]["state_utime"] == at:
            continue  # two signs of one restart
        restarts.append(
            {"t_s": None if at is None else to_s(at), "state_utime": at, "log_time_us": int(timestamp), "why": why}
        )

    bounds = list(itertools.pairwise(answered))
    open_end = len(answered) > 0 and len(state_utimes) > 0 and (state_utimes[-1] - answered[-1]) / 1e6 > GAP_PERIODS * T
    if open_end:
        bounds.append((answered[-1], state_utimes[-1]))
    gaps: list[dict[str, Any]] = []
    resumed: list[int] = []  # the state utime answered at the end of each gap that ended
    for n, (a, b) in enumerate(bounds):
        until_end = open_end and n == len(bounds) - 1
        if not until_end and (b - a) / 1e6 <= GAP_PERIODS * T:
            continue
        start, end = to_s(a) + T, to_s(b)
        later = state_utimes[state_utimes > a]
        unanswered = int(later.size if until_end else np.count_nonzero(later < b))
        restarted = [r for r in restarts if r["state_utime"] == (None if until_end else int(b))]
        for r in restarted:
            r["after_gap_s"] = end - start
        if not until_end:
            resumed.append(int(b))
        gaps.append(
            {
                "start_s": start,
                "end_s": end,
                "length_s": end - start,
                "last_answer_s": to_s(a),
                "unanswered_states": unanswered,
                "until_end": bool(until_end),
                "controller_restarted": bool(restarted),
                **_stretch(t, x, clearance, start, end),
            }
        )
    segments: list[dict[str, Any]] = []
    if len(answered):
        cuts = sorted(
            {int(np.searchsorted(answered, b)) for b in resumed}
            | {int(np.searchsorted(answered, r["state_utime"])) for r in restarts if r["state_utime"] is not None}
        )  # indices of answers that start a segment
        starts = [0, *(c for c in cuts if 0 < c < len(answered))]
        controller = 0
        restart_at = {r["state_utime"] for r in restarts}
        for i, first in enumerate(starts):
            last = (starts[i + 1] if i + 1 < len(starts) else len(answered)) - 1
            if i and int(answered[first]) in restart_at:
                controller += 1
            segments.append(
                {
                    "start_s": to_s(answered[first]),
                    "end_s": to_s(answered[last]),
                    "answered_states": int(last - first + 1),
                    "controller": controller,
                    **_stretch(t, x, clearance, to_s(answered[first]), to_s(answered[last])),
                }
            )
    return gaps, restarts, segments


def _m(v: float | None, f: str = ".2f") -> str:
    return "-" if v is None else format(v, f)


def gap_line(g: dict[str, Any]) -> str:
    """A command gap in words (for the terminal and the notes)."""
    what = (
        f"{g['unanswered_states']} state(s) unanswered"
        if g["unanswered_states"]
        else "no state either (the state stream paused)"
    )
    line = (
        f"{g['start_s']:.2f}–{g['end_s']:.2f} s ({g['length_s']:.2f} s, {what}"
        + (", until the end of the log" if g["until_end"] else "")
        + (", the controller restarted" if g["controller_restarted"] else "")
        + f"): the vehicle travelled {_m(g['distance_m'])} m, {_m(g['speed_start_mps'])} -> "
        f"{_m(g['speed_end_mps'])} m/s"
    )
    if g["min_clearance_m"] is not None:
        line += (
            f", least clearance {g['min_clearance_m']:.2f} m ({g['min_clearance_body']}, "
            f"t = {g['min_clearance_t_s']:.2f} s)"
        )
    return line


def restart_line(r: dict[str, Any]) -> str:
    """A controller restart in words: when the new daemon first answered, and how it showed."""
    when = f"t = {r['t_s']:.2f} s" if r["t_s"] is not None else "the end of the log (it answered no state)"
    return f"{when}: {r['why']}"


def _obstacles_on_grid(discs: list[Any], shapes: list[Any], utime: np.ndarray) -> list[list[Any]]:
    """The daemon's union at each sample: the latest disc message's discs, then the latest shapes
    message's obstacles, each moved on from its message's time (mcbf._core.Obstacle, any shape)."""
    streams = [
        (np.array([m.utime for m in discs], dtype=np.int64), [discs_of(m) for m in discs]),
        (np.array([m.utime for m in shapes], dtype=np.int64), [shapes_of(m) for m in shapes]),
    ]
    out: list[list[Any]] = []
    for u in utime:
        now: list[Any] = []
        for times, lists in streams:
            if not len(times):
                continue
            j = int(np.clip(np.searchsorted(times, u, side="right") - 1, 0, len(times) - 1))
            dt = float(int(u) - int(times[j])) * 1e-6
            now += [o.advanced(dt) for o in lists[j]]
        out.append(now)
    return out


def _absent(judged: dict[str, Any], present: np.ndarray) -> dict[str, Any]:
    """The judged fields with obstacle j masked where the controller had none (present[k, j] false):
    its clearances inf, its barriers NaN, the clearance the least over the obstacles it had; its
    position that of its nearest sample in time where it had one (so that figures draw it there)."""
    K, no = present.shape
    out = dict(judged)
    cpo = np.asarray(judged["clearance_per_obstacle"], dtype=float).reshape(K, 2, no).copy()
    cpo[np.broadcast_to(~present[:, None, :], cpo.shape)] = np.inf
    out["clearance_per_obstacle"] = cpo
    out["clearance"] = cpo.min(axis=2) if no else np.full((K, 2), np.inf)
    barrier = np.asarray(judged["barrier"], dtype=float).reshape(K, -1).copy()
    for i, name in enumerate(judged["barrier_names"]):
        m = re.search(r"obstacle\[(\d+)\]", name)
        if m and int(m.group(1)) < no:
            barrier[~present[:, int(m.group(1))], i] = np.nan
    out["barrier"] = barrier
    xyr = np.asarray(judged["obstacles"], dtype=float).reshape(K, no, 3).copy()
    ks = np.arange(K)
    for j in range(no):
        seen = np.flatnonzero(present[:, j])  # never empty: no is the most the controller had at once
        at = np.searchsorted(seen, ks)
        after, before = seen[np.minimum(at, seen.size - 1)], seen[np.maximum(at - 1, 0)]
        xyr[:, j] = xyr[np.where(ks - before <= after - ks, before, after), j]
    out["obstacles"] = xyr
    return out


def _last_of_each(obstacles: list[list[Any]], present: np.ndarray) -> list[Any]:
    """Obstacle j as it was at the last sample where the controller had one."""
    return [obstacles[int(np.flatnonzero(present[:, j])[-1])][j] for j in range(present.shape[1])]


def _status_names() -> list[str]:
    """ControllerStatus names by value ("ok", "mpc_fallback", ..., "stale_state")."""
    if hasattr(_core, "controller_status_names"):
        return list(_core.controller_status_names())
    members = sorted(_core.ControllerStatus.__members__.values(), key=int)
    return [m.name.lower() for m in members]


def _scheme_name(sc) -> str:
    from mcbf import scenario as scenario_module

    return scenario_module.scheme_name(sc)


def _percentiles(samples: np.ndarray) -> dict[str, Any]:
    if samples.size == 0:
        return {"count": 0, "p50": None, "p99": None, "max": None}
    return {
        "count": int(samples.size),
        "p50": float(np.percentile(samples, 50)),
        "p99": float(np.percentile(samples, 99)),
        "max": float(samples.max()),
    }


def write_log_report(run: Run, out: str | Path, animate: bool = False) -> dict[str, Any]:
    """summary.json, figures, (animation) and report.md of a Run rebuilt from a log, as `mcbf run` writes them."""
    import json

    from mcbf import metrics, report
    from mcbf.viz import plots

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    run.save(out)
    doc = metrics.summary(run.scenario, [run])
    doc["source"] = run.meta.get("lcm_log")
    doc["lcm"] = {
        k: run.meta[k]
        for k in (
            "lcm_log",
            "grid_channel",
            "channel_counts",
            "undecodable",
            "problems",
            "rejected_messages",
            "watchdog_commands",
            "latency_us",
            "command_gaps",
            "controller_restarts",
            "segments",
            "notes",
        )
    }
    (out / "summary.json").write_text(json.dumps(doc, indent=1))
    figures = plots.all_figures([run], out)
    animations = []
    if animate:
        from mcbf.viz import animation

        animations = animation.animate(run, out)
    lat = run.meta["latency_us"]
    notes = [f"Rebuilt from the LCM log `{run.meta['lcm_log']}`; fine grid from {run.meta['grid_channel']}."]
    if lat["count"]:
        notes.append(
            f"Latency state -> command at the logger: p50 {lat['p50']:.0f} µs, p99 {lat['p99']:.0f} µs, "
            f"max {lat['max']:.0f} µs over {lat['count']} commands."
        )
    notes.append(
        f"Messages rejected by the controller: {run.meta['rejected_messages']}; watchdog fail-safe "
        f"commands: {run.meta['watchdog_commands']}."
    )
    notes += run.meta["notes"]
    report.write_report(out, doc, figures, animations, notes=notes, runs=[run])
    return doc
