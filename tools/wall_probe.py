#!/usr/bin/env python3
"""Random vehicles of a user's own, driven straight at a wall: does the default covering keep every
box out of the wall, and does the controller say `blocked` short of it?

    .venv/bin/python tools/wall_probe.py [--n 50] [--seed 1] [--models msttr,ssttr] [--workers 2]
                                         [--covering default|footprint|paper] [--json FILE]

Each vehicle is drawn uniformly: the tractor's wheelbase l1 in [2.4, 4.2] m, its box 0.6-1.4 m
beyond each axle (ahead = l1 + that), the trailer's hitch distance l2 in [4, 9] m, its box 0.6-1.4 m
beyond its axle behind and beyond the hitch ahead (a semi-trailer's front over the tractor), each
body's width in [1.9, 2.6] m. No [[safety.points]] are given: the covering is the scenario's default
(or the one --covering names). The course is a 70 m straight at 4 m/s into a closed wall of touching
discs of 1 m across it at x = 35 m, reaching 22 m to either side (beyond progress.max_path_distance,
so there is no way round). The exact clearance of each body's box to the wall is judged on every
sub-step.

Per model it prints the runs, collisions, silent collisions (a contact while the status claimed the
guarantee), runs that ended `blocked`, the smallest clearance and the vehicle it belongs to; a
vehicle the scenario loader refuses is counted as refused with its message (a covering that leaves
a box out is refused, never run).
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

WALL_X = 35.0
WALL_REACH = 22.0
DISC_RADIUS = 1.0


def random_vehicle(rng: np.random.Generator) -> dict[str, Any]:
    """A [vehicle] table of the ranges above."""
    l1, l2 = rng.uniform(2.4, 4.2), rng.uniform(4.0, 9.0)
    beyond = rng.uniform(0.6, 1.4, size=4)
    widths = rng.uniform(1.9, 2.6, size=2)
    r = lambda v: round(float(v), 3)  # noqa: E731  a short, readable table
    return {
        "l1": r(l1),
        "l2": r(l2),
        "tractor": {"ahead": r(l1 + beyond[0]), "behind": r(beyond[1]), "width": r(widths[0])},
        "trailer": {"ahead": r(l2 + beyond[2]), "behind": r(beyond[3]), "width": r(widths[1])},
    }


def wall() -> list[dict[str, float]]:
    n = int(np.ceil(WALL_REACH / (2 * DISC_RADIUS)))
    return [{"x": WALL_X, "y": float(2 * DISC_RADIUS * k), "radius": DISC_RADIUS} for k in range(-n, n + 1)]


def document(vehicle: dict[str, Any], model: str, covering: str) -> dict[str, Any]:
    doc: dict[str, Any] = {
        "name": "wall_probe",
        "description": "a straight at a closed wall of touching discs",
        "model": model,
        "vehicle": vehicle,
        "reference": {"start": [0.0, 0.0, 0.0], "segments": [{"line": 70.0}], "speed": 4.0, "initial_speed": 4.0},
        "simulation": {"duration": 40.0},
        "obstacles": wall(),
    }
    if covering != "default":
        doc["safety"] = {"covering": covering}
    return doc


def run_one(task: tuple[int, dict[str, Any], str, str]) -> dict[str, Any]:
    from mcbf import _core, metrics
    from mcbf.simulation import SafetyWarning, simulate

    index, vehicle, model, covering = task
    out: dict[str, Any] = {"index": index, "model": model, "vehicle": vehicle}
    try:
        sc = _core.parse_scenario(_core.toml_dumps(document(vehicle, model, covering)), f"<wall_probe {index}>")
    except _core.ScenarioError as e:
        out.update(refused=str(e))
        return out
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SafetyWarning)
        run = simulate(sc, scheme="multi-cbf", model=model)
    s = metrics.summarize(run)
    out.update(
        refused=None,
        collided=bool(s["collided"]),
        silent_steps=int(s["silent_collision_steps"]),
        blocked=bool(run.blocked[-1]) if len(run.blocked) else False,
        finished=bool(s["progress"]["finished"]),
        min_clearance=min(c for c in s["min_clearance_m"].values() if c is not None),
        relaxed_steps=int(s["relaxed_steps"]),
    )
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=50, help="vehicles per model (default 50)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--models", default="msttr,ssttr")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--covering", default="default", choices=("default", "footprint", "paper"))
    p.add_argument("--json", help="write every run's facts here")
    a = p.parse_args(argv)
    if a.n < 1 or a.workers < 1:
        print("wall_probe: --n and --workers must be >= 1", file=sys.stderr)
        return 2
    rng = np.random.default_rng(a.seed)
    vehicles = [random_vehicle(rng) for _ in range(a.n)]  # the same vehicles for every model
    models = [m.strip() for m in a.models.split(",") if m.strip()]
    tasks = [(i, v, m, a.covering) for m in models for i, v in enumerate(vehicles)]
    with ProcessPoolExecutor(a.workers) as pool:
        results = list(pool.map(run_one, tasks))
    print(f"{a.n} random vehicles per model, seed {a.seed}, covering: {a.covering}")
    print("| model | runs | refused | collisions | silent | blocked | finished | relaxed steps | min clearance [m] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in models:
        rs = [r for r in results if r["model"] == m]
        ran = [r for r in rs if r["refused"] is None]
        worst = min(ran, key=lambda r: r["min_clearance"]) if ran else None
        print(
            f"| {m} | {len(rs)} | {len(rs) - len(ran)} | {sum(r['collided'] for r in ran)} | "
            f"{sum(r['silent_steps'] > 0 for r in ran)} ({sum(r['silent_steps'] for r in ran)} sub-steps) | "
            f"{sum(r['blocked'] for r in ran)} | {sum(r['finished'] for r in ran)} | "
            f"{sum(r['relaxed_steps'] for r in ran)} | "
            f"{worst['min_clearance']:+.3f} (vehicle {worst['index']})" + " |"
            if worst
            else "- |"
        )
    for r in results:
        if r["refused"]:
            print(f"refused: {r['model']} vehicle {r['index']}: {r['refused']}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
