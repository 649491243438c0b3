"""Abstract law classes: the contract every built-in and plugin law fulfils.

A contact in granucoh has three slots, as in LAMMPS GRANULAR and LIGGGHTS:

* a :class:`ContactLaw` (elastic normal force, damping, tangential force with
  its Coulomb cap),
* a :class:`CohesionLaw` (the attraction; either *added* to the contact law's
  Hertz repulsion, like SJKR and VDW, or *replacing* it, like JKR — the class
  says which through :attr:`CohesionLaw.replaces_elastic`),
* a :class:`RollingResistance` (a torque opposing relative rolling).

Laws are frozen attrs classes holding only their own coefficients; the
geometry and materials come in as a :class:`~granucoh.materials.Pair`. All
methods accept NumPy arrays and broadcast.

Sign convention, stated once: a normal force > 0 is repulsive; overlap
``delta > 0`` means the undeformed spheres interpenetrate, and the surface
gap is ``z = -delta``.
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar

import attrs
import numpy as np

from ..materials import Pair

__all__ = [
    "Parameter",
    "Law",
    "ContactLaw",
    "CohesionLaw",
    "AdditiveCohesionLaw",
    "RollingResistance",
    "hertz_force",
    "hertz_potential",
    "KINDS",
]

KINDS = ("contact", "cohesion", "rolling")


@attrs.frozen
class Parameter:
    """Metadata of one law coefficient: its attribute name, SI unit and meaning."""

    name: str
    unit: str
    description: str


class Law(abc.ABC):
    """Common base: a registered law has a kind, a unique name and parameters.

    Class attributes a subclass sets:

    ``kind``
        ``"contact"``, ``"cohesion"`` or ``"rolling"`` (set by the three bases).
    ``name``
        The name it is looked up by (``granucoh.get_law(kind, name)``).
    ``parameters``
        A tuple of :class:`Parameter`, one per coefficient attribute.
    """

    kind: ClassVar[str]
    name: ClassVar[str]
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def parameter_values(self) -> dict[str, Any]:
        """The law's coefficients as ``{name: value}`` (SI units)."""
        return {p.name: getattr(self, p.name) for p in self.parameters}

    @classmethod
    def describe(cls) -> dict[str, Any]:
        """Kind, name, documentation line and parameters with units."""
        doc = (cls.__doc__ or "").strip().splitlines()
        return {
            "kind": cls.kind,
            "name": cls.name,
            "summary": doc[0] if doc else "",
            "parameters": [attrs.asdict(p) for p in cls.parameters],
        }


# --- Hertz, shared by the contact law and the additive cohesion laws ---------
def hertz_force(overlap, effective_radius, effective_modulus):
    """Hertz repulsion 4/3 E* sqrt(R*) delta^1.5 for delta > 0, else 0 (N). Eq. 4."""
    d = np.maximum(overlap, 0.0)
    return 4.0 / 3.0 * effective_modulus * np.sqrt(effective_radius * d) * d


def hertz_potential(overlap, effective_radius, effective_modulus):
    """Elastic energy 8/15 E* sqrt(R*) delta^2.5 of the Hertz contact (J). Eqs. A19, A36."""
    d = np.maximum(overlap, 0.0)
    return 8.0 / 15.0 * effective_modulus * np.sqrt(effective_radius) * d**2.5


class ContactLaw(Law):
    """Elastic–dissipative contact: normal repulsion, damping and tangential force."""

    kind: ClassVar[str] = "contact"

    @abc.abstractmethod
    def elastic_normal_force(self, overlap, pair: Pair):
        """Conservative normal repulsion (N) at ``overlap`` (m); 0 out of contact."""

    @abc.abstractmethod
    def elastic_potential(self, overlap, pair: Pair):
        """Stored elastic energy (J) of the normal repulsion at ``overlap``."""

    @abc.abstractmethod
    def normal_damping_coefficient(self, overlap, pair: Pair, restitution):
        """Viscous coefficient c_n (kg/s): damping force = c_n * d(overlap)/dt."""

    @abc.abstractmethod
    def normal_stiffness(self, overlap, pair: Pair):
        """Tangent normal stiffness dF/d(delta) (N/m), for time-step limits."""

    @abc.abstractmethod
    def tangential_stiffness(self, overlap, pair: Pair):
        """Tangential spring stiffness S_t (N/m)."""

    @abc.abstractmethod
    def tangential_damping_coefficient(self, overlap, pair: Pair, restitution):
        """Viscous coefficient c_t (kg/s) of the tangential dashpot."""

    @abc.abstractmethod
    def tangential_force(self, overlap, spring, sliding_velocity, pair: Pair,
                         restitution, friction, cap_force):
        """Tangential force and the (possibly rescaled) spring displacement.

        Parameters
        ----------
        overlap : array (m)
        spring : array (m), tangential spring displacement; vector components
            on the last axis, or a scalar per contact in a planar scene.
        sliding_velocity : array like ``spring`` (m/s), tangential relative
            velocity of the contact point.
        restitution, friction : arrays (-), the pair's e and mu_s.
        cap_force : array (N), the normal force the Coulomb cap uses.

        Returns
        -------
        force, spring, sliding : arrays
            The force on the first body, the spring after the Coulomb cap
            and a boolean array, True where the contact slides.
        """


class CohesionLaw(Law):
    """Attraction between two surfaces. The numbered contract a law fulfils:

    1. ``replaces_elastic`` (class attribute): ``False`` if the law's
       attraction is added to the contact law's Hertz repulsion (SJKR, VDW),
       ``True`` if :meth:`normal_force` already contains the elastic part and
       the contact law's repulsion must not be added again (JKR).
    2. :meth:`normal_force` — the whole conservative normal force
       (elastic + cohesive, N, repulsive > 0) against overlap (m), vectorised.
       Zero below :meth:`break_overlap` (and, for laws with hysteresis, for
       negative overlap when the pair is not bonded).
    3. :meth:`potential_energy` — V(delta) = integral of :meth:`normal_force`
       from :meth:`break_overlap` to delta (J), so that V' = F.
    4. :meth:`cohesion_energy` — the closed-form work to take the pair from
       :meth:`equilibrium_overlap` to breaking, equal to
       ``-potential_energy(equilibrium_overlap)`` (Eqs. 26–28 = A19, A32, A37).
    5. :meth:`equilibrium_overlap` — where :meth:`normal_force` is zero.
    6. :meth:`break_overlap` — the overlap (<= 0) at which the contact breaks.
    7. :meth:`reference_force` — the force a Bond number sets (F_E of Eq. 14).
       :meth:`from_bond` builds the law from a Bond number (Eqs. 13–15, A38–A47).
    8. :meth:`pull_off_force` — the largest attraction along the bonded branch.
    9. ``has_hysteresis`` — ``True`` if the contact forms at zero overlap but
       breaks at a negative one (JKR); the integrators then carry a per-contact
       "bonded" flag.
    10. :meth:`is_null` — True if the law exerts no force at all (a zero
        coefficient); such a law is not evaluated by the integrators.

    ``granucoh.testing`` checks each of these against the others numerically.
    """

    kind: ClassVar[str] = "cohesion"
    replaces_elastic: ClassVar[bool] = False
    has_hysteresis: ClassVar[bool] = False

    @abc.abstractmethod
    def normal_force(self, overlap, pair: Pair, bonded=True):
        """Net conservative normal force (N), repulsive > 0."""

    @abc.abstractmethod
    def potential_energy(self, overlap, pair: Pair):
        """V(delta) with V(break_overlap) = 0 and dV/d(delta) = normal_force (J)."""

    @abc.abstractmethod
    def cohesion_energy(self, pair: Pair):
        """Work to break the contact from the equilibrium overlap (J)."""

    @abc.abstractmethod
    def equilibrium_overlap(self, pair: Pair):
        """Overlap (m) at which the net normal force vanishes."""

    @abc.abstractmethod
    def break_overlap(self, pair: Pair):
        """Overlap (m, <= 0) below which the contact is broken."""

    @abc.abstractmethod
    def reference_force(self, pair: Pair):
        """The adhesion force F_E (N) that the Bond number sets for this law."""

    @abc.abstractmethod
    def pull_off_force(self, pair: Pair):
        """Largest attraction (N, > 0) along the bonded branch."""

    @classmethod
    @abc.abstractmethod
    def from_bond(cls, bond, pair: Pair, **options) -> CohesionLaw:
        """The law whose reference force is ``bond`` times the lighter body's weight."""

    def is_null(self) -> bool:
        """True if every coefficient is zero (the law exerts no force)."""
        return all(np.all(np.asarray(v) == 0) for v in self.parameter_values().values())

    def discontinuities(self, pair: Pair) -> tuple:
        """Overlaps (m) at which :meth:`normal_force` jumps on the bonded branch."""
        return ()

    def kinks(self, pair: Pair) -> tuple:
        """Overlaps (m) where :meth:`normal_force` is continuous but not smooth."""
        return (0.0,)

    def options(self) -> dict[str, Any]:
        """Non-coefficient settings of the law (e.g. JKR's break point)."""
        return {}


class AdditiveCohesionLaw(CohesionLaw):
    """A cohesion law whose attraction adds to the Hertz repulsion (SJKR, VDW, DMT).

    Subclasses give :meth:`cohesive_force` (the attraction, N, >= 0) and
    :meth:`cohesive_potential` (its work from the break point, J, <= 0).
    """

    replaces_elastic: ClassVar[bool] = False

    @abc.abstractmethod
    def cohesive_force(self, overlap, pair: Pair):
        """Attraction magnitude (N, >= 0) at ``overlap``."""

    @abc.abstractmethod
    def cohesive_potential(self, overlap, pair: Pair):
        """-(integral of cohesive_force from break_overlap to overlap) (J)."""

    def normal_force(self, overlap, pair: Pair, bonded=True):
        return hertz_force(overlap, pair.effective_radius, pair.effective_modulus) - (
            self.cohesive_force(overlap, pair)
        )

    def potential_energy(self, overlap, pair: Pair):
        return hertz_potential(
            overlap, pair.effective_radius, pair.effective_modulus
        ) + self.cohesive_potential(overlap, pair)


class RollingResistance(Law):
    """A torque opposing the relative rotation of two bodies in contact.

    Two shapes of law:

    * *direct* laws (``has_history = False``, e.g. CDT) give :meth:`torque` from
      the current state;
    * *spring-type* laws (``has_history = True``, e.g. EPSD, Ai et al. 2011) are
      an elastic–plastic rolling spring with a dashpot. They give
      :meth:`rolling_stiffness`, :meth:`mobilisation_limit` and
      :meth:`damping_coefficient`; the integrators carry the spring torque M_k
      per contact (dM_k = -k_r d(theta_rel)), cap it at the full-mobilisation
      limit M_m (plastic rolling), and add the dashpot -C_r omega_rel except at
      full mobilisation (as LIGGGHTS ``epsd``).
    """

    kind: ClassVar[str] = "rolling"
    has_history: ClassVar[bool] = False

    def rolling_stiffness(self, normal_stiffness, pair: Pair, rolling_friction):
        """k_r (N m/rad) of a spring-type law, from the normal contact stiffness (N/m)."""
        raise NotImplementedError(f"rolling law {self.name!r} has no rolling spring")

    def mobilisation_limit(self, normal_force, pair: Pair, rolling_friction):
        """Full-mobilisation torque M_m (N m) of a spring-type law."""
        raise NotImplementedError(f"rolling law {self.name!r} has no rolling spring")

    def damping_coefficient(self, rolling_stiffness, rolling_inertia):
        """Dashpot C_r (N m s) of a spring-type law from k_r and the rolling inertia (kg m^2)."""
        raise NotImplementedError(f"rolling law {self.name!r} has no rolling spring")

    @abc.abstractmethod
    def torque(self, relative_angular_velocity, normal_force, pair: Pair, rolling_friction):
        """Rolling-resistance torque on the first body (N m).

        ``relative_angular_velocity`` is omega_1 - omega_2 (rad/s): vector
        components on the last axis (3-D) or one signed component per contact
        (planar scenes, ``planar=True`` in the scene).
        """

    def is_null(self) -> bool:
        return False
