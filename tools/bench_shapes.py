#!/usr/bin/env python3
"""Shapes against strings of discs: the same scene given as boxes and walls, or as the discs a user
would otherwise have to lay out, run closed loop with the MSTTR multi-CBF controller.

    .venv/bin/python tools/bench_shapes.py [--repeats 3] [--bisections 6] [--quick]

Two scenes, each run both ways (the discs are the anchor; ratios are shapes / discs, same run):
  lane   a 100 m straight at 4 m/s between ten parked boxes (6 m x 2.5 m, five each side, their near
         sides 3.5 m from the path), or the same boxes as 30 discs (three per box, each box covered)
  wall   `semi_gate`'s wall across the road with its 5 m gate, as the shipped 22 discs of 1 m or as two
         segments 2 m thick over the same extent (the discs' union with the scallops filled)
For each: the obstacles, the obstacle barrier rows per step (points x obstacles), the filter's and the
whole step's time (p50 / p99 [µs], over `--repeats` runs), the outcome and when it finished. Then the
narrowest gate in the wall either way passes: the gate narrowed by bisection between the vehicle's
width and 5 m (`--bisections` steps), passed when the run finishes without a collision; reported over
the vehicle's width (the limit is 1).
"""

from __future__ import annotations

import argparse
import copy

import numpy as np

from mcbf import _core, metrics
from mcbf import scenario as sc
from mcbf.simulation import simulate

VEHICLE_WIDTH = 2.5  # the semi-trailer's, both bodies


def lane_documents() -> tuple[dict, dict]:
    base = sc.read_document("semi_gate")
    base["name"] = "lane"
    base["reference"]["segments"] = [{"line": 100.0}]
    base["simulation"] = {"duration": 45.0}
    boxes, discs = [], []
    for i in range(10):
        side = 1.0 if i % 2 == 0 else -1.0
        x, y = 20.0 + 6.5 * i, side * (3.5 + 1.25)
        boxes.append({"shape": "box", "x": x, "y": y, "length": 6.0, "width": 2.5})
        r = float(np.hypot(1.0, 1.25))  # three discs 2 m apart cover a 6 m x 2.5 m box
        discs += [{"x": x + dx, "y": y, "radius": r} for dx in (-2.0, 0.0, 2.0)]
    with_boxes, with_discs = copy.deepcopy(base), copy.deepcopy(base)
    with_boxes["obstacles"], with_discs["obstacles"] = boxes, discs
    return with_discs, with_boxes


def wall_documents(gate: float = 5.0) -> tuple[dict, dict]:
    """semi_gate's wall (y = 50 m, 38.5..81.5 m of disc centres, gate centred on x = 60 m) either way."""
    base = sc.read_document("semi_gate")
    half = gate / 2
    left_end, right_end = 60.0 - half - 1.0, 60.0 + half + 1.0  # the discs' centres next to the gate
    discs = []
    x = left_end
    while x >= 38.5 - 1e-9:
        discs.append({"x": x, "y": 50.0, "radius": 1.0})
        x -= 2.0
    x = right_end
    while x <= 81.5 + 1e-9:
        discs.append({"x": x, "y": 50.0, "radius": 1.0})
        x += 2.0
    segments = [
        {"shape": "segment", "x0": 38.5, "y0": 50.0, "x1": left_end, "y1": 50.0, "thickness": 2.0},
        {"shape": "segment", "x0": right_end, "y0": 50.0, "x1": 81.5, "y1": 50.0, "thickness": 2.0},
    ]
    with_discs, with_segments = copy.deepcopy(base), copy.deepcopy(base)
    with_discs["obstacles"], with_segments["obstacles"] = discs, segments
    return with_discs, with_segments


def parse(doc: dict):
    return _core.parse_scenario(sc.to_toml(doc), str(doc.get("name", "bench")))


def outcome(run) -> tuple[str, float]:
    """("collided" / "finished" / how the run ended, the time it finished or NaN)."""
    entry = metrics.summarize(run)
    finished = entry["progress"]["time_to_finish_s"]
    if entry["collided"]:
        return "collided", float("nan")
    return ("finished", finished) if finished is not None else (entry["progress"]["outcome"], float("nan"))


def measure(doc: dict, repeats: int) -> dict:
    step, filt = [], []
    run = None
    for _ in range(repeats):
        run = simulate(parse(doc))
        step.append(run.step_time_us)
        filt.append(run.filter_time_us)
    assert run is not None
    result, finished = outcome(run)
    names = [n for n in run.barrier_names if ":obstacle[" in n]
    step_all, filt_all = np.concatenate(step), np.concatenate(filt)
    return {
        "obstacles": len(doc["obstacles"]),
        "rows": len(names),
        "filter": (float(np.percentile(filt_all, 50)), float(np.percentile(filt_all, 99))),
        "step": (float(np.percentile(step_all, 50)), float(np.percentile(step_all, 99))),
        "outcome": result,
        "finished": finished,
        "min_clearance": float(np.min(run.clearance)),
    }


def passes(doc: dict) -> bool:
    return outcome(simulate(parse(doc)))[0] == "finished"


def narrowest_gate(which: int, bisections: int) -> float:
    lo, hi = VEHICLE_WIDTH, 5.0  # the vehicle cannot pass lo; 5 m it passes (checked)
    if not passes(wall_documents(hi)[which]):
        return float("nan")
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        if passes(wall_documents(mid)[which]):
            hi = mid
        else:
            lo = mid
    return hi


def table(title: str, rows: dict[str, dict]) -> None:
    anchor = rows["discs"]
    print(f"\n### {title}\n")
    print(
        "| as | obstacles | obstacle rows | filter p50 / p99 [µs] | step p50 / p99 [µs] | outcome "
        "| finished at [s] | min clearance [m] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, m in rows.items():
        ratio = "" if name == "discs" else f" ({m['filter'][0] / anchor['filter'][0]:.2f}x)"
        print(
            f"| {name} | {m['obstacles']} | {m['rows']} | {m['filter'][0]:.1f}{ratio} / {m['filter'][1]:.1f} "
            f"| {m['step'][0]:.1f} / {m['step'][1]:.1f} | {m['outcome']} | {m['finished']:.1f} "
            f"| {m['min_clearance']:.3f} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--bisections", type=int, default=6)
    parser.add_argument("--quick", action="store_true", help="one repeat, no gate search")
    args = parser.parse_args()
    repeats = 1 if args.quick else args.repeats
    lane_discs, lane_boxes = lane_documents()
    table("lane: ten parked boxes", {"discs": measure(lane_discs, repeats), "boxes": measure(lane_boxes, repeats)})
    wall_discs, wall_segments = wall_documents()
    wall = {"discs": measure(wall_discs, repeats), "segments": measure(wall_segments, repeats)}
    table("wall: semi_gate's wall and 5 m gate", wall)
    if not args.quick:
        print("\n### the narrowest gate passed (over the vehicle's width, 2.5 m)\n")
        print("| wall as | narrowest gate [m] | / width |")
        print("|---|---|---|")
        for which, name in ((0, "discs"), (1, "segments")):
            g = narrowest_gate(which, args.bisections)
            print(f"| {name} | {g:.3f} | {g / VEHICLE_WIDTH:.3f} |")


if __name__ == "__main__":
    main()
