"""Statements of the kernel subset: assignments, run-time branches (merged), unrolled loops."""

from __future__ import annotations

import ast

from .expressions import static_value, to_expr
from .values import Dyn, NotCompilable, Record, Seq, Static

__all__ = ["run", "dynamic_if", "for_loop", "bind_target", "iterate", "fork", "Merger"]


def run(ev, stmt, frame):
    """One statement (not an ``if``); a Completion where it ends the block, else None."""
    from .evaluate import Completion

    kind = type(stmt)
    if kind is ast.Assign:
        value = ev.assign(ev.expr(stmt.value, frame))
        for target in stmt.targets:
            bind_target(ev, target, value, frame.env, frame)
    elif kind is ast.AnnAssign:
        if stmt.value is not None:
            bind_target(ev, stmt.target, ev.assign(ev.expr(stmt.value, frame)), frame.env, frame)
    elif kind is ast.AugAssign:
        read = ast.copy_location(_as_load(stmt.target), stmt)
        combined = ast.copy_location(ast.BinOp(read, stmt.op, stmt.value), stmt)
        bind_target(ev, stmt.target, ev.assign(ev.expr(combined, frame)), frame.env, frame)
    elif kind is ast.Return:
        value = Static(None) if stmt.value is None else ev.expr(stmt.value, frame)
        return Completion("return", frame.env, value)
    elif kind is ast.Expr:
        _expression_statement(ev, stmt, frame)
    elif kind in (ast.Pass, ast.Assert):
        pass
    elif kind is ast.Continue:
        return Completion("continue", frame.env)
    elif kind is ast.Break:
        return Completion("break", frame.env)
    elif kind is ast.Raise:
        raise NotCompilable(f"{frame.where(stmt)}: raises ({ast.unparse(stmt)[:80]})")
    else:
        raise NotCompilable(f"{frame.where(stmt)}: {kind.__name__} is not in the kernel subset")
    return None


def _as_load(target):
    node = ast.parse(ast.unparse(target), mode="eval").body
    return node


def _expression_statement(ev, stmt, frame) -> None:
    if isinstance(stmt.value, ast.Constant):  # a docstring
        return
    if isinstance(stmt.value, ast.Call):
        ev.expr(stmt.value, frame)  # list.append and the like act on the values
        return
    raise NotCompilable(f"{frame.where(stmt)}: a statement with no effect")


def bind_target(ev, target, value, env: dict, frame) -> None:
    """Assign ``value`` to an assignment target: a name, a tuple of targets, an item of a
    list or dict, a field of a record."""
    if isinstance(target, ast.Name):
        env[target.id] = value
    elif isinstance(target, (ast.Tuple, ast.List)):
        items = _unpack(value, len(target.elts), frame, target)
        for t, v in zip(target.elts, items):
            bind_target(ev, t, v, env, frame)
    elif isinstance(target, ast.Subscript):
        _set_item(ev, target, value, frame)
    elif isinstance(target, ast.Attribute):
        base = ev.expr(target.value, frame)
        if not isinstance(base, Record):
            raise NotCompilable(f"{frame.where(target)}: sets an attribute of {base!r}")
        base.fields[target.attr] = value
    else:
        raise NotCompilable(f"{frame.where(target)}: assignment to {type(target).__name__}")


def _unpack(value, n, frame, node):
    if isinstance(value, Seq):
        items = value.items
    elif isinstance(value, Static) and isinstance(value.value, (tuple, list)):
        items = [ev_static(x) for x in value.value]
    else:
        raise NotCompilable(f"{frame.where(node)}: cannot unpack {value!r}")
    if len(items) != n:
        raise NotCompilable(f"{frame.where(node)}: {len(items)} values to unpack into {n}")
    return items


def ev_static(x):
    return x if isinstance(x, (Static, Dyn, Seq, Record)) else Static(x)


def _set_item(ev, target, value, frame) -> None:
    base = ev.expr(target.value, frame)
    key = ev.expr(target.slice, frame)
    if isinstance(base, Seq) and base.mutable:
        base.items[static_value(key, frame, target)] = value
    elif isinstance(base, Record) and base.cls is dict:
        base.fields[static_value(key, frame, target)] = value
    elif isinstance(base, Dyn):  # an array of the kernel
        ev.emit(ast.Assign([ast.Subscript(base.expr, to_expr(key, frame, target), ast.Store())],
                           to_expr(value, frame, target)))
    else:
        raise NotCompilable(f"{frame.where(target)}: sets an item of {base!r}")


def iterate(ev, iterable, frame, node) -> list:
    """The items of a sequence known now (a loop over it is unrolled)."""
    if isinstance(iterable, Seq):
        return list(iterable.items)
    if isinstance(iterable, Record) and iterable.cls is dict:
        return [Static(k) for k in iterable.fields]
    if isinstance(iterable, Static):
        try:
            values = list(iterable.value)
        except TypeError:
            raise NotCompilable(f"{frame.where(node)}: cannot loop over {iterable!r}") from None
        path = iterable.path
        if path is not None and isinstance(iterable.value, (tuple, list)):
            return [ev.classify(x, path.item(i)) for i, x in enumerate(values)]
        return [ev_static(x) if not _is_number(x) else Static(x) for x in values]
    raise NotCompilable(f"{frame.where(node)}: a loop over a run-time value")


def _is_number(x) -> bool:
    from .values import is_number

    return is_number(x)


def for_loop(ev, stmt, frame, rest):
    """A loop over a sequence known now, unrolled; ``rest`` what follows it (a run-time
    branch that returns inside takes the remaining iterations and ``rest`` with it)."""
    if stmt.orelse:
        raise NotCompilable(f"{frame.where(stmt)}: for ... else")
    items = iterate(ev, ev.expr(stmt.iter, frame), frame, stmt)
    return _iterations(ev, stmt, items, 0, frame, rest)


def _iterations(ev, stmt, items, start, frame, rest):
    """Iterations ``start..`` of an unrolled loop: None where the loop ends as loops do (the
    block goes on after it), else the completion that ended it (a return)."""
    for j in range(start, len(items)):
        bind_target(ev, stmt.target, items[j], frame.env, frame)
        after = _Next(ev, stmt, items, j + 1, rest)
        done = ev.block(stmt.body, frame, 0, after)
        if done.kind == "return":
            return done
        if done.kind == "break":
            return None
    return None


class _Next:
    """What follows an iteration of an unrolled loop: the next iterations, then the loop's
    rest."""

    def __init__(self, ev, stmt, items, start, rest):
        self.ev, self.stmt, self.items, self.start, self.rest = ev, stmt, items, start, rest

    def __call__(self, frame):
        done = _iterations(self.ev, self.stmt, self.items, self.start, frame, self.rest)
        return done if done is not None else self.rest(frame)


# --- run-time branches ---------------------------------------------------------------------
def _ends(stmts) -> bool:
    """True if a return, break or continue can end the block early (not inside a nested
    loop or function)."""
    for stmt in stmts:
        for node in _walk_shallow(stmt):
            if isinstance(node, (ast.Return, ast.Break, ast.Continue)):
                return True
    return False


def _walk_shallow(node):
    yield node
    for child in ast.iter_child_nodes(node):
        if isinstance(child, (ast.FunctionDef, ast.Lambda, ast.For, ast.While)):
            continue
        yield from _walk_shallow(child)


def dynamic_if(ev, stmt, test: Dyn, frame, rest):
    """An ``if`` on a run-time value: both branches are emitted. Where neither can end the
    block early, their names are merged after it; otherwise all that follows the ``if`` in
    the function (``rest``) goes into both branches, which both end the function. Lists and
    records a branch changes are merged in place, so that every name that refers to one
    sees the merge."""
    from .evaluate import Completion, Frame

    carry = _ends(stmt.body) or _ends(stmt.orelse)
    outcomes = []
    name, truth = _condition(test)
    for branch, holds in ((stmt.body, truth), (stmt.orelse, not truth)):
        env, memo = fork(frame.env)
        sub = Frame(frame.func, env, frame.owner, frame.self_value)
        known = dict(ev.known)
        if name is not None:
            ev.known[name] = holds
        with ev.branch([]) as body:
            done = ev.block(branch, sub, 0, rest if carry else None)
            if carry and done.kind == "fall":
                done = rest(sub)
        outcomes.append((done, body, memo))
        ev.known = known
    (a, body_a, memo_a), (b, body_b, memo_b) = outcomes
    merge = Merger(ev, test, frame, stmt, body_a, body_b, memo_a, memo_b)
    kinds = {a.kind, b.kind}
    if kinds == {"return"}:
        value = merge.value(a.value, b.value, "r")
    elif kinds <= {"continue", "fall"} and not carry:
        env = {name: merge.value(a.env[name], b.env[name], name)
               for name in a.env if name in b.env}
    else:
        raise NotCompilable(f"{frame.where(stmt)}: a run-time branch that ends with "
                            f"{' and '.join(sorted(kinds))}")
    merge.originals()
    ev.emit(ast.If(test.expr, body_a or [ast.Pass()], body_b or [ast.Pass()]))
    if kinds == {"return"}:
        return Completion("return", frame.env, value)
    frame.env.clear()
    frame.env.update(env)
    return rest.ev.block(rest.stmts, frame, rest.start, rest.after)


def _condition(test: Dyn):
    """(name, value it has where the test holds) for a test that is a name or ``not`` a
    name; (None, True) otherwise."""
    expr = test.expr
    if isinstance(expr, ast.Name):
        return expr.id, True
    if isinstance(expr, ast.UnaryOp) and isinstance(expr.op, (ast.Not, ast.Invert)) and \
            isinstance(expr.operand, ast.Name):
        return expr.operand.id, False
    return None, True


def known_truth(ev, test: Dyn):
    """The value of a run-time test where it is known (inside an if on it), else None."""
    name, holds = _condition(test)
    if name is None or name not in ev.known:
        return None
    return ev.known[name] == holds


def fork(env: dict):
    """A copy of the names for one branch, with its lists and records copied; and the memo
    {id(original): (original, copy)} to merge them back."""
    memo: dict = {}
    return {k: _copy(v, memo) for k, v in env.items()}, memo


def _copy(value, memo):
    if id(value) in memo:
        return memo[id(value)][1]
    if isinstance(value, Seq) and value.mutable:
        out = Seq([], True)
        memo[id(value)] = (value, out)
        out.items = [_copy(x, memo) for x in value.items]
        return out
    if isinstance(value, Seq):
        return Seq([_copy(x, memo) for x in value.items])
    if isinstance(value, Record):
        out = Record(value.cls)
        memo[id(value)] = (value, out)
        out.fields = {k: _copy(x, memo) for k, x in value.fields.items()}
        return out
    return value


class Merger:
    """Merges the values of two branches: equal ones stay, numbers that differ become one
    name set on both sides, copies of one list or record become that object again, its
    contents merged."""

    def __init__(self, ev, test, frame, node, body_a, body_b, memo_a, memo_b):
        self.ev, self.test, self.frame, self.node = ev, test, frame, node
        self.body_a, self.body_b = body_a, body_b
        self.memo_a, self.memo_b = memo_a, memo_b
        self.copies = {}  # (id(copy a), id(copy b)) -> original
        for key, (original, ca) in memo_a.items():
            if key in memo_b:
                self.copies[(id(ca), id(memo_b[key][1]))] = original
        self.done: set = set()

    def originals(self) -> None:
        for key, (original, ca) in list(self.memo_a.items()):
            if key in self.memo_b:
                self._into(original, ca, self.memo_b[key][1])

    def _into(self, original, a, b) -> None:
        if id(original) in self.done:
            return
        self.done.add(id(original))
        if isinstance(original, Seq):
            if len(a.items) != len(b.items):
                raise NotCompilable(f"{self.frame.where(self.node)}: a list grows on one "
                                    "run-time branch only")
            original.items = [self.value(x, y, "l") for x, y in zip(a.items, b.items)]
            return
        if set(a.fields) != set(b.fields):
            raise NotCompilable(f"{self.frame.where(self.node)}: {original!r} gets the fields "
                                f"{sorted(set(a.fields) ^ set(b.fields))} on one run-time "
                                "branch only")
        original.fields = {k: self.value(a.fields[k], b.fields[k], str(k))
                           for k in a.fields}

    def value(self, a, b, stem):
        if a is b:
            return a
        original = self.copies.get((id(a), id(b)))
        if original is not None:
            self._into(original, a, b)
            return original
        if isinstance(a, Static) and isinstance(b, Static):
            if _same(a.value, b.value):
                return a
            if not (_numeric(a.value) and _numeric(b.value)):
                raise NotCompilable(f"{self.frame.where(self.node)}: {stem!r} is {a.value!r} on "
                                    f"one run-time branch and {b.value!r} on the other")
        if isinstance(a, Seq) and isinstance(b, Seq) and len(a.items) == len(b.items):
            return Seq([self.value(x, y, stem) for x, y in zip(a.items, b.items)], a.mutable)
        if isinstance(a, Record) and isinstance(b, Record) and a.cls is b.cls and set(
                a.fields) == set(b.fields):
            return Record(a.cls, {k: self.value(a.fields[k], b.fields[k], stem)
                                  for k in a.fields})
        frame, node = self.frame, self.node
        name = self.ev.fresh(f"m_{stem}_" if str(stem).isidentifier() else "m")
        self.body_a.append(ast.Assign([ast.Name(name, ast.Store())], to_expr(a, frame, node)))
        self.body_b.append(ast.Assign([ast.Name(name, ast.Store())], to_expr(b, frame, node)))
        return Dyn(ast.Name(name, ast.Load()))


def _same(x, y) -> bool:
    try:
        return x is y or bool(x == y) and type(x) is type(y)
    except (ValueError, TypeError):
        return False


def _numeric(x) -> bool:
    from .values import is_number

    return is_number(x) or isinstance(x, bool)


