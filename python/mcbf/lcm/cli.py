"""LCM commands of the `mcbf` CLI (registered by mcbf.cli through register_cli):

mcbf log FILE [--scenario S] [--out DIR]      a log of lcm-logger -> summary.json, figures, report.md
mcbf monitor [--lcm-url URL] [--duration S]  live rates, last status, minimum barrier, latency, alarms
mcbf monitor --replay LOG                    the same, over a recorded log on its own clock
mcbf lcm-demo SCENARIO --out DIR             mcbf-plant + mcbf-controller + lcm-logger in lock-step,
                                             then the log's report
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from mcbf import names


def _cli_error(msg: str):
    from mcbf.cli import CliError

    return CliError(msg)


def _scenario_for_log(log: Path, given: str | None) -> str:
    """The scenario of a log: --scenario, else scenario.toml beside the log (lcm-demo writes it)."""
    if given:
        return given
    beside = log.parent / "scenario.toml"
    if beside.is_file():
        return str(beside)
    raise _cli_error(
        f"{log}: which scenario did the controller run? Pass --scenario (a shipped name or a file); no {beside} found"
    )


def cmd_log(args) -> int:
    from mcbf import metrics
    from mcbf.lcm.log import gap_line, read_log, restart_line, run_from_lcm_log, write_log_report

    path = Path(args.file)
    if not path.is_file():
        raise _cli_error(f"{path}: no such log file")
    scenario = _scenario_for_log(path, args.scenario)
    out = Path(args.out or path.parent / f"{path.stem}_report")
    run = run_from_lcm_log(read_log(path, say_skipped=False), scenario, scheme=args.scheme)
    doc = write_log_report(run, out, animate=args.animation)
    if args.mcap:
        from mcbf import scenario as scenario_module
        from mcbf.foxglove.mcap_export import write_mcap

        write_mcap(run, out / f"run_{run.slug}.mcap", scenario=scenario_module.load(scenario))
    print(metrics.table(doc))
    lat = run.meta["latency_us"]
    if lat["count"]:
        print(f"\nlatency state -> command (at the logger): p50 {lat['p50']:.0f} µs, p99 {lat['p99']:.0f} µs")
    for note in run.meta["notes"]:
        print(f"note: {note}")
    for i, gap in enumerate(run.meta["command_gaps"], start=1):
        print(f"command gap {i}: {gap_line(gap)}")
    for restart in run.meta["controller_restarts"]:
        print(f"the controller restarted at {restart_line(restart)}")
    print(f"\nwrote {out}/summary.json, figures and report.md")
    return 0


def cmd_monitor(args) -> int:
    from mcbf.lcm.monitor import monitor, replay

    if args.obstacle_timeout < 0:
        raise _cli_error(f"--obstacle-timeout {args.obstacle_timeout:g}: expected >= 0 s (0: not judged)")
    if args.replay is not None:
        given = [flag for flag, value in (("--lcm-url", args.lcm_url), ("--duration", args.duration)) if value]
        if given:
            verb = "does" if len(given) == 1 else "do"
            raise _cli_error(f"--replay reads a log: {' and '.join(given)} {verb} not apply to it")
        try:
            snapshot = replay(args.replay, obstacle_timeout_s=args.obstacle_timeout)
        except FileNotFoundError as e:
            raise _cli_error(str(e)) from None
    else:
        snapshot = monitor(args.lcm_url, args.duration, args.interval, obstacle_timeout_s=args.obstacle_timeout)
    if args.fail_on_alarm and snapshot["fired"]:
        print(
            "mcbf monitor: alarms fired: " + "; ".join(f"{k} ({n}×)" for k, n in snapshot["fired"].items()),
            file=sys.stderr,
        )
        return 1
    return 0


def cmd_lcm_demo(args) -> int:
    from mcbf import metrics, scenario
    from mcbf.lcm.demo import run_lockstep
    from mcbf.lcm.log import read_log, run_from_lcm_log, write_log_report

    try:
        src = scenario.path_of(args.scenario)
        sc = scenario.load(str(src))
    except FileNotFoundError as e:
        raise _cli_error(str(e)) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scenario_copy = out / "scenario.toml"
    if Path(src).resolve() != scenario_copy.resolve():
        shutil.copyfile(src, scenario_copy)  # `mcbf log DIR/lcm.log` finds it there
    try:
        result = run_lockstep(
            scenario_copy,
            out,
            lcm_url=args.lcm_url,
            model=args.model,
            scheme=args.scheme,
            bin_dir=args.bin_dir,
            timeout_s=args.timeout,
        )
    except (FileNotFoundError, RuntimeError) as e:
        raise _cli_error(str(e)) from None
    if args.model:
        sc = scenario.load(str(scenario_copy), {"model": args.model})
    run = run_from_lcm_log(read_log(result.log, say_skipped=False), sc, scheme=args.scheme)
    doc = write_log_report(run, out, animate=args.animation)
    doc["lcm_demo_wall_s"] = result.wall_s
    print(metrics.table(doc))
    print(
        f"\nlock-step run over LCM in {result.wall_s:.1f} s; log {result.log}; wrote {out}/summary.json, "
        "figures and report.md"
    )
    return 0


def register_cli(sub) -> None:
    p = sub.add_parser(
        "log",
        help="the report of an LCM log recorded by lcm-logger",
        description="Rebuild a run from an LCM log of mcbf-plant/mcbf-controller (or a vehicle "
        "publishing the same channels) and write summary.json, figures and report.md, as `mcbf run`.",
    )
    p.add_argument("file", metavar="FILE")
    p.add_argument(
        "--scenario", metavar="S", help="the scenario the controller ran (default: scenario.toml beside the log)"
    )
    p.add_argument("--scheme", help="label of the scheme (default: the one in the diagnostics)")
    p.add_argument("--out", metavar="DIR", help="output directory (default: <log>_report beside the log)")
    p.add_argument("--animation", action="store_true", help="also write the animation")
    p.add_argument("--mcap", action="store_true", help="also write the run as run_<slug>.mcap for Foxglove")
    p.set_defaults(func=cmd_log)

    p = sub.add_parser(
        "monitor",
        help="live view of the mcbf LCM channels (or of a recorded log: --replay)",
        description="Rates per channel, last status, minimum barrier, latency state -> command, and the "
        "monitor's own alarms. --replay LOG feeds a log of lcm-logger through the same logic on the log's "
        "own clock and prints when each alarm began and ended.",
    )
    p.add_argument(
        "--replay",
        metavar="LOG",
        help="read a log of lcm-logger instead of listening: each event at its time in the log, without waiting",
    )
    p.add_argument("--lcm-url", metavar="URL", help="LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)")
    p.add_argument("--duration", metavar="S", type=float, help="stop after S seconds (default: until Ctrl-C)")
    p.add_argument("--interval", metavar="S", type=float, default=1.0, help="refresh period (default: 1 s)")
    p.add_argument(
        "--obstacle-timeout",
        metavar="S",
        type=float,
        default=1.0,
        help="alarm when a state comes with obstacles older than S seconds (the controller's --obstacle-timeout; "
        "default 1 s, 0: never)",
    )
    p.add_argument(
        "--fail-on-alarm", action="store_true", help="exit 1 if any alarm fired while it ran (for scripts and CI)"
    )
    p.set_defaults(func=cmd_monitor)

    p = sub.add_parser(
        "lcm-demo",
        help="plant + controller + lcm-logger in lock-step, then the log's report",
        description="Start mcbf-plant, mcbf-controller and Debian's /usr/bin/lcm-logger for SCENARIO "
        "in lock-step, stop them when the scenario ends, and write the log (DIR/lcm.log) and its "
        "report (summary.json, figures, report.md) into DIR. Uses LCM_DEFAULT_URL or --lcm-url: "
        "LCM's default is UDP multicast with ttl=0 (this machine only; it needs a multicast route).",
    )
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--out", metavar="DIR", required=True)
    p.add_argument("--lcm-url", metavar="URL")
    p.add_argument("--model", choices=tuple(names.MODELS))
    p.add_argument("--scheme", choices=tuple(names.SCHEMES))
    p.add_argument(
        "--bin-dir",
        metavar="DIR",
        help="where mcbf-plant and mcbf-controller are (default: "
        "$MCBF_BUILD_DIR/cpp/apps, else beside the Python interpreter, else PATH)",
    )
    p.add_argument("--timeout", metavar="S", type=float, default=600.0, help="give up after S seconds")
    p.add_argument("--animation", action="store_true", help="also write the animation")
    p.set_defaults(func=cmd_lcm_demo)
