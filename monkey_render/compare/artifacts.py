"""Pictures that show what changed: a scaled difference heat map, the FLIP error map and a
pixelmatch-style overlay; plus PNG copies of both images for the report."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from monkey_render.compare.metrics import PairResult, antialiased_pixels
from monkey_render.images import read_image

# A perceptually ordered ramp (black, purple, red-orange, yellow, white), like magma.
_RAMP_X = [0.0, 0.25, 0.5, 0.75, 1.0]
_RAMP_RGB = [(0, 0, 0), (0.32, 0.07, 0.48), (0.85, 0.26, 0.31), (0.99, 0.65, 0.22), (0.99, 0.99, 0.75)]


def colour_ramp(t: np.ndarray) -> np.ndarray:
    """(h, w) values in [0, 1] -> (h, w, 3) uint8 through the ramp; NaN shows as cyan."""
    t = np.clip(np.nan_to_num(t, nan=0.0), 0.0, 1.0)
    rgb = np.stack([np.interp(t, _RAMP_X, [c[i] for c in _RAMP_RGB]) for i in range(3)], axis=-1)
    return np.rint(rgb * 255).astype(np.uint8)


def display(image: np.ndarray, hdr: bool) -> np.ndarray:
    """(h, w, c) float -> (h, w, 3) uint8 for looking at: EXR tone-mapped x/(1+x) and sRGB-encoded."""
    rgb = image[:, :, :3] if image.shape[2] >= 3 else np.repeat(image[:, :, :1], 3, axis=2)
    rgb = np.nan_to_num(rgb, nan=0.0, posinf=1.0, neginf=0.0)
    if hdr:
        rgb = np.maximum(rgb, 0.0)
        rgb = rgb / (1.0 + rgb)
        rgb = np.where(rgb <= 0.0031308, 12.92 * rgb, 1.055 * np.power(rgb, 1 / 2.4) - 0.055)
    return np.rint(np.clip(rgb, 0.0, 1.0) * 255).astype(np.uint8)


def heat_map(result: PairResult) -> np.ndarray:
    """Absolute difference scaled so the largest finite one is white; NaN/Inf pixels cyan."""
    diff = result.diff_map
    finite = np.isfinite(diff)
    peak = float(diff[finite].max()) if finite.any() else 0.0
    out = colour_ramp(diff / peak if peak > 0 else np.zeros_like(diff))
    out[~finite] = (0, 255, 255)
    return out


def overlay(result: PairResult, golden: np.ndarray, actual: np.ndarray, hdr: bool) -> np.ndarray:
    """The golden faded to grey; pixels over the fail threshold red, anti-aliased ones yellow."""
    grey = display(golden, hdr).astype("f4").mean(axis=2, keepdims=True)
    out = np.repeat(255 - 0.1 * (255 - grey), 3, axis=2).astype(np.uint8)
    differs = ~(result.diff_map <= result.thresholds["fail"])  # NaN counts as differing
    colour = [i for i, c in enumerate(result.channels) if c != "Z"] or [0]
    aa = differs & antialiased_pixels(golden[..., colour], actual[..., colour])
    out[differs & ~aa] = (230, 0, 0)
    out[aa] = (240, 200, 0)
    return out


def write_artifacts(result: PairResult, outdir: Path) -> None:
    """Write the pair's pictures into ``outdir``; file names go into ``result.artifacts``."""
    from PIL import Image

    from monkey_render.images import commit, temporary_name

    # The whole name, suffix included, so same.png and same.exr get their own pictures; a
    # golden named with a folder (scene/frame_0000.png) stays one file in outdir.
    stem = result.name.replace("/", "_").replace("\\", "_")
    hdr = result.name.lower().endswith(".exr")
    golden = read_image(Path(result.golden))
    actual = read_image(Path(result.actual))
    pictures = {
        "golden": display(golden, hdr),
        "actual": display(actual, hdr),
        "diff": heat_map(result),
        "overlay": overlay(result, golden, actual, hdr),
    }
    if result.flip_map is not None:
        pictures["flip"] = colour_ramp(result.flip_map)
    for kind, pixels in pictures.items():
        path = outdir / f"{stem}.{kind}.png"
        tmp = temporary_name(path)
        Image.fromarray(pixels, "RGB").save(tmp, format="PNG")
        commit(tmp, path)
        result.artifacts[kind] = path.name
