"""mcbf: multiple control barrier functions, a real-time safety layer for articulated vehicles."""

from mcbf import _core
from mcbf._core import ScenarioError, __version__

__all__ = ["_core", "__version__", "ScenarioError"]
