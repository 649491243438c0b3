"""A scene only the tests know: the carrier dropped onto the wall with the API at its north pole.

It shows what adding a scene takes — this one module, registered with
``granucoh.scenes.register``; nothing else in granucoh changes. The carrier
touches the wall z = 0 at t = 0 falling at v0; the API sits on top of it
(the north pole, theta = -90 deg in the paper's convention), at the bond's
equilibrium overlap, falling with it. At impact the API presses into the
carrier, then the rebounding carrier throws it upwards: above some speed it
is flung off. Contacts and stop rule as in the wall scene.
"""

from __future__ import annotations

import numpy as np

from granucoh.model.system import System
from granucoh.scenes.base import (Model, Scales, StopRule, hertz_impact_time, hertz_max_overlap,
                                  make_contact, make_state, normal_period, space_of,
                                  standard_bodies)

NAME = "drop"
SUMMARY = "carrier dropped onto the wall with the API at its north pole"


def validate(scene) -> None:
    return None


def build(scene) -> Model:
    sp = space_of(scene)
    bodies = standard_bodies(scene)
    contacts = (make_contact(scene, bodies, "api-carrier", "bond", "api", "carrier",
                             scene.api_carrier_pair(), scene.cohesion, track_bond=True),
                make_contact(scene, bodies, "carrier-wall", "carrier_wall", "carrier", "wall",
                             scene.carrier_wall_pair(), None))
    system = System(sp, bodies, contacts, scene.gravity_value, scene.batch_shape())
    bond = system.contact("bond").model
    d_e = bond.equilibrium_overlap()
    rc, ra = scene.carrier.radius, scene.api.radius
    top = rc + (rc + ra - d_e)  # the API's centre above the carrier's
    zero = 0.0 * np.asarray(scene.v0)
    if sp.dim == 2:
        api, carrier, vel = (zero, top), (zero, rc), (zero, -scene.v0)
    else:
        api, carrier, vel = (zero, zero, top), (zero, zero, rc), (zero, zero, -scene.v0)
    state = make_state(system, [api, carrier], [vel, vel], bonded=("bond",))
    pair, wall_pair = scene.api_carrier_pair(), scene.carrier_wall_pair()
    tau = hertz_impact_time(wall_pair, scene.v0)
    scales = Scales(time=np.broadcast_to(tau, system.batch_shape).astype(float),
                    period=normal_period(bond, d_e, pair.effective_mass, tau), length=d_e,
                    speed=scene.v0, spin=scene.v0 / ra, torque=scene.torque_scale(),
                    overlaps={"bond": 2.0 * d_e,
                              "carrier_wall": hertz_max_overlap(wall_pair, scene.v0)})
    return Model(scene, system, state, StopRule("bond", "carrier_wall", scene.watch or 1.0, 50.0),
                 scales)
