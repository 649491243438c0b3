"""The Python API as a documented surface (#26): the examples in granucoh.api's docstrings
run and give what they show; a mistyped keyword is answered with "did you mean"; a scalar
and a list of angles are accepted alike."""

import doctest

import pytest

from granucoh import api


def test_the_api_docstring_examples_run():
    result = doctest.testmod(api, optionflags=doctest.ELLIPSIS, verbose=False)
    assert result.attempted >= 10 and result.failed == 0


@pytest.mark.parametrize("call", [
    lambda: api.escape(bnd=500),
    lambda: api.analytic_escape(law="jkr", bnd=500),
    lambda: api.cohesion_parameters(law="jkr", bnd=500),
    lambda: api.simulate(bnd=500, v0=0.1),
])
def test_a_mistyped_keyword_is_answered_with_did_you_mean(call):
    with pytest.raises(ValueError, match=r"unknown option 'bnd'; did you mean 'bond'\?"):
        call()


def test_a_law_option_still_reaches_the_law():
    assert api.cohesion_parameters(law="jkr", bond=500, break_at="pull_off_force")["law"] == "jkr"
    with pytest.raises(ValueError, match="has no option 'colour'"):
        api.cohesion_parameters(law="jkr", bond=500, colour="red")


def test_a_scalar_angle_is_a_list_of_one():
    one = api.analytic_escape(law="jkr", bond=500, theta_deg=45)["escape_velocity"]
    assert one == api.analytic_escape(law="jkr", bond=500, theta_deg=[45])["escape_velocity"]
    assert api.analytic_escape(law="jkr", bond=500, theta_deg=(t for t in (0, 45)))[
        "escape_velocity"][1] == one[0]


def test_every_command_returns_a_result_with_a_table():
    """One name per command, shared with the CLI; each returns the JSON-ready dict its
    --json prints, as a Result with to_dict() and to_pandas()."""
    pytest.importorskip("pandas")
    assert api.analytic is api.analytic_escape and callable(api.sweep)
    a = api.analytic(law="jkr", bond=500, theta_deg=[0, 45, 90])
    table = a.to_pandas()
    assert list(table["theta_deg"]) == [0.0, 45.0, 90.0]
    assert list(table["escape_velocity"]) == a["escape_velocity"]
    assert (table["law"] == "jkr").all() and a.to_dict() == dict(a)
    p = api.cohesion_parameters(law="sjkr", bond=500)
    assert len(p.to_pandas()) == 1 and p.to_pandas()["pull_off_force"][0] == p["pull_off_force"]
