"""The controller from Python: the same C++ object a vehicle runs (reference + LTV-MPC + safety filter)."""

from __future__ import annotations

from mcbf import _core
from mcbf import scenario as scenario_module

_MODELS = {"msttr": _core.ModelKind.MSTTR, "ssttr": _core.ModelKind.SSTTR}
_SCHEMES = {"multi-cbf": _core.SafetyScheme.MULTI_CBF, "ecbf": _core.SafetyScheme.ECBF,
            "none": _core.SafetyScheme.NONE}


def Controller(scenario, model: str | None = None, scheme: str | None = None, overrides: dict | None = None):
    """A controller for `scenario` (a shipped name, a path, or a loaded mcbf._core.Scenario), for the model
    ("msttr", "ssttr") and scheme ("multi-cbf", "ecbf", "none") given, else the scenario's.

    Call `.step(t, x, obstacles)` every `.period` seconds; it returns the command as a dict."""
    sc = scenario if isinstance(scenario, _core.Scenario) else scenario_module.load(scenario, overrides)
    if model is not None and model not in _MODELS:
        raise ValueError(f"model = {model!r}: expected one of {sorted(_MODELS)}")
    if scheme is not None and scheme not in _SCHEMES:
        raise ValueError(f"scheme = {scheme!r}: expected one of {sorted(_SCHEMES)}")
    return _core.Controller(sc, None if model is None else _MODELS[model], None if scheme is None else _SCHEMES[scheme])
