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

from . import analytic
from .integrators import FixedStep
from .materials import Particle
from .scene import Scene

__all__ = ["hemisphere_angles", "ordered_mixture"]


def hemisphere_angles(n: int) -> np.ndarray:
    """n angles (rad) from the equator towards the pole, uniform by area: sin = (i + 1/2)/n."""
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be a whole number >= 1, got {n!r}")
    return np.arcsin((np.arange(n) + 0.5) / n)


def ordered_mixture(n_api: int = 100, velocities=None, bond: float = 50_000.0,
                    api_radius: float = 2.5e-6, carrier_radius: float = 50e-6,
                    law: str = "sjkr", rolling: str = "cdt", integrator=None,
                    n_velocities: int = 24) -> dict:
    """Detached fraction of an ordered mixture against impact velocity, with A58 beside it.

    Defaults are Fig. A4's: Bo = 50,000, R_C = 50 um, R_API = 2.5 um (SJKR, with CDT).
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
