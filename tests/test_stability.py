"""The fixed-step stability limit: formula, the measured break, enforcement."""

import math
import warnings

import numpy as np
import pytest

import granucoh
from granucoh.integrators import FixedStep
from granucoh.scene import Scene
from granucoh.stability import StabilityWarning, stability


def test_limit_of_the_api_tangential_mode_written_out():
    scene = Scene.paper("wall", "sjkr", 50_000.0, v0=1.0)
    report = stability(scene.model())
    mode = report.limiting_mode
    assert (mode.contact, mode.kind) == ("api-carrier", "tangential")
    pair = granucoh.paper_pair()
    d_e = scene.cohesion.equilibrium_overlap(pair)
    # at twice the equilibrium overlap, as far as the bond's overlap swings in a wall impact
    s_t = 8 * pair.effective_shear_modulus * math.sqrt(pair.effective_radius * 2 * d_e)  # Eq. 5
    api, carrier = pair.first, pair.second
    # contact-point mass: 1/m_t = 1/m1 + R1^2/I1 + 1/m2 + R2^2/I2 (2m/7 for one free sphere)
    m_t = 1 / (1 / api.mass + api.radius**2 / api.moment_of_inertia
               + 1 / carrier.mass + carrier.radius**2 / carrier.moment_of_inertia)
    assert m_t == pytest.approx(2 * api.mass / 7, rel=1e-3)
    assert report.critical_time_step == pytest.approx(2 / math.sqrt(s_t / m_t), rel=1e-12)


def test_paper_time_step_against_the_limit_at_each_table3_bond_number():
    inside = {}
    for bond in (500.0, 5000.0, 33_520.0, 50_000.0):
        limit = stability(Scene.paper("wall", "sjkr", bond, v0=1.0).model()).critical_time_step
        inside[bond] = 6e-7 <= limit
    assert inside == {500.0: True, 5000.0: True, 33_520.0: False, 50_000.0: False}


def _energy_error(factor):
    scene = Scene.paper("impulsive", "sjkr", 50_000.0, v0=0.05, theta=math.radians(30),
                        rolling="none", static_friction=10.0, watch=20.0)  # e = 1, always sticks
    model = scene.model()
    dt = factor * stability(model).critical_time_step
    energy = FixedStep(dt=dt, record_every=1, on_unstable="ignore").run(model).trajectory.energy
    scale = energy["kinetic_translational"][0] + abs(energy["cohesive"][0])
    return np.max(np.abs(energy["total"] - energy["total"][0])) / scale


def test_verlet_breaks_where_the_limit_says():
    """The limit is planned at twice the equilibrium overlap (the swing of a wall impact);
    this run stays near the equilibrium, where the true limit is 2^(1/4) = 1.19 times
    higher: stable below the planned limit, unstable beyond the true one."""
    below, above = _energy_error(0.9), _energy_error(1.3)
    assert below < 0.1 and above > 10.0 and above > 100 * below


def test_time_step_above_the_limit_is_reported():
    unstable = Scene.paper("wall", "sjkr", 50_000.0, v0=1.0).model()
    limit = stability(unstable).critical_time_step
    with pytest.warns(StabilityWarning, match=rf"dt = 6e-07 s is {6e-7 / limit:.2f} x the "
                                              rf"stability limit {limit:.3g} s set by the "
                                              r"api-carrier tangential mode"):
        FixedStep(dt=6e-7).run(unstable)
    with pytest.raises(ValueError, match=f"use dt <= {limit:.3g} s"):
        FixedStep(dt=6e-7, on_unstable="raise").run(unstable)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FixedStep().run(Scene.paper("wall", "sjkr", 500.0, v0=0.1).model())  # auto: silent
    result = FixedStep(dt=3e-7).run(unstable)
    assert result.integrator["critical_time_step"] == pytest.approx(limit, rel=1e-12)


def test_energy_growth_of_an_undamped_frictionless_run_is_reported():
    from granucoh.integrators import NumericalError

    scene = Scene.paper("impulsive", "sjkr", 50_000.0, v0=0.05, theta=math.radians(30),
                        rolling="none", static_friction=0.0, watch=20.0)
    model = scene.model()
    limit = stability(model).critical_time_step
    FixedStep(dt=0.9 * limit).run(model)  # inside: runs
    with pytest.raises(NumericalError, match=r"energy of an undamped, frictionless run changed "
                                             r"by more than half its scale by t = .* unstable; "
                                             rf"dt = {3 * limit:.3g} s is 3.00 x the stability "
                                             r"limit .* set by the api-carrier normal mode"):
        FixedStep(dt=3.0 * limit, on_unstable="ignore").run(model)


def test_auto_time_step():
    low = Scene.paper("wall", "sjkr", 500.0, v0=0.1).model()
    high = Scene.paper("wall", "sjkr", 50_000.0, v0=1.0).model()
    # at the equator the detachment sets no limit: 0.6 of the stability limit
    for model in (low, high):
        r = FixedStep(dt="auto").run(model)  # no StabilityWarning (warnings are errors here)
        assert r.integrator["dt"] == pytest.approx(0.6 * stability(model).critical_time_step)
        assert r.integrator["dt_setting"] == "auto"
    # off the equator 8 steps over the travel to the break point at the normal speed
    pole = Scene.paper("impulsive", "jkr", 500.0, v0=0.016, theta=math.pi / 2).model()
    pair = granucoh.paper_pair()
    law = pole.scene.cohesion
    travel = law.equilibrium_overlap(pair) - law.break_overlap(pair)
    assert FixedStep().run(pole).integrator["dt"] == pytest.approx(travel / (8 * 0.016))
    with pytest.raises(ValueError, match="dt must be a time in s .* or 'auto', got 'fast'"):
        FixedStep(dt="fast")


def test_a_scene_cannot_leave_a_contact_out_of_the_stability_limit():
    """Every contact must have an entry in Scales.overlaps (None: it cannot form); a scene
    that forgets one is refused when its model is built, naming the role."""
    import attrs

    model = Scene.paper("wall", "sjkr", 500).model()
    forgot = {k: x for k, x in model.scales.overlaps.items() if k != "api_wall"}
    with pytest.raises(ValueError, match=r"no entry for the contact role\(s\) \['api_wall'\]"):
        attrs.evolve(model, scales=attrs.evolve(model.scales, overlaps=forgot))
    said = {**forgot, "api_wall": None}  # said not to form: allowed, and out of the limit
    kept = attrs.evolve(model, scales=attrs.evolve(model.scales, overlaps=said))
    assert {m.contact for m in stability(kept).modes} == {"api-carrier", "carrier-wall"}
