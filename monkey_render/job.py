"""Rendering a run of frames to files: the library entry point the CLI calls.

A frame is a pure function of (scene, frame index), so any sub-range of a run writes the
same bytes as the same frames of the whole run, which is what resuming and sharding need.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import msgspec

from monkey_render.errors import ConfigError
from monkey_render.frame_loop import check_encoders, default_encoders, render_frames
from monkey_render.gl_context import GLContext
from monkey_render.mesh import load_mesh
from monkey_render.output_dir import prepare_outdir
from monkey_render.renderer import Renderer
from monkey_render.scene import Scene
from monkey_render.writers import (DEFAULT_EXR_COMPRESSION, DEFAULT_PNG_COMPRESSION, FORMATS,
                                   ExrWriter, PngWriter, writer_for)


@dataclass(frozen=True)
class RenderJob:
    """What to render: ``frames`` frames from index ``start`` into ``outdir``, with
    ``encoders`` encoder threads (None: one per CPU, at most 4)."""

    scene: Scene
    outdir: Path
    frames: int = 120
    start: int = 0
    format: str = "png"
    alpha: bool = False
    png_compression: str | int = DEFAULT_PNG_COMPRESSION
    exr_compression: str = DEFAULT_EXR_COMPRESSION
    encoders: int | None = None

    def __post_init__(self) -> None:
        if self.frames <= 0:
            raise ConfigError(f"frames {self.frames}: must be at least 1")
        if self.start < 0:
            raise ConfigError(f"start {self.start}: must not be negative")
        if self.format not in FORMATS:
            raise ConfigError(f"unknown format {self.format!r}: choose one of {', '.join(FORMATS)}")
        if self.encoders is not None:
            check_encoders(self.encoders)
        self.writer()  # refuses a bad compression before any work

    @property
    def indices(self) -> range:
        return range(self.start, self.start + self.frames)

    @property
    def encoder_threads(self) -> int:
        return self.encoders if self.encoders is not None else default_encoders()

    def frame_path(self, k: int) -> Path:
        """``outdir/frame_KKKK.ext``: k zero-padded to 4 digits, more when the run needs them."""
        digits = max(4, len(str(self.indices[-1])))
        return self.outdir / f"frame_{k:0{digits}d}.{self.format}"

    def writer(self) -> PngWriter | ExrWriter:
        """The frame writer for this job's format and options."""
        cam = self.scene.camera
        return writer_for(self.format, alpha=self.alpha, png_compression=self.png_compression,
                          exr_compression=self.exr_compression, near=cam.near, far=cam.far)


def apply_overrides(scene: Scene, size: tuple[int, int] | None = None,
                    mesh: str | None = None, samples: int | None = None) -> Scene:
    """``scene`` with the output size, the samples per pixel and/or every object's mesh
    replaced (the renderer checks size and samples against the context)."""
    output = scene.output
    if size is not None:
        w, h = size
        output = msgspec.structs.replace(output, size=(int(w), int(h)))
    if samples is not None:
        output = msgspec.structs.replace(output, samples=int(samples))
    scene = msgspec.structs.replace(scene, output=output)
    if mesh is not None:
        scene = msgspec.structs.replace(
            scene, objects=tuple(msgspec.structs.replace(o, mesh=mesh) for o in scene.objects))
    return scene


def validate_meshes(scene: Scene) -> None:
    """Load every mesh once so a bad mesh file is reported before any GL work or output."""
    for obj in scene.objects:
        load_mesh(obj.mesh)


def run(gl: GLContext, job: RenderJob,
        on_frame: Callable[[int, Path], None] | None = None) -> int:
    """Render and write the whole job; returns how many frames were written.

    Everything that can be refused (meshes, sizes, samples, planet limits, the output folder)
    is checked before the first frame is written; ``on_frame(k, path)`` is called after
    each frame is in place."""
    validate_meshes(job.scene)
    writer = job.writer()
    with Renderer(gl, job.scene, writer.pixels) as renderer:
        prepare_outdir(job.outdir)
        return render_frames(renderer, writer, job.indices, job.frame_path,
                             job.encoder_threads, on_frame)
