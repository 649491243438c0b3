"""The model layer: vector algebra, geometry, contact models, system and state.

Imports flow one way: ``laws`` -> ``model`` -> ``scenes`` -> ``integrators``
-> ``escape`` / ``api`` / ``cli``. Nothing here imports a concrete law.
"""

from .contact import ContactBuildError, ContactForces, ContactMode, ContactModel
from .system import Body, Contact, Evaluation, State, System
from .vectors import PLANAR, SPATIAL, Space, space

__all__ = ["Body", "Contact", "ContactBuildError", "ContactForces", "ContactMode",
           "ContactModel", "Evaluation", "PLANAR", "SPATIAL", "Space", "State", "System",
           "space"]
