"""A finished closed-loop run as numpy arrays in one object, saved to and loaded from a directory.

Every signal lives on the plant's sub-step grid `t` (K samples); the per-control-step signals
(statuses, solve times) live on `control_t` (M samples). A run from the in-process simulator and a run
rebuilt from an LCM log have the same layout, so metrics, plots and reports take either.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from mcbf.viz.outline import DISC, Shape

BODIES = ("tractor", "trailer")

_ARRAYS = (
    "t",
    "x",
    "x_ref",
    "tractor_pose",
    "trailer_pose",
    "ref_tractor_pose",
    "ref_trailer_pose",
    "u_nom",
    "u_safe",
    "barrier",
    "clearance",
    "clearance_per_obstacle",
    "obstacles",
    "obstacle_heading",
    "obstacle_errors",
    "control_t",
    "status",
    "relaxed",
    "step_time_us",
    "filter_time_us",
    "mpc_time_us",
    "qp_iterations",
    "state_max",
    "input_max",
    "reference_path",
    "path_progress",
    "path_distance",
    "blocked",
    "progress",
    "on_detour",
    "detour_offset",
    "no_detour",
    "predicted_xy",
    "margins",
    "measured_x",
    "seen_obstacles",
    "dropped",
    "uncertainty_exceeded",
)


@dataclass
class Run:
    """One run of one scheme on one model. Shapes: K sub-steps, M control steps, nx states, nu inputs,
    nb barriers, no obstacles."""

    scenario: str
    scheme: str
    model: str
    state_names: list[str]
    input_names: list[str]
    barrier_names: list[str]
    status_names: list[str]
    footprints: dict[str, tuple[float, float, float]]  # body -> (ahead, behind, width) [m]
    t: np.ndarray  # (K,) [s]
    x: np.ndarray  # (K, nx)
    x_ref: np.ndarray  # (K, nx)
    tractor_pose: np.ndarray  # (K, 3) x, y, heading
    trailer_pose: np.ndarray  # (K, 3)
    ref_tractor_pose: np.ndarray  # (K, 3)
    ref_trailer_pose: np.ndarray  # (K, 3)
    u_nom: np.ndarray  # (K, nu) physical input the nominal controller asked for (held)
    u_safe: np.ndarray  # (K, nu) physical input applied (held)
    barrier: np.ndarray  # (K, nb) barrier values h_i [m²] (or [rad] for state limits)
    clearance: np.ndarray  # (K, 2) exact rectangle-to-disc signed distance, min over obstacles [m]
    clearance_per_obstacle: np.ndarray  # (K, 2, no)
    obstacles: np.ndarray  # (K, no, 3) x, y, radius over time (a shape's radius: the growth of its core)
    control_t: np.ndarray  # (M,) [s]
    status: np.ndarray  # (M,) int, index into status_names
    relaxed: np.ndarray  # (M,) bool: the safety QP needed its slack: no guarantee at that step
    step_time_us: np.ndarray  # (M,) whole controller step [µs]
    filter_time_us: np.ndarray  # (M,)
    mpc_time_us: np.ndarray  # (M,)
    qp_iterations: np.ndarray  # (M, 2) MPC QP, safety QP
    state_max: np.ndarray  # (nx,) |x_i| bounds (inf = none)
    input_max: np.ndarray  # (nu,) |u_i| bounds
    reference_path: np.ndarray  # (P, 2) the reference tractor path, densely sampled
    # Progress along the path: the judge's own projection of the true state on every sample, and the
    # controller's view on every control step.
    path_progress: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (K,) arc length of the closest point [m]
    path_distance: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (K,) tractor point to the path [m]
    blocked: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # (M,) the controller said blocked
    progress: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (M,) the controller's progress [m]
    on_detour: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # (M,) tracking a detour
    detour_offset: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (M,) its lateral offset [m]
    no_detour: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # (M,) obstructed, no detour passed
    blocking: list[str] = field(default_factory=list)  # (M,) when blocked: the barriers holding it
    # The controller's plan and its safety QP, per control step.
    predicted_xy: np.ndarray = field(
        default_factory=lambda: np.zeros((0, 0))
    )  # (M, 2(N+1)) MPC's predicted tractor points x0, y0, ... [m]
    margins: np.ndarray = field(
        default_factory=lambda: np.zeros((0, 0))
    )  # (M, nb) row margin b − a·w_safe per barrier (NaN: no row)
    # What the controller was given ([sensing]) beside the truth above, per control step.
    measured_x: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (M, nx) the state it stepped on
    seen_obstacles: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))  # (M, no, 3) as it was told
    dropped: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # (M,) measurement lost, command held
    # (M,) the consistency monitor found the world beyond the declared uncertainty (latched): the
    # guarantee is not claimed for it
    uncertainty_exceeded: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    # What each obstacle is (a run saved before shapes has none: discs, heading 0).
    obstacle_heading: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (K, no) [rad]
    obstacle_kinds: list[str] = field(default_factory=list)  # (no,) "disc", "box", "segment", "polygon"
    obstacle_cores: list[list[list[float]]] = field(default_factory=list)  # (no,) its core's (n, 2), own frame
    # (no, 2) each obstacle's own declared [position_error, radius_error] [m]; negative: the
    # controller's default ([safety.uncertainty]). From a log: as its last obstacle messages said.
    obstacle_errors: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    path_length: float = float("nan")  # [m]
    path_end: tuple[float, float] = (float("nan"), float("nan"))  # the path's end (tractor point) [m]
    reference_speed: float = float("nan")  # the reference's cruise speed [m/s]
    finish_distance: float = float("nan")  # the path's end is reached within this [m]
    meta: dict[str, Any] = field(default_factory=dict[str, Any])

    @property
    def label(self) -> str:
        return f"{self.model.upper()} {self.scheme}"

    @property
    def slug(self) -> str:
        return f"{self.model}_{self.scheme}".replace("-", "")

    def obstacle_shapes(self) -> list[Shape]:
        """Each obstacle's kind and core (discs when the run does not say)."""
        count = self.obstacles.shape[1] if self.obstacles.ndim == 3 else 0
        if len(self.obstacle_kinds) != count or len(self.obstacle_cores) != count:
            return [DISC] * count
        return [
            Shape(kind, np.asarray(core, dtype=float).reshape(-1, 2))
            for kind, core in zip(self.obstacle_kinds, self.obstacle_cores)
        ]

    def obstacle_headings(self) -> np.ndarray:
        """(K, no) every obstacle's heading at every sample [rad] (0 when the run does not say)."""
        if self.obstacle_heading.shape == self.obstacles.shape[:2]:
            return self.obstacle_heading
        return np.zeros(self.obstacles.shape[:2])

    def save(self, directory: str | Path) -> Path:
        """Writes run_<slug>.npz and run_<slug>.json into `directory`; returns the npz path."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAYS}
        npz = directory / f"run_{self.slug}.npz"
        np.savez_compressed(npz, **arrays)  # type: ignore[arg-type]  # numpy's stub reads **arrays as its allow_pickle: bool
        header = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _ARRAYS}
        (directory / f"run_{self.slug}.json").write_text(json.dumps(header, indent=1, default=_jsonable))
        return npz

    @staticmethod
    def load(npz_path: str | Path) -> Run:
        npz_path = Path(npz_path)
        header = json.loads(npz_path.with_suffix(".json").read_text())
        header["footprints"] = {k: tuple(v) for k, v in header["footprints"].items()}
        header["path_end"] = tuple(header.get("path_end", (float("nan"), float("nan"))))
        with np.load(npz_path) as data:  # runs saved before a field existed lack it: its default
            arrays = {name: data[name] for name in _ARRAYS if name in data.files}
        return Run(**header, **arrays)


def load_runs(directory: str | Path) -> list[Run]:
    """All runs saved in a directory, in a stable order."""
    paths = sorted(Path(directory).glob("run_*.npz"))
    if not paths:
        raise FileNotFoundError(f"{directory}: no run_*.npz files (is this the output directory of `mcbf run`?)")
    return [Run.load(p) for p in paths]


def _jsonable(value: object) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")
