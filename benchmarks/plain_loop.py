"""A yardstick, not part of granucoh: the wall scene written out by hand as one numba loop.

The wall scene at Bo = 500 (SJKR, Hertz-Mindlin without damping, CDT with the stick
treatment; the paper's Table 1 particles), each member from start to a fixed number of
steps at granucoh's own step of that run, hand-coded the way one writes a single-purpose
DEM loop, planar (``_member``) and in 3-D (``_member3``): what the generated kernels' speed
is compared with in docs/benchmarks.md (the issue's "plain numba loop of the same planar
wall scene", and the 3-D target). Its physics is a hand copy for this one law set only —
granucoh never runs it. Prints scene-steps/s at batch 1 and 1024, planar and (``3d_``) 3-D
(2 threads, prange), best of 5."""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
from numba import njit, prange

SQ56 = math.sqrt(5.0 / 6.0)
#: The step of granucoh's run of the same scene (FixedStep's automatic dt for the wall scene at
#: v0 = 0.1 m/s, Bo = 500: 307 steps over the watch of 3 tau after the carrier leaves the
#: wall at step 77), so that the loops take the same path through the contacts.
DT = 5.322929553049886e-07


@njit(inline="always")
def _member(x, v, w, p, dt, nsteps):
    """One member: api (x[0], x[1]), carrier (x[2], x[3]); wall at z = 0. Returns steps."""
    a = np.zeros(4)
    al = np.zeros(2)
    sp0 = sp1 = 0.0
    for s in range(nsteps + 1):
        h = 0.0 if s == 0 else dt
        if s > 0:
            for k in range(4):
                v[k] += 0.5 * dt * a[k]
            for k in range(2):
                w[k] += 0.5 * dt * al[k]
            for k in range(4):
                x[k] += dt * v[k]
        dx, dz = x[0] - x[2], x[1] - x[3]
        dist = math.sqrt(dx * dx + dz * dz)
        d0 = p[0] + p[1] - dist
        n0, n1 = dx / dist, dz / dist
        l1, l2 = p[0] - 0.5 * d0, p[1] - 0.5 * d0
        rx, rz = v[0] - v[2], v[1] - v[3]
        s0 = rz * n0 - rx * n1 + l1 * w[0] + l2 * w[1]
        aa = math.sqrt(p[2] * max(d0, 0.0))
        el = 4.0 / 3.0 * p[3] * aa * max(d0, 0.0)
        net = el - p[9] * math.pi * p[2] * max(d0, 0.0)
        kt = 8.0 * p[4] * aa
        trial = sp0 + h * s0
        size, limit = kt * abs(trial), p[7] * abs(el)
        new0 = min(1.0, limit / max(size, 1e-300)) * trial if d0 > 0 else 0.0
        ft0 = -kt * new0
        lim0 = p[8] * p[2] * abs(el) if d0 > 0 else 0.0
        if d0 < p[10]:
            return s
        fx, fz = net * n0 - ft0 * n1, net * n1 + ft0 * n0
        fa_x, fa_z, fc_x, fc_z, ta, tc = fx, fz, -fx, -fz, l1 * ft0, l2 * ft0
        lim1 = 0.0
        hh = x[3]
        d1 = p[1] - hh
        if d1 > 0.0:
            s1 = -v[2] + hh * w[1]
            aa = math.sqrt(p[1] * d1)
            el = 4.0 / 3.0 * p[3] * aa * d1
            kt = 8.0 * p[4] * aa
            trial = sp1 + h * s1
            size, limit = kt * abs(trial), p[7] * el
            new1 = min(1.0, limit / max(size, 1e-300)) * trial
            ft1 = -kt * new1
            lim1 = p[8] * p[1] * el
            fc_x += -ft1
            fc_z += el
            tc += hh * ft1
            sp1 = new1
        else:
            sp1 = 0.0
        a[0], a[1], a[2], a[3] = fa_x * p[11], fa_z * p[11], fc_x * p[12], fc_z * p[12]
        al_a, al_c = ta * p[13], tc * p[14]
        if h > 0 and lim0 > 0 and lim1 > 0:
            a00, a01, a11 = p[13] + p[14], -p[14], p[14]
            need0, need1 = -w[0] / h + w[1] / h - (al_a - al_c), -w[1] / h - al_c
            det = a00 * a11 - a01 * a01
            t0 = min(max((a11 * need0 - a01 * need1) / det, -lim0), lim0)
            t1 = min(max((-a01 * need0 + a00 * need1) / det, -lim1), lim1)
            t1 = min(max((need1 - a01 * t0) / a11, -lim1), lim1)
            t0 = min(max((need0 - a01 * t1) / a00, -lim0), lim0)
            al_a += t0 * p[13]
            al_c += -t0 * p[14] + t1 * p[14]
        elif h > 0 and lim0 > 0:
            t0 = min(max((-(w[0] - w[1]) / h - (al_a - al_c)) / (p[13] + p[14]), -lim0), lim0)
            al_a += t0 * p[13]
            al_c -= t0 * p[14]
        al[0], al[1] = al_a, al_c
        sp0 = new0
        if s > 0:
            for k in range(4):
                v[k] += 0.5 * dt * a[k]
            for k in range(2):
                w[k] += 0.5 * dt * al[k]
    return nsteps


@njit(inline="always")
def _cross_into(out, o, a0, a1, a2, b0, b1, b2, scale):
    """out[o:o+3] += scale * (a x b)."""
    out[o] += scale * (a1 * b2 - a2 * b1)
    out[o + 1] += scale * (a2 * b0 - a0 * b2)
    out[o + 2] += scale * (a0 * b1 - a1 * b0)


@njit(inline="always")
def _member3(x, v, w, p, dt, nsteps):
    """The same scene in 3-D: api x[0:3], carrier x[3:6]; wall z = 0; tangential springs as
    3-vectors (the bond's turned into its tangent plane each step), CDT's two torques by
    projected Gauss-Seidel to 1e-13 of their limits, as granucoh's 3-D solve. Returns steps."""
    a = np.zeros(6)
    al = np.zeros(6)
    sp0 = np.zeros(3)
    sp1 = np.zeros(2)
    rol = np.zeros(6)
    tq = np.zeros(6)
    t = np.zeros(6)
    for s in range(nsteps + 1):
        h = 0.0 if s == 0 else dt
        if s > 0:
            for k in range(6):
                v[k] += 0.5 * dt * a[k]
                w[k] += 0.5 * dt * al[k]
                x[k] += dt * v[k]
        d_x, d_y, d_z = x[0] - x[3], x[1] - x[4], x[2] - x[5]
        dist = math.sqrt(d_x * d_x + d_y * d_y + d_z * d_z)
        d0 = p[0] + p[1] - dist
        n0, n1, n2 = d_x / dist, d_y / dist, d_z / dist
        l1, l2 = p[0] - 0.5 * d0, p[1] - 0.5 * d0
        # v_rel = v_a - v_c - l1 (w_a x n) - l2 (w_c x n)
        u0 = w[0] * l1 + w[3] * l2
        u1 = w[1] * l1 + w[4] * l2
        u2 = w[2] * l1 + w[5] * l2
        r0 = v[0] - v[3] - (u1 * n2 - u2 * n1)
        r1 = v[1] - v[4] - (u2 * n0 - u0 * n2)
        r2 = v[2] - v[5] - (u0 * n1 - u1 * n0)
        vn = r0 * n0 + r1 * n1 + r2 * n2
        t0, t1, t2 = r0 - vn * n0, r1 - vn * n1, r2 - vn * n2
        # the spring turned into the tangent plane, its length kept
        old = math.sqrt(sp0[0] ** 2 + sp0[1] ** 2 + sp0[2] ** 2)
        sn = sp0[0] * n0 + sp0[1] * n1 + sp0[2] * n2
        q0, q1, q2 = sp0[0] - sn * n0, sp0[1] - sn * n1, sp0[2] - sn * n2
        now = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2)
        f = old / now if now > 0 else 0.0
        q0, q1, q2 = f * q0 + h * t0, f * q1 + h * t1, f * q2 + h * t2
        dp = max(d0, 0.0)
        aa = math.sqrt(p[2] * dp)
        el = 4.0 / 3.0 * p[3] * aa * dp
        net = el - p[9] * math.pi * p[2] * dp
        kt = 8.0 * p[4] * aa
        size, limit = kt * math.sqrt(q0 * q0 + q1 * q1 + q2 * q2), p[7] * abs(el)
        c = min(1.0, limit / max(size, 1e-300)) if d0 > 0 else 0.0
        sp0[0], sp0[1], sp0[2] = c * q0, c * q1, c * q2
        f0, f1, f2 = -kt * sp0[0], -kt * sp0[1], -kt * sp0[2]
        lim0 = p[8] * p[2] * abs(el) if d0 > 0 else 0.0
        if d0 < p[10]:
            return s
        fa0, fa1, fa2 = net * n0 + f0, net * n1 + f1, net * n2 + f2
        for k in range(6):
            tq[k] = 0.0
        _cross_into(tq, 0, n0, n1, n2, f0, f1, f2, -l1)   # (-l1 n) x F_t on the api
        _cross_into(tq, 3, n0, n1, n2, f0, f1, f2, -l2)   # (l2 n) x (-F_t) on the carrier
        fc0, fc1, fc2 = -fa0, -fa1, -fa2
        lim1 = 0.0
        hh = x[5]
        d1 = p[1] - hh
        if d1 > 0.0:
            aa = math.sqrt(p[1] * d1)
            el = 4.0 / 3.0 * p[3] * aa * d1
            kt = 8.0 * p[4] * aa
            q0, q1 = sp1[0] + h * (v[3] - hh * w[4]), sp1[1] + h * (v[4] + hh * w[3])
            size, limit = kt * math.sqrt(q0 * q0 + q1 * q1), p[7] * el
            c = min(1.0, limit / max(size, 1e-300))
            sp1[0], sp1[1] = c * q0, c * q1
            g0, g1 = -kt * sp1[0], -kt * sp1[1]
            fc0 += g0
            fc1 += g1
            fc2 += el
            tq[3] += hh * g1   # (-hh e_z) x F_t
            tq[4] -= hh * g0
            lim1 = p[8] * p[1] * el
        else:
            sp1[0] = sp1[1] = 0.0
        a[0], a[1], a[2] = fa0 * p[11], fa1 * p[11], fa2 * p[11]
        a[3], a[4], a[5] = fc0 * p[12], fc1 * p[12], fc2 * p[12]
        for k in range(3):
            al[k] = tq[k] * p[13]
            al[3 + k] = tq[3 + k] * p[14]
        if h > 0 and lim0 > 0:
            # rolling parts of omega_rel: bond (w_a - w_c minus its normal part), wall (w_c
            # minus its z part)
            o0, o1, o2 = w[0] - w[3], w[1] - w[4], w[2] - w[5]
            on = o0 * n0 + o1 * n1 + o2 * n2
            rol[0], rol[1], rol[2] = o0 - on * n0, o1 - on * n1, o2 - on * n2
            rol[3], rol[4], rol[5] = w[3], w[4], 0.0
            _solve3(al, rol, t, n0, n1, n2, lim0, lim1, -1.0 / h, p[13], p[14])
        if s > 0:
            for k in range(6):
                v[k] += 0.5 * dt * a[k]
                w[k] += 0.5 * dt * al[k]
    return nsteps


@njit(inline="always")
def _solve3(al, rol, t, n0, n1, n2, lim0, lim1, target, ia, ic):
    """Projected Gauss-Seidel over the wall contact (the heavier) then the bond, from zero
    torques, until no torque moves by more than 1e-13 of its limit (at least two sweeps with
    two contacts), the torques applied to ``al`` in place."""
    for k in range(6):
        t[k] = 0.0
    contacts = 2 if lim1 > 0 else 1
    for sweep in range(200):
        change = -1.0
        for q in range(contacts):
            bond = q == contacts - 1
            if bond:
                e0 = al[0] - al[3]
                e1 = al[1] - al[4]
                e2 = al[2] - al[5]
                en = e0 * n0 + e1 * n1 + e2 * n2
                e0, e1, e2 = e0 - en * n0, e1 - en * n1, e2 - en * n2
                inv, lim, o = 1.0 / (ia + ic), lim0, 0
            else:
                e0, e1, e2 = al[3], al[4], 0.0
                inv, lim, o = 1.0 / ic, lim1, 3
            x0 = t[o] + inv * (target * rol[o] - e0)
            x1 = t[o + 1] + inv * (target * rol[o + 1] - e1)
            x2 = t[o + 2] + inv * (target * rol[o + 2] - e2)
            size = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
            shrink = min(1.0, lim / max(size, 1e-300))
            x0, x1, x2 = shrink * x0, shrink * x1, shrink * x2
            s0, s1, s2 = x0 - t[o], x1 - t[o + 1], x2 - t[o + 2]
            if bond:
                al[0] += s0 * ia
                al[1] += s1 * ia
                al[2] += s2 * ia
                al[3] -= s0 * ic
                al[4] -= s1 * ic
                al[5] -= s2 * ic
            else:
                al[3] += s0 * ic
                al[4] += s1 * ic
                al[5] += s2 * ic
            t[o], t[o + 1], t[o + 2] = x0, x1, x2
            change = max(change, math.sqrt(s0 * s0 + s1 * s1 + s2 * s2) - 1e-13 * lim)
        if contacts == 1 or (sweep > 0 and change <= 0.0):
            return


@njit(parallel=True)
def run3(X, V, W, P, dt, nsteps, out):
    for m in prange(X.shape[0]):
        out[m] = _member3(X[m].copy(), V[m].copy(), W[m].copy(), P[m], dt, nsteps)


@njit(parallel=True)
def run(X, V, W, P, dt, nsteps, out):
    for m in prange(X.shape[0]):
        out[m] = _member(X[m].copy(), V[m].copy(), W[m].copy(), P[m], dt, nsteps)


def main() -> None:
    ra, rc, rho, e, nu = 5e-6, 100e-6, 1500.0, 5e6, 0.2
    e_star = e / (2 * (1 - nu * nu))
    g_star = 1 / (2 * 2 * (2 - nu) * (1 + nu) / e)
    ma, mc = rho * 4 / 3 * math.pi * ra**3, rho * 4 / 3 * math.pi * rc**3
    r_star = 1 / (1 / ra + 1 / rc)
    f_e = 500 * ma * 9.81
    d_e = (9 * f_e**2 / (16 * e_star**2 * r_star)) ** (1 / 3)
    k = f_e / (math.pi * r_star * d_e)
    params = [ra, rc, r_star, e_star, g_star, 0, 0, 0.45, 0.3, k, 0.0, 1 / ma, 1 / mc,
              1 / (0.4 * ma * ra * ra), 1 / (0.4 * mc * rc * rc)]
    _same_motion(params, rc + ra - d_e, rc)
    out = {}
    for space, fn in (("", run), ("3d_", run3)):
        for batch in (1, 1024):
            P = np.tile(params, (batch, 1))
            if space:
                X = np.tile([rc + ra - d_e, 0.0, rc, 0.0, 0.0, rc], (batch, 1))
                V = np.tile([0.0, 0.0, -0.1, 0.0, 0.0, -0.1], (batch, 1))
                W = np.zeros((batch, 6))
            else:
                X = np.tile([rc + ra - d_e, rc, 0.0, rc], (batch, 1))
                V = np.tile([0.0, -0.1, 0.0, -0.1], (batch, 1))
                W = np.zeros((batch, 2))
            steps = np.zeros(batch, np.int64)
            fn(X, V, W, P, DT, 307, steps)
            best = min(_timed(fn, X, V, W, P, DT, 307, steps) for _ in range(5))
            out[space + str(batch)] = batch * float(np.mean(steps)) / best
    print(json.dumps(out) if "--json" in sys.argv else out)


def _same_motion(params, dist, rc, theta=0.6, v0=0.3) -> None:
    """The 3-D loop moves as the planar one (an API off the equator, which detaches): the
    same detachment step and the same positions and spins, to round-off."""
    p = np.array(params)
    x, z = dist * math.cos(theta), rc - dist * math.sin(theta)
    x2, v2, w2 = np.array([x, z, 0.0, rc]), np.array([0.0, -v0, 0.0, -v0]), np.zeros(2)
    x3 = np.array([x, 0.0, z, 0.0, 0.0, rc])
    v3, w3 = np.array([0.0, 0.0, -v0, 0.0, 0.0, -v0]), np.zeros(6)
    steps = _member(x2, v2, w2, p, DT, 10**4), _member3(x3, v3, w3, p, DT, 10**4)
    assert steps[0] == steps[1] < 10**4, steps
    assert np.allclose(x2, x3[[0, 2, 3, 5]], rtol=1e-12, atol=0), (x2, x3)
    assert np.allclose(w2, w3[[1, 4]], rtol=1e-9, atol=1e-12 * np.abs(w2).max()), (w2, w3)


def _timed(fn, *args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
