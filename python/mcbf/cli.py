"""The `mcbf` command line: run the paper's experiments, compare schemes, redraw figures.

mcbf run SCENARIO [--scheme S] [--model M] [--out DIR]
mcbf compare SCENARIO [--out DIR]
mcbf plot DIR
mcbf main [--out DIR]            the README's main job: compare turn90, run cluttered
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from mcbf import names

SCHEMES = tuple(names.SCHEMES)
MODELS = tuple(names.MODELS)
#: `mcbf compare`: the paper's comparison (Fig. 2-5) plus the SSTTR protected at both bodies.
COMPARE_RUNS = names.COMPARE_RUNS


class CliError(Exception):
    """A user error: printed without a traceback, exit status 2."""


def _simulate_all(
    scenario_name: str, pairs, out: Path, animate: bool = True, quiet: bool = False, mcap: bool = False
) -> dict[str, Any]:
    from mcbf import metrics, report
    from mcbf.progress import progress
    from mcbf.simulation import simulate
    from mcbf.viz import animation, plots

    out.mkdir(parents=True, exist_ok=True)
    runs = []
    started = time.perf_counter()
    # The animations take longest: each renders in a worker process from the moment its run exists,
    # while the next runs are simulated and the figures drawn here.
    animator = animation.Animator(out) if animate else None
    for model, scheme in progress(
        list(pairs), desc=f"simulating {scenario_name}", disable=quiet, label=lambda p: f"{p[0]} {p[1]}"
    ):
        run = simulate(scenario_name, scheme=scheme, model=model)
        run.save(out)
        runs.append(run)
        if animator:
            animator.submit(run)
    sim_seconds = time.perf_counter() - started
    doc = metrics.summary(runs[0].scenario, runs)
    doc["simulation_wall_s"] = sim_seconds
    (out / "summary.json").write_text(json.dumps(doc, indent=1))
    figures = plots.all_figures(runs, out)
    if mcap:
        from mcbf.foxglove.mcap_export import write_mcap

        for run in runs:
            write_mcap(run, out / f"run_{run.slug}.mcap")
    animations = animator.wait() if animator else []
    report.write_report(out, doc, figures, animations, runs=runs)
    return doc


def _resolve_scenario(name: str) -> str:
    from mcbf import scenario

    try:
        scenario.load(name)
    except FileNotFoundError as e:
        raise CliError(str(e)) from None
    return name


def cmd_run(args) -> int:
    name = _resolve_scenario(args.scenario)
    out = Path(args.out or f"out/{Path(name).stem}")
    from mcbf import metrics, scenario

    sc = scenario.load(name)
    model = args.model or scenario.model_name(sc)
    scheme = args.scheme or scenario.scheme_name(sc)
    doc = _simulate_all(name, [(model, scheme)], out, animate=not args.no_animation, quiet=args.quiet, mcap=args.mcap)
    print(metrics.table(doc))
    print(f"\nwrote {out}/summary.json, figures and report.md")
    return 0


def cmd_compare(args) -> int:
    name = _resolve_scenario(args.scenario)
    out = Path(args.out or f"out/{Path(name).stem}_compare")
    from mcbf import metrics

    doc = _simulate_all(name, COMPARE_RUNS, out, animate=not args.no_animation, quiet=args.quiet, mcap=args.mcap)
    print(metrics.table(doc))
    print(f"\nwrote {out}/summary.json, figures and report.md")
    return 0


def cmd_plot(args) -> int:
    from mcbf import metrics, report
    from mcbf.run import load_runs
    from mcbf.viz import plots

    directory = Path(args.dir)
    try:
        runs = load_runs(directory)
    except FileNotFoundError as e:
        raise CliError(str(e)) from None
    doc = metrics.summary(runs[0].scenario, runs)
    figures = plots.all_figures(runs, directory)
    animations = sorted(directory.glob("anim_*.gif")) + sorted(directory.glob("anim_*.mp4"))
    report.write_report(directory, doc, figures, animations, runs=runs)
    print(f"redrew {len(figures)} figures in {directory}")
    return 0


#: The main job's single runs after `compare turn90`: (scenario, what it shows), MSTTR multi-CBF each.
MAIN_RUNS = (
    ("cluttered", "Fig. 6-7: MSTTR multi-CBF among eight obstacles"),
    ("yard", "a logistics yard of boxes, walls and a pedestrian: obstacles of every shape"),
)


def cmd_main(args) -> int:
    from mcbf import metrics

    out = Path(args.out)
    started = time.perf_counter()
    print("== mcbf compare turn90 (Fig. 2-5: MSTTR multi-CBF vs SSTTR ECBF vs SSTTR multi-CBF)")
    turn = _simulate_all(
        "turn90", COMPARE_RUNS, out / "turn90", animate=not args.no_animation, quiet=args.quiet, mcap=args.mcap
    )
    print(metrics.table(turn))
    for name, title in MAIN_RUNS:
        print(f"\n== mcbf run {name} ({title})")
        runs = _simulate_all(
            name,
            [("msttr", "multi-cbf")],
            out / name,
            animate=not args.no_animation,
            quiet=args.quiet,
            mcap=args.mcap,
        )
        print(metrics.table(runs))
    print(
        f"\nwrote {out}/turn90, {out}/cluttered and {out}/yard (summary.json, figures, animations, report.md) "
        f"in {time.perf_counter() - started:.1f} s"
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mcbf",
        description="mcbf: multiple control barrier functions for "
        "tractor-trailers. Run `mcbf COMMAND --help` for each command.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(p):
        p.add_argument("--no-animation", action="store_true", help="skip the GIF/MP4 animations")
        p.add_argument("--quiet", action="store_true", help="no progress bars")
        p.add_argument(
            "--mcap", action="store_true", help="also write each run as run_<slug>.mcap for Foxglove (docs/foxglove.md)"
        )

    p = sub.add_parser(
        "run",
        help="simulate one scenario with one scheme and model",
        description="Simulate SCENARIO (a shipped name such as turn90, or a path to a TOML file) "
        "and write summary.json, figures, an animation and report.md into DIR.",
    )
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--scheme", choices=SCHEMES, help="safety scheme (default: the scenario's)")
    p.add_argument("--model", choices=MODELS, help="vehicle model (default: the scenario's)")
    p.add_argument("--out", metavar="DIR", help="output directory (default: out/<scenario>)")
    common(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "compare",
        help="MSTTR multi-cbf, SSTTR ecbf and SSTTR multi-cbf side by side",
        description="Simulate SCENARIO three times — MSTTR with multiple CBFs, SSTTR with the "
        "tractor-only ECBF (the paper's baseline) and SSTTR with multiple CBFs — into DIR.",
    )
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--out", metavar="DIR", help="output directory (default: out/<scenario>_compare)")
    common(p)
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser(
        "plot",
        help="redraw the figures and report of a finished run directory",
        description="Redraw the figures, summary and report.md of DIR from its run_*.npz files.",
    )
    p.add_argument("dir", metavar="DIR")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser(
        "main",
        help="the README's main job: compare turn90 and run cluttered",
        description="Run `mcbf compare turn90` and `mcbf run cluttered` into DIR/turn90 and "
        "DIR/cluttered and print their summary tables.",
    )
    p.add_argument("--out", metavar="DIR", default="out", help="output directory (default: out)")
    common(p)
    p.set_defaults(func=cmd_main)

    for register in _extra_commands():
        register(sub)
    return parser


#: Commands defined in their own modules, and the names they register (for the message when the
#: module cannot be imported: its commands must say why, not vanish from `mcbf --help`).
COMMAND_MODULES = {
    "mcbf.bench": ("bench",),
    "mcbf.bench.soak": ("soak",),
    "mcbf.lcm.cli": ("log", "monitor", "lcm-demo"),
    "mcbf.campaign": ("campaign",),
    "mcbf.foxglove.cli": ("export", "foxglove"),
    "mcbf.gate": ("gate-sweep",),
}


def _extra_commands():
    """The register_cli of each module of COMMAND_MODULES; one that fails to import registers its
    commands as unavailable, each failing with the import error."""
    import importlib

    found = []
    for module, commands in COMMAND_MODULES.items():
        try:
            found.append(importlib.import_module(module).register_cli)
        except ImportError as e:
            found.append(_unavailable(module, commands, e))
    return found


def _unavailable(module: str, commands: tuple[str, ...], error: ImportError):
    reason = f"unavailable: {module} cannot be imported ({type(error).__name__}: {error})"

    def fail(args):
        raise CliError(reason)

    def register(sub):
        for name in commands:
            p = sub.add_parser(name, help=reason, description=reason, add_help=False)
            p.add_argument("rest", nargs=argparse.REMAINDER)
            p.set_defaults(func=fail)

    return register


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CliError as e:
        print(f"mcbf {args.command}: {e}", file=sys.stderr)
        return 2
    except ValueError as e:  # scenario errors and refused inputs: the message names the problem
        print(f"mcbf {args.command}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
