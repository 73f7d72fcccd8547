"""The frame loop: frame k+1 is drawn while encoder threads convert, encode and write frame k.

The calling thread draws each frame and reads it back; the read-back waits for the driver with
the GIL released (``GLContext.read_pixels``), so encoder threads run meanwhile. Frames in
flight are bounded by a fixed set of ``encoders + 1`` read-back buffers, reused frame after
frame: memory stays flat whatever the frame count. Files land in the order their encoders
finish; each is written under a temporary name and renamed, so a frame on disk is always whole.

On a writer error or an interruption (KeyboardInterrupt, which the CLI also raises for
SIGTERM) no new frame is started, frames not yet being written are dropped, frames being
written finish (or fail and remove their temporary files), then the exception propagates.
"""
from __future__ import annotations

import os
import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Callable, Iterable, Protocol

from monkey_render.errors import ConfigError
from monkey_render.renderer import Renderer
from monkey_render.targets import FrameBuffers, PixelFormat
from monkey_render.writers import Written

MAX_AUTO_ENCODERS = 4


class FrameWriter(Protocol):
    pixels: PixelFormat

    def write(self, buffers: FrameBuffers, path: Path) -> Written: ...


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask, as set by Slurm or taskset)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def default_encoders() -> int:
    """Encoder threads when none are asked for: one per usable CPU, at most 4.

    Measured in docs/performance.md: on 2 CPUs, 2 threads keep pace with llvmpipe for fast
    PNG and help the zlib levels and EXR, whose codecs release the GIL."""
    return max(1, min(MAX_AUTO_ENCODERS, usable_cpus()))


def check_encoders(encoders: int) -> None:
    if encoders < 1:
        raise ConfigError(f"encoders {encoders}: must be at least 1")


def render_frames(renderer: Renderer, writer: FrameWriter, indices: Iterable[int],
                  path_of: Callable[[int], Path], encoders: int,
                  on_frame: Callable[[int, Path, Written, float], None] | None = None) -> int:
    """Draw every frame of ``indices`` and write it to ``path_of(k)`` with ``encoders``
    threads; ``on_frame(k, path, written, seconds)`` is called in this thread once frame k is
    in place, ``seconds`` from the start of its drawing.

    Returns the number of frames written. A frame's bytes do not depend on ``encoders``."""
    check_encoders(encoders)
    free = [writer.pixels.allocate(renderer.size) for _ in range(encoders + 1)]
    inflight: dict[Future, tuple[int, Path, FrameBuffers, float]] = {}
    written = 0

    def harvest(block: bool) -> None:
        nonlocal written
        finished, _ = wait(inflight, timeout=None if block else 0, return_when=FIRST_COMPLETED)
        for future in finished:
            k, path, buffers, started = inflight.pop(future)
            info = future.result()  # re-raises the writer's error here, in the calling thread
            free.append(buffers)
            written += 1
            if on_frame is not None:
                on_frame(k, path, info, time.perf_counter() - started)

    with ThreadPoolExecutor(encoders, thread_name_prefix="monkey-render-encoder") as pool:
        try:
            for k in indices:
                while not free:
                    harvest(block=True)
                buffers = free.pop()
                started = time.perf_counter()
                renderer.draw(k)
                renderer.read_into(buffers)
                path = path_of(k)
                inflight[pool.submit(writer.write, buffers, path)] = (k, path, buffers, started)
                harvest(block=False)
            while inflight:
                harvest(block=True)
        except BaseException:
            for future in inflight:
                future.cancel()
            wait(inflight)
            raise
    return written
