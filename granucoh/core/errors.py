"""The errors granucoh raises when a computation cannot give a trustworthy answer."""

from __future__ import annotations

__all__ = ["NumericalError"]


class NumericalError(RuntimeError):
    """The integration failed (non-finite state, divergence, no convergence); says when and why.

    Examples
    --------
    >>> from granucoh import EventDriven, NumericalError, Scene
    >>> try:
    ...     EventDriven(max_segments=1).run(Scene.paper("wall", "sjkr", 500.0, v0=0.16).model())
    ... except NumericalError as exc:
    ...     print(str(exc)[:30])
    ivp run exceeded max_steps=1 a
    """
