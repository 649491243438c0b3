"""Figures: time histories in the manner of the paper's Figs. 4–5, and the paper's charts.

matplotlib with the non-interactive Agg backend; every function writes a PNG
and returns its path.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plot_histories", "plot_fig4", "plot_fig5", "plot_fig8", "plot_fig9"]


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _finish_single(fig, ax, path, which="major", fontsize=None):
    ax.grid(alpha=0.3, which=which)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=fontsize)
    return _save(fig, path)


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
    system = model.system
    # the detaching contact (the API's bond; the sphere's wall contact), and the carrier's or
    # the sphere's contact with the wall, shaded where it touches
    bond = model.detaching_contact
    body = system.bodies[bond.first].name
    wall = next((c.label for c in system.contacts if system.bodies[c.second].kind == "plane"
                 and c.first != bond.first), None)
    for ax in axes.flat:
        if wall:
            for a, b in _contact_spans(t, traj.overlap[wall][sel]):
                ax.axvspan(a, b, color="0.9", zorder=0)
        ax.grid(alpha=0.3)
    for b, name in enumerate(traj.bodies):
        ax_v.plot(t, traj.vz[sel][:, b] / v0, label=name)
    ax_v.set_ylabel("vertical velocity / v0")
    ax_v.legend()
    ax_d.plot(t, traj.overlap[bond.label][sel] * 1e9, color="C1")
    ax_d.set_ylabel(f"{bond.label} overlap (nm)")
    ax_w.plot(t, traj.omega[sel][:, traj.bodies.index(body)], color="C1")
    ax_w.set_ylabel(f"{body} angular velocity (rad/s)")
    other = system.bodies[bond.second]
    ax_r.plot(t, traj.relative_speed[sel] / v0, color="C1")
    ax_r.set_ylabel(f"{body} speed" + ("" if other.fixed else f" relative to {other.name}")
                    + " / v0")
    for ax in (ax_w, ax_r):
        ax.set_xlabel("t / tau" + (f" ({wall} contact time)" if wall else ""))
    s = model.scene
    from .. import scenes

    words = scenes.searched(s) or {}
    outcome = (words.get("happened", "detached") if bool(np.asarray(result.detached)[index])
               else words.get("not_happened", "stays attached"))
    law, body = s.cohesion.name, words.get("body", "API")
    if s.layout is not None:  # the bodies scene: its first detaching bond's law and body
        from ..scenes.bodies import summary

        info = summary(s)
        law, body = info["law"], info["body"] or body
    fig.suptitle(f"{s.kind} scene, {law}, rolling {s.rolling.name}, "
                 f"v0 = {v0:g} m/s: {body} {outcome}")
    return _save(fig, path)


def plot_fig8(data: dict, path):
    """Fig. 8: DEM escape velocity (impulsive scene) against Eq. 24, log scale."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    ax.semilogy(data["curve_theta_deg"], data["curve_eq24"], "-", color="C0",
                label="analytical, Eq. 24")
    ax.semilogy(data["theta_deg"], data["dem"], "o", color="C3", mfc="none", ms=8,
                label="DEM, impulsive scene")
    ax.set_xlabel("API angle theta (deg): 0 equator, 90 south pole")
    ax.set_ylabel("escape velocity (m/s)")
    ax.set_title(f"Fig. 8: SJKR, Bo = {data['bond']:g}, rolling {data['rolling']}")
    return _finish_single(fig, ax, path, which="both")


def plot_fig9(data: dict, path):
    """Fig. 9: escape velocity against Bond number: Eq. 20, our DEM, the paper's DEM."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    bo = np.asarray(data["bond"])
    ax.plot(bo, data["eq20"], "-", color="0.3", label="analytical, Eq. 20 (equator)")
    ax.plot(bo, data["cdt"], "o-", color="C3", ms=4, label="DEM wall scene, RF (ours)")
    ax.plot(bo, data["none"], "s-", color="C0", ms=4, label="DEM wall scene, no RF (ours)")
    pb = np.asarray(data["paper_bond"])
    for key, marker, color, name in (("cdt", "^", "C3", "paper, RF"),
                                     ("none", "v", "C0", "paper, no RF")):
        vals = np.array([np.nan if x is None else x for x in data["paper"][key]], float)
        ax.plot(pb, vals, marker, color=color, mfc="none", ms=9, ls="none", label=name)
    ax.set_xlabel("Bond number Bo")
    ax.set_ylabel("escape velocity (m/s)")
    ax.set_title("Fig. 9: SJKR, API at the equator")
    return _finish_single(fig, ax, path, fontsize=8)


def plot_fig4(runs: dict, path):
    """Fig. 4: dimensionless vertical velocities of carrier and API against t / tau_c."""
    fig, axes = plt.subplots(1, len(runs), figsize=(4.0 * len(runs), 3.8), sharey=True)
    for ax, (label, (res, model)) in zip(np.atleast_1d(axes), runs.items()):
        tr, tau = res.trajectory, float(res.characteristic_time)
        v0 = float(model.scene.v0)
        t = tr.time / tau
        for a, b in _contact_spans(t, tr.overlap["carrier-wall"]):
            ax.axvspan(a, b, color="0.9", zorder=0)
        ax.plot(t, tr.vz[:, 1] / v0, color="0.3", label="carrier")
        ax.plot(t, tr.vz[:, 0] / v0, color="C3", label="API")
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("t / tau_c")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("vertical velocity / v0")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle("Fig. 4: SJKR, Bo = 33,520 (shaded: carrier–wall contact)")
    return _save(fig, path)


def plot_fig5(runs: dict, path):
    """Fig. 5: overlap, API angular velocity and relative speed, with and without RF."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for label, (res, model) in runs.items():
        tr, tau = res.trajectory, float(res.characteristic_time)
        t = tr.time / tau
        v0 = float(model.scene.v0)
        axes[0].plot(t, tr.overlap["api-carrier"] * 1e9, label=label)
        axes[1].plot(t, tr.omega[:, 0], label=label)
        axes[2].plot(t, tr.relative_speed / v0, label=label)
    axes[0].set_ylabel("API–carrier overlap (nm)")
    axes[1].set_ylabel("API angular velocity (rad/s)")
    axes[2].set_ylabel("API speed relative to carrier / v0")
    axes[2].axhline(10 / 7, color="0.5", ls=":", label="10/7 (Appendix A)")
    for ax in axes:
        ax.set_xlabel("t / tau_c")
        ax.grid(alpha=0.3)
    axes[2].legend(fontsize=8)
    fig.suptitle("Fig. 5: SJKR, Bo = 33,520, API stays attached")
    return _save(fig, path)
