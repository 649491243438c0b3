"""The ordered mixture: many APIs in one batch, against the paper's A58."""

import numpy as np
import pytest

from granucoh.studies.mixture import hemisphere_angles, ordered_mixture


def test_angles_are_uniform_by_area():
    theta = hemisphere_angles(1000)
    assert np.all(np.diff(theta) > 0) and 0 < theta[0] and theta[-1] < np.pi / 2
    # area between latitude 0 and theta is proportional to sin(theta)
    for t in (0.3, 0.7, 1.2):
        assert np.mean(theta < t) == pytest.approx(np.sin(t), abs=2e-3)
    with pytest.raises(ValueError, match="n must be a whole number >= 1"):
        hemisphere_angles(0)


def test_detached_fraction_follows_a58():
    d = ordered_mixture(n_api=100, n_velocities=16)
    assert d["scenes"] == 1600
    frac, a58 = np.array(d["detached_fraction"]), np.array(d["a58"])
    assert np.all(np.diff(frac) >= 0)  # faster impacts never keep more API on
    assert frac[0] == 0.0 and frac[-1] >= 0.98
    # within 3 APIs in 100 of the analytical fraction, except right at the equator, where
    # the DEM needs up to ~11 % more speed (rolling takes a share; see Fig. 8)
    v_eq = d["velocity"][int(np.argmax(a58 >= 1.0))]
    below = np.array(d["velocity"]) < 0.95 * v_eq
    assert np.max(np.abs(frac - a58)[below]) <= 0.03
