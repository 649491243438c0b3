"""Figs. 4 and 5: velocity, overlap, angular-velocity and relative-speed histories at
Bo = 33,520 (Sec. 3.4), time step 60 ns as in the paper. Writes (into the directory given as the first argument, default)
examples/figures/fig4.png,
fig5.png and one CSV of histories per case."""

import sys
from pathlib import Path

from granucoh.outputs.figures import plot_fig4, plot_fig5
from granucoh.studies.reproduce import figs4_5

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures"


def main():
    runs = figs4_5()
    for n, (label, (res, _model)) in enumerate(runs.items()):
        tr = res.trajectory
        state = f"detached at t = {float(res.detach_time):.3g} s" if res.detached else "stays"
        print(f"{label}: {state}; final API speed relative to carrier "
              f"{tr.relative_speed[-1]:.3f} m/s, API omega {tr.omega[-1, 0]:.0f} rad/s")
        tr.to_csv(OUT / f"fig4_case{n}.csv")
    print(plot_fig4(runs, OUT / "fig4.png"))
    stays = {k: v for k, v in runs.items() if "stays" in k}
    print(plot_fig5(stays, OUT / "fig5.png"))


if __name__ == "__main__":
    main()
