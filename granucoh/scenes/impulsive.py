"""The impulsive scene: the carrier is held fixed; the API at theta is given v0 (Figs. 6, 8).

The API sits at the bond's equilibrium overlap at angle theta on a fixed
carrier (centre at the origin) and moves at v0 towards where the wall would
be, -z. One contact, ``bond``. The run ends at detachment or ``watch`` tau
(default 3) after the start; tau is the period of the API's normal
oscillation at rest.
"""

from __future__ import annotations

import numpy as np

from ..model.system import System
from .base import (Model, Scales, StopRule, make_contact, make_state, normal_period,
                   refuse_unused, space_of, standard_bodies)

NAME = "impulsive"
SUMMARY = "carrier held fixed, the API given v0 towards the absent wall (Figs. 6, 8)"
WATCH = 3.0


def validate(scene) -> None:
    refuse_unused(scene, "the API moves at v0 towards the fixed carrier", ("alpha", "phi"),
                  spin=True)


def build(scene) -> Model:
    sp = space_of(scene)
    bodies = standard_bodies(scene, carrier="fixed", wall=False)
    bond = make_contact(scene, bodies, "api-carrier", "bond", "api", "carrier",
                        scene.api_carrier_pair(), scene.cohesion, track_bond=True)
    system = System(sp, bodies, (bond,), scene.gravity_value, scene.batch_shape())
    return _start(scene, system, scene.v0)


def _start(scene, system, v0) -> Model:
    """The model of ``system`` (built for ``scene``) at API speeds ``v0``."""
    sp = system.space
    bond = system.contact("bond")
    d_e = bond.model.equilibrium_overlap()
    dist = scene.carrier.radius + scene.api.radius - d_e
    x, z = dist * np.cos(scene.theta), -dist * np.sin(scene.theta)
    api, vel = ((x, z), (0.0, -v0)) if sp.dim == 2 else ((x, 0.0, z), (0.0, 0.0, -v0))
    state = make_state(system, [api], [vel], bonded=("bond",))
    ra = scene.api.radius
    period = normal_period(bond.model, d_e, scene.api.mass, scene.api.radius / v0)
    scales = Scales(time=np.broadcast_to(period, system.batch_shape).astype(float),
                    period=period, length=np.where(d_e > 0, d_e, 1e-3 * ra), speed=v0,
                    spin=v0 / scene.api.radius,
                    torque=scene.torque_scale(), overlaps={"bond": 2.0 * d_e},
                    detach_travel=d_e - bond.model.normal.break_overlap(),
                    detach_speed=v0 * np.sin(scene.theta))
    return Model(scene, system, state, StopRule("bond", None, scene.watch or WATCH), scales)


def at_speeds(model, v0) -> Model:
    """``model`` at other API speeds (an array of its batch shape): the same system."""
    return _start(model.scene, model.system, v0)


def impact(model, v0) -> tuple:
    """What API speeds ``v0`` change in a run of ``model``: (the API's velocity, (1, dim,
    *batch); tau, the normal period, which depends on v0 only where the bond has no
    stiffness) — :func:`at_speeds`' numbers without the rest (a prepared run's)."""
    system, scene = model.system, model.scene
    velocity = np.zeros(model.initial.velocity.shape[:2] + system.batch_shape)
    velocity[:, -1] = -np.asarray(v0, dtype=float)
    bond = system.contact("bond")
    period = normal_period(bond.model, bond.model.equilibrium_overlap(), scene.api.mass,
                           scene.api.radius / v0)
    return velocity, np.broadcast_to(period, system.batch_shape).astype(float)
