"""Where the package's executables are: the LCM apps (mcbf-controller, mcbf-plant) and the timed loops
(mcbf-bench-step, mcbf-soak). `pip install .` puts them beside the environment's python, which need
not be on PATH (`.venv/bin/mcbf` run by its path); a C++ build tree can stand in for them."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path


def find_packaged(name: str, first: list[Path], how_to_get_it: str) -> Path:
    """The executable `name`: the first of `first` (the caller's own places, in order) that exists and
    is executable, else beside this interpreter, else on PATH. FileNotFoundError names every place
    looked in and `how_to_get_it`."""
    places = [*first, Path(sys.executable).parent / name]  # not resolve(): a venv's python links out of it
    for path in places:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    found = shutil.which(name)
    if found:
        return Path(found)
    looked = ", ".join(str(p) for p in places) + ", PATH"
    raise FileNotFoundError(f"{name} not found (looked in {looked}): {how_to_get_it}")
