"""Vectorised fixed-step integrator: velocity Verlet over a whole batch of scenes.

Each step (LAMMPS/LIGGGHTS order): half kick v += a dt/2; drift x += v dt;
forces at the new positions with the half-step velocities, the tangential
spring advanced by v_t dt and rescaled to the Coulomb limit on slip; half kick
v += a dt/2. JKR's "bonded" flag is updated after the forces. The paper's
time step, 6e-7 s, is the default.

CDT's sign discontinuity (Eq. 6): an explicit step with the bare sign
function overshoots zero relative rotation every step and chatters, pumping
spurious "dissipation" into the ledger. ``cdt`` chooses the treatment:

``"stick"`` (default)
    stick detection: each step the rolling torque is the one that brings the
    relative angular velocity to zero at the next evaluation, given every
    other torque, clamped to CDT's limit mu_r R* |F_cap|. A contact whose
    driving torque is below the limit therefore stays locked exactly, and one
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

import math
import warnings

import attrs
import numpy as np

from .. import _validate as v
from ..forces import NO_CONTACT, evaluate, law_rolling_torque
from ..forces3d import dot, evaluate3d, stacked, unstacked
from ..ledger import ENERGY_KEYS, dissipation_pairs, mechanical_energy, trapezoid_work
from ..scene import Model
from ..stability import StabilityWarning, stability
from .result import NumericalError, RunResult, Trajectory
from .scalar import run_scalar, supports

__all__ = ["FixedStep", "PAPER_TIME_STEP"]

PAPER_TIME_STEP = 6.0e-7  # s, Sec. 3.1


#: dt = "auto": the paper's step where it is converged, else this share of the limit.
AUTO_FRACTION = 0.6


def _time_step(value):
    return value if isinstance(value, str) else v.as_float(value)


def _time_step_ok(instance, attribute, value):
    if isinstance(value, str):
        if value != "auto":
            raise ValueError(f"dt must be a time in s (> 0) or 'auto', got {value!r}")
        return
    v.positive(instance, attribute, value)


def _elements(indices) -> str:
    """' in batch element(s) [...]' for a batch, '' for a single scene."""
    rows = np.asarray(indices)
    if rows.ndim < 2 or rows.shape[1] == 0:
        return ""
    return f" in batch element(s) {rows[:5].tolist()}"


def _record_every(instance, attribute, value):
    if value is not None and (not isinstance(value, int) or value < 1):
        raise ValueError(f"record_every must be a whole number >= 1 or None, got {value!r}")


@attrs.frozen
class FixedStep:
    """Velocity Verlet with a fixed time step ``dt`` (s), batched.

    ``record_every`` (steps) keeps a trajectory; ``max_steps`` bounds a run.
    A single, unrecorded planar scene runs on plain Python floats
    (:mod:`granucoh.integrators.scalar`, ~10x faster at batch size 1) unless
    ``scalar=False``; the result's ``integrator["path"]`` says which ran.
    ``dt="auto"`` takes min(6e-7 s, 0.6 x the scene's stability limit): the
    work-precision study (benchmarks/) shows the paper's step converged wherever
    it is inside the limit, and 0.6 of the limit converged where it is not.
    A ``dt`` above the scene's stability limit (:func:`granucoh.stability.stability`)
    gives a :class:`~granucoh.stability.StabilityWarning` (``on_unstable="warn"``,
    default), a ``ValueError`` (``"raise"``) or nothing (``"ignore"``): above the
    limit the Coulomb cap keeps the unstable tangential mode bounded, so results
    can be wrong without any sign of divergence.
    """

    dt: float | str = attrs.field(default=PAPER_TIME_STEP, converter=_time_step,
                                  validator=_time_step_ok)
    record_every: int | None = attrs.field(default=None, validator=_record_every)
    max_steps: int = attrs.field(default=5_000_000)
    cdt: str = attrs.field(default="stick", validator=v.one_of("stick", "limiter", "bare"))
    on_unstable: str = attrs.field(default="warn", validator=v.one_of("warn", "raise", "ignore"))
    scalar: bool = attrs.field(default=True, validator=attrs.validators.instance_of(bool))

    name = "verlet"

    def settings(self) -> dict:
        return {"integrator": self.name, "dt": self.dt, "cdt": self.cdt}

    def time_step(self, model: Model) -> tuple[float, float]:
        """(dt, critical time step) for ``model``; warns or raises if dt exceeds the limit."""
        report = stability(model)
        limit = report.critical_time_step
        dt = min(PAPER_TIME_STEP, AUTO_FRACTION * limit) if self.dt == "auto" else self.dt
        if dt > limit and self.on_unstable != "ignore":
            message = (report.describe(dt) + f"; use dt <= {limit:.3g} s or dt='auto' "
                       "(results above the limit can be wrong without diverging)")
            if self.on_unstable == "raise":
                raise ValueError(message)
            warnings.warn(message, StabilityWarning, stacklevel=3)
        return dt, limit

    def run(self, model: Model, record: bool | None = None) -> RunResult:
        dt, limit = self.time_step(model)
        record = self.record_every is not None if record is None else record
        used = {**self.settings(), "dt": dt, "dt_setting": self.dt, "critical_time_step": limit}
        shape = model.batch_shape
        single = model if shape == () else (
            model.scene.element((0,) * len(shape)).model() if math.prod(shape) == 1 else None)
        if self.scalar and single is not None and supports(single, record, self.cdt):
            out = run_scalar(single, dt, self.max_steps)  # one scene: plain floats
            used["path"] = "scalar"
            arrays = [np.full(shape, value) for value in out[:6]]
            return RunResult(*arrays, used, out[6])
        used["path"] = "batched"
        every = self.record_every or 1
        st = {k: a.copy() for k, a in model.initial_state().items()}
        contacts = model.contacts
        planar = model.planar
        evaluate_all = evaluate if planar else evaluate3d
        zero_spring = (lambda: np.zeros(shape)) if planar else (lambda: tuple(np.zeros(shape)
                                                                              for _ in range(3)))
        springs = [zero_spring() for _ in contacts]
        relaxed = zero_spring()  # shared: springs are replaced, never changed in place
        bonded = [np.full(shape, c.detachment) for c in contacts]
        new_springs = list(springs)
        spring_dt = [0.0]

        def tangential3d(n, c, k, nf):
            # carry the spring into the current tangent plane, keeping its length (LIGGGHTS)
            xi = springs[n]
            along = dot(xi, k.normal)
            proj = tuple(a - along * b for a, b in zip(xi, k.normal))
            size, psize = np.sqrt(dot(xi, xi)), np.sqrt(dot(proj, proj))
            scale = np.where(psize > 0, size / np.where(psize > 0, psize, 1.0), 0.0)
            trial = tuple(np.where(nf.touching, p * scale + v * spring_dt[0], 0.0)
                          for p, v in zip(proj, k.sliding_velocity))
            ft, new, _ = c.contact.tangential_force(
                k.overlap, stacked(trial), stacked(k.sliding_velocity), c.pair,
                c.pair.restitution, c.pair.static_friction, nf.cap, vector=True,
                damped=c.damping)
            new_springs[n] = tuple(np.where(nf.touching, a, 0.0) for a in unstacked(new))
            return tuple(np.where(nf.touching, a, 0.0) for a in unstacked(ft))

        def tangential(n, c, k, nf):
            if not planar:
                return tangential3d(n, c, k, nf)
            trial = springs[n] + k.sliding_velocity * spring_dt[0]
            everyone = bool(nf.touching.all())
            if not everyone:
                trial = np.where(nf.touching, trial, 0.0)
            ft, new, _ = c.contact.tangential_force(
                k.overlap, trial, k.sliding_velocity, c.pair, c.pair.restitution,
                c.pair.static_friction, nf.cap, damped=c.damping)
            if everyone:
                new_springs[n] = new
                return ft
            new_springs[n] = np.where(nf.touching, new, 0.0)
            return np.where(nf.touching, ft, 0.0)

        inv_inertia = 1.0 / model.inertia_array
        treated = [n for n, c in enumerate(contacts) if c.rolling is not None and self.cdt != "bare"
                   and getattr(c.rolling, "sign_discontinuous", False)]

        def inverse_inertia(c):
            return inv_inertia[c.first] + (inv_inertia[c.second] if c.second >= 0 else 0.0)

        spin_keys = [a for _, a in model.kicks if a.startswith("alpha")]
        inertia_eff = {n: 1.0 / inverse_inertia(contacts[n]) for n in treated}

        def components(w):
            return (w,) if planar else w

        if not planar and any(c.rolling_history for c in contacts):
            raise ValueError("spring-type rolling laws run in planar scenes only (planar=True)")
        rsprings = [zero_spring() for _ in contacts]  # spring torque of spring-type rolling laws
        new_rsprings = list(rsprings)
        rolling_inertia = {n: model.rolling_inertia(c) for n, c in enumerate(contacts)
                           if c.rolling_history}

        def rolling_spring(n, c, k, nf):
            """Elastic-plastic rolling spring with dashpot (spring-type laws, e.g. EPSD)."""
            law, mu_r = c.rolling, c.pair.rolling_friction
            k_r = law.rolling_stiffness(c.contact.normal_stiffness(k.overlap, c.pair), c.pair, mu_r)
            limit = law.mobilisation_limit(nf.cap, c.pair, mu_r)
            trial = rsprings[n] - k_r * k.relative_omega * spring_dt[0]
            plastic = np.abs(trial) > limit
            m_k = np.clip(trial, -limit, limit)
            c_r = law.damping_coefficient(k_r, rolling_inertia[n])
            new_rsprings[n] = np.where(nf.touching, m_k, 0.0)
            return m_k - np.where(plastic, 0.0, c_r * k.relative_omega)

        def rolling(n, c, k, nf):
            if c.rolling_history:
                return rolling_spring(n, c, k, nf)
            if n not in treated:
                if planar:
                    return law_rolling_torque(n, c, k, nf)
                return unstacked(c.rolling.torque(stacked(k.relative_omega), nf.cap, c.pair,
                                                  c.pair.rolling_friction, vector=True))
            if self.cdt == "stick":  # added after the other torques are known, in forces()
                return 0.0 if planar else (0.0, 0.0, 0.0)
            # limiter: at most the torque that stops omega_rel within this step
            w = components(k.relative_omega)
            size = np.sqrt(sum(a * a for a in w))
            t_max = c.rolling.torque_magnitude(nf.cap, c.pair, c.pair.rolling_friction)
            mag = np.minimum(t_max, size / (inverse_inertia(c) * dt))
            out = tuple(-mag * a / np.where(size > 0, size, 1.0) for a in w)
            return out[0] if planar else out

        def forces():
            acc, info = evaluate_all(model, st, tangential, bonded, rolling)
            if self.cdt != "stick" or not treated:
                return acc, info
            if planar:  # the hot path: one component; every torque from the pre-CDT alpha
                alpha = acc["alpha"]
                torques = []
                for n in treated:
                    c = contacts[n]
                    k, nf, ft, _ = info[n]
                    t_max = c.rolling.torque_magnitude(nf.cap, c.pair, c.pair.rolling_friction)
                    drive = alpha[c.first] - (alpha[c.second] if c.second >= 0 else 0.0)
                    need = -(k.relative_omega / dt + drive) * inertia_eff[n]
                    tr = np.where(nf.touching, np.clip(need, -t_max, t_max), 0.0)
                    torques.append((c, tr))
                    info[n] = (k, nf, ft, tr)
                for c, tr in torques:
                    alpha[c.first] += tr * inv_inertia[c.first]
                    if c.second >= 0:
                        alpha[c.second] -= tr * inv_inertia[c.second]
                return acc, info
            alphas = {a: acc[a].copy() for a in spin_keys}
            for n in treated:
                c = contacts[n]
                k, nf, ft, _ = info[n]
                t_max = c.rolling.torque_magnitude(nf.cap, c.pair, c.pair.rolling_friction)
                w = components(k.relative_omega)
                need = []
                for a, w_a in zip(spin_keys, w):
                    drive = acc[a][c.first] - (acc[a][c.second] if c.second >= 0 else 0.0)
                    need.append(-(w_a / dt + drive) * inertia_eff[n])
                size = np.sqrt(sum(x * x for x in need))
                shrink = np.minimum(1.0, t_max / np.maximum(size, 1e-300))  # clamp to CDT's limit
                tr = tuple(np.where(nf.touching, x * shrink, 0.0) for x in need)
                for a, t_a in zip(spin_keys, tr):
                    alphas[a][c.first] += t_a * inv_inertia[c.first]
                    if c.second >= 0:
                        alphas[a][c.second] -= t_a * inv_inertia[c.second]
                info[n] = (k, nf, ft, tr)
            acc.update(alphas)
            return acc, info

        acc, info = forces()
        spring_dt[0] = dt
        tau = np.broadcast_to(model.characteristic_time(), shape).astype(float)
        wall = model.scene.kind == "wall"
        t_stop = np.full(shape, np.inf) if wall else model.watch * tau
        t_cap = 50.0 * tau if wall else t_stop
        detached = np.zeros(shape, bool)
        done = np.zeros(shape, bool)
        t_det = np.full(shape, np.nan)
        leave = np.full(shape, np.nan)
        end = np.full(shape, np.nan)
        reason = np.full(shape, "", dtype=object)
        i_det = model.detachment_index
        c0 = contacts[i_det] if i_det is not None else None
        d_break = c0.break_overlap() if c0 is not None else 0.0
        prev0 = info[i_det][0].overlap if c0 is not None else None
        prev_cw = info[1][0].overlap if wall else None

        rec: dict[str, list] = {k: [] for k in ("t", "x", "z", "vx", "vz", "omega")}
        rec_overlap = {c.label: [] for c in contacts}
        rec_energy = {k: [] for k in ENERGY_KEYS}
        work = {"damping": np.zeros(shape), "tangential": np.zeros(shape),
                "rolling": np.zeros(shape)}
        ledger = record

        def store(t):
            rec["t"].append(t)
            for key in ("x", "z", "vx", "vz", "omega"):  # stored (*batch, n_bodies)
                src = st[key if planar or key != "omega" else "wy"]
                rec[key].append(np.moveaxis(src, 0, -1).copy())
            for c, (k, *_r) in zip(contacts, info):
                rec_overlap[c.label].append(np.broadcast_to(k.overlap, shape).copy())
            e = mechanical_energy(model, st, info, bonded)
            e.update({k: w.copy() for k, w in work.items()})
            e["total"] = sum(e[k] for k in ENERGY_KEYS[:-1])
            for key in ENERGY_KEYS:
                rec_energy[key].append(np.broadcast_to(e[key], shape).copy())

        t = 0.0
        steps = 0
        last_pairs = dissipation_pairs(info)
        # Without damping, friction or rolling resistance the mechanical energy is
        # conserved: growth beyond half its scale means the integration is unstable.
        conservative = not any(c.damping or c.friction or c.rolling is not None
                               for c in contacts)
        if conservative:
            e0 = mechanical_energy(model, st, info, bonded)
            e0_total = sum(e0.values())
            e_scale = sum(np.abs(a) for a in e0.values())
        if record:
            store(t)
        while not done.all():
            if steps >= self.max_steps:
                raise NumericalError(
                    f"fixed-step run exceeded max_steps={self.max_steps} at t = {t:.6g} s "
                    f"(dt = {dt:g} s); raise max_steps or check the stop rule")
            for key, a in model.kicks:
                st[key] += 0.5 * dt * acc[a]
            for key, vel in model.drifts:
                st[key] += dt * st[vel]
            t += dt
            steps += 1
            acc, info = forces()
            springs[:] = [relaxed if info[n][1] is NO_CONTACT else new_springs[n]
                          for n in range(len(contacts))]
            if rolling_inertia:
                rsprings[:] = [relaxed if info[n][1] is NO_CONTACT else new_rsprings[n]
                               for n in range(len(contacts))]
            for key, a in model.kicks:
                st[key] += 0.5 * dt * acc[a]
            if ledger:
                pairs = dissipation_pairs(info)
                for key, w in trapezoid_work(last_pairs, pairs, dt).items():
                    work[key] += w
                last_pairs = pairs
            for n, c in enumerate(contacts):
                if c.hysteresis:
                    d = info[n][0].overlap
                    bonded[n] = np.where(bonded[n], d >= c.break_overlap(), d >= 0.0)
            if not (np.isfinite(st["z"]).all() and np.isfinite(st["vz"]).all()):
                bad = np.argwhere(~np.isfinite(st["z"]) | ~np.isfinite(st["vz"]))[:, 1:]
                raise NumericalError(
                    f"non-finite state at t = {t:.6g} s (step {steps}, dt = {dt:g} s)"
                    f"{_elements(bad)}: the integration diverged")
            was_done = done.copy()
            # detachment: the API–carrier contact breaks
            if c0 is not None:
                d0 = info[i_det][0].overlap
                broken = ~bonded[i_det] if c0.hysteresis else d0 < d_break
                new = broken & ~detached & ~done
                if new.any():
                    frac = np.clip((prev0 - d_break) / np.where(prev0 != d0, prev0 - d0, 1.0),
                                   0, 1)
                    t_det = np.where(new, t - dt + frac * dt, t_det)
                    detached |= new
                    reason = np.where(new, "detached", reason)
                    end = np.where(new, t, end)
                    done |= new
                prev0 = d0
            if wall:
                d_cw = info[1][0].overlap
                left = (d_cw <= 0.0) & (prev_cw > 0.0) & np.isnan(leave)
                if left.any():
                    frac = prev_cw / np.where(prev_cw != d_cw, prev_cw - d_cw, 1.0)
                    leave = np.where(left, t - dt + frac * dt, leave)
                    t_stop = np.where(left, leave + model.watch * tau, t_stop)
                prev_cw = d_cw
            if conservative and (steps % 64 == 0 or (done & ~was_done).any()):
                e_now = sum(mechanical_energy(model, st, info, bonded).values())
                grown = np.abs(e_now - e0_total) > 0.5 * e_scale
                if np.any(grown & ~was_done):
                    where = _elements(np.argwhere(np.broadcast_to(grown & ~was_done, shape)))
                    raise NumericalError(
                        f"energy of an undamped, frictionless run changed by more than half its "
                        f"scale by t = {t:.6g} s (step {steps}){where}: the integration is "
                        "unstable; " + stability(model).describe(dt))
            for cond, why in ((t >= t_stop, "watch"), (t >= t_cap, "timeout")):
                new = cond & ~done
                if new.any():
                    reason = np.where(new, why, reason)
                    end = np.where(new, t, end)
                    done |= new
            if record and steps % every == 0:
                store(t)
        if record and rec["t"][-1] != t:
            store(t)
        trajectory = None
        if record:
            trajectory = Trajectory.build(model, rec.pop("t"), rec, rec_overlap, rec_energy)
        return RunResult(detached, t_det, end, leave, reason.astype(str), tau, used, steps,
                         trajectory)


