"""The jerk-limited stop against an independent computation.

From states (v, a) within the bounds, the law's jerk held over each period (the motion integrated in
closed form: a is linear and v quadratic within a period) must stop the vehicle exactly, never reverse,
keep |J| <= J_max and |a| <= a_max, and do so in the fewest periods there are: a linear programme over
the jerks of one period fewer (SciPy's HiGHS; the same dynamics and bounds, v >= 0 at the period ends
only, which is weaker than the law's v >= 0 throughout) must be infeasible. Stopping within n periods
is feasible for every n beyond the shortest (stay at rest), so one infeasible LP proves the law optimal.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from mcbf import _core

T, J_MAX, A_MAX = 0.2, 2.5, 1.0


def stops_within(v: float, a: float, n: int) -> bool:
    """Is there a jerk sequence of n periods within the bounds ending at v = a = 0 with v >= 0 at every
    period end? The period-end states are linear in the jerks."""
    if n == 0:
        return v == 0.0 and a == 0.0
    rows, bounds = [], []
    for k in range(1, n + 1):
        accel = [T if i <= k else 0.0 for i in range(1, n + 1)]  # a_k = a + T sum_{i<=k} J_i
        speed = [T * T * (k - i + 0.5) if i <= k else 0.0 for i in range(1, n + 1)]  # v_k = v + k a T + ...
        rows += [accel, [-c for c in accel], [-c for c in speed]]
        bounds += [A_MAX - a, A_MAX + a, v + k * a * T]
    equal = [[T] * n, [T * T * (n - i + 0.5) for i in range(1, n + 1)]]
    result = linprog(
        np.zeros(n),
        A_ub=np.array(rows),
        b_ub=np.array(bounds),
        A_eq=np.array(equal),
        b_eq=np.array([-a, -(v + n * a * T)]),
        bounds=[(-J_MAX, J_MAX)] * n,
        method="highs",
    )
    return result.status == 0


def run_law(v: float, a: float, max_periods: int = 400) -> dict:
    """The law's closed loop from (v, a), period by period, with the least speed seen on a fine grid."""
    least_speed, jerks, travel = v, [], 0.0
    grid = np.linspace(0.0, T, 41)[1:]
    for k in range(max_periods):
        if abs(v) < 1e-9 and abs(a) < 1e-9:
            return {"periods": k, "least_speed": least_speed, "jerks": jerks, "travel": travel}
        j = _core.stop_jerk(v, a, T, J_MAX, A_MAX)
        jerks.append(j)
        least_speed = min(least_speed, float(np.min(v + a * grid + 0.5 * j * grid**2)))
        travel += v * T + 0.5 * a * T**2 + j * T**3 / 6.0
        v, a = v + a * T + 0.5 * j * T**2, a + j * T
        assert abs(a) <= A_MAX * (1 + 1e-9), (k, v, a)
    raise AssertionError(f"not stopped within {max_periods} periods: v = {v}, a = {a}")


def states(count: int, seed: int) -> list[tuple[float, float]]:
    """(v, a) from rest to 20 m/s, a anywhere within its bound from which a stop without reversing
    exists at all (v + a T / 2 >= 0: otherwise v changes sign within a period whatever the jerk)."""
    rng = np.random.default_rng(seed)
    out = [(4.0, 0.0), (0.05, 0.0), (0.3, -1.0), (2.0, 1.0), (20.0, 0.0), (0.01, 0.5)]
    while len(out) < count:
        v, a = float(rng.uniform(0.0, 8.0) ** 1.5 / 2), float(rng.uniform(-A_MAX, A_MAX))
        if v + a * T / 2 > 0:
            out.append((v, a))
    return out


@pytest.mark.parametrize("v, a", states(40, seed=1))
def test_the_law_stops_exactly_never_reverses_and_is_time_optimal(v, a):
    run = run_law(v, a)
    assert run["least_speed"] >= -1e-12
    assert max(abs(j) for j in run["jerks"]) <= J_MAX * (1 + 1e-9)
    n = run["periods"]
    assert not stops_within(v, a, n - 1), f"{n - 1} periods suffice from v = {v}, a = {a}"
    # The distance it reports is the one it travels.
    assert _core.stop_distance(v, a, T, J_MAX, A_MAX) == pytest.approx(run["travel"], abs=1e-9)


@pytest.mark.parametrize("v, a", [(-3.0, 0.5), (-0.04, 0.0), (-1.0, -1.0)])
def test_reversing_stops_the_same_way_mirrored(v, a):
    assert _core.stop_jerk(v, a) == pytest.approx(-_core.stop_jerk(-v, -a), abs=0.0)
    assert _core.stop_distance(v, a) == pytest.approx(-_core.stop_distance(-v, -a), rel=1e-15)


def test_at_rest_it_stays_at_rest():
    assert _core.stop_jerk(0.0, 0.0) == 0.0
    assert _core.stop_distance(0.0, 0.0) == 0.0


def test_the_continuous_optimum_bounds_it_from_below():
    """From 4 m/s at a = 0 the continuous-time optimum (jerk to -a_max, hold, jerk back: Ruckig's
    profile) takes v / a_max + a_max / J_max = 4.4 s; on the 0.2 s grid the law can only take longer,
    and here it takes exactly that (22 periods), covering v² / (2 a_max) + v a_max / (2 J_max) = 8.8 m."""
    run = run_law(4.0, 0.0)
    assert run["periods"] * T == pytest.approx(4.0 / A_MAX + A_MAX / J_MAX)
    assert run["travel"] == pytest.approx(4.0**2 / (2 * A_MAX) + 4.0 * A_MAX / (2 * J_MAX))
