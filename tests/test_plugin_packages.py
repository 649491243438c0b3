"""The example plugin package, found the way an installed distribution is found."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

import granucoh
from granucoh import analytic, plugins
from granucoh.studies import testing
from granucoh.cli import main
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import EventDriven, FixedStep
from granucoh.scene import Scene

PLUGINS = Path(__file__).parent.parent / "plugins"


def _install(tmp_path, monkeypatch, *names):
    """Put plugins/granucoh-NAME on the path with the metadata pip would write."""
    for name in names:
        dist = tmp_path / f"granucoh_{name}-0.1.0.dist-info"
        dist.mkdir()
        (dist / "METADATA").write_text(
            f"Metadata-Version: 2.1\nName: granucoh-{name}\nVersion: 0.1.0\n")
        (dist / "entry_points.txt").write_text(f"[granucoh]\n{name} = granucoh_{name}\n")
        monkeypatch.syspath_prepend(str(PLUGINS / f"granucoh-{name}"))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("GRANUCOH_DISABLE_PLUGINS", raising=False)
    plugins.reset_registry()
    return plugins.registry()


@pytest.fixture
def dmt_installed(tmp_path, monkeypatch):
    yield _install(tmp_path, monkeypatch, "dmt")
    plugins.reset_registry()


@pytest.fixture
def both_installed(tmp_path, monkeypatch):
    yield _install(tmp_path, monkeypatch, "dmt", "epsd")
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
    a = find_escape_velocity(wall, FixedStep(dt=3e-7), estimate=False, tol=0.005)
    b = find_escape_velocity(wall, EventDriven(rtol=1e-7), estimate=False, tol=0.005,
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


def test_both_packages_register_side_by_side(both_installed, capsys):
    assert both_installed.laws[("rolling", "epsd")].distribution == "granucoh-epsd"
    assert both_installed.laws[("cohesion", "dmt")].distribution == "granucoh-dmt"
    assert both_installed.errors == []
    assert main(["escape", "--law", "dmt", "--bond", "500", "--rolling", "epsd", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["rolling"] == "epsd" and 0.1 < r["escape_velocity"] < 1.0


def test_epsd_parts_written_out(both_installed):
    from granucoh_epsd import Epsd

    law, pair = Epsd(), granucoh.paper_pair()
    # Ai et al. (2011), model B: k_r = 2.25 k_n mu_r^2 R*^2, M_m = mu_r R* |F_n|,
    # C_r = 2 eta_r sqrt(I_r k_r)
    assert law.rolling_stiffness(3.0, pair, 0.3) == pytest.approx(
        2.25 * 3.0 * 0.09 * pair.effective_radius**2)
    assert law.mobilisation_limit(-2e-9, pair, 0.3) == pytest.approx(0.3 * pair.effective_radius * 2e-9)
    assert law.damping_coefficient(4.0, 1e-20) == pytest.approx(2 * 0.3 * math.sqrt(4e-20))
    testing.check_rolling_law(law, pair)
    with pytest.raises(ValueError, match="viscous_damping must be finite and >= 0"):
        Epsd(viscous_damping=-1.0)


def test_epsd_runs_in_both_integrators_and_sits_between_none_and_cdt(both_installed):
    scene = Scene.paper("wall", "sjkr", np.array([500.0, 5000.0]), rolling="epsd")
    assert scene.model().state_size == 13 + 3  # one spring torque per contact
    fixed = find_escape_velocity(scene, FixedStep(dt=1e-7), estimate=False, tol=0.002)
    ivp = find_escape_velocity(scene, EventDriven(rtol=1e-8), estimate=False, tol=0.002,
                               bracket=(fixed.low - 0.01, fixed.high + 0.01), points=4)
    np.testing.assert_allclose(ivp.escape_velocity, fixed.escape_velocity, atol=0.002)
    free = find_escape_velocity(Scene.paper("wall", "sjkr", np.array([500.0, 5000.0]),
                                            rolling="none"), FixedStep(dt=1e-7),
                                estimate=False, tol=0.002)
    cdt = find_escape_velocity(Scene.paper("wall", "sjkr", np.array([500.0, 5000.0])),
                               FixedStep(dt=1e-7), estimate=False, tol=0.002)
    assert free.escape_velocity[1] < fixed.escape_velocity[1] <= cdt.escape_velocity[1] + 0.002
    run = EventDriven(rtol=1e-9).run(Scene.paper("wall", "sjkr", 500.0, v0=0.1,
                                                 rolling="epsd").model(), record=True)
    e = run.trajectory.energy
    assert e["rolling"][-1] > 0 and abs(e["total"][-1] - e["total"][0]) <= 1e-6 * e["total"][0]


def test_both_plugin_laws_run_in_the_scene_kit(both_installed):
    """DMT and EPSD through short scenes in both integrators, planar and 3-D."""
    from granucoh_dmt import Dmt
    from granucoh_epsd import Epsd

    pair = granucoh.Pair(granucoh.Particle.api(), granucoh.Particle.carrier(), restitution=0.8)
    testing.check_law_in_scenes(cohesion=Dmt.from_bond(500.0, pair))
    testing.check_law_in_scenes(rolling=Epsd())


def test_rolling_laws_pass_the_kit():
    pair = granucoh.paper_pair()
    for law in (granucoh.ConstantDirectionalTorque(), granucoh.NoRollingResistance()):
        testing.check_rolling_law(law, pair)
