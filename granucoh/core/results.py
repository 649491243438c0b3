"""Results in notebooks: plain dicts, pandas DataFrames and an HTML summary.

Every result (:class:`~granucoh.studies.escape.EscapeResult`,
:class:`~granucoh.integrators.RunResult`, :class:`~granucoh.integrators.Trajectory`,
:class:`SweepResults`) has ``to_dict()`` (plain Python, JSON-ready), a one-line
``repr`` and an HTML table for Jupyter (``_repr_html_``); tabular ones have
``to_pandas()``, which needs pandas (``pip install "granucoh[pandas]"``) and says
so if it is missing.
"""

from __future__ import annotations

import csv
import html
import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plain", "Result", "dataframe", "html_table", "SweepResults", "read_sweep", "with_error",
           "setting_text", "refuse_repeated"]


def plain(value: Any) -> Any:
    """NumPy scalars and arrays (in dicts, lists) to plain Python; NaN to None."""
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.generic):
        return plain(value.item())
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


class Result(dict):
    """What a command of :mod:`granucoh.api` returns: the plain, JSON-ready dictionary its
    ``--json`` prints (it *is* that dict), with :meth:`to_dict` and :meth:`to_pandas`. Its
    keys read as attributes too, as in SciPy's ``OptimizeResult``: ``r.escape_velocity`` is
    ``r["escape_velocity"]``.

    Examples
    --------
    >>> r = Result({"law": "jkr", "theta_deg": [0, 90], "escape_velocity": [0.81, 0.0082]})
    >>> r.to_dict() == {"law": "jkr", "theta_deg": [0, 90], "escape_velocity": [0.81, 0.0082]}
    True
    >>> r.law, r.escape_velocity[1]
    ('jkr', 0.0082)
    >>> r.table()["theta_deg"]  # a row per angle for to_pandas()
    [0, 90]
    >>> r.speed
    Traceback (most recent call last):
        ...
    AttributeError: Result has no key 'speed'; its keys: law, theta_deg, escape_velocity
    """

    def __getattr__(self, name: str):
        try:
            return self[name]
        except KeyError:
            if name.startswith("__"):  # copy, pickle and friends probing for a protocol
                raise AttributeError(name) from None
            raise AttributeError(f"{type(self).__name__} has no key {name!r}; its keys: "
                                 + ", ".join(map(str, self))) from None

    def __dir__(self):
        return [*super().__dir__(), *(k for k in self if isinstance(k, str))]

    def to_dict(self) -> dict:
        """A plain dict of it (a copy)."""
        return dict(self)

    def table(self) -> dict:
        """Its columns for :meth:`to_pandas`: the numbers and strings at its top level, the
        lists of the longest length as rows (one per angle, level, ...), the rest left out."""
        lists = {k: v for k, v in self.items() if isinstance(v, list)
                 and all(isinstance(x, (int, float, str, bool)) or x is None for x in v)}
        rows = max((len(v) for v in lists.values()), default=1)
        cols = {k: v for k, v in lists.items() if len(v) == rows}
        for k, v in self.items():
            if isinstance(v, (int, float, str, bool)) and k not in cols:
                cols[k] = [v] * rows
        return cols

    def to_pandas(self):
        """A pandas DataFrame of :meth:`table` (needs pandas)."""
        return dataframe(self.table())

    def _repr_html_(self) -> str:
        return html_table(type(self).__name__, dict(self))


def dataframe(columns: dict):
    """A pandas DataFrame of ``columns``, or an ImportError that says how to get pandas."""
    try:
        import pandas as pd
    except ImportError:
        raise ImportError('to_pandas() needs pandas: pip install "granucoh[pandas]" '
                          "(or pip install pandas)") from None
    return pd.DataFrame(columns)


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)) and len(value) > 8:
        return html.escape(f"[{len(value)} values: {_cell(value[0])} ... {_cell(value[-1])}]")
    return html.escape(str(value))


def html_table(title: str, rows: dict) -> str:
    """A two-column HTML table under a bold title (the Jupyter view of a result)."""
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
                   f"<td style='text-align:left'>{_cell(v)}</td></tr>" for k, v in rows.items())
    return f"<b>{html.escape(title)}</b><table>{body}</table>"


def batch_columns(fields: dict, shape: tuple) -> dict:
    """Batch arrays flattened into columns, with one ``member`` index column first."""
    n = int(np.prod(shape)) if shape else 1
    cols: dict = {"member": np.arange(n)}
    for name, values in fields.items():
        cols[name] = np.broadcast_to(np.asarray(values), shape).reshape(n)
    return cols


def _number(text: str):
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class SweepResults:
    """The rows of a sweep's CSV (``granucoh sweep``), read back, in grid order.

    Examples
    --------
    >>> rows = SweepResults("fig3.csv", [{"key": "a", "bond": 500, "escape_velocity": 0.15}])
    >>> len(rows), rows.to_dict()["rows"][0]["bond"]
    (1, 500)
    """

    def __init__(self, path, rows: list[dict]):
        self.path, self.rows = str(path), rows

    def to_dict(self) -> dict:
        return {"path": self.path, "rows": [dict(r) for r in self.rows]}

    def to_pandas(self):
        columns = list(self.rows[0]) if self.rows else []
        return dataframe({c: [r.get(c) for r in self.rows] for c in columns})

    def __len__(self) -> int:
        return len(self.rows)

    def __repr__(self) -> str:
        cols = list(self.rows[0]) if self.rows else []
        return f"SweepResults({self.path!r}: {len(self.rows)} rows, columns {cols[:6]}...)"

    def _repr_html_(self) -> str:
        keys = [k for k in (self.rows[0] if self.rows else {}) if k != "key"]
        head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
        body = "".join("<tr>" + "".join(f"<td>{_cell(r[k])}</td>" for k in keys) + "</tr>"
                       for r in self.rows[:50])
        more = f"<p>... {len(self.rows) - 50} more rows</p>" if len(self.rows) > 50 else ""
        return (f"<b>sweep {html.escape(self.path)}: {len(self.rows)} rows</b>"
                f"<table><tr>{head}</tr>{body}</table>{more}")


def read_sweep(path) -> SweepResults:
    """A sweep's CSV as :class:`SweepResults` (numbers as numbers, empty cells as None).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> csv = pathlib.Path(tempfile.mkdtemp()) / "fig3.csv"
    >>> _ = csv.write_text("key,bond,escape_velocity\\na,500,0.1537\\nb,5000,0.5872\\n")
    >>> rows = read_sweep(csv)
    >>> len(rows), rows.rows[1]["escape_velocity"]
    (2, 0.5872)
    """
    path = Path(path)
    with path.open(newline="") as fh:
        rows = [{k: (None if v == "" else _number(v)) for k, v in row.items()}
                for row in csv.DictReader(fh)]
    refuse_repeated(path, [row.get("key") for row in rows])
    return SweepResults(path, rows)


def refuse_repeated(path, keys: list) -> None:
    """Refuse a sweep file whose rows repeat a point (the same ``key``)."""
    if len(set(keys)) < len(keys):
        raise ValueError(f"{path}: {len(keys) - len(set(keys))} of its {len(keys)} rows repeat "
                         "a point already in it (two sweeps wrote it at once, or rows were "
                         "copied); remove the repeated rows (same key) or the file")


def with_error(value: float, error: float, unit: str = "m/s") -> str:
    """``value ± error unit`` with as many digits as the error supports (one significant
    digit of the error, two where it starts with 1)."""
    if error is None or not math.isfinite(error) or error <= 0:
        return f"{value:.4g} {unit}"
    exponent = math.floor(math.log10(error))
    digits = 1 if round(error / 10**exponent, 6) >= 2 else 2
    places = max(0, digits - 1 - exponent)
    return f"{value:.{places}f} ± {error:.{places}f} {unit}"


def setting_text(r: dict) -> str:
    """The integrator setting of a result: "dt = ... s" or "METHOD, rtol = ..."."""
    if "dt" in r:
        dt = np.asarray(r["dt"], dtype=float)
        low, high = np.nanmin(dt), np.nanmax(dt)
        return f"dt = {high:.3g} s" if low == high else f"dt per member {low:.3g}–{high:.3g} s"
    rtol = r["rtol"] if not isinstance(r["rtol"], list) else min(r["rtol"])
    return f"{r['method']}, rtol = {rtol:g}"
