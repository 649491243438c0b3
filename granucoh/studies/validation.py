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
* **Chung & Ooi (2011)**, Tests No. 5 (oblique impacts at a constant normal speed) and 6
  (impacts with backspin): their normalised curves, published DEM and (Test 5) the
  finite-element reference, from the same suite's ``benchmark5_graph1.dat``, ``_graph2.dat``,
  ``benchmark6_graph1.dat`` and ``_graph2.dat``; :func:`chung_ooi_test5` and
  :func:`chung_ooi_test6` run the sphere scene on them (:func:`sphere_rebound`).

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
           "chung_ooi_rebound", "sphere_scene", "sphere_rebound", "chung_ooi_test5",
           "chung_ooi_test6"]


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


def sphere_scene(material: Material, radius: float, v0, alpha=0.0, spin=(0.0, 0.0, 0.0),
                 contact=None):
    """The sphere scene of the Chung & Ooi tests: a sphere of ``material`` and ``radius`` at
    ``v0`` and incidence ``alpha`` (rad), spinning at ``spin`` (rad/s), on a rigid plane of
    the same friction; no cohesion or rolling resistance; ``contact`` a contact law other
    than Hertz–Mindlin."""
    from ..laws import HertzMindlin, NoCohesion, NoRollingResistance
    from ..scene import Scene

    rigid = Wall(attrs.evolve(material, youngs_modulus=math.inf))
    return Scene("sphere", NoCohesion(), v0=v0, alpha=alpha, api=Particle(radius, material),
                 wall=rigid, rolling=NoRollingResistance(), spin=spin,
                 contact=contact or HertzMindlin())


def _rebound(scene, integrator):
    """(v_x', v_z', omega') of ``scene``'s sphere after its rebound: the last recorded sample,
    the contact having just ended."""
    run = integrator.run(scene.model(), record=True)
    if not np.all(run.reason == "detached"):
        raise RuntimeError("a Chung & Ooi impact did not end in a rebound; reasons: "
                           f"{sorted(set(np.asarray(run.reason).ravel().tolist()))}")
    tr = run.trajectory
    return tr.vx[-1, ..., 0], tr.vz[-1, ..., 0], tr.omega[-1, ..., 0]


def chung_ooi_rebound(angles_deg, integrator=None):
    """(v_x', v_z', omega') after the rebound of Chung & Ooi's Test 4 at incident angles
    ``angles_deg`` (one batched run of the sphere scene, no cohesion or rolling resistance;
    default a fixed step of 3e-8 s, about 200 steps a contact)."""
    from ..integrators import FixedStep

    scene = sphere_scene(CHUNG_OOI_MATERIAL, CHUNG_OOI_RADIUS, CHUNG_OOI_SPEED,
                         np.radians(np.asarray(angles_deg, dtype=float)))
    return _rebound(scene, integrator or FixedStep(dt=3e-8, record_every=50))


# --- Chung & Ooi's Tests 5 and 6: the partial-slip range, against their published curves ---
#
# Both are normalised (Maw, Barber & Fawcett 1976): for an elastic Hertz–Mindlin contact the
# curves depend on the sphere's Poisson ratio (through the ratio of tangential to normal
# stiffness, 2(1 − ν)/(2 − ν) on a rigid plane), the friction and the restitution only, not on
# the radius, the density, E or the normal speed — so only those enter below. The radii and
# speeds are the Kratos suite's (``benchmark5DEM.mdpa``, ``benchmark6DEM.mdpa``).

#: Test 5's spheres: steel (ν 0.30) and polyethylene (ν 0.40), μ = 0.3, elastic (e = 1);
#: E and density: steel's as Kratos gives them, polyethylene's typical values (they do not
#: enter the normalised curves).
CHUNG_OOI_T5_MATERIALS = {
    "steel": Material(density=7850.0, youngs_modulus=2.08e11, poisson_ratio=0.30,
                      restitution=1.0, static_friction=0.3, rolling_friction=0.0),
    "polyethylene": Material(density=1400.0, youngs_modulus=1.0e9, poisson_ratio=0.40,
                             restitution=1.0, static_friction=0.3, rolling_friction=0.0),
}
CHUNG_OOI_T5_RADIUS, CHUNG_OOI_T5_NORMAL_SPEED = 1.0e-5, 5.0
#: Test 5, published (``benchmark5_graph1.dat``): (v_t / (μ v_n), the contact point's
#: tangential speed after the impact over μ v_n'), steel's DEM curve.
CHUNG_OOI_T5_RECOIL = (
    (0.0665, -0.080), (0.3323, -0.280), (0.6707, -0.4933), (1.0091, -0.7467), (1.3353, -1.0),
    (1.6616, -1.2667), (2.0, -1.5333), (2.3505, -1.8133), (2.9909, -2.44), (3.3414, -2.6933),
    (4.0060, -2.7867), (4.9970, -2.0), (6.0, -1.0133), (9.9879, 3.0133), (12.9607, 6.0133))
#: Test 5, published (``benchmark5_graph2.dat``): (v_t / (μ v_n), −R ω' / (μ v_n), ω' the
#: spin rolling the sphere along its slip), steel's DEM curve.
CHUNG_OOI_T5_SPIN = (
    (0.0578, -0.1055), (0.3526, -0.4301), (0.6821, -0.8197), (0.9942, -1.2498),
    (1.3410, -1.6637), (1.6879, -2.0938), (2.0, -2.5240), (2.3295, -2.9784), (2.9884, -3.9037),
    (3.3179, -4.2932), (3.9942, -4.8368), (5.0, -5.0068), (6.0058, -5.0062),
    (10.0116, -5.0041), (20.0, -4.9905))
#: The same figures' other curves: polyethylene's DEM and the finite-element reference
#: (Wu, Thornton & Li), (x, y) as above.
CHUNG_OOI_T5_OTHERS = {
    "recoil, polyethylene": (
        (0.0785, -0.080), (0.3444, -0.2933), (0.6707, -0.5733), (0.9970, -0.880),
        (1.3474, -1.120), (1.6737, -1.440), (2.0121, -1.760), (2.3263, -2.0533),
        (2.9909, -2.680), (3.3414, -2.9467), (3.9940, -2.9333), (4.9970, -2.0),
        (5.9879, -1.0), (10.0, 3.0), (12.9607, 6.0133)),
    "recoil, FEM": (
        (0.0060, -0.0267), (0.2719, -0.0267), (0.5861, -0.0267), (0.8761, -0.080),
        (1.1903, -0.2133), (1.5529, -0.3733), (1.9154, -0.6267), (2.3142, -0.9467),
        (2.7855, -1.2533), (3.3172, -1.520), (3.9698, -1.720), (4.7553, -1.7067),
        (5.7583, -1.200), (7.1239, 0.1333), (9.1178, 2.1467), (12.3565, 5.4267),
        (12.9607, 6.0133)),
    "spin, polyethylene": (
        (0.0751, -0.0974), (0.3526, -0.4382), (0.6821, -0.9009), (0.9942, -1.3310),
        (1.3410, -1.7611), (1.6879, -2.2156), (2.0173, -2.6701), (2.3468, -3.1165),
        (3.0231, -4.0498), (3.3353, -4.4556), (4.0116, -4.9342), (5.0, -4.9662),
        (6.0058, -4.9575), (9.9942, -4.9635), (20.0, -4.9418)),
    "spin, FEM": (
        (0.0058, 0.0), (0.3179, -0.1866), (0.5954, -0.4056), (0.8902, -0.6653),
        (1.1850, -0.9818), (1.5318, -1.3551), (1.8960, -1.7933), (2.2775, -2.3208),
        (2.7630, -2.8564), (3.3006, -3.4407), (3.8902, -4.0412), (4.6879, -4.5685),
        (5.6590, -4.9415), (7.0289, -4.9407), (9.0405, -4.9721), (12.3353, -4.9703),
        (18.8035, -4.9749)),
}

#: Test 6's spheres: aluminium alloy (ν 0.33) and nylon (ν 0.40), R = 0.1 m, μ = 0.4,
#: e = 0.5, meeting the rigid plane at 0.2 m/s with no tangential speed but a backspin.
CHUNG_OOI_T6_MATERIALS = {
    "aluminium_alloy": Material(density=2700.0, youngs_modulus=7.0e10, poisson_ratio=0.33,
                                restitution=0.5, static_friction=0.4, rolling_friction=0.0),
    "nylon": Material(density=1000.0, youngs_modulus=2.5e9, poisson_ratio=0.40,
                      restitution=0.5, static_friction=0.4, rolling_friction=0.0),
}
CHUNG_OOI_T6_RADIUS, CHUNG_OOI_T6_NORMAL_SPEED = 0.1, 0.2
#: Test 6, published (``benchmark6_graph1.dat``): (7/2 μ (1 + e) v_n / v_c, the contact point's
#: tangential speed after over before, negated: β = −v_c' / v_c), aluminium alloy.
CHUNG_OOI_T6_BETA = (
    (0.1762, -0.8200), (0.3524, -0.6335), (0.5507, -0.4447), (0.7709, -0.2428),
    (0.9692, -0.0277), (1.1894, 0.0974), (1.4537, 0.1193), (1.7401, 0.0996), (2.0925, 0.0579),
    (2.4890, 0.0052), (2.9956, -0.0497), (3.6344, -0.1001), (4.5154, -0.1396),
    (5.7489, -0.1748), (7.8194, -0.2077), (11.8943, -0.2582), (24.0088, -0.3416))
#: Test 6, published (``benchmark6_graph2.dat``): (v_c / v_n, v_c' / v_n'), aluminium alloy.
CHUNG_OOI_T6_ANGLE = (
    (0.0848, 0.0216), (0.1731, 0.0619), (0.2681, 0.0889), (0.3632, 0.1024), (0.4650, 0.0893),
    (0.5737, 0.0895), (0.6958, 0.0495), (0.8384, -0.0305), (1.0012, -0.1507),
    (1.1981, -0.2708), (1.4288, -0.3507), (1.7344, -0.3769), (2.1488, 0.0523),
    (2.7471, 1.2717), (3.7329, 3.2414), (5.6774, 7.1273), (6.1057, 7.9849))
#: The same figures' nylon curves, (x, y) as above.
CHUNG_OOI_T6_OTHERS = {
    "beta, nylon": (
        (0.1762, -0.8244), (0.3744, -0.6379), (0.5727, -0.4425), (0.7489, -0.2428),
        (0.9692, -0.0255), (1.1894, 0.0930), (1.4537, 0.1193), (1.7401, 0.1171),
        (2.0925, 0.0952), (2.5110, 0.0557), (2.9956, 0.0074), (3.6123, -0.0562),
        (4.5154, -0.1199), (5.7709, -0.1594), (7.8194, -0.1177), (11.9163, -0.1133),
        (24.0088, -0.1155)),
    "angle, nylon": (
        (0.0848, 0.0216), (0.1798, 0.0485), (0.2613, 0.0487), (0.3632, 0.0891),
        (0.4650, 0.0625), (0.5736, 0.0359), (0.6958, -0.0308), (0.8383, -0.1242),
        (0.9944, -0.2310), (1.1912, -0.3244), (1.4220, -0.3775), (1.7344, -0.3769),
        (2.1420, 0.0523), (2.7471, 1.2717), (3.7329, 3.2548), (5.6706, 7.1273),
        (6.1057, 7.9983)),
}


def sphere_rebound(material: Material, radius: float, normal_speed: float, slip, spin_slip=0.0,
                   steps: int = 400):
    """(the contact point's tangential speed after, the normal speed after, ω' R) of a sphere
    of ``material`` and ``radius`` meeting a rigid plane of the same friction at
    ``normal_speed``, its centre moving along the plane at ``slip`` (m/s) and spinning so that
    its contact point moves at ``spin_slip`` more (m/s, from the spin alone) — arrays batch.
    Signs: the contact point's initial tangential speed is ``slip + spin_slip``; ω' R is
    positive for the spin that rolls the sphere along +x. One batched run of the sphere scene
    without cohesion or rolling resistance at ``steps`` fixed steps per Hertz contact time."""
    from ..integrators import FixedStep
    from ..scenes.base import hertz_impact_time

    slip, spin_slip = np.broadcast_arrays(np.asarray(slip, float), np.asarray(spin_slip, float))
    # planar: spin about y, the contact point (0, 0, -R) moves at v_x - omega_y R
    scene = sphere_scene(material, radius, np.hypot(slip, normal_speed),
                         np.arctan2(slip, normal_speed), spin=(0.0, -spin_slip / radius, 0.0))
    dt = hertz_impact_time(scene.api_wall_pair(), normal_speed) / steps
    vx, vz, w = _rebound(scene, FixedStep(dt=dt, record_every=steps))
    return vx - w * radius, vz, w * radius


def chung_ooi_test5(x, material: str = "steel"):
    """Chung & Ooi's Test 5 at normalised incidences ``x`` = v_t / (μ v_n): (the recoil
    v_c' / (μ v_n'), the spin −R ω' / (μ v_n)) — the quantities of their Figs. for Test 5."""
    m = CHUNG_OOI_T5_MATERIALS[material]
    mu, vn = m.static_friction, CHUNG_OOI_T5_NORMAL_SPEED
    vc, vn_after, wr = sphere_rebound(m, CHUNG_OOI_T5_RADIUS, vn, np.asarray(x) * mu * vn)
    return vc / (mu * vn_after), -wr / (mu * vn)


def chung_ooi_test6(contact_slip_over_vn, material: str = "aluminium_alloy"):
    """Chung & Ooi's Test 6 at initial contact-point speeds v_c = ``contact_slip_over_vn`` ×
    v_n given by the backspin alone: (β = −v_c' / v_c, v_c' / v_n', the abscissa of their
    β figure 7/2 μ (1 + e) v_n / v_c)."""
    m = CHUNG_OOI_T6_MATERIALS[material]
    vn = CHUNG_OOI_T6_NORMAL_SPEED
    vc0 = np.asarray(contact_slip_over_vn, float) * vn
    vc, vn_after, _ = sphere_rebound(m, CHUNG_OOI_T6_RADIUS, vn, 0.0 * vc0, spin_slip=vc0)
    return -vc / vc0, vc / vn_after, 3.5 * m.static_friction * (1 + m.restitution) * vn / vc0
