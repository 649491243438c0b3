"""EPSD rolling resistance for granucoh: an elastic-plastic rolling spring with a dashpot.

Ai, Chen, Rotter & Ooi (2011), "Assessment of rolling resistance models in
discrete element simulations", Powder Technology 206, 269-282: type C, the
spring-dashpot alternative to the CDT model (type A, granucoh's ``cdt``). As in
LIGGGHTS ``rolling_friction epsd``:

    M_r   = M_k + M_d
    dM_k  = -k_r d(theta_rel),  |M_k| <= M_m = mu_r R* |F_n|   (full mobilisation)
    k_r   = 2.25 k_n mu_r^2 R*^2                              (Ai et al., Eq. 21)
    M_d   = -C_r omega_rel,  C_r = 2 eta_r sqrt(I_r k_r),  off at full mobilisation

with k_n the normal contact stiffness and I_r the rolling inertia about the
contact point. granucoh's integrators carry M_k per contact (the law declares
``has_history``); this module gives the law's three pieces.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

import granucoh
from granucoh.laws import Parameter, SpringRollingResistance

__all__ = ["Epsd", "granucoh_register_laws"]


def _non_negative(instance, attribute, value):
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{attribute.name} must be finite and >= 0, got {value!r}")


@attrs.frozen
class Epsd(SpringRollingResistance):
    """EPSD: elastic-plastic rolling spring with a dashpot (Ai et al. 2011, type C)."""

    name: ClassVar[str] = "epsd"
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter("stiffness_factor", "-", "k_r = factor * k_n mu_r^2 R*^2 (Ai et al.: 2.25)"),
        Parameter("viscous_damping", "-", "eta_r of C_r = 2 eta_r sqrt(I_r k_r) (Ai et al.: 0.3)"),
    )

    stiffness_factor: float = attrs.field(default=2.25, converter=float, validator=_non_negative)
    viscous_damping: float = attrs.field(default=0.3, converter=float, validator=_non_negative)

    def rolling_stiffness(self, normal_stiffness, pair, rolling_friction):
        return (self.stiffness_factor * np.asarray(normal_stiffness) * rolling_friction**2
                * pair.effective_radius**2)

    def mobilisation_limit(self, normal_force, pair, rolling_friction):
        return rolling_friction * pair.effective_radius * np.abs(normal_force)

    def damping_coefficient(self, rolling_stiffness, rolling_inertia):
        return 2.0 * self.viscous_damping * np.sqrt(rolling_inertia * rolling_stiffness)


@granucoh.hookimpl
def granucoh_register_laws():
    return [Epsd]
