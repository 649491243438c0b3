"""Integrators over the same force evaluation: fixed-step Verlet and event-driven solve_ivp."""

from .event_driven import EventDriven
from .fixed_step import PAPER_TIME_STEP, FixedStep
from .result import STOP_REASONS, NumericalError, RunResult, Trajectory

__all__ = ["EventDriven", "FixedStep", "NumericalError", "PAPER_TIME_STEP", "RunResult", "STOP_REASONS",
           "Trajectory"]
