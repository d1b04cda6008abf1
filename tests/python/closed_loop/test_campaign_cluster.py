"""Campaigns on a running dask cluster, started with the very commands of docs/campaigns.md (read from
it, on 127.0.0.1 and free ports): a worker killed mid-run loses no variation and the document equals
the local run's; progress shows as lines on a stderr that is not a terminal (and as a bar on one); no
worker, and no scheduler, are one line each naming the address and the fix.

Small campaigns (24 variations of turn90 and less): the whole file takes about 40 s on 2 cores.
"""

import contextlib
import fcntl
import json
import os
import re
import shlex
import signal
import socket
import struct
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from mcbf import campaign

DOCS = Path(__file__).resolve().parents[3] / "docs" / "campaigns.md"
BIN = Path(sys.executable).parent
N = 24
SEED = 11
PROGRESS = re.compile(r"^campaign turn90: (\d+)/(\d+) variations \((\d+) %\) in [\d.]+ s")

pytestmark = pytest.mark.slow


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _documented(program):
    """The command line of docs/campaigns.md's shell blocks that starts with `program` (one, however
    often it is shown), its default port 8786 to be replaced."""
    text = DOCS.read_text(encoding="utf-8")
    lines = set()
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.DOTALL):
        for line in block.splitlines():
            line = line.split("#", 1)[0].strip().removesuffix("&").strip()
            if line.startswith(program + " "):
                lines.add(line)
    assert len(lines) == 1, f"{DOCS.name} should show one `{program}` command, shows {sorted(lines)}"
    return lines.pop()


def _start(command, port, log):
    argv = shlex.split(command.replace("8786", str(port)))
    argv[0] = str(BIN / argv[0])  # dask, from this environment
    with open(log, "w") as out:
        return subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc):
    """Ends a process started by _start and its children (its own session), by its id."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _wait_for(path, text, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return path.read_text(errors="replace")
        time.sleep(0.1)
    raise AssertionError(f"{text!r} not in {path} after {timeout} s:\n{path.read_text(errors='replace')}")


@contextlib.contextmanager
def _cluster(tmp_path, workers):
    """A scheduler and `workers` workers, each started with the documented command; yields (address,
    scheduler log, worker processes)."""
    port = _free_port()
    procs = []
    try:
        procs.append(_start(_documented("dask scheduler"), port, tmp_path / "scheduler.log"))
        log = _wait_for(tmp_path / "scheduler.log", "Scheduler at:")
        procs += [_start(_documented("dask worker"), port, tmp_path / f"worker{i}.log") for i in range(workers)]
        yield f"tcp://127.0.0.1:{port}", log, procs[1:]
    finally:
        for proc in procs:
            _stop(proc)


def _mcbf(*args):
    return [str(BIN / "mcbf"), *map(str, args)]


def _one_line_error(argv, timeout):
    started = time.monotonic()
    done = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, check=False)
    return done.returncode, done.stderr, time.monotonic() - started


def test_a_campaign_on_a_scheduler_and_two_workers_loses_no_run_to_a_killed_worker(tmp_path):
    with _cluster(tmp_path, workers=2) as (address, scheduler_log, workers):
        # Everything on the loopback interface, the HTTP server (health, metrics) included.
        assert f"Scheduler at:     {address}" in scheduler_log
        assert re.search(r"dashboard at:\s+http://127\.0\.0\.1:\d+", scheduler_log), scheduler_log
        # The local reference, in this process, while the workers start.
        local = campaign.run_campaign(
            "turn90", n=N, seed=SEED, workers=1, out=tmp_path / "local", worst=3, histograms=False, show_progress=False
        )
        out = tmp_path / "cluster"
        argv = _mcbf(
            "campaign", "turn90", "--n", N, "--seed", SEED, "--cluster", address, "--workers", 2, "--wait", 60,
            "--batch", 1, "--worst", 3, "--out", out,
        )  # fmt: skip
        with open(tmp_path / "stdout.txt", "w") as stdout:
            proc = subprocess.Popen(argv, stdout=stdout, stderr=subprocess.PIPE, text=True)
        lines = []
        quarter = threading.Event()

        def read():
            assert proc.stderr is not None
            for line in proc.stderr:
                lines.append(line.rstrip("\n"))
                m = PROGRESS.match(line)
                if m and int(m.group(1)) >= N // 4:
                    quarter.set()
            quarter.set()

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        assert quarter.wait(timeout=120), lines
        running = proc.poll() is None
        os.killpg(workers[0].pid, signal.SIGKILL)  # the worker and its nanny: a machine lost
        workers[0].wait()
        code = proc.wait(timeout=180)
        reader.join(timeout=10)
        for name in ("worker0.log", "worker1.log"):
            log = (tmp_path / name).read_text()
            assert re.search(r"Listening to:\s+tcp://127\.0\.0\.1:", log), log
            assert re.search(r"dashboard at:\s+127\.0\.0\.1:", log), log

    err = "\n".join(lines)
    assert code == 0, err
    assert running, f"the campaign had ended before the worker was killed:\n{err}"
    assert "Traceback" not in err
    assert (
        lines[0]
        == f"campaign turn90: {N} variations x 3 schemes in {N} tasks on dask cluster {address}: 2 workers, 2 threads"
    )
    assert "campaign turn90: 1 worker left, 1 remain; their tasks run again elsewhere" in lines, err
    # A line each time another 5 % are done: more than one, fewer than one per variation here.
    progress = [(int(m.group(1)), int(m.group(3))) for m in map(PROGRESS.match, lines) if m]
    done = [d for d, _ in progress]
    percent = [p for _, p in progress]
    assert done == sorted(set(done)) and done[-1] == N and percent[-1] == 100, err
    assert 100 // campaign.execution.PROGRESS_STEP_PERCENT * 3 // 4 <= len(progress) < N, err
    assert all(b - a <= 2 * campaign.execution.PROGRESS_STEP_PERCENT for a, b in zip([0, *percent], percent)), err

    # Every variation ran; the document and the per-variation numbers are the local run's, bit for bit.
    doc = json.loads((out / "campaign.json").read_text())
    assert doc["errors"] == [] and all(s["runs"] == N and s["failed_runs"] == 0 for s in doc["schemes"].values())
    want = json.loads(json.dumps(campaign.strip_timing(local)))
    got = campaign.strip_timing(doc)
    assert len(got["outputs"]["histograms"]) == 4
    got["outputs"]["histograms"] = want["outputs"]["histograms"]  # not drawn locally
    assert got == want
    with np.load(tmp_path / "local" / "variations.npz") as a, np.load(out / "variations.npz") as b:
        assert sorted(a.files) == sorted(b.files)
        for key in a.files:
            if not key.startswith("timing_"):
                assert np.array_equal(a[key], b[key], equal_nan=a[key].dtype.kind == "f"), key
    local_worst = {p.name: p.read_text() for p in (tmp_path / "local" / "worst").glob("*.toml")}
    assert local_worst and local_worst == {p.name: p.read_text() for p in (out / "worst").glob("*.toml")}


def test_a_scheduler_without_workers_is_one_line_naming_the_address_and_the_fix(tmp_path):
    with _cluster(tmp_path, workers=0) as (address, _, _):
        argv = _mcbf("campaign", "turn90", "--n", 2, "--cluster", address, "--wait", 2, "--out", tmp_path / "out")
        code, err, elapsed = _one_line_error(argv, timeout=60)
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"mcbf campaign: --cluster {address}: no worker joined the scheduler within 2 s; "), err
    assert f"start workers with `dask worker {address} --nthreads 1 --host 127.0.0.1" in err, err
    assert "--wait SECONDS" in err and elapsed < 30, (err, elapsed)
    assert not (tmp_path / "out" / "campaign.json").exists()


@pytest.mark.parametrize("listener", ["none", "silent"])
def test_an_unreachable_scheduler_is_one_line_naming_the_address_and_the_fix(listener, tmp_path):
    """Nothing on the port (connection refused), or something that accepts and never answers (where
    dask alone waits for ever)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        if listener == "silent":
            s.listen()  # the kernel accepts; nobody reads or answers
        else:
            s.close()
        address = f"tcp://127.0.0.1:{port}"
        argv = _mcbf("campaign", "turn90", "--n", 2, "--cluster", address, "--wait", 2, "--out", tmp_path / "out")
        code, err, elapsed = _one_line_error(argv, timeout=60)
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"mcbf campaign: --cluster {address}: "), err
    why = "connection refused" if listener == "none" else "something accepts connections there but no dask scheduler"
    assert why in err, err
    assert f"start one with `dask scheduler --host 127.0.0.1 --port {port} " in err, err
    assert elapsed < 30, elapsed


def test_progress_is_a_bar_on_a_terminal_lines_elsewhere_and_nothing_when_quiet(tmp_path, capsys):
    code = "from mcbf import campaign; campaign.run_campaign('turn90', n=2, workers=1, batch=1, histograms=False)"
    leader, follower = os.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))
    with subprocess.Popen([sys.executable, "-c", code], stderr=follower, stdout=subprocess.DEVNULL) as proc:
        os.close(follower)
        tty = b""
        with contextlib.suppress(OSError):  # EIO once the child has closed its end
            while chunk := os.read(leader, 4096):
                tty += chunk
    os.close(leader)
    assert proc.returncode == 0
    assert b"\rcampaign: 2 variations in 2 tasks: 100%" in tty and b"variations (" not in tty, tty

    campaign.run_campaign("turn90", n=2, workers=1, batch=1, histograms=False)  # capsys: not a terminal
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "campaign turn90: 2 variations x 3 schemes in 2 tasks on in-process", lines
    assert [m.group(1, 3) if (m := PROGRESS.match(line)) else line for line in lines[1:]] == [("1", "50"), ("2", "100")]
    campaign.run_campaign("turn90", n=2, workers=1, histograms=False, show_progress=False)
    assert capsys.readouterr().err == ""
