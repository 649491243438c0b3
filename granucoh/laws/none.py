"""No cohesion: a contact of the contact law alone (``--law none``).

The standard DEM validation tests of a contact law (a sphere's normal and oblique impacts
on a wall, Chung & Ooi 2011) have no attraction. The law takes no strength (no Bond number
and no surface energy); its contacts break where they stop touching, and it is never
evaluated (:meth:`is_null`).
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np

from ..core.materials import Pair
from .base import AdditiveCohesionLaw, Parameter


@attrs.frozen
class NoCohesion(AdditiveCohesionLaw):
    """No attraction at all: the contact law's force is the whole normal force."""

    name: ClassVar[str] = "none"
    #: A law without a strength: a scene built by name refuses a Bond number or a surface
    #: energy for it.
    takes_strength: ClassVar[bool] = False
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def cohesive_force(self, overlap, pair: Pair):
        return 0.0 * np.asarray(overlap, dtype=float)

    def cohesive_potential(self, overlap, pair: Pair):
        return 0.0 * np.asarray(overlap, dtype=float)

    def cohesion_energy(self, pair: Pair):
        return 0.0 * pair.effective_radius

    def equilibrium_overlap(self, pair: Pair):
        # Hertz alone is at rest where the surfaces just touch
        return 0.0 * pair.effective_radius

    def break_overlap(self, pair: Pair):
        return 0.0 * pair.effective_radius

    def reference_force(self, pair: Pair):
        return 0.0 * pair.effective_radius

    def pull_off_force(self, pair: Pair):
        return 0.0 * pair.effective_radius

    def is_null(self) -> bool:
        return True

    @classmethod
    def from_bond(cls, bond, pair: Pair, **options) -> NoCohesion:
        """The law itself: it has no strength for a Bond number to set (None only)."""
        if bond is not None:
            raise ValueError(f"cohesion law 'none' has no strength: give no Bond number or "
                             f"surface energy, got {bond!r}")
        if options:
            raise ValueError(f"cohesion law 'none' takes no options, got {sorted(options)}")
        return cls()
