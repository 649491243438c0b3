"""granucoh with ``conventions="lammps"`` against the real LAMMPS (skipped without ``lmp``).

The deck is ``benchmarks/lammps_jkr.py``'s: the wall scene with ``pair granular
jkr``, Mindlin friction, no rolling resistance, dt = 2e-8 s on both sides. LAMMPS
must keep the API 1 % below granucoh's escape velocity and lose it 1 % above.
"""

import importlib.util
import shutil
import tempfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(shutil.which("lmp") is None,
                                reason="LAMMPS (lmp) not installed: apt-get install lammps")

_SPEC = importlib.util.spec_from_file_location(
    "lammps_jkr", Path(__file__).parents[1] / "benchmarks" / "lammps_jkr.py")
lammps_jkr = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(lammps_jkr)


def _lammps_detaches(scene, v0):
    steps = lammps_jkr.run_steps(scene, v0, lammps_jkr.DT)
    with tempfile.TemporaryDirectory() as tmp:
        return lammps_jkr.detached(scene, v0, lammps_jkr.DT, steps, Path(tmp))


@pytest.mark.parametrize("bond, friction", [(500.0, 0.45), (5000.0, 0.45), (500.0, 0.0)])
def test_lammps_conventions_give_lammps_escape_velocity(bond, friction):
    scene, ours = lammps_jkr.granucoh_escape(bond, friction)
    v = float(ours.escape_velocity)
    assert not _lammps_detaches(scene, 0.99 * v)
    assert _lammps_detaches(scene, 1.01 * v)


def test_paper_conventions_do_not():
    """The paper set breaks JKR at the largest separation, not at the force minimum: its
    escape velocity is 0.8 % higher, and LAMMPS already loses the API 0.4 % below it."""
    scene, _ = lammps_jkr.granucoh_escape(500.0, 0.45)
    _, paper = lammps_jkr.granucoh_escape(500.0, 0.45, "paper")
    assert _lammps_detaches(scene, 0.996 * float(paper.escape_velocity))
