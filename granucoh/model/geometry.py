"""Contact geometry, computed once per contact and evaluation, planar or 3-D.

For a contact of body 1 (a sphere) with body 2 (a sphere, or the wall z = 0
with its normal +z) it gives the unit normal n from body 2 to body 1, the
overlap delta (> 0 in contact), its rate d(delta)/dt (> 0 approaching), the
sliding velocity of the contact point in tangent coordinates, the lever arms
from each centre to the contact point, and the relative *rolling* angular
velocity (omega_1 - omega_2 with its twisting part about n removed, as LAMMPS
rolls with R* (omega_rel x n)).

The contact point lies at R_i - delta/2 from each sphere's centre and on the
wall plane, at z_1 = R_1 - delta from body 1's centre. A point at offset d
from a centre moves with omega x d, so the contact point's relative velocity
is v_1 - v_2 + omega_1 x (-l_1 n) - omega_2 x (l_2 n).
"""

from __future__ import annotations

import numpy as np

from .vectors import Space

__all__ = ["Geometry", "sphere_sphere", "sphere_wall", "sphere_sphere_overlap",
           "sphere_wall_overlap", "WALL_NORMAL"]

#: The wall's outward normal, in the last position axis (z), per space.
WALL_NORMAL = {"planar": (0.0, 1.0), "spatial": (0.0, 0.0, 1.0)}


class Geometry:
    """Geometry of one contact over the batch (arrays or floats).

    ``skipped`` is True when the broad phase found no member of the batch within
    reach of the contact: only ``overlap`` is then set.
    """

    __slots__ = ("normal", "overlap", "_rate", "sliding", "lever_first", "lever_second",
                 "rolling", "normal_rate", "skipped", "_relative", "_space", "fixed")

    def __init__(self, overlap, normal=None, rate=None, sliding=None, lever_first=None,
                 lever_second=None, rolling=None, normal_rate=None, skipped=False,
                 relative=None, space=None, fixed=False):
        self.overlap = overlap
        self.normal = normal
        #: the tangent plane never turns (a wall): a spring in it needs no transport
        self.fixed = fixed
        self._rate = rate
        self._relative, self._space = relative, space
        self.sliding = sliding
        self.lever_first = lever_first
        self.lever_second = lever_second
        self.rolling = rolling
        self.normal_rate = normal_rate
        self.skipped = skipped

    @property
    def rate(self):
        """d(overlap)/dt (m/s), > 0 approaching: -(v_1 - v_2) . n, computed when first asked."""
        if self._rate is None and self._relative is not None:
            self._rate = -self._space.dot(self._relative, self.normal)
        return self._rate


class _LastAxis:
    """The dot product with the wall normal +z, for the lazy overlap rate: -(v . n) = -v_z."""

    @staticmethod
    def dot(rel, normal):
        return rel[0]


def sphere_sphere_overlap(space: Space, first, second):
    """The overlap (m) of two spheres (``first``, ``second`` as for :func:`sphere_sphere`)
    and their centre separation (vector, length): what the broad phase needs."""
    p1, _, _, r1 = first
    p2, _, _, r2 = second
    d = space.sub(p1, p2) if p2 is not None else p1
    dist = np.sqrt(space.dot(d, d))
    return r1 + r2 - dist, d, dist


def sphere_wall_overlap(space: Space, first):
    """The overlap (m) of a sphere with the wall z = 0: its radius less its height."""
    return first[3] - first[0][-1]


def sphere_sphere(space: Space, first, second, reach=None, normal_rate=False) -> Geometry:
    """Two spheres; ``first`` and ``second`` are (position, velocity, spin, radius).

    A fixed second body has velocity and spin ``None`` (and position ``None`` at
    the origin), which saves the operations on zeros. With ``reach`` (m), a pair no batch
    member has within reach is returned ``skipped`` (the broad phase).
    """
    _, v1, w1, r1 = first
    _, v2, w2, r2 = second
    delta, d, dist = sphere_sphere_overlap(space, first, second)
    if reach is not None and not np.any(delta >= reach):
        return Geometry(delta, skipped=True)
    n = tuple(x / dist for x in d)
    half = 0.5 * delta
    l1, l2 = r1 - half, r2 - half
    rel = space.sub(v1, v2) if v2 is not None else v1
    sliding = space.add(space.tangent(rel, n), space.spin_slide(l1, w1, n))
    wrel = w1
    if w2 is not None:
        sliding = space.add(sliding, space.spin_slide(l2, w2, n))
        wrel = space.sub(w1, w2)
    n_dot = None
    if normal_rate:  # dn/dt = (v_rel - (v_rel . n) n) / |d|, for the 3-D spring transport
        n_dot = space.scale(1.0 / dist, space.sub(rel, space.scale(space.dot(rel, n), n)))
    return Geometry(delta, n, None, sliding, l1, l2, space.rolling_part(wrel, n), n_dot,
                    relative=rel, space=space)


def sphere_wall(space: Space, first, reach=None, normal_rate=False) -> Geometry:
    """A sphere and the wall z = 0 (normal +z); ``first`` is (position, velocity, spin, radius)."""
    p1, v1, w1, r1 = first
    height = p1[-1]
    delta = sphere_wall_overlap(space, first)
    if reach is not None and not np.any(delta >= reach):
        return Geometry(delta, skipped=True)
    n = WALL_NORMAL[space.name]
    sliding = space.add(space.wall_tangent(v1), space.spin_slide(height, w1, n))
    n_dot = space.scale(0.0, n) if normal_rate else None
    return Geometry(delta, n, None, sliding, height, 0.0, space.rolling_part(w1, n), n_dot,
                    relative=(v1[-1],), space=_LastAxis, fixed=True)
