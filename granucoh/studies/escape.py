"""The escape velocity: the lowest impact speed at which the API detaches (Sec. 3.2), with its error.

The paper bisects v0 between a speed at which the API stays and one at which
it detaches, to 0.01 m/s. granucoh does that (``method="bisection"``) and a
batched *multisection* (``method="multisection"``): every round runs K speeds
inside every bracket of a sweep as one batch, shrinking each bracket (K+1)-fold
per round. Bisection is multisection with K = 1.

**Every escape velocity carries its error.** The search runs in *levels*: level 0
with the integrator's setting (the fixed step's ``dt="auto"`` resolved for the
scene), each next level one refinement finer (half the time step, a tenth of
rtol), started from the previous bracket widened by its width. Level 0 narrows
its brackets to a width of 0.2 of the target, level k to 0.1 x 0.5^(k-1) of it,
so that the brackets' own widths do not dominate the change between levels.
The reported value is the finest level's bracket midpoint, and its error
estimate is the sum of

* ``bracket``: the half-width of that bracket, and
* ``discretisation``: Roache's grid-convergence index for two settings,
  F_s |v(finest) - v(previous)| / (r^p - 1) with the safety factor F_s = 3 that
  Roache recommends for two grids (P. J. Roache, *Verification and Validation in
  Computational Science and Engineering*, 1998, ch. 5), the refinement ratio r of
  the integrator (2 for the fixed step's dt / 2, 10 for rtol / 10) and order p = 1.
  First order, not Verlet's second: the escape velocity depends on when contact
  events and the break happen, which a fixed step resolves to one step, and the
  measured changes halve with dt (the JKR and SJKR scenes of
  ``tests/test_accuracy.py``), sometimes irregularly before they settle; with
  F_s = 1 the estimate missed the converged value on 2 of 18 scene/law
  combinations, with F_s = 3 on none, at most 10x pessimistic in the median.

Levels are added until the estimate meets the target — ``accuracy`` times the
escape velocity (default 0.5 %), or an absolute ``tol`` in m/s — for every member
of a sweep (members that meet it stop), up to ``levels`` refinements; a member
that still misses it is reported (``met`` False, with the reason in ``notes``),
never hidden. ``estimate=False`` runs level 0 only (the paper's procedure), and the
discretisation error is then reported as not estimated (NaN).

The bracket is checked: if the low end detaches or the high end stays, the
bracket is widened (halving / doubling, up to ``max_expand`` times) and an
error says so if it still does not hold. Detachment need not be monotonic in
v0: whenever the outcomes of a round are not "stays ... stays, detaches ...
detaches" the result records it (``monotonic`` is False and ``flips`` lists
the speeds where the outcome went back), and the escape velocity is the
lowest detaching speed found.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np

from ..core import _validate as v
from ..core._identity import ByIdentity
from ..analytic import escape_velocity as analytic_escape_velocity
from ..integrators.fixed_step import FixedStep, StepBudgetError
from ..core.results import setting_text
from ..scene import Scene

__all__ = ["EscapeResult", "Level", "BracketError", "find_escape_velocity", "METHODS",
           "DEFAULT_ACCURACY"]

METHODS = ("multisection", "bisection")
DEFAULT_ACCURACY = 0.005
#: The bracket is not narrowed below this many units of the last place of v_e.
RESOLUTION_ULPS = 64
MAX_ROUNDS = 200
#: The most speeds per bracket per round (multisection's K).
MAX_POINTS = 1024
#: Roache's safety factor of the two-grid convergence index (see the module notes).
SAFETY_FACTOR = 3.0
#: Assumed order of convergence of v_e in the integrator's setting (see the module notes).
ORDER = 1.0
#: Bracket widths, as fractions of the target: level 0, and level k >= 1 (times 0.5^(k-1)).
#: Narrow enough that the brackets' own widths do not dominate the change between levels,
#: which the grid-convergence index multiplies by SAFETY_FACTOR.
FIRST_SHARE = 0.2
REFINED_SHARE = 0.1


class BracketError(RuntimeError):
    """The search bracket does not hold (the low end detaches or the high end stays).

    Examples
    --------
    >>> from granucoh import BracketError, Scene, find_escape_velocity
    >>> try:
    ...     find_escape_velocity(Scene.paper("wall", "sjkr", 500.0), bracket=(0.2, 0.3),
    ...                          max_expand=0)  # no widening: 0.2 m/s already detaches
    ... except BracketError as exc:
    ...     print(str(exc)[:43])
    the bracket does not hold after 0 widenings
    """


@attrs.frozen
class Level:
    """One level of the search: the integrator setting it ran and the brackets it found
    (m/s; NaN for members that had met the target before this level)."""

    settings: dict
    low: np.ndarray
    high: np.ndarray
    simulations: int

    def as_dict(self) -> dict[str, Any]:
        settings = {k: _plain(x) if isinstance(x, np.ndarray) else x
                    for k, x in self.settings.items()}
        return {**settings, "bracket": [_plain(self.low), _plain(self.high)],
                "simulations": self.simulations}


@attrs.frozen
class EscapeResult:
    """Escape velocities of a sweep with their errors (arrays of the scene's batch shape).

    Examples
    --------
    >>> from granucoh import Scene, find_escape_velocity
    >>> r = find_escape_velocity(Scene.paper("wall", "sjkr", 500.0), accuracy=0.02)
    >>> d = r.to_dict()  # plain Python, JSON-ready; r.to_pandas() for a table
    >>> round(d["escape_velocity"], 3), d["met"]
    (0.154, True)
    """

    escape_velocity: np.ndarray  # m/s, midpoint of the finest bracket
    low: np.ndarray  # m/s, fastest speed found at which the API stays (finest level)
    high: np.ndarray  # m/s, slowest speed found at which the API detaches
    error_estimate: np.ndarray  # m/s, bracket + discretisation
    error_parts: dict  # "bracket", "discretisation" (m/s; NaN: not estimated)
    target: np.ndarray  # m/s, what the error had to meet
    met: np.ndarray  # the estimate is within the target
    levels: list  # Level, coarsest first
    simulations: int  # scene runs used
    rounds: int
    monotonic: np.ndarray  # False where an outcome flipped back with rising v0
    flips: list  # (batch index, v0) where a higher speed stayed after a lower detached
    method: str
    points: int
    accuracy: float | None
    tolerance: float | None
    integrator: dict[str, Any]  # the finest level's settings
    notes: list  # why a target was not met
    quantity: dict | None = None  # what was searched if not an impact speed (scene SEARCHED)

    def as_dict(self) -> dict[str, Any]:
        return {
            "escape_velocity": _plain(self.escape_velocity),
            "error_estimate": _plain(self.error_estimate),
            "error_parts": {k: _plain(a) for k, a in self.error_parts.items()},
            "bracket": [_plain(self.low), _plain(self.high)],
            "target": _plain(self.target),
            "accuracy": self.accuracy,
            "tolerance": self.tolerance,
            "met": _plain(self.met),
            "notes": self.notes,
            "levels": [level.as_dict() for level in self.levels],
            "simulations": self.simulations,
            "rounds": self.rounds,
            "monotonic": _plain(self.monotonic),
            "flips": self.flips,
            "search": self.method,
            "points": self.points,
            **self.integrator,
        }

    def to_dict(self) -> dict[str, Any]:
        """Plain Python, JSON-ready (:meth:`as_dict`)."""
        return self.as_dict()

    def to_pandas(self):
        """One row per batch member: v_e, its bracket, error and target (m/s), met, monotonic."""
        from ..core.results import batch_columns, dataframe

        shape = np.shape(self.escape_velocity)
        return dataframe(batch_columns({
            "escape_velocity": self.escape_velocity, "low": self.low, "high": self.high,
            "error_estimate": self.error_estimate, "target": self.target, "met": self.met,
            "monotonic": self.monotonic}, shape))

    def _summary(self) -> str:
        from ..core.results import with_error

        v, e = np.asarray(self.escape_velocity), np.asarray(self.error_estimate)
        q = self.quantity or {"symbol": "v_e", "unit": "m/s"}
        unit = q["unit"]
        value = (with_error(float(v), float(e), unit) if v.ndim == 0 else
                 f"{v.size} values in [{np.nanmin(v):.4g}, {np.nanmax(v):.4g}] {unit}, error "
                 f"<= {np.nanmax(e):.2g} {unit}")
        met = "met" if bool(np.all(self.met)) else "NOT met"
        return (f"{q['symbol']} = {value}, target {met}, {self.simulations} simulations, "
                f"{self.integrator.get('integrator', '?')} ({setting_text(self.integrator)})")

    def __repr__(self) -> str:
        return f"EscapeResult({self._summary()})"

    def _repr_html_(self) -> str:
        from ..core.results import html_table

        d = self.as_dict()
        keys = ("escape_velocity", "error_estimate", "error_parts", "bracket", "target", "met",
                "notes", "simulations", "search", "integrator", "dt", "rtol", "method")
        return html_table(f"EscapeResult: {self._summary()}",
                          {k: d[k] for k in keys if k in d})


def _plain(a):
    a = np.asarray(a)
    if a.ndim == 0:
        x = a.item()
        return None if isinstance(x, float) and math.isnan(x) else x
    return [None if isinstance(x, float) and math.isnan(x) else x for x in a.tolist()] \
        if a.ndim == 1 else a.tolist()


_MODELS = ByIdentity(64)


def _model(scene: Scene, speeds: np.ndarray):
    """The model of ``scene`` at ``speeds``: the last one built for this scene and batch shape
    moved to them (its system kept: a search changes only the speeds between rounds), or a
    new one."""
    last = _MODELS.get(scene, np.shape(speeds))
    model = (attrs.evolve(scene, v0=speeds).model() if last is None
             else last.at_speeds(speeds))
    return _MODELS.put(scene, np.shape(speeds), model)


_PREPARED = ByIdentity(64)
_NONE = object()  # (a scene the integrator has no prepared runs for)


def _prepared(scene: Scene, speeds: np.ndarray, integrator, rows: int):
    """The integrator's prepared runs of ``scene`` (its ``prepare(model)``: a search's rounds
    change only the speeds), for batches of ``rows`` speeds per member (fewer are padded):
    made once per search level, from the level before where there is one; None where the
    integrator has none."""
    prepare = getattr(integrator, "prepare", None)
    if prepare is None:
        return None
    from ..integrators import compiled

    # (the path a stepper of kernel "auto" takes depends on compiled.preferring)
    key = (integrator, compiled.resolve(getattr(integrator, "kernel", "auto")))
    known = _PREPARED.get(scene, key, _NONE)
    if known is not _NONE:
        return known
    earlier = next((p for p in _PREPARED.values_of(scene) if p is not None), None)
    if earlier is not None and earlier.rows >= rows:
        prepared = earlier.restep(integrator)
    else:
        padded = np.concatenate([speeds] + [speeds[-1:]] * max(rows - len(speeds), 0))
        prepared = prepare(_model(scene, padded))
    return _PREPARED.put(scene, key, prepared)


def _outcomes(scene: Scene, speeds: np.ndarray, integrator, used: dict,
              rows: int = 2) -> np.ndarray:
    """Detached? for speeds of shape (K, *S), as one batch; ``used`` gets the run's settings.
    ``rows``: the most speeds per member the search runs at once (its prepared runs')."""
    prepared = _prepared(scene, speeds, integrator, max(rows, len(speeds)))
    if prepared is not None:
        detached = prepared.detached(speeds)
        if detached is not None:
            _used(used, prepared.used, speeds.size)
            return detached
    result = integrator.run(_model(scene, speeds))
    _used(used, getattr(result, "integrator", None) or integrator.settings(), speeds.size)
    return np.asarray(result.detached)


def _used(used: dict, settings: dict, runs: int) -> None:
    """A level's settings after one more batch of ``runs`` runs: the batch's, with the runs
    counted by the path they took (``runs_by_kernel``) and ``kernel`` the path they all took,
    or "mixed"."""
    tally = dict(used.get("runs_by_kernel", {}))
    used.update(settings)
    if "kernel" in settings:
        tally[settings["kernel"]] = tally.get(settings["kernel"], 0) + int(runs)
        used["runs_by_kernel"] = tally
        used["kernel"] = next(iter(tally)) if len(tally) == 1 else "mixed"


def _scene_module(scene: Scene):
    from .. import scenes

    return scenes.get(scene.kind)


def _default_bracket(scene: Scene):
    """The scene module's ``default_bracket`` if it has one, else [v/4, 2 v] around the
    analytical estimate of Eq. 24 at the scene's angle."""
    own = getattr(_scene_module(scene), "default_bracket", None)
    if own is not None:
        return own(scene)
    pair = scene.api_carrier_pair()
    est = analytic_escape_velocity(scene.cohesion, pair, scene.theta)
    return 0.25 * est, 2.0 * est


def _hold_bracket(scene, integrator, lo, hi, max_expand, used, rows=2):
    """Check both ends of every bracket in one batch, widening those that do not hold."""
    shape = lo.shape
    sims = 0
    for attempt in range(max_expand + 1):
        out = _outcomes(scene, np.stack([lo, hi]), integrator, used, rows)
        sims += 2 * math.prod(shape)
        lo_bad, hi_bad = out[0], ~out[1]
        if not (lo_bad.any() or hi_bad.any()):
            return lo, hi, sims
        if attempt == max_expand:
            from .. import scenes

            words = scenes.searched(scene) or {}
            who = f"the {words.get('body', 'API')}"
            raise BracketError(
                f"the bracket does not hold after {max_expand} widenings: at v0 = "
                f"{_plain(np.where(lo_bad, lo, np.nan))} {words.get('unit', 'm/s')} {who} "
                f"already {words.get('happens', 'detaches')} and at v0 = "
                f"{_plain(np.where(hi_bad, hi, np.nan))} {words.get('unit', 'm/s')} it is "
                f"still {words.get('not_happened', 'attached')} (None: that end holds)"
                + _step_note(scene, integrator))
        lo, hi = (np.where(lo_bad, 0.5 * lo, np.where(hi_bad, hi, lo)),
                  np.where(lo_bad, lo, np.where(hi_bad, 2.0 * hi, hi)))
    return lo, hi, sims


def _step_note(scene, integrator) -> str:
    """Where a given fixed step is above the stability limit: that it may be the cause."""
    dt = getattr(integrator, "dt", "auto")
    if isinstance(dt, str) or np.ndim(dt):
        return ""
    from ..stability import stability

    report = stability(scene.model())
    if dt <= report.critical_time_step:
        return ""
    return f"; {report.describe(dt)}, which can be the cause: use a smaller dt or dt='auto'"


def _round(scene, integrator, lo, hi, goal, points, used):
    """One multisection round: K speeds in every open bracket as one batch.

    Returns the new brackets, the mask of outcomes that went back (a speed above the
    lowest detaching one stayed) and the speeds tried.
    """
    shape = lo.shape
    frac = np.arange(1, points + 1).reshape((points,) + (1,) * len(shape)) / (points + 1)
    speeds = lo + (hi - lo) * frac
    out = _outcomes(scene, speeds, integrator, used, points)  # (K, *S)
    # lowest detaching speed in each bracket (index K if none)
    first = np.where(out.any(axis=0), np.argmax(out, axis=0), points)
    k_idx = np.arange(points).reshape(frac.shape)
    back = (~out) & (k_idx > first)
    take = np.clip(first, 0, points - 1)[None]
    new_hi = np.where(first < points, np.take_along_axis(speeds, take, 0)[0], hi)
    below = np.clip(first - 1, 0, points - 1)[None]
    new_lo = np.where(first > 0, np.take_along_axis(speeds, below, 0)[0], lo)
    converged = hi - lo <= goal
    return (np.where(converged, lo, new_lo), np.where(converged, hi, new_hi), back, speeds)


@attrs.define
class _Tally:
    """Runs, rounds and the non-monotonic outcomes met, over all levels."""

    simulations: int = 0
    rounds: int = 0
    monotonic: Any = None
    flips: list = attrs.field(factory=list)
    progress: Any = None  # called with the tally after every batch of runs

    def ran(self, simulations: int, rounds: int = 0) -> None:
        self.simulations += simulations
        self.rounds += rounds
        if self.progress is not None:
            self.progress(self)


def _narrow(scene, integrator, lo, hi, goal_fn, points, max_expand, tally, index, used):
    """Hold, then narrow each bracket to its goal (``goal_fn(mid)``, m/s); returns (lo, hi)."""
    lo, hi, sims = _hold_bracket(scene, integrator, lo, hi, max_expand, used, points)
    tally.ran(sims)
    for _ in range(MAX_ROUNDS):
        goal = np.maximum(goal_fn(0.5 * (lo + hi)), RESOLUTION_ULPS * np.spacing(hi))
        if not np.any(hi - lo > goal):
            return lo, hi
        lo, hi, back, speeds = _round(scene, integrator, lo, hi, goal, points, used)
        tally.ran(points * lo.size, 1)
        if back.any():
            for idx in np.argwhere(back):
                tally.flips.append((int(index[idx[1]]), float(speeds[tuple(idx)])))
            tally.monotonic[index] &= ~back.any(axis=0)
    raise RuntimeError(f"the search did not narrow its brackets in {MAX_ROUNDS} rounds")


def _targets(mid, accuracy, tol):
    return np.full_like(mid, tol) if tol is not None else accuracy * mid


def _flat(scene):
    """(the scene as a 1-D batch, its batch shape)."""
    shape = scene.batch_shape()
    if shape == ():
        return scene, shape
    return scene.select(np.arange(math.prod(shape))), shape


def _check(accuracy, tol, method, points):
    if tol is not None:
        tol = float(v.require_positive("tol", tol))
    else:
        accuracy = float(v.require_positive("accuracy", accuracy))
        v.check_value("accuracy", accuracy, accuracy < 0.5, "in (0, 0.5) (a relative error)")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if method == "bisection":
        points = 1
    if not isinstance(points, int) or isinstance(points, bool) or not 1 <= points <= MAX_POINTS:
        raise ValueError(f"points must be a whole number in [1, {MAX_POINTS}], got {points!r}")
    return (None if tol is not None else accuracy), tol, points


def _start_bracket(scene, shape, bracket):
    if bracket is None and shape and not hasattr(_scene_module(scene), "default_bracket"):
        # member by member, as each would start alone: a batch evaluates Eq. 24 with array
        # arithmetic, whose fractional powers can differ from the scalar ones in the last bit
        ends = [_default_bracket(scene.element(i)) for i in np.ndindex(*shape)]
        lo, hi = (np.array([float(e[k]) for e in ends]).reshape(shape) for k in (0, 1))
    else:
        lo, hi = _default_bracket(scene) if bracket is None else bracket
    n = max(math.prod(shape), 1)
    lo = np.broadcast_to(v.require_positive("bracket low", lo), shape).reshape(-1).astype(float)
    hi = np.broadcast_to(v.require_positive("bracket high", hi), shape).reshape(-1).astype(float)
    if np.any(lo >= hi):
        raise ValueError(f"bracket must have low < high, got [{_plain(lo)}, {_plain(hi)}]")
    return lo[:n], hi[:n]


def find_escape_velocity(scene: Scene, integrator=None, accuracy: float | None = DEFAULT_ACCURACY,
                         tol: float | None = None, method: str = "multisection",
                         points: int = 8, bracket=None, max_expand: int = 8, levels: int = 4,
                         estimate: bool = True, progress=None) -> EscapeResult:
    """Escape velocity of ``scene`` (its ``v0`` is ignored) with its error estimate.

    Parameters
    ----------
    scene : Scene
        May be a sweep: array-valued fields of batch shape S give S searches, all
        run together.
    integrator : stepper, default FixedStep() (dt="auto")
    accuracy : float
        The relative error to reach (default 0.005 of v_e), bracket and
        discretisation together.
    tol : float, optional
        An absolute target (m/s) instead of ``accuracy``.
    method : {"multisection", "bisection"}
    points : int
        Speeds per bracket per round for multisection (K).
    bracket : (low, high), optional
        Initial bracket (m/s); default [v/4, 2v] around Eq. 24.
    levels : int
        The most refinements of the integrator after level 0.
    estimate : bool
        False: level 0 only, no discretisation estimate (the paper's procedure).
    progress : callable, optional
        Called after every batch of runs with an object carrying ``simulations`` and
        ``rounds`` so far (the command line draws a progress bar with it).

    Examples
    --------
    >>> from granucoh import Scene, find_escape_velocity
    >>> r = find_escape_velocity(Scene.paper("wall", "sjkr", 500.0), accuracy=0.02)
    >>> f"{float(r.escape_velocity):.3f} ± {float(r.error_estimate):.4f} m/s", bool(r.met)
    ('0.154 ± 0.0006 m/s', True)
    """
    accuracy, tol, points = _check(accuracy, tol, method, points)
    flat, shape = _flat(scene)
    lo, hi = _start_bracket(scene, shape, bracket)
    n = lo.size
    base = integrator or FixedStep()
    model = attrs.evolve(flat, v0=hi if shape else float(hi[0])).model()
    if model.stop.detach is None and model.stop.rebound is None:
        raise ValueError(f"scene {scene.kind!r} has no detachment to search for (its stop rule "
                         "names no bond that can break and no body to rebound); use "
                         "`simulate` for it, or a scene with an API bond such as 'wall' or "
                         "'impulsive'")
    resolve = getattr(base, "resolved", None)  # a stepper of the contract (rule 9), or any
    integ = resolve(model) if resolve else base
    tally = _Tally(monotonic=np.ones(n, bool), progress=progress)
    run = _Searcher(flat, shape, points, max_expand, tally, accuracy, tol)
    lo, hi = run.level(integ, lo, hi, np.arange(n), FIRST_SHARE)
    from .. import scenes

    result = run.finish(integ, lo, hi, levels if estimate else 0, method)
    quantity = scenes.searched(scene)
    return result if quantity is None else attrs.evolve(result, quantity=quantity)


class _Searcher:
    """The level loop of one search (a 1-D batch of n members)."""

    def __init__(self, flat, shape, points, max_expand, tally, accuracy, tol):
        self.flat, self.shape, self.points, self.max_expand = flat, shape, points, max_expand
        self.tally, self.accuracy, self.tol = tally, accuracy, tol
        self.levels: list = []

    def _scene(self, index):
        n = max(math.prod(self.shape), 1)
        if not self.shape:
            return self.flat
        return self.flat if len(index) == n else self.flat.select(index)

    def level(self, integ, lo, hi, index, share):
        """Narrow the members at ``index`` with ``integ`` to ``share`` of their target."""
        used: dict = {}
        sims0 = self.tally.simulations
        goal_fn = lambda mid: share * _targets(mid, self.accuracy, self.tol)  # noqa: E731
        scene = self._scene(index)
        members = getattr(integ, "members", None)  # a setting per member follows them
        if members is not None and self.shape:
            integ = members(index, self.shape)
        lo_i, hi_i = (lo, hi) if scene.batch_shape() else (float(lo[0]), float(hi[0]))
        lo_i, hi_i = _narrow(scene, integ, np.atleast_1d(lo_i), np.atleast_1d(hi_i), goal_fn,
                             self.points, self.max_expand, self.tally, index, used)
        full_lo = np.full(max(math.prod(self.shape), 1), np.nan)
        full_hi = full_lo.copy()
        full_lo[index], full_hi[index] = lo_i, hi_i
        settings = {key: _spread(x, index, full_lo.size)
                    for key, x in {**integ.settings(), **used}.items()}
        self.levels.append(Level(settings, full_lo, full_hi, self.tally.simulations - sims0))
        return lo_i, hi_i

    def finish(self, integ, lo, hi, max_levels, method) -> EscapeResult:
        n = lo.size
        best_lo, best_hi = lo.copy(), hi.copy()
        disc = np.full(n, np.nan)
        settings = [_for_member(self.levels[-1].settings, i) for i in range(n)]
        notes: list = []
        open_, stuck = np.ones(n, bool), np.zeros(n, bool)
        for k in range(max_levels):
            finer = integ.refined() if hasattr(integ, "refined") else None
            if finer is None:
                notes.append(f"{integ.settings()} cannot be refined further")
                break
            idx = self._within_budget(finer, integ, best_lo, best_hi, np.flatnonzero(open_), k,
                                      notes)
            stuck[np.setdiff1d(np.flatnonzero(open_), idx)] = True
            if idx.size == 0:
                break
            new_lo, new_hi = self.levels[-1].low[idx], self.levels[-1].high[idx]
            prev_mid = 0.5 * (best_lo[idx] + best_hi[idx])
            disc[idx] = _grid_convergence_index(0.5 * (new_lo + new_hi) - prev_mid, integ)
            best_lo[idx], best_hi[idx] = new_lo, new_hi
            for i in idx:
                settings[i] = _for_member(self.levels[-1].settings, i)
            integ = finer
            total = 0.5 * (best_hi - best_lo) + disc
            open_ = ~(total <= _targets(0.5 * (best_lo + best_hi), self.accuracy, self.tol))
            open_ &= ~stuck
            if not open_.any():
                break
        return self._result(best_lo, best_hi, disc, settings, notes, method)

    def _within_budget(self, finer, integ, best_lo, best_hi, idx, k, notes):
        """Run level k + 1 with ``finer`` for the members at ``idx``; members whose finer runs
        would exceed the step budget stop at ``integ``'s setting (with a note), as each would
        alone, and the rest run without them. Returns the members that ran."""
        while idx.size:
            width = best_hi[idx] - best_lo[idx]
            # widened by its width, but never below half its low end (v0 stays > 0)
            start_lo = np.maximum(best_lo[idx] - width, 0.5 * best_lo[idx])
            try:
                self.level(finer, start_lo, best_hi[idx] + width, idx, REFINED_SHARE * 0.5 ** k)
                return idx
            except StepBudgetError as exc:  # a finer level would exceed the step budget
                over = getattr(exc, "over", None)
                if self.shape and over is not None and np.ndim(over) and \
                        over.shape[-1] == idx.size:
                    over = over.reshape(-1, idx.size).any(axis=0)
                else:
                    over = np.ones(idx.size, bool)
                members = getattr(integ, "members", None)
                own = members(idx[over], self.shape) if members and self.shape else integ
                where = (f" (member(s) {[int(i) for i in idx[over]]})" if self.shape else "")
                notes.append(f"refinement stopped at {setting_text(own.settings())}{where}: "
                             f"{exc}")
                idx = idx[~over]
        return idx

    def _result(self, lo, hi, disc, settings, notes, method) -> EscapeResult:
        mid = 0.5 * (lo + hi)
        bracket = 0.5 * (hi - lo)
        total = bracket + np.nan_to_num(disc, nan=0.0)
        target = _targets(mid, self.accuracy, self.tol)
        met = (total <= target) & ~np.isnan(disc)
        if not met.all():
            worst = int(np.argmax(np.where(met, -np.inf, total / target)))
            notes = [*notes, _unmet_note(worst, mid, total, target, disc, settings, self.shape)]

        def shaped(a):
            return a.reshape(self.shape) if self.shape else a[0]

        return EscapeResult(
            shaped(mid), shaped(lo), shaped(hi), shaped(total),
            {"bracket": shaped(bracket), "discretisation": shaped(disc)}, shaped(target),
            shaped(met), self.levels, self.tally.simulations, self.tally.rounds,
            shaped(self.tally.monotonic), self.tally.flips, method, self.points,
            self.accuracy, self.tol,
            settings[0] if not self.shape else _common(settings, self.shape),
            notes)


def _spread(x, index, n):
    """A level's setting over all ``n`` members: one per member of the level (an array over
    the members at ``index``, such as a step per member) placed at their indices, NaN for the
    members the level did not run; any other setting as it is."""
    if not isinstance(x, np.ndarray) or x.ndim == 0 or x.size != len(index):
        return x
    full = np.full(n, np.nan)
    full[index] = x.reshape(-1)
    return full


def _for_member(settings: dict, i: int) -> dict:
    """Member ``i``'s settings of a level: its own entry where a setting is one per member."""
    return {key: x.reshape(-1)[i].item() if isinstance(x, np.ndarray) and x.ndim else x
            for key, x in settings.items()}


def _grid_convergence_index(change, integ):
    """Discretisation error of the finer of two settings from their change (Roache's GCI)."""
    ratio = float(getattr(integ, "refinement_ratio", 2.0))
    return SAFETY_FACTOR * np.abs(change) / (ratio**ORDER - 1.0)


def _common(settings: list, shape: tuple = ()) -> dict:
    """The settings of a sweep's members: those they share, and per-member lists of the rest
    (nested to the batch ``shape``)."""
    keys = settings[0].keys()
    out = {}
    for key in keys:
        values = [s.get(key) for s in settings]
        same = all(x == values[0] for x in values)
        out[key] = values[0] if same else (np.array(values, dtype=object).reshape(shape).tolist()
                                           if len(shape) > 1 else values)
    return out


def _unmet_note(i, mid, total, target, disc, settings, shape) -> str:
    where = f" (member {tuple(int(x) for x in np.unravel_index(i, shape))})" if shape else ""
    if np.isnan(disc[i]):
        return (f"the discretisation error was not estimated{where} (estimate=False, or the "
                f"integrator cannot be refined): only the bracket's half-width "
                f"{total[i]:.3g} m/s is known")
    floor = RESOLUTION_ULPS * np.spacing(mid[i])
    if target[i] < floor:
        return (f"the target {target[i]:.3g} m/s{where} is below what a search in double "
                f"precision can resolve ({RESOLUTION_ULPS} units in the last place of v_e, "
                f"{floor:.2g} m/s): error estimate {total[i]:.3g} m/s after refining to "
                f"{setting_text(settings[i])}")
    return (f"the error estimate {total[i]:.3g} m/s{where} misses the target {target[i]:.3g} m/s "
            f"after refining to {setting_text(settings[i])}: the result still changes by "
            f"{disc[i]:.3g} m/s per refinement; refine further (levels=) or accept the estimate")
