"""The head-on scene: two carriers, each with an API, collide (carrier–carrier impact).

The impact the paper's ref. [17] studies beside the wall's. Carrier A (centre (0, R_C))
and carrier B (centre (0, -R_C)) touch at the origin at t = 0, approaching each other at the
relative speed v0 (each at v0/2 towards the other, the centre of mass at rest). Each carries an
API at angle theta (0 the equator, pi/2 the pole facing the other carrier) at the bond's
equilibrium overlap, B's the mirror image of A's through the contact plane z = 0.
Contacts: ``bond_a``, ``bond_b`` (API–carrier: contact + cohesion + rolling, the
``api_carrier`` pair), ``carrier_carrier`` (contact + rolling, the ``carrier_carrier``
pair), and each API against the other carrier (``api_a_carrier_b``, ``api_b_carrier_a``,
the ``api_carrier`` pair) and against the other API (``api_api``, the ``api_api`` pair),
which are evaluated only where they can be reached. The run ends at the first of the two
bonds to break, ``watch`` tau (default 1) after the carriers part, or at 50 tau; tau is the
Hertz duration of the carrier–carrier impact.

With identical carriers and no friction or rolling resistance between them, the mirror
symmetry makes the contact plane a rigid frictionless wall for each carrier: the escape
velocity is twice the wall scene's against a rigid wall (``tests/test_head_on.py``).
"""

from __future__ import annotations

import numpy as np

from ..analytic import escape_velocity as analytic_escape_velocity
from ..model.system import Body, System
from . import wall
from .base import (Model, Scales, StopRule, hertz_impact_time, hertz_max_overlap, make_contact,
                   make_state, normal_period, refuse_unused, space_of)

NAME = "head_on"
SUMMARY = "two carriers, each with an API at theta, collide head-on at the relative speed v0"
PAIRS = ("api_carrier", "carrier_carrier", "api_api")
#: Two of each (A and B) of these bodies, and no wall: a wall's material is refused.
BODIES = ("api", "carrier")
WATCH = 1.0
TIMEOUT = 50.0
BONDS = ("bond_a", "bond_b")


def validate(scene) -> None:
    """At t = 0 only the carriers touch: each API clear of the contact plane (the wall
    scene's condition), and no angle or spin of the oblique scene."""
    refuse_unused(scene, "a normal impact of two carriers, not spinning at the start",
                  ("alpha", "phi"), spin=True)
    if scene.wall_cohesion:
        raise ValueError("wall_cohesion: the head_on scene has no wall")
    wall.start_clear(scene)


def _bodies(scene) -> tuple[Body, ...]:
    a, c = scene.api, scene.carrier
    return (Body("api_a", a.radius, a.mass, a.moment_of_inertia),
            Body("carrier_a", c.radius, c.mass, c.moment_of_inertia),
            Body("carrier_b", c.radius, c.mass, c.moment_of_inertia),
            Body("api_b", a.radius, a.mass, a.moment_of_inertia))


def _contacts(scene, bodies):
    bond, cc, aa = (scene.pair(name) for name in PAIRS)
    return (make_contact(scene, bodies, "api_a-carrier_a", "bond_a", "api_a", "carrier_a", bond,
                         scene.cohesion, track_bond=True),
            make_contact(scene, bodies, "api_b-carrier_b", "bond_b", "api_b", "carrier_b", bond,
                         scene.cohesion, track_bond=True),
            make_contact(scene, bodies, "carrier_a-carrier_b", "carrier_carrier", "carrier_a",
                         "carrier_b", cc, None),
            make_contact(scene, bodies, "api_a-carrier_b", "api_a_carrier_b", "api_a",
                         "carrier_b", bond, None),
            make_contact(scene, bodies, "api_b-carrier_a", "api_b_carrier_a", "api_b",
                         "carrier_a", bond, None),
            make_contact(scene, bodies, "api_a-api_b", "api_api", "api_a", "api_b", aa, None))


def build(scene) -> Model:
    bodies = _bodies(scene)
    system = System(space_of(scene), bodies, _contacts(scene, bodies), scene.gravity_value,
                    scene.batch_shape())
    return _start(scene, system, scene.v0)


def _tau(scene, v0):
    """The Hertz duration of the carrier–carrier impact at the relative speed v0 (s)."""
    return hertz_impact_time(scene.pair("carrier_carrier"), v0)


def _start(scene, system, v0) -> Model:
    """The model of ``system`` at relative speeds ``v0``: the state and scales."""
    bond = system.contact("bond_a").model
    d_e = bond.equilibrium_overlap()
    rc, ra = scene.carrier.radius, scene.api.radius
    dist = rc + ra - d_e
    x, z = dist * np.cos(scene.theta), rc - dist * np.sin(scene.theta)
    half = 0.5 * np.asarray(v0)
    if system.space.dim == 2:
        positions = [(x, z), (0.0, rc), (0.0, -rc), (x, -z)]
        velocities = [(0.0, -half), (0.0, -half), (0.0, half), (0.0, half)]
    else:
        positions = [(x, 0.0, z), (0.0, 0.0, rc), (0.0, 0.0, -rc), (x, 0.0, -z)]
        velocities = [(0.0, 0.0, -half), (0.0, 0.0, -half), (0.0, 0.0, half),
                      (0.0, 0.0, half)]
    state = make_state(system, positions, velocities, bonded=BONDS)
    pair, tau = scene.pair("api_carrier"), _tau(scene, v0)
    squeeze = hertz_max_overlap(scene.pair("carrier_carrier"), v0)
    # an API within reach of the other body: its gap to the contact plane within the
    # carriers' compression (each presses half the overlap), as the wall scene judges it
    near = np.any(np.asarray(z - ra) <= 1.5 * 0.5 * np.asarray(squeeze))
    api_other = hertz_max_overlap(pair, v0) if near else None
    scales = Scales(
        time=np.broadcast_to(tau, system.batch_shape).astype(float),
        period=normal_period(bond, d_e, pair.effective_mass, tau),
        length=np.where(d_e > 0, d_e, 1e-3 * ra), speed=v0, spin=v0 / ra,
        torque=scene.torque_scale(),
        overlaps={"bond_a": 2.0 * d_e, "bond_b": 2.0 * d_e, "carrier_carrier": squeeze,
                  "api_a_carrier_b": api_other, "api_b_carrier_a": api_other,
                  "api_api": hertz_max_overlap(scene.pair("api_api"), v0) if near else None},
        detach_travel=d_e - bond.normal.break_overlap(),
        detach_speed=half * np.sin(scene.theta))
    stop = StopRule(BONDS, "carrier_carrier", scene.watch or WATCH, TIMEOUT)
    return Model(scene, system, state, stop, scales)


def at_speeds(model, v0) -> Model:
    """``model`` at other relative speeds: the same system, a new state and scales."""
    return _start(model.scene, model.system, v0)


def impact(model, v0) -> tuple:
    """What relative speeds ``v0`` change in a prepared run: the velocities (4, dim, *batch)
    and tau, as :func:`at_speeds` sets them."""
    system = model.system
    velocity = np.zeros(model.initial.velocity.shape[:2] + system.batch_shape)
    half = 0.5 * np.asarray(v0)
    velocity[:2, -1], velocity[2:, -1] = -half, half
    return velocity, _tau(model.scene, v0)


def default_bracket(scene):
    """[v/4, 2 v] about twice the analytic escape velocity of Eq. 24 (each carrier meets the
    contact plane at v0/2)."""
    est = 2.0 * analytic_escape_velocity(scene.cohesion, scene.pair("api_carrier"), scene.theta)
    return 0.25 * est, 2.0 * est
