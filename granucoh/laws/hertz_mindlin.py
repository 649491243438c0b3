"""Hertz–Mindlin no-slip contact with restitution-based damping (Eqs. 4–5).

Normal (Eq. 4)::

    F_n = 4/3 E* sqrt(R*) delta^1.5 + c_n d(delta)/dt
    c_n = 2 sqrt(5/6) beta sqrt(S_n m*),  S_n = 2 E* sqrt(R* delta)

Tangential (Eq. 5, Mindlin no-slip)::

    F_t = -S_t xi - c_t v_t,  S_t = 8 G* sqrt(R* delta),
    c_t = 2 sqrt(5/6) beta sqrt(S_t m*),  |F_t| <= mu_s |F_cap|

with beta = -ln e / sqrt(ln^2 e + pi^2) (so e = 1 means no damping at all).
This is the damping of EDEM/LIGGGHTS (Tsuji-type, delta^(1/4) v, Eq. 4's
eta_n^H delta^(1/4) v_n). On slip the spring is rescaled so that its force
equals the Coulomb limit and the dashpot is dropped, as LIGGGHTS
``tangential history`` does.

Which normal force the Coulomb cap (and the CDT rolling torque) uses is a
modelling choice, made explicit by ``cap_force``:

``"contact"`` (default, the paper's)
    |F_n| of Eq. 4, the Hertz repulsion plus damping, without cohesion.
``"net"``
    |net normal force|, cohesion included.
``"pulloff_shifted"``
    |F_net + 2 F_pulloff|, as LAMMPS does for JKR/DMT, so a contact under
    tension still has friction.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from .. import _validate as v
from ..materials import Pair
from .base import ContactLaw, Parameter, hertz_force, hertz_potential

SQRT_5_6 = math.sqrt(5.0 / 6.0)
CAP_FORCES = ("contact", "net", "pulloff_shifted")


def damping_ratio(restitution):
    """beta = -ln e / sqrt(ln^2 e + pi^2) (-), 0 for e = 1 (DESIGN.md)."""
    ln_e = np.log(restitution)
    return -ln_e / np.sqrt(ln_e**2 + math.pi**2)


@attrs.frozen
class HertzMindlin(ContactLaw):
    """Hertz–Mindlin no-slip contact with restitution damping (Eqs. 4–5)."""

    name: ClassVar[str] = "hertz_mindlin"
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    cap_force: str = attrs.field(default="contact", validator=v.one_of(*CAP_FORCES))

    def options(self) -> dict:
        return {"cap_force": self.cap_force}

    def elastic_normal_force(self, overlap, pair: Pair):
        return hertz_force(overlap, pair.effective_radius, pair.effective_modulus)

    def elastic_potential(self, overlap, pair: Pair):
        return hertz_potential(overlap, pair.effective_radius, pair.effective_modulus)

    def normal_stiffness(self, overlap, pair: Pair):
        # S_n = dF/d(delta) = 2 E* sqrt(R* delta)
        return 2.0 * pair.effective_modulus * np.sqrt(
            pair.effective_radius * np.maximum(overlap, 0.0)
        )

    def tangential_stiffness(self, overlap, pair: Pair):
        # S_t = 8 G* sqrt(R* delta)  (Eq. 5)
        return 8.0 * pair.effective_shear_modulus * np.sqrt(
            pair.effective_radius * np.maximum(overlap, 0.0)
        )

    def normal_damping_coefficient(self, overlap, pair: Pair, restitution):
        # c_n = 2 sqrt(5/6) beta sqrt(S_n m*)  (Eq. 4's eta_n^H delta^(1/4))
        s_n = self.normal_stiffness(overlap, pair)
        return 2.0 * SQRT_5_6 * damping_ratio(restitution) * np.sqrt(s_n * pair.effective_mass)

    def tangential_damping_coefficient(self, overlap, pair: Pair, restitution):
        # c_t = 2 sqrt(5/6) beta sqrt(S_t m*)  (Eq. 5's eta_t^H delta^(1/4))
        s_t = self.tangential_stiffness(overlap, pair)
        return 2.0 * SQRT_5_6 * damping_ratio(restitution) * np.sqrt(s_t * pair.effective_mass)

    def tangential_force(self, overlap, spring, sliding_velocity, pair: Pair,
                         restitution, friction, cap_force, vector: bool = False,
                         damped: bool = True):
        spring = np.asarray(spring, dtype=float)
        vt = np.asarray(sliding_velocity, dtype=float)
        s_t = self.tangential_stiffness(overlap, pair)
        if damped:  # c_t = 2 sqrt(5/6) beta sqrt(S_t m*); zero at e = 1
            c_t = 2.0 * SQRT_5_6 * damping_ratio(restitution) * np.sqrt(s_t * pair.effective_mass)
        else:
            c_t = 0.0
        limit = np.asarray(friction * np.abs(cap_force), dtype=float)
        if vector:
            s_t, c_t, limit = (np.asarray(a)[..., None] for a in (s_t, c_t, limit))
        elastic = -s_t * spring
        magnitude = np.linalg.norm(elastic, axis=-1, keepdims=True) if vector else np.abs(elastic)
        sliding = magnitude > limit
        # On slip: rescale the spring to the Coulomb limit, no dashpot (LIGGGHTS).
        ratio = np.minimum(1.0, limit / np.maximum(magnitude, 1e-300))
        new_spring = spring * ratio
        force = -s_t * new_spring  # = elastic where sticking
        if damped:
            force = force - np.where(sliding, 0.0, c_t * vt)
        if vector:
            sliding = sliding[..., 0]
        return force, new_spring, sliding
