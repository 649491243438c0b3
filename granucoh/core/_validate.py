"""Small reusable attrs validators and converters.

Every check raises ``ValueError`` naming the parameter, the value it got and
the valid range, so that bad input never travels on into NumPy as a NaN.
Values may be Python floats or NumPy arrays (for batches); a check holds only
if it holds for every element.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "as_float",
    "finite",
    "positive",
    "non_negative",
    "in_open_interval",
    "in_half_open_interval",
    "check_value",
    "one_of",
]


def as_float(value: Any) -> float | np.ndarray:
    """Convert to ``float`` (scalars) or a read-only float ndarray (arrays).

    Booleans and strings are rejected by the validators that follow, not here:
    a string that does not parse as a number raises ``ValueError`` with the
    string in the message.
    """
    if isinstance(value, (bool, np.bool_)):
        # True/False as a physical quantity is almost certainly a mistake.
        raise ValueError(f"expected a number, got the boolean {value!r}")
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            raise ValueError(f"expected a number, got {value!r}") from None
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return float(arr)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def _show(value: Any) -> str:
    arr = np.asarray(value)
    if arr.ndim == 0:
        return repr(float(arr)) if np.issubdtype(arr.dtype, np.number) else repr(value)
    return f"array with values in [{np.nanmin(arr):g}, {np.nanmax(arr):g}]" + (
        " containing non-finite values" if not np.all(np.isfinite(arr)) else ""
    )


def check_value(name: str, value: Any, ok: bool, allowed: str) -> None:
    """Raise ``ValueError(f"{name} must be {allowed}, got {value}")`` unless ``ok``."""
    if not ok:
        raise ValueError(f"{name} must be {allowed}, got {_show(value)}")


def _all(cond: Any) -> bool:
    if isinstance(cond, (bool, np.bool_)):
        return bool(cond)
    return bool(np.all(cond))


def _finite_compare(value: Any, test) -> bool:
    """test(value) holds and value is finite: plain floats without NumPy, arrays with it."""
    if isinstance(value, float):
        return math.isfinite(value) and test(value)
    return _all(np.isfinite(value)) and _all(test(np.asarray(value)))


def finite(instance: Any, attribute: Any, value: Any) -> None:
    """attrs validator: finite number(s)."""
    check_value(attribute.name, value, _all(np.isfinite(value)), "a finite number")


def positive(instance: Any, attribute: Any, value: Any) -> None:
    """attrs validator: finite and > 0."""
    check_value(attribute.name, value, _finite_compare(value, lambda x: x > 0), "finite and > 0")


def positive_or_infinite(instance: Any, attribute: Any, value: Any) -> None:
    """attrs validator: > 0, +inf allowed (a rigid body's modulus)."""
    if isinstance(value, float):
        ok = value > 0  # False for NaN
    else:
        ok = _all(np.asarray(value) > 0)
    check_value(attribute.name, value, ok, "> 0 (inf: rigid)")


def in_range(lo: float, hi: float, unit: str = "", why: str = ""):
    """attrs validator: finite, in [lo, hi] (the range a quantity makes sense in, and in
    which every derived quantity stays a normal double)."""
    text = f"in [{lo:g}, {hi:g}]" + (f" {unit}" if unit else "") + (f" ({why})" if why else "")

    def _check(instance: Any, attribute: Any, value: Any) -> None:
        check_value(attribute.name, value, _finite_compare(value, lambda x: (x >= lo) & (x <= hi)),
                    text)

    return _check


def non_negative(instance: Any, attribute: Any, value: Any) -> None:
    """attrs validator: finite and >= 0."""
    check_value(attribute.name, value, _finite_compare(value, lambda x: x >= 0),
                "finite and >= 0")


def _interval(lo: float, hi: float, include_hi: bool):
    text = f"in ({lo:g}, {hi:g}]" if include_hi else f"in the open interval ({lo:g}, {hi:g})"

    def _check(instance: Any, attribute: Any, value: Any) -> None:
        ok = _finite_compare(value, lambda x: (x > lo) & ((x <= hi) if include_hi else (x < hi)))
        check_value(attribute.name, value, ok, text)

    return _check


def in_open_interval(lo: float, hi: float):
    """attrs validator factory: lo < value < hi."""
    return _interval(lo, hi, include_hi=False)


def in_half_open_interval(lo: float, hi: float):
    """attrs validator factory: lo < value <= hi."""
    return _interval(lo, hi, include_hi=True)


def one_of(*choices: str):
    """attrs validator factory: value is one of the given strings."""

    def _check(instance: Any, attribute: Any, value: Any) -> None:
        if value not in choices:
            raise ValueError(
                f"{attribute.name} must be one of {', '.join(map(repr, choices))}, got {value!r}"
            )

    return _check


def require_count(name: str, value: Any) -> int:
    """A whole number >= 1 (a Python int, not a bool), else a ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
    return value


def require_positive(name: str, value: Any) -> Any:
    """Function form of :func:`positive` for plain function arguments."""
    v = as_float(value)
    check_value(name, v, _all(np.isfinite(v)) and _all(np.asarray(v) > 0), "finite and > 0")
    return v
