"""The paper's analytical escape-velocity model (Sec. 4, Appendix C.2–C.6).

An API particle adhered at angle theta on a carrier held still is given a
velocity v0 (theta = 0: equator, theta = pi/2: south pole, towards the
wall). It detaches if the kinetic energy of the normal component plus the
work of the centrifugal force of the tangential component exceed the
cohesion energy (Eqs. 21–23)::

    1/2 m v0^2 sin^2(theta) + m / (R_C + R_API) v0^2 cos^2(theta) * L >= E_coh

which gives (Eq. 24 = A54)::

    v_e = sqrt( E_coh / (m (L cos^2(theta) / (R_C + R_API) + 1/2 sin^2(theta))) )

Eq. 19 takes the centrifugal work over the path L = delta_0 (the initial,
equilibrium overlap) to *zero* overlap. For a law that breaks at a negative
overlap (JKR, VDW) the path to the break point is longer,
L = delta_E - delta_break. ``path="paper"`` (default) keeps the paper's
form; ``path="to_break"`` uses the consistent path. For SJKR both agree.

All functions broadcast over ``theta`` and over array-valued law or pair
parameters.
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as v
from .laws.base import CohesionLaw
from .materials import Pair

__all__ = [
    "PATHS",
    "centrifugal_path",
    "escape_velocity",
    "equatorial_escape_velocity",
    "south_pole_escape_velocity",
    "critical_angle",
    "uncovered_fraction",
]

PATHS = ("paper", "to_break")


def _check_pair(pair: Pair) -> None:
    if pair.is_wall:
        raise ValueError(
            "pair must be an API-carrier pair of two particles; the analytical model "
            "needs the carrier radius R_C (got a wall)"
        )


def _check_theta(theta):
    t = v.as_float(theta)
    v.check_value("theta", t, bool(np.all((np.asarray(t) >= 0) & (np.asarray(t) <= math.pi / 2))),
                  "in [0, pi/2] rad (0 = equator, pi/2 = south pole)")
    return t


def centrifugal_path(law: CohesionLaw, pair: Pair, path: str = "paper"):
    """The overlap change L over which the centrifugal force works (m), Eq. 19."""
    if path not in PATHS:
        raise ValueError(f"path must be one of {', '.join(map(repr, PATHS))}, got {path!r}")
    delta_0 = law.equilibrium_overlap(pair)
    if path == "paper":
        return delta_0  # Eq. 19: from delta_0 to zero overlap
    return delta_0 - law.break_overlap(pair)  # to the law's own break point


def escape_velocity(law: CohesionLaw, pair: Pair, theta, path: str = "paper"):
    """Escape velocity v_e (m/s) at angle ``theta`` (rad), Eq. 24 = A54.

    Parameters
    ----------
    law : CohesionLaw
        The API–carrier cohesion law (its closed-form energy, Eqs. 26–28).
    pair : Pair
        API (lighter body) and carrier.
    theta : float or array (rad)
        Angular position, 0 (equator) to pi/2 (south pole).
    path : {"paper", "to_break"}
        Path of the centrifugal work in Eq. 19; see the module notes.
    """
    _check_pair(pair)
    t = _check_theta(theta)
    energy = law.cohesion_energy(pair)
    lever = centrifugal_path(law, pair, path)
    mass = pair.lightest_mass
    denom = mass * (lever * np.cos(t) ** 2 / pair.contact_distance + 0.5 * np.sin(t) ** 2)
    return np.sqrt(energy / denom)


def equatorial_escape_velocity(law: CohesionLaw, pair: Pair, path: str = "paper"):
    """v_e at theta = 0 (m/s): Eq. 20 = A49, sqrt(E_coh (R_C + R_API) / (m delta_0))."""
    _check_pair(pair)
    return np.sqrt(law.cohesion_energy(pair) * pair.contact_distance
                   / (pair.lightest_mass * centrifugal_path(law, pair, path)))


def south_pole_escape_velocity(law: CohesionLaw, pair: Pair):
    """v_e at theta = pi/2 (m/s): Eq. 17 = A51, sqrt(2 E_coh / m)."""
    _check_pair(pair)
    return np.sqrt(2.0 * law.cohesion_energy(pair) / pair.lightest_mass)


def critical_angle(velocity, law: CohesionLaw, pair: Pair, path: str = "paper"):
    """theta_c (rad) above which an API detaches at impact speed ``velocity`` (A57).

    Inverts Eq. 25 exactly (A57; the small-angle form of A56 is not used).
    Below the south-pole escape velocity nothing detaches (theta_c = pi/2);
    above the equatorial one everything does (theta_c = 0).
    """
    vel = v.require_positive("velocity", velocity)
    v_eq = equatorial_escape_velocity(law, pair, path)
    v_sp = south_pole_escape_velocity(law, pair)
    ratio = ((v_eq / vel) ** 2 - 1.0) / ((v_eq / v_sp) ** 2 - 1.0)
    return np.arcsin(np.sqrt(np.clip(ratio, 0.0, 1.0)))


def uncovered_fraction(velocity, law: CohesionLaw, pair: Pair, path: str = "paper"):
    """Fraction S_r of the south hemisphere cleared of API at ``velocity`` (A58).

    S_r = 1 - sin(theta_c): the spherical cap between theta_c and the pole,
    relative to the hemisphere.
    """
    return 1.0 - np.sin(critical_angle(velocity, law, pair, path))
