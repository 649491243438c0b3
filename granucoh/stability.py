"""The fixed-step integrator's stability limit, from the scene's stiffest modes.

Velocity Verlet integrates an undamped oscillator of angular frequency omega
stably only while omega dt < 2; with a damping ratio zeta the limit is
dt_c = (2 / omega) (sqrt(1 + zeta^2) - zeta). granucoh evaluates, per contact
of a scene, the linearised modes at the overlap where they are stiffest:

* **normal**: S_n = 2 E* sqrt(R* delta) (the Hertz tangent stiffness; the
  cohesive softening of SJKR/VDW is ignored, which is conservative) with the
  pair's reduced mass m*;
* **tangential**: S_t = 8 G* sqrt(R* delta) with the effective mass of the
  contact point, 1/m_t = sum over the free bodies of (1/m + l^2 / I) — for a
  solid sphere on a fixed body m_t = 2 m / 7;
* **rolling**: CDT has no rolling stiffness (a constant torque; the stick
  treatment is a dead-beat update that cannot go unstable), so it adds no mode;
  a spring-type law (EPSD) adds k_r against the rolling inertia
  I_r = [sum 1/(I + m r^2)]^-1, with its own dashpot's damping ratio.

The API–carrier contact is evaluated at the equilibrium overlap; the
carrier–wall contact at the largest overlap of the Hertz impact at v0,
delta_max = (15 m* v0^2 / (16 E* sqrt(R*)))^(2/5); the slide scene's
sphere–wall contact at its weight's overlap. The API–wall contact of the wall
scene is left out: the scene does not start in it and its overlap, should
the API reach the wall, is not known beforehand. Damping ratio of the
restitution damping: zeta = sqrt(5/6) beta (normal and tangential).
"""

from __future__ import annotations

import math

import attrs
import numpy as np

from .laws.hertz_mindlin import damping_ratio
from .scene import FIXED_CARRIER, WALL, Model

__all__ = ["Mode", "StabilityReport", "stability", "StabilityWarning"]


class StabilityWarning(UserWarning):
    """A time step above the fixed-step integrator's stability limit."""


@attrs.frozen
class Mode:
    contact: str
    kind: str  # "normal", "tangential" or "rolling"
    overlap: float  # m, where the stiffness is taken
    stiffness: float  # N/m
    mass: float  # kg
    damping_ratio: float

    @property
    def omega(self) -> float:
        return math.sqrt(self.stiffness / self.mass)

    @property
    def critical_time_step(self) -> float:
        z = self.damping_ratio
        return 2.0 / self.omega * (math.sqrt(1.0 + z * z) - z)

    def as_dict(self) -> dict:
        return {**attrs.asdict(self), "omega": self.omega,
                "critical_time_step": self.critical_time_step}


@attrs.frozen
class StabilityReport:
    modes: tuple[Mode, ...]

    @property
    def critical_time_step(self) -> float:
        """The smallest limit over all modes (s)."""
        return min(m.critical_time_step for m in self.modes)

    @property
    def limiting_mode(self) -> Mode:
        return min(self.modes, key=lambda m: m.critical_time_step)

    def describe(self, dt: float | None = None) -> str:
        m = self.limiting_mode
        text = (f"stability limit {self.critical_time_step:.3g} s set by the {m.contact} "
                f"{m.kind} mode (stiffness {m.stiffness:.3g} N/m at overlap {m.overlap:.3g} m, "
                f"mass {m.mass:.3g} kg)")
        if dt is not None:
            text = f"dt = {dt:.3g} s is {dt / self.critical_time_step:.2f} x the " + text
        return text


def _worst(x) -> float:
    return float(np.max(np.asarray(x)))


def stability(model: Model) -> StabilityReport:
    """The linearised modes of every contact of ``model`` and their Verlet limits.

    For a batch, each mode takes the stiffest value over the batch (the largest
    overlap and smallest mass), so the limit holds for every member.
    """
    s = model.scene
    modes = []
    inertia = model.inertia_array
    for c in model.contacts:
        if c.label == "api-wall" and s.kind == "wall":
            continue
        pair = c.pair
        if c.label == "carrier-wall":
            m = pair.effective_mass
            delta = (15.0 * m * np.asarray(s.v0) ** 2
                     / (16.0 * pair.effective_modulus * np.sqrt(pair.effective_radius))) ** 0.4
        else:
            delta = model.equilibrium_overlap()
        delta = _worst(delta)
        bodies = [b for b in (c.first, c.second) if b >= 0]
        lever = {b: model.radius[b] for b in bodies}
        inv_mt = sum(1.0 / np.asarray(model.mass[b]) + lever[b] ** 2 / np.asarray(inertia[b])
                     for b in bodies)
        if c.second in (WALL, FIXED_CARRIER):
            m_n = model.mass[c.first]
        else:
            m_n = pair.effective_mass
        zeta = _worst(math.sqrt(5.0 / 6.0) * damping_ratio(pair.restitution))
        s_n = _worst(c.contact.normal_stiffness(delta, pair))
        modes.append(Mode(c.label, "normal", delta, s_n, float(np.min(m_n)), zeta))
        if c.friction:
            s_t = _worst(c.contact.tangential_stiffness(delta, pair))
            modes.append(Mode(c.label, "tangential", delta, s_t, float(np.min(1.0 / inv_mt)), zeta))
        if c.rolling_history:  # a rolling spring k_r against the rolling inertia I_r
            k_r = _worst(c.rolling.rolling_stiffness(s_n, pair, pair.rolling_friction))
            i_r = float(np.min(model.rolling_inertia(c)))
            c_r = _worst(c.rolling.damping_coefficient(k_r, i_r))
            modes.append(Mode(c.label, "rolling", delta, k_r, i_r,
                              c_r / (2.0 * math.sqrt(i_r * k_r)) if k_r > 0 else 0.0))
    return StabilityReport(tuple(modes))
