"""The stepper contract, and the carry a stepper hands from step to step.

An integrator in granucoh is a *stepper* — it only steps — run by the one
driver (:mod:`granucoh.integrators.driver`), which applies the scene's stop
rule, interpolates the detachment time, watches for divergence and energy
growth, and records trajectories. The rules a stepper follows, in the manner
of ``scipy.integrate.OdeSolver``:

1. A stepper is a frozen attrs object that holds settings only. It keeps
   nothing between calls; whatever it needs from one step to the next travels
   in the :class:`Carry` it returns.
2. ``start(model, record) -> Carry`` begins a run of ``model``
   (:class:`granucoh.scenes.Model`) from ``model.initial``. ``record`` asks for
   samples to record (and the dissipated work, for the energy ledger).
3. ``step(model, carry, t_limit) -> Carry`` advances by one step — one fixed
   time step, or one segment of smooth motion up to the next mode switch —
   and must not go past ``t_limit`` by more than one fixed step. It returns a
   new carry; it never changes the carry, the state or any array it was given.
4. Law history changes only through what the system's assembly returns
   (:meth:`granucoh.model.system.System.assemble` /
   :meth:`~granucoh.model.system.System.rates`); a stepper does not write
   physics of its own.
5. The carry reports, per contact, the overlap, whether it is active and
   whether it is bonded (``None`` where it keeps no bond); the driver's stop
   rule reads only these.
6. ``batched`` (class attribute): True if one step advances every member of a
   batch together; False if the driver must run the members one at a time —
   over ``workers`` processes where the stepper has that attribute above 1
   (each member's run is its own, so the numbers do not depend on it).
7. ``settings()`` returns the settings as configured; ``carry.settings`` those
   actually used (a time step chosen for the scene, its stability limit).
8. A batched stepper may give ``take(model, carry, indices) -> Carry``: the
   carry of the batch members at ``indices`` (flat) for ``model`` built for
   just them. The driver then drops members that have finished, which must not
   change the numbers of those that go on.
9. For the escape-velocity search's error estimate a stepper gives
   ``resolved(model) -> Stepper`` (the same stepper with every setting that
   depends on the scene fixed, e.g. ``dt="auto"`` turned into a number, so that
   all runs of one search level use one setting) and ``refined() -> Stepper``
   (one refinement finer: half the time step, a tenth of rtol), or ``None``
   where it cannot refine further, and ``refinement_ratio`` (2 for dt / 2, 10
   for rtol / 10; the search's grid-convergence index divides by it minus one).

Pass an instance of your own stepper wherever granucoh takes an integrator.
"""

from __future__ import annotations

import abc
from typing import Any

__all__ = ["Stepper", "Carry"]


class Carry:
    """What passes from one step to the next (see the module rules 3 and 5).

    ``t`` time (s); ``state`` the :class:`~granucoh.model.system.State`;
    ``overlap``, ``active``, ``bonded`` per contact; ``steps`` steps so far;
    ``work`` cumulative dissipated work by kind (J; only when recording);
    ``samples`` the (t, state, work) points to record since the last
    step; ``settings`` what the stepper actually used; ``data`` the stepper's
    own (its last evaluation, modes, ...).
    """

    __slots__ = ("t", "state", "overlap", "active", "bonded", "steps", "work", "samples",
                 "settings", "data", "evaluations")

    def __init__(self, t, state, overlap, active, bonded, steps=0, work=None, samples=(),
                 settings=None, data=None, evaluations=0):
        self.t, self.state = t, state
        self.overlap, self.active, self.bonded = overlap, active, bonded
        self.steps, self.work, self.samples = steps, work, samples
        self.settings, self.data, self.evaluations = settings or {}, data, evaluations


class Stepper(abc.ABC):
    """Base class of steppers; see the module notes for the contract."""

    name: str = "stepper"
    batched: bool = True

    @abc.abstractmethod
    def start(self, model, record: bool) -> Carry:
        """A run of ``model`` from its initial state."""

    @abc.abstractmethod
    def step(self, model, carry: Carry, t_limit) -> Carry:
        """One step (or smooth segment) on from ``carry``."""

    @abc.abstractmethod
    def settings(self) -> dict[str, Any]:
        """The stepper's settings as configured."""

    def run(self, model, record: bool | None = None, progress=None):
        """Run ``model`` to its stop rule with the shared driver (a RunResult);
        ``progress(t, steps)`` is called every 1000 steps."""
        from .driver import run

        return run(self, model, self.wants_record() if record is None else record, progress)

    def wants_record(self) -> bool:
        return False

    @classmethod
    def from_options(cls, **options) -> Stepper:
        """The stepper from the command line's options (``dt``, ``method``, ``rtol``,
        ``atol``), taking those it has."""
        return cls()

    def recording(self) -> Stepper:
        """The same stepper, recording every step (for ``simulate``)."""
        return self

    def resolved(self, model) -> Stepper:
        return self

    def refined(self) -> Stepper | None:
        return None
