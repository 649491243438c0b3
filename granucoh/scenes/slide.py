"""The slide scene (Appendix A): a sphere pressed on the wall by gravity, launched sliding.

One sphere (the scene's ``api`` particle) rests on the wall z = 0 at the
overlap its weight gives and is launched along +x at v0 with no spin. One
contact, ``api_wall`` (the cohesion law only with ``wall_cohesion``). Needs
gravity and mu_s > 0. The run ends ``watch`` tau (default 2) after the start;
tau = t_PR = 2 v0 / (7 mu_s g), the time to pure rolling (Eq. A7).
"""

from __future__ import annotations

import numpy as np

from ..core import _validate as v
from ..core.materials import STANDARD_GRAVITY
from ..model.system import System
from .base import (Model, Scales, StopRule, make_contact, make_state, normal_period,
                   overlap_under_load, refuse_unused, space_of, standard_bodies)

NAME = "slide"
SUMMARY = "Appendix A: a sphere on the wall under gravity, launched sliding"
WATCH = 2.0


def validate(scene) -> None:
    refuse_unused(scene, "a sphere launched sliding along x, not spinning", ("alpha", "phi"),
                  spin=True)
    if not scene.gravity:
        raise ValueError("gravity must be True in the slide scene (Appendix A: the sphere is "
                         "pressed on the wall by its weight), got False")
    mu = scene.api_wall_pair().static_friction
    v.check_value("static_friction", mu, bool(np.all(np.asarray(mu) > 0)),
                  "> 0 in the slide scene (friction turns sliding into rolling)")


def build(scene) -> Model:
    sp = space_of(scene)
    bodies = standard_bodies(scene, carrier=None)
    wall_coh = scene.cohesion if scene.wall_cohesion else None
    contact = make_contact(scene, bodies, "api-wall", "api_wall", "api", "wall",
                           scene.api_wall_pair(), wall_coh)
    system = System(sp, bodies, (contact,), scene.gravity_value, scene.batch_shape())
    weight = scene.api.mass * STANDARD_GRAVITY
    d_g = overlap_under_load(contact.model, weight)
    z = scene.api.radius - d_g
    pos, vel = ((0.0, z), (scene.v0, 0.0)) if sp.dim == 2 else ((0.0, 0.0, z),
                                                                 (scene.v0, 0.0, 0.0))
    state = make_state(system, [pos], [vel])
    mu = scene.api_wall_pair().static_friction
    tau = 2.0 * scene.v0 / (7.0 * mu * STANDARD_GRAVITY)  # Eq. A7
    period = normal_period(contact.model, d_g, scene.api.mass, tau)
    scales = Scales(time=np.broadcast_to(tau, system.batch_shape).astype(float), period=period,
                    length=d_g, speed=scene.v0, spin=scene.v0 / scene.api.radius,
                    torque=max(float(np.max(scene.api_wall_pair().rolling_friction)), 0.01)
                    * scene.api.radius * weight, overlaps={"api_wall": d_g})
    return Model(scene, system, state, StopRule(None, None, scene.watch or WATCH), scales)
