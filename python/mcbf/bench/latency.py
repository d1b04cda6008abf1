"""LCM latency of the deployed daemon, as `mcbf bench` reports it.

The C++ probe (tools/bench/latency_probe.cpp, `mcbf-latency-probe`) plays the vehicle interface: it
publishes a state (with the obstacles) every `interval` and timestamps the mcbf-controller command
that answers it. Both processes run inside a private network namespace made here (`unshare -n`,
loopback up, 239.0.0.0/8 routed to it): UDP multicast as on a vehicle, and no packet leaves the
machine. Four conditions:

  quiet / loaded   nothing else running / one CPU-bound process pinned to every core (SCHED_OTHER,
                   nice 0): the daemon competes for its core with ordinary work
  default          the daemon and the probe as started by default
  rt               both with --cpu (the last core), --rt-priority (daemon 80, probe 70) and
                   --lock-memory (mcbf/realtime.hpp)
  rt_deferred      as rt, the scenario with detour.deferred = true: the look-ahead runs after the
                   command is out, so the answer does not wait for the detour planner

States are 5 ms apart (the daemon is idle when each arrives, as at its 0.2 s period on a vehicle).
Each condition also records the hypervisor's steal time over it (/proc/stat): on a virtual machine a
loaded guest's virtual cores are sometimes not running at all, which no scheduling inside it can help.

Needs root (the namespace, SCHED_FIFO, mlockall); without it the measurement is skipped with the reason.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import shlex
import subprocess
import tempfile
from pathlib import Path

from mcbf.executables import find_packaged

URL = "udpm://239.255.76.67:7667?ttl=0"
NAMESPACE_SETUP = "ip link set lo up && ip route add 239.0.0.0/8 dev lo"
DAEMON_PRIORITY, PROBE_PRIORITY = 80, 70


def _burn(cpu: int) -> None:  # the competing load: one core kept busy
    os.sched_setaffinity(0, {cpu})
    while True:
        pass


class Load:
    """One busy process per core while the `with` block runs."""

    def __init__(self, cores: list[int]):
        self.cores, self.procs = cores, []

    def __enter__(self):
        ctx = multiprocessing.get_context("fork")
        for c in self.cores:
            p = ctx.Process(target=_burn, args=(c,), daemon=True)
            p.start()
            self.procs.append(p)
        return self

    def __exit__(self, *exc):
        for p in self.procs:
            p.terminate()
        for p in self.procs:
            p.join(5)


def apps(bin_dir: str | None = None) -> tuple[Path, Path]:
    how = "`pip install .` builds it with the package (liblcm-dev needed)"
    first = [Path(bin_dir)] if bin_dir else []
    return (find_packaged("mcbf-controller", [p / "mcbf-controller" for p in first], how),
            find_packaged("mcbf-latency-probe", [p / "mcbf-latency-probe" for p in first], how))


def unavailable() -> str | None:
    """Why the latency cannot be measured here, or None."""
    if os.geteuid() != 0:
        return "needs root (a private network namespace, SCHED_FIFO, mlockall)"
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True, text=True)
    if r.returncode != 0:
        return f"unshare -n is not permitted here: {r.stderr.strip()}"
    try:
        apps()
    except FileNotFoundError as e:
        return str(e)
    return None


def steal_ms() -> float:
    """Time the hypervisor ran something else on this machine's virtual cores, all cores [ms] (/proc/stat)."""
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()
        return float(fields[8]) * 1e3 / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


def measure(scenario: str, samples: int, options: bool, interval_us: int = 5000, warmup: int = 100,
            bin_dir: str | None = None, deferred: bool = False) -> dict:
    """One condition: the probe's JSON document (latency_us, daemon_step_us, lost, ...)."""
    from mcbf import scenario as S
    controller, probe = apps(bin_dir)
    cpu = max(os.sched_getaffinity(0))
    daemon_rt = f"--cpu {cpu} --rt-priority {DAEMON_PRIORITY} --lock-memory" if options else ""
    probe_rt = f"--cpu {cpu} --rt-priority {PROBE_PRIORITY} --lock-memory" if options else ""
    with tempfile.TemporaryDirectory(prefix="mcbf-latency-") as tmp:
        out = Path(tmp) / "probe.json"
        if deferred:  # the same scenario with the look-ahead after the command, for daemon and probe alike
            doc = S.apply_overrides(S.read_document(scenario), {"detour.deferred": True})
            scenario = str(S.dump_document(Path(tmp) / "scenario.toml", doc))
        q = shlex.quote
        script = (f"{NAMESPACE_SETUP} && export LCM_DEFAULT_URL={q(URL)} && "
                  f"{q(str(controller))} --scenario {q(scenario)} --quiet --timeout 5 {daemon_rt} & c=$!; "
                  f"{q(str(probe))} --scenario {q(scenario)} --samples {samples} --warmup {warmup} "
                  f"--interval-us {interval_us} {probe_rt} --json {q(str(out))}; rc=$?; "
                  f"kill $c; wait $c; exit $rc")
        r = subprocess.run(["unshare", "-n", "sh", "-c", script], capture_output=True, text=True,
                           timeout=120 + samples * interval_us * 2e-6)
        if not out.is_file():
            raise RuntimeError(f"mcbf-latency-probe failed (exit {r.returncode}): {r.stderr.strip()[-400:]}")
        doc = json.loads(out.read_text())
    doc["options"] = options
    doc["deferred"] = deferred
    doc["daemon_options"] = daemon_rt or "none"
    return doc


def run(scenario: str = "cluttered", quick: bool = False, log=None, bin_dir: str | None = None) -> dict:
    """The four conditions; {"skipped": reason} where they cannot run. `lcm_latency_us` of `mcbf bench`
    is the options-on half: {quiet, loaded} -> {p50, p99, p999, max}."""
    why = unavailable()
    if why:
        return {"skipped": why}
    # 5 ms apart: longer than the daemon's longest step and look-ahead (2.4 ms), so that each state
    # finds it idle, as at the control period (0.2 s) on a vehicle; deferred work must not be queued.
    samples = 1_000 if quick else 6_000
    out = {"scenario": scenario, "samples": samples, "interval_us": 5000,
           "load": "one busy process pinned to every core", "conditions": {}}
    for kind, options, deferred in (("default", False, False), ("rt", True, False), ("rt_deferred", True, True)):
        for loaded in (False, True):
            name = f"{'loaded' if loaded else 'quiet'}_{kind}"
            if log:
                print(f"mcbf bench: LCM latency, {name}: {samples} states", file=log)
            stolen = steal_ms()
            if loaded:
                with Load(sorted(os.sched_getaffinity(0))):
                    out["conditions"][name] = measure(scenario, samples, options, deferred=deferred)
            else:
                out["conditions"][name] = measure(scenario, samples, options, deferred=deferred)
            out["conditions"][name]["steal_ms"] = steal_ms() - stolen
    return out


#: The condition `lcm_latency_us` reports: as deployed, real-time options on, look-ahead after the command.
HEADLINE = "rt_deferred"


def headline(result: dict) -> dict:
    """{quiet, loaded} -> {p50, p99, p999, max} of the HEADLINE condition."""
    if "conditions" not in result:
        return {}
    return {k: {q: result["conditions"][f"{k}_{HEADLINE}"]["latency_us"][q] for q in ("p50", "p99", "p999", "max")}
            for k in ("quiet", "loaded")}
