"""The sphere scene: one sphere strikes the wall (Thornton & Ning 1998; Chung & Ooi 2011).

The standard validation test of a DEM contact model. The sphere (the scene's ``api``
particle: by default the paper's API of Table 1, R = 5 µm, on a wall of the same material)
touches the wall z = 0 at t = 0, moving at v0 (sin alpha, 0, -cos alpha) and spinning at
``spin`` (rad/s). One contact, ``sphere_wall``, with the scene's contact, cohesion and
rolling laws and the ``api_wall`` pair's coefficients; the cohesion law is built on the
sphere–wall pair (a Bond number on the sphere's own weight, or a surface energy). The run
ends when the sphere leaves the wall — the contact's bond breaks (JKR: at point C, or at the
force minimum with ``break_at="pull_off_force"``), or its overlap ends (a law without
hysteresis) — or ``watch`` tau after the start (it stuck). The escape search on this scene
finds the **sticking velocity**: the smallest impact speed at which the sphere rebounds.

tau is the longer of the Hertz impact duration at the normal speed and the period of the
normal oscillation about the cohesive equilibrium, so that a sphere that sticks has turned
back towards the wall at least once before the watch ends.

The scene is planar (x, z, spin about y) unless the spin has x or z components.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.system import Body, System
from ..model.vectors import space
from .base import (Model, Scales, StopRule, hertz_impact_time, hertz_max_overlap, make_contact,
                   make_state, normal_period, refuse_unused)

NAME = "sphere"
SUMMARY = ("one sphere (the API's particle) strikes the wall at v0 and angle alpha, optionally "
           "spinning; the search finds the sticking velocity")
#: The one pair of the scene (the API's particle is the sphere), which the cohesion law is
#: built on (Scene.paper reads it).
PAIRS = ("api_wall",)
#: The bodies of the scene (the API particle is the sphere): a carrier's material or radius
#: is refused.
BODIES = ("api", "wall")
COHESION_PAIR = "api_wall"
#: The sphere may meet the wall without cohesion (cohesion law ``none``).
WITHOUT_COHESION = True
#: What the search's v0 means here: the smallest speed at which the sphere rebounds.
SEARCHED = {"name": "sticking velocity", "symbol": "v_s", "key": "sticking_velocity",
            "unit": "m/s", "happened": "rebounded", "happens": "rebounds",
            "not_happened": "stuck to the wall",
            "body": "sphere", "one_sphere": True}
#: The run ends this many tau after the start if the sphere has not left the wall.
WATCH = 4.0


def validate(scene) -> None:
    """The sphere scene has no API on a carrier: theta and phi do not apply."""
    refuse_unused(scene, "one sphere, no carrier", ("theta", "phi"))
    if scene.wall_cohesion:
        raise ValueError("wall_cohesion: in the sphere scene the cohesion law always acts "
                         "between the sphere and the wall; leave it False")


def _planar(scene) -> bool:
    wx, _, wz = (np.asarray(c, dtype=float) for c in scene.spin)
    return bool(scene.planar and np.all(wx == 0) and np.all(wz == 0))


def build(scene) -> Model:
    sp = space(_planar(scene))
    p = scene.api
    bodies = (Body("sphere", p.radius, p.mass, p.moment_of_inertia),
              Body("wall", math.inf, math.inf, math.inf, fixed=True, kind="plane"))
    contacts = (make_contact(scene, bodies, "sphere-wall", "sphere_wall", "sphere", "wall",
                             scene.api_wall_pair(), scene.cohesion, track_bond=True),)
    system = System(sp, bodies, contacts, scene.gravity_value, scene.batch_shape())
    return _start(scene, system, scene.v0)


def _velocity(scene, v0) -> tuple:
    """(v_x, v_z) of the sphere at impact speed ``v0``."""
    return v0 * np.sin(scene.alpha), -v0 * np.cos(scene.alpha)


def _tau(scene, contact, v0):
    """The longer of the Hertz impact duration at the normal speed and the period of the
    normal oscillation about the cohesive equilibrium (s)."""
    pair = scene.api_wall_pair()
    hertz = hertz_impact_time(pair, v0 * np.cos(scene.alpha))
    d_e = contact.equilibrium_overlap()
    return np.maximum(hertz, normal_period(contact, d_e, pair.effective_mass, hertz))


def _start(scene, system, v0) -> Model:
    """The model of ``system`` at impact speeds ``v0``: the state and scales."""
    sp = system.space
    contact = system.contact("sphere_wall").model
    r = scene.api.radius
    vx, vz = _velocity(scene, v0)
    wx, wy, wz = scene.spin
    if sp.dim == 2:
        state = make_state(system, [(0.0, r)], [(vx, vz)], [(wy,)], bonded=("sphere_wall",))
    else:
        state = make_state(system, [(0.0, 0.0, r)], [(vx, 0.0, vz)], [(wx, wy, wz)],
                           bonded=("sphere_wall",))
    pair = scene.api_wall_pair()
    d_e = contact.equilibrium_overlap()
    tau = _tau(scene, contact, v0)
    spin_speed = np.sqrt(wx**2 + wy**2 + wz**2) * r
    v_n = -vz
    hertz = hertz_max_overlap(pair, v_n)
    # the step resolves the bond's travel from its equilibrium to its break (as the wall
    # scene's), or without cohesion the unloading from the Hertz overlap
    bond = np.asarray(d_e - contact.normal.break_overlap())
    travel = np.where(bond > 0, bond, hertz)
    scales = Scales(
        time=np.broadcast_to(tau, system.batch_shape).astype(float),
        period=float(np.min(tau)),
        length=np.where(d_e > 0, d_e, 1e-3 * r), speed=v0 + spin_speed,
        spin=(v0 + spin_speed) / r, torque=scene.torque_scale(),
        # the stiffest overlap, with margin: the Hertz one at v0, or twice the cohesive
        # equilibrium where the attraction presses deeper (a slow, adhesive impact)
        overlaps={"sphere_wall": np.maximum(hertz, 2.0 * d_e)},
        detach_travel=travel, detach_speed=v_n)
    stop = StopRule("sphere_wall", None, scene.watch or WATCH)
    return Model(scene, system, state, stop, scales)


def at_speeds(model, v0) -> Model:
    """``model`` at other impact speeds: the same system, a new state and scales."""
    return _start(model.scene, model.system, v0)


def impact(model, v0) -> tuple:
    """What impact speeds ``v0`` change in a prepared run: the sphere's velocity
    (1, dim, *batch) and tau, as :func:`at_speeds` sets them."""
    system = model.system
    velocity = np.zeros(model.initial.velocity.shape[:2] + system.batch_shape)
    vx, vz = _velocity(model.scene, v0)
    velocity[:, 0], velocity[:, -1] = vx, vz
    return velocity, _tau(model.scene, system.contact("sphere_wall").model, v0)


def default_bracket(scene):
    """[v/4, 2 v] around the speed whose kinetic energy equals the cohesion energy (the work
    to break the bond from its equilibrium); a law without cohesion: [1e-4, 1] m/s."""
    pair = scene.api_wall_pair()
    law = scene.cohesion
    if (np.all(np.asarray(pair.restitution) == 1.0) and not law.has_hysteresis
            and np.all(np.asarray(law.break_overlap(pair)) == 0.0)):
        raise ValueError(f"the sphere rebounds at every speed: with restitution 1 and cohesion "
                         f"law {law.name!r} (no hysteresis, no attraction beyond contact) its "
                         "normal impact loses no energy, so there is no sticking velocity; "
                         "give --restitution below 1 or a law with hysteresis (jkr)")
    energy = np.asarray(law.cohesion_energy(pair), dtype=float)
    est = np.where(energy > 0, np.sqrt(2.0 * np.abs(energy) / scene.api.mass), 0.0)
    est = np.broadcast_to(est, np.shape(scene.v0) or np.shape(est))
    return np.where(est > 0, 0.25 * est, 1e-4), np.where(est > 0, 2.0 * est, 1.0)
