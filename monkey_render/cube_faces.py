"""Cube-map face images: the procedural space sky and user-supplied faces.

Faces are (6, n, n, 4) float32 RGBA in OpenGL order +X, -X, +Y, -Y, +Z, -Z; each face's row 0
is the top of the image as seen from inside the cube, which is the row OpenGL reads as t = 0
(so face images are uploaded without the vertical flip 2D textures get). Direction d on face
f follows the GL cube-map table: on +X, s runs along -Z and t along -Y, and so on.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from monkey_render.errors import ImageError
from monkey_render.scene import ProceduralSky, Skybox

FACE_NAMES = ("+X (right)", "-X (left)", "+Y (top)", "-Y (bottom)", "+Z (front)", "-Z (back)")
SKY_VERSION = 1  # bump when the procedural sky's look changes, to invalidate caches


def face_directions(n: int) -> np.ndarray:
    """(6, n, n, 3) float64 unit directions through the centre of each face pixel."""
    t = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    tc, sc = np.meshgrid(t, t, indexing="ij")  # row -> tc, column -> sc
    one = np.ones_like(sc)
    faces = np.stack([
        np.stack([one, -tc, -sc], -1),   # +X
        np.stack([-one, -tc, sc], -1),   # -X
        np.stack([sc, one, tc], -1),     # +Y
        np.stack([sc, -one, -tc], -1),   # -Y
        np.stack([sc, -tc, one], -1),    # +Z
        np.stack([-sc, -tc, -one], -1),  # -Z
    ])
    return faces / np.linalg.norm(faces, axis=-1, keepdims=True)


def direction_to_pixel(d: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Face index, row and column (int arrays) where unit directions ``d`` (m, 3) land."""
    ax = np.abs(d)
    major = np.argmax(ax, axis=1)
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    face = np.empty(len(d), int)
    sc = np.empty(len(d))
    tc = np.empty(len(d))
    ma = ax[np.arange(len(d)), major]
    for axis, (pos, neg) in enumerate(((0, 1), (2, 3), (4, 5))):
        sel = major == axis
        positive = d[:, axis] > 0
        face[sel & positive], face[sel & ~positive] = pos, neg
    table = {0: (-z, -y), 1: (z, -y), 2: (x, z), 3: (x, -z), 4: (x, -y), 5: (-x, -y)}
    for f, (s_val, t_val) in table.items():
        sel = face == f
        sc[sel], tc[sel] = s_val[sel], t_val[sel]
    col = np.clip(((sc / ma + 1) / 2 * n).astype(int), 0, n - 1)
    row = np.clip(((tc / ma + 1) / 2 * n).astype(int), 0, n - 1)
    return face, row, col


def procedural_sky(seed: int, n: int) -> np.ndarray:
    """Space: stars of varied brightness over a faint nebula; deterministic in (seed, n).

    Everything is a function of direction, so the faces meet without seams. Worked out face by
    face in bands of rows, so that memory stays near the (6, n, n, 4) float32 result itself
    (1.6 GB at the largest size, 4096) rather than many float64 arrays of every pixel."""
    rng = np.random.default_rng(seed)
    waves = []
    for octave in range(6):  # the random draws in the order they have always been made
        k = rng.normal(size=3)
        k *= (1.5 * 2 ** (octave * 0.7)) / np.linalg.norm(k)
        waves.append((k, rng.uniform(0, 2 * np.pi), 1 + octave))
    tint_axis = rng.normal(size=3)

    def bands():
        rows = max(1, (1 << 20) // n)  # about a million directions at a time
        for face in range(6):
            for top in range(0, n, rows):
                yield face, top, min(top + rows, n)

    def field_of(d: np.ndarray) -> np.ndarray:
        field = np.zeros(len(d))
        for k, phase, weight in waves:
            field += np.sin(d @ k + phase) / weight
        return field

    lo, hi = np.inf, -np.inf
    for face, top, bottom in bands():
        f = field_of(_face_rows(face, top, bottom, n))
        lo, hi = min(lo, f.min()), max(hi, f.max())
    # float64 as always up to 1024 (the same bytes as before); float32 above, to fit in memory.
    rgb = np.empty((6, n, n, 3), "f8" if n <= 1024 else "f4")
    purple, blue = np.array([0.55, 0.18, 0.65]), np.array([0.10, 0.30, 0.75])
    for face, top, bottom in bands():
        d = _face_rows(face, top, bottom, n)
        field = (field_of(d) - lo) / ((hi - lo) + 1e-12)
        cloud = np.clip((field - 0.4) / 0.6, 0, 1) ** 1.5
        tint = np.clip((d @ tint_axis) * 0.5 + 0.5, 0, 1)[:, None]
        colour = (1 - tint) * purple + tint * blue
        rgb[face, top:bottom] = (0.01 + 0.8 * cloud[:, None] * colour).reshape(bottom - top, n, 3)
    # Stars: random directions, brightness from a power law (many faint, few bright).
    count = int(6 * n * n * 0.0025)
    stars = rng.normal(size=(count, 3))
    stars /= np.linalg.norm(stars, axis=1, keepdims=True)
    brightness = np.clip(0.15 + 0.85 * rng.random(count) ** 6, 0, 1)
    warmth = rng.uniform(-1, 1, count)[:, None] * 0.15
    star_rgb = brightness[:, None] * (1.0 + warmth * np.array([1.0, 0.0, -1.0]))
    face, row, col = direction_to_pixel(stars, n)
    np.add.at(rgb, (face, row, col), star_rgb)
    bright = brightness > 0.6
    for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0)):
        r = np.clip(row[bright] + dr, 0, n - 1)
        c = np.clip(col[bright] + dc, 0, n - 1)
        np.add.at(rgb, (face[bright], r, c), 0.35 * star_rgb[bright])
    sky = np.empty((6, n, n, 4), "f4")
    sky[..., :3] = np.clip(rgb, 0.0, 1.0)
    sky[..., 3] = 1.0
    return sky


def _face_rows(face: int, top: int, bottom: int, n: int) -> np.ndarray:
    """(rows * n, 3) float64 unit directions of rows ``top:bottom`` of cube face ``face``, as
    :func:`face_directions` gives them."""
    t = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    tc, sc = np.meshgrid(t[top:bottom], t, indexing="ij")
    one = np.ones_like(sc)
    d = [np.stack([one, -tc, -sc], -1), np.stack([-one, -tc, sc], -1),
         np.stack([sc, one, tc], -1), np.stack([sc, -one, -tc], -1),
         np.stack([sc, -tc, one], -1), np.stack([-sc, -tc, -one], -1)][face]
    return (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)


def cache_dir() -> Path:
    """``$MONKEY_RENDER_CACHE``, else ``$XDG_CACHE_HOME/monkey-render``, else ~/.cache/monkey-render."""
    if os.environ.get("MONKEY_RENDER_CACHE"):
        return Path(os.environ["MONKEY_RENDER_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "monkey-render"


def cached_procedural_sky(seed: int, n: int) -> np.ndarray:
    """:func:`procedural_sky`, generated on first use and kept in the cache folder.

    The cache is only a speed-up: an unreadable or unwritable cache is ignored."""
    path = cache_dir() / f"sky-v{SKY_VERSION}-seed{seed}-{n}.npy"
    try:
        data = np.load(path, allow_pickle=False)
        if data.shape == (6, n, n, 4) and data.dtype == np.float32:
            os.utime(path)  # recently used: evicted last
            return data
    except (OSError, ValueError):
        pass
    data = procedural_sky(seed, n)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".sky-", suffix=".npy", dir=path.parent)
        with os.fdopen(fd, "wb") as fh:
            np.save(fh, data, allow_pickle=False)
        os.replace(tmp, path)
        evict_cache(path.parent, keep=path)
    except OSError:
        pass
    return data


CACHE_BUDGET_BYTES = 1 << 30
"""The sky cache holds at most this much; the least recently used skies go first."""


def evict_cache(folder: Path, keep: Path | None = None, budget: int | None = None) -> int:
    """Delete the least recently used cached skies until the folder's skies fit in ``budget``
    bytes (default :data:`CACHE_BUDGET_BYTES`; never ``keep``, the one just made). Returns
    how many were removed."""
    budget = CACHE_BUDGET_BYTES if budget is None else budget
    entries = []
    for path in folder.glob("sky-v*-seed*-*.npy"):
        try:
            st = path.stat()
        except OSError:
            continue
        entries.append((st.st_mtime, st.st_size, path))
    total = sum(size for _, size, _ in entries)
    removed = 0
    for _, size, path in sorted(entries):  # oldest use first
        if total <= budget:
            break
        if keep is not None and path == keep:
            continue
        try:
            path.unlink()
        except OSError:
            continue
        total -= size
        removed += 1
    return removed


def load_faces(paths: tuple[str, ...]) -> np.ndarray:
    """Six image files (PNG, JPEG or EXR), square and all the same size, as cube faces."""
    from monkey_render.images import read_image
    from monkey_render.textures import to_rgba

    faces = []
    for name, path in zip(FACE_NAMES, paths):
        image = to_rgba(read_image(Path(path)), path)
        h, w = image.shape[:2]
        if h != w:
            raise ImageError(f"{path}: skybox face {name} must be square, got {w}x{h}")
        if faces and faces[0].shape != image.shape:
            first = faces[0].shape[0]
            raise ImageError(f"{path}: skybox face {name} is {w}x{h}, but {paths[0]} is "
                             f"{first}x{first}; all six faces must be the same size")
        faces.append(image)
    return np.stack(faces).astype("f4")


def skybox_faces(skybox: Skybox) -> np.ndarray:
    """The (6, n, n, 4) float32 faces a scene's ``[skybox]`` table describes."""
    if skybox.faces is not None:
        return load_faces(skybox.faces)
    procedural = skybox.procedural or ProceduralSky()  # an empty [skybox]: the default sky
    return cached_procedural_sky(procedural.seed, procedural.size)
