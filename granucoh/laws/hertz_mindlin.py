"""Hertz–Mindlin no-slip contact with restitution-based damping (Eqs. 4–5).

Normal (Eq. 4), with a = sqrt(R* delta) the Hertz contact radius::

    F_n = 4/3 E* a delta + c_n d(delta)/dt
    c_n = 2 sqrt(5/6) beta sqrt(S_n m*),  S_n = 2 E* a

Tangential (Eq. 5, Mindlin no-slip)::

    F_t = -S_t xi - c_t v_t,  S_t = 8 G* a,
    c_t = 2 sqrt(5/6) beta sqrt(S_t m*),  |F_t| <= mu_s |F_cap|

with beta = -ln e / sqrt(ln^2 e + pi^2) (so e = 1 means no damping at all).
This is the damping of EDEM/LIGGGHTS (Tsuji-type, delta^(1/4) v, Eq. 4's
eta_n^H delta^(1/4) v_n). The spring xi, its rescale on slip and its 3-D
transport are :class:`granucoh.laws.slots.MindlinSpring`.

Which normal force the Coulomb cap (and the CDT rolling torque) uses is a
modelling choice, made explicit by ``cap_force``:

``"paper"`` (default)
    The paper's Eq. 4, ``"contact"``, with the contact law and an additive
    cohesion law (SJKR, VDW: the paper's DEM). With a cohesive normal law that
    keeps a bonded contact (JKR, which the paper's DEM does not use) Thornton &
    Yin's |F_JKR + 2 F_P| (Powder Technol. 65, 1991; LAMMPS ``Fncrit`` too): the
    bonded neck keeps its friction in tension, where the Hertz force is zero,
    and the cap is continuous through zero overlap.
``"contact"``
    |F_n| of Eq. 4, the Hertz repulsion plus damping, without cohesion (under
    JKR: the Hertz force at sqrt(R* delta), zero in tension; for comparison).
``"net"``
    |net normal force|, cohesion included.
``"pulloff_shifted"``
    |F_net + 2 F_pulloff| (the conservative force, without damping) where the
    contact has a cohesion law, as LAMMPS ``Fncrit`` does for JKR/DMT, so a
    contact under tension still has friction; |F_n + damping| (LAMMPS ``Fntot``)
    where it has none.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from ..core import _validate as v
from ..core.materials import Pair
from .base import ContactLaw, Option, Parameter

SQRT_5_6 = math.sqrt(5.0 / 6.0)
CAP_FORCES = ("paper", "contact", "net", "pulloff_shifted")


def damping_ratio(restitution):
    """beta = -ln e / sqrt(ln^2 e + pi^2) (-), 0 for e = 1 (docs/physics.md)."""
    ln_e = np.log(restitution)
    return -ln_e / np.sqrt(ln_e**2 + math.pi**2)


@attrs.frozen
class HertzMindlin(ContactLaw):
    """Hertz–Mindlin no-slip contact with restitution damping (Eqs. 4–5).

    Examples
    --------
    >>> from granucoh import HertzMindlin, paper_pair
    >>> contact = HertzMindlin()
    >>> f"{float(contact.elastic_normal_force(1e-8, paper_pair())):.4e} N"  # 4/3 E* sqrt(R*) d^1.5
    '7.5770e-09 N'
    """

    name: ClassVar[str] = "hertz_mindlin"
    convention_options: ClassVar[dict] = {"cap_force": "cap_force"}
    option_specs: ClassVar[tuple] = (
        Option("cap_force", "str", "-", "normal force of the Coulomb cap and rolling torque",
               choices=CAP_FORCES),)
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    cap_force: str = attrs.field(default="paper", validator=v.one_of(*CAP_FORCES))

    def options(self) -> dict:
        return {"cap_force": self.cap_force}

    def _radius(self, overlap, pair, contact_radius):
        return self.contact_radius(overlap, pair) if contact_radius is None else contact_radius

    def elastic_normal_force(self, overlap, pair: Pair, contact_radius=None):
        # Eq. 4: 4/3 E* sqrt(R*) delta^1.5 = 4/3 E* a delta
        a = self._radius(overlap, pair, contact_radius)
        return 4.0 / 3.0 * pair.effective_modulus * a * np.maximum(overlap, 0.0)

    def elastic_potential(self, overlap, pair: Pair, contact_radius=None):
        # 8/15 E* sqrt(R*) delta^2.5 = 8/15 E* a delta^2  (A19, A36)
        a = self._radius(overlap, pair, contact_radius)
        d = np.maximum(overlap, 0.0)
        return 8.0 / 15.0 * pair.effective_modulus * a * d * d

    def normal_stiffness(self, overlap, pair: Pair, contact_radius=None):
        # S_n = dF/d(delta) = 2 E* a
        return 2.0 * pair.effective_modulus * self._radius(overlap, pair, contact_radius)

    def tangential_stiffness(self, overlap, pair: Pair, contact_radius=None):
        # S_t = 8 G* a  (Eq. 5)
        return 8.0 * pair.effective_shear_modulus * self._radius(overlap, pair, contact_radius)

    def normal_damping_coefficient(self, overlap, pair: Pair, restitution, contact_radius=None):
        # c_n = 2 sqrt(5/6) beta sqrt(S_n m*)  (Eq. 4's eta_n^H delta^(1/4))
        s_n = self.normal_stiffness(overlap, pair, contact_radius)
        return 2.0 * SQRT_5_6 * damping_ratio(restitution) * np.sqrt(s_n * pair.effective_mass)

    def tangential_damping_coefficient(self, overlap, pair: Pair, restitution,
                                       contact_radius=None):
        # c_t = 2 sqrt(5/6) beta sqrt(S_t m*)  (Eq. 5's eta_t^H delta^(1/4))
        s_t = self.tangential_stiffness(overlap, pair, contact_radius)
        return 2.0 * SQRT_5_6 * damping_ratio(restitution) * np.sqrt(s_t * pair.effective_mass)

    def coulomb_normal_force(self, elastic, damping, net_elastic, pull_off,
                             cohesive_normal=False):
        if self.cap_force == "paper":  # Eq. 4, or Thornton & Yin under JKR
            return super().coulomb_normal_force(elastic, damping, net_elastic, pull_off,
                                                cohesive_normal)
        if self.cap_force == "contact":  # Eq. 4 without cohesion
            return np.abs(elastic + damping)
        if self.cap_force == "net":
            return np.abs(net_elastic + damping)
        # LAMMPS Fncrit: |F_ne + 2 F_pulloff| for a cohesive normal model, else |F_ntot|
        return np.where(np.asarray(pull_off) > 0, np.abs(net_elastic + 2.0 * pull_off),
                        np.abs(elastic + damping))
