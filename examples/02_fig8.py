"""Fig. 8: impulsive scene (carrier held, API given v0), SJKR, Bo = 500, nine angles:
DEM escape velocity against the analytical Eq. 24. Writes (into the directory given as the first argument, default)
examples/figures/fig8.png."""

import sys
from pathlib import Path

from granucoh.outputs.figures import plot_fig8
from granucoh.studies.reproduce import fig8

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures"


def main():
    data = fig8()
    print("| theta (deg) | Eq. 24 (m/s) | DEM (m/s) | DEM / Eq. 24 |")
    print("|---|---|---|---|")
    for t, a, d in zip(data["theta_deg"], data["eq24"], data["dem"]):
        print(f"| {t:.2f} | {a:.5f} | {d:.5f} | {d / a:.4f} |")
    print(f"{data['simulations']} simulations ->", plot_fig8(data, OUT / "fig8.png"))


if __name__ == "__main__":
    main()
