"""The Python API, for notebooks and scripts (docs/api.md). The CLI is built on the same
library calls; errors are the project's own exceptions (``monkey_render.errors``), with the
same messages the CLI prints.

    from monkey_render import api

    scene = api.load_scene("solar_system", set={"objects.0.solar_system.planets": 5})
    with api.Session() as session:
        image = session.frame(scene, 10)              # (h, w, 3) uint8
        session.render(scene, "out/solar.mp4", frames=120)
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterator, Mapping

import numpy as np

from monkey_render.frame_spec import FrameSet, frames_from, parse_frame_spec
from monkey_render.scene import Scene

__all__ = ["load_scene", "Session"]

RENDER_OPTIONS = {"format", "alpha", "png_compression", "exr_compression", "encoders",
                  "overwrite", "fps", "codec", "crf", "preset", "pix_fmt"}


def load_scene(spec: str = "coursework", set: Mapping[str, object] | None = None,
               size: tuple[int, int] | None = None, samples: int | None = None,
               mesh: str | None = None) -> Scene:
    """A packaged scene NAME or a scene file PATH, with ``set`` overrides (dotted keys, as
    ``--set``), and the output size, samples per pixel or mesh replaced."""
    from monkey_render.job import apply_overrides
    from monkey_render.overrides import toml_value
    from monkey_render.scene_loader import load_scene as load

    overrides = [f"{key}={toml_value(value)}" for key, value in (set or {}).items()]
    return apply_overrides(load(spec, overrides), size=size, mesh=mesh, samples=samples)


def _frames(frames) -> FrameSet:
    if isinstance(frames, FrameSet):
        return frames
    if isinstance(frames, int):
        return frames_from(0, frames)
    if isinstance(frames, str):
        return parse_frame_spec(frames)
    if isinstance(frames, range) and frames.step > 0 and len(frames):
        return FrameSet((frames,))
    return FrameSet.of(sorted(int(k) for k in frames))


class Session:
    """One GL context (``backend``, ``device`` as for the CLI) kept for every call; use it
    as a context manager, or call :meth:`close`."""

    def __init__(self, backend: str | None = None, device: str | int | None = None,
                 require_gpu: bool = False):
        from monkey_render.gl_context import ContextSpec

        self.gl = ContextSpec(backend, device, require_gpu).create()
        self._renderer = None
        self._key = None

    def _renderer_for(self, scene: Scene, pixels):
        from monkey_render.renderer import Renderer

        key = (scene, pixels)
        if self._key != key:
            if self._renderer is not None:
                self._renderer.release()
                self._renderer = None
            self._renderer = Renderer(self.gl, scene, pixels)
            self._key = key
        return self._renderer

    @staticmethod
    def _pixels(dtype: str, alpha: bool):
        from monkey_render.errors import ConfigError
        from monkey_render.targets import FLOAT_RGBA_Z, RGB8, RGBA8

        if dtype in ("uint8", "u1"):
            return RGBA8 if alpha else RGB8
        if dtype in ("float", "float32", "f4"):
            return FLOAT_RGBA_Z
        raise ConfigError(f"dtype {dtype!r}: choose uint8 or float")

    def frame(self, scene: Scene, k: int, dtype: str = "uint8", alpha: bool = False) -> np.ndarray:
        """Frame ``k`` of ``scene``, row 0 at the top: (h, w, 3) uint8 (RGBA (h, w, 4) with
        ``alpha``), exactly as a PNG frame holds it; or (h, w, 4) float32 RGBA, unclamped,
        with ``dtype="float"``, as an EXR frame holds it."""
        return self._renderer_for(scene, self._pixels(dtype, alpha)).render(int(k)).color

    def frames(self, scene: Scene, frames=120, dtype: str = "uint8",
               alpha: bool = False) -> Iterator[tuple[int, np.ndarray]]:
        """(k, image) for each frame of ``frames`` (a count, a range, a spec such as
        "0-100x5", or indices), as :meth:`frame` gives them."""
        for k in _frames(frames):
            yield k, self.frame(scene, k, dtype, alpha)

    def render(self, scene: Scene, output: str | Path, frames=120, **options):
        """Write frames to a folder, or a video when ``output`` ends in .mp4, .webm, .mov or
        .gif, as ``monkey-render render`` does (resuming from the folder's manifest).
        ``options``: format, alpha, png_compression, exr_compression, encoders, overwrite,
        fps, codec, crf, preset, pix_fmt. Returns the run's summary (rendered, skipped)."""
        from monkey_render.batch import build_job
        from monkey_render.errors import ConfigError
        from monkey_render.job import run

        unknown = set(options) - RENDER_OPTIONS
        if unknown:
            raise ConfigError(f"render option {sorted(unknown)[0]!r}: choose from "
                              f"{', '.join(sorted(RENDER_OPTIONS))}")
        if self._renderer is not None:  # the job makes its own renderer: free this one's
            self._renderer.release()
            self._renderer, self._key = None, None
        fs = _frames(frames)
        settings = {"output": str(output), "range": fs.spec(), **options}
        job = build_job(settings, Path.cwd(), 0, scene=scene)
        return run(self.gl, job)

    def close(self) -> None:
        """Release the renderer and the context; safe to call twice."""
        if self._renderer is not None:
            self._renderer.release()
            self._renderer = None
        self.gl.release()

    release = close

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
