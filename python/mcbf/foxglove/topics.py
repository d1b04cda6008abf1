"""The topics of an mcbf run in Foxglove, their schemas, and the JSON messages of the time series.

An MCAP file of a Run (mcap_export) and the live bridge (bridge) publish the same topics with the same
schemas, so one layout (layout.json) opens either:

  /mcbf/reference   foxglove.SceneUpdate      the reference path and the finish circle (once)
  /mcbf/obstacles   foxglove.SceneUpdate      obstacles as their shapes, with safety outlines (when they change)
  /mcbf/vehicle     foxglove.SceneUpdate      both bodies' footprints, the hitch, the barrier points
  /mcbf/plan        foxglove.SceneUpdate      the MPC's predicted tractor path, per control step
  /mcbf/tf          foxglove.FrameTransforms  world -> tractor, world -> trailer (a 3D panel can follow)
  /mcbf/state       mcbf.State (JSON)         states, reference states, clearances, path distance
  /mcbf/barriers    mcbf.Barriers (JSON)      every barrier's h (and margin, when the source has it),
                                              grouped: obstacle barriers per body [m²], limits per unit
  /mcbf/inputs      mcbf.Inputs (JSON)        nominal and safe input, with their bounds
  /mcbf/status      mcbf.Status (JSON)        controller status per control step, blocking, step times
  /mcbf/events      foxglove.Log              status changes, collisions, finishing

JSON has no NaN or infinity: a value that is not finite (an unbounded input, an undefined barrier) is
null.
"""

from __future__ import annotations

import math
from typing import Any

from mcbf import barriers as barrier_kinds

REFERENCE = "/mcbf/reference"
OBSTACLES = "/mcbf/obstacles"
VEHICLE = "/mcbf/vehicle"
PLAN = "/mcbf/plan"
TRANSFORMS = "/mcbf/tf"
STATE = "/mcbf/state"
BARRIERS = "/mcbf/barriers"
INPUTS = "/mcbf/inputs"
STATUS = "/mcbf/status"
EVENTS = "/mcbf/events"

#: topic -> schema name, as a Foxglove reader sees them.
SCHEMAS = {
    REFERENCE: "foxglove.SceneUpdate",
    OBSTACLES: "foxglove.SceneUpdate",
    VEHICLE: "foxglove.SceneUpdate",
    PLAN: "foxglove.SceneUpdate",
    TRANSFORMS: "foxglove.FrameTransforms",
    STATE: "mcbf.State",
    BARRIERS: "mcbf.Barriers",
    INPUTS: "mcbf.Inputs",
    STATUS: "mcbf.Status",
    EVENTS: "foxglove.Log",
}

#: The world frame of every scene entity and transform.
WORLD = "world"

#: A limit's unit as a key of mcbf.Barriers' "limit" object (message paths cannot hold "/").
UNIT_KEYS = {"rad": "rad", "m/s": "m_per_s", "m/s²": "m_per_s2"}

_NUMBER = {"type": ["number", "null"]}
_NAMED_NUMBERS = {"type": "object", "additionalProperties": _NUMBER}
_BARRIER_LIST = {
    "type": "array",
    "items": {
        "type": "object",
        "properties": {"name": {"type": "string"}, "h": _NUMBER, "margin": _NUMBER},
        "required": ["name", "h"],
    },
}

JSON_SCHEMAS = {
    "mcbf.State": {
        "title": "mcbf.State",
        "type": "object",
        "description": "The vehicle's state on the plant's grid (SI units, radians).",
        "properties": {
            "t": {"type": "number", "description": "time [s]"},
            "x": {**_NAMED_NUMBERS, "description": "state by name (x1, y1 [m], v [m/s], a [m/s²], angles [rad])"},
            "x_ref": {**_NAMED_NUMBERS, "description": "the reference state by name"},
            "clearance_m": {
                **_NAMED_NUMBERS,
                "description": "per body: exact signed distance to the nearest "
                "obstacle disc [m] (< 0: collision; null: no obstacles)",
            },
            "path_distance_m": {**_NUMBER, "description": "tractor point to the path [m]"},
            "path_progress_m": {**_NUMBER, "description": "arc length of the closest path point [m]"},
        },
        "required": ["t", "x"],
    },
    "mcbf.Barriers": {
        "title": "mcbf.Barriers",
        "type": "object",
        "description": "Every barrier's value h (>= 0: safe) and, from the controller's diagnostics, its QP row's "
        "margin b - a u (>= 0: satisfied).",
        "properties": {
            "t": {"type": "number", "description": "time [s]"},
            "obstacle": {
                "type": "object",
                "additionalProperties": _BARRIER_LIST,
                "description": "per body: h = |p - o|² - (ρ + r)² of each barrier point and obstacle [m²]",
            },
            "limit": {
                "type": "object",
                "additionalProperties": _BARRIER_LIST,
                "description": "per unit (rad, m_per_s, m_per_s2): h = limit ∓ x of each state limit",
            },
            "min_obstacle": {**_NAMED_NUMBERS, "description": "per body: the smallest obstacle barrier [m²]"},
            "closest": {"type": "string", "description": "the obstacle barrier with the smallest h"},
        },
        "required": ["t", "obstacle", "limit"],
    },
    "mcbf.Inputs": {
        "title": "mcbf.Inputs",
        "type": "object",
        "description": "The nominal (MPC) and the safe (applied) input by name, with their bounds (SI units).",
        "properties": {
            "t": {"type": "number", "description": "time [s]"},
            "nominal": _NAMED_NUMBERS,
            "safe": _NAMED_NUMBERS,
            "upper": _NAMED_NUMBERS,
            "lower": _NAMED_NUMBERS,
        },
        "required": ["t", "nominal", "safe"],
    },
    "mcbf.Status": {
        "title": "mcbf.Status",
        "type": "object",
        "description": "One control step: the controller's status and what it did.",
        "properties": {
            "t": {"type": "number", "description": "time of the state it answered [s]"},
            "status": {"type": "string", "description": "mcbf::ControllerStatus (ok, blocked, relaxed, ...)"},
            "code": {"type": "integer"},
            "relaxed": {"type": "boolean", "description": "the safety QP used its slack: no guarantee at this step"},
            "blocked": {"type": "boolean"},
            "blocking": {"type": "string", "description": "when blocked: the barriers holding the vehicle"},
            "on_detour": {"type": "boolean"},
            "no_detour": {"type": "boolean"},
            "progress_m": _NUMBER,
            "detour_offset_m": _NUMBER,
            "step_time_us": _NUMBER,
            "filter_time_us": _NUMBER,
            "mpc_time_us": _NUMBER,
            "mpc_iterations": {"type": "integer"},
            "filter_iterations": {"type": "integer"},
        },
        "required": ["t", "status", "code"],
    },
}


def number(value) -> float | None:
    """A JSON number: None for NaN and infinities."""
    v = float(value)
    return v if math.isfinite(v) else None


def log_time_ns(t: float) -> int:
    """A message's log time [ns] from a time in seconds."""
    return round(t * 1e9)


def named(names, values) -> dict[str, Any]:
    return {n: number(v) for n, v in zip(names, values)}


def state_message(
    t: float, state_names, x, x_ref=None, clearance=None, path_distance=None, path_progress=None
) -> dict[str, Any]:
    msg = {"t": float(t), "x": named(state_names, x)}
    if x_ref is not None:
        msg["x_ref"] = named(state_names, x_ref)
    if clearance is not None:
        msg["clearance_m"] = {"tractor": number(clearance[0]), "trailer": number(clearance[1])}
    if path_distance is not None:
        msg["path_distance_m"] = number(path_distance)
    if path_progress is not None:
        msg["path_progress_m"] = number(path_progress)
    return msg


def barriers_message(t: float, names, h, margin=None) -> dict[str, Any]:
    """mcbf.Barriers of one sample; `names` as the library writes them (see mcbf.barriers)."""
    obstacle: dict[str, list[Any]] = {}
    limit: dict[str, list[Any]] = {}
    lowest: dict[str, float] = {}
    closest, closest_h = "", math.inf
    for i, name in enumerate(names):
        kind = barrier_kinds.parse(name)
        entry = {"name": name, "h": number(h[i])}
        if margin is not None:
            entry["margin"] = number(margin[i])
        if kind.kind == "obstacle":
            obstacle.setdefault(kind.body, []).append(entry)
            if math.isfinite(h[i]):
                lowest[kind.body] = min(lowest.get(kind.body, math.inf), float(h[i]))
                if h[i] < closest_h:
                    closest, closest_h = name, float(h[i])
        else:
            limit.setdefault(UNIT_KEYS[kind.unit], []).append(entry)
    return {"t": float(t), "obstacle": obstacle, "limit": limit, "min_obstacle": lowest, "closest": closest}


def inputs_message(t: float, input_names, u_nom, u_safe, input_max=None) -> dict[str, Any]:
    msg = {"t": float(t), "nominal": named(input_names, u_nom), "safe": named(input_names, u_safe)}
    if input_max is not None:
        msg["upper"] = named(input_names, input_max)
        msg["lower"] = named(input_names, [-float(b) for b in input_max])
    return msg


def status_message(
    t: float,
    status: str,
    code: int,
    relaxed: bool,
    blocked: bool,
    blocking: str = "",
    on_detour: bool = False,
    no_detour: bool = False,
    progress_m=math.nan,
    detour_offset_m=math.nan,
    step_time_us=math.nan,
    filter_time_us=math.nan,
    mpc_time_us=math.nan,
    mpc_iterations: int = 0,
    filter_iterations: int = 0,
) -> dict[str, Any]:
    return {
        "t": float(t),
        "status": status,
        "code": int(code),
        "relaxed": bool(relaxed),
        "blocked": bool(blocked),
        "blocking": blocking,
        "on_detour": bool(on_detour),
        "no_detour": bool(no_detour),
        "progress_m": number(progress_m),
        "detour_offset_m": number(detour_offset_m),
        "step_time_us": number(step_time_us),
        "filter_time_us": number(filter_time_us),
        "mpc_time_us": number(mpc_time_us),
        "mpc_iterations": int(mpc_iterations),
        "filter_iterations": int(filter_iterations),
    }
