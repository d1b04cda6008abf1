"""The numbers a run is judged by: collisions, clearances, barrier minima, tracking, bounds, timing,
and progress (did it get where it was going, at a sane speed, on a sane path, and say so when not).

Clearance is the exact signed distance between each body's rectangle and each obstacle (its true
shape: a disc, box, wall or polygon) on the plant's sub-step grid (not only at control instants), so
a collision between samples of the controller is still seen.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mcbf.run import BODIES, Run

#: A sample within this of a bound is not a violation (the QP's own tolerance is far tighter).
BOUND_TOLERANCE = 1e-6
#: The tracking window starts this long after the vehicle last came near an obstacle [s].
SETTLE_S = 10.0
#: "Near": closer than this to an obstacle's edge, from either body [m].
NEAR_M = 4.0
#: Without obstacles, tracking is scored over the last this many seconds [s].
OBSTACLE_FREE_WINDOW_S = 10.0


def tracking_window(run: Run) -> tuple[float, float]:
    """[t0, t1]: from SETTLE_S after the last time either body was within NEAR_M of an obstacle to the
    end; the last OBSTACLE_FREE_WINDOW_S when no obstacle ever came near. Explicit in meta wins."""
    if "tracking_window" in run.meta:
        t0, t1 = run.meta["tracking_window"]
        return float(t0), float(t1)
    t_end = float(run.t[-1])
    near = np.zeros(len(run.t), dtype=bool)
    if run.clearance.size:
        near = np.any(run.clearance < NEAR_M, axis=1)
    t0 = float(run.t[np.flatnonzero(near)[-1]]) + SETTLE_S if near.any() else t_end - OBSTACLE_FREE_WINDOW_S
    t0 = min(max(t0, 0.0), t_end)
    return t0, t_end


def tracking_rmse(run: Run, window: tuple[float, float]) -> dict[str, float]:
    mask = (run.t >= window[0]) & (run.t <= window[1])
    out = {}
    for body, pose, ref in (
        ("tractor", run.tractor_pose, run.ref_tractor_pose),
        ("trailer", run.trailer_pose, run.ref_trailer_pose),
    ):
        if not mask.any():
            out[body] = float("nan")
            continue
        err = pose[mask, :2] - ref[mask, :2]
        out[body] = float(np.sqrt(np.mean(np.sum(err * err, axis=1))))
    return out


def bound_violations(values: np.ndarray, bounds: np.ndarray) -> int:
    """Number of samples (rows) where any |value_i| exceeds its bound by more than BOUND_TOLERANCE."""
    finite = np.isfinite(bounds)
    if not finite.any() or values.size == 0:
        return 0
    excess = np.abs(values[:, finite]) - bounds[finite] > BOUND_TOLERANCE
    return int(np.count_nonzero(excess.any(axis=1)))


def percentiles(samples: np.ndarray) -> dict[str, float]:
    samples = np.asarray(samples, dtype=float)
    if samples.size == 0:
        return {"p50": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {
        "p50": float(np.percentile(samples, 50)),
        "p99": float(np.percentile(samples, 99)),
        "max": float(samples.max()),
    }


def progress(run: Run) -> dict[str, Any]:
    """Whether and how the vehicle got to the end of its path:
      finished               the tractor came within run.finish_distance of the path's end
      time_to_finish_s       when it first did (None if never)
      time_blocked_s         control periods the controller reported blocked, in seconds
      time_on_detour_s       control periods it tracked a detour around an obstructed stretch
      final_status           the status of the last control step
      max_speed_over_reference   max |v| over the reference's cruise speed
      max_path_distance_m    the largest distance of the tractor point from the path
      driven_over_path_length    length the tractor point drove over the path's length
      final_speed_mps        |v| at the run's last sample
      outcome                how the run ended, one of OUTCOMES
    Runs without a path length (saved before these fields existed) give NaN and None."""
    p = run.tractor_pose[:, :2]
    end = np.asarray(run.path_end, dtype=float)
    finished_at = None
    if p.size and np.all(np.isfinite(end)) and math.isfinite(run.finish_distance):
        within = np.flatnonzero(np.hypot(p[:, 0] - end[0], p[:, 1] - end[1]) <= run.finish_distance)
        finished_at = float(run.t[within[0]]) if within.size else None
    period = float(np.median(np.diff(run.control_t))) if len(run.control_t) > 1 else 0.0
    v = np.abs(run.x[:, run.state_names.index("v")]) if "v" in run.state_names and run.x.size else np.zeros(0)
    driven = float(np.sum(np.hypot(*np.diff(p, axis=0).T))) if len(p) > 1 else 0.0
    status = run.status_names[int(run.status[-1])] if len(run.status) else None
    ended_blocked = bool(run.blocked[-1]) if len(run.blocked) else status == "blocked"
    final_speed = float(v[-1]) if v.size else float("nan")
    if finished_at is not None:
        outcome = "finished"
    elif ended_blocked:
        outcome = "blocked"
    elif final_speed > STOPPED_SPEED:
        outcome = "timed_out_moving"
    else:
        outcome = "stranded"
    return {
        "outcome": outcome,
        "final_speed_mps": final_speed,
        "finished": finished_at is not None,
        "time_to_finish_s": finished_at,
        "time_blocked_s": float(np.count_nonzero(run.blocked)) * period,
        "time_on_detour_s": float(np.count_nonzero(run.on_detour)) * period,
        "final_status": status,
        "max_speed_over_reference": float(v.max() / run.reference_speed)
        if v.size and run.reference_speed > 0
        else float("nan"),
        "max_path_distance_m": float(np.max(run.path_distance)) if run.path_distance.size else float("nan"),
        "driven_over_path_length": driven / run.path_length if run.path_length > 0 else float("nan"),
    }


#: How a run ends (progress()["outcome"]): at the path's end; held back, and saying so (the controller's
#: blocked flag at its last step); out of time while still driving (the scenario's duration is too short
#: for it); at rest short of the end without saying why (a silent deadlock: a defect).
OUTCOMES = ("finished", "blocked", "timed_out_moving", "stranded")

#: Statuses under which the controller claims its guarantee: a collision then is a silent one.
CLAIMING = ("ok", "blocked", "backup")


def silent_collisions(run: Run, collided_mask: np.ndarray) -> np.ndarray:
    """The sub-steps at which a body overlaps an obstacle while the command in force (that of the last
    control step at or before the sample) said ok or blocked and had not found the world beyond its
    declared uncertainty (uncertainty_exceeded): a collision nothing reported."""
    if not collided_mask.size or not len(run.control_t):
        return np.zeros(collided_mask.shape, bool)
    m = np.clip(np.searchsorted(run.control_t, run.t + 1e-9, side="right") - 1, 0, len(run.control_t) - 1)
    claiming = np.isin(
        np.asarray(run.status)[m], [run.status_names.index(s) for s in CLAIMING if s in run.status_names]
    )
    if len(run.uncertainty_exceeded) == len(run.control_t):
        claiming &= ~np.asarray(run.uncertainty_exceeded, bool)[m]
    return np.asarray(collided_mask & claiming)


#: A vehicle this slow (|v|, m/s) ...
STOPPED_SPEED = 0.05
#: ... at the first sub-step of a contact and over this long before it [s] was at rest when it began:
#: a whole control period of the paper's (0.2 s), so that braking into the contact does not count as rest.
STOPPED_BEFORE_S = 0.2


def contact_episodes(contact: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) sub-step of every maximal run of consecutive sub-steps in `contact`: one contact each,
    so that how a contact began can be told apart from how long it lasted."""
    idx = np.flatnonzero(contact)
    if not idx.size:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    return list(zip(idx[np.r_[0, breaks + 1]].tolist(), idx[np.r_[breaks, idx.size - 1]].tolist()))


def struck_while_stopped_mask(run: Run, contact: np.ndarray) -> np.ndarray:
    """The sub-steps of the contact episodes that a moving obstacle began against a vehicle at rest:
    |v| <= STOPPED_SPEED at the episode's first sub-step and over the STOPPED_BEFORE_S before it, and an
    obstacle in contact there moved farther over that time than the vehicle could have. A stopped
    vehicle has done what a safety filter can do (its inputs move only the vehicle), so such a contact
    is counted apart from the collisions the filter is judged by. A contact with no such history
    (sooner than STOPPED_BEFORE_S after the start, no speed state) is not excused."""
    struck = np.zeros(contact.shape, bool)
    if not contact.any() or "v" not in run.state_names:
        return struck
    speed = np.abs(run.x[:, run.state_names.index("v")])
    t = np.asarray(run.t, dtype=float)
    for first, last in contact_episodes(contact):
        start = t[first] - STOPPED_BEFORE_S
        if start < t[0] - 1e-9:
            continue
        window = np.flatnonzero((t >= start - 1e-9) & (t <= t[first]))
        if np.any(speed[window] > STOPPED_SPEED):
            continue
        touching = np.flatnonzero(np.any(run.clearance_per_obstacle[first] < 0.0, axis=0))
        moved = np.hypot(*(run.obstacles[first, touching, :2] - run.obstacles[window[0], touching, :2]).T)
        # a turning shape's farthest point moves its turn times its reach beside that
        turned = np.abs(run.obstacle_headings()[first, touching] - run.obstacle_headings()[window[0], touching])
        shapes = run.obstacle_shapes()
        reach = np.array([shapes[j].reach() + run.obstacles[first, j, 2] for j in touching])
        moved = moved + turned * reach
        if np.any(moved > STOPPED_SPEED * STOPPED_BEFORE_S):
            struck[first : last + 1] = True
    return struck


def moving_contacts(run: Run, contact: np.ndarray) -> int:
    """The contact episodes that began with the vehicle moving (|v| > STOPPED_SPEED at their first
    sub-step): the contacts the vehicle could still have avoided by stopping. A safety layer's aim
    is none, against moving obstacles too; the rest are a moving obstacle striking a vehicle at rest."""
    if not contact.any() or "v" not in run.state_names:
        return len(contact_episodes(contact))
    speed = np.abs(run.x[:, run.state_names.index("v")])
    return sum(1 for first, _ in contact_episodes(contact) if speed[first] > STOPPED_SPEED)


def least_speed(run: Run) -> float | None:
    """The least v over the run [m/s] (None without a speed state): below zero the vehicle rolled
    backwards, which a forward reference never asks for."""
    if "v" not in run.state_names or not len(run.x):
        return None
    return float(np.min(run.x[:, run.state_names.index("v")]))


def summarize(run: Run) -> dict[str, Any]:
    """One entry of summary.json's "runs" list."""
    contact = np.any(run.clearance < 0.0, axis=1) if run.clearance.size else np.zeros(0, bool)
    struck = struck_while_stopped_mask(run, contact)
    collided_mask = contact & ~struck  # the contacts the vehicle drove into: what the filter is judged by
    collided = bool(collided_mask.any())
    first = float(run.t[np.flatnonzero(collided_mask)[0]]) if collided else None
    struck_t = float(run.t[np.flatnonzero(struck)[0]]) if struck.any() else None
    silent = silent_collisions(run, collided_mask)
    # None when the body had nothing to clear (no obstacles): JSON has no infinity.
    min_clearance = {}
    for i, body in enumerate(BODIES):
        col = run.clearance[:, i] if run.clearance.size else np.array([math.inf])
        lowest = float(np.min(col))
        min_clearance[body] = lowest if math.isfinite(lowest) else None
    min_barrier = {
        name: float(np.nanmin(run.barrier[:, j]))
        for j, name in enumerate(run.barrier_names)
        if np.isfinite(run.barrier[:, j]).any()
    }
    window = tracking_window(run)
    rmse = tracking_rmse(run, window)
    return {
        "scheme": run.scheme,
        "model": run.model,
        "collided": collided,
        "first_collision_t": first,
        # sub-steps in collision while the status claimed the guarantee (ok, blocked): nothing said so
        "silent_collision_steps": int(np.count_nonzero(silent)),
        # a contact begun with the vehicle at rest, made by a moving obstacle: apart from "collided"
        "struck_while_stopped": struck_t is not None,
        "struck_while_stopped_t": struck_t,
        # contact episodes begun with the vehicle moving (|v| > STOPPED_SPEED), and the least v
        "moving_contacts": moving_contacts(run, contact),
        "least_speed_m_s": least_speed(run),
        "min_clearance_m": min_clearance,
        "min_barrier": min_barrier,
        "tracking_rmse_m": {**rmse, "window_s": [window[0], window[1]]},
        "input_bound_violations": bound_violations(run.u_safe, run.input_max),
        "state_bound_violations": bound_violations(run.x, run.state_max),
        "relaxed_steps": int(np.count_nonzero(run.relaxed)),
        "control_steps": len(run.control_t),
        "step_time_us": percentiles(run.step_time_us),
        "progress": progress(run),
    }


def summary(scenario: str, runs: list[Run]) -> dict[str, Any]:
    """The whole summary.json."""
    return {"scenario": scenario, "runs": [summarize(r) for r in runs]}


def _metres(value: float | None) -> str:
    return "– (no obstacles)" if value is None else f"{value:.3f}"


def _finish(p: dict[str, Any]) -> str:
    if p["finished"]:
        return f"yes ({p['time_to_finish_s']:.1f} s)"
    return f"no ({p['final_status']})"


def table(summary_doc: dict[str, Any]) -> str:
    """A Markdown table of a summary, for the terminal and report.md."""
    head = (
        "| run | collided | min clearance tractor / trailer [m] | min barrier | tracking RMSE tractor / "
        "trailer [m] (window [s]) | bound violations in / state | relaxed steps | finished | blocked [s] | "
        "max speed / ref. | max from path [m] | driven / path length | step p50 / p99 / max [µs] |"
    )
    rule = "|" + "---|" * 13
    lines = [head, rule]
    for r in summary_doc["runs"]:
        mb = r["min_barrier"]
        worst = min(mb.items(), key=lambda kv: kv[1]) if mb else ("-", float("nan"))
        trk = r["tracking_rmse_m"]
        st = r["step_time_us"]
        p = r["progress"]
        notes = [f"t = {r['first_collision_t']:.2f} s"] if r["collided"] else []
        if r.get("silent_collision_steps"):
            notes.append(f"silent: {r['silent_collision_steps']} sub-steps")
        if r.get("struck_while_stopped"):
            notes.append(f"struck while stopped at t = {r['struck_while_stopped_t']:.2f} s")
        collided = ("yes" if r["collided"] else "no") + (f" ({'; '.join(notes)})" if notes else "")
        lines.append(
            f"| {r['model'].upper()} {r['scheme']} | {collided} | "
            f"{_metres(r['min_clearance_m']['tractor'])} / {_metres(r['min_clearance_m']['trailer'])} | "
            f"{worst[1]:.3f} ({worst[0]}) | {trk['tractor']:.3f} / {trk['trailer']:.3f} "
            f"([{trk['window_s'][0]:.1f}, {trk['window_s'][1]:.1f}]) | "
            f"{r['input_bound_violations']} / {r['state_bound_violations']} | {r['relaxed_steps']} | "
            f"{_finish(p)} | {p['time_blocked_s']:.1f} | {p['max_speed_over_reference']:.2f} | "
            f"{p['max_path_distance_m']:.2f} | {p['driven_over_path_length']:.2f} | "
            f"{st['p50']:.1f} / {st['p99']:.1f} / {st['max']:.1f} |"
        )
    return "\n".join(lines)
