"""Seconds per pair of ``monkey-render compare`` (a benchmark, not a test).

    python bench/compare_bench.py [--size 1024x768]

Times identical pairs (the common case in CI: FLIP is skipped) and pairs one animation step
apart (every metric and FLIP computed), read from PNG files.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from monkey_render.compare import compare_paths, profile
from monkey_render.gl_context import create_context
from monkey_render.job import RenderJob, apply_overrides, run
from monkey_render.scene_loader import load_scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--pairs", type=int, default=10)
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    scene = apply_overrides(load_scene("solar_system"), size=size)
    with tempfile.TemporaryDirectory() as tmp, create_context("egl") as gl:
        a, b = Path(tmp) / "a", Path(tmp) / "b"
        run(gl, RenderJob(scene, a, frames=args.pairs))
        run(gl, RenderJob(scene, b, frames=args.pairs, start=1))
        for p in sorted(b.iterdir()):  # b's frame k+1 saved as k: one step apart
            k = int(p.stem.split("_")[1]) - 1
            p.rename(b / f"frame_{k:04d}.x")
        for p in b.glob("*.x"):
            p.rename(p.with_suffix(".png"))
        for label, other in (("identical", a), ("one step apart", b)):
            t0 = time.perf_counter()
            compare_paths(a, other, profile("strict"))
            per = (time.perf_counter() - t0) / args.pairs
            print(f"{size[0]}x{size[1]} {label:15s}: {1000 * per:7.1f} ms per pair")


if __name__ == "__main__":
    main()
