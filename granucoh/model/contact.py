"""The contact model: one contact's physics, assembled from slots.

:meth:`ContactModel.build` takes the user's three laws (contact, cohesion,
rolling) and the pair, validates the combination (a bad one fails here with a
message naming both laws, as LAMMPS GRANULAR's ``init()`` does), drops every
term whose coefficient is zero, and fills the slots of
:mod:`granucoh.laws.slots`. Its methods are the only place the physics of a
contact is written; both integrators, the energy ledger and the stability
report call them:

* :meth:`evaluate` — forces, torques and the new history for one fixed step
  (order as LAMMPS ``calculate_forces``: contact radius, normal, damping, the
  Coulomb-cap force, tangential, rolling);
* :meth:`rates` — the same in a given mode with the history's time
  derivatives and the switch functions, for the event-driven integrator;
* :meth:`potential` — elastic and cohesive energy, for the ledger;
* :meth:`stiffness` — normal and tangential stiffness, for the stability limit.

History (per contact, declared by the slots): ``bonded`` (the normal slot:
JKR's hysteresis; always kept where the contact's break is watched as a
detachment), ``spring`` (tangential, a tangent vector) and ``rolling_spring``
(spring-type rolling, an angular vector).
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np

from ..core.errors import NumericalError
from ..laws.base import CohesionLaw, ContactLaw, RollingResistance
from ..laws.slots import (ConstraintRolling, DirectRolling, MindlinSpring, NormalSlot,
                          SpringRolling, rolling_slot)
from ..core.materials import Pair
from .geometry import Geometry

__all__ = ["ContactModel", "ContactForces", "ContactMode", "ContactBuildError"]


class ContactBuildError(ValueError):
    """The laws of a contact cannot be combined; the message names both."""


def _any_nonzero(x) -> bool:
    return bool(np.any(np.asarray(x) != 0))


class ContactForces:
    """What one evaluation of a contact gives (arrays of the batch shape).

    ``fn`` total normal force on the first body (N, repulsive > 0) =
    ``elastic`` (conservative, cohesion included) + ``damping``; ``cap`` the
    normal force of the Coulomb cap and rolling torque; ``active`` where
    friction and rolling act; ``ft`` the tangential force (tangent
    coordinates) or None; ``torque`` the rolling torque on the first body
    (angular vector) or None; ``limit`` a constraint law's torque limit (its
    torque is filled in by the coupled solve; in the continuous form, ``locked`` says
    whether it holds the contact, and ``torque`` is the torque while it rolls);
    ``history`` the new history
    (fixed step) or ``rate`` its derivative (event-driven); ``switches`` the
    event-driven integrator's switch values.
    """

    __slots__ = ("fn", "elastic", "damping", "cap", "active", "ft", "torque", "limit",
                 "history", "rate", "switches", "radius", "normal_stiffness", "roll_force",
                 "locked")

    def __init__(self, fn=0.0, elastic=0.0, damping=0.0, cap=0.0, active=False, ft=None,
                 torque=None, limit=None, history=None, rate=None, switches=None, radius=None,
                 normal_stiffness=None):
        self.fn, self.elastic, self.damping, self.cap = fn, elastic, damping, cap
        self.active, self.ft, self.torque, self.limit = active, ft, torque, limit
        self.history, self.rate, self.switches = history, rate, switches
        self.radius, self.normal_stiffness = radius, normal_stiffness
        self.roll_force = None
        self.locked = False


@attrs.define
class ContactMode:
    """The discrete modes of one contact in the event-driven integrator.

    ``active`` the surfaces touch (friction and rolling act); ``bonded`` the
    normal slot's bond; ``slipping`` the tangential spring rides on the
    Coulomb limit; ``locked`` a constraint rolling law holds the contact, else
    it rolls against ``direction`` (a unit angular vector: the rolling
    direction when the segment began); ``plastic`` a rolling spring rides on
    full mobilisation.
    """

    active: bool = False
    bonded: bool = False
    slipping: bool = False
    locked: bool = False
    direction: Any = None
    plastic: bool = False


#: Overlaps at which :meth:`ContactModel.check_finite` evaluates a contact's laws.
PROBES = 33


@attrs.frozen
class ContactModel:
    """One contact's physics (see the module notes); build it with :meth:`build`."""

    pair: Pair
    contact: ContactLaw
    cohesion: CohesionLaw | None
    rolling_law: RollingResistance | None
    normal: NormalSlot
    damped: bool
    tangential: Any  # MindlinSpring (or the contact law's tangential_slot) or None
    rolling: Any  # DirectRolling / ConstraintRolling / SpringRolling or None
    track_bond: bool
    rolling_force: str = "cap"
    reach: float = attrs.field(init=False, default=0.0, eq=False)
    _equilibrium: Any = attrs.field(init=False, default=None, eq=False, repr=False)
    _probed: float = attrs.field(init=False, default=-math.inf, eq=False, repr=False)

    def __attrs_post_init__(self) -> None:
        # least overlap (m) at which this contact can exert a force (broad phase)
        object.__setattr__(self, "reach", float(np.min(self.normal.break_overlap())))

    @classmethod
    def build(cls, pair: Pair, contact: ContactLaw, cohesion: CohesionLaw | None = None,
              rolling: RollingResistance | None = None, rolling_inertia=None,
              track_bond: bool = False, conventions=None) -> ContactModel:
        """The contact model of ``pair`` with these laws; zero terms are left out.

        ``conventions`` (:class:`granucoh.core.conventions.Conventions`, default the paper's)
        sets the rolling torque's normal force and the contact radius. Raises
        :class:`ContactBuildError` (a ``ValueError``) when the laws cannot be combined.
        """
        from ..core.conventions import PAPER

        conventions = conventions or PAPER
        _check_kinds(contact, cohesion, rolling)
        if cohesion is not None and cohesion.is_null():
            cohesion = None
        if rolling is not None and (rolling.is_null() or not _any_nonzero(pair.rolling_friction)):
            rolling = None
        _check_combination(contact, cohesion, rolling)
        slot_cls = contact.tangential_slot or MindlinSpring
        damped = bool(np.any(np.asarray(pair.restitution) < 1.0))
        tangential = (slot_cls(contact, pair, damped)
                      if _any_nonzero(pair.static_friction) else None)
        normal = NormalSlot(contact, cohesion, pair, conventions.contact_radius == "law")
        return cls(pair, contact, cohesion, rolling, normal, damped, tangential,
                   rolling_slot(rolling, pair, rolling_inertia),
                   track_bond or (cohesion is not None and cohesion.has_hysteresis),
                   conventions.rolling_force)

    # --- description ----------------------------------------------------------------
    @property
    def friction(self) -> bool:
        return self.tangential is not None

    def terms(self) -> list[str]:
        """The terms evaluated, in order: normal law, additive cohesion, damping, ..."""
        t = [self.normal.name if self.normal.replaced else "hertz"
             if self.contact.elastic_model == "hertz" else self.contact.name]
        if self.cohesion is not None and not self.normal.replaced:
            t.append(self.cohesion.name)
        if self.damped:
            t.append("damping")
        if self.tangential is not None:
            t.append("tangential")
        if self.rolling is not None:
            t.append(self.rolling_law.name)
        return t

    def history_fields(self) -> list[tuple[str, str]]:
        """(name, kind) of every history item; kind is flag, tangent or angular."""
        out = [("bonded", "flag")] if self.track_bond else []
        if self.tangential is not None:
            out.extend(self.tangential.history)
        if self.rolling is not None:
            out.extend(self.rolling.history)
        return out

    def initial_history(self, space, shape, bonded: bool = False) -> dict:
        """History at rest: relaxed springs, and the bond as given."""
        sizes = {"tangent": space.tdim, "angular": space.rdim}
        out = {}
        for name, kind in self.history_fields():
            if kind == "flag":
                out[name] = np.full(shape, bool(bonded))
            else:
                out[name] = tuple(np.zeros(shape) for _ in range(sizes[kind]))
        return out

    @property
    def constraint(self) -> bool:
        return isinstance(self.rolling, ConstraintRolling)

    # --- one fixed step ---------------------------------------------------------------
    def _normal(self, g: Geometry, bonded):
        """(contact radius, net conservative force, damping force, Coulomb-cap force,
        the contact law's elastic force) at this geometry."""
        own = self.normal.elastic_radius(g.overlap)
        radius = self.normal.contact_radius(g.overlap, bonded, own)
        net, elastic = self.normal.forces(g.overlap, own, bonded)
        damping = (self.contact.normal_damping_coefficient(g.overlap, self.pair,
                                                           self.pair.restitution, radius)
                   * g.rate if self.damped else 0.0)
        cap = self.contact.coulomb_normal_force(elastic, damping, net, self.normal.pull_off(),
                                                cohesive_normal=self.normal.bonded_contact)
        return radius, net, damping, cap, elastic

    def _rolling_normal(self, cap, elastic):
        """The normal force of the rolling torque: the cap's, or (LIGGGHTS) the elastic one."""
        return cap if self.rolling_force == "cap" else elastic

    def evaluate(self, space, g: Geometry, history: dict, dt: float) -> ContactForces:
        """Forces, torques and the new history after one fixed step of ``dt`` (0: none)."""
        bonded = history.get("bonded", True)
        radius, net, damping, cap, elastic = self._normal(g, bonded)
        active = self.normal.active(g.overlap, bonded)
        everyone = bool(active.all()) if isinstance(active, np.ndarray) else bool(active)
        out = ContactForces(net + damping, net, damping, cap, active, radius=radius, history={})
        if self.track_bond:
            out.history["bonded"] = self.normal.advance(g.overlap, bonded)
        if self.tangential is not None:
            parts = self.tangential.parts(g.overlap, radius, cap)
            ft, spring, _ = self.tangential.step(space, _plane(g), history["spring"],
                                                 g.sliding, dt, parts)
            if not everyone:
                ft, spring = space.where(active, ft), space.where(active, spring)
            out.ft, out.history["spring"] = ft, spring
        if self.rolling is not None:
            self._rolling_step(space, g, history, dt, out, everyone,
                               self._rolling_normal(cap, elastic))
        return out

    def _rolling_step(self, space, g, history, dt, out: ContactForces, everyone: bool, force):
        slot = self.rolling
        if isinstance(slot, ConstraintRolling):
            out.limit = slot.limit(force)
            if not everyone:
                out.limit = np.where(out.active, out.limit, 0.0)
            return
        if isinstance(slot, DirectRolling):
            torque = slot.torque(g.rolling, force)
        else:
            out.normal_stiffness = self.contact.normal_stiffness(g.overlap, self.pair, out.radius)
            parts = slot.parts(out.normal_stiffness, force)
            torque, spring = slot.step(space, _plane(g), history["rolling_spring"],
                                       g.rolling, dt, parts)
            out.history["rolling_spring"] = spring if everyone else space.where(out.active,
                                                                                spring)
        out.torque = torque if everyone else space.where(out.active, torque)

    # --- continuous form, one mode --------------------------------------------------------
    def _limit_rate(self, g: Geometry, bonded, kind: str):
        """d/dt of a limit (``"coulomb"``: the spring length mu_s |F_cap| / S_t the sliding
        spring rides on; ``"mobilisation"``: a rolling spring's M_m) along the motion, by a
        central difference in overlap (the damping part of the cap taken at the current
        overlap rate)."""
        d = g.overlap
        if d <= 0.0:
            return 0.0 * d
        h = 1e-6 * d
        up = self._limit_value(kind, Geometry(d + h, rate=g.rate), bonded)
        down = self._limit_value(kind, Geometry(d - h, rate=g.rate), bonded)
        return (up - down) / (2.0 * h) * g.rate

    def _limit_value(self, kind: str, g: Geometry, bonded):
        radius, _, _, cap, elastic = self._normal(g, bonded)
        if kind == "coulomb":
            return self.pair.static_friction * cap / self.contact.tangential_stiffness(
                g.overlap, self.pair, radius)
        return self.rolling.law.mobilisation_limit(self._rolling_normal(cap, elastic), self.pair,
                                                   self.pair.rolling_friction)

    def rates(self, space, g: Geometry, history: dict, mode: ContactMode) -> ContactForces:
        """Forces in ``mode``, the history's time derivatives and the switch values (every
        switch of the contact's slots, NaN where the mode does not watch it)."""
        radius, net, damping, cap, elastic = self._normal(g, mode.bonded)
        out = ContactForces(net + damping, net, damping, cap, mode.active, radius=radius,
                            rate={}, switches={})
        out.roll_force = self._rolling_normal(cap, elastic)
        for name in self.switch_directions():
            out.switches[name] = math.nan
        zero_t = tuple(0.0 * g.overlap for _ in range(space.tdim))
        if self.tangential is not None:
            out.ft, out.rate["spring"] = zero_t, zero_t
            if mode.active:
                self._tangential_rate(space, g, history, mode, out)
        if self.rolling is not None:
            self._rolling_rate(space, g, history, mode, out)
        return out

    def _tangential_rate(self, space, g, history, mode, out):
        slot = self.tangential
        parts = slot.parts(g.overlap, out.radius, out.cap)
        spring = history["spring"]
        limit_rate = 0.0 * g.overlap
        if mode.slipping:
            limit_rate = self._limit_rate(g, mode.bonded, "coulomb")
            out.switches["slip_end"] = slot.slip_rate(space, spring, g.sliding, limit_rate)
        else:
            out.switches["slip_start"] = slot.stick_margin(space, spring, parts)
        out.ft, out.rate["spring"] = slot.rate(space, g.normal, g.normal_rate, spring, g.sliding,
                                               parts, mode.slipping, limit_rate)

    def _rolling_rate(self, space, g, history, mode, out):
        slot = self.rolling
        zero_r = tuple(0.0 * g.overlap for _ in range(space.rdim))
        out.torque = zero_r
        if isinstance(slot, SpringRolling):
            out.rate["rolling_spring"] = zero_r
        if isinstance(slot, ConstraintRolling):
            out.limit = 0.0 * g.overlap
        if not mode.active:
            return
        force = out.roll_force
        if isinstance(slot, DirectRolling):
            out.torque = slot.torque(g.rolling, force)
        elif isinstance(slot, ConstraintRolling):
            out.limit = slot.limit(force)
            out.locked = mode.locked  # locked: the coupled solve gives its torque
            out.torque = self._rolling_limit(space, g, mode, out)
        else:
            self._spring_rolling_rate(space, g, history, mode, out)

    @staticmethod
    def _rolling_limit(space, g, mode, out):
        """A rolling constraint contact, while it rolls: the limit against the rotation.
        Switches: ``lock`` (omega_rel . d, d the rolling direction when the segment began)
        and, in 3-D, ``turn`` (omega_rel . d - |omega_rel| / 2: the rotation has turned
        60 deg from d, and the segment restarts with a new d); NaN while locked. Until the
        rotation is clearly along d (at the start of rolling from rest) the torque acts
        against d."""
        unit, size = space.unit(g.rolling)
        along = space.dot(g.rolling, mode.direction)
        out.switches["lock"] = math.nan if mode.locked else along
        if space.rdim > 1:
            out.switches["turn"] = math.nan if mode.locked else along - 0.5 * size
        direction = unit if along > 0.5 * size > 0 else mode.direction
        return space.scale(-out.limit, direction)

    def _spring_rolling_rate(self, space, g, history, mode, out):
        slot = self.rolling
        k_n = self.contact.normal_stiffness(g.overlap, self.pair, out.radius)
        parts = slot.parts(k_n, out.roll_force)
        spring = history["rolling_spring"]
        limit_rate = 0.0 * g.overlap
        if mode.plastic:
            limit_rate = self._limit_rate(g, mode.bonded, "mobilisation")
            out.switches["unyield"] = slot.plastic_rate(space, spring, g.rolling, parts,
                                                        limit_rate)
        else:
            out.switches["yield"] = slot.yield_margin(space, spring, parts)
        out.torque, out.rate["rolling_spring"] = slot.rate(space, g.normal, g.normal_rate, spring,
                                                           g.rolling, parts, mode.plastic,
                                                           limit_rate)

    # --- mode switches (the event-driven integrator's events) ------------------------------
    def switch_directions(self) -> dict:
        """name -> the way each of this contact's switch values crosses zero."""
        out = {}
        for slot in (self.tangential, self.rolling):
            out.update(getattr(slot, "switches", {}))
        return out

    def switch_scale(self, name, f: ContactForces, scales) -> float:
        """The size a switch value is measured against (for the offset of a switch that
        starts on zero); ``scales`` the scene's (speed, spin, torque, period)."""
        return {"slip_start": float(np.max(np.abs(self.pair.static_friction * f.cap))) or 1.0,
                "slip_end": scales.speed, "lock": scales.spin, "turn": scales.spin,
                "unlock": scales.torque, "yield": scales.torque,
                "unyield": scales.torque / scales.period}[name]

    def switch(self, space, name, g: Geometry, f: ContactForces, history, mode) -> dict:
        """Apply switch ``name`` at this state: the mode changes in place; returns the history
        items that change. Rolling-constraint switches are :meth:`settle_rolling`'s."""
        if name in ("slip_start", "slip_end"):
            parts = self.tangential.parts(g.overlap, f.radius, f.cap)
            return {"spring": self.tangential.switch(name, space, history["spring"], parts, mode)}
        if name in ("yield", "unyield"):
            k_n = self.contact.normal_stiffness(g.overlap, self.pair, f.radius)
            parts = self.rolling.parts(k_n, f.roll_force)
            return {"rolling_spring": self.rolling.switch(name, space, history["rolling_spring"],
                                                          parts, mode)}
        raise ValueError(f"contact has no switch {name!r}")

    def start(self, space, g: Geometry, mode, spin_scale, relax: bool = True) -> tuple:
        """The surfaces begin to touch: sticking, elastic, with relaxed springs (``relax``;
        not at t = 0, where the scene's history stands). Returns (history updates, whether
        the rolling mode needs the holding torque: see :meth:`settle_rolling`)."""
        mode.active, mode.slipping, mode.plastic, mode.locked = True, False, False, False
        updates = self._relaxed(space, g) if relax else {}
        return updates, self.settle_rolling(space, g, mode, spin_scale)

    def end(self, space, g: Geometry, mode) -> dict:
        """The surfaces part: no friction or rolling, springs relaxed."""
        mode.active = mode.slipping = mode.locked = mode.plastic = False
        return self._relaxed(space, g)

    def _relaxed(self, space, g) -> dict:
        sizes = {"tangent": space.tdim, "angular": space.rdim}
        zero = 0.0 * np.asarray(g.overlap, dtype=float)
        return {name: tuple(zero for _ in range(sizes[kind]))
                for name, kind in self.history_fields() if kind != "flag"}

    def settle_rolling(self, space, g: Geometry, mode, spin_scale) -> bool:
        """A constraint rolling contact: rolling along omega_rel if it turns, else locked.
        Returns True when locked, so that the caller re-evaluates and calls
        :meth:`release` with the holding torque."""
        if not self.constraint or not mode.active:
            return False
        unit, size = space.unit(tuple(float(x) for x in g.rolling))
        if float(size) > 1e-9 * spin_scale:
            mode.locked, mode.direction = False, unit
            return False
        mode.locked = True
        return True

    def release(self, space, f: ContactForces, mode, at_limit: bool = False) -> None:
        """A locked contact whose holding torque exceeds the limit (or, ``at_limit``, has
        reached it: the unlock event) rolls, driven the other way."""
        if mode.locked and (at_limit or f.switches.get("unlock", -1.0) > 0):
            mode.locked, mode.direction = False, space.unit(space.scale(-1.0, f.torque))[0]

    # --- energy and stiffness --------------------------------------------------------------
    def potential(self, g: Geometry, history: dict, bonded=None):
        """(elastic, cohesive) potential energy (J) at this geometry."""
        if bonded is None:
            bonded = history.get("bonded", True)
        return self.normal.potential(g.overlap, self.normal.elastic_radius(g.overlap), bonded)

    def stiffness(self, overlap) -> tuple:
        """(normal, tangential or None) stiffness (N/m) at ``overlap``, for the stability limit."""
        radius = self.normal.contact_radius(overlap)
        s_n = self.normal.stiffness(overlap)
        s_t = (self.contact.tangential_stiffness(overlap, self.pair, radius)
               if self.tangential is not None else None)
        return s_n, s_t

    def rolling_stiffness(self, overlap):
        """k_r (N m/rad) of a spring-type rolling law at ``overlap``, else None."""
        if not isinstance(self.rolling, SpringRolling):
            return None
        s_n = self.normal.stiffness(overlap)
        return self.rolling.law.rolling_stiffness(s_n, self.pair, self.pair.rolling_friction)

    def laws_text(self) -> str:
        """The contact's normal-force laws by kind and name, for messages."""
        return ", ".join(f"{kind} {law.name!r}" for kind, law in (
            ("contact", self.contact), ("cohesion", self.cohesion)) if law is not None)

    def check_finite(self, label: str, upto) -> None:
        """Refuse laws that give a non-finite break point, pull-off force, force,
        potential or stiffness at an overlap from the break point (or 0) up to ``upto``
        (m, the largest the scene expects), naming the contact, its laws and the overlap:
        a NaN must stop a run, not pass for a broken bond. Probed once per contact model
        for each larger ``upto`` (a search's later speeds ask again for free)."""
        top = float(np.max(upto))
        if not top > self._probed:
            return
        object.__setattr__(self, "_probed", top)
        laws = self.laws_text()
        for what, value in (("break point", self.normal.break_overlap()),
                            ("pull-off force", self.normal.pull_off())):
            if not np.all(np.isfinite(value)):
                raise NumericalError(f"the {label} contact's {what} is not finite (laws: "
                                     f"{laws})")
        lo = np.minimum(self.normal.break_overlap(), 0.0)
        ndim = max(np.ndim(lo), np.ndim(upto))
        u = np.linspace(0.0, 1.0, PROBES).reshape((PROBES,) + (1,) * ndim)
        d = lo + (np.maximum(np.asarray(upto, dtype=float), 0.0) - lo) * u
        with np.errstate(all="ignore"):
            radius = self.normal.elastic_radius(d)
            values = (("force", self.normal.forces(d, radius, True)[0]),
                      ("force (unbonded)", self.normal.forces(d, radius, False)[0]),
                      ("potential", sum(self.normal.potential(d, radius, True))),
                      ("stiffness", self.normal.stiffness(d)))
        for what, value in values:
            bad = ~np.isfinite(np.broadcast_to(value, np.broadcast_shapes(np.shape(value),
                                                                          d.shape)))
            if np.any(bad):
                at = float(np.broadcast_to(d, bad.shape)[bad][0])
                raise NumericalError(f"the {label} contact's {what} is not finite at overlap "
                                     f"{at:.6g} m (laws: {laws})")

    def net_normal_force(self, overlap, bonded=True):
        """Conservative normal force (N) at rest (no damping)."""
        return self.normal.forces(overlap, self.normal.elastic_radius(overlap), bonded)[0]

    def equilibrium_overlap(self):
        """Where the conservative normal force vanishes (m).

        The cohesion law's closed form where it holds for this contact's
        elastic law (the Hertz law the closed forms assume); otherwise the
        root of the assembled force, found by brentq around it.
        """
        if self._equilibrium is None:  # once: a scene at other speeds asks again
            object.__setattr__(self, "_equilibrium", self._equilibrium_overlap())
        return self._equilibrium

    def _equilibrium_overlap(self):
        coh = self.cohesion
        if coh is None:
            return 0.0 * self.pair.effective_radius
        guess = coh.equilibrium_overlap(self.pair)
        scale = np.abs(coh.reference_force(self.pair))
        if np.all(np.abs(self.net_normal_force(guess)) <= 1e-9 * scale):
            return guess
        return _solve_equilibrium(self, guess)


def _solve_equilibrium(model: ContactModel, guess):
    """Root of the assembled normal force, by bisection over the whole batch at once.

    Attraction wins at small overlap and repulsion at large; the bracket starts
    at the closed-form guess and is widened until it holds for every member.
    """
    hi = np.array(guess, dtype=float) * 2.0
    lo = np.zeros_like(hi)
    if np.any(model.net_normal_force(1e-6 * hi) >= 0):  # no attraction to hold a bond
        raise ContactBuildError(
            f"contact law {model.contact.name!r} with cohesion law {model.cohesion.name!r} "
            "has no bonded equilibrium: the net normal force is repulsive from zero overlap "
            "on (the contact law is stiffer at small overlap than the attraction), so a bond "
            "of these laws cannot rest; choose a cohesion law whose attraction wins at small "
            "overlap for this contact law (e.g. vdw), or a softer contact law")
    for _ in range(200):
        short = model.net_normal_force(hi) < 0
        if not short.any():
            break
        hi = np.where(short, 2.0 * hi, hi)
    else:
        raise ContactBuildError(f"no equilibrium overlap for contact law {model.contact.name!r} "
                                f"with cohesion law {model.cohesion.name!r}: the attraction "
                                "wins at every overlap")
    for _ in range(200):  # to the last bit
        mid = 0.5 * (lo + hi)
        if np.all((mid == lo) | (mid == hi)):
            break
        below = model.net_normal_force(mid) < 0
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return hi if hi.ndim else float(hi)


def _check_kinds(contact, cohesion, rolling) -> None:
    from ..laws.base import shadowed_method

    for law in (contact, cohesion, rolling):
        clash = shadowed_method(type(law)) if law is not None else None
        if clash:
            raise ContactBuildError(clash)
    if not isinstance(contact, ContactLaw):
        raise ContactBuildError(f"contact must be a ContactLaw, got {contact!r}")
    if cohesion is not None and not isinstance(cohesion, CohesionLaw):
        raise ContactBuildError(f"cohesion must be a CohesionLaw or None, got {cohesion!r}")
    if rolling is not None and not isinstance(rolling, RollingResistance):
        raise ContactBuildError(f"rolling must be a RollingResistance or None, got {rolling!r}")


def _check_combination(contact, cohesion, rolling) -> None:
    """Refuse law combinations that cannot work, naming both laws."""
    if cohesion is not None and cohesion.replaces_elastic and (
            cohesion.elastic_model != contact.elastic_model):
        raise ContactBuildError(
            f"cannot use cohesion law {cohesion.name!r} with contact law {contact.name!r}: "
            f"{cohesion.name!r} takes the normal slot with its own {cohesion.elastic_model} "
            f"elastic force, but {contact.name!r}'s damping and tangential stiffness belong to "
            f"a {contact.elastic_model!r} elastic law; choose a {cohesion.elastic_model} "
            "contact law or an additive cohesion law")
    if cohesion is not None and cohesion.has_hysteresis and not cohesion.replaces_elastic:
        raise ContactBuildError(
            f"cohesion law {cohesion.name!r} declares hysteresis but adds its force to the "
            f"contact law's (replaces_elastic False): an additive law's cohesive_force takes "
            "no bonded state, so it would attract before the bond forms; write it as a law "
            "that replaces the elastic part (replaces_elastic = True, normal_force(overlap, "
            "pair, bonded)), as JKR does")
    style = getattr(rolling, "style", "direct") if rolling is not None else None
    if style is not None and style not in ("direct", "constraint", "spring"):
        raise ContactBuildError(f"rolling law {rolling.name!r} has style {style!r}, which no "
                                f"slot takes (with contact law {contact.name!r}); expected "
                                "'direct', 'constraint' or 'spring'")


def _plane(g: Geometry):
    """The normal a slot's spring is transported to, or None where the tangent plane never
    turns (a wall: the spring already lies in it, and transporting it changes nothing)."""
    return None if g.fixed else g.normal
