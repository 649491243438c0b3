"""Work–precision charts: error of the escape velocity against CPU time.

Wall scene, SJKR, rolling friction (CDT), Bo = 500 and Bo = 50,000; the
fixed-step integrator along a dt ladder (the paper's 6e-7 s marked) and each
solve_ivp method along an rtol ladder. Every point is one escape-velocity
search to a bracket of 1e-4 m/s started from the same bracket around the
reference (benchmarks/reference.json), so the error floor is 5e-5 m/s.
The fixed step runs on both paths (NumPy and compiled), the solve_ivp methods with
their compiled right-hand side (numba installed). Writes benchmarks/work_precision.json and
.png (about 3 minutes).

    python benchmarks/work_precision.py [--plot-only]
"""

import json
import time
import warnings
from pathlib import Path

import numpy as np

from granucoh.core.errors import NumericalError
from granucoh.studies.escape import find_escape_velocity
from granucoh.core.progress import steps
from granucoh.integrators import EventDriven, FixedStep
from granucoh.scene import Scene
from granucoh.stability import StabilityWarning

HERE = Path(__file__).parent
DTS = [1.2e-6, 6e-7, 3e-7, 1.5e-7, 7.5e-8, 3.75e-8]
RTOLS = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
METHODS = ["RK45", "DOP853", "Radau", "LSODA"]
BONDS = {500.0: 0, 50_000.0: 3}  # Bond number -> index in the Table 3 reference


def search(scene, integ, ref):
    t0 = time.process_time()
    r = find_escape_velocity(scene, integ, tol=1e-4, bracket=(ref - 0.05, ref + 0.05))
    return float(r.escape_velocity), time.process_time() - t0, r.simulations


def main():
    from granucoh.integrators import compiled

    compiled.warm()
    reference = json.loads((HERE / "reference.json").read_text())["table3"]["cdt"]
    out = {}
    warnings.simplefilter("ignore", StabilityWarning)  # the ladder crosses the limit on purpose
    for bond in steps(BONDS, "work-precision", "Bond number"):
        idx = BONDS[bond]
        ref = reference["escape_velocity"][idx]
        scene = Scene.paper("wall", "sjkr", bond, rolling="cdt")
        rows = {"verlet": [], "verlet_compiled": []}
        for name, kernel in (("verlet", "numpy"), ("verlet_compiled", "compiled")):
            for dt in DTS:
                v, cpu, n = search(scene, FixedStep(dt=dt, kernel=kernel), ref)
                rows[name].append({"dt": dt, "escape_velocity": v, "error": abs(v - ref),
                                   "cpu_seconds": cpu, "simulations": n})
                print(bond, name, dt, v, abs(v - ref), cpu, flush=True)
        for method in METHODS:
            rows[method] = []
            for rtol in RTOLS:
                try:
                    v, cpu, n = search(scene, EventDriven(method=method, rtol=rtol), ref)
                except NumericalError as exc:  # kept in the table, left out of the chart
                    rows[method].append({"rtol": rtol, "failed": str(exc)})
                    print(bond, method, rtol, "failed:", exc, flush=True)
                    continue
                rows[method].append({"rtol": rtol, "escape_velocity": v, "error": abs(v - ref),
                                     "cpu_seconds": cpu, "simulations": n})
                print(bond, method, rtol, v, abs(v - ref), cpu, flush=True)
        out[str(int(bond))] = {"reference": ref, "reference_error": reference["error"][idx],
                               "rows": rows}
    (HERE / "work_precision.json").write_text(json.dumps(out, indent=1))
    plot(out, HERE / "work_precision.png")


def plot(out, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(out), figsize=(6.2 * len(out), 4.8))
    for ax, (bond, data) in zip(np.atleast_1d(axes), out.items()):
        floor = 5e-5
        for name, rows in data["rows"].items():
            rows = [r for r in rows if "failed" not in r]
            cpu = [r["cpu_seconds"] for r in rows]
            err = [max(r["error"], floor / 2) for r in rows]
            style = "o-" if name.startswith("verlet") else "s--"
            label = {"verlet": "verlet, NumPy (dt ladder)",
                     "verlet_compiled": "verlet, compiled (dt ladder)"}.get(
                name, f"ivp {name} (rtol ladder; compiled right-hand side)")
            ax.loglog(cpu, err, style, label=label, ms=4)
            if name.startswith("verlet"):
                for r, c, e in zip(rows, cpu, err):
                    ax.annotate(f"{r['dt']:.2g}", (c, e), fontsize=6, xytext=(3, 3),
                                textcoords="offset points")
                paper = [i for i, r in enumerate(rows) if r["dt"] == 6e-7][0]
                ax.plot(cpu[paper], err[paper], "*", ms=16, mfc="none", mec="k",
                        label="paper's dt = 6e-7 s" if name == "verlet" else None)
        ax.axhline(floor, color="0.6", ls=":", lw=1, label="search accuracy 1e-4 / 2")
        ax.text(0.02, 0.02, "points at 2.5e-5: error below the search accuracy",
                transform=ax.transAxes, fontsize=7, color="0.4")
        ax.set_xlabel("CPU time of one escape-velocity search (s; all cores' CPU time)")
        ax.set_ylabel("|error| of the escape velocity (m/s)")
        ax.set_title(f"Bo = {int(bond):,}, SJKR, RF: reference {data['reference']:.4f} m/s")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    import sys

    if "--plot-only" in sys.argv:  # redraw from the saved numbers
        plot(json.loads((HERE / "work_precision.json").read_text()), HERE / "work_precision.png")
    else:
        main()
