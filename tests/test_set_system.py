"""setSystem (Figure 14) against an independent formula: complex-number rotation."""
import cmath
import math

from pyglm import glm
import numpy as np
import pytest

from monkey_render.set_system import set_system, translation_matrix


def rotate_about(point: complex, centre: complex, angle: float) -> complex:
    """Rotate ``point`` about ``centre`` by ``angle`` radians, anticlockwise for angle > 0."""
    return centre + (point - centre) * cmath.exp(1j * angle)


def as_complex(v) -> complex:
    return complex(float(v[0]), float(v[1]))


@pytest.mark.parametrize("sun", [(0.0, 0.0, 5.0), (0.0, 0.42, 5.0), (1.5, -2.0, 3.0)])
@pytest.mark.parametrize("lapsus", [0.0, 1.0, 1.02, 2.5, -0.7])
def test_directions_are_the_orbit_point_rotated_about_the_sun(sun, lapsus):
    u = set_system(glm.vec3(*sun), lapsus, orbit_radius=3.0)
    centre = complex(sun[0], sun[1])
    # glm's column layout makes Figure 14's "direction" turn by -lapsus (clockwise).
    expected = rotate_about(3 + 0j, centre, -lapsus)
    expected_invert = rotate_about(3 + 0j, centre, +lapsus)
    assert as_complex(u.direction) == pytest.approx(expected, abs=1e-5)
    assert as_complex(u.direction_invert) == pytest.approx(expected_invert, abs=1e-5)
    for v in (u.direction, u.direction_invert):
        assert float(v[2]) == 0.0 and float(v[3]) == 0.0
    assert tuple(u.point) == pytest.approx((*sun, 1.0))


def test_translation_is_the_glm_column_layout_of_45_degrees():
    m = translation_matrix(45.0)  # m[i] is column i, as in glm
    h = float(np.float32(math.sqrt(2.0)) / np.float32(2.0))
    assert list(m[0]) == [h, -h, 0.0, 0.0]
    assert list(m[1]) == [h, h, 0.0, 0.0]
    assert list(m[2]) == [0.0, 0.0, 1.0, 0.0]
    assert list(m[3]) == [0.0, 0.0, 0.0, 1.0]
    # As a mathematical matrix that is a rotation by -45 degrees (clockwise seen from +z).
    np.testing.assert_allclose(np.array(m)[:2, :2], [[h, h], [-h, h]])


def _shader_step(aux, point, translation):
    """The geometry shader's update: aux = point + translation * (aux - point); aux.w = 0."""
    nxt = point + translation * (aux - point)
    nxt[3] = 0
    return nxt


@pytest.mark.parametrize("lapsus", [0.3, 1.0, 2.2])
def test_same_way_planets_are_45_degrees_apart_and_sets_turn_opposite_ways(lapsus):
    sun = glm.vec3(0.0, 0.3, 5.0)
    u = set_system(sun, lapsus)
    centre = complex(sun.x, sun.y)
    second = _shader_step(glm.vec4(u.direction), u.point, u.translation)
    # One shader step turns the direction a further -45 degrees about the Sun.
    assert as_complex(second) == pytest.approx(
        rotate_about(as_complex(u.direction), centre, -math.pi / 4), abs=1e-5)
    # As lapsus grows, direction turns clockwise and direction_invert anticlockwise.
    later = set_system(sun, lapsus + 0.01)
    turn = cmath.phase((as_complex(later.direction) - centre) / (as_complex(u.direction) - centre))
    turn_inv = cmath.phase((as_complex(later.direction_invert) - centre)
                           / (as_complex(u.direction_invert) - centre))
    assert turn == pytest.approx(-0.01, abs=1e-4)
    assert turn_inv == pytest.approx(+0.01, abs=1e-4)


def test_step_and_radius_parameters():
    u = set_system(glm.vec3(0, 0, 0), 0.0, orbit_radius=2.0, step_deg=90.0)
    assert as_complex(u.direction) == pytest.approx(2 + 0j)
    nxt = _shader_step(glm.vec4(u.direction), u.point, u.translation)
    assert as_complex(nxt) == pytest.approx(-2j, abs=1e-6)
