#!/usr/bin/env python3
"""Latency over LCM: a state published → the command answering it received, median / p99, printed.

Runs inside a private network namespace made here (`unshare -n`, loopback up, 239.0.0.0/8 routed to it;
UDP multicast as on a vehicle, no packet leaves the machine). A Python client (the PyPI lcm package)
plays the vehicle: for each control step of the scenario's in-process run it publishes the obstacles
and the state and waits for the real mcbf-controller's command; the round trip is timed with
perf_counter in the client. The controller's own step time (from the diagnostics) is printed beside
it, so the transport's share is the difference. Python's publish/receive overhead is included: the
figures are an upper bound on what a C++ client sees.

  .venv/bin/python tools/bench_lcm.py [--scenario turn90] [--repeat 3] [--bin-dir DIR]

The apps are found as mcbf lcm-demo finds them (mcbf.lcm.demo.find_app).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time

URL = "udpm://239.255.76.67:7667?ttl=0"
SETUP = "ip link set lo up && ip route add 239.0.0.0/8 dev lo"


def in_namespace(args) -> dict:
    import lcm
    import numpy as np

    from mcbf import scenario as S
    from mcbf.lcm.demo import find_app
    from mcbf.lcmtypes import command_t, diagnostics_t, obstacles_t, state_t
    from mcbf.simulation import simulate

    path = S.path_of(args.scenario)
    sc = S.load(str(path))
    run = simulate(sc)
    per = int(round((run.control_t[1] - run.control_t[0]) / (run.t[1] - run.t[0]))) if len(run.control_t) > 1 else 1
    states = run.x[::per][: len(run.control_t)]
    controller = subprocess.Popen([str(find_app("mcbf-controller", args.bin_dir)), "--scenario", str(path),
                                   "--quiet", "--timeout", "5"])
    lc = lcm.LCM(URL)
    box = {}
    lc.subscribe("MCBF_COMMAND", lambda ch, d: box.__setitem__("c", (time.perf_counter(), command_t.decode(d))))
    lc.subscribe("MCBF_DIAGNOSTICS", lambda ch, d: box.__setitem__("d", diagnostics_t.decode(d)))
    model = 0 if run.model == "msttr" else 1

    def obstacles(utime):
        m = obstacles_t()
        m.utime, m.count = utime, len(sc.obstacles)
        m.x = [o.x for o in sc.obstacles]
        m.y = [o.y for o in sc.obstacles]
        m.radius = [o.radius for o in sc.obstacles]
        m.vx = [o.vx for o in sc.obstacles]
        m.vy = [o.vy for o in sc.obstacles]
        return m.encode()

    latencies, steps = [], []
    seq = 0
    try:
        time.sleep(0.5)  # the controller subscribes
        for rep in range(args.repeat):
            for k, x in enumerate(states):
                utime = int(round(run.control_t[k] * 1e6)) + rep * 10**9  # a new run: later utime, higher seq
                s = state_t()
                s.utime, s.seq, s.model, s.nx, s.x = utime, seq, model, len(x), list(map(float, x))
                data = s.encode()
                lc.publish("MCBF_OBSTACLES", obstacles(utime))
                box.clear()
                t0 = time.perf_counter()
                lc.publish("MCBF_STATE", data)
                deadline = t0 + 2.0
                while ("c" not in box or box["c"][1].state_seq != seq) and time.perf_counter() < deadline:
                    lc.handle_timeout(100)
                if "c" in box and box["c"][1].state_seq == seq:
                    latencies.append((box["c"][0] - t0) * 1e6)
                    for _ in range(3):  # the diagnostics follow the command
                        if "d" in box and box["d"].state_seq == seq:
                            break
                        lc.handle_timeout(50)
                    if "d" in box and box["d"].state_seq == seq:
                        steps.append(box["d"].step_time_us)
                seq += 1
                time.sleep(0.002)
    finally:
        controller.terminate()
        controller.wait(5)
    lat, st = np.asarray(latencies), np.asarray(steps)
    return {"scenario": sc.name, "samples": int(lat.size), "expected": int(len(states) * args.repeat),
            "latency_p50_us": float(np.median(lat)), "latency_p99_us": float(np.percentile(lat, 99)),
            "latency_max_us": float(lat.max()), "step_p50_us": float(np.median(st)) if st.size else None,
            "step_p99_us": float(np.percentile(st, 99)) if st.size else None}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="turn90")
    p.add_argument("--repeat", type=int, default=3, help="runs of the scenario's states")
    p.add_argument("--bin-dir")
    p.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.inside:
        print(json.dumps(in_namespace(args)))
        return 0
    argv = [sys.executable, os.path.abspath(__file__), "--inside", "--scenario", args.scenario, "--repeat",
            str(args.repeat)] + (["--bin-dir", args.bin_dir] if args.bin_dir else [])
    for prefix in (["unshare", "-n"], ["unshare", "-rn"]):
        r = subprocess.run(prefix + ["sh", "-c", f"{SETUP} && exec {shlex.join(argv)}"], capture_output=True,
                           text=True, env={**os.environ, "LCM_DEFAULT_URL": URL})
        if r.returncode == 0:
            break
        if "unshare" not in r.stderr and "Operation not permitted" not in r.stderr:
            sys.stderr.write(r.stderr)
            return 1
    else:
        print("bench_lcm: cannot make a private network namespace (unshare refused); not running UDP traffic "
              "on this machine's network", file=sys.stderr)
        return 2
    res = json.loads(r.stdout.strip().splitlines()[-1])
    print(f"LCM latency, state published -> command received (UDP multicast on loopback in a private netns, "
          f"Python client, real mcbf-controller), {res['scenario']}: {res['samples']}/{res['expected']} answers")
    print(f"  round trip  median {res['latency_p50_us']:.0f} µs   p99 {res['latency_p99_us']:.0f} µs   "
          f"max {res['latency_max_us']:.0f} µs")
    if res["step_p50_us"] is not None:
        print(f"  of which the controller step  median {res['step_p50_us']:.0f} µs   p99 {res['step_p99_us']:.0f} µs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
