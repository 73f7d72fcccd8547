"""Rendering a run of frames to files: the library entry point the CLI calls.

A frame is a pure function of (scene, frame index), so any sub-range of a run writes the
same bytes as the same frames of the whole run, which is what resuming and sharding need.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import msgspec

from monkey_render.errors import ConfigError
from monkey_render.gl_context import GLContext
from monkey_render.mesh import load_mesh
from monkey_render.output_dir import prepare_outdir
from monkey_render.renderer import Frame, Renderer
from monkey_render.scene import Scene
from monkey_render.writers import FORMATS, write_exr, write_png


@dataclass(frozen=True)
class RenderJob:
    """What to render: ``frames`` frames from index ``start`` into ``outdir``."""

    scene: Scene
    outdir: Path
    frames: int = 120
    start: int = 0
    format: str = "png"
    alpha: bool = False

    def __post_init__(self) -> None:
        if self.frames <= 0:
            raise ConfigError(f"frames {self.frames}: must be at least 1")
        if self.start < 0:
            raise ConfigError(f"start {self.start}: must not be negative")
        if self.format not in FORMATS:
            raise ConfigError(f"unknown format {self.format!r}: choose one of {', '.join(FORMATS)}")

    @property
    def indices(self) -> range:
        return range(self.start, self.start + self.frames)

    def frame_path(self, k: int) -> Path:
        """``outdir/frame_KKKK.ext``: k zero-padded to 4 digits, more when the run needs them."""
        digits = max(4, len(str(self.indices[-1])))
        return self.outdir / f"frame_{k:0{digits}d}.{self.format}"


def apply_overrides(scene: Scene, size: tuple[int, int] | None = None,
                    mesh: str | None = None) -> Scene:
    """``scene`` with the output size and/or every object's mesh replaced (the renderer
    checks the size against the context)."""
    if size is not None:
        w, h = size
        scene = msgspec.structs.replace(
            scene, output=msgspec.structs.replace(scene.output, size=(int(w), int(h))))
    if mesh is not None:
        scene = msgspec.structs.replace(
            scene, objects=tuple(msgspec.structs.replace(o, mesh=mesh) for o in scene.objects))
    return scene


def validate_meshes(scene: Scene) -> None:
    """Load every mesh once so a bad mesh file is reported before any GL work or output."""
    for obj in scene.objects:
        load_mesh(obj.mesh)


def write_frame(job: RenderJob, frame: Frame) -> Path:
    """Write ``frame`` where ``job`` says, atomically; returns the path."""
    path = job.frame_path(frame.index)
    if job.format == "exr":
        write_exr(path, frame.rgba, frame.depth)
    else:
        write_png(path, frame.rgba, alpha=job.alpha)
    return path


def iter_render(gl: GLContext, job: RenderJob) -> Iterator[Path]:
    """Validate, set up once, then render and write each frame, yielding each path written.

    Everything that can be refused (meshes, sizes, planet limits, the output folder) is
    checked before the first frame is written."""
    validate_meshes(job.scene)
    with Renderer(gl, job.scene) as renderer:
        prepare_outdir(job.outdir)
        for k in job.indices:
            yield write_frame(job, renderer.render(k))


def run(gl: GLContext, job: RenderJob, on_frame: Callable[[Path], None] | None = None) -> list[Path]:
    """Render the whole job; ``on_frame`` is called after each frame is in place."""
    written = []
    for path in iter_render(gl, job):
        written.append(path)
        if on_frame is not None:
            on_frame(path)
    return written
