"""The package's layers import one way only (#26, docs/architecture.md "Layers"): a module
may import from its own layer and the layers below it, never from one above — so that the
engine never reaches for the studies, nor the studies for the command line."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "granucoh"

#: The layers, lowest first: each top-level module or subpackage of granucoh in one.
LAYERS = {
    "core": ("core", "laws", "model"),
    "engine": ("plugins", "jit", "scene", "scenes", "integrators", "stability", "analytic",
               "impact"),
    "studies": ("studies",),
    "outputs": ("outputs",),
    "user": ("api", "cli", "_entry", "_moved", "__init__", "__main__"),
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


def test_the_layers_are_the_subpackages():
    """The top of the package holds the engine's modules, the user layer and one subpackage
    per other layer: a module of the core, the studies or the outputs lives in its folder."""
    from granucoh import _moved

    flat = {p.stem for p in PACKAGE.glob("*.py")}
    assert flat == {"plugins", "scene", "stability", "analytic", "impact", "api", "cli",
                    "_entry", "_moved", "__init__", "__main__"}
    for layer, names in _moved.LAYER_OF.items():
        assert {p.stem for p in (PACKAGE / layer).glob("*.py")} - {"__init__"} == set(names)


def test_the_former_module_paths_give_the_same_modules():
    """``granucoh.escape``, ``from granucoh.materials import ...``: the names from before the
    layers became folders still work, and give the one module, not a copy."""
    import importlib

    from granucoh import _moved

    for old, new in _moved.MOVED.items():
        module = importlib.import_module(old)
        assert module is importlib.import_module(new)
        assert module.__spec__.name == new  # it still says where it lives
    from granucoh.materials import Material
    from granucoh.core.materials import Material as Same
    assert Material is Same
