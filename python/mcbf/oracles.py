"""The independent QP solvers that mcbf's own is checked and benchmarked against (DAQP, quadprog,
OSQP, ProxQP), and what each of them documents as "an answer".

A status code is the solver's opinion of its answer, not the answer: releases add codes (DAQP 0.11
returns 4, "optimal, inexact", where older releases returned 1 for the same solution), so callers
judge an oracle by its solution and use these only to say what the oracle claimed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

#: DAQP exit flags that carry a solution (DAQP's constants.h): 1 optimal, 2 optimal with a soft
#: constraint violated, 4 optimal but found at the noise floor (a row violated by more than
#: primal_tol). 3 (feasible / no freedom left, hierarchical QPs) is no optimum; negative flags are
#: failures (-1 infeasible, -2 cycling, -3 unbounded, -4 iteration limit, ...).
DAQP_SOLVED = {1: "optimal", 2: "soft optimal", 4: "optimal, inexact"}
DAQP_FAILED = {
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "non-convex",
    -6: "overdetermined initial active set",
    -7: "time limit",
    -8: "unsupported",
    3: "feasible, not optimal",
}

#: OSQP status strings that carry a solution: "solved" (and "solved inaccurate": the conditions hold
#: with ten times the tolerances).
OSQP_SOLVED = ("solved", "solved inaccurate")


def daqp_solved(flag: int) -> bool:
    return int(flag) in DAQP_SOLVED


def daqp_status(flag: int) -> str:
    flag = int(flag)
    return DAQP_SOLVED.get(flag) or DAQP_FAILED.get(flag) or f"exit flag {flag}"


def osqp_solved(status: object) -> bool:
    return str(status).lower() in OSQP_SOLVED


def proxsuite_solved(status: object) -> bool:
    import proxsuite

    return bool(status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED)


def quadprog_form(p: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """A QP in mcbf's form (H, g, lb ≤ x ≤ ub, l ≤ C x ≤ u; ±inf for no bound) as quadprog.solve_qp's
    arguments (G, a, C, b, meq): min ½xᵀGx − aᵀx subject to Cᵀx ≥ b, the first meq rows equalities
    (a two-sided constraint with l = u, or a fixed variable, is one equality row)."""
    import numpy as np

    n = len(p["g"])
    eye = np.eye(n)
    C = np.asarray(p["C"], dtype=float).reshape(-1, n)
    rows, rhs, eq_rows, eq_rhs = [], [], [], []
    for a, lo, hi in [(eye[i], p["lb"][i], p["ub"][i]) for i in range(n)] + list(zip(C, p["l"], p["u"])):
        if lo == hi:
            eq_rows.append(a)
            eq_rhs.append(lo)
            continue
        if np.isfinite(lo):
            rows.append(a)
            rhs.append(lo)
        if np.isfinite(hi):
            rows.append(-a)
            rhs.append(-hi)
    A = np.array(eq_rows + rows, dtype=float).reshape(-1, n)
    b = np.array(eq_rhs + rhs, dtype=float)
    return np.array(p["H"], dtype=float), -np.asarray(p["g"], dtype=float), A.T.copy(), b, len(eq_rows)
