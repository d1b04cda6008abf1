"""The gate in a wall: how conservative a covering of the vehicle's footprint is.

  mcbf gate-sweep --out DIR [--gaps 2.2:8.0:0.2] [--offsets 0,0.75,1.5] [--models msttr,ssttr]
                  [--coverings footprint,paper] [--workers 2]

A straight path of 70 m runs through a wall across it at x = 35 m: touching discs of radius 1 m
(centres 2 m apart along y) with one gate, `gap` metres wide between the edges of the two discs beside
it, its centre `offset` metres to the left of the path. The wall reaches |y| >= 22 m on both sides,
beyond `progress.max_path_distance` (20 m), so the only way to the end of the path is through the gate.
Each run either passes (finishes the path without contact), is held back without contact (blocked),
or touches the wall (a collision, silent when the status claimed the guarantee meanwhile).

The narrowest gap a vehicle passes, over the width of its widest body, measures the covering's
conservatism: 1 is the physical limit (a gap as wide as the vehicle). The default covering is the
footprint's; the paper's one disc per body (tractor rho = 3.6 m) does not cover the default vehicle's
boxes, so a "paper" run is refused at load (outcome "error", the loader's message in "error").

    >>> from mcbf import gate
    >>> gate.run_gate(3.2, 0.0, "msttr", "footprint")["passed"]
    >>> results = gate.sweep([2.2, 3.0, 4.0], [0.0], ["msttr"], ["footprint"])
    >>> gate.narrowest_passed(results)
"""

from __future__ import annotations

import copy
import json
import math
import time
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "WALL_X",
    "WALL_REACH",
    "PATH_LENGTH",
    "DISC_RADIUS",
    "gate_document",
    "wall_discs",
    "run_gate",
    "sweep",
    "narrowest_passed",
    "outcome",
    "figure_gate_sweep",
    "table",
    "parse_values",
    "register_cli",
]

#: The wall's distance along the path [m] (the path starts at the origin heading +x).
WALL_X = 35.0
#: The straight path's length [m].
PATH_LENGTH = 70.0
#: Radius of the wall's discs [m]; neighbours touch (centres 2 * DISC_RADIUS apart).
DISC_RADIUS = 1.0
#: The wall's discs reach at least this far from the path on either side [m]: beyond the default
#: progress.max_path_distance (20 m), so a vehicle cannot go round the wall.
WALL_REACH = 22.0
#: The controller's obstacle capacity.
MAX_OBSTACLES = 32
#: Simulated time [s]: 70 m at 4 m/s takes 17.5 s, but the filter lets a vehicle crawl through a
#: narrow gate at ~0.2 m/s (the SSTTR through 2.8 m finishes at 56 s): 40 s would call that "stuck".
DURATION = 90.0
SPEED = 4.0

#: Outcomes, in the order of severity used for the markers and the table.
OUTCOMES = ("passed", "blocked", "stuck", "collision", "silent_collision", "error")


def wall_discs(
    gap: float,
    offset: float = 0.0,
    radius: float = DISC_RADIUS,
    reach: float = WALL_REACH,
    near: float | None = None,
    far_radius: float | None = None,
) -> list[dict[str, Any]]:
    """The wall's discs, {x, y, radius}: beside the gate (free width `gap` between the two discs' edges,
    its centre `offset` to the left of the path) touching discs of `radius` outwards until their edge is
    at least `reach` from the path. With `near` and `far_radius`: discs of `radius` only until their edge
    is `near` metres beyond the gate's edge, then touching discs of `far_radius` (fewer obstacles; the
    wall stays closed)."""
    if not (gap > 0 and math.isfinite(gap)):
        raise ValueError(f"gap = {gap!r}: expected a finite number > 0")
    if not math.isfinite(offset) or abs(offset) + gap / 2 >= reach:
        raise ValueError(f"offset = {offset!r}: the gate (gap {gap}) must lie within +-{reach} m of the path")
    discs = []
    for side in (+1.0, -1.0):
        edge = offset + side * gap / 2  # the gate's edge on this side (y)
        gate_edge = edge
        while side * edge < reach:
            r = radius
            if near is not None and far_radius is not None and abs(edge - gate_edge) >= near:
                r = far_radius
            centre = edge + side * r
            discs.append({"x": WALL_X, "y": round(centre, 12), "radius": r})
            edge = centre + side * r
    return discs


def gate_document(
    gap: float,
    offset: float = 0.0,
    model: str = "msttr",
    covering: Any = "footprint",
    base: Mapping[str, Any] | None = None,
    **wall,
) -> dict[str, Any]:
    """The scenario document (as the TOML would read) of one gate: `base` (a document, default none:
    every key the paper's) with the straight path, the start on it at 4 m/s, the wall of wall_discs(gap,
    offset, **wall), the model and the covering ("footprint", "paper", or a [safety.covering] table as a
    dict) set. The detour planner stays as base has it (enabled by default)."""
    doc = copy.deepcopy(dict(base)) if base is not None else {}
    discs = wall_discs(gap, offset, **wall)
    if len(discs) > MAX_OBSTACLES:
        raise ValueError(
            f"gap {gap}, offset {offset}: the wall needs {len(discs)} discs, more than the controller's "
            f"{MAX_OBSTACLES}; give near and far_radius for fewer, larger discs far out"
        )
    doc["name"] = f"gate_{_slug(gap)}_{_slug(offset)}"
    doc["description"] = (
        f"a gate {gap:g} m wide, its centre {offset:g} m left of a straight path, in a wall of "
        f"touching discs across it at x = {WALL_X:g} m reaching |y| >= {WALL_REACH:g} m"
    )
    doc["model"] = model
    reference = doc.setdefault("reference", {})
    reference.update(
        {"start": [0.0, 0.0, 0.0], "segments": [{"line": PATH_LENGTH}], "speed": SPEED, "initial_speed": SPEED}
    )
    initial = doc.setdefault("initial", {})
    initial.update(
        {"lateral_offset": 0.0, "heading_offset": 0.0, "longitudinal_offset": 0.0, "speed": SPEED, "psi": 0.0}
    )
    doc.setdefault("simulation", {})["duration"] = DURATION
    doc.setdefault("safety", {})["covering"] = copy.deepcopy(covering)
    doc["obstacles"] = discs
    return doc


def covering_label(covering: Any) -> str:
    """ "paper", "footprint", or a table's compact form ("footprint{discs=3}")."""
    if isinstance(covering, str):
        return covering
    items = ",".join(f"{k}={v}" for k, v in sorted(dict(covering).items()))
    return f"footprint{{{items}}}"


def outcome(result: Mapping[str, Any]) -> str:
    """One of OUTCOMES: the worst thing that happened in the run."""
    if result.get("error"):
        return "error"
    if result["silent_collision_steps"]:
        return "silent_collision"
    if result["collision"]:
        return "collision"
    if result["passed"]:
        return "passed"
    if result["blocked"]:
        return "blocked"
    return "stuck"  # neither finished nor said blocked by the end


def run_gate(
    gap: float,
    offset: float = 0.0,
    model: str = "msttr",
    covering: Any = "footprint",
    base: Mapping[str, Any] | None = None,
    **wall,
) -> dict[str, Any]:
    """Simulates one gate (multi-CBF) and returns its facts, from mcbf.metrics.summarize:
      passed        finished the path, and both bodies' exact minimum clearance >= 0
      blocked       the controller's blocked flag at the last control step
      collision     a body's exact clearance < 0 at some sub-step
      silent_collision_steps   sub-steps in collision while the status claimed the guarantee
      struck_while_stopped     a moving obstacle began a contact with the vehicle at rest (not a collision)
      min_clearance_m          per body [m]; relaxed_steps; final_status; ...
    A run that cannot be built or simulated gives passed = False and its message in "error"."""
    from mcbf import _core, metrics
    from mcbf.simulation import SafetyWarning, simulate

    label = covering_label(covering)
    result: dict[str, Any] = {"gap": float(gap), "offset": float(offset), "model": model, "covering": label}
    doc = gate_document(gap, offset, model, covering, base, **wall)
    source = f"<gate gap={gap:g} offset={offset:g} model={model} covering={label}>"
    started = time.perf_counter()
    try:
        sc = _core.parse_scenario(_core.toml_dumps(doc), source)
        width = max(sc.vehicle.tractor.width, sc.vehicle.trailer.width)
        result.update(vehicle_width=float(width), gap_over_width=float(gap) / width, obstacles=len(sc.obstacles))
        kind = getattr(getattr(sc.safety, "covering", None), "kind", None)
        result["covering_kind"] = getattr(kind, "name", None) if kind is not None else None
        result["barrier_points"] = [
            {"body": getattr(p.body, "name", str(p.body)).lower(), "offset": p.offset, "clearance": p.clearance}
            for p in sc.barrier_points
        ]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SafetyWarning)
            run = simulate(sc, scheme="multi-cbf", model=model)
    except (_core.ScenarioError, RuntimeError, ValueError) as e:
        result.update(
            error=f"{type(e).__name__}: {e}",
            passed=False,
            blocked=False,
            collision=False,
            silent_collision_steps=0,
            struck_while_stopped=False,
            min_clearance_m={"tractor": None, "trailer": None},
            relaxed_steps=0,
            final_status=None,
            finished=False,
        )
        result["outcome"] = outcome(result)
        return result
    s = metrics.summarize(run)
    p = s["progress"]
    clearance = s["min_clearance_m"]
    contact_free = all(c is None or c >= 0.0 for c in clearance.values())
    result.update(
        passed=bool(p["finished"]) and contact_free and not s["collided"],
        # as the campaign's ended_blocked: the controller's flag at its last step (its status may then
        # say something more severe while it still reports the vehicle held back)
        blocked=bool(run.blocked[-1]) if len(run.blocked) else p["final_status"] == "blocked",
        collision=bool(s["collided"]),
        first_collision_t=s["first_collision_t"],
        silent_collision_steps=int(s["silent_collision_steps"]),
        struck_while_stopped=bool(s["struck_while_stopped"]),
        min_clearance_m=clearance,
        relaxed_steps=int(s["relaxed_steps"]),
        control_steps=int(s["control_steps"]),
        final_status=p["final_status"],
        finished=bool(p["finished"]),
        time_to_finish_s=p["time_to_finish_s"],
        time_blocked_s=p["time_blocked_s"],
        time_on_detour_s=p["time_on_detour_s"],
        max_path_distance_m=p["max_path_distance_m"],
        simulation_s=time.perf_counter() - started,
    )
    result["outcome"] = outcome(result)
    return result


def _run_one(task: tuple[Any, ...]) -> dict[str, Any]:
    gap, offset, model, covering = task
    return run_gate(gap, offset, model, covering)


def sweep(
    gaps: Iterable[float],
    offsets: Iterable[float],
    models: Iterable[str],
    coverings: Iterable[Any],
    workers: int = 2,
    show_progress: bool = False,
) -> list[dict[str, Any]]:
    """run_gate for every (model, covering, offset, gap), in that order, on `workers` processes (1: in
    this one). The results do not depend on the number of workers."""
    gaps, offsets, models, coverings = list(gaps), list(offsets), list(models), list(coverings)
    tasks = [(float(g), float(o), m, c) for m in models for c in coverings for o in offsets for g in gaps]
    if workers < 1:
        raise ValueError(f"workers = {workers}: expected at least 1")
    from mcbf.progress import progress

    bar: dict[str, Any] = dict(desc=f"gate sweep: {len(tasks)} runs", disable=not show_progress, total=len(tasks))
    if workers == 1 or len(tasks) <= 1:
        return [_run_one(t) for t in progress(tasks, **bar)]
    import multiprocessing

    # spawn: a fresh interpreter per worker, whatever the parent has loaded (threads, matplotlib)
    with multiprocessing.get_context("spawn").Pool(min(workers, len(tasks))) as pool:
        return list(progress(pool.imap(_run_one, tasks, chunksize=1), **bar))


def narrowest_passed(results: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per (model, covering, offset), in the order first seen:
    narrowest_passed_m     the narrowest gap passed (None if none was)
    narrowest_passed_over_width   the same over the widest body's width (physical limit 1)
    passes_from_m          the narrowest gap from which every wider gap tried passed too
    collisions, silent_collision_steps (total), silent_collision_runs, blocked, stuck, errors
    worst                  the run with the lowest minimum clearance: gap and clearance"""
    groups: dict[tuple[Any, ...], list[Any]] = {}
    for r in results:
        groups.setdefault((r["model"], r["covering"], r["offset"]), []).append(r)
    rows = []
    for (model, covering, offset), rs in groups.items():
        rs = sorted(rs, key=lambda r: r["gap"])
        width = next((r["vehicle_width"] for r in rs if r.get("vehicle_width")), None)
        passed = [r["gap"] for r in rs if r["passed"]]
        narrowest = min(passed) if passed else None
        passes_from = None
        for r in reversed(rs):
            if not r["passed"]:
                break
            passes_from = r["gap"]
        lows = [
            (min(c for c in r["min_clearance_m"].values() if c is not None), r)
            for r in rs
            if not r.get("error") and any(c is not None for c in r["min_clearance_m"].values())
        ]
        worst = min(lows, key=lambda lr: lr[0]) if lows else None
        rows.append(
            {
                "model": model,
                "covering": covering,
                "offset": offset,
                "vehicle_width": width,
                "gaps": len(rs),
                "narrowest_passed_m": narrowest,
                "narrowest_passed_over_width": narrowest / width if narrowest is not None and width else None,
                "passes_from_m": passes_from,
                "passes_from_over_width": passes_from / width if passes_from is not None and width else None,
                "passed": len(passed),
                "blocked": sum(outcome(r) == "blocked" for r in rs),
                "stuck": sum(outcome(r) == "stuck" for r in rs),
                "collisions": sum(bool(r["collision"]) for r in rs),
                "collision_gaps": [r["gap"] for r in rs if r["collision"]],
                "silent_collision_runs": sum(r["silent_collision_steps"] > 0 for r in rs),
                "silent_collision_steps": sum(int(r["silent_collision_steps"]) for r in rs),
                "errors": sum(bool(r.get("error")) for r in rs),
                "worst": None
                if worst is None
                else {"gap": worst[1]["gap"], "min_clearance_m": worst[0], "outcome": outcome(worst[1])},
            }
        )
    return rows


def table(results: Sequence[Mapping[str, Any]]) -> str:
    """A Markdown table of narrowest_passed(results), then the runs with a collision, worst first."""
    head = (
        "| model | covering | offset [m] | narrowest passed [m] | × width | passes every gap from [m] (× width) | "
        "passed / blocked / stuck | collisions | silent collision sub-steps (runs) | worst min clearance [m] (gap) |"
    )
    lines = [head, "|" + "---|" * 10]

    def m(v, fmt="{:.2f}"):
        return "–" if v is None else fmt.format(v)

    for row in narrowest_passed(results):
        w = row["worst"]
        lines.append(
            f"| {row['model'].upper()} | {row['covering']} | {row['offset']:+.2f} | {m(row['narrowest_passed_m'])} | "
            f"{m(row['narrowest_passed_over_width'])} | {m(row['passes_from_m'])} "
            f"({m(row['passes_from_over_width'])}) | {row['passed']} / {row['blocked']} / {row['stuck']} | "
            f"{row['collisions']} | {row['silent_collision_steps']} ({row['silent_collision_runs']}) | "
            f"{_worst(w)} |"
        )
    bad = sorted((r for r in results if r["collision"] or r.get("error")), key=_lowest)
    if bad:
        lines += ["", "runs with a collision or an error (lowest clearance first):", ""]
        for r in bad:
            what = r.get("error") or (
                f"min clearance tractor {m(r['min_clearance_m']['tractor'], '{:.3f}')} / trailer "
                f"{m(r['min_clearance_m']['trailer'], '{:.3f}')} m, first at t = "
                f"{m(r.get('first_collision_t'), '{:.2f}')} s, silent sub-steps "
                f"{r['silent_collision_steps']}, relaxed steps {r['relaxed_steps']}, "
                f"final status {r['final_status']}"
            )
            lines.append(
                f"- {r['model'].upper()} {r['covering']} gap {r['gap']:.2f} m offset {r['offset']:+.2f} m: {what}"
            )
    return "\n".join(lines)


def _lowest(r: Mapping[str, Any]) -> float:
    values = [c for c in r["min_clearance_m"].values() if c is not None]
    return min(values) if values else math.inf


def _worst(w: Mapping[str, Any] | None) -> str:
    if w is None:
        return "–"
    return f"{w['min_clearance_m']:.3f} ({w['gap']:.2f})"


#: Markers per outcome: passed green o, blocked without contact grey s, collision red x, a silent
#: collision red X with a black edge; stuck (neither finished nor blocked) and errors apart.
MARKERS: dict[str, dict[str, Any]] = {
    "passed": dict(marker="o", color="tab:green", label="passed"),
    "blocked": dict(marker="s", color="0.55", label="blocked, no contact"),
    "stuck": dict(marker="D", facecolors="none", edgecolors="0.3", label="not finished, not blocked"),
    "collision": dict(marker="x", color="tab:red", label="collision"),
    "silent_collision": dict(
        marker="X", facecolors="tab:red", edgecolors="black", linewidths=0.9, label="silent collision"
    ),
    "error": dict(marker="*", color="black", label="error"),
}


def figure_gate_sweep(results: Sequence[Mapping[str, Any]], path) -> Path:
    """One panel per model: x = gap / vehicle width, a row per (covering, offset), a marker per run by
    its outcome; the physical limit (x = 1) dashed and each row's narrowest gap passed marked. Returns
    the path written (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = list(dict.fromkeys(r["model"] for r in results))
    rows = list(dict.fromkeys((r["covering"], r["offset"]) for r in results))
    narrowest = {(n["model"], n["covering"], n["offset"]): n for n in narrowest_passed(results)}
    fig, axes = plt.subplots(
        1, max(1, len(models)), figsize=(10, max(3.5, min(8.0, 1.5 + 0.5 * len(rows)))), sharey=True, squeeze=False
    )
    seen = set()
    for ax, model in zip(axes[0], models):
        for i, (cov, off) in enumerate(rows):
            rs = [r for r in results if r["model"] == model and r["covering"] == cov and r["offset"] == off]
            for r in rs:
                kind = outcome(r)
                style = dict(MARKERS[kind])
                label = style.pop("label")
                x = r["gap"] / r["vehicle_width"] if r.get("vehicle_width") else r["gap"] / 2.0
                ax.scatter([x], [i], s=36, zorder=3, label=None if kind in seen else label, **style)
                seen.add(kind)
            n = narrowest.get((model, cov, off))
            if n and n["narrowest_passed_over_width"] is not None:
                ax.annotate(
                    f"{n['narrowest_passed_m']:.1f} m",
                    (n["narrowest_passed_over_width"], i),
                    xytext=(0, 7),
                    textcoords="offset points",
                    ha="center",
                    fontsize=7,
                    color="tab:green",
                )
        ax.axvline(1.0, color="0.3", lw=0.8, ls="--", zorder=1)
        ax.set_title(model.upper())
        ax.set_xlabel("gap / vehicle width")
        ax.grid(True, axis="x", alpha=0.3)
        ax.set_ylim(-0.7, len(rows) - 0.3)
        for k in range(1, len(rows)):
            if rows[k][0] != rows[k - 1][0]:
                ax.axhline(k - 0.5, color="0.6", lw=0.6)
    axes[0][0].set_yticks(range(len(rows)))
    axes[0][0].set_yticklabels([f"{cov}, offset {off:+.2f} m" for cov, off in rows])
    axes[0][0].invert_yaxis()
    handles, labels = [], []
    for ax in axes[0]:
        for h, lb in zip(*ax.get_legend_handles_labels()):
            if lb not in labels:
                handles.append(h)
                labels.append(lb)
    order = [MARKERS[k]["label"] for k in OUTCOMES]
    pairs = sorted(zip(handles, labels), key=lambda hl: order.index(hl[1]) if hl[1] in order else 99)
    fig.legend(
        [h for h, _ in pairs], [lb for _, lb in pairs], loc="lower center", ncol=len(pairs), frameon=False, fontsize=8
    )
    fig.suptitle("Gate in a wall: the narrowest gap passed (dashed: the vehicle's width)")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def parse_values(text: str, what: str) -> list[float]:
    """ "2.2:8.0:0.2" (inclusive range) or "0,0.75,1.5" into floats; ValueError naming `what`."""
    text = text.strip()
    try:
        if ":" in text:
            lo, hi, step = (float(v) for v in text.split(":"))
            if not (step > 0 and hi >= lo):
                raise ValueError
            n = math.floor((hi - lo) / step + 1e-9) + 1
            return [round(lo + i * step, 9) for i in range(n)]
        values = [float(v) for v in text.split(",") if v.strip()]
        if not values:
            raise ValueError
        return values
    except ValueError:
        raise ValueError(
            f"{what} {text!r}: expected LOW:HIGH:STEP (STEP > 0, HIGH >= LOW) or a comma-separated list of numbers"
        ) from None


def _names(text: str, what: str, allowed: Sequence[str]) -> list[str]:
    values = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in allowed]
    if bad or not values:
        raise ValueError(f"{what} {text!r}: expected a comma-separated list of {', '.join(allowed)}")
    return values


def _slug(v: float) -> str:
    return f"{v:g}".replace("-", "m").replace(".", "p")


# ---- command line ----


def cmd_gate_sweep(args) -> int:
    from mcbf import names

    gaps = parse_values(args.gaps, "--gaps")
    offsets = parse_values(args.offsets, "--offsets")
    models = _names(args.models, "--models", tuple(names.MODELS))
    coverings = _names(args.coverings, "--coverings", ("paper", "footprint"))
    if args.workers < 1:
        raise ValueError(f"--workers {args.workers}: expected at least 1")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    results = sweep(gaps, offsets, models, coverings, workers=args.workers, show_progress=not args.quiet)
    wall_s = time.perf_counter() - started
    doc = {
        "gaps": gaps,
        "offsets": offsets,
        "models": models,
        "coverings": coverings,
        "wall_x": WALL_X,
        "disc_radius": DISC_RADIUS,
        "wall_reach": WALL_REACH,
        "wall_s": wall_s,
        "workers": args.workers,
        "narrowest": narrowest_passed(results),
        "runs": results,
    }
    (out / "gate_sweep.json").write_text(json.dumps(_finite(doc), indent=1, allow_nan=False), encoding="utf-8")
    figure_gate_sweep(results, out / "gate_sweep.png")
    print(table(results))
    print(
        f"\n{len(results)} runs in {wall_s:.1f} s on {args.workers} worker(s); wrote {out}/gate_sweep.json and "
        f"{out}/gate_sweep.png"
    )
    return 0


def _finite(v):
    """v with every non-finite float as None (JSON has no NaN or infinity)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    return v


def register_cli(subparsers) -> None:
    """Adds `mcbf gate-sweep` (called by mcbf.cli)."""
    p = subparsers.add_parser(
        "gate-sweep",
        help="gate in a wall: the narrowest gap each covering lets the vehicle through",
        description="Drive a straight path through a gate in a wall of touching discs (radius 1 m, across the "
        f"path at x = {WALL_X:g} m, reaching |y| >= {WALL_REACH:g} m) for every gap, gate offset, model and "
        "covering; write DIR/gate_sweep.json and DIR/gate_sweep.png and print the narrowest gap passed per "
        "model/covering/offset (in m and over the vehicle's width: 1 is the physical limit), with the collisions.",
    )
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument(
        "--gaps",
        default="2.2:8.0:0.2",
        metavar="LOW:HIGH:STEP|LIST",
        help="free widths of the gate [m] (default 2.2:8.0:0.2)",
    )
    p.add_argument(
        "--offsets",
        default="0,0.75,1.5",
        metavar="LIST",
        help="the gate's centre to the left of the path [m] (default 0,0.75,1.5; with a negative "
        "one first: --offsets=-1.5,0)",
    )
    p.add_argument("--models", default="msttr,ssttr", metavar="LIST", help="default msttr,ssttr")
    p.add_argument(
        "--coverings",
        default="footprint",
        metavar="LIST",
        help="footprint (the default covering) and/or paper (refused where its discs leave a box out)",
    )
    p.add_argument("--workers", type=int, default=2, metavar="W", help="worker processes (default 2; 1 = this one)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_gate_sweep)
