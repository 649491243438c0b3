"""Constraint torques of constraint-style rolling laws (CDT), solved coupled.

A constraint rolling law holds its contact from rolling with whatever torque
that takes, up to a limit (Eq. 6's mu_r R* |F_n|), and rolls against the
limit beyond it. Contacts that share a body (the API–carrier and the
carrier–wall contact share the carrier) are coupled: each torque changes the
others' relative angular accelerations. The torques T_c solve

    r_c + sum_c' A_cc' T_c' = target_c,   |T_c| <= limit_c       (a box LCP)

for every constraint contact c at once, where r_c is the rolling part of
alpha_first - alpha_second at c from every other torque and
A_cc' = sum over the free bodies b shared by c and c' of s_c(b) s_c'(b) / I_b
(s = +1 for a contact's first body, -1 for its second). ``target`` is
-omega_rel / dt in the fixed-step integrator (the relative rotation stops at
the next evaluation: stick detection) and 0 for the locked contacts of the
event-driven integrator (no limit there: the unlock event fires when |T_c|
reaches it).

How it is solved (:class:`Plan`, built once per set of contacts):

* one contact: exactly, T = clamp((target - r) / A).
* planar, several contacts: the unconstrained solution T = A^-1 (target - r)
  (A is constant over a run), clamped, then projected Gauss–Seidel sweeps in
  order of decreasing inertia; for two contacts one sweep is exact (a sweep
  started from the clamped unconstrained solution fixes whichever clamps),
  for more they run until no torque changes by more than 1e-13 of its limit.
* 3-D: projected Gauss–Seidel over the bodies (each contact's torque kept in
  its rolling plane), until converged to the same tolerance.

``limiter`` and ``bare`` are the fixed-step integrator's alternatives
(first-order regularisation, and the law as written), per contact.
"""

from __future__ import annotations

import numpy as np

from ..errors import NumericalError

__all__ = ["Plan", "solve", "limiter", "bare", "TREATMENTS"]

TREATMENTS = ("stick", "limiter", "bare")
MAX_SWEEPS = 200
TOLERANCE = 1e-13


class Plan:
    """The fixed structure of a coupled solve: bodies, inverse inertias, A and its inverse.

    ``members``: for each contact, (first slot, second slot or None, 1/I_first,
    1/I_second or 0), the inverse inertias as arrays of the batch shape or floats.
    """

    def __init__(self, members, planar: bool):
        order = sorted(range(len(members)), key=lambda k: order_key(*members[k][2:]))
        self.order = order
        self.members = members
        self.planar = planar
        n = len(members)
        self.a = [[self._coupling(members[c], members[d]) for d in range(n)] for c in range(n)]
        self.inv_diag = [1.0 / self.a[c][c] for c in range(n)]
        self.k = self._inverse() if planar and n > 1 else None

    @staticmethod
    def _coupling(c, d):
        """A_cd: how T_d changes the relative angular acceleration at c (1/(kg m^2))."""
        total = 0.0
        for body_c, sign_c, inv in ((c[0], 1.0, c[2]), (c[1], -1.0, c[3])):
            if body_c is None:
                continue
            for body_d, sign_d in ((d[0], 1.0), (d[1], -1.0)):
                if body_d == body_c:
                    total = total + sign_c * sign_d * inv
        return total

    def _inverse(self):
        n = len(self.members)
        if n == 2:
            (a, b), (c, d) = self.a
            det = a * d - b * c
            return [[d / det, -b / det], [-c / det, a / det]]
        mat = np.stack([np.stack(np.broadcast_arrays(*row), axis=-1) for row in self.a],
                       axis=-2)
        inv = np.linalg.inv(mat)
        return [[inv[..., i, j] for j in range(n)] for i in range(n)]


def order_key(inv_first, inv_second) -> float:
    """A contact's place in the sweeps: by decreasing inertia 1/(1/I_first + 1/I_second)
    (its smallest over the batch), the heavier first."""
    return -float(np.min(1.0 / (inv_first + inv_second)))


def _clamp(x, limit):
    return np.minimum(np.maximum(x, -limit), limit)


def _solve_planar(plan: Plan, relative, targets, limits, clamp: bool):
    """The planar solve in matrix form; returns one torque (array) per contact."""
    n = len(plan.members)
    need = [t - r for t, r in zip(targets, relative)]
    if n == 1:
        torque = need[0] * plan.inv_diag[0]
        return [_clamp(torque, limits[0]) if clamp else torque]
    k = plan.k
    if n == 2:
        torques = [k[0][0] * need[0] + k[0][1] * need[1], k[1][0] * need[0] + k[1][1] * need[1]]
    else:
        torques = [sum(k[c][d] * need[d] for d in range(n)) for c in range(n)]
    if not clamp:
        return torques  # exact
    low = [-lim for lim in limits]
    if n == 2:  # clamped, then one sweep from the heavier contact: exact for two
        t = [np.minimum(np.maximum(x, lo), lim) for x, lo, lim in zip(torques, low, limits)]
        a, inv = plan.a, plan.inv_diag
        for c in plan.order:
            d = 1 - c
            t[c] = np.minimum(np.maximum((need[c] - a[c][d] * t[d]) * inv[c], low[c]),
                              limits[c])
        return t
    torques = [np.minimum(np.maximum(t, lo), lim) for t, lo, lim in zip(torques, low, limits)]
    for _ in range(MAX_SWEEPS):  # three or more contacts: sweep to convergence
        change = 0.0
        for c in plan.order:
            others = sum(plan.a[c][d] * torques[d] for d in range(n) if d != c)
            new = np.minimum(np.maximum((need[c] - others) * plan.inv_diag[c], low[c]),
                             limits[c])
            change = max(change, float(np.max(np.abs(new - torques[c]) - TOLERANCE * limits[c])))
            torques[c] = new
        if change <= 0.0:
            return torques
    raise _not_converged(n)


def _solve_spatial(space, plan: Plan, alpha, normals, targets, limits, clamp: bool):
    """Projected Gauss–Seidel over the bodies (3-D); alpha updated in place; torques returned."""
    n = len(plan.members)
    torques = [tuple(0.0 * t for t in targets[c]) for c in range(n)]
    for sweep in range(MAX_SWEEPS):
        change = 0.0
        for c in plan.order:
            first, second, inv1, inv2 = plan.members[c]
            rel = tuple(alpha[first, k] - (alpha[second, k] if second is not None else 0.0)
                        for k in range(alpha.shape[1]))
            need = space.sub(targets[c], space.rolling_part(rel, normals[c]))
            new = space.add(torques[c], space.scale(plan.inv_diag[c], need))
            if clamp:
                new = space.clamp(new, limits[c])
            diff = space.sub(new, torques[c])
            for k, d in enumerate(diff):
                alpha[first, k] += d * inv1
                if second is not None:
                    alpha[second, k] -= d * inv2
            torques[c] = new
            scale = limits[c] if clamp else np.maximum(space.norm(new), 1e-300)
            change = max(change, float(np.max(space.norm(diff) - TOLERANCE * scale)))
        if n == 1 or (sweep > 0 and change <= 0.0):
            return torques
    raise _not_converged(n)


def _not_converged(n):
    return NumericalError(f"the coupled rolling-constraint torques of {n} contacts did not "
                          f"converge in {MAX_SWEEPS} sweeps")


def solve(space, plan: Plan, alpha, normals, relative, targets, limits, clamp: bool = True):
    """The constraint torques (one angular vector per contact), applied to ``alpha`` in place.

    ``relative`` (planar only): the rolling part of alpha_first - alpha_second at each
    contact before the constraint torques; ``targets`` what it must become; ``limits``
    the torque limits (ignored with ``clamp=False``).
    """
    if not plan.planar:
        return _solve_spatial(space, plan, alpha, normals, targets, limits, clamp)
    torques = _solve_planar(plan, [r[0] for r in relative], [t[0] for t in targets],
                            limits, clamp)
    for (first, second, inv1, inv2), t in zip(plan.members, torques):
        alpha[first, 0] += t * inv1
        if second is not None:
            alpha[second, 0] -= t * inv2
    return [(t,) for t in torques]


def limiter(space, omega, limit, inv_sum, dt):
    """|T| <= I_eff |omega_rel| / dt: at most the torque that stops the rotation in one step."""
    unit, size = space.unit(omega)
    return space.scale(-np.minimum(limit, size / (inv_sum * dt)), unit)


def bare(space, omega, limit):
    """The law as written: the limit against the direction of rotation (chatters)."""
    unit, _ = space.unit(omega)
    return space.scale(-limit, unit)

