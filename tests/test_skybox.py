"""Cube maps follow the OpenGL convention; the procedural sky is deterministic and cached."""
from __future__ import annotations

import numpy as np
import pytest

from monkey_render import cube_faces
from monkey_render.errors import ImageError
from monkey_render.skybox import upload_cube

AXES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
COLOURS = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1]], "f4")

PROBE_VERT = """#version 330 core
in vec2 corner;
void main() { gl_Position = vec4(corner, 0.0, 1.0); }
"""
PROBE_FRAG = """#version 330 core
uniform samplerCube cube;
uniform vec3 dirs[8];
out vec4 colour;
void main() { colour = texture(cube, dirs[int(gl_FragCoord.x)]); }
"""


def sample(gl, faces: np.ndarray, directions) -> np.ndarray:
    """Colours the GPU samples from cube map ``faces`` along ``directions`` (at most 8)."""
    ctx = gl.ctx
    tex = upload_cube(ctx, faces)
    tex.filter = (0x2600, 0x2600)  # NEAREST: exact face colours
    prog = ctx.program(vertex_shader=PROBE_VERT, fragment_shader=PROBE_FRAG)
    dirs = np.zeros((8, 3), "f4")
    dirs[: len(directions)] = directions
    prog["dirs"].write(dirs.tobytes())
    prog["cube"].value = 0
    tex.use(0)
    quad = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], "f4").tobytes())
    vao = ctx.vertex_array(prog, [(quad, "2f", "corner")])
    target = ctx.texture((8, 1), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[target])
    fbo.use()
    ctx.viewport = (0, 0, 8, 1)
    vao.render(mode=0x0005)  # TRIANGLE_STRIP
    out = np.frombuffer(fbo.read(components=4, dtype="f4"), "f4").reshape(8, 4)
    ctx.detect_framebuffer(0).use()
    for obj in (vao, quad, prog, fbo, target, tex):
        obj.release()
    return out[: len(directions), :3]


def solid_faces(n: int = 4) -> np.ndarray:
    faces = np.ones((6, n, n, 4), "f4")
    faces[..., :3] = COLOURS[:, None, None, :]
    return faces


def test_each_axis_samples_the_face_opengl_names(gl):
    np.testing.assert_allclose(sample(gl, solid_faces(), AXES), COLOURS)


def test_face_rows_are_top_down_as_seen_from_inside(gl):
    faces = solid_faces(8)
    faces[:, :4, :, :3] = 1.0  # upper half of every face image white
    up_on_side_faces = [(1, 0.5, 0), (-1, 0.5, 0), (0, 0.5, 1), (0, 0.5, -1)]
    down_on_side_faces = [(1, -0.5, 0), (-1, -0.5, 0), (0, -0.5, 1), (0, -0.5, -1)]
    assert (sample(gl, faces, up_on_side_faces) == 1.0).all()
    expected = COLOURS[[0, 1, 4, 5]]
    np.testing.assert_allclose(sample(gl, faces, down_on_side_faces), expected)


def test_face_directions_and_pixel_lookup_agree():
    n = 16
    dirs = cube_faces.face_directions(n)
    face, row, col = cube_faces.direction_to_pixel(dirs.reshape(-1, 3), n)
    f, r, c = np.meshgrid(np.arange(6), np.arange(n), np.arange(n), indexing="ij")
    assert (face == f.ravel()).all() and (row == r.ravel()).all() and (col == c.ravel()).all()


def test_face_directions_match_the_gpu(gl):
    """The CPU table (used for the procedural sky) and the GPU agree on which pixel a
    direction reads."""
    n = 4
    faces = np.zeros((6, n, n, 4), "f4")
    faces[..., 0] = np.arange(6)[:, None, None] / 8.0
    faces[..., 1] = np.arange(n)[None, :, None] / 8.0
    faces[..., 2] = np.arange(n)[None, None, :] / 8.0
    probe = cube_faces.face_directions(n)[[0, 2, 5], [1, 3, 0], [2, 0, 3]]
    got = np.rint(sample(gl, faces, probe) * 8).astype(int)
    assert got.tolist() == [[0, 1, 2], [2, 3, 0], [5, 0, 3]]


def test_procedural_sky_is_deterministic_and_varied():
    a = cube_faces.procedural_sky(seed=3, n=128)
    b = cube_faces.procedural_sky(seed=3, n=128)
    c = cube_faces.procedural_sky(seed=4, n=32)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    lum = a[..., :3].mean(axis=-1)
    assert lum.max() > 0.5  # bright stars
    assert np.median(lum) < 0.3  # on a dark sky
    assert len(np.unique(np.round(lum[lum > 0.4], 2))) > 5  # stars of varied brightness


def test_procedural_sky_is_cached_on_first_use(tmp_path, monkeypatch):
    monkeypatch.setenv("MONKEY_RENDER_CACHE", str(tmp_path))
    first = cube_faces.cached_procedural_sky(5, 16)
    files = list(tmp_path.glob("sky-*.npy"))
    assert len(files) == 1
    marked = first.copy()
    marked[0, 0, 0, 0] = 0.123
    np.save(files[0], marked)  # a second call reads the cache instead of regenerating
    assert cube_faces.cached_procedural_sky(5, 16)[0, 0, 0, 0] == pytest.approx(0.123)


def _write_png(path, w, h):
    from PIL import Image

    Image.new("RGB", (w, h), (10, 20, 30)).save(path)
    return str(path)


def test_user_faces_must_be_square_and_equal(tmp_path):
    good = [_write_png(tmp_path / f"f{i}.png", 8, 8) for i in range(6)]
    assert cube_faces.load_faces(tuple(good)).shape == (6, 8, 8, 4)
    wide = good[:2] + [_write_png(tmp_path / "wide.png", 8, 4)] + good[3:]
    with pytest.raises(ImageError, match=r"wide.png: skybox face \+Y \(top\) must be square"):
        cube_faces.load_faces(tuple(wide))
    bigger = good[:5] + [_write_png(tmp_path / "big.png", 16, 16)]
    with pytest.raises(ImageError, match="big.png.*same size"):
        cube_faces.load_faces(tuple(bigger))
    with pytest.raises(ImageError, match="nothere.png: image file not found"):
        cube_faces.load_faces(tuple(good[:5] + [str(tmp_path / "nothere.png")]))


def test_seamless_cube_maps_are_switched_off_again_when_the_renderer_goes(gl):
    from monkey_render.job import apply_overrides
    from monkey_render.renderer import Renderer
    from monkey_render.scene_loader import load_scene
    from monkey_render.skybox import GL_TEXTURE_CUBE_MAP_SEAMLESS

    scene = apply_overrides(load_scene("coursework"), size=(32, 24))
    with Renderer(gl, scene) as r:
        r.render(0)
        assert gl.get_integer(GL_TEXTURE_CUBE_MAP_SEAMLESS) == 1
    assert gl.get_integer(GL_TEXTURE_CUBE_MAP_SEAMLESS) == 0


def test_the_sky_cache_keeps_to_its_budget_dropping_the_least_recently_used(tmp_path, monkeypatch):
    import os
    import time

    from monkey_render import cube_faces

    monkeypatch.setenv("MONKEY_RENDER_CACHE", str(tmp_path))
    first = cube_faces.cached_procedural_sky(1, 16)
    size = next(tmp_path.glob("sky-*.npy")).stat().st_size
    monkeypatch.setattr(cube_faces, "CACHE_BUDGET_BYTES", 2 * size)  # room for two skies
    old = time.time() - 100
    for seed in (2, 3):
        cube_faces.cached_procedural_sky(seed, 16)
        os.utime(tmp_path / f"sky-v{cube_faces.SKY_VERSION}-seed{seed}-16.npy", (old, old))
        old += 10
    np.testing.assert_array_equal(cube_faces.cached_procedural_sky(1, 16), first)  # used now
    cube_faces.cached_procedural_sky(4, 16)
    kept = sorted(p.name.split("-")[2] for p in tmp_path.glob("sky-*.npy"))
    assert kept == ["seed1", "seed4"]  # seeds 2 and 3 were used longest ago
