"""atheris harness of LCM message decoding in Python (mcbf.lcm.log over the generated mcbf.lcmtypes).

The input is the payload of one LCM message, as a subscriber or a log delivers it. The contract checked:
  - lcm_log.decode_message(cls, data) returns a message or raises ValueError, for every type (and
    accepts it as at most one type); an accepted message re-encodes to exactly the input bytes;
  - message_problem(role, msg) returns None or a reason, never raises;
  - read_log on an lcm-logger file holding the input on every mcbf channel (and a valid state around
    it) never raises: a malformed event is counted in `undecodable`, everything else decoded.
Anything else raised, a hang (-timeout) or running out of memory (-rss_limit_mb) is a bug.

    .venv/bin/python tests/fuzz/fuzz_lcm.py CORPUS_DIR -atheris_runs=N   (or -max_total_time=S)
    .venv/bin/python tests/fuzz/fuzz_lcm.py FILE...                       (replays the files)
"""

import os
import sys
import tempfile

import atheris

import lcm  # noqa: E402  (not instrumented: only mcbf's code is, atheris's startup stays short)
import numpy  # noqa: F401

with atheris.instrument_imports(include=["mcbf"]):
    from mcbf.lcm import log as lcm_log
    from mcbf.lcmtypes import state_t

_TYPES = lcm_log.lcmtypes()
_DIR = tempfile.mkdtemp(prefix="fuzz_lcm_")
_LOG = os.path.join(_DIR, "fuzz.lcmlog")


def _valid_state() -> bytes:
    m = state_t()
    m.utime, m.seq, m.model, m.nx, m.x = 1, 1, 1, 5, [0.0] * 5
    return m.encode()


_STATE = _valid_state()


def TestOneInput(data: bytes) -> None:
    accepted = []
    for role, cls in _TYPES.items():
        try:
            msg = lcm_log.decode_message(cls, data)
        except ValueError:
            continue
        accepted.append(role)
        if msg.encode() != data:
            raise AssertionError(f"{cls.__name__}: an accepted message does not re-encode to the same bytes")
        why = lcm_log.message_problem(role, msg)
        if why is not None and not isinstance(why, str):
            raise AssertionError(f"message_problem returned {why!r}")
    if len(accepted) > 1:
        raise AssertionError(f"accepted as more than one type: {accepted}")

    log = lcm.EventLog(_LOG, "w", overwrite=True)
    utime = 0
    for channel in lcm_log.CHANNELS.values():
        for payload in (_STATE, data):
            utime += 1
            log.write_event(utime, lcm_log.CHANNELS["state"] if payload is _STATE else channel, payload)
    log.close()
    result = lcm_log.read_log(_LOG)
    decoded = sum(len(v) for v in result.events.values())
    total = 2 * len(lcm_log.CHANNELS)
    if decoded + sum(result.undecodable.values()) != total:
        raise AssertionError(f"read_log: {decoded} decoded + {result.undecodable} undecodable != {total} events")


def main() -> None:
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
