"""The paper's DEM results, recomputed: data for Table 3 and Figs. 4, 5, 8 and 9.

Each function returns plain data (dicts of lists and arrays) that the scripts in
``examples/`` print and :mod:`granucoh.outputs.figures` plots. The paper's own numbers
are here too, so that every comparison shows both.
"""

from __future__ import annotations

import math
import time

import attrs
import numpy as np

from .. import analytic
from .escape import find_escape_velocity
from ..integrators import FixedStep
from ..plugins import get_law
from ..scene import Scene

__all__ = ["TABLE3_BONDS", "TABLE3_PAPER", "table3", "fig8", "fig9", "figs4_5"]

TABLE3_BONDS = (500.0, 5000.0, 33_520.0, 50_000.0)
#: Table 3: escape velocity (m/s) with rolling friction (RF) and without; None: not given.
TABLE3_PAPER = {"cdt": (0.15, 0.57, 1.81, 2.33), "none": (0.15, 0.54, None, 1.77)}


def table3(integrator=None, rolling: str = "cdt", **search) -> dict:
    """All four Table 3 escape velocities for one integrator setting, as one sweep, with
    their error estimates; ``search``: options of :func:`find_escape_velocity` (default:
    accuracy 0.5 % with the error estimate)."""
    scene = Scene.paper("wall", "sjkr", np.array(TABLE3_BONDS), rolling=rolling)
    t0 = time.perf_counter()
    res = find_escape_velocity(scene, integrator, **search)
    return {"rolling": rolling, "bond": list(TABLE3_BONDS),
            "escape_velocity": res.escape_velocity.tolist(), "low": res.low.tolist(),
            "high": res.high.tolist(), "error_estimate": res.error_estimate.tolist(),
            "met": res.met.tolist(), "monotonic": res.monotonic.tolist(),
            "simulations": res.simulations, "seconds": time.perf_counter() - t0,
            "settings": res.integrator, "paper": list(TABLE3_PAPER[rolling])}


def fig8(n_angles: int = 9, bond: float = 500.0, rolling: str = "cdt", rel_tol: float = 1e-3,
         integrator=None) -> dict:
    """Fig. 8: impulsive scene, SJKR, DEM escape velocity at n angles against Eq. 24."""
    theta = np.linspace(0.0, math.pi / 2, n_angles)
    scene = Scene.paper("impulsive", "sjkr", bond, theta=theta, rolling=rolling)
    eq24 = analytic.escape_velocity(scene.cohesion, scene.api_carrier_pair(), theta)
    res = find_escape_velocity(scene, integrator or FixedStep(dt=1e-7), tol=rel_tol * eq24.min(),
                               bracket=(0.3 * eq24, 3.0 * eq24))
    fine = np.linspace(0.0, math.pi / 2, 181)
    curve = analytic.escape_velocity(scene.cohesion, scene.api_carrier_pair(), fine)
    return {"theta_deg": np.degrees(theta).tolist(), "eq24": eq24.tolist(),
            "curve_theta_deg": np.degrees(fine).tolist(), "curve_eq24": curve.tolist(),
            "dem": res.escape_velocity.tolist(), "bond": bond, "rolling": rolling,
            "simulations": res.simulations}


def fig9(bonds=None, integrator=None, tol: float = 0.01) -> dict:
    """Fig. 9: escape velocity against Bond number, Eq. 20 (equator) and wall-scene DEM."""
    bonds = np.geomspace(300.0, 60_000.0, 12) if bonds is None else np.asarray(bonds, float)
    integ = integrator or FixedStep(dt=3e-7)
    out = {"bond": bonds.tolist()}
    scene = Scene.paper("wall", "sjkr", bonds)
    out["eq20"] = analytic.equatorial_escape_velocity(scene.cohesion,
                                                      scene.api_carrier_pair()).tolist()
    for rolling in ("cdt", "none"):
        res = find_escape_velocity(attrs.evolve(scene, rolling=get_law("rolling", rolling)()),
                                   integ, tol=tol)
        out[rolling] = res.escape_velocity.tolist()
    out["paper_bond"] = list(TABLE3_BONDS)
    out["paper"] = {k: list(v) for k, v in TABLE3_PAPER.items()}
    out["settings"] = integ.settings()
    return out


#: Figs. 4-5 cases (Sec. 3.4, Bo = 33,520): label -> (v0 m/s, rolling law)
FIG4_CASES = {"a: v0 = 2.0 m/s, RF (detaches)": (2.0, "cdt"),
              "a: v0 = 2.0 m/s, no RF (detaches)": (2.0, "none"),
              "b: v0 = 1.0 m/s, no RF (stays, orbits)": (1.0, "none"),
              "c: v0 = 1.8 m/s, RF (stays)": (1.8, "cdt")}


def figs4_5(dt: float = 6e-8, watch: float = 0.6) -> dict:
    """The Sec. 3.4 runs at the paper's history time step (60 ns), with trajectories."""
    runs = {}
    for label, (v0, rolling) in FIG4_CASES.items():
        scene = Scene.paper("wall", "sjkr", 33_520.0, v0=v0, rolling=rolling, watch=watch)
        model = scene.model()
        runs[label] = (FixedStep(dt=dt, record_every=1).run(model), model)
    return runs

