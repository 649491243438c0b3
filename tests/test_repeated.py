"""Repeated impacts on one carrier with an ordered mixture over its whole surface."""

import numpy as np
import pytest

from granucoh.studies.mixture import repeated_impacts, sphere_points


def test_sphere_points_are_uniform_by_area():
    p = sphere_points(4000)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, rtol=1e-12)
    assert abs(p[:, 2].mean()) < 1e-12
    assert abs(np.mean(p[:, 2] < -0.5) - 0.25) <= 1 / 4000  # the cap below z = -1/2
    assert abs(p[:, 0].mean()) < 2e-3 and abs(p[:, 1].mean()) < 2e-3


def test_random_tumbling_makes_survival_geometric_on_average():
    """Uniformly random orientations between impacts: each API's position at each impact is
    independent and uniform, so the expected attached share after k impacts is (1 - p)^k
    (one sequence turns all APIs together, hence the average over seeds)."""
    runs = [[row["attached_analytic"] for row in
             repeated_impacts([(0.005, 30.0)] * 4, n_api=2000, dem=False, seed=s)["impacts"]]
            for s in range(60)]
    mean = np.mean(runs, axis=0)
    p = 1 - mean[0]
    assert 0.3 < p < 0.9 and np.ptp(np.array(runs)[:, 0]) < 0.01  # impact 1: same for all
    for k, share in enumerate(mean, start=1):
        assert share == pytest.approx((1 - p) ** k, abs=0.02)
    assert np.std(np.array(runs)[:, 1]) > 0.02  # one sequence alone is not geometric


def test_the_same_impact_again_takes_no_more():
    """Without turning, a second identical impact finds only APIs that stayed at the first
    at the same place: DEM and the analytic model keep every one of them."""
    out = repeated_impacts([(0.08, 30.0)] * 2, n_api=40, reorient="none")
    first, second = out["impacts"]
    assert 0 < first["attached_dem"] < 1
    assert second["attached_dem"] == first["attached_dem"]
    assert second["attached_analytic"] == first["attached_analytic"]


@pytest.mark.parametrize("kwargs, words", [
    ({"impacts": []}, "at least one impact"),
    ({"impacts": [{"speed": 1.0}]}, "expected keys"),
    ({"impacts": [(5e3, 0.0)]}, "v0 must be in"),
    ({"impacts": [(1.0, 0.0)], "reorient": "spin"}, "reorient must be"),
])
def test_bad_input(kwargs, words):
    with pytest.raises(ValueError, match=words):
        repeated_impacts(dem=False, **kwargs)
