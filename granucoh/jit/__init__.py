"""Compiling the engine's and the laws' own code: one source of physics for every path.

The NumPy path runs the laws (:mod:`granucoh.laws`), the slots (:mod:`granucoh.laws.slots`),
the contact model and the geometry (:mod:`granucoh.model`) on batch arrays. The compiled
path runs *the same methods*: :mod:`granucoh.jit.evaluate` evaluates them once for a model,
deciding everything its structure fixes (which law fills a slot, an option, a flag) and
emitting the arithmetic on run-time numbers as flat Python, which :mod:`granucoh.jit.kernels`
wraps into a numba kernel (fixed step: a member from start to its stop rule; event-driven:
the right-hand side) and :mod:`granucoh.jit.cache` compiles once per install. There are no
law codes and no second copy of a law's, a slot's or the geometry's formula (the templates
hold velocity Verlet's kick-drift-kick and the driver's stop rule, as the NumPy
integrators do, and nothing of a law): a plugin law written to the kernel subset is
compiled exactly like a built-in one, and one that is not runs on NumPy.

Modules: :mod:`~granucoh.jit.values` (what the evaluator works with),
:mod:`~granucoh.jit.evaluate`, :mod:`~granucoh.jit.expressions`,
:mod:`~granucoh.jit.statements`, :mod:`~granucoh.jit.calls`, :mod:`~granucoh.jit.lower`
(NumPy, math and builtins), :mod:`~granucoh.jit.kernels` (the templates),
:mod:`~granucoh.jit.cache` and :mod:`~granucoh.jit.shared` (the constraint solve compiled
as it is).
"""

from .values import NotCompilable

__all__ = ["NotCompilable"]
