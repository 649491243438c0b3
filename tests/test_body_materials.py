"""Materials per body and coefficients per contact pair (a plastic or steel inhaler wall)."""

import json
import math

import numpy as np
import pytest

from granucoh import api
from granucoh.cli import main
from granucoh.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.materials import Material, Pair, Particle, Wall
from granucoh.stability import stability
from granucoh.sweep import parse_scene_file

STEEL = {"youngs_modulus": 2.0e11, "poisson_ratio": 0.3}


def _escape(**spec):
    return find_escape_velocity(api.make_scene(**spec), FixedStep(dt=3e-7), estimate=False,
                                tol=2e-4)


def test_rigid_wall_is_the_particles_modulus_alone():
    carrier = Particle.carrier()
    rigid = Pair(carrier, Wall(Material(youngs_modulus=math.inf)))
    m = carrier.material
    assert rigid.effective_modulus == pytest.approx(m.youngs_modulus / (1 - m.poisson_ratio**2),
                                                    rel=1e-15)
    assert rigid.effective_shear_modulus == pytest.approx(
        m.youngs_modulus / (2 * (2 - m.poisson_ratio) * (1 + m.poisson_ratio)), rel=1e-15)
    with pytest.raises(ValueError, match="allowed for the wall only"):
        Particle(1e-4, Material(youngs_modulus=math.inf))


def test_a_wall_of_the_carriers_material_gives_exactly_todays_results():
    today = _escape()
    same = _escape(materials={"wall": {"youngs_modulus": 5e6, "poisson_ratio": 0.2}},
                   pairs={"carrier_wall": {"static_friction": 0.45}})
    assert float(same.escape_velocity) == float(today.escape_velocity)
    assert float(same.low) == float(today.low) and float(same.high) == float(today.high)


def test_a_stiff_wall_changes_the_escape_velocity_not_the_bond():
    """A steel wall stops the carrier harder (E* of carrier-wall doubles): the API comes off
    at a lower speed; the Bond-number parameters, defined on the API-carrier pair, stay."""
    soft, steel = _escape(), _escape(materials={"wall": STEEL})
    assert float(steel.escape_velocity) < 0.99 * float(soft.escape_velocity)
    p0 = api.cohesion_parameters("sjkr", 500.0)
    p1 = api.cohesion_parameters("sjkr", 500.0, materials={"wall": STEEL})
    assert p1["k"] == p0["k"] and p1["inputs"]["bond_pair"] == p0["inputs"]["bond_pair"]
    p2 = api.cohesion_parameters("sjkr", 500.0, materials={"api": {"youngs_modulus": 1e7}})
    e_star = 1 / (0.96 / 1e7 + 0.96 / 5e6)
    assert p2["inputs"]["bond_pair"]["effective_modulus"] == pytest.approx(e_star, rel=1e-14)
    assert p2["k"] != p0["k"]


def test_time_step_follows_the_stiffest_pair():
    """The carrier-wall mode of the stability report stiffens with the wall: Hertz at the
    impact overlap has k ~ E*^(4/5), so the limit goes as E*^(-2/5) (E* doubles: x 0.758)."""
    def limit(**spec):
        modes = stability(api.make_scene(**spec).model()).modes
        return min(m.critical_time_step for m in modes
                   if m.contact == "carrier-wall" and m.kind == "normal")

    soft = limit()
    rigid = limit(materials={"wall": {"youngs_modulus": math.inf}})
    assert rigid / soft == pytest.approx(2.0 ** -0.4, rel=1e-9)
    hard_carrier = {"carrier": {"youngs_modulus": 5e9}, "wall": STEEL}
    report = stability(api.make_scene(materials=hard_carrier).model())
    assert report.limiting_mode.contact == "carrier-wall"


def test_per_pair_coefficients_change_only_the_contacts_they_name():
    sc = api.make_scene(friction=0.4, pairs={"carrier_wall": {"static_friction": 0.1},
                                             "api_wall": {"restitution": 0.5}})
    assert sc.carrier_wall_pair().static_friction == 0.1
    assert sc.api_carrier_pair().static_friction == 0.4
    assert sc.api_wall_pair().static_friction == 0.4
    assert sc.api_wall_pair().restitution == 0.5
    assert sc.api_carrier_pair().restitution == 1.0 and sc.carrier_wall_pair().restitution == 1.0
    system = sc.model().system
    assert system.contact("carrier_wall").model.pair.static_friction == 0.1
    assert system.contact("bond").model.pair.static_friction == 0.4
    # the API never reaches the wall at the equator: its contact's coefficients change nothing
    base = _escape()
    untouched = _escape(pairs={"api_wall": {"static_friction": 0.0, "restitution": 0.3}})
    assert float(untouched.escape_velocity) == float(base.escape_velocity)
    bond = _escape(pairs={"api_carrier": {"static_friction": 0.1}})
    assert float(bond.escape_velocity) != float(base.escape_velocity)


def test_per_pair_coefficients_sweep_as_a_batch():
    mu = np.array([0.1, 0.45])
    sc = api.make_scene(pairs={"api_carrier": {"static_friction": mu}})
    assert sc.batch_shape() == (2,)
    assert sc.element((0,)).api_carrier_pair().static_friction == 0.1
    assert sc.select([1]).api_carrier_pair().static_friction.tolist() == [0.45]


@pytest.mark.parametrize("spec, message", [
    ({"materials": {"floor": {"youngs_modulus": 1e9}}}, "unknown body 'floor'"),
    ({"materials": {"wall": {"density": 7800}}}, "density does not apply to the wall"),
    ({"materials": {"api": {"youngs_modulus": math.inf}}}, "materials.api: youngs_modulus"),
    ({"materials": {"wall": {"poisson_ratio": 0.7}}}, "materials.wall: poisson_ratio"),
    ({"pairs": {"wall_wall": {"restitution": 0.5}}}, "unknown contact pair 'wall_wall'"),
    ({"pairs": {"api_wall": {"friction": 0.5}}}, "unknown coefficient 'friction'"),
    ({"pairs": {"api_wall": {"restitution": 0.0}}}, "api_wall contact: restitution must be"),
])
def test_bad_materials_and_pairs_name_the_body_or_pair(spec, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        api.make_scene(**spec)


def test_cli_material_and_pair_options(capsys):
    code = main(["escape", "--law", "sjkr", "--bond", "500", "--dt", "3e-7", "--no-estimate",
                 "--tol", "2e-4", "--material", "wall:youngs_modulus=2e11",
                 "--material", "wall:poisson_ratio=0.3",
                 "--pair", "carrier_wall:static_friction=0.2", "--json"])
    assert code == 0
    r = json.loads(capsys.readouterr().out)
    assert r["inputs"]["materials"]["wall"] == STEEL
    assert r["inputs"]["pairs"]["carrier_wall"]["static_friction"] == 0.2
    assert r["inputs"]["pairs"]["api_carrier"]["static_friction"] == 0.45
    assert r["escape_velocity"] == pytest.approx(
        float(_escape(materials={"wall": STEEL},
                      pairs={"carrier_wall": {"static_friction": 0.2}}).escape_velocity),
        rel=1e-15)
    assert main(["params", "--law", "sjkr", "--bond", "500"]) == 0
    assert "defined on the API-carrier pair" in capsys.readouterr().out
    assert main(["params", "--law", "sjkr", "--bond", "500", "--material",
                 "wall:youngs_modulus=1e9"]) == 2
    assert "the wall does not enter `params`" in capsys.readouterr().err


def test_cli_json_of_a_rigid_wall_is_standard_json(capsys):
    assert main(["simulate", "--law", "sjkr", "--bond", "500", "--v0", "0.1", "--dt", "3e-7",
                 "--out", "/dev/null", "--material", "wall:youngs_modulus=inf", "--json"]) == 0
    text = capsys.readouterr().out
    assert "Infinity" not in text and "NaN" not in text
    r = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON {c}"))
    assert r["inputs"]["materials"]["wall"]["youngs_modulus"] == "inf"


def test_scene_file_tables_and_sweep():
    from granucoh.sweep import _scene

    spec = parse_scene_file(
        '[materials.wall]\npoisson_ratio = 0.3\n[contacts.carrier_wall]\n'
        'static_friction = 0.2\n[sweep]\nmaterials.wall.youngs_modulus = [5e6, inf]\n')
    points = spec.points()
    assert [p["materials.wall.youngs_modulus"] for p in points] == [5e6, math.inf]
    assert all(p["contacts.carrier_wall.static_friction"] == 0.2 for p in points)
    rigid = _scene(points[1], {})
    assert rigid.wall.material.youngs_modulus == math.inf
    assert rigid.wall.material.poisson_ratio == 0.3
    assert rigid.carrier_wall_pair().static_friction == 0.2
    assert rigid.api_carrier_pair().static_friction == 0.45
    for text, message in [("[materials.floor]\nyoungs_modulus = 1\n", "unknown material"),
                          ("[materials.wall]\ndensity = 1\n", r"\[materials.wall\] density"),
                          ("[contacts.api_wall]\nfriction = 1\n", "unknown key"),
                          ("[contacts.api_wall]\nrestitution = 2.0\n", "restitution must be")]:
        with pytest.raises(ValueError, match=message):
            parse_scene_file(text)


# --- Chung & Ooi (2011): a sphere striking a rigid plane obliquely -----------------------

ALUMINA = Material(density=4000.0, youngs_modulus=3.8e11, poisson_ratio=0.23, restitution=0.98,
                   static_friction=0.092, rolling_friction=0.0)


def _oblique(angles_deg, integrator=None):
    import oblique_sphere
    from granucoh import scenes
    from granucoh.laws import NoRollingResistance, Sjkr
    from granucoh.scene import Scene

    scenes.register(oblique_sphere, replace=True)
    sphere = Particle(2.5e-3, ALUMINA)
    rigid = Wall(attrs_evolve(ALUMINA, youngs_modulus=math.inf))
    scene = Scene("oblique_sphere", Sjkr(0.0), v0=3.9, theta=np.radians(angles_deg),
                  api=sphere, carrier=sphere, wall=rigid, rolling=NoRollingResistance())
    # dt "auto" is 0.6 of the stability limit: 3 steps per contact here; 200 for accuracy
    run = (integrator or FixedStep(dt=3e-8, record_every=50)).run(scene.model(), record=True)
    assert np.all(run.reason == "watch")  # every member left the wall
    tr = run.trajectory  # free flight after the contact: the last sample is the rebound
    return tr.vx[-1, :, 0], tr.vz[-1, :, 0], tr.omega[-1, :, 0]


def attrs_evolve(obj, **changes):
    import attrs

    return attrs.evolve(obj, **changes)


def _mindlin_reference(angles_deg, steps=40_000):
    """An independent integration of the same contact, from Eqs. 4-5 as written (not from
    granucoh's code): a sphere on a rigid plane, Hertz normal force with the Tsuji-type
    dashpot, a Mindlin spring 8 G* a with Coulomb sliding at mu_s |F_n| (spring rescaled to
    the limit while sliding), symplectic Euler at 40,000 steps per contact."""
    m_ = ALUMINA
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


#: Chung & Ooi (2011), incident-angle test, alumina: the published curves (their theory and
#: DEM), digitised from the paper's figures as distributed with Kratos DEMApplication
#: (test_examples/basic_benchmarks/paper_data/benchmark4_graph1.dat and _graph2.dat).
#: (incident angle deg, tangential restitution v_t'/v_t) and (deg, |spin| rad/s).
PUBLISHED_ET = [(5.168, 0.9481), (10.158, 0.6870), (14.990, 0.6244), (20.059, 0.6161),
                (25.050, 0.6343), (30.119, 0.6837), (35.030, 0.7372), (40.020, 0.7809),
                (50.0, 0.8451), (59.980, 0.8929), (69.960, 0.9316), (80.020, 0.9662),
                (85.010, 0.9827)]
PUBLISHED_SPIN = [(4.951, 19.27), (10.079, 213.00), (14.970, 377.83), (19.941, 510.55),
                  (24.911, 599.39), (29.961, 616.51), (34.931, 582.26), (39.980, 544.80),
                  (50.0, 457.03), (60.020, 357.49), (69.961, 246.18), (80.059, 126.30),
                  (85.030, 63.15)]


def test_chung_ooi_oblique_impact_on_a_rigid_plane():
    """Chung & Ooi's incident-angle benchmark (their Test No. 4). Published curves: e_t
    within 2 % at every angle, the spin within 4 % (or 6 rad/s, 1 % of its range, where it
    is small). Above tan(alpha) = 7/2 mu (1 + e) the sphere slides throughout, and rigid-body
    Coulomb impact, v_t' = v_t - mu (1 + e) v_n and R w' = 5/2 mu (1 + e) v_n, is exact
    whatever the contact's stiffness (e from the run's own rebound). Below it tangential
    compliance decides (Maw, Barber & Fawcett 1976); every angle is also checked against an
    independent integration of Eqs. 4-5."""
    et_angles = np.array([a for a, _ in PUBLISHED_ET])
    spin_angles = np.array([a for a, _ in PUBLISHED_SPIN])
    angles = np.concatenate([et_angles, spin_angles])
    vx, vz, w = _oblique(angles)
    a = np.radians(angles)
    vt, vn = 3.9 * np.sin(a), 3.9 * np.cos(a)
    e_t, n = vx / vt, len(et_angles)
    assert e_t[:n] == pytest.approx([v for _, v in PUBLISHED_ET], rel=0.02)
    assert w[n:] == pytest.approx([v for _, v in PUBLISHED_SPIN], rel=0.04, abs=6.0)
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


def test_sweep_resumes_with_a_rigid_wall(tmp_path):
    """A finished point with a rigid wall (inf in the CSV) is found again on a rerun."""
    from granucoh.sweep import run_sweep

    text = ("[search]\ndt = 3e-7\ntol = 0.005\nestimate = false\n"
            "[sweep]\nmaterials.wall.youngs_modulus = [5e6, inf]\n")
    out = tmp_path / "s.csv"
    first = run_sweep(parse_scene_file(text), out, progress=False)
    again = run_sweep(parse_scene_file(text), out, progress=False)
    assert (first["computed"], again["computed"], again["skipped"]) == (2, 0, 2)
    assert "inf" in out.read_text()


def test_example_scene_files_parse():
    from pathlib import Path

    files = sorted((Path(__file__).parents[1] / "examples" / "scenes").glob("*.toml"))
    assert len(files) >= 2
    from granucoh.fraction import load

    for path in files:
        if "[fraction]" in path.read_text():  # a fraction file (granucoh fraction)
            assert load(path).levels()[1]
        else:
            assert parse_scene_file(path.read_text(), str(path)).points()
