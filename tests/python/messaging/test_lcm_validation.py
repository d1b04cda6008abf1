"""Malformed LCM messages to the real mcbf-controller, inside a private network namespace (see
lcm_netns.py): each is refused as a whole, counted, and named in
diagnostics_t.last_rejection by channel, reason, field, value and expectation; the daemon stays up
and answers the next good state normally.

Run as a script, this file prints the LCM rows of the bad-input table:

    .venv/bin/python tests/python/messaging/test_lcm_validation.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

pytest.importorskip("lcm")
pytest.importorskip("mcbf.lcmtypes")

if __name__ == "__main__":  # run as a script: conftest.py has not put tests/python on sys.path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from lcm_netns import run_controller_script
from mcbf import scenario as scenario_module

pytestmark = pytest.mark.netns  # every test here makes a private network namespace (lcm_netns.py)

# (case, channel, how the bad message is built, words last_rejection must contain)
CASES = [
    # A message that does not decode names the field, from the layout in msgs/*.lcm: state_t is hash 8,
    # utime 8, seq 8, model 1, nx 4 (at byte 25), x 8 × nx; obstacles_t is hash 8, utime 8, count 4.
    (
        "bytes that are no LCM message",
        "state",
        "garbage",
        ["state: decode_failure", "fingerprint 010203206e6f7420 is not that of state_t (byte 0 of 22)"],
    ),
    (
        "state_t cut short by 4 bytes",
        "state",
        "truncated",
        ["state: decode_failure", "x (8 × 8 bytes) needs 64 bytes, 60 left (byte 29 of 89)"],
    ),
    (
        "an SSTTR state (model = 1) to the MSTTR controller",
        "state",
        "model",
        ["model_mismatch", "model = 1", "expected 0 (msttr)"],
    ),
    ("nx = 7 with 7 values", "state", "nx", ["size_mismatch", "nx = 7", "expected 8"]),
    ("x[5] = inf", "state", "inf", ["non_finite", "x[5] (psi) = inf", "finite"]),
    ("utime = -1", "state", "utime", ["negative_utime", "utime = -1", ">= 0"]),
    ("an obstacle with radius 0", "obstacles", "radius", ["obstacles", "radius_not_positive", "radius[0] = 0", "> 0"]),
    ("an obstacle with vx = nan", "obstacles", "nan", ["obstacles", "non_finite", "vx[1] = nan"]),
    (
        "an obstacle declaring position_error = nan",
        "obstacles",
        "position_error",
        ["obstacles: non_finite: position_error[1] = nan: expected a finite number (negative: the default)"],
    ),
    (
        "an obstacle declaring radius_error = inf",
        "obstacles",
        "radius_error",
        ["obstacles: non_finite: radius_error[0] = inf: expected a finite number (negative: the default)"],
    ),
    ("count = 300 (the daemon holds 256)", "obstacles", "count", ["count_out_of_range", "count = 300", "0 to 256"]),
    (
        "count = -1 (hand-encoded)",
        "obstacles",
        "negative_count",
        ["obstacles: decode_failure", "count = -1 < 0 (byte 20 of 20)"],
    ),
    (
        "count = 2^31 - 1 with no arrays (hand-encoded)",
        "obstacles",
        "huge_count",
        ["obstacles: decode_failure", "x, y, radius, vx, vy (2147483647 × 40 bytes) needs 85899345880 bytes, 0 left"],
    ),
]

SCRIPT = r"""
import math
from mcbf.lcm.log import decode_message

cases = json.loads(sys.argv[3])
diags = []
lc.subscribe("MCBF_DIAGNOSTICS", lambda ch, d: diags.append(diagnostics_t.decode(d)))
proc = start_controller("--timeout", "5")

def many(m):
    n = 300
    m.count = n; m.x = [100.0 + i for i in range(n)]; m.y = [50.0] * n
    m.radius = [1.0] * n; m.vx = [0.0] * n; m.vy = [0.0] * n
    m.position_error = [-1.0] * n; m.radius_error = [-1.0] * n
def hand_encoded(count):  # fingerprint, utime, count, and no arrays: what a fuzzer or a broken peer sends
    return obstacles_t._get_packed_fingerprint() + struct.pack(">qi", 0, count)

def bad_message(kind, seq):
    u = seq * 200000
    bad_x = list(x0); bad_x[5] = float("inf")
    return {
        "garbage": ("MCBF_STATE", b"\x01\x02\x03 not an lcm message"),
        "truncated": ("MCBF_STATE", state_bytes(seq, u)[:-4]),
        "model": ("MCBF_STATE", state_bytes(seq, u, model=1, x=x0[:5])),
        "nx": ("MCBF_STATE", state_bytes(seq, u, x=x0[:7])),
        "inf": ("MCBF_STATE", state_bytes(seq, u, x=bad_x)),
        "utime": ("MCBF_STATE", state_bytes(seq, -1)),
        "radius": ("MCBF_OBSTACLES", obstacles_bytes(u, lambda m: m.radius.__setitem__(0, 0.0))),
        "nan": ("MCBF_OBSTACLES", obstacles_bytes(u, lambda m: m.vx.__setitem__(1, float("nan")))),
        "position_error": ("MCBF_OBSTACLES", obstacles_bytes(u, lambda m: m.position_error.__setitem__(1, math.nan))),
        "radius_error": ("MCBF_OBSTACLES", obstacles_bytes(u, lambda m: m.radius_error.__setitem__(0, math.inf))),
        "count": ("MCBF_OBSTACLES", obstacles_bytes(u, many)),
        "negative_count": ("MCBF_OBSTACLES", hand_encoded(-1)),
        "huge_count": ("MCBF_OBSTACLES", hand_encoded(2**31 - 1)),
    }[kind]

t0 = time.monotonic()
while not diags and time.monotonic() - t0 < 10:  # up and subscribed (the watchdog's first command)
    lc.publish("MCBF_OBSTACLES", obstacles_bytes(0)); spin(0.1)
res = {"rejections": {}, "answered": {}, "python_says": {}}
seq = 0
for kind in cases:
    before = diags[-1].rejected_messages if diags else 0
    channel, data = bad_message(kind, seq + 1)
    try:  # what the Python log reader says of the same bytes (its own walk of the layout)
        decode_message(state_t if channel == "MCBF_STATE" else obstacles_t, data)
    except ValueError as e:
        res["python_says"][kind] = str(e)
    lc.publish(channel, data)
    spin(0.05)
    seq += 1
    lc.publish("MCBF_OBSTACLES", obstacles_bytes(seq * 200000))
    lc.publish("MCBF_STATE", state_bytes(seq, seq * 200000))  # a good state: answered, with the diagnostics
    spin(0.15)
    d = [m for m in diags if m.state_seq == seq]
    res["answered"][kind] = bool(d) and d[-1].controller_status_text != "stale_state"
    res["rejections"][kind] = [d[-1].last_rejection, d[-1].rejected_messages - before] if d else None
res["alive"] = proc.poll() is None
finish(proc, res)
"""


def run_cases(tmp_path: Path) -> dict:
    kinds = json.dumps([kind for _, _, kind, _ in CASES])
    return run_controller_script(SCRIPT, tmp_path, scenario_module.path_of("turn90"), kinds)


def test_malformed_messages_are_refused_named_counted_and_survived(tmp_path):
    res = run_cases(tmp_path)
    channel_of = {kind: channel for _, channel, kind, _ in CASES}
    assert res["alive"] and res["exit_status"] == 0, res["stderr"]
    for name, _, kind, words in CASES:
        got = res["rejections"][kind]
        assert got is not None, f"{name}: no answer to the next good state"
        text, counted = got
        assert counted == 1, f"{name}: counted {counted} times"
        missing = [w for w in words if w not in text]
        assert not missing, f"{name}: {text!r} does not name {missing}"
        assert res["answered"][kind], f"{name}: the next good state was not answered normally"
        if kind in res["python_says"]:  # the C++ daemon and the Python log reader walk the layout apart
            assert text == f"{channel_of[kind]}: decode_failure: {res['python_says'][kind]}", name
    assert set(res["python_says"]) == {"garbage", "truncated", "negative_count", "huge_count"}
    assert "rejected a message on the state channel (decode_failure" in res["stderr"]


if __name__ == "__main__":
    import tempfile

    res = run_cases(Path(tempfile.mkdtemp()))
    print("| where | bad input | message (diagnostics_t.last_rejection) |\n|---|---|---|")
    for name, channel, kind, _ in CASES:
        got = res["rejections"][kind]
        print(f"| LCM {channel} channel | {name} | `{got[0] if got else 'no answer'}` |")
