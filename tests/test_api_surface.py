"""The Python API as a documented surface (#26): the examples in granucoh.api's docstrings
run and give what they show; a mistyped keyword is answered with "did you mean"; a scalar
and a list of angles are accepted alike."""

import doctest

import pytest

from granucoh import api


def _public():
    """Every public function and class of the two surfaces, ``granucoh`` and ``granucoh.api``
    (the modules they list, pluggy's marker and the constant g aside)."""
    import inspect

    import granucoh

    seen = {}
    for module in (granucoh, api):
        for name in module.__all__:
            value = getattr(module, name)
            if inspect.isfunction(value) or inspect.isclass(value):
                seen.setdefault(id(value), (f"{module.__name__}.{name}", value))
    return list(seen.values())


def test_every_public_name_has_a_docstring_with_an_example():
    missing = [name for name, value in _public()
               if ">>>" not in (value.__doc__ or "") or "Examples" not in value.__doc__]
    assert len(_public()) >= 45 and missing == []


def _reference():
    """Every function and class docs/api.md documents: (dotted name, object)."""
    import importlib
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "docs" / "api.md").read_text()
    names = re.findall(r"\.\. (?:autoclass|autofunction):: ([\w.]+)", text)
    for module, members in re.findall(
            r"\.\. automodule:: ([\w.]+)\n\s+:members:(.*?)\n(?:\n|```)", text, re.S):
        names += [f"{module}.{m.strip()}" for m in members.replace("\n", " ").split(",")]
    out = []
    for name in names:
        module, _, attr = name.rpartition(".")
        out.append((name, getattr(importlib.import_module(module), attr)))
    return out


def test_every_name_of_the_api_reference_has_an_example():
    missing = [name for name, value in _reference() if ">>>" not in (value.__doc__ or "")]
    assert len(_reference()) >= 75 and missing == []


def test_every_docstring_example_of_the_public_names_runs():
    """The examples of every public name and of every name of the API reference run and give
    what they show: each module that defines one is run as a doctest."""
    import importlib

    modules = {value.__module__ for _, value in _public() + _reference()}
    failed, attempted = {}, 0
    for name in sorted(modules):
        result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS,
                                 verbose=False, report=False)
        attempted += result.attempted
        if result.failed:
            failed[name] = result.failed
    assert failed == {} and attempted >= 250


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


def test_every_public_name_is_in_the_api_reference():
    """docs/api.md documents each public name: an autodoc directive or an automodule member
    of the page names the very object."""
    documented = {id(value) for _, value in _reference()}
    assert [name for name, value in _public() if id(value) not in documented] == []
