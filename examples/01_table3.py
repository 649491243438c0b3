"""Table 3: escape velocity against Bond number, with and without rolling friction.

At the paper's settings (dt = 6e-7 s, accuracy 0.01 m/s), at the defaults (dt
"auto", 0.5 % with the error estimate), along a dt ladder and an rtol ladder of
the event-driven integrator to show convergence, and the paper's numbers beside
ours. Run: python examples/01_table3.py  (about 2 min)
"""

from granucoh.cli import with_error
from granucoh.integrators import EventDriven, FixedStep
from granucoh.studies.reproduce import TABLE3_BONDS, table3


def fmt(values, errors=None):
    if errors is None:
        return " | ".join("–" if v is None else f"{v:.3f}" for v in values)
    return " | ".join(with_error(v, e, unit="").strip() for v, e in zip(values, errors))


def row(label, rf, r, with_error=False):
    print(f"| {label} | {rf} | {fmt(r['escape_velocity'], r['error_estimate'] if with_error else None)}"
          f" | {r['simulations']} | {r['seconds']:.2f} |")


def main():
    print("| setting | rolling | " + " | ".join(f"Bo = {b:,.0f}" for b in TABLE3_BONDS)
          + " | runs | seconds |")
    print("|---|---|" + "---|" * len(TABLE3_BONDS) + "---|---|")
    for rolling in ("cdt", "none"):
        rf = "RF" if rolling == "cdt" else "no RF"
        paper = table3(FixedStep(dt=6e-7, on_unstable="ignore"), rolling=rolling, tol=0.01,
                       estimate=False)
        print(f"| paper (MFIX, dt = 6e-7 s) | {rf} | {fmt(paper['paper'])} | | |")
        row("ours, paper's procedure: verlet dt = 6e-7 s, searched to 0.01 m/s", rf,
            paper)
        row("**ours, defaults: dt auto, 0.5 %, error estimated**", rf, table3(rolling=rolling),
            with_error=True)
        # the ladders: one search per setting, no refinement, bracket 0.002 m/s
        for dt in (6e-7, 3e-7, 1.5e-7, 7.5e-8):
            row(f"verlet dt = {dt:.2g} s", rf,
                table3(FixedStep(dt=dt, on_unstable="ignore"), rolling=rolling, tol=0.002,
                       estimate=False))
        if rolling == "cdt":
            row("verlet dt = 6e-07 s, CDT limiter (first order)", rf,
                table3(FixedStep(dt=6e-7, cdt="limiter", on_unstable="ignore"), rolling=rolling,
                       tol=0.002, estimate=False))
        for rtol in (1e-6, 1e-7, 1e-8):
            row(f"ivp DOP853 rtol = {rtol:g}", rf,
                table3(EventDriven(rtol=rtol), rolling=rolling, tol=0.002, estimate=False))


if __name__ == "__main__":
    main()
