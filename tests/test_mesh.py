"""Mesh loading: formats, missing normals and UVs, and no silent re-centring or rescaling."""
from __future__ import annotations

import numpy as np
import pytest

from monkey_render.errors import MeshError
from monkey_render.mesh import load_mesh, spherical_uvs, vertex_normals


def test_packaged_suzanne_is_blenders_500_face_monkey():
    m = load_mesh("suzanne")
    assert len(m.indices) == 968  # 500 faces, quads split in two
    assert m.uvs.shape == (len(m.positions), 2)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-4)
    # Blender's Suzanne spans x in [-1.367, 1.367] and her face looks along +z.
    assert m.positions[:, 0].max() == pytest.approx(1.367188, abs=1e-5)
    assert m.positions[:, 2].max() == pytest.approx(0.851562, abs=1e-5)


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".stl", ".off", ".glb"])
def test_formats_load_as_given(tmp_path, suffix):
    import trimesh

    box = trimesh.creation.box(extents=(2.0, 4.0, 6.0))
    box.apply_translation((10.0, 0.0, 0.0))
    path = tmp_path / f"box{suffix}"
    box.export(path)
    m = load_mesh(str(path))
    assert m.indices.shape[1] == 3 and len(m.indices) == 12
    np.testing.assert_allclose(m.positions.min(axis=0), [9, -2, -3], atol=1e-5)  # not re-centred
    np.testing.assert_allclose(m.positions.max(axis=0), [11, 2, 3], atol=1e-5)  # nor rescaled
    assert np.isfinite(m.uvs).all() and m.uvs.shape == (len(m.positions), 2)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-4)


def test_quads_are_triangulated_and_missing_normals_and_uvs_are_made(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    m = load_mesh(str(path))
    assert len(m.indices) == 2
    np.testing.assert_allclose(m.normals, [[0, 0, 1]] * 4, atol=1e-6)
    assert len({tuple(uv) for uv in m.uvs.tolist()}) == 4


def test_vertex_normals_are_area_weighted():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 3]], "f4")
    idx = np.array([[0, 1, 2], [0, 3, 1]], "u4")  # areas 0.5 (normal +z) and 1.5 (normal +y)
    n = vertex_normals(pos, idx)
    expected = np.array([0, 1.5, 0.5]) / np.linalg.norm([0, 1.5, 0.5])
    np.testing.assert_allclose(n[0], expected, atol=1e-6)
    np.testing.assert_allclose(n[2], [0, 0, 1], atol=1e-6)


def test_spherical_uvs_follow_direction_from_centre():
    pos = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], "f4")
    uv = spherical_uvs(pos)
    np.testing.assert_allclose(uv[0], [0.5, 0.5], atol=1e-6)
    assert uv[2][1] == pytest.approx(1.0) and uv[3][1] == pytest.approx(0.0)


@pytest.mark.parametrize("content, message", [
    ("", "no triangles"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles"),
    ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "not finite as float32"),
    ("v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "not finite as float32"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "line 4: face index 0; OBJ indices start at 1"),
])
def test_bad_meshes_are_refused(tmp_path, content, message):
    path = tmp_path / "bad.obj"
    path.write_text(content)
    with pytest.raises(MeshError, match=message):
        load_mesh(str(path))
