"""`mcbf bench`: the benchmark suite — mcbf's control step beside the solvers and the pipeline it replaces.

    mcbf bench [--quick] [--json FILE] [--md FILE] [--exe PATH] [--rt-priority P] [--no-latency]

What runs where:
  * The C++ executable mcbf-bench-step (tools/bench/bench_step.cpp, installed with the package, see
    `find_executable`) simulates turn90 and cluttered, replays the recorded states through
    Controller::step() (>= 100,000 steps per load, 10,000 with --quick, three times to show the
    machine's noise), counts heap allocations inside the timed loop with a malloc/new hook that
    lives only in that process, records the MPC QP and the hard safety QP of each step, and times
    mcbf's solver alone on them. It runs pinned to one core (os.sched_setaffinity) and, as root,
    under SCHED_FIFO 80 (--rt-priority). Each step's look-ahead work (Command::lookahead_samples)
    splits the steps into those without and those with the detour planner's rollouts.
  * This module solves the same recorded instances with DAQP, quadprog, OSQP (one persistent
    workspace, eps_abs = eps_rel = 1e-9, polish) and proxsuite dense (persistent, eps_abs 1e-9),
    reporting each solver's own time where it has one and the Python wall time of the call, and
    the largest difference of its solution from mcbf's.
  * The paper's pipeline in CVXPY (MPC QP, then safety QP, per step) on the same steps: once as a
    parametrised DPP problem compiled once, once rebuilt every step. CVXPY is handed the QP data
    mcbf built (linearisation, condensing and barrier rows are not timed for it), so its figures
    are a lower bound of the paper's per-step cost and the ratios are conservative.
  * The deployed daemon's LCM latency (latency.py): the C++ probe mcbf-latency-probe publishes states
    to a real mcbf-controller in a private network namespace and times the answers, quiet and with
    every core loaded, with the real-time options (--cpu, --rt-priority, --lock-memory) off and on;
    and the same against mcbf-echo, the same transport without the control work: the machine's floor.

The targets (targets()) are ratios to anchors measured in the same run, so that the machine's noise
cancels: the step against the CVXPY pipeline and against its own p50, the QP solvers against DAQP,
the daemon's round trip against the echo's plus its own step.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from mcbf import oracles
from mcbf.executables import find_packaged

# ---------------------------------------------------------------- the C++ executables


def find_executable(name: str = "mcbf-bench-step", exe: str | None = None, env: str = "MCBF_BENCH_STEP") -> Path:
    """The timed loop `name` (mcbf-bench-step, mcbf-soak), built and installed with the package like the
    apps: `exe`, else $`env`, else a C++ build tree named by $MCBF_BUILD_DIR, else beside this
    interpreter (`pip install .` puts it next to `mcbf`), else PATH, else the source tree's build/cpp.
    FileNotFoundError says where it looked."""
    exe = exe or os.environ.get(env)
    if exe:
        path = Path(exe)
        if not path.is_file():
            raise FileNotFoundError(f"{name} executable {exe!r} does not exist")
        return path
    build = [Path(os.environ["MCBF_BUILD_DIR"]) / name] if os.environ.get("MCBF_BUILD_DIR") else []
    source_tree = Path(__file__).resolve().parents[3] / "build" / "cpp" / name
    # The source tree's build after the installed one: a stale tree must not shadow the package.
    try:
        return find_packaged(name, build, f"`pip install .` builds it with the package (or pass --exe / ${env})")
    except FileNotFoundError:
        if source_tree.is_file() and os.access(source_tree, os.X_OK):
            return source_tree
        raise


def scenario_dir() -> Path:
    from mcbf import scenario

    return Path(scenario.SCENARIO_DIR)


def pinned_cpu() -> int | None:
    """The core the timed process is pinned to: the last one this process may use."""
    try:
        return max(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return None


def run_step_bench(
    exe: Path, steps: int, repeats: int, qp_instances: int, qp_passes: int, workdir: Path, rt_priority: int = 0
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Runs mcbf-bench-step pinned to one core (under SCHED_FIFO at `rt_priority` when > 0); returns (its
    summary JSON, the recorded QP instances)."""
    out, qps = workdir / "step.json", workdir / "qps.json"
    cpu = pinned_cpu()
    pre = (lambda: os.sched_setaffinity(0, {cpu})) if cpu is not None else None
    cmd = [
        str(exe),
        "--scenarios",
        str(scenario_dir()),
        "--steps",
        str(steps),
        "--repeats",
        str(repeats),
        "--qp-instances",
        str(qp_instances),
        "--qp-passes",
        str(qp_passes),
        "--json",
        str(out),
        "--qp-out",
        str(qps),
    ]
    if rt_priority > 0:
        cmd += ["--rt-priority", str(rt_priority)]
    subprocess.run(cmd, check=True, preexec_fn=pre)
    summary = json.loads(out.read_text())
    summary["pinned_cpu"] = cpu
    return summary, json.loads(qps.read_text())


# ---------------------------------------------------------------- statistics


def pct(t) -> dict[str, Any]:
    """p50 / p99 / p99.9 / max of a sample (µs or ms, whatever it is in)."""
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return {"p50": float("nan"), "p99": float("nan"), "p999": float("nan"), "max": float("nan"), "n": 0}
    return {
        "p50": float(np.median(t)),
        "p99": float(np.percentile(t, 99)),
        "p999": float(np.percentile(t, 99.9)),
        "max": float(t.max()),
        "n": int(t.size),
    }


def as_arrays(p: dict[str, Any]) -> dict[str, Any]:
    """One instance as float arrays (C as (m, n) even when m = 0)."""
    n = len(p["g"])
    q = {k: np.asarray(p[k], dtype=float) for k in ("H", "g", "lb", "ub", "l", "u")}
    q["C"] = np.asarray(p["C"], dtype=float).reshape(-1, n)
    if "x_mcbf" in p:
        q["x_mcbf"] = np.asarray(p["x_mcbf"], dtype=float)
    return q


def rel_diff(x, ref) -> float:
    """max |x - ref| / max(1, max |ref|): how far a solver's solution is from the reference one."""
    return float(np.abs(np.asarray(x) - ref).max() / max(1.0, np.abs(ref).max()))


# ---------------------------------------------------------------- the other solvers


def _padded(problems: list[dict[str, Any]], big: float = 1e20):
    """Every instance with its rows padded to the largest count (zero rows, free), ±inf -> ±big:
    a persistent workspace needs one sparsity and one row count."""
    n = len(problems[0]["g"])
    m = max(p["C"].shape[0] for p in problems)
    out = []
    for p in problems:
        C = np.zeros((m, n))
        lo, hi = np.full(m, -big), np.full(m, big)
        k = p["C"].shape[0]
        C[:k], lo[:k], hi[:k] = p["C"], np.clip(p["l"], -big, big), np.clip(p["u"], -big, big)
        out.append((C, lo, hi))
    return out


class _quiet_stdout:
    """Sends fd 1 to /dev/null (OSQP's C code prints "Polishing not needed" whatever verbose says)."""

    def __enter__(self):
        sys.stdout.flush()
        self.saved = os.dup(1)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)

    def __exit__(self, *exc):
        os.dup2(self.saved, 1)
        os.close(self.saved)


def solve_daqp(problems: list[dict[str, Any]]) -> dict[str, Any]:
    import daqp

    xs, rep, solve, wall = [], [], [], []
    for p in problems:
        bu = np.clip(np.concatenate([p["ub"], p["u"]]), -1e30, 1e30)
        bl = np.clip(np.concatenate([p["lb"], p["l"]]), -1e30, 1e30)
        sense = np.zeros(len(bu), dtype=np.int32)
        t0 = time.perf_counter()
        x, _, flag, info = daqp.solve(p["H"], p["g"], p["C"], bu, bl, sense)
        wall.append((time.perf_counter() - t0) * 1e6)
        xs.append(x if oracles.daqp_solved(flag) else None)
        rep.append((info["solve_time"] + info["setup_time"]) * 1e6)
        solve.append(info["solve_time"] * 1e6)
    return {
        "x": xs,
        "reported_us": rep,
        "wall_us": wall,
        "solve_only_us": solve,
        "note": "daqp.solve per instance; reported = setup (factorising H, as mcbf's time includes) + solve",
    }


def solve_quadprog(problems: list[dict[str, Any]]) -> dict[str, Any]:
    import quadprog

    xs, wall = [], []
    for p in problems:
        G, a, A, b, meq = oracles.quadprog_form(p)
        t0 = time.perf_counter()
        try:
            x = quadprog.solve_qp(G, a, A, b, meq)[0]
        except ValueError:
            x = None
        wall.append((time.perf_counter() - t0) * 1e6)
        xs.append(x)
    return {"x": xs, "reported_us": None, "wall_us": wall, "note": "reports no time; wall includes the Python call"}


def solve_osqp(problems: list[dict[str, Any]]) -> dict[str, Any]:
    """One OSQP workspace for the whole sequence (warm-started), dense sparsity pattern, updated per instance."""
    import osqp
    import scipy.sparse as sp

    n = len(problems[0]["g"])
    pads = _padded(problems, big=1e30)
    m = pads[0][0].shape[0] + n
    triu = [(i, j) for j in range(n) for i in range(j + 1)]
    P_rows = np.array([i for i, _ in triu])
    P_ptr = np.concatenate([[0], np.cumsum([j + 1 for j in range(n)])])

    def P_data(H):
        return np.array([H[i, j] for i, j in triu])

    def A_full(C):
        return np.vstack([np.eye(n), C])

    A_rows = np.tile(np.arange(m), n)
    A_ptr = np.arange(0, m * n + 1, m)
    p0, (C0, lo0, hi0) = problems[0], pads[0]
    P = sp.csc_matrix((P_data(p0["H"]), P_rows, P_ptr), shape=(n, n))
    A = sp.csc_matrix((A_full(C0).ravel(order="F"), A_rows, A_ptr), shape=(m, n))
    solver = osqp.OSQP()
    opts = dict(eps_abs=1e-9, eps_rel=1e-9, verbose=False, max_iter=100000)
    try:
        solver.setup(
            P, p0["g"], A, np.concatenate([p0["lb"], lo0]), np.concatenate([p0["ub"], hi0]), polishing=True, **opts
        )
    except (TypeError, ValueError):  # OSQP < 1.0 calls it polish
        solver = osqp.OSQP()
        solver.setup(
            P, p0["g"], A, np.concatenate([p0["lb"], lo0]), np.concatenate([p0["ub"], hi0]), polish=True, **opts
        )
    xs: list[np.ndarray | None] = []
    rep: list[float] = []
    wall: list[float] = []
    with _quiet_stdout():
        for p, (C, lo, hi) in zip(problems, pads):
            _osqp_one(solver, p, C, lo, hi, P_data, A_full, xs, rep, wall)
    return {
        "x": xs,
        "reported_us": rep,
        "wall_us": wall,
        "note": "persistent workspace, eps 1e-9, polish; reported = update + solve (includes refactorising KKT)",
    }


def _osqp_one(solver, p, C, lo, hi, P_data, A_full, xs, rep, wall):
    if True:
        t0 = time.perf_counter()
        solver.update(
            q=p["g"],
            l=np.concatenate([p["lb"], lo]),
            u=np.concatenate([p["ub"], hi]),
            Px=P_data(p["H"]),
            Ax=A_full(C).ravel(order="F"),
        )
        try:
            r = solver.solve(raise_error=False)
        except TypeError:  # OSQP < 1.0
            r = solver.solve()
        wall.append((time.perf_counter() - t0) * 1e6)
        ok = oracles.osqp_solved(r.info.status)
        xs.append(np.array(r.x) if ok else None)
        rep.append((r.info.solve_time + getattr(r.info, "update_time", 0.0)) * 1e6)


def solve_proxsuite(problems: list[dict[str, Any]]) -> dict[str, Any]:
    """proxsuite's dense ProxQP, one persistent solver updated per instance, warm-started from the last result."""
    import proxsuite

    n = len(problems[0]["g"])
    pads = _padded(problems)
    m = pads[0][0].shape[0] + n
    qp = proxsuite.proxqp.dense.QP(n, 0, m)
    qp.settings.eps_abs = 1e-9
    qp.settings.eps_rel = 0.0
    qp.settings.verbose = False
    qp.settings.compute_timings = True
    qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
    solved = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
    xs, rep, wall, retries = [], [], [], 0
    for k, (p, (C, lo, hi)) in enumerate(zip(problems, pads)):
        Cf = np.vstack([np.eye(n), C])
        l, u = np.concatenate([p["lb"], lo]), np.concatenate([p["ub"], hi])  # noqa: E741  proxsuite's: l <= C z <= u
        t0 = time.perf_counter()
        if k == 0:
            qp.init(p["H"], p["g"], None, None, Cf, l, u)
        else:
            qp.update(p["H"], p["g"], None, None, Cf, l, u)
        qp.solve()
        reported = qp.results.info.solve_time  # µs
        ok = qp.results.info.status == solved
        if not ok:
            # Warm-started from an unrelated previous result, ProxQP sometimes declares a feasible
            # QP primal infeasible after an iteration or two: retry it once from its default
            # initial guess (both solves are counted).
            retries += 1
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
            qp.update(p["H"], p["g"], None, None, Cf, l, u)
            qp.solve()
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            reported += qp.results.info.solve_time
            ok = qp.results.info.status == solved
        wall.append((time.perf_counter() - t0) * 1e6)
        xs.append(np.array(qp.results.x) if ok else None)
        rep.append(reported)
    return {
        "x": xs,
        "reported_us": rep,
        "wall_us": wall,
        "retries": retries,
        "note": f"dense, persistent, warm-started, eps_abs 1e-9; reported = solve_time; {retries} false "
        "infeasibility verdicts retried cold (both solves counted)",
    }


def mcbf_wall(problems: list[dict[str, Any]]) -> list[float]:
    """mcbf's solver through the Python binding, timed like the others (Python wall time of the call)."""
    from mcbf import _core

    wall = []
    for p in problems:
        kw = {k: p[k] for k in ("H", "g", "lb", "ub", "C", "l", "u")}
        t0 = time.perf_counter()
        _core.solve_qp(**kw)
        wall.append((time.perf_counter() - t0) * 1e6)
    return wall


SOLVERS = {"daqp": solve_daqp, "quadprog": solve_quadprog, "osqp": solve_osqp, "proxsuite": solve_proxsuite}


def compare_solvers(
    problems: list[dict[str, Any]],
    mcbf_us: dict[str, Any] | None = None,
    solvers=SOLVERS,
    with_mcbf_wall: bool = True,
    headline: str = "warm",
) -> dict[str, Any]:
    """Every solver on the same instances: times (solver-reported and wall, µs) and agreement with
    mcbf's solution (x_mcbf of each instance). `mcbf_us`: mcbf's C++ timing from mcbf-bench-step;
    `headline`: the mode the controller uses ("warm": the MPC factorises its new H in every solve;
    "warm_prefactorised": the safety filter's H is constant and factorised once)."""
    out = {}
    if mcbf_us is not None or with_mcbf_wall:
        entry = {}
        if mcbf_us is not None:
            h = mcbf_us[headline]
            entry.update(
                {
                    "p50": h["p50"],
                    "p99": h["p99"],
                    "max": h["max"],
                    "reported": h,
                    "mode": headline,
                    "cold": mcbf_us["cold"],
                    "warm": mcbf_us["warm"],
                    "warm_prefactorised": mcbf_us["warm_prefactorised"],
                }
            )
        if with_mcbf_wall:
            entry["wall"] = pct(mcbf_wall(problems))
        entry["note"] = "C++ steady clock around QpSolver::solve, warm-started in sequence" + (
            "; includes factorising H" if headline == "warm" else "; H factorised once (constant)"
        )
        out["mcbf"] = entry
        if mcbf_us is not None and headline == "warm":
            pf = mcbf_us["warm_prefactorised"]
            out["mcbf_prefactorised"] = {
                "p50": pf["p50"],
                "p99": pf["p99"],
                "max": pf["max"],
                "reported": pf,
                "wall": entry.get("wall", pct([])),
                "agreement_max": 0.0,
                "failed": 0,
                "note": "warm, H factorised outside the timer: the like-for-like of DAQP's solve_time",
            }
    for name, fn in solvers.items():
        try:
            r = fn(problems)
        except ImportError as e:
            out[name] = {"error": f"not installed: {e}"}
            continue
        diffs = [rel_diff(x, p["x_mcbf"]) for x, p in zip(r["x"], problems) if x is not None]
        failed = sum(x is None for x in r["x"])
        rep = pct(r["reported_us"]) if r["reported_us"] is not None else None
        wall = pct(r["wall_us"])
        main = rep if rep is not None else wall
        out[name] = {
            "p50": main["p50"],
            "p99": main["p99"],
            "max": main["max"],
            "reported": rep,
            "wall": wall,
            "agreement_max": max(diffs) if diffs else float("nan"),
            "agreement_p50": float(np.median(diffs)) if diffs else float("nan"),
            "failed": failed,
            "retries": r.get("retries", 0),
            "note": r["note"],
        }
        if "solve_only_us" in r:
            so = pct(r["solve_only_us"])
            out[name + "_solve_only"] = {
                "p50": so["p50"],
                "p99": so["p99"],
                "max": so["max"],
                "reported": so,
                "wall": wall,
                "agreement_max": out[name]["agreement_max"],
                "failed": failed,
                "note": "solve_time alone: H factorised beforehand in its setup (not counted)",
            }
    return out


# ---------------------------------------------------------------- the paper's pipeline in CVXPY


class CvxpyPipeline:
    """Per step: the condensed MPC QP, then the safety QP, as CVXPY problems.

    dpp=True: one problem per QP, written with Parameters (H through its Cholesky factor, which is
    what keeps ½zᵀHz DPP) and compiled once; dpp=False: the problems rebuilt with constants every
    step, as a straightforward CVXPY implementation does. Rows are padded to the largest count."""

    BIG = 1e6  # stands for ±inf in a parameter (CVXPY refuses inf); far beyond every bound here

    def __init__(self, mpc_shape: tuple[int, int], safety_shape: tuple[int, int], dpp: bool, solver: str = "CLARABEL"):
        import cvxpy as cp

        self.cp, self.dpp, self.solver = cp, dpp, solver
        self.shapes = {"mpc": mpc_shape, "safety": safety_shape}
        if dpp:
            self.problems = {k: self._parametrised(*s) for k, s in self.shapes.items()}

    def _parametrised(self, n, m):
        cp = self.cp
        par = {
            "L": cp.Parameter((n, n)),
            "g": cp.Parameter(n),
            "lb": cp.Parameter(n),
            "ub": cp.Parameter(n),
            "C": cp.Parameter((m, n)),
            "l": cp.Parameter(m),
            "u": cp.Parameter(m),
        }
        z = cp.Variable(n)
        prob = cp.Problem(
            cp.Minimize(0.5 * cp.sum_squares(par["L"].T @ z) + par["g"] @ z),
            [z >= par["lb"], z <= par["ub"], par["C"] @ z >= par["l"], par["C"] @ z <= par["u"]],
        )
        assert prob.is_dpp()
        return prob, par, z

    def _data(self, p, kind):
        n, m = self.shapes[kind]
        C, lo, hi = np.zeros((m, n)), np.full(m, -self.BIG), np.full(m, self.BIG)
        k = p["C"].shape[0]
        C[:k], lo[:k], hi[:k] = p["C"], np.clip(p["l"], -self.BIG, self.BIG), np.clip(p["u"], -self.BIG, self.BIG)
        return {
            "L": np.linalg.cholesky(p["H"]),
            "g": p["g"],
            "lb": np.clip(p["lb"], -self.BIG, self.BIG),
            "ub": np.clip(p["ub"], -self.BIG, self.BIG),
            "C": C,
            "l": lo,
            "u": hi,
        }

    def solve(self, p, kind):
        cp = self.cp
        d = self._data(p, kind)
        if self.dpp:
            prob, par, z = self.problems[kind]
            for k, v in d.items():
                par[k].value = v
        else:
            n = len(d["g"])
            z = cp.Variable(n)
            prob = cp.Problem(
                cp.Minimize(0.5 * cp.sum_squares(d["L"].T @ z) + d["g"] @ z),
                [z >= d["lb"], z <= d["ub"], d["C"] @ z >= d["l"], d["C"] @ z <= d["u"]],
            )
        prob.solve(solver=self.solver)
        return None if z.value is None else np.array(z.value)

    def step(self, mpc_p, safety_p):
        """One control step: (MPC solution, safety solution), each None if the solver failed."""
        return self.solve(mpc_p, "mpc"), self.solve(safety_p, "safety")


def time_cvxpy(mpc: list[dict[str, Any]], safety: list[dict[str, Any]], steps: int) -> dict[str, Any]:
    """The paper's pipeline on the first `steps` steps that have both QPs, DPP and rebuilt (ms per step)."""
    by_step = {p["step"]: p for p in safety}
    pairs = [(p, by_step[p["step"]]) for p in mpc if p["step"] in by_step][: steps + 1]
    mshape = (len(mpc[0]["g"]), max(p["C"].shape[0] for p in mpc))
    sshape = (len(safety[0]["g"]), max(p["C"].shape[0] for p in safety))
    out = {
        "steps": max(0, len(pairs) - 1),
        "solver": "CLARABEL",
        "note": "MPC QP + safety QP per step, QP data given by mcbf (linearisation and rows not timed); "
        "the first step (compilation) left out",
    }
    for mode in ("dpp", "rebuilt"):
        pipe = CvxpyPipeline(mshape, sshape, dpp=mode == "dpp")
        times, dm, ds = [], [], []
        for i, (pm, ps) in enumerate(pairs):
            t0 = time.perf_counter()
            xm, xs = pipe.step(pm, ps)
            dt = (time.perf_counter() - t0) * 1e3
            if i == 0:
                continue
            times.append(dt)
            if xm is not None:
                dm.append(rel_diff(xm, pm["x_mcbf"]))
            if xs is not None:
                ds.append(rel_diff(xs, ps["x_mcbf"]))
        out[mode] = {
            **pct(times),
            "agreement_mpc_max": max(dm) if dm else float("nan"),
            "agreement_safety_max": max(ds) if ds else float("nan"),
        }
    return out


# ---------------------------------------------------------------- the suite


def machine() -> str:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"
    )


def default_rt_priority() -> int:
    """SCHED_FIFO priority for the timed loops: 80 where this process may use it (root), else 0."""
    return 80 if hasattr(os, "geteuid") and os.geteuid() == 0 else 0


def run_suite(
    quick: bool = False,
    exe: str | None = None,
    steps: int | None = None,
    cvxpy_steps: int | None = None,
    qp_instances: int | None = None,
    repeats: int = 3,
    log=sys.stderr,
    rt_priority: int | None = None,
    latency: bool = True,
) -> dict[str, Any]:
    """Runs everything; returns the result dictionary (the JSON document)."""
    rt_priority = default_rt_priority() if rt_priority is None else rt_priority
    steps = steps or (10_000 if quick else 100_000)
    cvxpy_steps = cvxpy_steps if cvxpy_steps is not None else (50 if quick else 300)
    qp_instances = qp_instances or (200 if quick else 477)
    path = find_executable("mcbf-bench-step", exe)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="mcbf-bench-") as tmp:
        print(f"mcbf bench: {path.name}: {steps} steps x {repeats} per load, pinned to cpu {pinned_cpu()}", file=log)
        step, qps = run_step_bench(path, steps, repeats, qp_instances, 1 if quick else 5, Path(tmp), rt_priority)
    mpc = [as_arrays(p) | {"step": p["step"]} for p in qps["mpc"]]
    safety = [as_arrays(p) | {"step": p["step"]} for p in qps["safety"]]
    print(f"mcbf bench: {len(mpc)} MPC and {len(safety)} safety QPs on DAQP, quadprog, OSQP, proxsuite", file=log)
    mpc_qp = compare_solvers(mpc, step["qp"]["mpc"]["us"])
    safety_qp = compare_solvers(safety, step["qp"]["safety"]["us"], headline="warm_prefactorised")
    print(f"mcbf bench: CVXPY pipeline, {cvxpy_steps} steps, DPP and rebuilt", file=log)
    cvx = time_cvxpy(mpc, safety, cvxpy_steps) if mpc and safety else {}
    from mcbf.bench import latency as lcm_latency

    lat = lcm_latency.run(quick=quick, log=log) if latency else {"skipped": "not asked for (--no-latency)"}
    load_after = os.getloadavg()

    full = step["full_step"]
    main = full.get("cluttered", next(iter(full.values())))  # the 8-obstacle load is the headline
    us = main["us"]
    full_step = {k: us[k] for k in ("p50", "p99", "p999", "max")}
    sim = {k: v["wall_s"] for k, v in step["sim"].items()}
    rtf = {k: v["duration_s"] / v["wall_s"] for k, v in step["sim"].items()}
    ratios = {}
    for kind, table in (("mpc_qp", mpc_qp), ("safety_qp", safety_qp)):
        m = table["mcbf"]["p50"]
        for name, e in table.items():
            if name != "mcbf" and "p50" in e:
                ratios[f"{kind}_{name}_over_mcbf"] = e["p50"] / m
    for mode in ("dpp", "rebuilt"):
        if mode in cvx:
            ratios[f"cvxpy_{mode}_over_full_step"] = cvx[mode]["p50"] * 1e3 / us["p50"]
    spread = [r["p50"] for r in main["repeats_us"]]
    return {
        "machine": machine(),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "load_average": {"before": list(load_before), "after": list(load_after)},
        "pinned_cpu": step.get("pinned_cpu"),
        "scheduling": step.get("scheduling", "SCHED_OTHER"),
        "quick": quick,
        "full_step_us": full_step,
        "full_step_load": main.get("obstacles"),
        "full_step_by_load": full,
        "full_step_noise": {"repeat_p50_us": spread, "spread_pct": 100 * (max(spread) - min(spread)) / min(spread)},
        "allocations_per_step": int(sum(v["allocations"] for v in full.values())),
        "allocations_counted_steps": int(sum(v["steps"] * step["repeats"] for v in full.values())),
        "mpc_qp_us": mpc_qp,
        "safety_qp_us": safety_qp,
        "qp_instances": {"mpc": len(mpc), "safety": len(safety)},
        "cvxpy_step_ms": cvx,
        "ratios": ratios,
        "sim_s": sim,
        "real_time_factor": rtf,
        "lcm_latency_us": lcm_latency.headline(lat),
        "lcm_latency": lat,
    }


# ---------------------------------------------------------------- the table


def _f(v, digits=2):
    return "—" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f"{v:.{digits}f}"


def markdown(r: dict[str, Any]) -> str:
    """The one table of the suite (Markdown, readable as plain text)."""
    la = r["load_average"]
    L = [
        f"mcbf bench — {r['date']} — {r['machine']}",
        f"load average {la['before'][0]:.2f} before, {la['after'][0]:.2f} after; timed process pinned to cpu "
        f"{r['pinned_cpu']}" + ("; --quick" if r["quick"] else ""),
        "",
    ]
    L[1] += f"; {r.get('scheduling', 'SCHED_OTHER')}"
    L += [
        "| full controller step (µs) | obstacles | steps | p50 | p99 | p99.9 | max | MPC p50 | filter p50 "
        "| of which QP p50 | backup check p50 / p99.9 | allocations | preemptions |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, v in r["full_step_by_load"].items():
        u, qp, bk = v["us"], v.get("filter_qp_us", {}), v.get("backup_us", {})
        L.append(
            f"| {name} | {v['obstacles']} | {v['steps']} x {len(v['repeats_us'])} | {_f(u['p50'])} | {_f(u['p99'])} | "
            f"{_f(u['p999'])} | {_f(u['max'])} | {_f(v['mpc_us']['p50'])} | {_f(v['filter_us']['p50'])} | "
            f"{_f(qp.get('p50'))} | {_f(bk.get('p50'))} / {_f(bk.get('p999'))} | {v['allocations']} | "
            f"{v.get('involuntary_switches', '—')} |"
        )
    split = [(name, v) for name, v in r["full_step_by_load"].items() if "plain_us" in v]
    if split:
        L += [
            "",
            "| the same steps by what they did (µs) | steps without look-ahead: p50 | p99 | p99.9 | max "
            "| with look-ahead: share | p50 | p99 | max | samples per such step | µs per sample |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for name, v in split:
            p, n = v["plain_us"], v["lookahead_steps"]
            total = v["steps"] * len(v["repeats_us"])
            la = v.get("lookahead_us", {})
            L.append(
                f"| {name} | {_f(p['p50'])} | {_f(p['p99'])} | {_f(p['p999'])} | {_f(p['max'])} | "
                f"{100 * n / total:.1f} % | {_f(la.get('p50'))} | {_f(la.get('p99'))} | {_f(la.get('max'))} | "
                f"{v['lookahead_samples'] / n if n else 0:.0f} | {_f(v['us_per_lookahead_sample'], 3)} |"
            )
        resets = [
            f"{name} {v['reset_steps']} steps, p50 {_f(v['after_reset_us']['p50'])} / max "
            f"{_f(v['after_reset_us']['max'])} µs"
            for name, v in split
            if v.get("reset_steps")
        ]
        if resets:
            L += [
                "",
                "the first step after each of the replay's resets (a search of the whole path, no warm start; "
                "once per run on a vehicle) is in neither column: " + "; ".join(resets),
            ]
        L += [
            "",
            "look-ahead: the detour planner's check of the path ahead (every detour.check_period), its "
            "candidates (while searching) and the re-check of a detour being driven: samples along the path, the "
            "one part of the step whose work grows with the distance looked ahead",
        ]
        for name, v in split:
            if v.get("deferred") and "plan_us" in v:
                p = v["plan_us"]
                L += [
                    "",
                    f"{name}: detour.deferred, the look-ahead runs in plan() after the command is out: "
                    f"{v['plan_calls']} calls that did work, p50 {_f(p['p50'])} / p99 {_f(p['p99'])} / max "
                    f"{_f(p['max'])} µs, not part of the step's time above",
                ]
    n = r["full_step_noise"]
    L += [
        "",
        f"noise: p50 of the {r['full_step_load']}-obstacle step in each repeat: "
        + ", ".join(_f(x) for x in n["repeat_p50_us"])
        + f" µs (spread {n['spread_pct']:.1f} %)",
        "",
    ]
    for kind, title in (("mpc_qp_us", "MPC QP"), ("safety_qp_us", "safety QP")):
        k = r["qp_instances"]["mpc" if kind == "mpc_qp_us" else "safety"]
        L += [
            f"| {title} ({k} instances, µs) | p50 | p99 | max | wall p50 | vs mcbf p50 | agreement (max rel.) |",
            "|---|---|---|---|---|---|---|",
        ]
        m = r[kind]["mcbf"]
        for name, e in r[kind].items():
            if "error" in e:
                L.append(f"| {name} | {e['error']} | | | | | |")
                continue
            ratio = "1" if name == "mcbf" else f"{e['p50'] / m['p50']:.1f}x"
            agree = (
                "ref."
                if name.startswith("mcbf")
                else f"{e['agreement_max']:.1e}" + (f" ({e['failed']} failed)" if e["failed"] else "")
            )
            label = name + (" (wall only)" if name != "mcbf" and e.get("reported") is None else "")
            L.append(
                f"| {label} | {_f(e['p50'])} | {_f(e['p99'])} | {_f(e['max'])} | {_f(e['wall']['p50'])} | {ratio} | "
                f"{agree} |"
            )
        L.append("")
    c = r["cvxpy_step_ms"]
    if c:
        L += [
            f"| CVXPY pipeline ({c['steps']} steps, {c['solver']}, ms/step) | p50 | p99 | max | mcbf full step is "
            "faster by | agreement MPC / safety |",
            "|---|---|---|---|---|---|",
        ]
        for mode in ("dpp", "rebuilt"):
            e = c[mode]
            L.append(
                f"| {'parametrised (DPP)' if mode == 'dpp' else 'rebuilt every step'} | {_f(e['p50'])} | "
                f"{_f(e['p99'])} | "
                f"{_f(e['max'])} | {r['ratios'][f'cvxpy_{mode}_over_full_step']:.0f}x | "
                f"{e['agreement_mpc_max']:.1e} / {e['agreement_safety_max']:.1e} |"
            )
        L.append("")
    L += ["| simulation | wall (s) | real-time factor |", "|---|---|---|"]
    for k, v in r["sim_s"].items():
        L.append(f"| {k} | {v:.3f} | {r['real_time_factor'][k]:.0f}x |")
    L.append("")
    L.append(f"heap allocations in {r['allocations_counted_steps']} timed control steps: {r['allocations_per_step']}")
    lat = r.get("lcm_latency", {})
    if "conditions" in lat:
        L += [
            "",
            f"| LCM state → command ({lat['scenario']}, {lat['samples']} states every {lat['interval_us']} µs, "
            "C++ probe, private netns; µs) | p50 | p99 | p99.9 | max | lost | daemon step p50 / p99.9 | steal (ms) |",
            "|---|---|---|---|---|---|---|---|",
        ]
        labels = {
            "default": "daemon, default scheduling",
            "rt": "daemon, SCHED_FIFO + pinned + mlockall",
            "echo_rt": "echo (the floor: no control work), SCHED_FIFO + pinned + mlockall",
        }
        for name, c in lat["conditions"].items():
            q, d = c["latency_us"], c.get("daemon_step_us") or {}
            quiet, kind = name.split("_", 1)
            label = f"{quiet}, {labels.get(kind, kind)}"
            L.append(
                f"| {label} | {_f(q['p50'])} | {_f(q['p99'])} | {_f(q['p999'])} | {_f(q['max'])} | {c['lost']} | "
                f"{_f(d.get('p50'))} / {_f(d.get('p999'))} | {_f(c.get('steal_ms'), 0)} |"
            )
        L += ["", f"loaded: {lat['load']}; the daemon's look-ahead on its planner thread"]
        from mcbf.bench import latency as lcm_latency

        for k, b in lcm_latency.against_floor(lat).items():
            L += [
                f"{k}: daemon p50 {_f(b['p50'])} µs against echo p50 + step p50 + 20 = {_f(b['p50_bound'])} µs; "
                f"p99.9 {_f(b['p999'])} µs against echo p99.9 + 2 × step p99.9 = {_f(b['p999_bound'])} µs"
            ]
    elif "skipped" in lat:
        L += ["", f"LCM latency not measured: {lat['skipped']}"]
    return "\n".join(L) + "\n"


def targets(r: dict[str, Any]) -> list[str]:
    """The performance targets (docs/benchmarks.md), met or missed by how much."""
    out = []
    fs = r["full_step_us"]

    def check(name, value, limit, unit):
        ok = value <= limit
        # By how much a missed target is over: as a ratio, or, for a target of 0 (a margin), in its unit.
        over = f"{value / limit:.2f}x over" if limit > 0 else f"{value - limit:.2f} {unit} over"
        out.append(
            f"{'met   ' if ok else 'MISSED'} {name}: {value:.2f} {unit} (target <= {limit} {unit}"
            + ("" if ok else f", {over}")
            + ")"
        )

    # Every target is a ratio to an anchor measured in the same run: the machine's noise cancels.
    check("full step p99.9 / its own p50, 8 obstacles (look-ahead deferred)", fs["p999"] / fs["p50"], 3.0, "x")
    if "cvxpy_dpp_over_full_step" in r["ratios"]:
        v = r["ratios"]["cvxpy_dpp_over_full_step"]
        out.append(
            ("met    " if v >= 700 else "MISSED ") + f"full step vs parametrised CVXPY (DPP) pipeline: {v:.0f}x faster "
            "(target >= 700x)"
        )
    out.append(
        ("met    " if r["allocations_per_step"] == 0 else "MISSED ") + f"allocations: {r['allocations_per_step']}"
    )
    for kind in ("mpc_qp_us", "safety_qp_us"):
        m = r[kind]
        if "daqp" in m:
            mine = m.get("mcbf_prefactorised", m["mcbf"]) if kind == "safety_qp_us" else m["mcbf"]
            # The safety QP's H is constant, so DAQP's setup there is the per-step work on the rows
            # (M = C R⁻¹, d), which mcbf's prefactorised time includes.
            check(f"{kind[:-3]} mcbf p50 / DAQP (setup + solve) p50", mine["p50"] / m["daqp"]["p50"], 0.5, "x")
    from mcbf.bench import latency as lcm_latency

    for k, b in lcm_latency.against_floor(r.get("lcm_latency", {})).items():
        check(f"LCM round trip p50, {k}: daemon - (echo p50 + step p50 + 20 µs)", b["p50"] - b["p50_bound"], 0.0, "µs")
        check(
            f"LCM round trip p99.9, {k}: daemon - (echo p99.9 + 2 × step p99.9)", b["p999"] - b["p999_bound"], 0.0, "µs"
        )
    return out


def cmd_bench(args) -> int:
    try:
        r = run_suite(
            quick=args.quick,
            exe=args.exe,
            steps=args.steps,
            cvxpy_steps=args.cvxpy_steps,
            qp_instances=args.qp_instances,
            rt_priority=args.rt_priority,
            latency=not args.no_latency,
        )
    except (FileNotFoundError, subprocess.CalledProcessError, RuntimeError) as e:
        print(f"mcbf bench: {e}", file=sys.stderr)
        return 2
    text = markdown(r)
    # The results first: nothing after the measurement may cost them.
    if args.json:
        Path(args.json).write_text(json.dumps(r, indent=1, default=float) + "\n")
    if args.md:
        Path(args.md).write_text(text)
    print(text)
    print("\n".join(targets(r)))
    return 0


def register_cli(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="benchmark suite: control step, QP solvers, CVXPY pipeline",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--quick", action="store_true", help="10,000 steps per load, 50 CVXPY steps (about a minute)")
    p.add_argument("--json", metavar="FILE", help="write the results as JSON")
    p.add_argument("--md", metavar="FILE", help="write the table as Markdown")
    p.add_argument(
        "--exe",
        metavar="PATH",
        help="the mcbf-bench-step executable (default: $MCBF_BENCH_STEP, else the one installed with the package)",
    )
    p.add_argument("--steps", type=int, help="timed control steps per load and repeat (default 100,000)")
    p.add_argument("--cvxpy-steps", type=int, help="steps of the CVXPY pipeline (default 300, 50 with --quick)")
    p.add_argument("--qp-instances", type=int, help="recorded steps whose QPs are compared (default: every step)")
    p.add_argument(
        "--rt-priority",
        type=int,
        help="SCHED_FIFO priority of the timed step loop (default: 80 as root, else 0 = the ordinary scheduler)",
    )
    p.add_argument(
        "--no-latency", action="store_true", help="skip the LCM latency probe (about 90 s, 10 s with --quick)"
    )
    p.set_defaults(func=cmd_bench)
