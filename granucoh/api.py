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
    "make_scene",
    "make_integrator",
    "escape",
    "simulate",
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
    """Every registered law by slot (kind, name, parameters with units, distribution), every
    registered scene, and the plugin errors."""
    reg = registry()
    return {
        "granucoh_version": version(),
        "laws": [e.describe() for e in available_laws()],
        "scenes": [{"name": name, "summary": getattr(b, "SUMMARY", ""),
                    "distribution": reg.scene_sources.get(name, "granucoh")}
                   for name, b in sorted(reg.scenes.items())],
        "errors": [attrs.asdict(e) for e in reg.errors],
    }


def _closed_form_contact(contact: str) -> None:
    """The analytical model and the Bond-number parameters assume the Hertz contact."""
    law = get_law("contact", contact)
    if law.elastic_model != "hertz":
        raise ValueError(f"contact law {contact!r} has elastic model {law.elastic_model!r}; the "
                         "closed forms (Eqs. 13-28) assume the Hertz contact: use it in the "
                         "DEM commands (escape, simulate, sweep)")


#: Keys under which ``cohesion_parameters`` reports each built-in law's coefficients.
_SHORT_NAMES = {
    "cohesion_energy_density": "k",
    "hamaker_constant": "hamaker",
    "inner_cutoff": "z_in",
    "outer_cutoff": "z_out",
}


def cohesion_parameters(law: str = "sjkr", bond: float = 500.0, api_radius: float = 5.0e-6,
                        carrier_radius: float = 100.0e-6, material: Material | None = None,
                        contact: str = "hertz_mindlin", **options: Any) -> dict[str, Any]:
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
    _closed_form_contact(contact)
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
                    path: str = "paper", contact: str = "hertz_mindlin",
                    **options: Any) -> dict[str, Any]:
    """Analytical escape velocity at the given angles (Eq. 24 = A54), in m/s.

    ``theta_deg`` in degrees, 0 (equator) to 90 (south pole); ``path`` is
    ``"paper"`` (Eq. 19 as printed) or ``"to_break"`` (see
    :mod:`granucoh.analytic`).
    """
    theta = np.atleast_1d(np.asarray(list(theta_deg), dtype=float))
    if theta.size == 0 or not np.all(np.isfinite(theta)) or np.any((theta < 0) | (theta > 90)):
        raise ValueError(f"theta must be in [0, 90] degrees, got {theta.tolist()}")
    _closed_form_contact(contact)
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



def make_scene(scene: str = "wall", law: str = "sjkr", bond: float = 500.0, v0: float = 1.0,
               theta_deg: float = 0.0, rolling: str = "cdt", restitution: float | None = None,
               friction: float | None = None, rolling_friction: float | None = None,
               api_radius: float = 5.0e-6, carrier_radius: float = 100.0e-6,
               material: Material | None = None, gravity: bool = False,
               contact: str = "hertz_mindlin", **law_options: Any):
    """A :class:`~granucoh.scene.Scene` from the CLI's vocabulary (angles in degrees; laws
    by their registered names)."""
    from .scene import Scene

    theta = np.asarray(theta_deg, dtype=float)
    if not np.all(np.isfinite(theta)) or np.any((theta < 0) | (theta > 90)):
        raise ValueError(f"theta must be in [0, 90] degrees, got {_plain(theta)}")
    mat = material or Material()
    return Scene.paper(scene, law, bond, v0=v0, theta=np.radians(theta), rolling=rolling,
                       api=Particle(api_radius, mat), carrier=Particle(carrier_radius, mat),
                       restitution=restitution, static_friction=friction,
                       rolling_friction=rolling_friction, gravity=gravity,
                       contact=contact, law_options=law_options)


def make_integrator(integrator: str = "verlet", dt: float | None = None, method: str = "DOP853",
                    rtol: float = 1e-8, atol: float | None = None):
    """``"verlet"`` (fixed step, default dt = 6e-7 s) or ``"ivp"`` (solve_ivp, events)."""
    from .integrators import INTEGRATORS, EventDriven, FixedStep

    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {', '.join(map(repr, INTEGRATORS))}, "
                         f"got {integrator!r}")
    cls = INTEGRATORS[integrator]
    if cls is FixedStep:
        return FixedStep() if dt is None else FixedStep(dt=dt)
    return EventDriven(method=method, rtol=rtol, atol=atol)


def escape(scene: str = "wall", law: str = "sjkr", bond: float = 500.0, theta_deg: float = 0.0,
           rolling: str = "cdt", restitution: float | None = None, friction: float | None = None,
           rolling_friction: float | None = None, integrator: str = "verlet",
           dt: float | None = None, method: str = "DOP853", rtol: float = 1e-8,
           tol: float = 0.01, search: str = "multisection", points: int = 8,
           api_radius: float = 5.0e-6, carrier_radius: float = 100.0e-6,
           material: Material | None = None, gravity: bool = False,
           contact: str = "hertz_mindlin", **law_options: Any) -> dict[str, Any]:
    """Escape velocity by DEM (Sec. 3.2): ``escape_velocity``, ``bracket``, ``simulations``, ...

    The defaults are the paper's Table 3 set-up (wall scene, SJKR, CDT rolling
    friction, Table 1 properties, dt = 6e-7 s, accuracy 0.01 m/s).
    """
    from .escape import find_escape_velocity

    sc = make_scene(scene, law, bond, 1.0, theta_deg, rolling, restitution, friction,
                    rolling_friction, api_radius, carrier_radius, material, gravity, contact,
                    **law_options)
    integ = make_integrator(integrator, dt, method, rtol)
    res = find_escape_velocity(sc, integ, tol=tol, method=search, points=points)
    out = {"granucoh_version": version(), "scene": scene, "law": law, "bond": bond,
           "theta_deg": theta_deg, "contact": contact, "rolling": rolling, **res.as_dict()}
    out["units"] = {"escape_velocity": "m/s", "bracket": "m/s", "dt": "s"}
    out["inputs"] = _inputs(law, bond, sc.api_carrier_pair(), {**sc.cohesion.options(),
                            **law_options}, scene=scene, theta_deg=theta_deg, contact=contact,
                            contact_options=sc.contact.options(), rolling=rolling,
                            restitution=sc.api_carrier_pair().restitution,
                            static_friction=sc.api_carrier_pair().static_friction,
                            rolling_friction=sc.api_carrier_pair().rolling_friction,
                            gravity=gravity, tol=tol, search=search, points=points,
                            **integ.settings())
    return _plain(out)


def simulate(scene: str = "wall", law: str = "sjkr", bond: float = 500.0, v0: float = 1.0,
             theta_deg: float = 0.0, rolling: str = "cdt", restitution: float | None = None,
             friction: float | None = None, rolling_friction: float | None = None,
             integrator: str = "verlet", dt: float | None = None, method: str = "DOP853",
             rtol: float = 1e-8, out: str | None = None, plot: str | None = None,
             api_radius: float = 5.0e-6, carrier_radius: float = 100.0e-6,
             material: Material | None = None, gravity: bool = False,
             contact: str = "hertz_mindlin", **law_options: Any) -> dict[str, Any]:
    """One DEM run with its time histories (CSV to ``out``, Figs. 4–5-style plot to ``plot``)."""
    from .integrators import FixedStep

    sc = make_scene(scene, law, bond, v0, theta_deg, rolling, restitution, friction,
                    rolling_friction, api_radius, carrier_radius, material, gravity, contact,
                    **law_options)
    integ = make_integrator(integrator, dt, method, rtol)
    if isinstance(integ, FixedStep):
        integ = attrs.evolve(integ, record_every=1)
    model = sc.model()
    res = integ.run(model, record=True)
    if out is not None:
        res.trajectory.to_csv(out)
    if plot is not None:
        from .figures import plot_histories

        plot_histories(res, model, plot)
    e = res.trajectory.energy["total"]
    return _plain({
        "granucoh_version": version(), "scene": scene, "law": law, "bond": bond, "v0": v0,
        "theta_deg": theta_deg, "detached": bool(res.detached), "detach_time": res.detach_time,
        "end_time": res.end_time, "leave_time": res.leave_time, "stop_reason": str(res.reason),
        "characteristic_time": res.characteristic_time,
        "energy_drift": float(np.max(np.abs(e - e[0])) / abs(e[0])),
        "model": model.describe(), "csv": out, "plot": plot, **res.integrator,
        "inputs": _inputs(law, bond, sc.api_carrier_pair(), {**sc.cohesion.options(), **law_options},
                          scene=scene, v0=v0, theta_deg=theta_deg, contact=contact,
                          rolling=rolling, gravity=gravity,
                          **integ.settings()),
    })
