"""Rolling resistance: the Constant Directional Torque model (CDT, Eq. 6) and none.

CDT (Ai et al. 2011, model A; Eq. 6)::

    T_r = -mu_r R* |F_n| (omega_1 - omega_2) / |omega_1 - omega_2|

The direction function is discontinuous at zero relative rotation; at exactly
zero it gives zero torque (``numpy.sign`` convention).
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np

from ..materials import Pair
from .base import Parameter, RollingResistance


@attrs.frozen
class ConstantDirectionalTorque(RollingResistance):
    """Constant Directional Torque rolling friction (Ai et al. 2011; Eq. 6)."""

    name: ClassVar[str] = "cdt"
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    #: The torque jumps at zero relative rotation: integrators treat it deliberately
    #: (fixed step: a limiter that stops omega_rel without reversing it; event-driven:
    #: roll/lock events). See granucoh.integrators.
    sign_discontinuous: ClassVar[bool] = True

    def torque_magnitude(self, normal_force, pair: Pair, rolling_friction):
        """mu_r R* |F_n| (N m), Eq. 6."""
        return rolling_friction * pair.effective_radius * np.abs(normal_force)

    def torque(self, relative_angular_velocity, normal_force, pair: Pair, rolling_friction,
               vector: bool = False):
        w = np.asarray(relative_angular_velocity, dtype=float)
        mag = self.torque_magnitude(normal_force, pair, rolling_friction)
        if not vector:
            return -mag * np.sign(w)
        norm = np.linalg.norm(w, axis=-1, keepdims=True)
        unit = np.divide(w, norm, out=np.zeros_like(w), where=norm > 0)
        return -np.asarray(mag)[..., None] * unit


@attrs.frozen
class NoRollingResistance(RollingResistance):
    """No rolling resistance: free rolling."""

    name: ClassVar[str] = "none"
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def torque(self, relative_angular_velocity, normal_force, pair: Pair, rolling_friction,
               vector: bool = False):
        return np.zeros_like(np.asarray(relative_angular_velocity, dtype=float))

    def is_null(self) -> bool:
        return True
