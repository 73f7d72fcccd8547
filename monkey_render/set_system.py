"""The report's ``MainGame::setSystem`` (Figure 14) in Python, for the solar-system shader.

Written with PyGLM in the glm code's own column layout: ``m[0] = vec4(a, b, c, d)`` sets the
first *column*. So the matrix Figure 14 builds as "cos, -sin / sin, cos" rows is, as a
mathematical matrix, the transpose of Figure 5's R_z: a rotation by *minus* the angle.
``translation`` turns by -step (clockwise, seen from +Z) and ``direction`` is
(orbit_radius, 0, 0) rotated by -lapsus about the Sun, ``direction_invert`` by +lapsus.

Note also that ``direction`` is the rotated *point* (orbit_radius, 0, 0) about the Sun's
position, with w and z then zero, not an offset from the Sun; the shader adds it (times the
planet counter) to clip-space positions. See docs/report-notes.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from pyglm import glm
import numpy as np


@dataclass(frozen=True)
class SystemUniforms:
    """Uniform values of the geometry shader: ``point``, ``translation``, ``direction``,
    ``direction_invert`` (glm float32 values, world units)."""

    point: glm.vec4
    translation: glm.mat4
    direction: glm.vec4
    direction_invert: glm.vec4


def _column_rotation(angle: float) -> glm.mat4:
    """The glm code's matrix: columns (cos, -sin, 0, 0), (sin, cos, 0, 0), z, w."""
    m = glm.mat4()
    m[0] = glm.vec4(math.cos(angle), -math.sin(angle), 0, 0.0)
    m[1] = glm.vec4(math.sin(angle), math.cos(angle), 0, 0.0)
    m[2] = glm.vec4(0.0, 0.0, 1.0, 0.0)
    m[3] = glm.vec4(0.0, 0.0, 0.0, 1.0)
    return m


def translation_matrix(step_deg: float = 45.0) -> glm.mat4:
    """The ``translation`` uniform; at 45 degrees, the report's sqrtf(2)/2 entries exactly."""
    if step_deg == 45.0:
        half_root2 = float(np.float32(math.sqrt(2.0)) / np.float32(2.0))  # sqrtf(2.0f) / 2.0f
        m = glm.mat4()
        m[0] = glm.vec4(half_root2, -half_root2, 0, 0.0)
        m[1] = glm.vec4(half_root2, half_root2, 0, 0.0)
        m[2] = glm.vec4(0.0, 0.0, 1.0, 0.0)
        m[3] = glm.vec4(0.0, 0.0, 0.0, 1.0)
        return m
    return _column_rotation(math.radians(step_deg))


def set_system(sun: glm.vec3, lapsus: float, orbit_radius: float = 3.0,
               step_deg: float = 45.0) -> SystemUniforms:
    """Figure 14: ``sun`` is the Sun (mesh) position in world units, ``lapsus`` radians."""
    point = glm.vec4(sun, 1)
    start = glm.vec4(orbit_radius, 0, 0, 0)

    pos = point + _column_rotation(lapsus) * (start - point)
    pos[3] = 0
    direction = glm.vec4(pos)

    pos = point + _column_rotation(-lapsus) * (start - point)
    pos[3] = 0
    direction_invert = glm.vec4(pos)

    return SystemUniforms(point, translation_matrix(step_deg), direction, direction_invert)
