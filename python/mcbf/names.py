"""The names of the vehicle models and safety schemes, as scenario files, the command line and the
Python API spell them, and the C++ enums they stand for: the one table every module uses."""

from __future__ import annotations

from mcbf import _core

#: model name -> mcbf::ModelKind
MODELS = {"msttr": _core.ModelKind.MSTTR, "ssttr": _core.ModelKind.SSTTR}
#: scheme name -> mcbf::SafetyScheme ("ecbf" is the paper's tractor-only ECBF, for the SSTTR)
SCHEMES = {"multi-cbf": _core.SafetyScheme.MULTI_CBF, "ecbf": _core.SafetyScheme.ECBF, "none": _core.SafetyScheme.NONE}
#: The paper's comparison (Fig. 2-5): the MSTTR with multiple CBFs, the SSTTR with the paper's ECBF,
#: and the SSTTR with multiple CBFs.
COMPARE_RUNS = (("msttr", "multi-cbf"), ("ssttr", "ecbf"), ("ssttr", "multi-cbf"))


def model_kind(name: str, what: str = "model") -> _core.ModelKind:
    """The enum of a model name; ValueError naming `what` and the choices otherwise."""
    if name not in MODELS:
        raise ValueError(f"{what} = {name!r}: expected one of {sorted(MODELS)}")
    return MODELS[name]


def safety_scheme(name: str, what: str = "scheme") -> _core.SafetyScheme:
    """The enum of a scheme name; ValueError naming `what` and the choices otherwise."""
    if name not in SCHEMES:
        raise ValueError(f"{what} = {name!r}: expected one of {sorted(SCHEMES)}")
    return SCHEMES[name]


def model_name(kind: _core.ModelKind) -> str:
    return next(name for name, k in MODELS.items() if k == kind)


def scheme_name(scheme: _core.SafetyScheme) -> str:
    return next(name for name, s in SCHEMES.items() if s == scheme)
