"""`mcbf monitor`: a live text view of the mcbf LCM channels — message rate per channel, the last command's
status, the minimum barrier value and which barrier it is, rejected messages (and why the last one was),
watchdog commands, the declared-uncertainty flags, and the latency from a state's arrival to the arrival
of the command answering it (both seen by this process).

It raises alarms of its own, from what it sees rather than what the controller says: a state that no
command answers (a controller that died or hangs: its last status is no longer news), a state stream
that stopped, a controller that restarted (its counters went back, or it waits for a first state
again), a state stream that restarted (its seq or utime went back), messages it cannot use (not
decodable, or refused by the daemon's own checks), messages the controller says it rejected,
obstacles older than the daemon's obstacle timeout at a state, a measurement the declared
uncertainty cannot explain, and a status in which the guarantee is weakened. Each onset and end of
an alarm is remembered (`fired`: how many times each kind began; `transitions`: when), so that a
scripted run (`mcbf monitor --duration S --fail-on-alarm`) can say by its exit status whether any did.

The same logic reads a recorded log (`replay`, `mcbf monitor --replay LOG`): every event is handed to
the monitor at its receipt time in the log, the clock being the log's own (nothing sleeps), and the
alarms that depend only on time passing (a stream that went silent) are judged at the moment they
become due between two events.
"""

from __future__ import annotations

import math
import select
import sys
import time
from collections import defaultdict, deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mcbf.lcm.log import CHANNELS, decode_message, lcmtypes, message_problem

#: The roles whose messages the monitor decodes and checks (the trajectory is only counted).
_CHECKED = ("state", "command", "diagnostics", "obstacles", "obstacle_shapes")


class Monitor:
    """Collects statistics of the channels on one LCM instance (any URL, memq:// included), or of the
    events handed to `on_message` (lc None: a replay), at the times `clock` says."""

    def __init__(
        self,
        lc=None,
        channels: dict[str, str] | None = None,
        window_s: float = 2.0,
        clock: Callable[[], float] = time.monotonic,
        obstacle_timeout_s: float = 1.0,
    ):
        self.lc = lc
        self.clock = clock
        self.channels = {**CHANNELS, **(channels or {})}
        self.role_of = {channel: role for role, channel in self.channels.items() if role in _CHECKED}
        self.types = lcmtypes()
        self.window_s = window_s
        self.obstacle_timeout_s = obstacle_timeout_s  # the daemon's --obstacle-timeout (0: not judged)
        self.arrivals: dict[str, deque[float]] = defaultdict(deque)
        self.totals: dict[str, int] = defaultdict(int)
        self.state_arrival: dict[tuple[int, int], float] = {}
        self.pending: dict[tuple[int, int], float] = {}  # states no command answered yet, in arrival order
        self.latencies_us: deque[float] = deque(maxlen=2000)
        self.last_status: tuple[str, int] | None = None
        self.last_min_barrier = (math.nan, "")
        self.last_diag = None
        self.undecodable = 0  # messages seen here that cannot be used (malformed, or refused by the checks)
        self.malformed: dict[str, dict[str, int]] = {}  # per channel: why, and how often
        self.last_malformed: tuple[float, str, str] | None = None  # (time, channel, why)
        self.started = clock()
        self.last_state_t: float | None = None  # arrival of the last state
        self.last_command_t: float | None = None  # ... of the last command answering a state
        self.period_s = 0.2  # the controller's, from its commands
        self.restarts = 0
        self.restart_reason = ""
        self.state_restarts = 0
        self.rejected_seen = 0  # messages the controller rejected while this monitor watched
        self.last_rejected: tuple[float, str] | None = None  # (time, the controller's last_rejection)
        self.statuses: dict[str, int] = defaultdict(int)  # commands answering states, per status
        self.stale_obstacles: tuple[str, float] | None = None  # at the last state: channel and age over the limit
        self.fired: dict[str, int] = {}  # each kind of alarm, and how many times it began
        self.transitions: list[tuple[float, str, str | None]] = []  # (time, kind, text; None: it ended)
        self._active: dict[str, str] = {}  # the alarms of the last check, by kind
        self._counters: tuple[int, int] | None = None  # (rejected, fail-safe) of the last diagnostics
        self._daemon: int | None = None  # daemon_start_utime of the last diagnostics
        self._restart_seen = False  # a restart counted from a command, whose daemon has not spoken yet
        self._last_state: tuple[int, int] | None = None  # (seq, utime) of the last state
        self._answered = False  # the controller answered a state since it last said waiting
        self._obstacles_utime: dict[str, int] = {}  # per obstacle channel: utime of its last good message
        self.sub = lc.subscribe(".*", self._on_message) if lc is not None else None

    def on_message(self, channel: str, data: bytes) -> None:
        """One message as LCM delivers it, received now (by `clock`)."""
        self._on_message(channel, data)

    def _malformed(self, now: float, channel: str, why: str) -> None:
        self.undecodable += 1
        reasons = self.malformed.setdefault(channel, {})
        reasons[why] = reasons.get(why, 0) + 1
        self.last_malformed = (now, channel, why)

    def _on_message(self, channel: str, data: bytes) -> None:
        now = self.clock()
        self.arrivals[channel].append(now)
        self.totals[channel] += 1
        role = self.role_of.get(channel)
        if role is None:
            return
        try:  # decode_message: any malformed payload (a truncated one too) is a ValueError
            m = decode_message(self.types[role], data)
            why = message_problem(role, m)  # what the daemon (or the vehicle) would refuse
        except ValueError as e:
            why = str(e)
        if why is not None:
            self._malformed(now, channel, why)
        elif role == "state":
            self._on_state(now, m)
        elif role == "command":
            self._on_command(now, m)
        elif role == "diagnostics":
            self._on_diagnostics(now, m)
        else:
            self._obstacles_utime[channel] = m.utime

    def _on_state(self, now: float, m) -> None:
        key = (m.seq, m.utime)
        if self._last_state is not None and (m.seq < self._last_state[0] or m.utime < self._last_state[1]):
            self.state_restarts += 1  # the vehicle restarted: what it sent before will not be answered
            self.pending.clear()
        self._last_state = key
        self.last_state_t = now
        self.state_arrival.setdefault(key, now)
        if len(self.state_arrival) > 1000:
            self.state_arrival.pop(next(iter(self.state_arrival)))
        self.pending.setdefault(key, now)
        if len(self.pending) > 1000:
            self.pending.pop(next(iter(self.pending)))
        self.stale_obstacles = None
        if self.obstacle_timeout_s > 0:  # as the daemon judges them: message time, at the state's
            for channel, utime in self._obstacles_utime.items():
                age = (m.utime - utime) / 1e6
                if abs(age) > self.obstacle_timeout_s and (
                    self.stale_obstacles is None or abs(age) > abs(self.stale_obstacles[1])
                ):
                    self.stale_obstacles = (channel, age)

    def _on_command(self, now: float, m) -> None:
        self.last_status = (m.status_text, m.state_seq)
        if m.status_text == "waiting" and self._answered:
            # A daemon says waiting only before its first state: a new one answers now.
            self.restarts += 1
            self.restart_reason = "it waits for a first state again"
            self._answered = False
            self._restart_seen = True
        if m.state_seq >= 0:
            self._answered = True
            self.last_command_t = now
            self.statuses[m.status_text] += 1
            key = (m.state_seq, m.state_utime)
            # This state is answered, and so are those before it: the controller has moved on.
            if key in self.pending:
                for k in list(self.pending):
                    del self.pending[k]
                    if k == key:
                        break
            else:
                for k in [k for k in self.pending if k[1] <= m.state_utime]:
                    del self.pending[k]
        if math.isfinite(m.period_s) and m.period_s > 0:
            self.period_s = m.period_s
        sent = self.state_arrival.pop((m.state_seq, m.state_utime), None)
        if sent is not None:
            self.latencies_us.append((now - sent) * 1e6)

    def _on_diagnostics(self, now: float, m) -> None:
        counters = (m.rejected_messages, m.fail_safe_commands)
        grew = 0
        another = self._daemon is not None and m.daemon_start_utime != self._daemon
        self._daemon = m.daemon_start_utime
        if another:
            if not self._restart_seen:  # each daemon says when it started: another one answers now
                self.restarts += 1
                self.restart_reason = "another daemon answers (its start time differs)"
            self._answered = False  # its first waiting, if any, is the same restart
            grew = counters[0]  # the new daemon's rejections, all since it started
        elif self._counters is not None and (counters[0] < self._counters[0] or counters[1] < self._counters[1]):
            self.restarts += 1  # a daemon's counters only grow: a new one answers now
            self.restart_reason = "its counters went back"
            grew = counters[0]  # the new daemon's rejections, all since it started
        elif self._counters is not None:
            grew = counters[0] - self._counters[0]
        if grew > 0:
            self.rejected_seen += grew
            self.last_rejected = (now, m.last_rejection)
        self._counters = counters
        self._restart_seen = False
        self.last_diag = m
        if m.num_barriers:
            i = min(range(m.num_barriers), key=lambda k: m.barrier_values[k])
            self.last_min_barrier = (m.barrier_values[i], m.barrier_names[i])

    #: While spinning, the alarms are judged at most this often [s] (and at the end of each spin).
    CHECK_S = 0.02

    def spin(self, seconds: float) -> None:
        end = self.clock() + seconds
        fd = self.lc.fileno()
        checked = -math.inf
        while (left := end - self.clock()) > 0:
            ready, _, _ = select.select([fd], [], [], min(left, 0.05))
            if ready:
                self.lc.handle()
            if self.clock() - checked >= self.CHECK_S:
                checked = self.clock()
                self.check(checked)
        self.check()

    def rates(self) -> dict[str, float]:
        now = self.clock()
        out = {}
        for ch, q in self.arrivals.items():
            while q and now - q[0] > self.window_s:
                q.popleft()
            out[ch] = len(q) / min(self.window_s, max(now - self.started, 1e-3))
        return out

    #: A state stream is silent after this many control periods without a state, at least MIN_S: a
    #: state half a period late is not yet one; the alarm comes within two periods of the last.
    SILENT_PERIODS = 1.5
    #: A state is unanswered after this many control periods, at least MIN_S: the daemon answers in
    #: well under a millisecond, and the next state is due at one period.
    ANSWER_PERIODS = 0.5
    MIN_S = 0.1
    #: Statuses that raise no alarm: the guarantee holds (ok, backup), or the vehicle is held and says so
    #: (blocked), or nothing has started (waiting).
    QUIET_STATUSES = ("ok", "backup", "blocked", "waiting")

    def limits(self) -> tuple[float, float]:
        """(silent, unanswered): after how long a state stream is silent and a state unanswered [s]."""
        return (
            max(self.SILENT_PERIODS * self.period_s, self.MIN_S),
            max(self.ANSWER_PERIODS * self.period_s, self.MIN_S),
        )

    def _alarms(self, now: float) -> list[tuple[str, str]]:
        """(kind, text) of what is wrong at `now`, as this process sees it."""
        out = []
        silent, unanswered = self.limits()
        if self.last_state_t is not None and now - self.last_state_t > silent:
            out.append(
                (
                    "no state",
                    f"no state for {now - self.last_state_t:.1f} s (the vehicle or its sensing stopped sending)",
                )
            )
        elif self.pending and now - (oldest := next(iter(self.pending.values()))) > unanswered:
            since = now - (self.last_command_t if self.last_command_t is not None else self.started)
            out.append(
                (
                    "no command answers the states",
                    f"no command answers the states for {now - oldest:.1f} s (the controller is down or hangs; "
                    f"the last status is {since:.1f} s old)",
                )
            )
        if self.restarts:
            out.append(
                (
                    "the controller restarted",
                    f"the controller restarted {self.restarts} time(s) ({self.restart_reason})",
                )
            )
        if self.state_restarts:
            out.append(
                (
                    "the state stream restarted",
                    f"the state stream restarted {self.state_restarts} time(s) (its seq or utime went back: the "
                    "vehicle restarted)",
                )
            )
        if self.last_malformed is not None and now - self.last_malformed[0] <= self.window_s:
            _, channel, why = self.last_malformed
            out.append(
                (
                    "malformed messages",
                    f"{self.undecodable} message(s) that cannot be used seen here (the last on {channel}: {why})",
                )
            )
        if self.last_rejected is not None and now - self.last_rejected[0] <= self.window_s:
            out.append(
                (
                    "the controller rejected messages",
                    f"the controller rejected {self.rejected_seen} message(s) while monitored (the last: "
                    f"{self.last_rejected[1] or 'no reason given'})",
                )
            )
        if self.stale_obstacles is not None:
            channel, age = self.stale_obstacles
            out.append(
                (
                    "stale obstacles",
                    f"the obstacles on {channel} were {age:.1f} s old at the last state (limit "
                    f"{self.obstacle_timeout_s:g} s): the controller answers with the fail-safe",
                )
            )
        d = self.last_diag
        if d is not None and d.uncertainty_exceeded:
            text = "uncertainty exceeded: a measurement the declared uncertainty cannot explain"
            out.append((text, text))
        if self.last_status and self.last_status[0] not in self.QUIET_STATUSES:
            text = f"status {self.last_status[0]}: the guarantee is weakened"
            out.append((text, text))
        return out

    def alarms(self) -> list[str]:
        """What is wrong, as this process sees it (empty: nothing)."""
        return [text for _, text in self._alarms(self.clock())]

    def check(self, now: float | None = None) -> list[tuple[float, str, str | None]]:
        """Judges the alarms at `now` (default: the clock) and remembers each onset (`fired`) and end;
        returns the transitions since the last check: (time, kind, text; None when it ended)."""
        now = self.clock() if now is None else now
        active = dict(self._alarms(now))
        changes: list[tuple[float, str, str | None]] = []
        for kind, text in active.items():
            if kind not in self._active:
                self.fired[kind] = self.fired.get(kind, 0) + 1
                changes.append((now, kind, text))
        changes += [(now, kind, None) for kind in self._active if kind not in active]
        self._active = active
        self.transitions += changes
        return changes

    def next_due(self, now: float) -> float | None:
        """The next moment after `now` at which an alarm begins or ends with time alone (no message):
        a stream falling silent, a state left unanswered, a malformed or rejected message aging out."""
        silent, unanswered = self.limits()
        due = []
        if self.last_state_t is not None:
            due.append(self.last_state_t + silent)
        if self.pending:
            due.append(next(iter(self.pending.values())) + unanswered)
        if self.last_malformed is not None:
            due.append(self.last_malformed[0] + self.window_s)
        if self.last_rejected is not None:
            due.append(self.last_rejected[0] + self.window_s)
        later = [d for d in due if d > now]
        return min(later) if later else None

    def snapshot(self) -> dict[str, Any]:
        lat = sorted(self.latencies_us)
        d = self.last_diag
        return {
            "rates_hz": self.rates(),
            "totals": dict(self.totals),
            "last_status": self.last_status[0] if self.last_status else None,
            "last_state_seq": self.last_status[1] if self.last_status else None,
            "min_barrier": self.last_min_barrier[0],
            "min_barrier_name": self.last_min_barrier[1],
            "latency_p50_us": lat[len(lat) // 2] if lat else None,
            "latency_p99_us": lat[min(len(lat) - 1, int(0.99 * len(lat)))] if lat else None,
            "rejected_messages": d.rejected_messages if d else None,
            "fail_safe_commands": d.fail_safe_commands if d else None,
            "step_time_us": d.step_time_us if d else None,
            "undecodable": self.undecodable,
            "malformed": {channel: dict(why) for channel, why in self.malformed.items()},
            "last_rejection": d.last_rejection if d else None,
            "guarantee_holds": bool(d.guarantee_holds) if d else None,
            "uncertainty_exceeded": bool(d.uncertainty_exceeded) if d else None,
            "guarantee_covers_uncertainty": bool(d.guarantee_covers_uncertainty) if d else None,
            "restarts": self.restarts,
            "state_restarts": self.state_restarts,
            "statuses": dict(self.statuses),
            "alarms": self.alarms(),
        }

    def render(self, title: str | None = None) -> str:
        s = self.snapshot()
        title = title or f"mcbf monitor  {time.strftime('%H:%M:%S')}"
        lines = [f"{title}  (rates over the last {self.window_s:.0f} s)"]
        lines += [
            f"  {ch:<22} {s['rates_hz'].get(ch, 0.0):8.1f} Hz  {s['totals'].get(ch, 0):8d} total"
            for ch in sorted(set(s["totals"]) | set(self.channels.values()))
        ]
        fmt = lambda v, f: "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, f)  # noqa: E731
        lines.append(f"  last status: {s['last_status'] or '-'} (state_seq {fmt(s['last_state_seq'], 'd')})")
        lines.append(f"  min barrier: {fmt(s['min_barrier'], '.4g')} {s['min_barrier_name']}")
        lines.append(
            f"  latency state->command: p50 {fmt(s['latency_p50_us'], '.0f')} µs, "
            f"p99 {fmt(s['latency_p99_us'], '.0f')} µs; step {fmt(s['step_time_us'], '.0f')} µs"
        )
        lines.append(
            f"  rejected messages: {fmt(s['rejected_messages'], 'd')}; watchdog fail-safe commands: "
            f"{fmt(s['fail_safe_commands'], 'd')}; undecodable here: {s['undecodable']}"
        )
        if s["last_rejection"]:
            lines.append(f"  last rejection: {s['last_rejection']}")
        flag = lambda v: "-" if v is None else ("yes" if v else "no")  # noqa: E731
        lines.append(
            f"  guarantee holds: {flag(s['guarantee_holds'])}; covers the declared uncertainty: "
            f"{flag(s['guarantee_covers_uncertainty'])}; uncertainty exceeded: {flag(s['uncertainty_exceeded'])}"
        )
        if s["statuses"]:
            lines.append("  answers per status: " + ", ".join(f"{k} {n}" for k, n in sorted(s["statuses"].items())))
        lines += [f"  ALARM: {a}" for a in s["alarms"]]
        return "\n".join(lines)


def monitor(
    url: str | None = None,
    duration: float | None = None,
    interval: float = 1.0,
    out=None,
    obstacle_timeout_s: float = 1.0,
) -> dict[str, Any]:
    """Prints the view every `interval` seconds until `duration` (None: until Ctrl-C) on `out` (default:
    stdout); returns the last snapshot, with `fired`: every kind of alarm that began while it ran, and
    how many times (empty: none)."""
    from mcbf.lcm.connect import open_lcm

    out = sys.stdout if out is None else out

    lc = open_lcm(url)
    mon = Monitor(lc, obstacle_timeout_s=obstacle_timeout_s)
    tty = hasattr(out, "isatty") and out.isatty()
    end = None if duration is None else time.monotonic() + duration
    try:
        while end is None or time.monotonic() < end:
            mon.spin(interval if end is None else max(0.0, min(interval, end - time.monotonic())))
            text = mon.render()
            out.write(("\x1b[H\x1b[J" if tty else "") + text + "\n")
            out.flush()
    except KeyboardInterrupt:
        pass
    snapshot = mon.snapshot()
    snapshot["fired"] = dict(mon.fired)
    return snapshot


class _LogClock:
    """The time of the event being replayed [s]: the log's own clock."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def replay(
    path: str | Path,
    out=None,
    channels: dict[str, str] | None = None,
    obstacle_timeout_s: float = 1.0,
) -> dict[str, Any]:
    """Feeds every event of an lcm-logger file to a Monitor at its receipt time in the log, the clock
    being the log's (nothing sleeps), judging the alarms after each event and at each moment between
    two events when one becomes due. Prints each alarm as it begins and ends, at its log time (s from
    the first event), then the view at the log's end. Returns the last snapshot with `fired` (each kind
    and how many times it began), `transitions` [(t [s from the first event], kind, text or None)],
    `events` and `duration_s`. Raises FileNotFoundError, or ValueError for a file without events.
    `out`: default stdout."""
    import lcm

    out = sys.stdout if out is None else out

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such log file")
    clock = _LogClock()
    mon = Monitor(None, channels, clock=clock, obstacle_timeout_s=obstacle_timeout_s)
    first: float | None = None
    events = 0

    def say(changes: list[tuple[float, str, str | None]]) -> None:
        for t, kind, text in changes:
            when = t - (first or 0.0)
            out.write(f"  {when:9.3f} s  " + (f"ALARM: {text}" if text is not None else f"ended: {kind}") + "\n")

    log = lcm.EventLog(str(path), "r")
    try:
        for ev in log:
            t = ev.timestamp / 1e6
            if first is None:
                first = clock.now = mon.started = t
                out.write(f"mcbf monitor --replay {path} (times from its first event)\n")
            while (due := mon.next_due(clock.now)) is not None and due < t:
                clock.now = due + 1e-6  # just past it: the limits are strict
                say(mon.check())
            clock.now = max(clock.now, t)
            mon.on_message(ev.channel, ev.data)
            events += 1
            say(mon.check())
    finally:
        log.close()
    if first is None:
        raise ValueError(f"{path}: no LCM events (not a log of lcm-logger?)")
    duration = clock.now - first
    out.write(mon.render(f"at the end of the log, {duration:.3f} s after its first event") + "\n")
    fired = dict(mon.fired)
    out.write(
        f"{events} events over {duration:.3f} s: "
        + ("; ".join(f"{k} ({n}×)" for k, n in fired.items()) if fired else "no alarm fired")
        + "\n"
    )
    out.flush()
    snapshot = mon.snapshot()
    snapshot["fired"] = fired
    snapshot["transitions"] = [(t - first, kind, text) for t, kind, text in mon.transitions]
    snapshot["events"] = events
    snapshot["duration_s"] = duration
    return snapshot
