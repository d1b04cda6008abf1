"""mcbf.barriers: a barrier's kind and unit from the name the library gives it, the panel groups of
the figures and topics, and a clear error for a name of neither form."""

import pytest

from mcbf import barriers


def test_names_parse_into_kind_body_and_unit():
    k = barriers.parse("trailer[1]:obstacle[7]")
    assert (k.kind, k.body, k.point, k.obstacle, k.unit) == ("obstacle", "trailer", 1, 7, "m²")
    assert barriers.parse("psi_max:upper").unit == "rad"
    assert barriers.parse("v_max:lower").unit == "m/s"
    a = barriers.parse("a_max:upper")
    assert (a.kind, a.state, a.side, a.unit) == ("limit", "a", "upper", "m/s²")


def test_groups_put_obstacle_barriers_per_body_first_then_limits_per_unit():
    names = [
        "psi_max:upper",
        "tractor[0]:obstacle[0]",
        "v_max:upper",
        "trailer[0]:obstacle[0]",
        "delta1_max:lower",
        "tractor[0]:obstacle[1]",
    ]
    assert barriers.groups(names) == {
        "obstacle:tractor": [1, 5],
        "obstacle:trailer": [3],
        "limit:rad": [0, 4],
        "limit:m/s": [2],
    }


@pytest.mark.parametrize(
    "name, words", [("tractor:obstacle[0]", "expected"), ("omega_max:upper", "no known unit"), ("", "expected")]
)
def test_a_name_of_neither_form_is_an_error_naming_it(name, words):
    with pytest.raises(ValueError, match=words) as e:
        barriers.parse(name)
    assert repr(name) in str(e.value)
