"""Velocity Verlet: one step over the whole batch (LAMMPS/LIGGGHTS order).

Half kick v += a dt/2; drift x += v dt; forces at the new positions with the
half-step velocities, every law's history advanced by the step (the
tangential spring by v_t dt, rescaled on slip; the JKR bond) inside
:meth:`~granucoh.model.system.System.assemble`; half kick v += a dt/2.
"""

from __future__ import annotations

from ..model.system import Evaluation, State, System

__all__ = ["step"]


def step(system: System, state: State, evaluation: Evaluation, dt: float,
         treatment: str = "stick") -> tuple[State, Evaluation]:
    """The state after one step of ``dt`` and the evaluation at it; nothing is changed in place."""
    half = 0.5 * dt
    velocity = state.velocity + half * evaluation.acc
    spin = state.spin + half * evaluation.alpha
    position = state.position + dt * velocity
    new = system.assemble(State(position, velocity, spin, state.history), dt, treatment)
    return State(position, velocity + half * new.acc, spin + half * new.alpha, new.history), new
