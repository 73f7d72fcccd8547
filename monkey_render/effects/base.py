"""What every effect gets and provides. An effect draws one scene object with its own program."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from pyglm import glm
import moderngl

from monkey_render.gl_context import GLContext
from monkey_render.gpu_assets import AssetCache
from monkey_render.scene import SceneObject
from monkey_render.shaders import ShaderLibrary


@dataclass(frozen=True)
class FrameState:
    """Per-frame values shared by all effects: counter ``c``; view and projection matrices;
    camera position in world space; the skybox cube map, if the scene has one."""

    c: float
    view: glm.mat4
    projection: glm.mat4
    camera_position: glm.vec3
    skybox: moderngl.TextureCube | None = None


def set_uniform(program: moderngl.Program, name: str, value) -> None:
    """Write ``value`` (a glm value, int or float) to ``name`` if the program uses it.

    Compilers drop unused uniforms, so a missing name is not an error."""
    if name not in program:
        return
    uniform = program[name]
    if isinstance(value, (int, float)):
        uniform.value = value
    else:
        uniform.write(value.to_bytes())


class Effect:
    """Base class: subclasses compile their program in ``__init__`` and draw in :meth:`draw`."""

    name: ClassVar[str] = ""

    def __init__(self, gl: GLContext, shaders: ShaderLibrary, assets: AssetCache, obj: SceneObject):
        self.gl = gl
        self.obj = obj

    def draw(self, frame: FrameState) -> None:
        raise NotImplementedError

    def release(self) -> None:
        """Effects own no GL objects of their own by default (programs and assets are shared)."""
