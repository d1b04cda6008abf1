"""What a barrier's name says: its kind, its body or state, and the unit of its value h.

The library names every barrier (mcbf::SafetyFilter::barrier_name, the Run's barrier_names, the
diagnostics' barrier_names):
  "tractor[0]:obstacle[3]"   obstacle barrier of the tractor's first barrier point and obstacle 3:
                             h = |p − o|² − (ρ + r)², in m²
  "psi_max:upper"            state limit, upper side: h = psi_max − ψ, in the state's unit
  "v_max:lower"              ... lower side: h = v + v_max
Figures, reports and Foxglove topics group barriers by these kinds, so that no panel mixes units.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: The unit of each state that can carry a limit barrier (h = limit ∓ x has the state's unit).
STATE_UNITS = {"v": "m/s", "a": "m/s²", "psi": "rad", "delta1": "rad", "delta2": "rad", "theta": "rad"}
#: The unit of an obstacle barrier's value.
OBSTACLE_UNIT = "m²"

_OBSTACLE = re.compile(r"^(?P<body>[a-z]+)\[(?P<point>\d+)\]:obstacle\[(?P<obstacle>\d+)\]$")
_LIMIT = re.compile(r"^(?P<state>[A-Za-z0-9]+)_max:(?P<side>upper|lower)$")


@dataclass(frozen=True)
class BarrierKind:
    name: str  # the barrier's name as the library writes it
    kind: str  # "obstacle" or "limit"
    unit: str  # of h
    body: str = ""  # obstacle barriers: "tractor" or "trailer"
    point: int = -1  # obstacle barriers: index of the point on its body
    obstacle: int = -1  # obstacle barriers: index of the obstacle
    state: str = ""  # limits: the state's name ("psi", "v", ...)
    side: str = ""  # limits: "upper" or "lower"

    @property
    def group(self) -> str:
        """The panel or topic group: "obstacle:<body>" or "limit:<unit>"."""
        return f"obstacle:{self.body}" if self.kind == "obstacle" else f"limit:{self.unit}"


def parse(name: str) -> BarrierKind:
    """The kind of a barrier from its name; ValueError naming it when it is neither form."""
    m = _OBSTACLE.match(name)
    if m:
        return BarrierKind(
            name, "obstacle", OBSTACLE_UNIT, body=m["body"], point=int(m["point"]), obstacle=int(m["obstacle"])
        )
    m = _LIMIT.match(name)
    if m:
        state = m["state"]
        if state not in STATE_UNITS:
            raise ValueError(f"barrier {name!r}: state {state!r} has no known unit (known: {', '.join(STATE_UNITS)})")
        return BarrierKind(name, "limit", STATE_UNITS[state], state=state, side=m["side"])
    raise ValueError(f"barrier {name!r}: expected '<body>[i]:obstacle[j]' or '<state>_max:upper|lower'")


def groups(names: list[str]) -> dict[str, list[int]]:
    """Indices of `names` per group, obstacle groups (per body) first, then limits per unit, each in
    the order of `names`."""
    out: dict[str, list[int]] = {}
    kinds = [parse(n) for n in names]
    for want in ("obstacle", "limit"):
        for i, k in enumerate(kinds):
            if k.kind == want:
                out.setdefault(k.group, []).append(i)
    return out


def group_title(group: str) -> str:
    """A panel title for a group: "tractor: obstacle barriers [m²]", "state limits [rad]"."""
    kind, _, rest = group.partition(":")
    if kind == "obstacle":
        return f"{rest}: obstacle barriers h = |p − o|² − (ρ + r)² [{OBSTACLE_UNIT}]"
    return f"state limits h = limit ∓ x [{rest}]"
