"""A time step per batch member: each member's stability limit, runs with a step per member
(both paths), and searches whose members take the step each would take alone."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep, compiled
from granucoh.scene import Scene
from granucoh.stability import StabilityWarning, member_limits, stability

BOND = np.array([300.0, 5000.0, 50000.0])


@pytest.mark.parametrize("kind", ["wall", "impulsive", "oblique", "spin"])
@pytest.mark.parametrize("law", ["sjkr", "jkr", "vdw"])
def test_member_limits_are_the_limits_of_each_member_alone(kind, law):
    """Bitwise: a member's limit is the one its scene gets on its own (the batch report
    takes the stiffest mode over the batch instead)."""
    restitution = np.array([0.5, 0.8, 1.0])  # the damping ratios differ too
    speeds = np.array([0.05, 0.3, 1.5])
    scene = Scene.paper(kind, law, BOND, v0=speeds, restitution=restitution)
    limits = member_limits(scene.model())
    alone = [stability(Scene.paper(kind, law, float(b), v0=float(v),
                                   restitution=float(e)).model()).critical_time_step
             for b, v, e in zip(BOND, speeds, restitution)]
    assert limits.shape == (3,) and list(limits) == alone
    assert stability(scene.model()).critical_time_step <= limits.min()


def _runs(dt, kernel):
    scene = Scene.paper("wall", "sjkr", BOND, v0=np.array([[0.1], [0.4], [2.0]]),
                        theta=np.radians(30.0))
    return FixedStep(dt=dt, kernel=kernel).run(scene.model()), scene


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_a_step_per_member_gives_each_member_its_own_run(kernel):
    """A (3, 3) batch (speeds x bonds) with a step per bond: every member's outcome and
    times are those of the batch run at that member's step alone, bitwise."""
    if kernel == "compiled" and not compiled.available():
        pytest.skip("numba is not installed")
    steps = np.array([3e-7, 1e-7, 4e-8])
    result, scene = _runs(steps, kernel)
    assert result.integrator["kernel"] == kernel
    assert np.array_equal(result.integrator["dt"], steps)
    for j, dt in enumerate(steps):
        alone = FixedStep(dt=float(dt), kernel=kernel).run(scene.model())
        for key in ("detached", "reason", "detach_time", "end_time", "leave_time"):
            got, want = (np.asarray(getattr(r, key))[:, j] for r in (result, alone))
            assert np.array_equal(got, want, equal_nan=key.endswith("time")), (key, j)
    assert result.detached.any() and not result.detached.all()


def test_a_step_per_member_is_checked_member_by_member():
    """Each member against its own limit: a step above the batch's worst limit but within
    every member's own passes; one above its member's own limit warns, naming the member;
    a step that is not positive, of the wrong shape, or recorded is refused in one line."""
    scene = Scene.paper("wall", "sjkr", BOND, v0=0.3)
    own = member_limits(scene.model())
    ok = 0.9 * own
    assert ok.max() > stability(scene.model()).critical_time_step
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FixedStep(dt=ok).time_step(scene.model())
    with pytest.warns(StabilityWarning, match=r"member \(0,\).* is 1.50 x"):
        FixedStep(dt=np.array([1.5, 0.5, 0.5]) * own).time_step(scene.model())
    for bad in (np.array([1e-7, 0.0, 1e-7]), np.array([1e-7, np.nan, 1e-7])):
        with pytest.raises(ValueError, match="dt"):
            FixedStep(dt=bad)
    with pytest.raises(ValueError, match=r"one step per member of shape \(2,\)"):
        FixedStep(dt=np.array([1e-7, 2e-7])).run(scene.model())
    with pytest.raises(ValueError, match="a recorded run needs one dt"):
        FixedStep(dt=ok, record_every=10).run(scene.model())
    assert FixedStep(dt=ok) == FixedStep(dt=ok.copy()) != FixedStep(dt=0.5 * ok)


def test_a_batched_search_takes_each_members_own_auto_step():
    """dt = "auto" in a batched search: every member resolves the step it would take alone
    (here 8x apart), so its escape velocity, bracket and step are the point-by-point ones;
    the result lists the steps, one per member."""
    bonds, theta = np.array([500.0, 50000.0]), np.radians([0.0, 30.0])
    res = find_escape_velocity(Scene.paper("impulsive", "sjkr", bonds, theta=theta),
                               accuracy=0.01)
    steps = res.integrator["dt"]
    assert isinstance(steps, list) and len(steps) == 2 and steps[0] > 5 * steps[1]
    for n, (b, t) in enumerate(zip(bonds, theta)):
        alone = find_escape_velocity(Scene.paper("impulsive", "sjkr", float(b), theta=float(t)),
                                     accuracy=0.01)
        assert float(alone.escape_velocity) == res.escape_velocity[n]
        assert float(alone.error_estimate) == res.error_estimate[n]
        assert alone.integrator["dt"] == steps[n]


def test_a_member_over_the_step_budget_stops_alone():
    """A refinement that would exceed max_steps for one member stops that member only (with
    a note naming it), as it would stop alone; the others refine on."""
    bonds, theta = np.array([500.0, 50000.0]), np.radians([0.0, 30.0])
    stepper = FixedStep(max_steps=600, kernel="numpy")
    res = find_escape_velocity(Scene.paper("impulsive", "sjkr", bonds, theta=theta), stepper,
                               accuracy=1e-4)
    assert any("member(s) [1]" in note and "max_steps = 600" in note for note in res.notes)
    for n, (b, t) in enumerate(zip(bonds, theta)):
        alone = find_escape_velocity(Scene.paper("impulsive", "sjkr", float(b), theta=float(t)),
                                     stepper, accuracy=1e-4)
        assert float(alone.escape_velocity) == res.escape_velocity[n]
        assert float(alone.error_estimate) == res.error_estimate[n]
        assert alone.integrator["dt"] == res.integrator["dt"][n]
    first = res.levels[0].settings["dt"]  # member 0 refined 3 times, member 1 once
    assert res.integrator["dt"] == [first[0] / 8, first[1] / 2]
    assert np.isnan(res.levels[-1].settings["dt"][1])  # the last level ran member 0 only


def test_steps_per_member_of_other_shapes():
    """A step per member that broadcasts over a (2, 3) batch serves a run and a search (its
    settings come back in the batch's shape); a wrong shape or an empty array is one clear
    error, also where kernel="auto" weighs the work before the run."""
    scene = Scene.paper("impulsive", "sjkr", BOND, theta=np.radians([[0.0], [30.0]]))
    steps = np.array([2e-7, 1e-7, 5e-8])
    res = find_escape_velocity(scene, FixedStep(dt=steps, kernel="numpy"), accuracy=0.01,
                               levels=1)
    assert res.escape_velocity.shape == (2, 3) and np.shape(res.integrator["dt"]) == (2, 3)
    assert res.integrator["dt"][1][2] == steps[2] / 2  # one refinement
    model = Scene.paper("wall", "sjkr", BOND, v0=0.3).model()
    saved = compiled.loaded
    try:  # the work estimate of a process where the kernel is not loaded yet
        compiled.loaded = lambda: False
        with pytest.raises(ValueError, match=r"one step per member of shape \(2,\)"):
            compiled.worth_it(FixedStep(dt=np.array([1e-7, 2e-7])), model)
    finally:
        compiled.loaded = saved
    with pytest.raises(ValueError, match="empty array"):
        FixedStep(dt=np.array([]))
