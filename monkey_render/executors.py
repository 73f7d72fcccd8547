"""Where frames are rendered: in this process, in local worker processes (``--jobs N``), or on
a Dask cluster (``--dask ADDRESS``).

One code path decides what each worker renders: the frames to render are cut into chunks of
consecutive frames (:meth:`FrameSet.chunks`) and each chunk runs :func:`worker.render_chunk`,
in a spawned process pool or as a Dask task. Workers write the frames into the output folder
themselves (on a cluster it must be a file system they all see); this process collects what
they wrote, in the order chunks finish, for the manifest and the progress report.
"""
from __future__ import annotations

import math
import uuid
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Callable

from monkey_render.errors import ConfigError, WorkerError
from monkey_render.frame_loop import render_frames, usable_cpus
from monkey_render.frame_spec import FrameSet
from monkey_render.gl_context import ContextSpec, GLContext
from monkey_render.worker import (ChunkResult, ChunkTask, ignore_interrupts, prepare_renderer,
                                  render_chunk, worker_id)

OnFrame = Callable[[int, str, int, str, float], None]
"""Called for each frame in place: (index, file name, size, sha256, seconds)."""

DASK_HINT = "pip install 'monkey-render[dask]'"


def chunk_size(frames: int, workers: int, requested: int | None = None) -> int:
    """Frames per task: as asked, else about four tasks per worker, 1 to 25 frames each (small
    enough that an interrupted or killed chunk costs little, large enough to amortise a task)."""
    if requested is not None:
        if requested < 1:
            raise ConfigError(f"chunk size {requested}: must be at least 1")
        return requested
    return max(1, min(25, math.ceil(frames / (4 * max(1, workers)))))


class LocalExecutor:
    """This process, with its context: the pipelined frame loop of ``frame_loop``."""

    workers = 1

    def __init__(self, gl: GLContext):
        self._gl = gl
        self._renderer = None
        self._writer = None

    def describe(self) -> str:
        desc = self._gl.describe()
        where = desc["backend"] + (f" device {desc['device']}" if desc["device"] else "")
        return f"renderer: {desc['renderer']} ({where})"

    def prepare(self, job) -> str:
        """Make the renderer (every limit checked) and return the GL renderer string."""
        from monkey_render.renderer import Renderer

        self._writer = job.writer()
        self._renderer = Renderer(self._gl, job.scene, self._writer.pixels)
        return self._gl.describe()["renderer"]

    def render(self, job, job_hash: str, frames: FrameSet, on_frame: OnFrame) -> dict:
        def done(k: int, path: Path, written, seconds: float) -> None:
            on_frame(k, path.name, written.size, written.sha256, seconds)

        count = render_frames(self._renderer, self._writer, frames, job.frame_path,
                              job.encoder_threads, done)
        return {worker_id(): {"frames": count, "contexts": 1}}

    def render_into(self, job, frames: FrameSet, sink, on_frame) -> None:
        """Render ``frames`` in order into ``sink`` (a video): one encoder thread keeps the
        order, while drawing still overlaps encoding."""
        render_frames(self._renderer, sink, frames, lambda k: job.video_file, 1, on_frame)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.release()
            self._renderer = None


class _ChunkedExecutor:
    """Shared by the process pool and Dask: cut, submit, collect."""

    workers = 1
    chunk: int | None = None

    def _tasks(self, job, frames: FrameSet) -> list[ChunkTask]:
        size = chunk_size(len(frames), self.workers, self.chunk)
        encoders = job.encoders if job.encoders is not None else max(
            1, min(4, usable_cpus() // max(1, self.workers)))
        return [ChunkTask(job, tuple(part), self.context, encoders)
                for part in frames.chunks(size)]

    @staticmethod
    def _collect(result: ChunkResult, on_frame: OnFrame, workers: dict) -> None:
        for k, name, size, digest, seconds in result.frames:
            on_frame(k, name, size, digest, seconds)
        entry = workers.setdefault(result.worker, {"frames": 0, "contexts": 0})
        entry["frames"] += len(result.frames)
        entry["contexts"] = result.contexts


class ProcessExecutor(_ChunkedExecutor):
    """``--jobs N``: N worker processes on this machine, started with ``spawn`` (a process
    forked after a GL context exists can hang), each with its own context."""

    def __init__(self, jobs: int, context: ContextSpec, chunk: int | None = None):
        import multiprocessing

        if jobs < 1:
            raise ConfigError(f"jobs {jobs}: must be at least 1")
        self.workers, self.context, self.chunk = jobs, context, chunk
        self._pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=ignore_interrupts)

    def describe(self) -> str:
        return f"{self.workers} local worker processes, each with its own GL context"

    def prepare(self, job) -> str:
        try:
            return self._pool.submit(prepare_renderer, job, self.context).result()
        except BrokenProcessPool as exc:
            raise WorkerError(f"a worker process died while starting: {exc}") from None

    def render(self, job, job_hash: str, frames: FrameSet, on_frame: OnFrame) -> dict:
        futures = [self._pool.submit(render_chunk, task)
                   for task in self._tasks(job, frames)]
        workers: dict = {}
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_EXCEPTION)
                for future in done:
                    self._collect(future.result(), on_frame, workers)
        except BrokenProcessPool:
            raise WorkerError("a worker process died mid-run; frames in place are whole and "
                              "listed in the manifest: run the same command again to resume") from None
        except BaseException:
            for future in pending:
                future.cancel()
            wait(pending)  # chunks already running finish their frames...
            for future in pending:  # ...which go in the manifest, so a re-run skips them
                if future.done() and not future.cancelled() and future.exception() is None:
                    self._collect(future.result(), on_frame, workers)
            raise
        return workers

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(_ChunkedExecutor):
    """``--dask ADDRESS``: chunks as tasks on a running Dask scheduler's workers, which must
    run one thread each and see the output folder."""

    def __init__(self, address: str, context: ContextSpec, chunk: int | None = None):
        try:
            import distributed
        except ImportError:
            raise ConfigError(f"--dask needs Dask: {DASK_HINT}") from None
        self.context, self.chunk = context, chunk
        self._distributed = distributed
        _quiet_dask_logging()
        try:
            self._client = distributed.Client(address, timeout="10s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise WorkerError(f"cannot reach the Dask scheduler at {address}: "
                              f"{' '.join(str(exc).split())}") from None
        workers = self._client.scheduler_info().get("workers", {})
        if not workers:
            self._client.close()
            raise WorkerError(f"the Dask scheduler at {address} has no workers")
        threaded = {addr: w.get("nthreads") for addr, w in workers.items() if w.get("nthreads") != 1}
        if threaded:
            self._client.close()
            addr, n = next(iter(threaded.items()))
            raise ConfigError(f"Dask worker {addr} runs {n} threads; a GL context belongs to one "
                              "thread: start workers with 'dask worker --nthreads 1'")
        self._addresses = sorted(workers)
        self.workers = len(workers)
        self._address = address

    def describe(self) -> str:
        return f"Dask scheduler {self._address}, {self.workers} single-thread workers"

    def submit(self, fn, *args):
        """A task of its own (a whole batch job): not pure, so never shared with another."""
        return self._client.submit(fn, *args, pure=False)

    def as_completed(self, futures):
        return self._distributed.as_completed(futures, loop=self._client.loop)

    def prepare(self, job) -> str:
        """Make every worker's context and renderer (checking the limits there) and return
        their GL renderer string; workers that disagree would write different bytes."""
        futures = [self._client.submit(prepare_renderer, job, self.context,
                                       key=f"monkey-render-prepare-{uuid.uuid4().hex}",
                                       workers=[addr], allow_other_workers=False, pure=False)
                   for addr in self._addresses]
        renderers = set(self._client.gather(futures))
        if len(renderers) > 1:
            raise ConfigError("the Dask workers have different GL renderers ("
                              + "; ".join(sorted(renderers)) + "): their frames would differ")
        return renderers.pop()

    def render(self, job, job_hash: str, frames: FrameSet, on_frame: OnFrame) -> dict:
        tasks = self._tasks(job, frames)
        # The key names the job's identity and the chunk: an edited scene is another key, so
        # a result held by the scheduler from an older job is never taken for this one.
        futures = [self._client.submit(render_chunk, task, pure=False,
                                       key=f"monkey-render-{job_hash[:16]}-{_key_part(task.indices)}")
                   for task in tasks]
        workers: dict = {}
        collected: set = set()
        try:
            for future in self._distributed.as_completed(futures, loop=self._client.loop):
                try:
                    result = future.result()
                except self._distributed.client.FutureCancelledError:
                    raise WorkerError("the Dask scheduler cancelled a chunk") from None
                except Exception as exc:  # a Dask failure, not ours: one line for the CLI
                    if type(exc).__name__ == "KilledWorker":
                        raise WorkerError(f"Dask workers kept dying on a chunk: {exc}") from None
                    raise
                collected.add(future.key)
                self._collect(result, on_frame, workers)
        except BaseException:
            finished = [f for f in futures if f.key not in collected and f.status == "finished"]
            self._client.cancel([f for f in futures if f.status != "finished"])
            for future in finished:  # done before the stop: list them, so a re-run skips them
                self._collect(future.result(), on_frame, workers)
            raise
        return workers

    def close(self) -> None:
        self._client.close()


def _quiet_dask_logging() -> None:
    """Dask's client logs warnings on stderr (a lost worker, a rescheduled key): in this
    process stderr belongs to the progress report and the one-line error. What matters comes
    back as an exception, or as the chunk being retried."""
    import logging

    for name in ["distributed", *logging.root.manager.loggerDict]:
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(logging.CRITICAL)


def _key_part(indices: tuple[int, ...]) -> str:
    return f"{indices[0]}-{indices[-1]}-{len(indices)}"
