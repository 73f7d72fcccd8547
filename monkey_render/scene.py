"""Scene data: frozen msgspec structs that are both the scene-file schema and the values the
renderer reads. No GL objects live here.

Conventions: world space is right-handed and Y-up (OpenGL); angles in scene files are radians
except ``fov_y_deg`` and ``step_deg``; sizes are pixels; the animation counter ``c`` is
``timeline.start + timeline.step * k`` for frame index ``k``.
"""
from __future__ import annotations

from typing import Annotated, Literal, Optional

import msgspec

# A float that must be finite: NaN and +-inf fail the range check.
Finite = Annotated[float, msgspec.Meta(ge=-1e300, le=1e300)]
Positive = Annotated[float, msgspec.Meta(gt=0.0, le=1e300)]
Vec3 = tuple[Finite, Finite, Finite]
PixelSize = Annotated[int, msgspec.Meta(gt=0, le=65536)]

EFFECTS = ("solar_system", "explode", "reflect", "textured")
Effect = Literal["solar_system", "explode", "reflect", "textured"]


class _Schema(msgspec.Struct, frozen=True, forbid_unknown_fields=True, kw_only=True):
    pass


class Output(_Schema):
    size: tuple[PixelSize, PixelSize] = (1024, 768)
    """(width, height) in pixels."""
    background: tuple[Finite, Finite, Finite] = (0.0, 0.0, 0.0)
    """RGB clear colour, in the frames' display-referred values; alpha 0."""
    samples: Annotated[int, msgspec.Meta(ge=1, le=64)] = 1
    """Samples per pixel: 1 draws without multisampling; N > 1 draws N-sample MSAA colour
    and depth, resolved before read-back (at most the context's GL_MAX_SAMPLES)."""


class Camera(_Schema):
    position: Vec3 = (0.0, 0.0, -5.0)
    forward: Optional[Vec3] = None
    """Viewing direction (world space). Default +Z; give ``forward`` or ``target``, not both."""
    target: Optional[Vec3] = None
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y_deg: Annotated[float, msgspec.Meta(gt=0.0, lt=180.0)] = 50.704566
    """Vertical field of view in degrees. The default is what the framework's
    ``glm::perspective(70.0f, ...)`` gives: glm reads 70 as radians, whose half-angle tangent
    tan(35) is that of 50.704566 degrees (70 - 22 pi radians)."""
    near: Positive = 0.01
    far: Positive = 1000.0

    def __post_init__(self) -> None:
        if self.forward is not None and self.target is not None:
            raise ValueError("give camera.forward or camera.target, not both")
        if not self.far > self.near:
            raise ValueError(f"far ({self.far}) must be greater than near ({self.near})")
        if self.direction() == (0.0, 0.0, 0.0):
            raise ValueError("the viewing direction (forward, or target - position) is zero")
        if self.up == (0.0, 0.0, 0.0):
            raise ValueError("up must not be zero")

    def direction(self) -> tuple[float, float, float]:
        """The viewing direction in world space (not normalised)."""
        if self.target is not None:
            return tuple(t - p for t, p in zip(self.target, self.position))  # type: ignore
        return self.forward if self.forward is not None else (0.0, 0.0, 1.0)


class Timeline(_Schema):
    start: Finite = 1.0
    """Counter c at frame 0 (the coursework framework's initial counter)."""
    step: Finite = 0.02
    """Counter increase per frame (the framework's per-frame step)."""
    fps: Annotated[float, msgspec.Meta(gt=0.0, le=1000.0)] = 30.0
    """Playback rate for videos; does not change any frame."""

    def counter(self, k: int) -> float:
        """The animation counter c of frame index ``k`` (closed form, no accumulation)."""
        return self.start + self.step * k


class ProceduralSky(_Schema):
    seed: Annotated[int, msgspec.Meta(ge=0, le=2**32 - 1)] = 1
    size: Annotated[int, msgspec.Meta(ge=16, le=4096)] = 512
    """Edge of each cube face in pixels."""


class Skybox(_Schema):
    procedural: Optional[ProceduralSky] = None
    faces: Optional[tuple[str, str, str, str, str, str]] = None
    """Image paths in OpenGL cube-map order: +X (right), -X (left), +Y (top), -Y (bottom),
    +Z (front), -Z (back); relative to the scene file."""

    def __post_init__(self) -> None:
        if self.procedural is not None and self.faces is not None:
            raise ValueError("give skybox.procedural or skybox.faces, not both")


class Transform(_Schema):
    """position(c) = position + amplitude * sin(frequency * c + phase), per axis;
    rotation(c) = rotation + rotation_rate * c (radians, applied as Rx * Ry * Rz)."""

    position: Vec3 = (0.0, 0.0, 5.0)
    amplitude: Vec3 = (0.0, 0.5, 0.0)
    frequency: Vec3 = (1.0, 1.0, 1.0)
    phase: Vec3 = (0.0, 0.0, 0.0)
    rotation: Vec3 = (0.0, 0.0, 0.0)
    rotation_rate: Vec3 = (0.0, 1.0, 0.0)
    scale: Vec3 = (0.6, 0.6, 0.6)

    def __post_init__(self) -> None:
        if any(s == 0.0 for s in self.scale):
            raise ValueError(f"scale {list(self.scale)} must have no zero component")


class SolarSystemParams(_Schema):
    planets: Annotated[int, msgspec.Meta(ge=0, le=1000)] = 3
    orbit_radius: Finite = 3.0
    step_deg: Finite = 45.0
    """The angle between planets that turn the same way (the report's 45 degrees)."""


class ExplodeParams(_Schema):
    magnitude: Finite = 2.0
    """Largest push along the face normal, in model units; scaled by (sin(c) + 1) / 2."""


class SceneObject(_Schema):
    name: Optional[str] = None
    """A name for ``--set objects.NAME.key=value`` (and for people reading the file)."""
    effect: Effect = "solar_system"
    mesh: str = "suzanne"
    """A packaged mesh name or a path relative to the scene file."""
    texture: Optional[str] = None
    """A packaged texture name (sun, rock, checker) or a path; None picks the effect's own."""
    transform: Transform = Transform()
    solar_system: SolarSystemParams = SolarSystemParams()
    explode: ExplodeParams = ExplodeParams()


class Scene(_Schema):
    output: Output = Output()
    camera: Camera = Camera()
    timeline: Timeline = Timeline()
    skybox: Optional[Skybox] = None
    objects: tuple[SceneObject, ...] = (SceneObject(),)

    def __post_init__(self) -> None:
        for i, obj in enumerate(self.objects):
            if obj.effect == "reflect" and self.skybox is None:
                raise ValueError(f"objects[{i}]: effect 'reflect' mirrors the skybox, "
                                 "so the scene needs a [skybox] table")
