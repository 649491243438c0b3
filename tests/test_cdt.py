"""CDT's sign discontinuity (Eq. 6) is treated deliberately in both integrators."""

import numpy as np
import pytest

from granucoh import Sjkr
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import EventDriven, FixedStep
from granucoh.scene import Scene


def _tail_omega(result):
    w = result.trajectory.omega[:, 0]
    return w[-len(w) // 4:]


def test_rolling_comes_to_rest_without_chattering():
    # Appendix A's sphere with CDT: rolling resistance brings it to rest within ~8 t_PR;
    # the last quarter of the run (t > 9 t_PR) is at rest.
    scene = Scene("slide", Sjkr(0.0), v0=0.002, gravity=True, watch=12.0)
    model = scene.model()
    scale = 0.002 / scene.api.radius  # rad/s
    stick = np.abs(_tail_omega(FixedStep(cdt="stick", record_every=1).run(model))).max()
    bare = np.abs(_tail_omega(FixedStep(cdt="bare", record_every=1).run(model))).max()
    ivp = np.abs(_tail_omega(EventDriven(rtol=1e-8).run(model, record=True))).max()
    assert stick < 1e-12 * scale and ivp < 1e-12 * scale  # settled (round-off)
    assert bare > 1e-5 * scale  # the bare law keeps flipping the torque every step


def test_treatment_moves_the_escape_velocity_less_than_the_search_accuracy():
    scene = Scene.paper("wall", "sjkr", np.array([500.0, 5000.0]), rolling="cdt")
    tol = 0.002
    treated = find_escape_velocity(scene, FixedStep(dt=3e-7, cdt="stick"), tol=tol,
                                   estimate=False)
    bare = find_escape_velocity(scene, FixedStep(dt=3e-8, cdt="bare"), tol=tol,
                                estimate=False)  # dt -> 0
    np.testing.assert_allclose(treated.escape_velocity, bare.escape_velocity, atol=tol)
    # while the bare law at the same dt is off by more than that at Bo = 5000
    coarse = find_escape_velocity(scene, FixedStep(dt=3e-7, cdt="bare"), tol=tol, estimate=False)
    assert abs(coarse.escape_velocity[1] - treated.escape_velocity[1]) > tol


@pytest.mark.parametrize("cdt", ["stick", "limiter", "bare"])
def test_cdt_options_are_recorded(cdt):
    assert FixedStep(cdt=cdt).settings()["cdt"] == cdt
