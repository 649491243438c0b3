"""The slots of a contact and the history algorithms that fill them, written once.

:class:`granucoh.model.contact.ContactModel` assembles a contact from these
slot objects, each built over the constitutive functions of the user's laws
(:mod:`granucoh.laws.base`):

* :class:`NormalSlot` — the elastic force of the contact law, minus an additive
  cohesion law's attraction, or a cohesive normal law (JKR) in its place;
  the JKR ``bonded`` flag and how it advances; where the contact breaks.
* :class:`MindlinSpring` — the tangential spring: trial displacement, Coulomb
  cap with the spring rescaled on slip and the dashpot off while sliding
  (LIGGGHTS ``tangential history``), 3-D transport into the current tangent
  plane, and its continuous form with stick/slip switches for the
  event-driven integrator.
* :class:`DirectRolling`, :class:`ConstraintRolling`, :class:`SpringRolling` —
  the three styles of rolling resistance; the constraint torques themselves
  are solved coupled over all contacts by :mod:`granucoh.model.constraints`.

Every method takes arrays of the batch shape; vectors are tuples of component
arrays in the conventions of :mod:`granucoh.model.vectors`. Discrete methods
(``step``) serve the fixed-step integrator and return the new history;
continuous ones (``rate``) serve the event-driven integrator and return the
history's time derivative in a given mode. Modes and their switch functions
are the event-driven integrator's events.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from ..core.materials import Pair
from .base import CohesionLaw, ContactLaw, RollingResistance

__all__ = ["NormalSlot", "MindlinSpring", "DirectRolling", "ConstraintRolling",
           "SpringRolling", "rolling_slot", "TINY"]

TINY = 1e-300  # guards a division by a length that may be exactly zero


@attrs.frozen
class NormalSlot:
    """Normal force of a contact: elastic law (+ additive cohesion), or a cohesive normal law."""

    contact: ContactLaw
    cohesion: CohesionLaw | None
    pair: Pair
    radius_from_law: bool = True  # conventions "law": a cohesive normal law's own radius
    _pull_off: Any = attrs.field(init=False, default=0.0, eq=False, repr=False)
    _break: Any = attrs.field(init=False, default=0.0, eq=False, repr=False)

    def __attrs_post_init__(self) -> None:
        if self.cohesion is not None:  # constants of the run, computed once
            object.__setattr__(self, "_pull_off", self.cohesion.pull_off_force(self.pair))
            object.__setattr__(self, "_break", self.cohesion.break_overlap(self.pair))

    @property
    def replaced(self) -> bool:
        """True if a cohesive normal law (JKR) takes the slot instead of the elastic law."""
        return self.cohesion is not None and self.cohesion.replaces_elastic

    @property
    def hysteresis(self) -> bool:
        return self.cohesion is not None and self.cohesion.has_hysteresis

    @property
    def name(self) -> str:
        return self.cohesion.name if self.replaced else self.contact.elastic_model

    @property
    def bonded_contact(self) -> bool:
        """True if a bonded pair stays in contact in tension (JKR's neck)."""
        return self.hysteresis and getattr(self.cohesion, "bonded_contact", False)

    def elastic_radius(self, overlap):
        """The contact law's own contact radius (Hertz: sqrt(R* delta)), for its elastic force."""
        return self.contact.contact_radius(overlap, self.pair)

    def contact_radius(self, overlap, bonded=True, elastic=None):
        """The contact radius a (m) of the tangential stiffness and the damping: the
        cohesive normal law's own where it keeps a bonded contact (JKR, in tension too)
        and the conventions say so, else the contact law's (``elastic``, if computed)."""
        if not (self.bonded_contact and self.radius_from_law):
            return self.elastic_radius(overlap) if elastic is None else elastic
        d = np.asarray(overlap, dtype=float)
        on = self.active(d, bonded)
        safe = np.where(on, d, self.cohesion.equilibrium_overlap(self.pair))
        return np.where(on, self.cohesion.contact_radius(safe, self.pair), 0.0)

    def forces(self, overlap, radius, bonded):
        """(net conservative force, the contact law's elastic force), N."""
        elastic = self.contact.elastic_normal_force(overlap, self.pair, radius)
        coh = self.cohesion
        if coh is None:
            return elastic, elastic
        if coh.replaces_elastic:
            return coh.normal_force(overlap, self.pair, bonded), elastic  # JKR, Eqs. 7-8
        return elastic - coh.cohesive_force(overlap, self.pair), elastic  # Eqs. 11-12

    def potential(self, overlap, radius, bonded):
        """(elastic, cohesive) potential energy (J); their sum is the slot's potential."""
        elastic = self.contact.elastic_potential(overlap, self.pair, radius)
        coh = self.cohesion
        if coh is None:
            return elastic, 0.0 * elastic
        if coh.replaces_elastic:
            on = np.asarray(bonded) | (np.asarray(overlap) >= 0)
            return elastic, np.where(on, coh.potential_energy(overlap, self.pair) - elastic, 0.0)
        return elastic, coh.cohesive_potential(overlap, self.pair)

    def stiffness(self, overlap):
        """The tangent normal stiffness dF/d(delta) (N/m) of the conservative force, for the
        stability limit: the elastic law's, less an additive law's d(attraction)/d(delta)
        (SJKR softens the contact), or the cohesive normal law's own (JKR)."""
        coh = self.cohesion
        if coh is not None and coh.replaces_elastic:
            return coh.normal_stiffness(overlap, self.pair)
        k = self.contact.normal_stiffness(overlap, self.pair, self.elastic_radius(overlap))
        if coh is not None:
            k = k - coh.cohesive_stiffness(overlap, self.pair)
        return k

    def pull_off(self):
        """The cohesion law's pull-off force (N), 0 without one."""
        return self._pull_off

    def break_overlap(self):
        """Where the contact breaks (m): the cohesion law's break point, 0 without one."""
        return self._break

    def advance(self, overlap, bonded):
        """The bonded flag after an evaluation: the cohesion law's rule for a law with
        hysteresis (JKR), else whether the overlap is above the break point."""
        if self.hysteresis:
            return self.cohesion.advance_bond(overlap, bonded, self.pair)
        return overlap >= self.break_overlap()  # bonded while above the break point

    def broken(self, overlap, bonded_after):
        """True where the contact is broken after an evaluation."""
        if self.hysteresis:
            return ~np.asarray(bonded_after)
        return np.asarray(overlap) < self.break_overlap()

    def active(self, overlap, bonded):
        """Where friction and rolling resistance act: the surfaces touch — pressed
        together, or held by a bond that keeps a contact in tension (JKR)."""
        touching = np.asarray(overlap) > 0.0
        if self.bonded_contact:
            return touching | (np.asarray(bonded) & (np.asarray(overlap) >= self._break))
        return touching

    def ends_on_touch(self, bonded: bool) -> bool:
        """Whether the contact ends where the overlap falls through zero (not for a bonded
        JKR contact: it holds, in tension, to its break point)."""
        return not (self.bonded_contact and bonded)

    def boundaries(self, bonded: bool) -> list[tuple[float, frozenset]]:
        """Overlaps where the normal force or the contact's modes change, as (value, kinds),
        sorted.

        ``touch`` is zero overlap (Hertz onset and end; friction and rolling switch
        there, unless a bonded contact holds in tension); ``break`` where a bonded
        contact lets go (crossed upwards: where it bonds again, for laws without
        hysteresis); ``kink`` any other point the cohesion law declares. SJKR's break
        is at zero overlap, where it touches: both kinds at one value.
        """
        out: dict[float, set] = {0.0: {"touch"}}
        coh = self.cohesion
        if coh is not None:
            for b in (*coh.kinks(self.pair), *coh.discontinuities(self.pair)):
                out.setdefault(float(np.max(b)), set()).add("kink")
            if bonded or not coh.has_hysteresis:
                out.setdefault(float(np.max(self.break_overlap())), set()).add("break")
        return sorted((value, frozenset(kinds)) for value, kinds in out.items())


def _shrink(space, vec, size, limit):
    """vec scaled to length <= limit (given its length)."""
    ratio = np.minimum(1.0, limit / np.maximum(size, TINY))
    return space.scale(ratio, vec)


@attrs.frozen
class MindlinSpring:
    """The tangential slot: a Mindlin spring xi with Coulomb sliding (Eq. 5).

    F_t = -S_t xi - c_t v_t while sticking, |S_t xi| <= mu_s |F_cap|. On slip the
    spring is rescaled so that its force equals the Coulomb limit and the
    dashpot is dropped (LIGGGHTS ``tangential history``). History: ``spring``,
    a tangent vector (m).
    """

    law: ContactLaw
    pair: Pair
    damped: bool

    history = (("spring", "tangent"),)
    #: mode switches of the event-driven integrator: name -> the way its value crosses zero
    switches = {"slip_start": 1.0, "slip_end": -1.0}

    def switch(self, name, space, spring, parts, mode):
        """Apply a mode switch; returns the new spring. Slip ends with the spring exactly
        on the Coulomb limit L = mu_s |F_cap| / S_t along its direction."""
        if name == "slip_start":
            mode.slipping = True
            return spring
        mode.slipping = False
        k, _, limit = parts
        unit, _ = space.unit(spring)
        return space.scale(limit / np.maximum(k, TINY), unit)

    def parts(self, overlap, radius, cap):
        """(S_t, c_t, Coulomb limit mu_s |F_cap|) at this evaluation."""
        k = self.law.tangential_stiffness(overlap, self.pair, radius)
        c = (self.law.tangential_damping_coefficient(overlap, self.pair, self.pair.restitution,
                                                     radius) if self.damped else 0.0)
        return k, c, self.pair.static_friction * cap

    def step(self, space, normal, spring, velocity, dt, parts):
        """One fixed step: (force, new spring, sliding) from the spring before the step."""
        k, c, limit = parts
        trial = space.add(space.transport(spring, normal), space.scale(dt, velocity))
        size = k * space.norm(trial)
        sliding = size > limit
        new = _shrink(space, trial, size, limit)
        force = space.scale(-k, new)
        if self.damped:
            force = space.sub(force, space.where(~sliding, space.scale(c, velocity)))
        return force, new, sliding

    def rate(self, space, normal, normal_rate, spring, velocity, parts, slipping, limit_rate):
        """Continuous form: (force, d spring/dt) in the stick or slip mode.

        Sticking: F = -S_t xi - c_t v_t, d xi/dt = v_t. Sliding: the spring rides
        on the limit, xi = L xi_hat with L = mu_s |F_cap| / S_t, so
        F = -mu_s |F_cap| xi_hat and d xi/dt = (dL/dt) xi_hat + (the part of v_t
        across xi_hat) — the continuous limit of the rescale. In 3-D the spring
        also turns with the tangent plane, -(xi . dn/dt) n.
        """
        k, c, limit = parts
        if slipping:
            unit, _ = space.unit(spring)
            force = space.scale(-limit, unit)
            along = space.dot(velocity, unit)
            rate = space.add(space.scale(limit_rate, unit),
                             space.sub(velocity, space.scale(along, unit)))
        else:
            force = space.sub(space.scale(-k, spring), space.scale(c, velocity))
            rate = velocity
        if normal_rate is not None:  # 3-D: carried with the tangent plane
            rate = space.sub(rate, space.scale(space.dot(spring, normal_rate), normal))
        return force, rate

    def stick_margin(self, space, spring, parts):
        """|S_t xi| - mu_s |F_cap|: crosses zero upwards where sticking turns to slip."""
        k, _, limit = parts
        return k * space.norm(spring) - limit

    def slip_rate(self, space, spring, velocity, limit_rate):
        """v_t . xi_hat - dL/dt: the sliding rate; crosses zero downwards where slip ends."""
        unit, _ = space.unit(spring)
        return space.dot(velocity, unit) - limit_rate


@attrs.frozen
class DirectRolling:
    """A direct rolling law: its torque from the current relative rolling rate."""

    law: RollingResistance
    pair: Pair

    history = ()

    def torque(self, omega, cap):
        t = self.law.torque(omega, cap, self.pair, self.pair.rolling_friction)
        if not isinstance(t, tuple) or len(t) != len(omega):
            raise ValueError(f"rolling law {self.law.name!r}: torque() must return a tuple of "
                             f"{len(omega)} component(s), like its relative_angular_velocity "
                             f"argument, got {type(t).__name__}")
        return t


@attrs.frozen
class ConstraintRolling:
    """A constraint rolling law (CDT): the limit here, the torque from the coupled solve."""

    law: RollingResistance
    pair: Pair

    history = ()
    switches = {"lock": -1.0, "turn": -1.0, "unlock": 1.0}

    def limit(self, cap):
        return self.law.torque_limit(cap, self.pair, self.pair.rolling_friction)


@attrs.frozen
class SpringRolling:
    """A spring rolling law (EPSD): elastic–plastic spring torque M_k with a dashpot.

    dM_k = -k_r omega_rel dt, |M_k| <= M_m (plastic rolling beyond), plus the
    dashpot -C_r omega_rel except at full mobilisation (LIGGGHTS ``epsd``).
    History: ``rolling_spring``, an angular vector (N m).
    """

    law: RollingResistance
    pair: Pair
    rolling_inertia: Any

    history = (("rolling_spring", "angular"),)
    switches = {"yield": 1.0, "unyield": -1.0}

    def switch(self, name, space, spring, parts, mode):
        """Apply a mode switch; returns the new spring torque (on the limit when plastic
        rolling ends)."""
        if name == "yield":
            mode.plastic = True
            return spring
        mode.plastic = False
        unit, _ = space.unit(spring)
        return space.scale(parts[1], unit)

    def parts(self, normal_stiffness, cap):
        """(k_r, M_m, C_r) at this evaluation."""
        mu_r = self.pair.rolling_friction
        k_r = self.law.rolling_stiffness(normal_stiffness, self.pair, mu_r)
        limit = self.law.mobilisation_limit(cap, self.pair, mu_r)
        return k_r, limit, self.law.damping_coefficient(k_r, self.rolling_inertia)

    def step(self, space, normal, spring, omega, dt, parts):
        """One fixed step: (torque, new spring torque)."""
        k_r, limit, c_r = parts
        trial = space.sub(space.transport(spring, normal), space.scale(k_r * dt, omega))
        size = space.norm(trial)
        plastic = size > limit
        new = _shrink(space, trial, size, limit)
        return space.sub(new, space.where(~plastic, space.scale(c_r, omega))), new

    def rate(self, space, normal, normal_rate, spring, omega, parts, plastic, limit_rate):
        """Continuous form: (torque, d M_k/dt); plastic: M_k rides on the limit, no dashpot.
        In 3-D the spring also turns with the tangent plane, -(M_k . dn/dt) n, as the
        fixed step transports it."""
        k_r, limit, c_r = parts
        if plastic:
            unit, _ = space.unit(spring)
            along = space.dot(omega, unit)
            rate = space.add(space.scale(limit_rate, unit),
                             space.scale(-k_r, space.sub(omega, space.scale(along, unit))))
            torque = space.scale(limit, unit)
        else:
            torque, rate = space.sub(spring, space.scale(c_r, omega)), space.scale(-k_r, omega)
        if normal_rate is not None:
            rate = space.sub(rate, space.scale(space.dot(spring, normal_rate), normal))
        return torque, rate

    def yield_margin(self, space, spring, parts):
        """|M_k| - M_m: crosses zero upwards at full mobilisation."""
        return space.norm(spring) - parts[1]

    def plastic_rate(self, space, spring, omega, parts, limit_rate):
        """The rate at which the spring would grow past the limit; crosses zero downwards
        where plastic rolling ends: -k_r omega . M_hat - dM_m/dt."""
        unit, _ = space.unit(spring)
        return -parts[0] * space.dot(omega, unit) - limit_rate


def rolling_slot(law: RollingResistance | None, pair: Pair, rolling_inertia):
    """The slot object of a rolling law by its style; None for no rolling resistance."""
    if law is None:
        return None
    style = getattr(law, "style", "direct")
    if style == "direct":
        return DirectRolling(law, pair)
    if style == "constraint":
        return ConstraintRolling(law, pair)
    if style == "spring":
        return SpringRolling(law, pair, rolling_inertia)
    raise ValueError(f"rolling law {law.name!r} has style {style!r}; expected one of "
                     "'direct', 'constraint', 'spring'")
