"""Scenes: the carrier–API–wall set-ups of the paper, and the model each one needs.

Geometry (planar, x horizontal, z the wall normal pointing away from the wall,
rotations about y). theta is the API's angular position on the carrier:
theta = 0 the equator, theta = pi/2 the south pole (towards the wall). The
API centre sits at ``carrier + (R_C + R_API - delta_E) (cos theta, -sin theta)``,
at the cohesion law's equilibrium overlap.

``wall``
    Carrier and API move together at v0 towards a flat wall at z = 0; the
    carrier touches the wall at t = 0 (Fig. 1, Table 3).
``impulsive``
    The carrier is held fixed; the API at theta is given v0 towards where the
    wall would be, -z (Figs. 6 and 8).
``slide``
    Appendix A: one sphere (the ``api`` particle) resting on the wall under
    gravity, at its Hertz equilibrium overlap, launched sliding along +x at
    v0 with no spin. Needs ``gravity=True``; the cohesion law is not used
    unless ``wall_cohesion=True``.

Which laws act where:

================  ================================  =====================================
contact           laws                              coefficients
================  ================================  =====================================
API–carrier       contact + cohesion + rolling      the API–carrier pair's e, mu_s, mu_r
carrier–wall      contact + rolling                 the carrier–wall pair's e, mu_s, mu_r
API–wall          contact + rolling                 the API–wall pair's e, mu_s, mu_r
================  ================================  =====================================

Cohesion acts API–carrier only: the Bond number is defined on the API's
weight and the paper models the API–carrier bond. ``wall_cohesion=True``
adds the same cohesion law to the two wall contacts.

**Model no more than the scene needs.** A normal impact with one API is
planar (x, z and one rotation per free body); a fixed body (the carrier of
the impulsive scene, the wall) is not integrated; a term whose coefficient is
zero (damping at e = 1, friction at mu_s = 0, rolling resistance at mu_r = 0 or
law ``none``, a null cohesion law, gravity when off) is not evaluated.
:meth:`Model.describe` lists the state size and the evaluated terms.

Any field may be an array: a scene with ``v0`` of shape (B,) is a batch of B
independent scenes run together (likewise theta, law coefficients or
material coefficients; all broadcast to one batch shape).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import attrs
import numpy as np

from . import _validate as v
from .laws.base import CohesionLaw, ContactLaw, RollingResistance
from .laws.hertz_mindlin import HertzMindlin
from .laws.rolling import ConstantDirectionalTorque
from .materials import STANDARD_GRAVITY, Material, Pair, Particle, Wall

__all__ = ["Scene", "Model", "ContactSpec", "SCENES", "WALL", "FIXED_CARRIER"]

SCENES = ("wall", "impulsive", "slide")
WALL = -1  # index of the wall as the second body of a contact
FIXED_CARRIER = -2  # index of a fixed carrier as the second body of a contact


def _angle(instance, attribute, value):
    t = np.asarray(value)
    v.check_value(attribute.name, value,
                  bool(np.all(np.isfinite(t)) and np.all((t >= 0) & (t <= math.pi / 2))),
                  "in [0, pi/2] rad (0 = equator, pi/2 = south pole)")


@attrs.frozen
class Scene:
    """A carrier with one adhered API particle, impacting (or not) a wall.

    Parameters
    ----------
    kind : {"wall", "impulsive"}
    cohesion : CohesionLaw
        API–carrier cohesion law (any registered law, plugins included).
    v0 : float or array
        Impact speed (m/s), > 0: the carrier's (wall) or the API's (impulsive).
    theta : float or array
        API angle (rad), 0 = equator ... pi/2 = south pole.
    api, carrier : Particle
        Defaults: the paper's Table 1 particles.
    wall : Wall
    contact : ContactLaw
        Default Hertz–Mindlin with the paper's Coulomb-cap force.
    rolling : RollingResistance
        Default CDT (Eq. 6).
    restitution, static_friction, rolling_friction : float or array, optional
        Override the coefficients of every contact (the paper changes all PP
        and PW values together, Sec. 3.3); default: from the materials.
    gravity : bool
        Gravity -g along z on the free bodies (off, as in the paper).
    wall_cohesion : bool
        Apply the cohesion law to the wall contacts too (off).
    watch : float, optional
        Stop rule, in units of the scene's characteristic time tau: a run stops
        at detachment or ``watch * tau`` after the carrier leaves the wall
        (wall scene; tau = Hertz duration of the carrier–wall impact) or after
        the start (impulsive: tau = period of the API's normal oscillation at
        the equilibrium overlap; slide: tau = t_PR = 2 v0 / (7 mu_s g), Eq. A7,
        the time to pure rolling). Defaults: 1.0 (wall), 3.0 (impulsive),
        2.0 (slide).
    planar : bool
        True (default): the reduced planar model (x, z, one rotation per body).
        False: full 3-D (three positions, velocities and angular velocities per
        body, vector springs); fixed-step integrator only. The same scene gives
        the same answer either way; the 3-D model is there to measure what the
        reduction saves and for scenes that leave the plane.
    """

    kind: str = attrs.field(validator=v.one_of(*SCENES))
    cohesion: CohesionLaw = attrs.field(validator=attrs.validators.instance_of(CohesionLaw))
    v0: float = attrs.field(converter=v.as_float, validator=v.positive)
    theta: float = attrs.field(default=0.0, converter=v.as_float, validator=_angle)
    api: Particle = attrs.field(factory=Particle.api,
                                validator=attrs.validators.instance_of(Particle))
    carrier: Particle = attrs.field(factory=Particle.carrier,
                                    validator=attrs.validators.instance_of(Particle))
    wall: Wall = attrs.field(factory=Wall, validator=attrs.validators.instance_of(Wall))
    contact: ContactLaw = attrs.field(factory=HertzMindlin,
                                      validator=attrs.validators.instance_of(ContactLaw))
    rolling: RollingResistance = attrs.field(
        factory=ConstantDirectionalTorque,
        validator=attrs.validators.instance_of(RollingResistance))
    restitution: Any = attrs.field(default=None)
    static_friction: Any = attrs.field(default=None)
    rolling_friction: Any = attrs.field(default=None)
    gravity: bool = attrs.field(default=False, validator=attrs.validators.instance_of(bool))
    wall_cohesion: bool = attrs.field(default=False,
                                      validator=attrs.validators.instance_of(bool))
    watch: float | None = attrs.field(default=None)
    planar: bool = attrs.field(default=True, validator=attrs.validators.instance_of(bool),
                               kw_only=True)

    def __attrs_post_init__(self) -> None:
        if self.watch is not None:
            object.__setattr__(self, "watch", v.require_positive("watch", self.watch))
        # Validate coefficient overrides through Material's validators.
        overrides = {k: getattr(self, k) for k in
                     ("restitution", "static_friction", "rolling_friction")
                     if getattr(self, k) is not None}
        attrs.evolve(Material(), **overrides)
        if self.kind == "wall":
            self._check_api_clears_wall()
        if self.kind == "slide":
            if not self.gravity:
                raise ValueError("gravity must be True in the slide scene (Appendix A: the "
                                 "sphere is pressed on the wall by its weight), got False")
            mu = self.api_wall_pair().static_friction
            v.check_value("static_friction", mu, bool(np.all(np.asarray(mu) > 0)),
                          "> 0 in the slide scene (friction turns sliding into rolling)")

    def _check_api_clears_wall(self) -> None:
        """At t = 0 only the carrier may touch the wall."""
        pair = self.api_carrier_pair()
        d_e = self.cohesion.equilibrium_overlap(pair)
        rc, ra = self.carrier.radius, self.api.radius
        lowest = rc - (rc + ra - d_e) * np.sin(self.theta) - ra
        if np.any(lowest < 0):
            limit = math.degrees(math.asin(min(1.0, float(np.min((rc - ra) / (rc + ra - d_e))))))
            raise ValueError(
                f"theta must be <= {limit:.2f} deg in the wall scene for these radii (the API "
                f"would start inside the wall), got {np.degrees(np.max(self.theta)):.2f} deg"
            )

    # --- pairs --------------------------------------------------------------
    def _pair(self, first, second) -> Pair:
        return Pair(first, second, restitution=self.restitution,
                    static_friction=self.static_friction, rolling_friction=self.rolling_friction)

    def api_carrier_pair(self) -> Pair:
        return self._pair(self.api, self.carrier)

    def carrier_wall_pair(self) -> Pair:
        return self._pair(self.carrier, self.wall)

    def api_wall_pair(self) -> Pair:
        return self._pair(self.api, self.wall)

    @classmethod
    def paper(cls, kind: str = "wall", law: str = "sjkr", bond=500.0, v0=1.0, theta=0.0,
              rolling: str = "cdt", **kwargs: Any) -> Scene:
        """The paper's set-up (Table 1) with a registered law built from a Bond number."""
        from .plugins import get_law

        api, carrier = kwargs.pop("api", Particle.api()), kwargs.pop("carrier", Particle.carrier())
        law_options = kwargs.pop("law_options", {})
        pair = Pair(api, carrier, restitution=kwargs.get("restitution"),
                    static_friction=kwargs.get("static_friction"),
                    rolling_friction=kwargs.get("rolling_friction"))
        cohesion = get_law("cohesion", law).from_bond(bond, pair, **law_options)
        return cls(kind, cohesion, v0, theta, api=api, carrier=carrier,
                   rolling=get_law("rolling", rolling)(), **kwargs)

    def model(self) -> Model:
        return Model.from_scene(self)

    def element(self, index: tuple) -> Scene:
        """The single scene at ``index`` of this batch (every array field indexed)."""
        shape = self.batch_shape()

        def pick(x):
            if x is None or np.ndim(x) == 0:
                return x
            return float(np.broadcast_to(x, shape)[index])

        def pick_particle(p: Particle) -> Particle:
            m = p.material
            mat = attrs.evolve(m, **{f.name: pick(getattr(m, f.name)) for f in attrs.fields(Material)})
            return Particle(pick(p.radius), mat)

        law = attrs.evolve(self.cohesion, **{k: pick(val) for k, val in
                                             self.cohesion.parameter_values().items()})
        return attrs.evolve(
            self, cohesion=law, v0=pick(self.v0), theta=pick(self.theta),
            api=pick_particle(self.api), carrier=pick_particle(self.carrier),
            restitution=pick(self.restitution), static_friction=pick(self.static_friction),
            rolling_friction=pick(self.rolling_friction))

    def batch_shape(self) -> tuple[int, ...]:
        """Broadcast shape of every array-valued field."""
        pair = self.api_carrier_pair()
        shapes = [np.shape(self.v0), np.shape(self.theta),
                  *(np.shape(x) for x in self.cohesion.parameter_values().values()),
                  np.shape(pair.restitution), np.shape(pair.static_friction),
                  np.shape(pair.rolling_friction), np.shape(self.api.radius),
                  np.shape(self.carrier.radius)]
        try:
            return np.broadcast_shapes(*shapes)
        except ValueError:
            raise ValueError(f"scene fields do not broadcast to one batch shape: {shapes}") from None


@attrs.frozen
class ContactSpec:
    """One potential contact of a model: which bodies, which laws, which terms."""

    label: str
    first: int  # free-body index
    second: int  # free-body index, WALL or FIXED_CARRIER
    pair: Pair
    contact: ContactLaw
    cohesion: CohesionLaw | None
    rolling: RollingResistance | None
    damping: bool
    friction: bool
    detachment: bool  # True for the API–carrier contact whose break is "detachment"

    @property
    def hysteresis(self) -> bool:
        return self.cohesion is not None and self.cohesion.has_hysteresis

    def terms(self) -> list[str]:
        t = [self.cohesion.name if self.cohesion is not None and self.cohesion.replaces_elastic
             else "hertz"]
        if self.cohesion is not None and not self.cohesion.replaces_elastic:
            t.append(self.cohesion.name)
        if self.damping:
            t.append("damping")
        if self.friction:
            t.append("tangential")
        if self.rolling is not None:
            t.append(self.rolling.name)
        return t

    def break_overlap(self):
        return self.cohesion.break_overlap(self.pair) if self.cohesion is not None else 0.0

    @property
    def rolling_history(self) -> bool:
        """True if the rolling law is spring-type: one spring torque per contact in the state."""
        return self.rolling is not None and self.rolling.has_history

    @functools.cached_property
    def reach(self) -> float:
        """Least overlap (m) at which this contact can exert a force (broad phase)."""
        return float(np.min(self.break_overlap()))


def _any_nonzero(x) -> bool:
    return bool(np.any(np.asarray(x) != 0))


@attrs.frozen
class Model:
    """What a scene integrates: free bodies, fixed bodies, contacts and initial state."""

    scene: Scene
    body_names: tuple[str, ...]
    mass: tuple
    inertia: tuple
    radius: tuple
    contacts: tuple[ContactSpec, ...]
    batch_shape: tuple[int, ...]
    gravity: float

    @classmethod
    def from_scene(cls, scene: Scene) -> Model:
        cohesion = None if scene.cohesion.is_null() else scene.cohesion
        bodies: list[Particle] = [scene.api]
        names = ["api"]
        if scene.kind == "wall":
            bodies.append(scene.carrier)
            names.append("carrier")

        def spec(label, i, j, pair, coh, detachment):
            rolling = None
            if not scene.rolling.is_null() and _any_nonzero(pair.rolling_friction):
                rolling = scene.rolling
            return ContactSpec(label, i, j, pair, scene.contact, coh, rolling,
                               damping=bool(np.any(np.asarray(pair.restitution) < 1.0)),
                               friction=_any_nonzero(pair.static_friction),
                               detachment=detachment)

        contacts = []
        if scene.kind == "wall":
            wall_coh = cohesion if scene.wall_cohesion else None
            contacts.append(spec("api-carrier", 0, 1, scene.api_carrier_pair(), cohesion, True))
            contacts.append(spec("carrier-wall", 1, WALL, scene.carrier_wall_pair(), wall_coh,
                                 False))
            contacts.append(spec("api-wall", 0, WALL, scene.api_wall_pair(), wall_coh, False))
        elif scene.kind == "impulsive":
            contacts.append(spec("api-carrier", 0, FIXED_CARRIER, scene.api_carrier_pair(),
                                 cohesion, True))
        else:
            wall_coh = cohesion if scene.wall_cohesion else None
            contacts.append(spec("api-wall", 0, WALL, scene.api_wall_pair(), wall_coh, False))
        return cls(scene, tuple(names), tuple(b.mass for b in bodies),
                   tuple(b.moment_of_inertia for b in bodies), tuple(b.radius for b in bodies),
                   tuple(contacts), scene.batch_shape(),
                   STANDARD_GRAVITY if scene.gravity else 0.0)

    def _per_body(self, values) -> np.ndarray:
        a = np.stack(np.broadcast_arrays(*values))
        return a.reshape(a.shape + (1,) * (1 + len(self.batch_shape) - a.ndim))

    @functools.cached_property
    def mass_array(self) -> np.ndarray:
        """Masses, shape (n_bodies, *batch) or broadcastable to it (kg)."""
        return self._per_body(self.mass)

    @functools.cached_property
    def inertia_array(self) -> np.ndarray:
        """Moments of inertia, shape (n_bodies, *batch) or broadcastable to it (kg m^2)."""
        return self._per_body(self.inertia)

    @property
    def n_bodies(self) -> int:
        return len(self.body_names)

    @property
    def planar(self) -> bool:
        return self.scene.planar

    @functools.cached_property
    def kicks(self) -> tuple[tuple[str, str], ...]:
        """(velocity key, acceleration key) pairs of the state."""
        if self.planar:
            return (("vx", "ax"), ("vz", "az"), ("omega", "alpha"))
        return (("vx", "ax"), ("vy", "ay"), ("vz", "az"),
                ("wx", "alpha_x"), ("wy", "alpha_y"), ("wz", "alpha_z"))

    @functools.cached_property
    def drifts(self) -> tuple[tuple[str, str], ...]:
        """(position key, velocity key) pairs of the state."""
        axes = "xz" if self.planar else "xyz"
        return tuple((a, "v" + a) for a in axes)

    @property
    def state_size(self) -> int:
        """Numbers integrated per scene: positions, velocities and angular velocities of the
        free bodies, plus the tangential spring of each contact with friction."""
        per_body, per_spring = (5, 1) if self.planar else (9, 3)
        return (per_body * self.n_bodies
                + per_spring * sum(1 for c in self.contacts if c.friction)
                + per_spring * sum(1 for c in self.contacts if c.rolling_history))

    def rolling_inertia(self, c: ContactSpec):
        """I_r = [sum over the free bodies of 1/(I + m r^2)]^-1 (kg m^2), rotation about the
        contact point (Ai et al. 2011)."""
        inv = sum(1.0 / (np.asarray(self.inertia[b]) + np.asarray(self.mass[b]) * self.radius[b] ** 2)
                  for b in (c.first, c.second) if b >= 0)
        return 1.0 / inv

    def describe(self) -> dict[str, Any]:
        return {
            "scene": self.scene.kind,
            "planar": self.planar,
            "free_bodies": list(self.body_names),
            "fixed_bodies": ["carrier"] if self.scene.kind == "impulsive" else ["wall"],
            "detachment_contact": (self.contacts[self.detachment_index].label
                                   if self.detachment_index is not None else None),
            "state_size": self.state_size,
            "contacts": {c.label: c.terms() for c in self.contacts},
            "gravity": self.gravity != 0.0,
            "batch_shape": list(self.batch_shape),
        }

    @property
    def detachment_index(self) -> int | None:
        """Index of the contact whose break is the API's detachment (None: slide scene)."""
        return next((n for n, c in enumerate(self.contacts) if c.detachment), None)

    def gravity_overlap(self):
        """Hertz overlap of the sphere resting on the wall under its weight (m)."""
        pair = self.scene.api_wall_pair()
        force = self.scene.api.mass * STANDARD_GRAVITY
        return (3.0 * force / (4.0 * pair.effective_modulus * np.sqrt(pair.effective_radius))
                ) ** (2.0 / 3.0)

    # --- initial state ----------------------------------------------------------
    def initial_state(self) -> dict[str, np.ndarray]:
        """Arrays of shape (n_bodies, *batch) for x, z, vx, vz, omega.

        Bodies first, so that each body's batch is contiguous in memory.
        """
        s = self.scene
        shape = (self.n_bodies,) + self.batch_shape
        x, z = np.zeros(shape), np.zeros(shape)
        vx, vz, w = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        if s.kind == "slide":
            z[0] = s.api.radius - self.gravity_overlap()
            vx[0] = np.broadcast_to(s.v0, self.batch_shape)
            return self._state(x, z, vx, vz, w)
        pair = s.api_carrier_pair()
        dist = s.carrier.radius + s.api.radius - s.cohesion.equilibrium_overlap(pair)
        theta = np.broadcast_to(s.theta, self.batch_shape)
        carrier_z = s.carrier.radius if s.kind == "wall" else 0.0
        x[0] = dist * np.cos(theta)
        z[0] = carrier_z - dist * np.sin(theta)
        vz[0] = -np.broadcast_to(s.v0, self.batch_shape)
        if s.kind == "wall":
            z[1] = s.carrier.radius
            vz[1] = vz[0]
        return self._state(x, z, vx, vz, w)

    def _state(self, x, z, vx, vz, w) -> dict[str, np.ndarray]:
        if self.planar:
            return {"x": x, "z": z, "vx": vx, "vz": vz, "omega": w}
        zero = np.zeros_like(x)
        return {"x": x, "y": zero.copy(), "z": z, "vx": vx, "vy": zero.copy(), "vz": vz,
                "wx": zero.copy(), "wy": w, "wz": zero.copy()}

    def characteristic_time(self):
        """tau of the stop rule (s): see :class:`Scene` ``watch``."""
        s = self.scene
        if s.kind == "wall":
            pair = s.carrier_wall_pair()
            # Hertz impact duration, 2.868 (m*^2 / (R* E*^2 v0))^(1/5) (Johnson 1985, Sec. 11.4)
            return 2.868 * (pair.effective_mass**2 / (pair.effective_radius
                                                       * pair.effective_modulus**2 * s.v0)) ** 0.2
        if s.kind == "slide":
            # Eq. A7: t_PR = 2 v0 / (7 mu_s g)
            return 2.0 * s.v0 / (7.0 * self.contacts[0].pair.static_friction * STANDARD_GRAVITY)
        return self.api_normal_period()

    def equilibrium_overlap(self):
        """The API's resting overlap (m): cohesive equilibrium, or gravity (slide)."""
        if self.scene.kind == "slide":
            return self.gravity_overlap()
        return self.scene.cohesion.equilibrium_overlap(self.scene.api_carrier_pair())

    def api_normal_period(self):
        """Period 2 pi sqrt(m* / k) of the API's normal oscillation at rest (s)."""
        c = self.contacts[0]
        d_e = self.equilibrium_overlap()
        if self.scene.kind == "slide":
            k = c.contact.normal_stiffness(d_e, c.pair)
        else:
            law = self.scene.cohesion
            h = 1e-6 * d_e
            k = (law.normal_force(d_e + h, c.pair) - law.normal_force(d_e - h, c.pair)) / (2 * h)
        m = c.pair.effective_mass if c.second >= 0 else self.scene.api.mass
        return 2.0 * math.pi * np.sqrt(m / k)

    @property
    def watch(self) -> float:
        if self.scene.watch is not None:
            return self.scene.watch
        return {"wall": 1.0, "impulsive": 3.0, "slide": 2.0}[self.scene.kind]

