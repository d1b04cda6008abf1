"""report.md's summary table: a run that ended before its tracking window began (it did not finish,
and was near an obstacle at its end) says "n/a" for its tracking error, not an error over
[t_end, t_end]; a run with a window keeps its numbers and window."""

from __future__ import annotations

import numpy as np

from mcbf import metrics, report
from mcbf.run import Run

DT = 0.1
STATES = ["x1", "y1", "v", "theta", "psi"]


def _run(clearance_at_end: float) -> Run:
    """60 s along y = 0 with one disc; the clearance falls linearly from 20 m to `clearance_at_end`."""
    t = np.arange(0.0, 60.0 + DT / 2, DT)
    k = len(t)
    pose = np.column_stack([t, np.zeros(k), np.zeros(k)])
    clearance = np.repeat(np.linspace(20.0, clearance_at_end, k)[:, None], 2, axis=1)
    x = np.zeros((k, len(STATES)))
    m = len(t[::2])
    return Run(
        scenario="synthetic",
        scheme="multi-cbf",
        model="ssttr",
        state_names=STATES,
        input_names=["a", "delta"],
        barrier_names=[],
        status_names=["ok", "blocked"],
        footprints={"tractor": (4.0, 1.0, 2.0), "trailer": (0.5, 8.0, 2.0)},
        t=t,
        x=x,
        x_ref=x.copy(),
        tractor_pose=pose,
        trailer_pose=pose,
        ref_tractor_pose=pose,
        ref_trailer_pose=pose,
        u_nom=np.zeros((k, 2)),
        u_safe=np.zeros((k, 2)),
        barrier=np.zeros((k, 0)),
        clearance=clearance,
        clearance_per_obstacle=clearance[:, :, None],
        obstacles=np.tile([[[70.0, 0.0, 1.0]]], (k, 1, 1)),
        control_t=t[::2],
        status=np.zeros(m, int),
        relaxed=np.zeros(m, bool),
        step_time_us=np.zeros(m),
        filter_time_us=np.zeros(m),
        mpc_time_us=np.zeros(m),
        qp_iterations=np.zeros((m, 2)),
        state_max=np.full(len(STATES), np.inf),
        input_max=np.full(2, np.inf),
        reference_path=np.column_stack([np.linspace(0, 200, 201), np.zeros(201)]),
        path_length=200.0,
        path_end=(200.0, 0.0),
        reference_speed=1.0,
        finish_distance=2.0,
    )


def _row(table: str, label: str) -> str:
    return next(line for line in table.splitlines() if line.startswith(f"| {label}"))


def _tracking_cell(table: str, row: str) -> str:
    column = next(i for i, cell in enumerate(table.splitlines()[0].split("|")) if "tracking RMSE" in cell)
    return row.split("|")[column].strip()


def test_an_empty_tracking_window_reads_n_a():
    near_at_end = metrics.summary("synthetic", [_run(clearance_at_end=0.5)])
    assert near_at_end["runs"][0]["tracking_rmse_m"]["window_s"] == [60.0, 60.0]
    table = report.summary_table(near_at_end)
    cell = _tracking_cell(table, _row(table, "SSTTR multi-cbf"))
    assert cell.startswith("n/a") and "60.0" not in cell


def test_a_tracking_window_keeps_its_numbers(tmp_path):
    far = metrics.summary("synthetic", [_run(clearance_at_end=10.0)])  # never near: the last 10 s
    table = report.summary_table(far)
    assert _tracking_cell(table, _row(table, "SSTTR multi-cbf")) == "0.000 / 0.000 ([50.0, 60.0])"
    assert table == metrics.table(far)


def test_report_md_says_n_a(tmp_path):
    doc = metrics.summary("synthetic", [_run(clearance_at_end=0.5)])
    text = report.write_report(tmp_path, doc, [], []).read_text()
    assert report.NO_TRACKING in text and "[60.0, 60.0]" not in text
