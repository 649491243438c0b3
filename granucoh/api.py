"""One call per CLI command: the documented Python API behind ``granucoh``.

Each function returns a JSON-serialisable ``dict`` that carries the granucoh
version and the full parameter set it was computed with, so a result can be
reproduced from itself. The CLI only parses arguments and prints these.
"""

from __future__ import annotations

import importlib.metadata
from typing import Any, Iterable

import attrs
import numpy as np

from . import analytic
from .bond import reference_force
from .laws.base import CohesionLaw
from .materials import STANDARD_GRAVITY, Material, Pair, Particle
from .plugins import available_laws, get_law, registry

__all__ = [
    "version",
    "paper_pair",
    "cohesion_law",
    "law_catalogue",
    "cohesion_parameters",
    "analytic_escape",
]


def version() -> str:
    """The installed granucoh version."""
    try:
        return importlib.metadata.version("granucoh")
    except importlib.metadata.PackageNotFoundError:  # source tree, not installed
        return "0+unknown"


def paper_pair(api_radius: float = 5.0e-6, carrier_radius: float = 100.0e-6,
               material: Material | None = None) -> Pair:
    """API–carrier pair with the paper's Table 1 material (radii in m)."""
    mat = material or Material()
    return Pair(Particle(api_radius, mat), Particle(carrier_radius, mat))


def cohesion_law(name: str, bond: float, pair: Pair, **options: Any) -> CohesionLaw:
    """The registered cohesion law ``name`` built from Bond number ``bond`` for ``pair``."""
    return get_law("cohesion", name).from_bond(bond, pair, **options)


def _plain(value: Any) -> Any:
    """NumPy scalars and arrays to plain Python for JSON."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _plain(v_) for k, v_ in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v_) for v_ in value]
    return value


def _inputs(law: str, bond: float, pair: Pair, options: dict[str, Any], **extra: Any) -> dict:
    return _plain({
        "law": law,
        "law_options": options,
        "bond": bond,
        "api_radius": pair.first.radius,
        "carrier_radius": pair.second.radius,
        "material": attrs.asdict(pair.first.material),
        "gravity": STANDARD_GRAVITY,
        **extra,
    })


def law_catalogue() -> dict[str, Any]:
    """Every registered law (kind, name, parameters with units, distribution) and plugin errors."""
    return {
        "granucoh_version": version(),
        "laws": [e.describe() for e in available_laws()],
        "errors": [attrs.asdict(e) for e in registry().errors],
    }


#: Keys under which ``cohesion_parameters`` reports each built-in law's coefficients.
_SHORT_NAMES = {
    "cohesion_energy_density": "k",
    "hamaker_constant": "hamaker",
    "inner_cutoff": "z_in",
    "outer_cutoff": "z_out",
}


def cohesion_parameters(law: str = "sjkr", bond: float = 500.0, api_radius: float = 5.0e-6,
                        carrier_radius: float = 100.0e-6, material: Material | None = None,
                        **options: Any) -> dict[str, Any]:
    """Cohesion-law parameters from a Bond number (Eqs. 13–15, A38–A47; Tables 2 and 4).

    Returns
    -------
    dict
        ``law``, ``bond``, ``force`` (F_E, N), ``equilibrium_overlap`` (m),
        ``cohesion_energy`` (J), ``pull_off_force`` (N), ``break_overlap`` (m),
        the law's coefficients (``k`` in J/m^3 for sjkr, ``surface_energy``
        in J/m^2 for jkr and vdw, ``hamaker`` in J and ``z_in``/``z_out`` in
        m for vdw, under their full names too in ``parameters``), ``units``,
        ``inputs`` and ``granucoh_version``.
    """
    pair = paper_pair(api_radius, carrier_radius, material)
    obj = cohesion_law(law, bond, pair, **options)
    coefficients = obj.parameter_values()
    result: dict[str, Any] = {
        "granucoh_version": version(),
        "law": law,
        "bond": bond,
        "force": reference_force(bond, pair),
        "equilibrium_overlap": obj.equilibrium_overlap(pair),
        "cohesion_energy": obj.cohesion_energy(pair),
        "pull_off_force": obj.pull_off_force(pair),
        "break_overlap": obj.break_overlap(pair),
        "parameters": coefficients,
    }
    for name, value in coefficients.items():
        result[_SHORT_NAMES.get(name, name)] = value
    if hasattr(obj, "surface_energy"):
        result["surface_energy"] = obj.surface_energy
    units = {"force": "N", "equilibrium_overlap": "m", "cohesion_energy": "J",
             "pull_off_force": "N", "break_overlap": "m", "surface_energy": "J/m^2"}
    for p in type(obj).parameters:
        units[p.name] = units[_SHORT_NAMES.get(p.name, p.name)] = p.unit
    result["units"] = units
    result["inputs"] = _inputs(law, bond, pair, {**obj.options(), **options})
    return _plain(result)


def analytic_escape(law: str = "sjkr", bond: float = 500.0,
                    theta_deg: Iterable[float] = (0.0, 90.0), api_radius: float = 5.0e-6,
                    carrier_radius: float = 100.0e-6, material: Material | None = None,
                    path: str = "paper", **options: Any) -> dict[str, Any]:
    """Analytical escape velocity at the given angles (Eq. 24 = A54), in m/s.

    ``theta_deg`` in degrees, 0 (equator) to 90 (south pole); ``path`` is
    ``"paper"`` (Eq. 19 as printed) or ``"to_break"`` (see
    :mod:`granucoh.analytic`).
    """
    theta = np.atleast_1d(np.asarray(list(theta_deg), dtype=float))
    if theta.size == 0 or not np.all(np.isfinite(theta)) or np.any((theta < 0) | (theta > 90)):
        raise ValueError(f"theta must be in [0, 90] degrees, got {theta.tolist()}")
    pair = paper_pair(api_radius, carrier_radius, material)
    obj = cohesion_law(law, bond, pair, **options)
    ve = analytic.escape_velocity(obj, pair, np.radians(theta), path=path)
    return _plain({
        "granucoh_version": version(),
        "law": law,
        "bond": bond,
        "theta_deg": theta,
        "escape_velocity": np.atleast_1d(ve),
        "equatorial_escape_velocity": analytic.equatorial_escape_velocity(obj, pair, path),
        "south_pole_escape_velocity": analytic.south_pole_escape_velocity(obj, pair),
        "units": {"theta_deg": "deg", "escape_velocity": "m/s"},
        "inputs": _inputs(law, bond, pair, {**obj.options(), **options}, path=path),
    })

