"""report.md: the summary table and every figure of a run directory."""

from __future__ import annotations

import json
from pathlib import Path

from mcbf import metrics


def write_report(directory: Path, summary_doc: dict, figures: list[Path], animations: list[Path],
                 notes: list[str] | None = None) -> Path:
    directory = Path(directory)
    lines = [f"# mcbf report: {summary_doc['scenario']}", ""]
    if summary_doc.get("source"):
        lines += [f"Source: `{summary_doc['source']}`", ""]
    lines += ["## Summary", "", metrics.table(summary_doc), ""]
    lines += ["Clearance: exact signed distance between each body's rectangle and each obstacle disc on the "
              "plant's sub-step grid (negative = overlap). Relaxed steps: the safety QP was infeasible with the "
              "hard input bounds and used its slack; the barrier guarantee does not hold at those steps. "
              "Finished: the tractor came within the scenario's progress.finish_distance of the path's end; a "
              "run that did not finish names its last status (blocked: held back by the filter without "
              "progress). Blocked: control periods the controller reported blocked. Max speed over the "
              "reference's cruise speed, the tractor's largest distance from the path, and the length it "
              "drove over the path's length say whether it raced or wandered to get there.", ""]
    for note in notes or []:
        lines += [f"- {note}"]
    if notes:
        lines.append("")
    lines += ["## Figures", ""]
    for fig in figures:
        lines += [f"### {fig.stem.replace('_', ' ')}", "", f"![{fig.stem}]({fig.name})", ""]
    if animations:
        lines += ["## Animations", ""]
        for anim in animations:
            lines += [f"- [{anim.name}]({anim.name})" if anim.suffix != ".gif" else f"![{anim.stem}]({anim.name})"]
        lines.append("")
    lines += ["## Raw summary", "", "```json", json.dumps(summary_doc, indent=1), "```", ""]
    path = directory / "report.md"
    path.write_text("\n".join(lines))
    return path
