"""Where the fixed-step integrator fails: energy error and escape velocity against dt.

Left: an undamped run (impulsive scene, Bo = 50,000, theta = 30 deg, e = 1,
mu_s = 10 so the contact always sticks, no rolling resistance) whose energy
error stays small below the computed stability limit and jumps by orders of
magnitude above it. Right: the escape velocity of the Table 3 scenes (RF)
against dt, with each Bond number's computed limit marked. Writes
benchmarks/stability.png and prints the numbers.

    python benchmarks/stability.py
"""

import math
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from granucoh.studies.escape import find_escape_velocity  # noqa: E402
from granucoh.core.progress import steps
from granucoh.integrators import FixedStep  # noqa: E402
from granucoh.studies.reproduce import TABLE3_BONDS  # noqa: E402
from granucoh.scene import Scene  # noqa: E402
from granucoh.stability import StabilityWarning, stability  # noqa: E402

HERE = Path(__file__).parent


def energy_errors(factors):
    scene = Scene.paper("impulsive", "sjkr", 50_000.0, v0=0.05, theta=math.radians(30),
                        rolling="none", static_friction=10.0, watch=20.0)
    model = scene.model()
    limit = stability(model).critical_time_step
    out = []
    for f in factors:
        e = FixedStep(dt=f * limit, record_every=1, on_unstable="ignore").run(model)
        e = e.trajectory.energy
        scale = e["kinetic_translational"][0] + abs(e["cohesive"][0])
        out.append(float(np.max(np.abs(e["total"] - e["total"][0])) / scale))
    return limit, out


def main():
    warnings.simplefilter("ignore", StabilityWarning)
    factors = [0.25, 0.5, 0.7, 0.8, 0.9, 0.95, 0.97, 0.99, 1.01, 1.05, 1.1, 1.3, 1.6, 2.0]
    limit, errors = energy_errors(factors)
    print(f"undamped run: limit {limit:.3g} s")
    for f, e in zip(factors, errors):
        print(f"  dt = {f:4.2f} x limit: max energy error {e:.3g}")
    dts = [1.2e-6, 9e-7, 7.5e-7, 6e-7, 5e-7, 4e-7, 3e-7, 1.5e-7]
    scene = Scene.paper("wall", "sjkr", np.array(TABLE3_BONDS), rolling="cdt")
    limits = [stability(Scene.paper("wall", "sjkr", b).model()).critical_time_step
              for b in TABLE3_BONDS]
    ve = [find_escape_velocity(scene, FixedStep(dt=dt), tol=0.002).escape_velocity
          for dt in steps(dts, "dt ladder", "dt")]
    ve = np.array(ve)
    print("escape velocity (RF) against dt; limits:",
          ", ".join(f"Bo {b:g}: {l:.3g} s" for b, l in zip(TABLE3_BONDS, limits)))
    for dt, row in zip(dts, ve):
        print(f"  dt = {dt:.3g} s: " + ", ".join(f"{x:.3f}" for x in row))

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    ax1.semilogy(factors, errors, "o-")
    ax1.axvline(1.0, color="C3", ls="--", label="computed stability limit")
    ax1.set_xlabel("dt / computed limit")
    ax1.set_ylabel("max |energy error| / energy scale")
    ax1.set_title("undamped run, API tangential mode (Bo = 50,000)")
    ax1.grid(alpha=0.3, which="both")
    ax1.legend()
    for i, (b, lim) in enumerate(zip(TABLE3_BONDS, limits)):
        ax2.semilogx(dts, ve[:, i] / ve[-1, i], "o-", color=f"C{i}", label=f"Bo = {b:,.0f}")
        ax2.axvline(lim, color=f"C{i}", ls=":", lw=1)
    ax2.axvline(6e-7, color="k", ls="--", lw=1, label="paper's dt")
    ax2.set_xlabel("dt (s); dotted: each Bond number's computed limit")
    ax2.set_ylabel("escape velocity / value at dt = 1.5e-7 s")
    ax2.set_title("Table 3 scenes with RF")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "stability.png", dpi=110)
    print(HERE / "stability.png")


if __name__ == "__main__":
    main()
