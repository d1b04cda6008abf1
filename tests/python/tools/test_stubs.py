"""The type stubs of mcbf._core (python/mcbf/_core.pyi) are what pybind11-stubgen writes from the
module as built now: a binding changed without `tools/write-stubs` fails here, and so does a
signature that names a raw C++ type (stubgen's --exit-code)."""

import ast
import subprocess
from pathlib import Path

import mcbf

ROOT = Path(__file__).resolve().parents[3]
COMMITTED = ROOT / "python" / "mcbf" / "_core.pyi"


def test_the_committed_stubs_are_those_of_the_module_as_built(tmp_path):
    r = subprocess.run(
        [str(ROOT / "tools" / "write-stubs"), str(tmp_path)], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stdout + r.stderr
    written = (tmp_path / "mcbf" / "_core.pyi").read_text()
    assert written == COMMITTED.read_text(), "python/mcbf/_core.pyi is stale: run tools/write-stubs"


def test_the_stubs_are_python_and_cover_the_api():
    tree = ast.parse(COMMITTED.read_text())
    classes = {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert {"ControllerMsttr", "SafetyFilterMsttr", "Scenario", "Msttr", "Ssttr", "Obstacle"} <= classes
    assert {"simulate", "load_scenario", "rk4_step", "solve_qp"} <= functions
    # Installed with the package, beside the module it describes.
    assert (Path(mcbf.__file__).parent / "_core.pyi").is_file()
