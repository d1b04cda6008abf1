"""Running a campaign's variations: in this process, on a local Dask cluster, or on a running one.

The work is cut into batches of consecutive variations (one Dask task each, to amortise the task
overhead over several 0.1-0.3 s simulations). A task receives the campaign's spec (the scenario's
document, the ranges, the seed, the model/scheme pairs) and a range of variation indices; it draws
each variation from (seed, index) itself, so nothing about a variation travels but its index, and
returns one row of numbers per variation and pair. Rows are put back by index, so the results are the
same whatever the number of workers, the batch size and the order in which tasks finish.

Workers of a remote cluster need the same mcbf (and its _core) importable: install the package on
them (the campaign checks the version). Each task carries the spec (a few kB), so that any worker,
one that joined late included, can run it again when the worker that had it is lost. A cluster that
cannot be used (no scheduler answering, no worker joining within `wait` s, the scheduler lost) is a
RuntimeError of one line naming the address and the fix. docs/campaigns.md has the commands.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from mcbf import _core, metrics
from mcbf.campaign.sampling import Range, overrides_of

__all__ = [
    "CampaignSpec",
    "FIELDS",
    "TIMING_FIELDS",
    "Results",
    "measure",
    "run_batch",
    "execute",
    "scenario_document",
    "default_batch",
]

#: The numbers kept per variation and pair (one row each). Clearances in m, barriers as h = |p-o|^2 -
#: (rho + r)^2 in m^2 (min over the run and over every point-obstacle barrier, or one body's), the
#: state-limit barriers in rad, counts of control steps, tracking RMSE in m (mcbf.metrics' window).
FIELDS = (
    "collided",
    "first_collision_t",
    "silent_collision_steps",
    "struck_while_stopped",
    "struck_while_stopped_t",
    "moving_contacts",
    "least_speed_m_s",
    "min_clearance_m",
    "min_clearance_tractor_m",
    "min_clearance_trailer_m",
    "min_barrier",
    "min_barrier_tractor",
    "min_barrier_trailer",
    "min_state_limit_barrier",
    "relaxed_steps",
    "control_steps",
    "mpc_fallback_steps",
    "backup_steps",
    "fail_safe_steps",
    "input_bound_violations",
    "state_bound_violations",
    "tracking_rmse_tractor_m",
    "tracking_rmse_trailer_m",
    "final_lag_m",
    "finished",
    "time_to_finish_s",
    "time_blocked_s",
    "ended_blocked",
    "max_speed_over_reference",
    "max_path_distance_m",
    "driven_over_path_length",
    "uncertainty_exceeded",
    "timed_out_moving",
    "stranded",
)
#: struck_while_stopped(_t): a contact a moving obstacle began against the vehicle at rest (mcbf.metrics),
#: not counted in collided. moving_contacts: contact episodes begun with the vehicle moving (|v| > 0.05 m/s);
#: least_speed_m_s: the least v of the run (below zero: it rolled backwards).
#: final_lag_m: how far the tractor ends from the reference state it is compared with (mcbf.metrics).
#: timed_out_moving, stranded: 0/1, the run's outcome (mcbf.metrics.OUTCOMES) was so; every run is exactly one of
#: finished, ended_blocked, timed_out_moving and stranded.
#: The progress fields are mcbf.metrics.progress's; ended_blocked: the controller said blocked (its flag) at the last
#: control step.
#: Numbers that depend on the machine, kept apart so that the results proper are reproducible.
TIMING_FIELDS = ("simulation_s", "step_time_p99_us", "step_time_max_us")


@dataclass(frozen=True)
class CampaignSpec:
    """Everything a worker needs, self-contained (no file paths: a remote worker has no files).
    document: the scenario's TOML document; defaults: the same with every key written out (for
    overrides that index into a default); pairs: (model, scheme) to run on every variation."""

    scenario: str
    source: str
    document: dict[str, Any]
    defaults: dict[str, Any] | None
    ranges: tuple[Range, ...]
    seed: int
    pairs: tuple[tuple[str, str], ...]
    version: str = _core.__version__

    @property
    def labels(self) -> list[str]:
        return [f"{m}/{s}" for m, s in self.pairs]

    def variation_document(self, index: int) -> dict[str, Any]:
        """The exact document variation `index` runs (before the model and scheme are chosen)."""
        from mcbf import scenario as scenario_module

        return scenario_module.apply_overrides(
            self.document,
            overrides_of(self.seed, index, self.ranges),
            f"{self.source} (campaign variation {index})",
            self.defaults,
        )


@dataclass
class Results:
    """values[label]: (n, len(FIELDS)); timing[label]: (n, len(TIMING_FIELDS)); a failed variation is a
    row of NaN with its message in errors as (index, label or None for all pairs, message)."""

    values: dict[str, np.ndarray]
    timing: dict[str, np.ndarray]
    errors: list[tuple[int, str | None, str]]
    wall_s: float
    executor: str
    workers: int
    batch: int
    tasks: int


def scenario_document(name_or_path: str) -> tuple[str, dict[str, Any], dict[str, Any] | None]:
    """(source, document, defaults) of a scenario for a CampaignSpec."""
    from mcbf import scenario as scenario_module

    path = scenario_module.path_of(name_or_path)
    doc = scenario_module.read_document(path)
    try:
        defaults = scenario_module.to_document(_core.load_scenario(str(path)))
    except _core.ScenarioError:
        defaults = None
    return str(path), doc, defaults


def measure(run) -> tuple[list[float], list[float]]:
    """The FIELDS and TIMING_FIELDS of one run (mcbf.metrics' summary, reduced to numbers)."""
    s = metrics.summarize(run)
    mb = s["min_barrier"]
    obstacle = {k: v for k, v in mb.items() if ":obstacle[" in k}
    limits = [v for k, v in mb.items() if ":obstacle[" not in k]

    def lowest(values) -> float:
        values = list(values)
        return float(min(values)) if values else math.inf

    clearance = {body: math.inf if c is None else c for body, c in s["min_clearance_m"].items()}  # None: no obstacles
    statuses = np.asarray(run.status, dtype=int)
    names = run.status_names
    fallback = names.index("mpc_fallback") if "mpc_fallback" in names else -1
    backup = names.index("backup") if "backup" in names else -1
    benign = {names.index(k) for k in ("ok", "mpc_fallback", "relaxed", "blocked", "backup") if k in names}
    p = s["progress"]
    row = {
        "collided": float(s["collided"]),
        "first_collision_t": math.nan if s["first_collision_t"] is None else s["first_collision_t"],
        "silent_collision_steps": float(s["silent_collision_steps"]),
        "struck_while_stopped": float(s["struck_while_stopped"]),
        "struck_while_stopped_t": math.nan if s["struck_while_stopped_t"] is None else s["struck_while_stopped_t"],
        "moving_contacts": float(s["moving_contacts"]),
        "least_speed_m_s": math.nan if s["least_speed_m_s"] is None else s["least_speed_m_s"],
        "min_clearance_m": lowest(clearance.values()),
        "min_clearance_tractor_m": clearance["tractor"],
        "min_clearance_trailer_m": clearance["trailer"],
        "min_barrier": lowest(obstacle.values()),
        "min_barrier_tractor": lowest(v for k, v in obstacle.items() if k.startswith("tractor")),
        "min_barrier_trailer": lowest(v for k, v in obstacle.items() if k.startswith("trailer")),
        "min_state_limit_barrier": lowest(limits),
        "relaxed_steps": s["relaxed_steps"],
        "control_steps": s["control_steps"],
        "mpc_fallback_steps": int(np.count_nonzero(statuses == fallback)),
        "backup_steps": int(np.count_nonzero(statuses == backup)),
        "fail_safe_steps": int(np.count_nonzero(~np.isin(statuses, list(benign)))),
        "input_bound_violations": s["input_bound_violations"],
        "state_bound_violations": s["state_bound_violations"],
        "tracking_rmse_tractor_m": s["tracking_rmse_m"]["tractor"],
        "tracking_rmse_trailer_m": s["tracking_rmse_m"]["trailer"],
        "final_lag_m": float(np.hypot(*(run.tractor_pose[-1, :2] - run.ref_tractor_pose[-1, :2]))),
        "finished": float(p["finished"]),
        "time_to_finish_s": math.nan if p["time_to_finish_s"] is None else p["time_to_finish_s"],
        "time_blocked_s": p["time_blocked_s"],
        # the controller's blocked flag at the last step: its status may then say something more severe
        # (relaxed, say) while it still reports the vehicle held back
        "ended_blocked": float(p["outcome"] == "blocked"),
        "max_speed_over_reference": p["max_speed_over_reference"],
        "max_path_distance_m": p["max_path_distance_m"],
        "driven_over_path_length": p["driven_over_path_length"],
        # the consistency monitor found the world beyond the declared uncertainty (mcbf.consistency)
        "uncertainty_exceeded": float(np.any(run.uncertainty_exceeded)),
        "timed_out_moving": float(p["outcome"] == "timed_out_moving"),
        "stranded": float(p["outcome"] == "stranded"),
    }
    timing = [math.nan, s["step_time_us"]["p99"], s["step_time_us"]["max"]]
    return [float(row[f]) for f in FIELDS], timing


def run_batch(spec: CampaignSpec, start: int, stop: int) -> dict[str, Any]:
    """Variations start..stop-1 with every pair: {"start", "values": {label: (k, F)}, "timing": {label:
    (k, T)}, "errors": [...]}. Runs on a worker; never raises for one bad variation."""
    from mcbf.simulation import simulate

    if spec.version != _core.__version__:
        raise RuntimeError(
            f"this worker's mcbf is {_core.__version__}, the campaign's is {spec.version}: "
            "install the same mcbf on every worker"
        )
    k = stop - start
    values = {lb: np.full((k, len(FIELDS)), np.nan) for lb in spec.labels}
    timing = {lb: np.full((k, len(TIMING_FIELDS)), np.nan) for lb in spec.labels}
    errors: list[tuple[int, str | None, str]] = []
    for row, index in enumerate(range(start, stop)):
        try:
            doc = spec.variation_document(index)
            sc = _core.parse_scenario(_core.toml_dumps(doc), f"{spec.source} (campaign variation {index})")
        except (_core.ScenarioError, ValueError) as e:
            errors.append((index, None, str(e)))
            continue
        for label, (model, scheme) in zip(spec.labels, spec.pairs):
            try:
                started = time.perf_counter()
                run = simulate(sc, scheme=scheme, model=model)
                elapsed = time.perf_counter() - started
                v, t = measure(run)
            except (RuntimeError, ValueError) as e:
                errors.append((index, label, f"{type(e).__name__}: {e}"))
                continue
            t[0] = elapsed
            values[label][row] = v
            timing[label][row] = t
    return {"start": start, "values": values, "timing": timing, "errors": errors}


def default_batch(n: int, slots: int) -> int:
    """Variations per task: up to 20 (a task then takes a few seconds, so Dask's per-task overhead of
    a few ms is negligible), fewer when that would leave workers idle (at least ~4 tasks per slot)."""
    return max(1, min(20, math.ceil(n / (4 * max(1, slots)))))


#: Seconds a campaign on a running cluster (--cluster) waits for its scheduler to answer, for a first
#: worker to join, and, should every worker leave mid-run, for one to join again (--wait).
DEFAULT_WAIT_S = 20.0
#: Without a terminal on stderr, a progress line each time the variations done pass another multiple
#: of this many percent (and one when all are done).
PROGRESS_STEP_PERCENT = 5
#: How often the cluster loop looks at the scheduler's workers when no task finished [s].
_POLL_S = 1.0


def execute(
    spec: CampaignSpec,
    n: int,
    workers: int | None = None,
    cluster: str | None = None,
    batch: int | None = None,
    show_progress: bool = True,
    wait: float = DEFAULT_WAIT_S,
) -> Results:
    """Runs variations 0..n-1 of spec. cluster: the address of a running dask.distributed scheduler
    ("tcp://host:8786"), which starts once `workers` of its workers (default 1) have joined; otherwise
    `workers` processes on this machine (default: every core) through a dask LocalCluster, or this
    process alone when workers == 1. wait: seconds to wait for the cluster's scheduler to answer and
    for its workers to join (RuntimeError naming the address past it).
    show_progress: a bar on a terminal; otherwise a line on stderr per PROGRESS_STEP_PERCENT."""
    if n < 1:
        raise ValueError(f"--n {n}: expected at least 1 variation")
    if workers is not None and workers < 1:
        raise ValueError(f"--workers {workers}: expected at least 1")
    if batch is not None and batch < 1:
        raise ValueError(f"--batch {batch}: expected at least 1")
    if not (isinstance(wait, int | float) and math.isfinite(wait) and wait > 0):
        raise ValueError(f"--wait {wait!r}: expected a number of seconds > 0")
    started = time.perf_counter()
    labels = spec.labels
    values = {lb: np.full((n, len(FIELDS)), np.nan) for lb in labels}
    timing = {lb: np.full((n, len(TIMING_FIELDS)), np.nan) for lb in labels}
    errors: list[tuple[int, str | None, str]] = []

    def collect(out: dict[str, Any]) -> int:
        s = out["start"]
        k = 0
        for lb in labels:
            k = len(out["values"][lb])
            values[lb][s : s + k] = out["values"][lb]
            timing[lb][s : s + k] = out["timing"][lb]
        errors.extend(out["errors"])
        return k

    if cluster is None and (workers or os.cpu_count() or 1) == 1:
        size = batch or default_batch(n, 1)
        bounds = _bounds(n, size)
        executor, used = "in-process", 1
        progress = _Progress(show_progress, spec, n, len(bounds))
        progress.begin(executor)
        try:
            for lo, hi in bounds:
                progress.advance(collect(run_batch(spec, lo, hi)))
        finally:
            progress.close()
    else:
        executor, used, size, bounds = _run_dask(spec, n, workers, cluster, batch, show_progress, wait, collect)
    errors.sort(key=lambda e: (e[0], e[1] or ""))
    return Results(values, timing, errors, time.perf_counter() - started, executor, used, size, len(bounds))


def _bounds(n: int, size: int) -> list[tuple[int, int]]:
    return [(lo, min(n, lo + size)) for lo in range(0, n, size)]


class _Progress:
    """On a terminal, a tqdm bar of the tasks; otherwise (a log file, a pipe, a batch job) a line on
    stderr each time the variations done pass another PROGRESS_STEP_PERCENT, so that a campaign on a
    cluster says how far it is wherever its stderr goes. Nothing at all when not shown."""

    def __init__(self, show: bool, spec: CampaignSpec, n: int, tasks: int) -> None:
        self.stream = sys.stderr
        self.name, self.schemes, self.n, self.tasks = spec.scenario, len(spec.pairs), n, tasks
        self.done = 0
        self.step = 0
        self.started = time.perf_counter()
        isatty = getattr(self.stream, "isatty", None)
        terminal = bool(isatty()) if callable(isatty) else False
        self.lines = show and not terminal
        self.bar: Any = None
        if show and terminal:
            try:
                from tqdm import tqdm
            except ImportError:  # tqdm is a dependency; stay usable without it
                pass
            else:
                desc = f"campaign: {n} variations in {tasks} tasks"
                self.bar = tqdm(total=tasks, desc=desc, leave=False, file=self.stream)

    def _line(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(f"campaign {self.name}: {text}", file=self.stream)
        elif self.lines:
            print(f"campaign {self.name}: {text}", file=self.stream, flush=True)

    def begin(self, where: str) -> None:
        if self.lines:
            self._line(f"{self.n} variations x {self.schemes} schemes in {self.tasks} tasks on {where}")

    def note(self, text: str) -> None:
        """An event worth a line in a log (a worker left or joined), on a terminal too."""
        self._line(text)

    def advance(self, variations: int) -> None:
        self.done += variations
        if self.bar is not None:
            self.bar.update(1)
        if not self.lines:
            return
        step = self.done * 100 // (PROGRESS_STEP_PERCENT * self.n)
        if step <= self.step and self.done < self.n:
            return
        self.step = step
        elapsed = time.perf_counter() - self.started
        text = f"{self.done}/{self.n} variations ({100 * self.done // self.n} %) in {elapsed:.1f} s"
        if self.done < self.n:
            text += f", about {elapsed * (self.n - self.done) / self.done:.0f} s left"
        self._line(text)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run_dask(
    spec: CampaignSpec,
    n: int,
    workers: int | None,
    cluster: str | None,
    batch: int | None,
    show_progress: bool,
    wait: float,
    collect: Callable[[dict[str, Any]], int],
) -> tuple[str, int, int, list[tuple[int, int]]]:
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:  # a dependency (tools/requirements.lock), but say what is missing
        raise RuntimeError(
            f"mcbf campaign needs dask.distributed for parallel runs ({e}); "
            "pip install dask distributed, or use --workers 1"
        ) from None
    local = None
    if cluster is None:
        count = workers or os.cpu_count() or 1
        # Processes, one thread each: a simulation holds the GIL between its C++ calls. The cluster
        # listens on 127.0.0.1 only (LocalCluster's default host), with no dashboard.
        local = LocalCluster(
            n_workers=count, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
        )
        client = Client(local)
        executor = f"dask LocalCluster ({count} processes)"
    else:
        client = _connect(cluster, wait, workers or 1)
        executor = f"dask cluster {cluster}"
    try:
        threads = client.nthreads()
        slots = sum(threads.values()) or 1
        size = batch or default_batch(n, slots)
        bounds = _bounds(n, size)
        progress = _Progress(show_progress, spec, n, len(bounds))
        progress.begin(f"{executor}: {_count(len(threads), 'worker')}, {_count(slots, 'thread')}")
        try:
            # The spec travels in every task (a few kB), not scattered once: a scattered copy lives only
            # on the workers that hold it, and would be lost with them; a task is recomputed anywhere.
            futures = {client.submit(run_batch, spec, lo, hi, pure=False): (lo, hi) for lo, hi in bounds}
            with _client_log_muted(cluster is not None):
                _gather(client, cluster, futures, wait, progress, collect)
        finally:
            progress.close()
        return executor, slots, size, bounds
    finally:
        with _client_log_muted(cluster is not None):
            client.close()
        if local is not None:
            local.close()


@contextlib.contextmanager
def _client_log_muted(mute: bool) -> Iterator[None]:
    """Dask's client logs its own tracebacks when it loses the scheduler; _gather says the same in one
    line (a RuntimeError), so on a running cluster they are held back meanwhile."""
    log = logging.getLogger("distributed.client")
    level = log.level
    if mute:
        log.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        log.setLevel(level)


def _gather(
    client: Any,
    cluster: str | None,
    futures: dict[Any, tuple[int, int]],
    wait: float,
    progress: _Progress,
    collect: Callable[[dict[str, Any]], int],
) -> None:
    """Collects the tasks as they finish, and says (progress.note) when workers leave or join. The
    scheduler runs again elsewhere the tasks of a worker that left; on a running cluster, when every
    worker has left and none joins within `wait` s, this stops with a RuntimeError instead of waiting
    for ever."""
    from concurrent.futures import CancelledError

    import dask
    from dask.distributed import wait as wait_any
    from distributed.scheduler import KilledWorker

    pending = set(futures)
    where = f"--cluster {cluster}" if cluster is not None else "the local cluster"
    known = len(client.nthreads())
    alone_since: float | None = None
    checked = time.monotonic()

    def lost() -> str:
        return (
            f"{where}: lost the scheduler mid-run, {progress.done} of {progress.n} variations done (the "
            "connection closed: it stopped, or the network went); start it again and rerun the campaign"
        )

    while pending:
        try:
            done, pending = wait_any(pending, timeout=_POLL_S, return_when="FIRST_COMPLETED")
        except TimeoutError:
            done = set()
        except (OSError, CancelledError):  # the client gave the scheduler up and cancelled every task
            raise RuntimeError(lost()) from None
        for future in done:
            lo, hi = futures[future]
            try:
                out = future.result()
            except RuntimeError:  # run_batch's own message (a worker with another mcbf)
                raise
            except KilledWorker:
                tries = 1 + int(dask.config.get("distributed.scheduler.allowed-failures"))
                raise RuntimeError(
                    f"{where}: variations {lo}..{hi - 1} were running on a worker that died, {tries} times over, "
                    "and the scheduler gave them up; see the workers' logs (memory? a crash?)"
                ) from None
            except CancelledError:
                raise RuntimeError(lost()) from None
            except Exception as e:  # noqa: BLE001  a worker's failure, said in one line with what to check
                raise RuntimeError(
                    f"{where}: a worker failed variations {lo}..{hi - 1} ({type(e).__name__}: {e}); "
                    f"is mcbf {_core.__version__} installed on every worker?"
                ) from None
            progress.advance(collect(out))
            future.release()
        now = time.monotonic()
        if not pending or now - checked < _POLL_S:
            continue
        checked = now
        try:
            count = len(client.nthreads())
        except (OSError, CancelledError):
            raise RuntimeError(lost()) from None
        if count < known and count == 0:
            progress.note(f"every worker left; waiting {wait:g} s for one to join")
        elif count < known:
            progress.note(f"{_count(known - count, 'worker')} left, {count} remain; their tasks run again elsewhere")
        elif count > known:
            progress.note(f"{_count(count - known, 'worker')} joined, {count} now")
        known = count
        if count > 0 or cluster is None:
            alone_since = None
        elif alone_since is None:
            alone_since = now
        elif now - alone_since > wait:
            raise RuntimeError(
                f"{where}: every worker left and none joined within {wait:g} s ({progress.done} of "
                f"{progress.n} variations done); start workers with {_worker_command(cluster)}"
            )


def _count(k: int, what: str) -> str:
    return f"{k} {what}" if k == 1 else f"{k} {what}s"


def _full_address(address: str) -> str:
    return address if "://" in address else f"tcp://{address}"


def _worker_command(address: str) -> str:
    from distributed.comm.addressing import get_address_host

    full = _full_address(address)
    host = get_address_host(full)
    here = " --host 127.0.0.1 --no-dashboard --dashboard-address 127.0.0.1:0" if _loopback(host) else ""
    return f"`dask worker {full} --nthreads 1{here}`"


def _loopback(host: str) -> bool:
    return host in ("localhost", "::1") or host.startswith("127.")


def _connect(address: str, wait: float, workers: int) -> Any:
    """A Client of the scheduler at `address`, with at least `workers` workers; a RuntimeError of one
    line, naming the address and the fix, when the address is malformed, nothing answers there within
    `wait` s, what answers is not a scheduler, or fewer workers join within `wait` s."""
    from dask.distributed import Client
    from distributed.comm.addressing import get_address_host_port

    full = _full_address(address)
    try:
        host, port = get_address_host_port(full)
    except ValueError as e:
        raise RuntimeError(
            f"--cluster {address}: not a scheduler address ({e}); expected tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786"
        ) from None
    bracketed = f"[{host}]" if ":" in host else host  # an IPv6 host
    fix = (
        f"start one with `dask scheduler --host {host} --port {port} --no-dashboard --dashboard-address "
        f'{bracketed}:0`, or pass the address a running scheduler logs ("Scheduler at: ...")'
    )
    kind = _identity(full, wait, fix, address, host, port)
    if kind != "Scheduler":
        raise RuntimeError(
            f"--cluster {address}: that is a dask {kind}, not a scheduler; pass the scheduler's address "
            '(its log says "Scheduler at: ...")'
        )
    try:
        client = Client(full, timeout=f"{wait}s")
    except (OSError, TimeoutError) as e:
        raise RuntimeError(f"--cluster {address}: cannot connect ({e}); {fix}") from None
    try:
        client.wait_for_workers(workers, timeout=wait)
    except TimeoutError:
        joined = len(client.nthreads())
        client.close()
        which = "no worker" if joined == 0 else f"only {joined} of the {workers} workers asked for (--workers)"
        raise RuntimeError(
            f"--cluster {address}: {which} joined the scheduler within {wait:g} s; start workers with "
            f"{_worker_command(address)} (each with mcbf {_core.__version__}), or wait longer with --wait SECONDS"
        ) from None
    return client


def _identity(full: str, wait: float, fix: str, address: str, host: str, port: int) -> str:
    """The type of the dask server at `full` ("Scheduler", "Worker", ...), asked within `wait` s (dask's
    own connect retries a refused connection until its timeout, but waits for ever for the answer of
    a server that accepts and says nothing). Runs in a thread of its own: safe under a running loop."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.core import rpc

    async def ask() -> dict[str, Any]:
        server = rpc(full, timeout=wait)
        try:
            answer: dict[str, Any] = await server.identity()
            return answer
        finally:
            await server.close_rpc()

    async def bounded() -> dict[str, Any]:
        return await asyncio.wait_for(ask(), wait + 1.0)

    try:
        with ThreadPoolExecutor(1, thread_name_prefix="mcbf-campaign-connect") as pool:
            answer = pool.submit(asyncio.run, bounded()).result()
    except TimeoutError:
        raise RuntimeError(
            f"--cluster {address}: something accepts connections there but no dask scheduler answered "
            f"within {wait:g} s; {fix}"
        ) from None
    except OSError:  # dask's connect, after retrying for `wait` s
        reason = _reason(host, port, wait)
        raise RuntimeError(
            f"--cluster {address}: no dask scheduler answered within {wait:g} s ({reason}); {fix}"
        ) from None
    return str(answer.get("type", "server of unknown type"))


def _reason(host: str, port: int, wait: float) -> str:
    """Why dask could not talk to host:port, from a plain TCP connection of this machine's own (dask's
    error, after its retries, may name only the last attempt's timeout)."""
    import socket

    try:
        with socket.create_connection((host, port), timeout=min(wait, 5.0)):
            pass
    except ConnectionRefusedError:
        return "connection refused: nothing listens on that port"
    except socket.gaierror as e:
        return f"host {host} not found: {e.strerror}"
    except TimeoutError:
        return "no answer: a host that is down, or a firewall"
    except OSError as e:
        return e.strerror or str(e)
    return "it accepts connections but drops dask's: not a dask scheduler?"
