"""The analytical model extended to oblique impacts, spin and any API position.

Beyond the paper (its Sec. 5 names oblique impacts and rotation as future work): a
rigid-body impact of the carrier on the wall gives the carrier a velocity and spin jump;
the API, which moved with the carrier as a rigid body, keeps its velocity through the
(instantaneous) jump, and Eq. 24's energy balance is applied to its velocity relative to
the carrier's centre. Our extension, with its assumptions stated:

1. **The jump** (Brach 1991; Johnson 1985, Sec. 11.4 for the sliding/sticking switch).
   The carrier (mass M, radius R, solid sphere I = 2/5 M R^2) meets the wall z = 0 at
   v = v0 (sin alpha, 0, -cos alpha) with spin omega_0. Normal impulse
   J_n = M (1 + e) v_n, v_n = v0 cos alpha. The contact point slips at
   u = v_t + omega_0 x (-R z); a tangential impulse J_t changes u by (7/2) J_t / M, so the
   carrier sticks (leaves rolling) if (2/7) ``|u|`` <= mu (1 + e) v_n and slides otherwise:
   ``J_t = -M min((2/7) |u|, mu (1 + e) v_n) u / |u|``. Then
   dv = (1 + e) v_n z + J_t / M and domega = -(5 / (2 M R)) z x J_t: for omega_0 = 0 a
   carrier that sticks leaves rolling at (5/7) v_t (Appendix A's limit), one that slides
   with v_t' = v_t - mu (1 + e) v_n and R omega' = (5/2) mu (1 + e) v_n.
   ``jump="rigid"`` uses the wall contact's restitution e; ``jump="paper"`` stops the
   carrier dead, dv = -v and no spin jump, so the API's velocity relative to the carrier
   is the impact velocity itself, as the paper applies Eqs. 24-25 to impact speeds in its
   Sec. 4.8 (for a normal impact: e = 0).
2. **The API's relative motion.** At r = d n from the carrier's centre (d = R_C + R_API,
   n = (cos theta cos phi, cos theta sin phi, -sin theta): theta the elevation below the
   equator, phi the azimuth from the direction of sliding, as in the oblique scene),
   its velocity relative to the carrier's centre after the jump is
   u = omega_0 x r - dv: normal part u_n = u . n (> 0 pulls the bond), tangential u_t.
3. **Eq. 24's balance** (Eqs. 21-23): it detaches if
   1/2 m u_n^2 f + m ``|u_t|^2`` / d L >= E_coh, with L the centrifugal path (Eq. 19,
   ``path`` as in :mod:`granucoh.analytic`) and f = 1 for a pull (u_n > 0) and
   f = e_pp^2 for a push (the bond's contact gives back e_pp^2 of the energy before it
   pulls: an assumption, exact for the paper's e = 1). The tangential term holds the
   centrifugal load of the spin that remains, since u_t includes omega_0 x r.

The jump is instantaneous; in DEM the carrier-wall contact lasts tens of microseconds, which
is long against the API's bond period where the bond is stiff, so the shortcut errs most
there (see docs/beyond.md's comparison with DEM). Every function broadcasts over all of its
array arguments (positions, angles, speeds, laws).
"""

from __future__ import annotations

import numpy as np

from .analytic import _check_pair, centrifugal_path
from .laws.base import CohesionLaw
from .core.materials import Pair

__all__ = ["JUMPS", "carrier_jump", "energy_ratio", "escape_velocity", "speed_factor",
           "detaches"]

JUMPS = ("rigid", "paper")


def _vector(spin):
    w = [np.asarray(c, dtype=float) for c in spin]
    if len(w) != 3:
        raise ValueError(f"spin must have three components (rad/s), got {spin!r}")
    return w


def carrier_jump(v0, alpha, radius, restitution=1.0, friction=0.45, spin=(0.0, 0.0, 0.0),
                 jump: str = "rigid"):
    """The carrier's velocity and spin jump of a rigid-body impact (module notes, item 1):
    (dv as three arrays (m/s), domega as three arrays (rad/s), sliding: bool array).

    Examples
    --------
    >>> from granucoh.impact import carrier_jump
    >>> dv, dw, slides = carrier_jump(1.0, 0.0, 100e-6)  # normal, elastic, 1 m/s
    >>> [float(x) for x in dv], bool(slides)  # the rebound: 2 m/s upwards
    ([-0.0, -0.0, 2.0], False)
    """
    _check_jump(jump)
    v0, alpha = np.asarray(v0, dtype=float), np.asarray(alpha, dtype=float)
    wx, wy, wz = _vector(spin)
    if jump == "paper":  # the carrier stops: dv = -v, no spin jump
        zero = 0.0 * v0 * alpha
        return ((-v0 * np.sin(alpha), zero, v0 * np.cos(alpha)), (zero, zero, zero),
                np.zeros(np.shape(zero), bool))
    e = np.asarray(restitution, dtype=float)
    vn, vt = v0 * np.cos(alpha), v0 * np.sin(alpha)
    # slip of the contact point -R z: u = v_t + omega x (-R z) = (vt - R wy, R wx)
    ux, uy = vt - radius * wy, radius * wx
    slip = np.hypot(ux, uy)
    limit = np.asarray(friction, dtype=float) * (1.0 + e) * vn
    jt = np.minimum(2.0 / 7.0 * slip, limit)  # |J_t| / M
    unit_x = np.where(slip > 0, ux / np.where(slip > 0, slip, 1.0), 0.0)
    unit_y = np.where(slip > 0, uy / np.where(slip > 0, slip, 1.0), 0.0)
    jx, jy = -jt * unit_x, -jt * unit_y
    dv = (jx, jy, (1.0 + e) * vn + 0.0 * jx)
    k = 5.0 / (2.0 * radius)  # domega = -(5 / (2 M R)) z x J_t, z x J = (-J_y, J_x, 0)
    dw = (k * jy, -k * jx, 0.0 * jx)
    return dv, dw, 2.0 / 7.0 * slip > limit


def _relative_no_spin(v0, alpha, theta, phi, restitution, friction, jump):
    """(u_n, |u_t|^2) without initial spin: the slip is v_t along x, so dv = (-j, 0, jz) with
    j = min((2/7) v_t, mu (1 + e) v_n) and jz = (1 + e) v_n (rigid), or j = v_t, jz = v_n
    (paper: the carrier stops); the same numbers as the general path, fewer steps."""
    vn, vt = v0 * np.cos(alpha), v0 * np.sin(alpha)
    if jump == "paper":
        j, jz = vt, vn
    else:
        jz = (1.0 + np.asarray(restitution, dtype=float)) * vn
        j = np.minimum((2.0 / 7.0) * vt, np.asarray(friction, dtype=float) * jz)
    ct = np.cos(theta)
    u_n = j * ct * np.cos(phi) + jz * np.sin(theta)  # -(dv . n)
    return u_n, np.maximum(j * j + jz * jz - u_n * u_n, 0.0)


def _check_jump(jump) -> None:
    if jump not in JUMPS:
        raise ValueError(f"jump must be one of {', '.join(map(repr, JUMPS))}, got {jump!r}")


def _relative(v0, alpha, theta, phi, d, restitution, friction, spin, radius, jump):
    _check_jump(jump)
    if all(np.ndim(c) == 0 and float(c) == 0.0 for c in _vector(spin)):
        return _relative_no_spin(np.asarray(v0, dtype=float), np.asarray(alpha, dtype=float),
                                 theta, phi, restitution, friction, jump)
    dv, _, _ = carrier_jump(v0, alpha, radius, restitution, friction, spin, jump)
    ct, st = np.cos(theta), np.sin(theta)
    n = (ct * np.cos(phi), ct * np.sin(phi), -st)
    r = tuple(d * c for c in n)
    wx, wy, wz = _vector(spin)
    spin_v = (wy * r[2] - wz * r[1], wz * r[0] - wx * r[2], wx * r[1] - wy * r[0])
    u = tuple(s - j for s, j in zip(spin_v, dv))
    u_n = sum(a * b for a, b in zip(u, n))
    u_t2 = sum(a * a for a in u) - u_n**2
    return u_n, np.maximum(u_t2, 0.0)


def energy_ratio(law: CohesionLaw, pair: Pair, v0, alpha, theta, phi=0.0, restitution=1.0,
                 friction=0.45, spin=(0.0, 0.0, 0.0), api_restitution=1.0,
                 jump: str = "rigid", path: str = "paper"):
    """(1/2 m u_n^2 f + m ``|u_t|^2`` L / d) / E_coh (module notes): >= 1 detaches.

    ``v0`` (m/s) and ``alpha`` (rad, 0 normal) of the impact; ``theta``, ``phi`` (rad) the
    API's position; ``restitution`` and ``friction`` of the carrier-wall contact; ``spin``
    the carrier's spin before the impact (rad/s); ``api_restitution`` e_pp of the bond.

    Examples
    --------
    >>> from granucoh import cohesion_law, paper_pair
    >>> from granucoh.impact import energy_ratio
    >>> pair = paper_pair()
    >>> round(float(energy_ratio(cohesion_law("sjkr", 500, pair), pair, 0.3, 0.0, 0.0)), 2)
    6.99
    """
    _check_pair(pair)
    m, d = pair.lightest_mass, pair.first.radius + pair.second.radius
    u_n, u_t2 = _relative(v0, alpha, theta, phi, d, restitution, friction, spin,
                          pair.second.radius, jump)
    e_pp = np.asarray(api_restitution, dtype=float)
    normal = u_n * u_n if e_pp.ndim == 0 and e_pp == 1.0 else \
        u_n * u_n * np.where(u_n > 0, 1.0, e_pp**2)
    energy = law.cohesion_energy(pair)
    # Eqs. 21-23: (1/2 m u_n^2 f + m u_t^2 L / d) / E_coh, the constants folded first
    return normal * (0.5 * m / energy) + u_t2 * (m * centrifugal_path(law, pair, path)
                                                / (d * energy))


def escape_velocity(law: CohesionLaw, pair: Pair, alpha, theta, phi=0.0, restitution=1.0,
                    friction=0.45, api_restitution=1.0, jump: str = "rigid",
                    path: str = "paper"):
    """The impact speed v_e (m/s) at which the API at (theta, phi) comes off, without
    initial spin. Every term scales with v0^2 (the switch between sticking and sliding
    depends on alpha only), so v_e = 1 / sqrt(ratio at v0 = 1 m/s).

    Examples
    --------
    >>> from granucoh import cohesion_law, equatorial_escape_velocity, paper_pair
    >>> from granucoh.impact import escape_velocity
    >>> pair = paper_pair()
    >>> law = cohesion_law("sjkr", 500, pair)
    >>> ours = escape_velocity(law, pair, 0.0, 0.0, jump="paper")  # the paper's jump: Eq. 20
    >>> bool(abs(ours - equatorial_escape_velocity(law, pair)) < 1e-12)
    True
    """
    return speed_factor(energy_ratio(law, pair, 1.0, alpha, theta, phi, restitution, friction,
                                     api_restitution=api_restitution, jump=jump, path=path))


def speed_factor(ratio):
    """v_e / v0 from the energy ratio at v0 (every term scales with v0^2): 1 / sqrt(ratio),
    infinite where the impact loads the bond not at all.

    Examples
    --------
    >>> from granucoh.impact import speed_factor
    >>> float(speed_factor(4.0))  # four times the energy needed: half the speed
    0.5
    """
    ratio = np.asarray(ratio, dtype=float)
    return np.where(ratio > 0, 1.0 / np.sqrt(np.where(ratio > 0, ratio, 1.0)), np.inf)


def detaches(law: CohesionLaw, pair: Pair, v0, alpha, theta, phi=0.0, **options):
    """True where the API comes off (:func:`energy_ratio` >= 1).

    Examples
    --------
    >>> from granucoh import cohesion_law, paper_pair
    >>> from granucoh.impact import detaches
    >>> pair = paper_pair()
    >>> bool(detaches(cohesion_law("sjkr", 500, pair), pair, 0.3, 0.0, 0.0))
    True
    """
    return energy_ratio(law, pair, v0, alpha, theta, phi, **options) >= 1.0
