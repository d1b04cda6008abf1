"""LCM latency of the deployed daemon against this machine's own floor, as `mcbf bench` reports it.

The C++ probe (tools/bench/latency_probe.cpp, `mcbf-latency-probe`) plays the vehicle interface: it
publishes a state (with the obstacles) every `interval` and timestamps the command that answers it.
It is answered by mcbf-controller (the daemon, as deployed: the look-ahead on its planner thread), or
by mcbf-echo (tools/bench/echo_responder.cpp): the same LCM types and message sizes on the same
channels, the same real-time options, no control work. The echo is the floor: what this machine's
network path and wake-ups cost, which no controller can go below; the daemon is judged against it
(targets(): p50 within echo p50 + step p50 + 20 µs, p99.9 within echo p99.9 + 2 × step p99.9).
Both processes run inside a private network namespace made here (`unshare -n`, loopback up,
239.0.0.0/8 routed to it): UDP multicast as on a vehicle, and no packet leaves the machine.
Conditions:

  quiet / loaded   nothing else running / one CPU-bound process pinned to every core (SCHED_OTHER,
                   nice 0): the responder competes for its core with ordinary work
  default          the daemon and the probe as started by default
  rt               both with --cpu (the last core), --rt-priority (responder 80, probe 70) and
                   --lock-memory (mcbf/realtime.hpp)
  echo_rt          as rt, answered by mcbf-echo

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
from typing import Any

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
        self.cores = cores
        self.procs: list[multiprocessing.process.BaseProcess] = []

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
    """mcbf-controller and mcbf-latency-probe."""
    return app("mcbf-controller", bin_dir), app("mcbf-latency-probe", bin_dir)


def app(name: str, bin_dir: str | None = None) -> Path:
    how = "`pip install .` builds it with the package (liblcm-dev needed)"
    first = [Path(bin_dir)] if bin_dir else []
    return find_packaged(name, [p / name for p in first], how)


def unavailable() -> str | None:
    """Why the latency cannot be measured here, or None."""
    if os.geteuid() != 0:
        return "needs root (a private network namespace, SCHED_FIFO, mlockall)"
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True, text=True)
    if r.returncode != 0:
        return f"unshare -n is not permitted here: {r.stderr.strip()}"
    try:
        apps()
        app("mcbf-echo")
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


def measure(
    scenario: str,
    samples: int,
    options: bool,
    interval_us: int = 5000,
    warmup: int = 100,
    bin_dir: str | None = None,
    responder: str = "daemon",
) -> dict[str, Any]:
    """One condition: the probe's JSON document (latency_us, daemon_step_us, lost, ...). `responder`:
    "daemon" (mcbf-controller, its look-ahead on the planner thread) or "echo" (mcbf-echo)."""
    if responder not in ("daemon", "echo"):
        raise ValueError(f"responder = {responder!r}: expected 'daemon' or 'echo'")
    _, probe = apps(bin_dir)
    cpu = max(os.sched_getaffinity(0))
    daemon_rt = f"--cpu {cpu} --rt-priority {DAEMON_PRIORITY} --lock-memory" if options else ""
    probe_rt = f"--cpu {cpu} --rt-priority {PROBE_PRIORITY} --lock-memory" if options else ""
    q = shlex.quote
    if responder == "daemon":
        answer = f"{q(str(app('mcbf-controller', bin_dir)))} --scenario {q(scenario)} --quiet --timeout 5 {daemon_rt}"
    else:
        answer = f"{q(str(app('mcbf-echo', bin_dir)))} --scenario {q(scenario)} {daemon_rt} 2>/dev/null"
    with tempfile.TemporaryDirectory(prefix="mcbf-latency-") as tmp:
        out = Path(tmp) / "probe.json"
        script = (
            f"{NAMESPACE_SETUP} && export LCM_DEFAULT_URL={q(URL)} && "
            f"{answer} & c=$!; "
            f"{q(str(probe))} --scenario {q(scenario)} --samples {samples} --warmup {warmup} "
            f"--interval-us {interval_us} {probe_rt} --json {q(str(out))}; rc=$?; "
            f"kill $c; wait $c; exit $rc"
        )
        r = subprocess.run(
            ["unshare", "-n", "sh", "-c", script],
            capture_output=True,
            text=True,
            timeout=120 + samples * interval_us * 2e-6,
        )
        if not out.is_file():
            raise RuntimeError(f"mcbf-latency-probe failed (exit {r.returncode}): {r.stderr.strip()[-400:]}")
        doc = json.loads(out.read_text())
    doc["options"] = options
    doc["responder"] = responder
    doc["daemon_options"] = daemon_rt or "none"
    return doc


def run(scenario: str = "cluttered", quick: bool = False, log=None, bin_dir: str | None = None) -> dict[str, Any]:
    """The four conditions; {"skipped": reason} where they cannot run. `lcm_latency_us` of `mcbf bench`
    is the options-on half: {quiet, loaded} -> {p50, p99, p999, max}."""
    why = unavailable()
    if why:
        return {"skipped": why}
    # 5 ms apart: longer than the daemon's longest step and look-ahead (2.4 ms), so that each state
    # finds it idle, as at the control period (0.2 s) on a vehicle; deferred work must not be queued.
    samples = 1_000 if quick else 6_000
    out: dict[str, Any] = {
        "scenario": scenario,
        "samples": samples,
        "interval_us": 5000,
        "load": "one busy process pinned to every core",
        "conditions": {},
    }
    # The echo and the daemon alternate within each load, so that both see the same machine.
    for loaded in (False, True):
        for kind, options, responder in (
            ("echo_rt", True, "echo"),
            ("rt", True, "daemon"),
            ("default", False, "daemon"),
        ):
            name = f"{'loaded' if loaded else 'quiet'}_{kind}"
            if log:
                print(f"mcbf bench: LCM latency, {name}: {samples} states", file=log)
            stolen = steal_ms()
            if loaded:
                with Load(sorted(os.sched_getaffinity(0))):
                    out["conditions"][name] = measure(scenario, samples, options, responder=responder)
            else:
                out["conditions"][name] = measure(scenario, samples, options, responder=responder)
            out["conditions"][name]["steal_ms"] = steal_ms() - stolen
    return out


#: The condition `lcm_latency_us` reports: as deployed, real-time options on (the look-ahead on its thread).
HEADLINE = "rt"
#: ... and the floor it is judged against.
FLOOR = "echo_rt"


def against_floor(result: dict[str, Any]) -> dict[str, Any]:
    """{quiet, loaded} -> the daemon's and the echo's p50 and p99.9, the daemon's own step p50 and
    p99.9, and the two bounds: p50 <= echo p50 + step p50 + 20 µs, p99.9 <= echo p99.9 + 2 step p99.9."""
    out = {}
    for k in ("quiet", "loaded"):
        c = result.get("conditions", {})
        d, e = c.get(f"{k}_{HEADLINE}"), c.get(f"{k}_{FLOOR}")
        if not d or not e:
            continue
        step = d.get("daemon_step_us") or {}
        s50, s999 = step.get("p50", float("nan")), step.get("p999", float("nan"))
        out[k] = {
            "p50": d["latency_us"]["p50"],
            "p999": d["latency_us"]["p999"],
            "echo_p50": e["latency_us"]["p50"],
            "echo_p999": e["latency_us"]["p999"],
            "step_p50": s50,
            "step_p999": s999,
            "p50_bound": e["latency_us"]["p50"] + s50 + 20.0,
            "p999_bound": e["latency_us"]["p999"] + 2.0 * s999,
        }
    return out


def headline(result: dict[str, Any]) -> dict[str, Any]:
    """{quiet, loaded} -> {p50, p99, p999, max} of the HEADLINE condition."""
    if "conditions" not in result:
        return {}
    return {
        k: {q: result["conditions"][f"{k}_{HEADLINE}"]["latency_us"][q] for q in ("p50", "p99", "p999", "max")}
        for k in ("quiet", "loaded")
    }
