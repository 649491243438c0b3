"""The paper's Tables 2 and 4, from the same call the CLI makes."""

import math

import pytest

import granucoh
from granucoh.core import converters

# Table 2: Bo, delta_E (nm, rounded to 1 nm), k (J/m^3, 4 significant figures)
TABLE_2 = [(500, 6, 40_420), (5000, 30, 87_090), (33_520, 105, 164_200), (50_000, 137, 187_500)]


@pytest.mark.parametrize("bond,delta_nm,k", TABLE_2)
def test_table_2(bond, delta_nm, k):
    r = granucoh.cohesion_parameters("sjkr", bond)
    assert round(r["equilibrium_overlap"] * 1e9) == delta_nm
    if bond == 50_000:
        # Ours is 187,634 J/m^3: 0.07 % above the printed 187,500, outside its
        # rounding (docs/reproductions.md, "Where we differ from the paper").
        assert r["k"] == pytest.approx(k, rel=1e-3)
    else:
        assert float(f"{r['k']:.4g}") == k


def test_table_4_sjkr_and_jkr():
    assert float(f"{granucoh.cohesion_parameters('sjkr', 500)['k']:.4g}") == 40_420
    gamma_jkr = granucoh.cohesion_parameters("jkr", 500)["surface_energy"]
    assert round(gamma_jkr * 1e3, 3) == 0.086  # mJ/m^2


def test_table_4_vdw():
    r = granucoh.cohesion_parameters("vdw", 500)
    assert (r["z_in"], r["z_out"]) == (0.4e-9, 6.0e-9)  # Table 4 cut-offs are our defaults
    # Bond construction: F_c = F_E, gamma_vdw = 3/4 gamma_jkr (A47) = 0.064 mJ/m^2 ...
    gamma_jkr = granucoh.cohesion_parameters("jkr", 500)["surface_energy"]
    assert r["surface_energy"] == pytest.approx(0.75 * gamma_jkr, rel=1e-12)
    assert round(r["surface_energy"] * 1e3, 3) == 0.064
    assert r["force"] == pytest.approx(r["pull_off_force"], rel=1e-12)
    # ... and the Hamaker constant that keeps the force continuous at z_in
    assert float(f"{r['hamaker']:.2g}") == 7.8e-22
    # Table 4's printed gamma_vdw = 0.062 mJ/m^2 is MFIX's A / (24 pi z_in^2) for its
    # printed A = 7.5e-22 J and z_in = 0.4 nm (3.4 % below F_E): the converter gives it.
    mfix = converters.vdw_from_mfix(7.5e-22, 0.4e-9, 6.0e-9)
    assert round(mfix.surface_energy * 1e3, 3) == 0.062
    # Fixing the paper's A instead moves z_in to 0.39 nm, which still rounds to Table 4's 0.4
    fixed = granucoh.cohesion_parameters("vdw", 500, hamaker_constant=7.5e-22)
    assert round(fixed["z_in"] * 1e9, 1) == 0.4 and fixed["hamaker"] == 7.5e-22


def test_bond_500_force_is_38_nN():
    # Eq. 14 written out: F_E = Bo * 4/3 pi R^3 rho * g; Sec. 4.7 prints "F = 3.8 nN"
    f = granucoh.cohesion_parameters("sjkr", 500)["force"]
    assert f == pytest.approx(500 * 4 / 3 * math.pi * (5e-6) ** 3 * 1500 * 9.81, rel=1e-14)
    assert abs(f * 1e9 - 3.8) < 0.1


def test_bond_number_inverts_the_reference_force():
    pair = granucoh.paper_pair()
    assert granucoh.bond_number(granucoh.reference_force(33_520, pair), pair) == pytest.approx(
        33_520, rel=1e-14)
    with pytest.raises(ValueError, match="force must be finite and > 0"):
        granucoh.bond_number(-1.0, pair)
