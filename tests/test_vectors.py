"""The planar space is exactly the y = 0 slice of the spatial one."""

import numpy as np
import pytest

from granucoh.model.vectors import PLANAR, SPATIAL


def _lift(v):  # a planar (x, z) vector in 3-D
    return (v[0], np.zeros_like(v[0]), v[1])


def _spin(w):  # a planar spin about y in 3-D
    return (np.zeros_like(w[0]), w[0], np.zeros_like(w[0]))


@pytest.fixture
def data():
    rng = np.random.default_rng(1)
    angle = rng.uniform(0, 2 * np.pi, 50)
    n = (np.cos(angle), np.sin(angle))
    return {"n": n, "v": tuple(rng.normal(size=(2, 50))), "w": (rng.normal(size=50),),
            "lever": rng.uniform(0.1, 1, 50), "fn": rng.normal(size=50), "ft": (rng.normal(size=50),)}


def close(a, b):
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=1e-13, atol=1e-13)


def test_planar_operations_equal_the_spatial_ones_at_y_0(data):
    n, v, w, lever = data["n"], data["v"], data["w"], data["lever"]
    n3, v3, w3 = _lift(n), _lift(v), _spin(w)
    close(_lift(PLANAR.spin_cross(w, v)), SPATIAL.spin_cross(w3, v3))
    close(_spin(PLANAR.torque(v, n)), SPATIAL.torque(v3, n3))
    t3 = SPATIAL.tangent(v3, n3)
    close(_lift(PLANAR.from_tangent(PLANAR.tangent(v, n), n)), t3)
    ft = data["ft"]
    close(_spin(PLANAR.tangent_torque(lever, n, ft)),
          SPATIAL.tangent_torque(lever, n3, _lift(PLANAR.from_tangent(ft, n))))
    close(_lift(PLANAR.from_tangent(PLANAR.spin_slide(lever, w, n), n)),
          SPATIAL.spin_slide(lever, w3, n3))
    close(_lift(PLANAR.contact_force(data["fn"], ft, n)),
          SPATIAL.contact_force(data["fn"], _lift(PLANAR.from_tangent(ft, n)), n3))
    close(_spin(PLANAR.rolling_part(w, n)), SPATIAL.rolling_part(w3, n3))
    wall = (np.zeros(50), np.ones(50))
    close(_lift(PLANAR.from_tangent(PLANAR.wall_tangent(v), wall)), SPATIAL.wall_tangent(v3))
    close(_lift(PLANAR.wall_force(data["fn"], ft)),
          SPATIAL.wall_force(data["fn"], _lift(PLANAR.from_tangent(ft, wall))))


def test_spatial_transport_keeps_the_length_in_the_new_plane():
    rng = np.random.default_rng(2)
    xi = tuple(rng.normal(size=(3, 20)))
    n = tuple(rng.normal(size=(3, 20)))
    size = np.sqrt(SPATIAL.dot(n, n))
    n = tuple(c / size for c in n)
    moved = SPATIAL.transport(xi, n)
    np.testing.assert_allclose(SPATIAL.dot(moved, n), 0.0, atol=1e-12)
    np.testing.assert_allclose(SPATIAL.norm(moved), SPATIAL.norm(xi), rtol=1e-12)
