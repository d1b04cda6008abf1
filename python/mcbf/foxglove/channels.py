"""The channels of mcbf's Foxglove topics (mcbf.foxglove.topics) on one foxglove Context: what the
MCAP writer and the live WebSocket server both log to."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import foxglove
from foxglove.channels import FrameTransformsChannel, LogChannel, SceneUpdateChannel

from mcbf.foxglove import topics


@dataclass
class Channels:
    reference: SceneUpdateChannel
    obstacles: SceneUpdateChannel
    vehicle: SceneUpdateChannel
    plan: SceneUpdateChannel | None  # None where the source has no plan (the live bridge): not advertised
    transforms: FrameTransformsChannel
    state: foxglove.Channel
    barriers: foxglove.Channel
    inputs: foxglove.Channel
    status: foxglove.Channel
    events: LogChannel

    def all(self) -> list[Any]:
        """Every channel opened, in the order of the fields (/mcbf/plan left out where it is None)."""
        return [c for c in (getattr(self, f.name) for f in fields(self)) if c is not None]


def open_channels(context: foxglove.Context, plan: bool = True) -> Channels:
    """Every topic's channel; `plan=False` leaves /mcbf/plan out (a source without the MPC's plan)."""

    def json_channel(topic: str) -> foxglove.Channel:
        return foxglove.Channel(topic, schema=topics.JSON_SCHEMAS[topics.SCHEMAS[topic]], context=context)

    return Channels(
        reference=SceneUpdateChannel(topics.REFERENCE, context=context),
        obstacles=SceneUpdateChannel(topics.OBSTACLES, context=context),
        vehicle=SceneUpdateChannel(topics.VEHICLE, context=context),
        plan=SceneUpdateChannel(topics.PLAN, context=context) if plan else None,
        transforms=FrameTransformsChannel(topics.TRANSFORMS, context=context),
        state=json_channel(topics.STATE),
        barriers=json_channel(topics.BARRIERS),
        inputs=json_channel(topics.INPUTS),
        status=json_channel(topics.STATUS),
        events=LogChannel(topics.EVENTS, context=context),
    )
