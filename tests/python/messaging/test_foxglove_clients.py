"""Foxglove clients of the live bridge, in-process over memq://: the bridge (mcbf.foxglove.bridge) with its
servers on 127.0.0.1, fed by LCM messages published here (states, the controller's answers computed by
mcbf.Controller, obstacles), and read by a client of Foxglove's WebSocket protocol written here from the
protocol's specification (ws-protocol docs/spec.md) with the `websockets` package, not with anything of
mcbf's or the SDK's. It connects with each subprotocol the bridge offers, subscribes to every advertised
channel and decodes every message it gets with that channel's advertised schema and encoding (a protobuf
message with the FileDescriptorSet it came with, a JSON message against its JSON schema), as a viewer would.
And with no state arriving, the scene still comes every second.
"""

from __future__ import annotations

import base64
import json
import socket
import struct
import threading
import time
from typing import Any

import numpy as np
import pytest

lcm = pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")
pytest.importorskip("websockets")
pytest.importorskip("foxglove")

import foxglove  # noqa: E402
from websockets.exceptions import ConnectionClosed, InvalidStatus  # noqa: E402
from websockets.sync.client import connect  # noqa: E402

from mcbf import scenario as scenario_module  # noqa: E402
from mcbf.controller import Controller  # noqa: E402
from mcbf.foxglove import topics  # noqa: E402
from mcbf.foxglove.bridge import Bridge, open_servers  # noqa: E402
from mcbf.lcmtypes import command_t, diagnostics_t, obstacle_shapes_t, obstacles_t, state_t  # noqa: E402
from protobuf_schema import decode_protobuf, message_types  # noqa: E402

SUBPROTOCOLS = ("foxglove.websocket.v1", "foxglove.sdk.v1")
LIVE_TOPICS = {t for t in topics.SCHEMAS if t != topics.PLAN}  # the controller publishes no plan


# ---- a JSON schema check, of the keywords the schemas use (any other fails the test) ----

_JSON_TYPES = {
    "object": dict,
    "array": list,
    "string": str,
    "boolean": bool,
    "null": type(None),
    "number": (int, float),
    "integer": int,
}
_KNOWN_KEYWORDS = {"title", "description", "type", "properties", "required", "additionalProperties", "items"}


def check_json(schema: dict, value: Any, where: str = "$") -> None:
    unknown = set(schema) - _KNOWN_KEYWORDS
    assert not unknown, f"{where}: the check here does not know {unknown}"
    if "type" in schema:
        kinds = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        ok = any(
            isinstance(value, _JSON_TYPES[k]) and not (k in ("number", "integer") and isinstance(value, bool))
            for k in kinds
        )
        assert ok, f"{where}: {value!r} is not of type {kinds}"
    if isinstance(value, dict):
        for key in schema.get("required", []):
            assert key in value, f"{where}: {key} is required"
        for key, v in value.items():
            if key in schema.get("properties", {}):
                check_json(schema["properties"][key], v, f"{where}.{key}")
            elif isinstance(schema.get("additionalProperties"), dict):
                check_json(schema["additionalProperties"], v, f"{where}.{key}")
            else:
                assert schema.get("additionalProperties", True) is not False, f"{where}: {key} is not allowed"
    if isinstance(value, list) and "items" in schema:
        for k, v in enumerate(value):
            check_json(schema["items"], v, f"{where}[{k}]")


# ---- the client ----


class Client(threading.Thread):
    """Connects offering `subprotocols`, reads serverInfo and the advertisements, subscribes to every
    channel, then keeps what arrives (receive time, subscription id, timestamp, payload) until stopped."""

    def __init__(self, url: str, subprotocols: list[str]):
        super().__init__(daemon=True)
        self.url, self.offered = url, subprotocols
        self.info: dict = {}
        self.channels: dict[int, dict] = {}  # by channel id
        self.channel_of: dict[int, int] = {}  # subscription id -> channel id
        self.messages: list[tuple[float, int, int, bytes]] = []
        self.texts: list[dict] = []  # other JSON messages (status)
        self.subprotocol: str | None = None
        self.error: BaseException | None = None
        self.data = threading.Event()  # the first messageData came: subscribed
        self.done = threading.Event()

    def run(self) -> None:
        try:
            with connect(self.url, subprotocols=self.offered, open_timeout=10, compression=None) as ws:
                self.subprotocol = ws.subprotocol
                self.info = json.loads(ws.recv(timeout=10))
                while not self.channels:
                    m = json.loads(ws.recv(timeout=10))
                    if m["op"] == "advertise":
                        self.channels = {c["id"]: c for c in m["channels"]}
                self.channel_of = dict(enumerate(sorted(self.channels), start=100))
                subs = [{"id": s, "channelId": c} for s, c in self.channel_of.items()]
                ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                while not self.done.is_set():
                    try:
                        m = ws.recv(timeout=0.1)
                    except TimeoutError:
                        continue
                    if isinstance(m, bytes):
                        assert m[0] == 1, f"binary opcode {m[0]}"  # messageData, the only one without capabilities
                        sub, stamp = struct.unpack_from("<IQ", m, 1)
                        self.messages.append((time.monotonic(), sub, stamp, m[13:]))
                        self.data.set()
                    else:
                        self.texts.append(json.loads(m))
        except (ConnectionClosed, OSError, TimeoutError, AssertionError) as e:
            self.error = e

    def decoded(self) -> dict[str, list[tuple[float, int, Any]]]:
        """topic -> [(receive time, timestamp [ns], message decoded with its channel's schema)]."""
        protobuf_types: dict[int, dict] = {}
        out: dict[str, list[tuple[float, int, Any]]] = {}
        for received, sub, stamp, payload in self.messages:
            c = self.channels[self.channel_of[sub]]
            if c["encoding"] == "protobuf":
                assert c["schemaEncoding"] == "protobuf", c
                if c["id"] not in protobuf_types:
                    protobuf_types[c["id"]] = message_types(base64.b64decode(c["schema"]))
                msg = decode_protobuf(protobuf_types[c["id"]], c["schemaName"], payload)
            else:
                assert (c["encoding"], c["schemaEncoding"]) == ("json", "jsonschema"), c
                schema = json.loads(c["schema"])
                assert schema["title"] == c["schemaName"]
                msg = json.loads(payload)
                check_json(schema, msg)
            out.setdefault(c["topic"], []).append((received, stamp, msg))
        return out


# ---- the bridge, fed here ----


class Live:
    """A bridge over memq:// with its servers on 127.0.0.1 (any free port), and what feeds it: turn90's
    discs, a box, states at x0 and the controller's answer to each."""

    def __init__(self):
        self.sc = scenario_module.load("turn90")
        self.lc = lcm.LCM("memq://")
        self.bridge = Bridge(self.lc, self.sc, foxglove.Context())
        self.controller = Controller(self.sc)
        self.x0 = list(map(float, self.controller.initial_state()))
        self.discs = np.array([[o.x, o.y, o.radius, o.vx, o.vy] for o in self.sc.obstacles])

    def spin(self, seconds: float) -> None:
        self.bridge.spin(self.lc, seconds)

    def spin_until(self, event: threading.Event, seconds: float = 10.0) -> bool:
        end = time.monotonic() + seconds
        while not event.is_set() and time.monotonic() < end:
            self.spin(0.05)
        return event.is_set()

    def obstacles(self, utime: int) -> None:
        m = obstacles_t()
        m.utime, m.count = utime, len(self.discs)
        m.x, m.y, m.radius, m.vx, m.vy = (list(map(float, col)) for col in self.discs.T)
        m.position_error = m.radius_error = [-1.0] * m.count
        self.lc.publish("MCBF_OBSTACLES", m.encode())
        m = obstacle_shapes_t()
        m.utime, m.count, m.kind = utime, 1, [1]  # a box, 2 m x 1.6 m, turned by 0.3 rad
        m.x, m.y, m.heading, m.radius, m.vx, m.vy, m.yaw_rate = [30.0], [20.0], [0.3], [0.0], [0.0], [0.0], [0.0]
        m.num_vertices, m.total_vertices = [4], 4
        m.vertex_x, m.vertex_y = [1.0, -1.0, -1.0, 1.0], [0.8, 0.8, -0.8, -0.8]
        m.position_error = m.radius_error = [-1.0]
        self.lc.publish("MCBF_OBSTACLE_SHAPES", m.encode())

    def state(self, seq: int, utime: int) -> None:
        m = state_t()
        m.utime, m.seq, m.model, m.nx, m.x = utime, seq, 0, len(self.x0), self.x0
        self.lc.publish("MCBF_STATE", m.encode())
        r = self.controller.step(utime * 1e-6, self.x0, self.discs)
        c = command_t()
        c.utime, c.state_seq, c.state_utime, c.nu = utime, seq, utime, len(r["u_safe"])
        c.u_safe, c.u_nom, c.setpoint = (list(map(float, r[k])) for k in ("u_safe", "u_nom", "setpoint"))
        c.status, c.status_text = int(r["status"].value), r["status_name"]
        self.lc.publish("MCBF_COMMAND", c.encode())
        d = diagnostics_t()
        d.utime, d.state_seq, d.state_utime = utime, seq, utime
        d.scenario, d.model, d.scheme = "turn90", "msttr", "multi-cbf"
        d.num_barriers, d.barrier_names = len(r["barrier_names"]), list(r["barrier_names"])
        d.barrier_values, d.barrier_margins = (
            list(map(float, r["barrier_values"])),
            list(map(float, r["barrier_margins"])),
        )
        d.controller_status, d.controller_status_text = int(r["status"].value), r["status_name"]
        d.step_time_us, d.mpc_time_us, d.filter_time_us = r["step_time_us"], r["mpc_time_us"], r["filter_time_us"]
        d.last_rejection = ""
        self.lc.publish("MCBF_DIAGNOSTICS", d.encode())


def _clients(url: str, offers: list[list[str]], live: Live) -> list[Client]:
    clients = [Client(url, offer) for offer in offers]
    for c in clients:
        c.start()
    for c in clients:  # subscribed: the scene, repeated every second, reaches it
        assert live.spin_until(c.data), (c.offered, c.error, c.texts)
    return clients


def _stop(clients: list[Client]) -> None:
    for c in clients:
        c.done.set()
    for c in clients:
        c.join(timeout=10)
        assert c.error is None, (c.offered, c.error)


@pytest.mark.parametrize("subprotocol", SUBPROTOCOLS)
def test_a_client_of_either_subprotocol_decodes_every_channel_with_its_schema(subprotocol):
    live = Live()
    with open_servers(live.bridge, "127.0.0.1", 0) as front:
        (client,) = _clients(f"ws://127.0.0.1:{front.port}", [[subprotocol]], live)
        live.obstacles(0)
        for seq in range(5):
            live.state(seq, seq * 200_000)
            live.spin(0.05)
        live.spin(0.5)
        _stop([client])
    assert client.subprotocol == subprotocol
    assert client.info["op"] == "serverInfo" and client.info["capabilities"] == []
    assert {c["topic"]: c["schemaName"] for c in client.channels.values()} == {
        t: topics.SCHEMAS[t] for t in LIVE_TOPICS
    }
    assert not [t for t in client.texts if t.get("op") == "status"], client.texts  # nothing refused

    got = client.decoded()  # every message, each with its channel's schema: a failure raises here
    assert set(got) == LIVE_TOPICS, sorted(got)
    states = got[topics.STATE]
    assert [stamp for _, stamp, _ in states] == [seq * 200_000_000 for seq in range(5)]  # utime [µs] -> [ns]
    names = ["x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"]
    assert [states[0][2]["x"][n] for n in names] == live.x0
    # the obstacles as the controller has them: turn90's discs, then the box, as entities of their shapes
    _, _, obstacles = got[topics.OBSTACLES][-1]
    entities = {e["id"]: e for e in obstacles["entities"]}
    assert set(entities) == {"obstacle[0]", "obstacle[1]", "obstacle[2]"}
    assert {kv["key"]: kv["value"] for kv in entities["obstacle[2]"]["metadata"]} == {"kind": "box"}
    assert entities["obstacle[2]"]["triangles"] and entities["obstacle[0]"]["cylinders"]
    (reference,) = got[topics.REFERENCE][-1][2]["entities"]
    path = live.bridge.reference[0]
    assert len(reference["lines"][0]["points"]) == len(path)
    last = reference["lines"][0]["points"][-1]
    assert (last["x"], last["y"]) == tuple(path[-1])
    barriers = got[topics.BARRIERS][-1][2]
    assert {e["name"] for group in barriers["obstacle"].values() for e in group} == {
        f"{p}:obstacle[{j}]" for p in ("tractor[0]", "trailer[0]", "trailer[1]") for j in range(2)
    }
    assert got[topics.STATUS][-1][2]["status"] == "ok"
    assert got[topics.EVENTS][0][2]["message"] == "status ok"
    assert set(got[topics.INPUTS][-1][2]["safe"]) == {"jerk", "omega1", "omega2"}
    tf = got[topics.TRANSFORMS][-1][2]["transforms"]
    assert [t["child_frame_id"] for t in tf] == ["tractor", "trailer"]


@pytest.mark.parametrize("plant", ["not started", "stopped"])
def test_the_scene_comes_every_second_without_states(plant):
    live = Live()
    with open_servers(live.bridge, "127.0.0.1", 0) as front:
        clients = _clients(f"ws://127.0.0.1:{front.port}", [[s] for s in SUBPROTOCOLS], live)
        live.obstacles(0)
        if plant == "stopped":
            for seq in range(3):
                live.state(seq, seq * 200_000)
                live.spin(0.05)
        live.spin(0.3)
        start = time.monotonic()
        live.spin(3.0)  # no state
        end = time.monotonic()
        _stop(clients)
    for c in clients:
        got = c.decoded()
        window = {topic: [m for received, _, m in got.get(topic, []) if start < received <= end] for topic in got}
        for topic in (topics.REFERENCE, topics.OBSTACLES):
            assert 2 <= len(window.get(topic, [])) <= 4, (c.subprotocol, topic, len(window.get(topic, [])))
        assert not window.get(topics.VEHICLE) and not window.get(topics.STATE)  # no state, no vehicle
        (entity,) = window[topics.REFERENCE][-1]["entities"]
        assert entity["id"] == "reference" and len(entity["lines"][0]["points"]) == len(live.bridge.reference[0])
        assert len(window[topics.OBSTACLES][-1]["entities"]) == 3


def test_a_client_offering_neither_subprotocol_is_refused_and_one_offering_both_gets_the_sdk_s():
    live = Live()
    with open_servers(live.bridge, "127.0.0.1", 0) as front:
        url = f"ws://127.0.0.1:{front.port}"
        with pytest.raises(InvalidStatus) as refused:
            connect(url, subprotocols=["foxglove.websocket.v2"], open_timeout=10)
        with connect(url, subprotocols=list(SUBPROTOCOLS), open_timeout=10) as ws:
            chosen = ws.subprotocol
            info = json.loads(ws.recv(timeout=10))
        with connect(url, subprotocols=["foxglove.websocket.v1"], open_timeout=10) as ws:
            info_v1, advertise = json.loads(ws.recv(timeout=10)), json.loads(ws.recv(timeout=10))
            ws.send(json.dumps({"op": "getParameters", "parameterNames": []}))
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 999}]}))
            ws.send(b"\x01\x00\x00\x00\x00")
            statuses = [json.loads(ws.recv(timeout=10)) for _ in range(3)]
    assert refused.value.response.status_code == 400
    assert b"foxglove.sdk.v1, foxglove.websocket.v1" in refused.value.response.body
    assert chosen == "foxglove.sdk.v1" and info["op"] == "serverInfo"
    assert info_v1["op"] == "serverInfo" and advertise["op"] == "advertise"
    assert [s["op"] for s in statuses] == ["status"] * 3 and all(s["level"] == 2 for s in statuses)
    assert "'getParameters' is not accepted" in statuses[0]["message"]
    assert "channel 999 is not advertised" in statuses[1]["message"]
    assert "binary client messages" in statuses[2]["message"]


def test_a_port_in_use_is_one_line(capsys):
    from mcbf.cli import main

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code = main(
            ["foxglove", "--scenario", "turn90", "--lcm-url", "memq://", "--port", str(port), "--duration", "1"]
        )
    err = capsys.readouterr().err
    assert code == 2
    assert err.strip() == f"mcbf foxglove: --port {port}: cannot listen on 127.0.0.1:{port}: Address already in use", (
        err
    )


def test_without_websockets_the_bridge_says_so_in_one_line(monkeypatch, capsys):
    import importlib.util

    from mcbf.cli import main

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "websockets" else find_spec(name, *a)
    )
    code = main(["foxglove", "--scenario", "turn90", "--lcm-url", "memq://", "--duration", "1"])
    assert code == 2
    assert (
        capsys.readouterr().err
        == "mcbf foxglove: the live bridge needs the websockets package (pip install websockets)\n"
    )
