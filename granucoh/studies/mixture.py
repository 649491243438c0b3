"""Beyond the paper: an ordered mixture of many API particles on one carrier.

N API particles sit on the carrier's lower hemisphere, spread uniformly by area
(the band between latitudes theta and theta + d theta has area ~ cos(theta) d theta,
so sin(theta_i) = (i + 1/2) / N). Each is an independent impulsive scene (the
APIs do not touch one another); all velocities x all particles run as one batch
of the fixed-step integrator. The detached fraction at each impact velocity is
the DEM counterpart of the paper's uncovered surface fraction S_r (A58).
"""

from __future__ import annotations

import time

import numpy as np

from .. import analytic
from ..core._validate import require_count
from ..integrators import FixedStep
from ..core.materials import Particle
from ..scene import Scene

__all__ = ["hemisphere_angles", "ordered_mixture", "sphere_points", "repeated_impacts"]


def hemisphere_angles(n: int) -> np.ndarray:
    """n angles (rad) from the equator towards the pole, uniform by area: sin = (i + 1/2)/n."""
    require_count("n", n)
    return np.arcsin((np.arange(n) + 0.5) / n)


def ordered_mixture(n_api: int = 100, velocities=None, bond: float = 50_000.0,
                    api_radius: float = 2.5e-6, carrier_radius: float = 50e-6,
                    law: str = "sjkr", rolling: str = "cdt", integrator=None,
                    n_velocities: int = 24) -> dict:
    """Detached fraction of an ordered mixture against impact velocity, with A58 beside it.

    Defaults are Fig. A4's: Bo = 50,000, R_C = 50 um, R_API = 2.5 um (SJKR, with CDT).

    Examples
    --------
    >>> from granucoh.studies.mixture import ordered_mixture
    >>> r = ordered_mixture(n_api=8, n_velocities=3)  # 8 APIs, 3 speeds, by DEM
    >>> r["detached_fraction"], [round(x, 2) for x in r["a58"]]  # DEM, and Eq. A58
    ([0.0, 0.75, 1.0], [0.0, 0.77, 1.0])
    """
    theta = hemisphere_angles(n_api)
    base = Scene.paper("impulsive", law, bond, v0=1.0, theta=theta[None, :], rolling=rolling,
                       api=Particle(api_radius), carrier=Particle(carrier_radius))
    pair = base.api_carrier_pair()
    v_sp = float(analytic.south_pole_escape_velocity(base.cohesion, pair))
    v_eq = float(analytic.equatorial_escape_velocity(base.cohesion, pair))
    v = (np.geomspace(0.5 * v_sp, 1.5 * v_eq, n_velocities) if velocities is None
         else np.asarray(velocities, dtype=float))
    scene = Scene.paper("impulsive", law, bond, v0=v[:, None], theta=theta[None, :],
                        rolling=rolling, api=Particle(api_radius), carrier=Particle(carrier_radius))
    t0 = time.perf_counter()
    result = (integrator or FixedStep(dt="auto")).run(scene.model())
    seconds = time.perf_counter() - t0
    detached = np.asarray(result.detached)
    return {"velocity": v.tolist(), "detached_fraction": detached.mean(axis=1).tolist(),
            "a58": analytic.uncovered_fraction(v, base.cohesion, pair).tolist(),
            "n_api": n_api, "bond": bond, "api_radius": api_radius,
            "carrier_radius": carrier_radius, "law": law, "rolling": rolling,
            "scenes": int(detached.size), "seconds": seconds,
            "integrator": result.integrator}


def sphere_points(n: int) -> np.ndarray:
    """n unit vectors spread uniformly by area over the whole sphere (a Fibonacci lattice:
    z_i = 1 - (2 i + 1) / n, azimuths a golden angle apart), shape (n, 3)."""
    require_count("n", n)
    z = 1.0 - (2.0 * np.arange(n) + 1.0) / n
    azimuth = np.arange(n) * np.pi * (3.0 - np.sqrt(5.0))
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(azimuth), r * np.sin(azimuth), z], axis=1)


def _impact_angles(points: np.ndarray) -> tuple:
    """(theta below the equator, phi) of lab-frame directions: n = (cos t cos p, cos t sin p,
    -sin t), as in the oblique scene."""
    theta = -np.arcsin(np.clip(points[:, 2], -1.0, 1.0))
    return theta, np.arctan2(points[:, 1], points[:, 0])


def _impact_list(impacts) -> list[dict]:
    out = []
    for k, imp in enumerate(impacts):
        imp = dict(imp) if isinstance(imp, dict) else {"v0": imp[0], "alpha_deg": imp[1]}
        extra = set(imp) - {"v0", "alpha_deg", "spin"}
        if extra or "v0" not in imp:
            raise ValueError(f"impact {k}: expected keys v0 (m/s), alpha_deg and optionally "
                             f"spin (rad/s, three numbers), got {sorted(imp)}")
        v0, alpha = float(imp["v0"]), float(imp.get("alpha_deg", 0.0))
        if not (1e-6 <= v0 <= 1e3) or not 0.0 <= alpha <= 89.0:
            raise ValueError(f"impact {k}: v0 must be in [1e-6, 1000] m/s and alpha_deg in "
                             f"[0, 89], got v0 = {v0:g}, alpha_deg = {alpha:g}")
        out.append({"v0": v0, "alpha_deg": alpha,
                    "spin": tuple(float(w) for w in imp.get("spin", (0.0, 0.0, 0.0)))})
    if not out:
        raise ValueError("impacts must hold at least one impact")
    return out


def repeated_impacts(impacts, n_api: int = 200, law: str = "sjkr", bond: float = 500.0,
                     api_radius: float = 5e-6, carrier_radius: float = 100e-6,
                     reorient: str = "random", seed: int = 0, jump: str = "rigid",
                     dem: bool = True, integrator=None) -> dict:
    """The fraction of an ordered mixture still attached after each impact of a sequence.

    ``n_api`` APIs sit uniformly by area over the *whole* carrier (:func:`sphere_points`),
    fixed to it. ``impacts``: (v0 m/s, alpha_deg) pairs or dicts with ``v0``, ``alpha_deg``
    and ``spin`` (rad/s, the carrier's spin as it reaches the wall). Between impacts the
    carrier turns: ``reorient="random"`` a uniformly random rotation (seeded; a carrier
    tumbling in the flow), ``"none"`` the same face to the wall every time. Each impact is
    judged for every attached API by DEM (the oblique scene, all APIs in one batch: they
    do not touch one another) and by the analytic extension (:mod:`granucoh.impact`). An
    API in the cap under the contact point, where it would start inside the wall, is
    pressed between carrier and wall and counted as staying, by both.

    Examples
    --------
    >>> from granucoh.studies.mixture import repeated_impacts
    >>> r = repeated_impacts([(0.5, 0.0, (0, 0, 0))] * 2, n_api=50, dem=False)
    >>> [i["attached_analytic"] for i in r["impacts"]][:1]  # after the first impact
    [0.04]
    """
    from scipy.spatial.transform import Rotation

    from .. import impact
    from ..scenes.wall import highest_sin_theta

    if reorient not in ("random", "none"):
        raise ValueError(f"reorient must be 'random' or 'none', got {reorient!r}")
    plan = _impact_list(impacts)
    rng = np.random.default_rng(seed)
    points = sphere_points(n_api)
    rc, ra = carrier_radius, api_radius
    base = Scene.paper("oblique", law, bond, api=Particle(ra), carrier=Particle(rc))
    law_obj, pair = base.cohesion, base.api_carrier_pair()
    d_e = float(law_obj.equilibrium_overlap(pair))
    cap = highest_sin_theta(rc, ra, d_e)  # beyond it the API would start in the wall
    attached = {"analytic": np.ones(n_api, bool), "dem": np.ones(n_api, bool)}
    rotation = np.eye(3)
    rows = []
    for k, imp in enumerate(plan):
        theta, phi = _impact_angles(points @ rotation.T)
        free = np.sin(theta) < cap - 1e-9
        alpha = np.radians(imp["alpha_deg"])
        off = impact.detaches(law_obj, pair, imp["v0"], alpha, theta, phi, spin=imp["spin"],
                              jump=jump)
        attached["analytic"] &= ~(off & free)
        if dem:
            run = attached["dem"] & free
            if run.any():
                scene = Scene.paper("oblique", law, bond, v0=imp["v0"], theta=theta[run],
                                    alpha=alpha, phi=phi[run], spin=imp["spin"],
                                    api=Particle(ra), carrier=Particle(rc))
                result = (integrator or FixedStep()).run(scene.model())
                gone = np.zeros(n_api, bool)
                gone[np.flatnonzero(run)] = np.asarray(result.detached)
                attached["dem"] &= ~gone
        rows.append({"impact": k + 1, **imp,
                     "attached_analytic": float(attached["analytic"].mean()),
                     "attached_dem": float(attached["dem"].mean()) if dem else None,
                     "in_wall_cap": int((~free).sum())})
        if reorient == "random":
            rotation = Rotation.random(random_state=rng).as_matrix() @ rotation
    return {"impacts": rows, "n_api": n_api, "law": law, "bond": bond, "api_radius": ra,
            "carrier_radius": rc, "reorient": reorient, "seed": seed, "jump": jump}