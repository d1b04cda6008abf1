"""The MCAP file of turn90 (mcbf export / mcbf.foxglove.mcap_export), read back with the `mcap` package's
reader: the topics and schemas a Foxglove user opens, one message per sample or control step, and values
equal to the Run's arrays. The protobuf scene messages are decoded with the schema the file itself
carries (its FileDescriptorSet, read by a small decoder here), as a viewer would, not with the writer's
classes.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

mcap_reader = pytest.importorskip("mcap.reader")
pytest.importorskip("foxglove")

from mcbf import scenario as scenario_module  # noqa: E402
from mcbf.foxglove.mcap_export import write_mcap  # noqa: E402
from mcbf.foxglove.scene import barrier_points  # noqa: E402
from mcbf.simulation import simulate  # noqa: E402
from mcbf.viz import outline  # noqa: E402
from protobuf_schema import decode_protobuf, message_types  # noqa: E402

#: What a Foxglove user finds in the file: topic -> (schema name, schema encoding, message encoding).
EXPECTED_TOPICS = {
    "/mcbf/reference": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/mcbf/obstacles": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/mcbf/vehicle": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/mcbf/plan": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/mcbf/tf": ("foxglove.FrameTransforms", "protobuf", "protobuf"),
    "/mcbf/state": ("mcbf.State", "jsonschema", "json"),
    "/mcbf/barriers": ("mcbf.Barriers", "jsonschema", "json"),
    "/mcbf/inputs": ("mcbf.Inputs", "jsonschema", "json"),
    "/mcbf/status": ("mcbf.Status", "jsonschema", "json"),
    "/mcbf/events": ("foxglove.Log", "protobuf", "protobuf"),
}


def xy(v: dict) -> tuple[float, float]:
    """A Vector3's or Point3's x, y (proto3 leaves out fields that are 0)."""
    return v.get("x", 0.0), v.get("y", 0.0)


# ---- the file ----


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    run = simulate("turn90")
    path = tmp_path_factory.mktemp("mcap") / "turn90.mcap"
    counts = write_mcap(run, path)
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(f)
        summary = reader.get_summary()
        messages: dict[str, list] = {}
        for schema, channel, message in reader.iter_messages():
            messages.setdefault(channel.topic, []).append((schema, message))
    return run, path, counts, summary, messages


def test_topics_and_schemas_are_foxglove_s_and_named(exported):
    _, _, _, summary, _ = exported
    got = {}
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        got[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
    assert got == EXPECTED_TOPICS


def test_one_message_per_sample_and_per_control_step(exported):
    run, _, counts, summary, messages = exported
    K, M = len(run.t), len(run.control_t)
    want = {
        "/mcbf/vehicle": K,
        "/mcbf/tf": K,
        "/mcbf/state": K,
        "/mcbf/barriers": K,
        "/mcbf/inputs": K,
        "/mcbf/status": M,
        "/mcbf/plan": M,
        "/mcbf/reference": 1,
        "/mcbf/obstacles": 1,
    }  # turn90's obstacles stand still
    stats = {summary.channels[cid].topic: n for cid, n in summary.statistics.channel_message_counts.items()}
    for topic, n in want.items():
        assert stats[topic] == n, topic
        assert len(messages[topic]) == n, topic
        assert counts[topic] == n, topic
    # the log times are the run's times
    times = np.array([m.log_time for _, m in messages["/mcbf/state"]])
    np.testing.assert_array_equal(times, np.round(run.t * 1e9).astype(np.int64))
    status_times = np.array([m.log_time for _, m in messages["/mcbf/status"]])
    np.testing.assert_array_equal(status_times, np.round(run.control_t * 1e9).astype(np.int64))


def test_time_series_equal_the_run(exported):
    run, _, _, _, messages = exported
    states = [json.loads(m.data) for _, m in messages["/mcbf/state"]]
    x = np.array([[s["x"][name] for name in run.state_names] for s in states])
    np.testing.assert_array_equal(x, run.x)
    clearance = np.array([[s["clearance_m"]["tractor"], s["clearance_m"]["trailer"]] for s in states])
    np.testing.assert_array_equal(clearance, run.clearance)

    inputs = [json.loads(m.data) for _, m in messages["/mcbf/inputs"]]
    for key, want in (("nominal", run.u_nom), ("safe", run.u_safe)):
        got = np.array([[i[key][name] for name in run.input_names] for i in inputs])
        np.testing.assert_array_equal(got, want)
    assert [inputs[0]["upper"][n] for n in run.input_names] == list(run.input_max)
    assert [inputs[0]["lower"][n] for n in run.input_names] == list(-run.input_max)

    # every barrier once per sample, in the group of its kind: obstacle barriers per body, limits per unit
    barriers = [json.loads(m.data) for _, m in messages["/mcbf/barriers"]]
    units = {"delta1": "rad", "delta2": "rad", "psi": "rad", "v": "m_per_s", "a": "m_per_s2"}
    for k in (0, len(barriers) // 2, len(barriers) - 1):
        b = barriers[k]
        seen = {}
        for body, entries in b["obstacle"].items():
            for e in entries:
                assert e["name"].startswith(f"{body}[") and ":obstacle[" in e["name"]
                seen[e["name"]] = e["h"]
        for unit, entries in b["limit"].items():
            for e in entries:
                assert units[e["name"].split("_max:")[0]] == unit, e["name"]
                seen[e["name"]] = e["h"]
        assert sorted(seen) == sorted(run.barrier_names)
        for j, name in enumerate(run.barrier_names):
            assert seen[name] == run.barrier[k, j], name
        obstacle = [j for j, n in enumerate(run.barrier_names) if ":obstacle[" in n]
        closest = min(obstacle, key=lambda j: run.barrier[k, j])
        assert b["closest"] == run.barrier_names[closest]

    # the safety QP's margins on the samples of the control instants, equal to the Run's; every row
    # holds (>= 0) at a step whose QP's answer was applied, as the filter's guarantee says
    instants = np.searchsorted(run.t, run.control_t - 1e-9)
    assert run.margins.shape == (len(run.control_t), len(run.barrier_names))
    for m in (0, len(instants) // 2, len(instants) - 1):
        entries = {
            e["name"]: e.get("margin")
            for group in ("obstacle", "limit")
            for es in barriers[instants[m]][group].values()
            for e in es
        }
        for j, name in enumerate(run.barrier_names):
            assert entries[name] == run.margins[m, j], name
    assert "margin" not in barriers[instants[0] + 1]["obstacle"]["tractor"][0]  # between instants: none
    # where the QP's own answer was applied (status ok: neither a slack nor the backup check's input)
    answered = np.asarray(run.status) == run.status_names.index("ok")
    assert answered.sum() > 0.5 * len(run.status)
    assert np.nanmin(run.margins[answered]) >= -1e-9

    status = [json.loads(m.data) for _, m in messages["/mcbf/status"]]
    assert [s["code"] for s in status] == [int(c) for c in run.status]
    assert [s["status"] for s in status] == [run.status_names[int(c)] for c in run.status]
    assert [s["relaxed"] for s in status] == [bool(r) for r in run.relaxed]
    np.testing.assert_array_equal([s["step_time_us"] for s in status], run.step_time_us)
    np.testing.assert_array_equal([s["mpc_iterations"] for s in status], run.qp_iterations[:, 0])


def test_scene_decoded_with_the_file_s_own_schema_is_the_run_s_geometry(exported):
    run, _, _, summary, messages = exported
    schema = next(s for s in summary.schemas.values() if s.name == "foxglove.SceneUpdate")
    types = message_types(schema.data)
    sc = scenario_module.load("turn90")

    # the MPC's plan: its first point is the tractor point of the state the step answered, the rest
    # the Run's predicted points
    plans = messages["/mcbf/plan"]
    instants = np.searchsorted(run.t, run.control_t - 1e-9)
    for m in (0, len(plans) // 2, len(plans) - 1):
        (entity,) = decode_protobuf(types, "foxglove.SceneUpdate", plans[m][1].data)["entities"]
        assert entity["id"] == "plan"
        (line,) = entity["lines"]
        got = np.array([xy(p) for p in line["points"]])
        np.testing.assert_array_equal(got, run.predicted_xy[m].reshape(-1, 2))
        assert got[0] == pytest.approx(tuple(run.x[instants[m], :2]), abs=1e-9)

    vehicle = messages["/mcbf/vehicle"]
    for k in (0, 1234, len(vehicle) - 1):
        update = decode_protobuf(types, "foxglove.SceneUpdate", vehicle[k][1].data)
        (entity,) = update["entities"]
        assert entity["frame_id"] == "world" and entity["id"] == "vehicle"
        cubes = entity["cubes"]
        assert len(cubes) == 2
        for cube, pose, body in zip(cubes, (run.tractor_pose[k], run.trailer_pose[k]), ("tractor", "trailer")):
            ahead, behind, width = run.footprints[body]
            centre = pose[:2] + (ahead - behind) / 2 * np.array([math.cos(pose[2]), math.sin(pose[2])])
            assert xy(cube["pose"]["position"]) == pytest.approx(tuple(centre), abs=1e-12)
            q = cube["pose"]["orientation"]
            assert 2 * math.atan2(q.get("z", 0.0), q["w"]) == pytest.approx(pose[2], abs=1e-12)
            assert (cube["size"]["x"], cube["size"]["y"]) == pytest.approx((ahead + behind, width))
        # a sphere at every barrier point of the scenario
        spheres = [xy(s["pose"]["position"]) for s in entity["spheres"]]
        want = []
        for point in sc.safety.points:
            pose = run.tractor_pose[k] if int(point.body) == 0 else run.trailer_pose[k]
            want.append((pose[0] + point.offset * math.cos(pose[2]), pose[1] + point.offset * math.sin(pose[2])))
        np.testing.assert_allclose(spheres, want, rtol=0, atol=1e-12)

    (obstacles,) = [decode_protobuf(types, "foxglove.SceneUpdate", m.data) for _, m in messages["/mcbf/obstacles"]]
    assert len(obstacles["entities"]) == run.obstacles.shape[1]
    for j, entity in enumerate(obstacles["entities"]):
        ox, oy, r = run.obstacles[0, j]
        (cylinder,) = entity["cylinders"]
        assert xy(cylinder["pose"]["position"]) == (ox, oy)
        assert cylinder["size"]["x"] == pytest.approx(2 * r)
        # the safety circles: radius r + rho for each barrier point's clearance rho
        radii = sorted(
            round(float(np.median([math.dist(xy(pt), (ox, oy)) for pt in line["points"]])), 9)
            for line in entity["lines"]
        )
        assert radii == sorted({round(r + p.clearance, 9) for p in sc.safety.points})

    (reference,) = [decode_protobuf(types, "foxglove.SceneUpdate", m.data) for _, m in messages["/mcbf/reference"]]
    path = reference["entities"][0]["lines"][0]["points"]
    got = np.array([xy(p) for p in path])
    np.testing.assert_array_equal(got, run.reference_path)


def test_events_say_that_the_run_finished(exported):
    _run, _, _, summary, messages = exported
    schema = next(s for s in summary.schemas.values() if s.name == "foxglove.Log")
    types = message_types(schema.data)
    texts = [decode_protobuf(types, "foxglove.Log", m.data)["message"] for _, m in messages["/mcbf/events"]]
    assert texts[0] == "status ok"
    assert any(t.startswith("finished") for t in texts), texts
    assert not any(t.startswith("collision") for t in texts), texts  # the MSTTR with multiple CBFs clears both


def _layout_series(node):
    """Every (value, dynamic label field, dynamic value field) of the panels of a layout."""
    if isinstance(node, dict):
        if isinstance(node.get("value"), str) and node["value"].startswith("/"):
            yield node["value"], node.get("dynamicLabelField"), node.get("dynamicValueField")
        for v in node.values():
            yield from _layout_series(v)
    elif isinstance(node, list):
        for v in node:
            yield from _layout_series(v)


def test_every_path_of_the_shipped_layout_resolves_in_the_file(exported):
    from importlib import resources

    _, _, _, _, messages = exported
    layout = json.loads(resources.files("mcbf.foxglove").joinpath("layout.json").read_text())
    series = list(_layout_series(layout))
    assert len(series) >= 15
    for value, label_field, value_field in series:
        topic, _, path = value.partition(".")
        assert topic in messages, value
        schema, message = messages[topic][len(messages[topic]) // 2]
        assert schema.encoding == "jsonschema", value  # plots and state transitions read the JSON topics
        node = json.loads(message.data)
        for part in path.split("."):
            assert part in node, (value, part, sorted(node))
            node = node[part]
        if label_field:  # one line per element of an array of objects
            assert isinstance(node, list) and node, value
            assert all(label_field in e and value_field in e for e in node), value
        else:
            assert node is None or isinstance(node, (int, float, str, bool)), value


def test_the_shipped_layout_is_the_one_the_builder_writes():
    from importlib import resources

    from mcbf.foxglove import layout

    shipped = json.loads(resources.files("mcbf.foxglove").joinpath("layout.json").read_text())
    assert shipped == json.loads(layout.build("msttr").to_json()), (
        "python/mcbf/foxglove/layout.json is out of date: python -m mcbf.foxglove.layout "
        "python/mcbf/foxglove/layout.json"
    )


# ---- obstacles of every shape ----

SHAPES = """
name = "shapes"
model = "msttr"

[reference]
start = [0.0, 0.0, 0.0]
speed = 3.0
initial_speed = 3.0
segments = [{ line = 25.0 }]

[safety]
covering = "footprint"

[simulation]
duration = 3.0

[[obstacles]]
shape = "box"
x = 12.0
y = 7.0
heading = 0.3
length = 6.0
width = 2.5
yaw_rate = 0.2

[[obstacles]]
shape = "segment"
x0 = 4.0
y0 = -6.0
x1 = 24.0
y1 = -8.5
thickness = 0.4

[[obstacles]]
shape = "polygon"
vertices = [[20.0, 5.0], [23.0, 5.5], [21.0, 8.0]]

[[obstacles]]
x = 6.0
y = 6.0
radius = 1.0
"""


@pytest.fixture(scope="module")
def shapes_exported(tmp_path_factory):
    directory = tmp_path_factory.mktemp("shapes")
    (directory / "shapes.toml").write_text(SHAPES)
    sc = scenario_module.load(directory / "shapes.toml")
    run = simulate(sc)
    path = directory / "shapes.mcap"
    write_mcap(run, path, scenario=sc)
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(f)
        summary = reader.get_summary()
        schema = next(s for s in summary.schemas.values() if s.name == "foxglove.SceneUpdate")
        types = message_types(schema.data)
        updates = [
            (message.log_time, decode_protobuf(types, "foxglove.SceneUpdate", message.data))
            for _, channel, message in reader.iter_messages()
            if channel.topic == "/mcbf/obstacles"
        ]
    return sc, run, updates


def test_each_shape_is_an_entity_with_its_outline_and_safety_outlines(shapes_exported):
    sc, run, updates = shapes_exported
    rhos = sorted({(p.body, p.clearance) for p in barrier_points(sc, run.scheme)}, key=lambda r: r[1])
    assert len(updates) == len(run.t)  # the box turns: one update per sample
    for k in (0, len(run.t) - 1):
        log_time, update = updates[k]
        assert log_time == round(run.t[k] * 1e9)
        entities = update["entities"]
        assert [e["id"] for e in entities] == [f"obstacle[{j}]" for j in range(4)]
        for o, entity in zip(sc.obstacles, entities):
            now = o.advanced(float(run.t[k]))
            if o.kind == "disc":
                assert "cylinders" in entity and "triangles" not in entity
                continue
            assert entity["metadata"] == [{"key": "kind", "value": o.kind}]
            assert "cylinders" not in entity and len(entity["triangles"]) == 1
            shape, *safety = entity["lines"]
            got = np.array([xy(p) for p in shape["points"]])
            np.testing.assert_allclose(got, outline.outline(outline.shape_of(o), now.x, now.y, now.heading, now.radius))
            if o.kind in ("box", "polygon"):
                np.testing.assert_allclose(got, now.world_vertices(), atol=1e-9)
            # the safety outlines: every point ρ from the obstacle, one per clearance ρ
            measured = []
            for line in safety:
                d = np.array([now.distance(xy(p)) for p in line["points"]])
                np.testing.assert_allclose(d, d[0], atol=1e-9)
                measured.append(d[0])
            np.testing.assert_allclose(sorted(measured), [rho for _, rho in rhos], atol=1e-9)
            assert o.kind in entity["texts"][0]["text"] or (
                o.kind == "segment" and "wall" in entity["texts"][0]["text"]
            )
