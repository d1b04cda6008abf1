"""An MCAP file of a Run (simulated, or rebuilt from an LCM log): the topics of mcbf.foxglove.topics,
written with foxglove-sdk, for Foxglove or any MCAP reader.

Log times are the Run's own times (t = 0 at the start; a Run from an LCM log counts from its first
state). The fine-grid topics (vehicle, tf, state, barriers, inputs) have one message per plant sample,
/mcbf/status and /mcbf/plan one per control step (the plan when the Run has it), /mcbf/reference
one, /mcbf/obstacles one per change of the obstacles' poses (each drawn as its true shape). The
barriers' QP row margins, when the Run has them, are on the samples of the control instants (the
filter evaluates its rows only there).
"""

from __future__ import annotations

import math
from pathlib import Path

import foxglove
import numpy as np
from foxglove.messages import Log, LogLevel

from mcbf import metrics
from mcbf.foxglove import scene, topics
from mcbf.foxglove.channels import open_channels
from mcbf.run import BODIES, Run

#: Statuses whose command is the fail-safe one (mcbf::is_fail_safe): an error in /mcbf/events.
FAIL_SAFE = {"filter_failure", "invalid_state", "stale_state", "waiting"}


def scenario_of(run: Run):
    """The scenario a Run was made from: its source file when that still exists, else its name."""
    from mcbf import scenario as scenario_module

    source = run.meta.get("source")
    return scenario_module.load(source if source and Path(source).is_file() else run.scenario)


def _level(status: str) -> LogLevel:
    if status in FAIL_SAFE:
        return LogLevel.Error
    return LogLevel.Info if status == "ok" else LogLevel.Warning


def events(run: Run) -> list[tuple[float, LogLevel, str]]:
    """(t, level, text) of what a viewer should not miss: status changes, the first collision of each
    body, finishing."""
    out = []
    previous = None
    for m, code in enumerate(run.status):
        name = run.status_names[int(code)]
        if name != previous:
            extra = (
                f": held by {run.blocking[m]}"
                if name == "blocked" and m < len(run.blocking) and run.blocking[m]
                else ""
            )
            extra += ": the safety QP used its slack, no guarantee at this step" if name == "relaxed" else ""
            out.append(
                (
                    float(run.control_t[m]),
                    _level(name),
                    f"status {name}{extra}" + (f" (was {previous})" if previous else ""),
                )
            )
            previous = name
    for i, body in enumerate(BODIES):
        if run.clearance.size:
            hit = np.flatnonzero(run.clearance[:, i] < 0)
            if hit.size:
                k = int(hit[0])
                out.append(
                    (
                        float(run.t[k]),
                        LogLevel.Error,
                        f"collision: the {body} overlaps an obstacle (clearance {run.clearance[k, i]:.3f} m)",
                    )
                )
    p = metrics.progress(run)
    if p["finished"]:
        out.append(
            (
                p["time_to_finish_s"],
                LogLevel.Info,
                f"finished: the tractor is within {run.finish_distance:g} m of the path's end",
            )
        )
    return sorted(out, key=lambda e: e[0])


def write_mcap(run: Run, path: str | Path, scenario=None) -> dict[str, int]:
    """Writes `run` to the MCAP file `path` (replaced if it exists); returns the messages per topic.
    `scenario` (a loaded Scenario) places the barrier points; by default the run's own (scenario_of)."""
    path = Path(path)
    if path.suffix != ".mcap":
        raise ValueError(f"{path}: an MCAP file name ends in .mcap")
    if not len(run.t):
        raise ValueError(f"{run.label}: the run has no samples: nothing to write")
    path.parent.mkdir(parents=True, exist_ok=True)
    sc = scenario if scenario is not None else scenario_of(run)
    points = scene.barrier_points(sc, run.scheme)
    counts = dict.fromkeys(topics.SCHEMAS, 0)

    context = foxglove.Context()
    writer = foxglove.open_mcap(str(path), allow_overwrite=True, context=context)
    try:
        ch = open_channels(context, plan=bool(run.predicted_xy.size))  # a Run from an LCM log has none

        def log(channel, topic, msg, t):
            channel.log(msg, log_time=topics.log_time_ns(t))
            counts[topic] += 1

        log(
            ch.reference,
            topics.REFERENCE,
            scene.reference_update(run.t[0], run.reference_path, run.path_end, run.finish_distance),
            run.t[0],
        )
        last_obstacles = None
        # The sample of each control instant, where the safety QP's margins belong.
        margins = run.margins if run.margins.size else None
        instant: dict[int, int] = {}  # sample -> control step
        if margins is not None:
            for m, k in enumerate(np.searchsorted(run.t, run.control_t - 1e-9)):
                instant.setdefault(int(k), m)
        shapes, headings = run.obstacle_shapes(), run.obstacle_headings()
        no = len(shapes)
        for k, t in enumerate(run.t):
            t = float(t)
            pose_k = np.column_stack([run.obstacles[k], headings[k]]) if run.obstacles.size else None
            if pose_k is not None and (last_obstacles is None or not np.array_equal(pose_k, last_obstacles)):
                last_obstacles = pose_k
                update = scene.obstacles_update(t, run.obstacles[k], points, shapes, headings[k])
                log(ch.obstacles, topics.OBSTACLES, update, t)
            poses = {"tractor": run.tractor_pose[k], "trailer": run.trailer_pose[k]}
            colliding = {b: bool(run.clearance.size and run.clearance[k, i] < 0) for i, b in enumerate(BODIES)}
            obstacles_k = run.obstacles[k] if run.obstacles.size else np.zeros((0, 3))
            log(
                ch.vehicle,
                topics.VEHICLE,
                scene.vehicle_update(
                    t, poses, run.footprints, obstacles_k, points, colliding, shapes, headings[k] if no else None
                ),
                t,
            )
            log(ch.transforms, topics.TRANSFORMS, scene.transforms(t, poses), t)
            clearance = run.clearance[k] if run.clearance.size else (math.inf, math.inf)
            log(
                ch.state,
                topics.STATE,
                topics.state_message(
                    t,
                    run.state_names,
                    run.x[k],
                    run.x_ref[k],
                    clearance,
                    run.path_distance[k] if run.path_distance.size else None,
                    run.path_progress[k] if run.path_progress.size else None,
                ),
                t,
            )
            margin = margins[instant[k]] if margins is not None and k in instant else None
            log(ch.barriers, topics.BARRIERS, topics.barriers_message(t, run.barrier_names, run.barrier[k], margin), t)
            log(
                ch.inputs,
                topics.INPUTS,
                topics.inputs_message(t, run.input_names, run.u_nom[k], run.u_safe[k], run.input_max),
                t,
            )
        for m, t in enumerate(run.control_t):
            t = float(t)
            if ch.plan is not None and np.isfinite(run.predicted_xy[m]).any():
                log(ch.plan, topics.PLAN, scene.plan_update(t, run.predicted_xy[m]), t)
            code = int(run.status[m])
            log(
                ch.status,
                topics.STATUS,
                topics.status_message(
                    t,
                    run.status_names[code],
                    code,
                    bool(run.relaxed[m]),
                    bool(run.blocked[m]) if run.blocked.size else False,
                    run.blocking[m] if m < len(run.blocking) else "",
                    bool(run.on_detour[m]) if run.on_detour.size else False,
                    bool(run.no_detour[m]) if run.no_detour.size else False,
                    run.progress[m] if run.progress.size else math.nan,
                    run.detour_offset[m] if run.detour_offset.size else math.nan,
                    run.step_time_us[m],
                    run.filter_time_us[m],
                    run.mpc_time_us[m],
                    int(run.qp_iterations[m, 0]),
                    int(run.qp_iterations[m, 1]),
                ),
                t,
            )
        for t, level, text in events(run):
            log(ch.events, topics.EVENTS, Log(timestamp=scene.stamp(t), level=level, message=text, name="mcbf"), t)
    finally:
        writer.close()
    return counts
