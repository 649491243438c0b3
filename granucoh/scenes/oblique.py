"""The oblique scene: the carrier and API reach the wall at speed v0 and angle alpha.

Beyond the paper's normal impact (its Sec. 5: "a tangential velocity component or a
rotational component may also influence the detachment"). The carrier touches the wall
z = 0 at t = 0 moving at v0 (sin alpha, 0, -cos alpha), spinning at ``spin`` (rad/s);
the API sits on it at the bond's equilibrium overlap, at elevation theta below the equator
(0 the equator, pi/2 the point facing the wall, negative above the equator: this scene takes
the whole carrier) and azimuth phi (0 in the plane of
incidence on the side the carrier slides towards, pi the trailing side), moving with the
carrier as a rigid body (v + omega x r). Carrier-wall friction makes the carrier slide,
then roll. Contacts, laws and stop rule as in the wall scene; alpha = 0 *is* the wall scene.

The scene decides its space: planar (x, z, spin about y) when the API lies in the plane of
incidence (phi = 0 or pi) and the spin is about y; full 3-D otherwise.
"""

from __future__ import annotations

import numpy as np

from ..model.system import System
from ..model.vectors import space
from . import wall
from .base import (Model, Scales, StopRule, hertz_impact_time, hertz_max_overlap, make_state,
                   normal_period, standard_bodies)

NAME = "oblique"
#: The API anywhere on the carrier: theta in [-pi/2, pi/2], negative above the equator.
FULL_SPHERE = True
SUMMARY = "carrier and API reach the wall at speed v0 and angle alpha, optionally spinning"


def validate(scene) -> None:
    """At t = 0 only the carrier may touch the wall (as in the wall scene)."""
    wall.start_clear(scene)


def _planar(scene) -> bool:
    """In the plane of incidence: the API at phi = 0 or pi, the spin about y only."""
    phi = np.asarray(scene.phi, dtype=float)
    in_plane = np.all(np.isclose(np.sin(phi), 0.0, atol=1e-12))
    wx, _, wz = (np.asarray(c, dtype=float) for c in scene.spin)
    return bool(scene.planar and in_plane and np.all(wx == 0) and np.all(wz == 0))


def build(scene) -> Model:
    planar = _planar(scene)
    sp = space(planar)
    bodies = standard_bodies(scene)
    system = System(sp, bodies, wall.contacts(scene, bodies), scene.gravity_value,
                    scene.batch_shape())
    bond = system.contact("bond").model
    d_e = bond.equilibrium_overlap()
    rc, ra = scene.carrier.radius, scene.api.radius
    dist = rc + ra - d_e
    theta, phi, alpha = scene.theta, scene.phi, scene.alpha
    # the API relative to the carrier's centre, and the carrier's motion
    rx = dist * np.cos(theta) * np.cos(phi)
    ry = dist * np.cos(theta) * np.sin(phi)
    rz = -dist * np.sin(theta)
    vx, vz = scene.v0 * np.sin(alpha), -scene.v0 * np.cos(alpha)
    wx, wy, wz = scene.spin
    # rigid co-rotation: v_api = v + omega x r
    ux, uy, uz = vx + wy * rz - wz * ry, wz * rx - wx * rz, vz + wx * ry - wy * rx
    if planar:
        positions = [(rx, rc + rz), (0.0, rc)]
        velocities = [(ux, uz), (vx, vz)]
        spins = [(wy,), (wy,)]
    else:
        positions = [(rx, ry, rc + rz), (0.0, 0.0, rc)]
        velocities = [(ux, uy, uz), (vx, 0.0, vz)]
        spins = [(wx, wy, wz), (wx, wy, wz)]
    state = make_state(system, positions, velocities, spins, bonded=("bond",))
    pair, wall_pair = scene.api_carrier_pair(), scene.carrier_wall_pair()
    v_n = scene.v0 * np.cos(alpha)  # the normal approach sets the impact's duration
    tau = hertz_impact_time(wall_pair, v_n)
    squeeze = hertz_max_overlap(wall_pair, v_n)
    z_api = rc + rz
    spin_speed = float(np.max(np.sqrt(wx**2 + wy**2 + wz**2))) * rc
    scales = Scales(
        time=np.broadcast_to(tau, system.batch_shape).astype(float),
        period=normal_period(bond, d_e, pair.effective_mass, tau),
        length=np.where(d_e > 0, d_e, 1e-3 * ra), speed=scene.v0 + spin_speed,
        spin=(scene.v0 + spin_speed) / ra, torque=scene.torque_scale(),
        overlaps={"bond": 2.0 * d_e, "carrier_wall": squeeze,
                  "api_wall": wall._api_wall_overlap(scene, z_api - ra, squeeze, scene.v0)},
        detach_travel=d_e - bond.normal.break_overlap(),
        # the velocity jump's part along the bond: normal (sin theta) and tangential (at most
        # v0 sin alpha, along x), plus the spin's; alpha = 0 gives the wall scene's v0 sin theta
        detach_speed=scene.v0 * (np.cos(alpha) * np.abs(np.sin(theta))
                                 + np.sin(alpha) * np.abs(np.cos(theta) * np.cos(phi)))
        + spin_speed)
    stop = StopRule("bond", "carrier_wall", scene.watch or wall.WATCH, wall.TIMEOUT)
    return Model(scene, system, state, stop, scales)
