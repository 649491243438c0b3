"""Values kept per live object: the caches of a search's repeated work (its models, prepared
runs, stability reports, kernels and parameter tables), keyed by an object's identity."""

from __future__ import annotations

import weakref
from typing import Any

__all__ = ["ByIdentity"]


class ByIdentity:
    """Values kept per live object and a further key, found again only for that very object
    (never for a later one that reuses its ``id``); emptied once it holds more than ``size``.
    The objects are held weakly: a cache does not keep them alive."""

    def __init__(self, size: int):
        self.size, self._entries = size, {}

    def get(self, obj, key: Any = (), default: Any = None) -> Any:
        entry = self._entries.get((id(obj), key))
        return entry[1] if entry is not None and entry[0]() is obj else default

    def put(self, obj, key: Any, value: Any) -> Any:
        """Keep ``value`` for ``obj`` and ``key``; returns it."""
        if len(self._entries) > self.size:
            self._entries.clear()
        self._entries[(id(obj), key)] = (weakref.ref(obj), value)
        return value

    def values_of(self, obj) -> list:
        """Every value kept for ``obj``, in the order they were kept."""
        return [value for (ident, _), (ref, value) in self._entries.items()
                if ident == id(obj) and ref() is obj]
