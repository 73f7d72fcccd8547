"""PyAV against imageio-ffmpeg for writing the frames of a run into a video (a benchmark, not
a test; docs/video.md holds its table).

    python bench/video_encoders.py [--frames 120] [--size 1024x768] [--preset medium]

Renders the reference configuration's frames once (8-bit RGB), then encodes the same frames
with each library: H.264 (libx264, yuv420p, CRF 18) into MP4 and VP9 into WebM. imageio-ffmpeg
runs a bundled ffmpeg binary and pipes raw frames to it; PyAV calls FFmpeg's libraries
in-process (with the codec's frame threads on, as monkey-render runs it). Reports frames/s
and file size.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

from monkey_render.gl_context import create_context
from monkey_render.job import apply_overrides
from monkey_render.renderer import Renderer
from monkey_render.scene_loader import load_scene
from monkey_render.targets import RGB8


def pyav(frames, path, codec, options, fps=30):
    import av

    with av.open(path, "w") as container:
        stream = container.add_stream(codec, rate=fps, options=options)
        h, w = frames[0].shape[:2]
        stream.width, stream.height, stream.pix_fmt = w, h, "yuv420p"
        stream.thread_type = "AUTO"  # as monkey-render does: the codec's own threads
        for img in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(img, format="rgb24")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)


def imageio_ffmpeg(frames, path, codec, options, fps=30):
    import imageio_ffmpeg as iio

    h, w = frames[0].shape[:2]
    params = [x for k, v in options.items() for x in (f"-{k}", v)]
    writer = iio.write_frames(path, (w, h), fps=fps, codec=codec, pix_fmt_out="yuv420p",
                              output_params=params, macro_block_size=1)
    writer.send(None)
    for img in frames:
        writer.send(np.ascontiguousarray(img))
    writer.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--preset", default="medium")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    with create_context() as gl, Renderer(gl, apply_overrides(load_scene("solar_system"), size=size),
                                          RGB8) as r:
        frames = [r.render(k).color for k in range(args.frames)]
    cases = {
        "mp4 libx264": ("libx264", {"crf": "18", "preset": args.preset}, ".mp4"),
        "webm libvpx-vp9": ("libvpx-vp9", {"crf": "32", "b:v": "0", "deadline": "realtime",
                                           "cpu-used": "8", "row-mt": "1"}, ".webm"),
    }
    print(f"{size[0]}x{size[1]}, {args.frames} frames, {os.cpu_count()} CPUs")
    print("| codec | library | frames/s | KiB |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for label, (codec, options, suffix) in cases.items():
            for name, encode in (("PyAV", pyav), ("imageio-ffmpeg", imageio_ffmpeg)):
                path = os.path.join(tmp, f"{name}{suffix}")
                t0 = time.perf_counter()
                encode(frames, path, codec, options)
                fps = args.frames / (time.perf_counter() - t0)
                print(f"| {label} | {name} | {fps:.1f} | {os.path.getsize(path) / 1024:.0f} |",
                      flush=True)


if __name__ == "__main__":
    main()
