"""One batched force and torque evaluation, shared by both integrators.

For each contact of a :class:`~granucoh.scene.Model` (planar; see
:mod:`granucoh.scene` for the geometry) it computes, vectorised over the
batch:

1. geometry once: normal n (from the second body to the first), overlap
   delta, lever arms to the contact plane, normal and tangential relative
   velocities at the contact point (t = n rotated by +90 deg);
2. the normal force: the contact law's Hertz repulsion plus the cohesion
   law's attraction (SJKR, VDW), or the cohesion law's own force where it
   replaces the elastic part (JKR), plus damping (skipped at e = 1);
3. the force the Coulomb cap and rolling torque use (``cap_force`` option);
4. the tangential force — by a strategy the integrator chooses: the fixed-step
   spring with LIGGGHTS-style rescaling on slip, or the event-driven
   integrator's stick/slip modes;
5. the rolling-resistance torque (skipped where not needed);

and adds them up into accelerations. Planar conventions: a body's angular
velocity omega is about +y; a point at offset d = (dx, dz) from the centre
moves with omega * (dz, -dx); a force F at offset d gives torque
dz Fx - dx Fz.
"""

from __future__ import annotations

from typing import Any, Callable

import attrs
import numpy as np

from .laws.base import hertz_force
from .scene import FIXED_CARRIER, WALL, ContactSpec, Model

__all__ = ["ContactKinematics", "NormalForces", "evaluate", "kinematics", "normal_forces",
           "Tangential"]


@attrs.define
class ContactKinematics:
    nx: Any
    nz: Any
    overlap: Any
    rate: Any  # d(overlap)/dt (m/s), > 0 approaching
    sliding_velocity: Any  # tangential relative velocity of the contact point (m/s)
    lever_first: Any
    lever_second: Any
    relative_omega: Any  # omega_first - omega_second (rad/s)


@attrs.define
class NormalForces:
    elastic: Any  # conservative normal force (N), cohesion included
    damping: Any  # viscous normal force (N)
    cap: Any  # the normal force the Coulomb cap and rolling torque use (N, >= 0)
    touching: Any  # bool: delta > 0 (tangential and rolling terms act)


def kinematics(model: Model, c: ContactSpec, st: dict, reach=None) -> ContactKinematics:
    """Geometry and relative velocities of contact ``c``.

    With ``reach`` given, a contact that no batch member can feel (every overlap
    below ``reach``) gets only its overlap; its velocities are reported as zero.
    """
    i = c.first
    ri = model.radius[i]
    if c.second == WALL:
        zi = st["z"][i]
        delta = ri - zi
        if reach is not None and not (delta >= reach).any():
            return ContactKinematics(0.0, 1.0, delta, 0.0, 0.0, 0.0, 0.0, 0.0)
        nx, nz = 0.0, 1.0
        lever_i, lever_j = zi, 0.0  # = ri - delta
        rvx, rvz, wj = st["vx"][i], st["vz"][i], 0.0
    else:
        if c.second == FIXED_CARRIER:
            xj = zj = vxj = vzj = wj = 0.0
            rj = model.scene.carrier.radius
        else:
            j = c.second
            xj, zj, rj = st["x"][j], st["z"][j], model.radius[j]
        dx, dz = st["x"][i] - xj, st["z"][i] - zj
        dist = np.sqrt(dx * dx + dz * dz)
        delta = ri + rj - dist
        if reach is not None and not (delta >= reach).any():
            return ContactKinematics(0.0, 1.0, delta, 0.0, 0.0, 0.0, 0.0, 0.0)
        nx, nz = dx / dist, dz / dist
        lever_i, lever_j = ri - 0.5 * delta, rj - 0.5 * delta
        if c.second >= 0:
            vxj, vzj, wj = st["vx"][c.second], st["vz"][c.second], st["omega"][c.second]
        rvx, rvz = st["vx"][i] - vxj, st["vz"][i] - vzj
    wi = st["omega"][i]
    vn = rvx * nx + rvz * nz
    vt = rvz * nx - rvx * nz + wi * lever_i + wj * lever_j
    return ContactKinematics(nx, nz, delta, -vn, vt, lever_i, lever_j, wi - wj)


def normal_forces(c: ContactSpec, k: ContactKinematics, bonded=True) -> NormalForces:
    pair, delta = c.pair, k.overlap
    hertz = hertz_force(delta, pair.effective_radius, pair.effective_modulus)
    coh = c.cohesion
    if coh is None:
        elastic = hertz
    elif coh.replaces_elastic:
        elastic = coh.normal_force(delta, pair, bonded)  # JKR (Eqs. 7-8)
    else:
        elastic = hertz - coh.cohesive_force(delta, pair)  # Eq. 11 / Eq. 12 + Hertz
    if c.damping:
        damping = c.contact.normal_damping_coefficient(delta, pair, pair.restitution) * k.rate
    else:
        damping = 0.0
    option = getattr(c.contact, "cap_force", "contact")
    if option == "contact":  # the paper: Eq. 4 without cohesion
        cap = np.abs(hertz + damping)
    elif option == "net":
        cap = np.abs(elastic + damping)
    else:  # "pulloff_shifted", LAMMPS
        pull = coh.pull_off_force(pair) if coh is not None else 0.0
        cap = np.abs(elastic + damping + 2.0 * pull)
    return NormalForces(elastic, damping, cap, delta > 0.0)


#: Normal forces of a contact the broad phase skipped: no member of the batch touches.
NO_CONTACT = NormalForces(0.0, 0.0, 0.0, False)

#: A tangential strategy: (contact index, spec, kinematics, normal forces) -> force (N)
Tangential = Callable[[int, ContactSpec, ContactKinematics, NormalForces], Any]


def law_rolling_torque(n: int, c: ContactSpec, k: ContactKinematics, nf: NormalForces):
    """The rolling law's own torque (CDT: -mu_r R* |F_cap| sign(omega_rel))."""
    return c.rolling.torque(k.relative_omega, nf.cap, c.pair, c.pair.rolling_friction)


def evaluate(model: Model, st: dict, tangential: Tangential, bonded: list,
             rolling: Tangential = law_rolling_torque) -> tuple[dict, list]:
    """Accelerations of every free body and per-contact (kinematics, normal forces, F_t, T_r).

    Returns
    -------
    acc : dict with ``ax``, ``az``, ``alpha`` of shape (n_bodies, *batch)
    info : list, one (ContactKinematics, NormalForces, F_t, T_r) per contact
    """
    shape = st["x"].shape
    fx, fz, torque = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    info = []
    for n, c in enumerate(model.contacts):
        k = kinematics(model, c, st, c.reach)
        if not (k.overlap >= c.reach).any():  # broad phase: nobody in the batch touches
            info.append((k, NO_CONTACT, 0.0, 0.0))
            continue
        nf = normal_forces(c, k, bonded[n])
        fn = nf.elastic + nf.damping
        ft = tangential(n, c, k, nf) if c.friction else 0.0
        if c.rolling is not None:
            tr = np.where(nf.touching, rolling(n, c, k, nf), 0.0)
        else:
            tr = 0.0
        # force on the first body: fn along n, ft along t = (-nz, nx)
        f_x, f_z = fn * k.nx - ft * k.nz, fn * k.nz + ft * k.nx
        i = c.first
        fx[i] += f_x
        fz[i] += f_z
        torque[i] += k.lever_first * ft + tr
        if c.second >= 0:
            j = c.second
            fx[j] -= f_x
            fz[j] -= f_z
            torque[j] += k.lever_second * ft - tr
        info.append((k, nf, ft, tr))
    acc = {"ax": fx / model.mass_array, "az": fz / model.mass_array - model.gravity,
           "alpha": torque / model.inertia_array}
    return acc, info
