"""Re-render the golden frames of golden/<scene>/ from the current code.

    python tools/update_golden.py solar_system $(seq 0 119)
    python tools/update_golden.py coursework 0 40 80 119
    python tools/update_golden.py --meta-only solar_system_msaa4   # golden.json alone

Each set gets a golden.json naming the GL vendor, renderer and version that made it.

For goldens used by the tests alone, ``pytest --update-golden`` does the same job.

Goldens change only on purpose: say in the commit message what changed in the picture and why.
"""
from __future__ import annotations

import sys
from pathlib import Path

from monkey_render.gl_context import create_context
from monkey_render.golden_meta import write_meta
from monkey_render.job import RenderJob
from monkey_render.renderer import Renderer
from monkey_render.scene_loader import load_scene

GOLDEN = Path(__file__).resolve().parent.parent / "golden"


def main(scene_name: str, indices: list[int]) -> None:
    scene = load_scene(scene_name)
    outdir = GOLDEN / scene_name
    outdir.mkdir(parents=True, exist_ok=True)
    job = RenderJob(scene, outdir, frames=max(indices) + 1)
    writer = job.writer()
    with create_context("egl") as gl, Renderer(gl, scene, writer.pixels) as renderer:
        buffers = writer.pixels.allocate(renderer.size)
        for k in indices:
            renderer.draw(k)
            renderer.read_into(buffers)
            writer.write(buffers, job.frame_path(k))
            print(job.frame_path(k))
        print(write_meta(outdir, gl.describe()))


if __name__ == "__main__":
    if sys.argv[1] == "--meta-only":
        with create_context("egl") as gl:
            print(write_meta(GOLDEN / sys.argv[2], gl.describe()))
    else:
        main(sys.argv[1], [int(a) for a in sys.argv[2:]])
