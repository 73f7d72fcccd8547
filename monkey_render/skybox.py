"""The skybox: a cube map drawn behind everything else."""
from __future__ import annotations

import moderngl
import numpy as np

from monkey_render.effects.base import FrameState, set_uniform
from monkey_render.shaders import ShaderLibrary

GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F

_CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], "f4")
# Two triangles per face of the unit cube (culling is off, so winding does not matter).
_CUBE_INDICES = np.array([
    0, 1, 3, 0, 3, 2,  4, 6, 7, 4, 7, 5,  0, 4, 5, 0, 5, 1,
    2, 3, 7, 2, 7, 6,  0, 2, 6, 0, 6, 4,  1, 5, 7, 1, 7, 3], "u4")


def upload_cube(ctx: moderngl.Context, faces: np.ndarray) -> moderngl.TextureCube:
    """A half-float cube map of (6, n, n, 4) float32 ``faces`` (OpenGL face order, no flip),
    with mipmaps, sampled trilinearly (the reflection sees the sky minified)."""
    n = faces.shape[1]
    tex = ctx.texture_cube((n, n), 4, np.ascontiguousarray(faces.astype("f2")).tobytes(), dtype="f2")
    tex.build_mipmaps()
    tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    return tex


class Skybox:
    """Owns the cube map and the cube; :meth:`draw` it after the scene's objects."""

    def __init__(self, ctx: moderngl.Context, shaders: ShaderLibrary, faces: np.ndarray):
        self._ctx = ctx
        ctx.enable_direct(GL_TEXTURE_CUBE_MAP_SEAMLESS)
        self.texture = upload_cube(ctx, faces)
        self.program = shaders.program("skybox.vert.glsl", "skybox.frag.glsl")
        shaders.check_uniforms(self.program, ("view", "projection", "skybox"), "the skybox")
        self._vbo = ctx.buffer(_CUBE.tobytes())
        self._ibo = ctx.buffer(_CUBE_INDICES.tobytes())
        self._vao = ctx.vertex_array(self.program, [(self._vbo, "3f", "VertexPosition")],
                                     index_buffer=self._ibo, index_element_size=4)
        self._released = False

    def draw(self, frame: FrameState) -> None:
        set_uniform(self.program, "view", frame.view)
        set_uniform(self.program, "projection", frame.projection)
        set_uniform(self.program, "skybox", 1)
        self.texture.use(1)
        self._ctx.depth_func = "<="
        self._vao.render()
        self._ctx.depth_func = "<"

    def release(self) -> None:
        """Release the cube map and buffers, and turn seamless cube-map filtering back off (it
        is context state, and must not outlive the skybox); safe to call twice."""
        if self._released:
            return
        self._released = True
        for obj in (self._vao, self._vbo, self._ibo, self.texture):
            obj.release()
        self._ctx.disable_direct(GL_TEXTURE_CUBE_MAP_SEAMLESS)
