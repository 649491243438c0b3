"""A test scene: one sphere striking a rigid plane obliquely (Chung & Ooi 2011's benchmark).

Chung & Ooi, Granular Matter 13:643-656 (2011), the test "oblique impact of a sphere
with a rigid plane with a constant resultant velocity but at different incident
angles" (their Test No. 4): an alumina sphere, R 2.5 mm, 4000 kg/m^3, E 3.8e11 Pa,
nu 0.23, e 0.98, mu 0.092, at 3.9 m/s. The scene's ``api`` particle is the sphere
and ``theta`` is the incident angle from the wall normal (reused field: 0 normal
incidence). It touches the wall z = 0 at t = 0 moving at (v0 sin theta, -v0 cos theta)
with no spin; the run ends a tenth of the Hertz impact time after the contact ends.
"""

from __future__ import annotations

import numpy as np

from granucoh.model.system import System
from granucoh.scenes.base import (Model, Scales, StopRule, hertz_impact_time, hertz_max_overlap,
                                  make_contact, make_state, space_of, standard_bodies)

NAME = "oblique_sphere"
SUMMARY = "one sphere striking a rigid plane obliquely (Chung & Ooi 2011)"


def validate(scene) -> None:
    return None


def build(scene) -> Model:
    sp = space_of(scene)
    bodies = standard_bodies(scene, carrier=None)
    pair = scene.api_wall_pair()
    contact = make_contact(scene, bodies, "api-wall", "api_wall", "api", "wall", pair, None)
    system = System(sp, bodies, (contact,), scene.gravity_value, scene.batch_shape())
    r = scene.api.radius
    vt, vn = scene.v0 * np.sin(scene.theta), scene.v0 * np.cos(scene.theta)
    pos, vel = ((0.0, r), (vt, -vn)) if sp.dim == 2 else ((0.0, 0.0, r), (vt, 0.0, -vn))
    state = make_state(system, [pos], [vel])
    tau = hertz_impact_time(pair, vn)
    squeeze = hertz_max_overlap(pair, vn)
    scales = Scales(time=np.broadcast_to(tau, system.batch_shape).astype(float),
                    period=np.broadcast_to(tau, system.batch_shape).astype(float),
                    length=squeeze, speed=scene.v0, spin=scene.v0 / r, torque=1.0,
                    overlaps={"api_wall": squeeze})
    return Model(scene, system, state, StopRule(None, "api_wall", 0.1, 5.0), scales)
