"""The compiled right-hand side of the event-driven integrator (numba).

:meth:`granucoh.model.system.System.rates` in one segment's fixed modes, for one
scene, transcribed like :mod:`granucoh.integrators._kernel` (whose geometry, normal
force and layout it shares): the time derivative of the integrated state y, every
contact's overlap, and the switch values the segment's events watch. The mode
logic itself (starting, ending and switching contacts) stays on the NumPy objects;
this serves the calls that dominate: the right-hand side and the event values
(``tests/test_compiled.py`` holds both to ``System.rates``).

Modes, ``modes[contact]``: active, bonded, slipping, locked (ints) and the rolling
direction (three floats after them). Switch values, ``switches[contact]``:
slip_start, slip_end, lock, turn, unlock (NaN where the contact has no such switch
in its mode).
"""

from __future__ import annotations

import math

import numpy as np

from . import _kernel as K
from ._kernel import (ACTIVE, BETA, DAMPED, DELTA, FIRST, FN, FRICTION, FT0, G_STAR, KIND,
                      KIND_FIXED, KIND_FREE, KIND_WALL, LIMIT, M_STAR, MU_R, MU_S, N0, N1, N2,
                      RATE, RL0, ROLL, ROLL_ELASTIC, SECOND, SL0, SQRT_5_6, TQ0, _jit, _leaf)

M_ACTIVE, M_BONDED, M_SLIPPING, M_LOCKED, M_DIR = 0, 1, 2, 3, 4
N_MODES = 7
SLIP_START, SLIP_END, LOCK, TURN, UNLOCK = 0, 1, 2, 3, 4
N_SWITCHES = 5


@_leaf
def _normal_rate(c, i, j, kind, pos, vel, dim, res, ndot):
    """3-D: dn/dt = (v_rel - (v_rel . n) n) / |d| of a sphere pair (zero on the wall)."""
    for k in range(3):
        ndot[c, k] = 0.0
    if dim == 2 or kind == KIND_WALL:
        return
    fixed = kind == KIND_FIXED
    dist = res[c, K.DIST]  # |d| of the geometry
    r0 = vel[i, 0] if fixed else vel[i, 0] - vel[j, 0]
    r1 = vel[i, 1] if fixed else vel[i, 1] - vel[j, 1]
    r2 = vel[i, 2] if fixed else vel[i, 2] - vel[j, 2]
    rn = r0 * res[c, N0] + r1 * res[c, N1] + r2 * res[c, N2]
    for k in range(3):
        rel = r0 if k == 0 else r1 if k == 1 else r2
        ndot[c, k] = 1.0 / dist * (rel - rn * res[c, N0 + k])


@_leaf
def _cap_over_stiffness(c, ci, p, d, rate, bonded):
    """mu_s |F_cap| / S_t at overlap d (the sliding spring's length)."""
    radius, net, damping, cap, elastic, _ = K._normal(d, rate, bonded, ci, p, c)
    return p[c, MU_S] * cap / (8.0 * p[c, G_STAR] * radius)


@_leaf
def _limit_rate(c, ci, p, d, rate, bonded):
    """ContactModel._limit_rate of the Coulomb limit: a central difference in overlap."""
    if d <= 0.0:
        return 0.0
    h = 1e-6 * d
    up = _cap_over_stiffness(c, ci, p, d + h, rate, bonded)
    down = _cap_over_stiffness(c, ci, p, d - h, rate, bonded)
    return (up - down) / (2.0 * h) * rate


@_leaf
def _tangential_rate(c, ci, p, res, spring, dspring, ndot, radius, cap, bonded, slipping,
                     dim, sw):
    """ContactModel._tangential_rate with MindlinSpring.rate: force, d spring/dt, switch."""
    k = 8.0 * p[c, G_STAR] * radius
    eta = 0.0
    if ci[c, DAMPED] == 1:
        eta = 2.0 * SQRT_5_6 * p[c, BETA] * math.sqrt(k * p[c, M_STAR])
    limit = p[c, MU_S] * cap
    tdim = 1 if dim == 2 else 3
    size = abs(spring[0]) if tdim == 1 else math.sqrt(
        spring[0] * spring[0] + spring[1] * spring[1] + spring[2] * spring[2])
    if slipping:
        lrate = _limit_rate(c, ci, p, res[c, DELTA], res[c, RATE], bonded)
        along = 0.0
        for q in range(tdim):
            unit = spring[q] / size if size > 0 else 0.0
            along = along + res[c, SL0 + q] * unit if q > 0 else res[c, SL0] * unit
        sw[SLIP_END] = along - lrate
        for q in range(tdim):
            unit = spring[q] / size if size > 0 else 0.0
            res[c, FT0 + q] = -limit * unit
            dspring[q] = lrate * unit + (res[c, SL0 + q] - along * unit)
    else:
        sw[SLIP_START] = k * size - limit
        for q in range(tdim):
            res[c, FT0 + q] = -k * spring[q] - eta * res[c, SL0 + q]
            dspring[q] = res[c, SL0 + q]
    if dim == 3:  # carried with the tangent plane: - (xi . dn/dt) n
        sn = spring[0] * ndot[c, 0] + spring[1] * ndot[c, 1] + spring[2] * ndot[c, 2]
        for q in range(3):
            dspring[q] = dspring[q] - sn * res[c, N0 + q]


@_leaf
def _rolling_limit(c, res, modes, limit, dim, sw):
    """ContactModel._rolling_limit: the CDT limit against the rotation; lock and turn."""
    rdim = 1 if dim == 2 else 3
    size = abs(res[c, RL0]) if rdim == 1 else math.sqrt(
        res[c, RL0] * res[c, RL0] + res[c, RL0 + 1] * res[c, RL0 + 1]
        + res[c, RL0 + 2] * res[c, RL0 + 2])
    along = res[c, RL0] * modes[c, M_DIR]
    for k in range(1, rdim):
        along = along + res[c, RL0 + k] * modes[c, M_DIR + k]
    sw[LOCK] = along
    if rdim > 1:
        sw[TURN] = along - 0.5 * size
    own = along > 0.5 * size > 0
    for k in range(rdim):
        unit = res[c, RL0 + k] / size if size > 0 else 0.0
        res[c, TQ0 + k] = -limit * (unit if own else modes[c, M_DIR + k])


@_jit
def _contact_rates(c, ci, p, res, spring, dspring, ndot, modes, dim, sw):
    """ContactModel.rates in the contact's mode: forces, the spring's rate, the switches;
    True where a locked CDT contact waits for the coupled solve."""
    for q in range(N_SWITCHES):
        sw[q] = np.nan
    for q in range(3):
        res[c, FT0 + q] = 0.0
        res[c, TQ0 + q] = 0.0
        dspring[q] = 0.0
    bonded, active = modes[c, M_BONDED] == 1.0, modes[c, M_ACTIVE] == 1.0
    radius, net, damping, cap, elastic, _ = K._normal(res[c, DELTA], res[c, RATE], bonded,
                                                      ci, p, c)
    res[c, FN] = net + damping
    res[c, ACTIVE] = 1.0 if active else 0.0
    res[c, LIMIT] = 0.0
    if ci[c, FRICTION] == 1 and active:
        _tangential_rate(c, ci, p, res, spring, dspring, ndot, radius, cap, bonded,
                         modes[c, M_SLIPPING] == 1.0, dim, sw)
    if ci[c, ROLL] == 0 or not active:
        return False
    force = elastic if ci[c, ROLL_ELASTIC] == 1 else cap
    res[c, LIMIT] = p[c, MU_R] * p[c, K.R_STAR] * abs(force)
    if modes[c, M_LOCKED] == 1.0:
        return True
    _rolling_limit(c, res, modes, res[c, LIMIT], dim, sw)
    return False


@_jit
def _add_torque(c, ci, res, torque, rdim):
    """System._add_torque: a rolling torque on the first body, its reaction on the second."""
    i, j = ci[c, FIRST], ci[c, SECOND]
    for k in range(rdim):
        torque[i, k] += res[c, TQ0 + k]
        if ci[c, KIND] == KIND_FREE:
            torque[j, k] -= res[c, TQ0 + k]


@_jit
def _locked(pending, ci, res, key, inv_inertia, alpha, dim, ints, mat, vec, switches):
    """The locked CDT contacts: the coupled torques that hold them (target 0, no clamp), and
    their unlock switch |T| - limit (System.rates). False where it does not converge."""
    order = ints[1]
    K._order(pending, key, order)
    n = pending.shape[0]
    if dim == 3:
        ok = K.solve_spatial(pending, ci, res, order, inv_inertia, alpha, 0.0, False)
    else:
        K.planar_system(pending, ci, res, alpha, 0.0, mat, vec)
        K.unconstrained(n, mat[0], vec[0], vec[2], mat[1], vec[3])
        for x in range(n):
            res[pending[x], TQ0] = vec[2, x]
            K._apply(ci, pending[x], vec[2, x], inv_inertia, alpha, 0)
        ok = True
    for x in range(n):
        c = pending[x]
        size = abs(res[c, TQ0]) if dim == 2 else math.sqrt(
            res[c, TQ0] * res[c, TQ0] + res[c, TQ0 + 1] * res[c, TQ0 + 1]
            + res[c, TQ0 + 2] * res[c, TQ0 + 2])
        switches[c, UNLOCK] = size - res[c, LIMIT]
    return ok


@_jit
def _unpack(y, x0, dim, pos, vel, spin):
    """The state of y: positions x0 + displacement, velocities, spins."""
    nf = x0.shape[0]
    rdim = 1 if dim == 2 else 3
    a = nf * dim
    for b in range(nf):
        for k in range(dim):
            pos[b, k] = x0[b, k] + y[b * dim + k]
            vel[b, k] = y[a + b * dim + k]
        for k in range(rdim):
            spin[b, k] = y[2 * a + b * rdim + k]


@_jit
def rates(y, x0, slot, cp, ci, key, inv_mass, inv_inertia, gravity, dim, modes, dy,
          overlap, switches, scratch):
    """System.rates at y in the segment's modes: dy/dt into ``dy``, each contact's overlap
    and switch values; False where the locked contacts' solve did not converge. ``slot``
    is each contact's spring offset in y (-1: none)."""
    res, pos, vel, spin, force, torque, ndot, ints, mat, vec, spring = scratch
    nf, nc = x0.shape[0], ci.shape[0]
    rdim = 1 if dim == 2 else 3
    tdim = 1 if dim == 2 else 3
    _unpack(y, x0, dim, pos, vel, spin)
    for b in range(nf):
        for k in range(3):
            force[b, k] = 0.0
            torque[b, k] = 0.0
    count = 0
    for c in range(nc):
        i, j, kind = ci[c, FIRST], ci[c, SECOND], ci[c, KIND]
        if kind == KIND_WALL:
            K._wall_geometry(c, i, cp[c, K.R1], pos, vel, spin, dim, res, -np.inf)
        else:
            K._sphere_geometry(c, i, j, kind == KIND_FIXED, cp[c, K.R1], cp[c, K.R2], pos,
                               vel, spin, dim, res, -np.inf)
        _normal_rate(c, i, j, kind, pos, vel, dim, res, ndot)
        overlap[c] = res[c, DELTA]
        for q in range(3):
            spring[q] = y[slot[c] + q] if slot[c] >= 0 and q < tdim else 0.0
        locked = _contact_rates(c, ci, cp, res, spring, vec[4], ndot, modes, dim,
                                switches[c])
        if slot[c] >= 0:
            for q in range(tdim):
                dy[slot[c] + q] = vec[4, q]
        K._accumulate(c, ci, res, force, torque, dim)
        if locked:
            ints[0, count] = c
            count += 1
        elif ci[c, ROLL] == 1 and res[c, ACTIVE] == 1.0:
            _add_torque(c, ci, res, torque, rdim)
    a = nf * dim
    for b in range(nf):
        for k in range(dim):
            dy[b * dim + k] = y[a + b * dim + k]
            acc = force[b, k] * inv_mass[b]
            if k == dim - 1 and gravity != 0.0:
                acc -= gravity
            dy[a + b * dim + k] = acc
        for k in range(rdim):
            torque[b, k] = torque[b, k] * inv_inertia[b]
    ok = True
    if count > 0:
        ok = _locked(ints[0, :count], ci, res, key, inv_inertia, torque, dim, ints, mat, vec,
                     switches)
    for b in range(nf):
        for k in range(rdim):
            dy[2 * a + b * rdim + k] = torque[b, k]
    return ok


@K._allocating
def scratch(nc, nf):
    """Working arrays of :func:`rates`; the coupling matrix (mat[2]) is filled by
    :func:`granucoh.integrators._kernel.coupling`."""
    return (np.zeros((nc, K.N_RESULTS)), np.zeros((nf, 3)), np.zeros((nf, 3)),
            np.zeros((nf, 3)), np.zeros((nf, 3)), np.zeros((nf, 3)), np.zeros((nc, 3)),
            np.zeros((2, nc), np.int64), np.zeros((3, nc, nc)), np.zeros((5, max(nc, 3))),
            np.zeros(3))
