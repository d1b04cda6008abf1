"""02 — the loop a vehicle integrator writes: the controller of the shipped scenario "turn90"
(reference path + LTV-MPC + multi-CBF safety filter) stepped every period with the measured state
and the obstacles; here an RK4-integrated model plays the vehicle.
Twin: 02_controller_loop.cpp."""

import sys

import mcbf
from mcbf import _core

controller = mcbf.Controller("turn90")  # a shipped name, or the path of your own scenario file
scenario = controller.scenario
print(f"scenario: {scenario.source}")

# The plant: the controller's own model (the MSTTR with the scenario's vehicle), integrated with RK4
# in 20 sub-steps per control period, the input held in between as a vehicle's actuators would.
plant = _core.Msttr(scenario.vehicle)
substeps = 20
# A vehicle gets these from its perception at every step; here they are the scenario's (static) discs.
obstacles = list(scenario.obstacles)

x = controller.initial_state()  # the scenario's start: its reference at t = 0 moved by [initial]
period = controller.period  # [s]: call step() this often
steps = round(scenario.simulation.duration / period)
closest = float("inf")
unusual = 0
for k in range(steps):
    t = k * period
    command = controller.step(t, x, obstacles)
    if command["status_name"] != "ok":  # "relaxed", "mpc_fallback", ...: see ControllerStatus
        unusual += 1
    if k % 25 == 0:
        print(
            f"t = {t:4.1f} s  tractor at ({x[0]:6.2f}, {x[1]:6.2f}) m, v = {x[2]:4.2f} m/s, "
            f"status {command['status_name']}"
        )
    for _ in range(substeps):
        x = _core.rk4_step(plant, x, command["u_safe"], period / substeps)
        closest = min(closest, _core.min_clearance(plant, x, obstacles).distance)

print(
    f"end: tractor at ({x[0]:.2f}, {x[1]:.2f}) m, v = {x[2]:.2f} m/s; closest approach {closest:.2f} m; "
    f"{unusual} of {steps} steps not ok"
)

# What "it worked" means here: no body touched an obstacle, and the vehicle stopped at the end of the
# path, (38, 48) m.
if not (closest > 0.0 and abs(x[0] - 38.0) < 1.0 and abs(x[1] - 48.0) < 1.0 and abs(x[2]) < 0.1):
    sys.exit("02_controller_loop: unexpected result")
