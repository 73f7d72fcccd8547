"""Speed and size of every PNG and EXR encoder choice on real frames, and whether each one
really releases the GIL (a benchmark, not a test; docs/performance.md holds its table).

    python bench/encoders.py [--size 1024x768] [--repeat 8]

PNG: fpng, Pillow at zlib levels 0-9, and imagecodecs' libpng / libspng when imagecodecs is
installed (it is not a dependency: ``pip install imagecodecs`` to include it). EXR: OpenEXR and
OpenImageIO for each compression, half RGBA + float Z. Frames 0 and 60 of the solar_system
and coursework scenes. "2 threads" is the speed-up of two threads encoding at once over one:
about 2 on two free cores when the encoder releases the GIL, about 1 or below when it holds it.
"""
from __future__ import annotations

import argparse
import io
import os
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from monkey_render.gl_context import create_context
from monkey_render.job import apply_overrides
from monkey_render.renderer import Renderer
from monkey_render.scene_loader import load_scene
from monkey_render.targets import RGB8
from monkey_render.writers import EXR_COMPRESSIONS, EXR_LOSSLESS, exr_channels


def png_encoders() -> dict:
    import fpng
    from PIL import Image

    def pillow(level):
        def encode(img):
            out = io.BytesIO()
            Image.fromarray(img).save(out, format="PNG", compress_level=level)
            return out.getvalue()
        return encode

    encoders = {"fpng": fpng.from_ndarray}
    encoders.update({f"pillow zlib {n}": pillow(n) for n in range(10)})
    try:
        import imagecodecs
    except ImportError:
        return encoders
    for level in (1, 6, 9):
        encoders[f"imagecodecs libpng {level}"] = (
            lambda lv: lambda img: imagecodecs.png_encode(img, level=lv))(level)
    encoders["imagecodecs libspng"] = imagecodecs.spng_encode
    return encoders


def exr_encoders(tmp: str) -> dict:
    import OpenEXR
    import OpenImageIO as oiio

    def openexr(name):
        constant = getattr(OpenEXR, "NO_COMPRESSION" if name == "none" else f"{name.upper()}_COMPRESSION")

        def encode(frame):
            path = os.path.join(tmp, f"oe-{name}-{time.perf_counter_ns()}.exr")
            with OpenEXR.File({"compression": constant, "type": OpenEXR.scanlineimage},
                              exr_channels(*frame)) as f:
                f.write(path)
            return path
        return encode

    def openimageio(name):
        def encode(frame):
            rgba, z = frame
            h, w = z.shape
            path = os.path.join(tmp, f"oiio-{name}-{time.perf_counter_ns()}.exr")
            spec = oiio.ImageSpec(w, h, 5, oiio.HALF)
            spec.channelnames = ("R", "G", "B", "A", "Z")
            spec.channelformats = (oiio.HALF,) * 4 + (oiio.FLOAT,)
            spec.attribute("compression", name)
            out = oiio.ImageOutput.create("openexr")
            out.open(path, spec)
            out.write_image(np.ascontiguousarray(np.dstack([rgba, z])))
            out.close()
            return path
        return encode

    encoders = {}
    for name in EXR_COMPRESSIONS:
        encoders[f"OpenEXR {name}"] = openexr(name)
    for name in ("none", "zip", "zips", "piz"):
        encoders[f"OpenImageIO {name}"] = openimageio(name)
    return encoders


def measure(encode, frames, repeat: int) -> tuple[float, float, int]:
    """(ms per frame with one thread, speed-up with two threads, bytes of the last output)."""
    encode(frames[0])
    t0 = time.perf_counter()
    for i in range(repeat):
        out = encode(frames[i % len(frames)])
    one = (time.perf_counter() - t0) / repeat
    with ThreadPoolExecutor(2) as pool:
        t0 = time.perf_counter()
        list(pool.map(encode, [frames[i % len(frames)] for i in range(2 * repeat)]))
        two = (time.perf_counter() - t0) / (2 * repeat)
    size = len(out) if isinstance(out, bytes) else os.path.getsize(out)
    return 1000 * one, one / two, size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--repeat", type=int, default=8)
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.lower().split("x"))
    png_frames, exr_frames = {}, {}
    with create_context() as gl:
        for name in ("solar_system", "coursework"):
            scene = apply_overrides(load_scene(name), size=size)
            with Renderer(gl, scene, RGB8) as r:
                png_frames[name] = [r.render(k).color for k in (0, 60)]
            with Renderer(gl, scene) as r:
                exr_frames[name] = [(f.color, f.depth) for f in (r.render(0), r.render(60))]
    print(f"{size[0]}x{size[1]}, {os.cpu_count()} CPUs")
    print("| PNG encoder | solar_system ms | KiB | coursework ms | KiB | 2 threads |")
    print("|---|---|---|---|---|---|")
    for label, encode in png_encoders().items():
        a = measure(encode, png_frames["solar_system"], args.repeat)
        b = measure(encode, png_frames["coursework"], max(2, args.repeat // 4)
                    if label == "pillow zlib 9" else args.repeat)
        print(f"| {label} | {a[0]:.1f} | {a[2] / 1024:.0f} | {b[0]:.1f} | {b[2] / 1024:.0f} | "
              f"{(a[1] + b[1]) / 2:.2f} |", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        print("\n| EXR writer, compression | lossless | solar_system ms | KiB | coursework ms | KiB | 2 threads |")
        print("|---|---|---|---|---|---|---|")
        for label, encode in exr_encoders(tmp).items():
            lossless = "yes" if label.split()[-1] in EXR_LOSSLESS else "no"
            a = measure(encode, exr_frames["solar_system"], args.repeat)
            b = measure(encode, exr_frames["coursework"], args.repeat)
            print(f"| {label} | {lossless} | {a[0]:.1f} | {a[2] / 1024:.0f} | {b[0]:.1f} | "
                  f"{b[2] / 1024:.0f} | {(a[1] + b[1]) / 2:.2f} |", flush=True)
        t0 = time.perf_counter()
        for rgba, _ in exr_frames["coursework"] * 4:
            rgba.astype(np.float16)
        print(f"\nfloat32 -> float16 (numpy), one 4-channel frame: "
              f"{1000 * (time.perf_counter() - t0) / 8:.1f} ms")


if __name__ == "__main__":
    main()
