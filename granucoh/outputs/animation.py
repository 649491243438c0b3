"""A run as an animation: the bodies to scale, a zoom on the API–carrier contact, and the
overlap and relative speed beside them.

``.mp4`` is written with ffmpeg where matplotlib finds it, ``.gif`` with Pillow
(which matplotlib itself needs, so it is always there). Frames are evenly spaced
in time (:func:`granucoh.outputs.paraview.frame_indices`). Three panels, all in the x–z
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


def check_scene(model) -> None:
    """Refuse a scene the animation cannot draw (it draws an API on its carrier), before the
    run, pointing to ParaView."""
    names = [b.name for b in model.system.bodies]
    if "api" not in names or "api-carrier" not in [c.label for c in model.system.contacts]:
        raise ValueError(f"--animate draws an API on its carrier; the {model.scene.kind} "
                         f"scene's bodies are {', '.join(names)}: write a ParaView series "
                         "with --vtk instead")


def _frame_data(result):
    """Per sample: API and carrier centres (x, z), the carrier's (fixed at the origin if it
    is not free)."""
    tr = result.trajectory
    names = tr.bodies
    api = tr.position[:, names.index("api")][:, [0, 2]]
    carrier = (tr.position[:, names.index("carrier")][:, [0, 2]] if "carrier" in names
               else np.zeros_like(api))
    return api, carrier


def _micrometres(ax) -> None:
    from matplotlib.ticker import FuncFormatter

    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v * 1e6:g}"))


class _Frames:
    """The figure's panels and moving artists; ``draw(k)`` shows frame k."""

    def __init__(self, result, model, chosen):
        import matplotlib.pyplot as plt
        from matplotlib.patches import Circle

        tr, scene = result.trajectory, model.scene
        self.ra, self.rc = float(scene.api.radius), float(scene.carrier.radius)
        self.api, self.carrier = _frame_data(result)
        self.chosen, self.t_us = chosen, tr.time * 1e6
        self.fig = fig = plt.figure(figsize=(11, 4.2))
        grid = fig.add_gridspec(2, 3, width_ratios=[1.2, 1.0, 1.3])
        ax_scene, self.ax_zoom = fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[:, 1])
        ax_d, ax_v = fig.add_subplot(grid[0, 2]), fig.add_subplot(grid[1, 2])
        rc, wall = self.rc, "carrier-wall" in tr.overlap
        lo_z = -0.15 * rc if wall else -1.6 * rc
        ax_scene.set(xlim=(-1.6 * rc, 1.6 * rc), ylim=(lo_z, lo_z + 3.2 * rc), aspect="equal",
                     xlabel="x (µm)", ylabel="z (µm)", title="to scale")
        self.ax_zoom.set(aspect="equal", title="zoom: API–carrier contact", xlabel="x (µm)")
        self.shapes = []
        for ax in (ax_scene, self.ax_zoom):
            if wall:
                ax.axhspan(lo_z - 10 * rc, 0, color="0.75", zorder=0)
            _micrometres(ax)
            c, a = Circle((0, 0), rc, color="C0", alpha=0.6), Circle((0, 0), self.ra,
                                                                      color="C1", alpha=0.9)
            ax.add_patch(c)
            ax.add_patch(a)
            self.shapes.append((c, a))
        (self.line,) = self.ax_zoom.plot([], [], color="k", lw=0.8)
        self.overlap = tr.overlap["api-carrier"] * 1e9
        ax_d.plot(self.t_us, self.overlap, color="C1")
        ax_d.set(ylabel="overlap (nm)")
        ax_v.plot(self.t_us, tr.relative_speed, color="C3")
        ax_v.set(ylabel="API speed rel.\ncarrier (m/s)", xlabel="t (µs)")
        self.marks = [ax.axvline(0.0, color="k", lw=0.8) for ax in (ax_d, ax_v)]
        for ax in (ax_d, ax_v):
            ax.grid(alpha=0.3)
        self.title = fig.suptitle("")
        outcome = (f"detached at {float(result.detach_time) * 1e6:.3g} µs"
                   if bool(np.asarray(result.detached)) else "stays attached")
        from .. import scenes

        spin = (scenes.searched(scene) or {}).get("unit") == "rad/s"
        speed = (f"omega = {float(scene.v0):g} rad/s" if spin else
                 f"v0 = {float(scene.v0):g} m/s")
        self.head = (f"{scene.kind} scene, {scene.cohesion.name}, rolling {scene.rolling.name}, "
                     f"{speed}: API {outcome}")
        fig.tight_layout(rect=(0, 0, 1, 0.93))

    def draw(self, k):
        i = self.chosen[k]
        api, carrier, ra = self.api[i], self.carrier[i], self.ra
        for c, a in self.shapes:
            c.center, a.center = tuple(carrier), tuple(api)
        u = (api - carrier) / max(float(np.linalg.norm(api - carrier)), 1e-300)
        point = carrier + self.rc * u
        self.ax_zoom.set(xlim=(point[0] - 3 * ra, point[0] + 3 * ra),
                         ylim=(point[1] - 3 * ra, point[1] + 3 * ra))
        self.line.set_data([carrier[0], api[0]], [carrier[1], api[1]])
        for m in self.marks:
            m.set_xdata([self.t_us[i], self.t_us[i]])
        self.title.set_text(f"{self.head}\nt = {self.t_us[i]:.3g} µs, overlap "
                            f"{self.overlap[i]:.3g} nm")
        return []


def animate(result, model, path, frames: int = 120) -> dict:
    """Write the recorded run ``result`` of ``model`` (one scene) to ``path`` (.gif/.mp4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    from .paraview import frame_indices

    writer_name = check_target(path)
    tr = result.trajectory
    if tr is None or tr.position.ndim != 3:
        raise ValueError("animate needs one recorded scene (run(..., record=True), no batch)")
    chosen = frame_indices(tr.time, frames)
    view = _Frames(result, model, chosen)
    anim = FuncAnimation(view.fig, view.draw, frames=len(chosen), blit=False)
    writer = PillowWriter(fps=FPS) if writer_name == "pillow" else FFMpegWriter(fps=FPS)
    anim.save(str(path), writer=writer, dpi=80)
    plt.close(view.fig)
    return {"file": str(path), "frames": int(len(chosen)), "writer": writer_name}
