"""granucoh.studies.testing: every shipped law passes the conformance kit; broken laws are caught."""

import math

import attrs
import numpy as np
import pytest
from hypothesis import given, settings

import granucoh
from granucoh import Jkr, Sjkr, Vdw
from granucoh.studies import testing

LAWS = {
    "sjkr": Sjkr.from_bond,
    "jkr": Jkr.from_bond,
    "jkr_pull_off": lambda b, p: Jkr.from_bond(b, p, break_at="pull_off_force"),
    "vdw": Vdw.from_bond,
}


@pytest.mark.parametrize("name", sorted(LAWS))
@settings(max_examples=25)
@given(pair=testing.pairs(), bond=testing.bond_numbers())
def test_built_in_laws_pass_the_kit(name, pair, bond):
    testing.check_cohesion_law(LAWS[name](bond, pair), pair)


@attrs.frozen
class Stepped(Sjkr):
    """SJKR with an undeclared jump in its attraction at half the equilibrium overlap."""

    def cohesive_force(self, overlap, pair):
        d_e = self.equilibrium_overlap(pair)
        step = 0.05 * self.cohesion_energy_density * math.pi * pair.effective_radius * d_e
        return super().cohesive_force(overlap, pair) + np.where(
            np.asarray(overlap) > 0.5 * d_e, step, 0.0)


@attrs.frozen
class ScalarOnly(Sjkr):
    """SJKR written with math on floats: not vectorised."""

    def cohesive_force(self, overlap, pair):
        return self.cohesion_energy_density * math.pi * pair.effective_radius * max(overlap, 0.0)


@attrs.frozen
class Singular(Sjkr):
    """SJKR whose potential is NaN in part of the declared range."""

    def cohesive_potential(self, overlap, pair):
        d = np.asarray(overlap, dtype=float)
        d_e = self.equilibrium_overlap(pair)
        bad = (d > 0.2 * d_e) & (d < 0.3 * d_e)
        return np.where(bad, np.nan, super().cohesive_potential(d, pair))


@attrs.frozen
class WrongEquilibrium(Sjkr):
    def equilibrium_overlap(self, pair):
        return 1.1 * super().equilibrium_overlap(pair)


@pytest.mark.parametrize("cls,check,message", [
    (Stepped, testing.check_continuity, r"the force jumps by .* N at overlap 3.18\d*e-09 m, but "
                                        r"the law declares no discontinuity there"),
    (ScalarOnly, testing.check_vectorised, r"normal_force is not vectorised: an array of "
                                           r"overlaps raised (TypeError|ValueError)"),
    (Singular, testing.check_finite, r"potential_energy is not finite at overlap"),
    (WrongEquilibrium, testing.check_equilibrium, r"net normal force at the equilibrium overlap"),
])
def test_broken_laws_are_caught_with_a_message(cls, check, message):
    pair = granucoh.paper_pair()
    law = cls.from_bond(500, pair)
    with pytest.raises(AssertionError, match=message):
        check(law, pair)
    with pytest.raises(AssertionError):
        testing.check_cohesion_law(law, pair)
