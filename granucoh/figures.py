"""Figures: time histories in the manner of the paper's Figs. 4–5, and the paper's charts.

matplotlib with the non-interactive Agg backend; every function writes a PNG
and returns its path.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_histories"]


def _contact_spans(t, overlap):
    """(start, end) time intervals where overlap > 0."""
    on = overlap > 0
    spans, start = [], None
    for ti, o in zip(t, on):
        if o and start is None:
            start = ti
        elif not o and start is not None:
            spans.append((start, ti))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


def plot_histories(result, model, path, index: tuple = ()):
    """Figs. 4–5: velocities, overlap, API angular velocity and API–carrier relative speed.

    Time is in units of the scene's characteristic time tau (the carrier–wall
    contact duration in the wall scene), velocities in units of v0; the shaded
    band is carrier–wall contact.
    """
    traj = result.trajectory
    tau = float(np.asarray(result.characteristic_time)[index])
    v0 = float(np.broadcast_to(model.scene.v0, model.batch_shape)[index])
    sel = (slice(None), *index)
    t = traj.time / tau
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    (ax_v, ax_d), (ax_w, ax_r) = axes
    wall = "carrier-wall" in traj.overlap
    for ax in axes.flat:
        if wall:
            for a, b in _contact_spans(t, traj.overlap["carrier-wall"][sel]):
                ax.axvspan(a, b, color="0.9", zorder=0)
        ax.grid(alpha=0.3)
    for b, name in enumerate(traj.bodies):
        ax_v.plot(t, traj.vz[sel][:, b] / v0, label=name)
    ax_v.set_ylabel("vertical velocity / v0")
    ax_v.legend()
    ax_d.plot(t, traj.overlap["api-carrier"][sel] * 1e9, color="C1")
    ax_d.set_ylabel("API–carrier overlap (nm)")
    ax_w.plot(t, traj.omega[sel][:, 0], color="C1")
    ax_w.set_ylabel("API angular velocity (rad/s)")
    ax_r.plot(t, traj.relative_speed[sel] / v0, color="C1")
    ax_r.set_ylabel("API speed relative to carrier / v0")
    for ax in (ax_w, ax_r):
        ax.set_xlabel("t / tau" + (" (carrier–wall contact time)" if wall else ""))
    s = model.scene
    outcome = "detached" if bool(np.asarray(result.detached)[index]) else "stays attached"
    fig.suptitle(f"{s.kind} scene, {s.cohesion.name}, rolling {s.rolling.name}, "
                 f"v0 = {v0:g} m/s: API {outcome}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
