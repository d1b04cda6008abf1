"""Scenario files: load a shipped scenario by name or any file by path, optionally with overrides.

The format is documented in docs/scenario-format.md. There is one parser, in C++ (mcbf._core.parse_scenario,
also used by the C++ apps); this module finds files, edits documents and writes them out. Overrides are
applied to the TOML document before parsing, so an override is validated exactly like a value in a file:

    >>> from mcbf import scenario
    >>> s = scenario.load("turn90", {"model": "ssttr", "safety.scheme": "ecbf", "obstacles[0].x": 12.0})

TOML is read and written by toml++ through the bindings (toml_loads / toml_dumps), not by tomllib and
tomli_w: that keeps one reader (syntax errors read the same everywhere) and needs no package beyond
the standard library on any Python the project supports.
"""

from __future__ import annotations

import copy
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mcbf import _core
from mcbf._core import Scenario, ScenarioError

__all__ = [
    "Scenario",
    "ScenarioError",
    "load",
    "shipped",
    "path_of",
    "read_document",
    "apply_overrides",
    "to_document",
    "to_toml",
    "dump_document",
    "model_name",
    "scheme_name",
    "SCENARIO_DIR",
]

#: The shipped scenarios: mcbf/scenarios/*.toml in an installed package, a link to the source tree's
#: scenarios/ in a development build.
SCENARIO_DIR = Path(__file__).absolute().parent / "scenarios"  # not resolve(): dev builds link the module

_PART = re.compile(r"^([A-Za-z0-9_-]+)((?:\[\d+\])*)$")


def shipped() -> list[str]:
    """Names of the shipped scenarios (e.g. ["cluttered", "turn90"]): the package's own, and any in the
    folders the C++ library searches too (mcbf::scenario_dirs: $MCBF_SCENARIO_PATH, ...)."""
    return list(_core.shipped_scenarios([str(SCENARIO_DIR)]))


def path_of(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a shipped name or an existing path (mcbf::find_scenario, so that a name means the
    same file to `mcbf` as to the C++ apps). An unknown name raises ScenarioError listing the shipped
    ones; a path that does not exist is returned as is (reading it reports the problem)."""
    return Path(_core.find_scenario(os.fspath(name_or_path), [str(SCENARIO_DIR)]))


def rationale(name_or_path: str | os.PathLike[str]) -> str:
    """The scenario file's own account of why it is built as it is: its leading block of comment
    lines, without the "# " (the empty string when the file does not start with one)."""
    lines = []
    for line in _read_text(path_of(name_or_path)).splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[2:] if line.startswith("# ") else line[1:])
    return "\n".join(lines).strip()


def read_document(name_or_path: str | os.PathLike[str]) -> dict[str, Any]:
    """The TOML document of a scenario as a dict (not validated: see load)."""
    path = path_of(name_or_path)
    doc: dict[str, Any] = _core.toml_loads(_read_text(path), str(path))
    return doc


def load(name_or_path: str | os.PathLike[str], overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Loads and validates a scenario: a shipped name ("turn90") or a path to a TOML file.

    overrides: dotted keys of the format with optional indices, e.g. {"safety.scheme": "ecbf",
    "model": "ssttr", "obstacles[0].x": 12.0, "safety.gains.msttr.tractor": [1, 2, 3]}. A key that
    crosses an array of tables without an index applies to every element ("obstacles.radius": 1.2);
    an index equal to the array's length appends an element. Raises ScenarioError naming the file,
    the key and the problem.
    """
    path = path_of(name_or_path)
    if not overrides:
        return _core.load_scenario(str(path))
    source = f"{path} (with overrides)"
    text = _read_text(path)
    doc = _core.toml_loads(text, str(path))
    try:  # every key written out, so that an override can index into a default ("...tractor[2]")
        defaults = to_document(_core.parse_scenario(text, str(path)))
    except ScenarioError:  # a file that only its overrides make valid
        defaults = None
    doc = apply_overrides(doc, overrides, source, defaults)
    return _core.parse_scenario(_core.toml_dumps(doc), source)


def apply_overrides(
    doc: Mapping[str, Any],
    overrides: Mapping[str, Any],
    source: str = "<overrides>",
    defaults: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A copy of the document with the overrides applied (see load for the key syntax). `defaults`, the
    same scenario with every key written out (to_document), supplies an array that an indexed override
    reaches into but the document leaves at its default."""
    out = copy.deepcopy(dict(doc))
    for key, value in overrides.items():
        if not isinstance(key, str):
            raise ScenarioError(f"{source}: override key {key!r}: expected a dotted key such as 'obstacles[0].x'")
        parts = []
        for part in key.split("."):
            m = _PART.match(part)
            if not m:
                raise ScenarioError(
                    f"{source}: override {key}: cannot read {part!r}: expected NAME or NAME[INDEX] between dots"
                )
            parts.append((m.group(1), [int(i) for i in re.findall(r"\d+", m.group(2))]))
        _set(out, parts, _plain(value, key, source), key, "", source, defaults)
    return out


def to_document(scenario: Scenario) -> dict[str, Any]:
    """The scenario as a TOML document (dict) with every key written out."""
    doc: dict[str, Any] = _core.toml_loads(_core.scenario_to_toml(scenario), scenario.source)
    return doc


def to_toml(doc: Mapping[str, Any] | Scenario) -> str:
    """TOML text of a document (dict) or of a Scenario (every key written); numbers in their shortest
    exact form, so reading the text back gives the same values."""
    if isinstance(doc, Scenario):
        return _core.scenario_to_toml(doc)
    return _core.toml_dumps(_plain(dict(doc), "", "<document>"))


def dump_document(path: str | os.PathLike[str], doc: Mapping[str, Any] | Scenario) -> Path:
    """Writes a document or a Scenario to a TOML file that load() reads back to the same scenario."""
    path = Path(path)
    path.write_text(to_toml(doc), encoding="utf-8")
    return path


def model_name(scenario: Scenario) -> str:
    """ "msttr" or "ssttr"."""
    return str(scenario.model)


def scheme_name(scenario: Scenario) -> str:
    """ "multi-cbf", "ecbf" or "none"."""
    return str(scenario.safety.scheme)


# ---- internals ----


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read the scenario file: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{path}: cannot read the scenario file: not UTF-8 text ({e.reason})") from None


def _plain(value: Any, key: str, source: str) -> Any:
    """Python values TOML can hold; numpy scalars and arrays become floats, ints and lists."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, Mapping):
        return {k: _plain(v, f"{key}.{k}" if key else str(k), source) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{key}[{i}]", source) for i, v in enumerate(value)]
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return _plain(value.tolist(), key, source)
    raise ScenarioError(
        f"{source}: {key} = {value!r}: expected a number, string, bool, list or table, not {type(value).__name__}"
    )


def _set(node: Any, parts: list[Any], value: Any, key: str, where: str, source: str, default: Any) -> None:
    """Sets parts (a list of (name, indices)) below node; `where` is the path walked so far; `default`
    is the node at the same place in the fully written-out document, or None."""
    if isinstance(node, list):  # an array of tables crossed without an index: every element
        for i, element in enumerate(node):
            d = default[i] if isinstance(default, list) and i < len(default) else None
            _set(element, parts, value, key, f"{where}[{i}]", source, d)
        return
    if not isinstance(node, dict):
        raise ScenarioError(
            f"{source}: override {key}: {where} is {_describe(node)}, not a table, so it has no key {parts[0][0]!r}"
        )
    (name, indices), rest = parts[0], parts[1:]
    here = f"{where}.{name}" if where else name
    last = not rest and not indices
    if last:
        node[name] = value
        return
    default = default.get(name) if isinstance(default, dict) else None
    if name not in node:
        if indices and default is None:
            raise ScenarioError(
                f"{source}: override {key}: {here} does not exist, so {here}[{indices[0]}] cannot be set"
            )
        node[name] = copy.deepcopy(default) if default is not None else {}
    container = node[name]
    for n, index in enumerate(indices):
        if not isinstance(container, list):
            raise ScenarioError(f"{source}: override {key}: {here} is {_describe(container)}, not an array")
        if index > len(container):
            raise ScenarioError(
                f"{source}: override {key}: index {index} is out of range: {here} has {len(container)} "
                f"element(s) (an index equal to the length appends one)"
            )
        final = n == len(indices) - 1 and not rest
        if final:
            if index == len(container):
                container.append(value)
            else:
                container[index] = value
            return
        if index == len(container):
            container.append({})
        here = f"{here}[{index}]"
        container = container[index]
        default = default[index] if isinstance(default, list) and index < len(default) else None
    _set(container, rest, value, key, here, source, default)


def _describe(value: Any) -> str:
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return f"{value!r} (a {type(value).__name__})"
