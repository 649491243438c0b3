"""Fixed-step throughput against batch size, NumPy path and compiled path, planar and 3-D.

    python benchmarks/throughput.py      # prints the figures, writes throughput.json/.png

The figures are ``benchmarks/run.py``'s ``compiled_throughput`` (one run, the same machine),
drawn as scene-steps per second against the batch size. Not a test.
"""

from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).parent


def draw(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    styles = {"numpy": ("C0", "NumPy"), "compiled": ("C3", "compiled (numba)")}
    for name, rates in result["paths"].items():
        path_name, space = name.split("_")
        colour, label = styles[path_name]
        sizes = [int(b) for b in rates]
        ax.loglog(sizes, list(rates.values()), "o-" if space == "planar" else "s--",
                  color=colour, label=f"{label}, {'planar' if space == 'planar' else '3-D'}")
    ax.set_xlabel("batch size (scenes run together)")
    ax.set_ylabel("scene-steps per second")
    ax.set_title(f"fixed-step Verlet, wall scene, Bo = 500 ({result['threads']} threads)",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    import sys

    sys.path.insert(0, str(HERE))
    from run import compiled_throughput

    result = compiled_throughput(repeat=5)
    (HERE / "throughput.json").write_text(json.dumps(result, indent=1))
    for name, rates in result.get("paths", {}).items():
        print(f"{name:16s} " + "  ".join(f"{b:>5}: {r:8.3g}" for b, r in rates.items()))
    if result.get("paths"):
        print(f"compile {result['compile_seconds']:.1f} s once; first call from the cache "
              f"{result['cached_load_seconds']:.2f} s")
        draw(result, HERE / "throughput.png")


if __name__ == "__main__":
    main()
