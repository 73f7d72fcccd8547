"""Comparing two images: metrics, NaN/Inf checks and the verdict.

Images are (h, w, c) float32 arrays with channel names; PNG values are the file's sRGB-encoded
values in [0, 1], EXR values floats as stored.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from monkey_render.compare.thresholds import Thresholds
from monkey_render.errors import ConfigError

PASS, WARN, FAIL = "PASS", "WARN", "FAIL"


@dataclass
class PairResult:
    """The outcome of one golden/actual pair. Metric fields are None when not computed."""

    name: str
    verdict: str
    reasons: list[str] = field(default_factory=list)
    golden: str | None = None
    actual: str | None = None
    width: int | None = None
    height: int | None = None
    channels: tuple[str, ...] = ()
    max_error: float | None = None
    max_pixel: tuple[int, int] | None = None
    max_channel: str | None = None
    mean_error: float | None = None
    rms: float | None = None
    psnr: float | None = None
    fail_share: float | None = None
    warn_share: float | None = None
    flip_mean: float | None = None
    nonfinite: int = 0
    thresholds: dict = field(default_factory=dict)
    artifacts: dict[str, str] = field(default_factory=dict)
    # Per-pixel maps for artifacts; not part of the report.
    diff_map: np.ndarray | None = field(default=None, repr=False)
    flip_map: np.ndarray | None = field(default=None, repr=False)

    @property
    def failed(self) -> bool:
        return self.verdict == FAIL

    def to_json(self) -> dict:
        """Every number, JSON-safe (inf as the string "inf")."""
        data = asdict(self)
        for key in ("diff_map", "flip_map"):
            data.pop(key)
        return {k: _json_safe(v) for k, v in data.items()}

    def summary(self) -> str:
        """One table line: name, verdict, key metrics."""
        if self.max_error is None:
            return f"{self.name}  {self.verdict}  {'; '.join(self.reasons)}"
        x, y = self.max_pixel
        flip = "n/a" if self.flip_mean is None else f"{self.flip_mean:.4f}"
        psnr = "inf" if math.isinf(self.psnr) else f"{self.psnr:.2f}"
        line = (f"{self.name}  {self.verdict}  max {self.max_error:.5f} @ ({x}, {y}) {self.max_channel}"
                f"  mean {self.mean_error:.6f}  rms {self.rms:.6f}  psnr {psnr} dB"
                f"  over-fail {100 * self.fail_share:.3f}%  flip {flip}")
        return line + (f"  [{'; '.join(self.reasons)}]" if self.reasons else "")


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return "inf" if value > 0 else ("-inf" if value < 0 else "nan")
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    return value


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """The sRGB transfer function inverted, for values in [0, 1]."""
    v = np.clip(v, 0.0, 1.0)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype("f4")


def flip_available() -> bool:
    import OpenImageIO as oiio

    return hasattr(oiio.ImageBufAlgo, "FLIP_diff")


def require_flip() -> None:
    """Refuse a FLIP limit when this OpenImageIO cannot compute FLIP (never a silent skip)."""
    if not flip_available():
        import OpenImageIO as oiio

        raise ConfigError(f"a FLIP limit is set, but OpenImageIO {oiio.__version__} has no "
                          "ImageBufAlgo.FLIP_diff: install OpenImageIO 3.2 or newer")


def flip_error(golden: np.ndarray, actual: np.ndarray, hdr: bool) -> np.ndarray | None:
    """NVIDIA FLIP error map (h, w) float32 through OpenImageIO, or None where unavailable.

    LDR mode for PNG (sRGB-encoded input is decoded to linear first), HDR for EXR."""
    import OpenImageIO as oiio

    if not flip_available():
        return None

    def rgb(img: np.ndarray) -> np.ndarray:
        c = img.shape[2]
        out = np.repeat(img[:, :, :1], 3, axis=2) if c < 3 else img[:, :, :3]
        out = np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0)
        return np.ascontiguousarray(out if hdr else srgb_to_linear(out), dtype="f4")

    result = oiio.ImageBufAlgo.FLIP_diff(oiio.ImageBuf(rgb(golden)), oiio.ImageBuf(rgb(actual)),
                                         hdr=1 if hdr else 0)
    if result.has_error:
        return None
    return np.asarray(result.get_pixels(oiio.FLOAT), dtype="f4")[:, :, 0]


def antialiased_pixels(golden: np.ndarray, actual: np.ndarray) -> np.ndarray:
    """(h, w) bool: pixels whose actual value lies, in every channel, within the range of the
    golden's 3x3 neighbourhood, and the other way round: a difference an edge moved by at most
    one pixel explains (pixelmatch's idea of anti-aliased pixels, in a simpler form)."""
    def within(value: np.ndarray, ref: np.ndarray) -> np.ndarray:
        padded = np.pad(ref, ((1, 1), (1, 1), (0, 0)), mode="edge")
        h, w = ref.shape[:2]
        stack = np.stack([padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])
        return ((value >= stack.min(axis=0)) & (value <= stack.max(axis=0))).all(axis=2)

    g = np.nan_to_num(golden)
    a = np.nan_to_num(actual)
    return within(a, g) & within(g, a)


def compare_images(name: str, golden: np.ndarray, golden_channels: tuple[str, ...],
                   actual: np.ndarray, actual_channels: tuple[str, ...],
                   thresholds: Thresholds, hdr: bool = False, flip: bool | None = None) -> PairResult:
    """Compare two (h, w, c) float32 images and decide PASS, WARN or FAIL. FLIP (1-2 s for a
    differing 1024x768 pair) is computed when ``flip`` is true, or by default when the
    thresholds set a FLIP limit."""
    if flip is None:
        flip = thresholds.flip_max is not None
    if thresholds.flip_max is not None:
        require_flip()
    result = PairResult(name=name, verdict=PASS, thresholds=asdict(thresholds))
    if golden.shape[:2] != actual.shape[:2]:
        result.verdict = FAIL
        result.reasons.append(f"size differs: golden {golden.shape[1]}x{golden.shape[0]}, "
                              f"actual {actual.shape[1]}x{actual.shape[0]}")
        return result
    if tuple(golden_channels) != tuple(actual_channels):
        result.verdict = FAIL
        result.reasons.append(f"channels differ: golden {','.join(golden_channels)}, "
                              f"actual {','.join(actual_channels)}")
        return result
    h, w = golden.shape[:2]
    result.width, result.height, result.channels = w, h, tuple(golden_channels)
    g = golden.astype("f8")
    a = actual.astype("f8")
    g_finite, a_finite = np.isfinite(g), np.isfinite(a)
    # The same non-finite value on both sides (NaN and NaN, +Inf and +Inf) counts as equal;
    # any other pairing with a non-finite value (NaN in the golden only, +Inf against -Inf)
    # is a difference of infinity, which every threshold catches.
    same_nonfinite = ~a_finite & ~g_finite & ((g == a) | (np.isnan(g) & np.isnan(a)))
    odd = ~(a_finite & g_finite) & ~same_nonfinite
    result.nonfinite = int(np.count_nonzero(odd))
    with np.errstate(invalid="ignore", over="ignore"):
        diff = np.where(a_finite & g_finite, np.abs(a - g), 0.0)
    diff = np.where(odd, np.inf, diff)
    if "Z" in golden_channels:  # depth in scene units: compare relative to the golden's depth
        z = golden_channels.index("Z")
        scale = np.maximum(np.abs(np.where(g_finite[..., z], g[..., z], 1.0)), 1e-6)
        diff[..., z] = diff[..., z] / scale
    finite_diff = np.where(np.isfinite(diff), diff, 0.0)
    flat = int(np.argmax(diff))
    py, px, pc = np.unravel_index(flat, diff.shape)
    result.max_error = float(diff.max())
    result.max_pixel = (int(px), int(py))
    result.max_channel = golden_channels[pc] if pc < len(golden_channels) else str(pc)
    result.mean_error = float(finite_diff.mean())
    result.rms = float(np.sqrt((finite_diff ** 2).mean()))
    result.psnr = math.inf if result.rms == 0 else float(20 * math.log10(1.0 / result.rms))
    pixel_diff = diff.max(axis=2)
    result.fail_share = float(np.count_nonzero(pixel_diff > thresholds.fail) / pixel_diff.size)
    result.warn_share = float(np.count_nonzero(pixel_diff > thresholds.warn) / pixel_diff.size)
    result.diff_map = np.where(np.isfinite(pixel_diff), pixel_diff, np.nan).astype("f4")
    colour = [i for i, c in enumerate(golden_channels) if c != "Z"] or [0]
    if result.max_error == 0.0:
        result.flip_map = np.zeros((h, w), "f4")  # FLIP of identical images is 0: skip the work
    elif flip:
        result.flip_map = flip_error(golden[..., colour], actual[..., colour], hdr)
    result.flip_mean = None if result.flip_map is None else float(result.flip_map.mean())
    _decide(result, thresholds, pixel_diff)
    return result


def _decide(result: PairResult, t: Thresholds, pixel_diff: np.ndarray) -> None:
    if result.nonfinite:
        result.reasons.append(f"{result.nonfinite} values are NaN or infinite on one side only, "
                              "or differently on the two")
    if result.fail_share * 100 > t.fail_percent:
        result.reasons.append(f"{100 * result.fail_share:.3f}% of pixels differ by more than "
                              f"{t.fail:g} (fail-percent {t.fail_percent:g}%)")
    if result.max_error > t.hard_fail:
        result.reasons.append(f"max error {result.max_error:.5f} above hard-fail {t.hard_fail:g}")
    if t.flip_max is not None and result.flip_mean is not None and result.flip_mean > t.flip_max:
        result.reasons.append(f"FLIP mean {result.flip_mean:.4f} above flip-max {t.flip_max:g}")
    if result.reasons:
        result.verdict = FAIL
        return
    if result.warn_share * 100 > t.warn_percent:
        result.verdict = WARN
        result.reasons.append(f"{100 * result.warn_share:.3f}% of pixels differ by more than "
                              f"{t.warn:g} (warn-percent {t.warn_percent:g}%)")
    if result.max_error > t.hard_warn:
        result.verdict = WARN
        result.reasons.append(f"max error {result.max_error:.5f} above hard-warn {t.hard_warn:g}")
