"""Obstacles of every shape over LCM (obstacle_shapes_t on MCBF_OBSTACLE_SHAPES), inside a private network
namespace made by each test (lcm_netns.py): no packet can leave this machine.

- mcbf-plant publishes a scene with a box and a wall on the shapes channel; mcbf-controller steers and
  brakes for them, and the lock-step run rebuilt from the log equals the in-process one;
- a malformed shapes message is refused as a whole, counted and named (reason, obstacle, field) in
  diagnostics_t.last_rejection, as `mcbf log` names it; the daemon answers the next state with the
  shapes it had;
- reading a log: the shapes messages are decoded and checked as the daemon checks them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")

from lcm_netns import apps as _apps
from lcm_netns import run_controller_script, run_lcm_demo
from mcbf import _core
from mcbf import scenario as scenario_module

#: turn90 with its discs replaced by a box beside the approach straight and a wall inside the arc.
SHAPES = """
[[obstacles]]   # beside the approach straight, turned a little towards the path
shape = "box"
x = 15.0
y = -2.6
heading = 0.2
length = 3.0
width = 1.4

[[obstacles]]   # a wall inside the arc
shape = "segment"
x0 = 32.5
y0 = 5.0
x1 = 35.0
y1 = 8.5
thickness = 0.3
"""


def shapes_scenario(tmp_path: Path) -> Path:
    text = scenario_module.path_of("turn90").read_text()
    head = text[: text.index("[[obstacles]]")].replace("duration = 60.0", "duration = 16.0")
    path = tmp_path / "turn90_shapes.toml"
    path.write_text(head + SHAPES)
    kinds = [o.kind for o in scenario_module.load(path).obstacles]
    assert kinds == ["box", "segment"], kinds
    return path


@pytest.mark.netns
def test_shapes_lockstep_over_udp_match_the_in_process_run(tmp_path):
    _apps()
    from mcbf.lcm.log import read_log
    from mcbf.run import load_runs
    from mcbf.simulation import simulate

    path = shapes_scenario(tmp_path)
    out = tmp_path / "demo"
    run_lcm_demo(str(path), out)
    stderr = {name: (out / f"{name}.stderr").read_text() for name in ("mcbf-controller", "mcbf-plant")}
    context = "\n".join(f"{name}: {text.strip()}" for name, text in stderr.items())
    assert " 0 stale-obstacle, 0 rejected, 0 restarts" in stderr["mcbf-controller"], context

    # The plant sent the scene on the shapes channel only, every obstacle in the scenario's order.
    log = read_log(out / "lcm.log")
    assert log.channel_counts.get("MCBF_OBSTACLE_SHAPES", 0) > 0, log.channel_counts
    assert "MCBF_OBSTACLES" not in log.channel_counts, log.channel_counts
    assert not log.undecodable
    first = log.events["obstacle_shapes"][0].msg
    assert list(first.kind) == [1, 3] and list(first.num_vertices) == [4, 2]

    # The lock-step run equals the in-process one.
    want = simulate(str(path))
    got = load_runs(out)[0]
    np.testing.assert_array_equal(got.status, want.status, err_msg=context)
    np.testing.assert_allclose(got.t, want.t, atol=1e-9)
    np.testing.assert_allclose(got.x, want.x, atol=1e-6)
    np.testing.assert_allclose(got.u_safe, want.u_safe, atol=1e-6)
    np.testing.assert_allclose(got.clearance, want.clearance, atol=1e-6)
    np.testing.assert_allclose(got.barrier, want.barrier, atol=1e-6)

    # The controller acted for the box and the wall: its commands are not those it gives with no
    # obstacles, and they kept both bodies clear of them.
    bare = tmp_path / "bare.toml"
    bare.write_text(path.read_text()[: path.read_text().index("[[obstacles]]")])
    free = simulate(str(bare))
    assert np.abs(got.u_safe - free.u_safe).max() > 0.1
    assert np.abs(got.u_safe - got.u_nom).max() > 0.05  # the filter changed the nominal input
    assert got.clearance.min() > 0.0


SCRIPT = r"""
from mcbf.lcmtypes import obstacle_shapes_t
from mcbf.lcm.log import decode_message, shapes_of

diags = []
lc.subscribe("MCBF_DIAGNOSTICS", lambda ch, d: diags.append(diagnostics_t.decode(d)))
proc = start_controller("--timeout", "5")

def shapes_message(utime, edit=None):  # a box (vertices 0-3) and a wall (4-5), edited by edit(m)
    m = obstacle_shapes_t(); m.utime = utime; m.count = 2
    m.kind = [1, 3]; m.x = [8.0, 20.0]; m.y = [1.5, -3.0]; m.heading = [0.3, 0.0]; m.radius = [0.0, 0.15]
    m.vx = [0.0, 0.0]; m.vy = [0.0, 0.0]; m.yaw_rate = [0.0, 0.0]; m.num_vertices = [4, 2]; m.total_vertices = 6
    m.position_error = [-1.0, -1.0]; m.radius_error = [-1.0, -1.0]
    m.vertex_x = [1.0, -1.0, -1.0, 1.0, -12.0, 12.0]; m.vertex_y = [0.8, 0.8, -0.8, -0.8, 0.0, 0.0]
    if edit: edit(m)
    return m

def bad(kind):
    def clockwise(m): m.vertex_y = [-0.8, -0.8, 0.8, 0.8, 0.0, 0.0]
    def unknown(m): m.kind = [1, 7]
    def wrong_count(m): m.kind = [1, 2]  # a "polygon" of 2 vertices
    def total(m): m.total_vertices = 7; m.vertex_x.append(0.0); m.vertex_y.append(0.0)
    def same_ends(m): m.vertex_x[5] = -12.0
    return {"clockwise": clockwise, "unknown": unknown, "wrong_count": wrong_count, "total": total,
            "same_ends": same_ends}[kind]

t0 = time.monotonic()
while not diags and time.monotonic() - t0 < 10:  # up and subscribed (the watchdog's first command)
    spin(0.1)
res = {"rejections": {}, "python_says": {}, "num_obstacles": {}, "status": {}}
seq = 0
lc.publish("MCBF_OBSTACLE_SHAPES", shapes_message(0).encode())
for kind in json.loads(sys.argv[3]):
    seq += 1
    u = seq * 200000
    data = shapes_message(u, bad(kind)).encode()
    try:  # what the Python log reader says of the same message
        shapes_of(decode_message(obstacle_shapes_t, data))
    except ValueError as e:
        res["python_says"][kind] = str(e)
    before = diags[-1].rejected_messages
    lc.publish("MCBF_OBSTACLE_SHAPES", data)
    spin(0.05)
    lc.publish("MCBF_STATE", state_bytes(seq, u))  # answered with the last good shapes, 0.2 s old
    spin(0.15)
    d = [m for m in diags if m.state_seq == seq]
    res["rejections"][kind] = [d[-1].last_rejection, d[-1].rejected_messages - before] if d else None
    res["num_obstacles"][kind] = d[-1].num_obstacles if d else None
    res["status"][kind] = d[-1].controller_status_text if d else None
    lc.publish("MCBF_OBSTACLE_SHAPES", shapes_message(u).encode())  # good again
    spin(0.05)
res["alive"] = proc.poll() is None
finish(proc, res)
"""

# case -> diagnostics_t.last_rejection after it
BAD_SHAPES = {
    "clockwise": (
        "obstacle_shapes: invalid_shape: obstacles[0].vertices[1]: the core is not convex and counter-clockwise there"
    ),
    "unknown": "obstacle_shapes: unknown_kind: kind[1] = 7: expected 0 (disc), 1 (box), 2 (polygon) or 3 (segment)",
    "wrong_count": "obstacle_shapes: vertex_count: num_vertices[1] = 2: a polygon has 3 to 8",
    "total": "obstacle_shapes: size_mismatch: total_vertices = 7: expected the sum of num_vertices, 6",
    "same_ends": "obstacle_shapes: invalid_shape: obstacles[1]: a segment's two ends are the same point",
}


@pytest.mark.netns
def test_malformed_shapes_over_udp_are_refused_by_name(tmp_path):
    res = run_controller_script(SCRIPT, tmp_path, scenario_module.path_of("turn90"), json.dumps(list(BAD_SHAPES)))
    assert res["alive"] and res["exit_status"] == 0, res["stderr"]
    for kind, words in BAD_SHAPES.items():
        got = res["rejections"][kind]
        assert got is not None, f"{kind}: no answer to the next state"
        text, counted = got
        assert text == words, kind
        assert counted == 1, f"{kind}: counted {counted} times"
        assert res["num_obstacles"][kind] == 2, kind  # the last good message's
        assert res["status"][kind] != "stale_state", kind
        # `mcbf log` refuses the same message in the same words.
        assert f"obstacle_shapes: {res['python_says'][kind]}" == text, kind
    assert "rejected a message on the obstacle_shapes channel (invalid_shape" in res["stderr"]


def shapes_message(scene: list, utime: int = 10):
    """An obstacle_shapes_t of mcbf._core.Obstacles, filled by hand (as another team's sender would)."""
    from mcbf.lcmtypes import obstacle_shapes_t

    m = obstacle_shapes_t()
    m.utime, m.count = 10, len(scene)
    m.kind = [{"disc": 0, "box": 1, "polygon": 2, "segment": 3}[o.kind] for o in scene]
    for field in ("x", "y", "heading", "radius", "vx", "vy", "yaw_rate", "position_error", "radius_error"):
        setattr(m, field, [getattr(o, field) for o in scene])
    m.num_vertices = [len(o.vertices) for o in scene]
    m.total_vertices = sum(m.num_vertices)
    m.vertex_x = [float(v[0]) for o in scene for v in o.vertices]
    m.vertex_y = [float(v[1]) for o in scene for v in o.vertices]
    m.utime = utime
    return m


def a_scene() -> list:
    box = _core.Obstacle.box(5.0, 1.0, 0.5, 4.0, 2.0, vx=0.5, yaw_rate=0.1)
    wall = _core.Obstacle.segment(0.0, -3.0, 20.0, -3.0, 0.2)
    pentagon = _core.Obstacle.polygon([[10, 0], [12, 1], [11.5, 3], [9.5, 3.2], [8.8, 1.4]], radius=0.1)
    disc = _core.Obstacle(1.0, 2.0, 0.5)
    return [box, wall, pentagon, disc]


def test_the_log_reader_checks_shapes_as_the_daemon(tmp_path):
    import lcm

    from mcbf.lcm.log import read_log, shapes_of
    from mcbf.lcmtypes import obstacle_shapes_t

    scene = a_scene()
    m = shapes_message(scene)
    back = shapes_of(m)
    assert [o.kind for o in back] == ["box", "segment", "polygon", "disc"]
    for a, b in zip(back, scene, strict=True):
        np.testing.assert_array_equal(a.world_vertices(1.5), b.world_vertices(1.5))
        assert (a.radius, a.vx, a.yaw_rate) == (b.radius, b.vx, b.yaw_rate)

    bad = obstacle_shapes_t.decode(m.encode())
    bad.kind = [1, 3, 2, 2]  # the disc called a polygon
    path = tmp_path / "shapes.log"
    log = lcm.EventLog(str(path), "w", overwrite=True)
    log.write_event(1, "MCBF_OBSTACLE_SHAPES", m.encode())
    log.write_event(2, "MCBF_OBSTACLE_SHAPES", bad.encode())
    log.close()
    got = read_log(path)
    assert len(got.events["obstacle_shapes"]) == 1
    assert got.undecodable == {"MCBF_OBSTACLE_SHAPES": 1}
    assert got.problems == {"MCBF_OBSTACLE_SHAPES": {"vertex_count: num_vertices[3] = 1: a polygon has 3 to 8": 1}}


def test_the_foxglove_bridge_draws_and_judges_shapes(monkeypatch):
    pytest.importorskip("foxglove")
    import foxglove

    from mcbf.foxglove import scene, topics
    from mcbf.foxglove.bridge import Bridge
    from mcbf.lcmtypes import state_t

    class Subscriptions:  # the LCM instance's subscribe(), without a network
        def __init__(self):
            self.handlers = {}

        def subscribe(self, channel, handler):
            self.handlers[channel] = handler
            return channel

    lc = Subscriptions()
    sc = scenario_module.load("turn90")
    bridge = Bridge(lc, sc, foxglove.Context())
    drawn = []  # what the bridge hands the scene: the union, each obstacle with its shape and heading
    draw = scene.obstacles_update

    def spy(t, poses, points, shapes=None, headings=None):
        drawn.append((np.asarray(poses), [s.kind for s in shapes], list(headings)))
        return draw(t, poses, points, shapes=shapes, headings=headings)

    monkeypatch.setattr(scene, "obstacles_update", spy)
    shapes = a_scene()
    lc.handlers["MCBF_OBSTACLE_SHAPES"]("MCBF_OBSTACLE_SHAPES", shapes_message(shapes, utime=0).encode())
    assert bridge.undecodable == 0 and [o.kind for o in bridge.shapes] == ["box", "segment", "polygon", "disc"]
    assert bridge.counts[topics.OBSTACLES] == 1
    st = state_t()
    st.utime, st.seq, st.model = 1_000_000, 0, 0
    st.x = list(_core.simulate(sc, _core.ModelKind.MSTTR, _core.SafetyScheme.MULTI_CBF)["x"][0])
    st.nx = len(st.x)
    lc.handlers["MCBF_STATE"]("MCBF_STATE", st.encode())
    assert bridge.counts[topics.VEHICLE] == 1
    # Judged on the four shapes (moved on by 1 s, as the controller has them).
    per_obstacle = np.asarray(bridge.judged["clearance_per_obstacle"]).reshape(2, -1)
    assert per_obstacle.shape == (2, 4)
    assert float(np.min(per_obstacle)) == pytest.approx(float(np.asarray(bridge.judged["clearance"]).min()), abs=1e-12)
    # Drawn as the MCAP export draws them (scene.obstacles_update with their shapes and headings).
    poses, kinds, headings = drawn[0]  # on the message itself, at its utime
    assert kinds == ["box", "segment", "polygon", "disc"]
    np.testing.assert_allclose(poses, [[o.x, o.y, o.radius] for o in shapes])
    assert headings == [o.heading for o in shapes]
    bad = shapes_message(shapes, utime=0)
    bad.kind = [1, 3, 2, 7]
    lc.handlers["MCBF_OBSTACLE_SHAPES"]("MCBF_OBSTACLE_SHAPES", bad.encode())
    assert bridge.undecodable == 1 and len(bridge.shapes) == 4
