"""Full 3-D contact kinematics and force assembly, for scenes that need them.

The same steps as the planar :func:`granucoh.forces.evaluate` — geometry once,
:func:`~granucoh.forces.normal_forces` (shared), the contact law's tangential
force and the rolling law's torque in their vector forms — with vectors held
as tuples of three component arrays of shape (n_bodies, *batch) state keys
``x y z``, ``vx vy vz`` and ``wx wy wz`` (angular velocity). A normal impact
with one API stays in the x–z plane, so the planar model gives the same answer
with fewer numbers; this module is what :class:`~granucoh.scene.Scene`
``planar=False`` runs, and what the planar reduction is measured against.

A point at offset d from a centre moves with omega x d; a force F there gives
torque d x F. The contact point sits at lever l_i = R_i - delta/2 from each
centre (z_i from the wall), as in the planar model.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from .forces import NO_CONTACT, normal_forces
from .scene import FIXED_CARRIER, WALL, ContactSpec, Model

__all__ = ["Kinematics3D", "kinematics3d", "evaluate3d", "cross", "dot"]

ZERO3 = (0.0, 0.0, 0.0)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@attrs.define
class Kinematics3D:
    normal: Any  # unit normal from the second body to the first (3-tuple)
    overlap: Any
    rate: Any  # d(overlap)/dt, > 0 approaching
    sliding_velocity: Any  # tangential relative velocity at the contact point (3-tuple)
    lever_first: Any
    lever_second: Any
    relative_omega: Any  # omega_first - omega_second (3-tuple)


def _body(st, i, prefix):
    return tuple(st[prefix + c][i] for c in "xyz")


def kinematics3d(model: Model, c: ContactSpec, st: dict, reach=None) -> Kinematics3D:
    i = c.first
    ri = model.radius[i]
    vi, wi = _body(st, i, "v"), _body(st, i, "w")
    if c.second == WALL:
        delta = ri - st["z"][i]
        n = (0.0, 0.0, 1.0)
        li, lj = st["z"][i], 0.0
        vj = wj = ZERO3
    else:
        if c.second == FIXED_CARRIER:
            pj, vj, wj, rj = ZERO3, ZERO3, ZERO3, model.scene.carrier.radius
        else:
            j = c.second
            pj, vj, wj = (st[k][j] for k in "xyz"), _body(st, j, "v"), _body(st, j, "w")
            pj, rj = tuple(pj), model.radius[j]
        d = tuple(st[k][i] - pk for k, pk in zip("xyz", pj))
        dist = np.sqrt(dot(d, d))
        delta = ri + rj - dist
        n = tuple(dk / dist for dk in d)
        li, lj = ri - 0.5 * delta, rj - 0.5 * delta
    if reach is not None and not (np.asarray(delta) >= reach).any():
        return Kinematics3D(n, delta, 0.0, ZERO3, 0.0, 0.0, ZERO3)
    # v_rel = v_i - v_j + omega_i x (-l_i n) - omega_j x (l_j n)
    wi_n, wj_n = cross(wi, n), cross(wj, n)
    v_rel = tuple(a - b - li * p - lj * q for a, b, p, q in zip(vi, vj, wi_n, wj_n))
    vn = dot(v_rel, n)
    vt = tuple(v - vn * nk for v, nk in zip(v_rel, n))
    w_rel = tuple(a - b for a, b in zip(wi, wj))
    return Kinematics3D(n, delta, -vn, vt, li, lj, w_rel)


def stacked(vec):
    """Components on the last axis, as the laws' ``vector=True`` forms take them."""
    return np.stack(np.broadcast_arrays(*vec), axis=-1)


def unstacked(arr):
    return tuple(arr[..., k] for k in range(3))


def evaluate3d(model: Model, st: dict, tangential, bonded: list, rolling=None):
    """Accelerations ``ax ay az`` and ``alpha_x alpha_y alpha_z``, and per-contact info."""
    shape = st["x"].shape
    force = [np.zeros(shape) for _ in range(3)]
    torque = [np.zeros(shape) for _ in range(3)]
    info = []
    for n, c in enumerate(model.contacts):
        k = kinematics3d(model, c, st, c.reach)
        if not (np.asarray(k.overlap) >= c.reach).any():
            info.append((k, NO_CONTACT, ZERO3, ZERO3))
            continue
        nf = normal_forces(c, k, bonded[n])
        fn = nf.elastic + nf.damping
        ft = tangential(n, c, k, nf) if c.friction else ZERO3
        tr = ZERO3
        if c.rolling is not None:
            raw = rolling(n, c, k, nf) if rolling is not None else unstacked(
                c.rolling.torque(stacked(k.relative_omega), nf.cap, c.pair,
                                 c.pair.rolling_friction, vector=True))
            tr = tuple(np.where(nf.touching, t, 0.0) for t in raw)
        f = tuple(fn * nk + fk for nk, fk in zip(k.normal, ft))
        n_x_ft = cross(k.normal, ft)
        i = c.first
        for a in range(3):
            force[a][i] += f[a]
            torque[a][i] += -k.lever_first * n_x_ft[a] + tr[a]
        if c.second >= 0:
            j = c.second
            for a in range(3):
                force[a][j] -= f[a]
                torque[a][j] += -k.lever_second * n_x_ft[a] - tr[a]
        info.append((k, nf, ft, tr))
    m, inertia = model.mass_array, model.inertia_array
    acc = {"ax": force[0] / m, "ay": force[1] / m, "az": force[2] / m - model.gravity,
           "alpha_x": torque[0] / inertia, "alpha_y": torque[1] / inertia,
           "alpha_z": torque[2] / inertia}
    return acc, info
