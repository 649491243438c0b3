"""The detached fraction for an inhaler's impact distribution: Monte Carlo over impacts.

``granucoh fraction SCENE.toml`` answers the paper's Sec. 4.8 question — at the impacts
inside an inhaler, which share of the API comes off? — for distributions of impact speed,
impact angle, API radius and adhesion (pull-off force or Bond number), with the API
positions uniform over the carrier's surface. Each sample is one API at one impact, judged
by the analytical model (:mod:`granucoh.impact`: the carrier's velocity jump and Eq. 24's
energy balance); the fraction comes with a Wilson score interval at the stated confidence,
whose half-width shrinks as 1/sqrt(samples). A random subset is then run by DEM (the
oblique scene, which is the wall scene at alpha = 0) and the agreement reported: the
analytical shortcut is only as good as that check says.

A scene file::

    [fraction]
    law = "jkr"            # any registered cohesion law
    samples = 1000000
    seed = 2026
    confidence = 0.95
    check = 32             # DEM runs on a random subset (0: none)
    jump = "paper"         # the velocity jump: "paper" (the carrier stops) or "rigid"
    kernel = "auto"        # where the DEM check runs: "auto", "numpy" or "compiled"

    [fraction.distributions]
    v0 = { dist = "uniform", loc = 3.0, scale = 1.0 }    # m/s
    alpha_deg = 0.0                                      # a number is a constant
    api_radius = 2.5e-6                                  # m
    carrier_radius = 100e-6                              # m
    pull_off_force = [2.5e-9, 25e-9, 250e-9]             # a list: one fraction per value

A table ``{dist = NAME, ...}`` is a ``scipy.stats`` distribution with its parameters
(``loc``, ``scale``, shape parameters by name); samples outside the physical range are
refused, not clipped. Exactly one of ``pull_off_force`` (N) and ``bond`` sets the
adhesion. At most one key may be a list.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from . import _validate as v
from .bond import BOND_RANGE
from .materials import PHYSICAL_RANGES

__all__ = ["FractionSpec", "load", "parse", "run", "wilson_interval", "escape_ratios",
           "DEFAULTS"]

DEFAULTS = {"law": "jkr", "samples": 1_000_000, "seed": 2026, "confidence": 0.95, "check": 32,
            "jump": "paper", "kernel": "auto"}
KEYS = ("v0", "alpha_deg", "api_radius", "carrier_radius", "pull_off_force", "bond")
#: The physical range of each sampled quantity (the command line's: radii and the Bond
#: number from granucoh.materials and granucoh.bond, v0 and alpha as for an impact scene).
RANGES = {"v0": (1e-6, 1e3), "alpha_deg": (0.0, 89.0),
          "api_radius": PHYSICAL_RANGES["radius"], "carrier_radius": PHYSICAL_RANGES["radius"],
          "pull_off_force": (1e-15, 1e-3), "bond": BOND_RANGE}
DEFAULT_DISTRIBUTIONS = {"v0": {"dist": "uniform", "loc": 3.0, "scale": 1.0},
                         "alpha_deg": 0.0, "api_radius": 2.5e-6, "carrier_radius": 100e-6,
                         "pull_off_force": [2.5e-9, 25e-9, 250e-9]}
MAX_SAMPLES = 100_000_000
MAX_CHECK = 1024


class FractionSpec:
    """A parsed scene file: settings and distributions (see the module notes)."""

    def __init__(self, settings: dict, distributions: dict, source: str):
        self.settings, self.distributions, self.source = settings, distributions, source

    def levels(self) -> tuple[str | None, list]:
        """(the key given as a list, its values), or (None, [None])."""
        for key, spec in self.distributions.items():
            if isinstance(spec, list):
                return key, list(spec)
        return None, [None]


def _distribution(key: str, spec: Any, source: str):
    """A frozen scipy.stats distribution, a constant, or a list of constants."""
    where = f"{source}: [fraction.distributions] {key}"
    if isinstance(spec, bool):
        raise ValueError(f"{where} must be a number, a list of numbers or a table, got {spec!r}")
    if isinstance(spec, (int, float)):
        _in_range(key, float(spec), where)
        return float(spec)
    if isinstance(spec, list):
        if not spec or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                               for x in spec):
            raise ValueError(f"{where}: a list must hold numbers, got {spec!r}")
        for x in spec:
            _in_range(key, float(x), where)
        return [float(x) for x in spec]
    if not isinstance(spec, dict) or not isinstance(spec.get("dist"), str):
        raise ValueError(f"{where} must be a number, a list or a table with dist = NAME, got "
                         f"{spec!r}")
    import scipy.stats

    params = {k: val for k, val in spec.items() if k != "dist"}
    family = getattr(scipy.stats, spec["dist"], None)
    if not isinstance(family, scipy.stats.rv_continuous):
        raise ValueError(f"{where}: dist {spec['dist']!r} is not a continuous distribution "
                         "of scipy.stats (e.g. uniform, norm, lognorm, truncnorm, weibull_min)")
    for k, val in params.items():
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise ValueError(f"{where}: parameter {k} must be a finite number, got {val!r}")
    try:
        frozen = family(**params)
        with np.errstate(all="ignore"):  # a bad parameter gives NaN, reported below
            lo, hi = frozen.ppf(1e-12), frozen.ppf(1.0 - 1e-12)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {spec['dist']} does not take {params}: {exc}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise ValueError(f"{where}: {spec['dist']} with {params} is not a valid distribution "
                         "(check its parameters, e.g. scale > 0)")
    low, high = RANGES[key]
    if lo < low or hi > high:  # refused up front, whatever the seed and the sample count
        raise ValueError(f"{where}: {spec['dist']} with {params} reaches [{lo:.3g}, {hi:.3g}] "
                         f"(1e-12 quantiles), outside the physical range [{low:g}, {high:g}]; "
                         "use a distribution bounded there (truncnorm, uniform, lognorm "
                         "with loc)")
    return frozen


def _in_range(key: str, value, where: str) -> None:
    lo, hi = RANGES[key]
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)) or np.any(arr < lo) or np.any(arr > hi):
        bad = arr[~(np.isfinite(arr) & (arr >= lo) & (arr <= hi))].ravel()[:3]
        raise ValueError(f"{where} must be in [{lo:g}, {hi:g}], got {v._show(bad)}")


def parse(text: str, source: str = "<string>", overrides: dict | None = None) -> FractionSpec:
    """A scene file's text; ``overrides`` replace its [fraction] settings (the CLI's)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: not valid TOML: {exc}") from None
    if overrides and isinstance(data.setdefault("fraction", {}), dict):
        data["fraction"].update(overrides)
    if not isinstance(data.get("fraction", {}), dict):
        raise ValueError(f"{source}: fraction must be a table ([fraction]), got "
                         f"{data['fraction']!r}")
    unknown = set(data) - {"fraction"}
    if unknown:
        raise ValueError(f"{source}: unknown table(s) {sorted(unknown)}; expected [fraction]")
    table = dict(data.get("fraction", {}))
    given = table.pop("distributions", None)
    settings = {**DEFAULTS}
    for key, val in table.items():
        if key not in DEFAULTS:
            raise ValueError(f"{source}: [fraction] {key} is not a setting; expected one of "
                             f"{', '.join(DEFAULTS)} or the [fraction.distributions] table")
        settings[key] = val
    _check_settings(settings, source)
    dists = dict(DEFAULT_DISTRIBUTIONS)
    if given is not None:
        if not isinstance(given, dict):
            raise ValueError(f"{source}: [fraction.distributions] must be a table")
        for key in given:
            if key not in KEYS:
                raise ValueError(f"{source}: [fraction.distributions] {key} is not sampled; "
                                 f"expected one of {', '.join(KEYS)}")
        if "bond" in given:
            dists.pop("pull_off_force")
        dists.update(given)
    if ("bond" in dists) == ("pull_off_force" in dists):
        raise ValueError(f"{source}: give exactly one of pull_off_force and bond in "
                         "[fraction.distributions]")
    parsed = {k: _distribution(k, spec, source) for k, spec in dists.items()}
    ra, rc = (_largest(parsed["api_radius"]), _smallest(parsed["carrier_radius"]))
    if ra >= rc:
        raise ValueError(f"{source}: api_radius (up to {ra:g} m) must stay below "
                         f"carrier_radius (from {rc:g} m)")
    if sum(isinstance(x, list) for x in parsed.values()) > 1:
        raise ValueError(f"{source}: at most one key of [fraction.distributions] may be a list")
    return FractionSpec(settings, parsed, source)


def _largest(d) -> float:
    return max(d) if isinstance(d, list) else d if isinstance(d, float) else float(
        d.ppf(1.0 - 1e-12))


def _smallest(d) -> float:
    return min(d) if isinstance(d, list) else d if isinstance(d, float) else float(d.ppf(1e-12))


def _check_settings(s: dict, source: str) -> None:
    from .plugins import get_law

    where = f"{source}: [fraction]"
    if not isinstance(s["law"], str):
        raise ValueError(f"{where} law must be a law name, got {s['law']!r}")
    get_law("cohesion", s["law"])  # a clear error for an unknown law
    for key, lo, hi in (("samples", 1, MAX_SAMPLES), ("check", 0, MAX_CHECK)):
        val = s[key]
        if isinstance(val, bool) or not isinstance(val, int) or not lo <= val <= hi:
            raise ValueError(f"{where} {key} must be a whole number in [{lo}, {hi:,}], got "
                             f"{val!r}")
    if isinstance(s["seed"], bool) or not isinstance(s["seed"], int) or s["seed"] < 0:
        raise ValueError(f"{where} seed must be a whole number >= 0, got {s['seed']!r}")
    c = s["confidence"]
    if isinstance(c, bool) or not isinstance(c, (int, float)) or not 0.5 <= c < 1:
        raise ValueError(f"{where} confidence must be in [0.5, 1), got {c!r}")
    from .impact import JUMPS
    from .integrators import compiled

    compiled.check_kernel(s["kernel"], f"{where} kernel")
    if s["jump"] not in JUMPS:
        raise ValueError(f"{where} jump must be one of {', '.join(map(repr, JUMPS))}, got "
                         f"{s['jump']!r}")


def load(path, overrides: dict | None = None) -> FractionSpec:
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{str(path)!r} is not a file")
    if path.stat().st_size > 1_000_000:
        raise ValueError(f"{str(path)!r} is larger than 1 MB; a scene file is a few lines")
    return parse(path.read_text(encoding="utf-8"), str(path), overrides)


def wilson_interval(detached: int, n: int, confidence: float) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (Wilson 1927)."""
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2))
    p = detached / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    lo = 0.0 if detached == 0 else max(0.0, centre - half)  # exact ends, not round-off
    hi = 1.0 if detached == n else min(1.0, centre + half)
    return lo, hi


def _draw(spec: FractionSpec, key: str, level, n: int, rng) -> np.ndarray:
    d = spec.distributions[key]
    if isinstance(d, list):
        return np.full(n, level)
    if isinstance(d, float):
        return np.full(n, d)
    x = d.rvs(size=n, random_state=rng)
    _in_range(key, x, f"{spec.source}: a sample of {key}")
    return x


def _samples(spec: FractionSpec, level_key, level, n: int, rng) -> dict:
    s = {key: _draw(spec, key, level if key == level_key else None, n, rng)
         for key in spec.distributions}
    s["theta"] = np.arcsin(rng.uniform(-1.0, 1.0, n))  # uniform on the sphere: elevation
    s["phi"] = rng.uniform(0.0, 2.0 * math.pi, n)
    return s


def _law_and_pair(law_name: str, s: dict):
    """The cohesion law per sample: from the Bond number, or scaled so that its pull-off
    force is the sample's (every law's pull-off force is proportional to its F_E)."""
    from .materials import Pair, Particle
    from .plugins import get_law

    pair = Pair(Particle(s["api_radius"]), Particle(s["carrier_radius"]))
    cls = get_law("cohesion", law_name)
    if "bond" in s:
        return cls.from_bond(s["bond"], pair), pair, s["bond"]
    unit = cls.from_bond(np.ones_like(s["pull_off_force"]), pair).pull_off_force(pair)
    bond = s["pull_off_force"] / unit
    return cls.from_bond(bond, pair), pair, bond


def _ratios(spec: FractionSpec, s: dict) -> np.ndarray:
    """The analytic energy ratio of each sample (>= 1 detaches; granucoh.impact)."""
    from .impact import energy_ratio

    law, pair, _ = _law_and_pair(spec.settings["law"], s)
    return energy_ratio(law, pair, s["v0"], np.radians(s["alpha_deg"]), s["theta"], s["phi"],
                        jump=spec.settings["jump"])


def _verdicts(spec: FractionSpec, s: dict) -> np.ndarray:
    return _ratios(spec, s) >= 1.0


def _generators(seed: int, levels: list) -> tuple[list, list]:
    """Independent streams per level for the samples and for the DEM check's choice, from the
    seed and the level's own value: a level's numbers depend neither on the other levels
    (nor on its place in the list) nor on ``check``."""
    def stream(level, purpose: int):
        salt = np.frombuffer(repr(level).encode(), dtype=np.uint8).tolist()
        return np.random.default_rng(np.random.SeedSequence([seed, purpose, *salt]))

    return [stream(x, 0) for x in levels], [stream(x, 1) for x in levels]


CHUNK = 1_000_000  # samples drawn and judged at once: bounds the memory, not the numbers


def _chunks(spec: FractionSpec, key, level, n: int, rng):
    """The samples of one level in chunks of CHUNK, drawn in the same order whatever asks."""
    for start in range(0, n, CHUNK):
        yield _samples(spec, key, level, min(CHUNK, n - start), rng)


def escape_ratios(spec: FractionSpec, samples: int | None = None) -> dict:
    """v_e / v0 of every sample, per level (< 1: the API comes off): the distribution behind
    the fraction. ``samples`` per level (default the spec's)."""
    from .impact import speed_factor

    key, values = spec.levels()
    n = samples or spec.settings["samples"]
    out = {}
    for level, rng, _ in zip(values, *_generators(spec.settings["seed"], values)):
        ratio = np.concatenate([_ratios(spec, s) for s in _chunks(spec, key, level, n, rng)])
        out[level] = speed_factor(ratio)
    return {"level_key": key, "ratios": out}


def _check_indices(s: dict, k: int, rng) -> np.ndarray:
    """k random samples the DEM scene can start: anywhere on the carrier (the oblique scene
    takes the whole sphere) but the cap under the contact point, where the API would start
    inside the wall (the wall scene's limit on theta, with margin for the overlap)."""
    from .scenes.wall import highest_sin_theta

    # at zero overlap, less a margin: stricter than the scene's own limit at delta_E > 0
    ok = np.sin(s["theta"]) <= highest_sin_theta(s["carrier_radius"], s["api_radius"], 0.0) - 1e-6
    idx = np.flatnonzero(ok)
    return np.sort(rng.choice(idx, size=min(k, idx.size), replace=False)) if idx.size else idx


def _dem_check(spec: FractionSpec, s: dict, idx: np.ndarray, analytic: np.ndarray) -> dict:
    """One batched DEM run of the chosen samples (the oblique scene, 3-D where needed)."""
    from .api import make_scene, make_integrator

    if idx.size == 0:
        return {"runs": 0}
    pick = {k: np.asarray(val)[idx] for k, val in s.items()}
    _, _, bond = _law_and_pair(spec.settings["law"], pick)
    scene = make_scene(scene="oblique", law=spec.settings["law"], bond=bond, v0=pick["v0"],
                       theta_deg=np.degrees(pick["theta"]), alpha_deg=pick["alpha_deg"],
                       phi_deg=np.degrees(pick["phi"]), api_radius=pick["api_radius"],
                       carrier_radius=pick["carrier_radius"])
    res = make_integrator(kernel=spec.settings["kernel"]).run(scene.model())
    dem = np.asarray(res.detached)
    ours = analytic[idx]
    return {"runs": int(idx.size), "dem_detached": int(dem.sum()),
            "analytic_detached": int(ours.sum()), "agree": int((dem == ours).sum()),
            "agreement": float((dem == ours).mean()),
            "analytic_only": int((ours & ~dem).sum()), "dem_only": int((dem & ~ours).sum()),
            "dt": res.integrator.get("dt"), "kernel": res.integrator.get("kernel")}


def run(spec: FractionSpec, progress=None) -> dict:
    """The detached fraction per level (see the module notes); ``progress(step)`` after
    each chunk of samples and each DEM check."""
    st = spec.settings
    key, values = spec.levels()
    out = []
    for level, rng, check_rng in zip(values, *_generators(st["seed"], values)):
        n, detached = st["samples"], 0
        kept = None
        for s in _chunks(spec, key, level, n, rng):
            verdict = _verdicts(spec, s)
            detached += int(verdict.sum())
            if kept is None:
                kept = (s, verdict)
            if progress is not None:
                progress("samples")
        lo, hi = wilson_interval(detached, n, st["confidence"])
        row = {"level": level, "samples": n, "detached": detached, "fraction": detached / n,
               "interval": [lo, hi], "standard_error": math.sqrt(
                   max(detached / n * (1 - detached / n), 0.0) / n)}
        if st["check"]:
            idx = _check_indices(kept[0], st["check"], check_rng)
            row["dem_check"] = _dem_check(spec, kept[0], idx, kept[1])
            if progress is not None:
                progress("dem")
        out.append(row)
    return {"level_key": key, "levels": out, "settings": dict(st),
            "distributions": {k: (d if isinstance(d, (float, list)) else
                                  {"dist": d.dist.name, **d.kwds})
                              for k, d in spec.distributions.items()},
            "positions": "uniform on the carrier's surface",
            "model": f"granucoh.impact, jump={st['jump']!r}",
            "units": {"v0": "m/s", "api_radius": "m", "carrier_radius": "m",
                      "pull_off_force": "N", "alpha_deg": "deg"}}
