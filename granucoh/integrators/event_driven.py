"""Adaptive, event-driven integrator on ``scipy.integrate.solve_ivp``.

The right-hand side is the same force assembly as the fixed-step integrator
(:func:`granucoh.forces.evaluate`), but every place where it is not smooth is
an *event* (scipy semantics: a callable with ``terminal`` and ``direction``,
located by root finding on the step's interpolant). Every event is terminal:
integration stops there, the discrete modes are updated, and a new
``solve_ivp`` call starts from that state, so each segment's right-hand side is
smooth. The events:

* the overlap of each contact crossing 0 (Hertz onset/end, where friction and
  rolling switch on and off) and each kink or jump of its cohesion law (VDW's
  z_in); the API–carrier contact crossing its break point is **detachment**
  and ends the run; the carrier–wall contact ending starts the stop-rule
  clock;
* Coulomb friction: stick -> slip where the spring force reaches
  mu_s |F_cap|, sliding in the direction the spring is stretched (s); while
  sliding, F_t = -s mu_s |F_cap| and the spring rides on the limit,
  xi = s mu_s |F_cap| / S_t (as LIGGGHTS rescales it each step); slip -> stick
  where the slip velocity v_t - d(xi)/dt reverses. (Ending the slip when v_t
  alone reverses is wrong when the normal force drops faster than the spring
  unloads: the force would then push along the motion.)
* CDT rolling resistance (Eq. 6): rolling -> locked where the relative
  angular velocity reaches zero, if the torque needed to keep it there is
  below mu_r R* |F_cap|; locked -> rolling where that torque reaches the limit.
  While locked, the rolling torque is the constraint torque that holds the
  relative rotation, found each evaluation from a small linear system. This
  is granucoh's treatment of CDT's sign discontinuity in this integrator: no
  chattering, no regularisation;
* spring-type rolling laws (EPSD): elastic -> plastic where the spring torque
  reaches full mobilisation; while plastic it rides on the limit and the
  dashpot is off; plastic -> elastic where the plastic rotation rate reverses
  (the same structure as friction).

``max_step`` is bounded by a fraction of the API's normal oscillation period
so that two crossings cannot hide inside one step.

Positions are integrated as displacements from the initial state, and
``atol`` is relative to each variable's natural scale (the equilibrium
overlap for lengths, v0 for speeds, v0 / R_API for angular velocities), so
that one ``atol`` means the same accuracy for every component.
"""

from __future__ import annotations

import math

import attrs
import numpy as np
from scipy.integrate import solve_ivp

from .. import _validate as v
from ..forces import evaluate, kinematics
from ..ledger import ENERGY_KEYS, dissipation_rates, mechanical_energy
from ..scene import Model
from .result import NumericalError, RunResult, Trajectory

__all__ = ["EventDriven", "METHODS"]

METHODS = ("RK45", "DOP853", "Radau", "LSODA", "RK23", "BDF")
_KEYS = ("x", "z", "vx", "vz", "omega")
LOCKED = 0  # roll mode of a locked rolling contact (+-1: rolling that way)


@attrs.frozen
class EventDriven:
    """Adaptive solve_ivp integration with terminal events and restarts.

    Parameters
    ----------
    method : {"RK45", "DOP853", "Radau", "LSODA", "RK23", "BDF"}
    rtol : float
        Relative tolerance, in (0, 0.1].
    atol : float, optional
        Absolute tolerance relative to each variable's scale; default ``rtol``.
    max_step_fraction : float
        ``max_step`` as a fraction of the API's normal oscillation period.
    samples : int
        Trajectory samples per characteristic time when recording.
    max_segments : int
        Bound on restarts; exceeding it is reported as a numerical failure.
    """

    method: str = attrs.field(default="DOP853", validator=v.one_of(*METHODS))
    rtol: float = attrs.field(default=1e-8, converter=v.as_float,
                              validator=v.in_half_open_interval(0.0, 0.1))
    atol: float | None = attrs.field(default=None)
    max_step_fraction: float = attrs.field(default=0.05, converter=v.as_float,
                                           validator=v.in_half_open_interval(0.0, 1.0))
    samples: int = 400
    max_segments: int = 20_000

    name = "ivp"

    def __attrs_post_init__(self) -> None:
        if self.atol is not None:
            object.__setattr__(self, "atol", float(v.require_positive("atol", self.atol)))

    def settings(self) -> dict:
        return {"integrator": self.name, "method": self.method, "rtol": self.rtol,
                "atol": self.rtol if self.atol is None else self.atol}

    def run(self, model: Model, record: bool = False) -> RunResult:
        if not model.planar:
            raise ValueError("the event-driven integrator runs planar scenes only "
                             "(planar=True); use FixedStep for planar=False")
        shape = model.batch_shape
        results = []
        for index in np.ndindex(*shape) if shape else [()]:
            sub = model.scene.element(index).model() if shape else model
            results.append(_Run(self, sub, record).run())
        def gather(key):
            return np.array([r[key] for r in results]).reshape(shape)
        traj = results[0]["trajectory"] if (record and not shape) else None
        if record and shape:
            traj = [r["trajectory"] for r in results]  # one per element (lengths differ)
        return RunResult(gather("detached"), gather("detach_time"), gather("end_time"),
                         gather("leave_time"), gather("reason").astype(str), gather("tau"),
                         self.settings(), int(sum(r["nfev"] for r in results)), traj)


class _Run:
    """One scene, integrated segment by segment."""

    def __init__(self, cfg: EventDriven, model: Model, record: bool):
        self.cfg, self.model, self.record = cfg, model, record
        self.contacts = model.contacts
        self.nb = model.n_bodies
        self.fric = [n for n, c in enumerate(self.contacts) if c.friction]
        self.spring_index = {n: 5 * self.nb + i for i, n in enumerate(self.fric)}
        # spring torque of spring-type rolling laws (EPSD), after the tangential springs
        self.rspring = [n for n, c in enumerate(self.contacts) if c.rolling_history]
        self.rspring_index = {n: 5 * self.nb + len(self.fric) + i
                              for i, n in enumerate(self.rspring)}
        self.rolling_inertia = {n: float(model.rolling_inertia(self.contacts[n]))
                                for n in self.rspring}
        self.n_phys = 5 * self.nb + len(self.fric) + len(self.rspring)
        self.n_state = self.n_phys + (3 if record else 0)
        init = model.initial_state()
        self.x0 = {k: np.asarray(init[k], float) for k in ("x", "z")}
        s = model.scene
        self.length = float(model.equilibrium_overlap())
        self.tau = float(model.characteristic_time())
        self.period = float(model.api_normal_period())
        ke0 = 0.5 * float(np.sum(model.mass_array * s.v0**2))
        scale = np.concatenate([
            np.full(2 * self.nb, self.length), np.full(2 * self.nb, float(s.v0)),
            np.full(self.nb, float(s.v0) / s.api.radius), np.full(len(self.fric), self.length),
            np.full(len(self.rspring), self.torque_scale()),
            np.full(self.n_state - self.n_phys, ke0)])
        atol = cfg.rtol if cfg.atol is None else cfg.atol
        self.atol = atol * scale
        self.max_step = cfg.max_step_fraction * self.period
        # discrete modes
        self.touching = [False] * len(self.contacts)
        self.slip = [0] * len(self.contacts)  # 0 stick, +-1 sliding direction
        self.roll = [0] * len(self.contacts)  # 0 locked, +-1 rolling direction (CDT)
        self.yielded = [0] * len(self.contacts)  # rolling spring: 0 elastic, +-1 plastic
        self.bonded = [bool(c.detachment) for c in self.contacts]
        self.nfev = 0

    # --- state packing -----------------------------------------------------
    def unpack(self, y):
        nb = self.nb
        st = {"x": self.x0["x"] + y[0:nb], "z": self.x0["z"] + y[nb:2 * nb],
              "vx": y[2 * nb:3 * nb], "vz": y[3 * nb:4 * nb], "omega": y[4 * nb:5 * nb]}
        return st

    def initial_y(self):
        init = self.model.initial_state()
        y = np.zeros(self.n_state)
        nb = self.nb
        y[2 * nb:3 * nb], y[3 * nb:4 * nb] = init["vx"], init["vz"]
        y[4 * nb:5 * nb] = init["omega"]
        return y

    # --- right-hand side -----------------------------------------------------
    def forces(self, y):
        """Accelerations, per-contact info, spring rates and locking torques at state y."""
        st = self.unpack(y)
        rates = {}

        def tangential(n, c, k, nf):
            if not self.touching[n]:
                rates[n] = 0.0
                return 0.0
            if self.slip[n]:
                # the spring rides on the Coulomb limit: xi = s mu F_cap / S_t
                rates[n] = self.slip[n] * c.pair.static_friction * self.cap_ratio_rate(c, k, nf)
                return -self.slip[n] * c.pair.static_friction * nf.cap
            xi = y[self.spring_index[n]]
            rates[n] = k.sliding_velocity
            s_t = c.contact.tangential_stiffness(k.overlap, c.pair)
            c_t = c.contact.tangential_damping_coefficient(k.overlap, c.pair, c.pair.restitution) \
                if c.damping else 0.0
            return -s_t * xi - c_t * k.sliding_velocity

        def rolling(n, c, k, nf):
            if not self.touching[n]:
                rates[("r", n)] = 0.0
                return 0.0
            if c.rolling_history:  # elastic-plastic rolling spring (EPSD)
                return self.spring_torque(n, c, k, nf, y, rates)
            if not self.cdt_like(c):
                return c.rolling.torque(k.relative_omega, nf.cap, c.pair, c.pair.rolling_friction)
            if self.roll[n] == LOCKED:
                return 0.0
            return -self.roll[n] * c.rolling.torque_magnitude(nf.cap, c.pair, c.pair.rolling_friction)

        acc, info = evaluate(self.model, st, tangential, self.bonded, rolling)
        locked = [n for n, c in enumerate(self.contacts)
                  if self.cdt_like(c) and self.touching[n] and self.roll[n] == LOCKED]
        torques = {}
        if locked:
            torques = self.locking_torques(acc["alpha"], locked)
            inertia = self.model.inertia_array.reshape(-1)
            alpha = np.array(acc["alpha"], dtype=float)
            for n, t_r in torques.items():
                c = self.contacts[n]
                alpha[c.first] += t_r / inertia[c.first]
                if c.second >= 0:
                    alpha[c.second] -= t_r / inertia[c.second]
            acc["alpha"] = alpha
        return acc, info, rates, torques

    @staticmethod
    def cdt_like(c) -> bool:
        """A direct rolling law with a sign discontinuity: handled by roll/lock modes."""
        return c.rolling is not None and not c.rolling_history and getattr(
            c.rolling, "sign_discontinuous", False)

    def torque_scale(self) -> float:
        """mu_r R* F_E: the scale of rolling torques (N m), for tolerances."""
        c = self.contacts[0]
        return float(np.max(c.pair.rolling_friction * c.pair.effective_radius
                            * self.model.scene.cohesion.reference_force(c.pair))) or 1.0

    def spring_parts(self, c, k, nf):
        law, mu_r = c.rolling, c.pair.rolling_friction
        k_r = float(law.rolling_stiffness(c.contact.normal_stiffness(k.overlap, c.pair), c.pair, mu_r))
        limit = float(law.mobilisation_limit(nf.cap, c.pair, mu_r))
        return law, mu_r, k_r, limit

    def spring_torque(self, n, c, k, nf, y, rates):
        """Elastic: dM_k/dt = -k_r omega_rel, torque M_k - C_r omega_rel. Plastic (s): M_k
        rides on -s M_m, no dashpot (as LIGGGHTS epsd)."""
        law, mu_r, k_r, limit = self.spring_parts(c, k, nf)
        w = float(k.relative_omega)
        if self.yielded[n]:
            s = self.yielded[n]
            rates[("r", n)] = -s * self.along_overlap_rate(
                c, k, lambda delta, cap: float(law.mobilisation_limit(cap, c.pair, mu_r)))
            return -s * limit
        rates[("r", n)] = -k_r * w
        c_r = float(law.damping_coefficient(k_r, self.rolling_inertia[n]))
        return y[self.rspring_index[n]] - c_r * w

    def along_overlap_rate(self, c, k, value):
        """d/dt value(overlap, F_cap) along the motion, by a central difference in overlap
        (the damping part of F_cap taken at the current overlap rate)."""
        from ..forces import ContactKinematics, normal_forces

        d = float(k.overlap)
        if d <= 0.0:  # at or past the end of the contact
            return 0.0
        h = 1e-6 * d

        def at(delta):
            kk = ContactKinematics(k.nx, k.nz, delta, k.rate, 0.0, 0.0, 0.0, 0.0)
            return value(delta, normal_forces(c, kk, True).cap)

        return (at(d + h) - at(d - h)) / (2.0 * h) * float(k.rate)

    def spring_margin(self, y, n):
        """|M_k| - M_m: positive once the rolling spring would exceed full mobilisation."""
        _, info, _, _ = self.forces(y)
        k, nf, _, _ = info[n]
        _, _, _, limit = self.spring_parts(self.contacts[n], k, nf)
        return abs(float(y[self.rspring_index[n]])) - limit

    def plastic_rate(self, y, n):
        """s (omega_rel + dM_k/dt / k_r): the plastic rotation rate in the yield direction."""
        _, info, rates, _ = self.forces(y)
        k, nf, _, _ = info[n]
        _, _, k_r, _ = self.spring_parts(self.contacts[n], k, nf)
        spring = float(rates.get(("r", n), 0.0)) / k_r if k_r > 0 else 0.0  # k_r = 0 past contact
        return self.yielded[n] * (float(k.relative_omega) + spring)

    def cap_ratio_rate(self, c, k, nf):
        """d/dt (F_cap / S_t) along the motion: how fast the Coulomb limit of a sliding
        contact's spring, xi = s mu F_cap / S_t, moves."""
        return self.along_overlap_rate(
            c, k, lambda delta, cap: cap / c.contact.tangential_stiffness(delta, c.pair))

    def slip_velocity(self, y, n):
        """v_t - d(xi)/dt: the contact's sliding relative to its spring (m/s)."""
        _, info, rates, _ = self.forces(y)
        return float(info[n][0].sliding_velocity) - float(rates.get(n, 0.0))

    def locking_torques(self, alpha, locked):
        """Torques that keep omega_first - omega_second constant on every locked contact."""
        inertia = self.model.inertia_array.reshape(-1)

        def sigma(body, n):
            c = self.contacts[n]
            return (1.0 if c.first == body else 0.0) - (1.0 if c.second == body else 0.0)

        size = len(locked)
        a_mat = np.zeros((size, size))
        rhs = np.zeros(size)
        for r, n in enumerate(locked):
            c = self.contacts[n]
            bodies = [b for b in (c.first, c.second) if b >= 0]
            rhs[r] = -(alpha[c.first] - (alpha[c.second] if c.second >= 0 else 0.0))
            for col, m in enumerate(locked):
                a_mat[r, col] = sum((1.0 if b == c.first else -1.0) * sigma(b, m) / inertia[b]
                                    for b in bodies)
        sol = np.linalg.solve(a_mat, rhs)
        return dict(zip(locked, sol))

    def rhs(self, t, y):
        self.nfev += 1
        acc, info, rates, _ = self.forces(y)
        nb = self.nb
        dy = np.empty_like(y)
        dy[0:nb], dy[nb:2 * nb] = y[2 * nb:3 * nb], y[3 * nb:4 * nb]
        dy[2 * nb:3 * nb], dy[3 * nb:4 * nb] = acc["ax"], acc["az"]
        dy[4 * nb:5 * nb] = acc["alpha"]
        for n in self.fric:
            dy[self.spring_index[n]] = rates.get(n, 0.0)
        for n in self.rspring:
            dy[self.rspring_index[n]] = rates.get(("r", n), 0.0)
        if self.record:
            p = dissipation_rates(self.model, info)
            dy[self.n_phys:] = (p["damping"], p["tangential"], p["rolling"])
        return dy

    # --- events ----------------------------------------------------------------
    def boundaries(self, n):
        """(value, kind) overlaps of contact n where the right-hand side is not smooth.

        ``break`` is where a bonded contact with a cohesion law lets go (for the
        API–carrier contact: detachment); ``touch`` is zero overlap (Hertz onset
        and end, where friction and rolling switch); ``kink`` any other point
        the law declares. A break at zero overlap (SJKR) replaces the touch.
        """
        c = self.contacts[n]
        out = {0.0: "touch"}
        if c.cohesion is not None:
            for b in (*c.cohesion.kinks(c.pair), *c.cohesion.discontinuities(c.pair)):
                out.setdefault(float(b), "kink")
            if self.bonded[n] or not c.hysteresis:
                out[float(c.break_overlap())] = "break"
        return sorted(out.items())

    def make_events(self, y0, fired=None):
        events = []
        _, info, _, _ = self.forces(y0)
        v0 = float(self.model.scene.v0)
        w0 = v0 / self.model.scene.api.radius
        for n, c in enumerate(self.contacts):
            k, nf = info[n][0], info[n][1]
            for value, kind in self.boundaries(n):
                g0 = float(k.overlap) - value
                if fired is not None and fired[:2] == ("boundary", n) and fired[3] == value:
                    side = fired[4]  # the side the state just crossed to
                elif g0 != 0.0:
                    side = np.sign(g0)
                else:
                    side = np.sign(float(k.rate)) or 1.0
                events.append(self._event(lambda y, n=n, value=value: self.overlap(y, n) - value,
                                          -side, ("boundary", n, kind, value)))
            if not self.touching[n]:
                continue
            if c.friction:
                force = float(c.pair.static_friction * nf.cap) or 1.0
                if self.slip[n]:
                    events.append(self._event(
                        lambda y, n=n: self.slip[n] * self.slip_velocity(y, n), -1.0,
                        ("slip_end", n), y0, v0))
                else:
                    events.append(self._event(lambda y, n=n: self.friction_margin(y, n), 1.0,
                                              ("slip_start", n), y0, force))
            if c.rolling_history:
                scale = self.torque_scale()
                if self.yielded[n]:
                    events.append(self._event(lambda y, n=n: self.plastic_rate(y, n), -1.0,
                                              ("unyield", n), y0, w0))
                else:
                    events.append(self._event(lambda y, n=n: self.spring_margin(y, n), 1.0,
                                              ("yield", n), y0, scale))
            elif self.cdt_like(c):
                if self.roll[n] == LOCKED:
                    limit = float(c.rolling.torque_magnitude(nf.cap, c.pair,
                                                              c.pair.rolling_friction)) or 1.0
                    events.append(self._event(lambda y, n=n: self.lock_margin(y, n), 1.0,
                                              ("unlock", n), y0, limit))
                else:
                    events.append(self._event(lambda y, n=n: self.roll[n] * self.rel_omega(y, n),
                                              -1.0, ("lock", n), y0, w0))
        return events

    @staticmethod
    def _event(fun, direction, tag, y0=None, scale=None):
        """A terminal scipy event. A mode event that starts at zero (it was just set up
        there: a spring set to the Coulomb limit, a rolling contact just released) is
        moved by 1e-9 of its scale to the side it starts on, so that the root finder
        neither fires at the start nor meets two equal signs (scipy issue #14480)."""
        offset = 0.0
        if y0 is not None and abs(fun(y0)) <= 1e-9 * scale:
            offset = -direction * 1e-9 * scale

        def event(t, y):
            return fun(y) + offset
        event.terminal = True
        event.direction = float(direction)
        event.tag = tag
        return event

    def overlap(self, y, n):
        return float(kinematics(self.model, self.contacts[n], self.unpack(y)).overlap)

    def rel_omega(self, y, n):
        st = self.unpack(y)
        c = self.contacts[n]
        return float(st["omega"][c.first] - (st["omega"][c.second] if c.second >= 0 else 0.0))

    def friction_margin(self, y, n):
        _, info, _, _ = self.forces(y)
        k, nf, _, _ = info[n]
        c = self.contacts[n]
        s_t = c.contact.tangential_stiffness(k.overlap, c.pair)
        return float(abs(s_t * y[self.spring_index[n]]) - c.pair.static_friction * nf.cap)

    def lock_margin(self, y, n):
        _, info, _, torques = self.forces(y)
        c = self.contacts[n]
        limit = c.rolling.torque_magnitude(info[n][1].cap, c.pair, c.pair.rolling_friction)
        return float(abs(torques.get(n, 0.0)) - limit)

    # --- mode updates at an event ------------------------------------------------------
    def start_contact(self, n, y):
        """A contact just began: stick with relaxed springs; CDT's mode from omega_rel."""
        self.touching[n] = True
        self.slip[n] = self.yielded[n] = 0
        for index in (self.spring_index, self.rspring_index):
            if n in index:
                y[index[n]] = 0.0
        self.set_rolling_mode(n, y)

    def end_contact(self, n, y):
        self.touching[n] = False
        self.slip[n], self.roll[n], self.yielded[n] = 0, 0, 0
        for index in (self.spring_index, self.rspring_index):
            if n in index:
                y[index[n]] = 0.0

    def set_rolling_mode(self, n, y):
        c = self.contacts[n]
        if not self.cdt_like(c):
            return
        w = self.rel_omega(y, n)
        scale = float(self.model.scene.v0) / self.model.scene.api.radius
        if abs(w) > 1e-9 * scale:
            self.roll[n] = int(np.sign(w))
            return
        self.roll[n] = LOCKED
        if self.lock_margin(y, n) > 0:  # the needed torque exceeds the limit: it rolls
            t_req = self.forces(y)[3][n]
            self.roll[n] = -int(np.sign(t_req)) or 1

    def apply(self, tag, y):
        kind, n = tag[0], tag[1]
        c = self.contacts[n]
        if kind == "boundary":
            what = tag[2]
            down = tag[4] < 0  # crossed towards smaller overlap
            if what == "break" and down:
                if c.hysteresis:
                    self.bonded[n] = False
                if c.detachment:
                    return "detached"
                self.end_contact(n, y)
            elif what in ("touch", "break"):
                if down:
                    self.end_contact(n, y)
                    return "left" if c.label == "carrier-wall" else None
                self.start_contact(n, y)
                if c.hysteresis:
                    self.bonded[n] = True
            return None
        if kind == "slip_start":  # slides in the direction the spring is stretched
            self.slip[n] = int(np.sign(y[self.spring_index[n]])) or 1
        elif kind == "slip_end":
            _, info, _, _ = self.forces(y)
            k, nf, _, _ = info[n]
            s_t = c.contact.tangential_stiffness(k.overlap, c.pair)
            y[self.spring_index[n]] = self.slip[n] * c.pair.static_friction * nf.cap / s_t
            self.slip[n] = 0
        elif kind == "yield":  # full mobilisation, rotating against the spring
            self.yielded[n] = -int(np.sign(y[self.rspring_index[n]])) or 1
        elif kind == "unyield":  # back to elastic, the spring at the limit
            _, info, _, _ = self.forces(y)
            k, nf, _, _ = info[n]
            _, _, _, limit = self.spring_parts(c, k, nf)
            y[self.rspring_index[n]] = -self.yielded[n] * limit
            self.yielded[n] = 0
        elif kind == "lock":
            self.set_rolling_mode(n, y)
        elif kind == "unlock":
            t_req = self.forces(y)[3][n]
            self.roll[n] = -int(np.sign(t_req)) or 1
        return None

    def segment(self, t, t_end, y, events):
        """One solve_ivp call; retried with smaller steps if scipy's event bracketing fails.

        scipy locates an event with brentq on the step's interpolant; when the
        interpolant at the step start disagrees with the state there (LSODA's
        dense output, scipy issue #14480, or an event value within rounding of
        zero) brentq sees no sign change and raises. Halving max_step (up to
        six times) resolves it; otherwise the failure is reported.
        """
        max_step = self.max_step
        for _ in range(7):
            try:
                return solve_ivp(self.rhs, (t, t_end), y, method=self.cfg.method,
                                 rtol=self.cfg.rtol, atol=self.atol, max_step=max_step,
                                 events=events, dense_output=self.record)
            except ValueError as exc:
                if "different signs" not in str(exc):
                    raise
                max_step *= 0.5
        raise NumericalError(
            f"{self.cfg.method}: scipy could not bracket an event after t = {t:.6g} s even "
            f"with max_step = {max_step:.3g} s (its interpolant disagrees with the step's "
            "state; for LSODA see scipy issue #14480); use another method")

    # --- driver ----------------------------------------------------------------------
    def run(self):
        cfg, model = self.cfg, self.model
        wall = model.scene.kind == "wall"
        y = self.initial_y()
        t = 0.0
        # initial modes: contacts touching at t = 0, or just about to (carrier on the wall)
        _, info, _, _ = self.forces(y)
        for n, (k, *_rest) in enumerate(info):
            if float(k.overlap) > 0 or (float(k.overlap) == 0 and float(k.rate) > 0):
                self.start_contact(n, y)
        t_end = 50.0 * self.tau if wall else model.watch * self.tau
        leave = math.nan
        detached, t_det, reason = False, math.nan, "timeout" if wall else "watch"
        samples: list = []
        segments = 0
        last = None
        while t < t_end:
            segments += 1
            if segments > cfg.max_segments:
                raise NumericalError(
                    f"more than {cfg.max_segments} event restarts by t = {t:.6g} s: the modes "
                    f"switch without end (touching={self.touching}, slip={self.slip}, "
                    f"roll={self.roll})")
            events = self.make_events(y, last)
            sol = self.segment(t, t_end, y, events)
            if sol.status < 0:
                raise NumericalError(f"solve_ivp failed at t = {sol.t[-1]:.6g} s "
                                     f"({cfg.method}, rtol = {cfg.rtol:g}): {sol.message}")
            if not np.all(np.isfinite(sol.y)):
                raise NumericalError(f"non-finite state by t = {sol.t[-1]:.6g} s: diverged")
            if self.record:
                samples.append((sol.t[0], sol.t[-1], sol.sol, list(self.bonded)))
            t, y = float(sol.t[-1]), sol.y[:, -1].copy()
            if sol.status != 1:
                break
            fired = [(ev.tag, sol.t_events[i][0], sol.y_events[i][0])
                     for i, ev in enumerate(events) if len(sol.t_events[i])]
            tag, t, y = fired[0][0], float(fired[0][1]), fired[0][2].copy()
            if tag[0] == "boundary":
                ev = events[[e.tag for e in events].index(tag)]
                tag = (*tag, ev.direction)  # +1 crossed upwards, -1 downwards
            last = tag
            outcome = self.apply(tag, y)
            if outcome == "detached":
                detached, t_det, reason = True, t, "detached"
                break
            if outcome == "left" and math.isnan(leave):
                leave = t
                t_end = min(t_end, leave + model.watch * self.tau)
                reason = "watch"
        trajectory = self.trajectory(samples) if self.record else None
        return {"detached": detached, "detach_time": t_det, "end_time": t, "leave_time": leave,
                "reason": reason, "tau": self.tau, "nfev": self.nfev, "trajectory": trajectory}

    def trajectory(self, samples):
        model = self.model
        times, rows, bonded_at = [], [], []
        dt = self.tau / self.cfg.samples
        for t0, t1, dense, bonded in samples:
            ts = np.arange(t0, t1, dt) if t1 > t0 else np.array([t0])
            ts = np.append(ts, t1)
            for tt in ts:
                times.append(tt)
                rows.append(dense(tt) if dense is not None else None)
                bonded_at.append(bonded)
        rec = {k: [] for k in _KEYS}
        overlap = {c.label: [] for c in model.contacts}
        energy = {k: [] for k in ENERGY_KEYS}
        saved = list(self.bonded)
        for y, bonded in zip(rows, bonded_at):
            self.bonded = bonded
            st = self.unpack(y)
            info = [(kinematics(model, c, st), None, None, None) for c in model.contacts]
            for k in _KEYS:
                rec[k].append(np.asarray(st[k], float))
            for c, (kin, *_r) in zip(model.contacts, info):
                overlap[c.label].append(float(kin.overlap))
            e = mechanical_energy(model, st, info, bonded)
            e.update(damping=y[self.n_phys], tangential=y[self.n_phys + 1],
                     rolling=y[self.n_phys + 2])
            e["total"] = sum(e[k] for k in ENERGY_KEYS[:-1])
            for k in ENERGY_KEYS:
                energy[k].append(float(np.asarray(e[k])))
        self.bonded = saved
        return Trajectory.build(model, times, rec, overlap, energy)
