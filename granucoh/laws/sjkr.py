"""Simplified JKR (SJKR) linear cohesion, Eqs. 9–11, 13–15, A19, A39.

The attraction is proportional to the contact area (Eqs. 9–10)::

    F_coh = k A_cont   (delta > 0 only)

with k the cohesion energy density (J/m^3). It is added to the Hertz
repulsion (Eq. 11). Which area is an option, ``area``:

``"hertz"`` (default, the paper's Eq. 10)
    A_cont = pi R* delta, the Hertzian contact area; LIGGGHTS ``cohesion sjkr2``
    (2 pi delta 2R*) is this with k/4.
``"lens"`` (LIGGGHTS ``cohesion sjkr``)
    A_cont = pi a^2, the circle in which the undeformed spheres intersect:
    a^2 = (S^2 - d^2)(d^2 - D^2) / (4 d^2), S = R1 + R2, D = R1 - R2, d = S - delta
    (against a wall, 2 R delta - delta^2). It is 2 pi R* delta (1 - O(delta/R*)),
    so equal to the paper's with k/2 only to first order.

With the lens area the equilibrium overlap has no closed form; it is solved
(to the last bit, by bisection) and the cohesion energy follows in closed
form from it. :mod:`granucoh.core.converters` maps LIGGGHTS's k to ours.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from ..core import _validate as v
from ..core.bond import reference_force
from ..core.materials import Pair
from .base import AdditiveCohesionLaw, Option, Parameter, hertz_force

AREAS = ("hertz", "lens")


def lens_area(overlap, pair: Pair):
    """pi a^2 of the circle where the undeformed spheres (or sphere and wall) intersect (m^2)."""
    d = np.maximum(overlap, 0.0)
    r1, r2 = pair.first.radius, pair.second.radius
    if math.isinf(float(np.max(r2))):
        return math.pi * (2.0 * r1 - d) * d  # LIGGGHTS: (R^2 - r^2) pi, r = R - delta
    dist = r1 + r2 - d
    # LIGGGHTS: -pi/4 (r - R1 - R2)(r + R1 - R2)(r - R1 + R2)(r + R1 + R2) / r^2
    return math.pi / 4.0 * d * (dist + r1 - r2) * (dist - r1 + r2) * (dist + r1 + r2) / dist**2


def lens_area_integral(overlap, pair: Pair):
    """integral_0^delta lens_area(s) ds (m^3), closed form without cancellation.

    With S = R1 + R2 and a^2 as in :func:`lens_area`, the integral is
    pi delta^2 [(4 R1 R2 - S delta) / (4 (S - delta)) - delta / 12]; against a wall
    (R2 -> inf) pi (R delta^2 - delta^3 / 3).
    """
    d = np.maximum(overlap, 0.0)
    r1, r2 = pair.first.radius, pair.second.radius
    if math.isinf(float(np.max(r2))):
        return math.pi * (r1 * d**2 - d**3 / 3.0)
    big = r1 + r2
    return math.pi * d**2 * ((4.0 * r1 * r2 - big * d) / (4.0 * (big - d)) - d / 12.0)


@attrs.frozen
class Sjkr(AdditiveCohesionLaw):
    """Simplified JKR: attraction k * pi R* delta in contact (Eqs. 9–11).

    Examples
    --------
    >>> from granucoh import Sjkr, paper_pair
    >>> law = Sjkr(4.0424e4)  # k (J/m^3): Bo = 500 on the paper's pair
    >>> f"{law.pull_off_force(paper_pair()):.3e} N"  # 4/27 of F_E with the Hertz area
    '5.707e-10 N'
    """

    name: ClassVar[str] = "sjkr"
    convention_options: ClassVar[dict] = {"area": "sjkr_area"}
    option_specs: ClassVar[tuple] = (
        Option("area", "str", "-", "contact area: pi R* delta (paper) or the lens area "
               "(LIGGGHTS sjkr)", choices=AREAS),)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("cohesion_energy_density", "J/m^3",
                  "k of Eq. 9: attraction per unit Hertzian contact area pi R* delta"),
    )

    cohesion_energy_density: float = attrs.field(converter=v.as_float, validator=v.non_negative)
    area: str = attrs.field(default="hertz", validator=v.one_of(*AREAS), kw_only=True)

    def options(self) -> dict:
        return {"area": self.area}

    def cohesive_force(self, overlap, pair: Pair):
        if self.area == "lens":  # LIGGGHTS cohesion sjkr
            return self.cohesion_energy_density * lens_area(overlap, pair)
        # Eqs. 9-10: F_coh = k pi R* delta, in contact only
        return self.cohesion_energy_density * math.pi * pair.effective_radius * np.maximum(
            overlap, 0.0
        )

    def cohesive_potential(self, overlap, pair: Pair):
        if self.area == "lens":
            return -self.cohesion_energy_density * lens_area_integral(overlap, pair)
        # -integral_0^delta k pi R* s ds = -k pi R* delta^2 / 2
        d = np.maximum(overlap, 0.0)
        return -0.5 * self.cohesion_energy_density * math.pi * pair.effective_radius * d**2

    def cohesive_stiffness(self, overlap, pair: Pair):
        """d(k A)/d(delta) (N/m): k pi R* for the Hertz area (the lens: numerically)."""
        if self.area == "lens":
            return super().cohesive_stiffness(overlap, pair)
        d = np.asarray(overlap, dtype=float)
        return np.where(d > 0, self.cohesion_energy_density * math.pi * pair.effective_radius, 0.0)

    def equilibrium_overlap(self, pair: Pair):
        # Eq. A39: delta_E = R* (3 pi k / (4 E*))^2
        hertz = pair.effective_radius * (
            3.0 * math.pi * self.cohesion_energy_density / (4.0 * pair.effective_modulus)
        ) ** 2
        return hertz if self.area == "hertz" else self._lens_equilibrium(pair, hertz)

    def _lens_equilibrium(self, pair: Pair, guess):
        """Root of Hertz - k A_lens above zero, by bisection (the lens area is below 2 pi R*
        delta, so the Hertz root for k/2 ... 4 k brackets it)."""
        def net(d):
            return hertz_force(d, pair.effective_radius, pair.effective_modulus) - (
                self.cohesive_force(d, pair))
        lo, hi = 0.05 * np.asarray(guess, float), 8.0 * np.asarray(guess, float)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if np.all((mid == lo) | (mid == hi)):
                break
            below = net(mid) < 0
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        return hi if hi.ndim else float(hi)

    def cohesion_energy(self, pair: Pair):
        d = self.equilibrium_overlap(pair)
        r, e = pair.effective_radius, pair.effective_modulus
        if self.area == "lens":  # k integral of the lens area - the Hertz energy, at delta_E
            return -self.cohesive_potential(d, pair) - 8.0 / 15.0 * e * np.sqrt(r) * d**2.5
        # Eq. 26 = A19: k pi R* delta_E^2 / 2 - 8/15 E* sqrt(R*) delta_E^2.5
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
        hertz = math.pi**3 * k**3 * r**2 / (12.0 * e**2)
        if self.area == "hertz":
            return hertz
        # lens: the largest attraction on a fine grid up to the equilibrium (the maximum of
        # k A - Hertz lies at 4/9 of delta_E for the Hertz area; the lens shifts it little)
        d = np.multiply.outer(np.linspace(0.0, 1.0, 2001), self.equilibrium_overlap(pair))
        net = self.cohesive_force(d, pair) - hertz_force(d, r, e)
        return np.max(net, axis=0)

    @classmethod
    def from_bond(cls, bond, pair: Pair, area: str = "hertz", **options) -> Sjkr:
        """k from Eqs. 13–15: F_E = Bo m g at the Hertz equilibrium overlap.

        Notes
        -----
        delta_E = (9 F_E^2 / (16 E*^2 R*))^(1/3) (Eq. 15) and
        k = F_E / (pi R* delta_E) (Eq. 13). Solved for k this is
        k = (16/9)^(1/3) / pi * (F_E E*^2 / R*^2)^(1/3). The paper's Eq. A41
        prints the prefactor 4/(3 pi) instead, which is inconsistent with its
        own A40 and would give k 10 % higher than Table 2; we follow Eqs.
        13–15, which reproduce Table 2. With ``area="lens"`` the same F_E sets
        k = F_E / A_lens(delta_E) at the same Hertz overlap delta_E.
        """
        if options:
            raise ValueError(f"cohesion law 'sjkr' takes only the option area, got "
                             f"{sorted(options)}")
        f_e = reference_force(bond, pair)
        r, e = pair.effective_radius, pair.effective_modulus
        delta_e = (1.0 / r * (3.0 * f_e / (4.0 * e)) ** 2) ** (1.0 / 3.0)  # Eq. 15
        if area == "lens":
            return cls(f_e / lens_area(delta_e, pair), area="lens")
        return cls(f_e / (math.pi * r * delta_e), area=area)  # Eqs. 10, 13
