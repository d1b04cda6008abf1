"""Safety campaigns: thousands of randomised variations of a scenario, run locally or on a Dask cluster.

  mcbf campaign SCENARIO --n N [--seed S] [--scheme ...] [--vary KEY=LOW:HIGH ...] [--workers W]
                [--cluster ADDRESS [--wait SECONDS]] [--json FILE] [--out DIR]

Each variation draws every varied key (the scenario's [campaign] table, with --vary ranges added or
replacing the file's) from its own random stream, seeded by (seed, index); every scheme runs on the
same variations. The result is a JSON document (per scheme: collision rate, relaxed-step rate, the
distributions of minimum clearance, minimum barrier and tracking error), histograms, and the worst
cases as scenario files that reproduce them exactly. The same seed gives the same document (apart from
its "timing" key) with any number of workers, locally or on a cluster (docs/campaigns.md: a dask
scheduler and workers on 127.0.0.1, what a lost worker does, the errors).

    >>> from mcbf import campaign
    >>> doc = campaign.run_campaign("turn90", n=1000, seed=1, out="out/turn90_campaign")
    >>> doc["schemes"]["ssttr/ecbf"]["collision_rate"]
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from mcbf import names
from mcbf.campaign.execution import DEFAULT_WAIT_S, CampaignSpec, Results, execute, scenario_document
from mcbf.campaign.report import (
    document,
    strip_timing,
    table,
    write_histograms,
    write_markdown,
    write_variations,
    write_worst_cases,
)
from mcbf.campaign.sampling import Range, check_ranges, file_ranges, merge_ranges, parse_vary

__all__ = ["run_campaign", "prepare", "parse_scheme", "register_cli", "DEFAULT_PAIRS", "strip_timing", "table"]

#: The comparison of `mcbf compare`: the paper's MSTTR multi-CBF and SSTTR ECBF, and the SSTTR with
#: a barrier per body.
DEFAULT_PAIRS = names.COMPARE_RUNS


def parse_scheme(text: str, scenario_model: str) -> tuple[str, str]:
    """ "msttr/multi-cbf" → ("msttr", "multi-cbf"); a bare scheme runs on the scenario's model, except
    "ecbf", which exists only for the SSTTR. Raises ValueError naming the argument."""
    model, slash, scheme = text.strip().partition("/")
    if not slash:
        model, scheme = ("ssttr" if text == "ecbf" else scenario_model), text.strip()
    if model not in names.MODELS:
        raise ValueError(f"--scheme {text!r}: model {model!r}: expected one of {', '.join(names.MODELS)}")
    if scheme not in names.SCHEMES:
        raise ValueError(f"--scheme {text!r}: scheme {scheme!r}: expected one of {', '.join(names.SCHEMES)}")
    if scheme == "ecbf" and model != "ssttr":
        raise ValueError(f"--scheme {text!r}: the ECBF baseline exists only for the SSTTR (ssttr/ecbf)")
    return model, scheme


def prepare(
    scenario: str,
    seed: int = 0,
    schemes: Iterable[str | tuple[str, str]] | None = None,
    vary: Iterable[str | Range] = (),
    use_file_ranges: bool = True,
) -> CampaignSpec:
    """Reads the scenario, merges and checks the ranges, resolves the schemes: the campaign's spec.
    Raises ValueError (a ScenarioError for the scenario itself) naming what is wrong."""
    from mcbf import scenario as scenario_module

    if not isinstance(seed, int) or seed < 0:
        raise ValueError(f"--seed {seed!r}: expected an integer >= 0")
    source, doc, defaults = scenario_document(scenario)
    sc = scenario_module.load(source)
    cli = [v if isinstance(v, Range) else parse_vary(v) for v in vary]
    ranges = merge_ranges(file_ranges(sc), cli, use_file_ranges)
    check_ranges(doc, defaults, ranges, Path(source).name)
    model = scenario_module.model_name(sc)
    pairs: list[tuple[str, str]] = []
    for s in schemes or DEFAULT_PAIRS:
        pair = tuple(s) if not isinstance(s, str) else parse_scheme(s, model)
        if pair not in pairs:
            pairs.append(pair)  # type: ignore[arg-type]
    return CampaignSpec(
        scenario=sc.name,
        source=source,
        document=doc,
        defaults=defaults,
        ranges=tuple(ranges),
        seed=seed,
        pairs=tuple(pairs),
    )


def run_campaign(
    scenario: str,
    n: int,
    seed: int = 0,
    schemes: Sequence[str | tuple[str, str]] | None = None,
    vary: Iterable[str | Range] = (),
    use_file_ranges: bool = True,
    workers: int | None = None,
    cluster: str | None = None,
    batch: int | None = None,
    out: str | Path | None = None,
    json_path: str | Path | None = None,
    worst: int = 5,
    histograms: bool = True,
    show_progress: bool = True,
    wait: float = DEFAULT_WAIT_S,
) -> dict[str, Any]:
    """Runs a campaign and returns its document; with `out`, writes the histograms, the `worst` lowest-
    clearance cases per scheme (out/worst/*.toml), every variation's numbers (out/variations.npz),
    campaign.md and the JSON (json_path, default out/campaign.json).
    workers: local processes (default every core; 1 = this process), or with `cluster` (a dask
    scheduler's address, docs/campaigns.md) the workers to wait for, `wait` seconds at most, as for the
    scheduler to answer (RuntimeError past it).
    show_progress: a bar on a terminal, a line per 5 % on a stderr that is not one."""
    spec = prepare(scenario, seed, schemes, vary, use_file_ranges)
    results: Results = execute(
        spec, n, workers=workers, cluster=cluster, batch=batch, show_progress=show_progress, wait=wait
    )
    started = time.perf_counter()
    worst_cases: dict[str, Any] = {}
    figures: list[str] = []
    variations = None
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        worst_cases = write_worst_cases(spec, results, out, worst)
        variations = write_variations(spec, results, out)
        if histograms:
            figures = write_histograms(spec, results, out)
    doc = document(spec, results, n, worst_cases, figures, variations)
    doc["timing"]["report_s"] = time.perf_counter() - started
    if json_path is None and out is not None:
        json_path = out / "campaign.json"
    if json_path is not None:
        Path(json_path).parent.mkdir(parents=True, exist_ok=True)
        Path(json_path).write_text(json.dumps(doc, indent=1, allow_nan=False), encoding="utf-8")
    if out is not None:
        write_markdown(doc, out)
    return doc


# ---- command line ----


def cmd_campaign(args: argparse.Namespace) -> int:
    from mcbf.cli import CliError

    out = Path(args.out or f"out/{Path(args.scenario).stem}_campaign")
    try:
        doc = run_campaign(
            args.scenario,
            n=args.n,
            seed=args.seed,
            schemes=args.scheme,
            vary=args.vary or (),
            use_file_ranges=not args.only_vary,
            workers=args.workers,
            cluster=args.cluster,
            batch=args.batch,
            out=out,
            json_path=args.json,
            worst=args.worst,
            show_progress=not args.quiet,
            wait=args.wait,
        )
    except FileNotFoundError as e:
        raise CliError(str(e)) from None
    except RuntimeError as e:  # cluster unreachable, dask missing, mismatched workers
        raise CliError(str(e)) from None
    t = doc["timing"]
    print(table(doc))
    print(
        f"\n{doc['n']} variations x {len(doc['schemes'])} schemes = {t['simulations']} simulations in "
        f"{t['wall_s']:.1f} s on {t['executor']}: {t['simulations_per_s']:.1f} simulations/s, "
        f"{t['variations_per_s']:.2f} variations/s"
    )
    if doc["errors"]:
        print(f'{len(doc["errors"])} variation(s) failed; see "errors" in the JSON')
    print(
        f"wrote {args.json or out / 'campaign.json'}, campaign.md, {len(doc['outputs']['histograms'])} "
        f"histograms and {len(doc['outputs']['worst_cases'])} worst cases in {out}"
    )
    return 0


def _positive(text: str) -> int:
    import argparse

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {v}")
    return v


def _seed(text: str) -> int:
    import argparse

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {v}")
    return v


def _seconds(text: str) -> float:
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0, got {text}")
    return v


def register_cli(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Adds `mcbf campaign` (called by mcbf.cli)."""
    p = subparsers.add_parser(
        "campaign",
        help="randomised safety campaign: N variations of a scenario, every scheme, statistics",
        description="Draw N variations of SCENARIO (the ranges of its [campaign] table and of --vary), run each "
        "with every scheme in parallel (local processes, or a dask.distributed cluster), and write per-scheme "
        "statistics (JSON), histograms and the worst cases as scenario files into DIR. The same --seed gives "
        "the same numbers with any number of workers.",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a shipped name (turn90) or a path to a TOML file")
    p.add_argument("--n", type=_positive, required=True, metavar="N", help="number of variations")
    p.add_argument("--seed", type=_seed, default=0, metavar="S", help="seed of the variations (default 0)")
    p.add_argument(
        "--scheme",
        action="extend",
        nargs="+",
        metavar="MODEL/SCHEME",
        help="schemes to compare, as model/scheme (msttr/multi-cbf, ssttr/ecbf, ssttr/none...) or a "
        "scheme name on the scenario's model (default: msttr/multi-cbf ssttr/ecbf ssttr/multi-cbf)",
    )
    p.add_argument(
        "--vary",
        action="append",
        metavar="KEY=LOW:HIGH",
        help="vary a numeric key uniformly in [LOW, HIGH], e.g. obstacles[0].x=33:35, "
        "obstacles.radius=0.8:1.2, safety.gains.msttr.trailer[0]=2:6 (repeatable; adds to or "
        "replaces the scenario's [campaign] ranges)",
    )
    p.add_argument("--only-vary", action="store_true", help="ignore the scenario's [campaign] table")
    p.add_argument(
        "--workers",
        type=_positive,
        metavar="W",
        help="local worker processes (default: every core; 1 = run in this process); with --cluster, the "
        "workers to wait for before starting (default 1)",
    )
    p.add_argument(
        "--cluster",
        metavar="ADDRESS",
        help="address of a running dask.distributed scheduler (e.g. tcp://127.0.0.1:8786, started with "
        "`dask scheduler --host 127.0.0.1 --port 8786 --no-dashboard`); its workers need the same mcbf "
        "installed (docs/campaigns.md)",
    )
    p.add_argument(
        "--wait",
        type=_seconds,
        default=DEFAULT_WAIT_S,
        metavar="SECONDS",
        help=f"with --cluster: how long to wait for the scheduler to answer and for its workers to join, "
        f"at the start and should every worker leave mid-run (default {DEFAULT_WAIT_S:g})",
    )
    p.add_argument(
        "--batch",
        type=_positive,
        metavar="B",
        help="variations per task (default: up to 20; results do not depend on it)",
    )
    p.add_argument("--worst", type=int, default=5, metavar="K", help="worst cases written per scheme (default 5)")
    p.add_argument("--json", metavar="FILE", help="the JSON document (default: DIR/campaign.json)")
    p.add_argument("--out", metavar="DIR", help="output directory (default: out/<scenario>_campaign)")
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress (a bar on a terminal; otherwise a line on stderr per 5 %% of the variations)",
    )
    p.set_defaults(func=cmd_campaign)
