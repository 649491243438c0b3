"""What a run returns: its outcome and, on request, its trajectory. Results are data."""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

__all__ = ["RunResult", "Trajectory", "NumericalError", "STOP_REASONS"]

#: Why a run stopped: the API detached; the watch time after the carrier left the
#: wall (wall scene) or after the start (impulsive) ran out; or a safety cap of
#: 50 characteristic times was hit without the carrier leaving the wall.
STOP_REASONS = ("detached", "watch", "timeout")


class NumericalError(RuntimeError):
    """The integration failed (non-finite state, divergence); says when and why."""


@attrs.frozen
class Trajectory:
    """Time histories, each of shape (n_times, *batch[, n_bodies]).

    ``bodies`` names the last axis of the per-body arrays; ``overlap`` maps
    each contact label to its overlap history (m); ``relative_speed`` is the
    API's speed relative to the carrier centre (m/s); ``energy`` is the
    ledger (J): kinetic_translational, kinetic_rotational, elastic, cohesive,
    damping, tangential, rolling (dissipated work, >= 0 for the last three
    except the tangential spring's stored part) and total.
    """

    time: np.ndarray
    bodies: tuple[str, ...]
    x: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vz: np.ndarray
    omega: np.ndarray
    overlap: dict[str, np.ndarray]
    relative_speed: np.ndarray
    energy: dict[str, np.ndarray]

    @classmethod
    def build(cls, model, times, rec: dict, overlap: dict, energy: dict) -> Trajectory:
        """From lists of samples: ``rec`` per-body arrays by state key, ``overlap`` and
        ``energy`` by name."""
        arr = {k: np.asarray(a, dtype=float) for k, a in rec.items()}
        vx, vz = arr["vx"], arr["vz"]
        if model.scene.kind == "wall":  # API relative to the carrier
            rel = np.hypot(vx[..., 0] - vx[..., 1], vz[..., 0] - vz[..., 1])
        else:  # the carrier is fixed (or absent)
            rel = np.hypot(vx[..., 0], vz[..., 0])
        return cls(np.asarray(times, dtype=float), model.body_names, arr["x"], arr["z"], vx, vz,
                   arr["omega"], {k: np.asarray(a) for k, a in overlap.items()}, rel,
                   {k: np.asarray(a) for k, a in energy.items()})

    def columns(self, index: tuple = ()) -> dict[str, np.ndarray]:
        """Flat named columns for one batch element (``index`` into the batch shape)."""
        cols: dict[str, np.ndarray] = {"t": self.time}
        sel = (slice(None), *index)
        for name in ("x", "z", "vx", "vz", "omega"):
            arr = getattr(self, name)[sel]
            for b, body in enumerate(self.bodies):
                cols[f"{body}_{name}"] = arr[:, b]
        for label, arr in self.overlap.items():
            cols[f"overlap_{label}"] = arr[sel]
        cols["api_relative_speed"] = self.relative_speed[sel]
        for key, arr in self.energy.items():
            cols[f"energy_{key}"] = arr[sel]
        return cols

    def to_csv(self, path, index: tuple = ()) -> None:
        """Write one batch element's histories as CSV (SI units, header names the columns)."""
        cols = self.columns(index)
        data = np.column_stack([np.asarray(c, dtype=float) for c in cols.values()])
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.10g")


@attrs.frozen
class RunResult:
    """Outcome of a batch of runs (arrays of the batch shape)."""

    detached: np.ndarray
    detach_time: np.ndarray  # s, NaN where the API stayed
    end_time: np.ndarray  # s
    leave_time: np.ndarray  # s, when the carrier left the wall (NaN: impulsive / never)
    reason: np.ndarray  # one of STOP_REASONS per scene
    characteristic_time: np.ndarray  # tau of the stop rule (s)
    integrator: dict[str, Any]
    work: int  # steps (fixed step) or right-hand-side evaluations (event driven)
    trajectory: Trajectory | None = None
