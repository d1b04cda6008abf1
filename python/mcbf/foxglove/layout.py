"""The Foxglove layout that opens mcbf's topics (mcbf.foxglove.topics) in panels, built with
foxglove.layouts: the 3D scene from above following the tractor; obstacle barriers per body [m²] and
state limits per unit; clearances; each input nominal against safe with its bounds; the status over
time; step times; the event log.

The barrier plots take every barrier of a group from its array (one line per barrier, labelled by its
name), so one layout fits any scenario; the input plots name the inputs, so a layout is made per model.
The package ships layout.json, the layout of the MSTTR (`mcbf export` writes the one of the run's model
beside the MCAP file).

    python -m mcbf.foxglove.layout FILE [--model msttr|ssttr]     write a layout
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import foxglove.layouts as fl

from mcbf.foxglove import topics

#: The inputs of each model and their units (mcbf.viz.plots uses the same names).
INPUTS = {
    "msttr": (("jerk", "m/s³"), ("omega1", "rad/s"), ("omega2", "rad/s")),
    "ssttr": (("accel", "m/s²"), ("delta1", "rad")),
}
#: The layout shipped in the package.
SHIPPED = Path(__file__).with_name("layout.json")


def _plot(title: str, series: list[fl.PlotSeries], y_label: str) -> fl.PlotPanel:
    return fl.PlotPanel(
        title=title,
        config=fl.PlotConfig(
            paths=series, show_legend=True, legend_display="top", y_axis_label=y_label, is_synced=True
        ),
    )


def _series(value: str, label: str, **kw) -> fl.PlotSeries:
    return fl.PlotSeries(value=value, label=label, timestamp_method="receiveTime", enabled=True, **kw)


def _barrier_group(path: str) -> fl.PlotSeries:
    """Every barrier of an array of {name, h} in mcbf.Barriers: a line each, labelled by name."""
    return fl.PlotSeries(
        value=path, timestamp_method="receiveTime", enabled=True, dynamic_label_field="name", dynamic_value_field="h"
    )


def build(model: str = "msttr") -> fl.Layout:
    if model not in INPUTS:
        raise ValueError(f"model = {model!r}: expected one of {sorted(INPUTS)}")
    b, s, i = topics.BARRIERS, topics.STATE, topics.INPUTS
    scene3d = fl.ThreeDeePanel(
        title="scene: footprints, obstacles with safety circles, barrier points",
        config=fl.ThreeDeeConfig(
            fixed_frame=topics.WORLD,
            follow_tf="tractor",
            follow_mode="follow-position",
            camera_state=fl.ThreeDeeCameraState(distance=70.0, perspective=False, phi=0.0, theta_offset=90.0),
        ),
    )
    barrier_tabs = fl.TabContainer(
        tabs=[
            fl.TabItem(
                title="obstacle barriers [m²]",
                content=fl.SplitContainer(
                    direction="column",
                    items=[
                        fl.SplitItem(
                            content=_plot(
                                "tractor: h = |p − o|² − (ρ + r)² [m²]",
                                [_barrier_group(f"{b}.obstacle.tractor")],
                                "h [m²]",
                            )
                        ),
                        fl.SplitItem(
                            content=_plot(
                                "trailer: h = |p − o|² − (ρ + r)² [m²]",
                                [_barrier_group(f"{b}.obstacle.trailer")],
                                "h [m²]",
                            )
                        ),
                    ],
                ),
            ),
            fl.TabItem(
                title="state limits",
                content=fl.SplitContainer(
                    direction="column",
                    items=[
                        fl.SplitItem(
                            content=_plot(
                                f"state limits h = limit ∓ x [{unit}]",
                                [_barrier_group(f"{b}.limit.{topics.UNIT_KEYS[unit]}")],
                                f"h [{unit}]",
                            )
                        )
                        for unit in ("rad", "m/s", "m/s²")
                    ],
                ),
            ),
            fl.TabItem(
                title="clearance [m]",
                content=_plot(
                    "exact clearance body – nearest obstacle (< 0: collision)",
                    [
                        _series(f"{s}.clearance_m.tractor", "tractor"),
                        _series(f"{s}.clearance_m.trailer", "trailer"),
                        _series(f"{s}.path_distance_m", "tractor point to the path"),
                    ],
                    "[m]",
                ),
            ),
        ]
    )
    input_plots = [
        fl.SplitItem(
            content=_plot(
                f"{name} [{unit}]",
                [
                    _series(f"{i}.nominal.{name}", "nominal (MPC)", line_style="dashed"),
                    _series(f"{i}.safe.{name}", "safe (applied)"),
                    _series(f"{i}.upper.{name}", "bound", line_style="dotted", color="#000000"),
                    _series(f"{i}.lower.{name}", "bound", line_style="dotted", color="#000000"),
                ],
                unit,
            )
        )
        for name, unit in INPUTS[model]
    ]
    status = fl.SplitContainer(
        direction="column",
        items=[
            fl.SplitItem(
                content=fl.StateTransitionsPanel(
                    title="controller status",
                    config=fl.StateTransitionsConfig(
                        paths=[
                            fl.StateTransitionsSeries(
                                value=f"{topics.STATUS}.status", label="status", timestamp_method="receiveTime"
                            ),
                            fl.StateTransitionsSeries(
                                value=f"{topics.STATUS}.relaxed",
                                label="relaxed (no guarantee)",
                                timestamp_method="receiveTime",
                            ),
                            fl.StateTransitionsSeries(
                                value=f"{topics.STATUS}.blocked", label="blocked", timestamp_method="receiveTime"
                            ),
                        ],
                        is_synced=True,
                    ),
                )
            ),
            fl.SplitItem(
                content=_plot(
                    "step times [µs]",
                    [
                        _series(f"{topics.STATUS}.step_time_us", "whole step"),
                        _series(f"{topics.STATUS}.mpc_time_us", "MPC"),
                        _series(f"{topics.STATUS}.filter_time_us", "safety filter"),
                    ],
                    "µs",
                )
            ),
            fl.SplitItem(content=fl.LogPanel(title="events", config=fl.LogConfig(topic_to_render=topics.EVENTS))),
        ],
    )
    return fl.Layout(
        content=fl.SplitContainer(
            direction="row",
            items=[
                fl.SplitItem(
                    proportion=3,
                    content=fl.SplitContainer(
                        direction="column",
                        items=[
                            fl.SplitItem(proportion=3, content=scene3d),
                            fl.SplitItem(proportion=2, content=barrier_tabs),
                        ],
                    ),
                ),
                fl.SplitItem(
                    proportion=2,
                    content=fl.TabContainer(
                        tabs=[
                            fl.TabItem(
                                title="inputs", content=fl.SplitContainer(direction="column", items=input_plots)
                            ),
                            fl.TabItem(title="status", content=status),
                        ]
                    ),
                ),
            ],
        )
    )


def write(path: str | Path, model: str = "msttr") -> Path:
    path = Path(path)
    path.write_text(json.dumps(json.loads(build(model).to_json()), indent=1, ensure_ascii=False) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mcbf.foxglove.layout", description="Write mcbf's Foxglove layout.")
    parser.add_argument("file", metavar="FILE")
    parser.add_argument("--model", default="msttr", choices=sorted(INPUTS))
    args = parser.parse_args(argv)
    print(write(args.file, args.model))
    return 0


if __name__ == "__main__":
    sys.exit(main())
