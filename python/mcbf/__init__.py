"""mcbf: multiple control barrier functions, a real-time safety layer for articulated vehicles.

    import mcbf
    import numpy as np
    run = mcbf.simulate("turn90", scheme="multi-cbf", model="msttr")   # a Run of numpy arrays
    print(mcbf.summarize(run)["min_clearance_m"])

    controller = mcbf.Controller("turn90")                              # the C++ controller a vehicle runs
    x = controller.initial_state()
    command = controller.step(0.0, x, np.array([[34.29, 6.66, 2.0]]))    # obstacles: [x, y, radius]
    command["u_safe"], command["status_name"]

What is here: Controller, simulate, load / shipped (scenarios), Run, summarize / summary (metrics),
the names of models and schemes, ScenarioError and SafetyWarning. The C++ classes themselves (models,
the safety filter, the QP solver, the reference, the MPC, ...) are in mcbf._core; the subpackages are
campaign (perturbed runs), lcm (logs, monitor, demo), viz (figures, animations) and bench.
"""

from mcbf import _core
from mcbf._core import Obstacle, Scenario, ScenarioError, __version__
from mcbf.controller import Controller
from mcbf.metrics import summarize, summary
from mcbf.names import MODELS, SCHEMES
from mcbf.run import Run, load_runs
from mcbf.scenario import load, shipped
from mcbf.simulation import SafetyWarning, simulate

__all__ = [
    "Controller",
    "simulate",
    "load",
    "shipped",
    "Run",
    "load_runs",
    "summarize",
    "summary",
    "Scenario",
    "Obstacle",
    "ScenarioError",
    "SafetyWarning",
    "MODELS",
    "SCHEMES",
    "__version__",
    "_core",
]
