"""The errors granucoh raises when a computation cannot give a trustworthy answer."""

from __future__ import annotations

__all__ = ["NumericalError"]


class NumericalError(RuntimeError):
    """The integration failed (non-finite state, divergence, no convergence); says when and why."""
