"""A campaign's statistics, JSON document, histograms, worst cases and table.

Everything under a document's "timing" key depends on the machine and on how the campaign ran
(workers, batches); everything else depends only on the scenario, the ranges, the seed, n and the
schemes, and is the same bit for bit however it ran. Non-finite numbers (a run with no obstacle has
an infinite clearance) are written as null, so the file is strict JSON.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mcbf.campaign.execution import FIELDS, TIMING_FIELDS, CampaignSpec, Results

__all__ = [
    "scheme_statistics",
    "document",
    "write_worst_cases",
    "write_histograms",
    "table",
    "strip_timing",
    "write_markdown",
    "write_variations",
]

_C = {name: j for j, name in enumerate(FIELDS)}
_T = {name: j for j, name in enumerate(TIMING_FIELDS)}


def _quantiles(x: np.ndarray, which: Sequence[str]) -> dict[str, float | None]:
    """{"p0": min, "p1": 1st percentile, ...} of the finite-or-infinite (not NaN) samples."""
    x = x[~np.isnan(x)]
    out: dict[str, float | None] = {}
    for q in which:
        if x.size == 0:
            out[q] = None
        elif q == "mean":
            out[q] = _num(float(np.mean(x)))
        elif q == "max":
            out[q] = _num(float(np.max(x)))
        else:
            out[q] = _num(float(np.percentile(x, float(q[1:]))))
    return out


def _num(v: float) -> float | None:
    return v if math.isfinite(v) else None


def _rate(count: float | np.integer[Any], total: float) -> float | None:
    return float(count) / float(total) if total else None


def scheme_statistics(values: np.ndarray) -> dict[str, Any]:
    """The statistics of one scheme over the campaign, from its (n, FIELDS) rows (NaN rows: failed)."""
    ok = ~np.isnan(values[:, _C["control_steps"]])
    v = values[ok]
    col = {name: v[:, j] for name, j in _C.items()}
    runs = int(ok.sum())
    relaxed, steps = float(col["relaxed_steps"].sum()), float(col["control_steps"].sum())
    return {
        "runs": runs,
        "failed_runs": int((~ok).sum()),
        "collisions": int(col["collided"].sum()),
        "collision_rate": _rate(col["collided"].sum(), runs),
        # runs in which a moving obstacle began a contact with the vehicle at rest (not collisions:
        # mcbf.metrics.struck_while_stopped_mask)
        "struck_while_stopped": int(np.count_nonzero(col["struck_while_stopped"] > 0)),
        # contact episodes begun with the vehicle moving (|v| > 0.05 m/s), over every run; the least v
        # of any run (below zero: rolled backwards)
        "moving_contacts": int(col["moving_contacts"].sum()),
        "least_speed_m_s": _quantiles(col["least_speed_m_s"], ("p0", "p50")),
        # runs with a collision while the status claimed the guarantee (mcbf.metrics.silent_collisions)
        "silent_collision_runs": int(np.count_nonzero(col["silent_collision_steps"] > 0)),
        # runs whose controller found the world beyond its declared uncertainty (it said so: not silent)
        "uncertainty_exceeded_runs": int(np.count_nonzero(col["uncertainty_exceeded"] > 0)),
        # fraction of all control steps at which the safety QP needed its slack (no guarantee there)
        "relaxed_rate": _rate(relaxed, steps),
        "runs_with_relaxed_steps_rate": _rate(np.count_nonzero(col["relaxed_steps"] > 0), runs),
        "mpc_fallback_rate": _rate(col["mpc_fallback_steps"].sum(), steps),
        # fraction of control steps at which the backup check replaced the QP's answer by a verified input
        "backup_rate": _rate(col["backup_steps"].sum(), steps),
        "fail_safe_rate": _rate(col["fail_safe_steps"].sum(), steps),
        "state_bound_violation_runs_rate": _rate(np.count_nonzero(col["state_bound_violations"] > 0), runs),
        "input_bound_violation_runs_rate": _rate(np.count_nonzero(col["input_bound_violations"] > 0), runs),
        # Progress (mcbf.metrics.progress): a run that does not finish must say so (blocked), not
        # stand still with status ok; speed and path length over the reference's say it did not race
        # or wander to get there.
        "finished_rate": _rate(col["finished"].sum(), runs),
        "not_finished_rate": _rate(runs - col["finished"].sum(), runs),
        # every run ends one way (mcbf.metrics.OUTCOMES); the last two are what a campaign must not show
        "unfinished_blocked": int(np.count_nonzero((col["finished"] == 0) & (col["ended_blocked"] == 1))),
        "unfinished_not_blocked": int(np.count_nonzero((col["finished"] == 0) & (col["ended_blocked"] == 0))),
        "timed_out_moving": int(np.count_nonzero(col["timed_out_moving"] == 1)),
        "stranded": int(np.count_nonzero(col["stranded"] == 1)),
        "time_to_finish_s": _quantiles(col["time_to_finish_s"], ("p50", "p95", "max")),
        "time_blocked_s": _quantiles(col["time_blocked_s"], ("p50", "p95", "max")),
        "max_speed_over_reference": _quantiles(col["max_speed_over_reference"], ("p50", "p95", "max")),
        "max_path_distance_m": _quantiles(col["max_path_distance_m"], ("p50", "p95", "max")),
        "driven_over_path_length": _quantiles(col["driven_over_path_length"], ("p50", "p95", "max")),
        "final_lag_m": _quantiles(col["final_lag_m"], ("p50", "p95", "max")),
        "min_clearance_m": _quantiles(col["min_clearance_m"], ("p0", "p1", "p5", "p50", "mean")),
        "min_clearance_tractor_m": _quantiles(col["min_clearance_tractor_m"], ("p0", "p1", "p50")),
        "min_clearance_trailer_m": _quantiles(col["min_clearance_trailer_m"], ("p0", "p1", "p50")),
        # h = |p - o|^2 - (rho + r)^2 [m^2], every point-obstacle barrier evaluated on the trajectory
        # (the ECBF enforces only the tractor's: its trailer's values show what it leaves unprotected)
        "min_barrier": _quantiles(col["min_barrier"], ("p0", "p1", "p50")),
        "min_barrier_tractor": _quantiles(col["min_barrier_tractor"], ("p0", "p50")),
        "min_barrier_trailer": _quantiles(col["min_barrier_trailer"], ("p0", "p50")),
        # the smallest h of any state limit, each in its state's unit (rad, m/s, m/s²): 0 = at a limit
        "min_state_limit_barrier": _quantiles(col["min_state_limit_barrier"], ("p0", "p50")),
        "tracking_rmse_m": {
            "tractor": _quantiles(col["tracking_rmse_tractor_m"], ("p50", "p95", "max")),
            "trailer": _quantiles(col["tracking_rmse_trailer_m"], ("p50", "p95", "max")),
        },
    }


#: The kinds of worst case, in the order campaign.md lists them: key, what it is, the variations it
#: takes (from their columns) and the column that ranks them, worst first (True: the highest first).
#: Every kind that occurs gets its own worst cases, so that a rare stranded run is not hidden behind
#: the closest passes.
#: (kind, what it lists, which rows are of the kind, the field they are ranked by, worst = largest).
WORST_KINDS: tuple[tuple[str, str, Callable[[dict[str, np.ndarray]], np.ndarray], str, bool], ...] = (
    ("collision", "collisions, deepest overlap first", lambda c: c["collided"] > 0, "min_clearance_m", False),
    (
        "silent_collision",
        "silent collisions (colliding while the status claimed the guarantee), most sub-steps first",
        lambda c: c["silent_collision_steps"] > 0,
        "silent_collision_steps",
        True,
    ),
    (
        "stranded",
        "stranded (unfinished, at rest, not blocked: nothing said why), farthest behind first",
        lambda c: c["stranded"] == 1,
        "final_lag_m",
        True,
    ),
    (
        "timed_out_moving",
        "timed out while still moving, farthest behind first",
        lambda c: c["timed_out_moving"] == 1,
        "final_lag_m",
        True,
    ),
    (
        "blocked",
        "ended blocked (held back, and saying so), longest blocked first",
        lambda c: (c["finished"] == 0) & (c["ended_blocked"] == 1),
        "time_blocked_s",
        True,
    ),
    (
        "relaxed",
        "relaxed steps (the safety QP used its slack: no guarantee there), most first",
        lambda c: c["relaxed_steps"] > 0,
        "relaxed_steps",
        True,
    ),
    (
        "closest",
        "closest: the lowest minimum clearance",
        lambda c: ~np.isnan(c["min_clearance_m"]),
        "min_clearance_m",
        False,
    ),
)


def worst_of_kind(values: np.ndarray, kind: str, k: int) -> list[int]:
    """The k worst variations of one of WORST_KINDS (ties: the lower index first); failed ones (NaN
    rows) are in none."""
    _, _, member, field, descending = next(w for w in WORST_KINDS if w[0] == kind)
    col = {name: values[:, j] for name, j in _C.items()}
    with np.errstate(invalid="ignore"):
        rank = col[field]
        idx = np.flatnonzero(member(col) & ~np.isnan(rank) & ~np.isnan(col["control_steps"]))
    order = idx[np.lexsort((idx, -rank[idx] if descending else rank[idx]))]
    return [int(i) for i in order[:k]]


def worst_indices(values: np.ndarray, k: int) -> list[int]:
    """The k variations with the lowest minimum clearance (ties: the lower index first)."""
    return worst_of_kind(values, "closest", k)


def _outcome(row: np.ndarray) -> str:
    """How the variation's run ended: one of mcbf.metrics.OUTCOMES, decided in its order."""
    if row[_C["finished"]] == 1:
        return "finished"
    if row[_C["ended_blocked"]] == 1:
        return "blocked"
    return "timed_out_moving" if row[_C["timed_out_moving"]] == 1 else "stranded"


def write_worst_cases(
    spec: CampaignSpec, results: Results, out: Path, k: int
) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """For each pair and each of WORST_KINDS that occurs, its k worst variations: {label: {kind: entries}}.
    Each variation is one complete scenario file out/worst/*.toml, whatever the kinds it is worst in:
    the exact document the variation ran, with model and safety.scheme set to the pair's, so that
    `mcbf run FILE` (or mcbf.simulation.simulate(FILE)) reproduces the run bit for bit."""
    from mcbf import scenario as scenario_module

    worst: dict[str, dict[str, list[dict[str, Any]]]] = {}
    directory = out / "worst"
    if k > 0:
        directory.mkdir(parents=True, exist_ok=True)
    for label, (model, scheme) in zip(spec.labels, spec.pairs):
        values = results.values[label]
        ranks = {kind: worst_of_kind(values, kind, k) for kind, *_ in WORST_KINDS}
        ranks = {kind: idx for kind, idx in ranks.items() if idx}
        entries: dict[int, dict[str, Any]] = {}
        for index in sorted({i for idx in ranks.values() for i in idx}):
            row = values[index]
            name = f"{model}-{scheme}_variation{index}.toml"
            why = ", ".join(
                f"{kind} {idx.index(index) + 1} of {len(idx)}" for kind, idx in ranks.items() if index in idx
            )
            entry: dict[str, Any] = {
                "variation": index,
                "file": f"worst/{name}",
                "outcome": _outcome(row),
                "min_clearance_m": _num(float(row[_C["min_clearance_m"]])),
                "collided": bool(row[_C["collided"]]),
                "struck_while_stopped": bool(row[_C["struck_while_stopped"]]),
                "silent_collision_steps": int(row[_C["silent_collision_steps"]]),
                "relaxed_steps": int(row[_C["relaxed_steps"]]),
                "time_blocked_s": _num(float(row[_C["time_blocked_s"]])),
                "final_lag_m": _num(float(row[_C["final_lag_m"]])),
                "min_barrier": _num(float(row[_C["min_barrier"]])),
                "values": {r.key: v for r, v in zip(spec.ranges, _values(spec, index))},
            }
            mc = "–" if entry["min_clearance_m"] is None else f"{entry['min_clearance_m']:.4f} m"
            header = (
                f"# Worst case of {label} in `mcbf campaign {spec.scenario} --seed {spec.seed}`: variation {index} "
                f"({why}): min clearance {mc}, {entry['outcome'].replace('_', ' ')}"
                f"{' (collided)' if entry['collided'] else ''}"
                f"{' (struck while stopped)' if entry['struck_while_stopped'] else ''}.\n"
                f"# The scenario exactly as that variation ran it: mcbf run {name}\n"
            )
            doc = scenario_module.apply_overrides(
                spec.variation_document(index), {"model": model, "safety.scheme": scheme}
            )
            (directory / name).write_text(header + scenario_module.to_toml(doc), encoding="utf-8")
            entries[index] = entry
        worst[label] = {kind: [entries[i] for i in idx] for kind, idx in ranks.items()}
    return worst


def _values(spec: CampaignSpec, index: int) -> list[float]:
    from mcbf.campaign.sampling import draw

    return draw(spec.seed, index, spec.ranges)


def write_variations(spec: CampaignSpec, results: Results, out: Path) -> str:
    """out/variations.npz, every variation's numbers for analysis and tuning: "keys" (k,) and "drawn" (n, k),
    the values each variation drew; "fields" (F,) and, per pair, "values_<model>_<scheme>" (n, F) (NaN
    rows: failed); "timing_fields" and "timing_<model>_<scheme>" (machine-dependent)."""
    from mcbf.campaign.sampling import draw

    n = len(next(iter(results.values.values())))
    arrays = {
        "keys": np.array([r.key for r in spec.ranges]),
        "drawn": np.array([draw(spec.seed, i, spec.ranges) for i in range(n)]).reshape(n, len(spec.ranges)),
        "fields": np.array(FIELDS),
        "timing_fields": np.array(TIMING_FIELDS),
    }
    for (model, scheme), label in zip(spec.pairs, spec.labels):
        arrays[f"values_{model}_{scheme}"] = results.values[label]
        arrays[f"timing_{model}_{scheme}"] = results.timing[label]
    np.savez_compressed(out / "variations.npz", **arrays)  # type: ignore[arg-type]  # numpy's stub reads **arrays as its allow_pickle: bool
    return "variations.npz"


def write_histograms(spec: CampaignSpec, results: Results, out: Path) -> list[str]:
    """hist_min_clearance.png, hist_min_barrier.png, hist_tracking_rmse.png, hist_progress.png in out
    (mcbf.viz.histograms: one panel per scheme for each quantity); their names."""
    from mcbf.viz import histograms

    out.mkdir(parents=True, exist_ok=True)
    n = len(next(iter(results.values.values()))) if results.values else 0
    figures = []

    def one(name: str, field_of: dict[str, str], xlabel: str, title: str, **kw: Any) -> None:
        quantities = [
            histograms.Quantity(q, {lb: results.values[lb][:, _C[field]] for lb in spec.labels})
            for q, field in field_of.items()
        ]
        histograms.figure(
            quantities, out / name, f"{title} — {spec.scenario}, {n} variations, seed {spec.seed}", xlabel, **kw
        )
        figures.append(name)

    one(
        "hist_min_clearance.png",
        {"both bodies": "min_clearance_m", "tractor": "min_clearance_tractor_m", "trailer": "min_clearance_trailer_m"},
        "minimum clearance over the run [m] (< 0: collision)",
        "Minimum clearance",
        zero_line=True,
    )
    one(
        "hist_min_barrier.png",
        {
            "every point-obstacle barrier": "min_barrier",
            "tractor's": "min_barrier_tractor",
            "trailer's": "min_barrier_trailer",
        },
        "minimum barrier value h [m²] (symlog)",
        "Minimum barrier",
        zero_line=True,
        scale="symlog",
    )
    one(
        "hist_tracking_rmse.png",
        {"tractor": "tracking_rmse_tractor_m", "trailer": "tracking_rmse_trailer_m"},
        "tracking RMSE after the obstacles [m] (log)",
        "Tracking error",
        scale="log",
    )
    one(
        "hist_progress.png",
        {
            "time to finish [s]": "time_to_finish_s",
            "time blocked [s]": "time_blocked_s",
            "max speed / reference speed": "max_speed_over_reference",
            "max distance from the path [m]": "max_path_distance_m",
            "driven length / path length": "driven_over_path_length",
        },
        "per variation",
        "Progress",
    )
    return figures


def timing(spec: CampaignSpec, results: Results, n: int) -> dict[str, Any]:
    """Wall time, throughput and how the campaign ran."""
    sims = n * len(spec.pairs)
    per = {}
    for lb in spec.labels:
        t = results.timing[lb]
        per[lb] = {
            "simulation_s": _quantiles(t[:, _T["simulation_s"]], ("mean", "p50", "max")),
            "step_time_p99_us": _quantiles(t[:, _T["step_time_p99_us"]], ("p50", "max")),
            "step_time_max_us": _quantiles(t[:, _T["step_time_max_us"]], ("p50", "max")),
        }
    wall = results.wall_s
    return {
        "wall_s": wall,
        "simulations": sims,
        "simulations_per_s": sims / wall if wall > 0 else None,
        "variations_per_s": n / wall if wall > 0 else None,
        "executor": results.executor,
        "workers": results.workers,
        "batch": results.batch,
        "tasks": results.tasks,
        "schemes": per,
    }


def document(
    spec: CampaignSpec,
    results: Results,
    n: int,
    worst: dict[str, dict[str, list[dict[str, Any]]]],
    figures: Sequence[str],
    variations: str | None = None,
) -> dict[str, Any]:
    """The campaign's JSON document (see the module's note on "timing"). Per scheme, "worst_by_kind"
    holds the worst cases of every kind that occurred (WORST_KINDS), "worst" those of the lowest
    clearance alone."""
    return {
        "scenario": spec.scenario,
        "n": n,
        "seed": spec.seed,
        "ranges": [r.as_dict() for r in spec.ranges],
        "schemes": {
            lb: {
                **scheme_statistics(results.values[lb]),
                "worst": worst.get(lb, {}).get("closest", []),
                "worst_by_kind": worst.get(lb, {}),
            }
            for lb in spec.labels
        },
        "errors": [{"variation": i, "scheme": lb, "message": msg} for i, lb, msg in results.errors],
        "outputs": {
            "variations": variations,
            "histograms": list(figures),
            "worst_cases": sorted({e["file"] for kinds in worst.values() for w in kinds.values() for e in w}),
        },
        "timing": timing(spec, results, n),
    }


def strip_timing(doc: dict[str, Any]) -> dict[str, Any]:
    """The document without its machine-dependent "timing" key."""
    return {k: v for k, v in doc.items() if k != "timing"}


def _f(v: float | None, fmt: str = ".3f") -> str:
    return "–" if v is None else format(v, fmt)


def table(doc: dict[str, Any]) -> str:
    """A Markdown table of a campaign document."""
    head = (
        "| scheme | runs | collision rate (runs; silent: runs colliding while the status said ok or blocked and the "
        "world was within the declared uncertainty) | struck while stopped (runs) | uncertainty exceeded (runs) | "
        "relaxed-step rate | min clearance p0 / p1 / p50 [m] | "
        "min obstacle barrier p0 / p50 [m²] | tracking RMSE p50 (p95) tractor / trailer [m] | "
        "state-bound violation runs |"
    )
    lines = [head, "|" + "---|" * 10]
    for label, s in doc["schemes"].items():
        mc, mb, tr = s["min_clearance_m"], s["min_barrier"], s["tracking_rmse_m"]
        lines.append(
            f"| {label} | {s['runs']} | "
            f"{_f(s['collision_rate'])} ({s['collisions']}; silent {s['silent_collision_runs']}) | "
            f"{s.get('struck_while_stopped', 0)} | {s.get('uncertainty_exceeded_runs', 0)} | "
            f"{_f(s['relaxed_rate'], '.4f')} | {_f(mc['p0'])} / {_f(mc['p1'])} / {_f(mc['p50'])} | "
            f"{_f(mb['p0'], '.2f')} / {_f(mb['p50'], '.2f')} | "
            f"{_f(tr['tractor']['p50'])} ({_f(tr['tractor']['p95'])}) / "
            f"{_f(tr['trailer']['p50'])} ({_f(tr['trailer']['p95'])}) | "
            f"{_f(s['state_bound_violation_runs_rate'])} |"
        )
    lines += [
        "",
        "| scheme | finished | unfinished: blocked / timed out moving / stranded | time to finish p50 (max) [s] | "
        "time blocked p95 (max) [s] | max speed / reference p50 (max) | max from path p50 (max) [m] | "
        "driven / path length p50 (max) |",
        "|" + "---|" * 8,
    ]
    for label, s in doc["schemes"].items():
        q = {
            k: s[k]
            for k in (
                "time_to_finish_s",
                "time_blocked_s",
                "max_speed_over_reference",
                "max_path_distance_m",
                "driven_over_path_length",
            )
        }
        lines.append(
            f"| {label} | {_f(s['finished_rate'])} | "
            f"{s['unfinished_blocked']} / {s['timed_out_moving']} / {s['stranded']} | "
            f"{_f(q['time_to_finish_s']['p50'], '.1f')} ({_f(q['time_to_finish_s']['max'], '.1f')}) | "
            f"{_f(q['time_blocked_s']['p95'], '.1f')} ({_f(q['time_blocked_s']['max'], '.1f')}) | "
            f"{_f(q['max_speed_over_reference']['p50'], '.2f')} ({_f(q['max_speed_over_reference']['max'], '.2f')}) | "
            f"{_f(q['max_path_distance_m']['p50'], '.2f')} ({_f(q['max_path_distance_m']['max'], '.2f')}) | "
            f"{_f(q['driven_over_path_length']['p50'], '.2f')} ({_f(q['driven_over_path_length']['max'], '.2f')}) |"
        )
    return "\n".join(lines)


def write_markdown(doc: dict[str, Any], out: Path) -> Path:
    """out/campaign.md: the ranges, the table, the time it took, the figures and the worst cases."""
    t = doc["timing"]
    lines = [
        f"# Campaign: {doc['scenario']}, {doc['n']} variations, seed {doc['seed']}",
        "",
        "Varied (uniform, independent per variation):",
        "",
    ]
    lines += [f"- `{r['key']}` in [{r['low']:g}, {r['high']:g}] ({r['from']})" for r in doc["ranges"]]
    lines += [
        "",
        table(doc),
        "",
        f"{t['simulations']} simulations in {t['wall_s']:.1f} s on {t['executor']}: "
        f"{t['simulations_per_s']:.2f} simulations/s, {t['variations_per_s']:.2f} variations/s.",
        "",
    ]
    if doc["errors"]:
        lines += [f"{len(doc['errors'])} variation(s) failed (see campaign.json).", ""]
    lines += [f"![{name}]({name})" for name in doc["outputs"]["histograms"]]
    lines += [
        "",
        "## Worst cases",
        "",
        "Per scheme, the worst variations of each kind that occurred. Each file reproduces its run "
        "(`mcbf run FILE`); a variation worst in several ways has one file.",
        "",
    ]
    titles = {key: title for key, title, *_ in WORST_KINDS}
    for label, s in doc["schemes"].items():
        kinds = s.get("worst_by_kind") or ({"closest": s["worst"]} if s.get("worst") else {})
        lines += [f"### {label}", ""]
        if not kinds:
            lines += ["No worst cases written.", ""]
        for kind, entries in kinds.items():
            lines += [f"{titles.get(kind, kind).capitalize()}:", ""]
            lines += [f"- {_worst_line(w)}: [{w['file']}]({w['file']})" for w in entries]
            lines.append("")
    path = out / "campaign.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _worst_line(w: dict[str, Any]) -> str:
    """A worst case in words: variation, how it ended, its minimum clearance and what else went wrong."""
    mc = "–" if w["min_clearance_m"] is None else f"{w['min_clearance_m']:.3f} m"
    facts = [f"variation {w['variation']}", (w.get("outcome") or "").replace("_", " "), f"min clearance {mc}"]
    if w["collided"]:
        facts.append("collided")
    if w.get("silent_collision_steps"):
        facts.append(f"silent for {w['silent_collision_steps']} sub-steps")
    if w.get("struck_while_stopped"):
        facts.append("struck while stopped")
    if w.get("relaxed_steps"):
        facts.append(f"{w['relaxed_steps']} relaxed steps")
    if w.get("time_blocked_s"):
        facts.append(f"blocked {w['time_blocked_s']:.1f} s")
    if w.get("outcome") in ("stranded", "timed_out_moving") and w.get("final_lag_m") is not None:
        facts.append(f"{w['final_lag_m']:.1f} m behind the reference at the end")
    return ", ".join(f for f in facts if f)
