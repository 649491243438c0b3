"""Expressions of the kernel subset: static ones are computed now, dynamic ones emitted."""

from __future__ import annotations

import ast
import numbers
import operator

import numpy as np

from .values import Dyn, NotCompilable, Record, Seq, Static, constant

__all__ = ["evaluate", "to_expr", "static_value"]

BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
          ast.Div: operator.truediv, ast.Pow: operator.pow, ast.Mod: operator.mod,
          ast.FloorDiv: operator.floordiv, ast.BitAnd: operator.and_, ast.BitOr: operator.or_,
          ast.BitXor: operator.xor}
UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos, ast.Not: operator.not_,
         ast.Invert: operator.invert}
COMPARE = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt,
           ast.GtE: operator.ge, ast.Eq: operator.eq, ast.NotEq: operator.ne,
           ast.Is: operator.is_, ast.IsNot: operator.is_not, ast.In: lambda a, b: a in b,
           ast.NotIn: lambda a, b: a not in b}


def to_expr(value, frame, node) -> ast.expr:
    """The expression of a value that is a number now or later."""
    if isinstance(value, Dyn):
        return value.expr
    if isinstance(value, Static) and isinstance(value.value, (numbers.Real, np.bool_)) and \
            np.ndim(value.value) == 0:
        return constant(value.value).expr
    raise NotCompilable(f"{frame.where(node)}: {value!r} is not a number")


def static_value(value, frame, node):
    if isinstance(value, Static):
        return value.value
    if isinstance(value, Seq) and not value.mutable:
        return tuple(static_value(x, frame, node) for x in value.items)
    raise NotCompilable(f"{frame.where(node)}: {value!r} must be known now")


def _all_static(values) -> bool:
    return all(isinstance(v, Static) or (isinstance(v, Seq) and not v.mutable
                                         and _all_static(v.items)) for v in values)


def evaluate(ev, node, frame):
    handler = HANDLERS.get(type(node))
    if handler is None:
        raise NotCompilable(f"{frame.where(node)}: {type(node).__name__} is not in the kernel "
                            "subset")
    return handler(ev, node, frame)


def _constant(ev, node, frame):
    return Static(node.value)


def _name(ev, node, frame):
    from .evaluate import BUILTINS

    if node.id in frame.env:
        return frame.env[node.id]
    glob = frame.func.__globals__
    if node.id in glob:
        return Static(glob[node.id])
    if node.id in BUILTINS:
        return Static(BUILTINS[node.id])
    raise NotCompilable(f"{frame.where(node)}: name {node.id!r} is not defined")


def _binop(ev, node, frame):
    left, right = ev.expr(node.left, frame), ev.expr(node.right, frame)
    op = BINARY.get(type(node.op))
    if op is None:
        raise NotCompilable(f"{frame.where(node)}: operator {type(node.op).__name__}")
    if isinstance(left, Seq) or isinstance(right, Seq):
        return _sequence_op(node, left, right, frame)
    if _all_static([left, right]):
        return Static(op(left.value, right.value))
    folded = _fold(node.op, left, right)
    if folded is not None:
        return folded
    return Dyn(ast.BinOp(to_expr(left, frame, node), node.op, to_expr(right, frame, node)))


def _sequence_op(node, left, right, frame):
    """``a + b`` of two sequences, ``a * n`` of a sequence and a whole number (also a
    static tuple): the sequence operations of Python, on values."""
    def items(x):
        if isinstance(x, Seq):
            return x.items, x.mutable
        if isinstance(x, Static) and isinstance(x.value, (tuple, list)):
            return [Static(v) for v in x.value], isinstance(x.value, list)
        return None, False

    (a, mutable), (b, _) = items(left), items(right)
    if isinstance(node.op, ast.Add) and a is not None and b is not None:
        return Seq(a + b, mutable)  # concatenation
    if isinstance(node.op, ast.Mult):
        count = right if a is not None else left
        seq = a if a is not None else b
        if isinstance(count, Static) and isinstance(count.value, int):
            return Seq(seq * count.value, mutable)
    raise NotCompilable(f"{frame.where(node)}: arithmetic on a sequence")


def _number(value):
    if isinstance(value, Static) and isinstance(value.value, (int, float)) and not isinstance(
            value.value, bool):
        return float(value.value)
    return None


def _fold(op, left, right):
    """A run-time value times 1 or 0, plus or minus 0, over 1: the value itself (or 0) —
    equal for every finite value, which is all a run that goes on computes (a state that
    stops being finite ends it). The wall's normal (0, 0, 1) meets this everywhere."""
    a, b = _number(left), _number(right)
    if isinstance(op, ast.Mult):
        if a == 1.0 or b == 1.0:
            return right if a == 1.0 else left
        if a == 0.0 or b == 0.0:
            return Static(0.0)
    if isinstance(op, ast.Add) and (a == 0.0 or b == 0.0):
        return right if a == 0.0 else left
    if isinstance(op, ast.Sub) and b == 0.0:
        return left
    if isinstance(op, ast.Div) and b == 1.0:
        return left
    return None


def _unary(ev, node, frame):
    operand = ev.expr(node.operand, frame)
    if isinstance(operand, Static):
        return Static(UNARY[type(node.op)](operand.value))
    if isinstance(node.op, ast.Not) and not isinstance(operand, Dyn):
        from .evaluate import truth

        return Static(not truth(operand, frame, node))
    return Dyn(ast.UnaryOp(node.op, to_expr(operand, frame, node)))


def _identity(left, right, negate: bool):
    """``is`` / ``is not`` where one side is dynamic: a number is never None or an object."""
    if isinstance(left, Static) and isinstance(right, Static):
        return Static((left.value is right.value) != negate)
    if isinstance(left, (Dyn, Seq, Record)) and isinstance(right, (Dyn, Seq, Record)):
        return Static((left is right) != negate)
    return Static(negate)


def _compare(ev, node, frame):
    values = [ev.expr(node.left, frame)] + [ev.expr(c, frame) for c in node.comparators]
    terms = []
    for op, a, b in zip(node.ops, values, values[1:]):
        if isinstance(op, (ast.Is, ast.IsNot)):
            terms.append(_identity(a, b, isinstance(op, ast.IsNot)))
        elif isinstance(op, (ast.In, ast.NotIn)):
            terms.append(Static(COMPARE[type(op)](static_value(a, frame, node),
                                                   _container(b, frame, node))))
        elif _all_static([a, b]):
            terms.append(Static(COMPARE[type(op)](a.value, b.value)))
        else:
            terms.append(Dyn(ast.Compare(to_expr(a, frame, node), [op],
                                         [to_expr(b, frame, node)])))
    return _conjunction(terms, frame, node)


def _container(value, frame, node):
    if isinstance(value, Record) and value.cls is dict:
        return value.fields
    return static_value(value, frame, node)


def _conjunction(terms, frame, node):
    out = []
    for t in terms:
        if isinstance(t, Static):
            if not t.value:
                return Static(False)
            continue
        out.append(t.expr)
    if not out:
        return Static(True)
    return Dyn(out[0] if len(out) == 1 else ast.BoolOp(ast.And(), out))


def _boolop(ev, node, frame):
    """``and`` / ``or``: static operands decide now (with Python's short circuit)."""
    from .evaluate import truth

    stop_on = isinstance(node.op, ast.Or)  # or stops at the first true operand
    dynamic, last = [], None
    for sub in node.values:
        value = last = ev.expr(sub, frame)
        if isinstance(value, Dyn):
            dynamic.append(value.expr)
        elif truth(value, frame, node) == stop_on:  # decides the whole expression
            return value if not dynamic else Static(stop_on)
    if not dynamic:
        return last  # every operand static and none decided: Python gives the last
    return Dyn(dynamic[0] if len(dynamic) == 1 else ast.BoolOp(node.op, dynamic))


def _ifexp(ev, node, frame):
    test = ev.expr(node.test, frame)
    if not isinstance(test, Dyn):
        from .evaluate import truth

        return ev.expr(node.body if truth(test, frame, node) else node.orelse, frame)
    from .statements import known_truth

    known = known_truth(ev, test)
    if known is not None:
        return ev.expr(node.body if known else node.orelse, frame)
    body, orelse = ev.expr(node.body, frame), ev.expr(node.orelse, frame)
    return choose(test, body, orelse, frame, node, ev)


def choose(test: Dyn, body, orelse, frame, node, ev=None):
    """``body if test else orelse`` for values (sequences element by element); a test whose
    value is known here (inside an if on it) picks its side."""
    if ev is not None:
        from .statements import known_truth

        known = known_truth(ev, test)
        if known is not None:
            return body if known else orelse
    if isinstance(body, Seq) and isinstance(orelse, Seq) and len(body.items) == len(
            orelse.items):
        return Seq([choose(test, a, b, frame, node, ev)
                    for a, b in zip(body.items, orelse.items)])
    if body is orelse:
        return body
    return Dyn(ast.IfExp(test.expr, to_expr(body, frame, node), to_expr(orelse, frame, node)))


def _attribute(ev, node, frame):
    base = ev.expr(node.value, frame)
    return attribute(ev, base, node.attr, frame, node)


def attribute(ev, base, name, frame, node):
    """``base.name``: a record's field, or an attribute read now (a number of the model
    becomes a parameter)."""
    if isinstance(base, Record):
        return _record_attribute(ev, base, name, frame, node)
    if isinstance(base, Seq) and base.mutable and name == "append":
        return Static(("list-append", base))
    if isinstance(base, Static) and isinstance(base.value, tuple) and base.value[:1] == (
            "record-super",):
        _, owner, record = base.value
        mro = record.cls.__mro__
        for klass in mro[mro.index(owner) + 1:]:
            if name in klass.__dict__:
                return Static(("record-method", klass.__dict__[name], record, klass))
        raise NotCompilable(f"{frame.where(node)}: super() has no {name!r}")
    if isinstance(base, Static):
        try:
            value = getattr(base.value, name)
        except AttributeError as exc:
            raise NotCompilable(f"{frame.where(node)}: {exc}") from None
        path = base.path.attr(name) if base.path is not None else None
        return ev.classify(value, path)
    raise NotCompilable(f"{frame.where(node)}: attribute {name!r} of {base!r}")


def _record_attribute(ev, base, name, frame, node):
    if base.cls is not dict and name in base.fields:
        return base.fields[name]
    if base.cls is dict:
        if name in ("get", "items", "keys", "values"):
            return Static(("dict-method", name, base))
        raise NotCompilable(f"{frame.where(node)}: dict method {name!r}")
    for klass in base.cls.__mro__:
        if name in klass.__dict__:
            member = klass.__dict__[name]
            if isinstance(member, property):
                return ev.call_function(member.fget, [base], {}, self_value=base, owner=klass)
            if callable(member) and not isinstance(member, (staticmethod, classmethod, type)):
                return Static(("record-method", member, base, klass))
            return Static(getattr(base.cls, name))
    raise NotCompilable(f"{frame.where(node)}: {base.cls.__name__} has no field {name!r}")


def _subscript(ev, node, frame):
    base = ev.expr(node.value, frame)
    index = ev.expr(node.slice, frame)
    return subscript(ev, base, index, frame, node)


def subscript(ev, base, index, frame, node):
    if isinstance(base, Seq):
        key = static_value(index, frame, node)
        if isinstance(key, slice):
            return Seq(base.items[key], base.mutable)
        try:
            return base.items[key]
        except (IndexError, TypeError) as exc:
            raise NotCompilable(f"{frame.where(node)}: {exc}") from None
    if isinstance(base, Record) and base.cls is dict:
        key = static_value(index, frame, node)
        if key not in base.fields:
            raise NotCompilable(f"{frame.where(node)}: no key {key!r}")
        return base.fields[key]
    if isinstance(base, Static) and isinstance(index, (Static, Seq)):
        key = static_value(index, frame, node)
        path = base.path.item(key) if base.path is not None else None
        try:
            return ev.classify(base.value[key], path)
        except (IndexError, KeyError, TypeError) as exc:
            raise NotCompilable(f"{frame.where(node)}: {exc!r}") from None
    if isinstance(base, Dyn):  # an array of the kernel
        return Dyn(ast.Subscript(base.expr, to_expr(index, frame, node), ast.Load()))
    raise NotCompilable(f"{frame.where(node)}: indexing {base!r}")


def _tuple(ev, node, frame):
    items = []
    for elt in node.elts:
        if isinstance(elt, ast.Starred):
            inner = ev.expr(elt.value, frame)
            if not isinstance(inner, Seq):
                inner = Seq(Static(x) for x in static_value(inner, frame, node))
            items.extend(inner.items)
        else:
            items.append(ev.expr(elt, frame))
    return Seq(items, isinstance(node, ast.List))


def _dict(ev, node, frame):
    fields = {}
    for k, v in zip(node.keys, node.values):
        if k is None:
            raise NotCompilable(f"{frame.where(node)}: ** in a dict")
        fields[static_value(ev.expr(k, frame), frame, node)] = ev.expr(v, frame)
    return Record(dict, fields)


def _call(ev, node, frame):
    callee = ev.expr(node.func, frame)
    args = []
    for a in node.args:
        if isinstance(a, ast.Starred):
            inner = ev.expr(a.value, frame)
            if not isinstance(inner, Seq):
                raise NotCompilable(f"{frame.where(node)}: *{ast.unparse(a.value)}")
            args.extend(inner.items)
        else:
            args.append(ev.expr(a, frame))
    kwargs = {}
    for k in node.keywords:
        if k.arg is None:
            raise NotCompilable(f"{frame.where(node)}: **{ast.unparse(k.value)}")
        kwargs[k.arg] = ev.expr(k.value, frame)
    return ev.call(callee, args, kwargs, frame, node)


def _comprehension(ev, node, frame):
    """A comprehension over sequences known now, unrolled (``tuple(x for x in v)``)."""
    from .statements import bind_target, iterate

    out = []

    def loop(level, env):
        if level == len(node.generators):
            sub = type(frame)(frame.func, env, frame.owner, frame.self_value)
            out.append(ev.expr(node.elt, sub))
            return
        gen = node.generators[level]
        sub = type(frame)(frame.func, env, frame.owner, frame.self_value)
        for item in iterate(ev, ev.expr(gen.iter, sub), sub, node):
            inner = dict(env)
            bind_target(ev, gen.target, item, inner, sub)
            keep = True
            for cond in gen.ifs:
                from .evaluate import truth

                keep = keep and truth(ev.expr(cond, type(frame)(frame.func, inner, frame.owner,
                                                                 frame.self_value)), frame, node)
            if keep:
                loop(level + 1, inner)

    loop(0, dict(frame.env))
    return Seq(out, isinstance(node, ast.ListComp))


def _joined(ev, node, frame):
    parts = []
    for v in node.values:
        if isinstance(v, ast.FormattedValue):
            parts.append(format(static_value(ev.expr(v.value, frame), frame, node)))
        else:
            parts.append(v.value)
    return Static("".join(parts))


def _slice(ev, node, frame):
    def part(x):
        return None if x is None else static_value(ev.expr(x, frame), frame, node)
    return Static(slice(part(node.lower), part(node.upper), part(node.step)))


HANDLERS = {ast.Constant: _constant, ast.Name: _name, ast.BinOp: _binop, ast.UnaryOp: _unary,
            ast.Compare: _compare, ast.BoolOp: _boolop, ast.IfExp: _ifexp,
            ast.Attribute: _attribute, ast.Subscript: _subscript, ast.Tuple: _tuple,
            ast.List: _tuple, ast.Dict: _dict, ast.Call: _call, ast.GeneratorExp: _comprehension,
            ast.ListComp: _comprehension, ast.JoinedStr: _joined, ast.Slice: _slice}
