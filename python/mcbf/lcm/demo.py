"""`mcbf lcm-demo`: mcbf-plant + mcbf-controller + Debian's lcm-logger for one scenario in lock-step, then
the log's report — the three processes an engineer runs by hand on a vehicle (docs/lcm.md), started
and stopped for them.

The apps are found in --bin-dir, else $MCBF_BUILD_DIR/cpp/apps (a C++ build tree), else beside the
Python interpreter (`pip install .` puts them next to `mcbf`), else on PATH. The logger is
/usr/bin/lcm-logger (liblcm-bin) by path: the PyPI lcm wheel's lcm-logger may come first on PATH and
ignores SIGINT when backgrounded.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from mcbf.executables import find_packaged
from mcbf.lcm.connect import multicast_problem

DEBIAN_LCM_LOGGER = "/usr/bin/lcm-logger"
APPS = ("mcbf-plant", "mcbf-controller")
#: Lock-step pace [s of wall time per control period]. lcm-logger queues at most 30 messages per
#: subscription (LCM's default); unpaced, a lock-step run sends ~40,000 messages/s and a logger that
#: is not scheduled for a few ms drops some (measured on a loaded 2-core machine). Paced at 5 ms,
#: turn90's 151 periods take under a second and the log is complete.
PACE_S = 0.005


def find_app(name: str, bin_dir: str | os.PathLike[str] | None = None) -> Path:
    """The path of mcbf-plant or mcbf-controller; FileNotFoundError saying where it looked.

    In order: `bin_dir`; $MCBF_BUILD_DIR/cpp/apps (a C++ build tree); the folder of this interpreter
    (`pip install .` puts the apps beside the environment's python, which may not be on PATH, e.g.
    `.venv/bin/mcbf` run by its path); PATH."""
    places = [Path(bin_dir) / name] if bin_dir else []
    if os.environ.get("MCBF_BUILD_DIR"):
        places.append(Path(os.environ["MCBF_BUILD_DIR"]) / "cpp" / "apps" / name)
    return find_packaged(
        name, places, "install the package (tools/build --package, or `pip install .` with liblcm-dev installed)"
    )


def find_logger() -> Path:
    p = Path(DEBIAN_LCM_LOGGER)
    if not p.is_file():
        raise FileNotFoundError(f"{p} not found: install Debian's liblcm-bin (tools/install-deps)")
    return p


@dataclass
class DemoResult:
    log: Path
    plant_status: int
    controller_status: int
    logger_status: int
    wall_s: float


def _stop(proc: subprocess.Popen[bytes], sig: int, timeout: float = 5.0) -> int:
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def run_lockstep(
    scenario_path: str | os.PathLike[str],
    out: str | os.PathLike[str],
    lcm_url: str | None = None,
    model: str | None = None,
    scheme: str | None = None,
    bin_dir=None,
    timeout_s: float = 600.0,
    controller_args: tuple[str, ...] = (),
    pace_s: float = PACE_S,
) -> DemoResult:
    """Runs the three processes for one scenario in lock-step; the log is DIR/lcm.log. Stops the controller
    (SIGTERM) and the logger (SIGINT) when the plant ends. Raises RuntimeError when a process fails.
    pace_s: minimum wall time per control period (mcbf-plant --pace), so that the logger keeps up."""
    problem = multicast_problem(lcm_url)
    if problem:
        raise RuntimeError(problem)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    log = out / "lcm.log"
    plant_bin, controller_bin, logger_bin = (
        find_app("mcbf-plant", bin_dir),
        find_app("mcbf-controller", bin_dir),
        find_logger(),
    )
    url_args = [f"--lcm-url={lcm_url}"] if lcm_url else []
    common = ["--scenario", str(scenario_path)] + (["--model", model] if model else [])
    names = ("lcm-logger", "mcbf-controller", "mcbf-plant")
    errs = {name: open(out / f"{name}.stderr", "w") for name in names}  # noqa: SIM115  closed in the finally below
    started = time.perf_counter()
    procs = []
    try:
        logger = subprocess.Popen(
            [str(logger_bin), "-f", "-q", *url_args, str(log)], stdout=subprocess.DEVNULL, stderr=errs["lcm-logger"]
        )
        procs.append(logger)
        deadline = time.monotonic() + 5.0
        while not log.exists() and time.monotonic() < deadline and logger.poll() is None:
            time.sleep(0.02)
        if logger.poll() is not None:
            errs["lcm-logger"].flush()
            raise RuntimeError(
                f"lcm-logger exited with status {logger.returncode}: "
                f"{_tail(out / 'lcm-logger.stderr')} (all of it: {out}/lcm-logger.stderr)"
            )
        time.sleep(0.2)  # its subscription is made right after the file is opened
        # Lock-step: the look-ahead after each command, on the daemon's thread, so that the run is the
        # in-process one (a planner thread would answer at the machine's pace, not the plant's).
        controller = subprocess.Popen(
            [
                str(controller_bin),
                *common,
                *url_args,
                "--planner",
                "after-command",
                *(["--scheme", scheme] if scheme else []),
                *controller_args,
            ],
            stdout=subprocess.DEVNULL,
            stderr=errs["mcbf-controller"],
        )
        procs.append(controller)
        plant = subprocess.Popen(
            [str(plant_bin), *common, *url_args, "--mode", "lockstep", "--pace", str(pace_s)],
            stdout=subprocess.DEVNULL,
            stderr=errs["mcbf-plant"],
        )
        procs.append(plant)
        try:
            plant_status = plant.wait(timeout_s)
        except subprocess.TimeoutExpired:
            plant.kill()
            plant.wait()
            raise RuntimeError(f"mcbf-plant did not finish within {timeout_s} s") from None
        time.sleep(0.1)  # the last messages reach the logger
        controller_status = _stop(controller, signal.SIGTERM)
        logger_status = _stop(logger, signal.SIGINT)
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        for f in errs.values():
            f.close()
    if plant_status != 0:
        raise RuntimeError(f"mcbf-plant exited with status {plant_status}: {_tail(out / 'mcbf-plant.stderr')}")
    if controller_status != 0:
        raise RuntimeError(
            f"mcbf-controller exited with status {controller_status}: {_tail(out / 'mcbf-controller.stderr')}"
        )
    return DemoResult(log, plant_status, controller_status, logger_status, time.perf_counter() - started)


def _tail(path: Path, n: int = 5) -> str:
    try:
        return " | ".join(path.read_text().strip().splitlines()[-n:])
    except OSError:
        return "(no stderr)"
