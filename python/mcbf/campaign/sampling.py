"""What a campaign varies and how each variation is drawn: ranges, per-variation random streams.

A range is a numeric key of the scenario format (a dotted override key such as "obstacles[0].x",
"obstacles.radius" for every obstacle, "safety.gains.msttr.tractor[0]") with [low, high]; each
variation draws every key uniformly and independently from its own generator. Variation i's
generator is seeded by SeedSequence(seed).spawn(...)[i], built directly as
SeedSequence(seed, spawn_key=(i,)) (the same object, without spawning the i children before it),
so a variation's values depend on (seed, i) and on nothing else: not on the number of workers, the
batching, or the order in which results come back.

Ranges are checked before anything runs, by the same C++ parser that reads scenario files: the key
must be a numeric key of the format ([campaign] rules, docs/scenario-format.md), low <= high, both
finite, and the scenario must load with every key at its low end and at its high end (so a radius
range reaching below zero, or an index past the last obstacle, is refused up front, naming the key).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mcbf import _core
from mcbf import scenario as scenario_module
from mcbf._core import ScenarioError

__all__ = [
    "Range",
    "parse_vary",
    "file_ranges",
    "merge_ranges",
    "check_ranges",
    "variation_rng",
    "world_seed",
    "draw",
    "overrides_of",
]


@dataclass(frozen=True)
class Range:
    """One varied key: drawn uniformly from [low, high]. `origin` is "file" ([campaign] table) or
    "--vary"."""

    key: str
    low: float
    high: float
    origin: str = "--vary"

    def as_dict(self) -> dict[str, Any]:
        return {"key": self.key, "low": self.low, "high": self.high, "from": self.origin}


def parse_vary(text: str) -> Range:
    """A --vary argument "KEY=LOW:HIGH" (e.g. "obstacles[0].x=33:35", "reference.speed=3:5") as a Range.
    Only the syntax and the numbers are checked here; check_ranges checks the key against a scenario.
    Raises ValueError naming the argument."""
    key, eq, span = text.partition("=")
    key = key.strip()
    if not eq or not key:
        raise ValueError(f"--vary {text!r}: expected KEY=LOW:HIGH, e.g. obstacles[0].x=33.3:35.3")
    low_text, colon, high_text = span.partition(":")
    if not colon:
        raise ValueError(f"--vary {text!r}: {key}: expected LOW:HIGH after '=', e.g. {key}=0.8:1.2")
    try:
        low, high = float(low_text), float(high_text)
    except ValueError:
        raise ValueError(
            f"--vary {text!r}: {key}: LOW and HIGH must be numbers, got {low_text!r} and {high_text!r}"
        ) from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"--vary {text!r}: {key}: LOW and HIGH must be finite")
    if not low <= high:
        raise ValueError(f"--vary {text!r}: {key}: LOW = {low:g} > HIGH = {high:g}; expected LOW <= HIGH")
    return Range(key, low, high, "--vary")


def file_ranges(sc: _core.Scenario) -> list[Range]:
    """The [campaign] table of a loaded scenario (already validated by the parser), in file order."""
    return [Range(c.key, float(c.low), float(c.high), "file") for c in sc.campaign]


def merge_ranges(from_file: Sequence[Range], from_cli: Sequence[Range], use_file: bool = True) -> list[Range]:
    """The file's ranges, each replaced by a --vary range of the same key, then the other --vary ranges
    in the order given (a later --vary of a key replaces an earlier one)."""
    out: dict[str, Range] = {}
    if use_file:
        for r in from_file:
            out[r.key] = r
    for r in from_cli:
        out[r.key] = r
    return list(out.values())


def check_ranges(
    base_doc: Mapping[str, Any], defaults: Mapping[str, Any] | None, ranges: Sequence[Range], source: str
) -> None:
    """Refuses, with a ValueError naming the key, a range the scenario cannot take: not a numeric key of
    the format, low > high, non-finite, or a value at either end that the parser refuses (the scenario
    is loaded with all keys at their lows, and at their highs, then with each key alone at each end to
    name the one that fails)."""
    if not ranges:
        raise ValueError(
            f"{source}: nothing to vary: the scenario has no [campaign] table and no --vary was "
            "given (e.g. --vary obstacles.radius=0.8:1.2)"
        )
    # The key itself, by the parser's [campaign] rules (one list of numeric keys, in C++).
    for r in ranges:
        doc = dict(base_doc)
        doc["campaign"] = {r.key: [r.low, r.high]}
        try:
            _core.parse_scenario(_core.toml_dumps(doc), f"{source} ({r.origin} {r.key})")
        except ScenarioError as e:
            raise ValueError(f"{r.origin} {r.key}={r.low:g}:{r.high:g}: {e}") from None

    def loads(values: Mapping[str, float]) -> str | None:
        try:
            doc = scenario_module.apply_overrides(base_doc, values, f"{source} (campaign)", defaults)
            _core.parse_scenario(_core.toml_dumps(doc), f"{source} (campaign)")
        except ScenarioError as e:
            return str(e)
        return None

    for end in ("low", "high"):
        values = {r.key: getattr(r, end) for r in ranges}
        if loads(values) is None:
            continue
        for r in ranges:  # name the culprit
            problem = loads({r.key: getattr(r, end)})
            if problem is not None:
                hint = f" (vary one element at a time: {r.key}[i])" if "expected a list" in problem else ""
                raise ValueError(
                    f"{r.origin} {r.key}={r.low:g}:{r.high:g}: the scenario does not accept "
                    f"{r.key} = {getattr(r, end)!r}: {problem}{hint}"
                )
        raise ValueError(f"the ranges together are refused with every key at its {end} end: {loads(values)}")


def variation_rng(seed: int, index: int) -> np.random.Generator:
    """Variation `index`'s own generator: SeedSequence(seed).spawn(index + 1)[index], built directly."""
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(index,)))


def draw(seed: int, index: int, ranges: Sequence[Range]) -> list[float]:
    """Variation `index`'s values, one per range in order; a range with low == high gives low exactly."""
    u = variation_rng(seed, index).random(len(ranges))
    return [r.low if r.low == r.high else float(r.low + (r.high - r.low) * ui) for r, ui in zip(ranges, u)]


def world_seed(seed: int, index: int) -> int:
    """The simulated world's seed of variation `index` (simulation.seed: its [sensing] noise), drawn
    from its own stream, apart from the one the ranges are drawn from."""
    state = np.random.SeedSequence(entropy=seed, spawn_key=(index, 1)).generate_state(1, np.uint64)[0]
    return int(state >> np.uint64(2))  # a TOML integer is signed 64-bit


def overrides_of(seed: int, index: int, ranges: Sequence[Range]) -> dict[str, float]:
    """Variation `index` as scenario overrides {key: value} (mcbf.scenario.load / apply_overrides),
    its world's seed included."""
    out: dict[str, float] = {r.key: v for r, v in zip(ranges, draw(seed, index, ranges))}
    out["simulation.seed"] = world_seed(seed, index)
    return out
