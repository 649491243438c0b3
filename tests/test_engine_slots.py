"""The engine from slots: every law slot real in both integrators, planar and 3-D."""

import ast
import math
import pathlib
from typing import ClassVar

import attrs
import numpy as np
import pytest

import granucoh
from granucoh import scenes
from granucoh.studies import testing
from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import EventDriven, FixedStep
from granucoh.laws import ContactLaw, HertzMindlin, Jkr, RollingResistance, Sjkr, Vdw
from granucoh.core.materials import Pair, Particle
from granucoh.model import ContactBuildError, ContactModel
from granucoh.scene import Scene
from stiff_hertz import StiffHertz

PACKAGE = pathlib.Path(granucoh.__file__).parent


# --- laws a plugin author writes -----------------------------------------------------


@attrs.frozen
class Hooke(ContactLaw):
    """A linear spring–dashpot, k_n = factor E* R*, written to exactly the abstract signatures."""

    name: ClassVar[str] = "hooke_test"
    elastic_model: ClassVar[str] = "linear"
    factor: float = 0.1

    def _k(self, pair):
        return self.factor * pair.effective_modulus * pair.effective_radius

    def elastic_normal_force(self, overlap, pair, contact_radius=None):
        return self._k(pair) * np.maximum(overlap, 0.0)

    def elastic_potential(self, overlap, pair, contact_radius=None):
        return 0.5 * self._k(pair) * np.maximum(overlap, 0.0) ** 2

    def normal_stiffness(self, overlap, pair, contact_radius=None):
        return np.where(np.asarray(overlap) > 0, self._k(pair), 0.0)

    def normal_damping_coefficient(self, overlap, pair, restitution, contact_radius=None):
        # exact restitution of a linear spring-dashpot: c = 2 beta sqrt(k m)
        ln_e = np.log(restitution)
        beta = -ln_e / np.sqrt(ln_e**2 + math.pi**2)
        return np.where(np.asarray(overlap) > 0,
                        2 * beta * np.sqrt(self._k(pair) * pair.effective_mass), 0.0)

    def tangential_stiffness(self, overlap, pair, contact_radius=None):
        return np.where(np.asarray(overlap) > 0, 2.0 / 7.0 * self._k(pair), 0.0)

    def tangential_damping_coefficient(self, overlap, pair, restitution, contact_radius=None):
        return 0.0 * np.asarray(self.normal_damping_coefficient(overlap, pair, restitution))


@attrs.frozen
class ViscousRolling(RollingResistance):
    """A direct rolling law, written to exactly the abstract torque() signature."""

    name: ClassVar[str] = "viscous_test"
    coefficient: float = 1e-16  # N m s

    def torque(self, relative_angular_velocity, normal_force, pair, rolling_friction):
        return tuple(-self.coefficient * w for w in relative_angular_velocity)


def _wall(contact=None, rolling=None, **kw):
    pair = granucoh.paper_pair()
    return Scene("wall", Sjkr.from_bond(500.0, pair), kw.pop("v0", 0.3),
                 contact=contact or HertzMindlin(),
                 rolling=rolling or granucoh.ConstantDirectionalTorque(), **kw)


# --- a replaced slot changes the physics everywhere -----------------------------------------


@pytest.mark.parametrize("planar", [True, False])
def test_a_stiffer_contact_law_shortens_the_impact_in_both_integrators(planar):
    """Doubling the elastic force (E -> 2E in the contact law) shortens the Hertz impact by
    2^(-2/5) (duration ~ (m^2 / (R E^2 v))^(1/5)) — in both integrators, planar and 3-D."""
    plain, stiff = _wall(v0=0.05, planar=planar), _wall(StiffHertz(), v0=0.05, planar=planar)
    for integ in (FixedStep(dt=2e-8), EventDriven(rtol=1e-8)):
        a, b = integ.run(plain.model()), integ.run(stiff.model())
        assert not a.detached and not b.detached
        assert float(b.leave_time) / float(a.leave_time) == pytest.approx(2 ** -0.4, rel=0.01)


def test_a_stiffer_contact_law_moves_the_escape_velocity():
    plain = find_escape_velocity(_wall(), FixedStep(dt=1e-7), estimate=False, tol=0.001)
    stiff = find_escape_velocity(_wall(StiffHertz()), FixedStep(dt=1e-7), estimate=False,
                                 tol=0.001)
    assert abs(float(stiff.escape_velocity) - float(plain.escape_velocity)) > 0.005
    # the contact model solved the new equilibrium: the API starts at rest on the stiffer law
    model = _wall(StiffHertz()).model().system.contact("bond").model
    d_e = model.equilibrium_overlap()
    assert d_e < Sjkr.from_bond(500.0, granucoh.paper_pair()).equilibrium_overlap(
        granucoh.paper_pair())
    assert abs(float(model.net_normal_force(d_e))) < 1e-12 * 4e-9


def test_laws_written_to_the_abstract_signatures_run_everywhere():
    pair = Pair(Particle.api(), Particle.carrier(), restitution=0.8)
    testing.check_contact_law(Hooke(), pair)
    testing.check_rolling_law(ViscousRolling(), pair)
    testing.check_law_in_scenes(contact=Hooke(), cohesion=Vdw.from_bond(500.0, pair))
    testing.check_law_in_scenes(rolling=ViscousRolling())


def test_built_in_laws_pass_the_kit():
    pair = Pair(Particle.api(), Particle.carrier(), restitution=0.8)
    testing.check_contact_law(HertzMindlin(), pair)
    for law in (granucoh.ConstantDirectionalTorque(), granucoh.NoRollingResistance()):
        testing.check_rolling_law(law, pair)
    testing.check_law_in_scenes(cohesion=Jkr.from_bond(500.0, pair))


def test_the_kit_catches_a_potential_that_disagrees_with_its_force():
    @attrs.frozen
    class BadPotential(HertzMindlin):
        name: ClassVar[str] = "bad_potential"

        def elastic_potential(self, overlap, pair, contact_radius=None):
            return 1.1 * super().elastic_potential(overlap, pair, contact_radius)

    with pytest.raises(AssertionError, match="d\\(elastic_potential\\)/d\\(overlap\\) differs"):
        testing.check_contact_law(BadPotential(), granucoh.paper_pair())


def test_bad_slot_combinations_fail_when_built_naming_both_laws():
    pair = granucoh.paper_pair()
    with pytest.raises(ContactBuildError, match="cannot use cohesion law 'jkr' with contact law "
                                                "'hooke_test'"):
        ContactModel.build(pair, Hooke(), Jkr.from_bond(500.0, pair))
    with pytest.raises(ValueError, match="cannot use cohesion law 'jkr' with contact law"):
        Scene("wall", Jkr.from_bond(500.0, pair), 0.2, contact=Hooke()).model()


def test_a_non_hertz_contact_law_gets_its_own_equilibrium():
    """A linear spring against VDW's constant attraction F_c rests at F_c / k, not at the
    closed form the cohesion law gives for Hertz."""
    pair = granucoh.paper_pair()
    vdw = Vdw.from_bond(500.0, pair)
    model = ContactModel.build(pair, Hooke(), vdw)
    k = Hooke().factor * pair.effective_modulus * pair.effective_radius
    assert model.equilibrium_overlap() == pytest.approx(vdw.contact_force(pair) / k, rel=1e-12)
    assert model.equilibrium_overlap() != pytest.approx(vdw.equilibrium_overlap(pair), rel=0.1)


# --- scenes are modules ---------------------------------------------------------------------


@pytest.fixture
def drop():
    import drop_scene

    scenes.register(drop_scene, replace=True)
    return drop_scene


def test_a_new_scene_is_one_module(drop):
    assert "drop" in scenes.names()
    pair = granucoh.paper_pair()
    law = Sjkr.from_bond(500.0, pair)
    scene = Scene("drop", law, 0.2, rolling=granucoh.NoRollingResistance(), static_friction=0.0)
    model = scene.model()
    assert model.describe()["state_size"] == 2 * 5 and model.stop.detach == "bond"
    run = EventDriven(rtol=1e-9).run(model, record=True)
    tr = run.trajectory
    d_e = law.equilibrium_overlap(pair)
    assert np.max(tr.overlap["api-carrier"]) > 1.05 * d_e  # the API presses into the carrier
    e = tr.energy["total"]
    assert np.max(np.abs(e - e[0])) <= 1e-6 * e[0]  # e = 1, no friction: energy conserved
    found = find_escape_velocity(scene, FixedStep(dt=1e-7), estimate=False, tol=0.002,
                                 bracket=(0.05, 2.0))
    v_e = float(found.escape_velocity)
    flung = FixedStep(dt=1e-7, record_every=1).run(attrs.evolve(scene, v0=1.1 * v_e).model())
    assert flung.detached
    assert flung.trajectory.vz[-1, 0] > flung.trajectory.vz[-1, 1]  # thrown off upwards
    for integ in (FixedStep(dt=1e-7), EventDriven(rtol=1e-8)):
        assert not integ.run(attrs.evolve(scene, v0=0.9 * v_e).model()).detached


# --- planar and 3-D, coupled constraints -------------------------------------------------------


@pytest.mark.parametrize("kind,kw", [
    ("wall", dict(v0=np.array([0.14, 0.5]), theta=0.3)),
    ("impulsive", dict(v0=np.array([0.006, 0.02]), theta=0.7)),
    ("slide", dict(v0=0.01, gravity=True, static_friction=0.3)),
])
def test_planar_and_3d_agree_to_round_off(kind, kw):
    pair = granucoh.paper_pair()
    law = Sjkr.from_bond(500.0, pair) if kind != "slide" else Sjkr(0.0)
    planar = Scene(kind, law, restitution=0.8, **kw)
    full = attrs.evolve(planar, planar=False)
    a = FixedStep(dt=1e-7, record_every=5).run(planar.model())
    b = FixedStep(dt=1e-7, record_every=5).run(full.model())
    assert np.array_equal(a.detached, b.detached) and np.array_equal(a.reason, b.reason)
    np.testing.assert_allclose(np.nan_to_num(b.detach_time), np.nan_to_num(a.detach_time),
                               rtol=1e-12)
    for name in ("x", "z", "vx", "vz", "omega"):
        np.testing.assert_allclose(getattr(b.trajectory, name), getattr(a.trajectory, name),
                                   rtol=1e-9, atol=1e-12 * np.max(np.abs(getattr(a.trajectory,
                                                                                 name))))
    assert np.all(b.trajectory.y == 0) and np.all(b.trajectory.angular_velocity[..., [0, 2]] == 0)


def test_coupled_cdt_holds_both_contacts_that_share_the_carrier():
    """API–carrier and carrier–wall both lock: after every step both relative rotations are
    zero to round-off, which needs the two torques solved together: solved one at a time, the
    API's torque (~1e-15 N m) would spin the carrier (I ~ 2.5e-17 kg m^2) by ~1e-5 rad/s per
    step."""
    scene = _wall(v0=0.01, theta=0.4)
    run = FixedStep(dt=2e-7, record_every=1).run(scene.model())
    tr = run.trajectory
    w_api, w_car = tr.omega[:, 0], tr.omega[:, 1]
    contact = tr.overlap["carrier-wall"] > 0
    scale = 0.01 / 5e-6
    assert np.all(np.abs(w_car[contact][1:]) <= 1e-12 * scale)  # carrier–wall locked
    assert np.all(np.abs((w_api - w_car)[contact][1:]) <= 1e-12 * scale)  # API–carrier locked
    assert np.max(np.abs(tr.vx[contact, 0])) > 0  # while the API is pushed sideways


def test_the_event_driven_integrator_locks_coupled_contacts_too():
    scene = _wall(v0=0.01, theta=0.4)
    run = EventDriven(rtol=1e-9).run(scene.model(), record=True)
    tr = run.trajectory
    contact = tr.overlap["carrier-wall"] > 0
    scale = 0.01 / 5e-6
    assert np.max(np.abs(tr.omega[contact, 1])) <= 1e-9 * scale
    assert np.max(np.abs((tr.omega[:, 0] - tr.omega[:, 1])[contact])) <= 1e-9 * scale


# --- the architecture holds ------------------------------------------------------------------------

CONCRETE_LAWS = ("hertz_mindlin", "jkr", "sjkr", "vdw", "rolling")
ENGINE = ["model", "integrators", "scenes", "stability.py", "studies/escape.py"]


def _modules(parts):
    for part in parts:
        path = PACKAGE / part
        yield from (sorted(path.rglob("*.py")) if path.is_dir() else [path])


def test_no_engine_module_imports_a_concrete_law():
    for path in _modules(ENGINE):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                last = node.module.split(".")[-1]
                assert not (("laws" in node.module) and last in CONCRETE_LAWS), (
                    f"{path.relative_to(PACKAGE)} imports the concrete law module {node.module}")


def test_nothing_outside_the_scene_modules_asks_which_scene_it_is():
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel.startswith("scenes/") or rel in ("scene.py",):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                # a body's kind ("sphere", "plane") is its geometry, not a scene's name
                names = [n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute)
                         and "bod" not in ast.unparse(n.value)]
                assert "kind" not in names or not any(
                    isinstance(c, ast.Constant) and c.value in scenes.BUILTIN
                    for c in ast.walk(node)), f"{rel}:{node.lineno} tests the scene kind"


def _docstring_lines(node) -> int:
    first = node.body[0] if node.body else None
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and \
            isinstance(first.value.value, str):
        return first.end_lineno - first.lineno + 1
    return 0


def test_functions_are_short_and_no_closure_carries_mutable_state():
    """At most 60 lines of code a function (its docstring, with its examples, aside)."""
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1 - _docstring_lines(node)
                assert length <= 60, f"{path.name}: {node.name} has {length} lines"
            assert not isinstance(node, ast.Nonlocal), f"{path.name}:{node.lineno}: nonlocal"


def test_dropping_finished_members_changes_no_number(monkeypatch):
    """The driver drops finished members from a batch (half done, 16 or more): the members
    that go on get exactly the numbers they get when nobody is dropped."""
    from granucoh.integrators import driver

    scene = Scene.paper("wall", "sjkr", np.array([500.0, 5000.0]),
                        v0=np.linspace(0.1, 2.5, 16)[:, None], restitution=0.8)
    compacted = FixedStep(dt=3e-7, kernel="numpy").run(scene.model())  # the NumPy driver's
    monkeypatch.setattr(driver, "COMPACT_MIN", 10**9)
    full = FixedStep(dt=3e-7, kernel="numpy").run(scene.model())
    assert compacted.detached.shape == (16, 2) and 0 < compacted.detached.sum() < 32
    for key in ("detached", "detach_time", "end_time", "leave_time", "reason"):
        a, b = getattr(compacted, key), getattr(full, key)
        assert np.array_equal(a, b) if key == "reason" else np.array_equal(
            np.nan_to_num(a), np.nan_to_num(b)), key


def test_docs_refer_only_to_files_in_the_repository():
    """The conventions the code cites live in docs/ (no DESIGN.md or ../shared outside it)."""
    root = PACKAGE.parent
    files = [*PACKAGE.rglob("*.py"), *(root / "docs").glob("*.md"), root / "README.md"]
    for path in files:
        text = path.read_text()
        assert "DESIGN.md" not in text and "../shared" not in text, path
    assert (root / "docs" / "physics.md").exists() and (root / "docs" / "architecture.md").exists()
    # .ci/run takes the install and test commands from the README's first sh block
    block = (root / "README.md").read_text().split("```sh\n", 1)[1].split("```", 1)[0]
    install, tests = block.strip().splitlines()
    assert 'pip install ".[test]"' in install and "granucoh escape" in install
    assert tests == "python -m pytest"
