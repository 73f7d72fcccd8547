"""Draws frames of a scene. Handed a GL context; creates none.

The render target (typed for what frames are read back as: 8-bit for PNG, float plus depth for
EXR; see ``targets``) and all programs are made once in ``__init__``; drawing frame k is a
pure function of k. :meth:`draw` then :meth:`read_into` is the frame loop's path (no
allocation, no flip); :meth:`render` returns a :class:`Frame` for tests and scripts.
"""
from __future__ import annotations

from dataclasses import dataclass

from pyglm import glm
import moderngl
import numpy as np

from monkey_render.effects import EFFECTS, Effect, FrameState
from monkey_render.errors import ConfigError, LimitError
from monkey_render.gl_context import GL_MAX_SAMPLES, GLContext
from monkey_render.gpu_assets import AssetCache
from monkey_render.scene import Scene
from monkey_render.cube_faces import skybox_faces
from monkey_render.shaders import ShaderLibrary
from monkey_render.skybox import Skybox
from monkey_render.targets import FLOAT_RGBA_Z, FrameBuffers, PixelFormat, RenderTarget, check_samples
from monkey_render.transforms import check_camera, linear_depth, projection_matrix, view_matrix


@dataclass(frozen=True, eq=False)
class Frame:
    """One rendered frame, row 0 at the top. ``color`` (h, w, 3|4): float32, unclamped, for the
    float pixel format, uint8 (clamped and rounded) for the 8-bit ones; ``depth`` (h, w)
    float32, view-space distance along the camera axis in scene units (``far`` where nothing
    was drawn), or None when the pixel format reads no depth."""

    index: int
    color: np.ndarray
    depth: np.ndarray | None


def check_size(size: tuple[int, int], max_size: tuple[int, int]) -> None:
    """Refuse sizes that are not positive or exceed the context's limit."""
    w, h = size
    if w <= 0 or h <= 0:
        raise ConfigError(f"size {w}x{h}: width and height must be positive")
    if w > max_size[0] or h > max_size[1]:
        raise LimitError(f"size {w}x{h} exceeds this context's largest frame, "
                         f"{max_size[0]}x{max_size[1]}")


class Renderer:
    """Renders ``scene`` at ``scene.output.size`` with ``scene.output.samples`` samples per
    pixel, read back as ``pixels`` (default: float32 RGBA and depth)."""

    def __init__(self, gl: GLContext, scene: Scene, pixels: PixelFormat = FLOAT_RGBA_Z):
        self.gl = gl
        self.scene = scene
        self.pixels = pixels
        self.size = tuple(scene.output.size)
        check_size(self.size, gl.max_frame_size())
        check_samples(scene.output.samples, gl.get_integer(GL_MAX_SAMPLES))
        check_camera(scene.camera, *self.size)
        ctx = gl.ctx
        self._shaders = ShaderLibrary(gl)
        self._assets = AssetCache(ctx)
        self._effects: list[Effect] = []
        self._target: RenderTarget | None = None
        self._skybox: Skybox | None = None
        try:
            if scene.skybox is not None:
                self._skybox = Skybox(ctx, self._shaders, skybox_faces(scene.skybox))
            for obj in scene.objects:
                self._effects.append(EFFECTS[obj.effect](gl, self._shaders, self._assets, obj))
            self._target = RenderTarget(gl, self.size, pixels, scene.output.samples)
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

    def draw(self, k: int) -> None:
        """Draw frame index ``k`` (and resolve it, when multisampled), ready to read."""
        if k < 0:
            raise ConfigError(f"frame index {k} must not be negative")
        ctx = self.gl.ctx
        ctx.enable_only(moderngl.DEPTH_TEST)  # depth test on, culling and blending off
        ctx.depth_func = "<"
        self._target.begin(self.scene.output.background)
        state = self.frame_state(k)
        for effect in self._effects:
            effect.draw(state)
        if self._skybox is not None:
            self._skybox.draw(state)  # last: depth test LEQUAL fills only what is still empty
        self._target.finish()

    def read_into(self, buffers: FrameBuffers) -> None:
        """Read the frame last drawn into ``buffers`` (``self.pixels.allocate(self.size)``);
        rows bottom-up, as GL stores them. Waits for the driver, with the GIL released."""
        self._target.read_into(buffers)

    def render(self, k: int) -> Frame:
        """Frame index ``k`` as a :class:`Frame` (new arrays, row 0 at the top)."""
        buffers = self.pixels.allocate(self.size)
        self.draw(k)
        self.read_into(buffers)
        cam = self.scene.camera
        depth = None if buffers.depth is None else linear_depth(buffers.depth[::-1], cam.near, cam.far)
        return Frame(k, np.ascontiguousarray(buffers.color[::-1]), depth)

    def release(self) -> None:
        """Release every GL object this renderer made; safe to call twice."""
        for effect in self._effects:
            effect.release()
        self._effects.clear()
        if self._skybox is not None:
            self._skybox.release()
        if self._target is not None:
            self._target.release()
        self._assets.release()
        self._shaders.release()

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.release()
