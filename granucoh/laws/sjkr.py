"""Simplified JKR (SJKR) linear cohesion, Eqs. 9–11, 13–15, A19, A39.

The attraction is proportional to the Hertzian contact area (Eqs. 9–10)::

    F_coh = k A_cont,   A_cont = pi R* delta   (delta > 0 only)

with k the cohesion energy density (J/m^3). It is added to the Hertz
repulsion (Eq. 11). Codes differ on A_cont: LIGGGHTS ``cohesion sjkr`` uses
the sphere–sphere lens area (about 2 pi R* delta) and ``sjkr2``
4 pi R* delta — see :mod:`granucoh.converters`.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from .. import _validate as v
from ..bond import reference_force
from ..materials import Pair
from .base import AdditiveCohesionLaw, Parameter


@attrs.frozen
class Sjkr(AdditiveCohesionLaw):
    """Simplified JKR: attraction k * pi R* delta in contact (Eqs. 9–11)."""

    name: ClassVar[str] = "sjkr"
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("cohesion_energy_density", "J/m^3",
                  "k of Eq. 9: attraction per unit Hertzian contact area pi R* delta"),
    )

    cohesion_energy_density: float = attrs.field(converter=v.as_float, validator=v.non_negative)

    def cohesive_force(self, overlap, pair: Pair):
        # Eqs. 9-10: F_coh = k pi R* delta, in contact only
        return self.cohesion_energy_density * math.pi * pair.effective_radius * np.maximum(
            overlap, 0.0
        )

    def cohesive_potential(self, overlap, pair: Pair):
        # -integral_0^delta k pi R* s ds = -k pi R* delta^2 / 2
        d = np.maximum(overlap, 0.0)
        return -0.5 * self.cohesion_energy_density * math.pi * pair.effective_radius * d**2

    def equilibrium_overlap(self, pair: Pair):
        # Eq. A39: delta_E = R* (3 pi k / (4 E*))^2
        return pair.effective_radius * (
            3.0 * math.pi * self.cohesion_energy_density / (4.0 * pair.effective_modulus)
        ) ** 2

    def cohesion_energy(self, pair: Pair):
        # Eq. 26 = A19: k pi R* delta_E^2 / 2 - 8/15 E* sqrt(R*) delta_E^2.5
        d = self.equilibrium_overlap(pair)
        r, e = pair.effective_radius, pair.effective_modulus
        return 0.5 * self.cohesion_energy_density * math.pi * r * d**2 - (
            8.0 / 15.0 * e * np.sqrt(r) * d**2.5
        )

    def break_overlap(self, pair: Pair):
        # SJKR acts only in contact: the contact breaks at zero overlap.
        return 0.0 * pair.effective_radius

    def reference_force(self, pair: Pair):
        # F_E = k pi R* delta_E: the cohesive (= Hertz) force at equilibrium (Eq. 13)
        return self.cohesive_force(self.equilibrium_overlap(pair), pair)

    def pull_off_force(self, pair: Pair):
        # max of k pi R* d - 4/3 E* sqrt(R*) d^1.5 at d = R* (pi k / (2 E*))^2:
        # pi^3 k^3 R*^2 / (12 E*^2)
        k, r, e = self.cohesion_energy_density, pair.effective_radius, pair.effective_modulus
        return math.pi**3 * k**3 * r**2 / (12.0 * e**2)

    @classmethod
    def from_bond(cls, bond, pair: Pair, **options) -> Sjkr:
        """k from Eqs. 13–15: F_E = Bo m g at the Hertz equilibrium overlap.

        Notes
        -----
        delta_E = (9 F_E^2 / (16 E*^2 R*))^(1/3) (Eq. 15) and
        k = F_E / (pi R* delta_E) (Eq. 13). Solved for k this is
        k = (16/9)^(1/3) / pi * (F_E E*^2 / R*^2)^(1/3). The paper's Eq. A41
        prints the prefactor 4/(3 pi) instead, which is inconsistent with its
        own A40 and would give k 10 % higher than Table 2; we follow Eqs.
        13–15, which reproduce Table 2.
        """
        if options:
            raise ValueError(f"cohesion law 'sjkr' takes no options, got {sorted(options)}")
        f_e = reference_force(bond, pair)
        r, e = pair.effective_radius, pair.effective_modulus
        delta_e = (1.0 / r * (3.0 * f_e / (4.0 * e)) ** 2) ** (1.0 / 3.0)  # Eq. 15
        return cls(f_e / (math.pi * r * delta_e))  # Eqs. 10, 13
