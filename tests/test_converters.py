"""Each converter checked against the other code's own force formula, written out here."""

import math

import numpy as np
import pytest

from granucoh.core import converters


@pytest.fixture
def radii():
    return 5e-6, 100e-6


def test_liggghts_sjkr(radii, pair):
    # LIGGGHTS-PUBLIC doc/gran_cohesion_sjkr: F = k A, sphere-sphere intersection area
    # A = pi/4 ((d-Ri-Rj)(d+Ri-Rj)(d-Ri+Rj)(d+Ri+Rj)) / d^2 (taken positive)
    k_liggghts = 12_345.0
    ri, rj = radii
    delta = 1e-4 * pair.effective_radius
    d = ri + rj - delta
    area = abs(math.pi / 4 * ((d - ri - rj) * (d + ri - rj) * (d - ri + rj) * (d + ri + rj)) / d**2)
    theirs = k_liggghts * area
    ours = converters.sjkr_from_liggghts(k_liggghts).cohesive_force(delta, pair)
    assert ours == pytest.approx(theirs, rel=1e-12)  # the lens law: exact
    first_order = converters.sjkr_from_liggghts(k_liggghts, exact=False)
    assert first_order.area == "hertz"
    assert first_order.cohesive_force(delta, pair) == pytest.approx(theirs, rel=2e-4)  # O(delta/R*)
    assert abs(first_order.cohesive_force(delta, pair) - theirs) > 1e-5 * theirs


def test_liggghts_sjkr2(pair):
    # LIGGGHTS-PUBLIC doc/gran_cohesion_sjkr2: F = k A, A = 2 pi delta_n (2 R*)
    k_liggghts, delta = 12_345.0, 3e-9
    theirs = k_liggghts * 2 * math.pi * delta * (2 * pair.effective_radius)
    ours = converters.sjkr_from_liggghts(k_liggghts, model="sjkr2").cohesive_force(delta, pair)
    assert ours == pytest.approx(theirs, rel=1e-14)


def _jkr_by_contact_radius(a, pair, work_of_adhesion):
    """JKR (Johnson, Kendall & Roberts 1971) with work of adhesion w."""
    e, r = pair.effective_modulus, pair.effective_radius
    w = work_of_adhesion
    force = 4 * e * a**3 / (3 * r) - math.sqrt(8 * math.pi * w * e * a**3)
    delta = a**2 / r - math.sqrt(2 * math.pi * w * a / e)
    return delta, force


def test_edem_jkr(pair):
    # EDEM's JKR "surface energy" gamma_E is the work of adhesion w (pull-off 3/2 pi gamma_E R*)
    gamma_edem = 2.0e-4
    law = converters.jkr_from_edem(gamma_edem)
    assert law.pull_off_force(pair) == pytest.approx(1.5 * math.pi * gamma_edem * pair.effective_radius)
    a_e = law.equilibrium_contact_radius(pair)
    for a in a_e * np.array([0.7, 1.0, 1.5, 4.0]):  # stable branch (a > 6^(-2/3) a_E)
        delta, theirs = _jkr_by_contact_radius(a, pair, work_of_adhesion=gamma_edem)
        assert law.normal_force(delta, pair) == pytest.approx(theirs, rel=1e-9)


def test_lammps_jkr(pair):
    # LAMMPS doc/src/pair_granular: F_ne = 4 E a^3 / (3 R) - 2 pi a^2 sqrt(4 gamma E / (pi a)),
    # delta = a^2 / R - 2 sqrt(pi gamma a / E), pull-off 3 pi gamma R, break at the force minimum
    gamma = 1.0e-4
    law = converters.jkr_from_lammps(gamma)
    e, r = pair.effective_modulus, pair.effective_radius
    for a in law.equilibrium_contact_radius(pair) * np.array([0.7, 1.0, 1.5, 4.0]):
        theirs = 4 * e * a**3 / (3 * r) - 2 * math.pi * a**2 * math.sqrt(4 * gamma * e / (math.pi * a))
        delta = a**2 / r - 2 * math.sqrt(math.pi * gamma * a / e)
        assert law.normal_force(delta, pair) == pytest.approx(theirs, rel=1e-9)
    # LAMMPS pulloff_distance: a0 = (9 pi gamma R^2 / (4 E))^(1/3), delta = a0^2/R - 2 sqrt(pi gamma a0/E)
    a0 = (9 * math.pi * gamma * r**2 / (4 * e)) ** (1 / 3)
    lammps_break = a0**2 / r - 2 * math.sqrt(math.pi * gamma * a0 / e)
    assert law.break_overlap(pair) == pytest.approx(lammps_break, rel=1e-12)
    assert law.pull_off_force(pair) == pytest.approx(3 * math.pi * gamma * r)


def test_mfix_vdw(pair, radii):
    # MFIX calc_force_dem: EQ_RADIUS = 2 Ri Rj / (Ri + Rj); with ASPERITIES = 0,
    # FORCE_COH = HAMAKER * EQ_RADIUS / (12 z^2) for z_in < z < z_out,
    # 2 pi SURFACE_ENERGY EQ_RADIUS below z_in, SURFACE_ENERGY = HAMAKER / (24 pi z_in^2)
    hamaker, z_in, z_out = 7.5e-22, 0.4e-9, 6e-9
    ri, rj = radii
    eq_radius = 2 * ri * rj / (ri + rj)
    surface_energy = hamaker / (24 * math.pi * z_in**2)
    law = converters.vdw_from_mfix(hamaker, z_in, z_out)
    for z in (0.5e-9, 2e-9, 5.9e-9):
        theirs = hamaker * eq_radius / (12 * z**2)
        assert law.cohesive_force(-z, pair) == pytest.approx(theirs, rel=1e-13)
    for z in (0.2e-9, 0.0, -1e-9):
        theirs = 2 * math.pi * surface_energy * eq_radius
        assert law.cohesive_force(-z, pair) == pytest.approx(theirs, rel=1e-13)
    assert law.surface_energy == pytest.approx(surface_energy, rel=1e-15)
    assert law.cohesive_force(-6.1e-9, pair) == 0.0


def test_converter_bad_input():
    with pytest.raises(ValueError, match="asperities must be 0"):
        converters.vdw_from_mfix(7.5e-22, 0.4e-9, 6e-9, asperities=1e-8)
    with pytest.raises(ValueError, match="model must be 'sjkr' or 'sjkr2'"):
        converters.sjkr_from_liggghts(1.0, model="sjkr3")
    with pytest.raises(ValueError, match="cohesion_energy_density must be finite and >= 0"):
        converters.sjkr_from_liggghts(-1.0)
    with pytest.raises(ValueError, match="surface_energy must be finite and > 0"):
        converters.jkr_from_edem(np.nan)


def test_inverse_converters_round_trip(pair):
    """export's converters are the inverses of the importing ones, exactly."""
    from granucoh.core.converters import (jkr_from_lammps, jkr_to_lammps, sjkr_from_liggghts,
                                     sjkr_to_liggghts)
    from granucoh.laws import Jkr, Sjkr

    for law in (Sjkr(40424.5), Sjkr(20212.0, area="lens")):
        model, k_l = sjkr_to_liggghts(law)
        back = sjkr_from_liggghts(k_l, model)
        assert back.cohesion_energy_density == pytest.approx(law.cohesion_energy_density,
                                                             rel=1e-15)
        assert back.cohesive_force(5e-9, pair) == pytest.approx(law.cohesive_force(5e-9, pair),
                                                                rel=1e-14)
    gamma, exact = jkr_to_lammps(Jkr(0.086e-3, break_at="pull_off_force"))
    assert exact and jkr_from_lammps(gamma).surface_energy == 0.086e-3
    assert not jkr_to_lammps(Jkr(0.086e-3))[1]  # point C has no LAMMPS equal
    with pytest.raises(ValueError, match="Sjkr"):
        sjkr_to_liggghts(Jkr(0.086e-3))
