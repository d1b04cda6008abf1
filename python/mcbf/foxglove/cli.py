"""Foxglove commands of the `mcbf` CLI (registered by mcbf.cli through register_cli):

mcbf export SOURCE --mcap FILE [--scenario S] [--run SLUG] [--layout FILE]
      a run directory, a run_*.npz or an LCM log -> an MCAP file of its topics (docs/foxglove.md)
mcbf foxglove [--lcm-url URL] [--scenario S] [--port P] [--duration S]
      the live LCM -> Foxglove WebSocket bridge, on this machine only (subprotocols foxglove.sdk.v1 and
      foxglove.websocket.v1)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def _cli_error(msg: str):
    from mcbf.cli import CliError

    return CliError(msg)


def _runs_of(source: Path, scenario: str | None, run_slug: str | None):
    """The Runs of SOURCE: a directory of `mcbf run`/`compare`/`log`, one run_*.npz, or an LCM log."""
    from mcbf.run import Run, load_runs

    if source.is_dir():
        try:
            runs = load_runs(source)
        except FileNotFoundError as e:
            raise _cli_error(str(e)) from None
    elif source.suffix == ".npz" and source.is_file():
        runs = [Run.load(source)]
    elif source.is_file():
        from mcbf.lcm.cli import _scenario_for_log
        from mcbf.lcm.log import read_log, run_from_lcm_log

        runs = [run_from_lcm_log(read_log(source), _scenario_for_log(source, scenario))]
    else:
        raise _cli_error(f"{source}: no such run directory, run_*.npz or LCM log")
    if run_slug is not None:
        chosen = [r for r in runs if r.slug == run_slug]
        if not chosen:
            raise _cli_error(f"{source}: no run {run_slug!r} (runs: {', '.join(r.slug for r in runs)})")
        runs = chosen
    return runs


def export_runs(runs, mcap: Path, scenario=None) -> list[tuple[Path, dict[str, Any]]]:
    """Each run to an MCAP file: `mcap` itself for one run, <stem>_<slug>.mcap beside it for several."""
    from mcbf import scenario as scenario_module
    from mcbf.foxglove.mcap_export import write_mcap

    sc = scenario_module.load(scenario) if isinstance(scenario, str) else scenario
    out = []
    for run in runs:
        path = mcap if len(runs) == 1 else mcap.with_name(f"{mcap.stem}_{run.slug}.mcap")
        out.append((path, write_mcap(run, path, scenario=sc)))
    return out


def cmd_export(args) -> int:
    from mcbf.foxglove import layout

    mcap = Path(args.mcap)
    if mcap.suffix != ".mcap":
        raise _cli_error(f"--mcap {mcap}: an MCAP file name ends in .mcap")
    source = Path(args.source)
    runs = _runs_of(source, args.scenario, args.run)
    scenario = args.scenario if args.scenario and not (source.is_file() and source.suffix != ".npz") else None
    for path, counts in export_runs(runs, mcap, scenario):
        print(
            f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB): "
            + ", ".join(f"{topic} {n}" for topic, n in counts.items())
        )
    if args.layout:
        print(f"wrote {layout.write(args.layout, runs[0].model)} (Foxglove: Layouts -> Import from file)")
    return 0


def cmd_foxglove(args) -> int:
    import importlib.util

    if importlib.util.find_spec("websockets") is None:  # the bridge's port is a websockets server
        raise _cli_error("the live bridge needs the websockets package (pip install websockets)")
    from mcbf import scenario as scenario_module
    from mcbf.foxglove.bridge import check_loopback, serve

    check_loopback(args.host)  # a ValueError names the host
    try:
        sc = scenario_module.load(args.scenario)
    except FileNotFoundError as e:
        raise _cli_error(str(e)) from None
    counts = serve(
        sc,
        url=args.lcm_url,
        host=args.host,
        port=args.port,
        duration=args.duration,
        scheme=args.scheme,
        announce=lambda line: print(line, flush=True),
    )
    print("mcbf foxglove: logged " + ", ".join(f"{topic} {n}" for topic, n in counts.items()), flush=True)
    return 0


def register_cli(sub) -> None:
    from mcbf import names

    p = sub.add_parser(
        "export",
        help="a run or an LCM log as an MCAP file for Foxglove",
        description="Write SOURCE (an output directory of `mcbf run`/`compare`/`log`, a run_*.npz, or "
        "an LCM log of lcm-logger) as an MCAP file: the scene (footprints, obstacles with their safety "
        "circles, the reference path, barrier points) and the time series (barriers, inputs, statuses, "
        "step times) on the topics of docs/foxglove.md. Several runs give <stem>_<slug>.mcap each.",
    )
    p.add_argument("source", metavar="SOURCE")
    p.add_argument("--mcap", metavar="FILE", required=True, help="the MCAP file to write (*.mcap)")
    p.add_argument(
        "--scenario",
        metavar="S",
        help="the scenario the run used (default: the run's own; for an LCM log, scenario.toml beside it)",
    )
    p.add_argument("--run", metavar="SLUG", help="only this run of the directory (e.g. msttr_multicbf)")
    p.add_argument("--layout", metavar="FILE", help="also write the Foxglove layout for the run's model")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser(
        "foxglove",
        help="live bridge: the mcbf LCM channels to a local Foxglove WebSocket server",
        description="Serve the mcbf LCM channels (state, obstacles, command, diagnostics) to Foxglove on "
        "ws://HOST:PORT, on the topics of an MCAP export, so that the layout of `mcbf export` shows the "
        "live vehicle. Both names of Foxglove's WebSocket protocol are offered (foxglove.sdk.v1, "
        "foxglove.websocket.v1), so older viewers connect too. Loopback addresses only.",
    )
    p.add_argument(
        "--scenario",
        metavar="S",
        required=True,
        help="the scenario the controller runs (barrier points, reference, bounds)",
    )
    p.add_argument("--scheme", choices=tuple(names.SCHEMES), help="the controller's scheme (default: the scenario's)")
    p.add_argument("--lcm-url", metavar="URL", help="LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)")
    p.add_argument("--host", default="127.0.0.1", help="loopback address to listen on (default: 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="port (default: 8765; 0: any free port)")
    p.add_argument("--duration", metavar="S", type=float, help="stop after S seconds (default: until Ctrl-C)")
    p.set_defaults(func=cmd_foxglove)
