"""NumPy, ``math`` and the builtins in the kernel subset.

On run-time numbers, NumPy's element-wise functions stay NumPy calls — numba compiles
``np.sqrt(x)`` of a float to the same machine code as ``math.sqrt`` and keeps NumPy's
semantics (NaN in, NaN out) — except those that would make arrays of a number:
``np.where(c, a, b)`` becomes ``a if c else b``, ``np.clip`` a maximum and a minimum,
``np.asarray(x)`` and ``float(x)`` just ``x``, ``np.zeros_like(x)`` a zero, and the
reductions (``np.all``, ``np.max``, ...) of one number the number itself. On static values
everything is computed now.
"""

from __future__ import annotations

import ast
import builtins
import functools
import math

import numpy as np

from .values import Dyn, NotCompilable, Record, Seq, Static, constant

__all__ = ["handler", "UFUNCS"]

#: NumPy functions emitted as they are (numba compiles them on floats)
UFUNCS = ("sqrt", "cbrt", "exp", "log", "log10", "log1p", "expm1", "abs", "absolute", "fabs",
          "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "hypot", "sinh", "cosh",
          "tanh", "maximum", "minimum", "fmax", "fmin", "power", "square", "floor", "ceil",
          "sign", "isnan", "isinf", "isfinite", "copysign", "logical_and", "logical_or",
          "logical_not", "logical_xor", "exp2", "log2", "reciprocal", "negative", "signbit")
#: reductions: of one number, the number
REDUCTIONS = ("all", "any", "max", "min", "amax", "amin", "sum", "prod")


def _expr(value, frame, node):
    from .expressions import to_expr

    return to_expr(value, frame, node)


def _static_args(args, kwargs) -> bool:
    from .calls import _static

    return _static(args) and _static(kwargs.values())


def _compute(fn, args, kwargs, frame, node):
    from .expressions import static_value

    try:
        result = fn(*[static_value(a, frame, node) for a in args],
                    **{k: static_value(v, frame, node) for k, v in kwargs.items()})
    except Exception as exc:
        raise NotCompilable(f"{frame.where(node)}: {type(exc).__name__}: {exc}") from None
    if isinstance(result, np.generic):
        result = result.item()
    return Static(result)


def _call(module: str, name: str, args, frame, node):
    return Dyn(ast.Call(ast.Attribute(ast.Name(module, ast.Load()), name, ast.Load()),
                        [_expr(a, frame, node) for a in args], []))


def _ufunc(fn, name, module="np"):
    def lowered(ev, args, kwargs, frame, node):
        if _static_args(args, kwargs):
            return _compute(fn, args, kwargs, frame, node)
        if kwargs:
            raise NotCompilable(f"{frame.where(node)}: {module}.{name} with keywords")
        if any(isinstance(a, (Seq, Record)) for a in args):
            raise NotCompilable(f"{frame.where(node)}: {module}.{name} of a sequence")
        return _call(module, name, args, frame, node)
    return lowered


def _where(ev, args, kwargs, frame, node):
    from .evaluate import truth
    from .expressions import choose

    if len(args) != 3:
        raise NotCompilable(f"{frame.where(node)}: np.where needs three arguments")
    test, a, b = args
    if isinstance(test, Dyn):
        return choose(test, a, b, frame, node, ev)
    return a if truth(test, frame, node) else b


def _clip(ev, args, kwargs, frame, node):
    if _static_args(args, kwargs):
        return _compute(np.clip, args, kwargs, frame, node)
    x, lo, hi = args
    inner = _call("np", "maximum", [x, lo], frame, node)
    return _call("np", "minimum", [inner, hi], frame, node)


def _identity(fn):
    """np.asarray(x), float(x), ...: the number itself (computed now if static)."""
    def lowered(ev, args, kwargs, frame, node):
        if _static_args(args, kwargs):
            return _compute(fn, args, kwargs, frame, node)
        if len(args) != 1 or not isinstance(args[0], Dyn):
            raise NotCompilable(f"{frame.where(node)}: {fn.__name__} of {args!r}")
        return args[0]
    return lowered


def _like(fill):
    def lowered(ev, args, kwargs, frame, node):
        if _static_args(args, kwargs):
            fn = {0.0: np.zeros_like, 1.0: np.ones_like}.get(fill, np.full_like)
            return _compute(fn, args, kwargs, frame, node)
        value = args[1] if fill is None else Static(fill)
        if isinstance(args[0], Seq):
            return Seq(value for _ in args[0].items)
        return value if isinstance(value, Dyn) else constant(value.value)
    return lowered


def _reduction(fn, name):
    def lowered(ev, args, kwargs, frame, node):
        if _static_args(args, kwargs):
            return _compute(fn, args, kwargs, frame, node)
        if len(args) != 1 or kwargs:
            raise NotCompilable(f"{frame.where(node)}: np.{name} with more than one argument")
        x = args[0]
        if isinstance(x, Dyn):
            return x
        raise NotCompilable(f"{frame.where(node)}: np.{name} of {x!r}")
    return lowered


def _builtin_numeric(name):
    fn = getattr(builtins, name)

    def lowered(ev, args, kwargs, frame, node):
        if _static_args(args, kwargs):
            return _compute(fn, args, kwargs, frame, node)
        if len(args) == 1 and isinstance(args[0], Seq):
            args = args[0].items
        if name in ("min", "max") and len(args) > 2:
            return lowered(ev, [lowered(ev, args[:2], {}, frame, node), *args[2:]], {}, frame,
                           node)
        return Dyn(ast.Call(ast.Name(name, ast.Load()), [_expr(a, frame, node) for a in args],
                            []))
    return lowered


def _len(ev, args, kwargs, frame, node):
    x = args[0]
    if isinstance(x, Seq):
        return Static(len(x.items))
    if isinstance(x, Record) and x.cls is dict:
        return Static(len(x.fields))
    return _compute(len, args, kwargs, frame, node)


def _sequence_of(x, frame, node) -> list:
    from .statements import iterate

    return iterate(None, x, frame, node) if not isinstance(x, Seq) else list(x.items)


def _zip(ev, args, kwargs, frame, node):
    columns = [_sequence_of(a, frame, node) for a in args]
    return Seq(Seq(row) for row in zip(*columns))


def _enumerate(ev, args, kwargs, frame, node):
    start = kwargs["start"].value if "start" in kwargs else 0
    return Seq(Seq([Static(i + start), x]) for i, x in enumerate(_sequence_of(args[0], frame,
                                                                               node)))


def _reversed(ev, args, kwargs, frame, node):
    return Seq(reversed(_sequence_of(args[0], frame, node)))


def _tuple(mutable):
    def lowered(ev, args, kwargs, frame, node):
        if not args:
            return Seq([], mutable)
        x = args[0]
        if isinstance(x, Seq):
            return Seq(list(x.items), mutable)
        return Seq(_sequence_of(x, frame, node), mutable)
    return lowered


def _dict(ev, args, kwargs, frame, node):
    if args:
        raise NotCompilable(f"{frame.where(node)}: dict() of a value")
    return Record(dict, kwargs)


def _isinstance(ev, args, kwargs, frame, node):
    x, classes = args
    from .expressions import static_value

    classes = static_value(classes, frame, node)
    if isinstance(x, Static):
        return Static(isinstance(x.value, classes))
    if isinstance(x, Record):
        return Static(issubclass(x.cls, classes))
    if isinstance(x, Seq):
        return Static(issubclass(list if x.mutable else tuple, classes))
    # a run-time number: a float, never an array
    probe = 0.0
    return Static(isinstance(probe, classes))


def _fold(op):
    def lowered(ev, args, kwargs, frame, node):
        if _static_args(args, kwargs):
            return _compute({"sum": sum, "any": any, "all": all}[op], args, kwargs, frame, node)
        items = _sequence_of(args[0], frame, node)
        if op == "sum":
            total = Static(0.0) if len(args) < 2 else args[1]
            for x in items:
                total = _binop(ast.Add(), total, x, frame, node)
            return total
        exprs = [_expr(x, frame, node) for x in items]
        return Dyn(ast.BoolOp(ast.Or() if op == "any" else ast.And(), exprs)) if exprs else \
            Static(op == "all")
    return lowered


def _binop(op, a, b, frame, node):
    if isinstance(a, Static) and isinstance(b, Static):
        return Static(a.value + b.value)
    return Dyn(ast.BinOp(_expr(a, frame, node), op, _expr(b, frame, node)))


def _static_only(fn):
    def lowered(ev, args, kwargs, frame, node):
        if not _static_args(args, kwargs):
            raise NotCompilable(f"{frame.where(node)}: {getattr(fn, '__name__', fn)} of a "
                                "run-time value")
        return _compute(fn, args, kwargs, frame, node)
    return lowered


@functools.lru_cache(maxsize=1)
def _table() -> dict:
    table = {}
    for name in UFUNCS:
        if hasattr(np, name):
            table[getattr(np, name)] = _ufunc(getattr(np, name), name)
    for name in REDUCTIONS:
        table[getattr(np, name)] = _reduction(getattr(np, name), name)
    table.update({np.where: _where, np.clip: _clip, np.asarray: _identity(np.asarray),
                  np.array: _identity(np.array), np.float64: _identity(np.float64),
                  np.bool_: _identity(np.bool_), float: _identity(float),
                  bool: _identity(bool), np.asanyarray: _identity(np.asanyarray),
                  np.zeros_like: _like(0.0), np.ones_like: _like(1.0),
                  np.full_like: _like(None), len: _len, zip: _zip, enumerate: _enumerate,
                  reversed: _reversed, tuple: _tuple(False), list: _tuple(True),
                  dict: _dict, isinstance: _isinstance, sum: _fold("sum"),
                  any: _fold("any"), all: _fold("all"), abs: _builtin_numeric("abs"),
                  min: _builtin_numeric("min"), max: _builtin_numeric("max"),
                  int: _builtin_numeric("int")})
    for name in ("range", "getattr", "hasattr", "type", "callable", "issubclass", "frozenset",
                 "set", "sorted", "repr", "str", "format", "id"):
        table[getattr(builtins, name)] = _static_only(getattr(builtins, name))
    for name in dir(math):
        fn = getattr(math, name)
        if callable(fn):
            table[fn] = _ufunc(fn, name, "math")
    return table


def handler(value):
    """The lowering of ``value`` if it is a NumPy, math or builtin function, else None."""
    try:
        return _table().get(value)
    except TypeError:  # unhashable
        return None
