"""Property-based tests (hypothesis) of the safety filter: for random states, obstacles and nominal
inputs, the filter's answer is finite, within the input bounds, and either satisfies every barrier
row or says it is relaxed — and a relaxed answer only comes where the hard QP is infeasible (an LP
from scipy decides that independently), with its slack covering every row.

The states reach past the model's limits and the obstacles overlap the vehicle, on purpose: the
guarantee is not claimed there, but the answer must still be a defined, bounded input.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import mcbf._core as core
from paper_vehicle import paper_sized
from qp_layer import qp_only

# Deterministic in CI (the same examples every run; a failure reproduces), broad enough to find
# the corners: several hundred scenes per property.
PROPERTY_SETTINGS = settings(
    max_examples=300, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)

MODELS = {"msttr": core.Msttr(), "ssttr": core.Ssttr()}
# The QP layer (qp_only: no backup check), each box covered by its discs.
FILTERS = {name: core.SafetyFilter(m, qp_only(core.default_safety_config(m))) for name, m in MODELS.items()}
# The paper's ECBF keeps a 3.6 m disc about the tractor's axle: on a tractor box that disc covers.
ECBF = core.SafetyFilter(paper_sized(core.Ssttr), qp_only(core.ecbf_config(MODELS["ssttr"])))

finite = st.floats(allow_nan=False, allow_infinity=False)


def unit(n):
    """n numbers in [-1, 1], with the ends and zero likely (hypothesis favours boundaries)."""
    return st.lists(st.floats(-1.0, 1.0), min_size=n, max_size=n).map(np.array)


@st.composite
def states(draw, model, reach=1.3):
    """A state with every limited component within reach × its limit (past the limits when reach > 1),
    the speed in [0, reach·v_max], positions within ±50 m and any heading."""
    bound = np.array(model.state_max(), dtype=float)
    x = draw(unit(model.nx)) * np.where(np.isfinite(bound), bound * reach, 50.0)
    cls = type(model)
    x[cls.V] = abs(x[cls.V])
    x[cls.THETA] = draw(st.floats(-np.pi, np.pi))
    return x


@st.composite
def obstacles(draw, x, model, max_count=12):
    """Up to max_count discs around the tractor: 2–40 m away (some inside the safety distance), radius
    0.1–3 m, moving at up to 2 m/s."""
    n = draw(st.integers(0, max_count))
    theta = x[type(model).THETA]
    rows = []
    for _ in range(n):
        dist = draw(st.floats(0.0, 40.0))
        bearing = theta + draw(st.floats(-np.pi, np.pi))
        rows.append(
            [
                x[0] + dist * np.cos(bearing),
                x[1] + dist * np.sin(bearing),
                draw(st.floats(0.1, 3.0)),
                draw(st.floats(-2.0, 2.0)),
                draw(st.floats(-2.0, 2.0)),
            ]
        )
    return np.array(rows, dtype=float).reshape(-1, 5)


@st.composite
def scenes(draw, name, nominal_reach=2.0):
    model = MODELS[name]
    x = draw(states(model))
    obs = draw(obstacles(x, model))
    u_nom = draw(unit(model.nu)) * np.asarray(model.input_max()) * nominal_reach
    return x, obs, u_nom


def normalised_rows(res, w_max):
    """The barrier rows as the filter documents its QP: unit-norm A_n w <= b_n with b_n clamped to
    [-reach - 1, reach + 1], reach = |A_n| w_max (which changes no hard problem); zero rows apart."""
    A, b = res.A, res.b
    norms = np.linalg.norm(A, axis=1)
    keep = norms > 0
    An = A[keep] / norms[keep, None]
    reach = np.abs(An) @ w_max
    return An, np.clip(b[keep] / norms[keep], -reach - 1, reach + 1), b[~keep]


def hard_qp_feasible(An, bn, zero_row_b, w_max):
    if np.any(zero_row_b < 0):
        return False
    lp = linprog(np.zeros(len(w_max)), A_ub=An, b_ub=bn, bounds=list(zip(-w_max, w_max)), method="highs")
    assert lp.status in (0, 2), lp.message
    return lp.status == 0


def check_answer(filt, model, res, u_nom):
    """The properties every answer of a working filter has."""
    w_max = np.asarray(model.affine_input_max())
    u_max = np.asarray(model.input_max())
    assert np.all(np.isfinite(res.u_safe)) and np.all(np.isfinite(res.w_safe)), res
    assert np.all(np.abs(res.w_safe) <= w_max * (1 + 1e-12)), (res.w_safe, w_max)
    assert np.all(np.abs(res.u_safe) <= u_max * (1 + 1e-12)), (res.u_safe, u_max)
    assert res.status not in (core.SafetyStatus.QP_FAILURE, core.SafetyStatus.INVALID_STATE), res.status_name
    An, bn, zero_b = normalised_rows(res, w_max)
    violation = An @ res.w_safe - bn  # > 0: the row is violated
    tol = 1e-9 * (1 + np.abs(bn))
    feasible = hard_qp_feasible(An, bn, zero_b, w_max)
    if res.relaxed:
        assert int(res.status) >= int(core.SafetyStatus.RELAXED)
        assert not res.guarantee_holds
        assert not feasible, "relaxed although the hard QP is feasible"
        assert res.slack > 0
        assert np.all(violation <= res.slack + tol), "the slack covers every row"
    else:
        assert feasible
        assert res.slack == 0
        assert np.all(violation <= tol), (
            f"a barrier row is violated by {violation.max():.3g} with no relaxation reported"
        )
        assert np.all(res.margins >= -1e-9 * (1 + np.abs(res.b)))
    if res.guarantee_holds:
        assert res.status == core.SafetyStatus.OK and not res.inside_safety_distance


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@PROPERTY_SETTINGS
@given(data=st.data())
def test_filter_answer_is_bounded_and_satisfies_its_rows_or_says_relaxed(name, data):
    x, obs, u_nom = data.draw(scenes(name))
    res = FILTERS[name].filter(x, obs, u_nom)
    check_answer(FILTERS[name], MODELS[name], res, u_nom)


@PROPERTY_SETTINGS
@given(data=st.data())
def test_ecbf_answer_has_the_same_properties(data):
    x, obs, u_nom = data.draw(scenes("ssttr"))
    res = ECBF.filter(x, obs, u_nom)
    check_answer(ECBF, MODELS["ssttr"], res, u_nom)


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@PROPERTY_SETTINGS
@given(data=st.data())
def test_nominal_inside_the_safe_set_is_returned_unchanged(name, data):
    """Minimal intervention: when the nominal satisfies every row and the bounds, it is the answer."""
    x, obs, u_nom = data.draw(scenes(name, nominal_reach=1.0))
    filt, model = FILTERS[name], MODELS[name]
    res = filt.filter(x, obs, u_nom)
    An, bn, zero_b = normalised_rows(res, np.asarray(model.affine_input_max()))
    w_nom = model.affine_input(u_nom)
    if np.all(An @ w_nom <= bn - 1e-9) and np.all(zero_b >= 0):
        np.testing.assert_allclose(res.w_safe, w_nom, rtol=0, atol=1e-9 * (1 + np.abs(w_nom).max()))
        assert res.num_active_rows == 0 and res.status != core.SafetyStatus.RELAXED


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(data=st.data(), bad=st.sampled_from([np.nan, np.inf, -np.inf]))
def test_non_finite_nominal_is_refused_at_the_python_boundary(name, data, bad):
    """From Python a non-finite nominal is an error naming it (in C++ the filter flags it INVALID_NOMINAL
    and filters from w_nom = 0: tests/cpp/cbf/test_safety_filter.cpp)."""
    x, obs, u_nom = data.draw(scenes(name))
    i = data.draw(st.integers(0, len(u_nom) - 1))
    u_nom[i] = bad
    with pytest.raises(ValueError, match=rf"u_nom\[{i}\] = {bad}: expected a finite number"):
        FILTERS[name].filter(x, obs, u_nom)


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@settings(max_examples=150, deadline=None, derandomize=True, database=None)
@given(data=st.data())
def test_an_iteration_cap_fails_to_a_defined_input(name, data):
    """A safety QP stopped by its iteration cap (1 step here) is a QP_FAILURE whose u_safe is the nominal
    clipped to the bounds — finite and bounded — never a half-finished iterate."""
    model = MODELS[name]
    cfg = qp_only(core.default_safety_config(model))
    cfg.qp_max_iterations = 1
    filt = core.SafetyFilter(model, cfg)
    x, obs, u_nom = data.draw(scenes(name))
    res = filt.filter(x, obs, u_nom)
    w_max = np.asarray(model.affine_input_max())
    assert np.all(np.isfinite(res.u_safe))
    assert np.all(np.abs(res.w_safe) <= w_max * (1 + 1e-12))
    if res.status == core.SafetyStatus.QP_FAILURE:
        np.testing.assert_array_equal(res.w_safe, np.clip(model.affine_input(u_nom), -w_max, w_max))
        assert not res.filtered and not res.guarantee_holds
    else:
        check_answer(filt, model, res, u_nom)


@pytest.mark.parametrize("name", ["msttr", "ssttr"])
@pytest.mark.parametrize("v", [5.6e-87, 1e-30, 1e-12])
def test_a_limit_row_with_almost_no_authority_keeps_the_bounds(name, v):
    """Found by the property test above: ψ past its limit at v ≈ 0 gives a ψ row with |a| ∝ v, so the
    normalised right side was ≈ -1/v and the relaxed QP's slack ≈ 1e87 — the solver then returned
    w ≈ -9e71, far outside the hard bounds. The filter clamps such right sides to what the bounds can
    reach; the answer is relaxed and bounded, with a slack of the order of the bounds."""
    model = MODELS[name]
    x = np.zeros(model.nx)
    x[type(model).V] = v
    x[type(model).PSI] = 1.3 * model.state_max()[type(model).PSI]
    res = FILTERS[name].filter(x, np.zeros((0, 5)), np.zeros(model.nu))
    w_max = np.asarray(model.affine_input_max())
    assert res.status == core.SafetyStatus.RELAXED
    assert np.all(np.abs(res.w_safe) <= w_max) and np.isfinite(res.slack) and res.slack < 10
    check_answer(FILTERS[name], model, res, np.zeros(model.nu))
