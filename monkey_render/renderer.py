"""Draws frames of a scene into arrays. Handed a GL context; creates none.

One framebuffer (RGBA32F colour, so values above 1.0 survive, and a depth texture) and all
programs are made once in ``__init__``; :meth:`render` is a pure function of the frame index.
"""
from __future__ import annotations

from dataclasses import dataclass

from pyglm import glm
import moderngl
import numpy as np

from monkey_render.effects import EFFECTS, Effect, FrameState
from monkey_render.errors import ConfigError, LimitError
from monkey_render.gl_context import GLContext
from monkey_render.gpu_assets import AssetCache
from monkey_render.scene import Scene
from monkey_render.cube_faces import skybox_faces
from monkey_render.shaders import ShaderLibrary
from monkey_render.skybox import Skybox
from monkey_render.transforms import projection_matrix, view_matrix


@dataclass(frozen=True, eq=False)
class Frame:
    """One rendered frame. ``rgba`` (h, w, 4) float32, linear and unclamped; ``depth`` (h, w)
    float32, view-space distance along the camera axis in scene units (``far`` where nothing
    was drawn). Row 0 is the top of the image."""

    index: int
    rgba: np.ndarray
    depth: np.ndarray


def check_size(size: tuple[int, int], max_size: tuple[int, int]) -> None:
    """Refuse sizes that are not positive or exceed the context's limit."""
    w, h = size
    if w <= 0 or h <= 0:
        raise ConfigError(f"size {w}x{h}: width and height must be positive")
    if w > max_size[0] or h > max_size[1]:
        raise LimitError(f"size {w}x{h} exceeds this context's largest frame, "
                         f"{max_size[0]}x{max_size[1]}")


class Renderer:
    """Renders ``scene`` at ``scene.output.size`` into float arrays."""

    def __init__(self, gl: GLContext, scene: Scene):
        self.gl = gl
        self.scene = scene
        self.size = tuple(scene.output.size)
        check_size(self.size, gl.max_frame_size())
        ctx = gl.ctx
        self._shaders = ShaderLibrary(gl)
        self._assets = AssetCache(ctx)
        self._effects: list[Effect] = []
        self._color = self._depth = self._fbo = None
        self._skybox: Skybox | None = None
        try:
            if scene.skybox is not None:
                self._skybox = Skybox(ctx, self._shaders, skybox_faces(scene.skybox))
            for obj in scene.objects:
                self._effects.append(EFFECTS[obj.effect](gl, self._shaders, self._assets, obj))
            self._color = ctx.texture(self.size, 4, dtype="f4")
            self._depth = ctx.depth_texture(self.size)
            self._fbo = ctx.framebuffer(color_attachments=[self._color],
                                        depth_attachment=self._depth)
        except BaseException:
            self.release()
            raise
        w, h = self.size
        self._view = view_matrix(scene.camera)
        self._projection = projection_matrix(scene.camera, w, h)

    def frame_state(self, k: int) -> FrameState:
        """The per-frame values of frame index ``k``."""
        return FrameState(c=self.scene.timeline.counter(k), view=self._view,
                          projection=self._projection,
                          camera_position=glm.vec3(*self.scene.camera.position),
                          skybox=self._skybox.texture if self._skybox is not None else None)

    def render(self, k: int) -> Frame:
        """Frame index ``k`` of the scene."""
        if k < 0:
            raise ConfigError(f"frame index {k} must not be negative")
        ctx = self.gl.ctx
        self._fbo.use()
        ctx.viewport = (0, 0, *self.size)
        ctx.enable_only(moderngl.DEPTH_TEST)  # depth test on, culling and blending off
        ctx.depth_func = "<"
        bg = self.scene.output.background
        self._fbo.clear(bg[0], bg[1], bg[2], 0.0, depth=1.0)
        state = self.frame_state(k)
        for effect in self._effects:
            effect.draw(state)
        if self._skybox is not None:
            self._skybox.draw(state)  # last: depth test LEQUAL fills only what is still empty
        w, h = self.size
        rgba = np.frombuffer(self._fbo.read(components=4, dtype="f4"), dtype="f4").reshape(h, w, 4)
        depth = np.frombuffer(self._depth.read(), dtype="f4").reshape(h, w)
        return Frame(k, np.ascontiguousarray(rgba[::-1]), self._linear_depth(depth[::-1]))

    def _linear_depth(self, d: np.ndarray) -> np.ndarray:
        near, far = self.scene.camera.near, self.scene.camera.far
        z_ndc = 2.0 * d.astype("f8") - 1.0
        linear = 2.0 * near * far / (far + near - z_ndc * (far - near))
        return np.where(d >= 1.0, far, linear).astype("f4")

    def release(self) -> None:
        """Release every GL object this renderer made; safe to call twice."""
        for effect in self._effects:
            effect.release()
        self._effects.clear()
        if self._skybox is not None:
            self._skybox.release()
        if self._fbo is not None:
            # moderngl re-binds the last framebuffer used after making a new one; binding a
            # deleted name is GL_INVALID_OPERATION, so leave the default one bound.
            self.gl.ctx.detect_framebuffer(0).use()
        for obj in (self._fbo, self._color, self._depth):
            if obj is not None:
                obj.release()
        self._fbo = self._color = self._depth = None
        self._assets.release()
        self._shaders.release()

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()
