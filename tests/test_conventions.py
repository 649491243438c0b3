"""Convention sets (paper, LAMMPS, LIGGGHTS), each checked against the code's own formulas,
and friction of a bonded JKR contact in tension.

The LAMMPS formulas are those of the ``pair_style granular`` documentation, written out
here independently (JKR normal model, ``mindlin`` tangential model, ``Fncrit``)::

    F_ne = 4 E a^3 / (3 R) - 2 pi a^2 sqrt(4 gamma E / (pi a)),
    delta = a^2 / R - 2 sqrt(pi gamma a / E),
    contact kept until delta = -(3 pi^2 gamma^2 R / (16 E^2))^(1/3)   (the force minimum),
    k_t = 8 G a,   |F_t| <= mu |F_ne + 2 F_pulloff|,   F_pulloff = 3 pi gamma R,

with E the effective modulus E* and R the effective radius.
"""

import math

import attrs
import numpy as np
import pytest
from scipy import integrate

from granucoh import analytic, api
from granucoh.core import conventions
from granucoh.studies.escape import find_escape_velocity
from granucoh.laws.sjkr import Sjkr
from granucoh.scene import Scene


def lammps_jkr(a, gamma, pair):
    """(delta, F_ne) of LAMMPS's JKR at contact radius a."""
    e, r = pair.effective_modulus, pair.effective_radius
    force = 4 * e * a**3 / (3 * r) - 2 * math.pi * a**2 * np.sqrt(4 * gamma * e / (math.pi * a))
    delta = a**2 / r - 2 * np.sqrt(math.pi * gamma * a / e)
    return delta, force


def lammps_pulloff_distance(gamma, pair):
    e, r = pair.effective_modulus, pair.effective_radius
    return (3 * math.pi**2 * gamma**2 * r / (16 * e**2)) ** (1 / 3)


def lammps_scene(kind="impulsive", **kwargs):
    return Scene.paper(kind, "jkr", kwargs.pop("bond", 500.0), conventions="lammps", **kwargs)


def test_each_set_switches_every_item_at_once():
    paper, lmp, lig = (conventions.get(n) for n in ("paper", "lammps", "liggghts"))
    assert (paper.jkr_break, paper.cap_force, paper.sjkr_area) == (
        "max_separation", "paper", "hertz")
    assert (lmp.jkr_break, lmp.cap_force) == ("pull_off_force", "pulloff_shifted")
    assert (lig.cap_force, lig.rolling_force, lig.sjkr_area) == ("contact", "elastic", "lens")
    jkr = lammps_scene()
    assert jkr.cohesion.break_at == "pull_off_force" and jkr.contact.cap_force == "pulloff_shifted"
    sjkr = Scene.paper("wall", "sjkr", 500.0, conventions="liggghts")
    assert sjkr.cohesion.area == "lens" and sjkr.contact.cap_force == "contact"
    # a law option given explicitly wins over the set's default
    assert Scene.paper("wall", "sjkr", 500.0, conventions="liggghts",
                       law_options={"area": "hertz"}).cohesion.area == "hertz"
    with pytest.raises(ValueError, match="conventions must be one of 'paper', 'lammps'"):
        conventions.get("edem")


def test_lammps_jkr_force_overlap_curve_matches_pair_granular():
    scene = lammps_scene()
    law, pair = scene.cohesion, scene.api_carrier_pair()
    gamma = law.surface_energy
    a_break = (9 * math.pi * gamma * pair.effective_radius**2 / (4 * pair.effective_modulus)) ** (1 / 3)
    a = np.geomspace(a_break * (1 + 1e-9), 20 * a_break, 60)  # tension to deep compression
    delta, force = lammps_jkr(a, gamma, pair)
    assert np.any(delta < 0) and np.any(delta > 0)
    np.testing.assert_allclose(law.normal_force(delta, pair), force, rtol=1e-9,
                               atol=1e-12 * law.pull_off_force(pair))
    np.testing.assert_allclose(law.contact_radius(delta, pair), a, rtol=1e-9)
    # the contact breaks where LAMMPS's does: at the pull-off distance (the force minimum)
    assert law.break_overlap(pair) == pytest.approx(-lammps_pulloff_distance(gamma, pair),
                                                    rel=1e-12)
    assert law.pull_off_force(pair) == pytest.approx(3 * math.pi * gamma * pair.effective_radius)


def _contact_at(scene, overlap, bonded=True, velocity=(0.0, -0.01), dt=1e-9):
    """Forces of the API–carrier contact of the impulsive scene (API at the equator, carrier
    fixed) at the given overlap, the API moving at ``velocity`` (x: along the normal, away
    from the carrier; z: sliding), after one step of dt and after a long slide (spring at
    its limit)."""
    model = scene.model()
    system, state = model.system, model.initial
    reach = scene.api.radius + scene.carrier.radius
    history = ({"bonded": np.array(bonded), "spring": (np.array(0.0),)},)
    state = state.replace(position=np.array([[reach - overlap, 0.0]]),
                          velocity=np.array([list(velocity)]), history=history)
    _, one = system.assemble(state, dt).contacts[0]
    _, far = system.assemble(state, 1e3 * dt).contacts[0]
    return one, far


@pytest.mark.parametrize("conv", ["paper", "lammps"])
def test_a_bonded_jkr_api_in_tension_resists_sliding(conv):
    scene = Scene.paper("impulsive", "jkr", 500.0, theta=0.0, rolling="none", conventions=conv)
    law, pair = scene.cohesion, scene.api_carrier_pair()
    overlap = 0.5 * law.break_overlap(pair)  # in tension, still bonded
    one, far = _contact_at(scene, overlap)
    assert one.active and one.fn < 0  # bonded, pulled
    a = float(law.contact_radius(overlap, pair))
    # Mindlin spring from the JKR contact radius: |F_t| = 8 G* a |v_t| dt after one step
    assert abs(float(one.ft[0])) == pytest.approx(8 * pair.effective_shear_modulus * a
                                                  * 0.01 * 1e-9, rel=1e-9)
    # Coulomb cap: Thornton & Yin / LAMMPS Fncrit, mu |F_JKR + 2 F_P| (non-zero in tension)
    cap = pair.static_friction * abs(float(law.normal_force(overlap, pair))
                                     + 2 * law.pull_off_force(pair))
    assert abs(float(far.ft[0])) == pytest.approx(cap, rel=1e-9) and cap > 0
    # the same pull, bond already broken: no contact, no friction
    loose, _ = _contact_at(scene, overlap, bonded=False)
    assert not loose.active and float(loose.ft[0]) == 0.0


def test_the_paper_set_keeps_eq4_for_additive_cohesion():
    scene = Scene.paper("impulsive", "sjkr", 500.0, theta=0.0, rolling="none")
    law, pair = scene.cohesion, scene.api_carrier_pair()
    overlap = law.equilibrium_overlap(pair)
    _, far = _contact_at(scene, overlap)
    hertz = 4 / 3 * pair.effective_modulus * math.sqrt(pair.effective_radius) * overlap**1.5
    assert abs(float(far.ft[0])) == pytest.approx(pair.static_friction * hertz, rel=1e-9)


def test_lammps_jkr_escape_velocity_at_the_south_pole_is_eq17_with_lammps_energy():
    """The API leaves the fixed carrier when its kinetic energy covers the work from the
    equilibrium to LAMMPS's pull-off distance, integrated here from LAMMPS's formulas."""
    scene = lammps_scene(theta=math.pi / 2)
    law, pair = scene.cohesion, scene.api_carrier_pair()
    gamma = law.surface_energy
    a_e = law.equilibrium_contact_radius(pair)
    a_p = (9 * math.pi * gamma * pair.effective_radius**2 / (4 * pair.effective_modulus)) ** (1 / 3)

    def work(a):  # -F dDelta/da
        _, f = lammps_jkr(a, gamma, pair)
        h = 1e-7 * a
        d_delta = (lammps_jkr(a + h, gamma, pair)[0] - lammps_jkr(a - h, gamma, pair)[0]) / (2 * h)
        return -f * d_delta

    energy, _ = integrate.quad(work, a_p, a_e, epsabs=0.0, epsrel=1e-12)
    assert law.cohesion_energy(pair) == pytest.approx(energy, rel=1e-7)
    v_lammps = math.sqrt(2 * energy / scene.api.mass)  # Eq. 17 (the carrier is fixed)
    assert float(analytic.south_pole_escape_velocity(law, pair)) == pytest.approx(v_lammps,
                                                                                 rel=1e-7)
    r = find_escape_velocity(scene)
    assert r.met and abs(float(r.escape_velocity) - v_lammps) <= float(r.error_estimate)
    # and it differs from the paper's (point C) by more than the error
    paper = find_escape_velocity(Scene.paper("impulsive", "jkr", 500.0, theta=math.pi / 2))
    gap = abs(float(paper.escape_velocity) - float(r.escape_velocity))
    assert gap > 10 * (float(r.error_estimate) + float(paper.error_estimate))


def test_lammps_jkr_wall_impact_and_the_cli_name_the_set(capsys):
    from granucoh.cli import main

    assert main(["escape", "--law", "jkr", "--bond", "500", "--conventions", "lammps",
                 "--accuracy", "0.01", "--json"]) == 0
    import json

    r = json.loads(capsys.readouterr().out)
    assert r["conventions"] == "lammps" and r["met"] is True
    assert r["inputs"]["conventions"]["cap_force"] == "pulloff_shifted"
    assert r["inputs"]["law_options"]["break_at"] == "pull_off_force"
    paper = api.escape(law="jkr", bond=500.0, accuracy=0.01)
    # breaking earlier (force minimum before point C) lowers v_e
    assert r["escape_velocity"] < paper["escape_velocity"] - r["error_estimate"]


def test_liggghts_sjkr_matches_the_papers_law_only_to_first_order():
    """``sjkr`` (lens area) with k/2 against the paper's law: the gap grows with Bo."""
    bonds = np.array([2000.0, 20000.0, 100000.0])
    paper = Scene.paper("wall", "sjkr", bonds)
    k = paper.cohesion.cohesion_energy_density
    lens = attrs.evolve(paper, cohesion=Sjkr(k / 2, area="lens"))
    a = find_escape_velocity(paper, accuracy=1e-3)
    b = find_escape_velocity(lens, accuracy=1e-3)
    ratio = a.escape_velocity / b.escape_velocity
    err = (a.error_estimate / a.escape_velocity + b.error_estimate / b.escape_velocity)
    assert np.all(np.diff(ratio) > 0) and np.all(ratio > 1 - err)
    assert abs(ratio[0] - 1) < 0.003 and ratio[2] - 1 > 0.01  # first order: close at low Bo
    # sjkr2 with k/4 is the paper's law exactly
    from granucoh.core.converters import sjkr_from_liggghts

    exact = sjkr_from_liggghts(k[0] / 4, model="sjkr2")
    pair = paper.api_carrier_pair()
    d = np.linspace(0, 3, 7) * paper.cohesion.equilibrium_overlap(pair)[0]
    np.testing.assert_allclose(exact.cohesive_force(d, pair),
                               Sjkr(k[0]).cohesive_force(d, pair), rtol=1e-14)


def test_liggghts_rolling_torque_uses_the_elastic_force_without_damping():
    """LIGGGHTS ``rolling_friction cdt``: mu_r R* k_n delta; the paper's Eq. 6: mu_r R* |F_n|
    with Eq. 4's F_n, damping included."""
    limits = {}
    for conv in ("paper", "liggghts"):
        scene = Scene.paper("impulsive", "sjkr", 500.0, theta=0.0, restitution=0.5,
                            conventions=conv)
        law, pair = scene.cohesion, scene.api_carrier_pair()
        overlap = law.equilibrium_overlap(pair)
        one, _ = _contact_at(scene, overlap, velocity=(-0.01, 0.0))  # approaching
        limits[conv] = float(np.max(np.abs(one.limit)))
        hertz = 4 / 3 * pair.effective_modulus * math.sqrt(pair.effective_radius) * overlap**1.5
        scale = pair.rolling_friction * pair.effective_radius
        expected = hertz if conv == "liggghts" else hertz + float(one.damping)
        assert limits[conv] == pytest.approx(scale * expected, rel=1e-9)
    assert limits["paper"] > limits["liggghts"]  # damping adds to the paper's
