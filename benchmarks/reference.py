"""Converged reference escape velocities, each with an error estimate.

For every Table 3 scene (4 Bond numbers x with/without rolling friction) and
the Fig. 8 impulsive scene (nine angles): the event-driven integrator at
rtol = 1e-8 and 1e-9 and the fixed-step integrator at dt = 5e-8 s, each
searched to a bracket of 2e-4 m/s (Fig. 8: 1e-4 relative). The reference is
the rtol = 1e-9 midpoint; its error estimate is the largest of: half its
bracket, its distance to the rtol = 1e-8 result, its distance to the
fixed-step result. Writes benchmarks/reference.json (a few minutes).

    python benchmarks/reference.py
"""

import json
import math
import time
from pathlib import Path

import numpy as np

from granucoh import analytic
from granucoh.escape import find_escape_velocity
from granucoh.integrators import EventDriven, FixedStep
from granucoh.reproduce import TABLE3_BONDS
from granucoh.scene import Scene

OUT = Path(__file__).parent / "reference.json"


def converged(scene, tol, bracket=None):
    runs = {}
    for name, integ in (("ivp_1e-8", EventDriven(rtol=1e-8)), ("ivp_1e-9", EventDriven(rtol=1e-9)),
                        ("verlet_5e-8", FixedStep(dt=5e-8))):
        t0 = time.perf_counter()
        r = find_escape_velocity(scene, integ, tol=tol, bracket=bracket)
        runs[name] = (r, time.perf_counter() - t0)
        bracket = (r.low - 2 * tol, r.high + 2 * tol)
    ref, _ = runs["ivp_1e-9"]
    v = ref.escape_velocity
    err = np.maximum.reduce([0.5 * (ref.high - ref.low),
                             np.abs(v - runs["ivp_1e-8"][0].escape_velocity),
                             np.abs(v - runs["verlet_5e-8"][0].escape_velocity)])
    return {"escape_velocity": v.tolist(), "error": err.tolist(),
            "by_setting": {k: r.escape_velocity.tolist() for k, (r, _) in runs.items()},
            "seconds": {k: s for k, (_, s) in runs.items()}}


def main():
    out = {"table3": {}, "fig8": {}}
    for rolling in ("cdt", "none"):
        scene = Scene.paper("wall", "sjkr", np.array(TABLE3_BONDS), rolling=rolling)
        out["table3"][rolling] = {"bond": list(TABLE3_BONDS), **converged(scene, 2e-4)}
        print(rolling, out["table3"][rolling]["escape_velocity"], out["table3"][rolling]["error"],
              flush=True)
    theta = np.linspace(0, math.pi / 2, 9)
    scene = Scene.paper("impulsive", "sjkr", 500.0, theta=theta)
    eq24 = analytic.escape_velocity(scene.cohesion, scene.api_carrier_pair(), theta)
    out["fig8"] = {"theta_deg": np.degrees(theta).tolist(), "eq24": eq24.tolist(),
                   **converged(scene, 1e-4 * eq24.min(), bracket=(0.5 * eq24, 2.0 * eq24))}
    print("fig8", out["fig8"]["escape_velocity"], out["fig8"]["error"])
    OUT.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
