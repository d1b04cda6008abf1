"""Forward invariance with the filter alone, in closed loop with a sampled (zero-order hold) input.

The nominal input drives straight at an obstacle at 4 m/s (proportional speed hold on the
longitudinal input, zero steering input). Over 200 randomised scenes per case (obstacle distance,
lateral offset, radius, heading of the vehicle) the plant (oracle_model.py's equations) is integrated
by the test's own RK4 at a 0.01 s step with the filter's input held over its period, and h of both
reference points, h_i = |p_i − o|² − (ρ_i + r)², is measured on that 0.01 s grid. Every run must keep h >= 0 for both
bodies, unless the filter reported RELAXED (the hard QP infeasible with the input bounds) at some
step before the violation. Counts and the worst minimum of h are printed (pytest -s).
"""

import numpy as np
import pytest

import mcbf._core as core
import oracle_model
from paper_vehicle import paper_sized

DT = 0.01
DURATION = 12.0
RUNS = 200
SPEED = 4.0
DISTANCE = (12.0, 35.0)  # [m] initial distance of the obstacle ahead


def barrier_values(name, X, obstacles, clearances):
    """h of both reference points (oracle_model.py) for each run's obstacle at its position now, (runs, 2)."""
    points = oracle_model.body_points(name, X)
    return np.column_stack(
        [oracle_model.disc_barrier(p, obstacles[:, :2], rho, obstacles[:, 2]) for p, rho in zip(points, clearances)]
    )


def campaign(name, period, seed, gains=None):
    rng = np.random.default_rng(seed)
    # The paper's points, one at each body's reference point (oracle_model.body_points).
    model = paper_sized(core.Msttr if name == "msttr" else core.Ssttr)
    flow = oracle_model.flow(name)  # the physical input [a, delta1] for the SSTTR
    theta, iv = oracle_model.index(name, "theta"), oracle_model.index(name, "v")
    cfg = core.paper_safety_config(model)
    backup = cfg.backup  # the paper's filter alone: Theorem 2's rows, no backup check
    backup.enabled = False
    cfg.backup = backup
    if gains is not None:
        points = cfg.points
        points[0].gains = gains
        cfg.points = points
    filt = core.SafetyFilter(model, cfg)
    clearances = [p.clearance for p in cfg.points]
    u_max = model.input_max()

    heading = rng.uniform(-np.pi, np.pi, RUNS)
    distance = rng.uniform(DISTANCE[0], DISTANCE[1], RUNS)
    lateral = rng.uniform(-3.0, 3.0, RUNS)
    radius = rng.uniform(0.5, 1.5, RUNS)
    moving = rng.random(RUNS) < 0.5  # half of the obstacles drift at up to 1 m/s
    speed, course = rng.uniform(0.0, 1.0, RUNS) * moving, rng.uniform(-np.pi, np.pi, RUNS)
    c, s = np.cos(heading), np.sin(heading)
    obstacles = np.column_stack(
        [distance * c - lateral * s, distance * s + lateral * c, radius, speed * np.cos(course), speed * np.sin(course)]
    )
    X = np.zeros((RUNS, model.nx))
    X[:, iv] = SPEED
    X[:, theta] = heading

    substeps = round(period / DT)
    relaxed_at = np.full(RUNS, np.inf)
    violated_at = np.full(RUNS, np.inf)
    h_min = barrier_values(name, X, obstacles, clearances)
    start_in_level_sets = np.zeros(RUNS, bool)
    statuses = {}
    U = np.zeros((RUNS, model.nu))
    for step in range(round(DURATION / period)):
        t = step * period
        for i in range(RUNS):
            x = X[i]
            if name == "msttr":
                u_nom = np.array([np.clip(-1.0 * (x[2] - SPEED) - 1.5 * x[3], -u_max[0], u_max[0]), 0.0, 0.0])
            else:
                u_nom = np.array([np.clip(-1.0 * (x[2] - SPEED), -u_max[0], u_max[0]), 0.0])
            res = filt.filter(x, obstacles[i : i + 1], u_nom)
            statuses[res.status_name] = statuses.get(res.status_name, 0) + 1
            assert res.filtered, res.status_name
            if res.relaxed:
                relaxed_at[i] = min(relaxed_at[i], t)
            if step == 0:
                start_in_level_sets[i] = res.in_level_sets
            U[i] = res.u_safe
        for k in range(substeps):
            X = oracle_model.rk4_step(flow, X, U, DT)
            obstacles[:, :2] += DT * obstacles[:, 3:5]
            h = barrier_values(name, X, obstacles, clearances)
            h_min = np.minimum(h_min, h)
            newly = (h.min(axis=1) < 0) & ~np.isfinite(violated_at)
            violated_at[newly] = t + (k + 1) * DT
    unexplained = np.isfinite(violated_at) & ~(relaxed_at < violated_at)
    return dict(
        h_min=h_min,
        relaxed=np.isfinite(relaxed_at),
        violated=np.isfinite(violated_at),
        unexplained=unexplained,
        start_in_level_sets=start_in_level_sets,
        statuses=statuses,
    )


def summary(name, period, r):
    return (
        f"{name} T={period}s: runs={RUNS} start in level sets={r['start_in_level_sets'].sum()} "
        f"relaxed runs={r['relaxed'].sum()} runs with h<0={r['violated'].sum()} (unexplained {r['unexplained'].sum()}) "
        f"worst min h tractor={r['h_min'][:, 0].min():.3f} trailer={r['h_min'][:, 1].min():.3f} m^2 "
        f"statuses={r['statuses']}"
    )


@pytest.mark.parametrize("name,period", [("msttr", 0.2), ("msttr", 0.05), ("ssttr", 0.2)])
def test_forward_invariance(name, period):
    """Default nested gains; T = 0.2 s is the controller's default filter period (the paper's T_s)."""
    r = campaign(name, period, seed={"msttr": 21, "ssttr": 22}[name] + int(period * 100))
    print(summary(name, period, r))
    assert not r["unexplained"].any(), summary(name, period, r)
    # Most scenes start inside every level set (the closest ones cannot: they are reported RELAXED).
    assert r["start_in_level_sets"].sum() >= 0.9 * RUNS
    # The obstacle is in the way: the filter had to act, and it let the vehicle come close.
    assert (r["h_min"].min(axis=1) < 50.0).sum() > RUNS // 2


def test_paper_literal_gains_violate_the_barrier():
    """The same campaign with the paper's K1 = [1, 2, 2] read as coefficients (complex roots): the
    tractor enters its safety disc without any infeasible step, as docs/paper-notes.md reports for the
    90° turn. This is what the default nested reading prevents, and shows the campaign can fail."""
    with pytest.warns(core.GainWarning):
        r = campaign("msttr", 0.2, seed=23, gains=core.Gains.coefficients([1.0, 2.0, 2.0]))
    print(summary("msttr literal K1", 0.2, r))
    assert r["unexplained"].sum() > RUNS // 2
    assert r["h_min"][:, 0].min() < -1.0
