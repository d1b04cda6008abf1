"""Shared pytest fixtures: the two models and random states/inputs within their limits; each test's
markers by its folder; and the summary of what the QP oracles did (oracle_judge.py).

The tests live in folders by kind (tests/README.md); the helper modules they share (oracle_judge.py,
oracle_model.py, lcm_netns.py, paper_vehicle.py) live here, beside this file, and are imported by their plain names from
every folder. This directory is put on sys.path below, so that works whatever pytest's import mode.

Keep this small and generic; concept-specific helpers belong in the test file that needs them.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from mcbf import _core  # noqa: E402

# Where a state has no limit (positions, heading) random states are drawn from these ranges.
POSITION_RANGE = 100.0  # m
HEADING_RANGE = np.pi  # rad


def random_states(model, rng, n):
    """n states uniformly within the model's limits, shape (n, nx); unbounded positions in
    +-POSITION_RANGE, the heading in +-pi."""
    bound = np.array(model.state_max(), dtype=float)
    bound[~np.isfinite(bound)] = POSITION_RANGE
    bound[type(model).THETA] = HEADING_RANGE
    return rng.uniform(-bound, bound, size=(n, model.nx))


def random_inputs(model, rng, n):
    """n physical inputs uniformly within the model's input limits, shape (n, nu)."""
    bound = np.array(model.input_max(), dtype=float)
    return rng.uniform(-bound, bound, size=(n, model.nu))


@pytest.fixture
def rng():
    """A seeded generator, so that a failure reproduces."""
    return np.random.default_rng(20240611)


@pytest.fixture
def msttr():
    return _core.Msttr()


@pytest.fixture
def ssttr():
    return _core.Ssttr()


@pytest.fixture(params=["msttr", "ssttr"])
def model(request):
    """Each model with its default (paper) parameters."""
    return _core.Msttr() if request.param == "msttr" else _core.Ssttr()


@pytest.fixture
def make_states(rng):
    """make_states(model, n): n random states within the model's limits, shape (n, nx)."""
    return lambda model, n: random_states(model, rng, n)


@pytest.fixture
def make_inputs(rng):
    """make_inputs(model, n): n random physical inputs within the limits, shape (n, nu)."""
    return lambda model, n: random_inputs(model, rng, n)


#: The folders of tests/python, by kind (tests/README.md); each is also the marker of its tests.
FOLDERS = ("unit", "oracle", "property", "closed_loop", "messaging", "cli", "tools")


def pytest_collection_modifyitems(config, items):
    """Marks each test with its folder (`-m oracle`), and every hypothesis test with `property`
    wherever it lives. A test file directly in tests/python or in another folder is refused: each
    file belongs to exactly one kind."""
    for item in items:
        try:
            folder = item.path.resolve().relative_to(HERE).parts[0]
        except ValueError:
            continue  # a test outside tests/python, named on the command line
        if folder not in FOLDERS:
            raise pytest.UsageError(
                f"{item.nodeid}: not in one of the folders of tests/python ({', '.join(FOLDERS)}): "
                "move the file into the one of its kind (tests/README.md)"
            )
        item.add_marker(getattr(pytest.mark, folder))
        if getattr(getattr(item, "obj", None), "is_hypothesis_test", False):
            item.add_marker(pytest.mark.property)


def pytest_terminal_summary(terminalreporter):
    """What the QP oracles did that did not fail a test (oracle_judge.py): a status that contradicts
    the oracle's own answer, or an oracle that was off where another agreed with mcbf."""
    from oracle_judge import NOTES

    if not NOTES:
        return
    terminalreporter.section("QP oracles: recorded, not failed")
    for (test, oracle, what), count in sorted(NOTES.items()):
        terminalreporter.write_line(f"{test}: {oracle}: {what} ({count}x)")
