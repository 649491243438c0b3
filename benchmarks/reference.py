"""Converged reference escape velocities, each with its error.

Two parts, both written to ``benchmarks/reference.json`` (about ten minutes):

``table3`` and ``fig8``
    Every Table 3 scene (4 Bond numbers x with/without rolling friction) and the
    Fig. 8 impulsive scene (nine angles), read by ``benchmarks/run.py`` and
    ``benchmarks/work_precision.py``.
``cases``
    Eighteen scene/law combinations (SJKR, JKR and VDW; wall and impulsive; the
    paper's pair and a 2.5 um API on a 50 um carrier; Bond numbers 500 to
    100,000), read by ``tests/test_accuracy.py`` to check that the search's error
    estimate covers the true error. Each is given as keyword arguments of
    :func:`granucoh.api.make_scene`.

Every reference is the fixed-step search at ``accuracy = 3e-5`` (its own error
estimate: bracket plus grid-convergence index over successively halved steps),
checked independently by the event-driven integrator at rtol = 1e-9 (Table 3) or
1e-10 (Fig. 8) searched to the same accuracy without refinement. The error stored
is the larger of the fixed step's estimate and the distance between the two.

    python benchmarks/reference.py
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from granucoh import analytic
from granucoh.api import make_scene
from granucoh.studies.escape import find_escape_velocity
from granucoh.core.progress import steps
from granucoh.integrators import EventDriven, FixedStep
from granucoh.studies.reproduce import TABLE3_BONDS
from granucoh.scene import Scene

OUT = Path(__file__).parent / "reference.json"
ACCURACY = 3e-5

#: name -> make_scene keywords (lists are swept together as one batch)
CASES = {
    "wall sjkr cdt": {"scene": "wall", "law": "sjkr",
                      "bond": [500.0, 5000.0, 33520.0, 50000.0, 100000.0]},
    "wall sjkr none": {"scene": "wall", "law": "sjkr", "bond": [500.0, 50000.0],
                       "rolling": "none"},
    "impulsive sjkr": {"scene": "impulsive", "law": "sjkr", "bond": 500.0,
                       "theta_deg": [0.0, 45.0, 90.0]},
    "impulsive jkr": {"scene": "impulsive", "law": "jkr", "bond": 500.0,
                      "theta_deg": [0.0, 90.0]},
    "wall jkr": {"scene": "wall", "law": "jkr", "bond": [500.0, 5000.0]},
    "wall vdw": {"scene": "wall", "law": "vdw", "bond": [500.0, 5000.0]},
    "wall sjkr small pair": {"scene": "wall", "law": "sjkr", "bond": [500.0, 5000.0],
                             "api_radius": 2.5e-6, "carrier_radius": 50e-6},
}


def scene_of(spec: dict) -> Scene:
    """The scene of a case (lists as arrays)."""
    return make_scene(**{k: np.asarray(x) if isinstance(x, list) else x
                         for k, x in spec.items()})


def converged(scene: Scene, check: EventDriven | None) -> dict:
    t0 = time.perf_counter()
    fixed = find_escape_velocity(scene, FixedStep(), accuracy=ACCURACY, levels=8)
    seconds = {"verlet": time.perf_counter() - t0}
    v = np.atleast_1d(fixed.escape_velocity)
    err = np.atleast_1d(fixed.error_estimate)
    out = {"escape_velocity": v.tolist(), "error": err.tolist(),
           "met": np.atleast_1d(fixed.met).tolist(),
           "dt": fixed.integrator["dt"], "by_setting": {"verlet": v.tolist()}}
    if check is not None:
        width = fixed.high - fixed.low
        t0 = time.perf_counter()
        ivp = find_escape_velocity(scene, check, accuracy=ACCURACY, estimate=False,
                                   bracket=(fixed.low - 4 * width, fixed.high + 4 * width),
                                   points=4)
        seconds["ivp"] = time.perf_counter() - t0
        w = np.atleast_1d(ivp.escape_velocity)
        out["by_setting"][f"ivp_{check.rtol:g}"] = w.tolist()
        out["error"] = np.maximum(err, np.abs(v - w)).tolist()
    out["seconds"] = seconds
    return out


def main():
    out = {"accuracy": ACCURACY, "table3": {}, "fig8": {}, "cases": {}}
    for rolling in ("cdt", "none"):
        scene = Scene.paper("wall", "sjkr", np.array(TABLE3_BONDS), rolling=rolling)
        out["table3"][rolling] = {"bond": list(TABLE3_BONDS),
                                  **converged(scene, EventDriven(rtol=1e-9))}
        print(rolling, out["table3"][rolling]["escape_velocity"], out["table3"][rolling]["error"],
              flush=True)
    theta = np.linspace(0, math.pi / 2, 9)
    scene = Scene.paper("impulsive", "sjkr", 500.0, theta=theta)
    eq24 = analytic.escape_velocity(scene.cohesion, scene.api_carrier_pair(), theta)
    out["fig8"] = {"theta_deg": np.degrees(theta).tolist(), "eq24": eq24.tolist(),
                   **converged(scene, EventDriven(rtol=1e-10))}
    print("fig8", out["fig8"]["escape_velocity"], out["fig8"]["error"], flush=True)
    for name in steps(CASES, "reference cases", "case"):
        spec = CASES[name]
        out["cases"][name] = {"spec": spec, **converged(scene_of(spec), None)}
        print(name, out["cases"][name]["escape_velocity"], out["cases"][name]["error"],
              flush=True)
    OUT.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
