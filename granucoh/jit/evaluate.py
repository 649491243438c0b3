"""The partial evaluator: the laws' and the engine's own Python, specialised for one model.

:class:`Evaluator` runs a method (``ContactModel.evaluate``, ``System.assemble_member``,
a law's ``elastic_normal_force``) symbolically. Everything decided by the model's
structure — which law fills a slot, an option, whether a contact is damped, the space,
which class a method resolves to (``super()`` included) — is decided now; every number
that varies at run time becomes a :class:`~granucoh.jit.values.Dyn` and the arithmetic on
it is emitted, as straight-line Python statements, into the kernel being generated. Calls
are inlined, so the kernel is one flat function that numba compiles as a whole and LLVM
optimises across what were calls; a number read from the model (a coefficient, R*) is a
parameter read from a table, so one kernel serves every model of the same structure.

What the evaluated code may do is what runs both on NumPy arrays and on one member's
numbers (the *kernel subset*, ``docs/architecture.md``): arithmetic and comparisons;
NumPy's element-wise functions (``np.where`` for choices on run-time values); ``math``;
``if`` on static facts (options, flags, None) — or on run-time ones, where both branches
are then emitted; loops over static sequences (unrolled); calls of methods and plain
functions (inlined), ``super()``; tuples, lists and dicts of a static length and keys;
objects of plain classes made by the code. Anything else raises
:class:`~granucoh.jit.values.NotCompilable`, naming the function and line, and the model
runs on NumPy.
"""

from __future__ import annotations

import ast
import builtins
import contextlib
import inspect
import itertools
import re
import textwrap
import types

import numpy as np

from .values import Dyn, NotCompilable, Path, Record, Seq, Static, is_flag, is_number

__all__ = ["Evaluator", "source_of"]

MAX_DEPTH = 40
_SOURCES: dict = {}


def source_of(func):
    """The parsed ``def`` of ``func`` (cached), or NotCompilable where it has no source."""
    code = getattr(func, "__code__", None)
    if code is None:
        raise NotCompilable(f"{func!r} is not a Python function")
    if code not in _SOURCES:
        try:
            text = textwrap.dedent(inspect.getsource(func))
        except (OSError, TypeError):
            raise NotCompilable(f"{func.__qualname__}: its source is not available") from None
        node = ast.parse(text).body[0]
        if not isinstance(node, ast.FunctionDef):
            raise NotCompilable(f"{func.__qualname__}: not a plain function (a lambda?)")
        ast.increment_lineno(node, code.co_firstlineno - 1)
        _SOURCES[code] = node
    return _SOURCES[code]


class Frame:
    """One inlined call: its function, local names and the class ``super()`` starts after."""

    __slots__ = ("func", "env", "owner", "self_value")

    def __init__(self, func, env, owner=None, self_value=None):
        self.func, self.env, self.owner, self.self_value = func, env, owner, self_value

    def where(self, node) -> str:
        return f"{self.func.__module__}.{self.func.__qualname__}, line {getattr(node, 'lineno', '?')}"


class Completion:
    """How a block ended: ``fall`` through, ``return`` (value), ``continue`` or ``break``."""

    __slots__ = ("kind", "env", "value")

    def __init__(self, kind, env, value=None):
        self.kind, self.env, self.value = kind, env, value


class Rest:
    """What follows a statement in its function: the rest of its block, then what follows
    the block. Calling it runs all that (in a branch that took it) to the function's end."""

    __slots__ = ("ev", "stmts", "start", "after")

    def __init__(self, ev, stmts, start, after):
        self.ev, self.stmts, self.start, self.after = ev, stmts, start, after

    def __call__(self, frame) -> Completion:
        done = self.ev.block(self.stmts, frame, self.start, self.after)
        if done.kind in ("continue", "break"):
            raise NotCompilable(f"{frame.where(None)}: a {done.kind} after a run-time branch "
                                "that returns")
        if done.kind == "return":
            return done
        if self.after is not None:
            return self.after(frame)
        return Completion("return", frame.env, Static(None))  # the function's end


class Evaluator:
    """Generates one kernel's statements; see the module notes.

    ``roots`` are the objects parameters and guards are read from (for a kernel: the
    system); pass them to :meth:`root` to get their static values. :attr:`params` lists the
    parameters' paths, in order; :attr:`guards` the (path, fingerprint) pairs the code
    depends on.
    """

    def __init__(self):
        self.frame = Frame(_template, {})
        self.params: list[Path] = []
        self._param_index: dict[Path, int] = {}
        self.guards: dict[Path, tuple] = {}
        self.body: list[ast.stmt] = []
        #: run-time booleans whose value is known where the code is (inside an if on them)
        self.known: dict[str, bool] = {}
        #: expressions bound to a name, innermost block last: a block sees its enclosing ones
        self._scopes: list[dict] = [{}]
        self._counter = itertools.count()
        self._depth = 0

    # --- names, parameters, guards ---------------------------------------------------
    def fresh(self, stem: str = "t") -> str:
        return f"{stem}{next(self._counter)}"

    def root(self, index: int, value) -> Static:
        path = Path.root(index)
        self.guards[path] = fingerprint(value)
        return Static(value, path)

    def param(self, path: Path) -> Dyn:
        if path not in self._param_index:
            self._param_index[path] = len(self.params)
            self.params.append(path)
        return Dyn(ast.Name(f"p{self._param_index[path]}", ast.Load()))

    def classify(self, value, path: Path | None):
        """A value read from an object: a parameter if it is a number of the model, a
        sequence if a tuple, else static (and, with a path, guarded)."""
        if path is not None and is_number(value):
            return self.param(path)
        if isinstance(value, tuple) and path is not None:
            return Seq(self.classify(x, path.item(i)) for i, x in enumerate(value))
        if path is not None:
            self.guards[path] = fingerprint(value)
        return Static(value, path)

    # --- emission -----------------------------------------------------------------------
    def emit(self, stmt: ast.stmt) -> None:
        self.body.append(stmt)

    def assign(self, value, stem: str = "t"):
        """``value`` bound to a fresh name if it is an expression (so that it is computed
        once: an expression already bound in this block reuses its name); sequences and
        records element by element."""
        if isinstance(value, Dyn) and not value.simple:
            key = ast.dump(value.expr)
            name = next((scope[key] for scope in reversed(self._scopes) if key in scope), None)
            if name is None:
                name = self.fresh(stem)
                self.emit(ast.Assign([ast.Name(name, ast.Store())], value.expr))
                self._scopes[-1][key] = name
            return Dyn(ast.Name(name, ast.Load()))
        if isinstance(value, Seq) and value.mutable:  # a list: the same object (aliases see it)
            value.items = [self.assign(x, stem) for x in value.items]
            return value
        if isinstance(value, Seq):
            return Seq((self.assign(x, stem) for x in value.items), value.mutable)
        return value

    def reset(self, body: list) -> None:
        """Emit into ``body`` from now on, a block of its own (no expression of another
        block is reused in it)."""
        self.body, self._scopes = body, [{}]

    @contextlib.contextmanager
    def branch(self, body: list):
        """Emit into ``body`` inside the block so far (a branch: it may reuse what the block
        has computed; what it computes stays its own)."""
        saved = self.body
        self.body = body
        self._scopes.append({})
        try:
            yield body
        finally:
            self._scopes.pop()
            self.body = saved

    def source(self) -> str:
        return "\n".join(ast.unparse(ast.fix_missing_locations(s)) for s in self.body)

    # --- calls ------------------------------------------------------------------------------
    def call_function(self, func, args: list, kwargs: dict, self_value=None, owner=None):
        """Inline ``func`` with these argument values; returns its result value."""
        node = source_of(func)
        if self._depth >= MAX_DEPTH:
            raise NotCompilable(f"{func.__qualname__}: calls nest deeper than {MAX_DEPTH}")
        env = bind_arguments(func, node, args, kwargs)
        if func.__closure__:
            for name, cell in zip(func.__code__.co_freevars, func.__closure__):
                env[name] = Static(cell.cell_contents)
        frame = Frame(func, env, owner, self_value)
        self._depth += 1
        try:
            done = self.block(node.body, frame)
        finally:
            self._depth -= 1
        if done.kind in ("continue", "break"):
            raise NotCompilable(f"{frame.where(node)}: {done.kind} outside a loop")
        return done.value if done.kind == "return" else Static(None)

    def call(self, callee, args: list, kwargs: dict, frame: Frame, node):
        """A call of the value ``callee``."""
        from . import calls

        return calls.call(self, callee, args, kwargs, frame, node)

    # --- blocks ----------------------------------------------------------------------------
    def block(self, stmts: list, frame: Frame, start: int = 0, after=None) -> Completion:
        """Run ``stmts[start:]``; ``after(frame)`` runs what follows this block in the
        function (None: the function's end). A run-time ``if`` whose branch can end early
        takes all that follows it into each branch (both then end the function)."""
        from . import statements

        for i in range(start, len(stmts)):
            stmt = stmts[i]
            rest = Rest(self, stmts, i + 1, after)
            if isinstance(stmt, ast.If):
                test = self.expr(stmt.test, frame)
                if isinstance(test, Dyn):
                    known = statements.known_truth(self, test)
                    if known is None:
                        return statements.dynamic_if(self, stmt, test, frame, rest)
                    test = Static(known)
                branch = stmt.body if truth(test, frame, stmt) else stmt.orelse
                done = self.block(branch, frame, 0, rest)
                if done.kind != "fall":
                    return done
                continue
            if isinstance(stmt, ast.For):
                done = statements.for_loop(self, stmt, frame, rest)
            else:
                done = statements.run(self, stmt, frame)
            if done is not None:
                return done
        return Completion("fall", frame.env)

    def expr(self, node, frame: Frame):
        from . import expressions

        return expressions.evaluate(self, node, frame)

    # --- what a kernel template calls ----------------------------------------------------------
    def get(self, obj, name: str):
        """``obj.name`` for a value ``obj``."""
        from .expressions import attribute

        return attribute(self, obj, name, self.frame, None)

    def invoke(self, callee, *args, **kwargs):
        """``callee(*args, **kwargs)`` for values (a plain function is taken as static)."""
        if not isinstance(callee, (Static, Dyn, Seq, Record)):
            callee = Static(callee)
        return self.call(callee, list(args), kwargs, self.frame, None)

    def method(self, obj, name: str, *args, **kwargs):
        """``obj.name(*args, **kwargs)`` for values."""
        return self.invoke(self.get(obj, name), *args, **kwargs)


def _template():
    """(the kernel template: the frame of what it evaluates directly)"""


def truth(value, frame: Frame, node) -> bool:
    """The truth of a static value (a Seq's: its length)."""
    if isinstance(value, Static):
        v = value.value
        if isinstance(v, np.ndarray) and v.size != 1:
            raise NotCompilable(f"{frame.where(node)}: the truth of an array of {v.size}")
        return bool(v)
    if isinstance(value, Seq):
        return bool(value.items)
    if isinstance(value, Record):
        return True
    raise NotCompilable(f"{frame.where(node)}: cannot take the truth of {value!r}")


def fingerprint(value) -> tuple:
    """What a guard compares: the value itself for flags, the class otherwise."""
    if is_flag(value):
        return ("value", type(value).__name__, value if not isinstance(value, np.bool_)
                else bool(value))
    if isinstance(value, (tuple, list)):
        parts = tuple(fingerprint(x) for x in value)
        return ("tuple", parts) if all(p[0] in ("value", "tuple") for p in parts) else \
            ("tuple", len(value))
    if isinstance(value, dict) and all(is_flag(k) for k in value):
        return ("dict", tuple((k, fingerprint(x)) for k, x in value.items()))
    return ("type", type(value))


def bind_arguments(func, node: ast.FunctionDef, args: list, kwargs: dict) -> dict:
    """The callee's parameters bound to argument values (defaults as static values)."""
    a = node.args
    if a.vararg or a.kwarg:
        raise NotCompilable(f"{func.__qualname__}: *args or **kwargs")
    names = [p.arg for p in (*a.posonlyargs, *a.args)]
    if len(args) > len(names):
        raise NotCompilable(f"{func.__qualname__}: {len(args)} arguments for {len(names)}")
    env = dict(zip(names, args))
    defaults = func.__defaults__ or ()
    for name, default in zip(names[len(names) - len(defaults):], defaults):
        env.setdefault(name, Static(default))
    for name in (p.arg for p in a.kwonlyargs):
        if name in (func.__kwdefaults__ or {}):
            env.setdefault(name, Static(func.__kwdefaults__[name]))
    for name, value in kwargs.items():
        if name in env and name not in (func.__kwdefaults__ or {}) and name in names[:len(args)]:
            raise NotCompilable(f"{func.__qualname__}: {name} given twice")
        if name not in names and name not in (p.arg for p in a.kwonlyargs):
            raise NotCompilable(f"{func.__qualname__}: no parameter {name!r}")
        env[name] = value
    missing = [n for n in (*names, *(p.arg for p in a.kwonlyargs)) if n not in env]
    if missing:
        raise NotCompilable(f"{func.__qualname__}: no value for {missing[0]!r}")
    return env


BUILTINS = vars(builtins)
PLAIN_FUNCTION = (types.FunctionType,)


TEMPORARY = re.compile(r"^(t\d+|m_.*_\d+|m\d+)$")


def prune(stmts: list, live: set) -> list:
    """``stmts`` without the assignments of the evaluator's temporaries that nothing reads
    (``live``: names read after them), repeated until none is left; in place, nested
    blocks included."""
    while True:
        reads = set(live)
        for stmt in stmts:
            for node in ast.walk(stmt):
                if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load):
                    reads.add(node.id)
        removed = _drop(stmts, reads)
        if not removed:
            return stmts


def _drop(stmts: list, reads: set) -> int:
    removed = 0
    keep = []
    for stmt in stmts:
        if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(
                stmt.targets[0], ast.Name) and TEMPORARY.match(stmt.targets[0].id) and \
                stmt.targets[0].id not in reads:
            removed += 1
            continue
        if isinstance(stmt, ast.If):
            removed += _drop(stmt.body, reads) + _drop(stmt.orelse, reads)
            if not stmt.body:
                stmt.body = [ast.Pass()]
        keep.append(stmt)
    stmts[:] = keep
    return removed
