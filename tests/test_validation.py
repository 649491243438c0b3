"""Validation against published benchmarks, through the sphere scene (``--scene sphere``).

* Thornton & Ning (1998), Powder Technol. 99:154-162: the sticking velocity of a JKR sphere
  on a wall, from the exact energy balance, ½ m v_s² = 7.0922 (Γ⁵R⁴/E*²)^(1/3), Γ = 2γ,
  with the break at point C (the paper's convention) or at the force minimum (LAMMPS'),
  computed here by an independent quadrature of JKR's parametric force–overlap curve.
* Chung & Ooi (2011), Granular Matter 13:643-656: a sphere's oblique impact on a rigid
  plane (their Test No. 4), against the published curves as the Kratos DEM test suite
  distributes them, rigid-body Coulomb impact and an independent integration.

The references and published data live in :mod:`granucoh.studies.validation` (the gallery's
``validation`` figure draws the same comparisons).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import attrs
import numpy as np
import pytest

from granucoh.laws import HertzMindlin
from granucoh.scenes.base import hertz_impact_time
from granucoh.studies import validation
from granucoh.cli import main
from granucoh.integrators import FixedStep
from granucoh.studies.validation import (CHUNG_OOI_ET, CHUNG_OOI_MATERIAL, CHUNG_OOI_RADIUS,
                                 CHUNG_OOI_SPIN, chung_ooi_rebound)

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "scenes"

# --- Chung & Ooi (2011): a sphere striking a rigid plane obliquely -----------------------

def _mindlin_reference(angles_deg, steps=40_000):
    """An independent integration of the same contact, from Eqs. 4-5 as written (not from
    granucoh's code): a sphere on a rigid plane, Hertz normal force with the Tsuji-type
    dashpot, a Mindlin spring 8 G* a with Coulomb sliding at mu_s |F_n| (spring rescaled to
    the limit while sliding), symplectic Euler at 40,000 steps per contact."""
    m_ = CHUNG_OOI_MATERIAL
    r = 2.5e-3
    mass = 4 / 3 * math.pi * r**3 * m_.density
    inertia = 0.4 * mass * r**2
    e_star = m_.youngs_modulus / (1 - m_.poisson_ratio**2)
    g_star = m_.youngs_modulus / (2 * (2 - m_.poisson_ratio) * (1 + m_.poisson_ratio))
    ln_e = math.log(m_.restitution)
    beta = -ln_e / math.sqrt(ln_e**2 + math.pi**2)
    a_ = np.radians(angles_deg)
    u, vz = 3.9 * np.sin(a_), -3.9 * np.cos(a_)
    delta, xi, w = np.zeros_like(u), np.zeros_like(u), np.zeros_like(u)
    dt = 3.2e-6 / steps * 2.0  # the impact lasts about 6e-6 s
    done = np.zeros(u.shape, bool)
    for _ in range(2 * steps):
        a = np.sqrt(r * np.maximum(delta, 0.0))
        s_n, s_t = 2 * e_star * a, 8 * g_star * a
        f_n = np.where(delta > 0, 4 / 3 * e_star * a * delta
                       + 2 * math.sqrt(5 / 6) * beta * np.sqrt(s_n * mass) * (-vz), 0.0)
        v_c = u - w * r  # slip velocity of the contact point
        xi = np.where(delta > 0, xi + v_c * dt, 0.0)
        limit = m_.static_friction * np.abs(f_n)
        stick = s_t * np.abs(xi) <= limit
        c_t = 2 * math.sqrt(5 / 6) * beta * np.sqrt(s_t * mass)
        xi = np.where(stick, xi, np.sign(xi) * limit / np.where(s_t > 0, s_t, 1.0))
        f_t = np.where(stick, -s_t * xi - c_t * v_c, -np.sign(xi) * limit)
        f_t = np.where(delta > 0, f_t, 0.0)
        vz = np.where(done, vz, vz + f_n / mass * dt)
        u = np.where(done, u, u + f_t / mass * dt)
        w = np.where(done, w, w - r * f_t / inertia * dt)
        delta = delta - vz * dt
        done |= (delta < 0) & (vz > 0)
    return u, vz, w


def test_chung_ooi_oblique_impact_on_a_rigid_plane():
    """Chung & Ooi's incident-angle benchmark (their Test No. 4). Published curves: e_t
    within 2 % at every angle, the spin within 4 % (or 6 rad/s, 1 % of its range, where it
    is small). Above tan(alpha) = 7/2 mu (1 + e) the sphere slides throughout, and rigid-body
    Coulomb impact, v_t' = v_t - mu (1 + e) v_n and R w' = 5/2 mu (1 + e) v_n, is exact
    whatever the contact's stiffness (e from the run's own rebound). Below it tangential
    compliance decides (Maw, Barber & Fawcett 1976); every angle is also checked against an
    independent integration of Eqs. 4-5."""
    et_angles = np.array([a for a, _ in CHUNG_OOI_ET])
    spin_angles = np.array([a for a, _ in CHUNG_OOI_SPIN])
    angles = np.concatenate([et_angles, spin_angles])
    vx, vz, w = chung_ooi_rebound(angles)
    a = np.radians(angles)
    vt, vn = 3.9 * np.sin(a), 3.9 * np.cos(a)
    e_t, n = vx / vt, len(et_angles)
    assert e_t[:n] == pytest.approx([v for _, v in CHUNG_OOI_ET], rel=0.02)
    assert w[n:] == pytest.approx([v for _, v in CHUNG_OOI_SPIN], rel=0.04, abs=6.0)
    e_n = vz / vn
    assert e_n == pytest.approx(0.98, rel=0.01)  # the damping gives e, within 1 %
    mu, r = 0.092, 2.5e-3
    sliding = np.tan(a) > 3.5 * mu * (1 + e_n) * 1.1  # clear of the transition
    assert sliding.sum() >= 12 and (~sliding).sum() >= 12
    rigid_et = 1 - mu * (1 + e_n) / np.tan(a)
    rigid_w = 2.5 * mu * (1 + e_n) * vn / r  # spin about +y: rolling towards +x
    assert e_t[sliding] == pytest.approx(rigid_et[sliding], rel=0.01)
    assert w[sliding] == pytest.approx(rigid_w[sliding], rel=0.01)
    u_ref, vz_ref, w_ref = _mindlin_reference(angles)
    assert vz == pytest.approx(vz_ref, rel=0.005)
    assert vx == pytest.approx(u_ref, rel=0.02, abs=0.002 * 3.9)
    assert w == pytest.approx(w_ref, rel=0.02, abs=0.002 * 3.9 / r)




def test_chung_ooi_from_the_command_line(tmp_path):
    """The same benchmark at one angle as a user runs it: `simulate --scene sphere` with the
    alumina sphere on a rigid wall gives, in the CSV's last row, the rebound of the Python
    run above (the same numbers) and the published spin near 30 degrees."""
    out = tmp_path / "c.csv"
    assert main(["simulate", "--scene", "sphere", "--law", "none", "--rolling", "none",
                 "--radius", "2.5e-3", "--density", "4000", "--youngs-modulus", "3.8e11",
                 "--poisson-ratio", "0.23", "--material", "wall:youngs_modulus=inf",
                 "--restitution", "0.98", "--friction", "0.092", "--alpha", "29.961",
                 "--v0", "3.9", "--dt", "3e-8", "--out", str(out)]) == 0
    with open(out) as f:
        last = list(csv.DictReader(f))[-1]
    vx, vz, w = chung_ooi_rebound(np.array([29.961]))
    assert float(last["sphere_vx"]) == pytest.approx(float(vx[0]), rel=1e-9)
    assert float(last["sphere_vz"]) == pytest.approx(float(vz[0]), rel=1e-9)
    assert float(last["sphere_omega"]) == pytest.approx(float(w[0]), rel=1e-9)
    assert float(last["sphere_omega"]) == pytest.approx(616.51, rel=0.04)


# --- Thornton & Ning (1998): the sticking velocity of a JKR sphere ------------------------

#: The default sphere: the paper's API (Table 1) on a wall of the same material.
R, DENSITY, E, NU = 5e-6, 1500.0, 5e6, 0.2
#: The surface energy per surface of the issue's case: Bond number 525 on the sphere's weight.
GAMMA = 8.58375e-5


def jkr_sticking_velocity(gamma, break_at="max_separation"):
    """Thornton & Ning's balance for the default sphere (granucoh.studies.validation's quadrature of
    JKR's parametric curve, independent of granucoh's JKR law), from the material's numbers."""
    e_star = E / (2.0 * (1.0 - NU**2))  # two equal materials
    mass = 4.0 / 3.0 * math.pi * R**3 * DENSITY
    return validation.jkr_sticking_velocity(R, mass, e_star, gamma, break_at)


def test_the_quadrature_gives_thornton_and_nings_constant():
    v_s, constant = jkr_sticking_velocity(GAMMA)
    assert constant == pytest.approx(7.0922, abs=5e-5)  # their Eq. (28)
    assert v_s == pytest.approx(0.0065772, rel=2e-5)  # the value
    assert jkr_sticking_velocity(GAMMA, "pull_off_force")[0] == pytest.approx(0.0046222,
                                                                              rel=2e-5)


@pytest.mark.parametrize("conventions, break_at", [("paper", "max_separation"),
                                                   ("lammps", "pull_off_force")])
def test_sticking_velocity_from_the_command_line(capsys, conventions, break_at):
    """`escape --scene sphere --law jkr --surface-energy` gives Thornton & Ning's sticking
    velocity within its own error estimate, at either break point."""
    assert main(["escape", "--scene", "sphere", "--law", "jkr", "--surface-energy",
                 str(GAMMA), "--conventions", conventions, "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    exact, _ = jkr_sticking_velocity(GAMMA, break_at)
    assert r["searched"]["symbol"] == "v_s" and r["sticking_velocity"] == r["escape_velocity"]
    assert r["met"] and abs(r["escape_velocity"] - exact) <= r["error_estimate"]
    assert r["bond"] == pytest.approx(525.0, rel=1e-12)  # gamma on the sphere's own weight
    assert r["inputs"]["surface_energy"] == GAMMA  # as given: no Bond number beside it
    assert r["inputs"]["bond"] is None and r["inputs"]["equivalent_bond"] == r["bond"]


def test_sticking_velocity_on_every_path():
    """The event-driven search and the compiled fixed step give it too, each within its own
    error; the compiled and NumPy fixed steps give the same number."""
    from granucoh.studies.escape import find_escape_velocity
    from granucoh.integrators import EventDriven
    from granucoh.scene import Scene

    scene = Scene.paper("sphere", "jkr", None, surface_energy=GAMMA, rolling="none")
    exact, _ = jkr_sticking_velocity(GAMMA)
    numpy_ = find_escape_velocity(scene, FixedStep(kernel="numpy"))
    ivp = find_escape_velocity(scene, EventDriven(kernel="numpy"))
    for r in (numpy_, ivp):
        assert abs(float(r.escape_velocity) - exact) <= float(r.error_estimate)
    pytest.importorskip("numba")
    fast = find_escape_velocity(scene, FixedStep(kernel="compiled"))
    assert float(fast.escape_velocity) == float(numpy_.escape_velocity)


def test_a_sphere_without_cohesion_rebounds_at_its_impact_speed():
    """Hertz alone, e = 1: the normal rebound speed is the impact speed (energy conserved to
    the step's accuracy), and the search says there is no sticking velocity."""
    from granucoh.studies.escape import BracketError, find_escape_velocity
    from granucoh.scene import Scene

    scene = Scene.paper("sphere", "none", None, v0=0.1, rolling="none")
    run = FixedStep(dt=2e-9).run(scene.model(), record=True)
    assert bool(run.detached)
    assert float(run.trajectory.vz[-1, 0]) == pytest.approx(0.1, rel=1e-3)
    with pytest.raises(ValueError, match="the sphere rebounds at every speed"):
        find_escape_velocity(scene)
    with pytest.raises(BracketError, match="the sphere already rebounds"):
        find_escape_velocity(scene, bracket=(0.01, 0.1), max_expand=2)


# --- a surface energy instead of a Bond number --------------------------------------------

@pytest.mark.parametrize("law", ["sjkr", "jkr", "vdw"])
def test_a_surface_energy_gives_every_law_jkrs_pull_off_force(law):
    from granucoh import api
    from granucoh.core.bond import bond_for_surface_energy
    from granucoh.plugins import get_law

    pair = api.paper_pair()
    bond = bond_for_surface_energy(get_law("cohesion", law), 1e-4, pair)
    built = api.cohesion_law(law, bond, pair)
    assert built.pull_off_force(pair) == pytest.approx(3 * math.pi * 1e-4 * pair.effective_radius,
                                                       rel=1e-13)
    if law == "jkr":
        assert built.surface_energy == pytest.approx(1e-4, rel=1e-15)
    r = api.cohesion_parameters(law, surface_energy=1e-4)
    assert r["bond"] == bond and r["inputs"]["surface_energy"] == 1e-4


def test_a_surface_energy_out_of_range_or_beside_a_bond_is_refused():
    from granucoh.scene import Scene

    for gamma in (1e3, 1e308, 5e-324):  # 1e308: an infinite pull-off force; 5e-324: none
        with pytest.raises(ValueError, match=r"surface_energy must be in \[1.64e-09, 164\] "
                                             r"J/m\^2 for the jkr law"):
            Scene.paper("sphere", "jkr", None, surface_energy=gamma)
    with pytest.raises(ValueError, match="give one of bond and surface_energy"):
        Scene.paper("sphere", "jkr", 500, surface_energy=1e-4)
    with pytest.raises(ValueError, match="cohesion law 'none' has no strength"):
        Scene.paper("sphere", "none", 500)
    with pytest.raises(ValueError, match="the sphere scene has no carrier_wall contact"):
        Scene.paper("sphere", "jkr", 500).carrier_wall_pair()
    with pytest.raises(ValueError, match="no carrier_wall pair to give coefficients to"):
        Scene.paper("sphere", "jkr", 500,
                    pair_coefficients={"carrier_wall": {"static_friction": 0.1}})
    with pytest.raises(ValueError, match="theta has no meaning in the sphere scene"):
        Scene.paper("sphere", "jkr", 500, theta=0.1)


def test_the_sphere_scene_is_the_same_planar_and_in_3d():
    """A spin about y keeps the impact planar; the same scene in 3-D gives the same rebound."""
    from granucoh.scene import Scene

    scene = Scene.paper("sphere", "jkr", None, surface_energy=GAMMA, v0=0.01,
                        alpha=math.radians(30), spin=(0.0, 500.0, 0.0))
    flat = FixedStep(dt=2e-9).run(scene.model(), record=True)
    full = FixedStep(dt=2e-9).run(attrs.evolve(scene, planar=False).model(), record=True)
    assert scene.model().state_size < attrs.evolve(scene, planar=False).model().state_size
    assert bool(flat.detached) and bool(full.detached)
    for name in ("vx", "vz", "omega"):
        assert getattr(full.trajectory, name)[-1, 0] == pytest.approx(
            getattr(flat.trajectory, name)[-1, 0], rel=1e-9, abs=1e-12)


# --- Chung & Ooi (2011): normal impacts ----------------------------------------------------

def _normal_impacts(material, restitution, dt=2e-8, record_every=50):
    """The sphere (R 2.5 mm) at 3.9 m/s normal to a rigid plane, no friction or cohesion:
    one batched run over ``restitution``."""
    from granucoh.laws import NoCohesion, NoRollingResistance
    from granucoh.core.materials import Particle, Wall
    from granucoh.scene import Scene

    scene = Scene("sphere", NoCohesion(), v0=3.9, api=Particle(2.5e-3, material),
                  wall=Wall(attrs.evolve(material, youngs_modulus=math.inf)),
                  rolling=NoRollingResistance(), restitution=restitution)
    run = FixedStep(dt=dt, record_every=record_every).run(scene.model(), record=True)
    assert np.all(run.reason == "detached")
    return scene, run


ALUMINIUM_OXIDE = attrs.evolve(CHUNG_OOI_MATERIAL, restitution=1.0, static_friction=0.0)
CAST_IRON = attrs.evolve(ALUMINIUM_OXIDE, density=7000.0, youngs_modulus=1.0e11,
                         poisson_ratio=0.25)


@pytest.mark.parametrize("material", [ALUMINIUM_OXIDE, CAST_IRON],
                         ids=["aluminium_oxide", "cast_iron"])
def test_chung_ooi_normal_impact_with_different_restitution(material):
    """Their Test No. 3: the rebound speed over the impact speed is the restitution given,
    0.2 to 1 (to 0.003: the damping model's own departure from it, Thornton et al. 2013)."""
    given = np.array([0.2, 0.4, 0.6, 0.8, 1.0])
    _, run = _normal_impacts(material, given)
    measured = run.trajectory.vz[-1, :, 0] / 3.9
    assert measured == pytest.approx(given, abs=3e-3)
    assert measured[-1] == pytest.approx(1.0, abs=1e-6)  # elastic: energy kept


def test_an_elastic_normal_impact_follows_hertz_theory():
    """The elastic normal impact (their Test No. 1's check, here on a rigid plane): the
    largest overlap (15 m v² / (16 E* sqrt(R)))^(2/5), the largest force 4/3 E* sqrt(R)
    delta_max^1.5 and the contact time 2.868 (m² / (R E*² v))^(1/5) (Johnson 1985, Sec. 11.4),
    written out here from the material's numbers."""
    scene, run = _normal_impacts(ALUMINIUM_OXIDE, 1.0, dt=1e-9, record_every=1)
    m, r, v = scene.api.mass, 2.5e-3, 3.9
    e_star = 3.8e11 / (1.0 - 0.23**2)  # a rigid plane: the sphere's own E / (1 - nu^2)
    delta = (15.0 * m * v**2 / (16.0 * e_star * math.sqrt(r))) ** 0.4
    tr = run.trajectory
    overlap = tr.overlap["sphere-wall"]
    assert overlap.max() == pytest.approx(delta, rel=1e-5)
    assert tr.normal_force["sphere-wall"].max() == pytest.approx(
        4.0 / 3.0 * e_star * math.sqrt(r) * delta**1.5, rel=1e-4)
    duration = 2.868 * (m**2 / (r * e_star**2 * v)) ** 0.2
    assert float(run.detach_time) == pytest.approx(duration, rel=2e-4)


def test_what_the_sphere_scene_does_not_have_is_refused(capsys, tmp_path):
    """A carrier's radius or material, a wall in the head-on scene, `none` where an API needs
    a bond, the animation of a scene without an API on a carrier: one line each, exit 2."""
    out = str(tmp_path / "x.csv")
    for args, message in (
            (["escape", "--scene", "sphere", "--law", "jkr", "--bond", "500",
              "--carrier-radius", "5e-5"], "it has no carrier (carrier_radius) to set"),
            (["escape", "--scene", "sphere", "--law", "jkr", "--bond", "500", "--material",
              "carrier:density=3000"], "it has no carrier to set"),
            (["escape", "--scene", "head_on", "--law", "jkr", "--bond", "500", "--material",
              "wall:youngs_modulus=1e9"], "it has no wall to set"),
            (["escape", "--scene", "wall", "--law", "none"], "leaves the API unbonded"),
            (["analytic", "--law", "none"], "has no parameters and no escape velocity"),
            (["simulate", "--scene", "sphere", "--law", "jkr", "--bond", "500", "--v0", "0.01",
              "--out", out, "--animate", str(tmp_path / "a.gif")], "write a ParaView series")):
        assert main(args) == 2, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], (args, err)


def test_the_history_plot_of_the_new_scenes(tmp_path):
    for args in (["--scene", "sphere", "--law", "jkr", "--bond", "500", "--v0", "0.01"],
                 ["--scene", "head_on", "--law", "sjkr", "--bond", "500", "--v0", "0.05"]):
        png = tmp_path / "p.png"
        assert main(["simulate", *args, "--out", str(tmp_path / "p.csv"), "--plot",
                     str(png)]) == 0
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- Chung & Ooi (2011): impacts with spin --------------------------------------------------

@pytest.mark.parametrize("spin", [(0.0, -2000.0, 0.0), (0.0, 0.0, 0.0)], ids=["planar", "3d"])
def test_a_spinning_sphere_in_gross_sliding_follows_rigid_body_coulomb_impact(spin):
    """Their impacts with spin (Nos. 6–8) in the regime with an exact answer: a sphere
    spinning fast enough slides throughout the impact, and rigid-body Coulomb impact gives
    the rebound exactly whatever the contact's stiffness: v_t' = v_t - mu (1 + e) v_n along
    the slip, omega' R = omega R - 5/2 mu (1 + e) v_n (e from the run's own rebound). Planar
    (spin about y) and 3-D (the same spin about x: the slip along y)."""
    from granucoh.laws import NoCohesion, NoRollingResistance
    from granucoh.core.materials import Particle, Wall
    from granucoh.scene import Scene

    r, v_n, mu = CHUNG_OOI_RADIUS, 0.2, CHUNG_OOI_MATERIAL.static_friction
    omega = 2000.0  # rad/s: omega R = 5 m/s against 7/2 mu (1 + e) v_n = 0.13 m/s
    spins = (0.0, -omega, 0.0) if spin[1] else (omega, 0.0, 0.0)
    scene = Scene("sphere", NoCohesion(), v0=v_n, api=Particle(r, CHUNG_OOI_MATERIAL),
                  wall=Wall(attrs.evolve(CHUNG_OOI_MATERIAL, youngs_modulus=math.inf)),
                  rolling=NoRollingResistance(), spin=spins)
    model = scene.model()
    assert model.planar == bool(spin[1])
    run = FixedStep(dt=5e-8, record_every=20).run(model, record=True)
    assert run.reason == "detached"
    tr = run.trajectory
    e_n = float(tr.vz[-1, 0]) / v_n
    assert e_n == pytest.approx(0.98, rel=0.01)
    jump = mu * (1.0 + e_n) * v_n
    if model.planar:  # omega_y < 0: the contact point (0, 0, -R) slips at -omega_y R > 0
        assert float(tr.vx[-1, 0]) == pytest.approx(-jump, rel=2e-3)  # along x: friction -x
        assert float(tr.omega[-1, 0]) * r == pytest.approx(-omega * r + 2.5 * jump, rel=1e-4)
    else:  # omega_x > 0: the contact point (0, 0, -R) slips towards +y, friction pushes -y
        assert float(tr.vy[-1, 0]) == pytest.approx(-jump, rel=2e-3)
        assert float(tr.angular_velocity[-1, 0, 0]) * r == pytest.approx(
            omega * r - 2.5 * jump, rel=1e-4)
        assert float(tr.vx[-1, 0]) == pytest.approx(0.0, abs=1e-9)


def test_two_spheres_meeting_head_on_follow_hertz_theory_from_a_scene_file(tmp_path, capsys):
    """Chung & Ooi's Test No. 1 itself: two identical elastic glass spheres, each at 10 m/s,
    from the command line (examples/scenes/two_spheres.toml). Hertz theory for two spheres
    (Johnson 1985, Sec. 11.4) with R* = R/2, m* = m/2, E* = E / (2 (1 - nu^2)) at the
    approach speed 20 m/s: the largest overlap, the largest force and the contact time."""
    out = tmp_path / "two.csv"
    assert main(["simulate", "--scene-file", str(EXAMPLES / "two_spheres.toml"), "--v0", "10",
                 "--out", str(out), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    radius, e, nu, rho, v = 0.010, 4.8e10, 0.20, 2800.0, 20.0
    m_star = 0.5 * rho * 4.0 / 3.0 * math.pi * radius**3
    r_star, e_star = radius / 2.0, e / (2.0 * (1.0 - nu**2))
    delta = (15.0 * m_star * v**2 / (16.0 * e_star * math.sqrt(r_star))) ** 0.4
    rows = np.genfromtxt(out, delimiter=",", names=True)
    assert rows["overlap_upperlower"].max() == pytest.approx(delta, rel=1e-6)
    assert rows["normal_force_upperlower"].max() == pytest.approx(
        4.0 / 3.0 * e_star * math.sqrt(r_star) * delta**1.5, rel=1e-6)
    duration = 2.868 * (m_star**2 / (r_star * e_star**2 * v)) ** 0.2
    assert got["leave_time"] == pytest.approx(duration, rel=2e-4)  # 2.868: 4 digits
    # elastic: they part at their approach speed, each back at 10 m/s
    assert rows["upper_vz"][-1] == pytest.approx(10.0, rel=1e-6)
    assert rows["lower_vz"][-1] == pytest.approx(-10.0, rel=1e-6)


# --- Chung & Ooi (2011): Tests 5 and 6, the partial-slip range -------------------------------

def _curve(points):
    return np.array([p[0] for p in points]), np.array([p[1] for p in points])


def test_chung_ooi_test5_oblique_impact_at_constant_normal_speed():
    """Their Test 5 (a steel sphere, v_n = 5 m/s, mu = 0.3, e = 1, at incidences
    x = v_t / (mu v_n)): in gross sliding (x > 7) the recoil x - 7 and the spin -5, as their
    published points; in partial slip the finite-element reference's shape — the recoil's
    minimum and where it turns positive again — while the published DEM curve lies below
    both (docs/validation.md says where and by how much)."""
    x_r, recoil_pub = _curve(validation.CHUNG_OOI_T5_RECOIL)
    x_s, spin_pub = _curve(validation.CHUNG_OOI_T5_SPIN)
    fine = np.linspace(3.0, 8.0, 101)
    recoil, spin = validation.chung_ooi_test5(np.concatenate([x_r, x_s, fine]))
    n_r, n_s = len(x_r), len(x_s)
    slide_r, slide_s = x_r > 7.0, x_s > 7.0
    assert slide_r.sum() == 2 and slide_s.sum() == 2
    assert recoil[:n_r][slide_r] == pytest.approx(recoil_pub[slide_r], rel=0.01)
    assert recoil[:n_r][slide_r] == pytest.approx(x_r[slide_r] - 7.0, rel=0.01)
    # the spin: -5 less the lever arm R - delta of the torque against a wall (0.5 %)
    assert spin[n_r:n_r + n_s][slide_s] == pytest.approx(spin_pub[slide_s], rel=0.01)
    assert spin[n_r:n_r + n_s][slide_s] == pytest.approx(-5.0, rel=0.01)
    curve = recoil[n_r + n_s:]
    x_fem, y_fem = _curve(validation.CHUNG_OOI_T5_OTHERS["recoil, FEM"])
    up = np.flatnonzero((y_fem[:-1] < 0) & (y_fem[1:] >= 0))[0]
    fem_zero = np.interp(0.0, y_fem[up:up + 2], x_fem[up:up + 2])
    k = np.flatnonzero((curve[:-1] < 0) & (curve[1:] >= 0))[0]
    ours_zero = np.interp(0.0, curve[k:k + 2], fine[k:k + 2])
    assert ours_zero == pytest.approx(fem_zero, abs=0.1)  # 6.97 against 6.99
    assert 3.5 < fine[np.argmin(curve)] < 5.0  # FEM: 4.0-4.8, published DEM: 4.0
    assert curve.min() == pytest.approx(y_fem.min(), rel=0.15)  # -1.49 against -1.72
    assert curve.min() > recoil_pub.min() + 1.0  # the published DEM: -2.79


@attrs.frozen
class _NoTangentialDashpot(HertzMindlin):
    """Hertz–Mindlin with the tangential dashpot off (the normal one on)."""

    def tangential_damping_coefficient(self, overlap, pair, restitution, contact_radius=None):
        return 0.0 * np.asarray(overlap)


def test_chung_ooi_test6_backspin_in_gross_sliding_and_why_granucoh_differs():
    """Their Test 6 (an aluminium-alloy sphere, v_n = 0.2 m/s, mu = 0.4, e = 0.5, spinning so
    that its contact point slips at v_c): their published points in gross sliding follow
    rigid-body Coulomb impact (a friction impulse mu J_n); granucoh's friction impulse is
    larger, and by exactly its two named parts: the tangential dashpot acting below the
    Coulomb limit as the fast-slipping contact starts (LIGGGHTS' tangential history, the
    paper's), and the Coulomb cap's |F_n| over the damped contact's tensile end."""
    m = validation.CHUNG_OOI_T6_MATERIALS["aluminium_alloy"]
    mu, e, vn = m.static_friction, m.restitution, validation.CHUNG_OOI_T6_NORMAL_SPEED
    x_b, beta_pub = _curve(validation.CHUNG_OOI_T6_BETA)
    x_a, angle_pub = _curve(validation.CHUNG_OOI_T6_ANGLE)
    sliding_b, sliding_a = x_b < 0.9, x_a > 2.5
    assert beta_pub[sliding_b] == pytest.approx(-(1 - x_b[sliding_b]), abs=0.03)
    assert angle_pub[sliding_a] == pytest.approx(
        (x_a[sliding_a] - 3.5 * mu * (1 + e)) / e, rel=0.02)
    radius = validation.CHUNG_OOI_T6_RADIUS
    slip = np.array([0.6, 0.9, 1.22])  # m/s: 7/2 mu (1 + e) v_n = 0.42 m/s, sliding throughout
    ratios = {}
    for contact in (None, _NoTangentialDashpot()):
        scene = validation.sphere_scene(m, radius, vn, spin=(0.0, -slip / radius, 0.0),
                                        contact=contact)
        sphere = scene.api
        run = FixedStep(dt=hertz_impact_time(scene.api_wall_pair(), vn) / 400,
                        record_every=1).run(scene.model(), record=True)
        tr = run.trajectory
        normal = np.trapezoid(np.asarray(tr.normal_force["sphere-wall"]), tr.time, axis=0)
        absolute = np.trapezoid(np.abs(tr.normal_force["sphere-wall"]), tr.time, axis=0)
        assert normal / sphere.mass == pytest.approx(vn * (1 + e), rel=0.005)  # J_n, recorded
        ratios[contact is None] = (-tr.vx[-1, :, 0] / (mu * vn * (1 + e)), absolute / normal)
    with_dashpot, (without, cap) = ratios[True][0], ratios[False]
    assert without == pytest.approx(cap, rel=0.01)  # the |F_n| cap alone: 1.059-1.064, 1.067
    assert np.all(with_dashpot > without + 0.08)  # the dashpot's part: +0.11
    assert np.all(with_dashpot < 1.2)
