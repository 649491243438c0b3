"""The single-run scalar path gives the batched kernel's results."""

import itertools
import math

import attrs
import numpy as np
import pytest

from granucoh.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.scene import Scene

CASES = list(itertools.product(
    ["wall", "impulsive"], ["sjkr", "jkr", "vdw"], ["cdt", "none"], [1.0, 0.6],
    ["contact", "net"]))


@pytest.mark.parametrize("kind,law,rolling,restitution,cap", CASES)
def test_scalar_path_matches_the_batched_kernel(kind, law, rolling, restitution, cap):
    from granucoh.laws import HertzMindlin

    theta = 0.0 if kind == "wall" else math.radians(30)
    base = Scene.paper(kind, law, 500.0, v0=1.0, theta=theta, rolling=rolling,
                       restitution=restitution, contact=HertzMindlin(cap_force=cap))
    for v0 in (0.5, 1.0, 2.0) if kind == "wall" else (0.004, 0.008, 0.03):
        model = attrs.evolve(base, v0=v0).model()
        fast = FixedStep(dt=2e-7).run(model)
        slow = FixedStep(dt=2e-7, scalar=False).run(model)
        assert fast.integrator["path"] == "scalar" and slow.integrator["path"] == "batched"
        assert bool(fast.detached) == bool(slow.detached)
        assert str(fast.reason) == str(slow.reason) and fast.work == slow.work
        for a, b in ((fast.detach_time, slow.detach_time), (fast.end_time, slow.end_time),
                     (fast.leave_time, slow.leave_time)):
            np.testing.assert_allclose(np.nan_to_num(a), np.nan_to_num(b), rtol=1e-9)


def test_escape_search_by_bisection_uses_the_scalar_path_and_agrees():
    scene = Scene.paper("wall", "sjkr", 5000.0)
    fast = find_escape_velocity(scene, FixedStep(), method="bisection", tol=0.002)
    slow = find_escape_velocity(scene, FixedStep(scalar=False), method="bisection", tol=0.002)
    assert fast.integrator["path"] == "scalar"
    assert fast.escape_velocity == slow.escape_velocity


def test_what_the_scalar_path_does_not_cover_runs_batched():
    scene = Scene.paper("wall", "sjkr", 500.0, v0=0.2)
    assert FixedStep(record_every=1).run(scene.model()).integrator["path"] == "batched"
    assert FixedStep(cdt="limiter").run(scene.model()).integrator["path"] == "batched"
    assert FixedStep().run(attrs.evolve(scene, planar=False).model()).integrator["path"] == \
        "batched"
    lean = Scene.paper("wall", "sjkr", 500.0, v0=0.2, rolling="none", static_friction=0.0)
    assert FixedStep().run(lean.model()).integrator["path"] == "batched"  # energy-watched
