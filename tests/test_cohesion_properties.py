"""Hypothesis property tests: each law's closed forms against its own force.

Wide physical ranges (Bond 1-1e6, API radius 0.5-20 um, carrier 20-500 um,
E 1 MPa-10 GPa, the whole valid Poisson range, z_in < z_out).
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import optimize

from granucoh import Jkr, Sjkr, Vdw
from granucoh.studies import testing
from granucoh.laws.jkr import contact_radius_ratio, reduced_overlap

cutoffs = st.tuples(
    st.floats(math.log10(0.1e-9), math.log10(2e-9)).map(lambda x: 10.0**x),
    st.floats(1.01, 1000.0),
).map(lambda t: (t[0], t[0] * t[1]))

LAWS = {
    "sjkr": lambda bond, pair, extra: Sjkr.from_bond(bond, pair),
    "jkr": lambda bond, pair, extra: Jkr.from_bond(bond, pair),
    "jkr_pull_off": lambda bond, pair, extra: Jkr.from_bond(bond, pair, break_at="pull_off_force"),
    "vdw": lambda bond, pair, extra: Vdw.from_bond(bond, pair, inner_cutoff=extra[0],
                                                   outer_cutoff=extra[1]),
}


@pytest.mark.parametrize("name", sorted(LAWS))
@given(pair=testing.pairs(), bond=testing.bond_numbers(), extra=cutoffs)
def test_closed_form_energy_equals_quadrature_of_own_force(name, pair, bond, extra):
    law = LAWS[name](bond, pair, extra)
    testing.check_energy_against_quadrature(law, pair, rtol=1e-8)


@pytest.mark.parametrize("name", sorted(LAWS))
@given(pair=testing.pairs(), bond=testing.bond_numbers(), extra=cutoffs)
def test_net_force_vanishes_at_equilibrium_and_potential_is_consistent(name, pair, bond, extra):
    law = LAWS[name](bond, pair, extra)
    testing.check_equilibrium(law, pair, rtol=1e-9)
    testing.check_potential(law, pair, rtol=1e-9)
    # and the Bond construction hits its target force
    assert law.reference_force(pair) == pytest.approx(bond * pair.lightest_mass * 9.81, rel=1e-12)


@given(pair=testing.pairs(), bond=testing.bond_numbers())
def test_jkr_breaks_at_point_c(pair, bond):
    law = Jkr.from_bond(bond, pair)
    d_e = law.equilibrium_overlap(pair)
    d_c = law.break_overlap(pair)
    # A31: a*_C = 6^(-2/3), where d(delta)/da = 0; delta_C = -(3/2) 6^(-1/3) delta_E
    assert d_c == pytest.approx(-1.5 * 6 ** (-1 / 3) * d_e, rel=1e-13)
    a = optimize.minimize_scalar(reduced_overlap, bounds=(0.01, 1.0), method="bounded",
                                 options={"xatol": 1e-12}).x
    assert a == pytest.approx(6 ** (-2 / 3), rel=1e-5)
    # bonded: force is attractive just above delta_C (5/9 F_P there) and zero below
    just_above, just_below = d_c * (1 - 1e-9), d_c * (1 + 1e-9)
    assert law.normal_force(just_above, pair) == pytest.approx(
        -5 / 9 * law.pull_off_force(pair), rel=1e-3)
    assert law.normal_force(just_below, pair) == 0.0


@given(pair=testing.pairs(), bond=testing.bond_numbers())
def test_sjkr_equilibrium_matches_eq15(pair, bond):
    law = Sjkr.from_bond(bond, pair)
    f_e = bond * pair.lightest_mass * 9.81
    eq15 = (1 / pair.effective_radius * (3 * f_e / (4 * pair.effective_modulus)) ** 2) ** (1 / 3)
    assert law.equilibrium_overlap(pair) == pytest.approx(eq15, rel=1e-12)


@given(st.floats(-1.5 * 6 ** (-1 / 3), 1e6))
def test_jkr_contact_radius_solves_eq_a23_on_the_stable_branch(dstar):
    a = float(contact_radius_ratio(dstar))
    assert a >= 6 ** (-2 / 3) * (1 - 1e-9)
    # residual of delta* = 3 a*^2 - 2 sqrt(a*) relative to its terms
    assert abs(reduced_overlap(a) - dstar) <= 1e-11 * (3 * a * a + 2 * math.sqrt(a))
    # independent root finder on the stable branch
    ref = optimize.brentq(lambda x: reduced_overlap(x) - dstar, 6 ** (-2 / 3), 1e4, xtol=1e-15,
                          rtol=1e-15)
    assert a == pytest.approx(ref, rel=1e-6 if dstar < -0.82 else 1e-11)


def test_jkr_below_point_c_has_no_solution():
    assert np.isnan(contact_radius_ratio(-0.83))


def test_jkr_hysteresis(pair):
    law = Jkr.from_bond(500, pair)
    d = -0.5 * law.equilibrium_overlap(pair)
    assert law.normal_force(d, pair, bonded=False) == 0.0  # approaching: no contact yet
    assert law.normal_force(d, pair, bonded=True) < 0.0  # separating: neck holds
    # at zero overlap a formed contact pulls with 8/9 F_P (a* = (2/3)^(2/3))
    assert law.normal_force(0.0, pair, bonded=False) == pytest.approx(
        -8 / 9 * law.pull_off_force(pair), rel=1e-12)


def test_jkr_break_variants_differ_as_documented(pair):
    paper = Jkr.from_bond(500, pair)
    lammps = Jkr.from_bond(500, pair, break_at="pull_off_force")
    d_e = paper.equilibrium_overlap(pair)
    assert lammps.break_overlap(pair) == pytest.approx(-0.5 * 2 ** (-1 / 3) * d_e, rel=1e-12)
    # the force minimum is the pull-off force F_P
    assert lammps.normal_force(lammps.break_overlap(pair) * (1 - 1e-12), pair) == pytest.approx(
        -lammps.pull_off_force(pair), rel=1e-6)
    assert paper.cohesion_energy(pair) / (paper.pull_off_force(pair) * d_e) == pytest.approx(
        (54 + 6 ** (2 / 3)) / 45, rel=1e-15)
    assert lammps.cohesion_energy(pair) < paper.cohesion_energy(pair)


def test_vdw_force_is_continuous_at_inner_cutoff_and_breaks_at_outer(pair):
    law = Vdw.from_bond(500, pair)
    z_in, z_out = law.inner_cutoff, law.outer_cutoff
    inside, outside = law.cohesive_force(-z_in * (1 - 1e-12), pair), law.cohesive_force(
        -z_in * (1 + 1e-12), pair)
    assert inside == pytest.approx(outside, rel=1e-9)
    assert law.cohesive_force(-z_out * (1 + 1e-12), pair) == 0.0
    assert law.cohesive_force(-z_out, pair) == pytest.approx(
        law.hamaker_constant * 2 * pair.effective_radius / (12 * z_out**2))


def test_sjkr_pull_off_force_is_the_force_minimum(pair):
    law = Sjkr.from_bond(5000, pair)
    res = optimize.minimize_scalar(lambda d: law.normal_force(d, pair),
                                   bounds=(0, law.equilibrium_overlap(pair)), method="bounded",
                                   options={"xatol": 1e-15})
    assert -res.fun == pytest.approx(law.pull_off_force(pair), rel=1e-8)


def test_broken_energy_formula_is_caught(pair):
    """The property check can fail: a law with a wrong closed form is detected."""

    class WrongSjkr(Sjkr):
        def cohesion_energy(self, pair):  # drops the elastic term of A19
            d = self.equilibrium_overlap(pair)
            return 0.5 * self.cohesion_energy_density * math.pi * pair.effective_radius * d**2

    with pytest.raises(AssertionError, match="differs from the quadrature"):
        testing.check_energy_against_quadrature(WrongSjkr.from_bond(500, pair), pair)


def test_laws_are_vectorised(pair):
    for law in (Sjkr.from_bond(500, pair), Jkr.from_bond(500, pair), Vdw.from_bond(500, pair)):
        testing.check_cohesion_law(law, pair)


def test_law_parameters_broadcast_over_bond_arrays(pair):
    bonds = np.array([500.0, 5000.0, 50000.0])
    law = Sjkr.from_bond(bonds, pair)
    assert law.cohesion_energy_density.shape == (3,)
    singles = [Sjkr.from_bond(b, pair).cohesion_energy(pair) for b in bonds]
    np.testing.assert_allclose(law.cohesion_energy(pair), singles, rtol=1e-14)


@pytest.mark.parametrize("make,match", [
    (lambda: Sjkr(-1.0), "cohesion_energy_density must be finite and >= 0"),
    (lambda: Jkr(0.0), "surface_energy must be finite and > 0"),
    (lambda: Jkr(1e-4, break_at="C"), "break_at must be one of"),
    (lambda: Vdw(1e-21, inner_cutoff=1e-9, outer_cutoff=1e-9), "outer_cutoff must be > inner_cutoff"),
    (lambda: Vdw(math.nan), "hamaker_constant must be finite"),
    (lambda: Sjkr.from_bond(0.0, _paper_pair()), "bond must be finite and > 0"),
    (lambda: Vdw.from_bond(500, _paper_pair(), inner_cutoff=1e-10, hamaker_constant=1e-21),
     "at most one of inner_cutoff and hamaker_constant"),
])
def test_bad_law_parameters(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def _paper_pair():
    import granucoh

    return granucoh.paper_pair()
