"""The second hardening round (#25) kept as a regression set: every input here once gave a
traceback, a hang, a silently ignored value or a lost row, and must now get one line that
names it (exit 2 for bad input, 3 for a computation that cannot be trusted, 130 for Ctrl-C).
"""

import csv
import signal
import subprocess
import sys
import time
from typing import ClassVar

import attrs
import numpy as np
import pytest

import granucoh
from granucoh import plugins
from granucoh.studies import sweep
from granucoh.cli import main
from granucoh.laws import _builtin
from granucoh.laws.sjkr import Sjkr
from test_plugins import FakeEntryPoint, Poisoned, _plugin
from test_sweep import GRID

BASE = ["--law", "sjkr", "--bond", "500"]


def _one_line(capsys, status, *words):
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if not line.startswith("granucoh: warning")]
    assert len(lines) == 1 and "Traceback" not in err, err
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


# --- item 1: a setting the chosen integrator, search or scene does not use ---------------------
@pytest.mark.parametrize("args, words", [
    (["escape", *BASE, "--integrator", "ivp", "--dt", "1e-9"], ["dt = 1e-09", "'ivp'"]),
    (["escape", *BASE, "--method", "RK45"], ["method = 'RK45'", "'verlet'"]),
    (["escape", *BASE, "--rtol", "1e-3"], ["rtol = 0.001", "'verlet'"]),
    (["simulate", *BASE, "--v0", "0.1", "--out", "x.csv", "--rtol", "1e-3"], ["rtol"]),
    (["escape", *BASE, "--search", "bisection", "--points", "4"], ["points = 4", "bisection"]),
    (["escape", *BASE, "--no-estimate", "--levels", "2"], ["levels = 2", "--no-estimate"]),
    (["escape", *BASE, "--tol", "1e-3", "--accuracy", "0.01"], ["accuracy", "tol"]),
    (["escape", *BASE, "--scene", "oblique", "--alpha", "30", "--phi", "1e20"],
     ["phi must be in [-360, 360]"]),
    (["escape", *BASE, "--scene", "oblique", "--alpha", "30", "--spin", "0,1e300,0"],
     ["spin must be three", "1e+07"]),
    (["escape", *BASE, "--restitution", "1e-300"], ["restitution must be in [0.001, 1]"]),
    (["escape", *BASE, "--pair", "carrier_wall:restitution=5e-324"], ["carrier_wall",
                                                                       "[0.001, 1]"]),
    (["escape", *BASE, "--alpha", "30"], ["alpha", "wall scene"]),
    (["escape", *BASE, "--rolling", "none", "--pair", "api_carrier:rolling_friction=0.9"],
     ["rolling_friction is not used"]),
    (["escape", *BASE, "--law", "jkr", "--jkr-break", "max_separation", "--law-option",
      "break_at=pull_off_force"], ["--jkr-break"]),
    (["escape", *BASE, "--material", "api:density=2000", "--material", "api:density=1000"],
     ["density"]),
])
def test_an_unused_or_contradictory_setting_is_refused(args, words, capsys, tmp_path,
                                                       monkeypatch):
    monkeypatch.chdir(tmp_path)
    start = time.perf_counter()
    assert main(args) == 2
    assert time.perf_counter() - start < 10  # refused, not run
    _one_line(capsys, 2, "error", *words)


def test_a_scene_file_setting_the_integrator_does_not_use():
    with pytest.raises(ValueError, match=r"\[search\] rtol = 0 is solve_ivp's"):
        sweep.parse_scene_file("[search]\nrtol = 0\n", "s.toml")
    with pytest.raises(ValueError, match="dt = 1e-08 s is the fixed step's"):
        sweep.parse_scene_file('[search]\nintegrator = "ivp"\ndt = 1e-8\n')
    sweep.parse_scene_file('[search]\nintegrator = "ivp"\nrtol = 1e-6\n')  # used: fine


def test_the_python_api_refuses_them_too():
    with pytest.raises(ValueError, match="method = 'RK45' is solve_ivp's"):
        granucoh.api.escape(method="RK45")
    with pytest.raises(ValueError, match="phi must be in"):
        granucoh.api.escape(scene="oblique", alpha_deg=30.0, phi_deg=1e308)


# --- item 2: scene and fraction files -------------------------------------------------------
@pytest.mark.parametrize("text, words", [
    ("sweep = 5\n", ["[sweep] must be one table", "got 5"]),
    ("[[sweep]]\nbond = 1\n", ["[sweep] must be one table", "array of tables"]),
    ("x = " + "[" * 50_000 + "]" * 50_000 + "\n", ["nested 50000 deep"]),
    ("x = " + "{a=" * 20_000 + "1" + "}" * 20_000 + "\n", ["nested 20000 deep"]),
])
@pytest.mark.parametrize("command", ["sweep", "fraction"])
def test_structural_errors_of_a_file_name_it(command, text, words, tmp_path, capsys):
    if command == "fraction" and "sweep" in text:
        text = text.replace("sweep", "fraction")
        words = ["fraction must be a table"]
    path = tmp_path / "f.toml"
    path.write_text(text)
    extra = ["--out", str(tmp_path / "o.csv")] if command == "sweep" else []
    assert main([command, str(path), *extra]) == 2
    _one_line(capsys, 2, str(path), *words)


def test_nesting_is_measured_outside_strings_and_comments():
    from granucoh.core._toml import MAX_DEPTH, nesting, parse

    text = 'x = "[[[[{{{{" # [[[[[\n[a]\nb = [[1], [2]]\nc = \'\'\'\n[[[[\n\'\'\'\n'
    assert nesting(text) == 2
    assert parse(text, "t")["a"]["b"] == [[1], [2]]
    assert nesting("x = " + "[" * MAX_DEPTH + "]" * MAX_DEPTH) == MAX_DEPTH
    parse("x = " + "[" * MAX_DEPTH + "]" * MAX_DEPTH, "t")  # at the limit: read


@pytest.mark.parametrize("command", ["sweep", "fraction"])
def test_a_file_that_is_not_utf8_is_named(command, tmp_path, capsys):
    path = tmp_path / "latin.toml"
    path.write_bytes(b'x = "\xff\xfe"\n')
    extra = ["--out", str(tmp_path / "o.csv")] if command == "sweep" else []
    assert main([command, str(path), *extra]) == 2
    _one_line(capsys, 2, "latin.toml", "not UTF-8")


def test_a_distribution_without_a_quantile_function_is_refused_at_once(tmp_path, capsys):
    path = tmp_path / "f.toml"
    path.write_text('[fraction]\nlaw = "jkr"\n[fraction.distributions]\n'
                    'v0 = { dist = "studentized_range", k = 3, df = 10 }\n'
                    'pull_off_force = 25e-9\n')
    start = time.perf_counter()
    assert main(["fraction", str(path)]) == 2
    assert time.perf_counter() - start < 10
    _one_line(capsys, 2, "studentized_range", "no quantile function")


# --- item 3: work bounded before it starts ---------------------------------------------------
def test_restitution_near_zero_is_refused_before_any_run():
    from granucoh.core.materials import Material

    for e in (0.0, 5e-324, 1e-300, 1e-4):
        with pytest.raises(ValueError, match=r"restitution must be in \[0.001, 1\]"):
            Material(restitution=e)
    Material(restitution=1e-3)


# --- item 4: non-finite forces and energy drift ----------------------------------------------
@attrs.frozen
class AllNan(Sjkr):
    """A broken plugin law: its attraction is NaN everywhere."""

    name: ClassVar[str] = "allnan"

    def cohesive_force(self, overlap, pair):
        return np.full(np.shape(overlap), np.nan)


@pytest.fixture
def nan_laws(monkeypatch):
    reg = plugins.load_registry(entry_points=[
        FakeEntryPoint("builtin", "granucoh", _builtin),
        FakeEntryPoint("nan", "granucoh-nan", _plugin(AllNan, Poisoned))])
    monkeypatch.setattr(plugins, "_REGISTRY", reg)


@pytest.mark.parametrize("law", ["allnan", "poisoned"])
@pytest.mark.parametrize("command", ["simulate", "escape", "analytic", "sweep", "fraction"])
def test_a_non_finite_force_is_exit_3_naming_law_contact_and_overlap(command, law, nan_laws,
                                                                     tmp_path, capsys):
    args = {"simulate": ["simulate", "--law", law, "--bond", "500", "--v0", "0.5", "--out",
                         str(tmp_path / "n.csv")],
            "escape": ["escape", "--law", law, "--bond", "500"],
            "analytic": ["analytic", "--law", law, "--bond", "500"]}.get(command)
    if command == "sweep":
        (tmp_path / "s.toml").write_text(f'[scene]\nlaw = "{law}"\n')
        args = ["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "s.csv"),
                "--no-progress"]
    if command == "fraction":
        (tmp_path / "f.toml").write_text(
            f'[fraction]\nlaw = "{law}"\n[fraction.distributions]\nv0 = 0.5\nbond = 500\n')
        args = ["fraction", str(tmp_path / "f.toml"), "--no-progress"]
    status = main(args)
    line = _one_line(capsys, 3, "api-carrier contact's force is not finite at overlap",
                     f"cohesion '{law}'")
    assert status == 3, line


@pytest.mark.filterwarnings("ignore::granucoh.stability.StabilityWarning")
def test_an_energy_drift_above_one_is_exit_3_naming_the_step(tmp_path, capsys):
    out = tmp_path / "d.csv"
    assert main(["simulate", *BASE, "--dt", "1", "--v0", "0.1", "--out", str(out)]) == 3
    _one_line(capsys, 3, "energy ledger drifted", "dt = 1 s", "stability limit")
    assert not out.exists()  # no histories that pass for a result


@pytest.mark.filterwarnings("ignore::granucoh.stability.StabilityWarning")
def test_a_bracket_that_fails_above_the_stability_limit_says_so(capsys):
    assert main(["escape", *BASE, "--dt", "1e-5"]) == 3
    _one_line(capsys, 3, "bracket does not hold", "dt = 1e-05 s is", "stability limit")


# --- item 5: one writer per sweep file, no duplicate rows, grid order --------------------------
#: test_sweep's grid on four angles only
SMALL = GRID.split("[sweep]")[0] + "[sweep]\ntheta_deg = [0, 30, 60, 90]\n"


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_a_second_writer_is_refused_at_once_naming_the_first(tmp_path, capsys):
    import os

    scene, out = tmp_path / "g.toml", tmp_path / "g.csv"
    scene.write_text(SMALL)
    with sweep._exclusive(out):  # a first sweep holds the file
        start = time.perf_counter()
        assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 2
        assert time.perf_counter() - start < 10
        _one_line(capsys, 2, f"another sweep (process {os.getpid()})", str(out))
    assert not out.exists()
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 0  # free again


def test_duplicate_rows_are_refused_and_a_repair_keeps_grid_order(tmp_path, capsys):
    from granucoh.core.results import read_sweep

    scene, out = tmp_path / "g.toml", tmp_path / "g.csv"
    scene.write_text(SMALL)
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 0
    whole = _rows(out)
    assert len(whole) == 5
    capsys.readouterr()
    out.write_text("".join(",".join(r) + "\n" for r in [*whole, whole[2]]))
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 2
    _one_line(capsys, 2, "1 of its 5 rows repeat a point")
    with pytest.raises(ValueError, match="repeat a point"):
        read_sweep(out)
    # a row torn in the middle of the file: computed again, and the file back in grid order
    with open(out, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerows(whole[:2])
        fh.write(",".join(whole[2])[:40] + "\n")
        writer.writerows(whole[3:])
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 0
    again = _rows(out)
    assert [r[0] for r in again] == [r[0] for r in whole]
    skip = whole[0].index("simulations")  # a row's count is its batch's: this one ran alone
    assert [r[:skip] + r[skip + 1:] for r in again] == [r[:skip] + r[skip + 1:] for r in whole]


# --- item 6: Ctrl-C at any moment -------------------------------------------------------------
def test_ctrl_c_while_importing_is_one_line_and_130():
    """A KeyboardInterrupt raised inside granucoh's own imports (as Ctrl-C in the first
    fraction of a second gives), in a process run as the command."""
    code = ("import builtins, sys\n"
            "sys.orig_argv = [sys.executable, '-m', 'granucoh', 'laws']\n"
            "real = builtins.__import__\n"
            "def imp(name, globals=None, locals=None, fromlist=(), level=0):\n"
            "    if level == 1 and name == 'core.bond':\n"
            "        raise KeyboardInterrupt\n"
            "    return real(name, globals, locals, fromlist, level)\n"
            "builtins.__import__ = imp\n"
            "import granucoh\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip() == "granucoh: interrupted"
    library = code.replace("'-m', 'granucoh', ", "")  # imported by a script: re-raised
    done = subprocess.run([sys.executable, "-c", library], capture_output=True, text=True,
                          timeout=60)
    assert "KeyboardInterrupt" in done.stderr


def test_ctrl_c_while_the_command_line_loads_or_its_parser_is_built(monkeypatch, capsys):
    import builtins

    import granucoh.cli as cli
    from granucoh import _entry

    real = builtins.__import__

    def importing(name, globals=None, locals=None, fromlist=(), level=0):
        if level == 1 and name == "cli":
            raise KeyboardInterrupt
        return real(name, globals, locals, fromlist, level)

    with monkeypatch.context() as m:
        m.setattr(builtins, "__import__", importing)
        assert _entry.main() == 130
    assert capsys.readouterr().err.strip() == "granucoh: interrupted"

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["laws"]) == 130
    assert capsys.readouterr().err.strip() == "granucoh: interrupted"


@pytest.mark.parametrize("delay", [0.3, 0.6, 1.0, 2.0])
def test_ctrl_c_at_moments_of_a_command(delay):
    """SIGINT at several moments of `granucoh escape` after the interpreter's own start-up
    (imports, the parser, the runs): 130 with one line, never a traceback."""
    process = subprocess.Popen([sys.executable, "-m", "granucoh", "escape", *BASE,
                                "--kernel", "numpy"], stderr=subprocess.PIPE,
                               stdout=subprocess.PIPE, text=True)
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    if process.returncode == 0:  # finished first on a fast machine: nothing to interrupt
        return
    assert process.returncode in (130, -signal.SIGINT), err
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 1, err


# --- item 7: the plugin contract ---------------------------------------------------------------
@attrs.frozen
class Bridge(Sjkr):
    """An additive law that declares hysteresis (a liquid bridge would)."""

    name: ClassVar[str] = "bridge"
    has_hysteresis: ClassVar[bool] = True


def test_an_additive_law_declaring_hysteresis_is_refused_when_built():
    from granucoh.model.contact import ContactBuildError
    from granucoh.scene import Scene
    from granucoh.studies.testing import check_cohesion_law

    law = Bridge.from_bond(500.0, granucoh.paper_pair())
    with pytest.raises(ContactBuildError, match="'bridge' declares hysteresis but adds"):
        Scene("wall", law, v0=0.1).model()
    with pytest.raises(AssertionError, match="declares hysteresis but is additive"):
        check_cohesion_law(law, granucoh.paper_pair())


def test_the_conformance_kit_takes_the_null_law():
    from granucoh.laws.none import NoCohesion
    from granucoh.studies.testing import check_cohesion_law

    check_cohesion_law(NoCohesion(), granucoh.paper_pair())  # no ZeroDivisionError


def test_recorded_forces_include_the_attraction_at_negative_overlap(tmp_path):
    out = tmp_path / "v.csv"
    assert main(["simulate", "--law", "vdw", "--bond", "500", "--v0", "1", "--out",
                 str(out)]) == 0
    with open(out, newline="") as fh:
        table = list(csv.DictReader(fh))
    apart = [float(r["normal_force_api-carrier"]) for r in table
             if -1e-9 < float(r["overlap_api-carrier"]) < 0]
    assert apart and all(f < 0 for f in apart)  # VDW pulls across the gap (Eq. 12)


def _lsd():
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "plugins" / "granucoh-lsd"))
    try:
        from granucoh_lsd import LinearSpringDashpot
    finally:
        sys.path.pop(0)
    return LinearSpringDashpot


def test_a_combination_with_no_bonded_equilibrium_is_refused_in_one_line():
    from granucoh.model.contact import ContactBuildError
    from granucoh.scene import Scene
    from granucoh.studies.testing import compatible_cohesion

    contact = _lsd()()
    with pytest.raises(ContactBuildError, match="'linear_spring_dashpot' with cohesion law "
                                                "'sjkr' has no bonded equilibrium"):
        Scene("wall", granucoh.Sjkr.from_bond(500.0, granucoh.paper_pair()), v0=0.1,
              contact=contact).model()
    assert compatible_cohesion(contact, 500.0, granucoh.paper_pair()).name == "vdw"
    assert compatible_cohesion(granucoh.HertzMindlin(), 500.0,
                               granucoh.paper_pair()).name == "sjkr"


def test_json_records_every_laws_coefficients_and_options(capsys):
    import json

    assert main(["escape", "--law", "jkr", "--bond", "500", "--no-estimate", "--law-option",
                 "break_at=pull_off_force", "--json"]) == 0
    inputs = json.loads(capsys.readouterr().out)["inputs"]
    jkr = granucoh.Jkr.from_bond(500.0, granucoh.paper_pair())
    assert inputs["coefficients"]["cohesion"]["surface_energy"] == pytest.approx(
        jkr.surface_energy, rel=1e-12)
    assert inputs["coefficients"]["cohesion"]["break_at"] == "pull_off_force"
    assert inputs["law_options"]["break_at"] == "pull_off_force"


def test_law_options_are_sweepable(tmp_path):
    spec = sweep.parse_scene_file('[scene]\nkind = "impulsive"\nlaw = "jkr"\n'
                                  '[sweep.law_options]\nbreak_at = ["max_separation", '
                                  '"pull_off_force"]\n')
    points = spec.points()
    assert [sweep._scene(p, spec.law_options).cohesion.break_at for p in points] == [
        "max_separation", "pull_off_force"]
    assert len({sweep.point_key(p, spec.law_options) for p in points}) == 2
    with pytest.raises(ValueError, match="law_options.break_at = 'nope'"):
        sweep.parse_scene_file('[scene]\nlaw = "jkr"\n[sweep.law_options]\n'
                               'break_at = ["nope"]\n')


def test_a_coefficient_may_not_shadow_a_contract_method():
    from granucoh.model.contact import ContactBuildError
    from granucoh.scene import Scene

    @attrs.frozen
    class Shadow(Sjkr):
        name: ClassVar[str] = "shadow"
        normal_stiffness: float = 1.0

    assert "coefficient 'normal_stiffness'" in plugins._validate_law(Shadow)
    with pytest.raises(ContactBuildError, match="CohesionLaw.normal_stiffness"):
        Scene("wall", Shadow(40424.0), v0=0.1).model()
