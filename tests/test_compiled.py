"""The compiled fixed-step path (numba) against the NumPy reference.

Every built-in law combination (cohesion law and its options, rolling law, the
Coulomb-cap and rolling-force conventions, the three CDT treatments), planar and
3-D, in scenes that exercise every kind of contact (a free sphere on a free sphere,
on a fixed one, on the wall) with sliding, rolling and detaching members: both paths
must give the same outcomes to round-off. Then the fallbacks: a plugin law without a
kernel, a recorded run and a missing numba run on NumPy, and ``kernel="compiled"``
says why it cannot.
"""

from __future__ import annotations

import attrs
import numpy as np
import pytest

from granucoh.integrators import FixedStep, compiled
from granucoh.integrators.result import NumericalError
from granucoh.laws.sjkr import Sjkr
from granucoh.scene import Scene

pytestmark = pytest.mark.skipif(not compiled.available(), reason="numba is not installed "
                                "(pip install '.[fast]')")

#: (cohesion law, its options, conventions)
COHESION = [("sjkr", {}, "paper"), ("sjkr", {"area": "lens"}, "liggghts"),
            ("jkr", {}, "paper"), ("jkr", {}, "lammps"), ("vdw", {}, "paper"),
            ("vdw", {}, "liggghts")]
TREATMENTS = ("stick", "limiter", "bare")


def _same(a, b, what, rtol=1e-12, work=0.0):
    assert np.array_equal(a.detached, b.detached), what
    assert np.array_equal(a.reason, b.reason), what
    for key in ("detach_time", "leave_time", "end_time"):
        x, y = np.nan_to_num(getattr(a, key)), np.nan_to_num(getattr(b, key))
        assert np.allclose(x, y, rtol=rtol, atol=0.0), (what, key, np.max(np.abs(x - y)))
    assert abs(a.work - b.work) <= work * b.work, (what, a.work, b.work)


def _scene(kind, law, options, conventions, rolling, planar):
    bond = np.array([500.0, 5000.0])
    speeds = np.linspace(0.03, 1.2, 4)[:, None, None]
    extra = {"wall": {"theta": np.radians([0.0, 60.0])[:, None]},
             "oblique": {"alpha": np.radians(40.0), "theta": np.radians([-30.0, 30.0])[:, None]},
             "impulsive": {"theta": np.radians([0.0, 50.0])[:, None]}}[kind]
    return Scene.paper(kind, law, bond, v0=speeds, rolling=rolling, planar=planar,
                       restitution=0.8, law_options=options, conventions=conventions,
                       **extra)


@pytest.mark.parametrize("planar", [True, False], ids=["planar", "3d"])
@pytest.mark.parametrize("law,options,conventions", COHESION,
                         ids=[f"{c[0]}-{c[2]}" for c in COHESION])
def test_every_builtin_law_combination_gives_the_numpy_numbers(law, options, conventions,
                                                               planar):
    n = 0
    for kind in ("wall", "impulsive", "oblique"):
        for rolling in ("cdt", "none"):
            if kind == "oblique" and planar:
                continue  # the oblique scene is 3-D
            cdt = TREATMENTS[n % 3]
            n += 1
            model = _scene(kind, law, options, conventions, rolling, planar).model()
            fast = FixedStep(dt=2e-7, cdt=cdt, kernel="compiled").run(model)
            ref = FixedStep(dt=2e-7, cdt=cdt, kernel="numpy").run(model)
            assert fast.integrator["kernel"] == "compiled"
            assert ref.integrator["kernel"] == "numpy"
            _same(fast, ref, (kind, rolling, cdt))
            assert 0 < np.count_nonzero(ref.detached) < ref.detached.size, (kind, rolling)


def test_spin_and_impact_scenes_and_gravity_give_the_numpy_numbers():
    """Small batches (one thread, ``run_serial``) and the settings the product above leaves
    out: the spin scene, gravity with wall cohesion, the 'net' Coulomb cap."""
    net = {"contact": {"cap_force": "net"}}
    for scene in (Scene.paper("wall", "vdw", 5000.0, v0=np.linspace(0.05, 2.0, 6),
                              theta=np.radians(50.0), law_options=net, restitution=0.7),Scene.paper("spin", "sjkr", 5000.0, v0=np.array([2e3, 2e4, 8e4])),
                  Scene.paper("wall", "jkr", 5000.0, v0=np.linspace(0.05, 2.0, 6),
                              gravity=True, wall_cohesion=True, restitution=0.5)):
        model = scene.model()
        fast = FixedStep(kernel="compiled").run(model)
        assert fast.integrator["kernel"] == "compiled"
        _same(fast, FixedStep(kernel="numpy").run(model), scene.kind)


def test_auto_takes_the_compiled_path_and_the_escape_velocity_is_unchanged():
    from granucoh.escape import find_escape_velocity

    assert compiled.warm()  # once loaded, "auto" takes it for every run
    scene = Scene.paper("wall", "sjkr", 500.0)
    fast = find_escape_velocity(scene, integrator=FixedStep())
    ref = find_escape_velocity(scene, integrator=FixedStep(kernel="numpy"))
    assert fast.integrator["kernel"] == "compiled" and ref.integrator["kernel"] == "numpy"
    assert float(fast.escape_velocity) == pytest.approx(float(ref.escape_velocity), rel=1e-12)
    assert float(fast.error_estimate) == pytest.approx(float(ref.error_estimate), rel=1e-9)


def test_the_numbers_do_not_depend_on_the_thread_count():
    import numba

    model = Scene.paper("wall", "sjkr", 500.0, v0=np.linspace(0.05, 0.5, 64),
                        theta=np.radians(30.0)).model()
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = FixedStep(kernel="compiled").run(model)
        numba.set_num_threads(before)
        many = FixedStep(kernel="compiled").run(model)
    finally:
        numba.set_num_threads(before)
    for key in ("detached", "detach_time", "leave_time", "end_time"):
        assert np.array_equal(np.nan_to_num(getattr(one, key)), np.nan_to_num(getattr(many, key)))


class _OwnSjkr(Sjkr):
    """A plugin-style law: the built-in formulas, but no kernel of its own."""

    name = "own_sjkr"


def test_a_law_without_its_own_kernel_runs_on_numpy_with_the_reason():
    base = Scene.paper("wall", "sjkr", 500.0, v0=0.2)
    model = attrs.evolve(base, cohesion=_OwnSjkr(base.cohesion.cohesion_energy_density)).model()
    why = compiled.why_not(model)
    assert why is not None and "'own_sjkr' has no compiled kernel" in why
    assert FixedStep().run(model).integrator["kernel"] == "numpy"
    with pytest.raises(ValueError, match="kernel='compiled' cannot run this scene: .*own_sjkr"):
        FixedStep(kernel="compiled").run(model)


def test_recorded_runs_and_a_missing_numba_run_on_numpy(monkeypatch):
    model = Scene.paper("wall", "sjkr", 500.0, v0=0.2).model()
    assert "recorded" in compiled.why_not(model, record=True)
    assert FixedStep(record_every=10).run(model).trajectory is not None
    monkeypatch.setattr(compiled, "available", lambda: False)
    assert "numba is not installed" in compiled.why_not(model)
    assert FixedStep().run(model).integrator["kernel"] == "numpy"


def test_a_run_past_max_steps_and_a_state_that_stops_being_finite_fail_as_on_numpy(
        monkeypatch):
    model = Scene.paper("wall", "sjkr", 500.0, v0=0.2).model()
    bad = attrs.evolve(model, initial=model.initial.replace(
        velocity=model.initial.velocity * np.nan))
    with pytest.raises(NumericalError, match="non-finite state"):  # re-run on NumPy: its words
        FixedStep(dt=3e-7, kernel="compiled").run(bad)
    monkeypatch.setattr(FixedStep, "time_step", lambda self, model: (3e-7, 1e-6))
    with pytest.raises(NumericalError, match="exceeded max_steps=50"):
        FixedStep(dt=3e-7, max_steps=50, kernel="compiled").run(model)


def test_runs_from_several_threads_at_once_give_the_same_numbers():
    """numba's default thread pool (workqueue) takes one parallel call at a time and kills
    the process on a second; concurrent runs from Python threads (Dask's threaded scheduler,
    a notebook) must neither crash nor change numbers. Run under workqueue, in a process of
    its own (the threading layer is fixed at a process's first parallel call)."""
    code = (
        "import numpy as np\n"
        "from concurrent.futures import ThreadPoolExecutor\n"
        "from granucoh.integrators import FixedStep\n"
        "from granucoh.scene import Scene\n"
        "m = Scene.paper('wall', 'sjkr', 500.0, v0=np.linspace(0.05, 0.5, 32)).model()\n"
        "alone = FixedStep(kernel='compiled').run(m)\n"
        "with ThreadPoolExecutor(4) as pool:\n"
        "    rs = list(pool.map(lambda _: FixedStep(kernel='compiled').run(m), range(8)))\n"
        "same = all(np.array_equal(np.nan_to_num(r.detach_time), np.nan_to_num(alone.detach_time))\n"
        "           and np.array_equal(r.reason, alone.reason) for r in rs)\n"
        "print('same' if same else 'different', int(alone.detached.sum()))\n")
    words = _fresh_process(code, env={"NUMBA_THREADING_LAYER": "workqueue"})
    assert words[0] == "same" and 0 < int(words[1]) < 32, words


@pytest.mark.parametrize("planar", [True, False], ids=["planar", "3d"])
@pytest.mark.parametrize("law,options,conventions", COHESION,
                         ids=[f"{c[0]}-{c[2]}" for c in COHESION])
def test_the_event_driven_right_hand_side_compiled_gives_the_numpy_runs(law, options,
                                                                        conventions, planar):
    """The event-driven integrator with its right-hand side and event values compiled takes
    the same steps, fires the same events and ends at the same times as on NumPy."""
    from granucoh.integrators import EventDriven

    # (the impulsive scene under VDW at rtol 1e-6 stops solve_ivp on both paths: "required
    # step size is less than spacing between numbers", at the jump at z_out)
    for kind, rolling in (("wall", "cdt"), ("impulsive", "none"))[:1 if law == "vdw" else 2]:
        theta = np.radians([0.0, 55.0]) if kind == "wall" else np.radians([20.0, 70.0])
        scene = Scene.paper(kind, law, 5000.0, v0=np.array([0.05, 0.6])[:, None],
                            theta=theta, rolling=rolling, planar=planar, restitution=0.8,
                            law_options=options, conventions=conventions)
        model = scene.model()
        fast = EventDriven(rtol=1e-6, kernel="compiled").run(model)
        ref = EventDriven(rtol=1e-6, kernel="numpy").run(model)
        assert fast.integrator["kernel"] == "compiled" and ref.integrator["kernel"] == "numpy"
        # round-off (JKR's powers, 1 ulp apart) moves an event located by root finding by
        # ~1e-10 relative, far inside the integrator's rtol, and can flip a step's acceptance
        _same(fast, ref, (kind, rolling), rtol=1e-9, work=0.05)
        assert 0 < np.count_nonzero(ref.detached) < ref.detached.size, kind


def test_the_event_driven_kernel_option_refuses_what_it_cannot_run():
    from granucoh.integrators import EventDriven

    base = Scene.paper("wall", "sjkr", 500.0, v0=0.2)
    own = attrs.evolve(base, cohesion=_OwnSjkr(base.cohesion.cohesion_energy_density))
    assert EventDriven().run(own.model()).integrator["kernel"] == "numpy"
    with pytest.raises(ValueError, match="kernel='compiled' cannot run this scene: .*own_sjkr"):
        EventDriven(kernel="compiled").run(own.model())
    recorded = EventDriven(kernel="auto").run(base.model(), record=True)
    assert recorded.integrator["kernel"] == "numpy" and recorded.trajectory is not None


def _fresh_process(code: str, pythonpath: str | None = None, env=None) -> list[str]:
    """``code`` run in a new interpreter (no kernel loaded yet; ``env`` added to the
    environment) that must succeed; its printed words."""
    import os
    import subprocess
    import sys

    env = {**os.environ, **(env or {})}
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + os.pathsep + env.get("PYTHONPATH", "")
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout.split()


def test_auto_loads_the_kernel_only_for_a_run_worth_it():
    """In a fresh process a small run stays on NumPy (loading numba costs more than it); a
    run of AUTO_WORK scene-steps or more takes the compiled path, and so does every run
    after it."""
    words = _fresh_process(
        "import sys, numpy as np\n"
        "from granucoh.integrators import FixedStep\n"
        "from granucoh.scene import Scene\n"
        "small = FixedStep().run(Scene.paper('wall', 'sjkr', 500.0, v0=0.2).model())\n"
        "print(small.integrator['kernel'], 'numba' in sys.modules)\n"
        "big = Scene.paper('wall', 'sjkr', 500.0, v0=np.full(20000, 0.2)).model()\n"
        "print(FixedStep().run(big).integrator['kernel'])\n"
        "print(FixedStep().run(Scene.paper('wall', 'sjkr', 500.0, v0=0.2).model())"
        ".integrator['kernel'])\n")
    assert words == ["numpy", "False", "compiled", "compiled"]


def test_a_numba_that_does_not_load_leaves_everything_on_numpy(tmp_path):
    """An installed numba that fails to import (built for another NumPy, say): "auto" runs
    on NumPy, "compiled" says why, and warm() reports it is not loaded."""
    fake = tmp_path / "numba"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('built for another NumPy')\n")
    words = _fresh_process(
        "import numpy as np\n"
        "from granucoh.integrators import EventDriven, FixedStep, compiled\n"
        "from granucoh.scene import Scene\n"
        "m = Scene.paper('wall', 'sjkr', 500.0, v0=np.full(4096, 0.2)).model()\n"
        "print(compiled.warm(), FixedStep().run(m).integrator['kernel'])\n"
        "one = Scene.paper('wall', 'sjkr', 500.0, v0=0.2).model()\n"
        "print(EventDriven(rtol=1e-5).run(one).integrator['kernel'])\n"
        "try:\n"
        "    FixedStep(kernel='compiled').run(m)\n"
        "except ValueError as e:\n"
        "    print('refused', 'does not load' in str(e))\n", pythonpath=str(tmp_path))
    assert words == ["False", "numpy", "numpy", "refused", "True"]
