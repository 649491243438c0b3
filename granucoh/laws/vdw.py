"""Van der Waals / constant surface energy cohesion of MFIX, Eq. 12, A33–A37, A45–A47.

With z = -delta the surface gap (Eq. 12, MFIX with ``ASPERITIES = 0``)::

    F_coh = 0                         z > z_out
          = A 2R* / (12 z^2)          z_in < z <= z_out
          = 2 pi gamma (2R*) = F_c    z <= z_in   (contact included)

and the Hertz repulsion is added in contact. As in MFIX the surface energy is
not a free parameter: gamma = A / (24 pi z_in^2), which makes the force
continuous at z_in (F_c = A R* / (6 z_in^2)). The force jumps to zero at
z_out, where the contact breaks.

Defaults: z_in = 0.4 nm and z_out = 6 nm, the paper's Table 4. Building the
law from a Bond number fixes F_c = F_E (Sec. 4.7, A46–A47), hence
gamma = F_E / (4 pi R*); the Hamaker constant then follows from z_in as
A = 24 pi z_in^2 gamma, or, if the user fixes A, z_in follows from it.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from ..core import _validate as v
from ..core.bond import reference_force
from ..core.materials import Pair
from .base import AdditiveCohesionLaw, Option, Parameter

#: Paper Table 4 cut-offs (m).
DEFAULT_INNER_CUTOFF = 0.4e-9
DEFAULT_OUTER_CUTOFF = 6.0e-9


def _cutoffs_ordered(instance, attribute, value):
    if not np.all(np.asarray(instance.inner_cutoff) < np.asarray(value)):
        raise ValueError(
            f"outer_cutoff must be > inner_cutoff ({instance.inner_cutoff!r} m), got {value!r}"
        )


@attrs.frozen
class Vdw(AdditiveCohesionLaw):
    """MFIX van der Waals (Hamaker) attraction with constant surface energy in contact (Eq. 12).

    Examples
    --------
    >>> from granucoh import Vdw, paper_pair
    >>> law = Vdw(hamaker_constant=1e-19)
    >>> f"{law.pull_off_force(paper_pair()):.4e} N"  # A R* / (6 d_in^2)
    '4.9603e-07 N'
    """

    name: ClassVar[str] = "vdw"
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("hamaker_constant", "J", "A of Eq. 12"),
        Parameter("inner_cutoff", "m", "z_in of Eq. 12; below it the attraction is constant"),
        Parameter("outer_cutoff", "m", "z_out of Eq. 12; beyond it there is no attraction"),
    )

    option_specs: ClassVar[tuple] = (
        Option("inner_cutoff", "float", "m", "z_in (default 0.4 nm); A follows from it",
               low=1e-12, high=1e-7),
        Option("outer_cutoff", "float", "m", "z_out (default 6 nm)", low=1e-12, high=1e-6),
        Option("hamaker_constant", "float", "J", "fix A instead of z_in", low=1e-25,
               high=1e-15),
    )

    hamaker_constant: float = attrs.field(converter=v.as_float, validator=v.non_negative)
    inner_cutoff: float = attrs.field(default=DEFAULT_INNER_CUTOFF, converter=v.as_float,
                                      validator=v.positive)
    outer_cutoff: float = attrs.field(default=DEFAULT_OUTER_CUTOFF, converter=v.as_float,
                                      validator=[v.positive, _cutoffs_ordered])

    @property
    def surface_energy(self):
        """gamma = A / (24 pi z_in^2) (J/m^2), as MFIX defines it."""
        return self.hamaker_constant / (24.0 * math.pi * self.inner_cutoff**2)

    def contact_force(self, pair: Pair):
        """F_c = 2 pi gamma (2R*) = A R* / (6 z_in^2) (N), Eq. 12."""
        return 4.0 * math.pi * self.surface_energy * pair.effective_radius

    def cohesive_force(self, overlap, pair: Pair):
        z = -np.asarray(overlap, dtype=float)
        r = pair.effective_radius
        zz = np.clip(z, self.inner_cutoff, self.outer_cutoff)
        far = self.hamaker_constant * 2.0 * r / (12.0 * zz**2)  # Eq. 12, z_in < z <= z_out
        return np.where(z > self.outer_cutoff, 0.0,
                        np.where(z > self.inner_cutoff, far, self.contact_force(pair)))

    def cohesive_potential(self, overlap, pair: Pair):
        # -integral from -z_out of F_coh: A R*/6 (1/z - 1/z_out) outside z_in (A34),
        # then the constant F_c (A35-A36).
        z = -np.asarray(overlap, dtype=float)
        r, a = pair.effective_radius, self.hamaker_constant
        zz = np.clip(z, self.inner_cutoff, self.outer_cutoff)
        long_range = a * r / 6.0 * (1.0 / zz - 1.0 / self.outer_cutoff)
        short = self.contact_force(pair) * np.maximum(self.inner_cutoff - z, 0.0)
        return np.where(z > self.outer_cutoff, 0.0, -(long_range + short))

    def equilibrium_overlap(self, pair: Pair):
        # Eq. A45: delta_E = (3 pi sqrt(R*) gamma / E*)^(2/3)
        return (3.0 * math.pi * np.sqrt(pair.effective_radius) * self.surface_energy
                / pair.effective_modulus) ** (2.0 / 3.0)

    def cohesion_energy(self, pair: Pair):
        # Eq. 27 = A37: A R*/6 (1/z_in - 1/z_out) + (z_in + delta_E) F_c - 8/15 E* sqrt(R*) delta_E^2.5
        d = self.equilibrium_overlap(pair)
        r, e = pair.effective_radius, pair.effective_modulus
        return (self.hamaker_constant * r / 6.0 * (1.0 / self.inner_cutoff - 1.0 / self.outer_cutoff)
                + (self.inner_cutoff + d) * self.contact_force(pair)
                - 8.0 / 15.0 * e * np.sqrt(r) * d**2.5)

    def break_overlap(self, pair: Pair):
        return -self.outer_cutoff + 0.0 * pair.effective_radius

    def discontinuities(self, pair: Pair) -> tuple:
        return (self.break_overlap(pair),)

    def kinks(self, pair: Pair) -> tuple:
        return (-self.inner_cutoff, 0.0)

    def reference_force(self, pair: Pair):
        return self.contact_force(pair)

    def pull_off_force(self, pair: Pair):
        return self.contact_force(pair)

    @classmethod
    def from_bond(cls, bond, pair: Pair, inner_cutoff=None, outer_cutoff=DEFAULT_OUTER_CUTOFF,
                  hamaker_constant=None, **options) -> Vdw:
        """F_c = F_E (Sec. 4.7, A46–A47): gamma = F_E / (4 pi R*) = 3/4 gamma_JKR.

        Give at most one of ``inner_cutoff`` (default 0.4 nm; then
        A = 24 pi z_in^2 gamma) and ``hamaker_constant`` (then
        z_in = sqrt(A / (24 pi gamma))).
        """
        if options:
            raise ValueError(f"cohesion law 'vdw' takes the options inner_cutoff, outer_cutoff and hamaker_constant, got {sorted(options)}")
        gamma = reference_force(bond, pair) / (4.0 * math.pi * pair.effective_radius)
        if hamaker_constant is not None and inner_cutoff is not None:
            raise ValueError(
                "give at most one of inner_cutoff and hamaker_constant: with the Bond "
                "number fixing gamma, each determines the other (gamma = A / (24 pi z_in^2))"
            )
        if hamaker_constant is not None:
            a = v.require_positive("hamaker_constant", hamaker_constant)
            z_in = np.sqrt(a / (24.0 * math.pi * gamma))
        else:
            z_in = v.require_positive(
                "inner_cutoff", DEFAULT_INNER_CUTOFF if inner_cutoff is None else inner_cutoff
            )
            a = 24.0 * math.pi * z_in**2 * gamma
        return cls(a, inner_cutoff=z_in, outer_cutoff=outer_cutoff)
