"""The throughput goals, measured side by side with ``monkey-render bench`` (a benchmark, not a
test: run it on a quiet machine and report the ratios, not the absolute numbers).

    python bench/throughput.py [--frames 240] [--size 1024x768] [--backend auto] [--device auto]

Runs the library behind ``monkey-render bench`` for: the reference configuration (PNG, and
EXR half RGBA + Z), the coursework scene (PNG) and the reference configuration with 4 samples,
then prints each end-to-end / render-only ratio and EXR end-to-end / PNG render-only.
"""
from __future__ import annotations

import argparse

from monkey_render.bench import format_result, run_bench
from monkey_render.gl_context import create_context
from monkey_render.job import RenderJob, apply_overrides
from monkey_render.scene_loader import load_scene

CASES = (  # (label, scene, format, samples)
    ("solar_system png", "solar_system", "png", 1),
    ("coursework png", "coursework", "png", 1),
    ("solar_system exr", "solar_system", "exr", 1),
    ("solar_system png 4x", "solar_system", "png", 4),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=240)
    parser.add_argument("--warmup", type=int, default=10)
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--backend", default="auto")
    parser.add_argument("--device", default="auto")
    parser.add_argument("--encoders", type=int, default=None)
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    results = {}
    with create_context(args.backend, args.device) as gl:
        for label, scene_name, fmt, samples in CASES:
            scene = apply_overrides(load_scene(scene_name), size=size, samples=samples)
            job = RenderJob(scene, outdir=None, frames=args.frames, format=fmt,
                            encoders=args.encoders)
            results[label] = run_bench(gl, job, scene_name, warmup=args.warmup)
            print(format_result(results[label]), end="\n\n", flush=True)
    print("| case | render-only frames/s | end-to-end frames/s | ratio |")
    print("|---|---|---|---|")
    for label, r in results.items():
        print(f"| {label} | {r.render_only_fps:.1f} | {r.end_to_end_fps:.1f} | {r.ratio:.2f} |")
    png, exr = results["solar_system png"], results["solar_system exr"]
    print(f"\nEXR end-to-end / PNG render-only: {exr.end_to_end_fps / png.render_only_fps:.2f}")


if __name__ == "__main__":
    main()
