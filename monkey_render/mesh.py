"""Meshes: loading any file trimesh reads into flat arrays, and the packaged Suzanne.

The mesh is used as given: triangulated, normals computed where the file has none, UVs
generated where it has none, never re-centred or rescaled.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from monkey_render import resources
from monkey_render.errors import MeshError
from monkey_render.input_files import check_regular_file

PACKAGED_MESHES = frozenset({"suzanne"})
MAX_MESH_BYTES = 1 << 30
MESH_SUFFIXES = (".obj", ".gltf", ".glb", ".ply", ".stl", ".off")

# trimesh logs recoverable problems (with tracebacks) through logging; the CLI reports its own.
logging.getLogger("trimesh").setLevel(logging.CRITICAL)


@dataclass(frozen=True, eq=False)
class MeshData:
    """A triangle mesh in model space, one attribute row per vertex.

    positions (n, 3) float32; uvs (n, 2) float32; normals (n, 3) float32, unit length;
    indices (m, 3) uint32, counter-clockwise triangles.
    """

    name: str
    positions: np.ndarray
    uvs: np.ndarray
    normals: np.ndarray
    indices: np.ndarray

    def interleaved(self) -> np.ndarray:
        """(n, 8) float32 rows of position, uv, normal: attribute locations 0, 1 and 2."""
        return np.hstack([self.positions, self.uvs, self.normals]).astype("f4")


def vertex_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals, (n, 3) float32; vertices on no face get (0, 0, 1)."""
    tri = positions[indices].astype("f8")
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # length = 2 * area
    normals = np.zeros((len(positions), 3))
    for corner in range(3):
        np.add.at(normals, indices[:, corner], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(length > 0, normals / np.where(length > 0, length, 1), (0.0, 0.0, 1.0))
    return normals.astype("f4")


def spherical_uvs(positions: np.ndarray) -> np.ndarray:
    """UVs from the direction to each vertex from the bounding-box centre, (n, 2) float32.

    u = 0.5 + atan2(z, x) / 2pi, v = 0.5 + asin(y / r) / pi.
    """
    centre = (positions.min(axis=0) + positions.max(axis=0)) / 2.0
    d = positions.astype("f8") - centre
    r = np.linalg.norm(d, axis=1)
    r = np.where(r > 0, r, 1.0)
    u = 0.5 + np.arctan2(d[:, 2], d[:, 0]) / (2 * np.pi)
    v = 0.5 + np.arcsin(np.clip(d[:, 1] / r, -1.0, 1.0)) / np.pi
    return np.stack([u, v], axis=1).astype("f4")


def _check_binary_stl(path: Path, size: int) -> None:
    """A binary STL (not ``solid ...`` text) holds 84 + 50 x its triangle count bytes: say that
    a short one is truncated (trimesh would try to read it as text instead)."""
    with open(path, "rb") as fh:
        head = fh.read(84)
    if head[:5].lower() == b"solid" and b"\n" in open(path, "rb").read(512):
        return  # text STL
    if len(head) < 84:
        raise MeshError(f"{path}: the binary STL is truncated: {size} bytes, less than its "
                        "84-byte header")
    count = int.from_bytes(head[80:84], "little")
    if size < 84 + 50 * count:
        raise MeshError(f"{path}: the binary STL is truncated: {count} triangles need "
                        f"{84 + 50 * count} bytes, the file has {size}")


def _check_obj_indices(path: Path) -> None:
    """OBJ counts vertices from 1 (negative indices count back from the last): a face index
    of 0 is invalid, and trimesh would quietly make it another vertex."""
    with open(path, "rb") as fh:
        for number, line in enumerate(fh, start=1):
            if line.startswith(b"f ") or line.startswith(b"f\t"):
                for token in line.split()[1:]:
                    if token.split(b"/")[0] == b"0":
                        raise MeshError(f"{path}: line {number}: face index 0; OBJ indices "
                                        "start at 1")


def load_mesh(spec: str) -> MeshData:
    """The packaged mesh ``spec`` (``suzanne``) or the mesh file at path ``spec``.

    Files are read once per process while unchanged (same path, size and modification time)."""
    if spec in PACKAGED_MESHES:
        return _packaged(spec)
    path = Path(spec)
    try:
        stat = path.stat()
        key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    except (OSError, ValueError):
        return _load_file(path)  # reports the missing or unreadable file, or a NUL byte
    return _load_cached(key, path)


@lru_cache(maxsize=32)
def _load_cached(key: tuple, path: Path) -> MeshData:
    return _load_file(path)


@lru_cache(maxsize=None)
def _packaged(name: str) -> MeshData:
    with resources.as_file(resources.asset_file(f"{name}.obj")) as path:
        mesh = _load_file(path)
    return MeshData(name, mesh.positions, mesh.uvs, mesh.normals, mesh.indices)


def _load_file(path: Path) -> MeshData:
    import trimesh  # imported here: it is slow to import and only meshes need it

    st = check_regular_file(path, "mesh file", MeshError, MAX_MESH_BYTES)
    suffix = path.suffix.lower()
    if suffix not in MESH_SUFFIXES:
        raise MeshError(f"{path}: unsupported mesh format {path.suffix or '(none)'!r}: "
                        f"use one of {', '.join(MESH_SUFFIXES)}")
    if suffix == ".stl":
        _check_binary_stl(path, st.st_size)
    elif suffix == ".obj":
        _check_obj_indices(path)
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except PermissionError as exc:
        raise MeshError(f"{path}: cannot read mesh file: {exc.strerror}") from None
    except Exception as exc:  # trimesh raises many types for corrupt files
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise MeshError(f"{path}: cannot read mesh: {reason}") from None
    faces = np.asarray(getattr(loaded, "faces", np.empty((0, 3))), dtype=np.int64)
    positions = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype="f8")
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0 or len(positions) == 0:
        raise MeshError(f"{path}: the mesh has no triangles")
    if faces.min() < 0 or faces.max() >= len(positions):
        raise MeshError(f"{path}: face indices point past the {len(positions)} vertices")
    with np.errstate(over="ignore"):
        positions = positions.astype("f4")
    if not np.isfinite(positions).all():
        raise MeshError(f"{path}: the mesh has vertex coordinates that are not finite as "
                        "float32 (NaN, infinite, or beyond 3.4e38)")
    indices = faces.astype("u4")
    normals = None
    if "vertex_normals" in getattr(loaded, "_cache", {}):  # the file's own normals
        normals = np.asarray(loaded.vertex_normals, dtype="f4")
        if normals.shape != positions.shape or not np.isfinite(normals).all():
            normals = None
    if normals is None:
        normals = vertex_normals(positions, indices)
    uv = getattr(getattr(loaded, "visual", None), "uv", None)
    if uv is not None and len(uv) == len(positions) and np.isfinite(uv).all():
        uvs = np.asarray(uv, dtype="f4")[:, :2]
    else:
        uvs = spherical_uvs(positions)
    return MeshData(str(path), positions, uvs, normals, indices)
