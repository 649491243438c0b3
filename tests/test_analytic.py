import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import granucoh
from granucoh import Jkr, Sjkr, Vdw, analytic
from granucoh.studies import testing

LAW_CLASSES = [Sjkr, Jkr, Vdw]


@pytest.mark.parametrize("cls", LAW_CLASSES)
@given(pair=testing.pairs(), bond=testing.bond_numbers())
def test_eq24_limits_are_eq17_and_eq20(cls, pair, bond):
    law = cls.from_bond(bond, pair)
    m, e = pair.lightest_mass, law.cohesion_energy(pair)
    d0, rsum = law.equilibrium_overlap(pair), pair.first.radius + pair.second.radius
    # Eq. 17 and Eq. 20 written out
    eq17 = math.sqrt(e / (0.5 * m))
    eq20 = math.sqrt(e / (m / rsum * d0))
    assert analytic.escape_velocity(law, pair, math.pi / 2) == pytest.approx(eq17, rel=1e-12)
    assert analytic.escape_velocity(law, pair, 0.0) == pytest.approx(eq20, rel=1e-12)
    assert analytic.south_pole_escape_velocity(law, pair) == pytest.approx(eq17, rel=1e-12)
    assert analytic.equatorial_escape_velocity(law, pair) == pytest.approx(eq20, rel=1e-12)


@given(pair=testing.pairs(), bond=testing.bond_numbers(), theta=st.floats(0, math.pi / 2))
def test_eq24_equals_eq25(pair, bond, theta):
    law = Sjkr.from_bond(bond, pair)
    v_eq = analytic.equatorial_escape_velocity(law, pair)
    v_sp = analytic.south_pole_escape_velocity(law, pair)
    eq25 = 1 / math.sqrt(math.cos(theta) ** 2 / v_eq**2 + math.sin(theta) ** 2 / v_sp**2)
    assert analytic.escape_velocity(law, pair, theta) == pytest.approx(eq25, rel=1e-12)


@given(theta=st.floats(0.01, math.pi / 2 - 0.01))
def test_a57_inverts_eq24(theta):
    pair = granucoh.paper_pair()
    law = Sjkr.from_bond(50_000, pair)
    ve = analytic.escape_velocity(law, pair, theta)
    assert analytic.critical_angle(ve, law, pair) == pytest.approx(theta, rel=1e-9, abs=1e-9)
    assert analytic.uncovered_fraction(ve, law, pair) == pytest.approx(1 - math.sin(theta),
                                                                       abs=1e-9)


def test_uncovered_fraction_limits(pair):
    law = Sjkr.from_bond(50_000, pair)
    v_eq = analytic.equatorial_escape_velocity(law, pair)
    v_sp = analytic.south_pole_escape_velocity(law, pair)
    s = analytic.uncovered_fraction(np.array([0.5 * v_sp, v_sp, 2 * v_eq]), law, pair)
    np.testing.assert_allclose(s, [0.0, 0.0, 1.0], atol=1e-12)
    v = np.linspace(v_sp, v_eq, 50)
    assert np.all(np.diff(analytic.uncovered_fraction(v, law, pair)) > 0)


def test_escape_velocity_decreases_from_equator_to_pole(pair):
    # Sec. 4.5: south pole two orders of magnitude below the equator (SJKR, Bo = 500)
    law = Sjkr.from_bond(500, pair)
    theta = np.linspace(0, math.pi / 2, 9)
    ve = analytic.escape_velocity(law, pair, theta)
    assert ve.shape == (9,) and np.all(np.diff(ve) < 0)
    assert 50 < ve[0] / ve[-1] < 500


def test_path_variants(pair):
    sjkr = Sjkr.from_bond(500, pair)
    assert analytic.escape_velocity(sjkr, pair, 0.0, path="to_break") == pytest.approx(
        analytic.escape_velocity(sjkr, pair, 0.0))
    jkr = Jkr.from_bond(500, pair)
    d_e, d_c = jkr.equilibrium_overlap(pair), jkr.break_overlap(pair)
    ratio = analytic.escape_velocity(jkr, pair, 0.0) / analytic.escape_velocity(
        jkr, pair, 0.0, path="to_break")
    assert ratio == pytest.approx(math.sqrt((d_e - d_c) / d_e), rel=1e-12)
    # the south pole does not involve the path
    assert analytic.escape_velocity(jkr, pair, math.pi / 2, path="to_break") == pytest.approx(
        analytic.escape_velocity(jkr, pair, math.pi / 2))


def test_vectorised_over_parameters(pair):
    bonds = np.array([500.0, 5000.0, 33520.0, 50000.0])
    law = Sjkr.from_bond(bonds, pair)
    ve = analytic.escape_velocity(law, pair, 0.0)
    loop = [analytic.escape_velocity(Sjkr.from_bond(b, pair), pair, 0.0) for b in bonds]
    np.testing.assert_allclose(ve, loop, rtol=1e-14)
    grid = analytic.escape_velocity(law, pair, np.linspace(0, 1.5, 5)[:, None])
    assert grid.shape == (5, 4)


@pytest.mark.parametrize("theta", [-0.1, math.pi / 2 + 0.01, math.nan])
def test_bad_theta(theta, pair):
    with pytest.raises(ValueError, match=r"theta must be in \[0, pi/2\] rad"):
        analytic.escape_velocity(Sjkr.from_bond(500, pair), pair, theta)


def test_bad_path_and_wall(pair):
    law = Sjkr.from_bond(500, pair)
    with pytest.raises(ValueError, match="path must be one of"):
        analytic.escape_velocity(law, pair, 0.0, path="zero")
    wall = granucoh.Pair(granucoh.Particle.carrier(), granucoh.Wall())
    with pytest.raises(ValueError, match="carrier radius"):
        analytic.escape_velocity(law, wall, 0.0)
    with pytest.raises(ValueError, match="velocity must be finite and > 0"):
        analytic.critical_angle(-1.0, law, pair)
