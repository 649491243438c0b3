"""Table 3: escape velocity against Bond number, with and without rolling friction.

At the paper's settings (dt = 6e-7 s, accuracy 0.01 m/s), along a dt ladder and
an rtol ladder of the event-driven integrator to show convergence, and the
paper's numbers beside ours. Run: python examples/01_table3.py  (about 2 min)
"""

from granucoh.integrators import EventDriven, FixedStep
from granucoh.reproduce import TABLE3_BONDS, table3


def fmt(values):
    return " | ".join("–" if v is None else f"{v:.3f}" for v in values)


def main():
    print("| setting | rolling | " + " | ".join(f"Bo = {b:,.0f}" for b in TABLE3_BONDS)
          + " | runs | seconds |")
    print("|---|---|" + "---|" * len(TABLE3_BONDS) + "---|---|")
    for rolling in ("cdt", "none"):
        rf = "RF" if rolling == "cdt" else "no RF"
        first = table3(FixedStep(), tol=0.01, rolling=rolling)
        print(f"| paper (MFIX, dt = 6e-7 s) | {rf} | {fmt(first['paper'])} | | |")
        print(f"| ours, paper's settings: verlet dt = 6e-7 s, tol 0.01 | {rf} | "
              f"{fmt(first['escape_velocity'])} | {first['simulations']} | {first['seconds']:.2f} |")
        for dt in (6e-7, 3e-7, 1.5e-7, 7.5e-8):
            r = table3(FixedStep(dt=dt), tol=0.002, rolling=rolling)
            print(f"| verlet dt = {dt:.2g} s, tol 0.002 | {rf} | {fmt(r['escape_velocity'])} "
                  f"| {r['simulations']} | {r['seconds']:.2f} |")
        if rolling == "cdt":
            r = table3(FixedStep(cdt="limiter"), tol=0.002, rolling=rolling)
            print(f"| verlet dt = 6e-07 s, CDT limiter (first order), tol 0.002 | {rf} | "
                  f"{fmt(r['escape_velocity'])} | {r['simulations']} | {r['seconds']:.2f} |")
        for rtol in (1e-6, 1e-7, 1e-8):
            r = table3(EventDriven(rtol=rtol), tol=0.002, rolling=rolling)
            print(f"| ivp DOP853 rtol = {rtol:g}, tol 0.002 | {rf} | {fmt(r['escape_velocity'])} "
                  f"| {r['simulations']} | {r['seconds']:.2f} |")


if __name__ == "__main__":
    main()
