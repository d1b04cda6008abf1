#!/usr/bin/env python3
"""Benchmark of one LTV-MPC step (linearise, condense, solve): mcbf in C++ beside CVXPY.

Records the states of a closed-loop run along the 90° turn (start 1 m / 0.2 rad off), then
 - replays mcbf's step() over them, timed in C++ with the steady clock (LtvMpc.time_steps), with
   the warm start a real loop has;
 - solves the same eq. (31) at the same states with a parametrised (DPP) CVXPY problem, compiled
   once; its time includes the linearisation (numpy, from the model's Jacobians), setting the
   parameters and solve() (Clarabel), i.e. the same work as mcbf's step.
Prints median / p99 in µs and the largest difference of the first input between the two.

    PYTHONPATH=build/dev-NAME/pkg .venv/bin/python tools/bench_mpc.py [--repeats 30] [--horizon 5]
"""

import argparse
import time

import cvxpy as cp
import numpy as np

from mcbf import _core as core

TURN90 = [{"line": 30.0}, {"arc_radius": 15.0, "turn_deg": 90.0}, {"line": 40.0}]


def record(model, ref, horizon, seconds=30.0, ts=0.2):
    mpc = core.LtvMpc(model, horizon=horizon)
    x = ref.state(0.0)
    x[1] += 1.0
    x[model.state_index["theta"]] += 0.2
    ts_list, xs, us = [], [], []
    u_prev = None
    for n in range(int(seconds / ts)):
        t = n * ts
        r = mpc.step(t, x, ref, u_prev)
        ts_list.append(t)
        xs.append(x.copy())
        us.append(np.zeros(model.nu) if u_prev is None else u_prev.copy())
        u_prev = r.u.copy()
        for _ in range(20):  # RK4 0.01 s, input held
            f = model.dynamics
            k1 = f(x, r.u)
            k2 = f(x + 0.005 * k1, r.u)
            k3 = f(x + 0.005 * k2, r.u)
            k4 = f(x + 0.01 * k3, r.u)
            x = x + 0.01 / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(ts_list), np.array(xs), np.array(us)


class CvxpyMpc:
    """Eq. (31) as a DPP CVXPY problem: A_k, B_k, c_k, x0, x_r, u_r, the rate bound are parameters."""

    def __init__(self, model, horizon, ts=0.2):
        self.model, self.N, self.ts = model, horizon, ts
        nx, nu, N = model.nx, model.nu, horizon
        if model.name == "msttr":
            q, r = [1, 1, 0.5, 0, 0.05, 0.1, 0, 0], [0.01, 0.05, 0.05]
        else:
            q, r = [1, 1, 0.5, 0.5, 0.5], [0.01, 0.05]
        # sum_squares(√Q (x − x_r)) keeps the problem DPP (quad_form of a parametrised argument is not).
        sq, sr = np.diag(np.sqrt(q)), np.diag(np.sqrt(r))
        self.A = [cp.Parameter((nx, nx)) for _ in range(N)]
        self.B = [cp.Parameter((nx, nu)) for _ in range(N)]
        self.c = [cp.Parameter(nx) for _ in range(N)]
        self.x0 = cp.Parameter(nx)
        self.xr = cp.Parameter((N + 1, nx))
        self.ur = cp.Parameter((N, nu))
        self.x = cp.Variable((N + 1, nx))
        self.u = cp.Variable((N, nu))
        xmax, umax = model.state_max(), model.input_max()
        bounded = np.flatnonzero(np.isfinite(xmax))
        cost = cp.sum_squares(sq @ (self.x[N] - self.xr[N]))
        cons = [self.x[0] == self.x0]
        for k in range(N):
            cost += cp.sum_squares(sq @ (self.x[k] - self.xr[k])) + cp.sum_squares(sr @ (self.u[k] - self.ur[k]))
            cons += [
                self.x[k + 1] == self.A[k] @ self.x[k] + self.B[k] @ self.u[k] + self.c[k],
                cp.abs(self.u[k]) <= umax,
                cp.abs(self.x[k + 1][bounded]) <= xmax[bounded],
            ]
        if model.name == "ssttr":
            self.d_lo, self.d_hi = cp.Parameter(), cp.Parameter()
            step = model.params.limits.omega1_max * ts
            cons += [self.u[0, 1] >= self.d_lo, self.u[0, 1] <= self.d_hi]
            cons += [cp.abs(self.u[k, 1] - self.u[k - 1, 1]) <= step for k in range(1, N)]
        self.problem = cp.Problem(cp.Minimize(cost), cons)
        assert self.problem.is_dpp()

    def step(self, t, x, ref, u_prev):
        ts, N = self.ts, self.N
        xr = np.array([ref.state(t + k * ts) for k in range(N + 1)])
        ur = np.array([ref.input(t + k * ts) for k in range(N)])
        for k in range(N):
            fx, fu = self.model.jacobians(xr[k], ur[k])
            f = self.model.dynamics(xr[k], ur[k])
            self.A[k].value = np.eye(self.model.nx) + fx * ts
            self.B[k].value = fu * ts
            self.c[k].value = (f - fx @ xr[k] - fu @ ur[k]) * ts
        self.x0.value = x
        self.xr.value = xr
        self.ur.value = ur
        if self.model.name == "ssttr":
            step = self.model.params.limits.omega1_max * ts
            prev = 0.0 if u_prev is None else u_prev[1]
            self.d_lo.value, self.d_hi.value = (-10.0, 10.0) if u_prev is None else (prev - step, prev + step)
        self.problem.solve(solver=cp.CLARABEL, warm_start=True)
        return self.u.value[0]


def percentiles(a):
    return np.median(a), np.percentile(a, 99)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=30, help="replays of the recorded run for mcbf")
    ap.add_argument("--horizon", type=int, default=5, choices=[5, 20])
    ap.add_argument("--cvxpy-steps", type=int, default=60, help="recorded steps solved with CVXPY")
    args = ap.parse_args()
    print(f"LTV-MPC step, 90° turn, N = {args.horizon}, T_s = 0.2 s (times in µs)")
    print(f"{'model':6} {'solver':28} {'median':>10} {'p99':>10} {'steps':>7}")
    for model in (core.Msttr(), core.Ssttr()):
        ref = core.Reference(model, [0.0, 0.0, 0.0], TURN90)
        t, xs, ups = record(model, ref, args.horizon)
        mpc = core.LtvMpc(model, horizon=args.horizon)
        has_prev = model.name == "ssttr"
        us = mpc.time_steps(t, xs, ref, ups if has_prev else None, repeats=args.repeats).ravel()
        med, p99 = percentiles(us)
        print(f"{model.name:6} {'mcbf (C++ steady clock)':28} {med:10.1f} {p99:10.1f} {us.size:7d}")
        # The same steps once more through Python, to show what the binding adds.
        mpc.reset()
        wall = []
        for i in range(len(t)):
            s = time.perf_counter()
            mpc.step(t[i], xs[i], ref, ups[i] if (has_prev and i > 0) else None)
            wall.append((time.perf_counter() - s) * 1e6)
        med, p99 = percentiles(np.array(wall))
        print(f"{model.name:6} {'mcbf via Python binding':28} {med:10.1f} {p99:10.1f} {len(wall):7d}")
        cv = CvxpyMpc(model, args.horizon)
        mpc.reset()
        times, diff = [], 0.0
        n = min(args.cvxpy_steps, len(t))
        for i in range(n):
            u_prev = ups[i] if (has_prev and i > 0) else None
            s = time.perf_counter()
            u0 = cv.step(t[i], xs[i], ref, u_prev)
            times.append((time.perf_counter() - s) * 1e6)
            diff = max(diff, float(np.abs(u0 - mpc.step(t[i], xs[i], ref, u_prev).u).max()))
        med, p99 = percentiles(np.array(times[1:]))  # the first solve compiles the problem
        print(
            f"{model.name:6} {'CVXPY DPP + Clarabel':28} {med:10.1f} {p99:10.1f} {n - 1:7d}"
            f"   max |u_cvxpy - u_mcbf| = {diff:.1e}"
        )


if __name__ == "__main__":
    main()
