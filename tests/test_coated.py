"""A carrier coated with many APIs (#24): the coated preset and a scene file's [coat] table,
the stop rule's mode "all" and every bond's break reported, the scene's broad phase, the
energy ledger over many bodies, and the refusals (too many APIs, the compiled kernel)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from granucoh.api import simulate
from granucoh.cli import main
from granucoh.integrators import FixedStep, compiled
from granucoh.scene import Scene
from granucoh.scenes import bodies, coated
from granucoh.scenes.bodies import BodySpec, ContactSpec, Layout, StopSpec

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "scenes"


def two_apis(mode):
    """A carrier with an API at 60 deg below and one at 20 deg below its equator, on the
    wall at 0.5 m/s (both come off), stopping by ``mode``."""
    return Layout(
        bodies=[BodySpec("carrier", like="carrier", position=(0, 0, 100e-6),
                         velocity=(0, 0, -1)),
                BodySpec("low", on="carrier", theta=math.radians(60), bond="b_low"),
                BodySpec("high", on="carrier", theta=math.radians(20), bond="b_high")],
        contacts=[ContactSpec("b_low", ("low", "carrier"), law="sjkr", strength={"bond": 500}),
                  ContactSpec("b_high", ("high", "carrier"), law="sjkr",
                              strength={"bond": 500}),
                  ContactSpec("carrier_wall", ("carrier", "wall")),
                  ContactSpec("low_wall", ("low", "wall"))],
        stop=StopSpec(("b_low", "b_high"), "carrier_wall", mode=mode))


def test_mode_all_ends_at_the_last_break_and_first_at_the_first():
    runs = {mode: FixedStep(kernel="numpy", dt=2e-8).run(
        Scene.bodies(two_apis(mode), v0=0.5).model()) for mode in ("first", "all")}
    every = runs["all"]
    times = {role: float(b["break_time"]) for role, b in every.bonds.items()}
    assert all(bool(b["broken"]) for b in every.bonds.values()) and every.broken == 2
    assert times["b_low"] != times["b_high"]
    # the event of "all" is the last break; of "first" the first, at the same interpolation
    assert float(every.detach_time) == max(times.values())
    assert float(runs["first"].detach_time) == min(times.values())
    assert bool(every.detached) and str(every.reason) == "detached"
    # the first mode's run ends there: the other bond has not broken yet
    first = runs["first"].bonds
    assert sum(bool(b["broken"]) for b in first.values()) == 1


def test_a_bonds_break_time_is_the_stop_rules_detach_time():
    for kernel in ("numpy", "compiled"):
        r = FixedStep(kernel=kernel).run(Scene.paper("wall", "sjkr", 500.0, v0=0.5,
                                                     theta=0.5).model())
        assert bool(r.bonds["bond"]["broken"]) == bool(r.detached)
        assert float(r.bonds["bond"]["break_time"]) == float(r.detach_time)


def _same_runs(a, b) -> None:
    """Two RunResults equal to the last digit: outcome, times and every bond's break."""
    for name in ("detached", "detach_time", "end_time", "leave_time"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert (np.asarray(a.reason) == np.asarray(b.reason)).all()
    assert a.bonds.keys() == b.bonds.keys()
    for role in a.bonds:
        for key in ("broken", "break_time"):
            assert np.array_equal(a.bonds[role][key], b.bonds[role][key], equal_nan=True)


def test_mode_all_needs_bonds_and_runs_the_same_on_both_paths():
    with pytest.raises(ValueError, match="mode = 'all'.*give detach"):
        StopSpec((), "carrier_wall", mode="all")
    with pytest.raises(ValueError, match="mode must be one of"):
        StopSpec(("b",), mode="every")
    for mode in ("all",):  # (mode first over several bonds: tests/test_head_on.py's paths)
        model = Scene.bodies(two_apis(mode), v0=np.array([0.05, 0.5, 2.0])).model()
        assert compiled.structure_why_not(model) is None
        numpy_run = FixedStep(kernel="numpy").run(model)
        compiled_run = FixedStep(kernel="compiled").run(model)
        assert compiled_run.integrator["kernel"] == "compiled"
        _same_runs(numpy_run, compiled_run)
        assert numpy_run.broken.tolist() != [0, 0, 0]  # some bonds broke, in some runs


def test_the_lattice_covers_its_zone_evenly():
    for n, lowest in ((7, 1.0), (200, 1.0), (200, 0.5)):
        places = coated.lattice(n, lowest)
        z = np.array([-math.sin(theta) for theta, _ in places])
        assert len(places) == n and z.max() < 1 and z.min() > -lowest
        # equal-area cells: the heights are evenly spaced over [-lowest, 1]
        assert np.allclose(np.diff(z), -(1 + lowest) / n)
        points = np.array([coated._unit(*p) for p in places])
        assert np.allclose(np.linalg.norm(points, axis=1), 1.0)
    # 200 points: the closest pair within 20 % of the equal-area spacing sqrt(4 pi / n)
    closest = coated._closest(np.array([coated._unit(*p) for p in coated.lattice(200)]))
    assert 0.8 < closest / math.sqrt(4 * math.pi / 200) < 1.2


def test_the_preset_places_its_apis_clear_of_the_wall_and_lists_what_can_meet():
    scene = Scene.paper("coated", "sjkr", 500.0, v0=0.5, apis=1000)
    layout = coated.layout(scene)
    model = scene.model()
    ra, rc = scene.api.radius, scene.carrier.radius
    z = {b.name: model.initial.position[k, 2] for k, b in enumerate(
        [b for b in model.system.bodies if not b.fixed])}
    apis = [name for name in z if name.startswith("api_")]
    assert len(apis) == 1000 and min(z[a] for a in apis) - ra >= 0.0  # all start clear
    walls = {c.between[0] for c in layout.contacts if c.between[1] == bodies.WALL}
    assert walls == {"carrier"} | {a for a in apis if z[a] - ra <= rc}
    pos = {b.name: model.initial.position[k] for k, b in enumerate(
        [b for b in model.system.bodies if not b.fixed])}
    near = {tuple(sorted((a, b))) for i, a in enumerate(apis) for b in apis[i + 1:]
            if np.linalg.norm(pos[a] - pos[b]) - 2 * ra <= coated.API_REACH * ra}
    listed = {tuple(sorted(c.between)) for c in layout.contacts
              if c.between[0].startswith("api_") and c.between[1].startswith("api_")}
    assert listed == near and listed  # at 1000 APIs some neighbours are that close
    assert model.stop.mode == "all" and len(model.stop.detach_roles) == 1000


def test_too_many_apis_and_apis_elsewhere_are_refused():
    with pytest.raises(ValueError, match=r"apis = 3000: .* would start inside each other.*"
                                         r"give about \d+ or fewer"):
        Scene.paper("coated", "sjkr", 500.0, apis=3000)
    with pytest.raises(ValueError, match=r"apis must be a whole number in \[1, 5000\]"):
        Scene.paper("coated", "sjkr", 500.0, apis=0)
    with pytest.raises(ValueError, match="the wall scene has one API"):
        Scene.paper("wall", "sjkr", 500.0, apis=2)
    with pytest.raises(ValueError, match="theta has no meaning in the coated scene"):
        Scene.paper("coated", "sjkr", 500.0, theta=0.3, apis=4)


def test_the_energy_ledger_holds_over_many_bodies():
    """Elastic, frictionless, no rolling resistance: what the bonds and contacts store and
    release must add up, over 9 bodies and their contacts."""
    out = simulate(scene="coated", apis=8, law="sjkr", bond=500.0, v0=0.5, restitution=1.0,
                   friction=0.0, rolling="none", dt=2e-8, kernel="numpy")
    assert out["energy_drift"] < 1e-4
    assert out["bonds_total"] == 8 and 0 <= out["broken"] <= 8


def test_the_coated_file_is_the_preset_written_out(tmp_path, capsys):
    scene, search = bodies.load(EXAMPLES / "coated.toml")
    layout = scene.layout
    apis = [b for b in layout.bodies if b.on == "carrier"]
    assert len(apis) == 20 and layout.stop.mode == "all"
    assert list(layout.stop.detach) == [f"{b.name}_bond" for b in apis]
    lowest = max(b.theta for b in apis)
    assert lowest < math.radians(60)
    code = main(["simulate", "--scene-file", str(EXAMPLES / "coated.toml"), "--v0", "0.5",
                 "--dt", "1e-7", "--kernel", "numpy", "--out", str(tmp_path / "c.csv"),
                 "--json"])
    got = json.loads(capsys.readouterr().out)
    assert code == 0 and got["bonds_total"] == 20
    assert got["broken"] == sum(b["broken"] for b in got["bonds"].values())
    assert got["detached"] == (got["broken"] == 20)


@pytest.mark.parametrize("edit, words", [
    ({"count": 0}, r"\[coat.api\] count must be a whole number in \[1, 5000\]"),
    ({"on": "nobody"}, r"\[coat.api\] on must name a body given by position"),
    ({"theta_max_deg": 95}, r"theta_max_deg must be in \(-90, 90\]"),
    ({"wall": "yes"}, r"\[coat.api\] wall must be true or false"),
    ({"colour": "red"}, r"\[coat.api\]: unknown key 'colour'"),
    ({"law": None, "bond": 500}, r"\[coat.api\]: .*bond needs law"),
])
def test_a_bad_coat_table_is_named(tmp_path, edit, words, capsys):
    from granucoh.core._toml import parse

    data = parse((EXAMPLES / "coated.toml").read_text(), "coated.toml")
    for key, value in edit.items():
        if value is None:
            data["coat"]["api"].pop(key)
        else:
            data["coat"]["api"][key] = value
    with pytest.raises(ValueError, match=words):
        bodies.scene_from_table(data)


def test_a_coated_carriers_bond_has_the_wall_scenes_escape_velocity_at_its_angle():
    """Two APIs on a carrier 8000 times heavier: the one below the equator comes off at the
    wall scene's escape velocity at its angle (its azimuth does not matter in a normal
    impact; the other API changes the carrier's mass by 1e-4), each within its error."""
    import attrs

    from granucoh.studies.escape import find_escape_velocity

    scene = Scene.paper("coated", "sjkr", 500.0, apis=2)
    (_, _), (theta, _) = coated.sites(scene)
    assert theta > 0
    mine = coated.as_bodies(scene)
    stop = attrs.evolve(mine.layout.stop, detach=("api_1_bond",), mode="first")
    mine = attrs.evolve(mine, layout=attrs.evolve(mine.layout, stop=stop))
    a = find_escape_velocity(mine, FixedStep(kernel="numpy"), accuracy=0.01)
    b = find_escape_velocity(Scene.paper("wall", "sjkr", 500.0, theta=theta), FixedStep(),
                             accuracy=0.01)
    assert abs(a.escape_velocity - b.escape_velocity) <= a.error_estimate + b.error_estimate


def test_escape_each_bond_from_the_command_line(capsys):
    """Each bond's own search, named with its API's place on the lattice (the searches'
    physics: the test above and test_a_coated_carriers_bond_...)."""
    code = main(["escape", "--scene", "coated", "--apis", "2", "--law", "sjkr", "--bond", "500",
                 "--accuracy", "0.2", "--no-estimate", "--each-bond", "--json"])
    got = json.loads(capsys.readouterr().out)
    assert code == 0 and set(got["bonds"]) == {"api_0_bond", "api_1_bond"}
    sites = coated.sites(Scene.paper("coated", "sjkr", 500.0, apis=2))
    for k, (theta, phi) in enumerate(sites):
        bond = got["bonds"][f"api_{k}_bond"]
        assert bond["body"] == f"api_{k}"
        assert bond["theta_deg"] == pytest.approx(math.degrees(theta))
        assert bond["phi_deg"] == pytest.approx(math.degrees(phi))
        assert bond["escape_velocity"] > 0 and bond["error_estimate"] > 0
    # the API below the equator comes off first
    assert got["bonds"]["api_1_bond"]["escape_velocity"] < got["bonds"]["api_0_bond"][
        "escape_velocity"]
    assert main(["escape", "--law", "sjkr", "--bond", "500", "--each-bond"]) == 2
    assert "each_bond: the wall scene has one bond" in capsys.readouterr().err
