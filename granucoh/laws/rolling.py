"""Rolling resistance: the Constant Directional Torque model (CDT, Eq. 6) and none.

CDT (Ai et al. 2011, model A; Eq. 6)::

    T_r = -mu_r R* |F_n| (omega_1 - omega_2) / |omega_1 - omega_2|

The direction function is discontinuous at zero relative rotation, so CDT is
a *constraint* law: the engine applies whatever torque keeps the contact from
rolling when that needs less than mu_r R* |F_n| (stick detection in the
fixed-step integrator, lock/roll events in the event-driven one), and the
limit against the rolling direction otherwise — see
:class:`granucoh.laws.base.ConstraintRollingResistance`.
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np

from ..core.materials import Pair
from .base import ConstraintRollingResistance, Parameter, RollingResistance


@attrs.frozen
class ConstantDirectionalTorque(ConstraintRollingResistance):
    """Constant Directional Torque rolling friction (Ai et al. 2011; Eq. 6).

    Examples
    --------
    >>> from granucoh import ConstantDirectionalTorque, paper_pair
    >>> cdt = ConstantDirectionalTorque()
    >>> f"{float(cdt.torque_limit(1e-9, paper_pair(), 0.3)):.4e} N m"  # mu_r R* F_n
    '1.4286e-15 N m'
    """

    name: ClassVar[str] = "cdt"
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def torque_limit(self, normal_force, pair: Pair, rolling_friction):
        """mu_r R* |F_n| (N m), Eq. 6."""
        return rolling_friction * pair.effective_radius * np.abs(normal_force)


@attrs.frozen
class NoRollingResistance(RollingResistance):
    """No rolling resistance: free rolling.

    Examples
    --------
    >>> from granucoh import NoRollingResistance
    >>> NoRollingResistance().is_null()
    True
    """

    name: ClassVar[str] = "none"
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def torque(self, relative_angular_velocity, normal_force, pair: Pair, rolling_friction):
        return tuple(0.0 * np.asarray(w, dtype=float) for w in relative_angular_velocity)

    def is_null(self) -> bool:
        return True
