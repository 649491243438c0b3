"""Cohesion parameters from the granular Bond number (Eqs. 13–15, Appendix C.1).

The Bond number is the ratio of the adhesion force to the weight of the
lighter particle (Eq. 14 / A38)::

    F_E = Bo * m_API * g,   g = 9.81 m/s^2

How F_E fixes each law's coefficient is the law's own business
(``CohesionLaw.from_bond``): SJKR sets the force at the elastic–cohesive
equilibrium (Eqs. 13–15), JKR the pull-off force (A42), VDW the constant
contact force F_c (A46–A47).
"""

from __future__ import annotations

from . import _validate as v
from .materials import STANDARD_GRAVITY, Pair

__all__ = ["reference_force", "bond_number", "check_bond"]


def check_bond(bond):
    """Validate a Bond number: finite and > 0."""
    return v.require_positive("bond", bond)


def reference_force(bond, pair: Pair):
    """F_E = Bo m g of the lighter body of ``pair`` (N). Eq. 14 / A38."""
    return check_bond(bond) * pair.lightest_mass * STANDARD_GRAVITY


def bond_number(force, pair: Pair):
    """Bo = F / (m g) of the lighter body (-): the inverse of :func:`reference_force`."""
    return v.require_positive("force", force) / (pair.lightest_mass * STANDARD_GRAVITY)
