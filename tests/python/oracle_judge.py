"""Judging mcbf's QP solutions against independent solvers, by their answers and not their status codes.

Each oracle's answer is (x, objective, what its status claimed). The rules, for a strictly convex QP
(whose optimum is unique):
  * at least one oracle must agree with mcbf (x and objective within the tolerance), else the test fails;
  * an oracle that disagrees fails the test only if its answer proves mcbf wrong: feasible (to the
    tolerance) with an objective lower than mcbf's by more than the tolerance. Otherwise the oracle is
    the one that is off (infeasible, or not optimal), and that is recorded, not failed;
  * an oracle whose status says "failed" while its answer agrees, or says "solved" while it is off, is
    recorded too.
What was recorded is printed at the end of the pytest run (conftest.py), so an oracle release that
changes its behaviour is seen without turning the suite red.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

#: (test, oracle, what happened) -> how many times; printed by conftest.pytest_terminal_summary.
NOTES: Counter = Counter()


@dataclass
class Answer:
    oracle: str
    x: np.ndarray | None  #: None when the oracle returned nothing usable
    objective: float | None
    claimed_solved: bool
    status: str


def objective(p: dict, x: np.ndarray) -> float:
    return float(0.5 * x @ p["H"] @ x + p["g"] @ x)


def infeasibility(p: dict, x: np.ndarray) -> float:
    """The largest violation of the bounds and rows, relative to the row's scale."""
    n = len(p["g"])
    C = np.asarray(p["C"], dtype=float).reshape(-1, n)
    s = C @ x
    scale = 1.0 + np.abs(C).max(axis=1, initial=0.0) * (1.0 + np.abs(x).max(initial=0.0))
    with np.errstate(invalid="ignore"):
        worst = [
            np.max(p["lb"] - x, initial=0.0),
            np.max(x - p["ub"], initial=0.0),
            np.max((p["l"] - s) / scale, initial=0.0),
            np.max((s - p["u"]) / scale, initial=0.0),
        ]
    return float(max(worst))


def judge(test: str, p: dict, x: np.ndarray, f: float, answers: list[Answer], tol: float, case: str = "") -> dict:
    """Checks mcbf's (x, f) for problem p against the oracles' answers (rules above); returns the
    relative differences per oracle. Raises AssertionError naming the test, the case, the oracle and
    the figures; notes are counted per test (not per case)."""
    where = f"{test} {case}".strip()
    assert infeasibility(p, x) <= tol, f"{where}: mcbf's answer violates a constraint by {infeasibility(p, x):.2e}"
    nx = max(1.0, float(np.linalg.norm(x)))
    nf = max(1.0, abs(f))
    diffs, agreeing = {}, []
    for a in answers:
        if a.x is None or not np.all(np.isfinite(a.x)):
            NOTES[(test, a.oracle, f"no solution ({a.status})")] += 1
            continue
        fa = objective(p, a.x) if a.objective is None else a.objective
        dx, df = float(np.linalg.norm(x - a.x)) / nx, abs(f - fa) / nf
        diffs[a.oracle] = max(dx, df)
        if dx <= tol and df <= tol:
            agreeing.append(a.oracle)
            if not a.claimed_solved:
                NOTES[(test, a.oracle, f"status '{a.status}', answer agrees with mcbf")] += 1
            continue
        feasible = infeasibility(p, a.x) <= tol
        assert not (feasible and fa < f - tol * nf), (
            f"{where}: {a.oracle} ({a.status}) found a feasible point with objective {fa:.12g} < mcbf's {f:.12g} "
            f"(|dx| = {dx:.2e}): mcbf's answer is not the optimum"
        )
        why = "infeasible" if not feasible else "higher objective"
        NOTES[(test, a.oracle, f"status '{a.status}', answer off ({why}) where another oracle agrees")] += 1
    assert agreeing, f"{where}: no oracle agrees with mcbf's answer (relative differences: {diffs})"
    return diffs
