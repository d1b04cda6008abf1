"""The rules by which QP oracles are judged (oracle_judge.py), on a problem small enough to solve by
hand: min ½|x|² − x₀ subject to x₀ ≤ 0.5, whose optimum is x = (0.5, 0), objective −0.375."""

import numpy as np
import pytest

from mcbf import oracles
from oracle_judge import NOTES, Answer, judge

P = dict(
    H=np.eye(2),
    g=np.array([-1.0, 0.0]),
    lb=np.full(2, -np.inf),
    ub=np.full(2, np.inf),
    C=np.array([[1.0, 0.0]]),
    l=np.array([-np.inf]),
    u=np.array([0.5]),
)
X, F = np.array([0.5, 0.0]), -0.375


@pytest.fixture(autouse=True)
def own_notes():
    """These tests' notes are not the suite's: the summary shows only what real oracles did."""
    saved = NOTES.copy()
    NOTES.clear()
    yield
    NOTES.clear()
    NOTES.update(saved)


def test_an_agreeing_oracle_with_a_failure_status_is_recorded_not_failed():
    judge("t", P, X, F, [Answer("a", X.copy(), F, False, "iteration limit")], 1e-9)
    assert NOTES[("t", "a", "status 'iteration limit', answer agrees with mcbf")] == 1


def test_no_agreeing_oracle_fails():
    with pytest.raises(AssertionError, match="no oracle agrees"):
        judge("t", P, X, F, [Answer("a", None, None, False, "infeasible")], 1e-9)


def test_an_oracle_with_a_better_feasible_point_proves_mcbf_wrong():
    wrong = np.array([0.4, 0.0])  # feasible, objective -0.32 > -0.375
    f_wrong = 0.5 * wrong @ wrong - wrong[0]
    with pytest.raises(AssertionError, match="not the optimum"):
        judge(
            "t",
            P,
            wrong,
            f_wrong,
            [Answer("a", X.copy(), None, True, "solved"), Answer("b", wrong.copy(), None, True, "solved")],
            1e-9,
        )


def test_an_infeasible_oracle_answer_is_recorded_when_another_agrees():
    NOTES.clear()
    off = np.array([1.0, 0.0])  # violates x0 <= 0.5 (its objective, -0.5, is lower)
    judge("t", P, X, F, [Answer("a", off, None, True, "solved"), Answer("b", X.copy(), None, True, "solved")], 1e-9)
    assert NOTES[("t", "a", "status 'solved', answer off (infeasible) where another oracle agrees")] == 1


def test_an_infeasible_mcbf_answer_fails():
    with pytest.raises(AssertionError, match="violates a constraint"):
        judge("t", P, np.array([1.0, 0.0]), -0.5, [Answer("a", X.copy(), F, True, "solved")], 1e-9)


def test_daqp_statuses():
    assert all(oracles.daqp_solved(f) for f in (1, 2, 4))  # 4: optimal, inexact (DAQP 0.11)
    assert not any(oracles.daqp_solved(f) for f in (3, -1, -4, 0))
    assert oracles.daqp_status(4) == "optimal, inexact" and oracles.daqp_status(99) == "exit flag 99"
