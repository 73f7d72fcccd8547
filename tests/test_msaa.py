"""Multisampling: --samples / [output] samples draws N-sample colour and depth, resolved
before read-back; refused above GL_MAX_SAMPLES."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import run_cli
from monkey_render.errors import ConfigError, LimitError
from monkey_render.gl_context import GL_MAX_SAMPLES
from monkey_render.job import apply_overrides
from monkey_render.renderer import Renderer
from monkey_render.targets import RGB8, RGBA8

MSAA_GOLDEN_FRAMES = (0, 60)


@pytest.mark.parametrize("k", MSAA_GOLDEN_FRAMES)
def test_four_sample_reference_frames_match_goldens(gl, reference_scene, golden_frame, k):
    scene = apply_overrides(reference_scene, samples=4)
    with Renderer(gl, scene, RGB8) as r:
        actual = r.render(k).color
    golden_frame(actual, f"solar_system_msaa4/frame_{k:04d}.png", renderer=gl.describe()["renderer"])


def test_silhouette_edges_hold_intermediate_values_only_with_samples(gl, reference_scene):
    """Alpha is 0 (background), 0.4 (planets) or 1 (Sun) per fragment: a 1-sample frame holds
    only those levels; a 4-sample frame also holds their averages, along silhouettes."""
    levels = {0, 102, 255}
    alphas = {}
    for samples in (1, 4):
        scene = apply_overrides(reference_scene, size=(256, 192), samples=samples)
        with Renderer(gl, scene, RGBA8) as r:
            alphas[samples] = r.render(0).color[..., 3].astype(int)
    assert set(np.unique(alphas[1])) <= levels
    mixed = ~np.isin(alphas[4], list(levels))
    assert mixed.sum() > 50
    # Every mixed pixel lies at a silhouette of the 1-sample frame: within 2 pixels of a
    # change of level there (thin slivers can cover samples but no pixel centre).
    a = np.pad(alphas[1], 2, mode="edge")
    windows = np.stack([a[dy:dy + 192, dx:dx + 256] for dy in range(5) for dx in range(5)])
    near_edge = windows.max(axis=0) != windows.min(axis=0)
    assert near_edge[mixed].all()
    # Away from silhouettes, multisampling changes nothing.
    assert np.array_equal(alphas[4][~near_edge], alphas[1][~near_edge])


def test_exr_with_samples_resolves_depth_too(gl, reference_scene):
    scene = apply_overrides(reference_scene, size=(128, 96), samples=4)
    with Renderer(gl, scene) as r:
        frame = r.render(0)
    assert frame.depth.max() == pytest.approx(1000.0)
    assert 8.0 < frame.depth.min() < 12.0


def test_sample_counts_are_checked_against_the_context(gl, reference_scene):
    most = gl.get_integer(GL_MAX_SAMPLES)
    with Renderer(gl, apply_overrides(reference_scene, size=(32, 24), samples=most)):
        pass
    with pytest.raises(LimitError, match=f"samples {most + 1} is above this context's "
                                         f"GL_MAX_SAMPLES = {most}"):
        Renderer(gl, apply_overrides(reference_scene, size=(32, 24), samples=most + 1))
    with pytest.raises(ConfigError, match="samples 0: must be at least 1"):
        Renderer(gl, apply_overrides(reference_scene, size=(32, 24), samples=0))


@pytest.mark.parametrize("value, words", [("99", "GL_MAX_SAMPLES"), ("0", "samples 0"),
                                          ("many", "many")])
def test_bad_samples_on_the_command_line(tmp_path, value, words):
    proc = run_cli("--samples", value, "-q", "out", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    line, = proc.stderr.strip().splitlines()
    assert line.startswith("monkey-render: error: ") and words in line
    assert not (tmp_path / "out").exists()


def test_scene_file_samples_are_used(tmp_path):
    scene = tmp_path / "msaa.toml"
    scene.write_text("[output]\nsize = [96, 72]\nsamples = 4\n[[objects]]\n")
    assert run_cli("--scene", str(scene), "--frames", "1", "-q", "a", cwd=tmp_path).returncode == 0
    assert run_cli("--scene", str(scene), "--samples", "1", "--frames", "1", "-q", "b",
                   cwd=tmp_path).returncode == 0
    assert run_cli("--scene", "solar_system", "--size", "96x72", "--samples", "4", "--frames",
                   "1", "-q", "c", cwd=tmp_path).returncode == 0
    a, b, c = (tmp_path / d / "frame_0000.png" for d in "abc")
    assert a.read_bytes() != b.read_bytes()
    assert a.read_bytes() == c.read_bytes()  # the scene key and the option mean the same
