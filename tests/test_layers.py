"""The package's layers import one way only (#26, docs/architecture.md "Layers"): a module
may import from its own layer and the layers below it, never from one above — so that the
engine never reaches for the studies, nor the studies for the command line."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "granucoh"

#: The layers, lowest first: each top-level module or subpackage of granucoh in one.
LAYERS = {
    "core": ("_validate", "errors", "_toml", "_identity", "_hooks", "progress", "materials",
             "bond", "converters", "conventions", "laws", "model", "results"),
    "engine": ("plugins", "jit", "scene", "scenes", "integrators", "stability", "analytic",
               "impact"),
    "studies": ("vocabulary", "escape", "sweep", "fraction", "mixture", "reproduce",
                "validation", "testing"),
    "outputs": ("figures", "gallery", "gallery_names", "paraview", "animation", "export"),
    "user": ("api", "cli", "_entry", "__init__", "__main__"),
}
ORDER = list(LAYERS)
LAYER = {name: layer for layer, names in LAYERS.items() for name in names}


def _top(path: Path) -> str:
    return path.relative_to(PACKAGE).with_suffix("").parts[0]


def _imported(path: Path, node: ast.ImportFrom) -> list[str]:
    """The top-level granucoh modules an ``from ... import`` names."""
    if node.level == 0:
        parts = (node.module or "").split(".")
        if parts[0] != "granucoh":
            return []
        return [parts[1]] if len(parts) > 1 else [a.name for a in node.names]
    here = list(path.relative_to(PACKAGE).parent.parts)
    base = here[:len(here) - (node.level - 1)] if node.level > 1 else here
    parts = base + (node.module.split(".") if node.module else [])
    return [parts[0]] if parts else [a.name for a in node.names]


def test_every_module_has_a_layer():
    tops = {_top(p) for p in PACKAGE.rglob("*.py")}
    assert tops - set(LAYER) == set(), "put the new module in a layer of LAYERS"


def test_imports_go_down_the_layers_only():
    upward = []
    for path in PACKAGE.rglob("*.py"):
        mine = ORDER.index(LAYER[_top(path)])
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                for name in _imported(path, node):
                    if name in LAYER and ORDER.index(LAYER[name]) > mine:
                        upward.append(f"{path.relative_to(PACKAGE)} imports {name} "
                                      f"({LAYER[_top(path)]} -> {LAYER[name]})")
    assert upward == []
