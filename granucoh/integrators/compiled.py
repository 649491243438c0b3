"""The compiled fast path of the fixed-step integrator (numba; ``pip install ".[fast]"``).

The NumPy path (:mod:`granucoh.integrators.verlet` over
:meth:`granucoh.model.system.System.assemble`) is the reference. Where numba is
installed and every law of a scene supplies a compiled kernel
(:meth:`granucoh.laws.base.Law.kernel`: all built-in laws do), ``FixedStep``
runs the scene here instead: the same velocity Verlet, the same force assembly,
constraint solve and stop rule, transcribed line by line in
:mod:`granucoh.integrators._kernel`, each batch member run from start to its
stop rule in compiled code, the members split over the cores. The numbers agree
with the NumPy path to round-off (``tests/test_compiled.py``, every built-in law
combination, planar and 3-D).

What runs on NumPy instead, with the reason from :func:`why_not`: a law without a
kernel of its own (a plugin law, or a subclass of a built-in law), a recorded run
(a trajectory), a run with a progress callback, and an undamped, frictionless
scene (its energy watchdog is the NumPy driver's). A run whose state stops being
finite, or whose coupled rolling constraints do not converge, is re-run on NumPy, whose
error names the contact and its laws.
"""

from __future__ import annotations

import importlib.util
import threading

import numpy as np

from ..errors import NumericalError
from ..laws.slots import ConstraintRolling, MindlinSpring
from ..model.constraints import TREATMENTS, order_key
from .driver import conservative, too_many_steps
from .result import RunResult

__all__ = ["available", "why_not", "run"]

#: Where an integrator's hot loop runs (``FixedStep`` and ``EventDriven``'s ``kernel``):
#: "auto" (compiled where it can and it pays: see :func:`worth_it`, else NumPy), "numpy" (the
#: reference) or "compiled" (refused, with the reason, where it cannot run).
KERNELS = ("auto", "numpy", "compiled")

REASONS = np.array(["", "detached", "watch", "timeout"])
#: batches smaller than this run on one thread (starting the threads costs ~0.1 ms)
SERIAL_BELOW = 8
_POOL = threading.Lock()


_BROKEN: list = []  # the import error of a numba that is installed but does not load


def available() -> bool:
    """True if numba is installed (and, once tried, loads)."""
    return not _BROKEN and importlib.util.find_spec("numba") is not None


def _load(name: str):
    """The kernel module ``name`` of this package, or None where numba does not load (an
    installed numba built for another NumPy, say): everything then runs on NumPy."""
    import importlib

    try:
        return importlib.import_module(f"{__package__}.{name}")
    except ImportError as exc:
        _BROKEN.append(exc)
        return None


#: ``kernel="auto"`` loads the compiled kernel (numba and the cached machine code: about a
#: second) only for a run of at least this many scene-steps, which NumPy would take about as
#: long over; once loaded, every run takes it.
AUTO_WORK = 2_000_000


def loaded() -> bool:
    """True once the compiled kernel has been loaded in this process."""
    import sys

    return "granucoh.integrators._kernel" in sys.modules


def worth_it(stepper, model) -> bool:
    """Whether ``kernel="auto"`` takes the compiled path for this run: the kernel is loaded
    already, or the run's steps (members x the stop rule's span / dt) reach AUTO_WORK. The
    two paths give the same numbers to round-off, so this changes the time, not the
    result."""
    if loaded():
        return True
    if not available():
        return False
    from .fixed_step import _per_member, run_span

    if isinstance(stepper.dt, str):
        dt = stepper.time_step(model)[0]
    else:
        dt = _per_member(stepper.dt, model.batch_shape) if np.ndim(stepper.dt) else stepper.dt
    with np.errstate(over="ignore"):  # a subnormal dt: infinite work (time_step refuses it)
        steps = np.broadcast_to(run_span(model, members=True) / dt, model.batch_shape)
    return float(np.sum(steps)) >= AUTO_WORK


def warm() -> bool:
    """Load the compiled kernel now, where numba is installed (a command about to run much
    work calls it, so that ``kernel="auto"`` takes the fast path for every run, and the
    load — about a second — is not charged to its first run); returns whether it is
    loaded."""
    if not available() or _load("_kernel") is None:
        return False
    from ..scene import Scene
    from .fixed_step import FixedStep

    for members in (1, SERIAL_BELOW):  # the one-thread and the parallel entry points
        scene = Scene.paper("impulsive", "sjkr", 500.0, v0=np.full(members, 0.1), watch=0.1)
        FixedStep(kernel="compiled").run(scene.model())
    return True


def refused(why: str) -> ValueError:
    """The error of ``kernel="compiled"`` where the compiled path cannot run."""
    return ValueError(f"kernel='compiled' cannot run this scene: {why}; use kernel='auto' or "
                      "'numpy'")


def _kernel(law, pair):
    """The law's (code, coefficients); None where its class does not define its own."""
    if law is None:
        return 0, ()
    if "kernel" not in type(law).__dict__:
        return None
    return law.kernel(pair)


def _contact_why_not(model) -> str | None:
    for kind, law in (("contact", model.contact), ("cohesion", model.cohesion),
                      ("rolling", model.rolling_law if model.rolling is not None else None)):
        if _kernel(law, model.pair) is None:
            return f"the {kind} law {law.name!r} has no compiled kernel"
    if model.tangential is not None and type(model.tangential) is not MindlinSpring:
        return f"the contact law {model.contact.name!r} has its own tangential slot"
    if model.rolling is not None and not isinstance(model.rolling, ConstraintRolling):
        return f"the rolling law {model.rolling_law.name!r} is not a constraint law"
    return None


def laws_why_not(model) -> str | None:
    """Why the laws of ``model`` cannot be evaluated compiled (None: they can)."""
    if _BROKEN:
        return f"numba is installed but does not load ({_BROKEN[0]})"
    if not available():
        return "numba is not installed (pip install \".[fast]\")"
    system = model.system
    for c in system.contacts:
        if system.bodies[c.second].kind not in ("sphere", "plane"):
            return f"contact {c.label!r}: a body of kind {system.bodies[c.second].kind!r}"
        why = _contact_why_not(c.model)
        if why is not None:
            return f"contact {c.label!r}: {why}"
    return None


def why_not(model, record: bool = False, progress=None) -> str | None:
    """Why ``model`` cannot run on the compiled fixed-step path (None: it can)."""
    why = laws_why_not(model)
    if why is not None:
        return why
    if record:
        return "a recorded run (trajectory) runs on NumPy"
    if progress is not None:
        return "a run with a progress callback runs on NumPy"
    if conservative(model.system):
        return "an undamped, frictionless scene keeps the NumPy driver's energy watchdog"
    return None


def _members(x, shape):
    """A number or array of the batch shape, flat over the members (a number stays one)."""
    a = np.asarray(x, dtype=float)
    return a if a.ndim == 0 else np.broadcast_to(a, shape).reshape(-1)


def _contact_arrays(system, c, shape, p):
    """The flags (a list of N_FLAGS) of contact ``c``; its parameters into ``p`` (members,
    N_PARAMS)."""
    from . import _kernel as K

    model, normal = c.model, c.model.normal
    pair, bodies = model.pair, system.bodies
    cap, (beta,) = _kernel(model.contact, pair)
    coh, coefficients = _kernel(model.cohesion, pair)
    if cap not in range(4) or coh not in range(5) or len(coefficients) > 4:
        raise ValueError(f"contact {c.label!r}: a law's kernel() gave code {cap!r} / {coh!r} "
                         f"with {len(coefficients)} coefficients, which the compiled kernel "
                         "does not have (granucoh/integrators/_kernel.py)")
    second = bodies[c.second]
    kind = (K.KIND_WALL if second.kind == "plane" else K.KIND_FIXED if second.fixed
            else K.KIND_FREE)
    flags = [0] * K.N_FLAGS
    for column, value in (
            (K.FIRST, system.slot[c.first]), (K.SECOND, system.slot.get(c.second, -1)),
            (K.KIND, kind), (K.COH, coh), (K.CAP, cap), (K.DAMPED, model.damped),
            (K.FRICTION, model.tangential is not None), (K.ROLL, model.rolling is not None),
            (K.TRACK, model.track_bond), (K.ROLL_ELASTIC, model.rolling_force != "cap"),
            (K.RADIUS_LAW, normal.bonded_contact and normal.radius_from_law),
            (K.BONDED_CONTACT, normal.bonded_contact), (K.HYSTERESIS, normal.hysteresis)):
        flags[column] = int(value)
    columns = {K.R_STAR: pair.effective_radius, K.E_STAR: pair.effective_modulus,
               K.G_STAR: pair.effective_shear_modulus, K.M_STAR: pair.effective_mass,
               K.BETA: beta, K.MU_S: pair.static_friction, K.MU_R: pair.rolling_friction,
               K.PULL_OFF: normal.pull_off(), K.BREAK: normal.break_overlap(),
               K.R1: bodies[c.first].radius, K.R2: second.radius,
               K.LENS1: pair.first.radius, K.LENS2: pair.second.radius,
               K.INV_SUM: system.inverse_inertia_sum(c)}
    columns.update({K.C0 + k: x for k, x in enumerate(coefficients)})
    numbers = [0.0] * K.N_PARAMS  # the numbers (every column of a single scene) at once
    arrays = []
    for column, value in columns.items():
        if isinstance(value, (float, int)):
            numbers[column] = value
        else:
            arrays.append((column, value))
    p[:] = numbers
    for column, value in arrays:
        p[:, column] = _members(value, shape)
    return flags


def _flatten(system, shape):
    """The contacts as the kernels take them: flags (contacts, N_FLAGS), parameters
    (members, contacts, N_PARAMS) and each constraint contact's place in the sweeps
    (Plan.order's key)."""
    from . import _kernel as K

    p = np.empty((int(np.prod(shape)), len(system.contacts), K.N_PARAMS))
    flags = [_contact_arrays(system, c, shape, p[:, n]) for n, c in enumerate(system.contacts)]
    inv = system.inv_inertia
    key = np.zeros(len(system.contacts))
    for n, c in enumerate(system.contacts):
        if c.model.rolling is not None:
            j = system.slot.get(c.second)
            key[n] = order_key(inv[system.slot[c.first], 0], inv[j, 0] if j is not None else 0.0)
    return np.array(flags, np.int64).reshape(-1, K.N_FLAGS), p, key


def _state(model, members):
    """The initial state, member first: positions, velocities, spins (members, n_free, 3),
    springs (members, contacts, 3) and bonded flags (members, contacts)."""
    system, state, shape = model.system, model.initial, model.batch_shape

    def rows(a):
        out = np.zeros((members, a.shape[0], 3))
        if a.ndim == 2:  # one state for every member
            out[:, :, :a.shape[1]] = a
            return out
        flat = np.broadcast_to(a, a.shape[:2] + shape).reshape(a.shape[:2] + (members,))
        out[:, :, :a.shape[1]] = np.moveaxis(flat, -1, 0)
        return out

    nc = len(system.contacts)
    spring, bonded = np.zeros((members, nc, 3)), np.ones((members, nc), bool)
    for n, h in enumerate(state.history):
        for k, x in enumerate(h.get("spring", ())):
            spring[:, n, k] = _members(x, shape)
        if "bonded" in h:
            bonded[:, n] = np.broadcast_to(h["bonded"], shape).reshape(-1)
    return rows(state.position), rows(state.velocity), rows(state.spin), spring, bonded


def _per_body(a, shape, members):
    """(n_free, 1, *batch) -> (members, n_free)."""
    if a.ndim == 2:  # the same for every member
        return np.repeat(a[:, 0][None, :], members, axis=0)
    return np.moveaxis(np.broadcast_to(a[:, 0], a.shape[:1] + shape).reshape(
        a.shape[0], members), 0, 1).copy()


def _limits(model, members, max_steps, dt):
    stop, shape = model.stop, model.batch_shape
    limits = np.empty((members, 5))
    limits[:, 0] = _members(model.scales.time, shape)
    limits[:, 1] = stop.watch
    limits[:, 2] = stop.timeout or 0.0
    limits[:, 3] = max_steps
    limits[:, 4] = _members(dt, shape)
    return limits


def run(stepper, model):
    """Run ``model`` with the fixed-step ``stepper`` on the compiled path (a RunResult), or
    None where a member's state stopped being finite or its coupled rolling constraints did
    not converge (the caller re-runs the batch on NumPy, whose error says what failed)."""
    K = _load("_kernel")
    if K is None:
        return None
    dt, limit = stepper.time_step(model)
    system, shape = model.system, model.batch_shape
    members = int(np.prod(shape))
    ci, cp, key = _flatten(system, shape)
    reach = np.array([c.model.reach for c in system.contacts])
    stop = np.array([system.index(r) if r else -1 for r in (model.stop.detach,
                                                             model.stop.watch_after)])
    pos, vel, spin, spring, bonded = _state(model, members)
    args = (pos, vel, spin, spring, bonded, cp, ci, reach, key,
            _per_body(system.inv_mass, shape, members),
            _per_body(system.inv_inertia, shape, members), float(system.gravity),
            TREATMENTS.index(stepper.cdt), system.space.dim, stop,
            _limits(model, members, stepper.max_steps, dt))
    # numba's default thread pool takes one parallel call at a time: a second thread of this
    # process that finds it busy runs its batch on one thread instead of waiting
    if members >= SERIAL_BELOW and _POOL.acquire(blocking=False):
        try:
            out = K.run_members(*args)
        finally:
            _POOL.release()
    else:
        out = K.run_serial(*args)
    status = out[:, 5]
    if np.any((status == K.NOT_FINITE) | (status == K.NOT_CONVERGED)):
        return None
    steps = int(np.max(out[:, 4]))
    if np.any(status == K.TOO_MANY_STEPS):
        raise too_many_steps(stepper.name, stepper.max_steps, out[:, 3], {"dt": dt})
    reason = REASONS[out[:, 0].astype(int)]
    used = stepper.used(dt, limit, "compiled")
    return RunResult((reason == "detached").reshape(shape), out[:, 1].reshape(shape),
                     out[:, 3].reshape(shape), out[:, 2].reshape(shape),
                     reason.reshape(shape), np.broadcast_to(model.scales.time, shape)
                     .astype(float), used, steps, None)


#: the switch values the compiled right-hand side gives, by name (granucoh.model.contact)
SWITCHES = {"slip_start": 0, "slip_end": 1, "lock": 2, "turn": 3, "unlock": 4}


class FastRates:
    """The event-driven integrator's right-hand side and event values, compiled
    (:mod:`granucoh.integrators._rates_kernel`), for one scene of a run; build it with
    :meth:`build` (None where the scene cannot run compiled)."""

    def __init__(self, model, slots, n_state, R):
        system = model.system
        self.R, self.n_state, self.dim = R, n_state, system.space.dim
        self.ci, cp, self.key = _flatten(system, ())
        self.cp = np.ascontiguousarray(cp[0])
        self.inv_mass = _per_body(system.inv_mass, (), 1)[0]
        self.inv_inertia = _per_body(system.inv_inertia, (), 1)[0]
        self.gravity = float(system.gravity)
        self.x0 = np.ascontiguousarray(model.initial.position.astype(float))
        self.slot = np.full(len(system.contacts), -1, np.int64)
        for n, name, i, _ in slots:
            self.slot[n] = i
        self.scratch = R.scratch(len(system.contacts), len(system.free))
        R.K.coupling(self.ci, self.inv_inertia, self.scratch[8])
        self._modes, self._packed, self._key, self._value = None, None, None, None

    @classmethod
    def build(cls, model, slots, n_state, record: bool):
        """The compiled right-hand side of ``model``, or None: numba missing, a law without a
        kernel, a recorded run (its power integrals are the NumPy ledger's)."""
        if record or laws_why_not(model) is not None:
            return None
        R = _load("_rates_kernel")
        return None if R is None else cls(model, slots, n_state, R)

    def _pack(self, modes) -> np.ndarray:
        if modes is not self._modes:  # a segment's modes are fixed; a new list, a new pack
            R = self.R
            packed = np.zeros((len(modes), R.N_MODES))
            for n, m in enumerate(modes):
                packed[n, [R.M_ACTIVE, R.M_BONDED, R.M_SLIPPING, R.M_LOCKED]] = (
                    m.active, m.bonded, m.slipping, m.locked)
                if m.direction is not None:
                    packed[n, R.M_DIR:R.M_DIR + len(m.direction)] = [float(x)
                                                                     for x in m.direction]
            self._modes, self._packed, self._key = modes, packed, None
        return self._packed

    def values(self, y, modes):
        """(dy/dt, overlaps, switch values) at y in ``modes`` (the last one cached)."""
        packed = self._pack(modes)
        key = y.tobytes()
        if key != self._key:
            dy = np.zeros(self.n_state)
            overlap = np.empty(len(modes))
            switches = np.empty((len(modes), len(SWITCHES)))
            if not self.R.rates(np.ascontiguousarray(y, dtype=float), self.x0, self.slot,
                                self.cp, self.ci, self.key, self.inv_mass, self.inv_inertia,
                                self.gravity, self.dim, packed, dy, overlap, switches,
                                self.scratch):
                raise NumericalError("the coupled rolling-constraint torques of the locked "
                                     "contacts did not converge")
            self._key, self._value = key, (dy, overlap, switches)
        return self._value
