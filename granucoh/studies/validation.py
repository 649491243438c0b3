"""Published benchmarks and independent references that the sphere scene is checked against.

* **Thornton & Ning (1998)**, Powder Technol. 99:154–162: a JKR sphere striking a wall
  sticks below the velocity at which its kinetic energy just pays the work to pull the
  contact from zero overlap to its break. :func:`jkr_sticking_velocity` computes that work by
  quadrature of JKR's parametric force–overlap curve (Johnson 1985, Sec. 5.5), independently
  of granucoh's JKR law, at point C (their case) or at the force minimum (LAMMPS' ``jkr``);
  with point C it recovers their ½ m v_s² = 7.0922 (Γ⁵R⁴/E*²)^(1/3). Above it an elastic
  sphere rebounds at :func:`jkr_rebound_coefficient`.
* **Chung & Ooi (2011)**, Granular Matter 13:643–656, Test No. 4: an alumina sphere at
  3.9 m/s striking a rigid plane at incident angles from 5° to 85°. :data:`CHUNG_OOI_ET` and
  :data:`CHUNG_OOI_SPIN` are their published curves, digitised from the paper's figures as the
  Kratos DEM test suite distributes them (``DEMApplication/tests/test_examples/
  basic_benchmarks/paper_data/benchmark4_graph1.dat`` and ``_graph2.dat``);
  :func:`chung_ooi_rebound` runs the sphere scene on the test.

``tests/test_validation.py`` holds the comparisons; ``granucoh figure validation`` draws them
(``docs/validation.md``).
"""

from __future__ import annotations

import math

import attrs
import numpy as np

from ..core.materials import Material, Particle, Wall

__all__ = ["jkr_sticking_velocity", "jkr_rebound_coefficient", "CHUNG_OOI_MATERIAL",
           "CHUNG_OOI_RADIUS", "CHUNG_OOI_SPEED", "CHUNG_OOI_ET", "CHUNG_OOI_SPIN",
           "chung_ooi_rebound"]


def jkr_sticking_velocity(radius: float, mass: float, effective_modulus: float,
                          surface_energy: float, break_at: str = "max_separation"):
    """(v_s in m/s, the energy constant c of ½ m v_s² = c (Γ⁵R⁴/E*²)^(1/3)) of a JKR sphere
    of ``radius`` and ``mass`` on a wall (R* = radius), E* ``effective_modulus``, surface
    energy gamma per surface (Γ = 2 gamma).

    The sphere, bonded from the touch, comes back to zero overlap at its impact speed (the
    bonded branch is conservative) and must then climb to the break against the attraction:
    ½ m v_s² = -∫ F dδ from δ = 0 to the break, with δ(a) = a²/R - sqrt(2 π Γ a / E*) and
    F(a) = 4 E* a³ / (3 R) - sqrt(8 π Γ E* a³) (Johnson 1985, Eqs. 5.39–5.40); the break at
    point C, dδ/da = 0, or at the force minimum, dF/da = 0.
    """
    from scipy.integrate import quad

    if break_at not in ("max_separation", "pull_off_force"):
        raise ValueError(f"break_at must be 'max_separation' or 'pull_off_force', got "
                         f"{break_at!r}")
    r, e, work = float(radius), float(effective_modulus), 2.0 * float(surface_energy)

    def force(a):
        return 4.0 * e * a**3 / (3.0 * r) - math.sqrt(8.0 * math.pi * work * e * a**3)

    def slope(a):  # d(delta)/da
        return 2.0 * a / r - 0.5 * math.sqrt(2.0 * math.pi * work / (e * a))

    touch = (2.0 * math.pi * work * r**2 / e) ** (1.0 / 3.0)  # delta = 0
    factor = 1.0 / 8.0 if break_at == "max_separation" else 9.0 / 8.0
    end = (factor * math.pi * work * r**2 / e) ** (1.0 / 3.0)
    needed = quad(lambda a: -force(a) * slope(a), end, touch, epsabs=0.0, epsrel=1e-12)[0]
    return math.sqrt(2.0 * needed / mass), needed / (work**5 * r**4 / e**2) ** (1.0 / 3.0)


def jkr_rebound_coefficient(v0, sticking_velocity):
    """e_n = sqrt(1 - (v_s / v0)²) of an elastic JKR sphere above its sticking velocity: the
    rebound keeps the impact energy less the work to break the contact (0 below v_s)."""
    ratio = np.asarray(sticking_velocity, dtype=float) / np.asarray(v0, dtype=float)
    return np.sqrt(np.clip(1.0 - ratio**2, 0.0, None))


#: Chung & Ooi's Test 4 sphere: alumina, R = 2.5 mm, on a rigid plane of the same friction.
CHUNG_OOI_MATERIAL = Material(density=4000.0, youngs_modulus=3.8e11, poisson_ratio=0.23,
                              restitution=0.98, static_friction=0.092, rolling_friction=0.0)
CHUNG_OOI_RADIUS = 2.5e-3
CHUNG_OOI_SPEED = 3.9
#: (incident angle from the normal, deg; tangential restitution v_t' / v_t), published.
CHUNG_OOI_ET = ((5.168, 0.9481), (10.158, 0.6870), (14.990, 0.6244), (20.059, 0.6161),
                (25.050, 0.6343), (30.119, 0.6837), (35.030, 0.7372), (40.020, 0.7809),
                (50.0, 0.8451), (59.980, 0.8929), (69.960, 0.9316), (80.020, 0.9662),
                (85.010, 0.9827))
#: (incident angle, deg; the rebound's spin |omega'|, rad/s), published.
CHUNG_OOI_SPIN = ((4.951, 19.27), (10.079, 213.00), (14.970, 377.83), (19.941, 510.55),
                  (24.911, 599.39), (29.961, 616.51), (34.931, 582.26), (39.980, 544.80),
                  (50.0, 457.03), (60.020, 357.49), (69.961, 246.18), (80.059, 126.30),
                  (85.030, 63.15))


def chung_ooi_rebound(angles_deg, integrator=None):
    """(v_x', v_z', omega') after the rebound of Chung & Ooi's Test 4 at incident angles
    ``angles_deg`` (one batched run of the sphere scene, no cohesion or rolling resistance;
    default a fixed step of 3e-8 s, about 200 steps a contact)."""
    from ..integrators import FixedStep
    from ..laws import NoCohesion, NoRollingResistance
    from ..scene import Scene

    sphere = Particle(CHUNG_OOI_RADIUS, CHUNG_OOI_MATERIAL)
    rigid = Wall(attrs.evolve(CHUNG_OOI_MATERIAL, youngs_modulus=math.inf))
    scene = Scene("sphere", NoCohesion(), v0=CHUNG_OOI_SPEED,
                  alpha=np.radians(np.asarray(angles_deg, dtype=float)), api=sphere,
                  wall=rigid, rolling=NoRollingResistance())
    run = (integrator or FixedStep(dt=3e-8, record_every=50)).run(scene.model(), record=True)
    if not np.all(run.reason == "detached"):
        raise RuntimeError("a Chung & Ooi impact did not end in a rebound; reasons: "
                           f"{sorted(set(np.asarray(run.reason).ravel().tolist()))}")
    tr = run.trajectory  # the last sample is the rebound: the contact has just ended
    return tr.vx[-1, ..., 0], tr.vz[-1, ..., 0], tr.omega[-1, ..., 0]
