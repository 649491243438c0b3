"""The example plugin package, found the way an installed distribution is found."""

import json
import math
from pathlib import Path

import pytest
from hypothesis import given, settings

import granucoh
from granucoh import analytic, plugins, testing
from granucoh.cli import main
from granucoh.escape import find_escape_velocity
from granucoh.integrators import EventDriven, FixedStep
from granucoh.scene import Scene

PLUGINS = Path(__file__).parent.parent / "plugins"


@pytest.fixture
def dmt_installed(tmp_path, monkeypatch):
    """Put plugins/granucoh-dmt on the path with the metadata pip would write."""
    dist = tmp_path / "granucoh_dmt-0.1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: granucoh-dmt\nVersion: 0.1.0\n")
    (dist / "entry_points.txt").write_text("[granucoh]\ndmt = granucoh_dmt\n")
    monkeypatch.syspath_prepend(str(PLUGINS / "granucoh-dmt"))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("GRANUCOH_DISABLE_PLUGINS", raising=False)
    plugins.reset_registry()
    yield plugins.registry()
    plugins.reset_registry()


def test_installing_the_package_registers_the_law(dmt_installed, capsys):
    entry = dmt_installed.laws[("cohesion", "dmt")]
    assert entry.distribution == "granucoh-dmt" and entry.plugin == "dmt"
    assert main(["laws", "--json"]) == 0
    laws = {(law["kind"], law["name"]): law for law in json.loads(capsys.readouterr().out)["laws"]}
    assert laws[("cohesion", "dmt")]["distribution"] == "granucoh-dmt"
    assert laws[("cohesion", "sjkr")]["distribution"] == "granucoh"


def test_the_plugin_law_works_in_the_analytic_model_and_the_cli(dmt_installed, capsys):
    assert main(["analytic", "--law", "dmt", "--bond", "500", "--theta", "0", "--json"]) == 0
    v_eq = json.loads(capsys.readouterr().out)["escape_velocity"][0]
    # DMT written out: E_coh = 3/5 F_P delta_E with F_P = F_E, so Eq. 20 gives
    # v_eq = sqrt(3/5 F_E (R_C + R_API) / m)
    pair = granucoh.paper_pair()
    f_e = 500 * pair.first.mass * 9.81
    assert v_eq == pytest.approx(math.sqrt(0.6 * f_e * 105e-6 / pair.first.mass), rel=1e-12)
    assert main(["params", "--law", "dmt", "--bond", "500", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["work_of_adhesion"] == pytest.approx(
        f_e / (2 * math.pi * pair.effective_radius))


def test_the_plugin_law_runs_in_both_integrators(dmt_installed):
    scene = Scene.paper("impulsive", "dmt", 500.0, theta=math.pi / 2)
    v_sp = float(analytic.south_pole_escape_velocity(scene.cohesion, scene.api_carrier_pair()))
    for integ in (FixedStep(dt=1e-7), EventDriven(rtol=1e-8)):
        r = find_escape_velocity(scene, integ, tol=2e-3 * v_sp, bracket=(0.8 * v_sp, 1.25 * v_sp),
                                 points=4)
        assert r.escape_velocity == pytest.approx(v_sp, rel=0.01)  # Eq. 17 for DMT
    wall = Scene.paper("wall", "dmt", 500.0)
    a = find_escape_velocity(wall, FixedStep(dt=3e-7), tol=0.005)
    b = find_escape_velocity(wall, EventDriven(rtol=1e-7), tol=0.005,
                             bracket=(a.low - 0.01, a.high + 0.01), points=4)
    assert abs(float(a.escape_velocity) - float(b.escape_velocity)) <= 0.005


@settings(max_examples=30)
@given(pair=testing.pairs(), bond=testing.bond_numbers())
def test_the_plugin_passes_the_conformance_kit(pair, bond):
    import sys

    sys.path.insert(0, str(PLUGINS / "granucoh-dmt"))
    try:
        from granucoh_dmt import Dmt
    finally:
        sys.path.remove(str(PLUGINS / "granucoh-dmt"))
    testing.check_cohesion_law(Dmt.from_bond(bond, pair), pair)
