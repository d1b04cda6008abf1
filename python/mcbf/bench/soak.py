"""`mcbf soak`: a long closed loop through the control step, with faults — the robustness soak.

    mcbf soak [--steps 1000000] [--seed 1] [--model msttr|ssttr] [--scenario turn90,cluttered]
              [--json FILE] [--md FILE] [--trace FILE] [--exe PATH] [--no-pin]

The loop is C++ (mcbf-soak, tools/bench/soak.cpp, installed with the package like `mcbf bench`'s
mcbf-bench-step, see bench.find_executable): the controller drives the model's RK4 plant through the
scenarios' episodes one after the other, while obstacles appear and disappear at random near the
path ahead (some moving), the measured state is noisy, and faults are injected — non-finite
states and times, invalid obstacles, more obstacles than the capacity, time jitter. It counts heap
allocations over the whole loop, non-finite command fields, inputs beyond their bounds, every
status, whether each fault got its status and whether the next good step recovered, and the step
time per window (the "no growth" figure: a least-squares slope of the window medians). It runs
pinned to one core. This module only runs it and prints its figures as a Markdown table; the
exit status is the executable's (1 when an invariant broke). Fault rates and the noise:
`soak --help` of the executable, passed through after `--`.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from mcbf import bench, names

STATUSES = (
    "ok",
    "mpc_fallback",
    "relaxed",
    "invalid_obstacle",
    "too_many_obstacles",
    "filter_failure",
    "invalid_state",
    "stale_state",
    "backup",
    "blocked",
    "waiting",
)


def find_executable(exe: str | None = None) -> Path:
    """The mcbf-soak executable: `exe`, $MCBF_SOAK, or found as bench.find_executable finds it."""
    return bench.find_executable("mcbf-soak", exe, env="MCBF_SOAK")


def run_soak(
    exe: Path,
    steps: int = 1_000_000,
    seed: int = 1,
    model: str = "msttr",
    scenarios: str = "turn90,cluttered",
    windows: int = 10,
    extra: list[str] | None = None,
    trace: Path | None = None,
    pin: bool = True,
) -> tuple[int, dict[str, Any]]:
    """Runs the soak executable (pinned to one core unless pin=False); returns (exit status, its JSON)."""
    cpu = bench.pinned_cpu() if pin else None
    pre = (lambda: os.sched_setaffinity(0, {cpu})) if cpu is not None else None
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "soak.json"
        cmd = [
            str(exe),
            "--scenarios",
            str(bench.scenario_dir()),
            "--steps",
            str(steps),
            "--seed",
            str(seed),
            "--model",
            model,
            "--scenario",
            scenarios,
            "--windows",
            str(windows),
            "--json",
            str(out),
        ]
        if trace is not None:
            cmd += ["--trace", str(trace)]
        cmd += list(extra or [])
        proc = subprocess.run(cmd, preexec_fn=pre)
        if proc.returncode not in (0, 1) or not out.is_file():
            raise RuntimeError(f"soak executable failed (exit status {proc.returncode}): {' '.join(cmd)}")
        r = json.loads(out.read_text())
    r["pinned_cpu"] = cpu
    r["command"] = "mcbf soak " + " ".join(
        ["--steps", str(steps), "--seed", str(seed), "--model", model, "--scenario", scenarios]
        + (["--", *extra] if extra else [])
    )
    r["machine"] = bench.machine()
    r["date"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return proc.returncode, r


def _p(d: dict[str, Any]) -> str:
    return f"{d['p50']:.2f} / {d['p99']:.2f} / {d['p999']:.2f} / {d['max']:.1f}"


def markdown(r: dict[str, Any]) -> str:
    """The soak's figures as a Markdown table (what the soak section of docs/benchmarks.md shows)."""
    la, lb = r["load_average_before"], r["load_average_after"]
    g, inj, chk, ep, con = r["growth"], r["injected"], r["checks"], r["episodes"], r["contacts"]
    sc = r["status_counts"]
    L = [
        f"mcbf soak — {r.get('date', '')} — {r.get('machine', '')}",
        f"`{r.get('command', 'soak')}`: {r['steps']:,} of {r['steps_requested']:,} steps, {r['model']}, "
        f"{' / '.join(r['scenarios'])}, seed {r['seed']}; {r['simulated_s']:,.0f} s simulated in {r['wall_s']:.1f} s; "
        f"load average {la[0]:.2f} before, {lb[0]:.2f} after; pinned to cpu {r.get('pinned_cpu')}",
        "",
        "| figure | value |",
        "|---|---|",
        f"| step time p50 / p99 / p99.9 / max (µs) | {_p(r['step_us'])} |",
        f"| same, steps <= 1 ms only ({r['step_us_below_1ms']['n']:,} steps) | {_p(r['step_us_below_1ms'])} |",
        f"| steps > 1 ms / involuntary context switches | "
        f"{r['steps_over_1ms']} / {r['involuntary_context_switches']} |",
        f"| growth: slope of the {len(r['windows'])} window medians | "
        f"{g['median_slope_ns_per_1e5_steps']:+.1f} ns per 10^5 steps "
        f"(p99: {g['p99_slope_ns_per_1e5_steps']:+.1f}) |",
        f"| window medians: last / first, range (µs) | {g['last_over_first_median']:.3f}, "
        f"{g['window_median_min_us']:.2f} .. {g['window_median_max_us']:.2f} |",
        f"| heap allocations (whole loop / in step() / in reset()) | {r['allocations']} / {r['allocations_in_step']} / "
        f"{r['allocations_in_reset']} |",
        f"| non-finite command fields (u_safe, u_nom) | {r['non_finite_commands']} |",
        f"| inputs beyond their bounds (> 1e-9 rel.) / any excess (max) | {r['bound_violations']} / "
        f"{r['bound_excess_any']} ({r['max_bound_excess']:.2g}) |",
        "| statuses | " + ", ".join(f"{k} {sc.get(k, 0):,}" for k in STATUSES) + " |",
        f"| fail-safes by the final guard (the filter answered, the command was replaced) | "
        f"{r.get('fail_safes_by_final_guard', 'n/a')} |",
        f"| injected | non-finite state {inj['bad_state_steps']:,}, NaN time {inj['bad_time_steps']:,}, "
        f"invalid obstacle {inj['invalid_obstacle_steps']:,}, "
        f"> 32 obstacles {inj['overflow_steps']:,} (up to {r['obstacles_handed']['max_valid']}), "
        f"time jitter {inj['jittered_steps']:,}; "
        f"random discs {inj['random_discs_spawned']:,} ({inj['moving_spawned']:,} moving) |",
        f"| faults not flagged (state / obstacle / overflow), good state flagged | {chk['bad_state_not_flagged']} / "
        f"{chk['bad_obstacle_not_flagged']} / {chk['overflow_not_flagged']}, {chk['good_state_flagged_invalid']} |",
        f"| recovery: good step after invalid_state still invalid_state | {chk['recovery_failures']} of "
        f"{chk['recovery_steps_checked']:,} |",
        f"| episodes: completed / stalled / diverged / plant failure | {ep['completed']:,} / {ep['stalled']:,} / "
        f"{ep['diverged']:,} / {ep['plant_failures']:,} |",
        f"| contacts (clearance < 0; scenario / random static / moving disc) | "
        f"{con['steps']:,} steps in {con['episodes']:,} "
        f"episodes ({con['with_scenario_disc']} / {con['with_static_random']} / {con['with_moving_random']}), "
        f"min {con['min_clearance_m']:.2f} m |",
        f"| resident memory (kB): end of window 1 → end of the last; whole run (peak) | "
        f"{r['rss_kb'].get('after_first_window', -1):,} → {r['rss_kb'].get('after_last_window', -1):,}; "
        f"{r['rss_kb']['now_start']:,} → {r['rss_kb']['now_end']:,} "
        f"({r['rss_kb']['max_start']:,} → {r['rss_kb']['max_end']:,}) |",
        "",
        ("every invariant held" if r["ok"] else "INVARIANT BROKEN")
        + (f" (exception at step {r['exception_step']}: {r['exception']})" if r.get("exception") else ""),
    ]
    return "\n".join(L) + "\n"


def cmd_soak(args) -> int:
    try:
        exe = find_executable(args.exe)
        rc, r = run_soak(
            exe,
            steps=args.steps,
            seed=args.seed,
            model=args.model,
            scenarios=args.scenario,
            windows=args.windows,
            extra=args.extra,
            trace=Path(args.trace) if args.trace else None,
            pin=not args.no_pin,
        )
    except (FileNotFoundError, RuntimeError, subprocess.CalledProcessError) as e:
        print(f"mcbf soak: {e}", file=sys.stderr)
        return 2
    text = markdown(r)
    print(text)
    if args.json:
        Path(args.json).write_text(json.dumps(r, indent=1) + "\n")
    if args.md:
        Path(args.md).write_text(text)
    return rc


def register_cli(sub) -> None:
    p = sub.add_parser(
        "soak",
        help="long closed-loop soak of the control step with random obstacles and faults",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--steps", type=int, default=1_000_000, help="control steps (default 10^6, about a minute)")
    p.add_argument("--seed", type=int, default=1, help="seed of every random draw (default 1)")
    p.add_argument("--model", choices=tuple(names.MODELS), default="msttr")
    p.add_argument(
        "--scenario", default="turn90,cluttered", help="scenarios whose episodes alternate (default turn90,cluttered)"
    )
    p.add_argument("--windows", type=int, default=10, help="equal windows of the step-time figures (default 10)")
    p.add_argument("--json", metavar="FILE", help="write the figures as JSON")
    p.add_argument("--md", metavar="FILE", help="write the table as Markdown")
    p.add_argument(
        "--trace", metavar="FILE", help="write one CSV row per step (status, injected faults, clearance, time)"
    )
    p.add_argument(
        "--exe",
        metavar="PATH",
        help="the mcbf-soak executable (default: $MCBF_SOAK, else the one installed with the package)",
    )
    p.add_argument("--no-pin", action="store_true", help="do not pin the run to one core")
    p.add_argument(
        "extra",
        nargs="*",
        metavar="-- FLAG VALUE",
        help="passed to the executable after `--` (fault rates, noise: see `soak --help`)",
    )
    p.set_defaults(func=cmd_soak)
