"""clang-tidy over mcbf's translation units, in parallel, with a cache of clean results.

    tools/clang_tidy.py BUILD_DIR [--jobs N] [--cache DIR] [--no-cache] [FILE ...]

BUILD_DIR has the compile_commands.json of a configured tree (tools/check makes build/tidy). The
translation units checked are the library's, the apps', the bindings', the benchmark loops' and the
examples' (the tests are left out: GoogleTest's macros trip half of bugprone); the headers under
cpp/include are checked through them (HeaderFilterRegex in .clang-tidy). FILE restricts the run.

A unit found clean is remembered under a key of everything its result depends on: clang-tidy's
version, .clang-tidy, the compile command and the unit's preprocessed text (so an edit in any header
it includes re-checks it). A clone that changed nothing checks nothing again; a finding is never
cached. The cache is shared by every checkout on the machine, like the compiler cache.

With a budget (--budget SECONDS or $MCBF_TIDY_BUDGET: CI on a machine whose cache is cold, where a
full run of ~40 s per pybind11 unit does not fit), the units not cached are checked newest change
first (an uncommitted edit, else the latest commit of any of its files) and the ones not started in
time are named as not checked: never silently passed.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import json
import math
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
# One entry of compile_commands.json (directory, file, command or arguments).
Entry = dict[str, Any]
CHECKED_FOLDERS = ("cpp/src/", "cpp/apps/", "cpp/bindings/", "tools/bench/", "examples/")


def units(build: Path, only: list[str]) -> list[Entry]:
    """The compile commands of the checked translation units, one per file (only those of `only`)."""
    database = build / "compile_commands.json"
    if not database.exists():
        sys.exit(f"clang_tidy.py: {database}: no compile_commands.json (configure the tree first)")
    every: dict[str, Entry] = {}
    for entry in json.loads(database.read_text()):
        path = str(Path(entry["directory"], entry["file"]).resolve())
        if os.path.relpath(path, ROOT).startswith(CHECKED_FOLDERS):
            every.setdefault(path, entry)
    # The examples are built against the installed package (tests/install), not in this tree: check
    # them with an app's command (the library's include paths and the generated LCM headers).
    template = next((e for p, e in every.items() if p.endswith("cpp/apps/mcbf_controller.cpp")), None)
    if template is not None:
        flags = [a for a in compile_flags(arguments(template)) if not a.endswith("mcbf_controller.cpp")]
        for example in sorted((ROOT / "examples").glob("*.cpp")):
            path = str(example.resolve())
            every.setdefault(
                path,
                {"directory": template["directory"], "file": path, "arguments": [*flags, path], "synthesized": True},
            )
    wanted = {str(Path(f).resolve()) for f in only}
    return [every[p] for p in sorted(every) if not wanted or p in wanted]


def arguments(entry: Entry) -> list[str]:
    return list(entry["arguments"]) if "arguments" in entry else shlex.split(entry["command"])


def compile_flags(args: list[str]) -> list[str]:
    """A compile command without its output, its dependency file and the compiler cache."""
    cleaned: list[str] = []
    skip = False
    for a in args:
        if skip:
            skip = False
            continue
        if a in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-c", "-MD", "-MMD"):
            continue
        cleaned.append(a)
    return cleaned[1:] if cleaned and cleaned[0].endswith("ccache") else cleaned


def preprocessed(entry: Entry) -> bytes:
    """The unit as the compiler sees it: what its result depends on besides the command."""
    cleaned = compile_flags(arguments(entry))
    run = subprocess.run([*cleaned, "-E", "-P", "-o", "-"], cwd=entry["directory"], capture_output=True, check=False)
    return run.stdout + run.stderr


def cache_key(entry: Entry, version: str, config: str) -> str:
    """The unit's result depends on these, and not on where the checkout is: the checkout's path is
    taken out of the command and the text (a fresh clone of the same commit hits the cache)."""
    here = str(ROOT).encode()
    digest = hashlib.sha256()
    for part in (version, config, " ".join(arguments(entry))):
        digest.update(part.encode().replace(here, b"<root>"))
        digest.update(b"\0")
    digest.update(preprocessed(entry).replace(here, b"<root>"))
    return digest.hexdigest()


def tidy(build: Path, entry: Entry) -> tuple[int, str]:
    command = ["clang-tidy", "--quiet", entry["file"]]
    # A unit of the database by -p; a synthesized one (an example) with its flags after "--".
    command += ["--", *compile_flags(arguments(entry))[1:-1]] if entry.get("synthesized") else ["-p", str(build)]
    run = subprocess.run(command, cwd=entry["directory"], capture_output=True, text=True, check=False)
    # clang-tidy prints "N warnings generated." on stderr even when every one was in a system header.
    noise = ("warnings generated", "warning generated", "Suppressed", "Use -header-filter", "Use -system-headers")
    stderr = "\n".join(line for line in run.stderr.splitlines() if not any(n in line for n in noise))
    return run.returncode, (run.stdout + stderr).strip()


def dependencies(entry: Entry) -> list[str]:
    """The unit's own files (itself and the project headers it includes, system headers left out)."""
    run = subprocess.run(
        [*compile_flags(arguments(entry)), "-MM", "-MF", "-"], cwd=entry["directory"], capture_output=True, text=True
    )
    files = run.stdout.replace("\\\n", " ").split(":", 1)[-1].split()
    return [str(Path(entry["directory"], f).resolve()) for f in files]


def last_changed(entry: Entry, dirty: set[str]) -> float:
    """When the unit's text last changed: now for an uncommitted edit, else its newest commit."""
    files = dependencies(entry)
    if any(f in dirty for f in files):
        return time.time()
    inside = [os.path.relpath(f, ROOT) for f in files if f.startswith(str(ROOT) + os.sep)]
    stamp = subprocess.run(
        ["git", "log", "-1", "--format=%ct", "--", *inside], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    return float(stamp or 0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build", type=Path)
    parser.add_argument("files", nargs="*")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    default_cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "mcbf" / "clang-tidy"
    parser.add_argument("--cache", type=Path, default=default_cache)
    parser.add_argument("--no-cache", action="store_true", help="check every unit again")
    parser.add_argument(
        "--budget",
        type=float,
        default=float(os.environ.get("MCBF_TIDY_BUDGET", "inf")),
        help="seconds (default $MCBF_TIDY_BUDGET, else none): units not cached are checked newest change "
        "first, and those not started within the budget are listed as not checked",
    )
    options = parser.parse_args()

    version = subprocess.run(["clang-tidy", "--version"], capture_output=True, text=True, check=True).stdout

    def config_of(entry: Entry) -> str:
        """The .clang-tidy files that apply to a unit: the root's and those of its folders."""
        folder = Path(entry["directory"], entry["file"]).resolve().parent
        chain = [p / ".clang-tidy" for p in [folder, *folder.parents] if p == ROOT or ROOT in p.parents]
        return "".join(f"{c.relative_to(ROOT)}\n{c.read_text()}" for c in reversed(chain) if c.exists())

    todo = units(options.build.resolve(), options.files)
    if not todo:
        print("clang_tidy.py: no translation unit to check")
        return 1
    options.cache.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    status = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True).stdout
    dirty = {str((ROOT / line[3:].split(" -> ")[-1]).resolve()) for line in status.splitlines()}

    def name_of(entry: Entry) -> str:
        return os.path.relpath(Path(entry["directory"], entry["file"]).resolve(), ROOT)

    # The cache first; then what is left, the most recently changed first (what a budget keeps).
    keys = {name_of(e): cache_key(e, version, config_of(e)) for e in todo}
    hits = [e for e in todo if not options.no_cache and (options.cache / keys[name_of(e)]).exists()]
    left = [e for e in todo if e not in hits]
    if math.isfinite(options.budget):
        dirty_or_recent = {name_of(e): last_changed(e, dirty) for e in left}
        left.sort(key=lambda e: -dirty_or_recent[name_of(e)])

    def check(entry: Entry) -> tuple[str, str, str]:
        name = name_of(entry)
        if time.monotonic() - started > options.budget:
            return name, "skipped", ""
        code, text = tidy(options.build.resolve(), entry)
        if code == 0 and "warning:" not in text and "error:" not in text:
            (options.cache / keys[name]).write_text(name + "\n")
            return name, "clean", ""
        return name, "findings", text

    results: dict[str, list[str]] = {"clean": [], "findings": [], "skipped": []}
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, options.jobs)) as pool:
        for name, verdict, text in pool.map(check, left):
            results[verdict].append(name)
            if text:
                print(f"clang-tidy: {name}:\n{text}\n")
    elapsed = time.monotonic() - started
    print(
        f"clang-tidy: {len(todo)} units: {len(hits)} clean from the cache, {len(results['clean'])} checked clean, "
        f"{len(results['findings'])} with findings, {len(results['skipped'])} not checked ({elapsed:.0f} s)"
    )
    if results["skipped"]:
        print(
            f"clang-tidy: the budget of {options.budget:.0f} s ran out before: {', '.join(results['skipped'])} "
            "(the most recently changed units were checked first; tools/check tidy checks them all)"
        )
    return 1 if results["findings"] else 0


if __name__ == "__main__":
    sys.exit(main())
