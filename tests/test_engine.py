"""The DEM engine: reduced models, both integrators against physics with known answers."""

import math

import attrs
import numpy as np
import pytest

import granucoh
from granucoh import Jkr, Sjkr, analytic
from granucoh.studies.escape import BracketError, find_escape_velocity
from granucoh.integrators import EventDriven, FixedStep, NumericalError
from granucoh.laws import NoRollingResistance
from granucoh.scene import Scene


def paper(kind="wall", **kw):
    return Scene.paper(kind, **kw)


# --- model no more than the scene needs ------------------------------------------------


def test_state_size_and_evaluated_terms_per_scene():
    wall = paper("wall").model().describe()
    assert wall["state_size"] == 2 * 5 + 3  # two free bodies, one spring per contact
    assert wall["free_bodies"] == ["api", "carrier"] and wall["fixed_bodies"] == ["wall"]
    assert wall["contacts"] == {"api-carrier": ["hertz", "sjkr", "tangential", "cdt"],
                                "carrier-wall": ["hertz", "tangential", "cdt"],
                                "api-wall": ["hertz", "tangential", "cdt"]}
    imp = paper("impulsive").model().describe()
    assert imp["state_size"] == 5 + 1 and imp["fixed_bodies"] == ["carrier"]
    assert imp["contacts"] == {"api-carrier": ["hertz", "sjkr", "tangential", "cdt"]}
    # zero coefficients are not evaluated; e < 1 switches damping on
    lean = paper("impulsive", rolling="none", static_friction=0.0).model()
    assert lean.describe()["contacts"] == {"api-carrier": ["hertz", "sjkr"]}
    assert lean.state_size == 5
    assert paper("impulsive", rolling_friction=0.0).model().describe()["contacts"][
        "api-carrier"] == ["hertz", "sjkr", "tangential"]
    assert "damping" in paper("wall", restitution=0.8).model().describe()["contacts"]["carrier-wall"]
    null = Scene("impulsive", Sjkr(0.0), v0=1.0).model().describe()
    assert null["contacts"]["api-carrier"][0] == "hertz" and "sjkr" not in null["contacts"]["api-carrier"]
    jkr = paper("wall", law="jkr").model().describe()["contacts"]["api-carrier"]
    assert jkr[0] == "jkr" and "hertz" not in jkr  # JKR replaces the Hertz repulsion
    slide = Scene("slide", Sjkr(0.0), v0=0.01, gravity=True).model().describe()
    assert slide["state_size"] == 6 and slide["gravity"] is True


@pytest.mark.parametrize("kwargs,match", [
    (dict(kind="wall", v0=0.0), "v0 must be finite and > 0"),
    (dict(kind="wall", v0=-1.0), "v0 must be finite and > 0"),
    (dict(kind="wall", v0=1.0, theta=-0.1), r"theta must be in \[0, pi/2\] rad"),
    (dict(kind="impulsive", v0=1.0, theta=2.0), r"theta must be in \[0, pi/2\] rad"),
    (dict(kind="wall", v0=1.0, theta=math.radians(80)), r"theta must be <= 64\.\d\d deg"),
    (dict(kind="wall", v0=1.0, watch=0.0), "watch must be finite and > 0"),
    (dict(kind="wall", v0=1.0, restitution=0.0), r"restitution must be in \[0.001, 1\]"),
    (dict(kind="wall", v0=1.0, static_friction=-1.0), "static_friction must be finite and >= 0"),
    (dict(kind="slide", v0=1.0), "gravity must be True in the slide scene"),
    (dict(kind="slide", v0=1.0, gravity=True, static_friction=0.0), "static_friction must be > 0"),
    (dict(kind="orbit", v0=1.0), "kind must be one of"),
])
def test_bad_scene_input(kwargs, match):
    kind = kwargs.pop("kind")
    with pytest.raises(ValueError, match=match):
        Scene(kind, Sjkr.from_bond(500, granucoh.paper_pair()), **kwargs)


def test_bad_integrator_input():
    with pytest.raises(ValueError, match="dt must be finite and > 0"):
        FixedStep(dt=0.0)
    with pytest.raises(ValueError, match="cdt must be one of 'stick', 'limiter', 'bare'"):
        FixedStep(cdt="smooth")
    with pytest.raises(ValueError, match="method must be one of"):
        EventDriven(method="Euler")
    with pytest.raises(ValueError, match=r"rtol must be in \[1e-13, 0.1\]"):
        EventDriven(rtol=0.5)
    with pytest.raises(ValueError, match="atol must be finite and > 0"):
        EventDriven(atol=-1.0)


# --- energy --------------------------------------------------------------------------


@pytest.mark.parametrize("v0", [0.1, 0.3])  # stays / detaches
def test_energy_conserved_adaptive(v0):
    s = paper("wall", v0=v0, rolling="none", static_friction=0.0)  # e = 1
    r = EventDriven(rtol=1e-8).run(s.model(), record=True)
    e = r.trajectory.energy["total"]
    assert np.max(np.abs(e - e[0])) <= 1e-6 * e[0]
    assert r.detached == (v0 > 0.2)


def test_energy_fixed_step_bounded_not_drifting():
    # an API orbiting a fixed carrier for many normal periods: Verlet's energy error
    # oscillates within a bound and does not grow
    s = paper("impulsive", v0=0.1, rolling="none", static_friction=0.0, watch=40.0)
    r = FixedStep(record_every=1).run(s.model())
    assert not r.detached
    e = r.trajectory.energy["total"]
    err = (e - e[0]) / e[0]
    assert np.max(np.abs(err)) < 1e-3
    third = len(err) // 3
    assert abs(np.mean(err[-third:]) - np.mean(err[:third])) < 1e-2 * np.max(np.abs(err))


def test_ledger_closes_with_friction_and_rolling():
    s = paper("wall", v0=0.1, restitution=0.7)
    for integ in (FixedStep(dt=1e-7, record_every=1), EventDriven(rtol=1e-9)):
        e = integ.run(s.model(), record=True).trajectory.energy
        assert e["damping"][-1] > 0 and e["rolling"][-1] > 0  # something was dissipated
        assert abs(e["total"][-1] - e["total"][0]) <= 1e-3 * e["total"][0]


# --- physics with known answers ---------------------------------------------------------


@pytest.mark.parametrize("mu", [0.1, 0.45, 0.9])
def test_appendix_a_pure_rolling_at_five_sevenths(mu):
    s = Scene("slide", Sjkr(0.0), v0=0.01, gravity=True, static_friction=mu,
              rolling=NoRollingResistance())
    for integ in (FixedStep(record_every=25), EventDriven(rtol=1e-8)):
        if isinstance(integ, EventDriven) and mu < 0.45:
            continue  # slow friction: many Mindlin oscillations, checked by Verlet
        tr = integ.run(s.model(), record=True).trajectory
        vx, omega = tr.vx[-1, 0], tr.omega[-1, 0]
        assert vx / 0.01 == pytest.approx(5 / 7, rel=0.01)  # Eq. A18
        assert omega * 5e-6 == pytest.approx(vx, rel=0.01)  # rolling without slip


def test_fig5_equatorial_api_orbits_at_ten_sevenths():
    s = paper("wall", bond=33_520, v0=1.0, rolling="none")
    r = FixedStep(dt=3e-7, record_every=10).run(s.model())  # inside the stability limit
    assert not r.detached and r.reason == "watch"
    assert r.trajectory.relative_speed[-1] == pytest.approx(10 / 7, rel=0.02)  # App. A, Fig. 5c
    assert r.trajectory.omega[-1, 0] == pytest.approx(286_000, rel=0.02)  # Sec. 3.4


def test_impulsive_south_pole_matches_eq17():
    s = paper("impulsive", v0=1.0, theta=math.pi / 2)
    v_sp = analytic.south_pole_escape_velocity(s.cohesion, s.api_carrier_pair())
    r = find_escape_velocity(s, EventDriven(rtol=1e-8), estimate=False, tol=2e-3 * v_sp,
                             bracket=(0.8 * v_sp, 1.25 * v_sp), points=4)
    assert r.escape_velocity == pytest.approx(v_sp, rel=0.01)


def test_integrators_agree_on_table_3():
    """Both integrators, converged settings: within the search accuracy of each other."""
    bonds = np.array([500.0, 5000.0, 33_520.0, 50_000.0])
    tol = 0.01
    for rolling in ("cdt", "none"):
        s = paper("wall", bond=bonds, rolling=rolling)
        fixed = find_escape_velocity(s, FixedStep(dt=3e-7), estimate=False, tol=tol)
        # start the adaptive search from the fixed-step bracket, widened by 2 tol
        ivp = find_escape_velocity(s, EventDriven(rtol=1e-7, method="RK45"),
                                   estimate=False, tol=tol,
                                   bracket=(fixed.low - 2 * tol, fixed.high + 2 * tol), points=4)
        np.testing.assert_allclose(ivp.escape_velocity, fixed.escape_velocity, atol=tol)
        assert fixed.monotonic.all() and ivp.monotonic.all()


@pytest.mark.parametrize("theta_deg", [33.75, 56.25])
def test_integrators_agree_where_the_normal_force_drops_during_slip(theta_deg):
    """Regression: the event-driven slip mode once froze the spring, so a shrinking Coulomb
    limit let the friction force push along the motion (the API then left at 0.4 % below
    Eq. 24). Both integrators must match Eq. 24 here, and friction must dissipate."""
    s = paper("impulsive", v0=1.0, theta=math.radians(theta_deg))
    eq24 = float(analytic.escape_velocity(s.cohesion, s.api_carrier_pair(), math.radians(theta_deg)))
    for integ in (FixedStep(dt=1e-7), EventDriven(rtol=1e-8)):
        r = find_escape_velocity(s, integ, estimate=False, tol=2e-4 * eq24,
                                 bracket=(0.9 * eq24, 1.1 * eq24), points=4)
        assert r.escape_velocity == pytest.approx(eq24, rel=1e-3)
        run = integ.run(attrs.evolve(s, v0=0.99 * eq24).model(), record=True)
        assert run.trajectory.energy["tangential"][-1] >= 0.0


def test_paper_table_3_at_bond_500():
    # the paper's Table 3 first row, both with and without rolling friction: 0.15 m/s
    for rolling in ("cdt", "none"):
        r = find_escape_velocity(paper("wall", bond=500.0, rolling=rolling))
        assert round(float(r.escape_velocity), 2) == 0.15
        assert r.high - r.low <= 0.01


# --- outcome, stop rule, batches ------------------------------------------------------


def test_stop_rule_and_outcome():
    stays = FixedStep().run(paper("wall", v0=0.1).model())
    assert not stays.detached and stays.reason == "watch" and np.isnan(stays.detach_time)
    assert stays.end_time == pytest.approx(stays.leave_time + stays.characteristic_time,
                                           abs=stays.integrator["dt"])
    goes = FixedStep().run(paper("wall", v0=0.3).model())
    assert goes.detached and goes.reason == "detached" and goes.detach_time <= goes.end_time
    # a longer watch does not change the escape velocity (the API is not re-captured)
    base = find_escape_velocity(paper("wall"), estimate=False, tol=0.002)
    longer = find_escape_velocity(paper("wall", watch=4.0), estimate=False, tol=0.002)
    assert longer.escape_velocity == base.escape_velocity


def test_batch_equals_single_runs_and_is_deterministic():
    speeds = np.array([0.12, 0.16, 0.3])
    batch = FixedStep().run(paper("wall", v0=speeds).model())
    for i, v0 in enumerate(speeds):
        one = FixedStep().run(paper("wall", v0=v0).model())
        assert one.detached == batch.detached[i]
        assert np.array_equal(np.nan_to_num(one.detach_time), np.nan_to_num(batch.detach_time[i]))
    again = FixedStep().run(paper("wall", v0=speeds).model())
    assert np.array_equal(np.nan_to_num(again.detach_time), np.nan_to_num(batch.detach_time))


def test_jkr_and_vdw_scenes_detach_where_their_law_breaks():
    for law in ("jkr", "vdw"):
        s = paper("impulsive", law=law, v0=1.0, theta=math.pi / 2)
        v_sp = analytic.south_pole_escape_velocity(s.cohesion, s.api_carrier_pair())
        r = EventDriven(rtol=1e-8).run(attrs.evolve(s, v0=1.02 * v_sp).model())
        assert r.detached
        r = EventDriven(rtol=1e-8).run(attrs.evolve(s, v0=0.98 * v_sp).model())
        assert not r.detached


def test_divergence_is_reported(monkeypatch):
    """A non-finite state is caught at once, with the time and the batch element."""
    from granucoh.model.system import System

    real = System.assemble
    calls = {"n": 0}

    def poisoned(self, state, *args, **kw):
        calls["n"] += 1
        ev = real(self, state, *args, **kw)
        if calls["n"] == 5:
            ev.acc = ev.acc.copy()
            ev.acc[0, -1, 1] = np.inf  # body 0 of batch element 1 blows up at step 4
        return ev

    monkeypatch.setattr(System, "assemble", poisoned)
    with pytest.raises(NumericalError, match=r"non-finite state at t = 2\.4e-06 s \(step 4, "
                                             r"dt = 6e-07 s\) in batch element\(s\) \[\[1\]\]"):
        FixedStep(dt=6e-7, kernel="numpy").run(paper("wall", v0=np.array([0.1, 0.2, 0.3])).model())


# --- the search on synthetic outcomes ------------------------------------------------------


@attrs.frozen
class Threshold:
    """A stand-in integrator: detached wherever ``rule(v0)`` holds."""

    rule: object

    def run(self, model):
        return type("R", (), {"detached": self.rule(np.asarray(model.scene.v0))})()

    def settings(self):
        return {"integrator": "synthetic"}


def test_bisection_and_multisection_converge_to_the_threshold():
    s = paper("wall", bond=np.array([500.0, 5000.0]))
    for method, points in (("bisection", 1), ("multisection", 8)):
        r = find_escape_velocity(s, Threshold(lambda v: v > 0.4321), tol=1e-3, method=method,
                                 points=points, bracket=(0.1, 1.0))
        assert np.all(r.low <= 0.4321) and np.all(r.high > 0.4321)
        assert np.all(r.high - r.low <= 1e-3) and r.monotonic.all()
    assert find_escape_velocity(s, Threshold(lambda v: v > 0.4321), tol=1e-3, method="bisection",
                                bracket=(0.1, 1.0)).rounds > r.rounds


def test_bracket_is_widened_and_checked():
    s = paper("wall")
    r = find_escape_velocity(s, Threshold(lambda v: v > 3.0), tol=1e-2, bracket=(0.1, 0.2))
    assert r.low < 3.0 < r.high
    with pytest.raises(BracketError, match="the bracket does not hold"):
        find_escape_velocity(s, Threshold(lambda v: np.zeros_like(v, bool)), bracket=(0.1, 0.2),
                             max_expand=3)


def test_non_monotonic_outcome_is_reported():
    window = lambda v: ((v > 0.25) & (v < 0.45)) | (v > 0.6)  # noqa: E731
    r = find_escape_velocity(paper("wall"), Threshold(window), tol=1e-3, bracket=(0.1, 1.0),
                             points=8)
    assert not r.monotonic and r.flips
    assert all(0.45 <= v <= 0.6 for _, v in r.flips)
    assert 0.25 <= r.escape_velocity <= 0.251  # the lowest detaching speed


def test_search_bad_input():
    s = paper("wall")
    with pytest.raises(ValueError, match="method must be one of"):
        find_escape_velocity(s, method="golden")
    with pytest.raises(ValueError, match="tol must be finite and > 0"):
        find_escape_velocity(s, tol=0.0)
    with pytest.raises(ValueError, match="bracket must have low < high"):
        find_escape_velocity(s, bracket=(1.0, 0.5))
    with pytest.raises(ValueError, match=r"points must be a whole number in \[1, 1024\]"):
        find_escape_velocity(s, points=0)


def test_trajectory_csv(tmp_path):
    r = FixedStep(record_every=1).run(paper("wall", v0=0.2).model())
    path = tmp_path / "h.csv"
    r.trajectory.to_csv(path)
    header = path.read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "api_x", "carrier_x"] and "overlap_api-carrier" in header
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (len(r.trajectory.time), len(header))
    d_e = Sjkr.from_bond(500, granucoh.paper_pair()).equilibrium_overlap(granucoh.paper_pair())
    assert data[0, header.index("overlap_api-carrier")] == pytest.approx(d_e, rel=1e-8)
    assert data[0, header.index("carrier_vz")] == -0.2


def test_jkr_law_in_wall_scene_runs_with_both_integrators():
    s = paper("wall", law="jkr", bond=500.0, v0=0.5)
    a = FixedStep(dt=1e-7).run(s.model())
    b = EventDriven(rtol=1e-8).run(s.model())
    assert a.detached == b.detached
    assert isinstance(s.cohesion, Jkr)


def test_full_3d_model_gives_the_planar_answer():
    planar = paper("wall", v0=np.array([0.14, 0.16, 0.5]))
    full = attrs.evolve(planar, planar=False)
    assert planar.model().state_size == 13 and full.model().state_size == 2 * 9 + 3 * 3
    a = FixedStep(record_every=1).run(planar.model())
    b = FixedStep(record_every=1).run(full.model())
    assert np.array_equal(a.detached, b.detached)
    np.testing.assert_allclose(np.nan_to_num(a.detach_time), np.nan_to_num(b.detach_time),
                               rtol=1e-12)
    np.testing.assert_allclose(b.trajectory.omega, a.trajectory.omega, rtol=1e-9, atol=1e-9)
    e = b.trajectory.energy["total"]
    assert np.all(np.abs(e - e[0]) <= 1e-3 * e[0])
    # the event-driven integrator runs the same 3-D model (planar=False) and agrees
    c = EventDriven(rtol=1e-9).run(attrs.evolve(planar, v0=0.5).model())
    d = EventDriven(rtol=1e-9).run(attrs.evolve(full, v0=0.5).model())
    assert bool(c.detached) and bool(d.detached)
    assert float(d.detach_time) == pytest.approx(float(c.detach_time), rel=1e-7)


def test_fig3_trends_lower_restitution_and_higher_friction_hold_the_api():
    # Sec. 3.3: lower e (more damping) and higher mu_s raise the escape velocity
    e = np.array([0.6, 0.8, 1.0])[:, None]
    mu = np.array([0.1, 0.9])[None, :]
    r = find_escape_velocity(paper("wall", restitution=e, static_friction=mu), FixedStep(dt=3e-7),
                             estimate=False, tol=0.002)
    assert r.escape_velocity.shape == (3, 2)
    assert np.all(np.diff(r.escape_velocity, axis=0) < 0)  # rising e: lower escape velocity
    assert np.all(r.escape_velocity[:, 1] > r.escape_velocity[:, 0])  # higher friction: higher


def test_event_driven_members_over_worker_processes_give_the_same_numbers():
    # the members of a batch are independent runs: spread over two processes they must give
    # exactly the numbers of one process, and a worker's failure the same one-line error
    scene = Scene.paper("impulsive", "sjkr", 500.0, v0=np.array([0.15, 0.3, 0.6]),
                        theta=math.radians(20.0), watch=0.5)
    alone = EventDriven(rtol=1e-6).run(scene.model())
    spread = EventDriven(rtol=1e-6, workers=2).run(scene.model())
    for key in ("detached", "reason", "detach_time", "end_time", "leave_time"):
        assert np.array_equal(np.nan_to_num(getattr(alone, key)),
                              np.nan_to_num(getattr(spread, key))), key
    assert alone.work == spread.work and alone.integrator == spread.integrator
    messages = []
    for workers in (1, 2):
        with pytest.raises(NumericalError, match="exceeded max_steps=1 at t") as info:
            EventDriven(rtol=1e-6, max_segments=1, workers=workers).run(scene.model())
        messages.append(str(info.value))
    assert messages[0] == messages[1]
    for bad in (0, True, 1.5):
        with pytest.raises(ValueError, match="workers must be a whole number"):
            EventDriven(workers=bad)
