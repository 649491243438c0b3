"""The escape velocity: the lowest impact speed at which the API detaches (Sec. 3.2).

The paper bisects v0 between a speed at which the API stays and one at which
it detaches, to 0.01 m/s. granucoh does that (``method="bisection"``) and a
batched *multisection* (``method="multisection"``): every round runs K speeds
inside every bracket of a sweep as one batch, shrinking each bracket (K+1)-fold
per round. Bisection is multisection with K = 1.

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

from . import _validate as v
from .analytic import escape_velocity as analytic_escape_velocity
from .integrators.fixed_step import FixedStep
from .scene import Scene

__all__ = ["EscapeResult", "BracketError", "find_escape_velocity", "METHODS"]

METHODS = ("multisection", "bisection")


class BracketError(RuntimeError):
    """The search bracket does not hold (the low end detaches or the high end stays)."""


@attrs.frozen
class EscapeResult:
    """Escape velocities of a sweep (arrays of the scene's batch shape)."""

    escape_velocity: np.ndarray  # m/s, midpoint of the final bracket
    low: np.ndarray  # m/s, fastest speed found at which the API stays
    high: np.ndarray  # m/s, slowest speed found at which the API detaches
    simulations: int  # scene runs used
    rounds: int
    monotonic: np.ndarray  # False where an outcome flipped back with rising v0
    flips: list  # (batch index, v0) where a higher speed stayed after a lower detached
    method: str
    points: int
    tolerance: float
    integrator: dict[str, Any]

    def as_dict(self) -> dict[str, Any]:
        return {
            "escape_velocity": _plain(self.escape_velocity),
            "bracket": [_plain(self.low), _plain(self.high)],
            "simulations": self.simulations,
            "rounds": self.rounds,
            "monotonic": _plain(self.monotonic),
            "flips": self.flips,
            "search": self.method,
            "points": self.points,
            "tolerance": self.tolerance,
            **self.integrator,
        }


def _plain(a):
    a = np.asarray(a)
    return a.item() if a.ndim == 0 else a.tolist()


def _outcomes(scene: Scene, speeds: np.ndarray, integrator, used: dict) -> np.ndarray:
    """Detached? for speeds of shape (K, *S), as one batch; ``used`` gets the run's settings."""
    result = integrator.run(attrs.evolve(scene, v0=speeds).model())
    used.update(getattr(result, "integrator", None) or integrator.settings())
    return np.asarray(result.detached)


def _default_bracket(scene: Scene):
    """[v/4, 2 v] around the analytical estimate of Eq. 24 at the scene's angle."""
    pair = scene.api_carrier_pair()
    est = analytic_escape_velocity(scene.cohesion, pair, scene.theta)
    return 0.25 * est, 2.0 * est


def _hold_bracket(scene, integrator, lo, hi, max_expand, used):
    """Check both ends of every bracket in one batch, widening those that do not hold."""
    shape = lo.shape
    sims = 0
    for attempt in range(max_expand + 1):
        out = _outcomes(scene, np.stack([lo, hi]), integrator, used)
        sims += 2 * math.prod(shape)
        lo_bad, hi_bad = out[0], ~out[1]
        if not (lo_bad.any() or hi_bad.any()):
            return lo, hi, sims
        if attempt == max_expand:
            raise BracketError(
                f"the bracket does not hold after {max_expand} widenings: at v0 = "
                f"{_plain(np.where(lo_bad, lo, np.nan))} m/s the API already detaches and at "
                f"v0 = {_plain(np.where(hi_bad, hi, np.nan))} m/s it still stays "
                "(NaN: that end holds)")
        lo, hi = (np.where(lo_bad, 0.5 * lo, np.where(hi_bad, hi, lo)),
                  np.where(lo_bad, lo, np.where(hi_bad, 2.0 * hi, hi)))
    return lo, hi, sims


def _round(scene, integrator, lo, hi, tol, points, used):
    """One multisection round: K speeds in every open bracket as one batch.

    Returns the new brackets, the mask of outcomes that went back (a speed above the
    lowest detaching one stayed) and the speeds tried.
    """
    shape = lo.shape
    frac = np.arange(1, points + 1).reshape((points,) + (1,) * len(shape)) / (points + 1)
    speeds = lo + (hi - lo) * frac
    out = _outcomes(scene, speeds, integrator, used)  # (K, *S)
    # lowest detaching speed in each bracket (index K if none)
    first = np.where(out.any(axis=0), np.argmax(out, axis=0), points)
    k_idx = np.arange(points).reshape(frac.shape)
    back = (~out) & (k_idx > first)
    take = np.clip(first, 0, points - 1)[None]
    new_hi = np.where(first < points, np.take_along_axis(speeds, take, 0)[0], hi)
    below = np.clip(first - 1, 0, points - 1)[None]
    new_lo = np.where(first > 0, np.take_along_axis(speeds, below, 0)[0], lo)
    converged = hi - lo <= tol
    return (np.where(converged, lo, new_lo), np.where(converged, hi, new_hi), back, speeds)


def find_escape_velocity(scene: Scene, integrator=None, tol: float = 0.01,
                         method: str = "multisection", points: int = 8, bracket=None,
                         max_expand: int = 8) -> EscapeResult:
    """Escape velocity of ``scene`` (its ``v0`` is ignored) to within ``tol`` (m/s).

    Parameters
    ----------
    scene : Scene
        May be a sweep: array-valued fields of batch shape S give S searches, all
        run together.
    integrator : FixedStep or EventDriven, default FixedStep()
    tol : float
        Final bracket width (m/s); the paper's accuracy 0.01 by default.
    method : {"multisection", "bisection"}
    points : int
        Speeds per bracket per round for multisection (K).
    bracket : (low, high), optional
        Initial bracket (m/s); default [v/4, 2v] around Eq. 24.
    """
    integrator = integrator or FixedStep()
    tol = float(v.require_positive("tol", tol))
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if method == "bisection":
        points = 1
    if not isinstance(points, int) or points < 1:
        raise ValueError(f"points must be a whole number >= 1, got {points!r}")
    shape = scene.batch_shape()
    lo, hi = _default_bracket(scene) if bracket is None else bracket
    lo = np.broadcast_to(v.require_positive("bracket low", lo), shape).astype(float)
    hi = np.broadcast_to(v.require_positive("bracket high", hi), shape).astype(float)
    if np.any(lo >= hi):
        raise ValueError(f"bracket must have low < high, got [{_plain(lo)}, {_plain(hi)}]")
    used: dict = {}  # the integrator's settings as run (dt chosen by "auto", its limit)
    lo, hi, sims = _hold_bracket(scene, integrator, lo, hi, max_expand, used)
    monotonic = np.ones(shape, bool)
    flips: list = []
    rounds = 0
    while np.any(hi - lo > tol):
        lo, hi, back, speeds = _round(scene, integrator, lo, hi, tol, points, used)
        sims += points * math.prod(shape)
        rounds += 1
        if back.any():
            for idx in np.argwhere(back):
                flips.append((tuple(int(i) for i in idx[1:]), float(speeds[tuple(idx)])))
            monotonic &= ~back.any(axis=0)
    return EscapeResult(0.5 * (lo + hi), lo, hi, sims, rounds, monotonic, flips, method,
                        points, tol, used)
