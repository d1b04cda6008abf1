"""mcbf.metrics on synthetic runs whose contacts are written by hand: a contact the vehicle drives into
is a collision; one a moving obstacle begins against the vehicle at rest is counted apart (struck while
stopped), so that a stopped vehicle hit by a crossing disc does not count against the filter.
"""

import numpy as np
import pytest

from mcbf import metrics
from mcbf.run import Run

DT = 0.01
K = 1001  # 10 s on the sub-step grid
T = np.arange(K) / 100  # exact at the hundredths used below
STATES = ["x1", "y1", "v", "theta", "psi"]


def _k(t: float) -> int:
    return round(t / DT)


def _run(speed: np.ndarray, contacts: list[tuple[float, float]], obstacle_speed: float = 1.0) -> Run:
    """An SSTTR-shaped run with `speed` [m/s] per sub-step and one disc in contact with the tractor
    over each [t0, t1] of `contacts` (clearance -0.1 m there, 5 m elsewhere), the disc moving along x at
    `obstacle_speed`; every control step (0.1 s) says ok."""
    x = np.zeros((K, len(STATES)))
    x[:, STATES.index("v")] = speed
    clearance = np.full((K, 2), 5.0)
    for t0, t1 in contacts:
        clearance[_k(t0) : _k(t1) + 1, 0] = -0.1
    obstacles = np.zeros((K, 1, 3))
    obstacles[:, 0, 0] = 30.0 + obstacle_speed * T
    obstacles[:, 0, 2] = 1.0
    pose = np.zeros((K, 3))
    control_t = T[::10]
    m = len(control_t)
    return Run(
        scenario="synthetic",
        scheme="multi-cbf",
        model="ssttr",
        state_names=STATES,
        input_names=["a", "delta"],
        barrier_names=[],
        status_names=["ok", "blocked", "relaxed"],
        footprints={"tractor": (4.0, 1.0, 2.0), "trailer": (0.5, 8.0, 2.0)},
        t=T,
        x=x,
        x_ref=x.copy(),
        tractor_pose=pose,
        trailer_pose=pose,
        ref_tractor_pose=pose,
        ref_trailer_pose=pose,
        u_nom=np.zeros((K, 2)),
        u_safe=np.zeros((K, 2)),
        barrier=np.zeros((K, 0)),
        clearance=clearance,
        clearance_per_obstacle=clearance[:, :, None],
        obstacles=obstacles,
        control_t=control_t,
        status=np.zeros(m, int),
        relaxed=np.zeros(m, bool),
        step_time_us=np.zeros(m),
        filter_time_us=np.zeros(m),
        mpc_time_us=np.zeros(m),
        qp_iterations=np.zeros((m, 2)),
        state_max=np.full(len(STATES), np.inf),
        input_max=np.full(2, np.inf),
        reference_path=np.column_stack([np.linspace(0, 70, 71), np.zeros(71)]),
    )


def _stops_at(t_stop: float) -> np.ndarray:
    """2 m/s, then at rest from t_stop on."""
    return np.where(T < t_stop - 1e-9, 2.0, 0.0)  # noqa: SIM300  T is the time grid, the variable here


def test_a_contact_begun_while_moving_is_a_collision():
    s = metrics.summarize(_run(np.full(K, 2.0), [(3.0, 3.2)]))
    assert s["collided"] and s["first_collision_t"] == 3.0
    assert s["silent_collision_steps"] == 21  # 3.00..3.20 s, every step said ok
    assert not s["struck_while_stopped"] and s["struck_while_stopped_t"] is None


def test_a_contact_begun_after_a_second_at_rest_is_struck_while_stopped_not_a_collision():
    s = metrics.summarize(_run(_stops_at(4.0), [(5.0, 5.3)]))
    assert not s["collided"] and s["first_collision_t"] is None and s["silent_collision_steps"] == 0
    assert s["struck_while_stopped"] and s["struck_while_stopped_t"] == 5.0
    assert s["min_clearance_m"]["tractor"] == -0.1  # the contact is still in the clearances


def test_both_kinds_are_told_apart():
    s = metrics.summarize(_run(_stops_at(4.0), [(3.0, 3.2), (5.0, 5.3)]))
    assert s["collided"] and s["first_collision_t"] == 3.0
    assert s["silent_collision_steps"] == 21  # the moving contact's sub-steps only
    assert s["struck_while_stopped"] and s["struck_while_stopped_t"] == 5.0
    row = next(line for line in metrics.table({"runs": [s]}).splitlines() if line.startswith("| SSTTR"))
    assert "| yes (t = 3.00 s; silent: 21 sub-steps; struck while stopped at t = 5.00 s) |" in row


@pytest.mark.parametrize(
    "why, speed, obstacle_speed, begins",
    [
        ("stopped only 0.1 s before", _stops_at(4.9), 1.0, 5.0),
        ("at rest too close to the start to tell", np.zeros(K), 1.0, 0.1),
        ("creeping into a disc that stands still", np.full(K, 0.04), 0.0, 5.0),
        ("faster than at rest", np.full(K, 0.06), 1.0, 5.0),
    ],
)
def test_a_contact_without_a_second_of_rest_and_a_moving_obstacle_is_a_collision(why, speed, obstacle_speed, begins):
    s = metrics.summarize(_run(speed, [(begins, begins + 0.3)], obstacle_speed))
    assert s["collided"] and s["first_collision_t"] == begins, why
    assert not s["struck_while_stopped"], why


def test_contact_episodes_are_maximal_runs_of_consecutive_sub_steps():
    contact = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], bool)
    assert metrics.contact_episodes(contact) == [(1, 2), (5, 5), (7, 9)]
    assert metrics.contact_episodes(np.zeros(4, bool)) == []


def test_the_table_says_struck_while_stopped_beside_no_collision():
    s = metrics.summarize(_run(_stops_at(4.0), [(5.0, 5.3)]))
    row = metrics.table({"runs": [s]}).splitlines()[2]
    assert "| no (struck while stopped at t = 5.00 s) |" in row
