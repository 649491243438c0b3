"""The energy ledger: mechanical energy and dissipated work, shared by both integrators.

total = kinetic (translational + rotational) + elastic + cohesive
        + damping + tangential + rolling

``elastic`` is the Hertz energy 8/15 E* sqrt(R*) delta^2.5 of every contact
(for JKR its Hertz part), ``cohesive`` the rest of the cohesion law's
potential (:meth:`CohesionLaw.potential_energy`, zero at the break point).
The last three are work *taken out* of the bodies by the normal dashpot,
the tangential force (sliding friction plus what the tangential spring holds
at that moment) and the rolling resistance. For an exact integration the total
is constant; its drift measures the integrator's error.
"""

from __future__ import annotations

import numpy as np

from .laws.base import hertz_potential
from .scene import Model

__all__ = ["mechanical_energy", "dissipation_rates", "dissipation_pairs", "trapezoid_work",
           "ENERGY_KEYS"]

ENERGY_KEYS = ("kinetic_translational", "kinetic_rotational", "elastic", "cohesive",
               "damping", "tangential", "rolling", "total")


def mechanical_energy(model: Model, st: dict, info: list, bonded: list) -> dict:
    m, inertia = model.mass_array, model.inertia_array
    speeds = [vel for vel, _ in model.kicks if vel.startswith("v")]
    spins = [vel for vel, _ in model.kicks if not vel.startswith("v")]
    kin_t = 0.5 * np.sum(m * sum(st[k] ** 2 for k in speeds), axis=0)
    kin_r = 0.5 * np.sum(inertia * sum(st[k] ** 2 for k in spins), axis=0)
    elastic = 0.0
    cohesive = 0.0
    for n, (c, (k, _nf, _ft, _tr)) in enumerate(zip(model.contacts, info)):
        e_el = hertz_potential(k.overlap, c.pair.effective_radius, c.pair.effective_modulus)
        elastic = elastic + e_el
        coh = c.cohesion
        if coh is None:
            continue
        if coh.replaces_elastic:
            on = np.asarray(bonded[n]) | (k.overlap >= 0)
            cohesive = cohesive + np.where(on, coh.potential_energy(k.overlap, c.pair) - e_el, 0.0)
        else:
            cohesive = cohesive + coh.cohesive_potential(k.overlap, c.pair)
    return {"kinetic_translational": kin_t, "kinetic_rotational": kin_r,
            "elastic": elastic + 0.0 * kin_t, "cohesive": cohesive + 0.0 * kin_t}


def _dot(a, b):
    """a * b for scalars per contact (planar), the dot product for 3-tuples (3-D)."""
    if isinstance(a, tuple) or isinstance(b, tuple):
        return sum(x * y for x, y in zip(a, b))
    return a * b


def _neg(a):
    return tuple(-x for x in a) if isinstance(a, tuple) else -a


def dissipation_pairs(info: list) -> dict:
    """Per contact, the (generalised force, velocity) pairs whose product is a dissipation rate."""
    return {"damping": [(nf.damping, k.rate) for k, nf, ft, tr in info],
            "tangential": [(_neg(ft), k.sliding_velocity) for k, nf, ft, tr in info],
            "rolling": [(_neg(tr), k.relative_omega) for k, nf, ft, tr in info]}


def trapezoid_work(before: list, after: list, dt: float) -> dict:
    """Work over one fixed step: average of the forces at both ends times the step's motion.

    For a spring this telescopes exactly (1/2 k (x1 + x0)(x1 - x0) = 1/2 k (x1^2 - x0^2)),
    where the one-sided F(t + dt) * dx would book a spurious 1/2 k dx^2 every step.
    """
    out = {}
    for key in after:
        out[key] = sum(0.5 * dt * (_dot(f0, v1) + _dot(f1, v1))
                       for (f0, _), (f1, v1) in zip(before[key], after[key]))
    return out


def dissipation_rates(model: Model, info: list) -> dict:
    """Power taken out of the bodies by damping, tangential forces and rolling resistance (W)."""
    damping = tangential = rolling = 0.0
    for k, nf, ft, tr in info:
        damping = damping + nf.damping * k.rate
        tangential = tangential - _dot(ft, k.sliding_velocity)
        rolling = rolling - _dot(tr, k.relative_omega)
    return {"damping": damping, "tangential": tangential, "rolling": rolling}
