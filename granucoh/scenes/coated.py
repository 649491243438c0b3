"""The coated scene: a carrier with N APIs strikes the wall, every bond's break reported.

The carrier (Table 1's) touches the wall z = 0 at t = 0, moving at v0 towards it as in the
wall scene; ``apis`` APIs sit on it on a Fibonacci lattice (González 2010: point k at height
z_k = 1 - (2k + 1)/N of the unit sphere, azimuth k times the golden angle), each at its
bond's equilibrium overlap. It is written as a layout of the bodies scene
(:mod:`granucoh.scenes.bodies`), which builds and runs it; its contacts:

* ``api_K_bond``: API K–carrier, the scene's cohesion law (``api_carrier`` pair);
* ``carrier_wall``;
* ``api_K_wall``: for the APIs whose gap to the wall at t = 0 is at most the carrier's
  radius (the carrier's squeeze into the wall is always less: an overlap beyond a radius is
  refused), the cohesion law too with ``wall_cohesion`` (``api_wall`` pair);
* ``api_K_api_L``: for the neighbours that start within :data:`API_REACH` API radii of each
  other (``api_api`` pair).

That is the scene's broad phase from its geometry: a bonded API keeps its place on the
carrier to within its bond's stretch, far less than an API radius; an API that comes off
flies away from the carrier, so an API meeting one that starts farther away, or the wall
from the upper hemisphere, is not modelled. During the run the engine's own broad phase
evaluates a listed contact only while its bodies are within its reach.

The stop rule's event is the last bond to break (mode ``"all"``): the escape search finds
the smallest speed at which the carrier loses every API, and a run goes on through the
earlier breaks to ``watch`` tau (default 1) after the carrier leaves the wall (at most 50
tau), reporting each bond's break and its time (``RunResult.bonds``). It runs on both paths;
compiled, on the contact-looped kernel (:mod:`granucoh.jit.looped`), whose cost grows
linearly with the contacts.
"""

from __future__ import annotations

import math

import attrs
import numpy as np

from . import bodies, wall
from .base import refuse_unused

NAME = "coated"
SUMMARY = ("a carrier with N APIs on a Fibonacci lattice strikes the wall; every bond's break "
           "is reported (the search: the speed that strips every API)")
PAIRS = ("api_carrier", "carrier_wall", "api_wall", "api_api")
#: The most APIs a carrier may carry.
MAX_APIS = 5000
#: API–API contacts are listed for neighbours that start within this many API radii.
API_REACH = 0.5
SEARCHED = {"name": "escape velocity of every API", "symbol": "v_all", "key": "escape_velocity",
            "unit": "m/s", "happened": "lost every API", "happens": "loses every API",
            "not_happened": "keeping an API", "body": "carrier"}
GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))


def lattice(n: int, lowest: float = 1.0) -> list[tuple[float, float]]:
    """(theta below the equator, azimuth phi) (rad) of ``n`` points on a Fibonacci lattice
    (González 2010, Math. Geosci. 42:49) over the zone of heights z in [-lowest, 1] of the
    unit sphere: z_k = 1 - (1 + lowest)(2k + 1)/(2n), azimuths k times the golden angle, so
    that every point covers about the same area (``lowest`` = 1: the whole sphere).

    Examples
    --------
    >>> import numpy as np
    >>> from granucoh.scenes.coated import lattice
    >>> places = lattice(100)  # (theta, phi) of 100 APIs, uniform by area
    >>> len(places), bool(np.all(np.abs([t for t, _ in places]) <= np.pi / 2))
    (100, True)
    """
    out = []
    for k in range(n):
        z = 1.0 - (1.0 + lowest) * (2.0 * k + 1.0) / (2.0 * n)
        out.append((-math.asin(z), math.remainder(k * GOLDEN_ANGLE, 2.0 * math.pi)))
    return out


def _overlap(scene) -> float:
    """The API–carrier bond's equilibrium overlap (m)."""
    return float(np.max(scene.cohesion.equilibrium_overlap(scene.api_carrier_pair())))


def sites(scene, n: int | None = None) -> list[tuple[float, float]]:
    """The (theta, phi) of ``n`` APIs (default: the scene's) on the carrier: the lattice
    over the zone where an API at its bond's equilibrium overlap starts clear of the wall
    the carrier touches (as the wall scene's theta limit)."""
    d_e = _overlap(scene)
    rc, ra = float(scene.carrier.radius), float(scene.api.radius)
    return lattice(scene.apis if n is None else n,
                   min(1.0, wall.highest_sin_theta(rc, ra, d_e)))


def _unit(theta: float, phi: float) -> np.ndarray:
    c = math.cos(theta)
    return np.array([c * math.cos(phi), c * math.sin(phi), -math.sin(theta)])


def _closest(points) -> float:
    """The smallest angle (rad) between two of the unit vectors ``points`` (n, 3)."""
    if len(points) < 2:
        return math.pi
    dots = points @ points.T
    np.fill_diagonal(dots, -1.0)
    return float(np.arccos(np.clip(np.max(dots), -1.0, 1.0)))


def validate(scene) -> None:
    """A normal impact of a spinless carrier with its APIs on the lattice: no theta, alpha,
    phi or spin; no two APIs starting inside each other."""
    refuse_unused(scene, "the APIs sit on a lattice, the impact is normal",
                  ("theta", "alpha", "phi"), spin=True)
    for name in ("api", "carrier"):
        if np.ndim(getattr(scene, name).radius):
            raise ValueError(f"the coated scene takes one {name} radius, not an array")
    rc, ra = float(scene.carrier.radius), float(scene.api.radius)
    if ra >= rc:
        raise ValueError(f"api_radius ({ra:g} m) must be smaller than carrier_radius ({rc:g} "
                         "m) in the coated scene")

    def spacing(n):
        points = np.array([_unit(*p) for p in sites(scene, n)])
        return 2.0 * (rc + ra) * math.sin(0.5 * _closest(points))

    if spacing(scene.apis) < 2.0 * ra:
        most = scene.apis
        while most > 1 and spacing(most) < 2.0 * ra:
            most = int(most * 0.9)
        raise ValueError(f"apis = {scene.apis}: on a carrier of radius {rc:g} m two of the "
                         f"APIs (radius {ra:g} m) would start inside each other (closest "
                         f"centres {spacing(scene.apis):.3g} m apart); give about {most} or "
                         "fewer")


def _pair(scene, name: str) -> dict:
    return dict(scene.pair_coefficients.get(name, {}))


def coat(name: str, host: str, host_z: float, host_radius: float, api_radius: float,
         places, api: dict, bond: dict, wall_contact: dict | None,
         touching: dict | None, overlap: float = 0.0) -> tuple[list, list, list]:
    """(bodies, contacts, bond names) of APIs ``name_K`` on ``host`` (its centre at height
    ``host_z``) at ``places`` ((theta, phi) below its equator), each bonded by ``name_K_bond``
    (:class:`~granucoh.scenes.bodies.ContactSpec` keywords ``bond``); with ``wall_contact``
    (keywords, or None for none) ``name_K_wall`` for those whose gap to the wall at t = 0 is at
    most the host's radius; with ``touching`` ``name_K_name_L`` for the pairs that start
    within :data:`API_REACH` API radii (the scene's broad phase, see the module notes), the
    APIs at ``overlap`` with the host (their bond's equilibrium overlap, where known)."""
    width = len(str(max(len(places) - 1, 0)))
    names = [f"{name}_{k:0{width}d}" for k in range(len(places))]
    specs, contacts, bonds = [], [], []
    dist = host_radius + api_radius - overlap
    for body, (theta, phi) in zip(names, places):
        specs.append(bodies.BodySpec(body, on=host, theta=theta, phi=phi, bond=f"{body}_bond",
                                     **api))
        contacts.append(bodies.ContactSpec(f"{body}_bond", (body, host), **bond))
        bonds.append(f"{body}_bond")
        if wall_contact is not None and \
                host_z - dist * math.sin(theta) - api_radius <= host_radius:
            contacts.append(bodies.ContactSpec(f"{body}_wall", (body, bodies.WALL),
                                               **{"bonded": False, **wall_contact}))
    if touching is not None:
        points = np.array([_unit(*p) for p in places]) * dist
        for k in range(len(places)):
            gaps = np.linalg.norm(points[k + 1:] - points[k], axis=1) - 2.0 * api_radius
            for m in np.flatnonzero(gaps <= API_REACH * api_radius):
                other = names[k + 1 + m]
                contacts.append(bodies.ContactSpec(f"{names[k]}_{other}", (names[k], other),
                                                   **touching))
    return specs, contacts, bonds


def layout(scene) -> bodies.Layout:
    """The scene as a layout of the bodies scene (see the module notes)."""
    rc, ra = float(scene.carrier.radius), float(scene.api.radius)
    carrier = bodies.BodySpec("carrier", like="carrier", position=(0.0, 0.0, rc),
                              velocity=(0.0, 0.0, -1.0))
    specs, contacts, bonds = coat(
        "api", "carrier", rc, rc, ra, sites(scene), {"like": "api"},
        {"law": scene.cohesion, "coefficients": _pair(scene, "api_carrier")},
        {"law": scene.cohesion if scene.wall_cohesion else None,
         "coefficients": _pair(scene, "api_wall")},
        {"coefficients": _pair(scene, "api_api")}, _overlap(scene))
    carrier_wall = bodies.ContactSpec("carrier_wall", ("carrier", bodies.WALL),
                                      coefficients=_pair(scene, "carrier_wall"))
    stop = bodies.StopSpec(tuple(bonds), "carrier_wall", scene.watch or wall.WATCH,
                           wall.TIMEOUT, mode="all")
    return bodies.Layout([carrier, *specs], [carrier_wall, *contacts], stop)


def as_bodies(scene):
    """The bodies scene this scene is (its layout, the pair coefficients in its contacts)."""
    return attrs.evolve(scene, kind=bodies.NAME, layout=layout(scene), pair_coefficients={},
                        apis=1)


def build(scene):
    return bodies.build(as_bodies(scene))


def default_bracket(scene):
    return bodies.default_bracket(as_bodies(scene))
