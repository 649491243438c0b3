"""ParaView output (granucoh.outputs.paraview): the files read back with the vtk package's own
readers must hold the trajectory's values, and the recorded contact forces the laws'."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

vtk = pytest.importorskip("vtk", reason="the vtk package (test extra) reads the files back")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

from granucoh import api  # noqa: E402
from granucoh.api import make_scene  # noqa: E402
from granucoh.integrators import FixedStep  # noqa: E402
from granucoh.outputs.paraview import frame_indices, write_vtk  # noqa: E402


def _read(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def _collection(folder):
    """{part: [(time, file)]} from the .pvd (an XML list; ParaView's own reader is not in vtk)."""
    parts = {}
    for ds in ET.parse(folder / "granucoh.pvd").getroot().iter("DataSet"):
        parts.setdefault(ds.get("part"), []).append((float(ds.get("timestep")),
                                                     folder / ds.get("file")))
    return parts


def _point(grid, name):
    return vtk_to_numpy(grid.GetPointData().GetArray(name))


def _cell(grid, name):
    return vtk_to_numpy(grid.GetCellData().GetArray(name))


def _run(scene):
    model = scene.model()
    return FixedStep(record_every=1).run(model, record=True), model


@pytest.mark.parametrize("kind, extra", [
    ("wall", {}),
    ("oblique", {"alpha_deg": 30.0, "phi_deg": 90.0, "spin": (1e3, 0.0, 2e3)}),  # 3-D
    ("impulsive", {}),  # a fixed carrier, no wall
])
def test_files_hold_the_trajectory(tmp_path, kind, extra):
    scene = make_scene(scene=kind, law="sjkr", bond=500, v0=0.3, theta_deg=20.0, **extra)
    res, model = _run(scene)
    tr = res.trajectory
    info = write_vtk(res, model, tmp_path, frames=7)
    parts = _collection(tmp_path)
    chosen = frame_indices(tr.time, 7)
    assert info["frames"] == len(parts["0"]) == chosen.size
    assert ("2" in parts) == (kind != "impulsive")
    for (t, pfile), (_, cfile), i in zip(parts["0"], parts["1"], chosen):
        assert t == tr.time[i]
        grid = _read(pfile)
        pts = vtk_to_numpy(grid.GetPoints().GetData())
        names = info["bodies"]
        for b, name in enumerate(names):
            if name in tr.bodies:
                k = tr.bodies.index(name)
                np.testing.assert_allclose(pts[b], tr.position[i, k], rtol=1e-12, atol=0)
                np.testing.assert_allclose(_point(grid, "velocity")[b], tr.velocity[i, k])
                np.testing.assert_allclose(_point(grid, "angular_velocity")[b],
                                           tr.angular_velocity[i, k])
            else:
                np.testing.assert_array_equal(pts[b], 0.0)  # the fixed carrier
        assert _point(grid, "radius") == pytest.approx([scene.api.radius, scene.carrier.radius])
        np.testing.assert_array_equal(_point(grid, "body_id"), np.arange(len(names)))
        contacts = _read(cfile)
        labels = info["contacts"]
        assert contacts.GetNumberOfCells() == len(labels)
        for c, label in enumerate(labels):
            assert _cell(contacts, "overlap")[c] == tr.overlap[label][i]
            assert _cell(contacts, "normal_force")[c] == tr.normal_force[label][i]
            np.testing.assert_array_equal(_cell(contacts, "force")[c], tr.force[label][i])
    if kind != "impulsive":
        wall = vtk_to_numpy(_read(parts["2"][0][1]).GetPoints().GetData())
        assert wall.shape == (4, 3) and np.all(wall[:, 2] == 0)


def test_recorded_wall_force_is_hertz():
    """The carrier's recorded wall force, undamped and normal: (4/3) E* sqrt(R*) delta^1.5."""
    scene = make_scene(scene="wall", law="sjkr", bond=500, v0=0.3, rolling="none")
    res, _ = _run(scene)
    tr, pair = res.trajectory, scene.carrier_wall_pair()
    d = tr.overlap["carrier-wall"]
    hertz = 4 / 3 * pair.effective_modulus * np.sqrt(pair.effective_radius) \
        * np.clip(d, 0, None) ** 1.5
    np.testing.assert_allclose(tr.normal_force["carrier-wall"], hertz, rtol=1e-9,
                               atol=1e-12 * hertz.max())
    np.testing.assert_allclose(tr.force["carrier-wall"][:, 2], hertz, rtol=1e-9,
                               atol=1e-12 * hertz.max())
    assert hertz.max() > 0


def test_frame_indices():
    t = np.linspace(0, 1, 101) ** 2
    idx = frame_indices(t, 10)
    assert idx[0] == 0 and idx[-1] == 100 and np.all(np.diff(idx) > 0)
    assert frame_indices(t, 1000).size == 101  # no repeats
    with pytest.raises(ValueError, match="frames"):
        frame_indices(t, 0)


def test_simulate_command_writes_a_collection(tmp_path):
    out = api.simulate(scene="wall", law="jkr", bond=500, v0=0.5, vtk=str(tmp_path / "pv"),
                       frames=5)
    assert out["vtk"]["frames"] == 5
    assert len(_collection(tmp_path / "pv")["0"]) == 5


def test_recorded_bond_force_is_the_laws():
    """The API-carrier normal force, undamped: the law's own net force at the recorded overlap
    (Hertz plus SJKR attraction), attracting (< 0) once the bond is stretched."""
    scene = make_scene(scene="wall", law="sjkr", bond=500, v0=0.3, rolling="none")
    tr = _run(scene)[0].trajectory
    d, pair = tr.overlap["api-carrier"], scene.api_carrier_pair()
    bonded = d > 0  # SJKR breaks at zero overlap
    np.testing.assert_allclose(tr.normal_force["api-carrier"][bonded],
                               scene.cohesion.normal_force(d[bonded], pair), rtol=1e-9,
                               atol=1e-12 * scene.cohesion.pull_off_force(pair))
    assert np.min(tr.normal_force["api-carrier"]) < -0.5 * scene.cohesion.pull_off_force(pair)
