"""The fixed-step integrator: velocity Verlet over a whole batch, with a time step it checks.

:class:`FixedStep` is a stepper (:mod:`granucoh.integrators.base`) run by the
shared driver; each step is :func:`granucoh.integrators.verlet.step`. The
paper's time step, 6e-7 s, is the default; ``dt="auto"`` picks one from the
scene's stability limit (:func:`granucoh.stability.stability`).

CDT's sign discontinuity (Eq. 6): an explicit step with the bare sign
function overshoots zero relative rotation every step and chatters, pumping
spurious "dissipation" into the ledger. ``cdt`` chooses the treatment of
constraint-style rolling laws:

``"stick"`` (default)
    stick detection: each step the rolling torques are the ones that bring
    every relative rolling rate to zero at the next evaluation, given every
    other torque, each clamped to its limit mu_r R* |F_cap| and solved coupled
    over contacts sharing a body (:mod:`granucoh.model.constraints`). A
    contact whose driving torque is below the limit stays locked exactly, one
    above it rolls with the full CDT torque — the same law as the
    event-driven integrator's roll/lock modes.
``"limiter"``
    |T_r| <= I_eff |omega_rel| / dt (1/I_eff = 1/I_1 + 1/I_2): the torque can
    at most stop the relative rotation within a step; a viscous
    regularisation of width omega_0 = T_max dt / I_eff (first order in dt).
``"bare"``
    the law as written (chatters; for comparison).
"""

from __future__ import annotations

import warnings

import attrs
import numpy as np

from .. import _validate as v
from ..model.constraints import TREATMENTS
from ..model.system import Evaluation
from ..stability import StabilityWarning, stability
from . import verlet
from .base import Carry, Stepper
from .compiled import KERNELS
from .driver import ENERGY_KEYS

__all__ = ["FixedStep", "PAPER_TIME_STEP", "KERNELS"]


PAPER_TIME_STEP = 6.0e-7  # s, Sec. 3.1

#: dt = "auto": this share of the stability limit ...
AUTO_FRACTION = 0.6
#: ... and at least this many steps over the detaching contact's travel to its break point
#: at the speed of the run (the search plans at twice the expected escape velocity, so ~16
#: steps at escape: the JKR, SJKR and VDW south poles then err by 0.05-0.15 %).
DETACH_STEPS = 8


def _time_step(value):
    return value if isinstance(value, str) else v.as_float(value)


def _time_step_ok(instance, attribute, value):
    if isinstance(value, str):
        if value != "auto":
            raise ValueError(f"dt must be a time in s (> 0) or 'auto', got {value!r}")
        return
    v.positive(instance, attribute, value)


def _record_every(instance, attribute, value):
    if value is not None and (not isinstance(value, int) or value < 1):
        raise ValueError(f"record_every must be a whole number >= 1 or None, got {value!r}")


def auto_time_step(model, limit) -> float:
    """The step ``dt="auto"`` takes: AUTO_FRACTION of the stability limit, and no more than
    1/DETACH_STEPS of the time the detaching contact takes from rest to its break point at
    the scene's detachment speed (the energy balance of a fast detachment needs it
    resolved: the JKR south pole at Bo = 500 covers its ~10 nm at 8 mm/s)."""
    dt = AUTO_FRACTION * limit
    travel, speed = model.scales.detach_travel, model.scales.detach_speed
    if travel is not None and speed is not None:
        speed = float(np.max(speed))
        if speed > 0:
            dt = min(dt, float(np.min(travel)) / (DETACH_STEPS * speed))
    return dt


def run_span(model) -> float:
    """The scene time (s) a run is planned to last: the stop rule's watch, plus one
    characteristic time for the contact whose end starts it (the budget and the work a run
    is expected to take)."""
    return float(np.max(model.scales.time)) * (model.stop.watch
                                               + (1.0 if model.stop.watch_after else 0.0))


class _Data:
    """The fixed step's own carry: the last evaluation and the ledger's force–velocity pairs."""

    __slots__ = ("evaluation", "pairs")

    def __init__(self, evaluation, pairs):
        self.evaluation, self.pairs = evaluation, pairs


def _status(evaluation):
    """(overlap, active, bonded) per contact, as the driver reads them."""
    overlap, active, bonded = [], [], []
    for (g, f), history in zip(evaluation.contacts, evaluation.history):
        overlap.append(g.overlap)
        active.append(f.active if f is not None else False)
        bonded.append(history.get("bonded"))
    return overlap, active, bonded


class StepBudgetError(ValueError):
    """A run would need more than ``max_steps`` steps (refused before it starts)."""


@attrs.frozen
class FixedStep(Stepper):
    """Velocity Verlet with a fixed time step ``dt`` (s), batched.

    ``record_every`` (steps) keeps a trajectory; ``max_steps`` bounds a run.
    ``dt="auto"`` (default) takes 0.6 of the scene's stability limit (every contact the
    scene can form, at the overlap where it is stiffest) and no more than 1/8 of the
    time the detaching contact takes to its break point (:func:`auto_time_step`); the
    escape-velocity search then checks the result against half the step. The paper's
    step is ``dt=6e-7``.
    A ``dt`` above the scene's stability limit (:func:`granucoh.stability.stability`)
    gives a :class:`~granucoh.stability.StabilityWarning` (``on_unstable="warn"``,
    default), a ``ValueError`` (``"raise"``) or nothing (``"ignore"``): above the
    limit the Coulomb cap keeps the unstable tangential mode bounded, so results
    can be wrong without any sign of divergence.
    """

    dt: float | str = attrs.field(default="auto", converter=_time_step, validator=_time_step_ok)
    record_every: int | None = attrs.field(default=None, validator=_record_every)
    max_steps: int = attrs.field(default=5_000_000)
    cdt: str = attrs.field(default="stick", validator=v.one_of(*TREATMENTS))
    on_unstable: str = attrs.field(default="warn", validator=v.one_of("warn", "raise", "ignore"))

    kernel: str = attrs.field(default="auto", validator=v.one_of(*KERNELS))

    name = "verlet"
    batched = True
    refinement_ratio = 2.0  # refined(): dt / 2

    def settings(self) -> dict:
        return {"integrator": self.name, "dt": self.dt, "cdt": self.cdt}

    def wants_record(self) -> bool:
        return self.record_every is not None

    def run(self, model, record: bool | None = None, progress=None):
        """Run ``model`` to its stop rule (a RunResult): on the compiled path where ``kernel``
        allows and the scene can (:mod:`granucoh.integrators.compiled`), else on NumPy with
        the shared driver; ``settings["kernel"]`` says which ran."""
        record = self.wants_record() if record is None else record
        if self.kernel != "numpy":
            from . import compiled

            wanted = self.kernel == "compiled" or (not record and progress is None
                                                    and compiled.worth_it(self, model))
            why = compiled.why_not(model, record, progress) if wanted else None
            if wanted and why is None:
                result = compiled.run(self, model)
                if result is not None:
                    return result
                why = compiled.laws_why_not(model)  # numba found, but it does not load
            if self.kernel == "compiled" and why is not None:
                raise compiled.refused(why)
        return super().run(model, record, progress)

    def time_step(self, model) -> tuple[float, float]:
        """(dt, critical time step) for ``model``; warns or raises if dt exceeds the limit."""
        report = stability(model)
        limit = report.critical_time_step
        dt = auto_time_step(model, limit) if self.dt == "auto" else self.dt
        span = run_span(model)
        if span / dt > self.max_steps:  # refused before any work, not after hours of it
            raise StepBudgetError(f"dt = {dt:g} s needs about {span / dt:.2g} steps for one run "
                             f"({span:.3g} s of the scene's time), more than max_steps = "
                             f"{self.max_steps:,}: use a larger dt (the stability limit is "
                             f"{limit:.3g} s) or raise max_steps")
        if dt > limit and self.on_unstable != "ignore":
            message = (report.describe(dt) + f"; use dt <= {limit:.3g} s or dt='auto' "
                       "(results above the limit can be wrong without diverging)")
            if self.on_unstable == "raise":
                raise ValueError(message)
            warnings.warn(message, StabilityWarning, stacklevel=4)
        return dt, limit

    @classmethod
    def from_options(cls, dt=None, **options) -> FixedStep:
        return cls() if dt is None else cls(dt=dt)

    def recording(self) -> FixedStep:
        return attrs.evolve(self, record_every=self.record_every or 1)

    def resolved(self, model) -> FixedStep:
        """This stepper with ``dt="auto"`` replaced by the step it chooses for ``model``."""
        if self.dt != "auto":
            return self
        dt, _ = self.time_step(model)
        return attrs.evolve(self, dt=dt)

    def refined(self) -> FixedStep | None:
        """Half the time step (``None`` below 1e-15 s, where refining stops paying)."""
        if self.dt == "auto" or self.dt / 2 < 1e-15:
            return None
        return attrs.evolve(self, dt=self.dt / 2)

    def start(self, model, record: bool) -> Carry:
        dt, limit = self.time_step(model)
        system = model.system
        evaluation = system.assemble(model.initial, 0.0, self.cdt)
        state = model.initial.replace(history=evaluation.history)
        shape = model.batch_shape
        work = {k: np.zeros(shape) for k in ENERGY_KEYS[4:7]} if record else None
        used = {**self.settings(), "dt": dt, "dt_setting": self.dt, "critical_time_step": limit,
                "kernel": "numpy"}
        pairs = system.power_pairs(evaluation.contacts) if record else None
        return Carry(0.0, state, *_status(evaluation), 0, work,
                     [(0.0, state, work)] if record else (), used, _Data(evaluation, pairs))

    def take(self, model, carry: Carry, indices) -> Carry:
        """The carry of the batch members at ``indices`` (flat), for ``model`` built for
        just them: the finished members drop out (contract rule 8)."""
        shape = carry.state.position.shape[2:]
        state = carry.state.take(indices, shape)
        ev = carry.data.evaluation

        def rows(a):
            return a.reshape(a.shape[:2] + (-1,))[..., indices]

        def pick(x):
            return None if x is None else np.broadcast_to(x, shape).reshape(-1)[indices]

        evaluation = Evaluation(rows(ev.acc), rows(ev.alpha), None, state.history)
        return Carry(carry.t, state, [pick(x) for x in carry.overlap],
                     [pick(x) for x in carry.active], [pick(x) for x in carry.bonded],
                     carry.steps, None, (), carry.settings, _Data(evaluation, None))

    def step(self, model, carry: Carry, t_limit) -> Carry:
        system, dt = model.system, carry.settings["dt"]
        state, evaluation = verlet.step(system, carry.state, carry.data.evaluation, dt, self.cdt)
        steps, t = carry.steps + 1, carry.t + dt
        work, pairs, samples = carry.work, None, ()
        if work is not None:
            pairs = system.power_pairs(evaluation.contacts)
            increments = system.work_step(carry.data.pairs, pairs, dt)
            work = {k: work[k] + increments[k] for k in work}
            if steps % (self.record_every or 1) == 0:
                samples = [(t, state, work)]
        return Carry(t, state, *_status(evaluation), steps, work, samples, carry.settings,
                     _Data(evaluation, pairs))

