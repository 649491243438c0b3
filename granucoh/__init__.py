"""granucoh: API detachment from carrier particles in dry powder inhalers.

DEM laws (Hertz–Mindlin contact; SJKR, JKR, VDW cohesion; CDT rolling
resistance), cohesion parameters from the Bond number, and the analytical
escape-velocity model of "Modelling Deaggregation Due to Normal
Carrier–Wall Collision in Dry Powder Inhalers". SI units throughout.
"""

from . import analytic, converters
from .analytic import (
    critical_angle,
    equatorial_escape_velocity,
    escape_velocity,
    south_pole_escape_velocity,
    uncovered_fraction,
)
from .api import (
    analytic_escape,
    cohesion_law,
    cohesion_parameters,
    law_catalogue,
    paper_pair,
    version,
)
from .bond import bond_number, reference_force
from .laws import (
    CohesionLaw,
    ConstantDirectionalTorque,
    ContactLaw,
    HertzMindlin,
    Jkr,
    NoRollingResistance,
    RollingResistance,
    Sjkr,
    Vdw,
)
from .materials import STANDARD_GRAVITY, Material, Pair, Particle, Wall
from .plugins import available_laws, get_law, hookimpl, reset_registry

__version__ = version()

__all__ = [
    "CohesionLaw",
    "ConstantDirectionalTorque",
    "ContactLaw",
    "HertzMindlin",
    "Jkr",
    "Material",
    "NoRollingResistance",
    "Pair",
    "Particle",
    "RollingResistance",
    "STANDARD_GRAVITY",
    "Sjkr",
    "Vdw",
    "Wall",
    "analytic",
    "analytic_escape",
    "available_laws",
    "bond_number",
    "cohesion_law",
    "cohesion_parameters",
    "converters",
    "critical_angle",
    "equatorial_escape_velocity",
    "escape_velocity",
    "get_law",
    "hookimpl",
    "law_catalogue",
    "paper_pair",
    "reference_force",
    "reset_registry",
    "south_pole_escape_velocity",
    "uncovered_fraction",
    "version",
]
