"""Named convention sets: what differs between the paper, LAMMPS and LIGGGHTS, switched at once.

The same law name means different things in different codes. A
:class:`Conventions` object names every such choice; ``"paper"`` (the
default), ``"lammps"`` and ``"liggghts"`` are the sets that reproduce each
code, checked against its own formulas (``tests/test_conventions.py``; the
table with the codes' sources is in docs/laws.md):

``jkr_break``
    Where a JKR contact breaks: ``"max_separation"`` (point C, the paper, A31)
    or ``"pull_off_force"`` (the force minimum: LAMMPS ``pulloff_distance``).
``cap_force``
    The normal force of the Coulomb cap mu_s |F| (Hertz–Mindlin's
    ``cap_force``): ``"paper"``, |F_elastic + F_damping| of the contact law
    alone (Eq. 4 without cohesion) with an additive cohesion law and Thornton &
    Yin's |F_JKR + 2 F_P| under JKR (which the paper's DEM does not use);
    ``"contact"``, Eq. 4 under every law (LIGGGHTS with ``tangential_reduce
    off``, its default; LIGGGHTS has no JKR); or ``"pulloff_shifted"``
    |F_net + 2 F_pulloff| for a cohesive normal law (LAMMPS ``Fncrit`` of
    JKR/DMT: the elastic force without damping) and |F_elastic + F_damping|
    otherwise (LAMMPS ``Fntot``).
``rolling_force``
    The normal force of the CDT torque mu_r R* |F|: ``"cap"``, the same as the
    Coulomb cap (the paper's Eq. 6 with Eq. 4's F_n; LAMMPS rolling uses
    ``Fncrit`` too), or ``"elastic"``, the contact law's elastic force without
    damping (LIGGGHTS ``rolling_friction cdt``: k_n delta_n).
``sjkr_area``
    The contact area of SJKR (Eq. 10): ``"hertz"`` pi R* delta (the paper;
    LIGGGHTS ``cohesion sjkr2`` with k/4) or ``"lens"``, the circle where the
    undeformed spheres intersect (LIGGGHTS ``cohesion sjkr``, ~2 pi R* delta,
    equal to the paper's with k/2 only to first order in delta / R*).
``contact_radius``
    The contact radius a of the tangential stiffness 8 G* a and of the
    damping: ``"law"``, the normal law's own (Hertz sqrt(R* delta); JKR's a,
    which stays finite in tension, so a bonded JKR contact keeps its friction)
    in every set, or ``"hertz"`` sqrt(R* delta) even under JKR (no friction in
    tension: kept for comparison only).

A bonded JKR contact keeps its tangential spring and Coulomb friction in
tension in every set (LAMMPS does; the contrary is a physics defect, not a
convention). Conventions set the *defaults* of laws built by name
(``Scene.paper``, the command line); a law object you construct keeps its own
options.
"""

from __future__ import annotations

import attrs

from . import _validate as v

__all__ = ["Conventions", "SETS", "PAPER", "get"]


@attrs.frozen
class Conventions:
    """One choice for every item that differs between codes (see the module notes)."""

    name: str = attrs.field(default="paper")
    jkr_break: str = attrs.field(default="max_separation",
                                 validator=v.one_of("max_separation", "pull_off_force"))
    cap_force: str = attrs.field(default="paper",
                                 validator=v.one_of("paper", "contact", "net",
                                                    "pulloff_shifted"))
    rolling_force: str = attrs.field(default="cap", validator=v.one_of("cap", "elastic"))
    sjkr_area: str = attrs.field(default="hertz", validator=v.one_of("hertz", "lens"))
    contact_radius: str = attrs.field(default="law", validator=v.one_of("law", "hertz"))

    def as_dict(self) -> dict:
        return attrs.asdict(self)


PAPER = Conventions()
SETS = {
    "paper": PAPER,
    "lammps": Conventions("lammps", jkr_break="pull_off_force", cap_force="pulloff_shifted"),
    "liggghts": Conventions("liggghts", cap_force="contact", rolling_force="elastic",
                            sjkr_area="lens"),
}


def get(conventions) -> Conventions:
    """A Conventions object from a name of :data:`SETS` or a Conventions."""
    if isinstance(conventions, Conventions):
        return conventions
    if not isinstance(conventions, str) or conventions not in SETS:
        raise ValueError(f"conventions must be one of {', '.join(map(repr, SETS))}, "
                         f"got {conventions!r}")
    return SETS[conventions]
