"""The live bridge: mcbf's LCM channels to a Foxglove WebSocket server on this machine, on the topics of
an MCAP export (mcbf.foxglove.topics), so the same layout shows a recording and a live vehicle.

  MCBF_STATE        -> /mcbf/vehicle, /mcbf/tf, /mcbf/state (poses, clearances and the reference state
                       judged as the simulator judges them: mcbf._core.judge_trajectory on that sample)
  MCBF_OBSTACLES, MCBF_OBSTACLE_SHAPES -> /mcbf/obstacles: the controller's union (the discs, then the
                       shapes), each as its true shape with the safety outlines of the scenario's
                       barrier points, as an MCAP export draws them
  MCBF_COMMAND      -> /mcbf/inputs (nominal and safe input, the scenario's bounds)
  MCBF_DIAGNOSTICS  -> /mcbf/barriers (h and the QP row's margin of every barrier the controller has),
                       /mcbf/status, /mcbf/events (status changes)
The scene (/mcbf/reference, /mcbf/obstacles) is sent again every REPEAT_S of the wall clock, whatever
the state stream does (a plant stopped, or not started), so that a viewer connecting at any time sees it:
the reference is the scenario's from the start (judged at its initial state, then at the states' model),
the obstacles the controller's latest. Log times are the messages' utime (µs -> ns), a repeated scene's
that of the last state (else of the obstacles, else 0); the "t" fields count seconds from the first
state seen.

Clients connect to mcbf.foxglove.server's port, which offers both names of Foxglove's WebSocket protocol
(foxglove.sdk.v1, relayed to the SDK's server behind it; foxglove.websocket.v1, served from the
specification). Both listen on loopback addresses only: nothing here is reachable from another machine.
"""

from __future__ import annotations

import contextlib
import ipaddress
import json
import math
import os
import select
import time
from collections.abc import Iterator
from typing import Any

import foxglove
import numpy as np
from foxglove.messages import Log, LogLevel

from mcbf import _core, names
from mcbf.foxglove import scene, topics
from mcbf.foxglove.channels import open_channels
from mcbf.foxglove.mcap_export import FAIL_SAFE
from mcbf.foxglove.server import FoxgloveServer
from mcbf.lcm.log import CHANNELS, decode_message, lcmtypes, message_problem, shapes_of
from mcbf.viz import outline

#: The reference and the obstacles are sent again this often [s] (wall clock), with or without states.
REPEAT_S = 1.0
_MODEL_CODES = {0: "msttr", 1: "ssttr"}


def check_loopback(host: str) -> str:
    """`host` if it is a loopback address ("localhost", 127.0.0.0/8, ::1); ValueError otherwise."""
    if host == "localhost":
        return "127.0.0.1"
    try:
        if ipaddress.ip_address(host).is_loopback:
            return host
    except ValueError:
        pass
    raise ValueError(
        f"--host {host}: the Foxglove bridge serves this machine only: give a loopback address "
        "(127.0.0.1, ::1 or localhost)"
    )


class Bridge:
    """Subscribes to the mcbf channels on `lc` and logs their messages to `context`'s channels."""

    def __init__(
        self, lc, scenario, context: foxglove.Context, scheme: str | None = None, channels: dict[str, str] | None = None
    ):
        from mcbf import scenario as scenario_module

        self.sc = scenario
        self.context = context
        self.scheme = scheme or scenario_module.scheme_name(scenario)
        self.points = scene.barrier_points(scenario, self.scheme)
        self.channels = {**CHANNELS, **(channels or {})}
        self.types = lcmtypes()
        self.ch = open_channels(context, plan=False)  # the controller does not publish its plan
        self.status_names = list(_core.controller_status_names())
        self.footprints = {
            "tractor": (
                scenario.vehicle.tractor.ahead,
                scenario.vehicle.tractor.behind,
                scenario.vehicle.tractor.width,
            ),
            "trailer": (
                scenario.vehicle.trailer.ahead,
                scenario.vehicle.trailer.behind,
                scenario.vehicle.trailer.width,
            ),
        }
        self.obstacles = np.zeros((0, 5))  # x, y, radius, vx, vy
        self.obstacles_utime = 0
        self.shapes: list[Any] = []  # mcbf._core.Obstacle, any shape (obstacle_shapes_t)
        self.shapes_utime = 0
        self.t0_utime: int | None = None
        self.judged: dict[str, Any] | None = None  # the last state's judgement (reference path, bounds, ...)
        self.last_state_utime: int | None = None
        # the reference path, its end and finish distance, and the model they are of: the scenario's until a
        # state says which model the plant runs
        self.reference_model = scenario_module.model_name(scenario)
        self.reference = self._initial_reference(self.reference_model)
        self.last_status: str | None = None
        self.last_repeat = -math.inf
        #: the server of the foxglove.websocket.v1 clients (open_servers sets it), fed beside the SDK's channels
        self.front: FoxgloveServer | None = None
        self.counts = dict.fromkeys(topics.SCHEMAS, 0)
        self.undecodable = 0
        self.subscriptions = [
            lc.subscribe(self.channels[role], self._handler(role))
            for role in ("state", "obstacles", "obstacle_shapes", "command", "diagnostics")
        ]

    def _handler(self, role):
        def on_message(channel: str, data: bytes) -> None:
            try:
                msg = decode_message(self.types[role], data)
                if message_problem(role, msg) is not None:
                    raise ValueError(message_problem(role, msg))
            except ValueError:
                self.undecodable += 1
                return
            getattr(self, f"_on_{role}")(msg)

        return on_message

    def _initial_reference(self, model: str) -> tuple[np.ndarray, tuple[float, float], float]:
        """The reference path of the scenario for `model`, judged at the scenario's initial state: known
        before any state arrives (a plant not started yet)."""
        x0 = np.asarray(
            _core.Controller(self.sc, names.model_kind(model), names.safety_scheme(self.scheme)).initial_state()
        ).reshape(-1)
        j = _core.judge_trajectory(
            self.sc, names.model_kind(model), np.array([0.0]), np.array([x0]), np.zeros((1, 0, 5))
        )
        return self._reference_of(j)

    @staticmethod
    def _reference_of(j: dict[str, Any]) -> tuple[np.ndarray, tuple[float, float], float]:
        end = tuple(float(v) for v in j["path_end"])
        return np.asarray(j["reference_path"]), (end[0], end[1]), float(j["finish_distance"])

    def _log(self, channel, topic: str, msg, utime: int) -> None:
        log_time = max(0, int(utime)) * 1000  # a foxglove log time is unsigned
        channel.log(msg, log_time=log_time)
        front = self.front
        if front is not None and front.wants(channel.id()):
            payload = json.dumps(msg).encode() if isinstance(msg, dict) else msg.encode()  # as the SDK encodes it
            front.publish(channel.id(), log_time, payload)
        self.counts[topic] += 1

    def _t(self, utime: int, state: bool = False) -> float:
        """Seconds since the first state (0 before it: a watchdog's command comes on the wall clock)."""
        if self.t0_utime is None:
            if not state:
                return 0.0
            self.t0_utime = int(utime)
        return (int(utime) - self.t0_utime) / 1e6

    def _scene_utime(self) -> int:
        """The log time of a repeated scene: the last state's, else the obstacles' latest, else 0."""
        if self.last_state_utime is not None:
            return self.last_state_utime
        return max(self.obstacles_utime, self.shapes_utime)

    def _repeat(self, force: bool = False) -> None:
        """The scene again (the reference; the obstacles, once known) when REPEAT_S has passed since the last
        time, or now with `force`."""
        now = time.monotonic()
        if not force and now - self.last_repeat < REPEAT_S:
            return
        self.last_repeat = now
        utime = self._scene_utime()
        t = self._t(utime)
        path, end, finish = self.reference
        self._log(self.ch.reference, topics.REFERENCE, scene.reference_update(t, path, end, finish), utime)
        if len(self.obstacles) or self.shapes:
            self._log(self.ch.obstacles, topics.OBSTACLES, self._obstacles_scene(t, utime), utime)

    def _obstacles_at(self, utime: int) -> np.ndarray:
        """The obstacles moved at their constant velocity to `utime`, as the controller does."""
        cur = self.obstacles.copy()
        dt = (int(utime) - self.obstacles_utime) * 1e-6
        cur[:, 0] += cur[:, 3] * dt
        cur[:, 1] += cur[:, 4] * dt
        return cur

    def _obstacles_scene(self, t: float, utime: int):
        """The controller's union (the discs, then the shapes) at `utime` as one scene: each obstacle as
        its true shape with its safety outlines, as the MCAP export of a run draws it."""
        discs = self._obstacles_at(utime)[:, :3]
        shapes = self._shapes_at(utime)
        poses = np.vstack([discs, np.array([[o.x, o.y, o.radius] for o in shapes]).reshape(-1, 3)])
        kinds = [outline.DISC] * len(discs) + [outline.shape_of(o) for o in shapes]
        headings = [0.0] * len(discs) + [o.heading for o in shapes]
        return scene.obstacles_update(t, poses, self.points, shapes=kinds, headings=headings)

    def _shapes_at(self, utime: int) -> list[Any]:
        """The shapes moved on (and turned) to `utime`, as the controller does."""
        dt = (int(utime) - self.shapes_utime) * 1e-6
        return [o.advanced(dt) for o in self.shapes]

    def _on_obstacle_shapes(self, m) -> None:
        fresh = shapes_of(m)
        changed = [repr(o) for o in fresh] != [repr(o) for o in self.shapes]
        self.shapes, self.shapes_utime = fresh, int(m.utime)
        if changed and fresh:
            self._log(self.ch.obstacles, topics.OBSTACLES, self._obstacles_scene(self._t(m.utime), m.utime), m.utime)

    def _on_obstacles(self, m) -> None:
        fresh = np.array([m.x, m.y, m.radius, m.vx, m.vy], dtype=float).T.reshape(-1, 5)
        changed = fresh.shape != self.obstacles.shape or not np.array_equal(fresh, self.obstacles)
        self.obstacles, self.obstacles_utime = fresh, int(m.utime)
        if changed and len(fresh):
            self._log(self.ch.obstacles, topics.OBSTACLES, self._obstacles_scene(self._t(m.utime), m.utime), m.utime)

    def _on_state(self, m) -> None:
        model = _MODEL_CODES[int(m.model)]
        t = self._t(m.utime, state=True)
        obstacles = self._obstacles_at(m.utime)
        judged_obstacles: Any = obstacles.reshape(1, -1, 5)
        if self.shapes:  # the controller's union: the discs, then the shapes
            discs = [_core.Obstacle(*(float(v) for v in row)) for row in obstacles]
            judged_obstacles = [discs + self._shapes_at(m.utime)]
        j = _core.judge_trajectory(
            self.sc, names.model_kind(model), np.array([t]), np.array([list(m.x)]), judged_obstacles
        )
        resend = self.judged is None  # the scene at the first state's time (t = 0)
        self.judged = j
        self.last_state_utime = int(m.utime)
        if model != self.reference_model:  # the plant runs the other model: its reference path, at once
            self.reference_model, self.reference = model, self._reference_of(j)
            resend = True
        if resend:
            self._repeat(force=True)
        poses = {"tractor": np.asarray(j["tractor_pose"])[0], "trailer": np.asarray(j["trailer_pose"])[0]}
        clearance = np.asarray(j["clearance"])[0]
        colliding = {"tractor": bool(clearance[0] < 0), "trailer": bool(clearance[1] < 0)}
        self._log(
            self.ch.vehicle,
            topics.VEHICLE,
            scene.vehicle_update(t, poses, self.footprints, obstacles[:, :3], self.points, colliding),
            m.utime,
        )
        self._log(self.ch.transforms, topics.TRANSFORMS, scene.transforms(t, poses), m.utime)
        self._log(
            self.ch.state,
            topics.STATE,
            topics.state_message(
                t,
                list(j["state_names"]),
                list(m.x),
                np.asarray(j["x_ref"])[0],
                clearance,
                float(np.asarray(j["path_distance"])[0]),
                float(np.asarray(j["path_progress"])[0]),
            ),
            m.utime,
        )

    def _on_command(self, m) -> None:
        if self.judged is None:
            return  # no state yet: the inputs' names and bounds are the model's, known from a state
        bounds = np.asarray(self.judged["input_max"])
        input_names = list(self.judged["input_names"])
        if len(input_names) != m.nu:
            return
        self._log(
            self.ch.inputs,
            topics.INPUTS,
            topics.inputs_message(self._t(m.utime), input_names, list(m.u_nom), list(m.u_safe), bounds),
            m.utime,
        )

    def _on_diagnostics(self, m) -> None:
        utime = m.state_utime if m.state_utime >= 0 else m.utime
        t = self._t(utime)
        if m.state_seq >= 0:  # a watchdog's fail-safe command has no barriers
            self._log(
                self.ch.barriers,
                topics.BARRIERS,
                topics.barriers_message(t, list(m.barrier_names), list(m.barrier_values), list(m.barrier_margins)),
                utime,
            )
        code = int(m.controller_status)
        status = self.status_names[code] if 0 <= code < len(self.status_names) else m.controller_status_text
        blocking = ", ".join(m.barrier_names[i] for i in m.blocking if 0 <= i < m.num_barriers)
        self._log(
            self.ch.status,
            topics.STATUS,
            topics.status_message(
                t,
                status,
                code,
                status == "relaxed",
                bool(m.blocked),
                blocking,
                bool(m.on_detour),
                bool(m.no_detour),
                m.progress_m,
                m.detour_offset_m,
                m.step_time_us,
                m.filter_time_us,
                m.mpc_time_us,
                m.mpc_iterations,
                m.filter_iterations,
            ),
            utime,
        )
        if status != self.last_status:
            level = LogLevel.Error if status in FAIL_SAFE else LogLevel.Info if status == "ok" else LogLevel.Warning
            text = (
                f"status {status}"
                + (f": held by {blocking}" if blocking else "")
                + (f" (was {self.last_status})" if self.last_status else "")
            )
            self._log(
                self.ch.events,
                topics.EVENTS,
                Log(timestamp=scene.stamp(t), level=level, message=text, name="mcbf"),
                utime,
            )
            self.last_status = status

    def spin(self, lc, seconds: float) -> None:
        """Handles `lc`'s messages for `seconds`, and repeats the scene every REPEAT_S meanwhile."""
        end = time.monotonic() + seconds
        fd = lc.fileno()
        while (left := end - time.monotonic()) > 0:
            ready, _, _ = select.select([fd], [], [], min(left, 0.05))
            if ready:
                lc.handle()
            self._repeat()


@contextlib.contextmanager
def open_servers(bridge: Bridge, host: str = "127.0.0.1", port: int = 8765) -> Iterator[FoxgloveServer]:
    """The bridge's servers, listening until the block ends: the SDK's on an ephemeral port of 127.0.0.1 (its
    clients come through the front), and the front (mcbf.foxglove.server) on HOST:PORT, which offers both
    subprotocols. ValueError, naming the port, when HOST:PORT cannot be listened on."""
    host = check_loopback(host)
    try:
        sdk = foxglove.start_server(name="mcbf", host="127.0.0.1", port=0, context=bridge.context)
    except RuntimeError as e:  # the SDK's own error (FoxgloveError: ...)
        raise ValueError(f"cannot start the foxglove SDK's server on 127.0.0.1: {e}") from None
    front = FoxgloveServer(bridge.ch.all(), sdk.port, name="mcbf")
    try:
        try:
            front.start(host, port)
        except OSError as e:
            why = os.strerror(e.errno) if e.errno else str(e)
            raise ValueError(f"--port {port}: cannot listen on {host}:{port}: {why}") from None
        bridge.front = front
        yield front
    finally:
        bridge.front = None
        front.stop()
        sdk.stop()


def url_of(host: str, port: int) -> str:
    """ws://HOST:PORT, an IPv6 address in brackets."""
    return f"ws://[{host}]:{port}" if ":" in host else f"ws://{host}:{port}"


def serve(
    scenario,
    url: str | None = None,
    host: str = "127.0.0.1",
    port: int = 8765,
    duration: float | None = None,
    scheme: str | None = None,
    announce=print,
) -> dict[str, int]:
    """Runs the bridge until `duration` seconds passed (None: until Ctrl-C); returns the messages
    logged per topic. `announce` gets the line with the server's address once it listens."""
    from mcbf.lcm.connect import open_lcm

    host = check_loopback(host)
    lc = open_lcm(url)
    bridge = Bridge(lc, scenario, foxglove.Context(), scheme=scheme)
    with open_servers(bridge, host, port) as front:
        announce(
            f"mcbf foxglove: {url_of(host, front.port)} (open it in Foxglove: Open connection -> Foxglove "
            f"WebSocket; subprotocols foxglove.sdk.v1 and foxglove.websocket.v1), LCM {url or 'default URL'}"
        )
        try:
            end = None if duration is None else time.monotonic() + duration
            while end is None or time.monotonic() < end:
                bridge.spin(lc, 0.5 if end is None else max(0.0, min(0.5, end - time.monotonic())))
        except KeyboardInterrupt:
            pass
    return bridge.counts
