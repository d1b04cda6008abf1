#!/usr/bin/env python3
"""docs/uncertainty.md's declared conditions as campaigns: each shipped scenario with the simulated
world's deviation and the [safety.uncertainty] that covers it, over the scenario's own [campaign]
ranges (the same draws in every row).

    .venv/bin/python tools/uncertainty_campaigns.py [--scenarios turn90,cluttered] [--n 200] [--seed 0]
        [--conditions none,noise,delay01,delay02,mdelay01,wheelbase,obstacles] [--scheme msttr/multi-cbf]
        [--set KEY=VALUE ...] [--workers 2] [--out DIR]

The conditions (each declared as the world deviates; 3σ for the Gaussian ones, which are truncated
there):
  none       the world is the model
  noise      [sensing.state_noise] 0.2 m (x1, y1), 0.2 m/s (v), 0.04 rad (θ, ψ); declared 3σ
  delay01    [actuation] delay 0.1 s; declared delay 0.1 s
  delay02    [actuation] delay 0.2 s; declared delay 0.2 s
  mdelay01   [sensing] delay 0.1 s; declared measurement_delay 0.1 s
  wheelbase  [plant] l1, l2 10 % longer; declared intervals [0.9, 1.1] × the model's
  obstacles  [sensing] obstacle_position_noise 0.3 m per axis; declared 1.27 m (3σ, Euclidean)
--set KEY=VALUE sets a key of every scenario first (a dotted path, a TOML value: --set
safety.covering='"paper"'). Prints one markdown table per scenario: collisions (silent), runs whose
monitor latched, finished, unfinished blocked / not, relaxed-step rate, minimum clearance p0 / p50.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

CONDITIONS = ("none", "noise", "delay01", "delay02", "mdelay01", "wheelbase", "obstacles")


def condition_document(base: dict[str, Any], condition: str) -> dict[str, Any]:
    """`base` with the world's deviation `condition` and the declaration that covers it."""
    doc = copy.deepcopy(base)
    safety = doc.setdefault("safety", {})
    declared = safety.setdefault("uncertainty", {})
    if condition == "none":
        return doc
    if condition == "noise":
        sigma = {"x1": 0.2, "y1": 0.2, "v": 0.2, "theta": 0.04, "psi": 0.04}
        doc.setdefault("sensing", {})["state_noise"] = sigma
        declared["state"] = {k: round(3 * v, 12) for k, v in sigma.items()}
    elif condition in ("delay01", "delay02"):
        delay = 0.1 if condition == "delay01" else 0.2
        doc.setdefault("actuation", {})["delay"] = delay
        declared["delay"] = delay
    elif condition == "mdelay01":
        doc.setdefault("sensing", {})["delay"] = 0.1
        declared["measurement_delay"] = 0.1
    elif condition == "wheelbase":
        vehicle = doc.get("vehicle", {})
        l1, l2 = float(vehicle.get("l1", 2.5)), float(vehicle.get("l2", 5.5))
        doc.setdefault("plant", {}).update({"l1": round(1.1 * l1, 12), "l2": round(1.1 * l2, 12)})
        declared["l1"] = [round(0.9 * l1, 12), round(1.1 * l1, 12)]
        declared["l2"] = [round(0.9 * l2, 12), round(1.1 * l2, 12)]
    elif condition == "obstacles":
        doc.setdefault("sensing", {})["obstacle_position_noise"] = 0.3
        declared["obstacle_position"] = round(3 * 0.3 * math.sqrt(2), 2)
    else:
        raise ValueError(f"condition {condition!r}: expected one of {', '.join(CONDITIONS)}")
    return doc


def set_key(doc: dict[str, Any], assignment: str) -> None:
    from mcbf import _core

    key, eq, value = assignment.partition("=")
    if not eq:
        raise ValueError(f"--set {assignment!r}: expected KEY=VALUE")
    parsed = _core.toml_loads(f"v = {value}", "--set")["v"]
    *path, last = key.strip().split(".")
    node = doc
    for part in path:
        node = node.setdefault(part, {})
    node[last] = parsed


def main(argv: list[str] | None = None) -> int:
    from mcbf import _core, campaign
    from mcbf import scenario as scenario_module

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenarios", default="turn90,cluttered")
    p.add_argument("--conditions", default=",".join(CONDITIONS))
    p.add_argument("--n", type=int, default=200)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scheme", default="msttr/multi-cbf")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", help="keep each campaign's JSON here")
    a = p.parse_args(argv)
    conditions = [c.strip() for c in a.conditions.split(",") if c.strip()]
    for c in conditions:
        if c not in CONDITIONS:
            print(
                f"uncertainty_campaigns: --conditions: {c!r}: expected one of {', '.join(CONDITIONS)}", file=sys.stderr
            )
            return 2
    out = Path(a.out) if a.out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    results: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in (s.strip() for s in a.scenarios.split(",") if s.strip()):
            base = scenario_module.read_document(name)
            for assignment in a.set:
                set_key(base, assignment)
            print(f"\n#### {name} ({a.n} variations of its [campaign] ranges, {a.scheme}, seed {a.seed})\n")
            print(
                "| condition | collisions (silent) | uncertainty exceeded (runs) | finished | "
                "unfinished: blocked / not | relaxed-step rate | min clearance p0 / p50 [m] |"
            )
            print("|---|---|---|---|---|---|---|")
            for condition in conditions:
                path = Path(tmp) / f"{name}_{condition}.toml"
                path.write_text(_core.toml_dumps(condition_document(base, condition)))
                doc = campaign.run_campaign(
                    str(path), n=a.n, seed=a.seed, schemes=[a.scheme], workers=a.workers, show_progress=False
                )
                s = doc["schemes"][a.scheme]
                results[f"{name}/{condition}"] = s
                c = s["min_clearance_m"]
                print(
                    f"| {condition} | {s['collisions']} ({s['silent_collision_runs']}) | "
                    f"{s['uncertainty_exceeded_runs']} | {s['finished_rate']:.3f} | "
                    f"{s['unfinished_blocked']} / {s['unfinished_not_blocked']} | {s['relaxed_rate']:.4f} | "
                    f"{c['p0']:.3f} / {c['p50']:.3f} |",
                    flush=True,
                )
                if out:
                    (out / f"{name}_{condition}.json").write_text(json.dumps(doc, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
