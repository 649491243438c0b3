"""The modules' former paths keep working: ``import granucoh.escape`` and
``from granucoh.materials import Material`` give the very module that now lives in
``granucoh.studies.escape`` and ``granucoh.core.materials`` (docs/architecture.md "Layers").

A finder on ``sys.meta_path`` answers only for the names in :data:`MOVED`, and only with the
module object of the new path: one module, whichever name imported it first, so that a patch,
a registry or an ``isinstance`` check sees the same thing under both names.
"""

import importlib
import importlib.abc
import importlib.util
import sys

#: The layer subpackage of each module that once sat at the top of granucoh.
LAYER_OF = {
    "core": ("_validate", "errors", "_toml", "_identity", "_hooks", "progress", "materials",
             "bond", "converters", "conventions", "results"),
    "studies": ("vocabulary", "escape", "sweep", "fraction", "mixture", "reproduce",
                "validation", "testing"),
    "outputs": ("figures", "gallery", "gallery_names", "paraview", "animation", "export"),
}
#: former dotted name -> current dotted name
MOVED = {f"granucoh.{name}": f"granucoh.{layer}.{name}"
         for layer, names in LAYER_OF.items() for name in names}


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def __init__(self):
        self._specs = {}  # former name -> the module's own spec, while it is imported

    def find_spec(self, fullname, path=None, target=None):
        if fullname in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        module = importlib.import_module(MOVED[spec.name])
        self._specs[spec.name] = module.__spec__
        return module

    def exec_module(self, module):
        # the import system set the alias's spec on the module object: give it back its own,
        # so that the module still says where it lives (reload, inspect, pickling by name)
        module.__spec__ = self._specs.pop(module.__spec__.name)


def install() -> None:
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())
