"""The controller from Python: the same C++ object a vehicle runs (reference + LTV-MPC + safety filter)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from mcbf import _core, names
from mcbf import scenario as scenario_module


class Controller:
    """Reference + LTV-MPC + safety filter of a scenario, for one vehicle model.

    `scenario` is a shipped name ("turn90"), a path, or a loaded Scenario; `model` ("msttr", "ssttr")
    and `scheme` ("multi-cbf", "ecbf", "none") default to the scenario's; `overrides` are dotted keys
    of the scenario format (see mcbf.load). Call `step(t, x, obstacles)` every `period` seconds.
    """

    def __init__(
        self,
        scenario: str | _core.Scenario,
        model: str | None = None,
        scheme: str | None = None,
        overrides: dict[str, Any] | None = None,
    ):
        sc = scenario if isinstance(scenario, _core.Scenario) else scenario_module.load(scenario, overrides)
        self.scenario: _core.Scenario = sc
        self.model: str = model or scenario_module.model_name(sc)
        self.scheme: str = scheme or scenario_module.scheme_name(sc)
        self._impl: _core.ControllerMsttr | _core.ControllerSsttr = _core.Controller(
            sc, names.model_kind(self.model), names.safety_scheme(self.scheme)
        )

    def step(
        self, t: float, x: ArrayLike, obstacles: Any = None, strict: bool = True, plan: bool = True
    ) -> dict[str, Any]:
        """One control step at time t [s], state x, obstacles (a list of Obstacle, or an (n, 3) array of
        [x, y, radius] or (n, 5) of [x, y, radius, vx, vy]). Returns the command: u_safe (apply it),
        u_nom, status and status_name, the MPC's and the filter's statuses, iterations and times, and
        every barrier's value and margin. strict=True refuses non-finite input with ValueError;
        strict=False hands it to the controller as a vehicle would (see the status).
        plan=True runs the look-ahead (plan()) once the command is computed, as simulate() does; with
        plan=False call plan() yourself (after applying the command, or on a thread of your own)."""
        command = self._impl.step(t, x, obstacles, strict)
        if plan:
            self._impl.plan()
        return command

    def plan(self) -> int:
        """With detour.deferred (the default): the look-ahead (detour check and candidates) of the last step,
        run after its command is out; step(plan=True) calls it. Returns the samples examined (0: nothing
        new to answer, or the look-ahead runs inside the step)."""
        return self._impl.plan()

    def fail_safe_command(self) -> dict[str, Any]:
        """What a watchdog sends when the state stream is stale: brake to a stop, steering held."""
        return self._impl.fail_safe_command()

    def reset(self) -> None:
        """Forgets warm starts, the held nominal input and the last applied input."""
        self._impl.reset()

    def initial_state(self) -> np.ndarray:
        """The scenario's initial state (its reference's start with the scenario's initial offsets)."""
        return self._impl.initial_state()

    def reference_state(self, t: float) -> np.ndarray:
        return self._impl.reference_state(t)

    def reference_input(self, t: float) -> np.ndarray:
        return self._impl.reference_input(t)

    @property
    def period(self) -> float:
        """The period step() should be called at [s]."""
        return self._impl.period

    @property
    def mpc_period(self) -> float:
        return self._impl.mpc_period

    @property
    def reference_duration(self) -> float:
        return self._impl.reference_duration

    @property
    def capacity(self) -> int:
        """The most obstacles one step takes."""
        return self._impl.capacity

    def __repr__(self) -> str:
        return f"Controller({self.scenario.name!r}, model={self.model!r}, scheme={self.scheme!r})"
