"""h^(j) from the filter's AD against derivatives of h measured along simulated trajectories.

For random states, obstacles (half of them moving) and held affine inputs w, the test integrates
the model equations of oracle_model.py (RK4 with steps <= 0.5 ms, forward and backward in time from
t = 0), evaluates h of both reference points on the trajectory at Chebyshev nodes of [-0.1, 0.1] s
and differentiates a least-squares Chebyshev fit of h(t) at t = 0 (a fit averages the rounding
noise that difference stencils amplify at third order). Orders below the relative degree must not
depend on w; the top order must equal L_f^r h + L_g L_f^(r−1) h · w = derivatives[r] − a · w.
"""

import numpy as np
import pytest

import mcbf._core as core
import oracle_model
from paper_vehicle import paper_sized

HALF_WIDTH = 0.1  # [s]
NODES = 41
DEGREE = 14
TIMES = [0.0, *(HALF_WIDTH * np.cos(np.pi * (np.arange(NODES) + 0.5) / NODES))]
TOLERANCE = 1e-6  # relative, |measured - predicted| / (1 + |measured|)


def trajectory(flow, X, W, times, max_step=5e-4):
    """States at `times` (both signs), by RK4 from t = 0 with steps <= max_step."""
    out = {0.0: X}
    for direction in (1, -1):
        t_prev, Xt = 0.0, X
        for t in sorted((t for t in times if t * direction > 0), key=abs):
            steps = int(np.ceil(abs(t - t_prev) / max_step))
            dt = (t - t_prev) / steps
            for _ in range(steps):
                Xt = oracle_model.rk4_step(flow, Xt, W, dt)
            out[t], t_prev = Xt, t
    return [out[t] for t in times]


def fitted_derivatives(values, max_order=3):
    fit = np.polynomial.Chebyshev.fit(TIMES, values, DEGREE, domain=[-HALF_WIDTH, HALF_WIDTH])
    return [fit.deriv(j)(0.0) if j else fit(0.0) for j in range(max_order + 1)]


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
def test_derivatives_match_trajectories(name):
    rng = np.random.default_rng(11 if name == "msttr" else 12)
    n = 150
    if name == "msttr":
        model = paper_sized(core.Msttr)
        X = np.column_stack(
            [
                rng.uniform(-20, 20, n),
                rng.uniform(-20, 20, n),
                rng.uniform(1, 10, n),
                rng.uniform(-1, 1, n),
                rng.uniform(-np.pi, np.pi, n),
                rng.uniform(-0.7, 0.7, n),
                rng.uniform(-0.7, 0.7, n),
                rng.uniform(-0.7, 0.7, n),
            ]
        )
        W = np.column_stack([rng.uniform(-2.5, 2.5, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-0.5, 0.5, n)])
    else:
        model = paper_sized(core.Ssttr)
        X = np.column_stack(
            [
                rng.uniform(-20, 20, n),
                rng.uniform(-20, 20, n),
                rng.uniform(1, 10, n),
                rng.uniform(-np.pi, np.pi, n),
                rng.uniform(-0.7, 0.7, n),
            ]
        )
        W = np.column_stack([rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)])
    flow = oracle_model.flow(name, affine=True)  # held affine inputs: [a, tan delta1] for the SSTTR
    # The paper's points, one at each body's reference point (oracle_model.body_points).
    filt = core.SafetyFilter(model, core.paper_safety_config(model))
    clearances = [p.clearance for p in filt.config.points]
    O = np.column_stack(
        [
            X[:, 0] + rng.uniform(-15, 15, n),
            X[:, 1] + rng.uniform(-15, 15, n),
            rng.uniform(0.5, 2, n),
            rng.uniform(-2, 2, n) * (rng.random(n) < 0.5),
            rng.uniform(-2, 2, n) * (rng.random(n) < 0.5),
        ]
    )

    states = trajectory(flow, X, W, TIMES)
    samples = {0: [], 1: []}
    for t, Xt in zip(TIMES, states):
        centre = O[:, :2] + O[:, 3:5] * t
        for body, p in enumerate(oracle_model.body_points(name, Xt)):
            samples[body].append(oracle_model.disc_barrier(p, centre, clearances[body], O[:, 2]))
    measured = {
        body: np.array([fitted_derivatives(np.array(samples[body])[:, i]) for i in range(n)]) for body in (0, 1)
    }

    worst = 0.0
    for i in range(n):
        res = filt.evaluate(X[i], O[i : i + 1])
        for body in (0, 1):
            r = res.degrees[body]
            derivs = res.derivatives[body]
            assert np.all(np.isnan(derivs[r + 1 :]))
            for j in range(r + 1):
                predicted = derivs[j] if j < r else derivs[r] - res.A[body] @ W[i]
                err = abs(predicted - measured[body][i, j]) / (1 + abs(measured[body][i, j]))
                worst = max(worst, err)
                assert err < TOLERANCE, (name, i, body, j, predicted, measured[body][i, j])
    print(f"{name}: worst relative error {worst:.2e}")
    assert worst > 0
