"""What every effect gets and provides. An effect draws one scene object with its own program."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from pyglm import glm
import moderngl

from monkey_render.errors import ShaderError
from monkey_render.gl_context import GLContext
from monkey_render.gpu_assets import AssetCache
from monkey_render.scene import SceneObject
from monkey_render.shaders import ShaderLibrary
from monkey_render.transforms import model_matrix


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
    """Base class: a subclass sets ``self.program`` (and usually ``self.texture``) in
    ``__init__`` and calls :meth:`checked`; :meth:`draw` sets the common uniforms its shaders
    declare, then :meth:`set_uniforms` adds its own, listed in ``uniforms``."""

    name: ClassVar[str] = ""
    default_texture: ClassVar[str | None] = None
    uniforms: ClassVar[tuple[str, ...]] = ()
    """The uniforms :meth:`set_uniforms` sets: checked against the shaders when the program is
    made."""

    def __init__(self, gl: GLContext, shaders: ShaderLibrary, assets: AssetCache, obj: SceneObject):
        self.gl = gl
        self.obj = obj
        self.mesh = assets.mesh(obj.mesh)
        spec = obj.texture or self.default_texture
        self.texture = assets.texture(spec) if spec is not None else None
        self.program: moderngl.Program | None = None
        self._shaders = shaders
        self._declared: frozenset[str] = frozenset()

    def checked(self, program: moderngl.Program) -> moderngl.Program:
        """``program``, once every uniform this effect means to set is known to its shaders."""
        self._shaders.check_uniforms(program, self.uniforms, f"the {self.name} effect")
        self._declared = self._shaders.declared(program)
        return program

    def set(self, name: str, value) -> None:
        """Write a uniform this effect's shaders declare (see :meth:`checked`)."""
        if name not in self._declared:
            raise ShaderError(f"the {self.name} effect sets uniform {name!r}, which its shaders "
                              "do not declare (misspelled?)")
        set_uniform(self.program, name, value)

    def set_uniforms(self, frame: FrameState) -> None:
        """The effect's own uniforms; the base has set model, view, projection and textures."""

    def draw(self, frame: FrameState) -> None:
        prog = self.program
        declared = self._declared
        # The values every effect gets; each is set where the effect's shaders declare it.
        set_uniform(prog, "model", model_matrix(self.obj.transform, frame.c))
        set_uniform(prog, "view", frame.view)
        set_uniform(prog, "projection", frame.projection)
        if "cameraPos" in declared:
            set_uniform(prog, "cameraPos", frame.camera_position)
        if self.texture is not None and "diffuse" in declared:
            set_uniform(prog, "diffuse", 0)
            self.texture.use(0)
        if frame.skybox is not None and "skybox" in declared:
            set_uniform(prog, "skybox", 1)
            frame.skybox.use(1)
        self.set_uniforms(frame)
        self.mesh.vao(prog).render()

    def release(self) -> None:
        """Effects own no GL objects of their own by default (programs and assets are shared)."""
