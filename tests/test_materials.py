import math
import pickle

import attrs
import numpy as np
import pytest

from granucoh import HertzMindlin, Material, Pair, Particle, Wall


def test_defaults_are_table_1():
    m = Material()
    assert (m.density, m.youngs_modulus, m.poisson_ratio) == (1500.0, 5.0e6, 0.20)
    assert (m.restitution, m.static_friction, m.rolling_friction) == (1.0, 0.45, 0.30)
    assert Particle.api().radius == 5e-6 and Particle.carrier().radius == 100e-6


def test_identical_materials_give_paper_equivalent_modulus(pair):
    # docs/physics.md: E* = E / (2 (1 - nu^2)) for identical materials
    assert pair.effective_modulus == pytest.approx(5e6 / (2 * (1 - 0.2**2)), rel=1e-15)
    assert pair.effective_radius == pytest.approx(5e-6 * 100e-6 / 105e-6, rel=1e-15)
    g = 5e6 / (2 * 1.2)
    # 1/G* = 2 (2 - nu)(1 + nu)/E twice, i.e. G* = G / (2 (2 - nu)) per identical pair
    assert pair.effective_shear_modulus == pytest.approx(g / (2 * (2 - 0.2)), rel=1e-14)
    m1, m2 = pair.first.mass, pair.second.mass
    assert pair.effective_mass == pytest.approx(m1 * m2 / (m1 + m2), rel=1e-14)
    assert pair.lightest_mass == m1


@pytest.mark.parametrize("scale", [1e3, 1e6, 1e9])
def test_wall_is_the_limit_of_a_large_heavy_particle(scale):
    api = Particle.api()
    big = Particle(api.radius * scale, Material(density=1500.0 * scale))
    as_particle, as_wall = Pair(api, big), Pair(api, Wall())
    assert as_wall.effective_radius == api.radius and as_wall.effective_mass == api.mass
    tol = 2.0 / scale
    for name in ("effective_radius", "effective_modulus", "effective_shear_modulus",
                 "effective_mass"):
        assert getattr(as_particle, name) == pytest.approx(getattr(as_wall, name), rel=tol)
    law = HertzMindlin()
    d = 1e-8
    assert law.elastic_normal_force(d, as_particle) == pytest.approx(
        law.elastic_normal_force(d, as_wall), rel=tol)
    assert law.normal_damping_coefficient(d, as_particle, 0.5) == pytest.approx(
        law.normal_damping_coefficient(d, as_wall, 0.5), rel=tol)
    assert math.isinf(as_wall.contact_distance)


BAD_MATERIAL = [
    ("density", 0.0, "in [0.001, 1e+13]"), ("density", -1.0, "in [0.001, 1e+13]"),
    ("density", math.nan, "in [0.001, 1e+13]"), ("density", math.inf, "in [0.001, 1e+13]"),
    ("density", 1e300, "kg/m^3"), ("youngs_modulus", 5e-324, "or inf for a rigid wall"), ("youngs_modulus", 0.0, "> 0"),
    ("youngs_modulus", math.nan, "> 0"), ("youngs_modulus", -math.inf, "> 0"),
    ("poisson_ratio", 0.5, "(-1, 0.5)"),
    ("poisson_ratio", -1.0, "(-1, 0.5)"), ("poisson_ratio", math.nan, "(-1, 0.5)"),
    ("restitution", 0.0, "[0.001, 1]"), ("restitution", 1e-4, "[0.001, 1]"), ("restitution", 1.01, "[0.001, 1]"),
    ("static_friction", -0.1, ">= 0"), ("rolling_friction", -1e-9, ">= 0"),
    ("rolling_friction", math.inf, "finite"),
]


@pytest.mark.parametrize("name,value,allowed", BAD_MATERIAL)
def test_bad_material_raises_naming_parameter_value_and_range(name, value, allowed):
    with pytest.raises(ValueError) as info:
        Material(**{name: value})
    msg = str(info.value)
    assert name in msg and allowed in msg and repr(float(value)) in msg


@pytest.mark.parametrize("radius", [0.0, -1e-6, math.nan, math.inf])
def test_bad_radius(radius):
    with pytest.raises(ValueError, match=r"radius must be in \[1e-09, 1e\+06\] m, got"):
        Particle(radius)


def test_strings_and_booleans_are_rejected():
    with pytest.raises(ValueError, match="abc"):
        Particle("abc")
    with pytest.raises(ValueError, match="boolean"):
        Material(density=True)


def test_pair_coefficients_must_agree_or_be_given():
    a = Particle(5e-6, Material(restitution=0.9))
    b = Particle(1e-4, Material(restitution=0.8))
    with pytest.raises(ValueError, match="restitution of the pair is ambiguous"):
        Pair(a, b)
    assert Pair(a, b, restitution=0.85).restitution == 0.85
    with pytest.raises(ValueError, match="restitution must be in"):
        Pair(a, b, restitution=1.5)


def test_value_objects_are_frozen_hashable_picklable(pair):
    with pytest.raises(attrs.exceptions.FrozenInstanceError):
        pair.first.material.density = 1.0
    assert hash(pair) == hash(pickle.loads(pickle.dumps(pair)))
    assert pickle.loads(pickle.dumps(pair)) == pair


def test_array_valued_radius_broadcasts():
    radii = np.array([1e-6, 5e-6, 1e-5])
    p = Pair(Particle(radii), Particle.carrier())
    assert p.effective_radius.shape == (3,)
    with pytest.raises(ValueError, match=r"radius must be in \[1e-09, 1e\+06\] m, got array"):
        Particle(np.array([1e-6, -1.0]))


def test_bad_types_and_options():
    with pytest.raises(TypeError, match="material"):
        Particle(5e-6, material="lactose")
    with pytest.raises(TypeError, match="second"):
        Pair(Particle.api(), 1.0)
    with pytest.raises(TypeError, match="material"):
        Wall(material=3)
    with pytest.raises(ValueError, match="cap_force must be one of 'paper', 'contact', 'net', 'pulloff_shifted'"):
        HertzMindlin(cap_force="total")


def test_cached_pairs_and_checks_refuse_what_a_fresh_build_refuses():
    # scenes build their pairs once for equal bodies and plain-number coefficients (a search
    # evolves its scene every round): a later scene must get the same pairs, and a value a
    # fresh build refuses (a bool equal to a cached 1.0 / 0.0) must still be refused
    from granucoh import Scene

    for name, good, bad in (("restitution", 1.0, True), ("static_friction", 0.0, False)):
        first = Scene.paper("wall", "sjkr", 500.0, **{name: good})
        again = Scene.paper("wall", "sjkr", 500.0, v0=0.3, **{name: good})
        assert again.api_carrier_pair() is first.api_carrier_pair()
        with pytest.raises(ValueError, match="boolean"):
            Scene.paper("wall", "sjkr", 500.0, **{name: bad})
    other = Scene.paper("wall", "sjkr", 500.0, restitution=0.5, static_friction=0.0)
    assert other.api_carrier_pair().restitution == 0.5  # a new value, a new pair
    batch = Scene.paper("wall", "sjkr", 500.0, restitution=np.array([0.5, 0.9]))
    assert np.array_equal(batch.api_carrier_pair().restitution, [0.5, 0.9])  # not cached
    assert batch.element((1,)).api_carrier_pair().restitution == 0.9
