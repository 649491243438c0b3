"""The contact-looped compiled kernel (granucoh.jit.looped): a model of any number of
contacts runs compiled, with the NumPy path's numbers.

Above ``compiled.WRITTEN_OUT`` contacts the fixed step runs a kernel whose state lives in
arrays and which loops over the contacts calling each one's generated function. To test it
on every kind of scene, the tests lower the threshold to 0, so that the paper's scenes run
on it too, and compare with the NumPy path: every stop rule (a bond, the first or all of
several, a rebound, a time), every kind of contact (a free sphere on a free one, on a fixed
one, on the wall), the three CDT treatments, planar and 3-D. Then the coated carrier, the
scene it is for: more contacts than the written-out kernel takes, compiled, one kernel for
any number of APIs.
"""

from __future__ import annotations

import attrs
import numpy as np
import pytest
from test_bodies import sphere_layout
from test_coated import two_apis
from test_compiled import TREATMENTS, _same, _scene

from granucoh.integrators import EventDriven, FixedStep, compiled
from granucoh.jit import looped
from granucoh.scene import Scene

pytestmark = pytest.mark.skipif(not compiled.available(), reason="numba is not installed "
                                "(pip install '.[fast]')")


@pytest.fixture
def everything_looped(monkeypatch):
    """Every model runs the contact-looped kernel (its threshold lowered to 0)."""
    monkeypatch.setattr(compiled, "WRITTEN_OUT", 0)
    monkeypatch.setattr(compiled, "_BY_SYSTEM", compiled.ByIdentity(256))


def _bonds_equal(a, b, rtol=1e-12):
    assert a.bonds.keys() == b.bonds.keys()
    for role, bond in a.bonds.items():
        assert np.array_equal(bond["broken"], b.bonds[role]["broken"]), role
        x, y = np.nan_to_num(bond["break_time"]), np.nan_to_num(b.bonds[role]["break_time"])
        assert np.allclose(x, y, rtol=rtol, atol=0.0), role


def _both(model, **stepper):
    runs = [FixedStep(kernel=k, **stepper).run(model) for k in ("compiled", "numpy")]
    assert runs[0].integrator["kernel"] == "compiled"
    kernel = compiled.kernel_for(model)
    assert kernel.generated.tables is not None  # the looped kernel ran, not the written-out
    return runs


@pytest.mark.parametrize("kind,rolling,planar", [("wall", "cdt", True), ("wall", "cdt", False),
                                                 ("impulsive", "none", True),
                                                 ("oblique", "cdt", False)])
def test_the_looped_kernel_gives_the_numpy_numbers_on_each_kind_of_contact(
        everything_looped, kind, rolling, planar):
    """A batch that detaches some members: the wall scene's three contacts (CDT on two of
    them), the impulsive scene's API on a fixed carrier, the oblique scene in 3-D; each
    CDT treatment in turn."""
    model = _scene(kind, "sjkr", {}, "paper", rolling, planar).model()
    for cdt in TREATMENTS if rolling == "cdt" else ("stick",):
        fast, ref = _both(model, dt=2e-7, cdt=cdt)
        _same(fast, ref, (kind, cdt))
        _bonds_equal(fast, ref)
        assert 0 < np.count_nonzero(ref.detached) < ref.detached.size


def _written_out_and_looped(model, monkeypatch):
    """The run of ``model`` on the written-out kernel, then on the looped one."""
    written = FixedStep(kernel="compiled").run(model)
    assert compiled.kernel_for(model).generated.tables is None
    monkeypatch.setattr(compiled, "WRITTEN_OUT", 0)
    monkeypatch.setattr(compiled, "_BY_SYSTEM", compiled.ByIdentity(256))
    run = FixedStep(kernel="compiled").run(model)
    assert compiled.kernel_for(model).generated.tables is not None
    monkeypatch.undo()
    return run, written


def test_every_stop_rule_gives_the_outcome_of_the_other_paths_on_the_looped_kernel(
        monkeypatch):
    """A rebound (stuck at the slow speed, off the wall at the fast one) and an end time
    against NumPy; the first of two bonds (head-on) and every bond (a two-API layout)
    against the written-out kernel, whose runs of them tests/test_head_on.py and
    tests/test_coated.py compare with NumPy (longer runs there)."""
    rebound = Scene.bodies(sphere_layout(rebound="sphere"), v0=np.array([0.002, 0.01])).model()
    timed = Scene.bodies(sphere_layout(time=2e-7), v0=0.001).model()
    with monkeypatch.context() as patch:
        patch.setattr(compiled, "WRITTEN_OUT", 0)
        patch.setattr(compiled, "_BY_SYSTEM", compiled.ByIdentity(256))
        for model, stepper in ((rebound, {}), (timed, {"dt": 1e-8})):
            fast, ref = _both(model, **stepper)
            _same(fast, ref, model.stop)
            _bonds_equal(fast, ref)
    assert fast.reason == "time" and rebound.stop.rebound == "sphere"
    head_on = Scene.paper("head_on", "jkr", 700, theta=np.radians([30.0, 64.0]),
                          v0=np.array([0.3, 2.0])[:, None]).model()
    two = Scene.bodies(two_apis("all"), v0=np.array([0.05, 0.5, 2.0])).model()
    for model in (head_on, two):
        run, written = _written_out_and_looped(model, monkeypatch)
        _same(run, written, model.stop)
        _bonds_equal(run, written)
    assert head_on.stop.mode == "first" and two.stop.mode == "all"
    assert run.detached.tolist() == [True, True, True]


def _coated(apis, time=None):
    model = Scene.paper("coated", "sjkr", 500.0, v0=0.5, apis=apis, planar=False).model()
    return model if time is None else attrs.evolve(model, stop=attrs.evolve(model.stop,
                                                                            time=time))


def test_a_coated_carrier_of_many_contacts_runs_compiled_with_the_numpy_numbers():
    """12 APIs, 19 contacts: the looped kernel (no threshold lowered), every bond's break as
    on NumPy, to round-off; the run ends at a time past the first breaks, which keeps the
    NumPy run short."""
    model = _coated(12, time=8e-6)
    assert len(model.system.contacts) > compiled.WRITTEN_OUT
    assert compiled.structure_why_not(model) is None
    fast, ref = _both(model)
    _same(fast, ref, "coated")
    _bonds_equal(fast, ref, rtol=1e-10)
    broken = sum(bool(b["broken"]) for b in ref.bonds.values())
    assert 0 < broken < 12, broken  # some bonds broke, some held: both branches compared


def test_one_looped_kernel_serves_a_carrier_with_any_number_of_apis():
    """Its source depends on the contacts' structures, not their number: 20 and 40 APIs run
    one compiled kernel, whose alike contacts share a few generated functions."""
    small, large = _coated(20), _coated(40)
    assert compiled.kernel_for(small).module is compiled.kernel_for(large).module
    functions, group, _ = looped.groups(large.system)
    assert len(functions) <= 4 < len(large.system.contacts) == len(group)
    assert compiled.kernel_for(small).generated.tables is not \
        compiled.kernel_for(large).generated.tables


def test_the_event_driven_integrator_runs_many_contacts_on_numpy_saying_why():
    model = _coated(20)
    fast, why = compiled.FastRates.build(model, (), 0, False)
    assert fast is None
    assert why == (f"its {len(model.system.contacts)} contacts are more than the compiled "
                   f"event-driven right-hand side is written out for "
                   f"({compiled.MAX_CONTACTS}); NumPy runs any number")
    with pytest.raises(ValueError, match="kernel='compiled' cannot run this scene: its 31 "
                                         "contacts are more than the compiled event-driven"):
        EventDriven(kernel="compiled").run(model)

