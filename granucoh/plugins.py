"""Law discovery through pluggy hooks and the ``granucoh`` entry-point group.

Every law, built-in or third-party, reaches granucoh the same way: a
distribution names a module in its ``[project.entry-points.granucoh]`` table;
that module implements the hook :func:`granucoh_register_laws`, returning a
list of law classes. granucoh's own laws are registered by its own entry
point ``builtin = "granucoh.laws._builtin"``.

A plugin that fails to import (or exits while importing), breaks the hook's
signature, raises in it, or returns something that is not a law (or a law
whose parameter metadata cannot be shown) is *reported* (name, distribution,
reason) in :attr:`Registry.errors`; the other laws keep working. A plugin law
cannot take a built-in's name: it is refused, naming both distributions,
unless the user lists the plugin's distribution in ``GRANUCOH_ALLOW_OVERRIDE``.
Two plugins with the same kind and name are an error, never a silent override:
the name becomes unusable and :func:`get_law` says which distributions clash.

Set ``GRANUCOH_DISABLE_PLUGINS=1`` to load only granucoh's own laws (useful
in tests, so stray installed plugins cannot change results).
"""

from __future__ import annotations

import importlib.metadata
import inspect
import os
from typing import Any, Iterable

import attrs
import pluggy

from .core._hooks import PROJECT, hookimpl, hookspec  # the markers, defined below the laws
from .laws.base import KINDS, Law

__all__ = [
    "hookimpl",
    "hookspec",
    "LawEntry",
    "PluginError",
    "Registry",
    "load_registry",
    "registry",
    "reset_registry",
    "get_law",
    "available_laws",
    "ENTRY_POINT_GROUP",
]

ENTRY_POINT_GROUP = "granucoh"
#: Distributions (comma-separated) allowed to replace a built-in law of the same name.
OVERRIDE_VARIABLE = "GRANUCOH_ALLOW_OVERRIDE"


def _is_own(distribution: str) -> bool:
    """granucoh itself (installed, or run from a source tree), not a plugin such as
    granucoh-dmt."""
    return distribution == PROJECT or distribution.startswith(PROJECT + " (")



class LawSpecs:
    """Hook specifications a granucoh plugin may implement."""

    @hookspec
    def granucoh_register_laws(self) -> list[type[Law]]:
        """Return the law classes this plugin provides.

        Each must subclass :class:`~granucoh.laws.ContactLaw`,
        :class:`~granucoh.laws.CohesionLaw` or
        :class:`~granucoh.laws.RollingResistance`, be concrete and set a
        ``name`` unique within its kind.
        """

    @hookspec
    def granucoh_register_scenes(self) -> list:
        """Return the scene modules (or objects) this plugin provides.

        Each has ``NAME``, ``SUMMARY``, ``validate(scene)`` and
        ``build(scene) -> granucoh.scenes.Model`` (see :mod:`granucoh.scenes`).
        """


@attrs.frozen
class LawEntry:
    """A registered law: its class and who provides it."""

    kind: str
    name: str
    cls: type
    plugin: str
    distribution: str

    def describe(self) -> dict[str, Any]:
        d = self.cls.describe()
        d.update(plugin=self.plugin, distribution=self.distribution)
        return d


@attrs.frozen
class PluginError:
    """A plugin (or one of its laws) that could not be used, and why."""

    plugin: str
    distribution: str
    reason: str

    def __str__(self) -> str:
        return f"plugin {self.plugin!r} from distribution {self.distribution!r}: {self.reason}"


@attrs.define
class Registry:
    """The laws found, keyed by (kind, name), and the plugin errors met on the way."""

    laws: dict[tuple[str, str], LawEntry] = attrs.field(factory=dict)
    errors: list[PluginError] = attrs.field(factory=list)
    clashes: dict[tuple[str, str], list[LawEntry]] = attrs.field(factory=dict)
    scenes: dict[str, Any] = attrs.field(factory=dict)
    scene_sources: dict[str, str] = attrs.field(factory=dict)

    def add_scene(self, builder: Any, plugin: str, dist: str) -> None:
        name = builder.NAME
        if name in self.scenes:
            self.errors.append(PluginError(plugin, dist, (
                f"scene name {name!r} is also registered by {self.scene_sources[name]!r}; "
                "the first one is kept")))
            return
        self.scenes[name] = builder
        self.scene_sources[name] = dist

    def add(self, entry: LawEntry) -> None:
        key = (entry.kind, entry.name)
        first = self.laws.get(key)
        if first is not None and _is_own(first.distribution) and not _is_own(entry.distribution):
            self._take_builtin_name(key, first, entry)
            return
        if key in self.clashes:
            self.clashes[key].append(entry)
        elif key in self.laws:
            first = self.laws.pop(key)
            self.clashes[key] = [first, entry]
        else:
            self.laws[key] = entry
            return
        self.errors.append(PluginError(
            entry.plugin, entry.distribution,
            f"{entry.kind} law name {entry.name!r} is also registered by "
            + ", ".join(repr(e.distribution) for e in self.clashes[key] if e is not entry)
            + "; the name is unusable until one is uninstalled",
        ))

    def _take_builtin_name(self, key, builtin: LawEntry, entry: LawEntry) -> None:
        """A plugin law with a built-in's name: refused, unless the user names its
        distribution in GRANUCOH_ALLOW_OVERRIDE (then it replaces the built-in)."""
        allowed = {d.strip() for d in os.environ.get(OVERRIDE_VARIABLE, "").split(",")}
        if entry.distribution in allowed:
            self.laws[key] = entry
            return
        self.errors.append(PluginError(entry.plugin, entry.distribution, (
            f"{entry.kind} law name {entry.name!r} is granucoh's built-in (distribution "
            f"{builtin.distribution!r}); the plugin's law is not registered. To let "
            f"{entry.distribution!r} replace it, set {OVERRIDE_VARIABLE}={entry.distribution}")))

    def get(self, kind: str, name: str) -> type:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
        key = (kind, name)
        if key in self.clashes:
            dists = ", ".join(repr(e.distribution) for e in self.clashes[key])
            raise ValueError(f"{kind} law {name!r} is registered more than once (by {dists})")
        if key not in self.laws:
            names = ", ".join(sorted(n for k, n in self.laws if k == kind)) or "none"
            raise ValueError(f"unknown {kind} law {name!r}; registered {kind} laws: {names}")
        return self.laws[key].cls

    def names(self, kind: str) -> list[str]:
        return sorted(n for k, n in self.laws if k == kind)


def _short(exc: BaseException, limit: int = 300) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= limit else text[:limit] + "..."


def _validate_law(obj: Any) -> str | None:
    """Why ``obj`` is not a usable law class, or None if it is."""
    if not (inspect.isclass(obj) and issubclass(obj, Law)):
        return f"returned {obj!r}, which is not a granucoh law class"
    if inspect.isabstract(obj):
        missing = ", ".join(sorted(getattr(obj, "__abstractmethods__", ())))
        return f"law class {obj.__qualname__} is abstract (missing: {missing})"
    from .laws.base import shadowed_method

    clash = shadowed_method(obj)
    if clash:
        return clash
    kind, name = getattr(obj, "kind", None), getattr(obj, "name", None)
    if kind not in KINDS:
        return f"law class {obj.__qualname__} has kind {kind!r}; expected one of {KINDS}"
    if not isinstance(name, str) or not name.isidentifier():
        return f"law class {obj.__qualname__} has name {name!r}; expected an identifier"
    try:  # its parameter metadata, as `granucoh laws` shows it
        import json

        json.dumps(obj.describe())
    except Exception as exc:
        return (f"law class {obj.__qualname__} has malformed parameter metadata "
                f"({type(exc).__name__}: {_short(exc)})")
    return None


def _entry_points(only_own: bool) -> Iterable[importlib.metadata.EntryPoint]:
    eps = importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
    for ep in sorted(eps, key=lambda e: (e.dist.name if e.dist else "", e.name)):
        if only_own and (ep.dist is None or ep.dist.name != PROJECT):
            continue
        yield ep


def load_registry(entry_points: Iterable[Any] | None = None,
                  plugins: Iterable[tuple[str, str, Any]] = ()) -> Registry:
    """Discover laws and scenes.

    Parameters
    ----------
    entry_points : iterable of importlib.metadata.EntryPoint, optional
        Defaults to the installed ``granucoh`` group (only granucoh's own if
        ``GRANUCOH_DISABLE_PLUGINS`` is set).
    plugins : iterable of (name, distribution, module-or-object)
        Extra plugin objects registered directly, as if found by entry point.
    """
    if entry_points is None:
        entry_points = _entry_points(bool(os.environ.get("GRANUCOH_DISABLE_PLUGINS")))
    reg = Registry()
    candidates = _candidates(entry_points, reg)
    candidates.extend(plugins)
    pm, sources = _plugin_manager(candidates, reg)
    _collect(pm, "granucoh_register_laws", sources, reg, _validate_law,
             lambda obj, plugin, dist: reg.add(LawEntry(obj.kind, obj.name, obj, plugin, dist)))
    from .scenes import check_builder

    _collect(pm, "granucoh_register_scenes", sources, reg, check_builder, reg.add_scene)
    return reg


def _candidates(entry_points, reg: Registry) -> list[tuple[str, str, Any]]:
    """(name, distribution, module) of every plugin that imports; the others as errors."""
    candidates: list[tuple[str, str, Any]] = []
    for ep in entry_points:
        dist = ep.dist.name if getattr(ep, "dist", None) is not None else "<unknown>"
        try:
            candidates.append((ep.name, dist, ep.load()))
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # a broken plugin (even one calling sys.exit) must not
            reg.errors.append(PluginError(  # take the others down
                ep.name, dist, f"failed to import: {type(exc).__name__}: {_short(exc)}"))
    # Running from a source tree that was never installed (or installed before a
    # built-in module got its entry point): register the built-ins the way the
    # entry point would, under a distribution name that says so.
    from .laws import _builtin
    from .scenes import _builtin as _builtin_scenes

    loaded = [obj for _, _, obj in candidates]
    failed_own = any(_is_own(e.distribution) for e in reg.errors)
    for name, module in (("builtin", _builtin), ("builtin_scenes", _builtin_scenes)):
        if not failed_own and not any(obj is module for obj in loaded):
            candidates.append((name, PROJECT + " (not installed)", module))
    return candidates


def _plugin_manager(candidates, reg: Registry):
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(LawSpecs)
    sources: dict[str, str] = {}
    for name, dist, obj in candidates:
        try:
            pm.register(obj, name=f"{dist}:{name}")
            sources[f"{dist}:{name}"] = dist
        except Exception as exc:
            reg.errors.append(PluginError(name, dist, f"does not fit the hook interface: {exc}"))
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        reg.errors.append(PluginError(str(exc.plugin), "<unknown>", f"unknown hook: {exc}"))
    return pm, sources


def _collect(pm, hook: str, sources: dict, reg: Registry, check, add) -> None:
    """Call one registration hook of every plugin, granucoh's own first (so that a plugin
    cannot take a built-in scene's name); check and add what each returns."""
    impls = sorted(getattr(pm.hook, hook).get_hookimpls(),
                   key=lambda i: not _is_own(sources.get(i.plugin_name, "")))
    for impl in impls:
        plugin_name = impl.plugin_name.split(":", 1)[-1]
        dist = sources.get(impl.plugin_name, "<unknown>")
        try:
            result = impl.function()
        except KeyboardInterrupt:
            raise
        except BaseException as exc:
            reg.errors.append(PluginError(plugin_name, dist,
                                          f"{hook} raised {type(exc).__name__}: {_short(exc)}"))
            continue
        if not isinstance(result, (list, tuple)):
            reg.errors.append(PluginError(plugin_name, dist,
                                          f"{hook} must return a list, got {result!r}"))
            continue
        for obj in result:
            why = check(obj)
            if why:
                reg.errors.append(PluginError(plugin_name, dist, why))
            else:
                add(obj, plugin_name, dist)


_REGISTRY: Registry | None = None


def registry() -> Registry:
    """The process-wide registry, loaded on first use."""
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = load_registry()
    return _REGISTRY


def reset_registry() -> None:
    """Forget the cached registry (after installing or removing a plugin).

    Examples
    --------
    >>> from granucoh import available_laws, reset_registry
    >>> reset_registry()  # e.g. after pip install of a plugin package in a running notebook
    >>> "jkr" in [entry.name for entry in available_laws("cohesion")]
    True
    """
    global _REGISTRY
    _REGISTRY = None


def get_law(kind: str, name: str) -> type:
    """The law class registered as ``name`` for ``kind`` ("contact", "cohesion", "rolling").

    Examples
    --------
    >>> from granucoh import get_law
    >>> get_law("cohesion", "jkr")
    <class 'granucoh.laws.jkr.Jkr'>
    """
    return registry().get(kind, name)


def available_laws(kind: str | None = None) -> list[LawEntry]:
    """Registered laws, optionally of one kind, sorted by kind then name.

    Examples
    --------
    >>> from granucoh import available_laws
    >>> [entry.name for entry in available_laws("cohesion")][:4]
    ['jkr', 'none', 'sjkr', 'vdw']
    """
    entries = registry().laws.values()
    return sorted((e for e in entries if kind is None or e.kind == kind),
                  key=lambda e: (KINDS.index(e.kind), e.name))
