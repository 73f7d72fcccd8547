"""Pixels against an independent calculation: one vertex of the mesh taken through the
report's equations in plain numpy (no glm, no monkey_render.transforms), and looked for in the
rendered frame: the Sun, each planet, and the EXR depth there."""
from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from monkey_render.job import apply_overrides
from monkey_render.mesh import load_mesh
from monkey_render.renderer import Renderer

from test_transforms import rot  # the plain numpy rotation the matrix tests use

W, H = 512, 384


def clip_of(vertex: np.ndarray, c: float) -> tuple[np.ndarray, float]:
    """Clip-space position of a model-space vertex in frame counter c, and its view depth."""
    model = np.eye(4)
    model[:3, 3] = (0.0, 0.5 * math.sin(c), 5.0)           # position(c) of the reference scene
    model = model @ rot("x", 0.0) @ rot("y", c) @ rot("z", 0.0) @ np.diag([0.6, 0.6, 0.6, 1.0])
    # lookAt from (0, 0, -5) along +Z with up +Y: right-handed view space looks down -Z, so
    # world +X maps to view -X and world +Z to view -Z; the eye is 5 units behind the origin.
    view = np.diag([-1.0, 1.0, -1.0, 1.0])
    view[2, 3] = -5.0
    f = 1.0 / math.tan(35.0)                                 # glm::perspective(70 radians)
    near, far = 0.01, 1000.0
    proj = np.zeros((4, 4))
    proj[0, 0], proj[1, 1] = f / (W / H), f
    proj[2, 2], proj[2, 3] = -(far + near) / (far - near), -2 * far * near / (far - near)
    proj[3, 2] = -1.0
    eye = view @ model @ np.append(vertex, 1.0)
    return proj @ eye, -eye[2]


def to_pixel(clip: np.ndarray) -> tuple[int, int]:
    ndc = clip[:2] / clip[3]
    return int((ndc[0] + 1) / 2 * W), int((1 - ndc[1]) / 2 * H)  # row 0 at the top


def planet_offsets(sun_xy: complex, c: float, planets: int = 3) -> list[complex]:
    """The report's direction vectors (Figure 14, glm's column layout) times the counter:
    odd planets turn one way, even the other, each next same-way one 45 degrees further."""
    direction = sun_xy + (3 - sun_xy) * cmath.exp(-1j * c)
    invert = sun_xy + (3 - sun_xy) * cmath.exp(1j * c)
    step = cmath.exp(-1j * math.radians(45.0))
    out = []
    for i in range(planets):
        if i % 2 == 0:
            out.append(direction * (i + 1))
            direction = sun_xy + step * (direction - sun_xy)
        else:
            out.append(invert * (i + 1))
            invert = sun_xy + step * (invert - sun_xy)
    return out


@pytest.mark.parametrize("k", [0, 45])
def test_sun_planets_and_depth_land_where_the_equations_put_them(gl, reference_scene, k):
    scene = apply_overrides(reference_scene, size=(W, H))
    with Renderer(gl, scene) as r:
        frame = r.render(k)
    alpha, z = frame.color[..., 3], frame.depth
    c = 1.0 + 0.02 * k
    mesh = load_mesh("suzanne")
    # The vertex nearest the camera: nothing of the Sun covers it.
    eyes = [clip_of(v, c) for v in mesh.positions.astype("f8")]
    nearest = int(np.argmin([d for _, d in eyes]))
    clip, depth = eyes[nearest]

    def around(img, x, y, r=1):
        return img[max(y - r, 0):y + r + 1, max(x - r, 0):x + r + 1]

    x, y = to_pixel(clip)
    assert np.isclose(around(alpha, x, y), 1.0).any()                 # the Sun is there
    assert np.isclose(around(z, x, y), depth, rtol=0.02).any()        # at that depth
    sun_xy = complex(0.0, 0.5 * math.sin(c))
    for i, offset in enumerate(planet_offsets(sun_xy, c), start=1):
        moved = clip + np.array([offset.real, offset.imag, 0.0, 0.0])  # clip-space offset
        px, py = to_pixel(moved)
        if 1 <= px < W - 1 and 1 <= py < H - 1:
            assert np.isclose(around(alpha, px, py), 0.4, atol=0.01).any(), f"planet {i}"
            assert np.isclose(around(z, px, py), depth, rtol=0.02).any()  # the Sun's depth
