"""The impulsive scene: the carrier is held fixed; the API at theta is given v0 (Figs. 6, 8).

The API sits at the bond's equilibrium overlap at angle theta on a fixed
carrier (centre at the origin) and moves at v0 towards where the wall would
be, -z. One contact, ``bond``. The run ends at detachment or ``watch`` tau
(default 3) after the start; tau is the period of the API's normal
oscillation at rest.

The scene is written as bodies, contacts and a stop rule (:func:`layout`), which the
bodies scene's rules build (:func:`granucoh.scenes.bodies.preset`).
"""

from __future__ import annotations

import numpy as np

from .base import Model, normal_period, refuse_unused

NAME = "impulsive"
SUMMARY = "carrier held fixed, the API given v0 towards the absent wall (Figs. 6, 8)"
WATCH = 3.0


def validate(scene) -> None:
    refuse_unused(scene, "the API moves at v0 towards the fixed carrier", ("alpha", "phi"),
                  spin=True)


def layout(scene):
    """The scene written as bodies, contacts and a stop rule (:mod:`granucoh.scenes.bodies`),
    which builds it: the carrier held at the origin, the API on it at theta through the bond
    moving at v0 along -z, the bond's break ending the run."""
    from . import bodies

    return bodies.Layout(
        bodies=[bodies.BodySpec("api", on="carrier", theta=scene.theta, bond="bond",
                                velocity=(0.0, 0.0, -1.0)),
                bodies.BodySpec("carrier", like="carrier", position=(0.0, 0.0, 0.0),
                                fixed=True)],
        contacts=[bodies.ContactSpec("bond", ("api", "carrier"), law=scene.cohesion,
                                     coefficients=scene.coefficients("api_carrier"))],
        stop=bodies.StopSpec(("bond",), watch=scene.watch or WATCH, timeout=None))


def build(scene) -> Model:
    from . import bodies

    return bodies.preset(scene, layout(scene))


def at_speeds(model, v0) -> Model:
    """``model`` at other API speeds (an array of its batch shape): the same system."""
    from . import bodies

    return bodies.preset_at_speeds(model, layout, v0)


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
