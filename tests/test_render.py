"""Rendering the reference configuration: goldens, purity, formats, planet counts."""
from __future__ import annotations

import numpy as np
import msgspec
import pytest
from PIL import Image

from monkey_render.effects.solar_system import max_planets
from monkey_render.errors import LimitError
from monkey_render.images import read_image_with_channels
from monkey_render.job import RenderJob, apply_overrides, run
from monkey_render.renderer import Renderer
from monkey_render.scene import Scene, SolarSystemParams
from monkey_render.targets import RGB8, RGBA8
from monkey_render.writers import quantize


GOLDEN_FRAMES = (0, 30, 60, 90, 119)


def small(scene: Scene, w: int = 256, h: int = 192) -> Scene:
    return apply_overrides(scene, size=(w, h))


def with_planets(scene: Scene, planets: int, orbit_radius: float = 3.0) -> Scene:
    obj = scene.objects[0]
    obj = msgspec.structs.replace(
        obj, solar_system=SolarSystemParams(planets=planets, orbit_radius=orbit_radius))
    return msgspec.structs.replace(scene, objects=(obj,))


@pytest.mark.parametrize("k", GOLDEN_FRAMES)
def test_reference_frames_match_goldens(gl, reference_scene, golden_frame, k):
    # The goldens were made with Mesa llvmpipe, the renderer CI uses: the plugin's strict
    # profile (docs/compare.md) allows only rounding and a few edge pixels to differ.
    with Renderer(gl, reference_scene, RGB8) as r:  # the 8-bit path that PNG frames take
        actual = r.render(k).color
    assert actual.shape == (768, 1024, 3) and actual.dtype == np.uint8
    golden_frame(actual, f"solar_system/frame_{k:04d}.png", renderer=gl.describe()["renderer"])


@pytest.mark.parametrize("scene_name", ["solar_system", "coursework"])
def test_8bit_frames_equal_the_clamped_rounded_float_frames(gl, scene_name):
    """PNG frames are drawn into an 8-bit target and read back as bytes; they must hold what
    rounding the float frame gives (docs/performance.md), to the last bit, RGB and RGBA."""
    from monkey_render.scene_loader import load_scene

    scene = load_scene(scene_name)
    with Renderer(gl, scene) as f, Renderer(gl, scene, RGB8) as rgb, \
            Renderer(gl, scene, RGBA8) as rgba:
        for k in (0, 37, 119):
            reference = f.render(k).color
            assert np.array_equal(rgb.render(k).color, quantize(reference, alpha=False))
            assert np.array_equal(rgba.render(k).color, quantize(reference, alpha=True))


def test_frames_change_over_time_and_planets_orbit(gl, reference_scene):
    with Renderer(gl, small(reference_scene)) as r:
        a, b = r.render(0).color, r.render(40).color
    assert np.abs(a - b).max() > 0.5
    # Sun (textured, orange) and planets (reddish lit colours) are both present.
    lit = (a[..., 0] > 0.15) & (a[..., 3] > 0)
    assert np.count_nonzero(lit) > 500


def test_a_frame_is_a_pure_function_of_its_index(gl, reference_scene, tmp_path):
    scene = small(reference_scene)
    assert run(gl, RenderJob(scene, tmp_path / "whole", frames=13, start=0)).rendered == 13
    assert run(gl, RenderJob(scene, tmp_path / "part", frames=3, start=10)).rendered == 3
    part = sorted((tmp_path / "part").glob("frame_*"))
    assert [p.name for p in part] == ["frame_0010.png", "frame_0011.png", "frame_0012.png"]
    for p in part:
        assert p.read_bytes() == (tmp_path / "whole" / p.name).read_bytes()
    # Rendering the same index again after others gives the same pixels: no hidden state.
    with Renderer(gl, scene) as r:
        first = r.render(5).color.copy()
        r.render(9)
        assert np.array_equal(first, r.render(5).color)
    assert len(list((tmp_path / "whole").glob("frame_*"))) == 13


def test_planets_use_alpha_04_and_background_is_transparent(gl, reference_scene):
    with Renderer(gl, small(reference_scene)) as r:
        rgba = r.render(0).color
    alphas = {round(float(a), 3) for a in np.unique(rgba[..., 3])}
    assert {0.0, 0.4, 1.0} <= alphas


def test_more_planets_draw_more(gl, reference_scene):
    counts = []
    for planets in (0, 3, 5):
        # A short orbit keeps the fourth and fifth planet (4 and 5 orbits out) in view.
        with Renderer(gl, small(with_planets(reference_scene, planets, orbit_radius=1.0))) as r:
            a = r.render(0).color[..., 3]
        counts.append(np.count_nonzero(np.isclose(a, 0.4, atol=0.01)))
    assert counts[0] == 0 < counts[1] < counts[2]


def test_max_planets_follows_the_spec_limits():
    # 15 components per vertex: 1024 // 15 = 68 vertices = 22 triangles, one for the Sun.
    assert max_planets(1024, 1024) == 21
    # The vertex limit binds: 256 // 3 = 85 triangles.
    assert max_planets(256, 1024 * 15) == 84


def test_too_many_planets_are_refused_before_the_driver(gl, reference_scene):
    limit = max_planets(gl.get_integer(0x8DE0), gl.get_integer(0x8DE1))
    with Renderer(gl, small(with_planets(reference_scene, limit))):
        pass
    with pytest.raises(LimitError, match="GL_MAX_GEOMETRY_TOTAL_OUTPUT_COMPONENTS"):
        Renderer(gl, small(with_planets(reference_scene, limit + 1)))


def test_exr_is_half_rgba_plus_float_z_and_unclamped(gl, reference_scene, tmp_path):
    import OpenImageIO as oiio

    hot = tmp_path / "hot.exr"
    spec = oiio.ImageSpec(8, 8, 4, oiio.FLOAT)
    out = oiio.ImageOutput.create(str(hot))
    out.open(str(hot), spec)
    out.write_image(np.full((8, 8, 4), 4.0, "f4"))
    out.close()
    obj = msgspec.structs.replace(reference_scene.objects[0], texture=str(hot))
    scene = small(msgspec.structs.replace(reference_scene, objects=(obj,)))
    run(gl, RenderJob(scene, tmp_path / "exr", frames=1, format="exr"))
    run(gl, RenderJob(scene, tmp_path / "png", frames=1, format="png"))
    exr, png = tmp_path / "exr" / "frame_0000.exr", tmp_path / "png" / "frame_0000.png"
    pixels, names = read_image_with_channels(exr)
    assert names == ("R", "G", "B", "A", "Z")
    inp = oiio.ImageInput.open(str(exr))
    formats = [str(f) for f in inp.spec().channelformats]
    inp.close()
    assert formats == ["half"] * 4 + ["float"]
    assert pixels[..., 0].max() == pytest.approx(4.0)  # the Sun keeps its HDR texture value
    z = pixels[..., 4]
    assert z.max() == pytest.approx(1000.0)  # background: the far plane
    assert 8.0 < z.min() < 12.0  # the monkey is about 10 units from the camera
    assert np.asarray(Image.open(png)).max() == 255


def test_png_alpha_flag_writes_rgba(gl, reference_scene, tmp_path):
    scene = small(reference_scene)
    run(gl, RenderJob(scene, tmp_path / "rgb", frames=1))
    run(gl, RenderJob(scene, tmp_path / "rgba", frames=1, alpha=True))
    rgb, rgba = tmp_path / "rgb" / "frame_0000.png", tmp_path / "rgba" / "frame_0000.png"
    assert Image.open(rgb).mode == "RGB"
    assert Image.open(rgba).mode == "RGBA"


def test_frame_names_do_not_depend_on_the_range(reference_scene, tmp_path):
    """Four digits always, more only when the index needs them (Blender's ####): shards and
    resumed runs agree on every name, whatever frames they render."""
    job = RenderJob(reference_scene, tmp_path, frames=3, start=9998)
    assert [job.frame_path(k).name for k in job.indices] == [
        "frame_9998.png", "frame_9999.png", "frame_10000.png"]
    assert RenderJob(reference_scene, tmp_path, frames=200).frame_path(5).name == "frame_0005.png"
    assert RenderJob(reference_scene, tmp_path, frames=2, start=5).frame_path(5).name == "frame_0005.png"


def test_user_mesh_is_drawn_as_given(gl, reference_scene, tmp_path):
    import trimesh

    box = tmp_path / "box.stl"
    trimesh.creation.box(extents=(1, 1, 1)).export(box)
    scene = small(apply_overrides(reference_scene, mesh=str(box)))
    with Renderer(gl, scene) as r:
        boxed = r.render(0).color
    with Renderer(gl, small(reference_scene)) as r:
        monkey = r.render(0).color
    assert not np.array_equal(boxed, monkey)
    assert np.count_nonzero(boxed[..., 3] > 0) > 100


def test_renderer_refuses_sizes_the_context_cannot_hold(gl, reference_scene):
    from monkey_render.errors import ConfigError

    with pytest.raises(ConfigError, match="size 0x48"):
        Renderer(gl, apply_overrides(reference_scene, size=(0, 48)))
    w, h = gl.max_frame_size()
    with pytest.raises(LimitError, match=f"size {w + 1}x8 exceeds"):
        Renderer(gl, apply_overrides(reference_scene, size=(w + 1, 8)))
