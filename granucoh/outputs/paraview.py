"""A run as a VTK time series for ParaView: particles, contacts and the wall, with a .pvd.

Written with **pyevtk** (VTK XML files, binary appended data, and its
``VtkGroup`` for the ``.pvd`` collection): pure Python on NumPy, a few hundred
kilobytes, where the ``vtk`` package itself is half a gigabyte; the test reads
the files back with ``vtk``'s own readers.

Per frame ``k`` (frames evenly spaced in time, at the recorded samples nearest
to them):

``particles_k.vtu``
    one vertex per sphere (free and fixed), point data ``radius`` (m),
    ``velocity`` (m/s), ``angular_velocity`` (rad/s), ``body_id`` (the
    scene's body order: 0 the API, 1 the carrier) — in ParaView, a Glyph filter
    with sphere glyphs scaled by ``radius`` (scale factor 2: the glyph's
    diameter is 1) draws the particles to scale;
``contacts_k.vtu``
    one line per potential contact, from the first body's centre to the
    second's (to the foot point for the wall), cell data ``overlap`` (m, < 0 a
    gap), ``normal_force`` (N, repulsive > 0), ``force`` (N, on the first body),
    ``in_contact`` (0/1), ``contact_id``;
``wall.vtu``
    the wall z = 0 as a square of six carrier radii around the impact point (the
    same file in every frame).

``granucoh.pvd`` lists them per time (s), parts 0 particles, 1 contacts, 2 wall.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core._validate import require_count

__all__ = ["write_vtk", "frame_indices"]

COLLECTION = "granucoh.pvd"


def frame_indices(times, frames: int) -> np.ndarray:
    """Indices of the samples nearest to ``frames`` evenly spaced times (first and last
    included, no repeats: fewer where samples are sparse); every sample if there are no more
    than ``frames``."""
    times = np.asarray(times, dtype=float)
    require_count("frames", frames)
    if frames >= times.size:
        return np.arange(times.size)
    if frames == 1:
        return np.array([times.size - 1])
    wanted = np.linspace(times[0], times[-1], frames)
    idx = np.clip(np.searchsorted(times, wanted), 0, times.size - 1)
    left = np.clip(idx - 1, 0, times.size - 1)
    idx = np.where(np.abs(times[left] - wanted) <= np.abs(times[idx] - wanted), left, idx)
    return np.unique(idx)


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=float))


def _spheres(model, trajectory):
    """(names, radii, positions (n_t, n, 3), velocities, spins) of every sphere."""
    system = model.system
    free = {name: k for k, name in enumerate(trajectory.bodies)}
    names, radii, pos, vel, spin = [], [], [], [], []
    n_t = trajectory.time.size
    for body in system.bodies:
        if body.kind != "sphere":
            continue
        names.append(body.name)
        radii.append(float(np.asarray(body.radius)))
        if body.name in free:
            k = free[body.name]
            pos.append(trajectory.position[:, k])
            vel.append(trajectory.velocity[:, k])
            spin.append(trajectory.angular_velocity[:, k])
        else:  # a fixed sphere sits at the origin
            zeros = np.zeros((n_t, 3))
            pos.append(zeros)
            vel.append(zeros)
            spin.append(zeros)
    return names, np.array(radii), np.stack(pos, 1), np.stack(vel, 1), np.stack(spin, 1)


def _wall(folder, pos, radii):
    from pyevtk.hl import unstructuredGridToVTK
    from pyevtk.vtk import VtkQuad

    half = 3.0 * float(np.max(radii))
    cx, cy = float(pos[0, :, 0].mean()), float(pos[0, :, 1].mean())
    x = _c([cx - half, cx + half, cx + half, cx - half])
    y = _c([cy - half, cy - half, cy + half, cy + half])
    return unstructuredGridToVTK(str(folder / "wall"), x, y, _c(np.zeros(4)),
                                 np.arange(4, dtype="int32"), np.array([4], dtype="int32"),
                                 np.array([VtkQuad.tid], dtype="uint8"))


def _particles(path, p, v, w, radii):
    from pyevtk.hl import unstructuredGridToVTK
    from pyevtk.vtk import VtkVertex

    n = len(radii)
    return unstructuredGridToVTK(
        path, _c(p[:, 0]), _c(p[:, 1]), _c(p[:, 2]), np.arange(n, dtype="int32"),
        np.arange(1, n + 1, dtype="int32"), np.full(n, VtkVertex.tid, dtype="uint8"),
        pointData={"radius": _c(radii), "velocity": tuple(_c(v[:, a]) for a in range(3)),
                   "angular_velocity": tuple(_c(w[:, a]) for a in range(3)),
                   "body_id": _c(np.arange(n))})


def _contacts(path, model, tr, i, p, index):
    """One line per potential contact at sample i, first body's centre to the second's."""
    from pyevtk.hl import unstructuredGridToVTK
    from pyevtk.vtk import VtkLine

    system = model.system
    contacts = system.contacts
    ends = []
    for c in contacts:
        a = p[index[system.bodies[c.first].name]]
        ends.extend([a, np.array([a[0], a[1], 0.0]) if system.bodies[c.second].kind == "plane"
                     else p[index[system.bodies[c.second].name]]])
    ends, m = np.array(ends), len(contacts)
    force = np.array([tr.force[c.label][i] for c in contacts]) if tr.force else np.zeros((m, 3))
    normal = (np.array([tr.normal_force[c.label][i] for c in contacts]) if tr.normal_force
              else np.zeros(m))
    overlap = np.array([tr.overlap[c.label][i] for c in contacts])
    return unstructuredGridToVTK(
        path, _c(ends[:, 0]), _c(ends[:, 1]), _c(ends[:, 2]), np.arange(2 * m, dtype="int32"),
        np.arange(2, 2 * m + 1, 2, dtype="int32"), np.full(m, VtkLine.tid, dtype="uint8"),
        cellData={"overlap": _c(overlap), "normal_force": _c(normal),
                  "force": tuple(_c(force[:, a]) for a in range(3)),
                  "in_contact": _c(np.any(force != 0, axis=1) | (overlap > 0)),
                  "contact_id": _c(np.arange(m))})


def write_vtk(result, model, folder, frames: int = 200) -> dict:
    """Write the recorded run ``result`` of ``model`` (one scene, not a batch) to
    ``folder``: ``frames`` frames of particles and contacts, the wall, and the ``.pvd``
    collection. Returns the collection's path and the frame count."""
    from pyevtk.vtk import VtkGroup

    tr = result.trajectory
    if tr is None:
        raise ValueError("write_vtk needs a recorded run (run(..., record=True))")
    if tr.position.ndim != 3:
        raise ValueError("write_vtk writes one scene; select one member of the batch first")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    names, radii, pos, vel, spin = _spheres(model, tr)
    system = model.system
    index = {name: k for k, name in enumerate(names)}
    group = VtkGroup(str(folder / COLLECTION[:-4]))
    wall = _wall(folder, pos, radii) if any(b.kind == "plane" for b in system.bodies) else None
    chosen = frame_indices(tr.time, frames)
    for k, i in enumerate(chosen):
        t = float(tr.time[i])
        group.addFile(filepath=_particles(str(folder / f"particles_{k:04d}"), pos[i], vel[i],
                                          spin[i], radii), sim_time=t, part="0",
                      name="particles")
        if system.contacts:
            group.addFile(filepath=_contacts(str(folder / f"contacts_{k:04d}"), model, tr, i,
                                             pos[i], index), sim_time=t, part="1",
                          name="contacts")
        if wall is not None:
            group.addFile(filepath=wall, sim_time=t, part="2", name="wall")
    group.save()
    return {"collection": str(folder / COLLECTION), "frames": int(chosen.size),
            "bodies": names, "contacts": [c.label for c in system.contacts]}
