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

How it is solved, for the n contacts pending at an evaluation:

* one contact: exactly, T = clamp((target - r) / A).
* planar, several contacts: the unconstrained solution T = A^-1 (target - r)
  (the 2 x 2 inverse in closed form, Gaussian elimination beyond), clamped, then
  projected Gauss–Seidel sweeps in order of decreasing inertia; for two contacts one
  sweep is exact (a sweep started from the clamped unconstrained solution fixes
  whichever clamps), for more they run until no torque changes by more than 1e-13 of
  its limit.
* 3-D: projected Gauss–Seidel over the bodies (each contact's torque kept in
  its rolling plane), until converged to the same tolerance.

The functions below are written once for both paths: the NumPy path calls them with
lists of batch arrays (every member at once), the compiled path (numba) with one
member's small arrays (:mod:`granucoh.jit.kernels`). They index containers only
(``x[c]``, ``a[c][d]``, ``alpha[b, k]``) and use NumPy's element-wise functions.
``limiter`` and ``bare`` are the fixed-step integrator's alternatives (first-order
regularisation, and the law as written), per contact.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import NumericalError

__all__ = ["coupling", "order", "solve", "limiter", "bare", "order_key", "TREATMENTS",
           "not_converged"]

TREATMENTS = ("stick", "limiter", "bare")
MAX_SWEEPS = 200
TOLERANCE = 1e-13


def order_key(inv_first, inv_second) -> float:
    """A contact's place in the sweeps: by decreasing inertia 1/(1/I_first + 1/I_second)
    (its smallest over the batch), the heavier first."""
    return -float(np.min(1.0 / (inv_first + inv_second)))


def coupling(first, second, inv, out) -> None:
    """A into ``out[c][d]``: how the torque at contact d changes the relative angular
    acceleration at c. ``first[c]``, ``second[c]``: the contact's free bodies (-1 for a
    fixed one); ``inv[b]``: body b's inverse moment of inertia."""
    n = len(first)
    for c in range(n):
        for d in range(n):
            total = 0.0
            for side in range(2):
                body = first[c] if side == 0 else second[c]
                if body < 0:
                    continue
                sign = 1.0 if side == 0 else -1.0
                if first[d] == body:
                    total = total + sign * 1.0 * inv[body]
                if second[d] == body:
                    total = total + sign * -1.0 * inv[body]
            out[c][d] = total


def order(pending, n, key, out) -> None:
    """``out[:n]``: the places 0..n-1 of the pending contacts by increasing ``key`` (a
    stable insertion sort: the heavier contact first)."""
    for x in range(n):
        out[x] = x
    for x in range(1, n):
        moving = out[x]
        y = x - 1
        while y >= 0 and key[pending[out[y]]] > key[pending[moving]]:
            out[y + 1] = out[y]
            y -= 1
        out[y + 1] = moving


def largest(x) -> float:
    """The largest value of a batch (a number: itself; the compiled path's is that)."""
    return float(np.max(x))


def _clamp(x, limit):
    return np.minimum(np.maximum(x, -limit), limit)


def _unconstrained(n, a, need, t, work, rhs) -> None:
    """t = A^-1 need: the 1 x 1 and 2 x 2 inverses in closed form, Gaussian elimination for
    more (A is symmetric positive definite: no pivoting)."""
    if n == 1:
        t[0] = need[0] * (1.0 / a[0][0])
        return
    if n == 2:
        det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
        t[0] = a[1][1] / det * need[0] + -a[0][1] / det * need[1]
        t[1] = -a[1][0] / det * need[0] + a[0][0] / det * need[1]
        return
    for r in range(n):
        rhs[r] = need[r]
        for q in range(n):
            work[r][q] = a[r][q]
    for r in range(n):
        for below in range(r + 1, n):
            f = work[below][r] / work[r][r]
            for q in range(r, n):
                work[below][q] = work[below][q] - f * work[r][q]
            rhs[below] = rhs[below] - f * rhs[r]
    for r in range(n - 1, -1, -1):
        s = rhs[r]
        for q in range(r + 1, n):
            s = s - work[r][q] * t[q]
        t[r] = s / work[r][r]


def _planar(n, a, need, limits, t, places, clamp, work, rhs, sweeps=MAX_SWEEPS) -> bool:
    """The planar solve into ``t``: unconstrained, clamped, then the sweeps (False where
    ``sweeps`` of them do not converge)."""
    _unconstrained(n, a, need, t, work, rhs)
    if not clamp:
        return True
    for x in range(n):
        t[x] = _clamp(t[x], limits[x])
    if n == 1:
        return True
    for sweep in range(sweeps):
        change = -1.0
        for q in range(n):
            c = places[q]
            others = 0.0
            for d in range(n):
                if d != c:
                    others = others + a[c][d] * t[d]
            new = _clamp((need[c] - others) * (1.0 / a[c][c]), limits[c])
            change = max(change, largest(np.abs(new - t[c]) - TOLERANCE * limits[c]))
            t[c] = new
        if n == 2 or change <= 0.0:
            return True
    return False


def _spatial(n, pending, first, second, inv, a_full, alpha, rolling, normals, limits, target,
             clamp, places, t, sweeps=MAX_SWEEPS) -> bool:
    """Projected Gauss–Seidel over the bodies (3-D) into ``t[x][k]``; alpha updated (False
    where ``sweeps`` sweeps do not converge)."""
    for x in range(n):
        for k in range(3):
            t[x][k] = 0.0 * limits[pending[x]]
    for sweep in range(sweeps):
        change = -1.0
        for q in range(n):
            x = places[q]
            c = pending[x]
            i, j = first[c], second[c]
            rel0 = alpha[i, 0] - alpha[j, 0] if j >= 0 else alpha[i, 0] - 0.0
            rel1 = alpha[i, 1] - alpha[j, 1] if j >= 0 else alpha[i, 1] - 0.0
            rel2 = alpha[i, 2] - alpha[j, 2] if j >= 0 else alpha[i, 2] - 0.0
            nrm = normals[c]
            rn = rel0 * nrm[0] + rel1 * nrm[1] + rel2 * nrm[2]
            inv_diag = 1.0 / a_full[c][c]
            w = rolling[c]
            x0 = t[x][0] + inv_diag * (target * w[0] - (rel0 - rn * nrm[0]))
            x1 = t[x][1] + inv_diag * (target * w[1] - (rel1 - rn * nrm[1]))
            x2 = t[x][2] + inv_diag * (target * w[2] - (rel2 - rn * nrm[2]))
            size = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
            scale = limits[c] if clamp else np.maximum(size, 1e-300)
            if clamp:
                shrink = np.minimum(1.0, limits[c] / np.maximum(size, 1e-300))
                x0, x1, x2 = shrink * x0, shrink * x1, shrink * x2
            s0, s1, s2 = x0 - t[x][0], x1 - t[x][1], x2 - t[x][2]
            _apply(i, j, inv, alpha, 0, s0)
            _apply(i, j, inv, alpha, 1, s1)
            _apply(i, j, inv, alpha, 2, s2)
            t[x][0], t[x][1], t[x][2] = x0, x1, x2
            diff = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2) - TOLERANCE * scale
            change = max(change, largest(diff))
        if n == 1 or (sweep > 0 and change <= 0.0):
            return True
    return False


def _apply(i, j, inv, alpha, k, torque) -> None:
    """A torque on contact (i, j): +T on its first body, -T on its second, as alpha."""
    alpha[i, k] = alpha[i, k] + torque * inv[i]
    if j >= 0:
        alpha[j, k] = alpha[j, k] - torque * inv[j]


def work_shapes(n: int) -> tuple:
    """The shapes of :func:`solve`'s ``work`` for ``n`` contacts: (torques, A, need, limits,
    t, scratch, rhs)."""
    return ((n, 3), (n, n), (n,), (n,), (n,), (n, n), (n,))


def solve(planar, n, pending, places, first, second, inv, a_full, alpha, rolling, normals,
          limits, target, clamp, work, sweeps=MAX_SWEEPS) -> bool:
    """The constraint torques of the ``n`` pending contacts (``pending[x]`` their indices,
    ``places`` their order in the sweeps: :func:`order`), applied to ``alpha`` (free body,
    component) in place; the torques into ``work[0]`` (``[x][k]``). ``rolling[c]``: the
    rolling part of omega_rel of contact c; ``normals[c]`` its normal (3-D); ``target``:
    -1/dt (stick) or 0 (the event-driven lock). False where ``sweeps`` sweeps do not
    converge (the compiled path tries a few in line first, then all of them).
    ``work``: (torques, A, need, limits, t, scratch, rhs), of :func:`work_shapes` for at
    least n."""
    torques, a, need, lim, t, scratch, rhs = work
    if not planar:
        return _spatial(n, pending, first, second, inv, a_full, alpha, rolling, normals,
                        limits, target, clamp, places, torques, sweeps)
    for x in range(n):
        c = pending[x]
        i, j = first[c], second[c]
        rel = alpha[i, 0] - alpha[j, 0] if j >= 0 else alpha[i, 0]
        need[x] = target * rolling[c][0] - rel
        lim[x] = limits[c]
        for y in range(n):
            a[x][y] = a_full[c][pending[y]]
    ok = _planar(n, a, need, lim, t, places, clamp, scratch, rhs, sweeps)
    for x in range(n):
        c = pending[x]
        torques[x][0] = t[x]
        _apply(first[c], second[c], inv, alpha, 0, t[x])
    return ok


def not_converged(n) -> NumericalError:
    return NumericalError(f"the coupled rolling-constraint torques of {n} contacts did not "
                          f"converge in {MAX_SWEEPS} sweeps")


def limiter(space, omega, limit, inv_sum, dt):
    """|T| <= I_eff |omega_rel| / dt: at most the torque that stops the rotation in one step."""
    unit, size = space.unit(omega)
    return space.scale(-np.minimum(limit, size / (inv_sum * dt)), unit)


def bare(space, omega, limit):
    """The law as written: the limit against the direction of rotation (chatters)."""
    unit, _ = space.unit(omega)
    return space.scale(-limit, unit)
