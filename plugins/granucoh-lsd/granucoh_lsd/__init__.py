"""A linear spring–dashpot contact law for granucoh (Cundall & Strack 1979).

P. A. Cundall and O. D. L. Strack, "A discrete numerical model for granular assemblies",
Géotechnique 29 (1979) 47–65: the normal and tangential springs are linear, with a
Coulomb cap on the tangential one (granucoh's Mindlin slot: rescale on slip). In contact
(overlap delta > 0)::

    F_n = k_n delta + c_n d(delta)/dt,   F_t = -k_t xi - c_t v_t,  |F_t| <= mu_s |F_n|

The dashpots give the restitution e exactly for a linear spring: c = 2 beta sqrt(k m*) with
beta = -ln e / sqrt(ln^2 e + pi^2) (the damped oscillator's ratio; Tsuji, Tanaka & Ishida,
Powder Technol. 71, 1992, 239–250), c_t from k_t the same way; the contact lasts
pi / sqrt(k_n / m* (1 - beta^2)) whatever the speed. The contact radius (for SJKR-type
cohesion laws and the CDT lever) is Hertz's sqrt(R* delta).

The law is written once, as ordinary methods over NumPy arrays; granucoh compiles the same
methods for its fast path (no extra code here: see granucoh's plugin guide for the rules).
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

import granucoh
from granucoh.laws import ContactLaw, Parameter

__all__ = ["LinearSpringDashpot", "granucoh_register_laws"]


def _positive(instance, attribute, value):
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{attribute.name} must be finite and > 0 (N/m), got {value!r}")


def damping_ratio(restitution):
    """beta = -ln e / sqrt(ln^2 e + pi^2): 0 at e = 1 (Tsuji et al. 1992)."""
    ln_e = np.log(restitution)
    return -ln_e / np.sqrt(ln_e**2 + math.pi**2)


@attrs.frozen
class LinearSpringDashpot(ContactLaw):
    """Linear spring–dashpot (Cundall–Strack): k_n delta, k_t xi, Coulomb-capped."""

    name: ClassVar[str] = "linear_spring_dashpot"
    elastic_model: ClassVar[str] = "linear"
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("spring_normal", "N/m", "k_n: normal spring stiffness"),
        Parameter("spring_tangential", "N/m", "k_t: tangential spring stiffness"),
    )

    spring_normal: float = attrs.field(default=5.0, converter=float, validator=_positive)
    spring_tangential: float = attrs.field(default=4.0, converter=float, validator=_positive)

    def elastic_normal_force(self, overlap, pair, contact_radius=None):
        return self.spring_normal * np.maximum(overlap, 0.0)

    def elastic_potential(self, overlap, pair, contact_radius=None):
        return 0.5 * self.spring_normal * np.maximum(overlap, 0.0) ** 2

    def normal_stiffness(self, overlap, pair, contact_radius=None):
        return np.where(overlap > 0.0, self.spring_normal, 0.0)

    def normal_damping_coefficient(self, overlap, pair, restitution, contact_radius=None):
        c = 2.0 * damping_ratio(restitution) * np.sqrt(self.spring_normal * pair.effective_mass)
        return np.where(overlap > 0.0, c, 0.0)

    def tangential_stiffness(self, overlap, pair, contact_radius=None):
        return np.where(overlap > 0.0, self.spring_tangential, 0.0)

    def tangential_damping_coefficient(self, overlap, pair, restitution, contact_radius=None):
        c = 2.0 * damping_ratio(restitution) * np.sqrt(self.spring_tangential
                                                       * pair.effective_mass)
        return np.where(overlap > 0.0, c, 0.0)


@granucoh.hookimpl
def granucoh_register_laws():
    return [LinearSpringDashpot]
