"""Writes the seed corpora of the fuzzers (tests/fuzz/corpus/), deterministically:

  corpus/scenario/  the shipped scenarios/*.toml, a written-out scenario (every key), and small variants
                    that reach the other models, schemes, gain forms, campaign tables, TOML forms
                    (inline tables, dotted keys, dates, escapes) and typical errors;
  corpus/lcm/       one valid encoded message of each type (several shapes each) and a few malformed
                    ones (truncated, negative or huge counts, bad strings).

Both the libFuzzer harnesses (fuzz_scenario, fuzz_lcm_messages) and the atheris ones (fuzz_scenario.py,
fuzz_lcm.py) start from these. Run from the repository root with a dev build on the path:
    PYTHONPATH=build/dev-NAME/pkg .venv/bin/python tests/fuzz/make_corpus.py
Crash reproducers found later are added by hand under corpus/*/crash-* (see tests/fuzz/README.md).
"""

from __future__ import annotations

import math
import struct
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def scenario_seeds() -> dict[str, str]:
    from mcbf import _core

    seeds = {}
    for p in sorted((ROOT / "scenarios").glob("*.toml")):
        seeds[f"shipped-{p.stem}.toml"] = p.read_text()
    turn90 = (ROOT / "scenarios" / "turn90.toml").read_text()
    seeds["written-turn90.toml"] = _core.scenario_to_toml(_core.parse_scenario(turn90, "turn90.toml"))
    minimal = 'name = "m"\n[reference]\nsegments = [{ line = 10.0 }]\n'
    seeds["minimal.toml"] = minimal
    seeds["ssttr-ecbf.toml"] = (
        'name = "e"\nmodel = "ssttr"\n[reference]\nsegments = [{ line = 20.0 }, { arc_radius = 12.0, turn_deg = -45 }]\n'
        '[safety]\nscheme = "ecbf"\necbf_gains = [1.0, 2.0]\n[[obstacles]]\nx = 10\ny = 1\nradius = 1\n')
    seeds["none-scheme.toml"] = (
        'name = "n"\n[reference]\nstart = [1, 2, 0.5]\nspeed = 2\ninitial_speed = 0\nstop_at_end = false\n'
        'segments = [{ line = 5.0 }]\n[safety]\nscheme = "none"\n[simulation]\nduration = 5\nsubstep = 0.05\n')
    seeds["coefficients.toml"] = (
        'name = "c"\ndescription = "gain form"\n[reference]\ntransition_length = 3.0\n'
        'segments = [{ line = 15.0 }, { arc_radius = 9.0, turn_deg = 90 }]\n'
        '[safety]\ngain_form = "coefficients"\nperiod = 0.1\nstate_limits = true\nstate_limit_gains = [3, 3, 3]\n'
        'slack_weight = 1e5\n[[safety.points]]\nbody = "tractor"\noffset = 0.5\nclearance = 3.0\n'
        '[safety.gains.msttr]\ntractor = [1.0, 3.0, 3.0]\ntrailer = [2.0, 2.0]\n'
        '[mpc]\nhorizon = 5\nts = 0.2\n[mpc.msttr]\nq = [1, 1, 0.5, 0, 0.05, 0.1, 0, 0]\n'
        'p = [1, 1, 0.5, 0, 0.05, 0.1, 0, 0]\nr = [0.01, 0.05, 0.05]\n'
        '[[obstacles]]\nx = 12.0\ny = 0.5\nradius = 1.5\nvx = -0.5\nvy = 0.1\n')
    seeds["vehicle-limits.toml"] = (
        'name = "v"\n[vehicle]\nl1 = 3.0\nl2 = 4.5\ntractor = { ahead = 3, behind = 1, width = 2 }\n'
        '[vehicle.trailer]\nahead = 4\nbehind = 1\nwidth = 3\n[limits]\nv_max = 6\na_max = 1\npsi_max = 0.7\n'
        'delta1_max = 0.6\ndelta2_max = 0.6\njerk_max = 2\nomega1_max = 0.5\nomega2_max = 0.5\n'
        '[initial]\nlateral_offset = -0.5\nheading_offset = 0.1\nlongitudinal_offset = 1\nspeed = 3\npsi = 0.1\n'
        '[reference]\nsegments = [{ line = 25.0 }]\n')
    seeds["campaign.toml"] = (
        minimal + '[[obstacles]]\nx = 5\ny = 0\nradius = 1\n[campaign]\n"obstacles[0].x" = [4.0, 6.0]\n'
        'obstacles.radius = [0.5, 1.5]\n"initial.lateral_offset" = [-1, 1]\n')
    seeds["toml-forms.toml"] = (
        '# comment\nname = \'literal \\ string\'\ndescription = """multi\nline \\u00e9 \\t"""\n'
        'reference.segments = [ { line = 1e1 }, ]\nreference.start = [0x0, 0o0, 0b0]\n'
        'mpc.ts = 2e-1\nsafety.slack_weight = 1_000_000.0\nsimulation.duration = +inf\n'
        'when = 1979-05-27T07:32:00Z\n')
    seeds["errors.toml"] = (
        'name = ""\n[reference]\nsegments = []\n[limits]\nv_max = -1\nunknown_key = nan\n'
        '[[obstacles]]\nx = "a"\n')
    return seeds


def lcm_seeds() -> dict[str, bytes]:
    from mcbf.lcmtypes import command_t, diagnostics_t, obstacle_shapes_t, obstacles_t, state_t, trajectory_t

    seeds = {}
    for model, nx in ((0, 8), (1, 5)):
        m = state_t()
        m.utime, m.seq, m.model, m.nx = 1_000_000, 7, model, nx
        m.x = [0.1 * (i + 1) for i in range(nx)]
        seeds[f"state-{'msttr' if model == 0 else 'ssttr'}.bin"] = m.encode()
    m = state_t()
    m.utime, m.seq, m.model, m.nx, m.x = 5, 1, 0, 3, [math.nan, math.inf, 1.0]
    seeds["state-bad-values.bin"] = m.encode()
    for n in (0, 1, 3):
        m = obstacles_t()
        m.utime, m.count = 2_000_000, n
        m.x = [10.0 + j for j in range(n)]
        m.y = [-1.0 * j for j in range(n)]
        m.radius = [1.0 + 0.5 * j for j in range(n)]
        m.vx = [0.0] * n
        m.vy = [0.25] * n
        m.position_error = [0.05 * j - 0.05 for j in range(n)]  # the first the default (negative), then declared
        m.radius_error = [-1.0] + [0.02] * (n - 1) if n else []
        seeds[f"obstacles-{n}.bin"] = m.encode()
    m = obstacle_shapes_t()  # a box declaring its errors and a wall declaring none
    m.utime, m.count, m.kind = 2_000_000, 2, [1, 3]
    m.x, m.y, m.heading, m.radius = [8.0, 20.0], [1.5, -3.0], [0.3, 0.0], [0.0, 0.15]
    m.vx, m.vy, m.yaw_rate, m.num_vertices, m.total_vertices = [0.5, 0.0], [0.0, 0.0], [0.1, 0.0], [4, 2], 6
    m.vertex_x, m.vertex_y = [1.0, -1.0, -1.0, 1.0, -12.0, 12.0], [0.8, 0.8, -0.8, -0.8, 0.0, 0.0]
    m.position_error, m.radius_error = [0.1, -1.0], [0.05, -1.0]
    seeds["obstacle-shapes-2.bin"] = m.encode()
    for nu in (3, 2):
        m = command_t()
        m.utime, m.state_seq, m.state_utime, m.nu = 3, 7, 1_000_000, nu
        m.u_safe = [0.1] * nu
        m.u_nom = [0.2] * nu
        m.setpoint, m.setpoint_valid, m.period_s = [0.3] * nu, 1, 0.05
        m.status, m.status_text = 2, "relaxed"
        m.valid_until_utime, m.stop_manoeuvre, m.stop_verified = 1_070_000, nu - 2, 1
        seeds[f"command-nu{nu}.bin"] = m.encode()
    m = diagnostics_t()
    m.utime, m.state_seq, m.state_utime = 4, 7, 1_000_000
    m.scenario, m.model, m.scheme = "turn90", "msttr", "multi-cbf"
    m.num_barriers = 3
    m.barrier_names = ["tractor[0]:obstacle[0]", "trailer[0]:obstacle[1]", "psi_max:upper"]
    m.barrier_values = [10.5, 3.25, 0.5]
    m.barrier_margins = [0.0, 1.0, 2.0]
    m.slack, m.controller_status, m.controller_status_text = 0.0, 0, "ok"
    m.mpc_status, m.filter_status, m.mpc_ran, m.guarantee_holds = 0, 0, 1, 1
    m.mpc_iterations, m.filter_iterations = 12, 3
    m.mpc_time_us, m.filter_time_us, m.step_time_us = 80.0, 4.0, 90.0
    m.num_obstacles, m.obstacle_age_s, m.rejected_messages = 2, 0.01, 1
    m.last_rejection, m.fail_safe_commands = "state: size_mismatch", 0
    seeds["diagnostics-3.bin"] = m.encode()
    m.num_barriers, m.barrier_names, m.barrier_values, m.barrier_margins = 0, [], [], []
    m.scenario = m.last_rejection = ""
    seeds["diagnostics-0.bin"] = m.encode()
    for ns, nx in ((3, 8), (1, 5), (0, 8)):
        m = trajectory_t()
        m.utime, m.first_index, m.model, m.nx, m.num_samples = 1_000_000, 20 * ns, 0 if nx == 8 else 1, nx, ns
        m.sample_utime = [1_000_000 + 10_000 * i for i in range(ns)]
        m.x = [[0.01 * (i + k) for k in range(nx)] for i in range(ns)]
        seeds[f"trajectory-{ns}x{nx}.bin"] = m.encode()

    # Malformed: a valid start with a count that lies, a truncated message, a bad string length.
    good = seeds["obstacles-1.bin"]
    seeds["obstacles-count-huge.bin"] = good[:16] + struct.pack(">i", 0x7FFFFFFF) + good[20:]
    seeds["obstacles-count-negative.bin"] = good[:16] + struct.pack(">i", -1) + good[20:]
    seeds["obstacles-count-wraps.bin"] = good[:16] + struct.pack(">i", 0x20000001) + good[20:]
    seeds["state-truncated.bin"] = seeds["state-msttr.bin"][:-3]
    c = seeds["command-nu2.bin"]
    # status_text ("relaxed": length 4, 7 bytes, NUL), then valid_until_utime, stop_manoeuvre, stop_verified.
    at = len(c) - 10 - 8 - 4
    seeds["command-string-len-zero.bin"] = c[:at] + struct.pack(">i", 0) + c[at + 4 :]
    t = seeds["trajectory-1x5.bin"]
    seeds["trajectory-nx0-huge.bin"] = t[:17] + struct.pack(">ii", 0, 0x7FFFFFFF) + t[25:33]
    return seeds


def main() -> int:
    out = HERE / "corpus"
    for name, seeds in (("scenario", scenario_seeds()), ("lcm", lcm_seeds())):
        d = out / name
        d.mkdir(parents=True, exist_ok=True)
        for old in d.glob("seed-*"):
            old.unlink()
        for file, content in seeds.items():
            data = content.encode() if isinstance(content, str) else content
            (d / f"seed-{file}").write_bytes(data)
        print(f"{d.relative_to(ROOT)}: {len(seeds)} seeds, {sum(len(v) for v in seeds.values())} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
