"""Frame writers: PNG (Pillow) and EXR (OpenImageIO), each written under a temporary name in
the output folder and renamed into place, so an interrupted run never leaves a truncated frame.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from monkey_render.errors import OutputError
from monkey_render.images import commit, discard, temporary_name

FORMATS = ("png", "exr")


def quantize(rgba: np.ndarray, alpha: bool) -> np.ndarray:
    """(h, w, 4) float32 -> (h, w, 3 or 4) uint8, clamped to [0, 1] and rounded."""
    channels = rgba if alpha else rgba[:, :, :3]
    return np.rint(np.clip(channels, 0.0, 1.0) * 255.0).astype(np.uint8)


def write_png(path: Path, rgba: np.ndarray, alpha: bool = False) -> None:
    """8-bit RGB (RGBA with ``alpha``) PNG of (h, w, 4) float32 ``rgba``, row 0 at the top."""
    from PIL import Image

    data = quantize(rgba, alpha)
    tmp = temporary_name(path)
    try:
        with open(tmp, "wb") as fh:
            Image.fromarray(data, "RGBA" if alpha else "RGB").save(fh, format="PNG")
        commit(tmp, path)
    except OSError as exc:
        discard(tmp)
        raise OutputError(f"{path}: cannot write frame: {exc.strerror or exc}") from None
    except BaseException:
        discard(tmp)
        raise


def write_exr(path: Path, rgba: np.ndarray, depth: np.ndarray | None) -> None:
    """Half-float RGBA EXR, unclamped, plus a float ``Z`` channel of ``depth`` (h, w) when given.

    ``Z`` is the view-space distance along the camera's axis, in scene units.
    """
    import OpenImageIO as oiio

    h, w = rgba.shape[:2]
    channels = [rgba[:, :, i] for i in range(4)]
    names = ["R", "G", "B", "A"]
    formats = [oiio.HALF] * 4
    if depth is not None:
        channels.append(depth)
        names.append("Z")
        formats.append(oiio.FLOAT)
    pixels = np.ascontiguousarray(np.stack(channels, axis=-1).astype("f4"))
    spec = oiio.ImageSpec(w, h, len(names), oiio.HALF)
    spec.channelnames = tuple(names)
    spec.channelformats = tuple(formats)
    spec.attribute("compression", "zip")
    tmp = temporary_name(path)
    out = oiio.ImageOutput.create("openexr")
    if out is None:
        raise OutputError(f"{path}: OpenImageIO has no EXR writer: {oiio.geterror()}")
    try:
        if not out.open(str(tmp), spec):
            raise OutputError(f"{path}: cannot write frame: {' '.join(out.geterror().split())}")
        ok = out.write_image(pixels)
        out.close()
        if not ok:
            raise OutputError(f"{path}: cannot write frame: {' '.join(out.geterror().split())}")
        commit(tmp, path)
    except BaseException:
        discard(tmp)
        raise
