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
    if job.video is not None:
        return _run_video_bench(gl, job, scene_name, warmup)
    writer = job.writer()
    result = _result(gl, job, scene_name, str(writer.compression), job.encoder_threads, warmup)
    indices = job.indices
    with Renderer(gl, job.scene, writer.pixels) as renderer, \
            tempfile.TemporaryDirectory(prefix="monkey-render-bench-") as tmp:
        buffers = writer.pixels.allocate(renderer.size)
        _render_only(renderer, buffers, range(warmup))
        before = _render_only(renderer, buffers, indices)

        outdir = Path(tmp) / "frames"
        outdir.mkdir()
        t0 = time.perf_counter()
        written = render_frames(renderer, writer, indices,
                                lambda k: outdir / f"frame_{k:06d}.{writer.suffix}",
                                result.encoders)
        result.end_to_end_fps = written / (time.perf_counter() - t0)
        result.bytes_per_frame = sum(p.stat().st_size for p in outdir.iterdir()) / written

        after = _render_only(renderer, buffers, indices)
        result.render_only_fps = (before + after) / 2

        serial = Path(tmp) / "serial"
        serial.mkdir()
        _stages(gl, renderer, buffers, writer, indices, serial, result)
    return result


def _result(gl, job: RenderJob, scene_name: str, compression: str, encoders: int,
            warmup: int) -> BenchResult:
    return BenchResult(scene=scene_name, size=tuple(job.scene.output.size), format=job.format,
                       samples=job.scene.output.samples, compression=compression,
                       encoders=encoders, frames=len(job.indices), warmup=warmup,
                       environment=environment(gl))


def _run_video_bench(gl: GLContext, job: RenderJob, scene_name: str, warmup: int) -> BenchResult:
    v = job.video
    codec = (f"{v.codec} {v.pix_fmt}" + (f" crf {v.crf}" if v.crf is not None else "")
             + (f" {v.preset}" if v.preset else ""))
    result = _result(gl, job, scene_name, codec, 1, warmup)
    indices = job.indices
    with Renderer(gl, job.scene, v.pixels) as renderer, \
            tempfile.TemporaryDirectory(prefix="monkey-render-bench-") as tmp:
        buffers = v.pixels.allocate(renderer.size)
        _render_only(renderer, buffers, range(warmup))
        before = _render_only(renderer, buffers, indices)
        from monkey_render.video import VideoWriter

        path = Path(tmp) / f"e2e.{job.format}"
        t0 = time.perf_counter()
        video = VideoWriter(path, v, tuple(job.scene.output.size))
        written = render_frames(renderer, video, indices, lambda k: path, 1)
        size, _ = video.close()
        result.end_to_end_fps = written / (time.perf_counter() - t0)
        result.bytes_per_frame = size / written
        after = _render_only(renderer, buffers, indices)
        result.render_only_fps = (before + after) / 2
        stages = _VideoStages(Path(tmp) / f"serial.{job.format}", job)
        _stages(gl, renderer, buffers, stages, indices, Path(tmp), result)
        stages.video.abort()
    return result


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
