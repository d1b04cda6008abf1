"""03 — a shipped scenario with a few values changed, simulated in closed loop (the controller at its
period, the plant integrated with RK4 in between), and the run summarised.
Twin: 03_scenario_overrides.cpp."""

import sys

import mcbf

# Dotted keys of the scenario format (scenarios/README.md), with indices into arrays of tables. They
# are applied to the file's text before it is parsed, so each is validated like a value in the file.
overrides = {
    "obstacles[0].radius": 2.5,  # a bigger disc on the inside of the turn
    "obstacles[1].y": -1.5,  # the other one 1 m closer to the approach straight
    "reference.speed": 3.0,  # cruise at 3 m/s instead of 4
}
scenario = mcbf.load("turn90", overrides=overrides)
print(f"scenario: {scenario.source}")

run = mcbf.simulate(scenario)  # its own model and scheme; simulate(scenario, scheme=..., model=...) to change them
summary = mcbf.summarize(run)
clearance = summary["min_clearance_m"]
print(
    f"{run.model}, {run.scheme}: collided: {'yes' if summary['collided'] else 'no'}, "
    f"closest approach tractor {clearance['tractor']:.2f} m, trailer {clearance['trailer']:.2f} m"
)
print(
    f"{summary['control_steps']} control steps, {summary['relaxed_steps']} relaxed; "
    f"tractor at ({run.x[-1, 0]:.2f}, {run.x[-1, 1]:.2f}) m at t = {run.t[-1]:.1f} s"
)

# A wrong value is refused with the file, the key and what was expected.
try:
    mcbf.load("turn90", overrides={"obstacles[0].radius": -1.0})
    refused = False
except mcbf.ScenarioError as e:
    print(f"refused: {e}")
    refused = "obstacles[0].radius" in str(e)

# What "it worked" means here: the overrides were applied, the run kept clear of both obstacles within
# the input bounds, and the wrong value was refused.
ok = (
    scenario.obstacles[0].radius == 2.5
    and scenario.reference.speed == 3.0
    and not summary["collided"]
    and summary["input_bound_violations"] == 0
    and refused
)
if not ok:
    sys.exit("03_scenario_overrides: unexpected result")
