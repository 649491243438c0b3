"""The fixed-step algorithm for one scene on Python floats: the single-run fast path.

At batch size 1 NumPy's per-call overhead dominates (a step of the batched
kernel costs ~75 us, the same step on floats ~8 us; ``benchmarks/scalar_loop.py``
measures both), so :class:`~granucoh.integrators.FixedStep` runs a single,
unrecorded, planar wall or impulsive scene here. It is the same algorithm as
the batched kernel — velocity Verlet, LIGGGHTS-rescaled tangential spring, CDT
with stick detection, the same stop rule — with the Hertz–Mindlin contact law
and CDT inlined; the cohesion law is called through its own methods, so every
law (JKR's hysteresis, VDW, plugins) works here too. Scenes this path does not
cover (another contact or rolling law, a batch, a recorded trajectory, 3-D,
the slide scene) take the batched kernel. ``tests/test_scalar.py`` holds the
two paths to the same results.
"""

from __future__ import annotations

import math

from ..laws.hertz_mindlin import SQRT_5_6, HertzMindlin, damping_ratio
from ..laws.rolling import ConstantDirectionalTorque
from ..scene import FIXED_CARRIER, WALL, Model
from .result import NumericalError

__all__ = ["supports", "run_scalar"]


def supports(model: Model, record: bool, cdt: str) -> bool:
    """True if the scalar path covers this run.

    Undamped, frictionless runs without rolling resistance stay on the batched
    kernel, which watches their energy for signs of instability.
    """
    cs = model.contacts
    return (not record and model.batch_shape == () and model.planar
            and model.scene.kind in ("wall", "impulsive") and cdt == "stick"
            and all(type(c.contact) is HertzMindlin
                    and (c.rolling is None or type(c.rolling) is ConstantDirectionalTorque)
                    for c in cs)
            and any(c.damping or c.friction or c.rolling is not None for c in cs))


class _Contact:
    """Per-contact constants and history on floats."""

    def __init__(self, c, model: Model):
        p = c.pair
        self.spec = c
        self.first, self.second = c.first, c.second
        self.r, self.e, self.g = float(p.effective_radius), float(p.effective_modulus), \
            float(p.effective_shear_modulus)
        self.m = float(p.effective_mass)
        self.mu, self.mu_r = float(p.static_friction), float(p.rolling_friction)
        self.beta = float(damping_ratio(p.restitution)) if c.damping else 0.0
        self.coh = c.cohesion
        self.cap_option = c.contact.cap_force
        self.pull = float(c.cohesion.pull_off_force(p)) if c.cohesion is not None else 0.0
        self.reach = c.reach
        self.break_overlap = float(c.break_overlap())
        self.xi = 0.0
        self.bonded = bool(c.detachment)
        self.radius_second = (model.scene.carrier.radius if c.second == FIXED_CARRIER
                              else model.radius[c.second] if c.second >= 0 else 0.0)


def run_scalar(model: Model, dt: float, max_steps: int):
    """(detached, detach_time, end_time, leave_time, reason, tau, steps) of one scene."""
    s = model.scene
    nb = model.n_bodies
    radius = [float(r) for r in model.radius]
    mass = [float(m) for m in model.mass]
    inertia = [float(i) for i in model.inertia]
    st = model.initial_state()
    x, z = [float(a) for a in st["x"]], [float(a) for a in st["z"]]
    vx, vz, w = [float(a) for a in st["vx"]], [float(a) for a in st["vz"]], [0.0] * nb
    contacts = [_Contact(c, model) for c in model.contacts]
    gravity = model.gravity

    def forces(spring_dt):
        fx, fz, tq = [0.0] * nb, [0.0] * nb, [0.0] * nb
        overlaps = []
        cdt = []
        for c in contacts:
            i, j = c.first, c.second
            ri = radius[i]
            if j == WALL:
                d = ri - z[i]
                nx, nz, li, lj = 0.0, 1.0, z[i], 0.0
                rvx, rvz, wj = vx[i], vz[i], 0.0
            else:
                if j == FIXED_CARRIER:
                    xj = zj = vxj = vzj = wj = 0.0
                else:
                    xj, zj, vxj, vzj, wj = x[j], z[j], vx[j], vz[j], w[j]
                dx, dz = x[i] - xj, z[i] - zj
                dist = math.sqrt(dx * dx + dz * dz)
                d = ri + c.radius_second - dist
                nx, nz = dx / dist, dz / dist
                li, lj = ri - 0.5 * d, c.radius_second - 0.5 * d
                rvx, rvz = vx[i] - vxj, vz[i] - vzj
            overlaps.append(d)
            if d < c.reach:
                c.xi = 0.0
                continue
            rate = -(rvx * nx + rvz * nz)
            vt = rvz * nx - rvx * nz + w[i] * li + wj * lj
            root = math.sqrt(c.r * d) if d > 0 else 0.0
            hertz = 4.0 / 3.0 * c.e * root * d if d > 0 else 0.0  # Eq. 4
            if c.coh is None:
                elastic = hertz
            elif c.coh.replaces_elastic:
                elastic = float(c.coh.normal_force(d, c.spec.pair, c.bonded))
            else:
                elastic = hertz - float(c.coh.cohesive_force(d, c.spec.pair))
            damping = 2.0 * SQRT_5_6 * c.beta * math.sqrt(2.0 * c.e * root * c.m) * rate \
                if c.beta else 0.0
            if c.cap_option == "contact":
                cap = abs(hertz + damping)
            elif c.cap_option == "net":
                cap = abs(elastic + damping)
            else:
                cap = abs(elastic + damping + 2.0 * c.pull)
            fn = elastic + damping
            ft = 0.0
            if c.spec.friction and d > 0:
                s_t = 8.0 * c.g * root  # Eq. 5
                xi = c.xi + vt * spring_dt
                lim = c.mu * cap
                if abs(s_t * xi) > lim:  # slip: rescale to the Coulomb limit, no dashpot
                    xi *= lim / abs(s_t * xi)
                    ft = -s_t * xi
                else:
                    ft = -s_t * xi - (2.0 * SQRT_5_6 * c.beta * math.sqrt(s_t * c.m) * vt
                                      if c.beta else 0.0)
                c.xi = xi
            else:
                c.xi = 0.0
            f_x, f_z = fn * nx - ft * nz, fn * nz + ft * nx
            fx[i] += f_x
            fz[i] += f_z
            tq[i] += li * ft
            if j >= 0:
                fx[j] -= f_x
                fz[j] -= f_z
                tq[j] += lj * ft
            if c.spec.rolling is not None and d > 0:
                cdt.append((c, c.mu_r * c.r * cap))
        ax = [fx[b] / mass[b] for b in range(nb)]
        az = [fz[b] / mass[b] - gravity for b in range(nb)]
        alpha = [tq[b] / inertia[b] for b in range(nb)]
        base = list(alpha)
        for c, t_max in cdt:  # stick detection, from the accelerations without CDT
            i, j = c.first, c.second
            inv = 1.0 / inertia[i] + (1.0 / inertia[j] if j >= 0 else 0.0)
            w_rel = w[i] - (w[j] if j >= 0 else 0.0)
            drive = base[i] - (base[j] if j >= 0 else 0.0)
            tr = max(-t_max, min(t_max, -(w_rel / dt + drive) / inv))
            alpha[i] += tr / inertia[i]
            if j >= 0:
                alpha[j] -= tr / inertia[j]
        return ax, az, alpha, overlaps

    ax, az, alpha, overlaps = forces(0.0)
    tau = float(model.characteristic_time())
    wall = s.kind == "wall"
    t_stop = math.inf if wall else model.watch * tau
    t_cap = 50.0 * tau if wall else t_stop
    det = model.detachment_index
    c_det = contacts[det]
    prev, prev_cw = overlaps[det], (overlaps[1] if wall else 0.0)
    leave = math.nan
    t, steps = 0.0, 0
    half = 0.5 * dt
    while True:
        for b in range(nb):
            vx[b] += half * ax[b]
            vz[b] += half * az[b]
            w[b] += half * alpha[b]
            x[b] += dt * vx[b]
            z[b] += dt * vz[b]
        t += dt
        steps += 1
        if steps > max_steps:
            raise NumericalError(
                f"fixed-step run exceeded max_steps={max_steps} at t = {t:.6g} s "
                f"(dt = {dt:g} s); raise max_steps or check the stop rule")
        ax, az, alpha, overlaps = forces(dt)
        for b in range(nb):
            vx[b] += half * ax[b]
            vz[b] += half * az[b]
            w[b] += half * alpha[b]
        for c, d in zip(contacts, overlaps):
            if c.spec.hysteresis:
                c.bonded = d >= c.break_overlap if c.bonded else d >= 0.0
        if not all(math.isfinite(q) for q in (*z, *vz)):
            raise NumericalError(f"non-finite state at t = {t:.6g} s (step {steps}, "
                                 f"dt = {dt:g} s): the integration diverged")
        d0 = overlaps[det]
        broken = (not c_det.bonded) if c_det.spec.hysteresis else d0 < c_det.break_overlap
        if broken:
            frac = min(max((prev - c_det.break_overlap) / (prev - d0), 0.0), 1.0) \
                if prev != d0 else 1.0
            return True, t - dt + frac * dt, t, leave, "detached", tau, steps
        prev = d0
        if wall:
            d_cw = overlaps[1]
            if d_cw <= 0.0 < prev_cw and math.isnan(leave):
                leave = t - dt + dt * prev_cw / (prev_cw - d_cw)
                t_stop = leave + model.watch * tau
            prev_cw = d_cw
        if t >= t_stop:
            return False, math.nan, t, leave, "watch", tau, steps
        if t >= t_cap:
            return False, math.nan, t, leave, "timeout", tau, steps
