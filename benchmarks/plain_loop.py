"""A yardstick, not part of granucoh: the wall scene written out by hand as one numba loop.

The planar wall scene at Bo = 500 (SJKR, Hertz-Mindlin without damping, CDT with the stick
treatment; the paper's Table 1 particles), each member from start to a fixed number of
steps, hand-coded the way one writes a single-purpose DEM loop: what the generated kernel's
speed is compared with in docs/benchmarks.md (the issue's "plain numba loop of the same
planar wall scene"). Its physics is a hand copy for this one law set only — granucoh never
runs it. Prints scene-steps/s at batch 1 and 1024 (2 threads, prange), best of 5.
"""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
from numba import njit, prange

SQ56 = math.sqrt(5.0 / 6.0)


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
    out = {}
    for batch in (1, 1024):
        P = np.tile(params, (batch, 1))
        X = np.tile([rc + ra - d_e, rc, 0.0, rc], (batch, 1))
        V = np.tile([0.0, -0.1, 0.0, -0.1], (batch, 1))
        W = np.zeros((batch, 2))
        steps = np.zeros(batch, np.int64)
        run(X, V, W, P, 2.6e-8, 307, steps)
        best = min(_timed(run, X, V, W, P, 2.6e-8, 307, steps) for _ in range(5))
        out[str(batch)] = batch * float(np.mean(steps)) / best
    print(json.dumps(out) if "--json" in sys.argv else out)


def _timed(fn, *args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
