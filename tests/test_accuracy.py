"""Every escape velocity carries its error, and the defaults meet 0.5 %.

The converged references are ``benchmarks/reference.json`` (written by
``benchmarks/reference.py``: fixed step at accuracy 3e-5 with refined steps,
Table 3 and Fig. 8 cross-checked by the event-driven integrator at rtol 1e-9 and
1e-10); ``test_the_references_are_current`` (slow) recomputes one of them.
"""

import json
import math
from pathlib import Path

import attrs
import numpy as np
import pytest

from granucoh import analytic, api
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.scene import Scene

REFERENCE = json.loads((Path(__file__).parents[1] / "benchmarks" / "reference.json")
                       .read_text())
CASES = REFERENCE["cases"]


def scene_of(spec):
    return api.make_scene(**{k: np.asarray(x) if isinstance(x, list) else x
                             for k, x in spec.items()})


def reference(name):
    case = CASES[name]
    return np.array(case["escape_velocity"]), np.array(case["error"])


def test_jkr_south_pole_at_default_settings_is_within_half_a_percent_of_eq17():
    # The case: the paper's dt = 6e-7 s resolved the JKR detachment (about
    # 10 nm at 8 mm/s) in two steps and came out 3.4 % low, silently.
    r = api.escape(scene="impulsive", law="jkr", bond=500.0, theta_deg=90.0)
    law = api.cohesion_law("jkr", 500.0, api.paper_pair())
    eq17 = float(analytic.south_pole_escape_velocity(law, api.paper_pair()))
    assert r["met"] is True and r["error_estimate"] <= 0.005 * r["escape_velocity"]
    assert abs(r["escape_velocity"] - eq17) <= min(0.005 * eq17, r["error_estimate"])


@pytest.mark.parametrize("name,member,spec", [
    ("wall sjkr cdt", 4, {"bond": 100_000.0}),  # the paper's dt is above the stability limit
    ("wall sjkr small pair", 0, {"bond": 500.0, "api_radius": 2.5e-6,
                                 "carrier_radius": 50e-6}),
])
def test_defaults_meet_half_a_percent_where_the_papers_step_did_not(name, member, spec):
    v_ref, err_ref = reference(name)
    r = api.escape(**spec)
    assert r["met"] is True and r["dt"] < r["critical_time_step"]
    true_error = abs(r["escape_velocity"] - v_ref[member])
    assert true_error <= 0.005 * v_ref[member]
    assert true_error <= r["error_estimate"] + err_ref[member]  # and its error says so
    with pytest.warns(UserWarning, match="stability"):  # the paper's dt: warned, one option away
        FixedStep(dt=6e-7).time_step(attrs.evolve(scene_of(CASES[name]["spec"]),
                                                  v0=1.0).select([member]).model())


def _coarse(scene):
    """A deliberately coarse search: the paper's dt (or 0.9 of the stability limit where that
    is lower), one refinement, 0.1 %: the discretisation error is then visible."""
    limit = FixedStep().time_step(attrs.evolve(scene, v0=1.0).model())[1]
    return find_escape_velocity(scene, FixedStep(dt=min(6e-7, 0.9 * limit)), accuracy=1e-3,
                                levels=1)


def test_the_error_estimate_covers_the_true_error_and_is_not_wildly_pessimistic():
    """On every reference combination (SJKR, JKR, VDW; wall and impulsive; two pairs;
    Bo 500 to 100,000) the converged value lies within the coarse search's error
    estimate (plus the reference's own error), and the estimate is typically (the median)
    within 10x of the true error. Single members can be more pessimistic: the true
    error of a bracket midpoint can be near zero by chance."""
    ratios = []
    for name, case in CASES.items():
        v_ref, err_ref = reference(name)
        r = _coarse(scene_of(case["spec"]))
        v, est = np.atleast_1d(r.escape_velocity), np.atleast_1d(r.error_estimate)
        true = np.abs(v - v_ref)
        assert np.all(true <= est + err_ref), (name, true, est)
        assert np.all(np.isfinite(np.atleast_1d(r.error_parts["discretisation"])))
        ratios += list(est / np.maximum(true, err_ref))
    assert len(ratios) >= 10
    assert np.median(ratios) <= 10.0, sorted(ratios)


def test_a_target_that_cannot_be_met_is_reported_not_hidden():
    r = find_escape_velocity(Scene.paper("impulsive", "sjkr", 500.0, theta=math.pi / 2),
                             FixedStep(dt=6e-7), accuracy=1e-4, levels=1)
    assert not r.met and r.error_estimate > r.target
    assert any("misses the target" in note for note in r.notes)
    paper = find_escape_velocity(Scene.paper("wall", "sjkr", 500.0), FixedStep(dt=6e-7),
                                 estimate=False, tol=0.01)  # the paper's procedure
    assert not paper.met and np.isnan(paper.error_parts["discretisation"])
    assert any("not estimated" in note for note in paper.notes)


def test_refining_halves_the_step_and_starts_from_the_last_bracket():
    r = find_escape_velocity(Scene.paper("wall", "sjkr", 5000.0), FixedStep(dt=4e-7),
                             accuracy=2e-4, levels=3)
    dts = [level.settings["dt"] for level in r.levels]
    assert len(dts) >= 2 and all(b == a / 2 for a, b in zip(dts, dts[1:]))
    v_ref, _ = reference("wall sjkr cdt")
    for a, b in zip(r.levels, r.levels[1:]):  # each level's bracket holds at its own dt
        assert b.low[0] < b.high[0] and b.simulations > 0
    assert abs(float(r.escape_velocity) - v_ref[1]) <= float(r.error_estimate)


@pytest.mark.slow
def test_the_references_are_current():
    """Recompute one reference batch at the settings of benchmarks/reference.py."""
    v_ref, err_ref = reference("wall jkr")
    r = find_escape_velocity(scene_of(CASES["wall jkr"]["spec"]), FixedStep(),
                             accuracy=REFERENCE["accuracy"], levels=8)
    np.testing.assert_allclose(r.escape_velocity, v_ref, atol=float(np.max(err_ref)))


def test_a_huge_tolerance_keeps_the_search_at_positive_speeds():
    """Widening the bracket before a refined level must not reach v0 <= 0."""
    result = find_escape_velocity(Scene.paper(law="sjkr", bond=500.0), FixedStep(dt=6e-7),
                                  tol=1e300, levels=1)
    assert result.low > 0 and result.met
    assert all(np.all(np.asarray(level.low) > 0) for level in result.levels)


def test_a_target_below_double_precision_says_so():
    result = find_escape_velocity(Scene.paper(law="sjkr", bond=500.0), FixedStep(dt=6e-7),
                                  tol=1e-20, levels=1)
    assert not result.met
    assert any("double precision" in note for note in result.notes)
    assert result.high - result.low <= 1e-12


def test_refining_beyond_the_step_budget_stops_and_says_so():
    result = find_escape_velocity(Scene.paper(law="sjkr", bond=500.0),
                                  FixedStep(dt=6.1e-8, max_steps=2000), tol=1e-6, levels=4)
    assert len(result.levels) == 1 and not result.met
    assert any("refinement stopped" in note and "max_steps" in note for note in result.notes)
