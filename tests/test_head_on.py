"""The head_on scene: two carriers, each with an API, collide (a stop rule over two bonds)."""

from __future__ import annotations

import json
import math

import attrs
import numpy as np
import pytest

from granucoh.cli import main
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.core.materials import Material, Wall
from granucoh.scene import Scene

FRICTIONLESS = {"static_friction": 0.0, "rolling_friction": 0.0}


def test_head_on_is_twice_the_wall_scene_against_a_rigid_frictionless_wall():
    """Identical carriers, mirror-image APIs, no friction or rolling resistance between the
    carriers: the contact plane is a rigid frictionless wall for each (Hertz: R*/2, m*/2 and
    twice the overlap against R*, m* and twice E*; the same tau), so at the same step and
    brackets twice as wide the search gives exactly twice the wall scene's v_e."""
    theta = np.radians([0.0, 45.0])
    head = Scene.paper("head_on", "sjkr", 500, theta=theta,
                       pair_coefficients={"carrier_carrier": FRICTIONLESS})
    rigid = Wall(Material(youngs_modulus=math.inf))
    wall = Scene.paper("wall", "sjkr", 500, theta=theta, wall=rigid,
                       pair_coefficients={"carrier_wall": FRICTIONLESS})
    step = FixedStep(dt=1e-7, kernel="numpy")
    w = find_escape_velocity(wall, step, bracket=(0.01, 1.0), estimate=False, tol=1e-5)
    h = find_escape_velocity(head, step, bracket=(0.02, 2.0), estimate=False, tol=2e-5)
    assert np.array_equal(h.escape_velocity, 2.0 * w.escape_velocity)
    assert w.escape_velocity[0] > 5 * w.escape_velocity[1] > 0  # equator far above 45 deg


def test_the_first_of_the_two_bonds_ends_the_run_and_the_mirror_holds():
    scene = Scene.paper("head_on", "jkr", 700, theta=math.radians(30), v0=0.5)
    model = scene.model()
    assert model.describe()["detachment_contact"] == ["api_a-carrier_a", "api_b-carrier_b"]
    run = FixedStep(kernel="numpy").run(model, record=True)
    assert bool(run.detached) and run.reason == "detached"
    tr = run.trajectory
    a, b = tr.overlap["api_a-carrier_a"], tr.overlap["api_b-carrier_b"]
    assert a == pytest.approx(b, rel=1e-9, abs=1e-18)  # B's API is A's mirror image
    za, zb = (tr.position[:, tr.bodies.index(n), 2] for n in ("api_a", "api_b"))
    assert za == pytest.approx(-zb, rel=1e-12)
    slow = FixedStep(kernel="numpy").run(scene.model().at_speeds(0.05))
    assert not bool(slow.detached) and slow.reason == "watch"


def test_head_on_on_every_path():
    """The compiled fixed step gives the NumPy one's v_e (every API–other contact within
    reach at 64 deg: six contacts, five of them CDT)."""
    pytest.importorskip("numba")
    scene = Scene.paper("head_on", "jkr", 700, theta=np.radians([30.0, 64.0]))
    numpy_ = find_escape_velocity(scene, FixedStep(kernel="numpy"))
    fast = find_escape_velocity(scene, FixedStep(kernel="compiled"))
    assert np.array_equal(numpy_.escape_velocity, fast.escape_velocity)
    assert numpy_.met.all()
    assert scene.element((1,)).model().scales.overlaps["api_api"] is not None
    # one run at a speed where the first bond breaks: the same event and every bond's break
    model = attrs.evolve(scene, v0=1.2 * numpy_.escape_velocity).model()
    runs = [FixedStep(kernel=k).run(model) for k in ("numpy", "compiled")]
    assert runs[1].integrator["kernel"] == "compiled" and runs[0].detached.all()
    assert np.array_equal(runs[0].detach_time, runs[1].detach_time)
    for role, bond in runs[0].bonds.items():
        for key in ("broken", "break_time"):
            assert np.array_equal(bond[key], runs[1].bonds[role][key], equal_nan=True)


def test_head_on_from_the_command_line(capsys):
    assert main(["escape", "--scene", "head_on", "--law", "sjkr", "--bond", "500", "--theta",
                 "45", "--pair", "carrier_carrier:static_friction=0.2", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["scene"] == "head_on" and r["met"]
    assert r["inputs"]["pairs"]["carrier_carrier"]["static_friction"] == 0.2
    assert set(r["inputs"]["pairs"]) == {"api_carrier", "carrier_carrier", "api_api"}
    assert main(["escape", "--scene", "head_on", "--law", "sjkr", "--bond", "500",
                 "--pair", "carrier_wall:static_friction=0.2"]) == 2
    assert "no carrier_wall pair to give coefficients to" in capsys.readouterr().err


def test_a_batch_without_a_detachment_drops_its_finished_members():
    """The slide scene has no detaching contact: members that finish early leave the batch
    (the driver's take) without a break overlap to carry."""
    v0 = np.linspace(0.01, 0.2, 20)
    batch = FixedStep(kernel="numpy").run(Scene.paper("slide", "sjkr", 500, v0=v0,
                                                      gravity=True).model())
    alone = FixedStep(kernel="numpy").run(Scene.paper("slide", "sjkr", 500, v0=0.2,
                                                      gravity=True).model())
    assert np.all(batch.reason == "watch")
    assert batch.end_time[-1] == alone.end_time


def test_the_event_driven_search_handles_the_mirror_bonds():
    """The two bonds cross their boundaries at one instant (mirror images): the event-driven
    search takes the other contact's side from where it is going, as reconcile does, and
    agrees with the fixed step within their errors (it had restarted without end)."""
    from granucoh.integrators import EventDriven

    scene = Scene.paper("head_on", "jkr", 700)
    ivp = find_escape_velocity(scene, EventDriven(kernel="numpy"))
    verlet = find_escape_velocity(scene, FixedStep(kernel="numpy"))
    assert abs(float(ivp.escape_velocity) - float(verlet.escape_velocity)) <= float(
        ivp.error_estimate + verlet.error_estimate)
