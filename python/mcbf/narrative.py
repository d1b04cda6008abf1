"""What happened in a run, in a few sentences computed from its facts: whether and when it finished
(or why not), which body came closest to which obstacle and when, which barriers went negative and
whether the scheme enforced them, which state limits and input bounds were reached, which control steps
were relaxed and what that means for the guarantee, and how much the filter changed the nominal input.
report.md puts it above the tables; every number in it is one of the Run's own.
"""

from __future__ import annotations

import numpy as np

from mcbf import _core, metrics
from mcbf import barriers as barrier_kinds
from mcbf.run import BODIES, Run
from mcbf.viz import outline

#: A state limit barrier below this (in its unit) counts as the limit reached.
LIMIT_REACHED = 1e-3
#: An input within this of its bound counts as at the bound (the QP's tolerance is far tighter).
AT_BOUND = 1e-6


def _spans(t: np.ndarray, mask: np.ndarray) -> str:
    """Where `mask` holds, as "a–b s" intervals of `t` (at most three, then how many more)."""
    idx = np.flatnonzero(mask)
    if not idx.size:
        return ""
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    parts = [f"{t[a]:.1f} s" if a == b else f"{t[a]:.1f}–{t[b]:.1f} s" for a, b in zip(starts, ends)]
    more = len(parts) - 3
    return ", ".join(parts[:3]) + (f" and {more} more" if more > 0 else "")


def _unprotected(run: Run) -> set[str]:
    return {"ecbf": {"trailer"}, "none": {"tractor", "trailer"}}.get(run.scheme, set())


#: Below zero by less than this is rounding (a state held at its limit, h of order 1 within 1e-15 of 0).
ROUNDING = 1e-9


def _broken_barrier(run: Run) -> tuple[str, float, float] | None:
    """The enforced barrier that went lowest below zero on the judged grid (name, least h, its time),
    or None: the body points of the protected bodies and the state limits (the ECBF keeps none)."""
    unprotected = _unprotected(run)
    worst = None
    for j, name in enumerate(run.barrier_names):
        body = name.split("[")[0].split(":")[0]
        if body in unprotected or (run.scheme == "ecbf" and body not in BODIES):
            continue
        column = np.asarray(run.barrier[:, j], dtype=float)
        if not np.isfinite(column).any():
            continue
        k = int(np.nanargmin(column))
        if column[k] < -ROUNDING and (worst is None or column[k] < worst[1]):
            worst = (name, float(column[k]), float(run.t[k]))
    return worst


def facts(run: Run) -> list[str]:
    """The narrative of one run, one sentence (or two) per fact."""
    out = []
    p = metrics.progress(run)
    duration = float(run.t[-1]) if len(run.t) else 0.0
    if p["finished"]:
        out.append(
            f"It finished: the tractor came within {run.finish_distance:g} m of the path's end at "
            f"t = {p['time_to_finish_s']:.1f} s of {duration:.1f} s."
        )
    else:
        why = f"its last status was {p['final_status']}"
        if p["time_blocked_s"] > 0:
            held = sorted({b for b, blocked in zip(run.blocking, run.blocked) if blocked and b})
            why += (
                f"; the controller reported itself blocked for {p['time_blocked_s']:.1f} s "
                f"({_spans(run.control_t, run.blocked)})" + (f", held by {'; '.join(held[:3])}" if held else "")
            )
        out.append(f"It did not finish within {duration:.1f} s: {why}.")
    if run.path_distance.size:
        k = int(np.argmax(run.path_distance))
        out.append(
            f"Its tractor point was at most {run.path_distance[k]:.2f} m from the path (t = {run.t[k]:.1f} s), "
            f"and it drove {p['driven_over_path_length']:.2f} times the path's length."
        )
    if p["time_on_detour_s"] > 0:
        out.append(f"It drove a detour around an obstructed stretch for {p['time_on_detour_s']:.1f} s.")

    # Closest approach, per body.
    if run.clearance.size and np.isfinite(run.clearance).any():
        shapes = run.obstacle_shapes()
        for i, body in enumerate(BODIES):
            col = run.clearance[:, i]
            k = int(np.argmin(col))
            j = int(np.argmin(run.clearance_per_obstacle[k, i]))
            what = f"obstacle[{j}]"
            if not shapes[j].is_disc:  # what it is, when it is not the disc a reader would assume
                what += f" ({outline.describe(shapes[j], float(run.obstacles[k, j, 2]))})"
            if col[k] < 0:
                hit = col < 0
                out.append(
                    f"The {body} hit {what}: its box overlapped it by up to {-col[k]:.2f} m "
                    f"(deepest at t = {run.t[k]:.1f} s), for {np.count_nonzero(hit) * _dt(run):.2f} s in all "
                    f"({_spans(run.t, hit)})."
                )
            else:
                out.append(f"The {body} came closest to {what}: {col[k]:.2f} m at t = {run.t[k]:.1f} s.")
        silent = metrics.silent_collisions(run, np.any(run.clearance < 0.0, axis=1))
        if silent.any():
            out.append(
                f"Nothing reported it: the status said ok or blocked at {np.count_nonzero(silent)} of the "
                f"sub-steps in collision ({_spans(run.t, silent)}), a silent collision."
            )
    else:
        out.append("There were no obstacles: nothing to clear.")
    if len(run.uncertainty_exceeded) and np.any(run.uncertainty_exceeded):
        k = int(np.argmax(run.uncertainty_exceeded))
        out.append(
            f"At t = {run.control_t[k]:.1f} s the controller found a measurement its declared uncertainty "
            "cannot explain: from then on it did not claim its guarantee for this world."
        )

    # Barriers: obstacle barriers that went negative, the scheme's and the judged ones.
    kinds = {name: barrier_kinds.parse(name) for name in run.barrier_names}
    lows = {
        name: float(np.nanmin(run.barrier[:, j]))
        for j, name in enumerate(run.barrier_names)
        if np.isfinite(run.barrier[:, j]).any()
    }
    obstacle = {n: v for n, v in lows.items() if kinds[n].kind == "obstacle"}
    negative = sorted((v, n) for n, v in obstacle.items() if v < 0)
    if negative:
        parts = []
        for v, n in negative[:4]:
            j = run.barrier_names.index(n)
            k = int(np.nanargmin(run.barrier[:, j]))
            enforced = kinds[n].body not in _unprotected(run)
            parts.append(
                f"{n} (min {v:.3g} m² at t = {run.t[k]:.1f} s; "
                + (
                    "enforced by the filter)"
                    if enforced
                    else f"not enforced: the {run.scheme} scheme does not protect the {kinds[n].body})"
                )
            )
        out.append(
            "Obstacle barriers that went negative, i.e. a barrier point closer to the obstacle than its "
            "clearance (inside its safety circle or outline): "
            + "; ".join(parts)
            + (f"; and {len(negative) - 4} more" if len(negative) > 4 else "")
            + "."
        )
    elif obstacle:
        v, n = min((v, n) for n, v in obstacle.items())
        out.append(f"Every obstacle barrier stayed non-negative; the smallest was {n} = {v:.3g} m².")

    # State limits and input bounds reached.
    touched = []
    for n, v in sorted(lows.items(), key=lambda kv: kv[1]):
        kind = kinds[n]
        if kind.kind == "limit" and v < LIMIT_REACHED:
            j = run.barrier_names.index(n)
            at = int(np.nanargmin(run.barrier[:, j]))
            touched.append(
                f"{kind.state} {'above' if kind.side == 'upper' else 'below'} its {kind.side} limit"
                if v < 0
                else f"{kind.state} at its {kind.side} limit"
            )
            touched[-1] += f" (h = {v:.3g} {kind.unit} at t = {run.t[at]:.1f} s)"
    if touched:
        out.append("State limits reached: " + "; ".join(touched) + ".")
    else:
        out.append("No state limit was reached.")
    beyond = metrics.bound_violations(run.x, run.state_max)
    if beyond:
        out.append(f"{beyond} samples ({beyond * _dt(run):.2f} s) have a state beyond its bound.")
    at_bound = []
    for i, name in enumerate(run.input_names):
        b = run.input_max[i]
        if np.isfinite(b):
            share = float(np.mean(np.abs(run.u_safe[:, i]) >= b - AT_BOUND))
            if share > 0:
                at_bound.append(f"{name} {100 * share:.0f} % of the time")
    out.append("Inputs at their bounds: " + ", ".join(at_bound) + "." if at_bound else "No input reached its bound.")

    # Relaxed steps: where the guarantee did not hold.
    relaxed = np.asarray(run.relaxed, dtype=bool)
    if relaxed.any():
        out.append(
            f"{int(relaxed.sum())} of {len(relaxed)} control steps were relaxed ({_spans(run.control_t, relaxed)}): "
            "the safety QP had no solution within the input bounds and used its slack, so at those steps "
            "the barrier conditions were softened and the guarantee (Theorem 2) did not hold."
        )
    elif run.scheme != "none":
        protected = (
            "every barrier"
            if not _unprotected(run)
            else f"the barriers it enforces (the {run.scheme} scheme protects the "
            f"{' and '.join(b for b in BODIES if b not in _unprotected(run))} only)"
        )
        broken = _broken_barrier(run)
        if run.meta.get("initial_violations"):
            start = "the run started inside the safety distance, so the guarantee did not cover it from the start"
        elif broken:
            name, h, t = broken
            start = (
                f"yet {name} went below zero (least {h:.3g} at t = {t:.2f} s on the plant's sub-steps), "
                "so the guarantee did not hold there"
            )
        else:
            start = f"with a safe start, the guarantee held throughout for {protected}"
        out.append(f"No control step was relaxed: {start}.")
    changed = np.any(np.abs(run.u_safe - run.u_nom) > 1e-9, axis=1)
    if changed.any():
        out.append(
            f"The filter changed the nominal input {100 * changed.mean():.0f} % of the time ({_spans(run.t, changed)})."
        )
    elif run.scheme != "none":
        out.append("The filter never changed the nominal input.")
    return out


_KIND_TEXT = {
    "footprint": "footprint, the default (equal discs on each body's axis, computed from its box)",
    "paper": "the paper's (one disc about each rear axle)",
    "points": "the scenario's [[safety.points]]",
}


def covering_line(run: Run, scenario: _core.Scenario | None = None) -> str:
    """One line on the run's covering: its kind, each body's discs and their ρ, which ones the scheme
    protects, and whether they cover each body's box (exactly: mcbf.viz.covering.uncovered_point, on
    the simulated boxes the clearances are measured from)."""
    from mcbf.viz import covering

    sc = scenario if scenario is not None else covering.scenario_of(run)
    if sc is None:
        return (
            f"Covering: unknown: the scenario `{run.meta.get('source') or run.scenario}` cannot be read here "
            "or its barrier points are not the run's."
        )
    kind = covering.covering_kind(sc)
    discs = covering.safety_discs(sc, run.scheme)
    parts, gaps, unprotected = [], [], []
    for body in BODIES:
        mine = [d for d in discs if d.body == body]
        if not mine:
            parts.append(f"{body} no disc")
            gaps.append((f"the whole {body} box", False))
            continue
        n = len(mine)
        text = f"{body} {n} disc{'s' if n != 1 else ''}, {covering.radii_text(mine)}"
        if run.scheme == "ecbf" and kind == "footprint" and body == "tractor":
            text += " (the ECBF's own, about the rear axle)"
        if not any(d.protected for d in mine):
            text += f" (not protected by the {run.scheme} scheme)"
            unprotected.append(body)
        parts.append(text)
        gap = covering.uncovered_point(run.footprints[body], [(d.offset, d.clearance) for d in mine])
        if gap is not None:
            along, across, where = gap
            if "corner" in where:  # "the front-left corner (3.500, 1.000)"
                corner = where.split(" (")[0].removeprefix("the ")
                gaps.append((f"the {body} box's {corner} ({along:.2f}, {across:.2f})", False))
            else:
                gaps.append((f"the {body} box's long edges {along:.2f} m ahead of its axle", True))
    line = f"Covering: {_KIND_TEXT.get(kind, kind)}: " + "; ".join(parts)
    if gaps:
        plural = len(gaps) > 1 or gaps[0][1]
        return (
            line
            + "; they do not cover the boxes: "
            + " and ".join(g for g, _ in gaps)
            + f" {'are' if plural else 'is'} outside every disc (body frame, m)."
        )
    if unprotected:
        kept = [b for b in BODIES if b not in unprotected]
        return (
            line
            + (f"; the discs cover the {' and '.join(kept)} box" if kept else "")
            + f"; nothing keeps the {' and '.join(unprotected)} clear."
        )
    return line + "; the discs cover both boxes."


def _dt(run: Run) -> float:
    return float(run.t[1] - run.t[0]) if len(run.t) > 1 else 0.0


#: How an obstacle kind is counted in words: (one, many).
_KIND_WORDS = {
    "disc": ("disc", "discs"),
    "box": ("box", "boxes"),
    "segment": ("wall", "walls"),
    "polygon": ("polygon", "polygons"),
}


def obstacles_line(run: Run) -> str:
    """The run's obstacles by kind, e.g. "9 obstacles: 5 boxes, 3 walls, 1 disc (2 of them moving)."."""
    shapes = run.obstacle_shapes()
    if not shapes:
        return "No obstacles."
    counts = {kind: sum(s.kind == kind for s in shapes) for kind in outline.KINDS}
    parts = [f"{n} {_KIND_WORDS[kind][n != 1]}" for kind, n in sorted(counts.items(), key=lambda c: -c[1]) if n]
    moving = sum(outline.moves(run, j) for j in range(len(shapes)))
    return (
        f"{len(shapes)} obstacle{'s' if len(shapes) != 1 else ''}: {', '.join(parts)}"
        + (f" ({moving} of them moving)" if moving else "")
        + "."
    )


#: At most this many gaps are tabled in report.md (summary.json has every one).
GAP_ROWS = 20


def _num(v: float | None, f: str = ".2f") -> str:
    return "-" if v is None else format(v, f)


def gap_section(run: Run) -> list[str]:
    """The Markdown section of a run rebuilt from an LCM log on its command gaps and controller
    restarts (run.meta["command_gaps"], ["controller_restarts"], ["segments"]); empty for a run with no
    such record (a simulation)."""
    if "command_gaps" not in run.meta:
        return []
    gaps = run.meta["command_gaps"]
    restarts = run.meta.get("controller_restarts", [])
    segments = run.meta.get("segments", [])
    lines = ["## Command gaps and controller restarts", ""]
    if not gaps and not restarts:
        return [
            *lines,
            "Every state was answered within 1.5 control periods of the one before, by one controller: no "
            "command gap, no restart.",
            "",
        ]
    lines += [
        f"{len(gaps)} command gap(s): stretches where a command was due (one control period after the last "
        "answered state) and none came until the state that ends it was answered; meanwhile the vehicle "
        "ran on its last command or its own watchdog. What it did, on the plant's grid: the distance its "
        "reference point (x1, y1) travelled, its speed at the start and the end, and the least clearance "
        "of either body.",
        "",
    ]
    if gaps:
        lines += [
            "| # | from [s] | to [s] | length [s] | unanswered states | distance [m] | speed start → end [m/s] "
            "| least clearance [m] | controller restarted |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for i, g in enumerate(gaps[:GAP_ROWS], start=1):
            least = (
                "-"
                if g["min_clearance_m"] is None
                else f"{g['min_clearance_m']:.2f} ({g['min_clearance_body']}, t = {g['min_clearance_t_s']:.2f} s)"
            )
            lines.append(
                f"| {i} | {g['start_s']:.2f} | {g['end_s']:.2f}{' (end of log)' if g['until_end'] else ''} "
                f"| {g['length_s']:.2f} | {g['unanswered_states']} | {_num(g['distance_m'])} "
                f"| {_num(g['speed_start_mps'])} → {_num(g['speed_end_mps'])} | {least} "
                f"| {'yes' if g['controller_restarted'] else 'no'} |"
            )
        if len(gaps) > GAP_ROWS:
            lines.append(f"| … | {len(gaps) - GAP_ROWS} more in summary.json | | | | | | | |")
        lines.append("")
    if restarts:
        lines.append(f"{len(restarts)} controller restart(s) (a new daemon answered):")
        lines.append("")
        for r in restarts:
            when = f"t = {r['t_s']:.2f} s" if r["t_s"] is not None else "at the end of the log (no state answered)"
            after = f", after a gap of {r['after_gap_s']:.2f} s" if r.get("after_gap_s") is not None else ""
            lines.append(f"- {when}{after}: {r['why']}")
        lines.append("")
    if len(segments) > 1:
        lines.append("Segments of answered states between them:")
        lines.append("")
        lines += ["| from [s] | to [s] | answered states | controller | distance [m] | least clearance [m] |"]
        lines += ["|---|---|---|---|---|---|"]
        lines += [
            f"| {s['start_s']:.2f} | {s['end_s']:.2f} | {s['answered_states']} | {s['controller']} "
            f"| {_num(s['distance_m'])} | {_num(s['min_clearance_m'])} |"
            for s in segments
        ]
        lines.append("")
    return lines
