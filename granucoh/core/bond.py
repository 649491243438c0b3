"""Cohesion parameters from the granular Bond number (Eqs. 13–15, Appendix C.1).

The Bond number is the ratio of the adhesion force to the weight of the
lighter particle (Eq. 14 / A38)::

    F_E = Bo * m_API * g,   g = 9.81 m/s^2

How F_E fixes each law's coefficient is the law's own business
(``CohesionLaw.from_bond``): SJKR sets the force at the elastic–cohesive
equilibrium (Eqs. 13–15), JKR the pull-off force (A42), VDW the constant
contact force F_c (A46–A47).

A surface energy gamma (J/m^2, per surface: the work of adhesion is 2 gamma) gives every law
the Bond number at which its pull-off force is JKR's, 3 pi gamma R* (Johnson, Kendall &
Roberts 1971): JKR then has exactly this gamma, VDW the same pull-off force (its own
gamma = A / (24 pi z_in^2) is 3/4 of it, as the paper's Sec. 4.7 maps the Bond number), SJKR
the cohesion energy density with this pull-off force (:func:`bond_for_surface_energy`).
"""

from __future__ import annotations

import numpy as np

from . import _validate as v
from .materials import STANDARD_GRAVITY, Pair

__all__ = ["reference_force", "bond_number", "check_bond", "jkr_pull_off_force",
           "bond_for_pull_off", "bond_for_surface_energy"]


#: Admissible Bond numbers: from a hundredth of the API's weight to 1e9 times it (the
#: paper's are 500 to 50,000); outside, the laws' derived quantities leave double range.
BOND_RANGE = (1e-2, 1e9)


def check_bond(bond):
    """Validate a Bond number: in :data:`BOND_RANGE`."""
    b = v.require_positive("bond", bond)
    v.check_value("bond", bond, bool(np.all((np.asarray(b) >= BOND_RANGE[0])
                                            & (np.asarray(b) <= BOND_RANGE[1]))),
                  f"in [{BOND_RANGE[0]:g}, {BOND_RANGE[1]:g}]")
    return b


def reference_force(bond, pair: Pair):
    """F_E = Bo m g of the lighter body of ``pair`` (N). Eq. 14 / A38.

    Examples
    --------
    >>> from granucoh import Pair, Particle, reference_force
    >>> pair = Pair(Particle(5e-6), Particle(100e-6))
    >>> f"{reference_force(500, pair):.4e} N"  # F_E at Bo = 500 (Table 3's first row)
    '3.8524e-09 N'
    """
    return check_bond(bond) * pair.lightest_mass * STANDARD_GRAVITY


def bond_number(force, pair: Pair):
    """Bo = F / (m g) of the lighter body (-): the inverse of :func:`reference_force`.

    Examples
    --------
    >>> from granucoh import Pair, Particle, bond_number
    >>> round(bond_number(3.8524e-9, Pair(Particle(5e-6), Particle(100e-6))))
    500
    """
    return v.require_positive("force", force) / (pair.lightest_mass * STANDARD_GRAVITY)


#: Iterations of the pull-off match (one suffices where the pull-off force is proportional
#: to the Bond number, as in every built-in law).
PULL_OFF_ITERATIONS = 60


def jkr_pull_off_force(surface_energy, pair: Pair):
    """F_P = 3 pi gamma R* (N), JKR's pull-off force for surface energy gamma per surface
    (Johnson, Kendall & Roberts 1971; Eq. A42)."""
    gamma = v.require_positive("surface_energy", surface_energy)
    v.check_value("surface_energy", surface_energy, bool(np.all(np.isfinite(gamma))),
                  "finite (J/m^2)")
    return 3.0 * np.pi * gamma * pair.effective_radius


def bond_for_pull_off(law_cls, force, pair: Pair, options: dict | None = None, *,
                      name: str = "pull_off_force", given=None):
    """The Bond number at which ``law_cls.from_bond(bond, pair, **options)`` has the pull-off
    force ``force`` (N): the fixed point of Bo <- Bo F / F_P(Bo) from Bo = F / (m g), exact
    after one step where F_P is proportional to Bo. ``name`` and ``given`` name the quantity
    the user gave, for the error where the match leaves the Bond number's range."""
    options = options or {}
    target = np.asarray(force, dtype=float)
    if np.all(np.isfinite(target) & (target > 0)):
        bond = target / (pair.lightest_mass * STANDARD_GRAVITY)  # Eq. 14's Bo = F / (m g)
        for _ in range(PULL_OFF_ITERATIONS):
            if np.any((bond < BOND_RANGE[0]) | (bond > BOND_RANGE[1])) or not np.all(
                    np.isfinite(bond)):
                break
            pull_off = np.asarray(law_cls.from_bond(bond, pair, **options).pull_off_force(pair))
            ratio = target / pull_off
            if np.all(np.abs(ratio - 1.0) <= 4.0 * np.finfo(float).eps):
                return bond if bond.ndim else float(bond)
            bond = bond * ratio
        else:
            raise ValueError(f"{name} = {v._show(force if given is None else given)}: the "
                             f"{law_cls.name} law's pull-off force did not settle on it in "
                             f"{PULL_OFF_ITERATIONS} iterations")
    # out of the Bond number's range: the range of the quantity given, from the pull-off
    # force of a unit Bond number
    scale = float(np.max(law_cls.from_bond(1.0, pair, **options).pull_off_force(pair)))
    lo, hi = scale * BOND_RANGE[0], scale * BOND_RANGE[1]
    if name == "surface_energy":
        lo, hi = (x / (3.0 * np.pi * pair.effective_radius) for x in (lo, hi))
    unit = "J/m^2" if name == "surface_energy" else "N"
    raise ValueError(f"{name} must be in [{lo:.3g}, {hi:.3g}] {unit} for the {law_cls.name} "
                     f"law on this pair (Bond numbers {BOND_RANGE[0]:g} to {BOND_RANGE[1]:g}), "
                     f"got {v._show(force if given is None else given)}")


def bond_for_surface_energy(law_cls, surface_energy, pair: Pair, options: dict | None = None):
    """The Bond number at which ``law_cls`` has JKR's pull-off force 3 pi gamma R* for the
    surface energy ``surface_energy`` (J/m^2, per surface) on ``pair``."""
    force = jkr_pull_off_force(surface_energy, pair)
    return bond_for_pull_off(law_cls, force, pair, options, name="surface_energy",
                             given=surface_energy)
