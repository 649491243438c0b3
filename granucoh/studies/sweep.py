"""Scene files (TOML) and parameter sweeps of the escape velocity.

A scene file describes one scene, its search, and optionally a grid to sweep::

    [scene]                 # kind, law, bond, theta_deg, contact, rolling, gravity,
                            #   conventions ("paper", "lammps", "liggghts"), alpha_deg and
                            #   phi_deg (the oblique scene's)
    kind = "wall"
    law = "sjkr"
    bond = 500
    [law_options]           # passed to the law's from_bond (e.g. break_at = "pull_off_force")
    [material]              # Table 1 overrides: density, youngs_modulus, poisson_ratio,
    restitution = 0.8       #   restitution, static_friction, rolling_friction
    [materials.wall]        # one body's own material (api, carrier: density,
    youngs_modulus = 2e11   #   youngs_modulus, poisson_ratio; wall: youngs_modulus
    poisson_ratio = 0.3     #   (inf: rigid), poisson_ratio); wins over [material]
    [contacts.carrier_wall] # one pair's own coefficients (api_carrier, carrier_wall,
    static_friction = 0.3   #   api_wall: restitution, static_friction, rolling_friction)
    [particles]             # api_radius, carrier_radius (m)
    [search]                # integrator ("verlet"/"ivp"), dt (s or "auto"), method, rtol,
    accuracy = 0.005        #   accuracy (relative) or tol (m/s), search, points, levels,
                            #   estimate (false: no discretisation estimate), kernel
                            #   ("auto", "numpy", "compiled": where the runs go)
    [sweep]                 # lists: every combination is one point
    bond = [500, 5000]
    restitution = [0.6, 0.8, 1.0]

Sweepable keys: ``bond``, ``theta_deg``, ``law``, ``contact``, ``rolling``, ``restitution``,
``static_friction``, ``rolling_friction``, ``api_radius``, ``carrier_radius``, and every key
of the ``[materials.*]`` and ``[contacts.*]`` tables, written as a nested table in
``[sweep]`` (``materials.wall.youngs_modulus = [5e6, 2e9, 2e11]``).
A bad file gets a ``ValueError`` naming the table and key, the value and what
was expected.

A bodies scene file (``kind = "bodies"``, :mod:`granucoh.scenes.bodies`) sweeps too: its
``[sweep]`` keys name a table of the file and a key in it (``[sweep.contacts.bond] bond =
[500, 5000]``, ``[sweep.bodies.api] theta_deg = [0, 30]``, ``[sweep.coat.api] count = [10,
20]``); each point is the file with those values, its row the swept values and the escape
velocity (:class:`BodiesSweep`).

:func:`run_sweep` writes one CSV row per point (all inputs, the escape velocity,
its bracket, the runs used), appending each as it completes, so an interrupted
sweep resumes where it stopped: points already in the file are skipped. Points
run in this process, in ``workers`` local processes, or on a Dask cluster
(``scheduler`` address), with a progress bar (tqdm) on standard error.
"""

from __future__ import annotations

import contextlib

import csv
import functools
import hashlib
import io
import itertools
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from ..core._validate import require_count
from ..core.materials import BODY_KEYS, PAIR_COEFFICIENTS, WALL_PAIR_NAMES

__all__ = ["SceneFile", "BodiesSweep", "load_scene_file", "parse_scene_file", "run_sweep",
           "solve_point", "SWEEPABLE", "COLUMNS"]

_SCENE = {"kind": str, "law": str, "bond": float, "theta_deg": float, "contact": str,
          "rolling": str, "gravity": bool, "conventions": str, "alpha_deg": float,
          "phi_deg": float}
_MATERIAL = {"density": float, "youngs_modulus": float, "poisson_ratio": float,
             "restitution": float, "static_friction": float, "rolling_friction": float}
_PARTICLES = {"api_radius": float, "carrier_radius": float}
_SEARCH = {"integrator": str, "dt": (float, str), "method": str, "rtol": float, "tol": float,
           "accuracy": float, "search": str, "points": int, "levels": int, "estimate": bool,
           "kernel": str}
SWEEPABLE = {"bond": float, "theta_deg": float, "alpha_deg": float, "phi_deg": float,
             "law": str, "contact": str, "rolling": str,
             "restitution": float,
             "static_friction": float, "rolling_friction": float, "api_radius": float,
             "carrier_radius": float}
_TABLES = {"scene": _SCENE, "material": _MATERIAL, "particles": _PARTICLES, "search": _SEARCH}
#: Tables of tables: [materials.BODY] and [contacts.PAIR]; each key is a point key
#: "materials.wall.youngs_modulus", "contacts.carrier_wall.static_friction" (None: not set).
_NESTED = {"materials": BODY_KEYS,
           "contacts": {pair: PAIR_COEFFICIENTS for pair in WALL_PAIR_NAMES}}
NESTED_KEYS = tuple(f"{table}.{who}.{key}" for table, spec in _NESTED.items()
                    for who, keys in spec.items() for key in keys)
SWEEPABLE.update({key: float for key in NESTED_KEYS})

#: CSV columns: the full parameter set of a point, then its result.
COLUMNS = ("key", "granucoh_version", "kind", "law", "bond", "theta_deg", "alpha_deg", "phi_deg",
           "contact", "rolling",
           "gravity", "conventions", "law_options", "restitution", "static_friction",
           "rolling_friction",
           "density", "youngs_modulus", "poisson_ratio", "api_radius", "carrier_radius",
           *NESTED_KEYS, "integrator", "dt", "method", "rtol", "kernel",
           "accuracy", "tol", "search", "points", "levels", "estimate", "escape_velocity",
           "error_estimate", "error_bracket", "error_discretisation", "target", "met",
           "bracket_low", "bracket_high", "dt_used", "kernel_used", "simulations", "monotonic")

_DEFAULTS = {"kind": "wall", "law": "sjkr", "bond": 500.0, "theta_deg": 0.0, "alpha_deg": 0.0,
             "phi_deg": 0.0,
             "contact": "hertz_mindlin", "rolling": "cdt",
             "gravity": False, "density": 1500.0, "youngs_modulus": 5e6, "poisson_ratio": 0.2,
             "restitution": 1.0, "static_friction": 0.45, "rolling_friction": 0.3,
             "api_radius": 5e-6, "carrier_radius": 100e-6, "integrator": "verlet",
             "dt": "auto", "method": "DOP853", "rtol": 1e-8, "accuracy": 0.005, "tol": None,
             "search": "multisection", "points": 8, "levels": 4, "estimate": True, "kernel": "auto",
             "conventions": "paper", **{key: None for key in NESTED_KEYS}}


def _physical(key: str) -> tuple | None:
    """The physical range of a scene-file key (as on the command line), if it has one."""
    from ..core.bond import BOND_RANGE
    from ..core.materials import PHYSICAL_RANGES

    name = key.rsplit(".", 1)[-1]
    if name in ("api_radius", "carrier_radius"):
        return PHYSICAL_RANGES["radius"] + ("m",)
    if name in ("density", "youngs_modulus"):
        unit = {"density": "kg/m^3", "youngs_modulus": "Pa"}[name]
        return PHYSICAL_RANGES[name] + (unit,)
    if name == "bond":
        return BOND_RANGE + ("",)
    return None


def _in_range(table: str, key: str, value: Any) -> Any:
    limits = _physical(key)
    if limits is None or not isinstance(value, float):
        return value
    lo, hi, unit = limits
    rigid_wall = key == "materials.wall.youngs_modulus" or (table == "materials.wall"
                                                            and key == "youngs_modulus")
    if rigid_wall and value == float("inf"):
        return value
    if not lo <= value <= hi:
        raise ValueError(f"[{table}] {key} = {value!r}: must be in [{lo:g}, {hi:g}]"
                         + (f" {unit}" if unit else "") + (" or inf" if rigid_wall else ""))
    return value


def _typed(table: str, key: str, value: Any, kind) -> Any:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    for k in kinds:
        if k is float and isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if k is int and isinstance(value, int) and not isinstance(value, bool):
            return value
        if k is str and isinstance(value, str):
            return value
        if k is bool and isinstance(value, bool):
            return value
    names = " or ".join({float: "a number", int: "a whole number", str: "a string",
                         bool: "true or false"}[k] for k in kinds)
    raise ValueError(f"[{table}] {key} = {value!r}: expected {names}")


@attrs.frozen
class SceneFile:
    """A validated scene file: the base point, law options and the sweep grid."""

    base: dict[str, Any]
    law_options: dict[str, Any]
    grid: dict[str, tuple]
    source: str = ""

    def points(self) -> list[dict[str, Any]]:
        """Every combination of the grid, in a fixed order, merged into the base point."""
        keys = sorted(self.grid)
        return [{**self.base, **dict(zip(keys, combo))}
                for combo in itertools.product(*(self.grid[k] for k in keys))]

    def count(self) -> int:
        """How many points the grid has (without building them)."""
        return math.prod(len(v) for v in self.grid.values())

    def first(self) -> dict[str, Any]:
        """The grid's first point."""
        return {**self.base, **{k: v[0] for k, v in self.grid.items()}}


def parse_scene_file(text: str, source: str = "<string>") -> SceneFile:
    """Parse and validate a scene file's TOML text."""
    from ..core._toml import parse

    data = parse(text, source)
    unknown = set(data) - set(_TABLES) - set(_NESTED) - {"law_options", "sweep"}
    if unknown:
        raise ValueError(f"{source}: unknown table(s) {sorted(unknown)}; expected "
                         f"{sorted([*_TABLES, *_NESTED, 'law_options', 'sweep'])}")
    base = dict(_DEFAULTS)
    for table, spec in _TABLES.items():
        section = data.get(table, {})
        if not isinstance(section, dict):
            raise ValueError(f"{source}: [{table}] must be a table, got {section!r}")
        for key, value in section.items():
            if key not in spec:
                raise ValueError(f"[{table}] {key}: unknown key; expected one of {sorted(spec)}")
            base[key] = _in_range(table, key, _typed(table, key, value, spec[key]))
    base.update(_nested_tables(data, source))
    from .vocabulary import refuse_unused_settings

    try:
        refuse_unused_settings(data.get("search", {}))
    except ValueError as exc:
        raise ValueError(f"{source}: [search] {exc}") from None
    if isinstance(base["dt"], str) and base["dt"] != "auto":
        raise ValueError(f"[search] dt = {base['dt']!r}: expected a time in s or 'auto'")
    _check_kernel("[search] kernel", base["kernel"])
    law_options = data.get("law_options", {})
    if not isinstance(law_options, dict):
        raise ValueError(f"{source}: [law_options] must be a table, got {law_options!r}")
    grid = _grid(data.get("sweep", {}), source)
    spec = SceneFile(base, dict(law_options), grid, source)
    first = spec.first()
    try:
        _check_point(spec, first)
    except ValueError as exc:
        where = ", ".join(f"{k} = {first[k]!r}" for k in sorted(grid))
        raise ValueError(f"{exc} (the first point of [sweep]: {where})" if grid else str(exc)) \
            from None
    for key, values in grid.items():  # every value once, so a bad one fails now, not mid-sweep
        for value in values:
            try:
                _check_point(spec, {**first, key: value})
            except ValueError as exc:
                raise ValueError(f"[sweep] {key} = {value!r}: {exc}") from None
    if 1 < spec.count() <= CHECK_ALL_POINTS:  # and every combination, where that is cheap
        for point in spec.points():
            try:
                _check_point(spec, point)
            except ValueError as exc:
                where = ", ".join(f"{k} = {point[k]!r}" for k in sorted(grid))
                raise ValueError(f"[sweep] the point {where}: {exc}") from None
    return spec


def _grid(sweep, source: str) -> dict[str, tuple]:
    """The [sweep] table as key -> values, each value typed and in range."""
    if not isinstance(sweep, dict):
        raise ValueError(f"{source}: [sweep] must be one table of keys and lists of values, "
                         f"got {'an array of tables' if isinstance(sweep, list) else repr(sweep)}")
    grid = {}
    for key, values in _flatten(sweep).items():
        if key.startswith(LAW_OPTION):  # a law's option: checked when the scene is built
            if not isinstance(values, list) or not values:
                raise ValueError(f"[sweep] {key} = {values!r}: expected a non-empty list")
            grid[key] = tuple(_typed("sweep", key, v, (float, str, bool)) for v in values)
            continue
        if key not in SWEEPABLE:
            raise ValueError(f"[sweep] {key}: cannot be swept; sweepable keys are "
                             f"{sorted(SWEEPABLE)}")
        if not isinstance(values, list) or not values:
            raise ValueError(f"[sweep] {key} = {values!r}: expected a non-empty list")
        grid[key] = tuple(_in_range("sweep", key, _typed("sweep", key, v, SWEEPABLE[key]))
                          for v in values)
    return grid


def _nested_tables(data: dict, source: str) -> dict:
    """[materials.BODY] and [contacts.PAIR] as point keys, checked."""
    out = {}
    for table, spec in _NESTED.items():
        section = data.get(table, {})
        if not isinstance(section, dict):
            raise ValueError(f"{source}: [{table}] must be a table, got {section!r}")
        for who, entries in section.items():
            if who not in spec:
                raise ValueError(f"[{table}.{who}]: unknown {table[:-1]}; expected one of "
                                 f"{sorted(spec)}")
            if not isinstance(entries, dict):
                raise ValueError(f"[{table}.{who}] must be a table, got {entries!r}")
            for key, value in entries.items():
                if key not in spec[who]:
                    raise ValueError(f"[{table}.{who}] {key}: unknown key; expected one of "
                                     f"{sorted(spec[who])}")
                out[f"{table}.{who}.{key}"] = _in_range(
                    f"{table}.{who}", key, _typed(f"{table}.{who}", key, value, float))
    from .vocabulary import body_materials
    from ..scene import _pair_coefficients

    nested = _nested_args(out)
    try:  # here, once, so that the message names the tables (make_scene checks them again)
        body_materials(None, nested["materials"])
        _pair_coefficients(nested["pairs"])
    except ValueError as exc:
        raise ValueError(f"{source}: [materials.*] / [contacts.*]: {exc}") from None
    return out


def _nested_args(point: dict) -> dict:
    """The point's per-body and per-pair keys as make_scene's ``materials`` and ``pairs``."""
    nested: dict = {"materials": {}, "contacts": {}}
    for key in NESTED_KEYS:
        if point.get(key) is not None:
            table, who, name = key.split(".")
            nested[table].setdefault(who, {})[name] = point[key]
    return {"materials": nested["materials"], "pairs": nested["contacts"]}


def _flatten(table: dict, prefix: str = "") -> dict:
    """Nested TOML tables as dotted keys: {"materials": {"wall": {"E": [..]}}} ->
    {"materials.wall.E": [..]}."""
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def load_scene_file(path, kernel: str | None = None) -> SceneFile:
    """Read and validate a scene file (TOML); ``kernel`` replaces its [search] kernel.

    Examples
    --------
    >>> from granucoh.studies.sweep import load_scene_file
    >>> spec = load_scene_file("examples/scenes/fig3_sweep.toml")  # from the source tree
    >>> type(spec).__name__
    'SceneFile'
    """
    from ..core._toml import read_text

    p = Path(path)
    text = read_text(p)
    from ..core._toml import parse

    data = parse(text, str(p))
    if isinstance(data.get("scene"), dict) and data["scene"].get("kind") == BODIES:
        if kernel is not None:
            _check_kernel("kernel", kernel)
        return BodiesSweep.from_table(data, str(p), kernel)
    spec = parse_scene_file(text, str(p))
    if kernel is None:
        return spec
    _check_kernel("kernel", kernel)
    return attrs.evolve(spec, base={**spec.base, "kernel": kernel})


BODIES = "bodies"
#: The result columns of a bodies scene file's sweep, after its swept keys.
BODIES_RESULTS = ("escape_velocity", "error_estimate", "error_bracket", "error_discretisation",
                  "target", "met", "bracket_low", "bracket_high", "dt_used", "kernel_used",
                  "simulations", "monotonic")


@attrs.frozen
class BodiesSweep:
    """A bodies scene file's sweep (:mod:`granucoh.scenes.bodies`): its tables and a grid of
    dotted keys into them (``contacts.bond.bond``, ``bodies.api.theta_deg``,
    ``coat.api.count``, ``search.accuracy``), each point the file with those values set."""

    table: dict
    grid: dict
    source: str = ""
    law_options: dict = attrs.field(factory=dict)

    @classmethod
    def from_table(cls, data: dict, source: str, kernel: str | None = None) -> BodiesSweep:
        data = json.loads(json.dumps(data))  # a plain copy, as every point's
        sweep = data.pop("sweep", {})
        if kernel is not None:
            data.setdefault("search", {})["kernel"] = kernel
        if not isinstance(sweep, dict):
            raise ValueError(f"{source}: [sweep] must be one table of dotted keys and lists of "
                             f"values, got {sweep!r}")
        grid = {}
        for key, values in _flatten(sweep).items():
            if not isinstance(values, list) or not values:
                raise ValueError(f"[sweep] {key} = {values!r}: expected a non-empty list")
            *tables, name = key.split(".")
            where = data
            for t in tables:
                where = where.get(t) if isinstance(where, dict) else None
            if not tables or not isinstance(where, dict):
                raise ValueError(f"[sweep] {key}: no table [{'.'.join(tables)}] in the file to "
                                 "set it in; sweep keys name a table of the file and its key "
                                 "(contacts.bond.bond, bodies.api.theta_deg, coat.api.count)")
            grid[key] = tuple(values)
        spec = cls(data, grid, source)
        for point in spec.points()[:CHECK_ALL_POINTS]:  # a bad value fails now, naming it
            try:
                _bodies_scene(point)
            except ValueError as exc:
                where = ", ".join(f"{k} = {point[k]!r}" for k in sorted(grid))
                raise ValueError(f"[sweep] the point {where}: {exc}") from None
        return spec

    @property
    def columns(self) -> tuple:
        return ("key", "granucoh_version", "scene_file", *sorted(self.grid), *BODIES_RESULTS)

    def points(self) -> list[dict]:
        keys = sorted(self.grid)
        out = []
        for combo in itertools.product(*(self.grid[k] for k in keys)):
            table = json.loads(json.dumps(self.table))
            for key, value in zip(keys, combo):
                *tables, name = key.split(".")
                where = table
                for t in tables:
                    where = where[t]
                where[name] = value
            out.append({"kind": BODIES, "scene_file": self.source, "table": table,
                        **dict(zip(keys, combo))})
        return out

    def count(self) -> int:
        return math.prod(len(v) for v in self.grid.values())


def _bodies_scene(point: dict):
    """(the Scene, the integrator and search settings) of a bodies sweep's point."""
    from .vocabulary import INTEGRATOR_DEFAULTS, SEARCH_DEFAULTS, _split
    from ..scenes.bodies import scene_from_table

    scene, search = scene_from_table(point["table"], point["scene_file"])
    try:
        integrator, settings = _split(search, INTEGRATOR_DEFAULTS, SEARCH_DEFAULTS)
    except ValueError as exc:
        raise ValueError(f"[search] {exc}") from None
    return scene, integrator, settings


def _bodies_row(point: dict) -> dict:
    """A bodies sweep point's CSV row: its swept values and its escape velocity."""
    from .. import __version__
    from .vocabulary import _search as search

    scene, integrator, settings = _bodies_scene(point)
    integ, res = search(scene, integrator, settings, None)
    dt_used = res.integrator.get("dt", "")
    row = {k: v for k, v in point.items() if k not in ("kind", "table")}
    row.update(key=point_key(point, {}), granucoh_version=__version__,
               escape_velocity=float(res.escape_velocity),
               error_estimate=float(res.error_estimate),
               error_bracket=float(res.error_parts["bracket"]),
               error_discretisation=float(res.error_parts["discretisation"]),
               target=float(res.target), met=bool(res.met), bracket_low=float(res.low),
               bracket_high=float(res.high), dt_used=dt_used if np.ndim(dt_used) == 0 else
               float(np.max(dt_used)), kernel_used=res.integrator.get("kernel", ""),
               simulations=res.simulations, monotonic=bool(res.monotonic))
    return row


def _check_kernel(where: str, kernel) -> None:
    from ..integrators import KERNELS

    if kernel not in KERNELS:
        raise ValueError(f"{where} = {kernel!r}: expected one of "
                         f"{', '.join(map(repr, KERNELS))}")


def _check_point(spec: SceneFile, point: dict) -> None:
    """Build the point's scene and integrator once, so a bad value fails at load time."""
    from ..core.conventions import get

    _scene(point, spec.law_options)
    _integrator(point)
    get(point["conventions"])


def _integrator(point: dict):
    from .vocabulary import make_integrator

    dt = None if point["dt"] == "auto" else point["dt"]
    return make_integrator(point["integrator"], dt, point["method"], point["rtol"],
                           kernel=point["kernel"])


#: The prefix of a swept law option's key: [sweep.law_options] area = [...] is the point key
#: "law_options.area", [sweep.law_options.contact] cap_force = [...] "law_options.contact.
#: cap_force".
LAW_OPTION = "law_options."


def point_law_options(point: dict, law_options: dict) -> dict:
    """The law options of a point: the file's [law_options] with the point's swept ones."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in law_options.items()}
    for key, value in point.items():
        if key.startswith(LAW_OPTION):
            *slot, name = key[len(LAW_OPTION):].split(".")
            (out.setdefault(slot[0], {}) if slot else out)[name] = value
    return out


def _scene(point: dict, law_options: dict):
    from .vocabulary import make_scene
    from ..core.materials import Material

    law_options = point_law_options(point, law_options)

    material = Material(density=point["density"], youngs_modulus=point["youngs_modulus"],
                        poisson_ratio=point["poisson_ratio"])
    return make_scene(scene=point["kind"], law=point["law"], bond=point["bond"],
                      alpha_deg=point["alpha_deg"], phi_deg=point["phi_deg"],
                      **_nested_args(point),
                      theta_deg=point["theta_deg"], rolling=point["rolling"],
                      restitution=point["restitution"], friction=point["static_friction"],
                      rolling_friction=point["rolling_friction"],
                      api_radius=point["api_radius"], carrier_radius=point["carrier_radius"],
                      material=material, gravity=point["gravity"], contact=point["contact"],
                      conventions=point["conventions"], law_options=law_options)


#: A sweep of more points than this needs ``confirm=True`` (``--yes``).
MAX_POINTS = 10_000
#: Scene files of up to this many points have every point checked when they are read.
CHECK_ALL_POINTS = 1000


def point_key(point: dict, law_options: dict) -> str:
    """A digest of everything that decides a point's result: every resolved parameter of
    the point, the law options and granucoh's version. A row is reused only under it."""
    from .. import __version__

    text = json.dumps({"point": point, "law_options": law_options, "version": __version__,
                       "laws": _provenance(point)}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _provenance(point: dict) -> dict:
    """Which distribution (and version) provides each law and the scene a point uses, so a
    row computed with another implementation of the same name is never reused."""
    from ..plugins import registry

    reg = registry()
    out = {}
    for kind, key in (("cohesion", "law"), ("contact", "contact"), ("rolling", "rolling")):
        entry = reg.laws.get((kind, point.get(key)))
        if entry is not None:
            out[kind] = [entry.distribution, _version(entry.distribution),
                         f"{entry.cls.__module__}.{entry.cls.__qualname__}"]
    out["scene"] = reg.scene_sources.get(point.get("kind"), "?")
    return out


@functools.lru_cache(maxsize=None)
def _version(distribution: str) -> str:
    """An installed distribution's version, looked up once per process ("?" if none)."""
    import importlib.metadata

    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return "?"


def _search(point: dict, law_options: dict):
    """The escape-velocity search of a point's scene (array-valued fields: a batch) with the
    point's integrator and search settings."""
    from .escape import find_escape_velocity

    return find_escape_velocity(_scene(point, law_options), _integrator(point),
                                accuracy=point["accuracy"], tol=point["tol"],
                                method=point["search"], points=point["points"],
                                levels=point["levels"], estimate=point["estimate"])


def _row(point: dict, law_options: dict, res, n: tuple = ()) -> dict:
    """A point's CSV row from a search result (``n``: the point's index in a batch)."""
    from .. import __version__

    def at(a):
        return np.asarray(a)[n]

    dt_used = res.integrator.get("dt", "")
    row = {k: point[k] for k in COLUMNS if k in point}
    row.update(key=point_key(point, law_options), granucoh_version=__version__,
               law_options=json.dumps(point_law_options(point, law_options), sort_keys=True),
               escape_velocity=float(at(res.escape_velocity)),
               error_estimate=float(at(res.error_estimate)),
               error_bracket=float(at(res.error_parts["bracket"])),
               error_discretisation=float(at(res.error_parts["discretisation"])),
               target=float(at(res.target)), met=bool(at(res.met)),
               bracket_low=float(at(res.low)), bracket_high=float(at(res.high)),
               dt_used=dt_used if np.ndim(dt_used) == 0 else dt_used[n[0]],
               kernel_used=res.integrator.get("kernel", ""),
               simulations=res.simulations, monotonic=bool(at(res.monotonic)))
    return row


def solve_point(point: dict, law_options: dict) -> dict:
    """One point of a sweep: its escape velocity and error (a top-level function, so it
    pickles)."""
    if point.get("kind") == BODIES:
        return _bodies_row(point)
    return _row(point, law_options, _search(point, law_options))


#: The point keys a batched search can vary within one batch (array-valued Scene fields).
BATCHED_KEYS = ("bond", "theta_deg", "alpha_deg", "phi_deg", "restitution", "static_friction",
                "rolling_friction")


def batch_groups(todo: list, law_options: dict) -> list[list]:
    """The points that one batched search can take together with the numbers each would get
    alone, as (index, point) lists in grid order: equal in every key but
    :data:`BATCHED_KEYS` (none of them unset), on the fixed step. With dt = "auto" each
    member of a batched search takes its own step (:meth:`FixedStep.resolved
    <granucoh.integrators.fixed_step.FixedStep.resolved>`), the one it would take alone.
    The event-driven integrator, and a scene with its own bracket (which may depend on the
    whole batch), run their points alone."""
    from .. import scenes

    groups: dict = {}
    for i, p in todo:
        own_bracket = hasattr(scenes.get(p["kind"]), "default_bracket")
        if own_bracket or p["integrator"] != "verlet":
            key = ("alone", i)
        else:
            key = tuple((k, repr(v)) for k, v in sorted(p.items())
                        if k not in BATCHED_KEYS or v is None)
        groups.setdefault(key, []).append((i, p))
    return list(groups.values())


def solve_group(group: list, law_options: dict) -> list:
    """One batched search over the points of a :func:`batch_groups` group: (index, row)
    pairs, each row as :func:`solve_point` would give it (``simulations`` is the batch's
    total, shared)."""
    if len(group) == 1:
        return [(group[0][0], solve_point(group[0][1], law_options))]
    first = group[0][1]
    arrays = {k: np.array([p[k] for _, p in group], dtype=float) for k in BATCHED_KEYS
              if first[k] is not None}
    res = _search({**first, **arrays}, law_options)
    return [(i, _row(p, law_options, res, (n,))) for n, (i, p) in enumerate(group)]


def _done(out: Path, wanted: set, columns: tuple = COLUMNS) -> set:
    """The keys of the finished rows in ``out``. A torn last row (a run killed while
    writing) is cut off, to be computed again; rows of other settings are refused."""
    if not out.exists() or out.stat().st_size == 0:
        return set()
    raw = out.read_bytes()
    end = raw.rfind(b"\n") + 1
    text = raw[:end].decode(errors="replace")
    rows = list(csv.reader(text.splitlines()))
    if not rows or tuple(rows[0]) != columns:
        raise ValueError(f"{out}: exists with other columns than this granucoh's sweep "
                         "writes (another program, an older granucoh, or another sweep's "
                         "grid); remove it or write elsewhere")
    good = [r for r in rows[1:] if len(r) == len(columns)]
    if end < len(raw) or len(good) < len(rows) - 1:
        part = out.with_name(out.name + ".part")  # keep the complete rows only, atomically
        with part.open("w", newline="") as fh:
            csv.writer(fh).writerows([rows[0], *good])
        os.replace(part, out)
        torn = len(rows) - 1 - len(good) + (end < len(raw))
        print(f"granucoh: note: {out}: dropped {torn} torn row(s); computed again, in the "
              "grid's place", file=sys.stderr)
    from ..core.results import refuse_repeated

    refuse_repeated(out, [r[0] for r in good])
    keys = {r[0] for r in good}
    stale = keys - wanted
    if stale:
        raise ValueError(f"{out}: {len(stale)} of its {len(keys)} rows were computed with other "
                         "settings than this scene file gives (other values, law options or "
                         "granucoh version); write to another --out, or remove the file")
    return keys


@contextlib.contextmanager
def _exclusive(out: Path):
    """Hold the lock of ``out`` (an advisory lock on OUT.lock beside it, which holds the
    writer's process id) for a sweep: a second sweep on the same file is refused at once,
    naming the first one's process. The lock file stays (removing it would let a third
    sweep lock a new one beside a second); it may be deleted whenever no sweep runs.
    Without ``fcntl`` (Windows) there is no lock."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    lock = out.with_name(out.name + ".lock")
    try:
        fh = lock.open("a+")
    except OSError as exc:
        raise ValueError(f"--out {str(out)!r}: cannot create its lock file {str(lock)!r}: "
                         f"{exc.strerror}") from None
    with fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "unknown"
            raise ValueError(f"{out}: another sweep (process {holder}) is writing this file; "
                             "wait for it to finish, or write to another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _grid_order(out: Path, rank: dict) -> None:
    """Rewrite ``out`` (atomically) with its rows in the grid's order, if they are not: a
    row computed again after a repair, or one that waited for an interrupted point, was
    appended after later ones."""
    if not out.exists():
        return
    with out.open(newline="") as fh:
        rows = list(csv.reader(fh))
    body = rows[1:]
    places = [rank.get(r[0], math.inf) for r in body]
    if places == sorted(places):
        return
    ordered = [r for _, r in sorted(zip(places, body), key=lambda x: x[0])]
    part = out.with_name(out.name + ".part")
    with part.open("w", newline="") as fh:
        csv.writer(fh).writerows([rows[0], *ordered])
    os.replace(part, out)


def _estimate_note(n_todo: int, seconds_first: float) -> str:
    return (f"sweep: {n_todo} points to compute, about {n_todo * seconds_first:.0f} s at the "
            f"first task's pace ({seconds_first:.2g} s a point)")


def run_sweep(spec: SceneFile, out, workers: int = 1, scheduler: str | None = None,
              progress: bool = True, confirm: bool = False, batch: bool = True) -> dict:
    """Run every point of ``spec`` not yet in ``out`` (CSV); returns a summary.

    Rows are written in the grid's order whatever the worker count, each as one
    flushed line under a key of its full parameter set (:func:`point_key`), so a
    rerun reuses exactly the finished rows and a file of other settings is refused.

    Parameters
    ----------
    workers : int
        Local processes (1: this process); at most the points to compute and the
        machine's cores (said on standard error when fewer are used).
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``); needs the
        ``dask`` extra (``pip install "granucoh[dask]"``).
    progress : bool
        A progress bar on standard error.
    confirm : bool
        Allow more than :data:`MAX_POINTS` points.
    batch : bool
        Run the points that can share a search as one batched search each
        (:func:`batch_groups`: same numbers as alone, tested); False: every point alone.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from granucoh.core.results import read_sweep
    >>> from granucoh.studies.sweep import load_scene_file, run_sweep
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "two.toml").write_text('''
    ... [scene]
    ... law = "sjkr"
    ... [search]
    ... accuracy = 0.05
    ... [sweep]
    ... bond = [500.0, 5000.0]
    ... ''')
    >>> summary = run_sweep(load_scene_file(folder / "two.toml"), folder / "two.csv",
    ...                     progress=False)
    >>> summary["computed"], len(read_sweep(folder / "two.csv"))
    (2, 2)
    """
    require_count("workers", workers)
    out = Path(out)
    if spec.count() > MAX_POINTS and not confirm:
        raise ValueError(f"the sweep has {spec.count():,} points, more than {MAX_POINTS:,}; "
                         "pass --yes (confirm=True) to run it, or make the grid smaller")
    points = spec.points()
    keys = [point_key(p, spec.law_options) for p in points]
    with _exclusive(out):
        return _sweep(spec, out, points, keys, workers, scheduler, progress, batch)


def _sweep(spec, out: Path, points, keys, workers, scheduler, progress, batch) -> dict:
    """run_sweep's work, under the output's lock."""
    from tqdm import tqdm

    columns = getattr(spec, "columns", COLUMNS)
    done = _done(out, set(keys), columns)
    todo = [(i, p) for i, (p, k) in enumerate(zip(points, keys)) if k not in done]
    workers = _workers(workers, len(todo))
    if progress or len(todo) > 1:
        print(f"sweep: {len(points)} points, {len(todo)} to compute, "
              f"{len(points) - len(todo)} already in {out}", file=sys.stderr)
    new_file = not out.exists() or out.stat().st_size == 0
    bar = tqdm(total=len(points), initial=len(points) - len(todo), disable=not progress,
               desc="sweep", unit="point", dynamic_ncols=True)
    with out.open("a", newline="") as fh:
        rows = _RowWriter(fh, bar, header=new_file, order=[i for i, _ in todo],
                          columns=columns)
        tasks = _tasks(todo, spec.law_options, batch)
        try:
            if scheduler is not None:
                _run_dask(scheduler, tasks, spec.law_options, rows.record)
            elif workers > 1 and todo:
                _run_processes(workers, tasks, spec.law_options, rows.record)
            else:
                _run_here(tasks, len(todo), spec.law_options, rows.record)
        finally:
            rows.flush_waiting()  # rows finished out of order are kept, whatever ended the run
            bar.close()
    _grid_order(out, {k: i for i, k in enumerate(keys)})
    return {"points": len(points), "skipped": len(points) - len(todo), "computed": rows.written,
            "out": str(out)}


def _run_here(tasks: list, n_todo: int, law_options: dict, record) -> None:
    """The tasks in this process, with a time estimate after the first."""
    from ..integrators import compiled

    with compiled.eagerly() if n_todo >= WARM_POINTS else contextlib.nullcontext():
        for n, group in enumerate(tasks):
            start = time.perf_counter()
            for i, row in solve_group(group, law_options):
                record(i, row)
            if n == 0 and len(tasks) > 1:
                print(_estimate_note(n_todo, (time.perf_counter() - start) / len(group)),
                      file=sys.stderr)


def _workers(asked: int, n_todo: int) -> int:
    cores = os.cpu_count() or 1
    used = max(1, min(asked, n_todo, cores))
    if used < asked:
        print(f"granucoh: note: {used} worker(s), not {asked}: {n_todo} point(s) to compute "
              f"on {cores} core(s)", file=sys.stderr)
    return used


class _RowWriter:
    """Writes finished points as CSV rows in the grid's order (a point that finishes early
    waits for the ones before it), each flushed to disk, and counts them."""

    def __init__(self, fh, bar, header: bool, order: list, columns: tuple = COLUMNS):
        self.fh, self.bar, self.written = fh, bar, 0
        self.order, self.next, self.waiting = order, 0, {}
        self.rank = {index: n for n, index in enumerate(order)}
        self.columns = columns
        self.writer = csv.DictWriter(fh, fieldnames=columns)
        if header:
            self.writer.writeheader()
            fh.flush()

    def record(self, index: int, row: dict) -> None:
        self.waiting[index] = row
        self.bar.update(1)
        while self.next < len(self.order) and self.order[self.next] in self.waiting:
            self._write(self.waiting.pop(self.order[self.next]))
            self.next += 1

    def flush_waiting(self) -> None:
        """Write the rows still waiting for an earlier point (a run that ends early keeps
        them; a rerun finds them by key)."""
        for index in sorted(self.waiting, key=self.rank.__getitem__):
            self._write(self.waiting.pop(index))

    def _write(self, row: dict) -> None:
        line = io.StringIO()
        csv.DictWriter(line, fieldnames=self.columns).writerow(row)
        self.fh.write(line.getvalue())  # one write per row: a kill tears at most one
        self.fh.flush()
        os.fsync(self.fh.fileno())
        self.written += 1


#: The most points one batched search takes: a sweep's tasks, the work an interruption or a
#: failing point can lose, and the rows one task writes at once. Fixed, so that the files
#: are the same whatever the worker count (a row's ``simulations`` is its batch's). 64
#: points of K = 8 speeds make batches of 512 runs, where the NumPy kernel is near its
#: best (benchmarks/throughput.py); 16 gave a third of the speed-up.
BATCH_POINTS = 64


def _tasks(todo: list, law_options: dict, batch: bool) -> list[list]:
    """The groups of points to solve, one search each, at most BATCH_POINTS points each
    (workers take them in parallel)."""
    groups = batch_groups(todo, law_options) if batch else [[t] for t in todo]
    return [g[k:k + BATCH_POINTS] for g in groups for k in range(0, len(g), BATCH_POINTS)]


#: A sweep of at least this many points loads the compiled kernel first (where numba is
#: installed), so that every search takes the fast path (granucoh.integrators.compiled).
WARM_POINTS = 4


def _warm() -> None:
    """A worker process's initializer: its every search compiled where it can."""
    from ..integrators import compiled

    compiled.warm()


def _run_processes(workers: int, tasks: list, law_options: dict, record) -> None:
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_warm)
    futures = [pool.submit(solve_group, g, law_options) for g in tasks]
    try:
        for fut in as_completed(futures):
            for i, row in fut.result():
                record(i, row)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _run_dask(address: str, tasks: list, law_options: dict, record) -> None:
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ImportError:
        raise ValueError("scheduler needs dask.distributed: pip install \"granucoh[dask]\"") from None
    try:
        client = Client(address, timeout="3s")
    except OSError as exc:
        raise ValueError(f"scheduler {address!r} cannot be reached: {exc}") from None
    with client:
        futures = [client.submit(solve_group, g, law_options, pure=False) for g in tasks]
        try:
            for fut in dask_completed(list(futures)):
                for i, row in fut.result():
                    record(i, row)
        except BaseException:
            client.cancel(list(futures))
            raise
