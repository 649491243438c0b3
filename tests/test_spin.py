"""The spin scenes: a free carrier spinning at omega with its API co-rotating.

The DEM thresholds must equal the analytical ones (granucoh.analytic.spin_escape_rate)
within the search's own error: the quasi-static criterion for the steady start, the
energy balance of a step load for the sudden one.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from granucoh import analytic
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.scene import Scene


@pytest.mark.parametrize("kind, start, law", [
    ("spin_steady", "steady", "sjkr"), ("spin_steady", "steady", "jkr"),
    ("spin", "sudden", "sjkr"), ("spin", "sudden", "vdw"),
])
def test_dem_threshold_is_the_analytical_one(kind, start, law):
    scene = Scene.paper(kind, law, 500.0)
    res = find_escape_velocity(scene)
    exact = analytic.spin_escape_rate(scene.cohesion, scene.api_carrier_pair(), start)
    # the analytic neglects the change of d and Coriolis coupling in the sudden case
    slack = 2e-4 * exact if start == "sudden" else 1e-5 * exact
    assert abs(float(res.escape_velocity) - exact) <= float(res.error_estimate) + slack


def test_steady_start_is_a_true_co_rotation():
    """Below the threshold the steady start is an equilibrium of the rotating pair: the
    overlap does not move, nothing slides, the spin stays."""
    scene = Scene.paper("spin_steady", "sjkr", 500.0)
    omega = 0.6 * analytic.spin_escape_rate(scene.cohesion, scene.api_carrier_pair(), "steady")
    import attrs

    res = FixedStep(record_every=1).run(attrs.evolve(scene, v0=omega).model(), record=True)
    tr = res.trajectory
    d = tr.overlap["api-carrier"]
    assert not bool(res.detached)
    assert np.ptp(d) < 1e-6 * abs(d[0])
    np.testing.assert_allclose(tr.omega, omega, rtol=1e-9)
    f = tr.force["api-carrier"]  # along the line of centres: no tangential force
    r = tr.position[:, tr.bodies.index("api")] - tr.position[:, tr.bodies.index("carrier")]
    cross = f[:, 0] * r[:, 2] - f[:, 2] * r[:, 0]
    assert np.max(np.abs(cross)) < 1e-6 * np.max(np.linalg.norm(f, axis=1)
                                                  * np.linalg.norm(r, axis=1))
    assert np.max(np.linalg.norm(f, axis=1)) > 0  # the bond does pull (centripetal)


def test_analytic_limits():
    scene = Scene.paper("spin", "sjkr", np.array([500.0, 5000.0]))
    pair = scene.api_carrier_pair()
    steady = analytic.spin_escape_rate(scene.cohesion, pair, "steady")
    sudden = analytic.spin_escape_rate(scene.cohesion, pair, "sudden")
    assert np.all(sudden < steady)  # a step load overshoots
    # quasi-static: about the pull-off force over mu d (d changes by nanometres)
    d = scene.api.radius + scene.carrier.radius
    np.testing.assert_allclose(steady, np.sqrt(scene.cohesion.pull_off_force(pair)
                                               / (pair.effective_mass * d)), rtol=1e-4)
    with pytest.raises(ValueError, match="start must be"):
        analytic.spin_escape_rate(scene.cohesion, pair, "slow")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "granucoh", *args], capture_output=True,
                          text=True)


def test_cli_reports_a_spin_rate(tmp_path):
    out = _cli("escape", "--scene", "spin", "--law", "sjkr", "--bond", "500", "--accuracy",
               "0.02", "--json")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["escape_spin_rate"] == result["escape_velocity"]
    assert result["units"]["escape_spin_rate"] == "rad/s"
    text = _cli("escape", "--scene", "spin", "--law", "sjkr", "--bond", "500", "--accuracy",
                "0.02").stdout
    assert "omega_e = " in text and "rad/s" in text
    bad = _cli("simulate", "--scene", "wall", "--law", "sjkr", "--bond", "500", "--v0", "2000",
               "--out", str(tmp_path / "r.csv"))
    assert bad.returncode == 2 and "[1e-06, 1000] m/s" in bad.stderr
    ok = _cli("simulate", "--scene", "spin", "--law", "sjkr", "--bond", "500", "--v0", "2000",
              "--out", str(tmp_path / "r.csv"))
    assert ok.returncode == 0 and "omega = 2000 rad/s" in ok.stdout


def test_analytic_spin_refuses_a_large_overlap():
    """The thresholds take the centre distance as constant: refused (with the DEM scenes
    named) when the equilibrium overlap is more than 5 % of the API radius."""
    scene = Scene.paper("spin", "sjkr", 1e6)  # delta_E = 0.2 R_API
    with pytest.raises(ValueError, match="spin / spin_steady"):
        analytic.spin_escape_rate(scene.cohesion, scene.api_carrier_pair(), "steady")
    out = _cli("analytic", "--law", "sjkr", "--bond", "1e6", "--theta", "0")
    assert out.returncode == 0 and "run the DEM scenes" in out.stdout
