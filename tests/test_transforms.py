"""Model, view and projection matrices against plain numpy formulas."""
import math

import numpy as np
import pytest

from monkey_render.scene import Camera, Transform
from monkey_render.transforms import model_matrix, position_at, projection_matrix, view_matrix


def rot(axis: str, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def as_math(m) -> np.ndarray:
    """numpy's view of a PyGLM matrix is the usual M[row, col] (glm's m[i] is column i)."""
    return np.array(m)


@pytest.mark.parametrize("c", [1.0, 1.6, 3.4])
def test_model_matrix_is_T_Rx_Ry_Rz_S(c):
    t = Transform(position=(1.0, 2.0, 3.0), amplitude=(0.1, 0.5, 0.0), frequency=(2.0, 1.0, 1.0),
                  phase=(0.3, 0.0, 0.0), rotation=(0.1, 0.2, 0.3), rotation_rate=(0.5, 1.0, -1.0),
                  scale=(0.6, 0.7, 0.8))
    pos = [p + a * math.sin(f * c + ph) for p, a, f, ph in
           zip(t.position, t.amplitude, t.frequency, t.phase)]
    T = np.eye(4)
    T[:3, 3] = pos
    R = rot("x", 0.1 + 0.5 * c) @ rot("y", 0.2 + c) @ rot("z", 0.3 - c)
    S = np.diag([0.6, 0.7, 0.8, 1.0])
    np.testing.assert_allclose(as_math(model_matrix(t, c)), T @ R @ S, atol=1e-5)
    np.testing.assert_allclose(np.array(position_at(t, c)), pos, atol=1e-6)


def test_reference_monkey_position_is_half_sine_of_counter():
    t = Transform()
    for c in (1.0, 2.0, 3.3):
        np.testing.assert_allclose(np.array(position_at(t, c)), [0, 0.5 * math.sin(c), 5], atol=1e-6)


def test_view_looks_along_forward_from_position():
    v = as_math(view_matrix(Camera()))
    # The monkey's resting point (0, 0, 5) is 10 units in front: view z = -10 (OpenGL looks down -z).
    np.testing.assert_allclose(v @ [0, 0, 5, 1], [0, 0, -10, 1], atol=1e-5)
    # World +x lands on view -x: the camera looks along +z, so +x is on the left.
    assert (v @ [1, 0, 5, 1])[0] == pytest.approx(-1.0)


def test_projection_is_the_frameworks_perspective_of_70_radians():
    from pyglm import glm

    ours = as_math(projection_matrix(Camera(), 1024, 768))
    framework = as_math(glm.perspective(70.0, 1024 / 768, 0.01, 1000.0))  # 70 read as radians
    np.testing.assert_allclose(ours, framework, rtol=1e-6, atol=1e-9)
    assert ours[1, 1] == pytest.approx(1.0 / math.tan(35.0), rel=1e-6)


def test_linear_depth_in_float32_is_the_exact_inverse_to_a_few_ulps():
    import numpy as np

    from monkey_render.transforms import linear_depth

    near, far = 0.01, 1000.0
    # Window depths of view distances from near to far (what a D24 buffer holds), and 1.
    z = np.geomspace(near, far, 20001)
    d = (far * (z - near) / (z * (far - near))).astype("f4")
    d = np.append(d, np.float32(1.0))
    exact = 2 * near * far / (far + near - (2 * d.astype("f8") - 1) * (far - near))
    exact[-1] = far
    got = linear_depth(d, near, far)
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, exact, rtol=6e-7)  # about 5 float32 ulps
    assert got[-1] == np.float32(far)
