"""Johnson–Kendall–Roberts contact, Eqs. 7–8, A20–A32, A42–A44.

With a the contact radius and gamma the surface energy of each surface (work
of adhesion w = 2 gamma)::

    F     = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^1.5      (Eq. 7, repulsive > 0)
    delta = a^2 / R* - sqrt(4 pi gamma a / E*)                  (Eq. 8)

In the paper's reduced variables a* = a / a_E, delta* = delta / delta_E,
F* = F / F_P with F_P = 3 pi gamma R* (A20–A24)::

    delta* = 3 a*^2 - 2 sqrt(a*),   F = F_P * 4 (a*^3 - a*^1.5)

The force cannot be split into elastic and cohesive parts, so JKR *replaces*
the contact law's Hertz repulsion (``replaces_elastic = True``).

Hysteresis: a contact forms at delta = 0 and, once formed, follows the
stable branch to negative overlap until it breaks. Where it breaks is an
option, because the cohesion energy and every escape velocity depend on it:

``break_at="max_separation"`` (default, the paper's)
    point C, d(delta)/da = 0: a*_C = 6^(-2/3), delta_C = -(3/2) 6^(-1/3) delta_E
    — the limit under displacement control (A31).
``break_at="pull_off_force"`` (LAMMPS ``jkr``)
    the force minimum, a* = 4^(-1/3), F = -F_P, delta = -(1/2) 2^(-1/3) delta_E
    — the limit under force control.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from ..core import _validate as v
from ..core.bond import reference_force
from ..core.materials import Pair
from .base import CohesionLaw, Option, Parameter

BREAK_POINTS = {
    "max_separation": 6.0 ** (-2.0 / 3.0),  # point C, Eq. A31
    "pull_off_force": 4.0 ** (-1.0 / 3.0),  # force minimum (LAMMPS jkr)
}


def reduced_overlap(contact_radius_ratio):
    """delta* = 3 a*^2 - 2 sqrt(a*)  (Eq. A23)."""
    a = np.asarray(contact_radius_ratio, dtype=float)
    return 3.0 * a**2 - 2.0 * np.sqrt(a)


def reduced_force(contact_radius_ratio):
    """F / F_P = 4 (a*^3 - a*^1.5), repulsive > 0  (Eq. A24 with F_P > 0)."""
    a = np.asarray(contact_radius_ratio, dtype=float)
    return 4.0 * (a**3 - a**1.5)


def _antiderivative(a):
    """G(a*) = 6/5 a*^5 - 2 a*^3.5 + a*^2/2 = integral of F* d(delta*)/da* da*."""
    return 1.2 * a**5 - 2.0 * a**3.5 + 0.5 * a**2


def contact_radius_ratio(reduced_overlap_value):
    """a*(delta*) on the stable branch (a* >= 6^(-2/3)), closed form.

    With s = sqrt(a*), Eq. A23 is the depressed quartic 3 s^4 - 2 s - delta* = 0.
    Ferrari's resolvent m^3 + (delta*/3) m - 1/18 = 0 has one real root for
    delta* >= delta*_C (its discriminant vanishes exactly at point C), found by
    Cardano in a cancellation-free form; then s = (w + sqrt(4/(3w) - w^2)) / 2
    with w = sqrt(2 m). Overlaps below point C have no solution and return NaN.
    """
    d = np.asarray(reduced_overlap_value, dtype=float)
    p = d / 3.0
    disc = 1.0 / 1296.0 + p**3 / 27.0  # (Q/2)^2 + (P/3)^3 with Q = -1/18
    # disc ~ 1e-3 in magnitude; a few ulps below zero is point C itself, rounded.
    ok = disc >= -1e-16
    root = np.sqrt(np.maximum(disc, 0.0))
    u = np.cbrt(1.0 / 36.0 + root)
    w_ = -p / (3.0 * u)
    # t = u + w_ when P < 0 (both terms > 0); t = -Q / (u^2 - u w_ + w_^2) when P >= 0
    m = np.where(p < 0.0, u + w_, (1.0 / 18.0) / (u * u + p / 3.0 + w_ * w_))
    w = np.sqrt(2.0 * m)
    s = 0.5 * (w + np.sqrt(np.maximum(4.0 / (3.0 * w) - w * w, 0.0)))
    return np.where(ok, s * s, np.nan)


@attrs.frozen
class Jkr(CohesionLaw):
    """Johnson–Kendall–Roberts adhesive elastic contact with hysteresis (Eqs. 7–8).

    Examples
    --------
    >>> from granucoh import Jkr, paper_pair
    >>> law = Jkr(surface_energy=2.0e-4)  # gamma per surface (J/m^2)
    >>> f"{law.pull_off_force(paper_pair()):.4e} N"  # 3 pi gamma R*
    '8.9760e-09 N'
    """

    name: ClassVar[str] = "jkr"
    replaces_elastic: ClassVar[bool] = True
    has_hysteresis: ClassVar[bool] = True
    #: While bonded the surfaces are in contact (over the radius a of
    #: :meth:`contact_radius`), in tension too: friction and rolling act.
    bonded_contact: ClassVar[bool] = True
    convention_options: ClassVar[dict] = {"break_at": "jkr_break"}
    option_specs: ClassVar[tuple] = (
        Option("break_at", "str", "-", "where the bond breaks: point C (paper) or the force "
               "minimum (LAMMPS)", choices=tuple(BREAK_POINTS)),)
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("surface_energy", "J/m^2",
                  "gamma of Eqs. 7-8, per surface (work of adhesion = 2 gamma); "
                  "pull-off force 3 pi gamma R*"),
    )

    surface_energy: float = attrs.field(converter=v.as_float, validator=v.positive)
    break_at: str = attrs.field(default="max_separation", validator=v.one_of(*BREAK_POINTS),
                                kw_only=True)

    def options(self) -> dict:
        return {"break_at": self.break_at}

    # --- scales -----------------------------------------------------------
    def pull_off_force(self, pair: Pair):
        # F_P = 3 pi gamma R*  (Eq. A20, magnitude)
        return 3.0 * math.pi * self.surface_energy * pair.effective_radius

    def equilibrium_contact_radius(self, pair: Pair):
        # a_E = (9 pi gamma R*^2 / E*)^(1/3)  (Eq. A21)
        return (9.0 * math.pi * self.surface_energy * pair.effective_radius**2
                / pair.effective_modulus) ** (1.0 / 3.0)

    def equilibrium_overlap(self, pair: Pair):
        # delta_E = (pi gamma sqrt(3 R*) / E*)^(2/3)  (Eq. A22)
        return (math.pi * self.surface_energy * np.sqrt(3.0 * pair.effective_radius)
                / pair.effective_modulus) ** (2.0 / 3.0)

    def reference_force(self, pair: Pair):
        return self.pull_off_force(pair)

    @property
    def break_contact_radius_ratio(self) -> float:
        return BREAK_POINTS[self.break_at]

    def break_overlap(self, pair: Pair):
        return reduced_overlap(self.break_contact_radius_ratio) * self.equilibrium_overlap(pair)

    def discontinuities(self, pair: Pair) -> tuple:
        return (self.break_overlap(pair),)


    # --- force and energy ---------------------------------------------------
    def contact_radius(self, overlap, pair: Pair):
        """Contact radius a (m) on the stable branch (Eq. 8 solved for a); NaN below point C."""
        dstar = np.asarray(overlap, dtype=float) / self.equilibrium_overlap(pair)
        return contact_radius_ratio(dstar) * self.equilibrium_contact_radius(pair)

    def _bonded_mask(self, overlap, pair: Pair, bonded):
        d = np.asarray(overlap, dtype=float)
        on = d >= self.break_overlap(pair)
        # Not yet bonded: the contact only forms at zero overlap (hysteresis).
        return np.where(np.asarray(bonded, dtype=bool), on, d >= 0.0)

    def normal_force(self, overlap, pair: Pair, bonded=True):
        d = np.asarray(overlap, dtype=float)
        active = self._bonded_mask(d, pair, bonded)
        dstar = np.where(active, d / self.equilibrium_overlap(pair), 1.0)
        f = self.pull_off_force(pair) * reduced_force(contact_radius_ratio(dstar))
        return np.where(active, f, 0.0)

    def normal_stiffness(self, overlap, pair: Pair):
        """dF/d(delta) on the bonded branch (N/m): (dF/da)/(d(delta)/da) =
        (F_P / delta_E) 4 (3 a*^2 - 1.5 a*^0.5) / (6 a* - a*^-0.5); infinite at point C."""
        dstar = np.asarray(overlap, dtype=float) / self.equilibrium_overlap(pair)
        a = contact_radius_ratio(np.maximum(dstar, reduced_overlap(BREAK_POINTS["max_separation"])))
        num = 4.0 * (3.0 * a**2 - 1.5 * np.sqrt(a))
        den = 6.0 * a - 1.0 / np.sqrt(a)
        return self.pull_off_force(pair) / self.equilibrium_overlap(pair) * num / den

    def potential_energy(self, overlap, pair: Pair):
        # V = F_P delta_E * 4 [G(a*) - G(a*_break)] on the bonded branch (Eqs. A25-A29)
        d = np.asarray(overlap, dtype=float)
        active = d >= self.break_overlap(pair)
        a = contact_radius_ratio(np.where(active, d / self.equilibrium_overlap(pair), 1.0))
        scale = 4.0 * self.pull_off_force(pair) * self.equilibrium_overlap(pair)
        v_ = scale * (_antiderivative(a) - _antiderivative(self.break_contact_radius_ratio))
        return np.where(active, v_, 0.0)

    def cohesion_energy(self, pair: Pair):
        f_p, d_e = self.pull_off_force(pair), self.equilibrium_overlap(pair)
        if self.break_at == "max_separation":
            # Eq. 28 = A32: E_coh = (54 + 6^(2/3)) / 45 * delta_E * F_P
            return (54.0 + 6.0 ** (2.0 / 3.0)) / 45.0 * d_e * f_p
        # Same integral (A29) to the force minimum a* = 4^(-1/3):
        # 4 F_P delta_E [3/10 + G(a*_b)] with G(4^(-1/3)) = -2^(-4/3)/5
        return 4.0 * f_p * d_e * (0.3 - 0.2 * 2.0 ** (-4.0 / 3.0))

    @classmethod
    def from_bond(cls, bond, pair: Pair, break_at: str = "max_separation", **options) -> Jkr:
        """gamma = F_E / (3 pi R*): the Bond force is the pull-off force (Eq. A42)."""
        if options:
            raise ValueError(f"cohesion law 'jkr' takes only the option break_at, got {sorted(options)}")
        f_e = reference_force(bond, pair)
        return cls(f_e / (3.0 * math.pi * pair.effective_radius), break_at=break_at)
