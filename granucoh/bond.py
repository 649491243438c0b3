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

import numpy as np

from . import _validate as v
from .materials import STANDARD_GRAVITY, Pair

__all__ = ["reference_force", "bond_number", "check_bond"]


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
    """F_E = Bo m g of the lighter body of ``pair`` (N). Eq. 14 / A38."""
    return check_bond(bond) * pair.lightest_mass * STANDARD_GRAVITY


def bond_number(force, pair: Pair):
    """Bo = F / (m g) of the lighter body (-): the inverse of :func:`reference_force`."""
    return v.require_positive("force", force) / (pair.lightest_mass * STANDARD_GRAVITY)
