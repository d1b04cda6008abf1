"""Progress, not a clock: the progress-indexed reference, the `blocked` status, the limits of Table 1 as
barriers, and the progress metrics, in closed loop on turn90's path with obstacles placed for the case.

The metrics are recomputed here from the run's arrays by their definitions (independently of
mcbf.metrics.progress), and the blockage is checked against the geometry of the wall that causes it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import mcbf
from mcbf import scenario

#: turn90's path and vehicle, starting on the path, with the obstacles of each case.
START = {"initial.lateral_offset": 0.0, "initial.heading_offset": 0.0}


def _scenario(tmp_path, name: str, obstacles: list[dict], shipped: str = "turn90") -> str:
    """A shipped scenario's vehicle and path (turn90's unless said) with these obstacles instead of its own."""
    text = scenario.path_of(shipped).read_text()
    body = text[: text.index("[[obstacles]]")]
    for o in obstacles:
        body += "\n[[obstacles]]\n" + "".join(f"{k} = {float(v)!r}\n" for k, v in o.items())
    path = tmp_path / f"{name}.toml"
    path.write_text(body)
    return str(path)


def _run(path, **overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        return mcbf.simulate(path, overrides={**START, **overrides})


def _speed_over_reference(run) -> float:
    return float(np.max(np.abs(run.x[:, run.state_names.index("v")]))) / run.reference_speed


@pytest.fixture(scope="module")
def crossing(tmp_path_factory):
    """A disc that crosses the approach straight slowly, ahead of the vehicle: the filter holds the
    vehicle back (it swerves and slows) for a few seconds, then lets it go."""
    path = _scenario(
        tmp_path_factory.mktemp("crossing"), "crossing", [dict(x=20.0, y=-1.5, radius=1.0, vx=0.0, vy=0.25)]
    )
    return {mode: _run(path, **{"reference.mode": mode}) for mode in ("progress", "time")}


def test_released_by_the_filter_the_vehicle_does_not_race_to_catch_a_clock(crossing):
    """A time-indexed reference runs on while the filter holds the vehicle, and the MPC races to catch
    it up when it is released; a progress-indexed one starts from where the vehicle is."""
    progress, time = crossing["progress"], crossing["time"]
    for run in (progress, time):
        assert not np.any(run.clearance < 0)
    assert _speed_over_reference(progress) <= 1.05
    assert _speed_over_reference(time) > 1.1  # the paper's eq. (31) read literally: the clock wins
    assert mcbf.summarize(progress)["progress"]["finished"]


def test_the_progress_reference_is_the_one_next_to_the_vehicle(crossing):
    """In progress mode the reference state the run is judged against is the path's closest point:
    its distance from the tractor is the distance from the path, never the lag behind a clock."""

    def along_track(run):  # the tractor's offset from its reference point along the reference's heading
        d = run.tractor_pose[:, :2] - run.ref_tractor_pose[:, :2]
        h = run.ref_tractor_pose[:, 2]
        return d[:, 0] * np.cos(h) + d[:, 1] * np.sin(h)

    run = crossing["progress"]
    gap = np.hypot(*(run.tractor_pose[:, :2] - run.ref_tractor_pose[:, :2]).T)
    np.testing.assert_allclose(gap, run.path_distance, atol=2e-3)  # the polyline's chord error
    assert np.abs(along_track(run)).max() < 0.05  # the foot of the perpendicular
    assert np.abs(along_track(crossing["time"])).max() > 1.0  # a clock's reference runs ahead


@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_a_wall_across_the_path_blocks_and_says_which_obstacles(tmp_path, model):
    """Four discs across the approach straight leave no way through: the vehicle stops short of them,
    is reported blocked after progress.blocked_after (3 s) without progress, names the discs that hold
    it, and never collides."""
    wall = [dict(x=25.0, y=y, radius=1.0) for y in (-3.0, -1.0, 1.0, 3.0)]
    run = _run_model(tmp_path, wall, model)
    assert not np.any(run.clearance < 0)
    names = [run.status_names[i] for i in run.status]
    assert names[-1] == "blocked" and not mcbf.summarize(run)["progress"]["finished"]
    first = names.index("blocked")
    assert all(name == "blocked" for name in names[first:])
    # Blocked means: less than progress.min_progress (0.5 m) along the path in progress.blocked_after
    # (3 s), while the filter holds it: never while it still drives, and not before 3 s of standing.
    t_first = run.control_t[first]
    k_now, k_before = np.searchsorted(run.t, [t_first, t_first - 3.0])
    assert run.path_progress[k_now] - run.path_progress[k_before] < 0.5 + 1e-3
    v = np.abs(run.x[:, run.state_names.index("v")])
    assert v[k_now:].max() < 0.05
    assert run.t[np.flatnonzero(v > 0.3)[-1]] < t_first - 2.0
    held = {b for text in run.blocking[first:] for b in text.split(", ") if b}
    assert held and all(":obstacle[" in b for b in held if not b.endswith(("_max:upper", "_max:lower")))
    wall_hits = {int(b.split("obstacle[")[1].rstrip("]")) for b in held if ":obstacle[" in b}
    assert wall_hits <= {0, 1, 2, 3} and wall_hits
    # Where it stopped: its axle just outside the tractor's barrier, 3.6 m + the disc's radius from the
    # nearest disc of the wall.
    nearest = min(np.hypot(*(run.tractor_pose[-1, :2] - [o["x"], o["y"]])) for o in wall)
    assert 4.6 - 1e-3 <= nearest < 4.6 + 1.0


def _run_model(tmp_path, obstacles, model):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        return mcbf.simulate(
            _scenario(tmp_path, f"wall_{model}", obstacles), model=model, scheme="multi-cbf", overrides=START
        )


def test_progress_metrics_match_their_definitions(crossing):
    run = crossing["progress"]
    p = mcbf.summarize(run)["progress"]
    end = run.reference_path[-1]  # where the reference comes to rest: the path's end
    d_end = np.hypot(*(run.tractor_pose[:, :2] - end).T)
    assert p["finished"] and p["time_to_finish_s"] == pytest.approx(run.t[np.argmax(d_end <= 2.0)], abs=0.011)
    driven = np.sum(np.hypot(*np.diff(run.tractor_pose[:, :2], axis=0).T))
    path_length = np.sum(np.hypot(*np.diff(run.reference_path, axis=0).T))
    assert p["driven_over_path_length"] == pytest.approx(driven / path_length, rel=1e-3)
    assert p["max_speed_over_reference"] == pytest.approx(_speed_over_reference(run))
    assert p["max_path_distance_m"] == pytest.approx(run.path_distance.max())
    assert p["time_blocked_s"] == 0.0 and p["final_status"] == "ok"


@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_speed_and_acceleration_limits_are_held_by_the_filter(model):
    """|v| <= v_max (and |a| <= a_max for the MSTTR, where a is a state) as barriers: a nominal input
    that accelerates flat out near the limit is cut back so the limit is not crossed."""
    m = mcbf._core.Msttr() if model == "msttr" else mcbf._core.Ssttr()
    filt = mcbf._core.SafetyFilter(m)
    names = filt.filter(np.zeros(m.nx), None, np.zeros(m.nu)).names
    assert {"v_max:upper", "v_max:lower"} <= set(names)
    if model == "msttr":
        assert {"a_max:upper", "a_max:lower"} <= set(names)
    dt, x = 0.01, np.zeros(m.nx)
    x[2] = m.params.limits.v_max - 0.5  # 0.5 m/s below the limit, accelerating
    if model == "msttr":
        x[3] = 0.9 * m.params.limits.a_max
    u_nom = np.array(m.input_max()) * (np.array([1.0, 0.0, 0.0]) if model == "msttr" else np.array([1.0, 0.0]))
    worst_v, worst_a = 0.0, 0.0
    for _ in range(400):  # 4 s of flat-out nominal, the filter every 10 ms
        r = filt.filter(x, None, u_nom)
        x = mcbf._core.rk4_step(m, x, r.u_safe, dt)
        worst_v = max(worst_v, abs(x[2]))
        if model == "msttr":
            worst_a = max(worst_a, abs(x[3]))
    assert worst_v <= m.params.limits.v_max * (1 + 1e-6)
    if model == "msttr":
        assert worst_a <= m.params.limits.a_max * (1 + 1e-6)


# Getting past: the detour planner (tracking/detour.hpp), on by default; turn90 turns it off for the
# paper's comparison of filters, so these runs turn it back on.
DETOUR = {**START, "detour.enabled": True}
ON_THE_PATH = [dict(x=22.0, y=0.0, radius=1.0)]  # a disc on the approach straight
GATE = [dict(x=25.0, y=2.0, radius=1.0), dict(x=25.0, y=-2.0, radius=1.0)]  # 2 m between the discs
WIDE_WALL = [dict(x=25.0, y=float(y), radius=1.0) for y in range(-16, 17, 2)]  # 34 m: wider than any offset


def _simulate(path, model, **overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        return mcbf.simulate(path, model=model, scheme="multi-cbf", overrides={**DETOUR, **overrides})


@pytest.mark.parametrize("deferred", [False, True], ids=["in_step", "deferred"])
@pytest.mark.parametrize("case", ["on_the_path", "gate"])
def test_a_detour_gets_past_what_the_filter_alone_stops_at(tmp_path, case, deferred):
    """A disc on the path, or a gate too narrow for the vehicle's safety distances: without the planner
    the filter stops the vehicle in front of it (blocked); with it the MPC tracks the path shifted around
    the obstruction and back, and the run finishes, clear of every safety distance, at the reference
    speed, on a path of sane length and back on the reference at the end. The same with the look-ahead
    deferred to after the command (detour.deferred)."""
    path = _scenario(tmp_path, case, ON_THE_PATH if case == "on_the_path" else GATE)
    alone = _simulate(path, "msttr", **{"detour.enabled": False})
    assert not np.any(alone.clearance < 0)
    if case == "gate":
        assert mcbf.summarize(alone)["progress"]["final_status"] == "blocked"
    # (A single disc on the path: the paper's filter alone brakes straight at it, a symmetric deadlock;
    # with the backup check the blend toward braking breaks the symmetry and the vehicle may steer round
    # it, clear of its safety distance, as it does round a disc that is off the path.)
    run = _simulate(path, "msttr", **{"detour.deferred": deferred})
    p = mcbf.summarize(run)["progress"]
    assert not np.any(run.clearance < 0)
    assert p["finished"] and not run.blocked.any() and not run.no_detour.any()
    assert run.on_detour.any() and not run.on_detour[-1]  # it went round, then rejoined the path
    offset = np.abs(run.detour_offset).max()
    assert offset >= 1.0  # at least a disc's radius off the path: around it, not through it
    # Around the obstruction, never far beyond the detour chosen (to the MPC's tracking, 0.1 m), and back
    # on the path afterwards. The planner keeps the filter's safety distance at the speed it plans for
    # (the speed term: about 4.8 m from a disc's centre at 4 m/s), so a disc on the path takes a large
    # offset, and the vehicle is back within 0.5 m of the path by its end.
    assert offset - 0.1 <= p["max_path_distance_m"] <= offset + 1.0
    assert _lateral_at_the_end(run) < 0.5
    assert p["max_speed_over_reference"] <= 1.05 and p["driven_over_path_length"] <= 1.3


def _lateral_at_the_end(run) -> float:
    """The tractor's final distance from the path, across it: a vehicle that stops a little beyond the
    path's end (it never rolls back onto it) is on the path's line, not off it; past the end by less than
    the finish distance."""
    end = np.asarray(run.reference_path[-1])
    tangent = end - np.asarray(run.reference_path[-2])
    tangent /= np.hypot(*tangent)
    d = run.tractor_pose[-1, :2] - end
    along = float(d @ tangent)
    if along <= 0.0:
        return float(run.path_distance[-1])
    assert along < run.finish_distance
    return abs(float(tangent[0] * d[1] - tangent[1] * d[0]))


@pytest.mark.parametrize("deferred", [False, True], ids=["in_step", "deferred"])
@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_where_no_detour_passes_the_vehicle_stops_and_says_so(tmp_path, model, deferred):
    """A wall wider than the largest offset: every candidate fails its check, the command says so
    (no_detour) and the vehicle stays on its path, stopped by the filter and reported blocked; it
    neither collides nor wanders off looking for a way."""
    run = _simulate(_scenario(tmp_path, f"wide_wall_{model}", WIDE_WALL), model, **{"detour.deferred": deferred})
    p = mcbf.summarize(run)["progress"]
    assert not np.any(run.clearance < 0)
    assert p["final_status"] == "blocked" and not p["finished"]
    assert run.no_detour.any() and not run.on_detour.any()
    # Braking before the wall, the check keeps the steering the filter's rows ask for (toward the wall's
    # edge): the vehicle stops about 1 m off its path, not wandering along the wall.
    assert p["max_path_distance_m"] < 1.5


@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_a_vehicle_farther_from_the_path_than_any_detour_stops_and_says_blocked(model):
    """25 m to the side of its path (more than progress.max_path_distance, 20 m): the controller does
    not chase a reference that far away; it brakes to a stop where it is and says blocked."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        run = mcbf.simulate("turn90", model=model, scheme="multi-cbf", overrides={"initial.lateral_offset": 25.0})
    names = [run.status_names[i] for i in run.status]
    assert set(names) == {"blocked"} and run.blocked.all()
    v = np.abs(run.x[:, run.state_names.index("v")])
    assert v[-1] < 0.05
    # Braking from 4 m/s at the fail-safe's deceleration, it covers a few metres at most, then stands.
    driven = np.sum(np.hypot(*np.diff(run.tractor_pose[:, :2], axis=0).T))
    assert driven < 15.0 and abs(run.path_distance[-1] - run.path_distance[0]) < 5.0


@pytest.mark.parametrize("model", ["msttr", "ssttr"])
def test_a_vehicle_turned_back_against_its_path_stops_and_says_blocked(model):
    """On its path but facing 150° away from the path's direction (more than
    progress.max_heading_error, 100°): going on would be a loop, not progress. It brakes to a stop
    and says blocked; with the guard off (max_heading_error = π) it drives round to follow the path."""
    heading = {"initial.heading_offset": np.radians(150.0)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        guarded = mcbf.simulate("turn90", model=model, scheme="multi-cbf", overrides=heading)
        unguarded = mcbf.simulate(
            "turn90", model=model, scheme="multi-cbf", overrides={**heading, "progress.max_heading_error": np.pi}
        )
    names = [guarded.status_names[i] for i in guarded.status]
    assert set(names) == {"blocked"} and guarded.blocked.all()
    assert abs(guarded.x[-1, guarded.state_names.index("v")]) < 0.05
    driven = np.sum(np.hypot(*np.diff(guarded.tractor_pose[:, :2], axis=0).T))
    assert driven < 15.0  # braking from the start speed, then standing
    # Without the guard the same start turns round (the tractor's heading sweeps through more than
    # 90° towards the path's direction) instead of standing still.
    theta = np.unwrap(unguarded.tractor_pose[:, 2])
    assert np.ptp(theta) > np.radians(90.0)
    assert not unguarded.blocked[: len(unguarded.blocked) // 4].all()


@pytest.mark.parametrize("deferred", [False, True], ids=["in_step", "deferred"])
def test_the_look_ahead_runs_in_the_step_or_after_it_never_both(deferred):
    """cluttered's recorded states through a Controller: with the look-ahead in the step, steps report
    the samples it examined and plan() has nothing to do; deferred, no step examines any (the command's
    latency excludes them) and plan(), called after each step, does the work: as much of it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        run = mcbf.simulate("cluttered")
    per = round((run.control_t[1] - run.control_t[0]) / (run.t[1] - run.t[0]))
    states = run.x[::per][: len(run.control_t)]
    obstacles = run.obstacles[::per][: len(run.control_t)]
    c = mcbf.Controller(scenario.load("cluttered", {"detour.deferred": deferred}))
    in_step = after = 0
    for m, t in enumerate(run.control_t):
        cmd = c.step(float(t), states[m], obstacles[m], plan=False)
        in_step += cmd["lookahead_samples"]
        after += c.plan()
    if deferred:
        assert in_step == 0 and after > 1000
    else:
        assert in_step > 1000 and after == 0


@pytest.mark.parametrize("case", ["on_the_path_before_the_end", "beside_the_end"])
def test_near_the_paths_end_a_run_ends_finished_or_blocked_never_parked_beside_it(tmp_path, case):
    """The ways a run used to end at rest short of its goal saying ok. A disc on the path 6 m before
    its end: a detour round it would come back after the end (the vehicle left beside the goal), so it
    is not taken; the filter stops the vehicle before the disc and says blocked. A disc just beside the
    end: the filter pushes the vehicle aside as it arrives, its progress reaches the end but the
    vehicle stands off it, where the reference, stopped, will never bring it: blocked, not ok."""
    # The semi's final straight runs north along x = 60 m to y = 80 m.
    disc = {
        "on_the_path_before_the_end": dict(x=60.0, y=74.0, radius=1.0),
        "beside_the_end": dict(x=62.5, y=79.0, radius=1.0),
    }[case]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        run = mcbf.simulate(_scenario(tmp_path, case, [disc], shipped="semi"), overrides={"simulation.duration": 80.0})
    p = mcbf.summarize(run)["progress"]
    assert not np.any(run.clearance < 0)
    assert p["outcome"] in ("finished", "blocked"), (p["outcome"], p["final_status"])
    if p["outcome"] == "blocked":
        assert p["final_status"] == "blocked"
        # Standing: the blocked status is no excuse to creep on.
        assert p["final_speed_mps"] < 0.05
    if case == "on_the_path_before_the_end":
        assert p["outcome"] == "blocked" and not run.on_detour.any()


def test_a_gate_its_discs_barely_fit_is_not_crawled_through_the_vehicle_stands_and_says_blocked(tmp_path):
    """turn90's tractor disc (ρ = 3.6 m) between two 1 m discs that leave it 0.5 mm at rest: the speed
    term lets it through at no more than sqrt((4.6005² − 4.6²) / γ) ≈ 0.07 m/s, and slower as it gets
    in. That is no progress (blocked, by the monitor's rate); the controller then brakes to a stop
    through the filter (held) instead of crawling on at what the barriers allow, and stays standing."""
    half = 3.6 + 1.0 + 0.0005
    path = _scenario(tmp_path, "barely", [dict(x=25.0, y=half, radius=1.0), dict(x=25.0, y=-half, radius=1.0)])
    run = _run(path, **{"simulation.duration": 60.0})
    p = mcbf.summarize(run)["progress"]
    assert not np.any(run.clearance < 0)
    assert p["outcome"] == "blocked" and p["final_speed_mps"] < 0.05
    # Standing, not creeping: over the last 20 s the tractor point moves less than 5 cm.
    last = run.t >= run.t[-1] - 20.0
    assert np.ptp(run.tractor_pose[last, 0]) < 0.05 and np.ptp(run.tractor_pose[last, 1]) < 0.05


def test_a_disc_beside_the_path_costs_about_the_swerve_the_filters_safety_distance_needs(tmp_path):
    """The semi on its first straight at 4 m/s passing a 1 m disc whose edge is 2 m from the path. At
    rest its covering clears the disc without leaving the path (ρ + r < 3 m); at speed the filter's
    speed term asks sqrt((ρ + r)² + γv²) from the centre. Only the speed term conflicts, so no detour is
    taken: the filter slows and deflects, and the vehicle swerves within 1 m of what that distance needs
    (computed here from the scenario's points), then finishes."""
    disc = dict(x=25.0, y=3.0, radius=1.0)
    path = _scenario(tmp_path, "beside", [disc], shipped="semi")
    points = scenario.load(path).barrier_points
    gamma, v = scenario.load(path).safety.speed_weight, 4.0
    reach = max(np.hypot(p.clearance + disc["radius"], np.sqrt(gamma) * v) for p in points)
    assert max(p.clearance for p in points) + disc["radius"] < disc["y"]  # the covering alone clears it
    need = reach - disc["y"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mcbf.SafetyWarning)
        run = mcbf.simulate(path)
    p = mcbf.summarize(run)["progress"]
    assert not np.any(run.clearance < 0) and p["finished"]
    assert not run.on_detour.any()
    assert need - 0.1 <= p["max_path_distance_m"] <= need + 1.0, (need, p["max_path_distance_m"])
