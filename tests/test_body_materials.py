"""Materials per body and coefficients per contact pair (a plastic or steel inhaler wall)."""

import json
import math

import numpy as np
import pytest

from granucoh import api
from granucoh.cli import main
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.core.materials import Material, Pair, Particle, Wall
from granucoh.stability import stability
from granucoh.studies.sweep import parse_scene_file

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
    from granucoh.studies.sweep import _scene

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


def test_sweep_resumes_with_a_rigid_wall(tmp_path):
    """A finished point with a rigid wall (inf in the CSV) is found again on a rerun."""
    from granucoh.studies.sweep import run_sweep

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
    from granucoh.studies.fraction import load

    for path in files:
        if "[fraction]" in path.read_text():  # a fraction file (granucoh fraction)
            assert load(path).levels()[1]
        elif 'kind = "bodies"' in path.read_text():  # a bodies scene (escape --scene-file)
            from granucoh.scenes import bodies

            assert bodies.load(path)[0].model().system.contacts
        else:
            assert parse_scene_file(path.read_text(), str(path)).points()
