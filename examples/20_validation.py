"""Regenerate the gallery's validation figures: the sphere scene against Thornton & Ning
(1998)'s sticking velocity and Chung & Ooi (2011)'s Tests 4, 5 and 6, and the wall scene in
the real LIGGGHTS and LAMMPS where they are installed (granucoh.outputs.gallery; same as
`granucoh figure validation`; about a minute).

Writes into the directory given as the first argument (default examples/figures/).
"""

import sys
from pathlib import Path

from granucoh.outputs.gallery import make

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures"

if __name__ == "__main__":
    for path in make("validation", OUT):
        print(path)
