"""Fuzzing the command line: any command line and any scene file is answered or refused in
one line, with status 0, 2, 3 or 130, never a traceback, and never after a long run.

Hypothesis builds command lines from every command and option, with values from the whole
float range (NaN, inf, subnormals, huge), text, unicode, long strings and paths, and scene
files with missing, extra and mistyped keys and grids of any size. Each runs in-process
through ``granucoh.cli.main``. The default profile is fast (120 command lines, 60 scene
files); ``pytest --run-slow -m slow tests/test_fuzz.py`` runs 2000 of each.
"""

import contextlib
import io
import signal
import time
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from granucoh.cli import MESSAGE_LIMIT, main

BUDGET = 30.0  # s: a bad input is refused before any work; a good one is a quick search

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "5e-324", "1e308", "-0", "0", "1e-300", "1e300",
                     "-1", "0.5", "1", "2", "90", "1e-7", "6e-7", "1e-20"]),
    st.integers(-10**30, 10**30).map(str),
)
TEXT = st.one_of(st.text(max_size=20), st.text(min_size=2000, max_size=2500),
                 st.sampled_from(["", " ", "-", "--", "é", "∞", "\x00", "sjkr", "jkr", "a:b=c",
                                  "wall:youngs_modulus=inf", "carrier_wall:static_friction=-1",
                                  "api:density=1e400", "law=1", "bond=2", "path=x",
                                  "break_at=pull_off_force", "area=lens", "inner_cutoff=nan",
                                  "contact.cap_force=net", "contact.cap_force=", "rolling.x=1",
                                  "cohesion.area=hertz", "hamaker_constant=1e-19", "=",
                                  "a.b.c=1"]))
PATHS = st.sampled_from(["/nonexistent/folder/x.csv", "/", "/proc/version", ".", "x" * 300,
                         "/dev/full", "{tmp}/ok.csv", "{tmp}", "{tmp}/sub/x.png"])
VALUES = st.one_of(NUMBERS, TEXT, PATHS)

COMMON = ["--law", "--bond", "--api-radius", "--carrier-radius", "--density", "--youngs-modulus",
          "--poisson-ratio", "--material", "--contact", "--conventions", "--jkr-break", "--z-in",
          "--z-out", "--hamaker", "--bogus", "--law-option", "--law-option"]
DEM = ["--scene", "--theta", "--rolling", "--restitution", "--friction", "--rolling-friction",
       "--pair", "--pair", "--integrator", "--dt", "--method", "--rtol", "--alpha", "--phi",
       "--spin", "--radius", "--surface-energy", "--kernel"]
SEARCH = ["--accuracy", "--tol", "--levels", "--search", "--points"]
FAST_SEARCH = ["--dt", "6e-7", "--no-estimate", "--tol", "0.05", "--points", "2"]
COMMANDS = {
    "laws": ([], ["--bogus", "--json"]),
    "params": (["--law", "sjkr", "--bond", "500"], COMMON),
    "analytic": (["--law", "sjkr", "--bond", "500"], COMMON + ["--theta", "--path"]),
    "escape": (["--law", "sjkr", "--bond", "500", *FAST_SEARCH], COMMON + DEM + SEARCH),
    "simulate": (["--law", "sjkr", "--bond", "500", "--v0", "0.2", "--dt", "3e-7", "--out",
                  "{tmp}/run.csv"], COMMON + DEM + ["--v0", "--out", "--plot"]),
    "figure": (["table4", "--out", "{tmp}/figs"], ["--out", "--bogus"]),
    "export": (["--code", "liggghts", "--law", "sjkr", "--bond", "500", "--v0", "0.2",
                "--out", "{tmp}/deck"], COMMON + DEM + ["--code", "--v0", "--out"]),
    "fraction": (["{tmp}/frac.toml"], ["--half-width", "--max-samples", "--samples", "--seed",
                                       "--check", "--kernel", "--bogus"]),
}
VIEWS = ["--vtk", "--animate", "--frames", "--plot"]  # simulate's outputs, fuzzed too
COMMANDS["simulate"] = (COMMANDS["simulate"][0], COMMANDS["simulate"][1] + VIEWS)
#: The fraction file the fraction command lines read: the quick analytic shortcut.
FRACTION = """[fraction]
law = "jkr"
method = "analytic"
samples = 2000
[fraction.distributions]
v0 = { dist = "uniform", loc = 3.0, scale = 1.0 }
pull_off_force = 25e-9
"""


def _too_long(signum, frame):
    raise TimeoutError(f"a command line ran longer than {BUDGET} s")


def run(argv, tmp):
    """One command line, in ``tmp`` as working directory (a relative --out such as "é" or
    "nan" must land there, not in the repository), stopped after BUDGET seconds."""
    argv = [a.replace("{tmp}", str(tmp)) for a in argv]
    (tmp / "frac.toml").write_text(FRACTION)
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            warnings.catch_warnings(), contextlib.chdir(tmp):
        warnings.simplefilter("default")  # as on the command line: printed, not raised
        old = signal.signal(signal.SIGALRM, _too_long)
        signal.alarm(int(BUDGET))
        try:
            status = main(argv)
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, old)
    assert "internal error" not in err.getvalue(), err.getvalue()
    return status, err.getvalue(), time.perf_counter() - start


def check(status, err, seconds):
    assert status in (0, 2, 3, 130), (status, err)
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert all(line.startswith("granucoh: ") or line.startswith("sweep:") for line in lines), err
    failures = [line for line in lines if not line.startswith(("granucoh: warning",
                                                               "granucoh: note", "sweep:"))]
    if status:
        assert len(failures) == 1, err  # one line
        assert len(failures[0]) <= MESSAGE_LIMIT + 40
    assert seconds < BUDGET


def command_lines():
    def build(command, extra):
        base, options = COMMANDS[command]
        return st.lists(st.tuples(st.sampled_from(options), VALUES), max_size=3).map(
            lambda pairs: [command, *base, *[x for pair in pairs for x in pair], *extra])

    return st.sampled_from(sorted(COMMANDS)).flatmap(
        lambda c: build(c, []) | build(c, ["--json"]))


def _fuzz_cli(argv, tmp_path):
    check(*run(argv, tmp_path))


@settings(max_examples=120, deadline=None, suppress_health_check=list(HealthCheck))
@given(argv=command_lines())
def test_any_command_line_is_answered_or_refused_in_one_line(argv, tmp_path_factory):
    _fuzz_cli(argv, tmp_path_factory.mktemp("fuzz"))


SCENE_KEYS = {"scene": ["kind", "law", "bond", "theta_deg", "contact", "rolling", "gravity",
                        "conventions", "bogus"],
              "material": ["density", "youngs_modulus", "poisson_ratio", "restitution",
                           "static_friction", "rolling_friction"],
              "particles": ["api_radius", "carrier_radius"],
              "search": ["integrator", "dt", "method", "rtol", "tol", "accuracy", "search",
                         "points", "levels", "estimate"],
              "materials.wall": ["youngs_modulus", "poisson_ratio", "density"],
              "contacts.api_wall": ["restitution", "static_friction"],
              "sweep": ["bond", "theta_deg", "law", "restitution", "bogus",
                        "materials.wall.youngs_modulus"],
              "law_options": ["break_at", "area", "inner_cutoff", "bogus"],
              "law_options.contact": ["cap_force", "bogus"],
              "law_options.rolling": ["stiffness_factor"],
              "bogus": ["x"]}
TOML_VALUES = st.one_of(
    st.sampled_from(["1", "0", "-1", "500", "nan", "inf", "-inf", "1e308", "5e-324", "true",
                     '"sjkr"', '"wall"', '"auto"', '"x"', '""', "[]", "[1, 2]", "[500, 5000]",
                     '["a"]', "{}", "[[1]]", "1e-20", "0.5"]),
    st.text(max_size=10).map(lambda t: '"' + t.replace("\\", "").replace('"', "") + '"'),
    st.integers(1, 400).map(lambda n: str(list(range(300, 300 + n)))),
    st.sampled_from(["[" * 40 + "]" * 40, "[" * 5000 + "]" * 5000, "{a = {b = {c = 1}}}",
                     "{ a = " * 3000 + "1" + " }" * 3000, '{ dist = "norm", loc = 1, scale = 0.1 }',
                     '{ dist = "studentized_range", k = 3, df = 10 }', '{ dist = "nope" }',
                     '{ dist = "uniform", loc = -1, scale = 1e308 }']),
)
#: Lines that break a file's structure, appended to some of the fuzzed files.
BROKEN = st.sampled_from(["", "", "", "[[sweep]]\nbond = [1]\n", "sweep = 5\n", "x = [\n",
                          "= 1\n", "[scene\n", "fraction = 5\n", "[[fraction]]\n",
                          "\"\\xff\" = 1\n"])


FAST = {"dt": "6e-7", "tol": "0.05", "estimate": "false", "points": "2"}


def _toml(tables: dict) -> str:
    """The tables as TOML, the fuzzed [search] keys over a fast search's."""
    tables = {"search": {**FAST}, **tables} if "search" not in tables else \
        {**tables, "search": {**FAST, **tables["search"]}}
    return "".join(f"[{name}]\n" + "".join(f"{k} = {val}\n" for k, val in kvs.items())
                   for name, kvs in tables.items())


def scene_files():
    table = st.sampled_from(sorted(SCENE_KEYS)).flatmap(
        lambda t: st.dictionaries(st.sampled_from(SCENE_KEYS[t]), TOML_VALUES,
                                  max_size=3).map(lambda kvs: (t, kvs)))
    return st.tuples(st.lists(table, max_size=4, unique_by=lambda tk: tk[0]), BROKEN).map(
        lambda x: _toml(dict(x[0])) + x[1])


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(text=scene_files())
def test_any_scene_file_is_answered_or_refused_in_one_line(text, tmp_path_factory):
    _fuzz_file("sweep", text, tmp_path_factory)


def _fuzz_file(command, text, tmp_path_factory):
    """``command`` (sweep or fraction) on a file of ``text``."""
    tmp = tmp_path_factory.mktemp(command)
    path = tmp / "f.toml"
    path.write_text(text)
    out = ["--out", str(tmp / "o.csv")] if command == "sweep" else []
    check(*run([command, str(path), *out, "--no-progress"], tmp))


FRACTION_KEYS = {"fraction": ["law", "method", "half_width", "max_samples", "batch", "samples",
                             "seed", "confidence", "check", "jump", "kernel", "bogus"],
                 "fraction.distributions": ["v0", "alpha_deg", "api_radius", "carrier_radius",
                                            "pull_off_force", "bond", "theta_deg", "phi_deg",
                                            "spin_x", "spin_y", "bogus"]}
QUICK = {"method": '"analytic"', "samples": "500"}  # over the fuzzed: the quick shortcut


def fraction_files():
    table = st.sampled_from(sorted(FRACTION_KEYS)).flatmap(
        lambda t: st.dictionaries(st.sampled_from(FRACTION_KEYS[t]), TOML_VALUES,
                                  max_size=4).map(lambda kvs: (t, kvs)))

    def text(tables, broken):
        tables = dict(tables)
        tables["fraction"] = {**tables.get("fraction", {}), **QUICK}
        return "".join(f"[{name}]\n" + "".join(f"{k} = {val}\n" for k, val in kvs.items())
                       for name, kvs in tables.items()) + broken

    return st.tuples(st.lists(table, max_size=2, unique_by=lambda tk: tk[0]), BROKEN).map(
        lambda x: text(*x))


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(text=fraction_files())
def test_any_fraction_file_is_answered_or_refused_in_one_line(text, tmp_path_factory):
    _fuzz_file("fraction", text, tmp_path_factory)


@pytest.mark.slow
@settings(max_examples=2000, deadline=None, suppress_health_check=list(HealthCheck))
@given(argv=command_lines())
def test_fuzz_command_lines_long(argv, tmp_path_factory):
    _fuzz_cli(argv, tmp_path_factory.mktemp("fuzz"))
