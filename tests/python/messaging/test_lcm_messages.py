"""The generated Python message types (mcbf.lcmtypes) over memq:// with the PyPI lcm package: every type
round-trips field by field, bit-exact; foreign or truncated bytes are refused; the C++ wire format is the
same (a message encoded by the C++ apps is decoded in tests/python/messaging/test_lcm_integration.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

lcm = pytest.importorskip("lcm")
lcmtypes = pytest.importorskip("mcbf.lcmtypes")
from mcbf.lcmtypes import command_t, diagnostics_t, obstacles_t, state_t  # noqa: E402

rng = np.random.default_rng(3)


def round_trip(msg, channel="TEST"):
    lc = lcm.LCM("memq://")
    got = []
    sub = lc.subscribe(channel, lambda ch, data: got.append(data))
    lc.publish(channel, msg.encode())
    assert lc.handle_timeout(1000) > 0
    lc.unsubscribe(sub)
    assert len(got) == 1
    return type(msg).decode(got[0])


def test_state_round_trip():
    m = state_t()
    m.utime, m.seq, m.model, m.nx = 123456789012, 41, 0, 8
    m.x = list(rng.normal(size=8) * 100)
    r = round_trip(m)
    assert (r.utime, r.seq, r.model, r.nx) == (m.utime, m.seq, m.model, m.nx)
    assert list(r.x) == m.x  # bit-exact


def test_obstacles_round_trip_including_empty():
    m = obstacles_t()
    m.utime, m.count = 5, 4
    m.x, m.y = list(rng.normal(size=4)), list(rng.normal(size=4))
    m.radius = list(rng.uniform(0.1, 3, size=4))
    m.vx, m.vy = list(rng.normal(size=4)), list(rng.normal(size=4))
    m.position_error, m.radius_error = list(rng.normal(size=4)), list(rng.normal(size=4))
    r = round_trip(m)
    assert r.count == 4
    for f in ("x", "y", "radius", "vx", "vy", "position_error", "radius_error"):
        assert list(getattr(r, f)) == getattr(m, f)
    e = obstacles_t()
    e.utime, e.count = 1, 0
    assert round_trip(e).count == 0


def _discs_with_errors():
    """Three discs: a surveyed post (2 cm, 0), one undeclared (-1: the default) and one whose sender
    writes another negative number for the default."""
    m = obstacles_t()
    m.utime, m.count = 7, 3
    m.x, m.y, m.radius = [10.0, 20.0, 30.0], [1.0, -1.0, 0.0], [0.5, 1.0, 1.5]
    m.vx, m.vy = [0.0, 0.5, 0.0], [0.0, 0.0, -0.25]
    m.position_error, m.radius_error = [0.02, -1.0, -0.5], [0.0, -1.0, -3.0]
    return m


def _shapes_with_errors():
    """A box declaring 0.1 m and 0.05 m, and a wall declaring none."""
    from mcbf.lcmtypes import obstacle_shapes_t

    m = obstacle_shapes_t()
    m.utime, m.count, m.kind = 7, 2, [1, 3]
    m.x, m.y, m.heading, m.radius = [8.0, 20.0], [1.5, -3.0], [0.3, 0.0], [0.0, 0.15]
    m.vx, m.vy, m.yaw_rate, m.num_vertices, m.total_vertices = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [4, 2], 6
    m.vertex_x, m.vertex_y = [1.0, -1.0, -1.0, 1.0, -12.0, 12.0], [0.8, 0.8, -0.8, -0.8, 0.0, 0.0]
    m.position_error, m.radius_error = [0.1, -1.0], [0.05, -1.0]
    return m


def test_each_obstacles_declared_error_travels_with_it():
    """Over memq:// and through the daemon's own reading (mcbf::lcm_io::read_obstacles and
    read_obstacle_shapes, as mcbf log uses them), each obstacle keeps its own declared errors; a negative
    one, the default, arrives as it was sent."""
    from mcbf.lcm.log import discs_of, shapes_of

    discs = discs_of(round_trip(_discs_with_errors()))
    assert [o.position_error for o in discs] == [0.02, -1.0, -0.5]
    assert [o.radius_error for o in discs] == [0.0, -1.0, -3.0]
    assert [(o.x, o.radius) for o in discs] == [(10.0, 0.5), (20.0, 1.0), (30.0, 1.5)]
    shapes = shapes_of(round_trip(_shapes_with_errors()))
    assert [o.kind for o in shapes] == ["box", "segment"]
    assert [(o.position_error, o.radius_error) for o in shapes] == [(0.1, 0.05), (-1.0, -1.0)]


@pytest.mark.parametrize("field", ["position_error", "radius_error"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_a_non_finite_declared_error_is_refused_by_field_and_index(field, value):
    from mcbf.lcm.log import discs_of, shapes_of

    for make, read in ((_discs_with_errors, discs_of), (_shapes_with_errors, shapes_of)):
        m = make()
        getattr(m, field)[1] = value
        with pytest.raises(  # "%g" of C: nan, inf, -inf, as Python writes them
            ValueError,
            match=rf"^non_finite: {field}\[1\] = {value}: expected a finite number \(negative: the default\)$",
        ):
            read(round_trip(m))


def test_command_round_trip():
    m = command_t()
    m.utime, m.state_seq, m.state_utime, m.nu = 9, -1, -1, 2
    m.u_safe, m.u_nom, m.setpoint = [-6.0, 0.125], [1.5, -0.25], [0.5, 0.0625]
    m.setpoint_valid, m.period_s = 1, 0.05
    m.status, m.status_text = 7, "stale_state"
    r = round_trip(m)
    assert (r.state_seq, r.state_utime, r.nu, r.status, r.status_text) == (-1, -1, 2, 7, "stale_state")
    assert list(r.u_safe) == m.u_safe and list(r.u_nom) == m.u_nom and list(r.setpoint) == m.setpoint
    assert (r.setpoint_valid, r.period_s) == (1, 0.05)


def test_diagnostics_round_trip():
    m = diagnostics_t()
    m.utime, m.state_seq, m.state_utime = 10, 3, 600000
    m.scenario, m.model, m.scheme = "turn90", "msttr", "multi-cbf"
    m.num_barriers = 3
    m.barrier_names = ["tractor[0]:obstacle[0]", "trailer[0]:obstacle[1]", "psi_max:lower"]
    m.barrier_values = list(rng.normal(size=3))
    m.barrier_margins = list(rng.normal(size=3))
    m.slack = math.pi
    m.controller_status, m.controller_status_text = 2, "relaxed"
    m.mpc_status, m.filter_status, m.mpc_ran, m.guarantee_holds = 1, 1, 1, 0
    m.mpc_iterations, m.filter_iterations = 12, 3
    m.mpc_time_us, m.filter_time_us, m.step_time_us = 20.5, 3.25, 30.0
    m.num_obstacles, m.obstacle_age_s = 2, 0.0
    m.rejected_messages, m.last_rejection, m.fail_safe_commands = 4, "obstacles: non_finite", 6
    r = round_trip(m)
    for f in (
        "utime",
        "state_seq",
        "state_utime",
        "scenario",
        "model",
        "scheme",
        "num_barriers",
        "slack",
        "controller_status",
        "controller_status_text",
        "mpc_status",
        "filter_status",
        "mpc_ran",
        "guarantee_holds",
        "mpc_iterations",
        "filter_iterations",
        "mpc_time_us",
        "filter_time_us",
        "step_time_us",
        "num_obstacles",
        "obstacle_age_s",
        "rejected_messages",
        "last_rejection",
        "fail_safe_commands",
    ):
        assert getattr(r, f) == getattr(m, f), f
    assert list(r.barrier_names) == m.barrier_names
    assert list(r.barrier_values) == m.barrier_values
    assert list(r.barrier_margins) == m.barrier_margins


def test_foreign_and_truncated_bytes_are_refused():
    m = state_t()
    m.utime, m.seq, m.model, m.nx, m.x = 1, 2, 1, 5, [0.0] * 5
    data = m.encode()
    with pytest.raises(ValueError, match="Decode error"):
        command_t.decode(data)  # another type's fingerprint
    with pytest.raises(Exception):  # noqa: B017, PT011  lcm's decoder lets struct.error out of a short buffer
        state_t.decode(data[:-3])
    with pytest.raises(ValueError, match="Decode error"):
        state_t.decode(b"\x00" * 4)
