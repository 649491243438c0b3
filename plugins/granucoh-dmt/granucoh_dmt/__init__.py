"""DMT cohesion for granucoh: Hertz repulsion plus a constant adhesion in contact.

Derjaguin, Muller & Toporov (1975), "Effect of contact deformations on the
adhesion of particles", J. Colloid Interface Sci. 53, 314-326; in the DEM form
of LAMMPS ``pair granular`` ``dmt``: in contact (delta > 0)

    F = 4/3 E* sqrt(R*) delta^1.5 - 2 pi w R*,   w = work of adhesion (J/m^2)

and no force out of contact: the contact forms and breaks at zero overlap,
where the force jumps by the pull-off force 2 pi w R*.

Closed forms (checked against quadrature by ``granucoh.studies.testing``):

    delta_E = (3 pi w sqrt(R*) / (2 E*))^(2/3)            (Hertz = 2 pi w R*)
    E_coh   = 2 pi w R* delta_E - 8/15 E* sqrt(R*) delta_E^2.5 = 3/5 F_P delta_E

From a Bond number the pull-off force is the Bond force: w = F_E / (2 pi R*).
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

import granucoh
from granucoh.core.bond import reference_force
from granucoh.laws import AdditiveCohesionLaw, Parameter

__all__ = ["Dmt", "granucoh_register_laws"]


@attrs.frozen
class Dmt(AdditiveCohesionLaw):
    """DMT: Hertz repulsion plus a constant adhesion 2 pi w R* in contact."""

    name: ClassVar[str] = "dmt"
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("work_of_adhesion", "J/m^2", "w; pull-off force 2 pi w R*"),
    )

    work_of_adhesion: float = attrs.field(converter=float)

    @work_of_adhesion.validator
    def _check(self, attribute, value):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"work_of_adhesion must be finite and > 0, got {value!r}")

    def pull_off_force(self, pair):
        return 2.0 * math.pi * self.work_of_adhesion * pair.effective_radius

    def cohesive_force(self, overlap, pair):
        return np.where(np.asarray(overlap) > 0.0, self.pull_off_force(pair), 0.0)

    def cohesive_potential(self, overlap, pair):
        return -self.pull_off_force(pair) * np.maximum(overlap, 0.0)

    def equilibrium_overlap(self, pair):
        return (3.0 * math.pi * self.work_of_adhesion * np.sqrt(pair.effective_radius)
                / (2.0 * pair.effective_modulus)) ** (2.0 / 3.0)

    def cohesion_energy(self, pair):
        d = self.equilibrium_overlap(pair)
        return (self.pull_off_force(pair) * d
                - 8.0 / 15.0 * pair.effective_modulus * np.sqrt(pair.effective_radius) * d**2.5)

    def break_overlap(self, pair):
        return 0.0 * pair.effective_radius

    def discontinuities(self, pair):
        return (0.0,)

    def reference_force(self, pair):
        return self.pull_off_force(pair)

    @classmethod
    def from_bond(cls, bond, pair, **options):
        if options:
            raise ValueError(f"cohesion law 'dmt' takes no options, got {sorted(options)}")
        return cls(reference_force(bond, pair) / (2.0 * math.pi * pair.effective_radius))


@granucoh.hookimpl
def granucoh_register_laws():
    return [Dmt]
