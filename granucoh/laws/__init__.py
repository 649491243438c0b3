"""Contact, cohesion and rolling-resistance laws."""

from .base import (
    AdditiveCohesionLaw,
    CohesionLaw,
    ConstraintRollingResistance,
    ContactLaw,
    Law,
    Option,
    Parameter,
    RollingResistance,
    SpringRollingResistance,
    hertz_force,
    hertz_potential,
)
from .hertz_mindlin import HertzMindlin
from .jkr import Jkr
from .none import NoCohesion
from .rolling import ConstantDirectionalTorque, NoRollingResistance
from .sjkr import Sjkr
from .vdw import Vdw

__all__ = [
    "AdditiveCohesionLaw",
    "CohesionLaw",
    "ConstantDirectionalTorque",
    "ConstraintRollingResistance",
    "ContactLaw",
    "HertzMindlin",
    "Jkr",
    "Law",
    "NoCohesion",
    "NoRollingResistance",
    "Option",
    "Parameter",
    "RollingResistance",
    "Sjkr",
    "SpringRollingResistance",
    "Vdw",
    "hertz_force",
    "hertz_potential",
]
