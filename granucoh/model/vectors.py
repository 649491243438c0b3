"""The small vector algebra of the two spaces a scene can live in.

A vector is a tuple of component arrays, each of the batch shape, so that one
component operation is one NumPy call over the whole batch:

``Planar`` (x–z plane, rotations about y)
    positions and forces ``(x, z)``; angular quantities ``(w_y,)``; a tangent
    vector is one coordinate along t = n rotated by +90 deg, t = (-n_z, n_x).
``Spatial`` (full 3-D)
    positions and forces ``(x, y, z)``; angular quantities ``(w_x, w_y, w_z)``;
    a tangent vector is a 3-vector perpendicular to n.

Planar is exactly the y = 0 slice of Spatial: omega_y about +y moves a point at
offset d = (d_x, d_z) with omega_y (d_z, -d_x), and a force F there exerts the
torque d_z F_x - d_x F_z about +y (``tests/test_vectors.py`` holds the two to
the same numbers). The contact model is written once against this interface.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Space", "PLANAR", "SPATIAL", "space"]


def _dot(a, b):
    out = a[0] * b[0]
    for x, y in zip(a[1:], b[1:]):
        out = out + x * y
    return out


class Space:
    """Vector operations of one space; see the module notes for the conventions."""

    name: str
    axes: tuple[str, ...]  # names of the position components
    rot_axes: tuple[str, ...]  # names of the angular components
    dim: int
    rdim: int
    tdim: int

    # --- generic component algebra (any tuple length) ----------------------
    @staticmethod
    def dot(a, b):
        return _dot(a, b)

    @staticmethod
    def norm(a):
        if len(a) == 1:
            return np.abs(a[0])
        return np.sqrt(_dot(a, a))

    # unrolled for the 1, 2 and 3 components granucoh uses: a tuple from a generator costs
    # more than the NumPy operation itself at small batch sizes
    @staticmethod
    def scale(s, a):
        n = len(a)
        if n == 1:
            return (s * a[0],)
        if n == 2:
            return (s * a[0], s * a[1])
        if n == 3:
            return (s * a[0], s * a[1], s * a[2])
        return tuple(s * x for x in a)

    @staticmethod
    def add(a, b):
        n = len(a)
        if n == 1:
            return (a[0] + b[0],)
        if n == 2:
            return (a[0] + b[0], a[1] + b[1])
        if n == 3:
            return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
        return tuple(x + y for x, y in zip(a, b))

    @staticmethod
    def sub(a, b):
        n = len(a)
        if n == 1:
            return (a[0] - b[0],)
        if n == 2:
            return (a[0] - b[0], a[1] - b[1])
        if n == 3:
            return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
        return tuple(x - y for x, y in zip(a, b))

    @staticmethod
    def where(mask, a, other=0.0):
        return tuple(np.where(mask, x, other) for x in a)

    def zeros(self, n: int, shape):
        return tuple(np.zeros(shape) for _ in range(n))

    def unit(self, a):
        """a / |a|, and zero where |a| = 0."""
        size = self.norm(a)
        safe = np.where(size > 0, size, 1.0)
        return tuple(np.where(size > 0, x / safe, 0.0) for x in a), size

    # --- space-specific ----------------------------------------------------------
    def spin_cross(self, w, d):
        """omega x d: velocity of a point at offset d of a body spinning at omega."""
        raise NotImplementedError

    def torque(self, d, f):
        """d x F: torque of a force F applied at offset d."""
        raise NotImplementedError

    def tangent(self, v, n):
        """Tangential part of v in the tangent plane of n (tangent coordinates)."""
        raise NotImplementedError

    def from_tangent(self, t, n):
        """A tangent vector as a full vector."""
        raise NotImplementedError

    def transport(self, xi, n):
        """A tangential spring carried into the tangent plane of n, keeping its length
        (n None: a plane that does not turn, where the spring already lies)."""
        raise NotImplementedError

    def rolling_part(self, w, n):
        """The part of a relative angular velocity that rolls (twisting about n removed)."""
        raise NotImplementedError

    def spin_tangent(self, w, n):
        """Tangent coordinates of omega x n."""
        raise NotImplementedError

    def spin_slide(self, lever, w, n):
        """Sliding the spin w adds at the contact point at offset -lever n: -lever (w x n)."""
        return self.scale(-lever, self.spin_tangent(w, n))

    def contact_force(self, fn, ft, n):
        """The force fn n + ft (tangent coordinates) as a full vector."""
        return self.add(self.scale(fn, n), self.from_tangent(ft, n))

    def wall_tangent(self, v):
        """tangent(v, e_z): the tangential part of v on the wall z = 0."""
        raise NotImplementedError

    def wall_force(self, fn, ft):
        """contact_force(fn, ft, e_z), the force of the wall z = 0."""
        raise NotImplementedError

    def clamp(self, vec, limit):
        """vec shrunk to length <= limit (same direction)."""
        size = self.norm(vec)
        return self.scale(np.minimum(1.0, limit / np.maximum(size, 1e-300)), vec)

    def tangent_torque(self, lever, n, ft):
        """Torque on a body of the tangential force ft acting at offset -lever n."""
        raise NotImplementedError

    def to_spatial(self, vec, kind: str):
        """Three components of a position-like (``"vector"``) or angular vector."""
        raise NotImplementedError


class _Planar(Space):
    name = "planar"
    axes = ("x", "z")
    rot_axes = ("y",)
    dim, rdim, tdim = 2, 1, 1

    def spin_cross(self, w, d):
        return (w[0] * d[1], -w[0] * d[0])

    def torque(self, d, f):
        return (d[1] * f[0] - d[0] * f[1],)

    def tangent(self, v, n):
        return (v[1] * n[0] - v[0] * n[1],)  # v . t with t = (-n_z, n_x)

    def from_tangent(self, t, n):
        return (-t[0] * n[1], t[0] * n[0])

    def transport(self, xi, n):
        return xi  # one coordinate along t, which turns with n

    def rolling_part(self, w, n):
        return w  # rotation about y is always rolling in the x-z plane

    def spin_tangent(self, w, n):
        return (-w[0],)  # (omega_y y x n) . t = -omega_y for any n in the plane

    def spin_slide(self, lever, w, n):
        return (lever * w[0],)

    def contact_force(self, fn, ft, n):
        return (fn * n[0] - ft[0] * n[1], fn * n[1] + ft[0] * n[0])

    def wall_tangent(self, v):
        return (-v[0],)  # t = (-1, 0) on the wall

    def wall_force(self, fn, ft):
        return (-ft[0], fn)

    def clamp(self, vec, limit):
        return (np.minimum(np.maximum(vec[0], -limit), limit),)

    def tangent_torque(self, lever, n, ft):
        # (-l n) x (ft t) = l ft about +y, since n x t = -y in the x-z plane
        return (lever * ft[0],)

    def to_spatial(self, vec, kind):
        if kind == "vector":
            return (vec[0], np.zeros_like(vec[0]), vec[1])
        return (np.zeros_like(vec[0]), vec[0], np.zeros_like(vec[0]))


class _Spatial(Space):
    name = "spatial"
    axes = ("x", "y", "z")
    rot_axes = ("x", "y", "z")
    dim, rdim, tdim = 3, 3, 3

    @staticmethod
    def _cross(a, b):
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0])

    def spin_cross(self, w, d):
        return self._cross(w, d)

    def torque(self, d, f):
        return self._cross(d, f)

    def tangent(self, v, n):
        vn = _dot(v, n)
        return tuple(a - vn * b for a, b in zip(v, n))

    def from_tangent(self, t, n):
        return t

    def transport(self, xi, n):
        if n is None:
            return xi
        # project onto the new tangent plane and restore the length (LIGGGHTS/LAMMPS)
        along = _dot(xi, n)
        proj = tuple(a - along * b for a, b in zip(xi, n))
        size, psize = np.sqrt(_dot(xi, xi)), np.sqrt(_dot(proj, proj))
        scale = np.where(psize > 0, size / np.where(psize > 0, psize, 1.0), 0.0)
        return tuple(p * scale for p in proj)

    def rolling_part(self, w, n):
        # LAMMPS rolling uses R* (omega_rel x n): the twisting part along n does not roll
        wn = _dot(w, n)
        return tuple(a - wn * b for a, b in zip(w, n))

    def spin_tangent(self, w, n):
        return self._cross(w, n)  # already perpendicular to n

    def wall_tangent(self, v):
        return (v[0], v[1], 0.0 * v[2])

    def wall_force(self, fn, ft):
        return (ft[0], ft[1], fn + ft[2])

    def tangent_torque(self, lever, n, ft):
        c = self._cross(n, ft)
        return tuple(-lever * x for x in c)

    def to_spatial(self, vec, kind):
        return vec


PLANAR = _Planar()
SPATIAL = _Spatial()


def space(planar: bool) -> Space:
    return PLANAR if planar else SPATIAL
