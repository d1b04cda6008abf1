"""Bad input at the Python boundary: NaN/inf refused naming the argument, index and value; wrong
shapes refused with the expected shape; invalid parameters refused naming the key."""

import re

import numpy as np
import pytest

from mcbf import _core


def calls(model):
    """Every binding that takes a state and/or an input of this model: name -> f(x, u)."""
    ob = _core.Obstacle(5.0, 5.0, 1.0)
    body = _core.Body.TRAILER
    return {
        "drift": lambda x, u: model.drift(x),
        "input_matrix": lambda x, u: model.input_matrix(x),
        "dynamics": lambda x, u: model.dynamics(x, u),  # noqa: PLW0108  every row takes (x, u)
        "jacobians": lambda x, u: model.jacobians(x, u),  # noqa: PLW0108  every row takes (x, u)
        "affine_input": lambda x, u: model.affine_input(u),
        "physical_input": lambda x, u: model.physical_input(u),
        "pose": lambda x, u: model.pose(x, body),
        "body_point": lambda x, u: model.body_point(x, body, 1.0),
        "rk4_step": lambda x, u: _core.rk4_step(model, x, u, 0.1),
        "integrate": lambda x, u: _core.integrate(model, x, u, 0.2, 0.05),
        "linearize": lambda x, u: _core.linearize(model, x, u, 0.2),
        "clearance": lambda x, u: _core.clearance(model, x, body, ob),
        "body_corners": lambda x, u: _core.body_corners(model, x, body),
        "min_clearance": lambda x, u: _core.min_clearance(model, x, [ob]),
    }


USES_INPUT = {"dynamics", "jacobians", "affine_input", "physical_input", "rk4_step", "integrate", "linearize"}
USES_STATE = set(calls(_core.Msttr())) - {"affine_input", "physical_input"}


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_state_is_refused(model, bad):
    u = np.zeros(model.nu)
    for name, call in calls(model).items():
        if name not in USES_STATE:
            continue
        for i in (0, model.nx - 1, type(model).PSI):
            x = np.zeros(model.nx)
            x[i] = bad
            # e.g. "x[5] = nan: expected a finite number" (x_r for linearize)
            with pytest.raises(ValueError, match=rf"^x(_r)?\[{i}\] = {re.escape(str(bad))}: expected a finite number"):
                call(x, u)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_input_is_refused(model, bad):
    x = np.zeros(model.nx)
    for name, call in calls(model).items():
        if name not in USES_INPUT:
            continue
        u = np.zeros(model.nu)
        u[model.nu - 1] = bad
        with pytest.raises(ValueError, match=rf"^[uw](_r)?\[{model.nu - 1}\] = {re.escape(str(bad))}"):
            call(x, u)


def test_wrong_shapes_name_the_expected_shape(model):
    nx, nu = model.nx, model.nu
    for name, call in calls(model).items():
        good_x, good_u = np.zeros(nx), np.zeros(nu)
        if name in USES_STATE:
            for x in (np.zeros(nx + 1), np.zeros((nx, 1)), np.zeros((1, nx)), [], 3.0):
                with pytest.raises(ValueError, match=rf"expected shape \({nx},\)"):
                    call(x, good_u)
        if name in USES_INPUT:
            for u in (np.zeros(nu - 1), np.zeros((2, nu))):
                with pytest.raises(ValueError, match=rf"expected shape \({nu},\)"):
                    call(good_x, u)
    # The message says what was given, too.
    with pytest.raises(ValueError, match=rf"x: expected shape \({nx},\), got \({nx + 1},\)"):
        model.dynamics(np.zeros(nx + 1), np.zeros(nu))


def test_non_numeric_arrays_are_refused(msttr):
    with pytest.raises(ValueError, match=r"x: expected an array of 8 numbers"):
        msttr.drift(["a"] * 8)


def test_the_other_models_state_is_refused(msttr, ssttr):
    with pytest.raises(ValueError, match=r"expected shape \(8,\), got \(5,\)"):
        _core.integrate(msttr, np.zeros(5), np.zeros(3), 0.2, 0.05)
    with pytest.raises(TypeError):  # a first argument that is no model matches no overload
        _core.integrate("not a model", np.zeros(5), np.zeros(2), 0.2, 0.05)


@pytest.mark.parametrize(
    "duration,substep,pattern",
    [
        (-0.1, 0.05, r"duration = -0\.1: expected a finite number >= 0"),
        (np.nan, 0.05, r"duration = nan"),
        (0.2, 0.0, r"substep = 0\.0: expected a finite number > 0"),
        (0.2, -1.0, r"substep = -1\.0"),
        (0.2, np.inf, r"substep = inf"),
    ],
)
def test_bad_times_are_refused(model, duration, substep, pattern):
    x, u = np.zeros(model.nx), np.zeros(model.nu)
    with pytest.raises(ValueError, match=pattern):
        _core.integrate(model, x, u, duration, substep)
    with pytest.raises(ValueError, match=r"dt = -1\.0: expected a finite number >= 0"):
        _core.rk4_step(model, x, u, -1.0)


def test_blow_up_is_a_value_error(msttr):
    x = np.zeros(8)
    x[msttr.V] = 1e308
    x[msttr.A] = 1e308
    with pytest.raises(ValueError, match="integrate: non-finite result"):
        _core.integrate(msttr, x, np.zeros(3), 10.0, 1.0)


@pytest.mark.parametrize(
    "make,key",
    [
        (lambda: _core.MsttrParams(l1=0.0), "msttr.l1"),
        (lambda: _core.MsttrParams(l2=-5.5), "msttr.l2"),
        (lambda: _core.MsttrParams(l1=np.nan), "msttr.l1"),
        (lambda: _core.MsttrLimits(v_max=-1.0), "msttr.limits.v_max"),
        (lambda: _core.MsttrLimits(omega2_max=0.0), "msttr.limits.omega2_max"),
        (lambda: _core.MsttrLimits(jerk_max=-2.5), "msttr.limits.jerk_max"),
        (lambda: _core.SsttrParams(l1=-2.5), "ssttr.l1"),
        (lambda: _core.SsttrLimits(a_max=-1.0), "ssttr.limits.a_max"),
        (lambda: _core.SsttrLimits(delta1_max=-0.1), "ssttr.limits.delta1_max"),
        (lambda: _core.Footprint(width=0.0), "footprint.width"),
        (lambda: _core.Footprint(ahead=np.inf), "footprint.ahead"),
        (lambda: _core.Obstacle(radius=0.0), "obstacle.radius"),
        (lambda: _core.Obstacle(x=np.nan), "obstacle.x"),
        (lambda: _core.Obstacle(vy=np.inf), "obstacle.vy"),
    ],
)
def test_bad_params_name_the_key(make, key):
    with pytest.raises(ValueError, match=re.escape(key) + " = "):
        make()


def test_params_edited_after_construction_are_checked_by_the_model():
    p = _core.MsttrParams()
    p.l1 = -1.0
    with pytest.raises(ValueError, match=r"msttr\.l1 = "):
        _core.Msttr(p)
    p = _core.MsttrParams()
    p.trailer.width = 0.0
    with pytest.raises(ValueError, match=r"msttr\.trailer\.width = "):
        _core.Msttr(p)
    p = _core.SsttrParams()
    p.limits.psi_max = -0.1
    with pytest.raises(ValueError, match=r"ssttr\.limits\.psi_max = "):
        _core.Ssttr(p)
    p = _core.SsttrParams()
    p.limits.delta1_max = 1.6  # past pi/2, tan(delta1) is no longer a change of variable
    with pytest.raises(ValueError, match=r"ssttr\.limits"):
        _core.Ssttr(p)


def test_geometry_arguments_are_checked():
    pose, fp, ob = _core.Pose2(), _core.Footprint(), _core.Obstacle(3.0, 3.0, 1.0)
    with pytest.raises(ValueError, match=r"pose\.heading = nan"):
        _core.signed_distance(_core.Pose2(0.0, 0.0, np.nan), fp, ob)
    bad_fp = _core.Footprint()
    bad_fp.width = -1.0
    with pytest.raises(ValueError, match=r"footprint\.width = "):
        _core.signed_distance(pose, bad_fp, ob)
    with pytest.raises(ValueError, match=r"footprint\.width = "):
        _core.footprint_corners(pose, bad_fp)
    with pytest.raises(ValueError, match=r"point\[1\] = inf"):
        _core.signed_distance(pose, fp, [0.0, np.inf])
    with pytest.raises(ValueError, match=r"point: expected shape \(2,\)"):
        _core.signed_distance(pose, fp, [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match=r"offset = nan"):
        _core.Msttr().body_point(np.zeros(8), _core.Body.TRACTOR, np.nan)
