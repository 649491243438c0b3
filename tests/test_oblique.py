"""The oblique scene: the paper's normal impact generalised to an impact angle and a spin."""

import json
import math

import attrs
import numpy as np
import pytest

from granucoh.cli import main
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.scene import Scene

FIXED = FixedStep(dt=3e-7)


def _escape(scene):
    return float(find_escape_velocity(scene, FIXED, estimate=False, tol=2e-4).escape_velocity)


def test_a_normal_oblique_impact_is_the_wall_scene_exactly():
    for theta in (0.0, 0.5):
        wall = Scene.paper("wall", "sjkr", 500.0, theta=theta)
        oblique = Scene.paper("oblique", "sjkr", 500.0, theta=theta)
        assert _escape(oblique) == _escape(wall)
        mirrored = Scene.paper("oblique", "sjkr", 500.0, theta=theta, phi=math.pi)
        assert _escape(mirrored) == pytest.approx(_escape(wall), rel=1e-12)
    auto = find_escape_velocity(Scene.paper("oblique", "sjkr", 500.0))
    assert float(auto.escape_velocity) == float(
        find_escape_velocity(Scene.paper("wall", "sjkr", 500.0)).escape_velocity)


def test_without_friction_only_the_normal_component_counts():
    """mu_s = 0 everywhere: the tangential velocity is a common drift (Galilean invariance),
    so v_e(alpha) cos(alpha) is the normal impact's v_e, and nothing spins."""
    normal = _escape(Scene.paper("wall", "sjkr", 500.0, theta=0.3, static_friction=0.0))
    alpha = math.radians(40.0)
    oblique = Scene.paper("oblique", "sjkr", 500.0, theta=0.3, static_friction=0.0,
                          alpha=alpha)
    assert _escape(oblique) * math.cos(alpha) == pytest.approx(normal, rel=5e-4)
    run = FIXED.run(attrs.evolve(oblique, v0=0.5 * normal).model(), record=True)
    assert np.all(run.trajectory.omega == 0.0)


def test_the_carrier_leaves_a_sliding_impact_with_the_coulomb_jump():
    """Sliding throughout (tan alpha > 7/2 mu (1 + e)): v_t' = v_t - mu (1 + e) v_n and
    R w' = 5/2 mu (1 + e) v_n, the rigid-body result (the API is 1/8000 of the mass)."""
    mu, alpha, v0, rc = 0.1, math.radians(70.0), 0.05, 100e-6
    scene = Scene.paper("oblique", "sjkr", 500.0, alpha=alpha, v0=v0, rolling="none",
                        pair_coefficients={"carrier_wall": {"static_friction": mu}})
    tr = FixedStep(dt=3e-7, record_every=20).run(scene.model(), record=True).trajectory
    carrier = tr.bodies.index("carrier")
    vt, vn = v0 * math.sin(alpha), v0 * math.cos(alpha)
    e_n = tr.vz[-1, carrier] / vn
    assert e_n == pytest.approx(1.0, rel=0.01)
    assert tr.vx[-1, carrier] == pytest.approx(vt - mu * (1 + e_n) * vn, rel=0.01)
    assert tr.omega[-1, carrier] * rc == pytest.approx(2.5 * mu * (1 + e_n) * vn, rel=0.01)


def test_the_scene_decides_its_space():
    def size(**kw):
        return Scene.paper("oblique", "sjkr", 500.0, alpha=0.5, **kw).model().describe()[
            "state_size"]

    assert size() == size(phi=math.pi) == size(spin=(0.0, 300.0, 0.0)) == 13  # planar
    assert size(phi=math.pi / 2) == size(spin=(100.0, 0.0, 0.0)) == 27  # 3-D
    planar = Scene.paper("oblique", "sjkr", 500.0, alpha=0.5, spin=(0.0, 300.0, 0.0))
    full = Scene.paper("oblique", "sjkr", 500.0, alpha=0.5, spin=(0.0, 300.0, 0.0),
                       planar=False)
    assert _escape(planar) == pytest.approx(_escape(full), rel=1e-9)


def test_the_leading_side_comes_off_first():
    """The carrier is braked along x: the API ahead of it is pulled off (a load along its
    bond, like the south pole's in a normal impact), the one behind is pressed on."""
    alpha = math.radians(45.0)
    lead = _escape(Scene.paper("oblique", "sjkr", 500.0, alpha=alpha))
    trail = _escape(Scene.paper("oblique", "sjkr", 500.0, alpha=alpha, phi=math.pi))
    normal = _escape(Scene.paper("wall", "sjkr", 500.0))
    assert lead < normal < trail


def test_cli_oblique(capsys):
    assert main(["escape", "--scene", "oblique", "--alpha", "30", "--phi", "180", "--spin",
                 "0,100,0", "--law", "sjkr", "--bond", "500", "--dt", "3e-7", "--no-estimate",
                 "--tol", "0.002", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["scene"] == "oblique" and r["inputs"]["alpha_deg"] == 30.0
    assert r["inputs"]["spin"] == [0.0, 100.0, 0.0]
    assert main(["escape", "--scene", "oblique", "--alpha", "90", "--law", "sjkr",
                 "--bond", "500"]) == 2


def test_a_scene_file_sweeps_the_impact_angle(tmp_path):
    from granucoh.studies import sweep

    spec = sweep.parse_scene_file('[scene]\nkind = "oblique"\n[search]\ndt = 3e-7\ntol = 0.002\n'
                                  'estimate = false\n[sweep]\nalpha_deg = [0, 45]\n')
    out = tmp_path / "a.csv"
    sweep.run_sweep(spec, out, progress=False)
    import csv

    rows = list(csv.DictReader(out.open()))
    assert [r["alpha_deg"] for r in rows] == ["0.0", "45.0"]
    assert float(rows[1]["escape_velocity"]) < float(rows[0]["escape_velocity"])


def test_a_sticking_impact_leaves_rolling_at_five_sevenths_once_the_spring_is_damped():
    """Sticking (tan alpha < 7/2 mu (1 + e)): the rigid-body limit is pure rolling at 5/7 v_t
    (Appendix A's). Hertz-Mindlin reaches it when the tangential spring's energy is damped
    (e = 0.05 damps both directions); undamped (e = 1) the spring gives it back and the
    carrier leaves with a tangential rebound instead (Maw, Barber & Fawcett 1976)."""
    alpha, v0, rc = math.radians(10.0), 0.05, 100e-6
    vt = v0 * math.sin(alpha)

    def leaves(e):
        scene = Scene.paper("oblique", "sjkr", 500.0, alpha=alpha, v0=v0, rolling="none",
                            pair_coefficients={"carrier_wall": {"static_friction": 0.9,
                                                                "restitution": e}})
        tr = FixedStep(dt=3e-7, record_every=20).run(scene.model(), record=True).trajectory
        c = tr.bodies.index("carrier")
        return tr.vx[-1, c] / vt, tr.omega[-1, c] * rc / vt

    v, w = leaves(0.05)
    assert v == pytest.approx(5 / 7, rel=0.005) and w == pytest.approx(5 / 7, rel=0.005)
    v, w = leaves(1.0)
    assert abs(v - 5 / 7) > 0.1  # the undamped spring's rebound
