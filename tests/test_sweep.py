"""Scene files and sweeps: validation, resumption after interruption, parallel executors."""

import csv
import json

import pytest

from granucoh.studies import sweep
from granucoh.cli import main

GRID = """
[scene]
kind = "impulsive"
[search]
search = "bisection"
tol = 0.002
estimate = false
dt = "auto"
[sweep]
theta_deg = [0, 10, 20, 30, 40, 50, 60, 70, 80, 90]
bond = [300, 500, 1000, 2000, 4000, 8000, 16000, 32000, 50000, 64000]
"""


def rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def by_point(table):
    return {(r["theta_deg"], r["bond"]): r["escape_velocity"] for r in table}


@pytest.fixture(scope="module")
def reference_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "all.csv"
    sweep.run_sweep(sweep.parse_scene_file(GRID), out, progress=False)
    return out


@pytest.fixture(scope="module")
def reference(reference_file):
    return by_point(rows(reference_file))


def test_a_100_point_sweep_survives_an_interruption(tmp_path, monkeypatch, reference, capsys):
    spec = sweep.parse_scene_file(GRID)
    assert len(spec.points()) == 100
    out = tmp_path / "sweep.csv"
    real, calls = sweep.solve_group, {"n": 0}

    def flaky(group, options):  # the points run in batched searches of BATCH_POINTS each
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt  # Ctrl-C in the middle of the sweep
        return real(group, options)

    monkeypatch.setattr(sweep, "solve_group", flaky)
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(spec, out, progress=True)
    assert "sweep:" in capsys.readouterr().err  # the progress bar
    done = sweep.BATCH_POINTS
    assert len(rows(out)) == done  # everything finished before the interruption is kept
    monkeypatch.setattr(sweep, "solve_group", real)
    summary = sweep.run_sweep(spec, out, progress=False)
    assert summary == {"points": 100, "skipped": done, "computed": 100 - done,
                       "out": str(out)}
    table = rows(out)
    assert len(table) == 100 and len(by_point(table)) == 100  # no point twice
    assert by_point(table) == reference  # and the same numbers as one uninterrupted run
    assert table[0]["kind"] == "impulsive" and table[0]["rolling_friction"] == "0.3"


def test_local_processes_give_the_same_file(tmp_path, reference, reference_file):
    out = tmp_path / "parallel.csv"
    summary = sweep.run_sweep(sweep.parse_scene_file(GRID), out, workers=2, progress=False)
    assert summary["computed"] == 100
    assert by_point(rows(out)) == reference
    assert out.read_bytes() == reference_file.read_bytes()  # same rows, same order


SMALL = GRID.replace("[0, 10, 20, 30, 40, 50, 60, 70, 80, 90]", "[0, 90]").replace(
    "[300, 500, 1000, 2000, 4000, 8000, 16000, 32000, 50000, 64000]", "[500]")


def test_rows_of_other_settings_are_refused_not_reused(tmp_path):
    out = tmp_path / "s.csv"
    sweep.run_sweep(sweep.parse_scene_file(SMALL), out, progress=False)
    changed = SMALL.replace('kind = "impulsive"', 'kind = "impulsive"\nrolling = "none"')
    with pytest.raises(ValueError, match="computed with other settings"):
        sweep.run_sweep(sweep.parse_scene_file(changed), out, progress=False)
    assert len(rows(out)) == 2  # nothing mixed in


def test_a_torn_last_row_is_computed_again(tmp_path, capsys):
    out = tmp_path / "s.csv"
    sweep.run_sweep(sweep.parse_scene_file(SMALL), out, progress=False)
    whole = out.read_bytes()
    out.write_bytes(whole[: whole.rstrip(b"\n").rfind(b"\n") + 40])  # killed mid-row
    summary = sweep.run_sweep(sweep.parse_scene_file(SMALL), out, progress=False)
    assert summary["computed"] == 1 and "torn row(s)" in capsys.readouterr().err
    (tmp_path / "whole.csv").write_bytes(whole)  # the same rows (the point now ran alone,
    assert _rows(out) == _rows(tmp_path / "whole.csv")  # so its runs are its own count)


def test_workers_never_exceed_the_points(capsys):
    assert sweep._workers(32, 2) <= 2 and "not 32" in capsys.readouterr().err


def test_a_huge_grid_needs_yes(tmp_path):
    huge = GRID.replace("[300, 500, 1000, 2000, 4000, 8000, 16000, 32000, 50000, 64000]",
                        str(list(range(300, 300 + 1001))))
    with pytest.raises(ValueError, match="pass --yes"):
        sweep.run_sweep(sweep.parse_scene_file(huge), tmp_path / "h.csv", progress=False)


def test_ctrl_c_on_a_running_sweep(tmp_path):
    """SIGINT to a running `granucoh sweep`: status 130, one line, finished rows kept."""
    import signal
    import subprocess
    import sys
    import time

    scene, out = tmp_path / "g.toml", tmp_path / "g.csv"
    scene.write_text(GRID)
    proc = subprocess.Popen([sys.executable, "-m", "granucoh", "sweep", str(scene), "--out",
                             str(out), "--no-progress"], stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and (not out.exists() or out.read_text().count("\n") < 3):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130
    assert err.strip().splitlines()[-1] == ("granucoh: interrupted; everything finished so far "
                                            "is written")
    assert "Traceback" not in err
    assert 2 <= len(rows(out)) < 100


def test_dask_local_cluster(tmp_path, reference):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        out = tmp_path / "dask.csv"
        summary = sweep.run_sweep(sweep.parse_scene_file(GRID), out,
                                  scheduler=cluster.scheduler_address, progress=False)
    assert summary["computed"] == 100
    assert by_point(rows(out)) == reference


def test_cli_sweep(tmp_path, capsys):
    scene = tmp_path / "scene.toml"
    scene.write_text(GRID.replace("[0, 10, 20, 30, 40, 50, 60, 70, 80, 90]", "[0, 90]")
                     .replace("[300, 500, 1000, 2000, 4000, 8000, 16000, 32000, 50000, 64000]",
                              "[500]"))
    out = tmp_path / "r.csv"
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["computed"] == 2
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 0
    assert "2 points: 0 computed, 2 already in" in capsys.readouterr().out


def test_the_file_and_the_command_line_choose_the_path_and_the_rows_say_which_ran(tmp_path,
                                                                               capsys):
    """[search] kernel in the file, --kernel over it; ``kernel_used`` records the path."""
    scene = tmp_path / "scene.toml"
    scene.write_text(GRID.replace("[0, 10, 20, 30, 40, 50, 60, 70, 80, 90]", "[0]")
                     .replace("[300, 500, 1000, 2000, 4000, 8000, 16000, 32000, 50000, 64000]",
                              "[500]").replace('dt = "auto"', 'dt = "auto"\nkernel = "numpy"'))
    out = tmp_path / "r.csv"
    assert main(["sweep", str(scene), "--out", str(out), "--no-progress"]) == 0
    (row,) = rows(out)
    assert row["kernel"] == "numpy" and row["kernel_used"] == "numpy"
    pytest.importorskip("numba")
    other = tmp_path / "c.csv"
    assert main(["sweep", str(scene), "--out", str(other), "--no-progress", "--kernel",
                 "compiled"]) == 0
    (fast,) = rows(other)
    assert fast["kernel"] == "compiled" and fast["kernel_used"] == "compiled"
    assert fast["key"] != row["key"]
    assert float(fast["escape_velocity"]) == pytest.approx(float(row["escape_velocity"]),
                                                           abs=0.002)
    capsys.readouterr()


@pytest.mark.parametrize("text,message", [
    ("[scene\n", "not valid TOML"),
    ("[scenery]\nkind = 'wall'\n", "unknown table(s) ['scenery']"),
    ("[scene]\nlaww = 'sjkr'\n", "[scene] laww: unknown key; expected one of"),
    ("[scene]\nbond = 'five hundred'\n", "[scene] bond = 'five hundred': expected a number"),
    ("[search]\ndt = 'fast'\n", "[search] dt = 'fast': expected a time in s or 'auto'"),
    ("[search]\npoints = 2.5\n", "[search] points = 2.5: expected a whole number"),
    ("[search]\nkernel = 'gpu'\n", "[search] kernel = 'gpu': expected one of 'auto', 'numpy'"),
    ("[sweep]\nbond = 500\n", "[sweep] bond = 500: expected a non-empty list"),
    ("[sweep]\nv0 = [1, 2]\n", "[sweep] v0: cannot be swept"),
    ("[material]\nrestitution = 1.5\n", "restitution must be in [0.001, 1]"),
    ("[scene]\nlaw = 'dmtx'\n", "unknown cohesion law 'dmtx'"),
    ("[sweep]\ntheta_deg = [0, 120]\n",
     "[sweep] theta_deg = 120.0: theta must be in [0, 90] degrees, got 120.0"),
    ("[particles]\napi_radius = 1.0\n", "[particles] api_radius = 1.0: must be in [1e-08, 0.01] m"),
    ("[sweep]\nbond = [500, 1e12]\n", "[sweep] bond = 1000000000000.0: must be in [0.01, 1e+09]"),
    ("[materials.api]\nyoungs_modulus = inf\n", "[materials.api] youngs_modulus = inf: must be"),
])
def test_bad_scene_files(text, message):
    with pytest.raises(ValueError) as info:
        sweep.parse_scene_file(text)
    assert message in str(info.value)


def test_unreadable_file_and_foreign_csv(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "missing.toml"), "--out", "x.csv"]) == 2
    assert "cannot be read" in capsys.readouterr().err
    foreign = tmp_path / "foreign.csv"
    foreign.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="exists with other columns"):
        sweep.run_sweep(sweep.parse_scene_file(GRID), foreign, progress=False)


def test_rows_finished_out_of_order_are_kept_when_a_run_ends_early(tmp_path):
    """Workers finish points out of grid order; rows waiting for an earlier point are
    written when the run ends, however it ends (a rerun finds them by key)."""
    class Bar:
        def update(self, n):
            pass

    path = tmp_path / "rows.csv"
    with path.open("w", newline="") as fh:
        writer = sweep._RowWriter(fh, Bar(), header=False, order=[0, 1, 2])
        writer.record(2, {"key": "c"})
        writer.record(1, {"key": "b"})
        assert writer.written == 0  # waiting for point 0
        writer.flush_waiting()
    assert writer.written == 2
    assert [line.split(",")[0] for line in path.read_text().splitlines()] == ["b", "c"]


def test_a_huge_grid_is_refused_without_building_it(tmp_path):
    import time

    keys = ["bond", "theta_deg", "restitution", "static_friction", "rolling_friction"]
    values = {"bond": [500 + i for i in range(60)], "theta_deg": [i * 0.5 for i in range(60)],
              "restitution": [0.4 + 0.01 * i for i in range(60)],
              "static_friction": [0.01 * i for i in range(60)],
              "rolling_friction": [0.01 * i for i in range(60)]}
    text = "[sweep]\n" + "".join(f"{k} = {values[k]}\n" for k in keys)
    start = time.perf_counter()
    spec = sweep.parse_scene_file(text)
    assert spec.count() == 60**5
    with pytest.raises(ValueError, match="more than 10,000"):
        sweep.run_sweep(spec, tmp_path / "h.csv", progress=False)
    assert time.perf_counter() - start < 30


def test_the_row_key_names_the_law_implementation(monkeypatch):
    import attrs
    from typing import ClassVar

    from granucoh import plugins
    from granucoh.laws import Sjkr
    from granucoh.laws import _builtin

    point = sweep.parse_scene_file("").first()
    before = sweep.point_key(point, {})

    @attrs.frozen
    class Other(Sjkr):
        name: ClassVar[str] = "sjkr"

    class EP:
        def __init__(self, name, dist, target):
            self.name, self.dist, self.target = name, type("D", (), {"name": dist})(), target

        def load(self):
            return self.target

    mod = type("M", (), {})()

    @plugins.hookimpl
    def granucoh_register_laws():
        return [Other]

    mod.granucoh_register_laws = granucoh_register_laws
    monkeypatch.setenv(plugins.OVERRIDE_VARIABLE, "granucoh-other")
    reg = plugins.load_registry(entry_points=[EP("builtin", "granucoh", _builtin),
                                              EP("other", "granucoh-other", mod)])
    monkeypatch.setattr(plugins, "_REGISTRY", reg)
    assert sweep.point_key(point, {}) != before


BATCH_FILE = """[scene]
kind = "impulsive"
law = "sjkr"
[search]
dt = 1e-7
accuracy = 0.01
[sweep]
bond = [500, 5000]
theta_deg = [30, 60, 90]
static_friction = [0.1, 0.45]
"""


def _rows(path):
    import csv

    return [{k: v for k, v in r.items() if k != "simulations"}
            for r in csv.DictReader(path.open())]


def test_batched_sweep_gives_the_point_by_point_numbers(tmp_path):
    """Points that differ only in array-valued fields share one batched search, and every
    row is what the point gets alone (the runs' count aside, which is the batch's)."""
    from granucoh.studies.sweep import batch_groups, parse_scene_file, run_sweep

    spec = parse_scene_file(BATCH_FILE)
    assert [len(g) for g in batch_groups(list(enumerate(spec.points())), {})] == [12]
    run_sweep(spec, tmp_path / "b.csv", progress=False)
    run_sweep(spec, tmp_path / "p.csv", progress=False, batch=False)
    run_sweep(spec, tmp_path / "w.csv", progress=False, workers=2)
    assert _rows(tmp_path / "b.csv") == _rows(tmp_path / "p.csv")
    # the batches do not depend on the worker count: byte-identical files
    assert (tmp_path / "b.csv").read_bytes() == (tmp_path / "w.csv").read_bytes()


def test_scenes_with_their_own_bracket_run_alone():
    """The spin scenes' bracket may depend on every member of a batch (its analytic
    threshold is refused for all when one member's overlap is large): not batched."""
    from granucoh.studies.sweep import batch_groups, parse_scene_file

    spec = parse_scene_file(BATCH_FILE.replace('"impulsive"', '"spin"').replace(
        "theta_deg = [30, 60, 90]\n", ""))
    groups = batch_groups(list(enumerate(spec.points())), {})
    assert all(len(g) == 1 for g in groups)


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_auto_dt_points_batch_with_their_own_steps(tmp_path, monkeypatch, kernel):
    """With dt = "auto" the points of a batch still take the step each takes alone (a step
    per member, from its own stability limit and speeds): batched, and every row is the
    point-by-point one, on both paths (the wall scene, where the steps differ by 7x)."""
    from granucoh.integrators import compiled
    from granucoh.studies.sweep import batch_groups, parse_scene_file, run_sweep

    if kernel == "compiled" and not compiled.available():
        pytest.skip("numba is not installed")
    monkeypatch.setattr(compiled, "worth_it", lambda stepper, model: kernel == "compiled")
    monkeypatch.setattr(sweep, "WARM_POINTS", 10**9)
    spec = parse_scene_file(BATCH_FILE.replace("dt = 1e-7\n", "").replace(
        '"impulsive"', '"wall"').replace("theta_deg = [30, 60, 90]", "theta_deg = [0, 30]")
        .replace("bond = [500, 5000]", "bond = [500, 50000]"))
    groups = batch_groups(list(enumerate(spec.points())), {})
    assert [len(g) for g in groups] == [8]
    run_sweep(spec, tmp_path / "b.csv", progress=False)
    run_sweep(spec, tmp_path / "p.csv", progress=False, batch=False)
    batched, alone = _rows(tmp_path / "b.csv"), _rows(tmp_path / "p.csv")
    assert batched == alone
    steps = {float(r["dt_used"]) for r in batched}
    assert len(steps) >= 4 and max(steps) > 5 * min(steps)
