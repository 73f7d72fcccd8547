"""Our end-to-end PNG frames/s against a straightforward pyrender + Pillow loop drawing the
same four monkeys at the same size on the same machine (a benchmark, not a test).

    python bench/vs_pyrender.py --peer-python /path/to/venv-with-pyrender/bin/python

The peer (bench/pyrender_loop.py) needs pyrender, which monkey-render does not depend on:
``python3 -m venv /tmp/peer && /tmp/peer/bin/pip install pyrender``. Runs ours, the peer, ours
again (so drift shows), each for --frames frames after a warm-up, and prints the ratio.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from monkey_render.bench import run_bench
from monkey_render.gl_context import create_context
from monkey_render.job import RenderJob, apply_overrides
from monkey_render.scene_loader import load_scene

LOOP = Path(__file__).resolve().parent / "pyrender_loop.py"


def peer_fps(python: str, frames: int, size: str) -> float:
    with tempfile.TemporaryDirectory(prefix="pyrender-peer-") as tmp:
        env = dict(os.environ, PYOPENGL_PLATFORM="egl")
        proc = subprocess.run([python, str(LOOP), tmp, "--frames", str(frames), "--size", size],
                              capture_output=True, text=True, env=env, check=False)
    line = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else ""
    if proc.returncode != 0 or not line.startswith("frames/s "):
        sys.exit(f"the pyrender peer failed: {proc.stderr.strip().splitlines()[-1:]}")
    return float(line.split()[1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peer-python", required=True)
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--size", default="1024x768")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    scene = apply_overrides(load_scene("solar_system"), size=size)
    job = RenderJob(scene, outdir=None, frames=args.frames)
    ours = []
    with create_context() as gl:
        ours.append(run_bench(gl, job, "solar_system").end_to_end_fps)
        peer = peer_fps(args.peer_python, args.frames, args.size)
        ours.append(run_bench(gl, job, "solar_system").end_to_end_fps)
    mean = sum(ours) / len(ours)
    print(f"monkey-render end-to-end: {ours[0]:.1f}, {ours[1]:.1f} frames/s")
    print(f"pyrender + Pillow loop:   {peer:.1f} frames/s")
    print(f"ratio: {mean / peer:.1f}x")


if __name__ == "__main__":
    main()
