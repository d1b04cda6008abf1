"""The backup check's invariance, checked independently of its C++.

From states sampled on the boundary of the set the check verifies (an obstacle ahead, moved until the
check's verdict on the backup manoeuvre turns from unsafe to safe), the backup manoeuvre is simulated by
the tests' own model (oracle_model: NumPy, RK4 at the plant's sub-step, the manoeuvre's input held over
each filter period): every body point stays at its clearance from the obstacle (moving at its
velocity), every limited state within its limit, every input within its bound, and the vehicle stops.
A check that accepted a state too close, or ended its trajectory too early, fails here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import oracle_model as om
from mcbf import _core
from paper_vehicle import paper_sized

PERIOD, SUBSTEP, STOP_SPEED = 0.2, 0.01, 0.05
# The manoeuvres' braking: for the MSTTR the jerk-limited stop (its own oracle: test_stop_law.py, an LP);
# for the SSTTR (acceleration an input) a = -a_max clip(v / (a_max PERIOD)), which stops it in one period.
A_MAX = 1.0
LIMITS = {
    "msttr": {"v": 20.0, "a": 1.0, "psi": 0.784, "delta1": 0.784, "delta2": 0.784},
    "ssttr": {"v": 20.0, "psi": 0.784},
}
INPUT_MAX = {"msttr": (2.5, 1.5, 0.5), "ssttr": (1.0, 0.784)}


def backup_input(name: str, x: np.ndarray, u_last: np.ndarray, manoeuvre: str = "hold_steering") -> np.ndarray:
    """Brake to a stop, and hold the steering or straighten it (rate gain 2.5 /s, the trailer's steering
    too): the steering typed from the manoeuvres' definition, not from the C++."""
    v = x[om.index(name, "v")]
    straighten = {"hold_steering": False, "straighten": True}[manoeuvre]
    if name == "msttr":
        u = np.array([_core.stop_jerk(v, x[om.index(name, "a")], PERIOD, 2.5, A_MAX), 0.0, 0.0])
        if straighten:
            u[1] = np.clip(-2.5 * x[om.index(name, "delta1")], -1.5, 1.5)
            u[2] = np.clip(-2.5 * x[om.index(name, "delta2")], -0.5, 0.5)
        return u
    delta = u_last[1]
    if straighten:
        reach = min(1.5 * PERIOD, 2.5 * PERIOD * abs(delta))
        delta = float(delta + np.clip(-delta, -reach, reach))
    return np.array([-A_MAX * np.clip(v / (A_MAX * PERIOD), -1.0, 1.0), delta])


def filter_with_backup(name: str):
    # The paper's points (the tractor's at its rear axle, rho 3.6 m: the closed forms below), on boxes
    # they cover.
    model = paper_sized(_core.Msttr if name == "msttr" else _core.Ssttr)
    config = _core.paper_safety_config(model)
    b = _core.BackupSettings()
    b.enabled, b.period, b.substep = True, PERIOD, SUBSTEP
    config.backup = b
    return model, _core.SafetyFilter(model, config), config


def points_of(name: str, config, x: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """Each configured body point's position at x, with its clearance."""
    poses = om.poses(name, x)
    out = []
    for p in config.points:
        (px, py, heading) = poses[0] if str(p.body).endswith("TRACTOR") else poses[1]
        out.append((np.array([px + p.offset * math.cos(heading), py + p.offset * math.sin(heading)]), p.clearance))
    return out


def simulate_backup(
    name: str,
    config,
    x0: np.ndarray,
    u0: np.ndarray,
    obstacle: np.ndarray,
    manoeuvre: str = "hold_steering",
    duration: float = 30.0,
) -> dict:
    """The first period under u0, then the manoeuvre; worst margins over every sub-step. The obstacle
    clearance counts while the vehicle moves: until the first period's end at which |v| <= STOP_SPEED,
    and, for a static obstacle, ever after (a moving one reaching a vehicle at rest strikes it)."""
    f = om.flow(name)
    x, u = np.array(x0, float), np.array(u0, float)
    per = round(PERIOD / SUBSTEP)
    worst_clearance, worst_limit, worst_input = math.inf, math.inf, math.inf
    moving = bool(np.any(obstacle[3:5] != 0.0))
    stopped = False
    least_speed = math.inf  # v along its initial direction: below zero is a reversal
    direction = 1.0 if x[om.index(name, "v")] >= 0 else -1.0
    for k in range(round(duration / PERIOD)):
        if k > 0:
            u = backup_input(name, x, u, manoeuvre)
        worst_input = min(worst_input, min(m - abs(ui) for m, ui in zip(INPUT_MAX[name], u)))  # noqa: PLW3301  so far, now
        for i in range(per):
            x = om.rk4_step(f, x, u, SUBSTEP)
            t = (k * per + i + 1) * SUBSTEP
            centre = obstacle[:2] + obstacle[3:5] * t
            for p, clearance in points_of(name, config, x):
                if not (stopped and moving):
                    worst_clearance = min(worst_clearance, float(np.hypot(*(p - centre))) - clearance - obstacle[2])
            least_speed = min(least_speed, direction * x[om.index(name, "v")])
            for state, limit in LIMITS[name].items():
                worst_limit = min(worst_limit, limit - abs(x[om.index(name, state)]))
        stopped = stopped or abs(x[om.index(name, "v")]) <= STOP_SPEED
    return {
        "clearance": worst_clearance,
        "limit": worst_limit,
        "input": worst_input,
        "final_speed": abs(x[om.index(name, "v")]),
        "least_speed": least_speed,
    }


def random_state(name: str, rng: np.random.Generator) -> np.ndarray:
    x = np.zeros(len(om.STATE_NAMES[name]))
    x[om.index(name, "v")] = rng.uniform(0.5, 5.0)
    x[om.index(name, "psi")] = rng.uniform(-0.3, 0.3)
    if name == "msttr":
        x[om.index(name, "a")] = rng.uniform(-1.0, 1.0)
        x[om.index(name, "delta1")] = rng.uniform(-0.2, 0.2)
        x[om.index(name, "delta2")] = rng.uniform(-0.2, 0.2)
    return x


def boundary_obstacle(flt, x, u, lateral, radius, velocity, manoeuvre=None) -> np.ndarray | None:
    """The obstacle ahead at the nearest distance (within 1 mm) at which the check verifies u at x (by
    any manoeuvre, or the one named)."""

    def safe(d):
        flt.evaluate(x, np.array([[d, lateral, radius, *velocity]]))
        return flt.verify_backup(x, u, manoeuvre).safe

    lo, hi = 0.0, 120.0
    if safe(lo) or not safe(hi):
        return None
    while hi - lo > 1e-3:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if safe(mid) else (mid, hi)
    return np.array([hi, lateral, radius, *velocity])


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@pytest.mark.parametrize("moving", [False, True])
def test_backup_from_the_boundary_keeps_every_barrier(name, moving):
    _model, flt, config = filter_with_backup(name)
    rng = np.random.default_rng(7 if moving else 3)
    checked = 0
    while checked < 8:
        x = random_state(name, rng)
        delta = rng.uniform(-0.3, 0.3)
        u_last = np.array([0.0, 0.0, 0.0]) if name == "msttr" else np.array([0.0, delta])
        u = backup_input(name, x, u_last)
        velocity = (rng.uniform(-1.0, 0.0), rng.uniform(-0.5, 0.5)) if moving else (0.0, 0.0)
        obstacle = boundary_obstacle(flt, x, u, rng.uniform(-3.0, 3.0), rng.uniform(0.5, 2.0), velocity)
        if obstacle is None:
            continue
        checked += 1
        flt.evaluate(x, obstacle[None, :])
        manoeuvre = flt.verify_backup(x, u).manoeuvre
        worst = simulate_backup(name, config, x, u, obstacle, manoeuvre)
        # On the boundary: the independent trajectory comes within the check's allowances of the disc ...
        assert worst["clearance"] >= -1e-6, (x, obstacle, worst)
        assert worst["clearance"] <= 0.3, (x, obstacle, worst)
        # ... and holds every limit, every input bound, and stops.
        assert worst["limit"] >= -1e-9, (x, worst)
        assert worst["input"] >= -1e-12, (x, worst)
        assert worst["final_speed"] < 1e-9
        assert worst["least_speed"] >= -1e-9  # it never reverses


def test_a_state_just_inside_the_boundary_is_refused_for_a_reason():
    """1 cm nearer than the boundary the check refuses, and the oracle sees why: the manoeuvre reaches
    within the clearance (at least within the check's own allowances of it)."""
    _model, flt, config = filter_with_backup("ssttr")
    x = np.array([0.0, 0.0, 4.0, 0.0, 0.0])
    u = np.array([-1.0, 0.0])
    obstacle = boundary_obstacle(flt, x, u, 0.0, 1.0, (0.0, 0.0), "hold_steering")
    nearer = obstacle.copy()
    nearer[0] -= 0.01
    flt.evaluate(x, nearer[None, :])
    assert not flt.verify_backup(x, u, "hold_steering").safe
    # Closed form of the manoeuvre as the controller applies it (each period's input held): -1 m/s² until
    # v <= a_max T = 0.2 m/s, then a = -v / T, which stops it within that period: v0² / (2 a_max) = 8 m in
    # all, + clearance 3.6 m + radius 1 m; the check's boundary lies beyond that by its small allowances
    # only (inter-sample dips, the travel after its stop speed).
    travel = 4.0**2 / 2
    assert 3.6 + 1.0 + travel <= obstacle[0] <= 3.6 + 1.0 + travel + 0.25
    assert simulate_backup("ssttr", config, x, u, nearer)["clearance"] <= 0.25
