"""What the tools' smoke tests share: the timed executables that are built and installed with the
package (mcbf-bench-step, mcbf-soak). Being part of the package, a missing one is a failure, not a
reason to skip."""

import pytest

from mcbf import bench
from mcbf.bench import soak


def packaged_executable(find) -> str:
    """The path find() returns (bench.find_executable, soak.find_executable: the one named by its
    environment variable, else in $MCBF_BUILD_DIR, beside the interpreter, ...), or the test fails
    saying where it looked."""
    try:
        return str(find())
    except FileNotFoundError as e:
        pytest.fail(f"{e}")


@pytest.fixture(scope="session")
def bench_step_exe() -> str:
    """mcbf-bench-step (or $MCBF_BENCH_STEP)."""
    return packaged_executable(bench.find_executable)


@pytest.fixture(scope="session")
def soak_exe() -> str:
    """mcbf-soak (or $MCBF_SOAK)."""
    return packaged_executable(soak.find_executable)
