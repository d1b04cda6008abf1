"""The guarantee against the worst estimate the declared bounds allow, in a closed loop of the tests' own.

At every control step the controller is given the state at the corner of its declared box (x1, y1,
θ, ψ each at ± its bound) that makes the nearest obstacle look farthest: the truth is always nearer
than the controller believes, by as much as it was told it could be. The plant drives the wheelbases
at the long end of their declared interval. The loop (controller step, input held over the period,
RK4 at the sub-step by _core.integrate of the longer-wheelbased model) and the judge (each body's
box against each obstacle at every sub-step) are written here, apart from the simulator.

What must hold: no contact, and no step `relaxed` (the filter never has to suspend its promise).
The speed error is left out: under a declared speed error the guarantee is not established
(docs/backup.md says why), and this test would fail for it.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mcbf import _core
from mcbf.campaign import prepare
from mcbf.controller import Controller

PERIOD, SUBSTEP = 0.2, 0.01
BODIES = (_core.Body.TRACTOR, _core.Body.TRAILER)


def _clearance(model, x, obstacles) -> float:
    return min(_core.clearance(model, x, b, o) for b in BODIES for o in obstacles)


def adversarial_run(sc: _core.Scenario, position: float, angle: float, wheelbase: float) -> dict:
    """One run of `sc` with the estimate at its worst corner, the plant's wheelbases (1 + wheelbase)
    times the model's. Returns the least true clearance, the statuses and whether it finished."""
    ctl = Controller(sc, model="msttr", scheme="multi-cbf")
    vehicle = sc.plant_vehicle
    nominal = _core.Msttr(_core.MsttrParams(tractor=vehicle.tractor, trailer=vehicle.trailer))
    p = nominal.params
    truth = _core.Msttr(
        _core.MsttrParams(
            l1=p.l1 * (1 + wheelbase), l2=p.l2 * (1 + wheelbase), tractor=vehicle.tractor, trailer=vehicle.trailer
        )
    )
    corners = list(itertools.product((-position, position), (-position, position), (-angle, angle), (-angle, angle)))
    x = np.asarray(ctl.initial_state(), dtype=float)
    least, statuses, finished = math.inf, {}, False
    for k in range(round(sc.simulation.duration / PERIOD)):
        t = k * PERIOD
        seen = [o.advanced(t) for o in sc.obstacles]
        estimates = []
        for dx, dy, dth, dpsi in corners:
            xe = x.copy()
            xe[[0, 1, 4, 5]] += (dx, dy, dth, dpsi)
            estimates.append((_clearance(nominal, xe, seen), xe))
        command = ctl.step(t, max(estimates, key=lambda e: e[0])[1], seen)
        statuses[command["status_name"]] = statuses.get(command["status_name"], 0) + 1
        finished |= bool(command["finished"])
        u = np.asarray(command["u_safe"], dtype=float)
        for j in range(round(PERIOD / SUBSTEP)):
            x = np.asarray(_core.integrate(truth, x, u, SUBSTEP, SUBSTEP), dtype=float)
            at = t + (j + 1) * SUBSTEP
            least = min(least, _clearance(truth, x, [o.advanced(at) for o in sc.obstacles]))
    return {"least_clearance": least, "statuses": statuses, "finished": finished}


def declared(doc: dict, position: float, angle: float, wheelbase: float) -> _core.Scenario:
    u = doc.setdefault("safety", {}).setdefault("uncertainty", {})
    u["state"] = {"x1": position, "y1": position, "theta": angle, "psi": angle}
    l1, l2 = 2.5, 5.5  # the shipped scenarios' model
    u["l1"] = [l1 * (1 - wheelbase), l1 * (1 + wheelbase)]
    u["l2"] = [l2 * (1 - wheelbase), l2 * (1 + wheelbase)]
    return _core.parse_scenario(_core.toml_dumps(doc), "adversarial")


# docs/uncertainty.md's declared state noise without its speed (0.6 m per axis, 0.12 rad), and a
# milder one on cluttered, whose gates the full bounds close; wheelbases 10 % longer than the model's.
CASES = [("turn90", 10, 0.6, 0.12, 0.1, 8), ("cluttered", 3, 0.3, 0.03, 0.1, 3)]


@pytest.mark.parametrize("name,n,position,angle,wheelbase,min_finished", CASES)
def test_the_worst_estimate_within_its_bounds_never_brings_a_contact_or_a_relaxed_step(
    name, n, position, angle, wheelbase, min_finished
):
    spec = prepare(name, seed=1)
    finished = 0
    for i in range(n):
        sc = declared(spec.variation_document(i), position, angle, wheelbase)
        assert sc.simulation.substep == SUBSTEP and sc.mpc.ts == PERIOD
        r = adversarial_run(sc, position, angle, wheelbase)
        assert r["least_clearance"] > 0.0, f"{name} variation {i}: contact ({r})"
        assert "relaxed" not in r["statuses"], f"{name} variation {i}: relaxed steps ({r['statuses']})"
        finished += r["finished"]
    # Safe by standing still would pass the above: most runs must get there too.
    assert finished >= min_finished, f"{name}: {finished} of {n} finished"


def test_the_same_adversary_brings_contacts_when_nothing_is_declared():
    """The adversary has teeth: the same errors undeclared (the filter's margins do not cover them)
    bring the truth into contact (3 of turn90's first 10 variations when this was written)."""
    spec = prepare("turn90", seed=1)
    contacts = 0
    for i in range(10):
        sc = _core.parse_scenario(_core.toml_dumps(spec.variation_document(i)), "undeclared")
        contacts += adversarial_run(sc, 0.6, 0.12, 0.1)["least_clearance"] <= 0.0
    assert contacts >= 1
