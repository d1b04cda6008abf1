"""LTV-MPC: the condensed QP solves the same problem as eq. (31) posed directly.

At states recorded along closed-loop runs, the MPC is posed again in its uncondensed form -- states
and inputs stacked, the dynamics as equality constraints, A_k, B_k, c_k from the SymPy model of
oracle_model.py (independent of the C++ Jacobians) -- and solved with ProxQP at 1e-12; its inputs
must equal mcbf's to 1e-7. The condensed matrices mcbf exposes are also solved with quadprog.
"""

import numpy as np
import proxsuite
import pytest
import quadprog
from scipy.optimize import linprog

import oracle_model
from mcbf import _core as core
from mcbf import oracles
from oracle_judge import NOTES

L1, L2 = oracle_model.L1, oracle_model.L2
TURN90 = [{"line": 30.0}, {"arc_radius": 15.0, "turn_deg": 90.0}, {"line": 40.0}]


def sym(name):
    """F(x, u) and its Jacobians from the SymPy model of oracle_model.py, at the paper's lengths."""

    def at(what):
        return lambda x, u: oracle_model.evaluate(name, what, x, u, L1, L2)

    return at("F"), at("dFdx"), at("dFdu")


PAPER = {
    "msttr": (np.diag([1, 1, 0.5, 0, 0.05, 0.1, 0, 0.0]), np.diag([0.01, 0.05, 0.05])),
    "ssttr": (np.diag([1, 1, 0.5, 0.5, 0.5]), np.diag([0.01, 0.05])),
}


def stacked_mpc(name, model, x0, xr, ur, ts, u_prev, consistent=False, state_bounds=True):
    """Eq. (31) uncondensed: z = [x_1..x_N, u_0..u_{N-1}], solved by ProxQP. Returns the inputs (N, nu)
    and the number of active inequalities; (None, None) when HiGHS finds the constraints infeasible."""
    f, fx, fu = sym(name)
    Q, R = PAPER[name]
    P = Q
    N, nu = ur.shape
    nx = xr.shape[1]
    nz = N * nx + N * nu

    def xi(k):  # x_k, k = 1..N
        return slice((k - 1) * nx, k * nx)

    def ui(k):  # u_k, k = 0..N-1
        return slice(N * nx + k * nu, N * nx + (k + 1) * nu)

    H = np.zeros((nz, nz))
    g = np.zeros(nz)
    for k in range(1, N + 1):
        W = P if k == N else Q
        H[xi(k), xi(k)] += 2 * W
        g[xi(k)] -= 2 * W @ xr[k]
    for k in range(N):
        H[ui(k), ui(k)] += 2 * R
        g[ui(k)] -= 2 * R @ ur[k]
    Aeq = np.zeros((N * nx, nz))
    beq = np.zeros(N * nx)
    for k in range(N):
        A = np.eye(nx) + fx(xr[k], ur[k]) * ts
        B = fu(xr[k], ur[k]) * ts
        if consistent:
            c = xr[k + 1] - A @ xr[k] - B @ ur[k]
        else:
            c = (f(xr[k], ur[k]) - fx(xr[k], ur[k]) @ xr[k] - fu(xr[k], ur[k]) @ ur[k]) * ts
        rows = slice(k * nx, (k + 1) * nx)
        Aeq[rows, xi(k + 1)] = np.eye(nx)
        Aeq[rows, ui(k)] = -B
        if k == 0:
            beq[rows] = A @ x0 + c
        else:
            Aeq[rows, xi(k)] = -A
            beq[rows] = c
    rows, lo, hi = [], [], []
    xmax, umax = model.state_max(), model.input_max()
    for k in range(1, N + 1 if state_bounds else 1):
        for i in np.flatnonzero(np.isfinite(xmax)):
            r = np.zeros(nz)
            r[xi(k).start + i] = 1
            rows.append(r), lo.append(-xmax[i]), hi.append(xmax[i])
    for k in range(N):
        for i in range(nu):
            r = np.zeros(nz)
            r[ui(k).start + i] = 1
            rows.append(r), lo.append(-umax[i]), hi.append(umax[i])
    if name == "ssttr":
        step = model.params.limits.omega1_max * ts
        for k in range(N):
            r = np.zeros(nz)
            r[ui(k).start + 1] = 1
            if k > 0:
                r[ui(k - 1).start + 1] = -1
                rows.append(r), lo.append(-step), hi.append(step)
            elif u_prev is not None:
                rows.append(r), lo.append(u_prev[1] - step), hi.append(u_prev[1] + step)
    Cin = np.array(rows)
    # Feasibility first, by an LP solver (independent of both QP solvers).
    lp = linprog(
        np.zeros(nz),
        A_ub=np.vstack([Cin, -Cin]),
        b_ub=np.concatenate([hi, -np.array(lo)]),
        A_eq=Aeq,
        b_eq=beq,
        bounds=(None, None),
        method="highs",
    )
    if lp.status == 2:
        return None, None, False, "infeasible (LP)"
    qp = proxsuite.proxqp.dense.QP(nz, N * nx, len(rows))
    qp.settings.eps_abs = 1e-12
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = 100000
    qp.init(H, g, Aeq, beq, Cin, np.array(lo), np.array(hi))
    qp.solve()
    z = qp.results.x
    active = np.sum(np.minimum(np.abs(Cin @ z - lo), np.abs(Cin @ z - hi)) < 1e-7)
    return (
        z[N * nx :].reshape(N, nu),
        active,
        oracles.proxsuite_solved(qp.results.info.status),
        str(qp.results.info.status),
    )


def quadprog_condensed(d):
    """The condensed QP of mcbf with quadprog."""
    return quadprog.solve_qp(*oracles.quadprog_form(d))[0]


def closed_loop(name, steps, lateral=1.0, heading=0.2, horizon=5, consistent=False):
    """Runs the MPC on the plant (RK4, 0.01 s, input held over ts); yields (t, x, u_prev, result, mpc)."""
    cls = core.Msttr if name == "msttr" else core.Ssttr
    model = cls()
    ref = core.Reference(model, [0.0, 0.0, 0.0], TURN90, speed=4.0, initial_speed=4.0)
    mpc = core.LtvMpc(model, horizon=horizon, consistent_offsets=consistent)
    f = sym(name)[0]
    x = ref.state(0.0)
    x[1] += lateral
    th = model.state_index["theta"]
    x[th] += heading
    u_prev = None
    for n in range(steps):
        t = n * 0.2
        res = mpc.step(t, x, ref, u_prev)
        yield t, x.copy(), u_prev, res, mpc, model, ref
        u_prev = res.u.copy()
        x = oracle_model.rk4_hold(f, x, res.u, 0.2, 0.01)


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@pytest.mark.parametrize(
    "case",
    [dict(lateral=1.0, heading=0.2), dict(lateral=3.0, heading=0.5), dict(lateral=1.0, heading=0.2, consistent=True)],
)
def test_condensed_equals_uncondensed(name, case):
    active_total = 0
    checked = 0
    relaxed = 0
    for n, (t, x, u_prev, res, mpc, model, _ref) in enumerate(closed_loop(name, 80, **case)):
        if n % 4 and res.status == core.MpcStatus.OK:
            continue
        d = mpc.qp()
        args = (name, model, x, res.reference_states, res.reference_inputs, 0.2, u_prev, case.get("consistent", False))
        U, active, solved, status = stacked_mpc(*args)
        if res.status == core.MpcStatus.STATE_BOUNDS_RELAXED:
            # mcbf found the state bounds infeasible: so must the LP, and without them the solutions agree.
            assert U is None, t
            U, active, solved, status = stacked_mpc(*args, state_bounds=False)
            assert d["num_state_rows"] > 0 and d["C"].shape[0] == d["num_rate_rows"]
            relaxed += 1
        else:
            assert res.status == core.MpcStatus.OK, (t, res)
        # The condensed QP's own answer (quadprog on mcbf's condensed matrices) checks the solver;
        # ProxQP's answer of the uncondensed problem checks the condensing too. ProxQP is judged by
        # its answer: one that disagrees while its status says it did not solve is recorded.
        np.testing.assert_allclose(quadprog_condensed(d), res.inputs.ravel(), rtol=0, atol=1e-7)
        if not np.allclose(res.inputs, U, rtol=0, atol=1e-7) and not solved:
            NOTES[("test_condensed_equals_uncondensed", "proxsuite", f"status '{status}', answer off")] += 1
            continue
        if not solved:
            NOTES[("test_condensed_equals_uncondensed", "proxsuite", f"status '{status}', answer agrees")] += 1
        np.testing.assert_allclose(res.inputs, U, rtol=0, atol=1e-7)
        np.testing.assert_allclose(res.u, U[0], rtol=0, atol=1e-7)
        active_total += active
        checked += 1
    assert checked >= 20  # instances where the uncondensed answer confirmed the condensing
    if case["lateral"] > 2:
        assert active_total > 0  # the aggressive start exercises active bounds
    else:
        assert relaxed == 0


def test_predictions_and_reference_are_consistent():
    for t, x, _u_prev, res, mpc, _model, ref in closed_loop("msttr", 20):
        np.testing.assert_array_equal(res.states[0], x)
        # The reference the step used is the planner's, sampled at t + k ts.
        for k in range(mpc.horizon + 1):
            xr, ur = ref.sample(t + k * 0.2)
            np.testing.assert_array_equal(res.reference_states[k], xr)
            if k < mpc.horizon:
                np.testing.assert_array_equal(res.reference_inputs[k], ur)
        for k in range(mpc.horizon):
            A, B, c = mpc.ltv(k)
            np.testing.assert_allclose(res.states[k + 1], A @ res.states[k] + B @ res.inputs[k] + c, atol=1e-9)
        assert res.cost >= 0 and res.duration_us > 0
        assert res.qp_status == core.QpStatus.OPTIMAL


def test_statuses_and_argument_errors():
    model = core.Ssttr()
    ref = core.Reference(model, [0, 0, 0], TURN90)
    mpc = core.LtvMpc(model)
    x = ref.state(0.0)
    first = mpc.step(0.0, x, ref)
    assert first.status == core.MpcStatus.OK
    bad = x.copy()
    bad[0] = np.nan
    r = mpc.step(0.2, bad, ref, first.u)
    assert r.status == core.MpcStatus.INVALID_STATE
    np.testing.assert_array_equal(r.u, first.inputs[1])
    with pytest.raises(ValueError, match="x: expected shape"):
        mpc.step(0.0, x[:3], ref)
    with pytest.raises(ValueError, match=r"mpc.r"):
        core.LtvMpc(model, r=[0.01, 0.0])
    with pytest.raises(ValueError, match="horizon = 7"):
        core.LtvMpc(model, horizon=7)
    long = core.LtvMpc(model, horizon=20)
    assert long.horizon == 20 and long.step(0.0, x, ref).inputs.shape == (20, 2)
    # The SSTTR's rate limit holds against the applied δ1 even when the plan wants more.
    wrong = x.copy()
    wrong[1] += 3.0
    r = mpc.step(0.0, wrong, ref, np.array([0.0, 0.0]))
    assert abs(r.u[1]) <= model.params.limits.omega1_max * 0.2 + 1e-12


def test_timing_helper_reports_each_step():
    run = list(closed_loop("msttr", 10))
    mpc, ref = run[0][4], run[0][6]
    us = mpc.time_steps([r[0] for r in run], np.array([r[1] for r in run]), ref, repeats=2)
    assert us.shape == (2, 10) and np.all(us > 0)
