"""The NumPy path's own algorithms that a compiled kernel calls as they are (numba).

The coupled rolling-constraint solve (:mod:`granucoh.model.constraints`) loops until it
converges, so a kernel calls it rather than inlining it; it is compiled here from the very
functions the NumPy path runs, with its helpers compiled alongside (each with numba's
on-disk cache, shared by every kernel).
"""

from __future__ import annotations

import types

from numba import njit

from ..model import constraints as _source

__all__ = ["coupling", "solve", "order"]

_NAMES = ("_clamp", "_unconstrained", "_planar", "_spatial", "_apply", "order", "coupling",
          "solve")


@njit(cache=True, nogil=True)
def _largest(x):
    return x  # one member's number is its own largest


def _compiled() -> dict:
    """The functions of the constraints module compiled, calling each other compiled (the
    batch reduction ``largest`` is a member's number itself)."""
    namespace = dict(vars(_source))
    namespace["largest"] = _largest
    for name in _NAMES:
        func = getattr(_source, name)
        copy = types.FunctionType(func.__code__, namespace, name, func.__defaults__)
        namespace[name] = njit(cache=True, nogil=True, error_model="numpy", _nrt=False)(copy)
    return {name: namespace[name] for name in _NAMES}


_FUNCTIONS = _compiled()
coupling = _FUNCTIONS["coupling"]
solve = _FUNCTIONS["solve"]
order = _FUNCTIONS["order"]
