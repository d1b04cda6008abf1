"""Fault logs of the real apps replayed into the monitor (`mcbf monitor --replay`).

Inside one private network namespace (lcm_netns.py: no packet leaves this machine), Debian's
lcm-logger records six short runs of turn90 with `mcbf-plant --mode realtime` and a real
`mcbf-controller`, each with one fault injected by the script at a moment it notes on the logger's
clock (the wall clock, as lcm-logger stamps each event):

- clean: nothing;
- plant_killed: the plant SIGKILLed (the state stream stops);
- controller_restarted: the controller SIGKILLed, then a new one started (it finds states flowing and
  has nothing to count: only its start time in the diagnostics tells it from the first);
- garbage: bytes that are no message on MCBF_OBSTACLES;
- nan_disc: a disc message with x[0] = NaN;
- stale: the obstacles come from the script (the plant's go to a channel nobody reads) and stop.

Each alarm must begin within two control periods of the moment that explains it, and no other alarm
may begin: none at all on the clean log. The moments come from the script and the apps' documented
timeouts, never from the monitor: the kill, the bad message, the first command of the new daemon (its
first message in the log), the last state before the kill plus the controller's --timeout (its
watchdog's fail-safe), the last obstacles' utime plus its --obstacle-timeout. The exit status of
`--fail-on-alarm` says which logs had alarms. `mcbf log` of the restart log reports the gap and the
restart.

The scenario declares a 0.02 s actuation delay ([safety.uncertainty] delay): a realtime mcbf-plant
applies a command at its next sub-step (up to 0.01 s after it arrives), which an exact declaration
would rightly count as uncertainty exceeded.
"""

from __future__ import annotations

import itertools
import json
import math
import sys

import pytest

pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")

from lcm_netns import apps, run_in_netns
from mcbf.lcm.demo import DEBIAN_LCM_LOGGER

pytestmark = pytest.mark.netns

T = 0.2  # turn90's control period [s]
CONTROLLER_TIMEOUT = 0.5  # mcbf-controller --timeout
OBSTACLE_TIMEOUT = 1.0  # mcbf-controller --obstacle-timeout, and the monitor's default

RECORD = r"""
import json, os, signal, subprocess, sys, time
import lcm
from mcbf import scenario as S
from mcbf.lcmtypes import obstacles_t

controller_bin, plant_bin, logger_bin, scenario_path, out, timeout, obstacle_timeout = sys.argv[1:8]
sc = S.load(scenario_path)
lc = lcm.LCM()
heard = []
lc.subscribe("MCBF_COMMAND", lambda channel, data: heard.append(1))
GARBAGE = b"\x01\x02\x03 not an lcm message"

def now_us():  # lcm-logger's clock
    return int(time.time() * 1e6)

def discs(utime, nan=False):
    m = obstacles_t(); m.utime = utime; m.count = len(sc.obstacles)
    m.x = [o.x for o in sc.obstacles]; m.y = [o.y for o in sc.obstacles]; m.radius = [o.radius for o in sc.obstacles]
    m.vx = [o.vx for o in sc.obstacles]; m.vy = [o.vy for o in sc.obstacles]
    m.position_error = [o.position_error for o in sc.obstacles]; m.radius_error = [o.radius_error for o in sc.obstacles]
    if nan:
        m.x[0] = float("nan")
    return m.encode()

class Session:
    def __init__(self, name, perception=False):
        self.perception, self.moments, self.last_sent = perception, {}, None
        self.log = f"{out}/{name}.lcm"
        self.errs = open(f"{out}/{name}.stderr", "w")
        self.logger = subprocess.Popen([logger_bin, "-f", "-q", self.log], stdout=subprocess.DEVNULL, stderr=self.errs)
        while not os.path.exists(self.log):
            time.sleep(0.01)
        time.sleep(0.2)  # its subscription is made right after the file is opened
        self.controller = self.start_controller()
        plant_args = ["--obstacles-channel", "MCBF_PLANT_OBSTACLES"] if perception else []
        self.plant = subprocess.Popen([plant_bin, "--scenario", scenario_path, "--mode", "realtime", *plant_args],
                                      stderr=self.errs)
        self.t0 = time.monotonic()

    def start_controller(self):  # returns once it speaks (its first command)
        while lc.handle_timeout(0) > 0:  # what an earlier session's controller sent is no sign of this one
            pass
        del heard[:]
        proc = subprocess.Popen([controller_bin, "--scenario", scenario_path, "--timeout", timeout,
                                 "--obstacle-timeout", obstacle_timeout], stderr=self.errs)
        deadline = time.monotonic() + 30
        while not heard and time.monotonic() < deadline:
            self.wait(0.02)
        return proc

    def wait(self, seconds):  # spins LCM; the script's perception sends the discs at 10 Hz while on
        end = time.monotonic() + seconds
        while True:
            if self.perception and (self.last_sent is None or time.monotonic() - self.last_sent >= 0.1):
                self.last_sent = time.monotonic()
                self.moments["last_obstacles_utime"] = u = now_us()
                lc.publish("MCBF_OBSTACLES", discs(u))
            left = end - time.monotonic()
            if left <= 0:
                return
            lc.handle_timeout(max(1, int(min(left, 0.02) * 1000)))

    def at(self, t, name, action):  # t: seconds after the plant started
        self.wait(self.t0 + t - time.monotonic())
        self.moments[name] = now_us()
        action()

    def finish(self, extra):
        self.wait(extra)
        self.logger.send_signal(signal.SIGINT)  # first: the log ends with the run still going
        self.logger.wait(10)
        for p in (self.plant, self.controller):
            if p.poll() is None:
                p.terminate()
            p.wait(10)
        self.errs.close()
        return {"log": self.log, "moments": self.moments}

res = {}
s = Session("clean")
res["clean"] = s.finish(2.4)

s = Session("plant_killed")
s.at(1.2, "kill", lambda: s.plant.send_signal(signal.SIGKILL))
res["plant_killed"] = s.finish(1.4)

s = Session("controller_restarted")
s.at(1.6, "kill", lambda: s.controller.send_signal(signal.SIGKILL))
s.controller.wait(5)
def relaunch():
    s.controller = s.start_controller()
s.at(2.4, "relaunch", relaunch)
res["controller_restarted"] = s.finish(1.2)

s = Session("garbage")
s.at(1.2, "garbage", lambda: lc.publish("MCBF_OBSTACLES", GARBAGE))
res["garbage"] = s.finish(1.0)

s = Session("nan_disc")
s.at(1.2, "nan_disc", lambda: lc.publish("MCBF_OBSTACLES", discs(now_us(), nan=True)))
res["nan_disc"] = s.finish(1.0)

s = Session("stale", perception=True)
def stop():
    s.perception = False
s.at(1.0, "stop_perception", stop)
res["stale"] = s.finish(float(obstacle_timeout) + 1.0)
print(json.dumps(res))
"""


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """The six logs and their injected moments [µs, the logger's clock]."""
    from mcbf import scenario as S

    found = apps()
    out = tmp_path_factory.mktemp("fault_logs")
    scenario = out / "turn90_realtime.toml"
    scenario.write_text(S.to_toml(S.load("turn90", {"safety.uncertainty.delay": 0.02})))
    script = out / "record.py"
    script.write_text(RECORD)
    argv = [sys.executable, str(script), str(found["mcbf-controller"]), str(found["mcbf-plant"])]
    argv += [DEBIAN_LCM_LOGGER, str(scenario), str(out), str(CONTROLLER_TIMEOUT), str(OBSTACLE_TIMEOUT)]
    r = run_in_netns(argv, timeout=180)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout.strip().splitlines()[-1])
    res["scenario"] = str(scenario)
    return res


def _events(path):
    import lcm

    log = lcm.EventLog(path, "r")
    try:
        return [(e.timestamp, e.channel, e.data) for e in log]
    finally:
        log.close()


def _moments(name, rec):
    """kind of alarm -> the moment [µs] that must explain it, from the script's notes and the log's own
    events (not the monitor)."""
    m = rec["moments"]
    events = _events(rec["log"])
    if name == "clean":
        return {}
    if name == "plant_killed":
        last_state = max(ts for ts, ch, _ in events if ch == "MCBF_STATE" and ts <= m["kill"])
        return {
            "no state": m["kill"],
            "status stale_state: the guarantee is weakened": last_state + 1e6 * CONTROLLER_TIMEOUT,
        }
    if name == "controller_restarted":
        first_answer = min(ts for ts, ch, _ in events if ch == "MCBF_COMMAND" and ts >= m["relaunch"])
        return {
            "no command answers the states": m["kill"],
            "the controller restarted": first_answer,
        }
    if name in ("garbage", "nan_disc"):
        return {"malformed messages": m[name], "the controller rejected messages": m[name]}
    assert name == "stale"
    stale_from = m["last_obstacles_utime"] + 1e6 * OBSTACLE_TIMEOUT
    return {"stale obstacles": stale_from, "status stale_state: the guarantee is weakened": stale_from}


NAMES = ("clean", "plant_killed", "controller_restarted", "garbage", "nan_disc", "stale")


@pytest.mark.parametrize("name", NAMES)
def test_each_alarm_fires_within_two_periods_of_its_fault(recorded, name, capsys):
    import io

    from mcbf.cli import main
    from mcbf.lcm.monitor import replay

    rec = recorded[name]
    first_event = _events(rec["log"])[0][0]
    snap = replay(rec["log"], out=io.StringIO())
    began: dict[str, float] = {}
    for t, kind, text in snap["transitions"]:
        if text is not None:
            began.setdefault(kind, first_event + t * 1e6)
    want = _moments(name, rec)
    context = json.dumps({"moments": rec["moments"], "transitions": snap["transitions"]}, indent=1)
    assert set(began) == set(want), context  # every expected alarm, and no other
    for kind, moment in want.items():
        late = (began[kind] - moment) / 1e6
        assert 0 <= late <= 2 * T, (kind, late, context)
    assert main(["monitor", "--replay", rec["log"], "--fail-on-alarm"]) == (1 if want else 0)
    err = capsys.readouterr().err
    for kind in want:
        assert f"{kind} (" in err, err
    assert (err == "") == (not want)


def test_mcbf_log_reports_the_restart_and_the_gap_before_it(recorded, tmp_path, capsys):
    """The controller killed and started again: one command gap, ended by the new daemon's first answer,
    as long as the states went unanswered (the kill to the first answer, within a period), and the
    vehicle's distance over it that of its own state messages."""
    from mcbf.cli import main
    from mcbf.lcmtypes import command_t, state_t

    rec = recorded["controller_restarted"]
    events = _events(rec["log"])
    states = [(ts, state_t.decode(d)) for ts, ch, d in events if ch == "MCBF_STATE"]
    answers = [(ts, command_t.decode(d)) for ts, ch, d in events if ch == "MCBF_COMMAND"]
    answers = [(ts, c) for ts, c in answers if c.state_seq >= 0]
    m = rec["moments"]
    assert main(["log", rec["log"], "--scenario", recorded["scenario"], "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "summary.json").read_text())["lcm"]
    assert len(doc["command_gaps"]) == 1, doc["command_gaps"]
    gap = doc["command_gaps"][0]
    assert gap["controller_restarted"] and not gap["until_end"]
    # On the logger's clock: from the kill to the new daemon's first answer.
    unanswered = min(ts for ts, _ in answers if ts >= m["relaunch"]) - m["kill"]
    assert abs(gap["length_s"] - unanswered / 1e6) <= T, (gap, unanswered)
    t0 = states[0][1].utime
    inside = [s for _, s in states if gap["start_s"] - 1e-9 <= (s.utime - t0) / 1e6 <= gap["end_s"] + 1e-9]
    chords = sum(math.dist(a.x[:2], b.x[:2]) for a, b in itertools.pairwise(inside))
    assert chords > 1.0  # the vehicle drove on
    assert chords - 1e-6 <= gap["distance_m"] <= chords * 1.001 + 1e-3, (gap["distance_m"], chords)
    assert gap["speed_start_mps"] == pytest.approx(inside[0].x[2], abs=1e-9)
    assert gap["speed_end_mps"] == pytest.approx(inside[-1].x[2], abs=1e-9)
    assert [r["t_s"] for r in doc["controller_restarts"]] == [gap["end_s"]]
    assert "another daemon answers" in doc["controller_restarts"][0]["why"]  # nothing counted: its start time
    assert [s["controller"] for s in doc["segments"]] == [0, 1]
    assert "the controller restarted at t = " in capsys.readouterr().out
    assert "| yes |" in (tmp_path / "report.md").read_text()
