"""The spin scene: a free carrier (no wall) spinning at omega, its API co-rotating.

Beyond the paper (its Sec. 5: "a rotational component may also influence the
detachment"). The carrier and the API rotate rigidly about their centre of mass
at the origin, at ``omega = v0`` (rad/s: the searched quantity of this scene is a
spin rate, reported as ``escape_spin_rate``) about y, the API at angle theta in
the x-z plane (theta does not matter: there is no wall, and with gravity on the pair falls
freely, which changes nothing between them); both bodies spin at omega, so
the contact starts without sliding or rolling. At t = 0 the API sits at its
static equilibrium overlap delta_E: the centrifugal load comes as a step (a
sudden spin-up). The scene ``spin_steady`` starts it instead at the overlap where
the bond holds the co-rotation (quasi-static: the limit of a slow spin-up), or at
the overlap of largest attraction where no such overlap exists.
:func:`granucoh.analytic.spin_escape_rate` gives both thresholds analytically.

One contact, ``bond``. The run ends at detachment or ``watch`` tau (default 10)
after the start; tau is the period of the API's normal oscillation at delta_E.
"""

from __future__ import annotations

import numpy as np

from ..model.system import System
from .base import (Model, Scales, StopRule, make_contact, make_state, normal_period,
                   refuse_unused, space_of, standard_bodies)

NAME = "spin"
SUMMARY = ("a free carrier spinning at omega = v0 (rad/s), the API co-rotating from its "
           "static equilibrium (sudden spin-up)")
WATCH = 10.0
#: What the search's v0 means in this scene, and the key it is reported under.
SEARCHED = {"name": "spin rate", "symbol": "omega_e", "key": "escape_spin_rate",
            "unit": "rad/s"}
#: Overlap samples along the bonded branch for the steady start.
GRID = 2001
START = "sudden"


def validate(scene) -> None:
    if not scene.planar:
        raise ValueError("the spin scene is planar (spin about y, the API in the x-z plane)")
    refuse_unused(scene, "no wall, the spin about y", ("alpha", "phi"))
    if any(np.any(np.asarray(w) != 0) for w in scene.spin):
        raise ValueError("spin: in the spin scenes the spin rate is v0 (rad/s, about y) and "
                         "the search's variable; leave --spin unset")


def _radius_sum(scene):
    return scene.carrier.radius + scene.api.radius


def _steady_overlap(bond, scene, mu, omega):
    """The overlap where the attraction holds the co-rotation, on the stable branch (between
    the equilibrium and the largest attraction); the largest attraction's where none does."""
    from ..analytic import bonded_branch

    d_e = np.asarray(bond.equilibrium_overlap(), dtype=float)
    grid = bonded_branch(d_e, bond.normal.break_overlap(), GRID)
    need = -np.asarray(bond.net_normal_force(grid), dtype=float) / (_radius_sum(scene) - grid)
    top = np.take_along_axis(grid, np.argmax(need, axis=0)[None], axis=0)[0]
    target = mu * np.asarray(omega, dtype=float) ** 2
    lo, hi = np.broadcast_to(top, np.broadcast(top, target).shape).copy(), \
        np.broadcast_to(d_e, np.broadcast(d_e, target).shape).copy()
    for _ in range(60):  # bisection: -F/d rises from 0 at delta_E to its top at `top`
        mid = 0.5 * (lo + hi)
        short = -np.asarray(bond.net_normal_force(mid), dtype=float) / (
            _radius_sum(scene) - mid) < target
        hi, lo = np.where(short, mid, hi), np.where(short, lo, mid)
    return 0.5 * (lo + hi)


def build(scene, start: str = START) -> Model:
    sp = space_of(scene)
    bodies = standard_bodies(scene, carrier="free", wall=False)
    bond = make_contact(scene, bodies, "api-carrier", "bond", "api", "carrier",
                        scene.api_carrier_pair(), scene.cohesion, track_bond=True)
    system = System(sp, bodies, (bond,), scene.gravity_value, scene.batch_shape())
    pair = scene.api_carrier_pair()
    mu, omega = pair.effective_mass, scene.v0
    d_e = bond.model.equilibrium_overlap()
    delta = d_e if start == "sudden" else _steady_overlap(bond.model, scene, mu, omega)
    dist = _radius_sum(scene) - delta
    m_a, m_c = scene.api.mass, scene.carrier.mass
    ux, uz = np.cos(scene.theta), -np.sin(scene.theta)
    ra_x, ra_z = m_c / (m_a + m_c) * dist * ux, m_c / (m_a + m_c) * dist * uz
    rc_x, rc_z = -m_a / (m_a + m_c) * dist * ux, -m_a / (m_a + m_c) * dist * uz
    # rigid rotation about y through the centre of mass: v = omega x r = (omega z, -omega x)
    state = make_state(system, [(ra_x, ra_z), (rc_x, rc_z)],
                       [(omega * ra_z, -omega * ra_x), (omega * rc_z, -omega * rc_x)],
                       [(omega,), (omega,)], bonded=("bond",))
    period = normal_period(bond.model, d_e, mu, 1.0 / np.max(omega))
    travel = np.asarray(delta - bond.model.normal.break_overlap(), dtype=float)
    energy = pair.effective_mass * omega**2 * dist * travel  # the centrifugal work to break
    scales = Scales(time=np.broadcast_to(period, system.batch_shape).astype(float),
                    period=period, length=np.where(d_e > 0, d_e, 1e-3 * scene.api.radius),
                    speed=omega * dist, spin=omega, torque=scene.torque_scale(),
                    overlaps={"bond": 2.0 * d_e}, detach_travel=np.maximum(travel, 1e-3 * d_e),
                    detach_speed=np.sqrt(2.0 * energy / mu))
    return Model(scene, system, state, StopRule("bond", None, scene.watch or WATCH), scales)


def default_bracket(scene, start: str = START):
    """[omega/4, 2 omega] (rad/s) around the analytical threshold of this start."""
    from ..analytic import spin_escape_rate

    pair = scene.api_carrier_pair()
    try:
        est = spin_escape_rate(scene.cohesion, pair, start)
    except ValueError:  # a large overlap: the pull-off force over mu d as the first guess
        est = np.sqrt(scene.cohesion.pull_off_force(pair)
                      / (pair.effective_mass * _radius_sum(scene)))
    return 0.25 * est, 2.0 * est
