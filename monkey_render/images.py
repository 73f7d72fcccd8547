"""Image file I/O through OpenImageIO (EXR, PNG, JPEG and the rest), and atomic writes.

Arrays are (height, width, channels) with row 0 at the top of the image.
"""
from __future__ import annotations

import contextlib
import os
import re
import socket
import sys
from pathlib import Path

import numpy as np

from monkey_render.errors import ImageError
from monkey_render.input_files import check_regular_file


@contextlib.contextmanager
def _c_stderr_silenced():
    """Hide what C libraries (libpng through OpenImageIO) print on file descriptor 2; their
    errors come back through OpenImageIO's geterror() and are reported in one line."""
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as devnull:
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


MAX_IMAGE_PIXELS = 8192 * 8192
"""Larger images (a small PNG may declare 50000x50000 pixels) are refused before decoding."""


def read_image(path: Path) -> np.ndarray:
    """Pixels of ``path`` as (h, w, c) float32: 8/16-bit files scaled to [0, 1], float files
    as stored (unclamped); colour with straight (unassociated) alpha, as stored."""
    return read_image_with_channels(path)[0]


def read_image_with_channels(path: Path) -> tuple[np.ndarray, tuple[str, ...]]:
    """(pixels, channel names) of ``path``; pixels as in :func:`read_image`."""
    import OpenImageIO as oiio

    check_regular_file(path, "image file", ImageError)
    # Straight alpha, as stored: OpenImageIO would otherwise premultiply a PNG's colour by its
    # alpha on reading (darkening textures, and hiding colour under alpha 0 from compare).
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    with _c_stderr_silenced():
        inp = oiio.ImageInput.open(str(path), config)
        if inp is None:
            reason = " ".join(oiio.geterror().split()) or "unknown format"
            raise ImageError(f"{path}: cannot read image: {reason}")
        try:
            spec = inp.spec()
            if spec.width * spec.height > MAX_IMAGE_PIXELS:
                raise ImageError(f"{path}: the image declares {spec.width}x{spec.height} pixels, "
                                 f"more than the {MAX_IMAGE_PIXELS} allowed")
            pixels = inp.read_image(0, 0, 0, spec.nchannels, "float")
            if pixels is None:
                reason = " ".join(inp.geterror().split()) or "read failed"
                raise ImageError(f"{path}: cannot read image: {reason}")
            names = tuple(spec.channelnames)
        finally:
            inp.close()
    pixels = np.asarray(pixels, dtype="f4")
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.size == 0:
        raise ImageError(f"{path}: the image is empty")
    return pixels, names


_HOST = re.sub(r"[^A-Za-z0-9_-]", "_", socket.gethostname()) or "host"
TEMPORARY = re.compile(r"^\.(?P<final>.+)\.(?P<host>[A-Za-z0-9_-]+)-(?P<pid>\d+)\.part$")
"""Names made by :func:`temporary_name`: ``.<final>.<host>-<pid>.part``."""


def temporary_name(final: Path) -> Path:
    """Where ``final`` is written before it is renamed into place: the same folder, hidden,
    named after this host and process so that runs on several machines sharing a folder can
    tell their own leftovers from another's work in progress."""
    return final.with_name(f".{final.name}.{_HOST}-{os.getpid()}.part")


def is_stale_temporary(name: str) -> bool:
    """Whether ``name`` is a temporary file left by a dead process of this host."""
    m = TEMPORARY.match(name)
    if not m or m.group("host") != _HOST:
        return False
    try:
        os.kill(int(m.group("pid")), 0)
    except ProcessLookupError:
        return True
    except (PermissionError, OverflowError, ValueError):
        return False
    return False


def commit(tmp: Path, final: Path) -> None:
    """Rename the finished ``tmp`` onto ``final`` atomically."""
    os.replace(tmp, final)


def discard(tmp: Path) -> None:
    """Remove a half-written temporary file, if any."""
    try:
        tmp.unlink()
    except FileNotFoundError:
        pass
