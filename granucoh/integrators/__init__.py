"""Integrators: steppers over the same force assembly, run by one driver.

``FixedStep`` (velocity Verlet, batched) and ``EventDriven`` (solve_ivp between
the laws' mode switches). Any object following the stepper contract of
:mod:`granucoh.integrators.base` can be passed where granucoh takes an
integrator; :data:`INTEGRATORS` maps the command-line names to the classes.
"""

from .base import Carry, Stepper
from .compiled import KERNELS
from .event_driven import EventDriven
from .fixed_step import PAPER_TIME_STEP, FixedStep
from .result import STOP_REASONS, NumericalError, RunResult, Trajectory

#: Command-line names of the integrators (``--integrator``).
INTEGRATORS = {"verlet": FixedStep, "ivp": EventDriven}

__all__ = ["Carry", "EventDriven", "FixedStep", "INTEGRATORS", "KERNELS", "NumericalError",
           "PAPER_TIME_STEP", "RunResult", "STOP_REASONS", "Stepper", "Trajectory"]
