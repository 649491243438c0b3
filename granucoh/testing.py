"""Checks and Hypothesis strategies for cohesion-law authors (and granucoh's own tests).

A plugin author calls these from their own tests::

    from hypothesis import given
    from granucoh import testing

    @given(testing.pairs(), testing.bond_numbers())
    def test_my_law(pair, bond):
        testing.check_cohesion_law(MyLaw.from_bond(bond, pair), pair)

Each ``check_*`` raises ``AssertionError`` with a message that says what is
wrong and by how much; ``check_cohesion_law`` runs them all. Requires
``hypothesis`` and ``scipy``.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st
from scipy import integrate

from .laws.base import CohesionLaw, RollingResistance
from .materials import Material, Pair, Particle

__all__ = [
    "materials",
    "pairs",
    "bond_numbers",
    "cohesion_energy_by_quadrature",
    "check_energy_against_quadrature",
    "check_equilibrium",
    "check_potential",
    "check_vectorised",
    "check_finite",
    "check_continuity",
    "check_cohesion_law",
    "check_rolling_law",
]

# --- strategies: wide physical ranges with explicit float bounds --------------


def bond_numbers(min_value: float = 1.0, max_value: float = 1.0e6):
    """Bond numbers, log-uniform in [min_value, max_value]."""
    return st.floats(math.log10(min_value), math.log10(max_value)).map(lambda x: 10.0**x)


def _log_floats(lo: float, hi: float):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda x: 10.0**x)


def materials():
    """Materials with E in [1 MPa, 10 GPa] and the whole valid Poisson range."""
    return st.builds(
        Material,
        density=_log_floats(500.0, 5000.0),
        youngs_modulus=_log_floats(1.0e6, 1.0e10),
        poisson_ratio=st.floats(-0.999, 0.499),
    )


def pairs(api_radius=(0.5e-6, 20e-6), carrier_radius=(20e-6, 500e-6)):
    """API–carrier pairs: API radius 0.5–20 um, carrier 20–500 um, one material each."""
    return st.builds(
        lambda ra, rc, m1, m2: Pair(Particle(ra, m1), Particle(rc, m2),
                                    restitution=1.0, static_friction=0.45, rolling_friction=0.3),
        _log_floats(*api_radius), _log_floats(*carrier_radius), materials(), materials(),
    )


# --- checks --------------------------------------------------------------------


def cohesion_energy_by_quadrature(law: CohesionLaw, pair: Pair, rtol: float = 1e-12) -> float:
    """Integral of -normal_force from break_overlap to equilibrium_overlap (J), by QUADPACK.

    Integrated in the reduced overlap x = delta / delta_E and force scaled by
    the law's reference force, with the law's discontinuities as break points.
    """
    d_e = float(law.equilibrium_overlap(pair))
    lo = float(law.break_overlap(pair)) / d_e
    scale = float(law.reference_force(pair))
    marks = [*law.kinks(pair), *law.discontinuities(pair)]
    points = sorted({float(p) / d_e for p in marks if lo < float(p) / d_e < 1.0})

    def integrand(x: float) -> float:
        return -float(law.normal_force(x * d_e, pair)) / scale

    value, _err = integrate.quad(integrand, lo, 1.0, points=points or None, epsabs=0.0,
                                 epsrel=rtol, limit=500)
    return value * scale * d_e


def check_energy_against_quadrature(law: CohesionLaw, pair: Pair, rtol: float = 1e-8) -> None:
    """The closed-form cohesion energy equals quadrature of the law's own force."""
    closed = float(law.cohesion_energy(pair))
    numeric = cohesion_energy_by_quadrature(law, pair)
    assert math.isfinite(closed), f"{law.name}: cohesion_energy is not finite ({closed})"
    assert abs(closed - numeric) <= rtol * abs(numeric), (
        f"{law.name}: closed-form cohesion energy {closed:.12g} J differs from the quadrature "
        f"of its normal force {numeric:.12g} J by {abs(closed - numeric) / abs(numeric):.3g} "
        f"(relative; allowed {rtol:g})"
    )


def check_equilibrium(law: CohesionLaw, pair: Pair, rtol: float = 1e-9) -> None:
    """The net normal force vanishes at the equilibrium overlap (relative to F_E)."""
    d_e = law.equilibrium_overlap(pair)
    force = float(law.normal_force(d_e, pair))
    scale = float(law.reference_force(pair))
    assert abs(force) <= rtol * scale, (
        f"{law.name}: net normal force at the equilibrium overlap {float(d_e):.6g} m is "
        f"{force:.6g} N, not zero (reference force {scale:.6g} N, allowed {rtol:g} of it)"
    )


def check_potential(law: CohesionLaw, pair: Pair, rtol: float = 1e-9) -> None:
    """potential_energy is zero at break, and -V(delta_E) is the cohesion energy."""
    e = float(law.cohesion_energy(pair))
    v_e = float(law.potential_energy(law.equilibrium_overlap(pair), pair))
    v_b = float(law.potential_energy(law.break_overlap(pair), pair))
    assert abs(v_e + e) <= rtol * abs(e), (
        f"{law.name}: -potential_energy(equilibrium) = {-v_e:.12g} J but cohesion_energy = {e:.12g} J"
    )
    assert abs(v_b) <= rtol * abs(e), f"{law.name}: potential_energy at break is {v_b:g} J, not 0"


def _overlaps(law: CohesionLaw, pair: Pair, n: int = 401) -> np.ndarray:
    """The declared range: from the break point to three equilibrium overlaps."""
    lo = float(law.break_overlap(pair))
    hi = 3.0 * float(law.equilibrium_overlap(pair))
    return np.linspace(lo, hi, n)[1:]


def check_vectorised(law: CohesionLaw, pair: Pair) -> None:
    """normal_force and potential_energy take an array and give the loop's results."""
    x = _overlaps(law, pair, 13)
    for method in ("normal_force", "potential_energy"):
        fn = getattr(law, method)
        try:
            vec = np.asarray(fn(x, pair))
        except Exception as exc:  # noqa: BLE001 - the point is to report it
            raise AssertionError(f"{law.name}: {method} is not vectorised: an array of overlaps "
                                 f"raised {type(exc).__name__}: {exc}") from None
        loop = np.array([float(fn(float(xi), pair)) for xi in x])
        assert vec.shape == x.shape, (
            f"{law.name}: {method} returned shape {vec.shape} for overlaps of shape {x.shape}")
        assert np.allclose(vec, loop, rtol=1e-12, atol=0.0), (
            f"{law.name}: {method} gives different values for an array and a loop")


def check_finite(law: CohesionLaw, pair: Pair) -> None:
    """Force and potential are finite over the declared range of overlaps."""
    x = _overlaps(law, pair)
    for method in ("normal_force", "potential_energy"):
        values = np.asarray(getattr(law, method)(x, pair))
        bad = x[~np.isfinite(values)]
        assert bad.size == 0, (f"{law.name}: {method} is not finite at overlap(s) "
                               f"{bad[:3].tolist()} m (range {x[0]:.3g} to {x[-1]:.3g} m)")


def check_continuity(law: CohesionLaw, pair: Pair, rtol: float = 1e-6) -> None:
    """The force is continuous wherever the law does not declare a discontinuity.

    On a fine grid over the declared range, the intervals with the largest
    changes of force are bisected 40 times, always keeping the half that
    changes more: for a continuous force the change vanishes with the
    interval, at a jump it stays. A jump of more than ``rtol`` of the reference
    force away from every declared discontinuity (and the break point) is
    reported with where it is.
    """
    x = _overlaps(law, pair, 2001)
    declared = [float(p) for p in (*law.discontinuities(pair), law.break_overlap(pair))]
    scale = float(law.reference_force(pair))
    d_e = float(law.equilibrium_overlap(pair))

    def force(d):
        return float(law.normal_force(d, pair))

    f = np.asarray(law.normal_force(x, pair), dtype=float)
    steps = np.abs(np.diff(f))
    for i in np.argsort(steps)[::-1][:12]:
        a, b = float(x[i]), float(x[i + 1])
        fa, fb = force(a), force(b)
        for _ in range(40):
            m = 0.5 * (a + b)
            fm = force(m)
            if abs(fm - fa) >= abs(fb - fm):
                b, fb = m, fm
            else:
                a, fa = m, fm
        jump = abs(fb - fa)
        at = 0.5 * (a + b)
        if jump > rtol * scale and not any(abs(at - p) <= 1e-6 * d_e for p in declared):
            raise AssertionError(
                f"{law.name}: the force jumps by {jump:.3g} N at overlap {at:.4g} m, but the "
                f"law declares no discontinuity there (discontinuities(): "
                f"{[float(p) for p in law.discontinuities(pair)]} m)")


def check_cohesion_law(law: CohesionLaw, pair: Pair, rtol: float = 1e-8) -> None:
    """All numerical contract checks of a cohesion law at one parameter set.

    Equilibrium, closed-form energy against quadrature of the law's own force,
    potential consistency, vectorisation, finiteness over the declared range and
    continuity where the law claims it. Each raises AssertionError saying what
    is wrong.
    """
    check_vectorised(law, pair)
    check_finite(law, pair)
    check_equilibrium(law, pair)
    check_energy_against_quadrature(law, pair, rtol)
    check_potential(law, pair)
    check_continuity(law, pair)


def check_rolling_law(law: RollingResistance, pair: Pair, rolling_friction: float = 0.3) -> None:
    """A rolling-resistance law's contract, at one pair.

    Direct laws: the torque is finite, vectorised and never drives the relative
    rotation (T * omega_rel <= 0). Spring-type laws (``has_history``): stiffness,
    full-mobilisation limit and dashpot are finite, >= 0 and vectorised, and the
    limit grows with the normal force.
    """
    force = np.geomspace(1e-12, 1e-6, 7)
    omega = np.linspace(-1e5, 1e5, 7)
    if not law.has_history:
        t = np.asarray(law.torque(omega, force, pair, rolling_friction))
        assert t.shape == omega.shape, f"{law.name}: torque returned shape {t.shape}"
        assert np.all(np.isfinite(t)), f"{law.name}: torque is not finite"
        assert np.all(t * omega <= 0), (
            f"{law.name}: torque drives the relative rotation at omega_rel = "
            f"{omega[t * omega > 0][:3].tolist()} rad/s")
        return
    k_n = np.geomspace(1e-3, 1e3, 7)
    parts = {"rolling_stiffness": law.rolling_stiffness(k_n, pair, rolling_friction),
             "mobilisation_limit": law.mobilisation_limit(force, pair, rolling_friction)}
    parts["damping_coefficient"] = law.damping_coefficient(
        np.asarray(parts["rolling_stiffness"]), pair.first.moment_of_inertia)
    for name, values in parts.items():
        values = np.asarray(values)
        assert values.shape == (7,), f"{law.name}: {name} is not vectorised (shape {values.shape})"
        assert np.all(np.isfinite(values)) and np.all(values >= 0), (
            f"{law.name}: {name} must be finite and >= 0, got {values.tolist()}")
    assert np.all(np.diff(np.asarray(parts["mobilisation_limit"])) >= 0), (
        f"{law.name}: the full-mobilisation limit must grow with the normal force")
