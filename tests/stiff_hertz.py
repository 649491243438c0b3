"""A contact law as a plugin author writes it: Hertz–Mindlin with twice the elastic force.

Shared by the engine-slot tests (the stiffer contact must change the run) and the
plugin tests (registered through an entry point). Force, potential and stiffness are
doubled together, so it is a consistently stiffer material.
"""

from typing import ClassVar

import attrs

from granucoh.laws import HertzMindlin


@attrs.frozen
class StiffHertz(HertzMindlin):
    """Hertz–Mindlin with twice the elastic force."""

    name: ClassVar[str] = "stiff_hertz"

    def elastic_normal_force(self, overlap, pair, contact_radius=None):
        return 2.0 * super().elastic_normal_force(overlap, pair, contact_radius)

    def elastic_potential(self, overlap, pair, contact_radius=None):
        return 2.0 * super().elastic_potential(overlap, pair, contact_radius)

    def normal_stiffness(self, overlap, pair, contact_radius=None):
        return 2.0 * super().normal_stiffness(overlap, pair, contact_radius)
