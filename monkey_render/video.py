"""Video files: frames encoded straight into MP4 (H.264), WebM (VP9), MOV (ProRes) or GIF with
PyAV (FFmpeg's libraries in-process; docs/video.md says why not a piped ffmpeg).

The file is written under a temporary name and renamed when the last frame is in, so an
interrupted or failed run leaves nothing that looks like a playable video at the final name.
Frames must arrive in order: the frame loop runs one encoder thread for a video, while the
codec (x264, libvpx) runs its own threads.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from monkey_render.errors import ConfigError, FrameWriteError
from monkey_render.identity import file_digest
from monkey_render.images import commit, discard, temporary_name
from monkey_render.targets import RGB8, RGBA8, FrameBuffers, PixelFormat

VIDEO_FORMATS = ("mp4", "webm", "mov", "gif")


@dataclass(frozen=True)
class Codec:
    name: str
    pix_fmt: str
    alpha_pix_fmt: str | None  # None: this codec cannot keep alpha
    crf: int | None
    options: tuple[tuple[str, str], ...] = ()


DEFAULTS = {
    # H.264, the video every player plays: CRF 18 is visually lossless for this scene;
    # "veryfast" keeps pace with the renderer (docs/video.md); --preset for smaller files.
    "mp4": Codec("libx264", "yuv420p", None, 18, (("preset", "veryfast"),)),
    "webm": Codec("libvpx-vp9", "yuv420p", "yuva420p", 32,
                  (("b:v", "0"), ("deadline", "realtime"), ("cpu-used", "8"), ("row-mt", "1"))),
    # ProRes 422 HQ, or 4444 (with alpha, 10-bit) when --alpha is given.
    "mov": Codec("prores_ks", "yuv422p10le", "yuva444p10le", None, (("profile", "3"),)),
    "gif": Codec("gif", "pal8", None, None),
}
CODECS = {"mp4": ("libx264", "libx265", "libsvtav1", "mpeg4"),
          "webm": ("libvpx-vp9", "libvpx", "libsvtav1"),
          "mov": ("prores_ks", "libx264", "ffv1"),
          "gif": ("gif",)}


@dataclass(frozen=True)
class VideoOptions:
    """How a video is encoded. ``fps`` frames per second; ``crf`` None for codecs without
    one; ``preset`` the x264/x265 preset (None: the default's)."""

    format: str
    codec: str
    pix_fmt: str
    fps: float
    crf: int | None = None
    preset: str | None = None
    alpha: bool = False
    options: tuple[tuple[str, str], ...] = ()

    @property
    def pixels(self) -> PixelFormat:
        return RGBA8 if self.alpha else RGB8


def video_options(fmt: str, fps: float, codec: str | None = None, crf: int | None = None,
                  preset: str | None = None, pix_fmt: str | None = None,
                  alpha: bool = False) -> VideoOptions:
    """Validated encoding options for ``fmt`` with the defaults filled in."""
    if fmt not in VIDEO_FORMATS:
        raise ConfigError(f"unknown video format {fmt!r}: choose one of {', '.join(VIDEO_FORMATS)}")
    if not 0 < fps <= 1000:
        raise ConfigError(f"fps {fps}: must be above 0 and at most 1000")
    base = DEFAULTS[fmt]
    name = codec or base.name
    if name not in CODECS[fmt]:
        raise ConfigError(f"codec {name!r} does not go in {fmt}: choose one of {', '.join(CODECS[fmt])}")
    import av

    if name not in av.codecs_available:
        raise ConfigError(f"codec {name!r} is not in this PyAV build")
    if alpha and (name != base.name or base.alpha_pix_fmt is None):
        raise ConfigError(f"--alpha: {fmt} with {name} keeps no alpha channel; use --format mov "
                          "(ProRes 4444) or --format webm (VP9)")
    chosen = pix_fmt or (base.alpha_pix_fmt if alpha else base.pix_fmt)
    if name != base.name and pix_fmt is None:
        chosen = "yuv420p"
    if crf is not None and not 0 <= crf <= 63:
        raise ConfigError(f"crf {crf}: must be 0 to 63")
    options = dict(base.options) if name == base.name else {}
    if alpha and name == "prores_ks":
        options["profile"] = "4"  # ProRes 4444: the ProRes profile that carries alpha
    if preset is not None:
        if name not in ("libx264", "libx265"):
            raise ConfigError(f"--preset applies to libx264 and libx265, not {name}")
        options["preset"] = preset
    crf = crf if crf is not None else (base.crf if name == base.name else None)
    if crf is not None:
        options["crf"] = str(crf)
    return VideoOptions(fmt, name, chosen, float(fps), crf, options.get("preset"), alpha,
                        tuple(options.items()))


class VideoWriter:
    """Encodes frames, in order, into one video file; :meth:`close` finishes and renames it
    into place, :meth:`abort` removes the temporary file. Frames of odd width or height are
    padded by one row or column (a copy of the last) for the 4:2:0 and 4:2:2 formats, which
    need even sizes: the video is then that much larger."""

    def __init__(self, path: Path, options: VideoOptions, size: tuple[int, int]):
        import av

        self.path = Path(path)
        self.options = options
        self.pixels = options.pixels
        w, h = size
        subsampled = options.pix_fmt.startswith(("yuv420", "yuva420", "yuv422", "yuva422"))
        self._pad = ((h % 2, w % 2) if subsampled else (0, 0))
        self.size = (w + self._pad[1], h + self._pad[0])
        self._tmp = temporary_name(self.path)
        self._frames = 0
        try:
            self._container = av.open(str(self._tmp), "w", format=options.format)
            rate = Fraction(options.fps).limit_denominator(1001)
            self._stream = self._container.add_stream(options.codec, rate=rate,
                                                      options=dict(options.options))
            self._stream.width, self._stream.height = self.size
            self._stream.pix_fmt = options.pix_fmt
            self._stream.thread_type = "AUTO"  # the codec's own threads: measured 1.3x for x264
        except (OSError, av.FFmpegError, ValueError) as exc:
            discard(self._tmp)
            raise FrameWriteError(f"{self.path}: cannot start the video: {exc}") from None

    def _frame(self, image: np.ndarray):
        import av

        if any(self._pad):
            image = np.pad(image, ((0, self._pad[0]), (0, self._pad[1]), (0, 0)), mode="edge")
        if self.options.pix_fmt == "pal8":
            return _palette_frame(image)
        return av.VideoFrame.from_ndarray(image, format="rgba" if image.shape[2] == 4 else "rgb24")

    def add(self, image: np.ndarray) -> None:
        """Encode one (h, w, 3|4) uint8 frame, row 0 at the top (any strides)."""
        import av

        try:
            for packet in self._stream.encode(self._frame(image)):
                self._container.mux(packet)
        except (OSError, av.FFmpegError) as exc:
            raise FrameWriteError(f"{self.path}: cannot write frame {self._frames}: {exc}") from None
        self._frames += 1

    def write(self, buffers: FrameBuffers, path: Path) -> None:
        """The frame loop's writer call: one read-back frame, appended in order."""
        self.add(buffers.color[::-1])

    def finish(self) -> tuple[int, str]:
        """Flush the encoder and close the (still temporary) file; returns (size, sha256)."""
        import av

        try:
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()
            return self._tmp.stat().st_size, file_digest(self._tmp)
        except (OSError, av.FFmpegError) as exc:
            discard(self._tmp)
            raise FrameWriteError(f"{self.path}: cannot finish the video: {exc}") from None

    def commit(self) -> None:
        """Rename the finished video into place."""
        try:
            commit(self._tmp, self.path)
        except OSError as exc:
            discard(self._tmp)
            raise FrameWriteError(f"{self.path}: cannot finish the video: {exc.strerror}") from None

    def close(self) -> tuple[int, str]:
        """:meth:`finish` and :meth:`commit`; returns (size, sha256)."""
        written = self.finish()
        self.commit()
        return written

    def abort(self) -> None:
        """Drop the unfinished video (an error or an interruption): nothing at the final name."""
        try:
            self._container.close()
        except Exception:  # closing a half-written container may fail in any way; it is dropped
            pass
        discard(self._tmp)


def _palette_frame(image: np.ndarray):
    """A pal8 frame of its own 256-colour palette (Pillow's octree quantiser): GIFs keep far
    more of the picture than FFmpeg's fixed RGB 3-3-2 palette would."""
    import av
    from PIL import Image

    rgb = Image.fromarray(np.ascontiguousarray(image[:, :, :3]))
    quantised = rgb.quantize(256, method=Image.Quantize.FASTOCTREE)
    palette = np.zeros((256, 4), np.uint8)
    colours = np.frombuffer(bytes(quantised.getpalette()[:768]), np.uint8).reshape(-1, 3)
    palette[: len(colours), 1:] = colours
    palette[:, 0] = 255  # ARGB, opaque
    return av.VideoFrame.from_ndarray((np.asarray(quantised), palette), format="pal8")
