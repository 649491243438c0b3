"""Calls in the kernel subset: computed now where every argument is known, else inlined.

A call whose arguments (``self`` included) are all static — ``self.cohesion.pull_off_force
(self.pair)``, ``self.equilibrium_overlap(pair)`` — is made now, in Python, with NumPy's
own semantics; a number it returns becomes a parameter whose path repeats the call for
another model. Any other call of a method or plain function is inlined: its body is
evaluated with the argument values. NumPy, ``math`` and the builtins are lowered
(:mod:`granucoh.jit.lower`).
"""

from __future__ import annotations

import types

from . import lower
from .expressions import static_value
from .values import NotCompilable, Path, Record, Seq, Static

__all__ = ["call"]


def call(ev, callee, args, kwargs, frame, node):
    if not isinstance(callee, Static):
        raise NotCompilable(f"{frame.where(node)}: calls {callee!r}")
    value = callee.value
    if isinstance(value, tuple) and value and value[0] == "dict-method":
        return _dict_method(value[1], value[2], args, frame, node)
    if isinstance(value, tuple) and value and value[0] == "record-method":
        _, func, record, klass = value
        return ev.call_function(func, [record, *args], kwargs, self_value=record, owner=klass)
    if isinstance(value, tuple) and value and value[0] == "list-append":
        value[1].items.append(args[0])
        return Static(None)
    if value is super and not args:
        return _super(frame, node)
    handler = lower.handler(value)
    if handler is not None:
        return handler(ev, args, kwargs, frame, node)
    if isinstance(value, types.MethodType):
        owner = value.__self__
        self_value = _self_of(callee, owner)
        return _function(ev, value.__func__, callee, [self_value, *args], kwargs, frame, node,
                         owner=_defining_class(value))
    if isinstance(value, types.FunctionType):
        return _function(ev, value, callee, args, kwargs, frame, node)
    if isinstance(value, type):
        return _construct(ev, callee, args, kwargs, frame, node)
    raise NotCompilable(f"{frame.where(node)}: calls {value!r}")


def _self_of(callee: Static, owner):
    """The ``self`` of a bound method: its path is the callee's without the last step."""
    path = callee.path
    if path is not None and path.steps[-1][0] == "attr":
        path = Path(path.steps[:-1])
    else:
        path = None
    return Static(owner, path)


def _defining_class(method):
    """The class whose __dict__ holds the method's function (``super()`` starts after it)."""
    func, obj = method.__func__, method.__self__
    for klass in (obj if isinstance(obj, type) else type(obj)).__mro__:
        member = klass.__dict__.get(func.__name__)
        if getattr(member, "__func__", member) is func:
            return klass
    return None


def _super(frame, node):
    if frame.owner is None or frame.self_value is None:
        raise NotCompilable(f"{frame.where(node)}: super() outside a method")
    self_value = frame.self_value
    if isinstance(self_value, Record):
        return Static(("record-super", frame.owner, self_value))
    path = self_value.path.super_(frame.owner) if self_value.path is not None else None
    return Static(super(frame.owner, self_value.value), path)


def _static(values) -> bool:
    for v in values:
        if isinstance(v, Seq):
            if v.mutable or not _static(v.items):
                return False
        elif not isinstance(v, Static):
            return False
    return True


def _arg_path(value):
    if isinstance(value, Static):
        return value.path if value.path is not None else ("const", value.value)
    return ("const", static_value(value, None, None))  # a static tuple


def _depends(values) -> bool:
    """True if any static value (or callee) came from the model (has a path)."""
    for v in values:
        if isinstance(v, Static) and v.path is not None:
            return True
        if isinstance(v, Seq) and _depends(v.items):
            return True
    return False


def _function(ev, func, callee, args, kwargs, frame, node, owner=None):
    """A method or plain function: computed now if every argument is known, else inlined."""
    if _static(args) and _static(kwargs.values()):
        return _now(ev, callee, args, kwargs, frame, node)
    self_value = args[0] if owner is not None else None
    return ev.call_function(func, args, kwargs, self_value=self_value, owner=owner)


def _now(ev, callee, args, kwargs, frame, node):
    """Call with static arguments, in Python; the result classified (a number of the model
    becomes a parameter whose path repeats the call)."""
    if isinstance(callee.value, types.MethodType):
        args = args[1:]  # the bound method carries its self
    plain = [static_value(a, frame, node) for a in args]
    named = {k: static_value(v, frame, node) for k, v in kwargs.items()}
    try:
        result = callee.value(*plain, **named)
    except Exception as exc:  # the code fails in Python too: say where
        raise NotCompilable(f"{frame.where(node)}: {type(exc).__name__}: {exc}") from None
    if not (_depends([callee]) or _depends(args) or _depends(kwargs.values())):
        return ev.classify(result, None)
    base = callee.path if callee.path is not None else Path.const(callee.value)
    path = base.call(tuple(_arg_path(a) for a in args),
                     tuple((k, _arg_path(v)) for k, v in sorted(kwargs.items())))
    return ev.classify(result, path)


def _construct(ev, callee, args, kwargs, frame, node):
    """A class called: made now if every argument is known, else a record of its fields."""
    cls = callee.value
    if _static(args) and _static(kwargs.values()):
        return _now(ev, callee, args, kwargs, frame, node)
    init = cls.__dict__.get("__init__") or next(
        (k.__dict__["__init__"] for k in cls.__mro__ if "__init__" in k.__dict__), None)
    if not isinstance(init, types.FunctionType):
        raise NotCompilable(f"{frame.where(node)}: makes a {cls.__name__} from run-time values")
    record = Record(cls)
    ev.call_function(init, [record, *args], kwargs, self_value=record, owner=cls)
    return record


def _dict_method(name, record, args, frame, node):
    fields = record.fields
    if name == "get":
        key = static_value(args[0], frame, node)
        return fields.get(key, args[1] if len(args) > 1 else Static(None))
    if name == "items":
        return Seq(Seq([Static(k), v]) for k, v in fields.items())
    if name == "keys":
        return Seq(Static(k) for k in fields)
    return Seq(fields.values())
