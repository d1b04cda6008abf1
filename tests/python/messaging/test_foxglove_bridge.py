"""`mcbf foxglove`, the live LCM -> Foxglove WebSocket bridge, inside a private network namespace
(lcm_netns.py): the real mcbf-controller answers states from a Python stand-in plant over UDP multicast,
the bridge serves them on 127.0.0.1, and a WebSocket client speaking Foxglove's protocol (subprotocol
foxglove.sdk.v1) checks the advertised channels and the content of what arrives. Skipped, with the
reason, where unshare is not permitted or the apps are not built.
"""

from __future__ import annotations

import sys

import pytest

pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")
pytest.importorskip("websockets")
pytest.importorskip("foxglove")

from lcm_netns import run_controller_script, run_in_netns
from mcbf import scenario as scenario_module

pytestmark = pytest.mark.netns

#: Runs inside the namespace after lcm_netns.SCRIPT_PRELUDE: the bridge, a client, the controller, states.
BRIDGE_SCRIPT = r"""
import re, struct
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

bridge = subprocess.Popen([sys.executable, "-c", "import sys; from mcbf.cli import main; sys.exit(main(sys.argv[1:]))",
                           "foxglove", "--scenario", scenario_path, "--port", "0", "--duration", "40"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
line = bridge.stdout.readline()
url = re.search(r"ws://[0-9.]+:[0-9]+", line).group(0)
res = {"announce": line.strip(), "channels": {}, "messages": {}}
with connect(url, subprotocols=["foxglove.sdk.v1"], open_timeout=10) as ws:
    res["subprotocol"] = ws.subprotocol
    info = json.loads(ws.recv(timeout=10))
    res["server_op"] = info["op"]
    channels = {}
    deadline = time.monotonic() + 10
    while len(channels) < 9 and time.monotonic() < deadline:
        m = ws.recv(timeout=10)
        if isinstance(m, str) and json.loads(m)["op"] == "advertise":
            for c in json.loads(m)["channels"]:
                channels[c["id"]] = c
    res["channels"] = {c["topic"]: [c["schemaName"], c["encoding"]] for c in channels.values()}
    ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": cid, "channelId": cid} for cid in channels]}))
    time.sleep(0.5)

    controller = start_controller()
    time.sleep(1.0)
    lc.publish("MCBF_OBSTACLES", obstacles_bytes(0))
    for seq in range(10):
        lc.publish("MCBF_STATE", state_bytes(seq, seq * 200_000))
        spin(0.2)
    deadline = time.monotonic() + 10
    topic_of = {cid: c["topic"] for cid, c in channels.items()}
    while time.monotonic() < deadline:
        try:
            m = ws.recv(timeout=2)
        except (TimeoutError, ConnectionClosed):  # the bridge's stderr below says why it closed
            break
        if isinstance(m, bytes) and m[0] == 1:  # MessageData: op, subscription id, log time [ns], payload
            sub, log_time = struct.unpack_from("<IQ", m, 1)
            topic = topic_of[sub]
            payload = m[13:]
            entry = {"log_time": log_time, "size": len(payload),
                     "json": json.loads(payload) if channels[sub]["encoding"] == "json" else None}
            res["messages"].setdefault(topic, []).append(entry)
bridge.terminate()
res["bridge_exit"] = bridge.wait(10)
res["bridge_stderr"] = bridge.stderr.read()[-2000:]
finish(controller, res)
"""


def test_bridge_serves_the_export_s_topics_with_live_content(tmp_path):
    res = run_controller_script(BRIDGE_SCRIPT, tmp_path, scenario_module.path_of("turn90"), timeout=120)
    assert res["announce"].startswith("mcbf foxglove: ws://127.0.0.1:"), res
    assert res["subprotocol"] == "foxglove.sdk.v1"
    assert res["server_op"] == "serverInfo"
    assert res["channels"] == {
        "/mcbf/reference": ["foxglove.SceneUpdate", "protobuf"],
        "/mcbf/obstacles": ["foxglove.SceneUpdate", "protobuf"],
        "/mcbf/vehicle": ["foxglove.SceneUpdate", "protobuf"],
        "/mcbf/tf": ["foxglove.FrameTransforms", "protobuf"],
        "/mcbf/state": ["mcbf.State", "json"],
        "/mcbf/barriers": ["mcbf.Barriers", "json"],
        "/mcbf/inputs": ["mcbf.Inputs", "json"],
        "/mcbf/status": ["mcbf.Status", "json"],
        "/mcbf/events": ["foxglove.Log", "protobuf"],
    }, res["bridge_stderr"]
    got = res["messages"]
    for topic in (
        "/mcbf/state",
        "/mcbf/barriers",
        "/mcbf/inputs",
        "/mcbf/status",
        "/mcbf/vehicle",
        "/mcbf/reference",
        "/mcbf/obstacles",
        "/mcbf/events",
    ):
        assert topic in got, (topic, sorted(got), res["bridge_stderr"])

    sc = scenario_module.load("turn90")
    import numpy as np

    from mcbf import _core

    log = _core.simulate(sc, _core.ModelKind.MSTTR, _core.SafetyScheme.MULTI_CBF)
    x0 = np.asarray(log["x"][0])
    assert len(got["/mcbf/state"]) == 10  # one per state the plant sent
    state = got["/mcbf/state"][0]
    names = ["x1", "y1", "v", "a", "theta", "psi", "delta1", "delta2"]
    assert [state["json"]["x"][n] for n in names] == list(x0)  # the first state the plant sent
    assert state["log_time"] == 0  # utime 0 µs
    # the answer to the first state (the watchdog's fail-safe commands before it have no barriers)
    barriers = got["/mcbf/barriers"][0]["json"]
    assert barriers["t"] == 0.0
    # the controller's own barriers, with the QP row's margin of each, grouped as in the MCAP export
    entries = [e for group in barriers["obstacle"].values() for e in group]
    assert {e["name"] for e in entries} == {
        f"{p}:obstacle[{j}]" for p in ("tractor[0]", "trailer[0]", "trailer[1]") for j in range(len(sc.obstacles))
    }
    assert all(e["h"] > 0 and isinstance(e["margin"], float) for e in entries)
    assert set(barriers["limit"]) == {"rad", "m_per_s", "m_per_s2"}
    statuses = [m["json"] for m in got["/mcbf/status"]]
    assert statuses[0]["status"] == "waiting"  # the watchdog, before the plant's first state
    answer = next(s for s in statuses if s["status"] != "waiting")
    assert answer["status"] == "ok" and answer["code"] == 0 and answer["t"] == 0.0 and answer["step_time_us"] > 0
    events = list(got["/mcbf/events"])
    assert len(events) >= 2  # waiting, then ok
    inputs = got["/mcbf/inputs"][-1]["json"]
    assert set(inputs["safe"]) == {"jerk", "omega1", "omega2"}
    assert [inputs["upper"][n] for n in ("jerk", "omega1", "omega2")] == list(np.asarray(log["input_max"]))
    assert res["bridge_exit"] is not None


def test_bridge_refuses_a_non_loopback_host():
    r = run_in_netns(
        [
            sys.executable,
            "-c",
            "import sys; from mcbf.cli import main; sys.exit(main(sys.argv[1:]))",
            "foxglove",
            "--scenario",
            "turn90",
            "--host",
            "0.0.0.0",
            "--duration",
            "1",
        ],
        timeout=60,
    )
    assert r.returncode == 2
    assert "--host 0.0.0.0" in r.stderr and "loopback" in r.stderr
