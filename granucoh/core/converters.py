"""Converters from other DEM codes' cohesion parameters to granucoh's.

The same symbol means different forces in different codes. granucoh keeps one
meaning per parameter (the paper's) and converts::

    ========================  =====================================  ===========================
    code and keyword          their force                            granucoh
    ========================  =====================================  ===========================
    LIGGGHTS ``sjkr``         k_L * (sphere–sphere lens area)        Sjkr(k_L, area="lens") exactly;
                                                                     k = 2 k_L to first order
    LIGGGHTS ``sjkr2``        k_L * 2 pi delta (2 R*)                k = 4 k_L exactly
    EDEM JKR "surface         pull-off 3/2 pi gamma_E R*: gamma_E    gamma = gamma_E / 2
    energy"                   is a work of adhesion w = 2 gamma
    LAMMPS ``jkr``            pull-off 3 pi gamma R*, breaks at      gamma = gamma_L,
                              the force minimum                      break_at="pull_off_force"
    MFIX ``HAMAKER_CONSTANT``,  A EQ_R / (12 z^2), EQ_R = 2 R*;       Vdw(A, z_in, z_out),
    ``VDW_INNER_CUTOFF``,     2 pi gamma EQ_R inside z_in with       gamma = A / (24 pi z_in^2)
    ``VDW_OUTER_CUTOFF``,     gamma = A / (24 pi z_in^2)
    ``ASPERITIES``
    ========================  =====================================  ===========================

LIGGGHTS ``sjkr2`` with k_L = k / 4 is the paper's SJKR exactly. LIGGGHTS
``sjkr`` multiplies k_L by the lens area, 2 pi R* delta (1 - O(delta / R*)), so
the paper's law with k = 2 k_L matches it only to first order; granucoh's
``Sjkr(k_L, area="lens")`` is its exact equal (the default of
:func:`sjkr_from_liggghts`). The first-order gap grows with the Bond number
(larger overlaps): in LIGGGHTS 3.8 runs of the wall scene (Bo 2000, 20,000,
100,000) the paper's law over ``sjkr`` with k_L = k / 2 gave ratios 1.001, 1.006
and 1.017 in v_e; granucoh's wall scene with the lens law at k / 2 gives 1.002,
1.009 and 1.030 (``tests/test_conventions.py``). The same sign and growth; the
remaining difference of up to 1.3 % at Bo = 100,000 is not explained: the
LIGGGHTS set-ups (wall contact, time step) are not in this repository. Each
converter is tested against the other code's own formula written out in
``tests/test_converters.py``.
"""

from __future__ import annotations

from . import _validate as v
from ..laws.jkr import Jkr
from ..laws.sjkr import Sjkr
from ..laws.vdw import Vdw

__all__ = ["sjkr_from_liggghts", "jkr_from_edem", "jkr_from_lammps", "vdw_from_mfix",
           "sjkr_to_liggghts", "jkr_to_lammps"]

_LIGGGHTS_AREA_FACTOR = {"sjkr": 2.0, "sjkr2": 4.0}


def sjkr_from_liggghts(cohesion_energy_density, model: str = "sjkr",
                       exact: bool = True) -> Sjkr:
    """SJKR from LIGGGHTS ``cohesionEnergyDensity`` (J/m^3) of ``cohesion sjkr``/``sjkr2``.

    LIGGGHTS multiplies k by the sphere–sphere lens area, about 2 pi R* delta
    (``sjkr``), or by 2 pi delta (2 R*) = 4 pi R* delta (``sjkr2``); the paper's
    Eq. 10 uses pi R* delta. ``sjkr2`` is therefore the paper's law with k = 4 k_L,
    exactly. ``sjkr`` is ``Sjkr(k_L, area="lens")`` exactly (``exact=True``,
    default), or the paper's law with k = 2 k_L to first order in delta / R*
    (``exact=False``; see the module notes for how far apart they are).

    Examples
    --------
    >>> from granucoh.core.converters import sjkr_from_liggghts
    >>> sjkr_from_liggghts(1e4, model="sjkr2").cohesion_energy_density  # k = 4 k_L exactly
    40000.0
    """
    if model not in _LIGGGHTS_AREA_FACTOR:
        raise ValueError(f"model must be 'sjkr' or 'sjkr2', got {model!r}")
    theirs = Sjkr(cohesion_energy_density)  # validates the value as given
    if model == "sjkr" and exact:
        return Sjkr(theirs.cohesion_energy_density, area="lens")
    return Sjkr(_LIGGGHTS_AREA_FACTOR[model] * theirs.cohesion_energy_density)


def jkr_from_edem(surface_energy, break_at: str = "max_separation") -> Jkr:
    """JKR from an EDEM JKR "surface energy" (J/m^2), which is a work of adhesion.

    EDEM's pull-off force is 3/2 pi gamma_E R*, the paper's 3 pi gamma R*, so
    gamma = gamma_E / 2.

    Examples
    --------
    >>> from granucoh.core.converters import jkr_from_edem
    >>> jkr_from_edem(0.1).surface_energy  # EDEM's is a work of adhesion: gamma = gamma_E / 2
    0.05
    """
    return Jkr(v.require_positive("surface_energy", surface_energy) / 2.0, break_at=break_at)


def jkr_from_lammps(surface_energy) -> Jkr:
    """JKR from LAMMPS ``pair granular`` ``jkr`` cohesion gamma (J/m^2).

    LAMMPS's gamma already has the paper's meaning (pull-off 3 pi gamma R*),
    but a LAMMPS JKR contact breaks at the force minimum, not at point C.

    Examples
    --------
    >>> from granucoh.core.converters import jkr_from_lammps
    >>> law = jkr_from_lammps(0.05)
    >>> law.surface_energy, law.break_at  # LAMMPS breaks at the force minimum
    (0.05, 'pull_off_force')
    """
    return Jkr(v.require_positive("surface_energy", surface_energy), break_at="pull_off_force")


def vdw_from_mfix(hamaker_constant, vdw_inner_cutoff, vdw_outer_cutoff, asperities=0.0) -> Vdw:
    """VDW from MFIX's ``HAMAKER_CONSTANT`` (J), ``VDW_INNER_CUTOFF``, ``VDW_OUTER_CUTOFF`` (m).

    MFIX derives SURFACE_ENERGY = A / (24 pi z_in^2) and uses EQ_RADIUS = 2 R*
    (so A EQ_R / (12 z^2) = A R* / (6 z^2)), which is granucoh's ``Vdw``.
    MFIX's ``ASPERITIES`` (m) multiplies the force by
    a/(a + EQ_R) + 1/(1 + a/z)^2; granucoh's VDW has no asperity term, so
    only ``asperities = 0`` converts exactly.

    Examples
    --------
    >>> from granucoh.core.converters import vdw_from_mfix
    >>> law = vdw_from_mfix(1e-19, 4e-10, 6e-9)
    >>> law.hamaker_constant, law.inner_cutoff
    (1e-19, 4e-10)
    """
    asp = v.as_float(asperities)
    if asp != 0.0:
        raise ValueError(
            f"asperities must be 0 (granucoh's vdw law has no asperity correction), got {asp!r}"
        )
    return Vdw(hamaker_constant, inner_cutoff=vdw_inner_cutoff, outer_cutoff=vdw_outer_cutoff)


def sjkr_to_liggghts(law: Sjkr) -> tuple[str, float]:
    """The LIGGGHTS ``cohesion`` model and ``cohesionEnergyDensity`` (J/m^3) of an SJKR law,
    both exact: the lens area is ``sjkr`` with k itself, the paper's pi R* delta is ``sjkr2``
    with k / 4 (the inverse of :func:`sjkr_from_liggghts`).

    Examples
    --------
    >>> from granucoh import Sjkr
    >>> from granucoh.core.converters import sjkr_to_liggghts
    >>> sjkr_to_liggghts(Sjkr(4e4))  # the paper's SJKR is LIGGGHTS' sjkr2 at k / 4
    ('sjkr2', 10000.0)
    """
    if not isinstance(law, Sjkr):
        raise ValueError(f"law must be an Sjkr law, got {type(law).__name__}")
    if law.area == "lens":
        return "sjkr", law.cohesion_energy_density
    return "sjkr2", law.cohesion_energy_density / _LIGGGHTS_AREA_FACTOR["sjkr2"]


def jkr_to_lammps(law: Jkr) -> tuple[float, bool]:
    """The LAMMPS ``jkr`` surface energy gamma (J/m^2), the same as granucoh's, and whether
    the conversion is exact: LAMMPS breaks at the force minimum only (``break_at=
    "pull_off_force"``); the paper's point C has no LAMMPS equal.

    Examples
    --------
    >>> from granucoh import Jkr
    >>> from granucoh.core.converters import jkr_to_lammps
    >>> jkr_to_lammps(Jkr(0.05, break_at="pull_off_force"))  # gamma, and whether exact
    (0.05, True)
    """
    if not isinstance(law, Jkr):
        raise ValueError(f"law must be a Jkr law, got {type(law).__name__}")
    return law.surface_energy, law.break_at == "pull_off_force"