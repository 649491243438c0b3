"""Fig. 9: escape velocity against Bond number: Eq. 20 and wall-scene DEM with and
without rolling friction (verlet, converged dt = 3e-7 s), the paper's Table 3 overlaid.
Writes (into the directory given as the first argument, default)
examples/figures/fig9.png."""

import sys
from pathlib import Path

from granucoh.outputs.figures import plot_fig9
from granucoh.studies.reproduce import fig9

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures"


def main():
    data = fig9()
    print("| Bo | Eq. 20 (m/s) | DEM RF (m/s) | DEM no RF (m/s) |")
    print("|---|---|---|---|")
    for row in zip(data["bond"], data["eq20"], data["cdt"], data["none"]):
        print("| {:,.0f} | {:.3f} | {:.3f} | {:.3f} |".format(*row))
    print(plot_fig9(data, OUT / "fig9.png"))


if __name__ == "__main__":
    main()
