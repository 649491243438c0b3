"""Regenerate the paper's table3 as PNG (granucoh.outputs.gallery; same as `granucoh figure table3`).

Writes into the directory given as the first argument (default examples/figures/).
"""

import sys
from pathlib import Path

from granucoh.outputs.gallery import make

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures"

if __name__ == "__main__":
    for path in make("table3", OUT):
        print(path)
