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

from .core._identity import ByIdentity

__all__ = ["Mode", "StabilityReport", "stability", "member_limits", "describe_member",
           "StabilityWarning"]


class StabilityWarning(UserWarning):
    """A time step above the fixed-step integrator's stability limit.

    Examples
    --------
    >>> import warnings
    >>> from granucoh import FixedStep, Scene, StabilityWarning
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = FixedStep(dt=1e-5).run(Scene.paper("wall", "sjkr", 500.0, v0=0.16).model())
    >>> any(issubclass(w.category, StabilityWarning) for w in caught)
    True
    """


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
        return critical_step(self.stiffness, self.mass, self.damping_ratio)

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


def _sqrt(x):
    return math.sqrt(x) if isinstance(x, float) else np.sqrt(x)


def damping_ratio(coefficient, stiffness, mass):
    """zeta = c / (2 sqrt(k m)) of a mode (numbers or arrays, element by element)."""
    return coefficient / (2.0 * _sqrt(stiffness * mass))


def critical_step(stiffness, mass, zeta):
    """Velocity Verlet's limit dt_c = (2 / omega) (sqrt(1 + zeta^2) - zeta), omega =
    sqrt(k / m) (numbers or arrays, element by element)."""
    return 2.0 / _sqrt(stiffness / mass) * (_sqrt(1.0 + zeta * zeta) - zeta)


def _worst(x) -> float:
    return float(x) if isinstance(x, float) else float(np.max(np.asarray(x)))


def _least(x) -> float:
    return float(x) if isinstance(x, float) else float(np.min(np.asarray(x)))


def _ratio(coefficient, stiffness, mass) -> float:
    """zeta = c / (2 sqrt(k m)), the largest over the batch (0 without damping)."""
    if isinstance(coefficient, float) and isinstance(stiffness, float):  # a single scene
        return damping_ratio(coefficient, stiffness, mass) if stiffness > 0 else 0.0
    c = np.asarray(coefficient, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    return _worst(np.where(k > 0, damping_ratio(c, np.where(k > 0, k, 1.0), mass), 0.0))


def _raw_modes(system, c, delta) -> list[tuple]:
    """(kind, stiffness, mass, damping) of contact ``c``'s normal, tangential and rolling
    modes at overlap ``delta``, per batch member (arrays); ``damping(mass)`` gives the
    mode's damping coefficient (None: undamped)."""
    pair, model = c.model.pair, c.model
    free = [system.bodies[b] for b in (c.first, c.second) if not system.bodies[b].fixed]
    m_n = 1.0 / sum(1.0 / np.asarray(b.mass) for b in free)
    m_t = 1.0 / sum(1.0 / np.asarray(b.mass) + np.asarray(b.radius) ** 2
                    / np.asarray(b.inertia) for b in free)
    s_n, s_t = model.stiffness(delta)
    radius = model.normal.contact_radius(delta)
    damped = model.damped
    c_n = model.contact.normal_damping_coefficient(delta, pair, pair.restitution, radius) \
        if damped else None
    modes = [("normal", s_n, m_n, None if c_n is None else lambda m: c_n)]
    if s_t is not None:
        c_t = model.contact.tangential_damping_coefficient(
            delta, pair, pair.restitution, radius) if damped else None
        modes.append(("tangential", s_t, m_t, None if c_t is None else lambda m: c_t))
    k_r = model.rolling_stiffness(delta)
    if k_r is not None:  # a rolling spring k_r against the rolling inertia I_r, own dashpot
        modes.append(("rolling", k_r, np.asarray(model.rolling.rolling_inertia),
                      lambda m: model.rolling.law.damping_coefficient(np.asarray(k_r), m)))
    return modes


def _modes_of(system, c, delta) -> list[Mode]:
    """The normal, tangential and rolling modes of contact ``c`` at overlap ``delta``, each
    at the stiffest value over the batch (the largest stiffness, smallest mass)."""
    out = []
    for kind, k, m, damping in _raw_modes(system, c, delta):
        m = _least(m)
        zeta = _ratio(damping(m), k, m) if damping is not None else 0.0
        out.append(Mode(c.label, kind, delta, _worst(k), m, zeta))
    return out


def _expected(model):
    """(contact, overlap) of every contact the scene expects to form (a positive overlap)."""
    overlaps = model.scales.overlaps
    for c in model.system.contacts:
        delta = overlaps.get(c.role)
        if delta is not None and _worst(delta) > 0:
            yield c, delta


_REPORTS = ByIdentity(1024)  # per system and overlaps (kept while the system lives)


def stability(model) -> StabilityReport:
    """The linearised modes of every contact of ``model`` and their Verlet limits.

    For a batch, each mode takes the stiffest value over the batch (the largest
    overlap and smallest mass), so the limit holds for every member. The report of a system
    at given overlaps is made once (a search asks again every round, its system the same).

    Examples
    --------
    >>> from granucoh import Scene, stability
    >>> report = stability(Scene.paper("wall", "sjkr", 500.0, v0=0.16).model())
    >>> f"{report.critical_time_step:.2e} s"  # the auto step is a fraction of it
    '...'
    """
    expected = [(c, _worst(delta)) for c, delta in _expected(model)]
    key = tuple((c.label, delta) for c, delta in expected)
    report = _REPORTS.get(model.system, key)
    if report is None:
        modes = []
        for c, delta in expected:
            modes.extend(m for m in _modes_of(model.system, c, delta) if m.stiffness > 0)
        report = _REPORTS.put(model.system, key, StabilityReport(tuple(modes)))
    return report


def member_limits(model) -> np.ndarray:
    """Each batch member's own stability limit (s; an array of the batch shape): the
    critical step of :class:`Mode` from the member's own overlaps, stiffnesses, masses and
    damping, so that a member gets the limit it would get as a scene of its own."""
    shape = model.batch_shape
    limit = np.full(shape, np.inf)
    for c, delta in _expected(model):
        delta = np.broadcast_to(np.asarray(delta, dtype=float), shape)
        for _, k, m, damping in _raw_modes(model.system, c, delta):
            k, m = (np.broadcast_to(np.asarray(x, dtype=float), shape) for x in (k, m))
            stiff = k > 0
            k1 = np.where(stiff, k, 1.0)
            zeta = (damping_ratio(np.asarray(damping(m), dtype=float), k1, m)
                    if damping is not None else 0.0)
            limit = np.minimum(limit, np.where(stiff, critical_step(k1, m, zeta), np.inf))
    return limit


def describe_member(model, index, dt) -> str:
    """"member (i, ...): dt = ... is ... x the stability limit ..." for the batch member at
    ``index``, from its own scene's modes (``dt``: a step per member, broadcast to the batch)."""
    i = tuple(int(x) for x in index)
    step = float(np.broadcast_to(dt, model.batch_shape)[i])
    return f"member {i}: " + stability(model.scene.element(i).model()).describe(step)
