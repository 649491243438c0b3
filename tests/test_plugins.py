"""Law discovery: built-ins through the entry point, broken plugins reported, clashes refused."""

import math
import types
from typing import ClassVar

import attrs
import pytest

import granucoh
from granucoh import plugins
from granucoh.laws import Sjkr
from granucoh.laws import _builtin


class FakeEntryPoint:
    """What importlib.metadata gives: a name, a distribution and load()."""

    def __init__(self, name, dist, target):
        self.name, self.dist, self._target = name, types.SimpleNamespace(name=dist), target

    def load(self):
        if isinstance(self._target, Exception):
            raise self._target
        return self._target


def _plugin(*laws, raises=None):
    mod = types.SimpleNamespace()

    @plugins.hookimpl
    def granucoh_register_laws():
        if raises:
            raise raises
        return list(laws)

    mod.granucoh_register_laws = granucoh_register_laws
    return mod


@attrs.frozen
class Doubled(Sjkr):
    """SJKR under another name: a stand-in for a third-party law."""

    name: ClassVar[str] = "doubled"


def test_builtins_come_through_the_entry_point():
    import importlib.metadata

    eps = importlib.metadata.entry_points(group="granucoh")
    assert any(ep.value == "granucoh.laws._builtin" for ep in eps)
    reg = plugins.load_registry()
    assert {("contact", "hertz_mindlin"), ("cohesion", "sjkr"), ("cohesion", "jkr"),
            ("cohesion", "vdw"), ("rolling", "cdt"), ("rolling", "none")} <= set(reg.laws)
    assert {e.distribution for e in reg.laws.values()} == {"granucoh"}
    assert reg.errors == []


def test_broken_plugins_are_reported_and_others_keep_working():
    class Abstract(granucoh.CohesionLaw):
        name: ClassVar[str] = "abstract"

    eps = [
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("broken", "granucoh-broken", ImportError("No module named 'cohesionx'")),
        FakeEntryPoint("notalaw", "granucoh-junk", _plugin(42)),
        FakeEntryPoint("abstract", "granucoh-abstract", _plugin(Abstract)),
        FakeEntryPoint("raises", "granucoh-raises", _plugin(raises=RuntimeError("boom"))),
        FakeEntryPoint("good", "granucoh-doubled", _plugin(Doubled)),
    ]
    reg = plugins.load_registry(entry_points=eps)
    reasons = {e.plugin: (e.distribution, e.reason) for e in reg.errors}
    assert reasons["broken"] == ("granucoh-broken",
                                 "failed to import: ImportError: No module named 'cohesionx'")
    assert "not a granucoh law class" in reasons["notalaw"][1]
    assert "is abstract (missing:" in reasons["abstract"][1] and "cohesion_energy" in reasons["abstract"][1]
    assert "raised RuntimeError: boom" in reasons["raises"][1]
    assert reg.get("cohesion", "doubled") is Doubled
    assert reg.laws[("cohesion", "doubled")].distribution == "granucoh-doubled"
    assert reg.get("cohesion", "sjkr") is Sjkr


def test_unknown_hook_name_is_reported():
    mod = types.SimpleNamespace()

    @plugins.hookimpl
    def granucoh_register_law():  # misspelt
        return []

    mod.granucoh_register_law = granucoh_register_law
    reg = plugins.load_registry(entry_points=[FakeEntryPoint("typo", "granucoh-typo", mod)])
    assert any("unknown hook" in e.reason for e in reg.errors)
    assert ("cohesion", "sjkr") in reg.laws  # built-ins still registered


def test_duplicate_names_are_an_error_not_an_override():
    @attrs.frozen
    class Impostor(Sjkr):
        name: ClassVar[str] = "sjkr"

    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("impostor", "granucoh-impostor", _plugin(Impostor)),
    ])
    with pytest.raises(ValueError, match=r"'sjkr' is registered more than once \(by 'granucoh', 'granucoh-impostor'\)"):
        reg.get("cohesion", "sjkr")
    assert any(e.plugin == "impostor" and "also registered by 'granucoh'" in e.reason
               for e in reg.errors)
    assert reg.get("cohesion", "jkr") is granucoh.Jkr


def test_unknown_law_and_kind():
    with pytest.raises(ValueError, match="unknown cohesion law 'dmt'; registered cohesion laws: jkr, sjkr, vdw"):
        granucoh.get_law("cohesion", "dmt")
    with pytest.raises(ValueError, match="kind must be one of contact, cohesion, rolling"):
        granucoh.get_law("adhesion", "sjkr")


def test_a_plugin_law_is_usable_by_name_through_the_api(monkeypatch):
    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("good", "granucoh-doubled", _plugin(Doubled)),
    ])
    monkeypatch.setattr(plugins, "_REGISTRY", reg)
    r = granucoh.cohesion_parameters("doubled", 500)
    assert r["k"] == pytest.approx(granucoh.cohesion_parameters("sjkr", 500)["k"])
    v = granucoh.analytic_escape("doubled", 500, [90])["escape_velocity"][0]
    assert math.isfinite(v) and v > 0
    names = [law["name"] for law in granucoh.law_catalogue()["laws"]]
    assert "doubled" in names
