"""Offscreen render targets sized and typed for what a frame is read back as.

A PNG frame is drawn into an 8-bit RGBA target: GL clamps and rounds each fragment to 8 bits
as it stores it (docs/performance.md shows this equals rounding the float frame), and the
read-back is exactly the bytes the file needs. An EXR frame is drawn into RGBA32F, so values
above 1.0 survive, with depth read back too. With ``samples > 1`` drawing goes to multisampled
renderbuffers that are resolved (averaged) into single-sample ones before reading.
"""
from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from monkey_render.errors import ConfigError, LimitError
from monkey_render.gl_context import GLContext


@dataclass(frozen=True)
class PixelFormat:
    """What a frame is read back as: colour ``dtype`` (``"u1"``: 8-bit, clamped and rounded by
    GL; ``"f4"``: float32, unclamped), ``channels`` (3 = RGB, 4 = RGBA) and whether window-space
    ``depth`` is read too."""

    dtype: str
    channels: int
    depth: bool

    def allocate(self, size: tuple[int, int]) -> "FrameBuffers":
        """Arrays for one frame of ``size`` (w, h) pixels in this format."""
        w, h = size
        depth = np.empty((h, w), "f4") if self.depth else None
        return FrameBuffers(np.empty((h, w, self.channels), self.dtype), depth)


RGB8 = PixelFormat("u1", 3, depth=False)
RGBA8 = PixelFormat("u1", 4, depth=False)
FLOAT_RGBA_Z = PixelFormat("f4", 4, depth=True)


@dataclass(frozen=True, eq=False)
class FrameBuffers:
    """One frame as read back: ``color`` (h, w, 3|4) and ``depth`` (h, w) float32 window-space
    depth in [0, 1] (1 where nothing was drawn) or None. Row 0 is the *bottom* of the image."""

    color: np.ndarray
    depth: np.ndarray | None


def check_samples(samples: int, max_samples: int) -> None:
    """Refuse a sample count below 1 or above the context's ``GL_MAX_SAMPLES``."""
    if samples < 1:
        raise ConfigError(f"samples {samples}: must be at least 1 (1 = no multisampling)")
    if samples > max_samples:
        raise LimitError(f"samples {samples} is above this context's GL_MAX_SAMPLES = "
                         f"{max_samples}")


class RenderTarget:
    """Framebuffers for drawing ``size`` (w, h) frames in ``pixels`` with ``samples`` samples."""

    def __init__(self, gl: GLContext, size: tuple[int, int], pixels: PixelFormat, samples: int = 1):
        self._gl = gl
        self.size = size
        self.pixels = pixels
        self.samples = samples
        ctx = gl.ctx
        storage = "f1" if pixels.dtype == "u1" else "f4"
        self._objects: list = []
        try:
            ms = samples if samples > 1 else 0
            self.draw_fbo = self._framebuffer(ctx, storage, ms)
            self.read_fbo = (self._framebuffer(ctx, storage, 0, with_depth=pixels.depth)
                             if samples > 1 else self.draw_fbo)
        except moderngl.Error as exc:
            # The advertised limits are not a promise: llvmpipe lists 16384x16384 but cannot
            # make a float target of that size.
            self.release()
            ctx.error  # noqa: B018 - reading it clears the error the failed allocation left
            w, h = size
            raise LimitError(f"size {w}x{h}: this context cannot make a {'float' if storage == 'f4' else '8-bit'} "
                             f"render target of that size ({' '.join(str(exc).split())})") from None
        except BaseException:
            self.release()
            raise

    def _framebuffer(self, ctx: moderngl.Context, storage: str, samples: int,
                     with_depth: bool = True) -> moderngl.Framebuffer:
        color = ctx.renderbuffer(self.size, 4, samples=samples, dtype=storage)
        self._objects.append(color)
        depth = ctx.depth_renderbuffer(self.size, samples=samples) if with_depth else None
        if depth is not None:
            self._objects.append(depth)
        fbo = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self._objects.append(fbo)
        return fbo

    def begin(self, background: tuple[float, float, float]) -> None:
        """Bind the drawing framebuffer and clear it to ``background`` (alpha 0) and depth 1."""
        self.draw_fbo.use()
        self._gl.ctx.viewport = (0, 0, *self.size)
        self.draw_fbo.clear(background[0], background[1], background[2], 0.0, depth=1.0)

    def finish(self) -> None:
        """Resolve the multisampled drawing into the read framebuffer (nothing at 1 sample)."""
        if self.read_fbo is not self.draw_fbo:
            self._gl.blit(self.draw_fbo, self.read_fbo, depth=self.pixels.depth)

    def read_into(self, buffers: FrameBuffers) -> None:
        """Read the finished frame into ``buffers`` (from :meth:`PixelFormat.allocate`)."""
        self.read_fbo.use()
        self._gl.read_pixels(buffers.color)
        if buffers.depth is not None:
            self._gl.read_pixels(buffers.depth, depth=True)

    def release(self) -> None:
        """Release every framebuffer and renderbuffer; safe to call twice."""
        if self._objects:
            # moderngl re-binds the last framebuffer used after making a new one; binding a
            # deleted name is GL_INVALID_OPERATION, so leave the default one bound.
            self._gl.ctx.detect_framebuffer(0).use()
        for obj in reversed(self._objects):
            obj.release()
        self._objects.clear()
