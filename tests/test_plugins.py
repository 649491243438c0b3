"""Law discovery: built-ins through the entry point, broken plugins reported, clashes refused."""

import math
import types
from typing import ClassVar

import attrs
import numpy as np
import pytest

import granucoh
from granucoh import plugins
from granucoh.laws import Sjkr
from granucoh.laws import _builtin

from stiff_hertz import StiffHertz


class FakeEntryPoint:
    """What importlib.metadata gives: a name, a distribution and load()."""

    def __init__(self, name, dist, target):
        self.name, self.dist, self._target = name, types.SimpleNamespace(name=dist), target

    def load(self):
        if isinstance(self._target, BaseException):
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


@attrs.frozen
class Impostor(Sjkr):
    name: ClassVar[str] = "sjkr"


def test_a_plugin_cannot_take_a_builtin_name(monkeypatch):
    monkeypatch.delenv(plugins.OVERRIDE_VARIABLE, raising=False)
    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("impostor", "granucoh-impostor", _plugin(Impostor)),
        FakeEntryPoint("builtin", "granucoh", _builtin),
    ])
    assert reg.get("cohesion", "sjkr") is Sjkr  # the README's first command keeps its meaning
    (err,) = [e for e in reg.errors if e.plugin == "impostor"]
    assert "'granucoh'" in err.reason and "GRANUCOH_ALLOW_OVERRIDE=granucoh-impostor" in err.reason
    monkeypatch.setenv(plugins.OVERRIDE_VARIABLE, "granucoh-impostor")
    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("impostor", "granucoh-impostor", _plugin(Impostor)),
    ])
    assert reg.get("cohesion", "sjkr") is Impostor and reg.errors == []


def test_two_plugins_with_one_name_are_an_error_not_an_override():
    @attrs.frozen
    class Other(Doubled):
        pass

    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("a", "granucoh-a", _plugin(Doubled)),
        FakeEntryPoint("b", "granucoh-b", _plugin(Other)),
    ])
    with pytest.raises(ValueError, match=r"'doubled' is registered more than once \(by 'granucoh-a', 'granucoh-b'\)"):
        reg.get("cohesion", "doubled")
    assert reg.get("cohesion", "jkr") is granucoh.Jkr


def test_a_plugin_that_exits_or_has_malformed_metadata_is_isolated():
    @attrs.frozen
    class BadMeta(Doubled):
        name: ClassVar[str] = "badmeta"
        parameters: ClassVar = (object(),)  # not LawParameter records

    eps = [FakeEntryPoint("builtin", "granucoh", _builtin),
           FakeEntryPoint("exits", "granucoh-exits", SystemExit(1)),
           FakeEntryPoint("hookexit", "granucoh-hookexit", _plugin(raises=SystemExit(2))),
           FakeEntryPoint("meta", "granucoh-meta", _plugin(BadMeta)),
           FakeEntryPoint("good", "granucoh-doubled", _plugin(Doubled))]
    reg = plugins.load_registry(entry_points=eps)
    reasons = {e.plugin: e.reason for e in reg.errors}
    assert reasons["exits"].startswith("failed to import: SystemExit")
    assert "raised SystemExit" in reasons["hookexit"]
    assert "malformed parameter metadata" in reasons["meta"]
    assert reg.get("cohesion", "doubled") is Doubled and reg.get("cohesion", "sjkr") is Sjkr


def test_unknown_law_and_kind():
    with pytest.raises(ValueError, match="unknown cohesion law 'dmt'; registered cohesion laws: jkr, none, sjkr, vdw"):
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


@attrs.frozen
class Viscous(granucoh.RollingResistance):
    """A plugin rolling law: T = -c omega_rel."""

    name: ClassVar[str] = "viscous"

    def torque(self, relative_angular_velocity, normal_force, pair, rolling_friction):
        return tuple(-1e-16 * w for w in relative_angular_velocity)


def test_every_slot_is_selectable_by_name_in_every_command(monkeypatch, capsys, tmp_path):
    import json

    from granucoh.cli import main

    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("slots", "granucoh-slots", _plugin(StiffHertz, Viscous)),
    ])
    monkeypatch.setattr(plugins, "_REGISTRY", reg)
    assert main(["laws", "--json"]) == 0
    laws = json.loads(capsys.readouterr().out)
    kinds = {(law["kind"], law["name"]) for law in laws["laws"]}
    assert {("contact", "hertz_mindlin"), ("contact", "stiff_hertz"),
            ("rolling", "viscous")} <= kinds
    assert {s["name"] for s in laws["scenes"]} >= {"wall", "impulsive", "slide"}

    def escape(*extra):
        assert main(["escape", "--law", "sjkr", "--bond", "500", "--dt", "2e-7", "--tol",
                     "0.002", *extra, "--json"]) == 0
        return json.loads(capsys.readouterr().out)

    plain, stiff = escape(), escape("--contact", "stiff_hertz", "--rolling", "viscous")
    assert stiff["contact"] == "stiff_hertz" and stiff["rolling"] == "viscous"
    assert abs(stiff["escape_velocity"] - plain["escape_velocity"]) > 0.004
    out = tmp_path / "run.csv"
    assert main(["simulate", "--law", "sjkr", "--bond", "500", "--v0", "0.05", "--contact",
                 "stiff_hertz", "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["model"]["contacts"]["api-carrier"][0] == "hertz"
    scene = tmp_path / "s.toml"
    scene.write_text('[scene]\ncontact = "stiff_hertz"\n[search]\ndt = 2e-7\ntol = 0.002\n'
                     '[sweep]\nrolling = ["viscous", "cdt"]\n')
    assert main(["sweep", str(scene), "--out", str(tmp_path / "s.csv"), "--no-progress"]) == 0
    rows = (tmp_path / "s.csv").read_text().splitlines()
    assert len(rows) == 3 and "stiff_hertz" in rows[1]
    # the closed forms assume Hertz; a stiffer Hertz law is still Hertz, a linear one is not
    assert main(["analytic", "--law", "sjkr", "--bond", "500", "--contact", "stiff_hertz"]) == 0
    assert main(["params", "--law", "sjkr", "--bond", "500", "--contact", "nope"]) == 2
    assert "unknown contact law 'nope'" in capsys.readouterr().err


@attrs.frozen
class Poisoned(Sjkr):
    """A broken plugin law: NaN attraction once the overlap falls below half equilibrium."""

    name: ClassVar[str] = "poisoned"

    def cohesive_force(self, overlap, pair):
        f = super().cohesive_force(overlap, pair)
        return np.where(np.asarray(overlap) < 0.5 * self.equilibrium_overlap(pair), np.nan, f)


def test_a_law_giving_nan_stops_the_run_naming_it():
    from granucoh.core.errors import NumericalError
    from granucoh.integrators import FixedStep
    from granucoh.scene import Scene

    law = Poisoned.from_bond(500.0, granucoh.paper_pair())
    scene = Scene("wall", law, v0=2.0)
    with pytest.raises(NumericalError, match=r"api-carrier contact's force is not finite at "
                                             r"overlap .* cohesion 'poisoned'"):
        FixedStep(dt=2e-7).run(scene.model())


@attrs.frozen
class Scaled(Sjkr):
    """A plugin law with an option of its own: SJKR with k times a declared factor."""

    name: ClassVar[str] = "scaled"
    option_specs: ClassVar[tuple] = (
        granucoh.laws.Option("factor", "float", "-", "multiplies k", low=0.1, high=10.0),)

    @classmethod
    def from_bond(cls, bond, pair, factor=1.0, **options):
        base = Sjkr.from_bond(bond, pair, **options)
        return cls(base.cohesion_energy_density * factor)


def test_a_plugin_laws_options_work_from_every_interface(monkeypatch, capsys, tmp_path):
    import json

    from granucoh.studies import sweep
    from granucoh.cli import main

    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("scaled", "granucoh-scaled", _plugin(Scaled)),
    ])
    monkeypatch.setattr(plugins, "_REGISTRY", reg)
    base = granucoh.cohesion_parameters("scaled", 500)["k"]
    assert main(["params", "--law", "scaled", "--bond", "500", "--law-option", "factor=2",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["k"] == pytest.approx(2 * base, rel=1e-14)
    assert main(["params", "--law", "scaled", "--bond", "500", "--law-option",
                 "factor=20"]) == 2
    assert "option factor must be in [0.1, 10]" in capsys.readouterr().err
    assert main(["laws"]) == 0
    assert "options: factor=float in [0.1, 10.0] -" in capsys.readouterr().out
    spec = sweep.parse_scene_file('[scene]\nlaw = "scaled"\n[law_options]\nfactor = 3.0\n')
    assert sweep._scene(spec.points()[0], spec.law_options).cohesion.cohesion_energy_density \
        == pytest.approx(3 * base, rel=1e-14)
    with pytest.raises(ValueError, match="has no option 'facter'"):
        sweep.parse_scene_file('[scene]\nlaw = "scaled"\n[law_options]\nfacter = 3.0\n')


def test_old_flags_are_aliases_of_law_options(capsys):
    import json

    from granucoh.cli import main

    runs = []
    for args in (["--jkr-break", "pull_off_force"], ["--law-option", "break_at=pull_off_force"]):
        assert main(["params", "--law", "jkr", "--bond", "500", *args, "--json"]) == 0
        runs.append(json.loads(capsys.readouterr().out))
    assert runs[0]["break_overlap"] == runs[1]["break_overlap"]
    assert runs[0]["break_overlap"] != granucoh.cohesion_parameters("jkr", 500)["break_overlap"]
    scene = granucoh.Scene.paper(law="jkr", law_options={"contact": {"cap_force": "contact"}})
    assert scene.contact.cap_force == "contact"


def test_option_values_are_converted_strictly():
    from granucoh.laws import Option

    n = Option("n", "int", "-", "a count", low=1, high=10)
    assert n.parse("law", "3") == 3
    with pytest.raises(ValueError, match="expected a whole number"):
        n.parse("law", 2.7)
    flag = Option("on", "bool")
    assert flag.parse("law", 1) is True and flag.parse("law", "false") is False
    with pytest.raises(ValueError, match="expected true or false"):
        flag.parse("law", 2)
