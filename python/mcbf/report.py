"""report.md: what happened in each run (mcbf.narrative), the scenario's own account of why it is
built as it is, the summary table and every figure of a run directory."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mcbf import metrics, narrative
from mcbf.run import Run


def write_report(
    directory: Path,
    summary_doc: dict[str, Any],
    figures: list[Path],
    animations: list[Path],
    notes: list[str] | None = None,
    runs: list[Any] | None = None,
) -> Path:
    """`runs` (the Runs of summary_doc) give the narrative and the scenario's description."""
    directory = Path(directory)
    lines = [f"# mcbf report: {summary_doc['scenario']}", ""]
    if summary_doc.get("source"):
        lines += [f"Source: `{summary_doc['source']}`", ""]
    if runs:
        lines += ["## What happened", ""]
        for run in runs:
            lines += [f"**{run.label}.** " + " ".join(narrative.facts(run)), "", narrative.covering_line(run), ""]
        lines += _scenario_section(runs[0])
    lines += ["## Summary", "", summary_table(summary_doc), ""]
    lines += [
        "Clearance: exact signed distance between each body's rectangle and each obstacle (its true shape: "
        "a disc, box, wall or polygon) on the plant's sub-step grid (negative = overlap). Relaxed steps: "
        "the safety QP was infeasible with the hard input bounds and used its slack; the barrier "
        "guarantee does not hold at those steps. "
        "Finished: the tractor came within the scenario's progress.finish_distance of the path's end; a "
        "run that did not finish names its last status (blocked: held back by the filter without "
        "progress). Blocked: control periods the controller reported blocked. Max speed over the "
        "reference's cruise speed, the tractor's largest distance from the path, and the length it "
        "drove over the path's length say whether it raced or wandered to get there. Tracking RMSE: the "
        f"distance to the reference from {metrics.SETTLE_S:g} s after either body was last within "
        f"{metrics.NEAR_M:g} m of an obstacle to the end; n/a when the run ended before that.",
        "",
    ]
    for note in notes or []:
        lines += [f"- {note}"]
    if notes:
        lines.append("")
    for run in runs or []:  # a run rebuilt from an LCM log: its command gaps and controller restarts
        lines += narrative.gap_section(run)
    lines += ["## Figures", ""]
    for fig in figures:
        lines += [f"### {fig.stem.replace('_', ' ')}", "", f"![{fig.stem}]({fig.name})", ""]
    if animations:
        lines += ["## Animations", ""]
        for anim in animations:
            lines += [f"- [{anim.name}]({anim.name})" if anim.suffix != ".gif" else f"![{anim.stem}]({anim.name})"]
        lines.append("")
    lines += ["Every number above and more: [summary.json](summary.json).", ""]
    path = directory / "report.md"
    path.write_text("\n".join(lines))
    return path


def empty_tracking_window(run_summary: dict[str, Any]) -> bool:
    """Whether a run's tracking window is empty: it ended sooner than metrics.SETTLE_S after it was last
    near an obstacle (it did not finish, say), so there was no settled stretch to score."""
    t0, t1 = run_summary["tracking_rmse_m"]["window_s"]
    return not t1 > t0


#: The tracking cell of a run with an empty tracking window.
NO_TRACKING = "n/a (no settled stretch after the obstacles)"


def summary_table(summary_doc: dict[str, Any]) -> str:
    """metrics.table, with "n/a" in the tracking column of each run whose tracking window is empty
    instead of an error over [t_end, t_end]."""
    lines = metrics.table(summary_doc).splitlines()
    column = next(i for i, cell in enumerate(lines[0].split("|")) if "tracking RMSE" in cell)
    rows = iter(summary_doc["runs"])
    for n, line in enumerate(lines[2:], start=2):
        if empty_tracking_window(next(rows)):
            cells = line.split("|")
            cells[column] = f" {NO_TRACKING} "
            lines[n] = "|".join(cells)
    return "\n".join(lines)


def _scenario_section(run: Run) -> list[str]:
    """The scenario's description and the leading comment block of its file, when it can be read."""
    from mcbf import scenario as scenario_module

    source = run.meta.get("source") or run.scenario
    try:
        sc = scenario_module.load(source)
        why = scenario_module.rationale(source)
    except (OSError, ValueError):  # a run saved elsewhere whose scenario file is gone: say so
        return ["## The scenario", "", f"`{source}` cannot be read here: its description is not available.", ""]
    lines = ["## The scenario", ""]
    if sc.description:
        lines += [f"{sc.name}: {sc.description}.", ""]
    lines += [narrative.obstacles_line(run), ""]
    if why:
        lines += ["Why it is built as it is (the comments at the top of its file):", "", "```text", why, "```", ""]
    return lines
