"""The example notebook runs, start to end (nbclient), and shows the library's numbers."""

from pathlib import Path

import numpy as np
import pytest

nbformat = pytest.importorskip("nbformat", reason="nbformat (test extra) reads the notebook")
nbclient = pytest.importorskip("nbclient", reason="nbclient (test extra) runs the notebook")
pytest.importorskip("pandas", reason="the notebook shows DataFrames (pandas, test extra)")

NOTEBOOK = Path(__file__).parents[1] / "examples" / "table3_fig8.ipynb"


def _text(cell) -> str:
    return "".join(o.get("data", {}).get("text/plain", "") + o.get("text", "")
                   for o in cell.outputs)


def test_notebook_reproduces_table3_and_fig8(tmp_path):
    from granucoh import find_escape_velocity
    from granucoh.studies.reproduce import TABLE3_BONDS
    from granucoh.scene import Scene

    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert not [o for c in code for o in c.outputs if o.output_type == "error"]
    # Table 3 as this process computes it, digit for digit in the notebook's DataFrame
    ours = find_escape_velocity(Scene.paper("wall", "sjkr", np.array(TABLE3_BONDS)))
    table = _text(code[1])
    for v in ours.escape_velocity:
        assert f"{v:.6f}" in table
    assert "text/html" in code[0].outputs[0]["data"]  # the rich view of the EscapeResult
    assert any("image/png" in o.get("data", {}) for o in code[3].outputs)  # Fig. 8
    assert (tmp_path / "fig8.png").stat().st_size > 10_000
    assert "dem / eq24" in _text(code[2])
