"""Closed-loop simulation of a scenario: the C++ simulator's log as a Run."""

from __future__ import annotations

import os
import warnings
from typing import Any

import numpy as np

from mcbf import _core, names
from mcbf import scenario as scenario_module
from mcbf.run import Run


class SafetyWarning(UserWarning):
    """The run starts where the safety guarantee does not hold (a barrier is already negative: an
    obstacle inside the safety distance, a state past its limit). The filter still acts."""


def simulate(
    scenario: str | os.PathLike[str] | _core.Scenario,
    scheme: str | None = None,
    model: str | None = None,
    overrides: dict[str, Any] | None = None,
) -> Run:
    """Runs `scenario` (a shipped name, a path, or a loaded mcbf._core.Scenario) with the given scheme
    ("multi-cbf", "ecbf", "none") and model ("msttr", "ssttr"); the scenario's own when None."""
    sc = scenario if isinstance(scenario, _core.Scenario) else scenario_module.load(scenario, overrides)
    model = model or scenario_module.model_name(sc)
    scheme = scheme or scenario_module.scheme_name(sc)
    log = _core.simulate(sc, names.model_kind(model), names.safety_scheme(scheme))
    run = run_from_log(log, sc)
    if run.meta["initial_violations"]:
        worst = ", ".join(f"{name} = {h:.3g}" for name, h in run.meta["initial_violations"][:4])
        more = len(run.meta["initial_violations"]) - 4
        warnings.warn(
            f"{sc.source}: at t = 0 {worst}{f' (and {more} more)' if more > 0 else ''} < 0: the start is "
            "inside the safety distance, so the guarantee (Theorem 2) does not hold for this run; the "
            "filter still acts",
            SafetyWarning,
            stacklevel=2,
        )
    return run


def _backup_outcomes(outcomes: np.ndarray) -> dict[str, int]:
    """Steps per backup-check outcome (off, answer, blend, manoeuvre, committed, unverified, ...)."""
    names = _core.backup_outcome_names()
    counts = np.bincount(outcomes.astype(int), minlength=len(names)) if outcomes.size else np.zeros(len(names), int)
    return {names[i]: int(counts[i]) for i in range(len(names)) if counts[i]}


def _margins_by_barrier(log: dict[str, Any], m: int) -> np.ndarray:
    """The safety QP's row margins (M, nb) in the judge's barrier order (the filter names its rows;
    a barrier without a row, e.g. every one without a filter, is NaN)."""
    out = np.full((m, len(log["barrier_names"])), np.nan)
    rows = {name: i for i, name in enumerate(log["margin_names"])}
    margins = np.asarray(log["margins"]).reshape(m, -1)
    for j, name in enumerate(log["barrier_names"]):
        if name in rows:
            out[:, j] = margins[:, rows[name]]
    return out


def run_from_log(log: dict[str, Any], sc: _core.Scenario) -> Run:
    """A Run from the C++ simulator's log dict."""
    K = len(log["t"])
    no = int(log["num_obstacles"])
    vehicle = sc.plant_vehicle  # the simulated vehicle's rectangles: what the clearances were measured from
    footprints = {
        "tractor": (vehicle.tractor.ahead, vehicle.tractor.behind, vehicle.tractor.width),
        "trailer": (vehicle.trailer.ahead, vehicle.trailer.behind, vehicle.trailer.width),
    }
    cpo = np.asarray(log["clearance_per_obstacle"]).reshape(K, 2, no) if no else np.zeros((K, 2, 0))
    obstacles = np.asarray(log["obstacles"]).reshape(K, no, 3) if no else np.zeros((K, 0, 3))
    heading = np.asarray(log["obstacle_heading"]).reshape(K, no) if no else np.zeros((K, 0))
    shapes = list(sc.obstacles) if len(sc.obstacles) == no else []  # what the log's columns are
    barrier = np.asarray(log["barrier"]).reshape(K, -1)
    names = list(log["barrier_names"])
    meta = {
        "gain_warnings": list(log["gain_warnings"]),
        # (name, value) of every barrier of the judged multi-CBF set that is negative at t = 0
        "initial_violations": [(names[i], float(barrier[0, i])) for i in np.flatnonzero(barrier[0] < 0)] if K else [],
        "initial_inside_safety_distance": bool(log["initial_inside_safety_distance"]),
        "initial_in_level_sets": bool(log["initial_in_level_sets"]),
        "mpc_status": np.asarray(log["mpc_status"]).tolist(),
        "filter_status": np.asarray(log["filter_status"]).tolist(),
        "guarantee_steps": int(np.sum(log["guarantee"])),
        "covered_steps": int(np.sum(log["covered"])),
        "dropped_measurements": int(np.sum(log["dropped"])),
        # What the backup check did: steps per outcome, and the most trajectories one step integrated.
        "backup_outcomes": _backup_outcomes(np.asarray(log["backup"])),
        "backup_checks_max": int(np.max(log["backup_checks"], initial=0)),
        "realistic": bool(sc.realistic),
        "declares_uncertainty": bool(sc.declares_uncertainty),
        "source": sc.source,
    }
    return Run(
        scenario=log["scenario"],
        scheme=log["scheme"],
        model=log["model"],
        state_names=list(log["state_names"]),
        input_names=list(log["input_names"]),
        barrier_names=list(log["barrier_names"]),
        status_names=list(_core.controller_status_names()),
        footprints=footprints,
        t=np.asarray(log["t"]),
        x=np.asarray(log["x"]),
        x_ref=np.asarray(log["x_ref"]),
        tractor_pose=np.asarray(log["tractor_pose"]),
        trailer_pose=np.asarray(log["trailer_pose"]),
        ref_tractor_pose=np.asarray(log["ref_tractor_pose"]),
        ref_trailer_pose=np.asarray(log["ref_trailer_pose"]),
        u_nom=np.asarray(log["u_nom"]),
        u_safe=np.asarray(log["u_safe"]),
        barrier=np.asarray(log["barrier"]).reshape(K, -1),
        clearance=np.asarray(log["clearance"]),
        clearance_per_obstacle=cpo,
        obstacles=obstacles,
        obstacle_heading=heading,
        obstacle_kinds=[str(o.kind) for o in shapes],
        obstacle_cores=[np.asarray(o.vertices, dtype=float).tolist() for o in shapes],
        obstacle_errors=np.array([[o.position_error, o.radius_error] for o in shapes], dtype=float).reshape(-1, 2),
        control_t=np.asarray(log["control_t"]),
        status=np.asarray(log["status"]),
        relaxed=np.asarray(log["relaxed"]).astype(bool),
        step_time_us=np.asarray(log["step_time_us"]),
        filter_time_us=np.asarray(log["filter_time_us"]),
        mpc_time_us=np.asarray(log["mpc_time_us"]),
        qp_iterations=np.asarray(log["qp_iterations"]),
        state_max=np.asarray(log["state_max"]),
        input_max=np.asarray(log["input_max"]),
        reference_path=np.asarray(log["reference_path"]),
        path_progress=np.asarray(log["path_progress"]),
        path_distance=np.asarray(log["path_distance"]),
        blocked=np.asarray(log["blocked"]).astype(bool),
        progress=np.asarray(log["progress"]),
        on_detour=np.asarray(log["on_detour"]).astype(bool),
        detour_offset=np.asarray(log["detour_offset"]),
        no_detour=np.asarray(log["no_detour"]).astype(bool),
        predicted_xy=np.asarray(log["predicted_xy"]),
        measured_x=np.asarray(log["measured_x"]),
        seen_obstacles=np.asarray(log["seen_obstacles"]).reshape(-1, no, 3)
        if no
        else np.zeros((len(log["control_t"]), 0, 3)),
        dropped=np.asarray(log["dropped"]).astype(bool),
        uncertainty_exceeded=np.asarray(log["uncertainty_exceeded"]).astype(bool),
        margins=_margins_by_barrier(log, np.asarray(log["control_t"]).size),
        blocking=list(log["blocking"]),
        path_length=float(log["path_length"]),
        path_end=(float(log["path_end"][0]), float(log["path_end"][1])),
        reference_speed=float(log["reference_speed"]),
        finish_distance=float(log["finish_distance"]),
        meta=meta,
    )
