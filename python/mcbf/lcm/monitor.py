"""`mcbf monitor`: a live text view of the mcbf LCM channels — message rate per channel, the last command's
status, the minimum barrier value and which barrier it is, rejected messages (and why the last one was),
watchdog commands, the declared-uncertainty flags, and the latency from a state's arrival to the arrival
of the command answering it (both seen by this process).

It raises alarms of its own, from what it sees rather than what the controller says: states arriving
and no command answering them (a controller that died or hangs: its last status is no longer news),
a state stream that stopped, a controller that restarted (its counters went back), a measurement the
declared uncertainty cannot explain, and a status in which the guarantee is weakened. Every alarm
that fired is remembered (`fired`), so that a scripted run (`mcbf monitor --duration S
--fail-on-alarm`) can say by its exit status whether any did.
"""

from __future__ import annotations

import math
import select
import sys
import time
from collections import defaultdict, deque
from typing import Any

from mcbf.lcm.log import CHANNELS, decode_message, lcmtypes


class Monitor:
    """Collects statistics of the channels on one LCM instance (any URL, memq:// included)."""

    def __init__(self, lc, channels: dict[str, str] | None = None, window_s: float = 2.0):
        self.lc = lc
        self.channels = {**CHANNELS, **(channels or {})}
        self.types = lcmtypes()
        self.window_s = window_s
        self.arrivals: dict[str, deque[float]] = defaultdict(deque)
        self.totals: dict[str, int] = defaultdict(int)
        self.state_arrival: dict[tuple[int, int], float] = {}
        self.latencies_us: deque[float] = deque(maxlen=2000)
        self.last_status: tuple[str, int] | None = None
        self.last_min_barrier = (math.nan, "")
        self.last_diag = None
        self.undecodable = 0
        self.started = time.monotonic()
        self.last_state_t: float | None = None  # monotonic arrival of the last state
        self.last_command_t: float | None = None  # ... of the last command answering a state
        self.period_s = 0.2  # the controller's, from its commands
        self.restarts = 0
        self.statuses: dict[str, int] = defaultdict(int)  # commands answering states, per status
        self.fired: dict[str, int] = {}  # each kind of alarm seen at the end of a spin, and at how many
        self._counters: tuple[int, int] | None = None  # (rejected, fail-safe) of the last diagnostics
        self.sub = lc.subscribe(".*", self._on_message)

    def _on_message(self, channel: str, data: bytes) -> None:
        now = time.monotonic()
        self.arrivals[channel].append(now)
        self.totals[channel] += 1
        try:
            if channel == self.channels["state"]:
                m = decode_message(self.types["state"], data)
                self.last_state_t = now
                self.state_arrival.setdefault((m.seq, m.utime), now)
                if len(self.state_arrival) > 1000:
                    self.state_arrival.pop(next(iter(self.state_arrival)))
            elif channel == self.channels["command"]:
                m = decode_message(self.types["command"], data)
                self.last_status = (m.status_text, m.state_seq)
                if m.state_seq >= 0:
                    self.last_command_t = now
                    self.statuses[m.status_text] += 1
                if math.isfinite(m.period_s) and m.period_s > 0:
                    self.period_s = m.period_s
                sent = self.state_arrival.pop((m.state_seq, m.state_utime), None)
                if sent is not None:
                    self.latencies_us.append((now - sent) * 1e6)
            elif channel == self.channels["diagnostics"]:
                m = decode_message(self.types["diagnostics"], data)
                counters = (m.rejected_messages, m.fail_safe_commands)
                if self._counters is not None and (counters[0] < self._counters[0] or counters[1] < self._counters[1]):
                    self.restarts += 1  # a daemon's counters only grow: a new one answers now
                self._counters = counters
                self.last_diag = m
                if m.num_barriers:
                    i = min(range(m.num_barriers), key=lambda k: m.barrier_values[k])
                    self.last_min_barrier = (m.barrier_values[i], m.barrier_names[i])
        except ValueError:  # decode_message: any malformed payload (a truncated one too) is a ValueError
            self.undecodable += 1

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        fd = self.lc.fileno()
        while (left := end - time.monotonic()) > 0:
            ready, _, _ = select.select([fd], [], [], min(left, 0.05))
            if ready:
                self.lc.handle()
        for a in self.alarms():  # remembered by kind (the text before its duration), once per spin
            kind = a.split(" for ")[0] if " for " in a else a
            self.fired[kind] = self.fired.get(kind, 0) + 1

    def rates(self) -> dict[str, float]:
        now = time.monotonic()
        out = {}
        for ch, q in self.arrivals.items():
            while q and now - q[0] > self.window_s:
                q.popleft()
            out[ch] = len(q) / min(self.window_s, max(now - self.started, 1e-3))
        return out

    #: A command is overdue this many control periods after the last state it should answer (at least
    #: STALE_MIN_S): a controller that answers within its period never comes near it.
    STALE_PERIODS = 3
    STALE_MIN_S = 0.5
    #: Statuses that raise no alarm: the guarantee holds (ok, backup), or the vehicle is held and says so
    #: (blocked), or nothing has started (waiting).
    QUIET_STATUSES = ("ok", "backup", "blocked", "waiting")

    def alarms(self) -> list[str]:
        """What is wrong, as this process sees it (empty: nothing)."""
        now = time.monotonic()
        out = []
        overdue = max(self.STALE_PERIODS * self.period_s, self.STALE_MIN_S)
        if self.last_state_t is not None and now - self.last_state_t <= overdue:
            since = now - (self.last_command_t if self.last_command_t is not None else self.started)
            if since > overdue:
                out.append(
                    f"no command answers the states for {since:.1f} s (the controller is down or hangs; "
                    f"the last status is {since:.1f} s old)"
                )
        if self.last_state_t is not None and now - self.last_state_t > overdue:
            out.append(f"no state for {now - self.last_state_t:.1f} s (the vehicle or its sensing stopped sending)")
        if self.restarts:
            out.append(f"the controller restarted {self.restarts} time(s) (its counters went back)")
        d = self.last_diag
        if d is not None and d.uncertainty_exceeded:
            out.append("uncertainty exceeded: a measurement the declared uncertainty cannot explain")
        if self.last_status and self.last_status[0] not in self.QUIET_STATUSES:
            out.append(f"status {self.last_status[0]}: the guarantee is weakened")
        return out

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
            "last_rejection": d.last_rejection if d else None,
            "guarantee_holds": bool(d.guarantee_holds) if d else None,
            "uncertainty_exceeded": bool(d.uncertainty_exceeded) if d else None,
            "guarantee_covers_uncertainty": bool(d.guarantee_covers_uncertainty) if d else None,
            "restarts": self.restarts,
            "statuses": dict(self.statuses),
            "alarms": self.alarms(),
        }

    def render(self) -> str:
        s = self.snapshot()
        lines = [f"mcbf monitor  {time.strftime('%H:%M:%S')}  (rates over the last {self.window_s:.0f} s)"]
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
    url: str | None = None, duration: float | None = None, interval: float = 1.0, out=sys.stdout
) -> dict[str, Any]:
    """Prints the view every `interval` seconds until `duration` (None: until Ctrl-C); returns the last
    snapshot, with `fired`: every kind of alarm seen while it ran (empty: none)."""
    from mcbf.lcm.connect import open_lcm

    lc = open_lcm(url)
    mon = Monitor(lc)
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
