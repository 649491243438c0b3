"""Results in notebooks: to_dict (JSON-ready), to_pandas, one-line repr, HTML view."""

import json
import sys

import numpy as np
import pytest

from granucoh.studies.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.core.results import plain, read_sweep
from granucoh.scene import Scene

pd = pytest.importorskip("pandas", reason="pandas (test extra)")


@pytest.fixture(scope="module")
def escape_pair():
    return find_escape_velocity(Scene.paper("wall", "sjkr", np.array([500.0, 5000.0])),
                                accuracy=0.01)


def test_escape_result(escape_pair):
    r = escape_pair
    d = r.to_dict()
    assert json.loads(json.dumps(d, allow_nan=False))["escape_velocity"] == \
        r.escape_velocity.tolist()
    df = r.to_pandas()
    assert list(df["member"]) == [0, 1]
    np.testing.assert_array_equal(df["escape_velocity"], r.escape_velocity)
    np.testing.assert_array_equal(df["error_estimate"], r.error_estimate)
    assert "2 values" in repr(r) and f"{r.simulations} simulations" in repr(r)
    assert "<table>" in r._repr_html_() and "error_estimate" in r._repr_html_()


def test_run_result_and_trajectory():
    res = FixedStep(record_every=1).run(Scene.paper("wall", "sjkr", 500.0, v0=0.2).model(),
                                        record=True)
    assert "detached at" in repr(res) and "recorded" in repr(res)
    assert res.to_pandas()["detached"].tolist() == [True]
    json.dumps(res.to_dict(), allow_nan=False)
    tr = res.trajectory
    df = tr.to_pandas()
    assert len(df) == tr.time.size and list(df.columns) == list(tr.columns())
    np.testing.assert_array_equal(df["overlap_api-carrier"], tr.overlap["api-carrier"])
    assert tr.to_dict()["t"] == tr.time.tolist()
    assert f"{tr.time.size} samples" in repr(tr)


def test_sweep_results(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[scene]\nkind = "impulsive"\nlaw = "sjkr"\ntheta_deg = 90\n'
                    '[search]\naccuracy = 0.02\n[sweep]\nbond = [500, 5000]\n')
    out = tmp_path / "s.csv"
    from granucoh.studies.sweep import load_scene_file, run_sweep

    run_sweep(load_scene_file(spec), out, progress=False)
    results = read_sweep(out)
    assert len(results) == 2 and "2 rows" in repr(results)
    df = results.to_pandas()
    assert df["bond"].tolist() == [500, 5000] and df["gravity"].tolist() == [False, False]
    assert (df["escape_velocity"] > 0).all()
    assert "<table>" in results._repr_html_()


def test_to_pandas_without_pandas_says_how(monkeypatch, escape_pair):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"granucoh\[pandas\]"):
        escape_pair.to_pandas()


def test_plain():
    assert plain({"a": np.float64(1.5), "b": np.array([1.0, np.nan]), "c": (np.int64(2),)}) == \
        {"a": 1.5, "b": [1.0, None], "c": [2]}
