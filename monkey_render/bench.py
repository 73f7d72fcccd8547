"""``monkey-render bench``: where a frame's time goes, and how close the frame loop runs to the
render pass.

Two throughputs, measured side by side in one process on one renderer:

- **render-only**: draw and read back exactly the bytes the format needs (8-bit RGB for PNG,
  float RGBA and depth for EXR), nothing encoded or written. Measured before and after the
  end-to-end run; the mean is reported, so drift on a shared machine shows in both.
- **end-to-end**: what ``monkey-render render`` does once set up: the pipelined frame loop
  with its encoder threads, files written (atomically) into a temporary folder.

Per-frame stage times come from a separate serial pass: draw (to ``glFinish``), read back,
convert, encode, write. The temporary folder is removed afterwards.
"""
from __future__ import annotations

import importlib.metadata
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from monkey_render import __version__
from monkey_render.frame_loop import render_frames, usable_cpus
from monkey_render.gl_context import GLContext
from monkey_render.job import RenderJob, validate_meshes
from monkey_render.renderer import Renderer

PACKAGES = ("moderngl", "glcontext", "numpy", "pillow", "fpng", "OpenEXR", "OpenImageIO")


@dataclass
class BenchResult:
    """Milliseconds per frame for each stage, frames per second for both throughputs."""

    scene: str
    size: tuple[int, int]
    format: str
    samples: int
    compression: str
    encoders: int
    frames: int
    warmup: int
    draw_ms: float = 0.0
    readback_ms: float = 0.0
    convert_ms: float = 0.0
    encode_ms: float = 0.0
    write_ms: float = 0.0
    bytes_per_frame: float = 0.0
    render_only_fps: float = 0.0
    end_to_end_fps: float = 0.0
    environment: dict = field(default_factory=dict)

    @property
    def ratio(self) -> float:
        """End-to-end throughput as a share of the render-only throughput."""
        return self.end_to_end_fps / self.render_only_fps if self.render_only_fps else 0.0

    def as_dict(self) -> dict:
        data = asdict(self)
        data["size"] = list(self.size)
        data["ratio"] = round(self.ratio, 4)
        return data


def environment(gl: GLContext) -> dict:
    """Backend, GL strings, CPU count and package versions, for the record."""
    desc = gl.describe()
    versions = {"monkey-render": __version__}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return {"backend": desc["backend"], "device": desc["device"], "vendor": desc["vendor"],
            "renderer": desc["renderer"], "gl_version": desc["version"],
            "cpus": usable_cpus(), "packages": versions}


def _render_only(renderer: Renderer, buffers, indices) -> float:
    """Frames per second of draw + read back alone."""
    t0 = time.perf_counter()
    for k in indices:
        renderer.draw(k)
        renderer.read_into(buffers)
    return len(indices) / (time.perf_counter() - t0)


class _VideoStages:
    """A video as the bench's stages: convert is a flipped view, encode appends the frame to
    the video (PyAV converts to YUV and encodes in that call), store does nothing."""

    def __init__(self, path: Path, job: RenderJob):
        from monkey_render.video import VideoWriter

        self.suffix = job.format
        self.video = VideoWriter(path, job.video, tuple(job.scene.output.size))

    def convert(self, buffers):
        return buffers.color[::-1]

    def encode(self, image):
        self.video.add(image)

    def store(self, encoded, path) -> None:
        pass


def run_bench(gl: GLContext, job: RenderJob, scene_name: str, warmup: int = 10) -> BenchResult:
    """Benchmark ``job`` (its scene, size, format, samples, compression and encoders; its
    outdir is ignored: frames go to a temporary folder, removed afterwards). For a video
    job, end-to-end is the frames encoded into one video file, with one encoder thread."""
    validate_meshes(job.scene)
    v = job.video
    if v is not None:
        writer, pixels, encoders = None, v.pixels, 1
        compression = (f"{v.codec} {v.pix_fmt}" + (f" crf {v.crf}" if v.crf is not None else "")
                       + (f" {v.preset}" if v.preset else ""))
    else:
        writer = job.writer()
        pixels, encoders, compression = writer.pixels, job.encoder_threads, str(writer.compression)
    result = BenchResult(scene=scene_name, size=tuple(job.scene.output.size), format=job.format,
                         samples=job.scene.output.samples, compression=compression,
                         encoders=encoders, frames=len(job.indices), warmup=warmup,
                         environment=environment(gl))
    indices = job.indices
    with Renderer(gl, job.scene, pixels) as renderer, \
            tempfile.TemporaryDirectory(prefix="monkey-render-bench-") as tmp:
        tmp = Path(tmp)
        buffers = pixels.allocate(renderer.size)
        _render_only(renderer, buffers, range(warmup))
        before = _render_only(renderer, buffers, indices)
        t0 = time.perf_counter()
        written, size = _end_to_end(renderer, job, writer, tmp, encoders)
        result.end_to_end_fps = written / (time.perf_counter() - t0)
        result.bytes_per_frame = size / written
        after = _render_only(renderer, buffers, indices)
        result.render_only_fps = (before + after) / 2
        stages = writer if writer is not None else _VideoStages(tmp / f"serial.{job.format}", job)
        (tmp / "serial").mkdir()
        _stages(gl, renderer, buffers, stages, indices, tmp / "serial", result)
        if writer is None:
            stages.video.abort()
    return result


def _end_to_end(renderer: Renderer, job: RenderJob, writer, tmp: Path,
                encoders: int) -> tuple[int, int]:
    """The pipelined frame loop into ``tmp``: (frames written, bytes written)."""
    if writer is None:
        from monkey_render.video import VideoWriter

        path = tmp / f"e2e.{job.format}"
        video = VideoWriter(path, job.video, tuple(job.scene.output.size))
        written = render_frames(renderer, video, job.indices, lambda k: path, 1)
        return written, video.close()[0]
    outdir = tmp / "frames"
    outdir.mkdir()
    written = render_frames(renderer, writer, job.indices,
                            lambda k: outdir / f"frame_{k:06d}.{writer.suffix}", encoders)
    return written, sum(p.stat().st_size for p in outdir.iterdir())


def _stages(gl, renderer, buffers, writer, indices, folder: Path, result: BenchResult) -> None:
    """The serial pass: each stage of each frame timed on its own, into ``result``."""
    stages = dict(draw=0.0, readback=0.0, convert=0.0, encode=0.0, write=0.0)
    for k in indices:
        t0 = time.perf_counter()
        renderer.draw(k)
        gl.finish()
        t1 = time.perf_counter()
        renderer.read_into(buffers)
        t2 = time.perf_counter()
        converted = writer.convert(buffers)
        t3 = time.perf_counter()
        encoded = writer.encode(converted)
        t4 = time.perf_counter()
        writer.store(encoded, folder / f"frame_{k:06d}.{writer.suffix}")
        t5 = time.perf_counter()
        for name, dt in zip(stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            stages[name] += dt
    n = len(indices)
    result.draw_ms, result.readback_ms, result.convert_ms, result.encode_ms, result.write_ms = (
        1000 * stages[name] / n for name in stages)


def format_result(r: BenchResult) -> str:
    """The human-readable report."""
    env = r.environment
    w, h = r.size
    lines = [
        f"monkey-render bench: {r.scene}, {w}x{h}, {r.format} ({r.compression}), "
        f"{r.samples} sample{'s' if r.samples != 1 else ''}, {r.frames} frames after {r.warmup} warm-up",
        f"renderer: {env['renderer']} ({env['backend']}, device {env['device'] or '-'}); "
        f"{env['cpus']} CPUs; {r.encoders} encoder thread{'s' if r.encoders != 1 else ''}",
        "per frame (serial pass):",
        f"  draw       {r.draw_ms:8.2f} ms",
        f"  read back  {r.readback_ms:8.2f} ms",
        f"  convert    {r.convert_ms:8.2f} ms",
        f"  encode     {r.encode_ms:8.2f} ms" + ("   (OpenEXR compresses while writing: see write)"
                                                  if r.format == "exr" else
                                                  "   (to YUV and the codec, muxed)"
                                                  if r.format in ("mp4", "webm", "mov", "gif") else ""),
        f"  write      {r.write_ms:8.2f} ms   ({r.bytes_per_frame / 1024:.0f} KiB per frame)",
        f"render-only  {r.render_only_fps:8.1f} frames/s  (draw + read back)",
        f"end-to-end   {r.end_to_end_fps:8.1f} frames/s  (pipelined, files written)",
        f"ratio        {r.ratio:8.2f}      end-to-end / render-only",
    ]
    return "\n".join(lines)
