"""A run as an animation: the bodies to scale, a zoom on the API–carrier contact, and the
overlap and relative speed beside them.

``.mp4`` is written with ffmpeg where matplotlib finds it, ``.gif`` with Pillow
(which matplotlib itself needs, so it is always there). Frames are evenly spaced
in time (:func:`granucoh.paraview.frame_indices`). Three panels, all in the x–z
plane (a 3-D run is shown projected onto it):

* the scene to scale: carrier, API and the wall z = 0;
* a window of six API radii around the API–carrier contact point, following it,
  with the contact line drawn: the overlap itself (nanometres on micrometres) is
  too small to see at any scale that shows the spheres, so
* the API–carrier overlap (nm) and the API's speed relative to the carrier
  (m/s) against time, with the current time marked.
"""

from __future__ import annotations

import os
import shutil

import numpy as np

__all__ = ["SUFFIXES", "animate", "check_target"]

SUFFIXES = (".gif", ".mp4")
FPS = 20


def check_target(path) -> str:
    """The writer for ``path`` ("pillow" or "ffmpeg"), or a ValueError saying why not."""
    suffix = os.path.splitext(str(path))[1].lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"--animate {str(path)!r}: the file name must end in .gif or .mp4")
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise ValueError(f"--animate {str(path)!r}: an .mp4 needs ffmpeg, which is not on "
                             "this machine; write a .gif instead (Pillow)")
        return "ffmpeg"
    return "pillow"


def _frame_data(result, model):
    """Per sample: API and carrier centres (x, z), the carrier's (fixed at the origin if it
    is not free)."""
    tr = result.trajectory
    names = tr.bodies
    api = tr.position[:, names.index("api")][:, [0, 2]]
    carrier = (tr.position[:, names.index("carrier")][:, [0, 2]] if "carrier" in names
               else np.zeros_like(api))
    return api, carrier


def _panels(model, result):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(11, 4.2))
    grid = fig.add_gridspec(2, 3, width_ratios=[1.2, 1.0, 1.3])
    return fig, fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[:, 1]), \
        fig.add_subplot(grid[0, 2]), fig.add_subplot(grid[1, 2])


def animate(result, model, path, frames: int = 120) -> dict:
    """Write the recorded run ``result`` of ``model`` (one scene) to ``path`` (.gif/.mp4)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
    from matplotlib.patches import Circle

    from .paraview import frame_indices

    writer_name = check_target(path)
    tr = result.trajectory
    if tr is None or tr.position.ndim != 3:
        raise ValueError("animate needs one recorded scene (run(..., record=True), no batch)")
    scene = model.scene
    ra, rc = float(scene.api.radius), float(scene.carrier.radius)
    api, carrier = _frame_data(result, model)
    chosen = frame_indices(tr.time, frames)
    t_us = tr.time * 1e6
    fig, ax_scene, ax_zoom, ax_d, ax_v = _panels(model, result)
    wall = "carrier-wall" in tr.overlap
    reach = np.max(np.abs(np.concatenate([api, carrier]))) + 2 * rc
    lo_z = -0.15 * rc if wall else -reach
    ax_scene.set(xlim=(-1.6 * rc, 1.6 * rc), ylim=(lo_z, lo_z + 3.2 * rc), aspect="equal",
                 xlabel="x (µm)", ylabel="z (µm)", title="to scale")
    ax_zoom.set(aspect="equal", title="zoom: API–carrier contact", xlabel="x (µm)")
    for ax in (ax_scene, ax_zoom):
        if wall:
            ax.axhspan(lo_z - 10 * rc, 0, color="0.75", zorder=0)
        ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(
            lambda v, _: f"{v * 1e6:g}"))
        ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(
            lambda v, _: f"{v * 1e6:g}"))
    shapes = []
    for ax in (ax_scene, ax_zoom):
        c = Circle(tuple(carrier[0]), rc, color="C0", alpha=0.6)
        a = Circle(tuple(api[0]), ra, color="C1", alpha=0.9)
        ax.add_patch(c)
        ax.add_patch(a)
        shapes.append((c, a))
    (line,) = ax_zoom.plot([], [], color="k", lw=0.8)
    overlap = tr.overlap["api-carrier"] * 1e9
    ax_d.plot(t_us, overlap, color="C1")
    ax_d.set(ylabel="overlap (nm)")
    ax_v.plot(t_us, tr.relative_speed, color="C3")
    ax_v.set(ylabel="API speed rel.\ncarrier (m/s)", xlabel="t (µs)")
    marks = [ax.axvline(t_us[0], color="k", lw=0.8) for ax in (ax_d, ax_v)]
    for ax in (ax_d, ax_v):
        ax.grid(alpha=0.3)
    title = fig.suptitle("")
    outcome = f"detached at {float(result.detach_time) * 1e6:.3g} µs" if bool(
        np.asarray(result.detached)) else "stays attached"
    head = (f"{scene.kind} scene, {scene.cohesion.name}, rolling {scene.rolling.name}, "
            f"v0 = {float(scene.v0):g} m/s: API {outcome}")
    fig.tight_layout(rect=(0, 0, 1, 0.93))

    def draw(k):
        i = chosen[k]
        for c, a in shapes:
            c.center, a.center = tuple(carrier[i]), tuple(api[i])
        u = api[i] - carrier[i]
        u = u / max(np.linalg.norm(u), 1e-300)
        point = carrier[i] + rc * u
        ax_zoom.set(xlim=(point[0] - 3 * ra, point[0] + 3 * ra),
                    ylim=(point[1] - 3 * ra, point[1] + 3 * ra))
        line.set_data([carrier[i][0], api[i][0]], [carrier[i][1], api[i][1]])
        for m in marks:
            m.set_xdata([t_us[i], t_us[i]])
        title.set_text(f"{head}\nt = {t_us[i]:.3g} µs, overlap {overlap[i]:.3g} nm")
        return []

    anim = FuncAnimation(fig, draw, frames=len(chosen), blit=False)
    writer = PillowWriter(fps=FPS) if writer_name == "pillow" else FFMpegWriter(fps=FPS)
    anim.save(str(path), writer=writer, dpi=80)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return {"file": str(path), "frames": int(len(chosen)), "writer": writer_name}
