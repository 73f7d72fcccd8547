"""Frame writers: PNG (fpng or zlib through Pillow) and EXR (OpenEXR), each written under a
temporary name in the output folder and renamed into place, so an interrupted run never
leaves a truncated frame.

A writer takes the buffers the renderer read back (rows bottom-up, see ``targets``) and does
three steps, timed separately by ``monkey-render bench``: :meth:`convert` (flip and type
conversion), :meth:`encode` (to file bytes) and :meth:`store` (write and rename). Writers
hold no per-frame state, so the frame loop's encoder threads share one writer; they release
the GIL where the codec does (zlib, OpenEXR) and hold it where it does not (fpng, measured in
docs/performance.md).
"""
from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from monkey_render.errors import ConfigError, FrameWriteError
from monkey_render.images import commit, discard, temporary_name
from monkey_render.targets import FLOAT_RGBA_Z, RGB8, RGBA8, FrameBuffers, PixelFormat
from monkey_render.transforms import linear_depth

FORMATS = ("png", "exr")
PNG_PRESETS = {"fast": "fpng", "balanced": 6, "small": 9}
"""``--png-compression`` names: fpng for speed; zlib levels for smaller files."""
EXR_COMPRESSIONS = ("none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab")
EXR_LOSSLESS = ("none", "rle", "zips", "zip", "piz")
DEFAULT_PNG_COMPRESSION = "fast"
DEFAULT_EXR_COMPRESSION = "zip"


REC709_CHROMATICITIES = (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290)
"""Rec. 709 / sRGB primaries and D65 white (red x y, green x y, blue x y, white x y)."""
EXR_COMMENT = ("monkey-render: RGB is the coursework shader's output as the coursework displayed "
               "it (display-referred, Rec. 709 primaries, no transfer function applied; not "
               "scene-linear). Alpha is straight (unassociated): RGB is not multiplied by A. "
               "Z is view-space distance along the camera axis in scene units.")


def quantize(rgba: np.ndarray, alpha: bool) -> np.ndarray:
    """(h, w, 4) float32 -> (h, w, 3 or 4) uint8, clamped to [0, 1] and rounded: the reference
    for what GL's 8-bit targets store (docs/performance.md)."""
    channels = rgba if alpha else rgba[:, :, :3]
    return np.rint(np.clip(channels, 0.0, 1.0) * 255.0).astype(np.uint8)


@dataclass(frozen=True)
class Written:
    """What was written: the file's size in bytes and its SHA-256 (hex)."""

    size: int
    sha256: str


def atomic_write(path: Path, write: Callable[[Path], None],
                 data: bytes | None = None) -> Written:
    """Call ``write(tmp)`` on a temporary name beside ``path``, then rename it onto ``path``.

    ``data`` is the file's bytes when the caller has them (else the file is read back to hash
    it). An OSError (disk full, file size limit, folder removed) becomes
    :class:`FrameWriteError` naming ``path``; on any failure or interruption the temporary
    file is removed."""
    from monkey_render.identity import file_digest

    tmp = temporary_name(path)
    try:
        write(tmp)
        if data is not None:
            written = Written(len(data), hashlib.sha256(data).hexdigest())
        else:
            written = Written(tmp.stat().st_size, file_digest(tmp))
        commit(tmp, path)
        return written
    except OSError as exc:
        discard(tmp)
        raise FrameWriteError(f"{path}: cannot write frame: {exc.strerror or exc}") from None
    except BaseException:
        discard(tmp)
        raise


def _write_bytes(data: bytes) -> Callable[[Path], None]:
    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)
    return write


def parse_png_compression(value: str | int) -> str | int:
    """``fast``, ``balanced``, ``small`` or a zlib level 0-9, as the PNG writer takes it."""
    text = str(value).strip().lower()
    if text in PNG_PRESETS:
        return PNG_PRESETS[text]
    if text.isdigit() and 0 <= int(text) <= 9:
        return int(text)
    raise ConfigError(f"png compression {value!r}: choose fast, balanced, small or a level 0-9")


class PngWriter:
    """8-bit PNG, RGB (RGBA with ``alpha``), of bottom-up uint8 buffers.

    ``compression`` is ``fast`` (fpng: its own quick deflate, files about 1.2x the size of
    zlib level 1), ``balanced`` (zlib 6), ``small`` (zlib 9) or a zlib level 0-9 (Pillow). Every choice writes a standard PNG, and the
    same bytes for the same frame."""

    suffix = "png"

    def __init__(self, compression: str | int = DEFAULT_PNG_COMPRESSION, alpha: bool = False):
        self.compression = parse_png_compression(compression)
        self.alpha = alpha
        self.pixels: PixelFormat = RGBA8 if alpha else RGB8

    def convert(self, buffers: FrameBuffers) -> np.ndarray:
        """A top-down view (no copy) of the colour buffer."""
        return buffers.color[::-1]

    def encode(self, image: np.ndarray) -> bytes:
        """PNG file bytes of a (h, w, 3|4) uint8 view from :meth:`convert`."""
        if self.compression == "fpng":
            import fpng

            return fpng.from_ndarray(image)  # copies the flipped view once, internally
        from PIL import Image

        mode = "RGBA" if image.shape[2] == 4 else "RGB"
        h, w = image.shape[:2]
        # Pillow unpacks the rows into its own memory anyway; for a flipped view of a GL buffer,
        # orientation -1 reads the rows bottom-up from it, so the flip costs no extra copy.
        data, orientation = image, 1
        if not image.flags.c_contiguous:
            data, orientation = image[::-1], -1
            if not data.flags.c_contiguous:
                data, orientation = np.ascontiguousarray(image), 1
        img = Image.frombuffer(mode, (w, h), data, "raw", mode, 0, orientation)
        out = io.BytesIO()
        img.save(out, format="PNG", compress_level=self.compression)
        return out.getvalue()

    def store(self, data: bytes, path: Path) -> Written:
        return atomic_write(path, _write_bytes(data), data)

    def write(self, buffers: FrameBuffers, path: Path) -> Written:
        """Convert, encode and store one frame at ``path``."""
        return self.store(self.encode(self.convert(buffers)), path)


def exr_channels(rgba: np.ndarray, z: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Top-down, C-contiguous EXR channels of (h, w, 4) float ``rgba`` and (h, w) ``z``, any
    strides: R, G, B, A float16 (round to nearest even, as GL and OpenImageIO convert), Z
    float32."""
    # OpenEXR's Python binding reads channel arrays as if contiguous: never pass it a view.
    channels = {name: np.ascontiguousarray(rgba[:, :, i], dtype=np.float16)
                for i, name in enumerate("RGBA")}
    if z is not None:
        channels["Z"] = np.ascontiguousarray(z, dtype=np.float32)
    return channels


class ExrWriter:
    """Half-float RGBA EXR, unclamped, plus a float ``Z`` channel: view-space distance along
    the camera's axis in scene units (``far`` where nothing was drawn). Written with OpenEXR;
    OpenEXR compresses while it writes, so :meth:`encode` only builds the file object."""

    suffix = "exr"
    pixels: PixelFormat = FLOAT_RGBA_Z

    def __init__(self, near: float, far: float, compression: str = DEFAULT_EXR_COMPRESSION):
        name = str(compression).strip().lower()
        if name not in EXR_COMPRESSIONS:
            raise ConfigError(f"exr compression {compression!r}: choose one of "
                              f"{', '.join(EXR_COMPRESSIONS)}")
        self.compression = name
        self.near, self.far = near, far

    def convert(self, buffers: FrameBuffers) -> dict[str, np.ndarray]:
        """The EXR channels of one read-back frame (see :func:`exr_channels`)."""
        z = None if buffers.depth is None else linear_depth(buffers.depth[::-1], self.near, self.far)
        return exr_channels(buffers.color[::-1], z)

    def encode(self, channels: dict[str, np.ndarray]):
        import OpenEXR

        compression = getattr(OpenEXR, f"{self.compression.upper()}_COMPRESSION"
                              if self.compression != "none" else "NO_COMPRESSION")
        header = {"compression": compression, "type": OpenEXR.scanlineimage,
                  "chromaticities": REC709_CHROMATICITIES, "comments": EXR_COMMENT}
        return OpenEXR.File(header, channels)

    def store(self, exr_file, path: Path) -> Written:
        def write(tmp: Path) -> None:
            try:
                exr_file.write(str(tmp))
            except RuntimeError as exc:  # OpenEXR's I/O errors; they name the temporary file
                reason = " ".join(str(exc).replace(f'"{tmp}"', "").replace(str(tmp), "").split())
                raise OSError(reason.replace(" .", ".")) from None

        return atomic_write(path, write)

    def write(self, buffers: FrameBuffers, path: Path) -> Written:
        """Convert, encode and store one frame at ``path``."""
        return self.store(self.encode(self.convert(buffers)), path)


def write_image(path: Path, image: np.ndarray, z: np.ndarray | None = None) -> None:
    """Write a top-down array as a frame file, atomically, by ``path``'s suffix: PNG of (h, w,
    3|4) float (clamped and rounded) or uint8; EXR of (h, w, 4) float plus optional (h, w)
    ``z``."""
    path = Path(path)
    if path.suffix.lower() == ".exr":
        writer = ExrWriter(0.0, 1.0)
        writer.store(writer.encode(exr_channels(image, z)), path)
        return
    if image.dtype != np.uint8:
        image = quantize(image, alpha=image.shape[2] == 4)
    writer = PngWriter(alpha=image.shape[2] == 4)
    writer.store(writer.encode(image), path)


def writer_for(fmt: str, alpha: bool = False, png_compression: str | int = DEFAULT_PNG_COMPRESSION,
               exr_compression: str = DEFAULT_EXR_COMPRESSION, near: float = 0.01,
               far: float = 1000.0) -> PngWriter | ExrWriter:
    """The writer of format ``fmt`` (``png`` or ``exr``) with its options."""
    if fmt == "png":
        return PngWriter(png_compression, alpha=alpha)
    if fmt == "exr":
        return ExrWriter(near, far, exr_compression)
    raise ConfigError(f"unknown format {fmt!r}: choose one of {', '.join(FORMATS)}")
