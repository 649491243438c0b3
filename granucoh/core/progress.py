"""Progress bars: tqdm on standard error, only when it is a terminal (and not turned off)."""

from __future__ import annotations

import contextlib
import sys

__all__ = ["bar", "closing", "steps"]


def bar(desc: str, unit: str, total: int | None = None, off: bool = False):
    """A tqdm bar on standard error, or None (``off``, or standard error not a terminal)."""
    if off or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(desc=desc, unit=unit, total=total, file=sys.stderr, dynamic_ncols=True,
                leave=False)


def closing(b):
    """The bar as its own context (tqdm closes itself on exit), or nothing."""
    return contextlib.nullcontext() if b is None else b


def steps(items, desc: str, unit: str, off: bool = False):
    """``items`` with a bar advancing per item (a plain iterator without one)."""
    items = list(items)
    b = bar(desc, unit, len(items), off)
    if b is None:
        yield from items
        return
    with b:
        for item in items:
            b.set_postfix_str(str(item)[:40])
            yield item
            b.update(1)
