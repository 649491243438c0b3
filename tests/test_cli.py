"""The CLI: JSON shapes, agreement with the Python API, one-line errors with status 2."""

import json
import re
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig

import pytest

import granucoh
from granucoh.cli import main


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *args):
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    return json.loads(out)


def test_laws_json(capsys):
    r = run_json(capsys, "laws")
    got = {(law["kind"], law["name"]): law for law in r["laws"]}
    assert {("cohesion", "sjkr"), ("cohesion", "jkr"), ("cohesion", "vdw"),
            ("contact", "hertz_mindlin"), ("rolling", "cdt"), ("rolling", "none")} <= set(got)
    assert got[("cohesion", "sjkr")]["parameters"] == [{
        "name": "cohesion_energy_density", "unit": "J/m^3",
        "description": "k of Eq. 9: attraction per unit Hertzian contact area pi R* delta"}]
    assert got[("cohesion", "vdw")]["distribution"] == "granucoh"
    assert r["granucoh_version"] == granucoh.version()


@pytest.mark.parametrize("law,keys", [
    ("sjkr", {"k"}), ("jkr", {"surface_energy"}),
    ("vdw", {"surface_energy", "hamaker", "z_in", "z_out"}),
])
def test_params_json(capsys, law, keys):
    r = run_json(capsys, "params", "--law", law, "--bond", "500")
    assert {"law", "bond", "force", "equilibrium_overlap", "cohesion_energy", "inputs",
            "granucoh_version"} | keys <= set(r)
    assert r == granucoh.cohesion_parameters(law, 500.0)  # one call of the Python API
    assert r["inputs"]["material"]["youngs_modulus"] == 5e6


def test_params_radii_and_options(capsys):
    r = run_json(capsys, "params", "--law", "jkr", "--bond", "1000", "--api-radius", "2e-6",
                 "--carrier-radius", "5e-5", "--jkr-break", "pull_off_force")
    assert r["inputs"]["api_radius"] == 2e-6 and r["inputs"]["law_options"] == {
        "break_at": "pull_off_force"}
    assert r == granucoh.cohesion_parameters("jkr", 1000.0, 2e-6, 5e-5, break_at="pull_off_force")


def test_analytic_json(capsys):
    r = run_json(capsys, "analytic", "--law", "sjkr", "--bond", "500", "--theta", "0",
                 "--theta", "45", "--theta", "90")
    assert r["theta_deg"] == [0.0, 45.0, 90.0] and len(r["escape_velocity"]) == 3
    law = granucoh.Sjkr.from_bond(500, granucoh.paper_pair())
    assert r["escape_velocity"][2] == pytest.approx(
        granucoh.south_pole_escape_velocity(law, granucoh.paper_pair()), rel=1e-14)


def test_text_output(capsys):
    code, out, _ = run(capsys, "params", "--law", "sjkr", "--bond", "500")
    assert code == 0 and "k " in out and "J/m^3" in out
    code, out, _ = run(capsys, "analytic", "--law", "sjkr", "--bond", "500", "--theta", "90")
    assert code == 0 and "theta =  90.00 deg" in out


BAD = [
    (["params", "--law", "sjkr", "--bond", "-5"], "--bond: must be in [0.01, 1e+09], got '-5'"),
    (["params", "--law", "sjkr", "--bond", "abc"], "--bond: must be a number, got 'abc'"),
    (["params", "--law", "sjkr", "--bond", "inf"], "--bond: must be finite"),
    (["params", "--law", "sjkr"], "give --bond or --surface-energy"),
    (["params", "--law", "sjkr", "--bond", "5", "--surface-energy", "1e-4"],
     "argument --surface-energy: not allowed with argument --bond"),
    (["escape", "--law", "none", "--bond", "5"], "cohesion law 'none' has no strength"),
    (["escape", "--law", "jkr", "--bond", "5", "--radius", "1e-5"],
     "--radius is the sphere scene's sphere radius"),
    (["params", "--law", "dmt", "--bond", "5"], "unknown cohesion law 'dmt'"),
    (["escape", "--law", "sjkr", "--bond", "5", "--alpha", "30"],
     "alpha has no meaning in the wall scene (a normal impact, the carrier not spinning: the "
     "oblique scene has them): leave it 0, got 30.0 deg"),
    (["escape", "--scene", "impulsive", "--law", "sjkr", "--bond", "5", "--spin", "0,1,0"],
     "spin has no meaning in the impulsive scene"),
    (["simulate", "--scene", "slide", "--law", "sjkr", "--bond", "5", "--gravity", "--phi",
      "10", "--v0", "0.1", "--out", "/tmp/slide.csv"], "phi has no meaning in the slide scene"),
    (["params", "--law", "jkr", "--bond", "5", "--jkr-break", "max_separation",
      "--law-option", "break_at=pull_off_force"],
     "--jkr-break and --law-option break_at= both set the cohesion law's break_at"),
    (["params", "--law", "jkr", "--bond", "5", "--law-option", "break_at=pull_off_force",
      "--law-option", "break_at=max_separation"], "--law-option break_at is given twice"),
    (["escape", "--law", "sjkr", "--bond", "5", "--material", "wall:youngs_modulus=1e9",
      "--material", "wall:youngs_modulus=2e9"],
     "--material wall:youngs_modulus is given twice (1e+09 and 2e+09)"),
    (["escape", "--law", "sjkr", "--bond", "5", "--rolling", "none", "--rolling-friction",
      "0.9"], "--rolling-friction is not used: --rolling none has no rolling resistance"),
    (["escape", "--law", "sjkr", "--bond", "5", "--rolling", "none", "--pair",
      "api_carrier:rolling_friction=0.9"],
     "--pair api_carrier:rolling_friction is not used: --rolling none"),
    (["params", "--law", "sjkr", "--bond", "5", "--api-radius", "0"], "--api-radius: must be in [1e-08, 0.01] m"),
    (["params", "--law", "sjkr", "--bond", "5", "--poisson-ratio", "0.5"],
     "poisson_ratio must be in the open interval (-1, 0.5), got 0.5"),
    (["params", "--law", "sjkr", "--bond", "5", "--jkr-break", "pull_off_force"],
     "cohesion law 'sjkr' has no option 'break_at'; its options: area"),
    (["params", "--law", "jkr", "--bond", "5", "--jkr-break", "C"], "invalid choice: 'C'"),
    (["params", "--law", "vdw", "--bond", "5", "--z-in", "1e-8"],
     "outer_cutoff must be > inner_cutoff"),
    (["params", "--law", "vdw", "--bond", "5", "--z-in", "1e-10", "--hamaker", "1e-21"],
     "at most one of inner_cutoff and hamaker_constant"),
    (["analytic", "--law", "sjkr", "--bond", "5", "--theta", "91"],
     "theta must be in [0, 90] degrees, got [91.0]"),
    (["analytic", "--law", "sjkr", "--bond", "5", "--path", "x"], "invalid choice: 'x'"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["params", "--law", "sjkr", "--bond", "5", "--carrier-radius", "-1e-4"],
     "--carrier-radius: must be in [1e-08, 0.01] m"),
    (["params", "--law", "sjkr", "--bond", "5", "--density", "0"], "--density: must be in [10, 100000] kg/m^3"),
    (["params", "--law", "sjkr", "--bond", "5", "--youngs-modulus", "nan"],
     "--youngs-modulus: must be finite"),
    (["params", "--law", "sjkr", "--bond", "5", "--poisson-ratio", "x"],
     "--poisson-ratio: must be a number"),
    (["params", "--law", "vdw", "--bond", "5", "--z-out", "0"], "--z-out: must be > 0"),
    (["params", "--law", "vdw", "--bond", "5", "--hamaker", "-1"], "--hamaker: must be > 0"),
    (["params", "--law", "vdw", "--bond", "5", "--z-in", "-1"], "--z-in: must be > 0"),
    (["analytic", "--law", "sjkr", "--bond", "5", "--theta", "abc"],
     "--theta: must be a number"),
    (["analytic", "--law", "sjkr", "--bond", "5", "--theta", "-1"],
     "theta must be in [0, 90] degrees"),
    (["analytic", "--law", "jkr", "--bond", "5", "--z-in", "1e-9"],
     "cohesion law 'jkr' has no option 'inner_cutoff'; its options: break_at"),
    (["laws", "--bond", "5"], "unrecognized arguments: --bond 5"),
    (["escape", "--law", "sjkr", "--bond", "500", "--dt", "-1e-7"], "--dt: must be > 0"),
    (["escape", "--law", "sjkr", "--bond", "500", "--tol", "0"], "--tol: must be > 0"),
    (["escape", "--law", "sjkr", "--bond", "500", "--dt", "fast"], "--dt: must be a number"),
    (["escape", "--law", "sjkr", "--bond", "500", "--points", "0"], "--points: must be >= 1"),
    (["escape", "--law", "sjkr", "--bond", "500", "--points", "2.5"],
     "--points: must be a whole number"),
    (["escape", "--law", "sjkr", "--bond", "500", "--restitution", "1.5"],
     "restitution must be in [0.001, 1]"),
    (["escape", "--law", "sjkr", "--bond", "500", "--friction", "-0.1"],
     "static_friction must be finite and >= 0"),
    (["escape", "--law", "sjkr", "--bond", "500", "--rolling-friction", "-1"],
     "rolling_friction must be finite and >= 0"),
    (["escape", "--law", "sjkr", "--bond", "500", "--theta", "80"],
     "theta must be <= 64."),
    (["escape", "--law", "sjkr", "--bond", "500", "--theta", "95"],
     "theta must be in [0, 90] degrees"),
    (["escape", "--law", "sjkr", "--bond", "500", "--rolling", "epsd"],
     "unknown rolling law 'epsd'; registered rolling laws: cdt, none"),
    (["escape", "--law", "sjkr", "--bond", "500", "--integrator", "euler"],
     "invalid choice: 'euler'"),
    (["escape", "--law", "sjkr", "--bond", "500", "--integrator", "ivp", "--rtol", "0.5"],
     "--rtol: must be in [1e-13, 0.1], got '0.5'"),
    (["escape", "--law", "sjkr", "--bond", "500", "--method", "Euler"], "invalid choice: 'Euler'"),
    (["escape", "--law", "sjkr", "--bond", "500", "--scene", "orbit"], "invalid choice: 'orbit'"),
    (["escape", "--law", "sjkr", "--bond", "500", "--scene", "slide", "--gravity"],
     "scene 'slide' has no detachment to search for"),
    (["escape", "--law", "sjkr", "--bond", "500", "--accuracy", "0.7"],
     "accuracy must be in (0, 0.5)"),
    (["escape", "--law", "sjkr", "--bond", "500", "--accuracy", "nan"],
     "--accuracy: must be finite"),
    (["escape", "--law", "sjkr", "--bond", "500", "--levels", "0"], "--levels: must be >= 1"),
    (["params", "--law", "sjkr", "--bond", "500", "--law-option", "law=1"],
     "cohesion law 'sjkr' has no option 'law'"),
    (["analytic", "--law", "sjkr", "--bond", "500", "--law-option", "path=x"],
     "cohesion law 'sjkr' has no option 'path'"),
    (["escape", "--law", "sjkr", "--bond", "500", "--points", "100000000"],
     "--points: must be in [1, 1024]"),
    (["simulate", "--law", "sjkr", "--bond", "500", "--v0", "0.1", "--out", "/tmp/x.csv",
      "--plot", "/tmp/y.csv"], "--plot '/tmp/y.csv': the file name must end in one of"),
    (["simulate", "--law", "sjkr", "--bond", "500", "--out", "x.csv"],
     "the following arguments are required: --v0"),
    (["simulate", "--law", "sjkr", "--bond", "500", "--v0", "0", "--out", "x.csv"],
     "--v0 must be in [1e-06, 1000] m/s, got 0"),
]


@pytest.mark.parametrize("args,message", BAD)
def test_bad_input_exits_2_with_one_line(capsys, args, message):
    with pytest.raises(SystemExit) as info:
        code = main(args)
        raise SystemExit(code)
    assert info.value.code == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granucoh: error: ") and message in lines[0]
    assert "Traceback" not in err


def test_console_script_runs():
    script = shutil.which("granucoh", path=sysconfig.get_path("scripts")) or shutil.which("granucoh")
    assert script, "the granucoh console script is not installed (pip install the project)"
    p = subprocess.run([script, "params", "--law", "sjkr", "--bond", "500", "--json"],
                       capture_output=True, text=True, check=True)
    assert round(json.loads(p.stdout)["k"], -1) == 40_420


def test_escape_json_reproduces_table_3_first_row(capsys):
    r = run_json(capsys, "escape", "--scene", "wall", "--law", "sjkr", "--bond", "500")
    assert round(r["escape_velocity"], 2) == 0.15  # Table 3, Bo = 500
    lo, hi = r["bracket"]
    assert lo < r["escape_velocity"] < hi and hi - lo <= 0.01
    assert r["integrator"] == "verlet" and r["simulations"] > 0
    # dt "auto": below the stability limit, and refined until the error meets 0.5 %
    assert r["dt"] < r["critical_time_step"] and r["met"] is True
    assert r["error_estimate"] <= 0.005 * r["escape_velocity"]
    assert r["levels"][0]["dt"] == pytest.approx(2 * r["levels"][-1]["dt"], rel=1e-12)
    assert r["inputs"]["pairs"]["api_carrier"]["rolling_friction"] == 0.3
    assert r["inputs"]["rolling_friction"] is None  # as given: none for every contact at once
    assert r["granucoh_version"] == granucoh.version()
    again = run_json(capsys, "escape", "--scene", "wall", "--law", "sjkr", "--bond", "500")
    assert again == r  # deterministic


def test_escape_ivp_and_bisection(capsys):
    r = run_json(capsys, "escape", "--scene", "impulsive", "--law", "sjkr", "--bond", "500",
                 "--theta", "90", "--integrator", "ivp", "--method", "RK45", "--rtol", "1e-7",
                 "--tol", "1e-4", "--search", "bisection")
    assert r["integrator"] == "ivp" and r["method"] == "RK45"
    # the given rtol starts the search; the result names the finest one used
    assert r["levels"][0]["rtol"] == 1e-7 and r["rtol"] == 1e-8
    assert r["tolerance"] == 1e-4 and r["error_estimate"] <= 1e-4
    assert r["search"] == "bisection" and r["points"] == 1
    law = granucoh.Sjkr.from_bond(500, granucoh.paper_pair())
    v_sp = granucoh.south_pole_escape_velocity(law, granucoh.paper_pair())
    assert r["escape_velocity"] == pytest.approx(v_sp, rel=0.01)  # Eq. 17


def test_simulate_writes_histories(capsys, tmp_path):
    csv, png = tmp_path / "h.csv", tmp_path / "h.png"
    r = run_json(capsys, "simulate", "--law", "sjkr", "--bond", "500", "--v0", "0.3",
                 "--out", str(csv), "--plot", str(png))
    assert r["detached"] is True and r["stop_reason"] == "detached"
    assert r["model"]["state_size"] == 13
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("t,api_x,carrier_x") and len(rows) > 10
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, _ = run(capsys, "escape", "--law", "sjkr", "--bond", "500")
    value, error = map(float, re.search(r"v_e = ([\d.]+) ± ([\d.]+) m/s", out).groups())
    assert code == 0 and round(value, 2) == 0.15 and 0 < error < 0.005 * value  # with its error


@pytest.mark.parametrize("name,files", [("table2", ["table2.png"]), ("fig7", ["fig7.png"]),
                                        ("figA4", ["figA4a.png", "figA4b.png"])])
def test_figure_command_writes_pngs(capsys, tmp_path, name, files):
    r = run_json(capsys, "figure", name, "--out", str(tmp_path / "out"))
    assert [Path(f).name for f in r["files"]] == files
    for f in files:
        assert (tmp_path / "out" / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figure_command_bad_name(capsys):
    assert main(["figure", "fig99"]) == 2  # main returns the status, never raises
    assert "invalid choice: 'fig99'" in capsys.readouterr().err


def test_figure_names_without_matplotlib_match_the_gallery():
    from granucoh.outputs.gallery import FIGURES
    from granucoh.outputs.gallery_names import NAMES

    assert NAMES == tuple(FIGURES)


def test_import_and_the_quick_commands_load_neither_matplotlib_nor_scipy_integrate():
    """Start-up: matplotlib only to draw, scipy.integrate only for the event-driven
    integrator (a fresh interpreter, so other tests' imports do not count)."""
    import subprocess
    import sys

    code = ("import sys; from granucoh.cli import main; import io, contextlib; "
            "f = io.StringIO(); contextlib.redirect_stdout(f).__enter__(); "
            "main(['laws']); main(['params', '--law', 'sjkr', '--bond', '500']); "
            "main(['analytic', '--law', 'sjkr', '--bond', '500']); "
            "sys.stderr.write(' '.join(m for m in ('matplotlib', 'scipy.integrate', 'dask') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stderr.strip() == ""


def test_progress_bars_on_a_terminal_only(capsys, monkeypatch, tmp_path):
    args = ["escape", "--law", "sjkr", "--bond", "500", "--dt", "3e-7", "--no-estimate",
            "--tol", "0.005"]
    assert main(args) == 0
    assert "run/s" not in capsys.readouterr().err  # not a terminal: no bar
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "escape" in err and "rounds=" in err  # the bar, on standard error
    assert main([*args, "--no-progress"]) == 0
    assert "rounds=" not in capsys.readouterr().err
    assert main(["figure", "table4", "--out", str(tmp_path)]) == 0
    assert "figure" in capsys.readouterr().err
    assert main(["simulate", "--law", "sjkr", "--bond", "500", "--v0", "0.1", "--dt", "1e-8",
                 "--out", str(tmp_path / "r.csv")]) == 0
    assert "step" in capsys.readouterr().err


def test_two_outputs_or_an_output_and_its_input_that_are_one_file_are_refused(capsys, tmp_path):
    """`simulate --out X --plot X` had written the CSV, then the PNG over it, exit 0; a sweep
    writing over its own scene file: refused before any run, naming both."""
    same = str(tmp_path / "x.png")
    base = ["simulate", "--law", "sjkr", "--bond", "500", "--v0", "0.1"]
    for extra, flags in ((["--out", same, "--plot", same], "--out and --plot"),
                         (["--out", same, "--animate", str(tmp_path / "." / "x.png")],
                          "--out and --animate")):
        assert main([*base, *extra]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"{flags} name the same file" in err[0]
    assert not (tmp_path / "x.png").exists()
    scene = tmp_path / "s.toml"
    scene.write_text('[scene]\\nkind = "wall"\\n')
    assert main(["sweep", str(scene), "--out", str(scene)]) == 2
    assert "the scene file and --out name the same file" in capsys.readouterr().err
    assert scene.read_text() == '[scene]\\nkind = "wall"\\n'
