"""Rendering a job to files: the library entry point the CLI calls.

A frame is a pure function of (scene, frame index), so any part of a job writes the same bytes
as the same frames of the whole job: this is what resuming, shards and workers rest on. A run
first checks everything that can be refused (options, meshes, GL limits) before touching the
output folder; then it reads the folder's manifests, refuses a folder that holds another
job's frames (unless ``overwrite``), skips every frame already in place with the size and
SHA-256 its manifest records, and renders the rest, appending each frame to its manifest.
"""
from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import msgspec

from monkey_render.errors import ConfigError, JobMismatchError, Terminated
from monkey_render.frame_loop import check_encoders, default_encoders
from monkey_render.frame_spec import FrameSet, frames_from
from monkey_render.identity import describe_difference, file_digest, identity_hash, job_identity
from monkey_render.manifest import (FrameRecord, ManifestWriter, check_frame, manifest_name,
                                    read_manifests, remove_manifests)
from monkey_render.mesh import load_mesh
from monkey_render.output_dir import FolderLock, prepare_outdir, remove_stale_temporaries
from monkey_render.progress import Progress
from monkey_render.scene import Scene
from monkey_render.transforms import check_frames
from monkey_render.video import VIDEO_FORMATS, VideoOptions
from monkey_render.writers import (DEFAULT_EXR_COMPRESSION, DEFAULT_PNG_COMPRESSION, FORMATS,
                                   ExrWriter, PngWriter, atomic_write, writer_for)


def frame_name(k: int, suffix: str) -> str:
    """``frame_KKKK.suffix``: at least 4 digits, more only when k needs them (Blender's ####),
    so names never depend on which frames a run renders."""
    return f"frame_{k:04d}.{suffix}"


@dataclass(frozen=True)
class RenderJob:
    """What to render: ``frames`` (a :class:`FrameSet`, or a count from index ``start``) of
    ``scene`` into ``outdir``; with ``shard = (i, n)`` only part i of n of them. ``encoders``
    encoder threads (None: one per CPU, at most 4); ``overwrite`` replaces another job's
    frames instead of refusing."""

    scene: Scene
    outdir: Path
    frames: FrameSet | int = 120
    start: int = 0
    format: str = "png"
    alpha: bool = False
    png_compression: str | int = DEFAULT_PNG_COMPRESSION
    exr_compression: str = DEFAULT_EXR_COMPRESSION
    encoders: int | None = None
    shard: tuple[int, int] | None = None
    overwrite: bool = False
    video: VideoOptions | None = None
    video_file: Path | None = None

    def __post_init__(self) -> None:
        if isinstance(self.frames, int):
            object.__setattr__(self, "frames", frames_from(self.start, self.frames))
        if self.video is not None:
            if self.video_file is None or self.video.format != self.format:
                raise ConfigError("a video job needs its video options and file")
            if self.shard is not None:
                raise ConfigError("--shard splits frame files; a video is one file: render its "
                                  "frames in shards, then 'monkey-render video FRAMEDIR OUT'")
            return
        if self.format not in FORMATS:
            raise ConfigError(f"unknown format {self.format!r}: choose one of "
                              f"{', '.join(FORMATS + VIDEO_FORMATS)}")
        if self.encoders is not None:
            check_encoders(self.encoders)
        if self.shard is not None:
            self.frames.shard(*self.shard)  # refuses a bad shard
        self.writer()  # refuses a bad compression before any work

    @property
    def indices(self) -> FrameSet:
        """The frames this run renders: all of ``frames``, or its shard."""
        return self.frames if self.shard is None else self.frames.shard(*self.shard)

    @property
    def encoder_threads(self) -> int:
        return self.encoders if self.encoders is not None else default_encoders()

    def frame_path(self, k: int) -> Path:
        return self.outdir / frame_name(k, self.format)

    def writer(self) -> PngWriter | ExrWriter:
        """The frame writer for this job's format and options (for a video: its options,
        whose ``pixels`` the renderer reads back)."""
        if self.video is not None:
            return self.video
        cam = self.scene.camera
        return writer_for(self.format, alpha=self.alpha, png_compression=self.png_compression,
                          exr_compression=self.exr_compression, near=cam.near, far=cam.far)

    @property
    def compression(self) -> str:
        """What decides the bytes besides the pixels: the compression, or the video's codec
        options."""
        if self.video is not None:
            v = self.video
            return json.dumps([v.codec, v.pix_fmt, v.fps, list(v.options)])
        return str(self.writer().compression)

    def render_key(self) -> str:
        """A hash of what decides the pixels and bytes, the renderer aside: workers keep one
        renderer per key."""
        text = json.dumps([msgspec.to_builtins(self.scene), self.format, self.alpha,
                           self.compression], sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()


@dataclass
class RunSummary:
    """How a run went: frames in this run, rendered now, skipped as already done."""

    job: str
    frames: int
    rendered: int = 0
    skipped: int = 0
    seconds: float = 0.0
    workers: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Plan:
    job: str
    identity: dict
    to_render: FrameSet
    skipped: tuple[tuple[int, Path], ...]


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


def make_job(scene: Scene, output: Path, frames: FrameSet, format: str | None = None,
             alpha: bool = False, fps: float | None = None, codec: str | None = None,
             crf: int | None = None, preset: str | None = None, pix_fmt: str | None = None,
             **options) -> RenderJob:
    """The RenderJob that writes ``frames`` of ``scene`` to ``output``: a folder of frames, or
    one video file when ``format`` (default: from ``output``'s suffix, else png) is mp4, webm,
    mov or gif, encoded with ``fps`` (default: the scene's), ``codec``, ``crf``, ``preset`` and
    ``pix_fmt``. ``options`` are RenderJob's other fields (compressions, encoders, shard,
    overwrite). The CLI, batch files and the Python API all build their jobs here."""
    from monkey_render.video import video_options

    output = Path(output)
    suffix = output.suffix.lower().lstrip(".")
    fmt = (format or (suffix if suffix in VIDEO_FORMATS else "png")).lower()
    if fmt in VIDEO_FORMATS:
        if suffix != fmt:
            example = (output / f"solar.{fmt}") if not suffix else output.with_suffix(f".{fmt}")
            raise ConfigError(f"--format {fmt} writes one video file: give OUTPUT as a file "
                              f"such as {example}")
        options.update(video=video_options(fmt, fps or scene.timeline.fps, codec, crf, preset,
                                           pix_fmt, alpha),
                       video_file=output)
        output = output.parent
    job = RenderJob(scene=scene, outdir=output, frames=frames, format=fmt, alpha=alpha, **options)
    validate_meshes(scene)
    return job


def validate_meshes(scene: Scene) -> None:
    """Load every mesh once so a bad mesh file is reported before any GL work or output."""
    for obj in scene.objects:
        load_mesh(obj.mesh)


def validate_job(job: RenderJob) -> None:
    """What can be checked without GL: meshes, and numbers that overflow at some frame."""
    validate_meshes(job.scene)
    if len(job.indices):
        check_frames(job.scene, min(r[0] for r in job.indices.ranges), job.indices.last)


def plan_run(job: RenderJob, identity: dict, digest: str) -> Plan:
    """Decide what to render in the prepared, locked output folder (see the module
    docstring)."""
    remove_stale_temporaries(job.outdir)
    state = read_manifests(job.outdir)
    others = [h for h in state.identities if h != digest]
    if others and not job.overwrite:
        raise JobMismatchError(
            f"{job.outdir}: holds frames of another job ("
            f"{describe_difference(state.identities[others[0]], identity)}); "
            "use another folder, or --overwrite to render this job over them")
    if job.overwrite:
        remove_manifests(state)
        return Plan(digest, identity, job.indices, ())
    todo, skipped = [], []
    for k in job.indices:
        record = state.record(digest, k)
        if record is not None and record.file == job.frame_path(k).name \
                and check_frame(job.outdir, record) is None:
            skipped.append((k, job.frame_path(k)))
        else:
            todo.append(k)
    return Plan(digest, identity, FrameSet.of(todo), tuple(skipped))


def run_job(job: RenderJob, executor, progress: Progress | None = None) -> RunSummary:
    """Render ``job`` with ``executor`` (``executors``), resuming from the folder's manifests."""
    progress = progress if progress is not None else Progress()
    validate_job(job)
    renderer = executor.prepare(job)
    identity = job_identity(job.scene, job.format, job.alpha, job.compression, renderer)
    digest = identity_hash(identity)
    prepare_outdir(job.outdir)
    with FolderLock(job.outdir, digest):
        return _run_planned(job, executor, progress, renderer, plan_run(job, identity, digest))


def _run_planned(job: RenderJob, executor, progress: Progress, renderer: str,
                 plan: Plan) -> RunSummary:
    summary = RunSummary(plan.job, len(job.indices), skipped=len(plan.skipped))
    t0 = time.perf_counter()
    shard = None if job.shard is None else f"{job.shard[0]}/{job.shard[1]}"
    progress.start(plan.job, summary.frames, list(plan.skipped), outdir=str(job.outdir),
                   shard=shard, renderer=renderer)
    status = "failed"
    try:
        with ManifestWriter(job.outdir / manifest_name(job.shard)) as manifest:
            manifest.job(plan.job, plan.identity, job.frames, shard)

            def on_frame(k: int, name: str, size: int, digest: str, seconds: float) -> None:
                manifest.frame(FrameRecord(plan.job, k, name, size, digest))
                summary.rendered += 1
                progress.frame(k, job.outdir / name, seconds)

            if len(plan.to_render):
                summary.workers = executor.render(job, plan.job, plan.to_render, on_frame)
        status = "ok"
    except (KeyboardInterrupt, Terminated):
        status = "interrupted"
        raise
    finally:
        summary.seconds = time.perf_counter() - t0
        progress.end(status, summary.rendered, summary.skipped, summary.seconds,
                     workers=summary.workers)
        progress.close()
    return summary


def video_manifest(path: Path) -> Path:
    """The manifest beside a video: ``solar.mp4.manifest.jsonl``."""
    return path.with_name(path.name + ".manifest.jsonl")


def _video_entries(path: Path) -> list[dict]:
    """The lines of the manifest beside video ``path`` (none when it is missing or damaged)."""
    try:
        return [json.loads(line) for line in video_manifest(path).read_text().splitlines()]
    except (OSError, ValueError):
        return []


def _finished_video(path: Path, entries: list[dict], digest: str) -> bool:
    """Whether ``path`` is job ``digest``'s finished video, as its manifest ``entries`` say."""
    record = next((e for e in reversed(entries) if e.get("type") == "video"), None)
    if record is None or record.get("job") != digest or not path.is_file():
        return False
    return path.stat().st_size == record.get("size") and file_digest(path) == record.get("sha256")


def run_video_job(job: RenderJob, executor, progress: Progress | None = None) -> RunSummary:
    """Render ``job``'s frames straight into its video file, in this process (the executor
    must be a LocalExecutor). A finished video of the same job is kept, not made again."""
    progress = progress if progress is not None else Progress()
    validate_job(job)
    renderer = executor.prepare(job)
    identity = job_identity(job.scene, job.format, job.alpha, job.compression, renderer)
    digest = identity_hash(identity)
    path = job.video_file
    prepare_outdir(path.parent)
    with FolderLock(path.parent, digest, scope=path.name):
        remove_stale_temporaries(path.parent)
        return _run_video(job, executor, progress, renderer, identity, digest)


def _run_video(job: RenderJob, executor, progress: Progress, renderer: str, identity: dict,
               digest: str) -> RunSummary:
    from monkey_render.video import VideoWriter

    path = job.video_file
    summary = RunSummary(digest, len(job.indices))
    manifest = video_manifest(path)
    entries = _video_entries(path)
    if _finished_video(path, entries, digest) and not job.overwrite:
        summary.skipped = summary.frames
        progress.start(digest, summary.frames, [(k, path) for k in job.indices],
                       output=str(path), renderer=renderer)
        progress.end("ok", 0, summary.skipped, 0.0)
        progress.close()
        return summary
    if path.exists() and not job.overwrite and not any(e.get("job") == digest for e in entries):
        raise JobMismatchError(f"{path}: exists and is not this job's video; use --overwrite "
                               "to replace it")
    progress.start(digest, summary.frames, [], output=str(path), renderer=renderer)
    t0 = time.perf_counter()
    status = "failed"
    writer = VideoWriter(path, job.video, tuple(job.scene.output.size))
    try:
        def on_frame(k: int, _path: Path, _written, seconds: float) -> None:
            summary.rendered += 1
            progress.frame(k, path, seconds)

        executor.render_into(job, job.indices, writer, on_frame)
        size, sha = writer.finish()
        # The manifest first, then the video: a kill in between leaves a manifest of a video
        # that is not there, which the next run simply makes again.
        lines = [{"type": "job", "job": digest, "identity": identity,
                  "frames": job.frames.spec(), "shard": None},
                 {"type": "video", "job": digest, "file": path.name,
                  "frames": summary.rendered, "size": size, "sha256": sha}]
        text = "".join(json.dumps(line) + "\n" for line in lines)
        atomic_write(manifest, lambda tmp: tmp.write_text(text, encoding="utf-8"))
        writer.commit()
        status = "ok"
    except (KeyboardInterrupt, Terminated):
        status = "interrupted"
        writer.abort()
        raise
    except BaseException:
        writer.abort()
        raise
    finally:
        summary.seconds = time.perf_counter() - t0
        progress.end(status, summary.rendered, 0, summary.seconds)
        progress.close()
    return summary


def run(gl, job: RenderJob, progress: Progress | None = None) -> RunSummary:
    """Render ``job`` (frames or a video) in this process with context ``gl``."""
    from monkey_render.executors import LocalExecutor

    executor = LocalExecutor(gl)
    try:
        if job.video is not None:
            return run_video_job(job, executor, progress)
        return run_job(job, executor, progress)
    finally:
        executor.close()
