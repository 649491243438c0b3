"""The fixed-step integrator's stability limit, from the scene's stiffest modes.

Velocity Verlet integrates an undamped oscillator of angular frequency omega
stably only while omega dt < 2; with a damping ratio zeta the limit is
dt_c = (2 / omega) (sqrt(1 + zeta^2) - zeta). granucoh evaluates, per contact
of a scene, the linearised modes at the overlap where the scene says that
contact is stiffest (``Model.scales.overlaps``; a contact the scene does not
expect to form is left out), each from the contact model's own stiffness:

* **normal**: the normal slot's tangent stiffness (Hertz: S_n = 2 E* a; the
  cohesive softening of SJKR/VDW is left out, which is conservative) with the
  reduced mass of the free bodies;
* **tangential**: the tangential stiffness (S_t = 8 G* a) with the effective
  mass of the contact point, 1/m_t = sum over the free bodies of
  (1/m + l^2 / I) — for a solid sphere on a fixed body m_t = 2 m / 7;
* **rolling**: CDT has no rolling stiffness (a constraint; the stick treatment
  is a dead-beat update that cannot go unstable), so it adds no mode; a
  spring-type law (EPSD) adds k_r against the rolling inertia
  I_r = [sum 1/(I + m r^2)]^-1, with its own dashpot's damping ratio.

Damping ratios zeta = c / (2 sqrt(k m)) of each mode from the contact law's
own damping coefficients (Hertz–Mindlin: sqrt(5/6) beta for the normal mode).
"""

from __future__ import annotations

import math

import attrs
import numpy as np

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
        """The smallest limit over all modes (s); infinite without any mode."""
        return min((m.critical_time_step for m in self.modes), default=math.inf)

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


def _least(x) -> float:
    return float(np.min(np.asarray(x)))


def _ratio(coefficient, stiffness, mass) -> float:
    """zeta = c / (2 sqrt(k m)), the largest over the batch (0 without damping)."""
    c = np.asarray(coefficient, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    return _worst(np.where(k > 0, c / (2.0 * np.sqrt(np.where(k > 0, k, 1.0) * mass)), 0.0))


def _modes_of(system, c, delta) -> list[Mode]:
    """The normal, tangential and rolling modes of contact ``c`` at overlap ``delta``."""
    pair, model = c.model.pair, c.model
    free = [system.bodies[b] for b in (c.first, c.second) if not system.bodies[b].fixed]
    m_n = _least(1.0 / sum(1.0 / np.asarray(b.mass) for b in free))
    m_t = _least(1.0 / sum(1.0 / np.asarray(b.mass) + np.asarray(b.radius) ** 2
                           / np.asarray(b.inertia) for b in free))
    s_n, s_t = model.stiffness(delta)
    radius = model.normal.contact_radius(delta)
    zeta_n = _ratio(model.contact.normal_damping_coefficient(delta, pair, pair.restitution,
                                                             radius), s_n, m_n) \
        if model.damped else 0.0
    modes = [Mode(c.label, "normal", delta, _worst(s_n), m_n, zeta_n)]
    if s_t is not None:
        zeta_t = _ratio(model.contact.tangential_damping_coefficient(
            delta, pair, pair.restitution, radius), s_t, m_t) if model.damped else 0.0
        modes.append(Mode(c.label, "tangential", delta, _worst(s_t), m_t, zeta_t))
    k_r = model.rolling_stiffness(delta)
    if k_r is not None:  # a rolling spring k_r against the rolling inertia I_r
        i_r = _least(model.rolling.rolling_inertia)
        c_r = model.rolling.law.damping_coefficient(np.asarray(k_r), i_r)
        modes.append(Mode(c.label, "rolling", delta, _worst(k_r), i_r, _ratio(c_r, k_r, i_r)))
    return modes


def stability(model) -> StabilityReport:
    """The linearised modes of every contact of ``model`` and their Verlet limits.

    For a batch, each mode takes the stiffest value over the batch (the largest
    overlap and smallest mass), so the limit holds for every member.
    """
    system, overlaps = model.system, model.scales.overlaps
    modes = []
    for c in system.contacts:
        delta = overlaps.get(c.role)
        if delta is None or not _worst(delta) > 0:
            continue
        modes.extend(m for m in _modes_of(system, c, _worst(delta)) if m.stiffness > 0)
    return StabilityReport(tuple(modes))
