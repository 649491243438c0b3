"""The compiled fixed-step kernel (numba): the same velocity Verlet, member by member.

Imported only by :mod:`granucoh.integrators.compiled`, and only where numba is
installed. Each batch member runs on its own from start to its stop rule — the
members of a batch never interact — so the loop over members is a ``prange``
split over the machine's cores, and the numbers do not depend on how many
threads share it. Every line below is a scalar transcription of the NumPy path
it names (:mod:`granucoh.model.geometry`, :mod:`granucoh.model.contact`,
:mod:`granucoh.laws.slots`, :mod:`granucoh.model.constraints`, the built-in laws
and the driver's stop rule), in the same order of operations, so the two agree
to round-off (``tests/test_compiled.py``).

Vectors: planar scenes use components (x, z) and the spin (w_y,); a tangent vector
has one coordinate along t = (-n_z, n_x). 3-D scenes use (x, y, z) throughout.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

SQRT_5_6 = math.sqrt(5.0 / 6.0)
TINY = 1e-300  # granucoh.laws.slots.TINY
TOLERANCE = 1e-13  # granucoh.model.constraints.TOLERANCE
MAX_SWEEPS = 200

# per-member contact parameters, cp[member, contact, column]
(R_STAR, E_STAR, G_STAR, M_STAR, BETA, MU_S, MU_R, PULL_OFF, BREAK, R1, R2, LENS1, LENS2,
 INV_SUM, C0, C1, C2, C3) = range(18)
N_PARAMS = 18
# per-contact flags, ci[contact, column]
(FIRST, SECOND, KIND, COH, CAP, DAMPED, FRICTION, ROLL, TRACK, ROLL_ELASTIC, RADIUS_LAW,
 BONDED_CONTACT, HYSTERESIS) = range(13)
N_FLAGS = 13
KIND_FREE, KIND_FIXED, KIND_WALL = 0, 1, 2
COH_NONE, COH_SJKR, COH_SJKR_LENS, COH_JKR, COH_VDW = 0, 1, 2, 3, 4
CAP_PAPER, CAP_CONTACT, CAP_NET, CAP_PULLOFF = 0, 1, 2, 3
TREAT_STICK, TREAT_LIMITER, TREAT_BARE = 0, 1, 2
# per-contact results of one evaluation, res[contact, column]
(DELTA, RATE, LEVER1, LEVER2, FN, ACTIVE, LIMIT, DIST, BOND_NEW, N0, N1, N2, RL0, RL1, RL2,
 FT0, FT1, FT2, SP0, SP1, SP2, SL0, SL1, SL2, TQ0, TQ1, TQ2) = range(27)
N_RESULTS = 27
# reasons and status
DETACHED, WATCH, TIMEOUT = 1, 2, 3
OK, NOT_FINITE, TOO_MANY_STEPS, NOT_CONVERGED = 0, 1, 2, 3

#: Everything below the member loop allocates nothing, so it runs without numba's reference
#: counting (a call that passes arrays would otherwise cost more in reference counts than
#: the helper's own work); the smallest helpers, and the per-step ones called from one place
#: (a contact, the rolling constraints), are inlined where they are called: 15-20 % a step.
#: The assembly stays a call: inlining it too saved another 15-20 % but made the first
#: compile 85 s instead of 24 s (benchmarks/run.py's compile_seconds measures it).
_jit = nb.njit(cache=True, error_model="numpy", _nrt=False)
_leaf = nb.njit(cache=True, error_model="numpy", _nrt=False, inline="always")
_allocating = nb.njit(cache=True, error_model="numpy")


# --- geometry (granucoh.model.geometry) ------------------------------------------------
@_leaf
def _wall_geometry(c, i, r1, pos, vel, spin, dim, res, reach):
    """sphere_wall: the sphere's height above z = 0; False where out of reach."""
    height = pos[i, dim - 1]
    delta = r1 - height
    res[c, DELTA] = delta
    if not delta >= reach:
        return False
    res[c, N0], res[c, N1], res[c, N2] = 0.0, 0.0, 0.0
    res[c, N0 + dim - 1] = 1.0
    if dim == 2:  # wall_tangent (-v_x,) + spin_slide (h w_y,)
        res[c, SL0] = -vel[i, 0] + height * spin[i, 0]
        res[c, RL0] = spin[i, 0]
    else:  # (v_x, v_y, 0) - h (w x e_z) = (v_x - h w_y, v_y + h w_x, 0)
        w0, w1 = spin[i, 0], spin[i, 1]
        res[c, SL0] = vel[i, 0] + (-height) * (w1 - 0.0)
        res[c, SL1] = vel[i, 1] + (-height) * (0.0 - w0)
        res[c, SL2] = 0.0 * vel[i, 2] + (-height) * 0.0
        res[c, RL0], res[c, RL1], res[c, RL2] = w0, w1, 0.0
    res[c, RATE] = -vel[i, dim - 1]
    res[c, LEVER1], res[c, LEVER2] = height, 0.0
    return True


@_leaf
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@_leaf
def _sphere_geometry(c, i, j, fixed, r1, r2, pos, vel, spin, dim, res, reach):
    """sphere_sphere: body i against body j (or a fixed sphere at the origin)."""
    z = dim - 1  # the last position axis
    d0 = pos[i, 0] if fixed else pos[i, 0] - pos[j, 0]
    dz = pos[i, z] if fixed else pos[i, z] - pos[j, z]
    d1 = 0.0
    dd = d0 * d0
    if dim == 3:
        d1 = pos[i, 1] if fixed else pos[i, 1] - pos[j, 1]
        dd = dd + d1 * d1
    dist = math.sqrt(dd + dz * dz)
    delta = r1 + r2 - dist
    res[c, DELTA], res[c, DIST] = delta, dist
    if not delta >= reach:
        return False
    half = 0.5 * delta
    l1, l2 = r1 - half, r2 - half
    res[c, LEVER1], res[c, LEVER2] = l1, l2
    v0 = vel[i, 0] if fixed else vel[i, 0] - vel[j, 0]
    vz = vel[i, z] if fixed else vel[i, z] - vel[j, z]
    if dim == 2:
        n0, n1 = d0 / dist, dz / dist
        res[c, N0], res[c, N1] = n0, n1
        s = vz * n0 - v0 * n1 + l1 * spin[i, 0]
        w = spin[i, 0]
        if not fixed:
            s = s + l2 * spin[j, 0]
            w = w - spin[j, 0]
        res[c, SL0], res[c, RL0], res[c, RATE] = s, w, -(v0 * n0 + vz * n1)
        return True
    v1 = vel[i, 1] if fixed else vel[i, 1] - vel[j, 1]
    n0, n1, n2 = d0 / dist, d1 / dist, dz / dist
    res[c, N0], res[c, N1], res[c, N2] = n0, n1, n2
    _spatial_sliding(c, i, j, fixed, l1, l2, v0, v1, vz, n0, n1, n2, spin, res)
    return True


@_leaf
def _spatial_sliding(c, i, j, fixed, l1, l2, v0, v1, v2, n0, n1, n2, spin, res):
    """3-D sliding velocity, rolling part of the relative spin and d(delta)/dt."""
    vn = v0 * n0 + v1 * n1 + v2 * n2
    x = _cross(spin[i, 0], spin[i, 1], spin[i, 2], n0, n1, n2)
    s0 = (v0 - vn * n0) + (-l1) * x[0]
    s1 = (v1 - vn * n1) + (-l1) * x[1]
    s2 = (v2 - vn * n2) + (-l1) * x[2]
    w0, w1, w2 = spin[i, 0], spin[i, 1], spin[i, 2]
    if not fixed:
        x = _cross(spin[j, 0], spin[j, 1], spin[j, 2], n0, n1, n2)
        s0, s1, s2 = s0 + (-l2) * x[0], s1 + (-l2) * x[1], s2 + (-l2) * x[2]
        w0, w1, w2 = w0 - spin[j, 0], w1 - spin[j, 1], w2 - spin[j, 2]
    wn = w0 * n0 + w1 * n1 + w2 * n2
    res[c, SL0], res[c, SL1], res[c, SL2] = s0, s1, s2
    res[c, RL0], res[c, RL1], res[c, RL2] = w0 - wn * n0, w1 - wn * n1, w2 - wn * n2
    res[c, RATE] = -vn


# --- the built-in laws (granucoh.laws) ----------------------------------------------------
@_leaf
def _jkr_ratio(dstar):
    """granucoh.laws.jkr.contact_radius_ratio, scalar."""
    p = dstar / 3.0
    disc = 1.0 / 1296.0 + p**3 / 27.0
    if not disc >= -1e-16:
        return np.nan
    root = math.sqrt(max(disc, 0.0))
    u = np.cbrt(1.0 / 36.0 + root)
    w_ = -p / (3.0 * u)
    m = u + w_ if p < 0.0 else (1.0 / 18.0) / (u * u + p / 3.0 + w_ * w_)
    w = math.sqrt(2.0 * m)
    s = 0.5 * (w + math.sqrt(max(4.0 / (3.0 * w) - w * w, 0.0)))
    return s * s


@_leaf
def _cohesive_force(code, d, p, c):
    """An additive law's attraction (N): SJKR (Eqs. 9-10, or the lens area), VDW (Eq. 12)."""
    if code == COH_SJKR:
        return p[c, C0] * math.pi * p[c, R_STAR] * max(d, 0.0)
    if code == COH_SJKR_LENS:
        dp = max(d, 0.0)
        r1, r2 = p[c, LENS1], p[c, LENS2]
        if math.isinf(r2):
            return p[c, C0] * (math.pi * (2.0 * r1 - dp) * dp)
        dist = r1 + r2 - dp
        return p[c, C0] * (math.pi / 4.0 * dp * (dist + r1 - r2) * (dist - r1 + r2)
                        * (dist + r1 + r2) / dist**2)
    z = -d  # VDW: A, z_in, z_out, F_c
    if z > p[c, C2]:
        return 0.0
    if z > p[c, C1]:
        zz = min(max(z, p[c, C1]), p[c, C2])
        return p[c, C0] * 2.0 * p[c, R_STAR] / (12.0 * zz**2)
    return p[c, C3]


@_leaf
def _jkr_force(d, bonded, p, c):
    """JKR's whole normal force (Eqs. 7-8) on the bonded branch; 0 where not bonded."""
    on = d >= p[c, BREAK] if bonded else d >= 0.0
    if not on:
        return 0.0
    a = _jkr_ratio(d / p[c, C1])
    return p[c, C0] * (4.0 * (a**3 - a**1.5))


@_leaf
def _normal(d, rate, bonded, ci, p, c):
    """(contact radius, net conservative force, damping, Coulomb-cap force, elastic force,
    active): ContactModel._normal and NormalSlot.active."""
    own = math.sqrt(p[c, R_STAR] * max(d, 0.0))
    touching = d > 0.0
    active = touching or (ci[c, BONDED_CONTACT] == 1 and bonded and d >= p[c, BREAK])
    radius = own
    if ci[c, RADIUS_LAW] == 1:
        radius = _jkr_ratio(d / p[c, C1]) * p[c, C2] if active else 0.0
    elastic = 4.0 / 3.0 * p[c, E_STAR] * own * max(d, 0.0)  # Hertz, Eq. 4
    code = ci[c, COH]
    net = elastic
    if code == COH_JKR:
        net = _jkr_force(d, bonded, p, c)
    elif code != COH_NONE:
        net = elastic - _cohesive_force(code, d, p, c)
    damping = 0.0
    if ci[c, DAMPED] == 1:
        s_n = 2.0 * p[c, E_STAR] * radius  # c_n = 2 sqrt(5/6) beta sqrt(S_n m*), Eq. 4
        damping = 2.0 * SQRT_5_6 * p[c, BETA] * math.sqrt(s_n * p[c, M_STAR]) * rate
    cap = _cap(ci[c, CAP], ci[c, BONDED_CONTACT] == 1, elastic, damping, net, p[c, PULL_OFF])
    return radius, net, damping, cap, elastic, active


@_leaf
def _cap(code, cohesive_normal, elastic, damping, net, pull_off):
    """HertzMindlin.coulomb_normal_force for its four cap_force settings."""
    if code == CAP_PAPER:
        return abs(net + 2.0 * pull_off) if cohesive_normal else abs(elastic + damping)
    if code == CAP_CONTACT:
        return abs(elastic + damping)
    if code == CAP_NET:
        return abs(net + damping)
    return abs(net + 2.0 * pull_off) if pull_off > 0 else abs(elastic + damping)


# --- one contact (ContactModel.evaluate) ---------------------------------------------------
@_leaf
def _tangential(c, ci, p, res, spring, radius, cap, active, dt, dim):
    """MindlinSpring.step: trial spring, Coulomb cap with rescale, dashpot while sticking."""
    k = 8.0 * p[c, G_STAR] * radius  # S_t = 8 G* a, Eq. 5
    eta = 0.0
    if ci[c, DAMPED] == 1:
        eta = 2.0 * SQRT_5_6 * p[c, BETA] * math.sqrt(k * p[c, M_STAR])
    limit = p[c, MU_S] * cap  # the Coulomb cap mu_s |F_cap|
    if dim == 2:  # one coordinate along t, which turns with n
        t0, t1, t2 = spring[c, 0] + dt * res[c, SL0], 0.0, 0.0
        size = k * abs(t0)
    else:  # transported into the current tangent plane, keeping the length
        x0, x1, x2 = spring[c, 0], spring[c, 1], spring[c, 2]
        along = x0 * res[c, N0] + x1 * res[c, N1] + x2 * res[c, N2]
        y0, y1, y2 = x0 - along * res[c, N0], x1 - along * res[c, N1], x2 - along * res[c, N2]
        length = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        psize = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
        scale = length / psize if psize > 0 else 0.0
        t0 = y0 * scale + dt * res[c, SL0]
        t1 = y1 * scale + dt * res[c, SL1]
        t2 = y2 * scale + dt * res[c, SL2]
        size = k * math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    sliding = size > limit
    ratio = min(1.0, limit / max(size, TINY))
    tdim = 1 if dim == 2 else 3
    for q in range(tdim):
        new = ratio * (t0 if q == 0 else t1 if q == 1 else t2)
        force = -k * new
        if ci[c, DAMPED] == 1:
            force = force - (0.0 if sliding else eta * res[c, SL0 + q])
        res[c, FT0 + q] = force if active else 0.0
        res[c, SP0 + q] = new if active else 0.0


@_leaf
def _contact(c, ci, p, res, spring, bonded, dt, dim):
    """Forces, the rolling limit and the new history of one contact (ContactModel.evaluate);
    ``bonded`` the history's flag (True where the contact keeps none)."""
    d = res[c, DELTA]
    radius, net, damping, cap, elastic, active = _normal(d, res[c, RATE], bonded, ci, p, c)
    res[c, FN] = net + damping
    res[c, ACTIVE] = 1.0 if active else 0.0
    if ci[c, TRACK] == 1:
        if ci[c, HYSTERESIS] == 1:
            now = d >= p[c, BREAK] if bonded else d >= 0.0
        else:
            now = d >= p[c, BREAK]
        res[c, BOND_NEW] = 1.0 if now else 0.0
    for q in range(3):
        res[c, FT0 + q] = 0.0
        res[c, SP0 + q] = 0.0
        res[c, TQ0 + q] = 0.0
    if ci[c, FRICTION] == 1:
        _tangential(c, ci, p, res, spring, radius, cap, active, dt, dim)
    res[c, LIMIT] = 0.0
    if ci[c, ROLL] == 1 and active:  # CDT, Eq. 6: mu_r R* |F|
        force = elastic if ci[c, ROLL_ELASTIC] == 1 else cap
        res[c, LIMIT] = p[c, MU_R] * p[c, R_STAR] * abs(force)


# --- the assembly (System.assemble) ---------------------------------------------------------
@_leaf
def _accumulate(c, ci, res, force, torque, dim):
    """System._accumulate: the contact's force on both bodies and the tangential torques."""
    i, j, kind = ci[c, FIRST], ci[c, SECOND], ci[c, KIND]
    fn = res[c, FN]
    friction = ci[c, FRICTION] == 1
    second = kind == KIND_FREE
    if kind == KIND_WALL:  # a wall's normal force has no x (and y) part
        if friction:
            if dim == 2:
                force[i, 0] += -res[c, FT0]
            else:
                force[i, 0] += res[c, FT0]
                force[i, 1] += res[c, FT1]
        force[i, dim - 1] += fn + res[c, FT2] if friction and dim == 3 else fn
    else:
        for k in range(dim):
            part = fn * res[c, N0 + k]
            if friction and dim == 2:
                part = fn * res[c, N0] - res[c, FT0] * res[c, N1] if k == 0 else (
                    fn * res[c, N1] + res[c, FT0] * res[c, N0])
            elif friction:
                part = part + res[c, FT0 + k]
            force[i, k] += part
            if second:
                force[j, k] -= part
    if not friction:
        return
    if dim == 2:  # lever * ft about +y
        torque[i, 0] += res[c, LEVER1] * res[c, FT0]
        if second:
            torque[j, 0] += res[c, LEVER2] * res[c, FT0]
        return
    x = _cross(res[c, N0], res[c, N1], res[c, N2], res[c, FT0], res[c, FT1], res[c, FT2])
    for k in range(3):
        torque[i, k] += -res[c, LEVER1] * x[k]
        if second:
            torque[j, k] += -res[c, LEVER2] * x[k]


@_jit
def _assemble(pos, vel, spin, spring, bonded, new_spring, new_bonded, cp, ci, reach, key,
              inv_mass, inv_inertia, gravity, dt, treatment, dim, res, acc, alpha, ints, mat,
              vec):
    """Accelerations and each contact's results at the state; histories advanced by dt.
    ``ints``, ``mat`` and ``vec`` are scratch space for the constraint solve."""
    nc = ci.shape[0]
    nf = pos.shape[0]
    rdim = 1 if dim == 2 else 3
    for b in range(nf):
        for k in range(3):
            acc[b, k] = 0.0
            alpha[b, k] = 0.0
    pending = ints[0]
    count = 0
    for c in range(nc):
        i, j, kind = ci[c, FIRST], ci[c, SECOND], ci[c, KIND]
        if kind == KIND_WALL:
            on = _wall_geometry(c, i, cp[c, R1], pos, vel, spin, dim, res, reach[c])
        else:
            on = _sphere_geometry(c, i, j, kind == KIND_FIXED, cp[c, R1], cp[c, R2], pos, vel,
                                  spin, dim, res, reach[c])
        track = ci[c, TRACK] == 1
        if not on:  # the broad phase: relaxed history, no force
            new_bonded[c] = False
            res[c, ACTIVE], res[c, FN], res[c, LIMIT] = 0.0, 0.0, 0.0
            for q in range(3):
                new_spring[c, q] = 0.0
            continue
        _contact(c, ci, cp, res, spring, bonded[c] if track else True, dt, dim)
        new_bonded[c] = res[c, BOND_NEW] == 1.0 if track else True
        for q in range(3):
            new_spring[c, q] = res[c, SP0 + q]
        _accumulate(c, ci, res, acc, alpha, dim)
        if ci[c, ROLL] == 1:
            pending[count] = c
            count += 1
    for b in range(nf):
        for k in range(dim):
            acc[b, k] = acc[b, k] * inv_mass[b]
        if gravity != 0.0:
            acc[b, dim - 1] -= gravity
        for k in range(rdim):
            alpha[b, k] = alpha[b, k] * inv_inertia[b]
    if count > 0:
        return _constraints(pending[:count], ci, cp, res, key, inv_inertia, alpha, dt,
                            treatment, dim, ints[1], mat, vec)
    return True


# --- rolling constraints (granucoh.model.constraints) ----------------------------------------
@_leaf
def _coupling(ci, c, d, inv_inertia):
    """Plan._coupling: how the torque at d changes the relative angular acceleration at c."""
    total = 0.0
    for side in range(2):
        body_c = ci[c, FIRST] if side == 0 else ci[c, SECOND]
        if body_c < 0 or (side == 1 and ci[c, KIND] != KIND_FREE):
            continue
        sign_c = 1.0 if side == 0 else -1.0
        inv = inv_inertia[body_c]
        for other in range(2):
            body_d = ci[d, FIRST] if other == 0 else ci[d, SECOND]
            if other == 1 and ci[d, KIND] != KIND_FREE:
                continue
            if body_d == body_c:
                total = total + sign_c * (1.0 if other == 0 else -1.0) * inv
    return total


@_jit
def coupling(ci, inv_inertia, mat):
    """A of the coupled constraint solve (Plan.a for every pair of contacts), constant over a
    run, into mat[2]."""
    for c in range(ci.shape[0]):
        for d in range(ci.shape[0]):
            mat[2, c, d] = _coupling(ci, c, d, inv_inertia)


@_leaf
def _order(pending, key, order):
    """Plan.order: the pending contacts by decreasing inertia (a stable sort on ``key``)."""
    n = pending.shape[0]
    for a in range(n):
        order[a] = a
    for a in range(1, n):
        x = order[a]
        b = a - 1
        while b >= 0 and key[pending[order[b]]] > key[pending[x]]:
            order[b + 1] = order[b]
            b -= 1
        order[b + 1] = x
    return order


@_leaf
def _apply(ci, c, t, inv_inertia, alpha, k):
    i = ci[c, FIRST]
    alpha[i, k] += t * inv_inertia[i]
    if ci[c, KIND] == KIND_FREE:
        j = ci[c, SECOND]
        alpha[j, k] -= t * inv_inertia[j]


@_leaf
def _constraints(pending, ci, cp, res, key, inv_inertia, alpha, dt, treatment, dim, order,
                 mat, vec):
    """System._constraints: the coupled stick solve, or the limiter / bare law per contact."""
    n = pending.shape[0]
    if treatment == TREAT_STICK and dt > 0:
        _order(pending, key, order)
        if dim == 2:
            return _solve_planar(pending, ci, res, order, inv_inertia, alpha, dt, mat, vec)
        return solve_spatial(pending, ci, res, order, inv_inertia, alpha, -1.0 / dt, True)
    rdim = 1 if dim == 2 else 3
    for m in range(n):
        c = pending[m]
        if rdim == 1:
            size = abs(res[c, RL0])
        else:
            size = math.sqrt(res[c, RL0] * res[c, RL0] + res[c, RL1] * res[c, RL1] + res[c, RL2] * res[c, RL2])
        mag = res[c, LIMIT]
        if treatment == TREAT_LIMITER and dt > 0:
            mag = min(res[c, LIMIT], size / (cp[c, INV_SUM] * dt))
        for k in range(rdim):
            unit = res[c, RL0 + k] / size if size > 0 else 0.0
            res[c, TQ0 + k] = -mag * unit
            _apply(ci, c, res[c, TQ0 + k], inv_inertia, alpha, k)
    return True


@_leaf
def _solve_planar(pending, ci, res, order, inv_inertia, alpha, dt, mat, vec):
    """_solve_planar with target -omega_rel / dt: exact for one and two contacts, projected
    Gauss-Seidel from the clamped unconstrained solution for more."""
    n = pending.shape[0]
    planar_system(pending, ci, res, alpha, -1.0 / dt, mat, vec)
    ok = True
    if n == 1:  # the common case, in line: clamp(need / A), exact
        vec[2, 0] = min(max(vec[0, 0] * (1.0 / mat[0, 0, 0]), -vec[1, 0]), vec[1, 0])
    else:
        ok = _planar_coupled(n, mat[0], vec[0], vec[1], vec[2], order, mat[1], vec[3])
    for x in range(n):
        c = pending[x]
        res[c, TQ0] = vec[2, x]
        _apply(ci, c, vec[2, x], inv_inertia, alpha, 0)
    return ok


@_leaf
def planar_system(pending, ci, res, alpha, target, mat, vec):
    """The planar coupled solve's A (mat[0], from the run's coupling matrix in mat[2]),
    need = target * omega_rel - the relative angular acceleration (vec[0]) and the limits
    (vec[1]) of the pending contacts."""
    n = pending.shape[0]
    for x in range(n):
        c = pending[x]
        i = ci[c, FIRST]
        rel = alpha[i, 0] - alpha[ci[c, SECOND], 0] if ci[c, KIND] == KIND_FREE else alpha[i, 0]
        vec[0, x] = target * res[c, RL0] - rel
        vec[1, x] = res[c, LIMIT]
        for y in range(n):
            mat[0, x, y] = mat[2, c, pending[y]]


@_leaf
def unconstrained(n, a, need, t, work, rhs):
    """t = A^-1 need: exactly for one and two contacts (as NumPy), by elimination for more
    (NumPy multiplies by the inverse: the same to round-off)."""
    if n == 1:
        t[0] = need[0] * (1.0 / a[0, 0])
    elif n == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        t[0] = a[1, 1] / det * need[0] + -a[0, 1] / det * need[1]
        t[1] = -a[1, 0] / det * need[0] + a[0, 0] / det * need[1]
    else:
        _gauss(n, a, need, t, work, rhs)


@_jit
def _planar_coupled(n, a, need, lim, t, order, work, rhs):
    """The clamped solve of _solve_planar: the unconstrained torques clamped (exact for one
    contact), then projected Gauss-Seidel sweeps (one is exact for two)."""
    unconstrained(n, a, need, t, work, rhs)
    for x in range(n):
        t[x] = min(max(t[x], -lim[x]), lim[x])
    if n == 1:
        return True
    for sweep in range(MAX_SWEEPS):
        change = -1.0
        for q in range(n):
            c = order[q]
            others = 0.0
            for d in range(n):
                if d != c:
                    others = others + a[c, d] * t[d]
            new = min(max((need[c] - others) * (1.0 / a[c, c]), -lim[c]), lim[c])
            change = max(change, abs(new - t[c]) - TOLERANCE * lim[c])
            t[c] = new
        if n == 2 or change <= 0.0:
            return True
    return False  # not converged: the caller re-runs the batch on NumPy


@_leaf
def _gauss(n, a, b, x, work, rhs):
    """x = A^-1 b by Gaussian elimination (A symmetric positive definite: no pivoting)."""
    for r in range(n):
        rhs[r] = b[r]
        for q in range(n):
            work[r, q] = a[r, q]
    for r in range(n):
        for below in range(r + 1, n):
            f = work[below, r] / work[r, r]
            for q in range(r, n):
                work[below, q] -= f * work[r, q]
            rhs[below] -= f * rhs[r]
    for r in range(n - 1, -1, -1):
        s = rhs[r]
        for q in range(r + 1, n):
            s -= work[r, q] * x[q]
        x[r] = s / work[r, r]


@_jit
def solve_spatial(pending, ci, res, order, inv_inertia, alpha, target, clamp):
    """_solve_spatial: projected Gauss-Seidel over the bodies towards target * omega_rel,
    each torque in its rolling plane and (``clamp``) within its limit; the torques in
    res[:, TQ0:TQ2]. False where it does not converge."""
    n = pending.shape[0]
    for x in range(n):
        for k in range(3):
            res[pending[x], TQ0 + k] = 0.0
    for sweep in range(MAX_SWEEPS):
        change = -np.inf
        for q in range(n):
            c = pending[order[q]]
            change = max(change, _spatial_sweep(c, ci, res, inv_inertia, alpha, target, clamp))
        if n == 1 or (sweep > 0 and change <= 0.0):
            return True
    return False  # not converged: the caller re-runs the batch on NumPy


@_leaf
def _spatial_sweep(c, ci, res, inv_inertia, alpha, target, clamp):
    """One contact's update in a Gauss-Seidel sweep towards target * omega_rel (clamped to
    the limit, or not: the event-driven integrator's locked contacts); returns its change
    less the tolerance."""
    i, j = ci[c, FIRST], ci[c, SECOND]
    free = ci[c, KIND] == KIND_FREE
    a0 = alpha[i, 0] - alpha[j, 0] if free else alpha[i, 0] - 0.0
    a1 = alpha[i, 1] - alpha[j, 1] if free else alpha[i, 1] - 0.0
    a2 = alpha[i, 2] - alpha[j, 2] if free else alpha[i, 2] - 0.0
    rn = a0 * res[c, N0] + a1 * res[c, N1] + a2 * res[c, N2]
    inv_diag = 1.0 / _coupling(ci, c, c, inv_inertia)
    x0 = res[c, TQ0] + inv_diag * (target * res[c, RL0] - (a0 - rn * res[c, N0]))
    x1 = res[c, TQ1] + inv_diag * (target * res[c, RL1] - (a1 - rn * res[c, N1]))
    x2 = res[c, TQ2] + inv_diag * (target * res[c, RL2] - (a2 - rn * res[c, N2]))
    size = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    scale = res[c, LIMIT] if clamp else max(size, 1e-300)
    if clamp:
        shrink = min(1.0, res[c, LIMIT] / max(size, 1e-300))
        x0, x1, x2 = shrink * x0, shrink * x1, shrink * x2
    s0, s1, s2 = x0 - res[c, TQ0], x1 - res[c, TQ1], x2 - res[c, TQ2]
    _apply(ci, c, s0, inv_inertia, alpha, 0)
    _apply(ci, c, s1, inv_inertia, alpha, 1)
    _apply(ci, c, s2, inv_inertia, alpha, 2)
    res[c, TQ0], res[c, TQ1], res[c, TQ2] = x0, x1, x2
    return math.sqrt(s0 * s0 + s1 * s1 + s2 * s2) - TOLERANCE * scale


# --- one member from start to its stop rule (FixedStep.start/step and the driver) ---------
@_leaf
def _finite(vel, dim):
    for b in range(vel.shape[0]):
        for k in range(dim):
            if not math.isfinite(vel[b, k]):
                return False
    return True


@_leaf
def _keep(spring, bonded, new_spring, new_bonded):
    """The histories after an evaluation become the state's."""
    for c in range(bonded.shape[0]):
        bonded[c] = new_bonded[c]
        for q in range(3):
            spring[c, q] = new_spring[c, q]


@_leaf
def _kick(vel, spin, acc, alpha, half, dim):
    """Half a kick of velocity Verlet (granucoh.integrators.verlet.step)."""
    rdim = 1 if dim == 2 else 3
    for b in range(vel.shape[0]):
        for k in range(dim):
            vel[b, k] = vel[b, k] + half * acc[b, k]
        for k in range(rdim):
            spin[b, k] = spin[b, k] + half * alpha[b, k]


@_jit
def _member(m, pos, vel, spin, spring, bonded, cp, ci, reach, key, inv_mass, inv_inertia,
            gravity, treatment, dim, stop, limits, out, scratch):
    """Run member ``m`` to its stop rule. ``stop`` = (detach, watched) contact indices (-1:
    none); ``limits`` = (tau, watch, t_cap factor (<= 0: none), max_steps, dt). ``out`` gets
    (reason, detach_time, leave_time, end_time, steps, status); ``scratch`` is _scratch's."""
    nf = pos.shape[0]
    res, acc, alpha, new_spring, new_bonded, ints, mat, vec = scratch
    p, im, ii = cp[m], inv_mass[m], inv_inertia[m]
    coupling(ci, ii, mat)
    _assemble(pos, vel, spin, spring, bonded, new_spring, new_bonded, p, ci, reach, key, im,
              ii, gravity, 0.0, treatment, dim, res, acc, alpha, ints, mat, vec)
    _keep(spring, bonded, new_spring, new_bonded)
    detach, watched = stop[0], stop[1]
    tau, watch, cap_factor, max_steps, dt = limits[0], limits[1], limits[2], limits[3], limits[4]
    t_stop = np.inf if watched >= 0 else watch * tau
    t_cap = cap_factor * tau if watched >= 0 and cap_factor > 0 else t_stop
    prev_overlap = res[detach, DELTA] if detach >= 0 else 0.0
    prev_touch = res[watched, DELTA] if watched >= 0 else 0.0
    was_on = res[watched, ACTIVE] == 1.0 if watched >= 0 else False
    leave = np.nan
    t, steps, half = 0.0, 0, 0.5 * dt
    while True:
        if steps >= max_steps:
            out[0], out[3], out[4], out[5] = 0.0, t, steps, TOO_MANY_STEPS
            return
        _kick(vel, spin, acc, alpha, half, dim)
        for b in range(nf):
            for k in range(dim):
                pos[b, k] = pos[b, k] + dt * vel[b, k]
        solved = _assemble(pos, vel, spin, spring, bonded, new_spring, new_bonded, p, ci,
                           reach, key, im, ii, gravity, dt, treatment, dim, res, acc, alpha,
                           ints, mat, vec)
        _keep(spring, bonded, new_spring, new_bonded)
        _kick(vel, spin, acc, alpha, half, dim)
        t0, t, steps = t, t + dt, steps + 1
        if not solved or not _finite(vel, dim):
            out[0], out[3], out[5] = 0.0, t, NOT_FINITE if solved else NOT_CONVERGED
            break
        if _outcome(res, bonded, detach, watched, prev_overlap, p, t0, t, out):
            break
        if watched >= 0:
            now, is_on = res[watched, DELTA], res[watched, ACTIVE] == 1.0
            if was_on and not is_on and math.isnan(leave):
                inside = prev_touch > 0 and now < 0
                frac = prev_touch / (prev_touch - now) if inside else 1.0
                leave = t0 + frac * (t - t0)
                t_stop = leave + watch * tau
            prev_touch, was_on = now, is_on
        if detach >= 0:
            prev_overlap = res[detach, DELTA]
        if t >= t_stop or t >= t_cap:
            out[0] = WATCH if t >= t_stop else TIMEOUT
            out[3] = t
            break
    out[2], out[4] = leave, steps


@_leaf
def _outcome(res, bonded, detach, watched, prev, p, t0, t, out):
    """The driver's detachment rule: the bond has broken; the time interpolated linearly in
    overlap to the break point."""
    if detach < 0 or bonded[detach]:
        return False
    now = res[detach, DELTA]
    span = prev - now if prev != now else 1.0
    frac = min(max((prev - p[detach, BREAK]) / span, 0.0), 1.0)
    out[0], out[1], out[3] = DETACHED, t0 + frac * (t - t0), t
    return True


@_allocating
def _scratch(nc, nf):
    """Working arrays of one member's run (allocated once a member, not once a step)."""
    return (np.zeros((nc, N_RESULTS)), np.zeros((nf, 3)), np.zeros((nf, 3)),
            np.zeros((nc, 3)), np.zeros(nc, np.bool_), np.zeros((2, nc), np.int64),
            np.zeros((3, nc, nc)), np.zeros((4, nc)))


@nb.njit(cache=True, parallel=True)
def run_members(pos, vel, spin, spring, bonded, cp, ci, reach, key, inv_mass, inv_inertia,
                gravity, treatment, dim, stop, limits):
    """Every member to its stop rule, members split over the threads; the state arrays
    (member first) hold the final states. Returns (members, 6): reason, detach time,
    leave time, end time, steps, status."""
    members = pos.shape[0]
    out = np.full((members, 6), np.nan)
    for m in nb.prange(members):
        # each member steps on its own copies, written back at its end: neighbouring
        # members share cache lines (a member's positions are 48 bytes), and two threads
        # writing them every step cost 1.3-1.5x at batch 8-16
        own_pos, own_vel, own_spin = pos[m].copy(), vel[m].copy(), spin[m].copy()
        own_spring, own_bonded = spring[m].copy(), bonded[m].copy()
        own_out = np.full(6, np.nan)
        own_out[5] = OK
        _member(m, own_pos, own_vel, own_spin, own_spring, own_bonded, cp, ci, reach, key,
                inv_mass, inv_inertia, gravity, treatment, dim, stop, limits[m], own_out,
                _scratch(ci.shape[0], pos.shape[1]))
        pos[m], vel[m], spin[m] = own_pos, own_vel, own_spin
        spring[m], bonded[m], out[m] = own_spring, own_bonded, own_out
    return out


@_allocating
def run_serial(pos, vel, spin, spring, bonded, cp, ci, reach, key, inv_mass, inv_inertia,
               gravity, treatment, dim, stop, limits):
    """:func:`run_members` on one thread (small batches, where starting threads costs more
    than it saves)."""
    members = pos.shape[0]
    out = np.full((members, 6), np.nan)
    scratch = _scratch(ci.shape[0], pos.shape[1])
    for m in range(members):
        out[m, 5] = OK
        _member(m, pos[m], vel[m], spin[m], spring[m], bonded[m], cp, ci, reach, key,
                inv_mass, inv_inertia, gravity, treatment, dim, stop, limits[m], out[m],
                scratch)
    return out
