"""What a worker process runs: chunks of frames, for ``--jobs`` (a spawn process pool) and
``--dask`` (Dask workers) alike.

A GL context belongs to the thread that made it, so each worker thread makes one context, on
its first task, and keeps it with its compiled programs (a renderer per job) for every later
task: never a context per task. Dask workers must run one thread (``--nthreads 1``); a task on
a worker with more is refused.
"""
from __future__ import annotations

import os
import socket
import threading
from dataclasses import dataclass
from pathlib import Path

from monkey_render.errors import ConfigError
from monkey_render.frame_loop import render_frames
from monkey_render.gl_context import ContextSpec

_contexts: dict[int, object] = {}
_renderers: dict[int, tuple[str, object, object]] = {}  # thread -> (render key, renderer, writer)
_created = 0


@dataclass(frozen=True)
class ChunkTask:
    """Render ``indices`` of ``job`` (a RenderJob) with a context made as ``context`` says."""

    job: object
    indices: tuple[int, ...]
    context: ContextSpec
    encoders: int


@dataclass(frozen=True)
class ChunkResult:
    """Each frame written as (index, file name, size, sha256, seconds); who wrote them."""

    frames: tuple[tuple[int, str, int, str, float], ...]
    worker: str
    contexts: int
    renderer: str


def worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _refuse_threaded_dask_worker() -> None:
    try:
        from distributed import get_worker
        worker = get_worker()
    except (ImportError, ValueError):
        return  # not inside a Dask worker
    nthreads = getattr(getattr(worker, "state", worker), "nthreads", 1)
    if nthreads != 1:
        raise ConfigError(f"Dask worker {worker.address} runs {nthreads} threads; a GL context "
                          "belongs to one thread: start workers with 'dask worker --nthreads 1'")


def _context(spec: ContextSpec):
    global _created
    _refuse_threaded_dask_worker()
    thread = threading.get_ident()
    gl = _contexts.get(thread)
    if gl is None:
        gl = _contexts[thread] = spec.create()
        _created += 1
    return gl


def _renderer(job, spec: ContextSpec):
    """This thread's (context, renderer, writer) for ``job``, made on first use."""
    from monkey_render.renderer import Renderer

    gl = _context(spec)
    thread = threading.get_ident()
    key = job.render_key()
    cached = _renderers.get(thread)
    if cached is None or cached[0] != key:
        if cached is not None:
            _renderers.pop(thread)
            cached[1].release()  # one job at a time per thread: free the previous one's GL objects
        writer = job.writer()
        renderer = Renderer(gl, job.scene, writer.pixels)
        cached = _renderers[thread] = (key, renderer, writer)
    return gl, cached[1], cached[2]


def prepare_renderer(job, spec: ContextSpec) -> str:
    """Make this worker's context and the job's renderer (so that every limit is checked
    before any output exists); returns the GL renderer string."""
    gl, _, _ = _renderer(job, spec)
    return gl.describe()["renderer"]


def render_chunk(task: ChunkTask) -> ChunkResult:
    """Render and write the frames of ``task`` into the job's folder."""
    gl, renderer, writer = _renderer(task.job, task.context)
    frames = []

    def on_frame(k: int, path: Path, written, seconds: float) -> None:
        frames.append((k, path.name, written.size, written.sha256, seconds))

    render_frames(renderer, writer, task.indices, task.job.frame_path, task.encoders, on_frame)
    return ChunkResult(tuple(sorted(frames)), worker_id(), _created, gl.describe()["renderer"])


def ignore_interrupts() -> None:
    """Process-pool initializer: Ctrl-C reaches the whole process group, but only the parent
    acts on it (it cancels what has not started; chunks running finish their frames)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_whole_job(job, spec: ContextSpec):
    """A batch job, whole, in this worker with its kept context: frames or a video."""
    from monkey_render.job import run

    return run(_context(spec), job)
