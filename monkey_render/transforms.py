"""Model, view and projection matrices, with the coursework framework's conventions.

All matrices are PyGLM ``glm.mat4`` (float32, column-major, ``m[i]`` is column i, exactly as
in glm), so ``m.to_bytes()`` is what a GLSL ``mat4`` uniform expects. World space is
right-handed and Y-up; the projection maps view space to OpenGL clip space (NDC z in [-1, 1]).
"""
from __future__ import annotations

import math

import numpy as np
from pyglm import glm

from monkey_render.scene import Camera, Transform


def position_at(t: Transform, c: float) -> glm.vec3:
    """position(c) = position + amplitude * sin(frequency * c + phase), per axis (world units)."""
    return glm.vec3(*(p + a * math.sin(f * c + ph)
                      for p, a, f, ph in zip(t.position, t.amplitude, t.frequency, t.phase)))


def rotation_at(t: Transform, c: float) -> glm.vec3:
    """rotation(c) = rotation + rotation_rate * c, radians about X, Y and Z."""
    return glm.vec3(*(r + rate * c for r, rate in zip(t.rotation, t.rotation_rate)))


def model_matrix(t: Transform, c: float) -> glm.mat4:
    """``T * Rx * Ry * Rz * S``: the framework's ``Transform::GetModel`` at counter c."""
    rot = rotation_at(t, c)
    translate = glm.translate(position_at(t, c))
    rx = glm.rotate(rot.x, glm.vec3(1, 0, 0))
    ry = glm.rotate(rot.y, glm.vec3(0, 1, 0))
    rz = glm.rotate(rot.z, glm.vec3(0, 0, 1))
    return translate * (rx * ry * rz) * glm.scale(glm.vec3(*t.scale))


def view_matrix(cam: Camera) -> glm.mat4:
    """``lookAt(position, position + direction, up)``: the framework's ``Camera::GetView``."""
    eye = glm.vec3(*cam.position)
    return glm.lookAt(eye, eye + glm.vec3(*cam.direction()), glm.vec3(*cam.up))


def projection_matrix(cam: Camera, width: int, height: int) -> glm.mat4:
    """``perspective(fov_y, width / height, near, far)`` with fov_y in radians.

    The framework passes 70.0f to glm::perspective, which reads it as radians: the half-angle
    tangent tan(35) equals that of 70 - 22 pi radians, 50.704566 degrees, the default
    ``fov_y_deg``.
    """
    return glm.perspective(math.radians(cam.fov_y_deg), width / height, cam.near, cam.far)


def linear_depth(window_depth: np.ndarray, near: float, far: float) -> np.ndarray:
    """View-space distance along the camera axis, in scene units, of (h, w) float32 window
    depths in [0, 1] from :func:`projection_matrix`; ``far`` where nothing was drawn (depth 1).

    The inverse of glm's perspective depth mapping (NDC z = 2 d - 1), in float32 as
    ``near * far / (far * (1 - d) + near * d)``: written so, ``1 - d`` is exact and nothing
    cancels, so the result is within a few float32 units in the last place of the exact
    value (the old ``far - (far - near) * d`` lost digits near the far plane). Returns a new
    array in the input's row order."""
    n, f = np.float32(near), np.float32(far)
    d = np.asarray(window_depth, dtype="f4")
    out = np.subtract(np.float32(1.0), d, dtype="f4")
    out *= f
    out += d * n
    np.divide(n * f, out, out=out)
    out[d >= 1.0] = f
    return out


MIN_FOV_DEG, MAX_FOV_DEG = 0.001, 179.99


def _usable(m: glm.mat4) -> bool:
    """Finite as float32 (what the GPU gets) and invertible."""
    with np.errstate(over="ignore", invalid="ignore"):
        values = np.asarray(m.to_list(), dtype="f8").astype("f4")
    if not np.isfinite(values).all():
        return False
    det = float(np.linalg.det(values.astype("f8")))
    return math.isfinite(det) and det != 0.0


def check_camera(cam: Camera, width: int, height: int) -> None:
    """Refuse a camera whose view or projection matrix is not finite and invertible (up
    parallel to the viewing direction, vectors too small or too large, a field of view near
    0 or 180 degrees, near and far that overflow), before anything is drawn."""
    from monkey_render.errors import ConfigError

    if not MIN_FOV_DEG <= cam.fov_y_deg <= MAX_FOV_DEG:
        raise ConfigError(f"camera.fov_y_deg = {cam.fov_y_deg}: must be {MIN_FOV_DEG} to "
                          f"{MAX_FOV_DEG} degrees for a usable projection")
    if not _usable(view_matrix(cam)):
        raise ConfigError("camera: no usable view matrix: camera.up must not be parallel to the "
                          "viewing direction, and position, forward/target and up must be of "
                          "ordinary size")
    if not _usable(projection_matrix(cam, width, height)):
        raise ConfigError(f"camera: no usable projection matrix from fov_y_deg = {cam.fov_y_deg}, "
                          f"near = {cam.near}, far = {cam.far}")


def check_frames(scene, first: int, last: int) -> None:
    """Refuse frames whose animation counter or model matrices overflow: a huge start, step
    or frequency. Checked at the first and last frame of a run: every term grows with |c|."""
    from monkey_render.errors import ConfigError

    for k in sorted({first, last}):
        c = scene.timeline.counter(k)
        if not math.isfinite(c):
            raise ConfigError(f"frame {k}: the animation counter timeline.start + timeline.step "
                              f"* {k} is not finite")
        for i, obj in enumerate(scene.objects):
            try:
                ok = _usable(model_matrix(obj.transform, c))
            except (ValueError, OverflowError):
                ok = False
            if not ok:
                raise ConfigError(f"frame {k}: objects[{i}].transform gives no usable model "
                                  f"matrix at counter c = {c:g} (numbers too large?)")
