"""How large may the event-driven integrator's max_step be? A study of missed events.

``solve_ivp`` finds an event (a contact closing or opening, a bond breaking, a rolling
contact locking) from a sign change of its switch value between two accepted steps; two
crossings inside one step cancel and the event is missed. ``max_step`` bounds the step as a
fraction of the scene's shortest oscillation period (``EventDriven.max_step_fraction``).
This runs the escape-velocity search at the defaults (DOP853, rtol 1e-8, accuracy 0.5 % with
the error estimate) over scenes that exercise every kind of event — Table 3's wall scenes,
the API off the pole (rolling, locking, sliding), JKR's snap and VDW, the impulsive and the
oblique scene — at several fractions, and reports each search's v_e, error estimate, runs and
time against the smallest fraction: a missed event shows as a v_e that moves by more than
the two error estimates together.

    python benchmarks/max_step.py [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
FRACTIONS = (0.05, 0.1, 0.2, 0.4)

#: (label, scene kind, law, Bo, theta deg, extra Scene.paper keywords)
CASES = [
    ("Table 3, Bo 500", "wall", "sjkr", 500.0, 0.0, {}),
    ("Table 3, Bo 5000", "wall", "sjkr", 5000.0, 0.0, {}),
    ("Table 3, Bo 33520", "wall", "sjkr", 33520.0, 0.0, {}),
    ("Table 3, Bo 50000", "wall", "sjkr", 50000.0, 0.0, {}),
    ("wall 30 deg, Bo 500", "wall", "sjkr", 500.0, 30.0, {}),
    ("wall 60 deg, Bo 5000", "wall", "sjkr", 5000.0, 60.0, {}),
    ("JKR pole, Bo 500", "wall", "jkr", 500.0, 0.0, {}),
    ("VDW pole, Bo 5000", "wall", "vdw", 5000.0, 0.0, {}),
    ("impulsive 45 deg, Bo 5000", "impulsive", "sjkr", 5000.0, 45.0, {}),
    ("oblique 45 deg, theta 30, Bo 500", "oblique", "sjkr", 500.0, 30.0,
     {"alpha": math.radians(45.0)}),
]


def study(fractions=FRACTIONS) -> dict:
    from granucoh.studies.escape import find_escape_velocity
    from granucoh.integrators import EventDriven, compiled
    from granucoh.scene import Scene

    compiled.warm()
    EventDriven().run(Scene.paper("wall", "sjkr", 500.0, v0=0.1).model())  # its kernel too
    out = {}
    for label, kind, law, bond, theta, extra in CASES:
        scene = Scene.paper(kind, law, bond, theta=math.radians(theta), **extra)
        rows = {}
        for f in fractions:
            t0 = time.perf_counter()
            try:
                r = find_escape_velocity(scene, EventDriven(max_step_fraction=f))
            except (ValueError, RuntimeError) as exc:  # reported, not hidden
                rows[str(f)] = {"failed": f"{type(exc).__name__}: {exc}",
                                "seconds": time.perf_counter() - t0}
                continue
            rows[str(f)] = {"escape_velocity": float(r.escape_velocity),
                            "error_estimate": float(r.error_estimate), "met": bool(r.met),
                            "simulations": r.simulations,
                            "seconds": time.perf_counter() - t0}
        print(label, {f: r.get("escape_velocity", r.get("failed")) for f, r in rows.items()},
              file=sys.stderr)
        out[label] = rows
        ref = rows[str(fractions[0])]
        if "failed" in ref:
            continue
        for row in rows.values():
            if "failed" in row:
                continue
            change = abs(row["escape_velocity"] - ref["escape_velocity"])
            row["change"] = change
            row["within_estimates"] = change <= row["error_estimate"] + ref["error_estimate"]
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    ns = p.parse_args(argv)
    result = study()
    (HERE / "max_step.json").write_text(json.dumps(result, indent=1) + "\n")
    if ns.json:
        print(json.dumps(result, indent=1))
        return
    print("v_e (m/s) and search time by max_step fraction of the shortest period; "
          "* = moved by more than the two error estimates")
    print(f"{'case':34s}" + "".join(f"{f:>24}" for f in FRACTIONS))
    for label, rows in result.items():
        cells = "".join(f"{'failed':>11s} {r['seconds']:5.2f} s     " if "failed" in r else
                        f"{r['escape_velocity']:>10.5f}"
                        f"{'*' if not r.get('within_estimates', True) else ' '}"
                        f" {r['seconds']:5.2f} s {r['simulations']:4d}"
                        for r in rows.values())
        print(f"{label:34s}{cells}")


if __name__ == "__main__":
    main()
