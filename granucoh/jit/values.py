"""What the partial evaluator works with: static values, dynamic numbers and their origins.

The evaluator (:mod:`granucoh.jit.evaluate`) runs the engine's and the laws' own Python
code once, symbolically, for one model. Every value it meets is one of:

:class:`Static`
    a Python object known when the kernel is generated: a law, a pair, a slot, a flag,
    an option string, the space. Decisions on it (``if self.damped:``, the class whose
    method a call resolves to) are taken at generation time and leave no code.
:class:`Dyn`
    a number known only when the kernel runs: a state component, an overlap, a force.
    It carries the expression (``ast.expr``) that computes it.
:class:`Seq`
    a tuple or list of values of known length (a vector's components, a list of
    contacts' results); it has no run-time existence of its own.
:class:`Record`
    an object made by the code being evaluated (a ``Geometry``, a ``ContactForces``, a
    dict of history items): its fields are values.

A number read from the model's objects (a coefficient, R*, a pull-off force computed once
in Python) becomes a *parameter*: a :class:`Dyn` named ``p<k>`` whose value the kernel
reads from a table, so that one compiled kernel serves every model of the same structure
(another Bond number, another batch). Its :class:`Path` says how to read it from the
model's roots, and so do the guards: every static fact the generated code depends on
(an object's class, an option's value), checked before a compiled kernel is reused for
another model.
"""

from __future__ import annotations

import ast
import math
import numbers
from typing import Any

import numpy as np

__all__ = ["NotCompilable", "Static", "Dyn", "Seq", "Record", "Path", "constant", "is_number",
           "is_flag"]


class NotCompilable(Exception):
    """The code cannot be compiled: the message names the function, the line and why."""


class Path:
    """How to read a value from the model's roots: a root index, then steps — ``("attr",
    name)``, ``("item", key)``, ``("call", args, kwargs)`` with each argument a Path or
    ``("const", value)``. Hashable; ``read(roots)`` evaluates it."""

    __slots__ = ("steps", "_hash")

    def __init__(self, steps: tuple):
        self.steps = steps
        try:
            self._hash = hash(steps)
        except TypeError:  # an unhashable constant argument: equal only to itself
            self._hash = id(self)

    @classmethod
    def root(cls, index: int) -> Path:
        return cls((("root", index),))

    @classmethod
    def const(cls, value) -> Path:
        """A path that starts from a value of the code (a function called on the model)."""
        return cls((("const", value),))

    def super_(self, owner: type) -> Path:
        """``super(owner, value)`` of this path's value."""
        return Path(self.steps + (("super", owner),))

    def attr(self, name: str) -> Path:
        return Path(self.steps + (("attr", name),))

    def item(self, key) -> Path:
        return Path(self.steps + (("item", key),))

    def call(self, args: tuple, kwargs: tuple) -> Path:
        return Path(self.steps + (("call", args, kwargs),))

    def rebase(self, prefixes: dict) -> Path:
        """This path with its root replaced: ``prefixes[root index]`` is the path the root
        is reached by from other roots (a contact's function, read from the system)."""
        def arg(a):
            return a.rebase(prefixes) if isinstance(a, Path) else a

        steps = []
        for step in self.steps:
            if step[0] == "root":
                steps.extend(prefixes[step[1]].steps)
            elif step[0] == "call":
                steps.append(("call", tuple(arg(a) for a in step[1]),
                              tuple((k, arg(a)) for k, a in step[2])))
            else:
                steps.append(step)
        return Path(tuple(steps))

    def read(self, roots):
        value = None
        for step in self.steps:
            kind = step[0]
            if kind == "root":
                value = roots[step[1]]
            elif kind == "const":
                value = step[1]
            elif kind == "super":
                value = super(step[1], value)
            elif kind == "attr":
                value = getattr(value, step[1])
            elif kind == "item":
                value = value[step[1]]
            else:
                args = [_arg(a, roots) for a in step[1]]
                value = value(*args, **{k: _arg(a, roots) for k, a in step[2]})
        return value

    def __eq__(self, other):
        if not isinstance(other, Path) or self._hash != other._hash:
            return False
        try:
            return bool(self.steps == other.steps)
        except (TypeError, ValueError):
            return self is other

    def __hash__(self):
        return self._hash

    def __repr__(self):
        return "Path(" + ".".join(str(s[1]) if s[0] != "call" else "()" for s in self.steps) + ")"


def _arg(a, roots):
    return a.read(roots) if isinstance(a, Path) else a[1]


def is_flag(value) -> bool:
    """True for the values decisions are made on at generation time: booleans, strings,
    None, whole numbers (a count, an index), classes and functions."""
    return value is None or isinstance(value, (bool, np.bool_, str, type)) or (
        isinstance(value, numbers.Integral) and not isinstance(value, np.ndarray))


def is_number(value) -> bool:
    """True for a real number or a numeric array: a run-time value (a parameter)."""
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "fiub"
    return isinstance(value, numbers.Real) and not is_flag(value)


class Static:
    """A Python object known at generation time, and where it came from (None: the code
    itself, a literal or a module constant)."""

    __slots__ = ("value", "path")

    def __init__(self, value: Any, path: Path | None = None):
        self.value, self.path = value, path

    def __repr__(self):
        return f"Static({self.value!r})"


class Dyn:
    """A number known only at run time; ``expr`` computes it in the generated code."""

    __slots__ = ("expr",)

    def __init__(self, expr: ast.expr):
        self.expr = expr

    @property
    def simple(self) -> bool:
        """A name or a literal: cheap to repeat."""
        return isinstance(self.expr, (ast.Name, ast.Constant))

    def __repr__(self):
        return f"Dyn({ast.unparse(self.expr)})"


class Seq:
    """A tuple (``mutable`` False) or a list of values, of a length known now."""

    __slots__ = ("items", "mutable")

    def __init__(self, items, mutable: bool = False):
        self.items, self.mutable = list(items), mutable

    def __repr__(self):
        return ("[" if self.mutable else "(") + ", ".join(map(repr, self.items)) + (
            "]" if self.mutable else ")")


class Record:
    """An object (or, with ``cls`` dict, a dict with keys known now) made by the code being
    evaluated; ``fields`` maps attribute names (or keys) to values."""

    __slots__ = ("cls", "fields")

    def __init__(self, cls, fields=None):
        self.cls, self.fields = cls, dict(fields or {})

    def __repr__(self):
        return f"Record({self.cls.__name__}, {sorted(self.fields)})"


def constant(value) -> Dyn:
    """A literal number as a dynamic value (for code that mixes it with run-time ones)."""
    if isinstance(value, (bool, np.bool_)):
        return Dyn(ast.Constant(bool(value)))
    if isinstance(value, numbers.Integral):
        return Dyn(ast.Constant(int(value)))
    value = float(value)
    if math.isfinite(value):
        return Dyn(ast.Constant(value))
    name = ast.Attribute(ast.Name("np", ast.Load()), "nan" if math.isnan(value) else "inf",
                         ast.Load())
    return Dyn(ast.UnaryOp(ast.USub(), name) if value < 0 else name)
