"""Frames per second of the renderer, per scene and format (a benchmark, not a test).

    python bench/render_bench.py [--frames 30] [--size 1024x768] [--backend egl]

Reports the render (draw + read back) and write times separately, after one warm-up frame.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from monkey_render.gl_context import create_context
from monkey_render.job import RenderJob, apply_overrides, write_frame
from monkey_render.renderer import Renderer
from monkey_render.scene_loader import load_scene


def bench(gl, scene_name: str, fmt: str, frames: int, size: tuple[int, int]) -> tuple[float, float]:
    scene = apply_overrides(load_scene(scene_name), size=size)
    with tempfile.TemporaryDirectory() as tmp, Renderer(gl, scene) as renderer:
        job = RenderJob(scene, Path(tmp), frames=frames, format=fmt)
        write_frame(job, renderer.render(0))  # warm-up: shader and texture first use
        render_s = write_s = 0.0
        for k in job.indices:
            t0 = time.perf_counter()
            frame = renderer.render(k)
            t1 = time.perf_counter()
            write_frame(job, frame)
            t2 = time.perf_counter()
            render_s += t1 - t0
            write_s += t2 - t1
    return render_s / frames, write_s / frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--backend", default="egl")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    with create_context(args.backend) as gl:
        print(f"{gl.describe()['renderer']} ({gl.backend}), {size[0]}x{size[1]}, {args.frames} frames")
        for scene in ("solar_system", "coursework"):
            for fmt in ("png", "exr"):
                render, write = bench(gl, scene, fmt, args.frames, size)
                print(f"{scene:13s} {fmt}: render {1000 * render:7.1f} ms, write {1000 * write:7.1f} ms, "
                      f"{1 / (render + write):5.2f} frames/s")


if __name__ == "__main__":
    main()
