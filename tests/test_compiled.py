"""The compiled fast path (numba) against the NumPy reference: one source of physics.

The compiled path is generated from the very methods the NumPy path runs (granucoh.jit),
so the two must give the same numbers to round-off for every built-in law combination
(cohesion law and its options, rolling law and none, the Coulomb-cap and rolling-force
conventions, the three CDT treatments), planar and 3-D, on every kind of contact (a free
sphere on a free sphere, on a fixed one, on the wall); and so must a law a plugin author
writes — the example contact-law plugin, and a subclass of a built-in law that overrides
its methods — in a fresh process and after any kernel has been loaded. Then the fallbacks:
a law outside the kernel subset runs on NumPy with a note, ``kernel="compiled"`` refuses it
naming the function and line, a recorded run and a missing numba run on NumPy.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from typing import ClassVar

import attrs
import numpy as np
import pytest

from granucoh.integrators import EventDriven, FixedStep, compiled
from granucoh.integrators.result import NumericalError
from granucoh.laws.sjkr import Sjkr
from granucoh.scene import Scene
from stiff_hertz import StiffHertz

pytestmark = pytest.mark.skipif(not compiled.available(), reason="numba is not installed "
                                "(pip install '.[fast]')")

ROOT = Path(__file__).parent.parent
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
    """A batch that detaches some members, on each kind of contact: the wall scene's API
    (with CDT: on the carrier and the wall but none on the API–wall pair, mu_r = 0, a contact
    without a rolling slot beside two with one), the impulsive scene's API on a fixed
    carrier, the oblique scene (3-D)."""
    bond = np.array([500.0, 5000.0])
    speeds = np.linspace(0.03, 1.2, 4)[:, None, None]
    extra = {"wall": {"theta": np.radians([0.0, 60.0])[:, None]},
             "oblique": {"alpha": np.radians(40.0), "theta": np.radians([-30.0, 30.0])[:, None]},
             "impulsive": {"theta": np.radians([0.0, 50.0])[:, None]}}[kind]
    if kind == "wall" and rolling == "cdt":
        extra["pair_coefficients"] = {"api_wall": {"rolling_friction": 0.0}}
    return Scene.paper(kind, law, bond, v0=speeds, rolling=rolling, planar=planar,
                       restitution=0.8, law_options=options, conventions=conventions, **extra)


@pytest.mark.parametrize("planar", [True, False], ids=["planar", "3d"])
@pytest.mark.parametrize("law,options,conventions", COHESION,
                         ids=[f"{c[0]}-{c[2]}" for c in COHESION])
def test_every_builtin_law_combination_gives_the_numpy_numbers(law, options, conventions,
                                                               planar, request):
    """Every scene kind with CDT and without rolling resistance, the three CDT treatments
    taken in turn (they are run-time settings of one kernel). The other conventions change
    the laws' options, not the scene's structure: by default they run the wall and oblique
    scenes with CDT and the impulsive one without (every kind of contact, with and without a
    rolling slot), the whole product with --run-slow (each combination is a kernel to
    compile: about a minute more on two cores with the cache empty)."""
    everything = conventions == "paper" or request.config.getoption("--run-slow")
    n = 0
    for kind in ("wall", "impulsive", "oblique"):
        for rolling in ("cdt", "none"):
            if kind == "oblique" and planar:
                continue  # the oblique scene is 3-D
            if not everything and (rolling == "none") != (kind == "impulsive"):
                continue
            cdt = TREATMENTS[n % 3]
            n += 1
            model = _scene(kind, law, options, conventions, rolling, planar).model()
            fast = FixedStep(dt=2e-7, cdt=cdt, kernel="compiled").run(model)
            ref = FixedStep(dt=2e-7, cdt=cdt, kernel="numpy").run(model)
            assert fast.integrator["kernel"] == "compiled"
            assert ref.integrator["kernel"] == "numpy"
            _same(fast, ref, (kind, rolling, cdt))
            assert 0 < np.count_nonzero(ref.detached) < ref.detached.size, (kind, rolling)


def test_a_search_under_preferring_numpy_runs_on_numpy_after_a_compiled_one():
    """A search's prepared runs are kept per path: a command's --kernel numpy
    (compiled.preferring) is honoured even where the same scene and stepper ran compiled."""
    from granucoh.studies.escape import find_escape_velocity

    scene, stepper = Scene.paper("wall", "sjkr", 500.0), FixedStep()
    with compiled.preferring("compiled"):
        fast = find_escape_velocity(scene, stepper)
    with compiled.preferring("numpy"):
        ref = find_escape_velocity(scene, stepper)
    assert fast.integrator["kernel"] == "compiled" and ref.integrator["kernel"] == "numpy"
    assert float(fast.escape_velocity) == pytest.approx(float(ref.escape_velocity), rel=1e-12)


def test_a_prepared_single_run_gives_the_numpy_outcome():
    """A search's prepared runs at batch 1 (their own buffers, reused run after run) and of
    one row: the NumPy path's outcome at every speed, in any order."""
    for v0 in (0.3, np.array([0.3])):
        model = Scene.paper("wall", "sjkr", 500.0, v0=v0).model()
        prepared = FixedStep(dt=2e-7, kernel="compiled").prepare(model)
        for v in (0.3, 0.05, 0.16, 0.15, 0.3):
            got = prepared.detached(np.full(np.shape(v0), v) if np.ndim(v0) else v)
            ref = FixedStep(dt=2e-7, kernel="numpy").run(
                Scene.paper("wall", "sjkr", 500.0, v0=np.full(np.shape(v0), v)
                            if np.ndim(v0) else v).model()).detached
            assert np.shape(got) == np.shape(ref) and np.array_equal(got, ref), (v0, v)
        assert prepared.detached(0.31 if not np.ndim(v0) else np.array([0.31])) is None


def test_spin_and_impact_scenes_and_gravity_give_the_numpy_numbers():
    """Small batches (one thread) and the settings the product above leaves out: the spin
    scene, gravity with wall cohesion, the 'net' Coulomb cap."""
    net = {"contact": {"cap_force": "net"}}
    for scene in (Scene.paper("wall", "vdw", 5000.0, v0=np.linspace(0.05, 2.0, 6),
                              theta=np.radians(50.0), law_options=net, restitution=0.7),
                  Scene.paper("spin", "sjkr", 5000.0, v0=np.array([2e3, 2e4, 8e4])),
                  Scene.paper("wall", "jkr", 5000.0, v0=np.linspace(0.05, 2.0, 6),
                              gravity=True, wall_cohesion=True, restitution=0.5)):
        model = scene.model()
        fast = FixedStep(kernel="compiled").run(model)
        assert fast.integrator["kernel"] == "compiled"
        _same(fast, FixedStep(kernel="numpy").run(model), scene.kind)


def test_auto_takes_the_compiled_path_and_the_escape_velocity_is_unchanged():
    from granucoh.studies.escape import find_escape_velocity

    assert compiled.warm()  # asked for: "auto" compiles what its runs need
    scene = Scene.paper("wall", "sjkr", 500.0)
    fast = find_escape_velocity(scene, integrator=FixedStep())
    ref = find_escape_velocity(scene, integrator=FixedStep(kernel="numpy"))
    assert fast.integrator["kernel"] == "compiled" and ref.integrator["kernel"] == "numpy"
    assert float(fast.escape_velocity) == pytest.approx(float(ref.escape_velocity), rel=1e-12)
    assert float(fast.error_estimate) == pytest.approx(float(ref.error_estimate), rel=1e-9)


@pytest.mark.parametrize("given", ["0", "-2", "two", "1.5"])
def test_a_bad_thread_count_is_refused_naming_it(monkeypatch, given):
    monkeypatch.setenv("GRANUCOH_THREADS", given)
    with pytest.raises(ValueError, match=f"GRANUCOH_THREADS must be a whole number >= 1, got "
                                         f"'{given}'"):
        compiled.threads()


def test_the_numbers_do_not_depend_on_the_thread_count(monkeypatch):
    model = Scene.paper("wall", "sjkr", 500.0, v0=np.linspace(0.05, 0.5, 64),
                        theta=np.radians(30.0)).model()
    runs = []
    for n in ("1", "2", "3"):
        monkeypatch.setenv("GRANUCOH_THREADS", n)
        runs.append(FixedStep(kernel="compiled").run(model))
    for key in ("detached", "detach_time", "leave_time", "end_time"):
        values = [np.nan_to_num(getattr(r, key)) for r in runs]
        assert all(np.array_equal(values[0], v) for v in values[1:]), key


# --- laws a plugin author writes ---------------------------------------------------------------
@attrs.frozen
class DoubledHertz(StiffHertz):
    """Hertz–Mindlin with the elastic force, its potential and both stiffnesses doubled, by
    calling the parent's methods (what a plugin author writes; tests/stiff_hertz.py doubles
    all but the tangential stiffness)."""

    name: ClassVar[str] = "doubled_hertz"

    def tangential_stiffness(self, overlap, pair, contact_radius=None):
        return 2.0 * super().tangential_stiffness(overlap, pair, contact_radius)


@attrs.frozen
class DoubledHertzWithKernel(DoubledHertz):
    """The same, with a compiled form of the kind the old integer-code hook took: the
    engine must take the law's own methods, never an inherited formula."""

    name: ClassVar[str] = "doubled_hertz_kernel"

    def kernel(self, pair):
        return getattr(super(), "kernel", lambda _: (0, (0.0,)))(pair)


def _lsd():
    sys.path.insert(0, str(ROOT / "plugins" / "granucoh-lsd"))
    try:
        from granucoh_lsd import LinearSpringDashpot
    finally:
        sys.path.pop(0)
    return LinearSpringDashpot


@pytest.mark.parametrize("law", ["doubled", "doubled-kernel", "lsd"])
def test_a_plugin_law_runs_compiled_and_gives_the_numpy_numbers(law):
    contact = {"doubled": DoubledHertz, "doubled-kernel": DoubledHertzWithKernel,
               "lsd": _lsd()}[law]()
    cohesion = "vdw" if law == "lsd" else "sjkr"
    for kind, planar in (("wall", True), ("wall", False), ("impulsive", True)):
        scene = Scene.paper(kind, cohesion, 500.0, v0=np.geomspace(2e-4, 1.0, 8),
                            theta=np.radians(30.0), contact=contact, restitution=0.8,
                            planar=planar)
        model = scene.model()
        assert compiled.why_not(model) is None
        fast = FixedStep(dt=1e-7, kernel="compiled").run(model)
        _same(fast, FixedStep(dt=1e-7, kernel="numpy").run(model), (law, kind, planar))
        assert 0 < np.count_nonzero(fast.detached) < 8
    impulsive = Scene.paper("impulsive", cohesion, 500.0, v0=np.array([2e-4, 0.5]),
                            theta=np.radians(30.0), contact=contact, restitution=0.8).model()
    events = EventDriven(rtol=1e-6, kernel="compiled").run(impulsive)
    _same(events, EventDriven(rtol=1e-6, kernel="numpy").run(impulsive), law, rtol=1e-9,
          work=0.05)
    assert events.detached.tolist() == [False, True]


def _fresh_process(code: str, pythonpath: str | None = None, env=None, check=True):
    """``code`` run in a new interpreter (no kernel loaded yet; ``env`` added to the
    environment); its printed words (and the finished process where ``check`` is False)."""
    env = {**os.environ, **(env or {})}
    paths = [str(ROOT / "tests"), str(ROOT / "plugins" / "granucoh-lsd")]
    if pythonpath:
        paths.insert(0, pythonpath)
    env["PYTHONPATH"] = os.pathsep.join(paths + [env.get("PYTHONPATH", "")])
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600)
    if not check:
        return run
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout.split()


SEARCH = (
    "import sys, numpy as np\n"
    "from granucoh.studies.escape import find_escape_velocity\n"
    "from granucoh.integrators import EventDriven, FixedStep, compiled\n"
    "from granucoh.scene import Scene\n"
    "from test_compiled import DoubledHertz, DoubledHertzWithKernel\n"
    "from granucoh_lsd import LinearSpringDashpot\n"
    "law = {'doubled': DoubledHertz, 'kernel': DoubledHertzWithKernel,\n"
    "       'lsd': LinearSpringDashpot}[sys.argv[1] if len(sys.argv) > 1 else LAW]()\n"
    "coh = 'vdw' if isinstance(law, LinearSpringDashpot) else 'sjkr'\n"
    "scene = Scene.paper('impulsive', coh, 500.0, contact=law, theta=np.pi / 2)\n"
    "if WARM:\n"
    "    compiled.warm()\n"
    "    FixedStep(kernel='compiled').run(Scene.paper('wall', 'sjkr', 500.0, v0=0.1).model())\n"
    "for integ in PATHS:\n"
    "    r = find_escape_velocity(scene, integ, accuracy=0.002)\n"
    "    print(integ.kernel, r.integrator['kernel'], repr(float(r.escape_velocity)),\n"
    "          repr(float(r.error_estimate)))\n")


@pytest.mark.parametrize("law", ["doubled", "kernel", "lsd"])
def test_the_same_escape_velocity_on_every_path_fresh_or_after_a_kernel_has_loaded(law):
    """The issue's check: the doubled-stiffness subclass (with and without an inherited
    compiled form) and the example plugin give one v_e, to the search's tolerance, on NumPy,
    compiled and event-driven, in a fresh process and after another kernel has loaded."""
    results = []
    for warm in (False, True):
        code = SEARCH.replace("LAW", repr(law)).replace("WARM", str(warm)).replace(
            "PATHS", "(FixedStep(kernel='numpy'), FixedStep(kernel='auto'), "
            "FixedStep(kernel='compiled'), EventDriven(kernel='compiled', rtol=1e-8))")
        words = _fresh_process(code)
        rows = [words[i:i + 4] for i in range(0, len(words), 4)]
        assert [r[1] for r in rows] == ["numpy", "compiled" if warm else "numpy", "compiled",
                                       "compiled"], rows
        results += [(float(r[2]), float(r[3])) for r in rows]
    v0, e0 = results[0]
    for v, e in results:
        assert abs(v - v0) <= max(e, e0), (results, law)


# --- fallbacks and refusals ---------------------------------------------------------------------
@attrs.frozen
class NotASubsetSjkr(Sjkr):
    """A plugin-style law whose force leaves the kernel subset (a Python loop over the
    batch): it runs on NumPy, everywhere."""

    name: ClassVar[str] = "loop_sjkr"

    def cohesive_force(self, overlap, pair):
        values = [self.cohesion_energy_density * math.pi * pair.effective_radius * max(d, 0.0)
                  for d in np.atleast_1d(overlap)]
        return np.reshape(values, np.shape(overlap))


def test_a_law_outside_the_kernel_subset_runs_on_numpy_with_a_note_and_is_refused_compiled():
    base = Scene.paper("wall", "sjkr", 500.0, v0=0.2)
    model = attrs.evolve(base, cohesion=NotASubsetSjkr(
        base.cohesion.cohesion_energy_density)).model()
    why = compiled.why_not(model)
    assert why is not None and "cohesive_force" in why and "line" in why, why
    compiled.warm()
    with pytest.warns(compiled.CompileNote, match="runs on NumPy, not compiled: .*cohesive"):
        assert FixedStep().run(model).integrator["kernel"] == "numpy"
    with pytest.raises(ValueError, match="kernel='compiled' cannot run this scene: .*cohesive"):
        FixedStep(kernel="compiled").run(model)
    with pytest.raises(ValueError, match="kernel='compiled' cannot run this scene"):
        EventDriven(kernel="compiled").run(model)
    assert EventDriven(rtol=1e-5).run(model).integrator["kernel"] == "numpy"


def test_the_kit_checks_a_law_on_the_compiled_path():
    """``testing.check_law_compiles``: what a plugin author calls to know the law runs
    compiled with the NumPy numbers, and why not where it does not."""
    from granucoh.studies import testing

    assert testing.check_law_compiles(contact=DoubledHertz()) == "compiled"
    loop = NotASubsetSjkr(Scene.paper("wall", "sjkr", 500.0).cohesion.cohesion_energy_density)
    with pytest.raises(AssertionError, match="does not run compiled: .*cohesive_force, line"):
        testing.check_law_compiles(cohesion=loop)


def test_generated_code_numba_refuses_runs_on_numpy_with_the_reason(monkeypatch):
    """Where numba's own compile fails on the generated code (a bug of the generator or a
    numba limit), ``auto`` runs on NumPy with the one-line note and "compiled" refuses it;
    never numba's traceback."""
    from numba.core.errors import TypingError

    from granucoh.jit import cache

    def broken(module, compile_now, what):
        raise TypingError("Cannot unify float64 and none")

    # a structure of its own (an option no other test of this process compiles in 3-D here)
    model = Scene.paper("impulsive", "jkr", 700.0, v0=np.array([0.1, 0.2]), planar=False,
                        law_options={"cohesion": {"break_at": "pull_off_force"}},
                        rolling="none").model()
    kernel = compiled.kernel_for(model)
    if getattr(kernel.module, "_granucoh_compiled", False):
        pytest.skip("this structure was compiled earlier in the process")
    monkeypatch.setattr(cache, "compile_in_the_open", broken)
    with pytest.raises(ValueError, match="cannot run this scene: .*numba cannot compile .*"
                                         "TypingError: Cannot unify"):
        FixedStep(kernel="compiled").run(model)
    compiled.warm()
    with pytest.warns(compiled.CompileNote, match="numba cannot compile"):
        assert FixedStep().run(model).integrator["kernel"] == "numpy"
    kernel.failed = None  # (the process's later tests compile it for real)


def test_a_kernel_is_reused_only_for_models_of_the_same_structure():
    """The guards: another Bond number reuses a kernel; another option of a law (a formula
    chosen by it) gets its own."""
    one = Scene.paper("wall", "sjkr", 500.0, v0=0.3).model()
    other = Scene.paper("wall", "sjkr", 5000.0, v0=0.3).model()
    lens = Scene.paper("wall", "sjkr", 500.0, v0=0.3, law_options={"area": "lens"}).model()
    assert compiled.kernel_for(one) is compiled.kernel_for(other)
    assert compiled.kernel_for(one) is not compiled.kernel_for(lens)
    assert compiled.kernel_for(one).fits(other.system)
    assert not compiled.kernel_for(one).fits(lens.system)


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
    """Concurrent runs from Python threads (Dask's threaded scheduler, a notebook) must
    neither crash nor change numbers."""
    from concurrent.futures import ThreadPoolExecutor

    m = Scene.paper("wall", "sjkr", 500.0, v0=np.linspace(0.05, 0.5, 32)).model()
    alone = FixedStep(kernel="compiled").run(m)
    with ThreadPoolExecutor(4) as pool:
        runs = list(pool.map(lambda _: FixedStep(kernel="compiled").run(m), range(8)))
    for r in runs:
        assert np.array_equal(np.nan_to_num(r.detach_time), np.nan_to_num(alone.detach_time))
        assert np.array_equal(r.reason, alone.reason)
    assert 0 < int(alone.detached.sum()) < 32


@pytest.mark.parametrize("planar", [True, False], ids=["planar", "3d"])
@pytest.mark.parametrize("law,options,conventions", COHESION,
                         ids=[f"{c[0]}-{c[2]}" for c in COHESION])
def test_the_event_driven_right_hand_side_compiled_gives_the_numpy_runs(law, options,
                                                                        conventions, planar):
    """The event-driven integrator with its right-hand side and event values compiled takes
    the same steps, fires the same events and ends at the same times as on NumPy."""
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


def test_auto_loads_numba_only_for_a_run_worth_it():
    """In a fresh process a small run stays on NumPy (loading numba costs more than it); a
    run of AUTO_WORK scene-steps or more, whose kernel is compiled already, takes the
    compiled path, and so does every run after it."""
    FixedStep(kernel="compiled").run(Scene.paper("wall", "sjkr", 500.0, v0=0.2).model())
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


# --- compiling in the open ----------------------------------------------------------------------
COMPILE = ("import numpy as np\n"
           "from granucoh.integrators import FixedStep\n"
           "from granucoh.scene import Scene\n"
           "m = Scene.paper('impulsive', 'vdw', 500.0, v0=np.linspace(0.01, 0.1, 3),\n"
           "                theta=0.7, restitution=0.9, rolling='none').model()\n"
           "print(FixedStep(kernel='compiled').run(m).integrator['kernel'])\n")


def test_a_first_compile_says_so_and_a_later_process_reuses_the_cache(tmp_path):
    env = {"GRANUCOH_CACHE_DIR": str(tmp_path)}
    first = _fresh_process(COMPILE, env=env, check=False)
    assert first.returncode == 0 and first.stdout.split() == ["compiled"], first.stderr
    assert "granucoh: compiling the fast path" in first.stderr
    assert "once per install" in first.stderr
    second = _fresh_process(COMPILE, env=env, check=False)
    assert second.returncode == 0 and second.stdout.split() == ["compiled"]
    assert "compiling" not in second.stderr, second.stderr


def test_ctrl_c_during_a_compile_stops_it_at_once(tmp_path):
    """SIGINT while the first compile runs: the command exits 130 with one line, at once."""
    import signal
    import time

    env = {**os.environ, "GRANUCOH_CACHE_DIR": str(tmp_path),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    process = subprocess.Popen([sys.executable, "-m", "granucoh", "escape", "--scene",
                                "impulsive", "--law", "jkr", "--bond", "700", "--rolling",
                                "none", "--kernel", "compiled"], env=env,
                               stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    seen = ""
    while "compiling" not in seen and time.time() < deadline:
        seen += process.stderr.readline()
    assert "compiling" in seen, seen
    time.sleep(1.0)
    start = time.time()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, (out, err)
    assert time.time() - start < 10
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 2, err


# --- choosing the path: every command that simulates --------------------------------------------
@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_escape_json_says_which_path_took_every_run(kernel, capsys):
    import json

    from granucoh.cli import main

    assert main(["escape", "--scene", "impulsive", "--law", "vdw", "--bond", "500",
                 "--rolling", "none", "--kernel", kernel, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["kernel"] == kernel
    runs = sum(n for level in result["levels"] for path, n in level["runs_by_kernel"].items()
               if path == kernel)
    assert runs == result["simulations"] > 0


def test_a_commands_kernel_reaches_the_steppers_it_builds_itself():
    """``preferring`` (the figures' --kernel): an "auto" stepper takes the command's choice; an
    explicit one keeps its own."""
    model = Scene.paper("impulsive", "vdw", 500.0, v0=0.05, rolling="none").model()
    with compiled.preferring("numpy"):
        assert FixedStep().run(model).integrator["kernel"] == "numpy"
        assert FixedStep(kernel="compiled").run(model).integrator["kernel"] == "compiled"
    with compiled.preferring("compiled"):  # whatever "auto" would do with this small run
        assert FixedStep().run(model).integrator["kernel"] == "compiled"
    with pytest.raises(ValueError, match="kernel must be one of"):
        with compiled.preferring("gpu"):
            pass
