"""Closed-loop tracking without obstacles along the 90° turn, for both models.

Start 1 m to the left of the path with a 0.2 rad heading error; cruise 4 m/s; the plant is RK4 at a
0.01 s sub-step with the MPC's input held over T_s = 0.2 s (oracle_model.py's equations in NumPy,
independently of the C++ model and integrator). Must hold: tractor RMS position error over the last 10 s <= 0.05 m,
and every input and every state within its bounds at every step and sub-step. Run with -s for the table.
"""

import math

import numpy as np
import pytest

import oracle_model
from mcbf import _core as core

TURN90 = [{"line": 30.0}, {"arc_radius": 15.0, "turn_deg": 90.0}, {"line": 40.0}]
DURATION = 40.0
TS = 0.2
H = 0.01


def run(name, consistent=False, horizon=5):
    model = core.Msttr() if name == "msttr" else core.Ssttr()
    f = oracle_model.flow(name)
    ref = core.Reference(model, [0.0, 0.0, 0.0], TURN90, speed=4.0, initial_speed=4.0)
    mpc = core.LtvMpc(model, horizon=horizon, consistent_offsets=consistent)
    x = ref.state(0.0)
    x[1] += 1.0
    x[model.state_index["theta"]] += 0.2
    xmax, umax = model.state_max(), model.input_max()
    rate = model.params.limits.omega1_max * TS
    u_prev = None
    log = dict(t=[], err=[], state_ratio=0.0, input_ratio=0.0, rate_ratio=0.0, status={}, us=[])
    for n in range(round(DURATION / TS)):
        t = n * TS
        r = mpc.step(t, x, ref, u_prev)
        log["status"][r.status_name] = log["status"].get(r.status_name, 0) + 1
        log["us"].append(r.duration_us)
        log["input_ratio"] = max(log["input_ratio"], np.max(np.abs(r.u) / umax))
        if name == "ssttr" and u_prev is not None:
            log["rate_ratio"] = max(log["rate_ratio"], abs(r.u[1] - u_prev[1]) / rate)
        u_prev = r.u.copy()
        for k in range(round(TS / H)):
            x = oracle_model.rk4_step(f, x, r.u, H)
            bounded = np.isfinite(xmax)
            log["state_ratio"] = max(log["state_ratio"], np.max(np.abs(x[bounded]) / xmax[bounded]))
            tk = t + (k + 1) * H
            xr = ref.state(tk)
            log["t"].append(tk)
            log["err"].append(math.hypot(x[0] - xr[0], x[1] - xr[1]))
    t = np.array(log["t"])
    e = np.array(log["err"])
    last = t > DURATION - 10.0 + 1e-9
    moving = (t > 10.0) & (t <= ref.duration)
    return dict(
        rms_last10=float(np.sqrt(np.mean(e[last] ** 2))),
        rms_moving=float(np.sqrt(np.mean(e[moving] ** 2))),
        max_moving=float(e[moving].max()),
        err_5s=float(e[np.searchsorted(t, 5.0)]),
        state_ratio=log["state_ratio"],
        input_ratio=log["input_ratio"],
        rate_ratio=log["rate_ratio"],
        status=log["status"],
        median_us=float(np.median(log["us"])),
        ref_duration=ref.duration,
    )


CASES = [("msttr", False, 5), ("ssttr", False, 5), ("msttr", True, 5), ("ssttr", True, 5), ("msttr", False, 20)]


@pytest.fixture(scope="module")
def table():
    rows = {case: run(*case) for case in CASES}
    print(
        "\nTracking the 90° turn from 1 m / 0.2 rad off (plant RK4 0.01 s, T_s 0.2 s, 40 s; reference at "
        f"rest from {rows[CASES[0]]['ref_duration']:.1f} s)"
    )
    print(
        f"{'model':6} {'offsets':10} {'N':>3} {'err@5s':>8} {'RMS 10s..end':>13} {'max 10s..end':>13} "
        f"{'RMS last10s':>12} {'max|x|/xmax':>12} {'max|u|/umax':>12} {'rate/max':>9} {'step us':>8}  status"
    )
    for (name, consistent, n), r in rows.items():
        print(
            f"{name:6} {'consistent' if consistent else 'paper':10} {n:3d} {r['err_5s']:8.4f} {r['rms_moving']:13.4f} "
            f"{r['max_moving']:13.4f} {r['rms_last10']:12.4f} {r['state_ratio']:12.3f} {r['input_ratio']:12.3f} "
            f"{r['rate_ratio']:9.3f} {r['median_us']:8.1f}  {r['status']}"
        )
    return rows


@pytest.mark.parametrize("case", CASES[:4])
def test_tracking_converges_within_bounds(table, case):
    r = table[case]
    assert r["status"] == {"ok": round(DURATION / TS)}
    assert r["rms_last10"] <= 0.05
    assert r["state_ratio"] <= 1.0
    assert r["input_ratio"] <= 1.0 + 1e-9
    assert r["rate_ratio"] <= 1.0 + 1e-9
    assert r["err_5s"] < 0.3  # converged from 1 m within 5 s


def test_consistent_offsets_remove_the_euler_bias(table):
    for name in ("msttr", "ssttr"):
        paper, consistent = table[(name, False, 5)], table[(name, True, 5)]
        assert consistent["rms_moving"] < 0.3 * paper["rms_moving"]
        assert consistent["rms_last10"] <= 0.01
