#!/usr/bin/env python3
"""Benchmark of mcbf's QP solver against DAQP and quadprog on the QPs mcbf solves.

    PYTHONPATH=build/dev-NAME/pkg .venv/bin/python tools/bench_qp.py [--instances 300] [--passes 5]

Two shapes, each a sequence of instances as a control loop meets them:
  mpc     the condensed LTV-MPC of the MSTTR (8 states, 3 inputs, horizon 5): 15 variables,
          box bounds on every input, two-sided bounds on the 5 bounded states at steps 1..5
          (25 rows), linearised with mcbf's own model about a reference turn driven near the
          speed and steering limits, from a measured state that wanders off the reference.
  filter  the safety filter's QP: 3 variables, H = I, g = -u_nom, 16 one-sided barrier rows
          a_i u <= b_i that rotate slowly, box bounds.

Timing: mcbf is timed in C++ with a steady clock around QpSolver::solve (no Python in the
loop; cold = no warm start, warm = previous active set, warm+fact = warm start and the H
factorisation reused, as the safety filter does). DAQP: its own reported solve_time (and
setup_time, which holds its factorisation of H). quadprog: Python wall time around the call (it
reports no time, so this includes a few µs of Python call overhead). Median / p99 / max in µs.
Every solution is checked against DAQP's (relative 1e-7) before timing is reported.
"""

import argparse

import numpy as np

from mcbf import _core
from mcbf.bench import solve_daqp, solve_quadprog

INF = np.inf


# ---------------------------------------------------------------- MPC-shaped QPs
def mpc_instances(count, rng, horizon=5, ts=0.1):
    model = _core.Msttr()
    nx, nu = model.nx, model.nu
    x_max = np.asarray(model.state_max(), dtype=float)
    u_max = np.asarray(model.input_max(), dtype=float)
    bounded = np.flatnonzero(np.isfinite(x_max))
    # Reference: driven at 95% of v_max with the tractor steering swept to half its limit and
    # the trailer steering keeping the articulation bounded (a proportional rule on psi), so
    # that speed, steering and articulation bounds come into play.
    steps = count + horizon + 1
    t = np.arange(steps) * ts
    u_ref = np.zeros((steps, nu))
    x_ref = np.zeros((steps, nx))
    x_ref[0, model.V] = 0.95 * x_max[model.V]
    d1max, d2max = x_max[model.DELTA1], x_max[model.DELTA2]
    for k in range(steps - 1):
        u_ref[k, 1] = 0.5 * d1max * 0.5 * np.cos(0.5 * t[k])
        d2_target = np.clip(3.0 * x_ref[k, model.PSI], -0.7 * d2max, 0.7 * d2max)
        u_ref[k, 2] = np.clip(0.3 * (d2_target - x_ref[k, model.DELTA2]) / ts, -0.9 * u_max[2], 0.9 * u_max[2])
        x_ref[k + 1] = x_ref[k] + ts * np.asarray(model.dynamics(x_ref[k], u_ref[k]))
    Q = np.diag(np.where(np.arange(nx) < 2, 10.0, 1.0))
    R = np.diag(np.full(nu, 0.1))
    dev = np.zeros(nx)
    out = []
    for k in range(count):
        dev = 0.9 * dev + 0.05 * rng.standard_normal(nx) * np.where(
            np.isfinite(x_max), 0.3 * np.nan_to_num(x_max, posinf=1), 1.0
        )
        x0 = np.clip(x_ref[k] + dev, -0.98 * x_max, 0.98 * x_max)
        ltv = [_core.linearize(model, x_ref[k + j], u_ref[k + j], ts) for j in range(horizon)]
        # Condense: X_{j+1} = Phi_j x0 + sum_i Gam_{j,i} U_i + w_j  (absolute state and input)
        n = horizon * nu
        Phi = np.eye(nx)
        w = np.zeros(nx)
        G = np.zeros((horizon, nx, n))
        Xfree = []
        for j, (A, B, c) in enumerate(ltv):
            A, B, c = np.asarray(A), np.asarray(B), np.asarray(c)
            Phi = A @ Phi
            w = A @ w + c
            G[j] = A @ (G[j - 1] if j else np.zeros((nx, n)))
            G[j][:, j * nu : (j + 1) * nu] += B
            Xfree.append(Phi @ x0 + w)
        H = np.zeros((n, n))
        g = np.zeros(n)
        for j in range(horizon):
            Gj = G[j]
            H += Gj.T @ Q @ Gj
            g += Gj.T @ Q @ (Xfree[j] - x_ref[k + j + 1])
        H += np.kron(np.eye(horizon), R)
        g -= np.kron(np.eye(horizon), R) @ u_ref[k : k + horizon].ravel()
        H = 0.5 * (H + H.T)
        C = np.vstack([G[j][bounded] for j in range(horizon)])
        off = np.concatenate([Xfree[j][bounded] for j in range(horizon)])
        xm = np.tile(x_max[bounded], horizon)
        out.append(
            dict(H=H, g=g, lb=-np.tile(u_max, horizon), ub=np.tile(u_max, horizon), C=C, l=-xm - off, u=xm - off)
        )
    return out


# ---------------------------------------------------------------- safety-filter-shaped QPs
def filter_instances(count, rng, rows=16):
    out = []
    a = rng.standard_normal((rows, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    omega = rng.standard_normal((rows, 3)) * 0.05
    b = rng.uniform(0.05, 1.0, rows)
    u_nom = rng.standard_normal(3)
    for _ in range(count):
        a = a + np.cross(omega, a)
        a /= np.linalg.norm(a, axis=1, keepdims=True)
        b = np.clip(b + 0.02 * rng.standard_normal(rows), 0.02, 1.0)
        u_nom = 0.95 * u_nom + 0.3 * rng.standard_normal(3)
        out.append(
            dict(
                H=np.eye(3),
                g=-u_nom,
                lb=-np.full(3, 2.0),
                ub=np.full(3, 2.0),
                C=a * rng.uniform(0.5, 2.0, (rows, 1)),
                l=np.full(rows, -INF),
                u=b,
            )
        )
    return out


def feasible_only(problems):
    keep = [p for p in problems if _core.solve_qp(**p).status == _core.QpStatus.OPTIMAL]
    return keep, len(problems) - len(keep)


def stats(t):
    t = np.asarray(t)
    return np.median(t), np.percentile(t, 99), t.max()


def run_shape(name, problems, passes):
    # Correctness first: every mcbf solution agrees with DAQP's.
    for p, xd in zip(problems, solve_daqp(problems)["x"]):
        assert xd is not None, "DAQP found no solution"
        r = _core.solve_qp(**p)
        assert r.status == _core.QpStatus.OPTIMAL, r
        assert np.linalg.norm(r.x - xd) <= 1e-7 * max(1.0, np.linalg.norm(xd)), (r.x, xd)
    rows = []
    for label, warm, fact in [("mcbf cold", False, False), ("mcbf warm", True, False), ("mcbf warm+fact", True, True)]:
        _core.benchmark_qp(problems, repeats=1, warm_start=warm, reuse_factorization=fact)  # warm caches
        res = _core.benchmark_qp(problems, repeats=passes, warm_start=warm, reuse_factorization=fact)
        assert np.all(res["status"] == 0)
        rows.append((label, *stats(res["times_us"]), np.mean(res["iterations"])))
    daqp_runs = [solve_daqp(problems) for _ in range(passes)]
    rows.append(("daqp solve", *stats([t for d in daqp_runs for t in d["solve_only_us"]]), float("nan")))
    rows.append(("daqp setup+solve", *stats([t for d in daqp_runs for t in d["reported_us"]]), float("nan")))
    quadprog_wall = [t for _ in range(passes) for t in solve_quadprog(problems)["wall_us"]]
    rows.append(("quadprog (wall)", *stats(quadprog_wall), float("nan")))
    p0 = problems[0]
    print(
        f"\n{name}: {len(p0['g'])} variables, {len(p0['l'])} rows + {len(p0['g'])} bounds, "
        f"{len(problems)} instances x {passes} passes"
    )
    print(f"  {'solver':<18} {'median':>8} {'p99':>8} {'max':>8}   mean iters")
    for label, med, p99, mx, it in rows:
        its = "" if np.isnan(it) else f"{it:8.1f}"
        print(f"  {label:<18} {med:8.2f} {p99:8.2f} {mx:8.2f}   {its}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--instances", type=int, default=300)
    ap.add_argument("--passes", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    print("times in microseconds")
    for name, make in (("mpc", mpc_instances), ("filter", filter_instances)):
        problems, dropped = feasible_only(make(args.instances, rng))
        if dropped:
            print(f"{name}: {dropped} of {args.instances} instances infeasible, left out")
        run_shape(name, problems, args.passes)


if __name__ == "__main__":
    main()
