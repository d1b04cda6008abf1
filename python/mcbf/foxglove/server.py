"""The listening port of the live bridge: one WebSocket server for every Foxglove client, whichever name of
Foxglove's WebSocket protocol it asks for.

The locked foxglove-sdk's server accepts the subprotocol `foxglove.sdk.v1` only: its handshake answers any
other offer with HTTP 400, and it has no option to accept another name. Viewers written before that name
existed (Lichtblick before its 2025 change, PlotJuggler's Foxglove bridge client) offer
`foxglove.websocket.v1`, the subprotocol of the protocol's published specification (ws-protocol,
docs/spec.md), which the SDK's protocol still is under its new name. So the port is this server's
(written with the `websockets` package), and it offers both:

  foxglove.sdk.v1        relayed, message for message in both directions, to the SDK's own server, which
                         listens behind it on an ephemeral port of 127.0.0.1: what a current Foxglove
                         gets is the SDK's, unchanged
  foxglove.websocket.v1  served here from the specification, for the channels it is given: serverInfo (no
                         capabilities), advertise, subscribe and unsubscribe, messageData (binary, opcode 1:
                         subscription id, receive timestamp [ns], payload), and a status message for
                         whatever it does not do

A client offering both gets `foxglove.sdk.v1`; one offering neither gets HTTP 400 naming the two.

The server runs an asyncio loop on a thread of its own; `publish` is called from the bridge's thread and
hands the message over to it. A foxglove.websocket.v1 client that reads too slowly loses its oldest
messages past BACKLOG queued (as the SDK's server drops them for its own clients), never the bridge's
time.
"""

from __future__ import annotations

import asyncio
import base64
import json
import struct
import threading
import time
from collections import deque
from collections.abc import Iterable
from typing import Any, TypeGuard

from websockets.asyncio.client import ClientConnection, connect
from websockets.asyncio.server import Server, ServerConnection, serve
from websockets.exceptions import ConnectionClosed, InvalidHandshake
from websockets.frames import CloseCode
from websockets.typing import Subprotocol

SDK_SUBPROTOCOL = "foxglove.sdk.v1"
SPEC_SUBPROTOCOL = "foxglove.websocket.v1"
#: Offered in this order: a client offering both gets the SDK's.
SUBPROTOCOLS = (SDK_SUBPROTOCOL, SPEC_SUBPROTOCOL)
#: Messages a foxglove.websocket.v1 client may have waiting; past it its oldest is dropped (the SDK's default).
BACKLOG = 1024
#: The binary opcode of messageData, and its header: opcode, subscription id, receive timestamp [ns].
MESSAGE_DATA = 1
_HEADER = struct.Struct("<BIQ")
_INFO, _WARNING, _ERROR = 0, 1, 2
#: Schema encodings whose schema is binary, carried in base64 in an advertisement (the specification's rule).
_BINARY_SCHEMAS = ("protobuf", "flatbuffer")


def advertisement(channel: Any) -> dict[str, Any]:
    """A channel of the foxglove SDK as the specification's Advertise describes it, as the SDK's own server
    advertises it: its id, topic, message encoding, schema name and encoding, and the schema (a
    FileDescriptorSet in base64 for protobuf, the text of a JSON schema)."""
    schema = channel.schema()
    data = bytes(schema.data)
    return {
        "id": int(channel.id()),
        "topic": str(channel.topic()),
        "encoding": str(channel.message_encoding),
        "schemaName": str(schema.name),
        "schemaEncoding": str(schema.encoding),
        "schema": base64.b64encode(data).decode("ascii") if schema.encoding in _BINARY_SCHEMAS else data.decode(),
    }


class _Session:
    """One foxglove.websocket.v1 client: its subscriptions and what waits to be sent to it."""

    def __init__(self, ws: ServerConnection) -> None:
        self.ws = ws
        self.channel_of: dict[int, int] = {}  # subscription id -> channel id
        self.subscription_of: dict[int, int] = {}  # channel id -> subscription id
        self.control: deque[str] = deque()  # serverInfo, advertise, status: never dropped
        self.data: deque[bytes] = deque(maxlen=BACKLOG)
        self.wake = asyncio.Event()

    def say(self, message: dict[str, Any]) -> None:
        self.control.append(json.dumps(message))
        self.wake.set()

    def status(self, level: int, text: str) -> None:
        self.say({"op": "status", "level": level, "message": text})


class FoxgloveServer:
    """Listens on HOST:PORT for Foxglove clients (module docstring): foxglove.sdk.v1 to the SDK's server on
    `sdk_port` of 127.0.0.1, foxglove.websocket.v1 served here with `channels` (foxglove SDK channels)."""

    def __init__(self, channels: Iterable[Any], sdk_port: int, name: str = "mcbf") -> None:
        self.channels = [advertisement(c) for c in channels]
        self._known = {c["id"] for c in self.channels}
        self.name = name
        self.session_id = str(time.time_ns() // 1_000_000)
        self._sdk_url = f"ws://127.0.0.1:{int(sdk_port)}"
        self._sessions: set[_Session] = set()
        self._wanted: frozenset[int] = frozenset()  # channels some foxglove.websocket.v1 client subscribed to
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._server: Server | None = None
        self.port = 0
        #: messageData dropped for foxglove.websocket.v1 clients that read too slowly.
        self.dropped = 0

    # ---- the bridge's side (any thread) ----

    def start(self, host: str, port: int) -> int:
        """Listens (port 0: any free one) and returns the port; OSError when it cannot."""
        loop = asyncio.new_event_loop()
        thread = threading.Thread(target=loop.run_forever, name="mcbf-foxglove-server", daemon=True)
        thread.start()
        try:
            server = asyncio.run_coroutine_threadsafe(self._listen(host, port), loop).result(timeout=30)
        except BaseException:
            loop.call_soon_threadsafe(loop.stop)
            thread.join(timeout=10)
            loop.close()
            raise
        self._loop, self._thread, self._server = loop, thread, server
        self.port = int(next(iter(server.sockets)).getsockname()[1])
        return self.port

    def wants(self, channel_id: int) -> bool:
        """Whether a foxglove.websocket.v1 client is subscribed to the channel (else publish needs no payload)."""
        return channel_id in self._wanted

    def publish(self, channel_id: int, log_time: int, payload: bytes) -> None:
        """A message of the channel, logged at `log_time` [ns], to the foxglove.websocket.v1 clients subscribed
        to it (the SDK's server gets it from its channel)."""
        loop = self._loop
        if loop is not None and channel_id in self._wanted:
            loop.call_soon_threadsafe(self._fan_out, channel_id, min(max(int(log_time), 0), 2**64 - 1), payload)

    def stop(self) -> None:
        """Closes every connection and the port."""
        loop, server, thread = self._loop, self._server, self._thread
        self._loop = self._server = self._thread = None
        if loop is None or server is None or thread is None:
            return

        async def close() -> None:
            server.close()
            await server.wait_closed()

        try:
            asyncio.run_coroutine_threadsafe(close(), loop).result(timeout=15)
        finally:
            loop.call_soon_threadsafe(loop.stop)
            thread.join(timeout=10)
            loop.close()

    # ---- the loop's side ----

    async def _listen(self, host: str, port: int) -> Server:
        return await serve(
            self._connection,
            host,
            port,
            subprotocols=[Subprotocol(s) for s in SUBPROTOCOLS],
            compression=None,  # as the SDK's server: the payloads are small, the cores few
            server_header="mcbf",
        )

    async def _connection(self, ws: ServerConnection) -> None:
        if ws.subprotocol == SDK_SUBPROTOCOL:
            await self._relay(ws)
        else:
            await self._serve_spec(ws)

    async def _relay(self, ws: ServerConnection) -> None:
        try:
            upstream = await connect(
                self._sdk_url,
                subprotocols=[Subprotocol(SDK_SUBPROTOCOL)],
                compression=None,
                max_size=None,
                open_timeout=10,
                ping_interval=None,  # the SDK's server is on this machine; the client's side pings
            )
        except (OSError, InvalidHandshake, TimeoutError) as e:
            await ws.close(CloseCode.INTERNAL_ERROR, f"the SDK's server does not answer: {e}"[:120])
            return
        async with upstream:
            tasks = {asyncio.create_task(_pump(ws, upstream)), asyncio.create_task(_pump(upstream, ws))}
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
            for task in tasks:
                task.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)

    async def _serve_spec(self, ws: ServerConnection) -> None:
        session = _Session(ws)
        session.say({"op": "serverInfo", "name": self.name, "capabilities": [], "sessionId": self.session_id})
        session.say({"op": "advertise", "channels": self.channels})
        self._sessions.add(session)
        sender = asyncio.create_task(_send_loop(session))
        try:
            async for message in ws:
                if isinstance(message, str):
                    self._on_text(session, message)
                else:
                    session.status(
                        _ERROR,
                        "binary client messages (client publish, service calls) are not accepted: "
                        "this server has no clientPublish or services capability",
                    )
        except ConnectionClosed:
            pass
        finally:
            self._sessions.discard(session)
            self._update_wanted()
            sender.cancel()
            await asyncio.gather(sender, return_exceptions=True)

    def _on_text(self, s: _Session, text: str) -> None:
        try:
            msg = json.loads(text)
        except json.JSONDecodeError as e:
            s.status(_ERROR, f"not JSON: {e}")
            return
        op = msg.get("op") if isinstance(msg, dict) else None
        if op == "subscribe":
            self._subscribe(s, msg.get("subscriptions"))
        elif op == "unsubscribe":
            self._unsubscribe(s, msg.get("subscriptionIds"))
        else:
            s.status(
                _ERROR,
                f"op {op!r} is not accepted: this server has no capabilities (subscribe and unsubscribe only)",
            )

    def _subscribe(self, s: _Session, subscriptions: Any) -> None:
        if not isinstance(subscriptions, list):
            s.status(_ERROR, "subscribe: subscriptions must be an array of {id, channelId}")
            return
        for entry in subscriptions:
            sub = entry.get("id") if isinstance(entry, dict) else None
            channel = entry.get("channelId") if isinstance(entry, dict) else None
            if not (_is_uint32(sub) and _is_uint32(channel)):
                s.status(_ERROR, f"subscribe: {json.dumps(entry)}: id and channelId must be unsigned 32-bit integers")
            elif channel not in self._known:
                s.status(_ERROR, f"subscribe: channel {channel} is not advertised; ignoring subscription {sub}")
            elif sub in s.channel_of:
                s.status(_ERROR, f"subscribe: subscription id {sub} is in use; ignoring it")
            elif channel in s.subscription_of:
                s.status(_WARNING, f"subscribe: already subscribed to channel {channel}; ignoring subscription {sub}")
            else:
                s.channel_of[sub] = channel
                s.subscription_of[channel] = sub
        self._update_wanted()

    def _unsubscribe(self, s: _Session, ids: Any) -> None:
        if not isinstance(ids, list):
            s.status(_ERROR, "unsubscribe: subscriptionIds must be an array of subscription ids")
            return
        for sub in ids:
            channel = s.channel_of.pop(sub, None) if _is_uint32(sub) else None
            if channel is None:
                s.status(_WARNING, f"unsubscribe: no subscription {json.dumps(sub)}; ignoring it")
            else:
                del s.subscription_of[channel]
        self._update_wanted()

    def _update_wanted(self) -> None:
        self._wanted = frozenset(c for s in self._sessions for c in s.subscription_of)

    def _fan_out(self, channel_id: int, log_time: int, payload: bytes) -> None:
        for s in self._sessions:
            sub = s.subscription_of.get(channel_id)
            if sub is None:
                continue
            if len(s.data) == BACKLOG:
                self.dropped += 1
            s.data.append(_HEADER.pack(MESSAGE_DATA, sub, log_time) + payload)
            s.wake.set()


def _is_uint32(v: Any) -> TypeGuard[int]:
    return isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**32


async def _send_loop(s: _Session) -> None:
    """Sends what waits for the client, control messages first, in order."""
    try:
        while True:
            await s.wake.wait()
            s.wake.clear()
            while s.control or s.data:
                await s.ws.send(s.control.popleft() if s.control else s.data.popleft())
    except ConnectionClosed:
        pass


async def _pump(src: ServerConnection | ClientConnection, dst: ServerConnection | ClientConnection) -> None:
    """Every message of `src` to `dst`, as it came (text or binary), until either closes."""
    try:
        async for message in src:
            await dst.send(message)
    except ConnectionClosed:
        pass
