"""Running a campaign's variations: in this process, on a local Dask cluster, or on a running one.

The work is cut into batches of consecutive variations (one Dask task each, to amortise the task
overhead over several 0.1-0.3 s simulations). A task receives the campaign's spec (the scenario's
document, the ranges, the seed, the model/scheme pairs) and a range of variation indices; it draws
each variation from (seed, index) itself, so nothing about a variation travels but its index, and
returns one row of numbers per variation and pair. Rows are put back by index, so the results are the
same whatever the number of workers, the batch size and the order in which tasks finish.

Workers of a remote cluster need the same mcbf (and its _core) importable: install the package on
them (the campaign checks the version).
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Callable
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


def execute(
    spec: CampaignSpec,
    n: int,
    workers: int | None = None,
    cluster: str | None = None,
    batch: int | None = None,
    show_progress: bool = True,
) -> Results:
    """Runs variations 0..n-1 of spec. cluster: the address of a running dask.distributed scheduler
    ("tcp://host:8786"); otherwise `workers` processes on this machine (default: every core) through a
    dask LocalCluster, or this process alone when workers == 1."""
    if n < 1:
        raise ValueError(f"--n {n}: expected at least 1 variation")
    if workers is not None and workers < 1:
        raise ValueError(f"--workers {workers}: expected at least 1")
    if batch is not None and batch < 1:
        raise ValueError(f"--batch {batch}: expected at least 1")
    started = time.perf_counter()
    labels = spec.labels
    values = {lb: np.full((n, len(FIELDS)), np.nan) for lb in labels}
    timing = {lb: np.full((n, len(TIMING_FIELDS)), np.nan) for lb in labels}
    errors: list[tuple[int, str | None, str]] = []

    def collect(out: dict[str, Any]) -> None:
        s = out["start"]
        for lb in labels:
            k = len(out["values"][lb])
            values[lb][s : s + k] = out["values"][lb]
            timing[lb][s : s + k] = out["timing"][lb]
        errors.extend(out["errors"])

    if cluster is None and (workers or os.cpu_count() or 1) == 1:
        size = batch or default_batch(n, 1)
        bounds = _bounds(n, size)
        for lo, hi in _progress(bounds, show_progress, n, len(bounds)):
            collect(run_batch(spec, lo, hi))
        executor, used = "in-process", 1
    else:
        executor, used, size, bounds = _run_dask(spec, n, workers, cluster, batch, show_progress, collect)
    errors.sort(key=lambda e: (e[0], e[1] or ""))
    return Results(values, timing, errors, time.perf_counter() - started, executor, used, size, len(bounds))


def _bounds(n: int, size: int) -> list[tuple[int, int]]:
    return [(lo, min(n, lo + size)) for lo in range(0, n, size)]


def _progress(items, show: bool, n: int, tasks: int):
    from mcbf.progress import progress

    return progress(items, desc=f"campaign: {n} variations in {tasks} tasks", disable=not show, total=tasks)


def _run_dask(
    spec: CampaignSpec,
    n: int,
    workers: int | None,
    cluster: str | None,
    batch: int | None,
    show_progress: bool,
    collect: Callable[[dict[str, Any]], None],
):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as e:  # a dependency (tools/requirements.lock), but say what is missing
        raise RuntimeError(
            f"mcbf campaign needs dask.distributed for parallel runs ({e}); "
            "pip install dask distributed, or use --workers 1"
        ) from None
    local = None
    if cluster is None:
        count = workers or os.cpu_count() or 1
        # Processes, one thread each: a simulation holds the GIL between its C++ calls.
        local = LocalCluster(
            n_workers=count, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
        )
        client = Client(local)
        executor = f"dask LocalCluster ({count} processes)"
    else:
        try:
            client = Client(cluster, timeout="20s")
        except OSError as e:
            raise RuntimeError(
                f"--cluster {cluster}: cannot reach a dask scheduler there ({e}); start one with "
                "`dask scheduler` and workers with `dask worker ADDRESS` (each with mcbf "
                "installed)"
            ) from None
        executor = f"dask cluster {cluster}"
    try:
        slots = sum(client.nthreads().values()) or 1
        size = batch or default_batch(n, slots)
        bounds = _bounds(n, size)
        shared = client.scatter(spec, broadcast=True)  # once per worker, not once per task
        futures = [client.submit(run_batch, shared, lo, hi, pure=False) for lo, hi in bounds]
        for future in _progress(as_completed(futures), show_progress, n, len(futures)):
            collect(future.result())
            future.release()
        return executor, slots, size, bounds
    finally:
        client.close()
        if local is not None:
            local.close()
