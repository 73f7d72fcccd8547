"""Textures: the project's generated ones (seeded, deterministic) and image files.

Texture data is (height, width, 4) float32 RGBA, row 0 at the top of the image; the GPU
upload flips it so that v = 0 is the bottom row, as OpenGL and OBJ UVs expect.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from monkey_render import noise
from monkey_render.errors import ImageError

PACKAGED_TEXTURES = frozenset({"sun", "rock", "checker"})
TEXTURE_SIZE = 512


def _ramp(t: np.ndarray, stops: list[tuple[float, tuple[float, float, float]]]) -> np.ndarray:
    """Piecewise-linear colour ramp: t (h, w) in [0, 1] -> (h, w, 3)."""
    xs = [s[0] for s in stops]
    return np.stack([np.interp(t, xs, [s[1][ch] for s in stops]) for ch in range(3)], axis=-1)


def _rgba(rgb: np.ndarray) -> np.ndarray:
    alpha = np.ones(rgb.shape[:2] + (1,))
    return np.concatenate([rgb, alpha], axis=-1).astype("f4")


def sun_texture(size: int = TEXTURE_SIZE, seed: int = 7) -> np.ndarray:
    """The "hot Sun surface": turbulent fbm through a red-orange-yellow ramp."""
    base = noise.fbm(size, seed)
    cells = noise.fbm(size, seed + 1, octaves=3, base_cells=16)
    t = np.clip(0.65 * base + 0.35 * (1.0 - np.abs(2.0 * cells - 1.0)), 0.0, 1.0)
    t = np.clip((t - 0.25) / 0.6, 0.0, 1.0)
    return _rgba(_ramp(t, [(0.0, (0.45, 0.05, 0.0)), (0.35, (0.85, 0.25, 0.02)),
                           (0.7, (1.0, 0.6, 0.08)), (1.0, (1.0, 0.95, 0.55))]))


def rock_texture(size: int = TEXTURE_SIZE, seed: int = 11) -> np.ndarray:
    """A grey-brown mottled surface for the Explosion monkey."""
    t = noise.fbm(size, seed, octaves=7, base_cells=8)
    return _rgba(_ramp(t, [(0.0, (0.12, 0.10, 0.09)), (0.5, (0.45, 0.38, 0.30)),
                           (1.0, (0.85, 0.80, 0.70))]))


def checker_texture(size: int = TEXTURE_SIZE, squares: int = 8) -> np.ndarray:
    """Black and white squares, ``squares`` per side: for props and orientation tests."""
    idx = (np.arange(size) * squares // size)
    on = (idx[:, None] + idx[None, :]) % 2 == 0
    return _rgba(np.repeat(np.where(on, 0.9, 0.1)[:, :, None], 3, axis=2))


_GENERATORS = {"sun": sun_texture, "rock": rock_texture, "checker": checker_texture}


@lru_cache(maxsize=None)
def _generated(name: str) -> np.ndarray:
    data = _GENERATORS[name]()
    data.setflags(write=False)
    return data


def load_texture(spec: str) -> np.ndarray:
    """The packaged texture ``spec`` or the image file at path ``spec`` as (h, w, 4) float32."""
    if spec in PACKAGED_TEXTURES:
        return _generated(spec)
    from monkey_render.images import read_image

    image = read_image(Path(spec))
    return to_rgba(image, spec)


def to_rgba(image: np.ndarray, name: str) -> np.ndarray:
    """(h, w, c) float32 with 1-4 channels as (h, w, 4) RGBA float32."""
    channels = image.shape[2]
    if channels == 1:
        rgb = np.repeat(image, 3, axis=2)
        alpha = np.ones(image.shape[:2] + (1,), "f4")
    elif channels == 2:
        rgb, alpha = np.repeat(image[:, :, :1], 3, axis=2), image[:, :, 1:2]
    elif channels >= 3:
        rgb = image[:, :, :3]
        alpha = image[:, :, 3:4] if channels >= 4 else np.ones(image.shape[:2] + (1,), "f4")
    else:
        raise ImageError(f"{name}: image has no channels")
    return np.concatenate([rgb, alpha], axis=2).astype("f4")
