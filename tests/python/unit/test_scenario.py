"""Scenario files: the shipped ones load, defaults are the paper's, every documented error is reported
with the file, the key and the problem, overrides are validated, and writing out reads back exactly."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mcbf
from mcbf import _core
from mcbf import scenario as sc

tomllib = pytest.importorskip("tomllib")  # an independent TOML reader, to check the writer

BASE = 'name = "case"\n'
REF = "[reference]\nsegments = [{ line = 30.0 }]\n"
OBSTACLES = "".join(f"[[obstacles]]\nx = {10.0 * i}\ny = 5.0\nradius = 1.0\n" for i in range(3))


def write(tmp_path, text: str):
    path = tmp_path / "case.toml"
    path.write_text(text, encoding="utf-8")
    return path


def error_of(path) -> str:
    with pytest.raises(mcbf.ScenarioError) as e:
        sc.load(path)
    return str(e.value)


def fields_differ(a, b, where="scenario", depth=0) -> list[str]:
    """Every readable field of two bound objects compared recursively, floats exactly; the paths of
    the fields that differ. Independent of the TOML writer under test."""
    if depth > 8:
        return []
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):  # an obstacle's vertices
        same = np.shape(a) == np.shape(b) and np.array_equal(a, b)
        return [] if same else [f"{where}: {a!r} != {b!r}"]
    if isinstance(a, (bool, int, float, str, type(None))) or isinstance(b, (bool, int, float, str, type(None))):
        same = a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))
        return [] if same and type(a) is type(b) else [f"{where}: {a!r} != {b!r}"]
    if isinstance(a, (list, tuple)):
        if len(a) != len(b):
            return [f"{where}: lengths {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in fields_differ(x, y, f"{where}[{i}]", depth + 1)]
    if hasattr(a, "__members__"):  # a pybind11 enum
        return [] if a == b else [f"{where}: {a} != {b}"]
    out = []
    for name in dir(a):
        if name.startswith("_") or name == "source":
            continue
        x = getattr(a, name)
        if callable(x):
            continue
        out += fields_differ(x, getattr(b, name), f"{where}.{name}", depth + 1)
    return out


# ---- shipped scenarios ----


def test_shipped_lists_both_experiments():
    assert {"turn90", "cluttered"} <= set(sc.shipped())


@pytest.mark.parametrize("name", sc.shipped())
def test_shipped_scenarios_load(name):
    s = sc.load(name)
    assert s.name == name
    assert s.description
    assert s.source.endswith(f"{name}.toml")
    assert all(o.is_valid() for o in s.obstacles)
    assert all(o.radius > 0 for o in s.obstacles if o.kind == "disc")


def path_points(s, step=0.25):
    """The reference as points, integrated here from the segments (lines and arcs, no clothoids)."""
    x, y, h = s.reference.start
    pts = [(x, y)]
    for seg in s.reference.segments:
        if seg.is_arc:
            length = seg.arc_radius * math.radians(abs(seg.turn_deg))
            curvature = math.copysign(1.0 / seg.arc_radius, seg.turn_deg)
        else:
            length, curvature = seg.line, 0.0
        n = max(1, int(length / step))
        for _ in range(n):
            ds = length / n
            h_mid = h + 0.5 * curvature * ds
            x, y, h = x + ds * math.cos(h_mid), y + ds * math.sin(h_mid), h + curvature * ds
            pts.append((x, y))
    return np.array(pts)


def test_turn90_is_the_described_manoeuvre():
    s = sc.load("turn90")
    segs = s.reference.segments
    assert [(g.line, g.arc_radius, g.turn_deg) for g in segs] == [(30.0, 0.0, 0.0), (0.0, 8.0, 90.0), (40.0, 0.0, 0.0)]
    assert s.reference.speed == 4.0
    assert (s.initial.lateral_offset, s.initial.heading_offset) == (1.0, 0.2)
    assert len(s.obstacles) == 2
    assert s.vehicle.trailer.width == 4.4  # the wide implement the file's comment explains
    pts = path_points(s)
    assert np.allclose(pts[-1], [38.0, 48.0], atol=1e-6)  # 30 m east, R 8 left, 40 m north
    for o in s.obstacles:  # near the path: inside the tractor's clearance (ρ1 = 3.6 m + radius), not on it
        d = np.min(np.hypot(pts[:, 0] - o.x, pts[:, 1] - o.y))
        assert o.radius < d < 3.6 + o.radius
    inner = s.obstacles[0]  # on the inside (left) of the turn: closer to the arc's centre (30, 8) than R
    assert np.hypot(inner.x - 30.0, inner.y - 8.0) < 8.0


def test_cluttered_has_eight_obstacles_then_a_free_straight():
    s = sc.load("cluttered")
    assert len(s.obstacles) == 8
    assert all(0.8 <= o.radius <= 1.2 for o in s.obstacles)
    assert not s.reference.segments[-1].is_arc and s.reference.segments[-1].line >= 25.0
    pts = path_points(s)
    for o in s.obstacles:  # on or near the reference
        assert np.min(np.hypot(pts[:, 0] - o.x, pts[:, 1] - o.y)) < 5.0
    arclength = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    final = pts[arclength >= arclength[-1] - 25.0]  # the last 25 m
    for o in s.obstacles:
        assert np.min(np.hypot(final[:, 0] - o.x, final[:, 1] - o.y)) > 10.0


def test_shipped_files_read_the_same_with_tomllib():
    for name in sc.shipped():
        path = sc.path_of(name)
        assert _core.toml_loads(path.read_text(), str(path)) == tomllib.loads(path.read_text())


# ---- defaults are the paper's (values typed from the paper, Table 1 and Section V) ----


def test_defaults_are_the_papers():
    s = _core.parse_scenario(BASE + REF)
    assert s.model == _core.ModelKind.MSTTR
    v = s.vehicle
    assert (v.l1, v.l2) == (2.5, 5.5)
    lim = v.limits
    assert (lim.v_max, lim.a_max, lim.psi_max, lim.delta1_max, lim.delta2_max) == (20, 1, 0.784, 0.784, 0.784)
    assert (lim.jerk_max, lim.omega1_max, lim.omega2_max) == (2.5, 1.5, 0.5)
    ss = s.ssttr_params.limits  # Table 1, SSTTR column
    assert (ss.v_max, ss.delta1_max, ss.a_max, ss.omega1_max) == (20, 0.784, 1, 1.5)
    assert (s.mpc.horizon, s.mpc.ts) == (5, 0.2)
    q = [1, 1, 0.5, 0, 0.05, 0.1, 0, 0]
    assert s.mpc.msttr.q == q and s.mpc.msttr.p == q and s.mpc.msttr.r == [0.01, 0.05, 0.05]
    q_ss = [1, 1, 0.5, 0.5, 0.5]
    assert s.mpc.ssttr.q == q_ss and s.mpc.ssttr.p == q_ss and s.mpc.ssttr.r == [0.01, 0.05]
    assert s.mpc.weights(_core.ModelKind.SSTTR).r == [0.01, 0.05]
    sf = s.safety
    assert sf.scheme == _core.SafetyScheme.MULTI_CBF and sf.gain_form == _core.GainForm.NESTED
    assert sf.period == 0.0  # = Ts, like the paper
    # The vehicle's own boxes covered by default (not the paper's discs, which leave them out): 4 discs
    # on the 4.5 m x 2 m tractor, 5 on the 5.5 m x 2 m trailer, each (L/2n)² + 1² within (1.15 m)², the
    # fewest that are; rho = radius + the 0.2 m margin.
    assert sf.covering.kind == _core.CoveringKind.footprint
    assert (sf.covering.tolerance, sf.covering.margin) == (0.15, 0.2)
    assert sf.points == []  # none given
    tractor = [p for p in s.barrier_points if p.body == _core.Body.TRACTOR]
    trailer = [p for p in s.barrier_points if p.body == _core.Body.TRAILER]
    assert [p.offset for p in tractor] == pytest.approx([-1 + (i + 0.5) * 4.5 / 4 for i in range(4)])
    assert [p.clearance for p in tractor] == pytest.approx([((4.5 / 8) ** 2 + 1) ** 0.5 + 0.2] * 4)
    assert [p.offset for p in trailer] == pytest.approx([-1 + (i + 0.5) * 5.5 / 5 for i in range(5)])
    assert [p.clearance for p in trailer] == pytest.approx([((5.5 / 10) ** 2 + 1) ** 0.5 + 0.2] * 5)
    # The same as naming it.
    named = _core.parse_scenario(BASE + REF + '[safety]\ncovering = "footprint"\n', "footprint")
    assert [(p.body, p.offset, p.clearance) for p in named.barrier_points] == [
        (p.body, p.offset, p.clearance) for p in s.barrier_points
    ]
    assert sf.msttr_gains.tractor == {2: [1, 2], 3: [1, 2, 2]} and sf.msttr_gains.trailer == {2: [4, 4]}
    assert sf.gains(_core.ModelKind.MSTTR).tractor[3] == [1, 2, 2]
    assert sf.ssttr_gains.tractor == {1: [1], 2: [1, 2]} and sf.ssttr_gains.trailer == {2: [0.5, 0.5]}
    assert sf.ecbf_gains == [1, 2]  # K'1
    assert s.obstacles == [] and s.campaign == []
    assert s.initial.speed is None and s.initial.psi is None


def test_integer_where_a_float_is_expected_is_accepted():
    s = _core.parse_scenario(BASE + "[limits]\nv_max = 15\n[reference]\nsegments = [{ line = 30 }]\n")
    assert s.vehicle.limits.v_max == 15.0 and isinstance(s.vehicle.limits.v_max, float)
    assert s.reference.segments[0].line == 30.0


def test_every_key_of_the_readme_is_read(tmp_path):
    """A file that sets every documented key to a non-default value reads back those values."""
    text = """
name = "all"
description = "every key"
model = "ssttr"
[vehicle]
l1 = 3.0
l2 = 6.0
[vehicle.tractor]
ahead = 3.0
behind = 0.5
width = 2.2
[vehicle.trailer]
ahead = 5.0
behind = 1.5
width = 2.4
[limits]
v_max = 10.0
a_max = 1.5
psi_max = 0.7
delta1_max = 0.6
delta2_max = 0.5
jerk_max = 3.0
omega1_max = 1.2
omega2_max = 0.4
[initial]
lateral_offset = -0.5
heading_offset = 0.1
longitudinal_offset = 2.0
speed = 2.0
psi = 0.05
[reference]
start = [1.0, 2.0, 0.5]
speed = 5.0
initial_speed = 3.0
transition_length = 4.0
stop_at_end = false
segments = [{ line = 10.0 }, { arc_radius = 20.0, turn_deg = -45.0 }]
[mpc]
horizon = 5
ts = 0.1
[mpc.msttr]
q = [1, 2, 3, 4, 5, 6, 7, 8]
p = [8, 7, 6, 5, 4, 3, 2, 1]
r = [0.1, 0.2, 0.3]
[mpc.ssttr]
q = [1, 2, 3, 4, 5]
p = [5, 4, 3, 2, 1]
r = [0.4, 0.5]
[safety]
scheme = "multi-cbf"
period = 0.05
gain_form = "coefficients"
state_limits = false
state_limit_gains = [3.0, 4.0, 5.0]
slack_weight = 1e4
ecbf_gains = [2.0, 3.0]
[[safety.points]]
body = "trailer"
offset = 1.75
clearance = 3.6
[[safety.points]]
body = "tractor"
offset = 1.0
clearance = 3.0
[safety.gains.msttr]
tractor = [1.5, 2.5, 3.5]
trailer = [5.0, 6.0]
[safety.gains.ssttr]
tractor = [7.0, 8.0]
trailer = [9.0, 10.0]
[simulation]
duration = 12.5
substep = 0.005
[[obstacles]]
x = 1.0
y = -2.0
radius = 0.5
vx = 0.3
vy = -0.4
[campaign]
"obstacles.radius" = [0.8, 1.2]
"initial.lateral_offset" = [-1, 1]
"""
    s = sc.load(write(tmp_path, text))
    assert (s.name, s.description, str(s.model)) == ("all", "every key", "ssttr")
    v = s.vehicle
    assert (v.l1, v.l2, v.tractor.ahead, v.tractor.behind, v.tractor.width) == (3, 6, 3, 0.5, 2.2)
    assert (v.trailer.ahead, v.trailer.behind, v.trailer.width) == (5, 1.5, 2.4)
    lim = v.limits
    assert (lim.v_max, lim.a_max, lim.psi_max, lim.delta1_max, lim.delta2_max) == (10, 1.5, 0.7, 0.6, 0.5)
    assert (lim.jerk_max, lim.omega1_max, lim.omega2_max) == (3, 1.2, 0.4)
    i = s.initial
    assert (i.lateral_offset, i.heading_offset, i.longitudinal_offset, i.speed, i.psi) == (-0.5, 0.1, 2, 2, 0.05)
    r = s.reference
    assert (r.start, r.speed, r.initial_speed, r.transition_length, r.stop_at_end) == ([1, 2, 0.5], 5, 3, 4, False)
    assert [(g.line, g.arc_radius, g.turn_deg) for g in r.segments] == [(10, 0, 0), (0, 20, -45)]
    m = s.mpc
    assert (m.horizon, m.ts, m.msttr.q, m.msttr.p, m.msttr.r) == (
        5,
        0.1,
        [1, 2, 3, 4, 5, 6, 7, 8],
        [8, 7, 6, 5, 4, 3, 2, 1],
        [0.1, 0.2, 0.3],
    )
    assert (m.ssttr.q, m.ssttr.p, m.ssttr.r) == ([1, 2, 3, 4, 5], [5, 4, 3, 2, 1], [0.4, 0.5])
    f = s.safety
    assert (str(f.scheme), f.period, str(f.gain_form), f.state_limits) == ("multi-cbf", 0.05, "coefficients", False)
    assert (f.state_limit_gains, f.slack_weight, f.ecbf_gains) == ([3, 4, 5], 1e4, [2, 3])
    assert [(str(p.body), p.offset, p.clearance) for p in f.points] == [
        ("Body.TRAILER", 1.75, 3.6),
        ("Body.TRACTOR", 1.0, 3.0),
    ]
    assert f.covering.kind == _core.CoveringKind.points
    # A list sets the gains of the degree it is as long as; the other degrees keep their defaults.
    assert (f.msttr_gains.tractor, f.msttr_gains.trailer) == ({2: [1, 2], 3: [1.5, 2.5, 3.5]}, {2: [5, 6]})
    assert (f.ssttr_gains.tractor, f.ssttr_gains.trailer) == ({1: [1], 2: [7, 8]}, {2: [9, 10]})
    assert (s.simulation.duration, s.simulation.substep) == (12.5, 0.005)
    o = s.obstacles[0]
    assert (o.x, o.y, o.radius, o.vx, o.vy) == (1, -2, 0.5, 0.3, -0.4)
    assert sorted((c.key, c.low, c.high) for c in s.campaign) == [
        ("initial.lateral_offset", -1, 1),
        ("obstacles.radius", 0.8, 1.2),
    ]


SMALL_BOXES = "[vehicle.tractor]\nahead = 2.0\nbehind = 1.0\n[vehicle.trailer]\nahead = 1.5\nbehind = 0.5\n"


def test_points_default_to_the_bodys_paper_clearance():
    # Boxes small enough for the paper's discs: corners 2.24 m and 1.80 m from the axles.
    s = _core.parse_scenario(
        BASE + REF + SMALL_BOXES + '[[safety.points]]\nbody = "trailer"\n[[safety.points]]\nbody = "tractor"\n'
    )
    assert [(p.body, p.clearance) for p in s.safety.points] == [(_core.Body.TRAILER, 2.0), (_core.Body.TRACTOR, 3.6)]


def test_the_paper_covering_is_refused_where_its_discs_leave_a_box_out():
    # The default boxes: the tractor's front corners are hypot(3.5, 1) = 3.64 m from its axle, outside
    # the 3.6 m disc; the refusal names the body, the box and the corner.
    with pytest.raises(mcbf.ScenarioError) as e:
        _core.parse_scenario(BASE + REF + '[safety]\ncovering = "paper"\n', "paper")
    message = str(e.value)
    assert message.startswith(
        'paper: safety.covering = "paper": the tractor\'s box (3.5 m ahead, 1 m behind, 2 m wide)'
    )
    assert "the front-left corner (3.500, 1.000) lies outside every tractor point's disc" in message
    assert "the footprint covering of the vehicle's own boxes" in message  # what to do instead
    # A tractor box the 3.6 m disc holds: now the trailer, 2.5 m of whose box lies beyond its 2 m disc.
    fits = "[vehicle.tractor]\nahead = 3.4\n"
    with pytest.raises(mcbf.ScenarioError, match=r"the trailer's box \(4\.5 m ahead, 1 m behind, 2 m wide\)"):
        _core.parse_scenario(BASE + REF + fits + '[safety]\ncovering = "paper"\n')
    # Boxes the paper's discs cover: its two points, exactly.
    s = _core.parse_scenario(BASE + REF + SMALL_BOXES + '[safety]\ncovering = "paper"\n')
    assert s.safety.covering.kind == _core.CoveringKind.paper
    assert [(p.body, p.offset, p.clearance) for p in s.barrier_points] == [
        (_core.Body.TRACTOR, 0.0, 3.6),
        (_core.Body.TRAILER, 0.0, 2.0),
    ]


def test_a_plant_box_is_covered_too():
    plant = "[plant.trailer]\nahead = 6.0\nbehind = 1.5\nwidth = 2.4\n"
    s = _core.parse_scenario(BASE + REF + plant)
    trailer = [(p.offset, p.clearance - 0.2) for p in s.barrier_points if p.body == _core.Body.TRAILER]
    for ahead, behind, width in ((4.5, 1.0, 2.0), (6.0, 1.5, 2.4)):  # [vehicle]'s and [plant]'s
        box = _core.Footprint()
        box.ahead, box.behind, box.width = ahead, behind, width
        assert _core.uncovered_point(box, trailer) is None
    # Given points that hold the controller's box but not the simulated one are refused, naming it.
    points = "".join(
        f'[[safety.points]]\nbody = "{b}"\noffset = {o}\nclearance = {c}\n'
        for b, o, c in (("tractor", 1.25, 2.5), ("trailer", 1.75, 3.0))
    )
    with pytest.raises(mcbf.ScenarioError, match=r"safety\.points: \[plant\]'s trailer box \(6 m ahead"):
        _core.parse_scenario(BASE + REF + plant + points)
    _core.parse_scenario(BASE + REF + points)  # without [plant] they cover


def test_covering_table_gives_disc_counts_and_margin():
    s = _core.parse_scenario(BASE + REF + "[safety.covering]\ndiscs = { tractor = 2, trailer = 3 }\nmargin = 0.5\n")
    pts = s.barrier_points
    assert [p.body for p in pts] == [_core.Body.TRACTOR] * 2 + [_core.Body.TRAILER] * 3
    assert pts[0].clearance == pytest.approx(((4.5 / 4) ** 2 + 1) ** 0.5 + 0.5)
    assert pts[2].clearance == pytest.approx(((5.5 / 6) ** 2 + 1) ** 0.5 + 0.5)
    # Written out and read back: the same points.
    again = _core.parse_scenario(_core.scenario_to_toml(s), "again")
    assert [(p.body, p.offset, p.clearance) for p in again.barrier_points] == [
        (p.body, p.offset, p.clearance) for p in pts
    ]


def test_a_footprint_uncertainty_grows_the_covered_box():
    s = _core.parse_scenario(BASE + REF + '[safety]\ncovering = "footprint"\n[safety.uncertainty]\nfootprint = 0.25\n')
    tractor = [p for p in s.barrier_points if p.body == _core.Body.TRACTOR]
    box = _core.Footprint()
    box.ahead, box.behind, box.width = 3.75, 1.25, 2.5
    assert _core.uncovered_point(box, [(p.offset, p.clearance - 0.2) for p in tractor]) is None


def test_campaign_keys_written_as_nested_tables_are_flattened():
    s = _core.parse_scenario(BASE + REF + "[campaign]\nobstacles.radius = [0.8, 1.2]\n")
    assert [(c.key, c.low, c.high) for c in s.campaign] == [("obstacles.radius", 0.8, 1.2)]


# ---- every documented error: (case id, file text, key named, problem named) ----

ERRORS = [
    # TOML syntax (line:column from toml++)
    ("syntax", BASE + "[reference\n", "case.toml:2:", "TOML syntax error"),
    ("syntax-duplicate", BASE + 'name = "again"\n' + REF, "case.toml:2:", "TOML syntax error"),
    # unknown keys, with the closest known key suggested
    ("unknown-top", BASE + 'modle = "msttr"\n' + REF, "modle", 'unknown key (did you mean "model"?)'),
    ("unknown-table", BASE + REF + '[safety]\nschem = "ecbf"\n', "safety.schem", 'did you mean "scheme"?'),
    (
        "unknown-nested",
        BASE + REF + "[vehicle.tractor]\nwidht = 2.0\n",
        "vehicle.tractor.widht",
        'did you mean "width"?',
    ),
    (
        "unknown-obstacle",
        BASE + REF + OBSTACLES.replace("radius = 1.0\n", "radius = 1.0\nrad = 2\n", 1),
        "obstacles[0].rad",
        "unknown key",
    ),
    (
        "unknown-segment",
        BASE + "[reference]\nsegments = [{ line = 1.0 }, { arc_radius = 15.0, turn_degs = 90.0 }]\n",
        "reference.segments[1].turn_degs",
        'did you mean "turn_deg"?',
    ),
    (
        "unknown-point",
        BASE + REF + '[[safety.points]]\nbody = "tractor"\nclearence = 3.0\n',
        "safety.points[0].clearence",
        'did you mean "clearance"?',
    ),
    ("unknown-table-name", BASE + REF + "[obstacle]\nx = 1\n", "obstacle", 'did you mean "obstacles"?'),
    # missing required keys
    ("missing-name", REF, "name", "missing"),
    ("missing-reference", BASE, "reference.segments", "missing"),
    ("missing-segments", BASE + "[reference]\nspeed = 4.0\n", "reference.segments", "missing"),
    ("missing-obstacle-radius", BASE + REF + "[[obstacles]]\nx = 1.0\ny = 2.0\n", "obstacles[0].radius", "missing"),
    (
        "missing-turn",
        BASE + "[reference]\nsegments = [{ arc_radius = 15.0 }]\n",
        "reference.segments[0].turn_deg",
        "missing",
    ),
    ("missing-body", BASE + REF + "[[safety.points]]\nclearance = 3.0\n", "safety.points[0].body", "missing"),
    # wrong types
    (
        "string-for-number",
        BASE + REF + '[limits]\nv_max = "fast"\n',
        'limits.v_max = "fast"',
        "expected a finite number > 0",
    ),
    (
        "bool-for-number",
        BASE + REF + "[initial]\nlateral_offset = true\n",
        "initial.lateral_offset = true",
        "expected a finite number",
    ),
    ("number-for-string", "name = 90\n" + REF, "name = 90", "expected a string"),
    (
        "string-for-bool",
        BASE + '[reference]\nstop_at_end = "yes"\nsegments = [{ line = 1.0 }]\n',
        'reference.stop_at_end = "yes"',
        "expected true or false",
    ),
    ("number-for-table", BASE + "safety = 3\n" + REF, "safety = 3", "expected a table"),
    (
        "number-for-list",
        BASE + REF + "[safety.gains.msttr]\ntrailer = 4.0\n",
        "safety.gains.msttr.trailer = 4.0",
        "expected a list of gains, or a table of lists by relative degree",
    ),
    ("table-for-obstacles", BASE + REF + "[obstacles]\nx = 1\n", "obstacles = a table", "expected an array of tables"),
    (
        "string-in-list",
        BASE + REF + '[mpc.ssttr]\nr = [0.01, "x"]\n',
        'mpc.ssttr.r[1] = "x"',
        "expected a finite number > 0",
    ),
    ("horizon-float", BASE + REF + "[mpc]\nhorizon = 5.5\n", "mpc.horizon = 5.5", "only a horizon of 5"),
    # NaN and infinity (TOML allows them)
    (
        "nan",
        BASE + REF + OBSTACLES.replace("y = 5.0", "y = nan", 1),
        "obstacles[0].y = nan",
        "expected a finite number",
    ),
    ("inf", BASE + REF + "[limits]\nv_max = inf\n", "limits.v_max = inf", "expected a finite number > 0"),
    (
        "minus-inf",
        BASE + "[reference]\nstart = [0.0, -inf, 0.0]\nsegments = [{ line = 1.0 }]\n",
        "reference.start[1] = -inf",
        "expected a finite number",
    ),
    (
        "nan-gain",
        BASE + REF + "[safety.gains.msttr]\ntractor = [1.0, nan, 2.0]\n",
        "safety.gains.msttr.tractor[1] = nan",
        "expected a finite number > 0",
    ),
    # non-positive radii, limits, lengths, times
    (
        "radius-negative",
        BASE + REF + OBSTACLES[: -len("radius = 1.0\n")] + "radius = -1.0\n",
        "obstacles[2].radius = -1.0",
        "expected a finite number > 0",
    ),
    ("radius-zero", BASE + REF + "[[obstacles]]\nx = 0\ny = 0\nradius = 0\n", "obstacles[0].radius = 0", "> 0"),
    ("limit-zero", BASE + REF + "[limits]\na_max = 0.0\n", "limits.a_max = 0.0", "expected a finite number > 0"),
    ("limit-above-half-pi", BASE + REF + "[limits]\ndelta1_max = 1.6\n", "limits.delta1_max = 1.6", "< pi/2"),
    ("wheelbase-negative", BASE + REF + "[vehicle]\nl1 = -2.5\n", "vehicle.l1 = -2.5", "> 0"),
    ("width-zero", BASE + REF + "[vehicle.trailer]\nwidth = 0.0\n", "vehicle.trailer.width = 0.0", "> 0"),
    (
        "footprint-no-length",
        BASE + REF + "[vehicle.tractor]\nahead = -1.0\nbehind = 0.5\n",
        "vehicle.tractor.ahead = -1.0",
        "ahead + behind > 0",
    ),
    ("line-zero", BASE + "[reference]\nsegments = [{ line = 0.0 }]\n", "reference.segments[0].line = 0.0", "> 0"),
    (
        "arc-radius-negative",
        BASE + "[reference]\nsegments = [{ arc_radius = -15.0, turn_deg = 90.0 }]\n",
        "reference.segments[0].arc_radius = -15.0",
        "> 0",
    ),
    (
        "arc-too-tight",
        BASE + "[reference]\nsegments = [{ arc_radius = 2.0, turn_deg = 90.0 }]\n",
        "reference.segments[0].arc_radius = 2.0",
        "minimum turning radius",
    ),
    (
        "turn-zero",
        BASE + "[reference]\nsegments = [{ arc_radius = 15.0, turn_deg = 0.0 }]\n",
        "reference.segments[0].turn_deg = 0.0",
        "other than 0",
    ),
    (
        "clearance-zero",
        BASE + REF + '[[safety.points]]\nbody = "tractor"\nclearance = 0.0\n',
        "safety.points[0].clearance = 0.0",
        "> 0",
    ),
    ("ts-zero", BASE + REF + "[mpc]\nts = 0.0\n", "mpc.ts = 0.0", "> 0"),
    ("duration-negative", BASE + REF + "[simulation]\nduration = -1.0\n", "simulation.duration = -1.0", "> 0"),
    ("r-weight-zero", BASE + REF + "[mpc.msttr]\nr = [0.01, 0.0, 0.05]\n", "mpc.msttr.r[1] = 0.0", "> 0"),
    (
        "q-weight-negative",
        BASE + REF + "[mpc.msttr]\nq = [1, 1, 0.5, 0, 0.05, -0.1, 0, 0]\n",
        "mpc.msttr.q[5] = -0.1",
        ">= 0",
    ),
    # wrong vector lengths
    (
        "gains-length",
        BASE + REF + "[safety.gains.msttr]\ntractor = { 3 = [1.0, 2.0] }\n",
        "safety.gains.msttr.tractor.3 = [1.0, 2.0]",
        "expected a list of 3 numbers, got 2",
    ),
    (
        "gains-too-deep",
        BASE + REF + "[safety.gains.ssttr]\ntractor = [1.0, 2.0, 2.0, 1.0]\n",
        "safety.gains.ssttr.tractor",
        "at most 3 gains",
    ),
    (
        "gains-degree-key",
        BASE + REF + "[safety.gains.msttr]\ntractor = { 4 = [1.0, 2.0, 2.0, 1.0] }\n",
        "safety.gains.msttr.tractor.4",
        "unknown key",
    ),
    (
        "points-uncovered",
        BASE + REF + '[[safety.points]]\nbody = "tractor"\n[[safety.points]]\nbody = "trailer"\n',
        "safety.points",
        "the tractor's box (3.5 m ahead, 1 m behind, 2 m wide) is not covered: the front-left corner "
        "(3.500, 1.000) lies outside every tractor point's disc",
    ),
    (
        "points-body-missing",
        BASE + REF + SMALL_BOXES + '[[safety.points]]\nbody = "tractor"\n',
        "safety.points",
        "the trailer's box",
    ),
    (
        "covering-with-points",
        BASE + REF + '[safety]\ncovering = "paper"\n[[safety.points]]\nbody = "tractor"\n',
        'safety.covering = "paper"',
        "the points are the covering",
    ),
    (
        "covering-name",
        BASE + REF + '[safety]\ncovering = "discs"\n',
        'safety.covering = "discs"',
        '"footprint", "paper", "points"',
    ),
    ("covering-discs", BASE + REF + "[safety.covering]\ndiscs = 0\n", "safety.covering.discs = 0", '"auto"'),
    (
        "covering-too-many",
        BASE + REF + "[safety.covering]\ndiscs = 9\n",
        "safety.covering",
        "the filter holds at most 16 for both bodies together",
    ),
    (
        "q-length",
        BASE + REF + "[mpc.msttr]\nq = [1, 1, 0.5, 0, 0.05, 0.1, 0]\n",
        "mpc.msttr.q",
        "a list of 8 numbers, got 7",
    ),
    (
        "start-length",
        BASE + "[reference]\nstart = [0.0, 0.0]\nsegments = [{ line = 1.0 }]\n",
        "reference.start",
        "a list of 3 numbers, got 2",
    ),
    ("ecbf-length", BASE + REF + "[safety]\necbf_gains = [1.0]\n", "safety.ecbf_gains", "a list of 2 numbers, got 1"),
    (
        "state-limit-gains-short",
        BASE + REF + "[safety]\nstate_limit_gains = [2.0]\n",
        "safety.state_limit_gains",
        "at least 2 numbers",
    ),
    ("segments-empty", BASE + "[reference]\nsegments = []\n", "reference.segments = []", "at least one segment"),
    ("points-empty", BASE + REF + "[safety]\npoints = []\n", "safety.points = []", "at least one barrier point"),
    # unknown enumeration strings (the allowed ones listed)
    ("model", BASE + 'model = "truck"\n' + REF, 'model = "truck"', 'one of "msttr", "ssttr"'),
    (
        "scheme",
        BASE + REF + '[safety]\nscheme = "cbf"\n',
        'safety.scheme = "cbf"',
        'one of "multi-cbf", "ecbf", "none"',
    ),
    (
        "gain-form",
        BASE + REF + '[safety]\ngain_form = "poly"\n',
        'safety.gain_form = "poly"',
        '"nested", "coefficients"',
    ),
    ("body", BASE + REF + '[[safety.points]]\nbody = "cab"\n', 'safety.points[0].body = "cab"', '"tractor", "trailer"'),
    # speeds
    (
        "initial-speed-negative",
        BASE + REF + "[initial]\nspeed = -1.0\n",
        "initial.speed = -1.0",
        "expected a finite number >= 0",
    ),
    (
        "initial-speed-above-limit",
        BASE + REF + "[initial]\nspeed = 25.0\n",
        "initial.speed = 25.0",
        "limits.v_max = 20",
    ),
    (
        "reference-speed-zero",
        BASE + "[reference]\nspeed = 0.0\nsegments = [{ line = 1.0 }]\n",
        "reference.speed = 0.0",
        "> 0",
    ),
    ("initial-psi-beyond-limit", BASE + REF + "[initial]\npsi = 0.9\n", "initial.psi = 0.9", "limits.psi_max"),
    # one key against another
    (
        "segment-both",
        BASE + "[reference]\nsegments = [{ line = 1.0, arc_radius = 15.0, turn_deg = 90.0 }]\n",
        "reference.segments[0]",
        "both line and arc_radius",
    ),
    ("segment-empty", BASE + "[reference]\nsegments = [{}]\n", "reference.segments[0]", "empty segment"),
    ("horizon", BASE + REF + "[mpc]\nhorizon = 10\n", "mpc.horizon = 10", "only a horizon of 5 steps is compiled in"),
    (
        "period-not-divisor",
        BASE + REF + "[safety]\nperiod = 0.03\n",
        "safety.period = 0.03",
        "a divisor of mpc.ts = 0.2",
    ),
    (
        "period-below-substep",
        BASE + REF + "[safety]\nperiod = 0.005\n",
        "safety.period = 0.005",
        "multiple of simulation.substep = 0.01",
    ),
    (
        "substep-not-divisor",
        BASE + REF + "[simulation]\nsubstep = 0.03\n",
        "simulation.substep = 0.03",
        "a divisor of mpc.ts = 0.2",
    ),
    ("ecbf-on-msttr", BASE + REF + '[safety]\nscheme = "ecbf"\n', 'safety.scheme = "ecbf"', 'model = "ssttr"'),
    # campaign ranges
    (
        "campaign-low-above-high",
        BASE + REF + '[campaign]\n"obstacles.radius" = [1.2, 0.8]\n',
        'campaign."obstacles.radius"',
        "low <= high",
    ),
    (
        "campaign-not-a-range",
        BASE + REF + '[campaign]\n"obstacles.radius" = 1.0\n',
        'campaign."obstacles.radius" = 1.0',
        "expected [low, high]",
    ),
    (
        "campaign-unknown-key",
        BASE + REF + '[campaign]\n"obstacles.radiu" = [0.8, 1.2]\n',
        'campaign."obstacles.radiu"',
        'did you mean "obstacles.radius"?',
    ),
]


@pytest.mark.parametrize("text,key,problem", [c[1:] for c in ERRORS], ids=[c[0] for c in ERRORS])
def test_errors_name_file_key_and_problem(tmp_path, text, key, problem):
    path = write(tmp_path, text)
    message = error_of(path)
    assert message.startswith(str(path)), message
    assert key in message, message
    assert problem in message, message


def test_error_is_a_value_error_and_the_same_from_c_and_python(tmp_path):
    assert issubclass(mcbf.ScenarioError, ValueError)
    assert mcbf.ScenarioError is _core.ScenarioError is sc.ScenarioError
    path = write(tmp_path, BASE + REF + "[[obstacles]]\nx = 1\ny = 2\nradius = -1.0\n")
    with pytest.raises(ValueError) as e:  # noqa: PT011  a ValueError is the point; the message is asserted below
        _core.load_scenario(str(path))
    assert str(e.value) == error_of(path) == f"{path}: obstacles[0].radius = -1.0: expected a finite number > 0"


def test_parse_scenario_names_its_source():
    with pytest.raises(mcbf.ScenarioError, match=r"^my-source: name: missing"):
        _core.parse_scenario(REF, "my-source")


def test_file_not_found_names_the_file(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(mcbf.ScenarioError, match=r"nope\.toml: cannot read the scenario file: No such file"):
        sc.load(missing)
    with pytest.raises(mcbf.ScenarioError, match=r"nope\.toml: cannot read the scenario file"):
        _core.load_scenario(str(missing))


def test_unknown_shipped_name_lists_the_shipped_ones():
    with pytest.raises(mcbf.ScenarioError) as e:
        sc.load("turn9")
    assert "turn9" in str(e.value) and "did you mean 'turn90'" in str(e.value)
    for name in sc.shipped():
        assert name in str(e.value)


# ---- overrides ----


def test_overrides_change_the_scenario():
    s = sc.load(
        "turn90",
        {
            "safety.scheme": "ecbf",
            "model": "ssttr",
            "obstacles[0].x": 12.0,
            "safety.gains.ssttr.tractor": np.array([3.0, 4.0]),
            "limits.v_max": np.float64(10.0),
            "initial.speed": 2,
        },
    )
    assert (str(s.model), str(s.safety.scheme)) == ("ssttr", "ecbf")
    assert s.obstacles[0].x == 12.0 and s.obstacles[1].x == 15.0
    assert s.safety.ssttr_gains.tractor[2] == [3.0, 4.0]
    assert s.vehicle.limits.v_max == 10.0 and s.initial.speed == 2.0
    plain = sc.load("turn90")
    assert plain.obstacles[0].x != 12.0 and str(plain.model) == "msttr"


def test_override_across_an_array_applies_to_every_element_and_index_len_appends():
    s = sc.load("cluttered", {"obstacles.radius": 1.25})
    assert [o.radius for o in s.obstacles] == [1.25] * 8
    s = sc.load("turn90", {"obstacles[2]": {"x": 100.0, "y": 0.0, "radius": 2.0, "vx": -1.0}})
    assert len(s.obstacles) == 3 and (s.obstacles[2].x, s.obstacles[2].vx) == (100.0, -1.0)
    s = sc.load("turn90", {"reference.segments[1].turn_deg": -90.0, "safety.gains.msttr.tractor.3[2]": 3.0})
    assert s.reference.segments[1].turn_deg == -90.0 and s.safety.msttr_gains.tractor[3] == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    "overrides,key,problem",
    [
        ({"obstacles[0].radius": -1.0}, "obstacles[0].radius = -1.0", "expected a finite number > 0"),
        ({"obstacles[0].radius": float("nan")}, "obstacles[0].radius = nan", "expected a finite number > 0"),
        ({"safety.scheme": "fast"}, 'safety.scheme = "fast"', 'one of "multi-cbf", "ecbf", "none"'),
        ({"safety.schem": "ecbf"}, "safety.schem", 'did you mean "scheme"?'),
        ({"safety.scheme": "ecbf"}, 'safety.scheme = "ecbf"', 'model = "ssttr"'),
        ({"initial.speed": -0.5}, "initial.speed = -0.5", ">= 0"),
        ({"obstacles[5].x": 1.0}, "obstacles[5].x", "index 5 is out of range"),
        ({"model.kind": "x"}, "model.kind", "not a table"),
        ({"obstacles..x": 1.0}, "obstacles..x", "expected NAME or NAME[INDEX]"),
        ({"limits.v_max": object()}, "limits.v_max", "expected a number"),
    ],
    ids=[
        "negative-radius",
        "nan",
        "enum",
        "unknown-key",
        "cross-check",
        "negative-speed",
        "index",
        "not-a-table",
        "bad-key",
        "bad-type",
    ],
)
def test_overrides_are_validated(overrides, key, problem):
    with pytest.raises(mcbf.ScenarioError) as e:
        sc.load("turn90", overrides)
    message = str(e.value)
    assert message.startswith(str(sc.path_of("turn90"))) and "(with overrides)" in message, message
    assert key in message and problem in message, message


def test_apply_overrides_does_not_touch_the_input():
    doc = sc.read_document("turn90")
    before = tomllib.loads(sc.to_toml(doc))
    out = sc.apply_overrides(doc, {"obstacles.radius": 3.0, "name": "x"})
    assert tomllib.loads(sc.to_toml(doc)) == before
    assert out["name"] == "x" and all(o["radius"] == 3.0 for o in out["obstacles"])


# ---- writing out: exact round trips ----


@pytest.mark.parametrize("name", sc.shipped())
def test_round_trip_gives_the_same_scenario(name, tmp_path):
    s = sc.load(name)
    again = _core.parse_scenario(sc.to_toml(s), "again")
    assert fields_differ(s, again) == []
    dumped = sc.load(sc.dump_document(tmp_path / "out.toml", s))
    assert fields_differ(s, dumped) == []
    from_doc = sc.load(sc.dump_document(tmp_path / "doc.toml", sc.read_document(name)))
    assert fields_differ(s, from_doc) == []


def test_the_comparison_sees_a_change():
    a, b = sc.load("turn90"), sc.load("turn90", {"obstacles[1].vy": 1e-12})
    assert fields_differ(a, b) == ["scenario.obstacles[1].vy: 0.0 != 1e-12"]


def test_written_toml_reads_the_same_with_tomllib():
    s = sc.load(
        "cluttered",
        {
            "campaign": {"obstacles.radius": [0.8, 1.2], "obstacles[0].x": [19.0, 21.0]},
            "description": 'quotes " and \\ and\nnewline, ° and tab\t',
            "initial.psi": -0.1,
        },
    )
    text = sc.to_toml(s)
    assert tomllib.loads(text) == sc.to_document(s)
    doc = tomllib.loads(text)
    assert doc["description"] == s.description and doc["safety"]["slack_weight"] == 1e6
    assert doc["campaign"] == {"obstacles.radius": [0.8, 1.2], "obstacles[0].x": [19.0, 21.0]}
    assert fields_differ(s, _core.parse_scenario(text)) == []


def test_scenarios_pickle():
    s = sc.load("turn90", {"model": "ssttr"})
    back = pickle.loads(pickle.dumps(s))
    assert fields_differ(s, back) == [] and back.source == s.source


def test_scenario_is_read_only():
    s = sc.load("turn90")
    with pytest.raises(AttributeError):
        s.name = "other"


finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-6, max_value=1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(x=finite, y=finite, radius=positive, vx=finite, speed=st.floats(min_value=0.0, max_value=20.0), offset=finite)
def test_round_trip_is_exact_for_any_float(x, y, radius, vx, speed, offset):
    s = sc.load(
        "turn90",
        {
            "obstacles[0]": {"x": x, "y": y, "radius": radius, "vx": vx},
            "initial.speed": speed,
            "initial.lateral_offset": offset,
        },
    )
    o = s.obstacles[0]
    assert (o.x, o.y, o.radius, o.vx, s.initial.speed, s.initial.lateral_offset) == (x, y, radius, vx, speed, offset)
    again = _core.parse_scenario(sc.to_toml(s))
    assert fields_differ(s, again) == []
    assert tomllib.loads(sc.to_toml(s))["obstacles"][0]["x"] == x


def test_enum_names_are_the_file_names():
    assert [str(e) for e in (_core.ModelKind.MSTTR, _core.ModelKind.SSTTR)] == ["msttr", "ssttr"]
    assert [str(e) for e in (_core.SafetyScheme.MULTI_CBF, _core.SafetyScheme.ECBF, _core.SafetyScheme.NONE)] == [
        "multi-cbf",
        "ecbf",
        "none",
    ]
    assert [str(e) for e in (_core.GainForm.NESTED, _core.GainForm.COEFFICIENTS)] == ["nested", "coefficients"]
    s = sc.load("turn90")
    assert (sc.model_name(s), sc.scheme_name(s)) == ("msttr", "multi-cbf")


@pytest.mark.parametrize(
    "override, key, words",
    [
        # The semi's tractor (l1 = 3.8 m) with a 2 m trailer: R = 3.5 m is tighter than its steering allows,
        # l1/tan(δ1max) = 3.8 m (the trailer's own rule, l2/sin(ψmax) = 2.8 m, holds).
        (
            {
                "vehicle.l2": 2.0,
                "vehicle.trailer.ahead": 3.0,
                "vehicle.trailer.behind": 1.0,
                "reference.segments": [{"line": 40.0}, {"arc_radius": 3.5, "turn_deg": 90.0}, {"line": 60.0}],
            },
            "reference.segments[1].arc_radius",
            "delta1_max",
        ),
        # R = 10 m is within its steering but a settled turn needs asin(8/10) = 0.93 rad > ψmax = 0.784 rad
        # (R must be > l2/sin(ψmax) = 11.3 m).
        (
            {"reference.segments": [{"line": 40.0}, {"arc_radius": 10.0, "turn_deg": 90.0}, {"line": 60.0}]},
            "reference.segments[1].arc_radius",
            "psi_max",
        ),
    ],
)
def test_a_scenario_the_controller_cannot_be_built_from_is_refused_when_loaded(override, key, words):
    """The load builds the scenario's controller once, so that a rule only a component knows (here the
    semi's articulation at a steady turn) is refused as a ScenarioError naming the file and its key, not
    later by a constructor in the middle of a run."""
    with pytest.raises(mcbf.ScenarioError) as e:
        sc.load("semi", override)
    message = str(e.value)
    assert "semi.toml" in message and key in message and words in message, message
