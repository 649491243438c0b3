"""What a run returns: its outcome and, on request, its trajectory. Results are data."""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from ..core.errors import NumericalError

__all__ = ["RunResult", "Trajectory", "NumericalError", "STOP_REASONS"]

#: Why a run stopped: the API detached; the watch time after the carrier left the
#: wall (wall scene) or after the start (impulsive) ran out; or a safety cap of
#: 50 characteristic times was hit without the carrier leaving the wall.
STOP_REASONS = ("detached", "watch", "timeout", "time")


@attrs.frozen
class Trajectory:
    """Time histories, each of shape ``(n_times, *batch[, n_bodies[, 3]])``.

    ``position``, ``velocity`` and ``angular_velocity`` have three components
    on the last axis (x, y, z; a planar scene has y = 0 and spins about y);
    ``x``, ``z``, ``vx``, ``vz`` and ``omega`` (the y spin) are those
    components. ``bodies`` names the body axis; ``overlap`` maps each contact
    label to its overlap history (m); ``relative_speed`` is the API's speed
    relative to the carrier centre (m/s); ``energy`` is the ledger (J):
    kinetic_translational, kinetic_rotational, elastic, cohesive, damping,
    tangential, rolling (dissipated work, >= 0 for the last three except the
    tangential spring's stored part) and total. ``normal_force`` maps each contact
    label to its normal force (N, repulsive > 0, damping and cohesion included; 0
    where the bodies are apart) and ``force`` to the whole contact force on the
    contact's first body (N, ``(n_times, *batch, 3)``), the rolling torque aside.

    Examples
    --------
    >>> from granucoh import FixedStep, Scene
    >>> run = FixedStep(record_every=100).run(
    ...     Scene.paper("wall", "sjkr", 500.0, v0=0.16).model(), record=True)
    >>> run.trajectory.bodies, run.trajectory.position.shape[-1]
    (('api', 'carrier'), 3)
    """

    time: np.ndarray
    bodies: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    overlap: dict[str, np.ndarray]
    relative_speed: np.ndarray
    energy: dict[str, np.ndarray]
    normal_force: dict[str, np.ndarray] = attrs.field(factory=dict)
    force: dict[str, np.ndarray] = attrs.field(factory=dict)

    @property
    def x(self):
        return self.position[..., 0]

    @property
    def y(self):
        return self.position[..., 1]

    @property
    def z(self):
        return self.position[..., 2]

    @property
    def vx(self):
        return self.velocity[..., 0]

    @property
    def vy(self):
        return self.velocity[..., 1]

    @property
    def vz(self):
        return self.velocity[..., 2]

    @property
    def omega(self):
        """The spin about y (rad/s): the planar scenes' one rotation."""
        return self.angular_velocity[..., 1]

    @classmethod
    def build(cls, bodies, times, position, velocity, spin, overlap: dict, energy: dict,
              relative=(0, None), normal_force=None, force=None) -> Trajectory:
        """From lists of samples of (*batch, n_bodies, 3) arrays and per-name lists;
        ``relative`` = (body, other or None): whose relative speed to report (the scene's
        detaching body and the one it leaves)."""
        pos, vel, spn = (np.asarray(a, dtype=float) for a in (position, velocity, spin))
        a, c = relative
        rel = np.linalg.norm(vel[..., a, :] - (vel[..., c, :] if c is not None else 0.0),
                             axis=-1)
        return cls(np.asarray(times, dtype=float), tuple(bodies), pos, vel, spn,
                   {k: np.asarray(a) for k, a in overlap.items()}, rel,
                   {k: np.asarray(a) for k, a in energy.items()},
                   {k: np.asarray(a) for k, a in (normal_force or {}).items()},
                   {k: np.asarray(a) for k, a in (force or {}).items()})

    def columns(self, index: tuple = ()) -> dict[str, np.ndarray]:
        """Flat named columns for one batch element (``index`` into the batch shape)."""
        cols: dict[str, np.ndarray] = {"t": self.time}
        sel = (slice(None), *index)
        spatial = bool(np.any(self.y[sel] != 0) or np.any(self.vy[sel] != 0) or np.any(
            self.angular_velocity[sel][..., [0, 2]] != 0))
        names = (("x", "z", "vx", "vz", "omega") if not spatial else
                 ("x", "y", "z", "vx", "vy", "vz", "wx", "omega", "wz"))
        for name in names:
            arr = self._component(name)[sel]
            for b, body in enumerate(self.bodies):
                cols[f"{body}_{'wy' if spatial and name == 'omega' else name}"] = arr[:, b]
        for label, arr in self.overlap.items():
            cols[f"overlap_{label}"] = arr[sel]
        for label, arr in self.normal_force.items():
            cols[f"normal_force_{label}"] = arr[sel]
        cols["api_relative_speed"] = self.relative_speed[sel]
        for key, arr in self.energy.items():
            cols[f"energy_{key}"] = arr[sel]
        return cols

    def _component(self, name):
        if name in ("wx", "wz"):
            return self.angular_velocity[..., 0 if name == "wx" else 2]
        return getattr(self, name)

    def to_dict(self, index: tuple = ()) -> dict:
        """One batch element's columns as plain lists (JSON-ready)."""
        from ..core.results import plain

        return {k: plain(np.asarray(v)) for k, v in self.columns(index).items()}

    def to_pandas(self, index: tuple = ()):
        """One batch element's histories as a DataFrame, one row per sample (SI units)."""
        from ..core.results import dataframe

        return dataframe(self.columns(index))

    def __repr__(self) -> str:
        return (f"Trajectory({self.time.size} samples, t = {self.time[0]:.3g}-"
                f"{self.time[-1]:.3g} s, bodies {', '.join(self.bodies)}, contacts "
                f"{', '.join(self.overlap)}, batch {self.position.shape[1:-2] or '()'})")

    def _repr_html_(self) -> str:
        from ..core.results import html_table

        return html_table(repr(self), {"columns": ", ".join(self.columns())})

    def to_csv(self, path, index: tuple = ()) -> None:
        """Write one batch element's histories as CSV (SI units, header names the columns)."""
        cols = self.columns(index)
        data = np.column_stack([np.asarray(c, dtype=float) for c in cols.values()])
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.10g")


@attrs.frozen
class RunResult:
    """Outcome of a batch of runs (arrays of the batch shape).

    Examples
    --------
    >>> from granucoh import FixedStep, Scene
    >>> run = FixedStep().run(Scene.paper("wall", "sjkr", 500.0, v0=0.15).model())
    >>> bool(run.detached), str(run.reason)  # below v_e: the API rides out the watch time
    (False, 'watch')
    """

    detached: np.ndarray
    detach_time: np.ndarray  # s, NaN where the API stayed
    end_time: np.ndarray  # s
    leave_time: np.ndarray  # s, when the watched contact ended (NaN: none / never)
    reason: np.ndarray  # one of STOP_REASONS per scene
    characteristic_time: np.ndarray  # tau of the stop rule (s)
    integrator: dict[str, Any]
    work: int  # steps (fixed step) or right-hand-side evaluations (event driven)
    trajectory: Trajectory | None = None
    #: per bond (a contact that keeps a bond flag), by role: whether it broke during the
    #: run and when it first did (s, NaN: never), arrays of the batch shape, on every path;
    #: None where a run has no record of them
    bonds: dict[str, dict[str, np.ndarray]] | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain Python, JSON-ready: the outcome per member, the settings and the work (the
        trajectory, if any, by :meth:`Trajectory.to_dict`)."""
        from ..core.results import plain

        out = {"detached": self.detached, "detach_time": self.detach_time,
               "end_time": self.end_time, "leave_time": self.leave_time,
               "reason": self.reason, "characteristic_time": self.characteristic_time,
               "integrator": self.integrator, "work": self.work}
        if self.bonds is not None:
            out["bonds"] = self.bonds
        return plain(out)

    @property
    def broken(self):
        """How many of the bonds broke during the run, per member (None: not reported)."""
        if self.bonds is None:
            return None
        return sum((np.asarray(b["broken"], dtype=int) for b in self.bonds.values()),
                   np.zeros(np.shape(self.detached), dtype=int))

    def to_pandas(self):
        """One row per batch member: detached, detach/end/leave time (s), reason, tau."""
        from ..core.results import batch_columns, dataframe

        d = {k: getattr(self, k) for k in ("detached", "detach_time", "end_time", "leave_time",
                                           "reason", "characteristic_time")}
        return dataframe(batch_columns(d, np.shape(self.detached)))

    def __repr__(self) -> str:
        det = np.asarray(self.detached)
        what = (("detached at t = %.4g s" % float(self.detach_time) if bool(det) else
                 "stayed attached") if det.ndim == 0 else
                f"{int(det.sum())} of {det.size} detached")
        rec = ", recorded" if self.trajectory is not None else ""
        return (f"RunResult({what}; {self.integrator.get('integrator', '?')}, "
                f"{self.work} steps or evaluations{rec})")

    def _repr_html_(self) -> str:
        from ..core.results import html_table

        return html_table(repr(self), self.to_dict())
