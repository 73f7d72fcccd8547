"""Seeded, deterministic, tileable value noise for the project's generated textures."""
from __future__ import annotations

import numpy as np


def value_noise(size: int, cells: int, rng: np.random.Generator) -> np.ndarray:
    """(size, size) float64 in [0, 1]: a ``cells`` x ``cells`` random lattice, smoothly
    interpolated and wrapping at the edges (so the image tiles with GL_REPEAT)."""
    lattice = rng.random((cells, cells))
    t = np.arange(size) * (cells / size)
    i0 = np.floor(t).astype(int) % cells
    i1 = (i0 + 1) % cells
    f = t - np.floor(t)
    f = f * f * (3.0 - 2.0 * f)
    rows0 = lattice[i0][:, i0] * (1 - f)[None, :] + lattice[i0][:, i1] * f[None, :]
    rows1 = lattice[i1][:, i0] * (1 - f)[None, :] + lattice[i1][:, i1] * f[None, :]
    return rows0 * (1 - f)[:, None] + rows1 * f[:, None]


def fbm(size: int, seed: int, octaves: int = 6, base_cells: int = 4, gain: float = 0.5) -> np.ndarray:
    """(size, size) float64 in [0, 1]: ``octaves`` of value noise, each twice as fine."""
    rng = np.random.default_rng(seed)
    total = np.zeros((size, size))
    weight, norm = 1.0, 0.0
    for octave in range(octaves):
        cells = min(base_cells * 2 ** octave, size)
        total += weight * value_noise(size, cells, rng)
        norm += weight
        weight *= gain
    return total / norm
