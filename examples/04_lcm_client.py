"""04 — what a vehicle's software does with the mcbf-controller daemon over LCM: publish the obstacles
it sees (obstacles_t on MCBF_OBSTACLES) and its measured state (state_t on MCBF_STATE), and apply the
command_t that answers that state (MCBF_COMMAND, matched by state_seq).

This starts the real daemon, `mcbf-controller --scenario turn90`, as a subprocess on the LCM URL
given (--lcm-url, else $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0: multicast that does
not leave this machine; LCM needs a multicast route, e.g. `ip route add 239.0.0.0/8 dev lo`).
Twin: 04_lcm_client.cpp (which runs the same daemon in-process on memq://)."""

import argparse
import os
import subprocess
import sys
import time
from typing import Any

import lcm

import mcbf
from mcbf import _core
from mcbf.lcm.demo import find_app
from mcbf.lcmtypes import command_t, obstacles_t, state_t

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL") or "udpm://239.255.76.67:7667?ttl=0")
url = parser.parse_args().lcm_url

# The scenario the daemon runs; the vehicle's side only needs its start, its period and its obstacles.
scenario = mcbf.load("turn90")
print(f"scenario: {scenario.source}")
controller = mcbf.Controller(scenario)
x = controller.initial_state()
period = controller.period  # how often the vehicle sends its state [s]

# The vehicle's side: one LCM, and a handler that keeps the commands by the state they answer.
lc = lcm.LCM(url)
answers: dict[int, Any] = {}  # state_seq -> command_t


def on_command(channel: str, data: bytes) -> None:
    command = command_t.decode(data)
    answers[command.state_seq] = command


lc.subscribe("MCBF_COMMAND", on_command)

daemon = subprocess.Popen([find_app("mcbf-controller"), "--scenario", scenario.source, "--lcm-url", url, "--quiet"])
try:
    seen = obstacles_t()
    seen.count = len(scenario.obstacles)
    seen.x, seen.y = [o.x for o in scenario.obstacles], [o.y for o in scenario.obstacles]
    seen.radius = [o.radius for o in scenario.obstacles]
    seen.vx, seen.vy = [o.vx for o in scenario.obstacles], [o.vy for o in scenario.obstacles]
    # How well perception knows each one [m]; negative: the controller's default ([safety.uncertainty]).
    seen.position_error = [o.position_error for o in scenario.obstacles]
    seen.radius_error = [o.radius_error for o in scenario.obstacles]

    plant = _core.Msttr(scenario.vehicle)  # the vehicle itself: the model integrated with RK4
    steps = round(scenario.simulation.duration / period)
    substeps = 20
    closest = float("inf")
    unusual = 0
    for seq in range(steps):
        # Time stamps in µs; this vehicle is simulated, so its clock is the simulated time.
        utime = round(seq * period * 1e6)
        seen.utime = utime  # where the discs are at this time (they do not move here)
        state = state_t()
        state.utime, state.seq = utime, seq  # the command that answers this state echoes seq
        state.model = 0  # MSTTR (1: SSTTR)
        state.nx, state.x = len(x), [float(v) for v in x]

        # Send and wait for the answer; a watchdog command (state_seq = -1) is not one. The first state
        # is resent until the daemon, still starting, is subscribed (a resent state gets the same answer).
        deadline = time.monotonic() + (10.0 if seq == 0 else 2.0)
        resend_at = 0.0
        while seq not in answers:
            now = time.monotonic()
            if now > deadline or daemon.poll() is not None:
                sys.exit(f"04_lcm_client: no command answered state {seq}")
            if now >= resend_at:
                lc.publish("MCBF_OBSTACLES", seen.encode())
                lc.publish("MCBF_STATE", state.encode())
                resend_at = now + 0.25
            lc.handle_timeout(50)
        command = answers.pop(seq)

        if command.status != 0:
            unusual += 1
        if seq % 25 == 0:
            print(
                f"t = {utime / 1e6:4.1f} s  tractor at ({x[0]:6.2f}, {x[1]:6.2f}) m, v = {x[2]:4.2f} m/s, "
                f"command {command.status_text}"
            )
        for _ in range(substeps):
            x = _core.rk4_step(plant, x, command.u_safe, period / substeps)
            closest = min(closest, _core.min_clearance(plant, x, scenario.obstacles).distance)
finally:
    daemon.terminate()
    daemon.wait(10)

print(
    f"end: tractor at ({x[0]:.2f}, {x[1]:.2f}) m, v = {x[2]:.2f} m/s; closest approach {closest:.2f} m; "
    f"{unusual} of {steps} commands not ok"
)

# What "it worked" means here: every state was answered (else the loop exited above), no body touched
# an obstacle, and the vehicle stopped at the end of the path, (38, 48) m.
if not (closest > 0.0 and abs(x[0] - 38.0) < 1.0 and abs(x[1] - 48.0) < 1.0 and abs(x[2]) < 0.1):
    sys.exit("04_lcm_client: unexpected result")
