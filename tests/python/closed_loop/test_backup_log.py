"""The simulator's log says what the backup check did at every step: its outcome, the trajectories it
integrated, and what it found first on the QP's answer when it rejected it.

The check's contract, read from the log of a shipped course (turn90 has steps where the answer is
rejected and the committed plan is applied):
- an answer applied after one integration was verified: nothing was found on it;
- a step that applied anything but the answer (the plan's input, a blend, the manoeuvre, or an
  unverified brake) found something on the answer, and says what;
- no step integrates more than two trajectories.
"""

import numpy as np

from mcbf import _core, names
from mcbf.scenario import load

# BackupViolation's order (cpp/include/mcbf/cbf/backup.hpp): 0 is "none".
VIOLATIONS = ("none", "obstacle", "state_limit", "not_stopped", "non_finite", "reversal")


def test_the_log_names_what_the_check_found_on_every_rejected_answer():
    log = _core.simulate(load("turn90"), names.model_kind("msttr"), names.safety_scheme("multi-cbf"))
    outcome_names = _core.backup_outcome_names()
    outcome = [outcome_names[i] for i in np.asarray(log["backup"])]
    checks = np.asarray(log["backup_checks"])
    violation = np.asarray(log["backup_violation"])
    assert len(violation) == len(outcome) == len(checks)
    assert set(violation.tolist()) <= set(range(len(VIOLATIONS)))
    assert checks.max() <= 2
    first_answer = [k for k, o in enumerate(outcome) if o == "answer" and checks[k] == 1]
    rejected = [k for k, o in enumerate(outcome) if o in ("committed", "blend", "manoeuvre", "unverified")]
    assert first_answer and rejected, "turn90 no longer exercises both sides of the check"
    assert np.all(violation[first_answer] == 0)
    assert np.all(violation[rejected] != 0)
